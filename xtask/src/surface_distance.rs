//! How far a remesh strays from its input, in space: the symmetric Hausdorff distance,
//! estimated on sample points, and the relative area error. Used by `cargo xtask bench`
//! on every output, icvt's and the peer's alike, so that both are measured the same way.
//!
//! The point-to-triangle-mesh distances come from parry's `TriMesh` (a BVH over the
//! triangles and an exact point-triangle projection); the samples are every vertex, every
//! face centroid and points drawn uniformly by area, capped so that a 3-million-face mesh
//! is measured in seconds.

use anyhow::{Result, anyhow};
use glam::DVec3;
use halfedge::TriangleSoup;
use halfedge::sampling::SplitMix64;
use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::TriMesh;
use rayon::prelude::*;

/// Most vertices (and, separately, most face centroids) used as samples of one side; a
/// larger mesh contributes an evenly strided subset.
const MAX_VERTEX_SAMPLES: usize = 200_000;
/// Points drawn uniformly by area on each side, beside its vertices and centroids.
const AREA_SAMPLES: usize = 100_000;

/// One surface, ready for distance queries.
pub struct Surface {
    positions: Vec<DVec3>,
    faces: Vec<[u32; 3]>,
    tree: TriMesh,
    area: f64,
}

impl Surface {
    /// Builds the query structure of a triangle soup (any soup: non-manifold or
    /// disconnected outputs are measured too). Fails on a soup without a triangle.
    pub fn new(soup: &TriangleSoup) -> Result<Surface> {
        let positions = soup.positions();
        let faces = soup.faces.clone();
        let area = faces.iter().map(|&f| tri_area(&positions, f)).sum();
        let tree = TriMesh::new(
            positions
                .iter()
                .map(|p| Vector::new(p.x, p.y, p.z))
                .collect(),
            faces.clone(),
        )
        .map_err(|e| anyhow!("cannot build a distance query mesh: {e:?}"))?;
        Ok(Surface {
            positions,
            faces,
            tree,
            area,
        })
    }

    /// The surface's total area.
    pub fn area(&self) -> f64 {
        self.area
    }

    /// The length of the diagonal of the axis-aligned bounding box.
    pub fn bbox_diagonal(&self) -> f64 {
        let (lo, hi) = self.positions.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        (hi - lo).length()
    }

    /// The distance from a point to the nearest point of the surface.
    fn distance(&self, p: DVec3) -> f64 {
        self.tree
            .distance_to_local_point(Vector::new(p.x, p.y, p.z), false)
    }

    /// Sample points of this surface: strided vertices, strided face centroids and
    /// `AREA_SAMPLES` points drawn uniformly by area (seeded, so the same everywhere).
    fn samples(&self) -> Vec<DVec3> {
        let mut out = Vec::new();
        let stride_v = self.positions.len().div_ceil(MAX_VERTEX_SAMPLES).max(1);
        out.extend(self.positions.iter().step_by(stride_v).copied());
        let stride_f = self.faces.len().div_ceil(MAX_VERTEX_SAMPLES).max(1);
        out.extend(
            self.faces
                .iter()
                .step_by(stride_f)
                .map(|&f| (self.corner(f, 0) + self.corner(f, 1) + self.corner(f, 2)) / 3.0),
        );
        let mut cumulative = Vec::with_capacity(self.faces.len());
        let mut total = 0.0;
        for &f in &self.faces {
            total += tri_area(&self.positions, f);
            cumulative.push(total);
        }
        if total > 0.0 {
            let mut rng = SplitMix64::new(0x1c57_bea7);
            for _ in 0..AREA_SAMPLES {
                let t = rng.next_f64() * total;
                let i = cumulative
                    .partition_point(|&c| c < t)
                    .min(self.faces.len() - 1);
                let f = self.faces[i];
                let (r1, r2) = (rng.next_f64().sqrt(), rng.next_f64());
                out.push(
                    self.corner(f, 0) * (1.0 - r1)
                        + self.corner(f, 1) * (r1 * (1.0 - r2))
                        + self.corner(f, 2) * (r1 * r2),
                );
            }
        }
        out
    }

    fn corner(&self, f: [u32; 3], k: usize) -> DVec3 {
        self.positions[f[k] as usize]
    }
}

fn tri_area(p: &[DVec3], f: [u32; 3]) -> f64 {
    let [a, b, c] = f.map(|v| p[v as usize]);
    0.5 * (b - a).cross(c - a).length()
}

/// The largest distance from the samples of `from` to the surface `to` (one side of the
/// Hausdorff distance).
pub fn one_sided(from: &Surface, to: &Surface) -> f64 {
    from.samples()
        .par_iter()
        .map(|&p| to.distance(p))
        .reduce(|| 0.0, f64::max)
}

/// The symmetric Hausdorff distance between two surfaces, estimated on both sides' samples.
pub fn hausdorff(a: &Surface, b: &Surface) -> f64 {
    one_sided(a, b).max(one_sided(b, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(z: f64, scale: f64) -> TriangleSoup {
        TriangleSoup::from_positions(
            &[
                [0.0, 0.0, z],
                [scale, 0.0, z],
                [scale, scale, z],
                [0.0, scale, z],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn a_surface_is_at_distance_zero_from_itself() {
        let s = Surface::new(&square(0.0, 1.0)).unwrap();
        assert_eq!(hausdorff(&s, &s), 0.0);
        assert!((s.area() - 1.0).abs() < 1e-15);
        assert!((s.bbox_diagonal() - 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn a_lifted_copy_is_at_the_lift_and_a_larger_one_at_its_far_corner() {
        let a = Surface::new(&square(0.0, 1.0)).unwrap();
        let lifted = Surface::new(&square(0.25, 1.0)).unwrap();
        assert!((hausdorff(&a, &lifted) - 0.25).abs() < 1e-12);
        // The unit square inside the 2×2 one: the far corner (2, 2) is √2 from (1, 1); the
        // samples reach it (it is a vertex), and the other side is at distance 0.
        let big = Surface::new(&square(0.0, 2.0)).unwrap();
        assert_eq!(one_sided(&a, &big), 0.0);
        assert!((one_sided(&big, &a) - 2f64.sqrt()).abs() < 1e-12);
        assert!((hausdorff(&a, &big) - 2f64.sqrt()).abs() < 1e-12);
    }
}
