//! [`SplitMix64`], the one random number generator of the tests, benchmarks and examples.

/// The workspace's one generator, [`halfedge::sampling::SplitMix64`] (splitmix64 of
/// Steele, Lea and Flood, with Vigna's constants), wrapped so that the surface-point
/// samplers of [`crate::sites`] can be further methods of it. A seed gives the same stream
/// on every platform and in every version: tests that draw random cases keep testing the
/// same cases.
#[derive(Clone, Debug)]
pub struct SplitMix64(halfedge::sampling::SplitMix64);

impl SplitMix64 {
    /// A generator whose stream is a pure function of `seed`.
    pub const fn new(seed: u64) -> Self {
        SplitMix64(halfedge::sampling::SplitMix64::new(seed))
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// A uniform number in [0, 1) (the top 53 bits of [`SplitMix64::next_u64`] / 2^53).
    pub fn next_f64(&mut self) -> f64 {
        self.0.next_f64()
    }

    /// A uniform number in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        self.0.range(a, b)
    }

    /// A uniform index in `0..n` (`n > 0`).
    ///
    /// # Panics
    /// If `n` is 0.
    pub fn index(&mut self, n: usize) -> usize {
        self.0.index(n)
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
