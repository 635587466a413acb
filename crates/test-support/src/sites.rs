//! Random surface points: the samplers the tests, benchmarks and examples draw their sites
//! and query points with, as further methods of [`SplitMix64`] and as whole site sets.
//!
//! Two distributions, not to be confused:
//!
//! - **uniform by face** ([`SplitMix64::face_point`]): a face chosen uniformly (one number),
//!   then a point uniform inside it by folding (two numbers `a, b`, reflected to
//!   `(1 − a, 1 − b)` when `a + b > 1`; barycentrics `(1 − a − b, a, b)`). Small faces get
//!   as many points as large ones.
//! - **uniform by area** ([`uniform_by_area`]): a face chosen with probability
//!   proportional to its intrinsic area by a binary search in the cumulative areas (one
//!   number), then a point uniform inside it by the square-root trick (two numbers `u, v`,
//!   `r = √u`, barycentrics `(1 − r, r·(1 − v), r·v)`): what `icvt voronoi --sites N` and
//!   `icvt remesh --init random` draw.
//!
//! Each comes in two variants that differ in the last bits of the barycentrics, kept apart
//! because the tests were written against one or the other: the plain one passes the
//! coordinates through [`SurfacePoint::new`] (which divides them by their sum), the
//! `_as_drawn` one stores them as computed (as `icvt`'s own sampler does).

use crate::rng::SplitMix64;
use halfedge::{FaceId, HalfedgeId, IntrinsicGeometry, Mesh, SurfacePoint, VertexId};
use std::collections::BTreeSet;

impl SplitMix64 {
    /// A face uniformly at random and folded barycentrics in it (three numbers), as drawn.
    fn face_and_folded_bary(&mut self, mesh: &Mesh) -> (FaceId, [f64; 3]) {
        let f = FaceId(self.index(mesh.n_faces()) as u32);
        let (a, b) = (self.next_f64(), self.next_f64());
        let (a, b) = if a + b > 1.0 {
            (1.0 - a, 1.0 - b)
        } else {
            (a, b)
        };
        (f, [1.0 - a - b, a, b])
    }

    /// A point uniform by face (see the module documentation), through
    /// [`SurfacePoint::new`].
    pub fn face_point(&mut self, mesh: &Mesh) -> SurfacePoint {
        let (face, bary) = self.face_and_folded_bary(mesh);
        SurfacePoint::new(mesh, face, bary).expect("folded barycentrics are valid")
    }

    /// A point uniform by face, with the barycentrics as drawn (not renormalised).
    pub fn face_point_as_drawn(&mut self, mesh: &Mesh) -> SurfacePoint {
        let (face, bary) = self.face_and_folded_bary(mesh);
        SurfacePoint { face, bary }
    }

    /// A point on a uniformly chosen half-edge, at a parameter uniform in [0.05, 0.95).
    pub fn edge_point(&mut self, mesh: &Mesh) -> SurfacePoint {
        let h = HalfedgeId(self.index(mesh.n_halfedges()) as u32);
        SurfacePoint::on_edge(h, self.range(0.05, 0.95))
    }

    /// A uniformly chosen vertex, as a point.
    ///
    /// # Panics
    /// When the vertex drawn is isolated.
    pub fn vertex_point(&mut self, mesh: &Mesh) -> SurfacePoint {
        let v = VertexId(self.index(mesh.n_vertices()) as u32);
        SurfacePoint::at_vertex(mesh, v).expect("a vertex of a face")
    }

    /// A face, edge or vertex point for `i % 3` = 0, 1 or 2.
    pub fn any_point(&mut self, mesh: &Mesh, i: usize) -> SurfacePoint {
        match i % 3 {
            0 => self.face_point(mesh),
            1 => self.edge_point(mesh),
            _ => self.vertex_point(mesh),
        }
    }

    /// Barycentrics uniform in a triangle by the square-root trick (two numbers `u, v`):
    /// `(1 − √u, √u·(1 − v), √u·v)`.
    pub fn sqrt_trick_bary(&mut self) -> [f64; 3] {
        let r = self.next_f64().sqrt();
        let v = self.next_f64();
        [1.0 - r, r * (1.0 - v), r * v]
    }
}

/// Picks items with probability proportional to their weights: a binary search for a
/// uniform target in the cumulative weights (one number of the stream).
#[derive(Clone, Debug)]
pub struct Cumulative {
    sums: Vec<f64>,
}

impl Cumulative {
    /// The running sums of `weights`, added in order.
    ///
    /// # Panics
    /// When `weights` is empty.
    pub fn new(weights: impl IntoIterator<Item = f64>) -> Self {
        let mut total = 0.0;
        let sums: Vec<f64> = weights
            .into_iter()
            .map(|w| {
                total += w;
                total
            })
            .collect();
        assert!(!sums.is_empty(), "Cumulative::new: no weights");
        Cumulative { sums }
    }

    /// The cumulative face areas of `mesh` (intrinsic, in face order).
    pub fn face_areas(mesh: &Mesh, geom: &IntrinsicGeometry) -> Self {
        Cumulative::new(mesh.faces().map(|f| geom.face_area(f)))
    }

    /// The sum of all weights.
    pub fn total(&self) -> f64 {
        self.sums[self.sums.len() - 1]
    }

