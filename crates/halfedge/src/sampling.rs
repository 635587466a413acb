//! Random surface points: the [`SplitMix64`] generator and [`random_sites`], sites drawn
//! uniformly by area (what `icvt remesh --init random` and `icvt voronoi --sites N` use).

use crate::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint};

/// splitmix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
/// OOPSLA 2014; the constants of Vigna's reference `splitmix64.c`): a 64-bit counter
/// advanced by the golden-ratio increment and passed through a bijective mixer.
///
/// Small, fast, good enough for sampling, and fully specified here so that a seed gives
/// the same stream on every platform and in every version (no external RNG crate whose
/// stream could change): the same mesh and seed always give the same sites.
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

/// `n` sites drawn uniformly by area, deterministically for `seed`.
///
/// A face is chosen with probability proportional to its (intrinsic) area by a binary
/// search in the cumulative face areas, then a point uniform in that triangle by the
/// square-root trick: with `u, v` uniform in [0, 1) and `r = √u`, the barycentric
/// coordinates `(1 − r, r·(1 − v), r·v)`, stored as computed. Each site uses three
/// numbers of one [`SplitMix64`] stream seeded with `seed`. Faces of zero or non-finite
/// area are never chosen; should every face have such an area, faces are chosen
/// uniformly. An empty mesh gives no sites.
///
/// ```
/// use halfedge::{TriangleSoup, sampling::random_sites};
/// let soup = TriangleSoup::from_positions(
///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
///     vec![[0, 1, 2], [0, 2, 3]],
/// );
/// let (mesh, geometry) = soup.to_mesh()?;
/// let sites = random_sites(&mesh, &geometry, 100, 7);
/// assert_eq!(sites.len(), 100);
/// assert_eq!(sites, random_sites(&mesh, &geometry, 100, 7));
/// # Ok::<(), halfedge::Error>(())
/// ```
pub fn random_sites(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    n: usize,
    seed: u64,
) -> Vec<SurfacePoint> {
    let faces: Vec<FaceId> = mesh.faces().collect();
    let mut sites = Vec::with_capacity(n);
    random_sites_in(geometry, &faces, n, &mut SplitMix64::new(seed), &mut sites);
    sites
}

/// Appends to `out` `n` sites drawn uniformly by area over `faces` from `rng`, as
/// [`random_sites`] draws over all of a mesh's faces (three numbers of `rng` per site; faces
/// of zero or non-finite area never chosen, unless all are). No sites for no faces.
pub fn random_sites_in(
    geometry: &IntrinsicGeometry,
    faces: &[FaceId],
    n: usize,
    rng: &mut SplitMix64,
    out: &mut Vec<SurfacePoint>,
) {
    if faces.is_empty() {
        return;
    }
    let mut cumulative = Vec::with_capacity(faces.len());
    let mut total = 0.0;
    for &f in faces {
        let a = geometry.face_area(f);
        if a.is_finite() && a > 0.0 {
            total += a;
        }
        cumulative.push(total);
    }
    let by_area = total.is_finite() && total > 0.0;
    out.extend((0..n).map(|_| {
        let pick = rng.next_f64();
        let k = if by_area {
            let target = pick * total;
            // The first face whose cumulative area exceeds the target; faces of zero
            // area (equal cumulative values) are never chosen.
            cumulative.partition_point(|&c| c <= target)
        } else {
            (pick * faces.len() as f64) as usize
        }
        .min(faces.len() - 1);
        let r = rng.next_f64().sqrt();
        let v = rng.next_f64();
        SurfacePoint {
            face: faces[k],
            bary: [1.0 - r, r * (1.0 - v), r * v],
        }
    }));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TriangleSoup;

    #[test]
    fn the_stream_is_the_reference_splitmix64() {
        // The first outputs of Vigna's splitmix64.c seeded with 1234567.
        let mut r = SplitMix64::new(1234567);
        let got: Vec<u64> = (0..3).map(|_| r.next_u64()).collect();
        assert_eq!(
            got,
            [
                6457827717110365317,
                3203168211198807973,
                9817491932198370423
            ]
        );
    }

    #[test]
    fn floats_are_the_top_53_bits_and_indices_stay_in_range() {
        let mut a = SplitMix64::new(9);
        let mut b = SplitMix64::new(9);
        for _ in 0..1000 {
            let u = a.next_f64();
            assert_eq!(u, (b.next_u64() >> 11) as f64 / (1u64 << 53) as f64);
            assert!((0.0..1.0).contains(&u));
        }
        for n in 1..50 {
            assert!(a.index(n) < n);
        }
        let x = a.range(-2.0, 3.0);
        assert!((-2.0..3.0).contains(&x));
    }

    #[test]
    fn random_sites_are_deterministic_valid_and_spread_by_area() {
        // Two triangles, the second three times the area of the first.
        let soup = TriangleSoup::from_positions(
            &[
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [3.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [1, 3, 2]],
        );
        let (mesh, geom) = soup.to_mesh().unwrap();
        assert!((geom.face_area(FaceId(1)) / geom.face_area(FaceId(0)) - 3.0).abs() < 1e-12);
        let a = random_sites(&mesh, &geom, 20_000, 3);
        assert_eq!(a, random_sites(&mesh, &geom, 20_000, 3));
        assert_ne!(a, random_sites(&mesh, &geom, 20_000, 4));
        for s in &a {
            assert!(s.bary.iter().all(|&b| (0.0..=1.0).contains(&b)));
            assert!((s.bary.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        let in_big = a.iter().filter(|s| s.face == FaceId(1)).count() as f64 / a.len() as f64;
        assert!(
            (in_big - 0.75).abs() < 0.02,
            "share in the larger face {in_big}"
        );
        // Uniform in a triangle: the mean of the barycentrics is the centroid.
        for k in 0..3 {
            let m = a.iter().map(|s| s.bary[k]).sum::<f64>() / a.len() as f64;
            assert!((m - 1.0 / 3.0).abs() < 0.01, "mean barycentric {k}: {m}");
        }
    }

    #[test]
    fn random_sites_of_an_empty_request_are_empty() {
        let soup = TriangleSoup::from_positions(
            &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2]],
        );
        let (mesh, geom) = soup.to_mesh().unwrap();
        assert!(random_sites(&mesh, &geom, 0, 1).is_empty());
    }
}
