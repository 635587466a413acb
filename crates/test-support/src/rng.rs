//! [`SplitMix64`], the one random number generator of the tests, benchmarks and examples.

/// splitmix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
/// OOPSLA 2014, with the constants of Vigna's reference `splitmix64.c`): a 64-bit counter
/// advanced by the golden-ratio increment and passed through a bijective mixer.
///
/// Written out here so that a seed gives the same stream on every platform and in every
/// version: tests that draw random cases keep testing the same cases. The surface-point
/// samplers of [`crate::sites`] are further methods of this type.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose stream is a pure function of `seed`.
    pub const fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A uniform number in [0, 1): the top 53 bits of [`SplitMix64::next_u64`] divided by
    /// 2^53 (exact).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A uniform number in [a, b): `a + (b − a) · u`, `u` from [`SplitMix64::next_f64`].
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next_f64()
    }

    /// A uniform index in `0..n` (`n > 0`): `⌊u · n⌋`, capped at `n − 1`.
    ///
    /// # Panics
    /// If `n` is 0.
    pub fn index(&mut self, n: usize) -> usize {
        assert!(n > 0, "SplitMix64::index: empty range");
        ((self.next_f64() * n as f64) as usize).min(n - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::SplitMix64;

    #[test]
    fn the_stream_is_the_reference_splitmix64() {
        // Vigna's splitmix64.c with x = 0 and with x = 1234567.
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(r.next_u64(), 0x6e78_9e6a_a1b9_65f4);
        assert_eq!(r.next_u64(), 0x06c4_5d18_8009_454f);
        let mut r = SplitMix64::new(1234567);
        assert_eq!(r.next_u64(), 6457827717110365317);
        assert_eq!(r.next_u64(), 3203168211198807973);
    }

    #[test]
    fn floats_are_the_top_53_bits_and_indices_stay_in_range() {
        let (mut a, mut b) = (SplitMix64::new(42), SplitMix64::new(42));
        for _ in 0..1000 {
            let x = a.next_f64();
            assert_eq!(x, (b.next_u64() >> 11) as f64 * 2f64.powi(-53));
            assert!((0.0..1.0).contains(&x));
        }
        let mut r = SplitMix64::new(7);
        for n in 1..50 {
            assert!(r.index(n) < n);
            let y = r.range(-2.0, 3.0);
            assert!((-2.0..3.0).contains(&y));
        }
    }
}