    /// An index drawn by weight: the first whose running sum exceeds `u · total` (`u` from
    /// [`SplitMix64::next_f64`]), capped at the last index. Items of weight zero are never
    /// drawn (unless at the end).
    pub fn pick(&self, rng: &mut SplitMix64) -> usize {
        let t = rng.next_f64() * self.total();
        self.sums
            .partition_point(|&c| c <= t)
            .min(self.sums.len() - 1)
    }
}

/// `n` points uniform by face from `SplitMix64::new(seed)`, with the barycentrics as drawn
/// ([`SplitMix64::face_point_as_drawn`]).
pub fn face_points_as_drawn(mesh: &Mesh, n: usize, seed: u64) -> Vec<SurfacePoint> {
    let mut rng = SplitMix64::new(seed);
    (0..n).map(|_| rng.face_point_as_drawn(mesh)).collect()
}

/// A face by area and square-root-trick barycentrics in it, as drawn: the sampler of
/// [`halfedge::sampling::random_sites`].
fn by_area(mesh: &Mesh, geom: &IntrinsicGeometry, n: usize, seed: u64) -> Vec<(FaceId, [f64; 3])> {
    halfedge::sampling::random_sites(mesh, geom, n, seed)
        .into_iter()
        .map(|p| (p.face, p.bary))
        .collect()
}

/// `n` sites uniform by area (see the module documentation) from `SplitMix64::new(seed)`,
/// through [`SurfacePoint::new`].
pub fn uniform_by_area(
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
    n: usize,
    seed: u64,
) -> Vec<SurfacePoint> {
    by_area(mesh, geom, n, seed)
        .into_iter()
        .map(|(face, bary)| SurfacePoint::new(mesh, face, bary).expect("valid barycentrics"))
        .collect()
}

/// `n` sites uniform by area with the barycentrics as drawn: exactly
/// [`halfedge::sampling::random_sites`], the sites `icvt` draws for the same seed.
pub fn uniform_by_area_as_drawn(
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
    n: usize,
    seed: u64,
) -> Vec<SurfacePoint> {
    by_area(mesh, geom, n, seed)
        .into_iter()
        .map(|(face, bary)| SurfacePoint { face, bary })
        .collect()
}

/// `count` distinct vertices (at most all of them), as points in increasing vertex order:
/// vertex `next_u64() % n_vertices` drawn from `SplitMix64::new(seed)` until that many
/// distinct ones are found; isolated vertices are left out.
pub fn distinct_vertices(mesh: &Mesh, count: usize, seed: u64) -> Vec<SurfacePoint> {
    let mut rng = SplitMix64::new(seed);
    let mut chosen = BTreeSet::new();
    while chosen.len() < count.min(mesh.n_vertices()) {
        chosen.insert((rng.next_u64() % mesh.n_vertices() as u64) as u32);
    }
    chosen
        .into_iter()
        .filter_map(|v| SurfacePoint::at_vertex(mesh, VertexId(v)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::fixture;

    #[test]
    fn samplers_are_deterministic_and_valid() {
        let (mesh, geom) = fixture("torus.obj");
        let a = uniform_by_area(&mesh, &geom, 200, 5);
        assert_eq!(a, uniform_by_area(&mesh, &geom, 200, 5));
        assert_ne!(a, uniform_by_area(&mesh, &geom, 200, 6));
        let b = uniform_by_area_as_drawn(&mesh, &geom, 200, 5);
        for (p, q) in a.iter().zip(&b) {
            assert_eq!(p.face, q.face);
            assert_eq!(*p, SurfacePoint::new(&mesh, q.face, q.bary).unwrap());
        }
        let c = face_points_as_drawn(&mesh, 200, 5);
        let mut rng = SplitMix64::new(5);
        for q in &c {
            assert_eq!(
                rng.face_point(&mesh),
                SurfacePoint::new(&mesh, q.face, q.bary).unwrap()
            );
        }
        let mut rng = SplitMix64::new(9);
        for i in 0..300 {
            let p = rng.any_point(&mesh, i);
            assert!(p.face.idx() < mesh.n_faces());
            assert!((p.bary.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        }
        let v = distinct_vertices(&mesh, 50, 0x5eed);
        assert_eq!(v.len(), 50);
        assert_eq!(
            distinct_vertices(&mesh, usize::MAX, 1).len(),
            mesh.n_vertices()
        );
    }

    #[test]
    fn uniform_by_area_follows_the_areas() {
        // Two triangles of areas 1 and 4.
        let mesh = Mesh::from_triangles(4, &[[0, 1, 2], [1, 3, 2]]).unwrap();
        let pos = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [4.0, 3.0, 0.0],
        ]
        .map(glam::DVec3::from);
        let geom = IntrinsicGeometry::from_positions(&mesh, &pos).unwrap();
        assert_eq!(
            Cumulative::face_areas(&mesh, &geom).total(),
            geom.total_area()
        );
        let sites = uniform_by_area(&mesh, &geom, 20_000, 3);
        let share = sites.iter().filter(|s| s.face.0 == 0).count() as f64 / 20_000.0;
        let want = geom.face_area(FaceId(0)) / geom.total_area();
        assert!((share - want).abs() < 0.02, "{share} vs {want}");
        let weights = Cumulative::new([0.0, 1.0, 0.0]);
        let mut rng = SplitMix64::new(1);
        assert!((0..100).all(|_| weights.pick(&mut rng) == 1));
    }
}
