//! Densities for adaptive remeshing: per-vertex values ([`Options::density`]) that make
//! cells smaller where they are large.
//!
//! [`Options::density`]: crate::Options::density

use halfedge::{IntrinsicGeometry, Mesh};

/// A curvature density: per vertex `(1 + |K_v| / mean |K|)^exponent`, with `K_v` the
/// angle defect of `v` divided by its barycentric area (a third of its faces' areas) and
/// the mean taken over all vertices. Boundary vertices and vertices of zero area count
/// `K_v = 0`; a flat mesh gives 1 everywhere. The cells of a CVT with density `ρ` have
/// diameters about proportional to `ρ^(−1/4)` (Gersho's rule in two dimensions), so they
/// come out smaller where the surface bends.
///
/// The values are finite and positive for a finite `exponent`; [`crate::optimize()`]
/// checks them as it checks any density.
pub fn curvature_density(mesh: &Mesh, geometry: &IntrinsicGeometry, exponent: f64) -> Vec<f64> {
    let mut area = vec![0.0; mesh.n_vertices()];
    for f in mesh.faces() {
        for v in mesh.face_vertices(f) {
            area[v.idx()] += geometry.face_area(f) / 3.0;
        }
    }
    let k: Vec<f64> = mesh
        .vertices()
        .map(|v| {
            let a = area[v.idx()];
            if a > 0.0 && !mesh.is_boundary_vertex(v) {
                (geometry.angle_defect(mesh, v) / a).abs()
            } else {
                0.0
            }
        })
        .collect();
    let mean = k.iter().sum::<f64>() / k.len().max(1) as f64;
    k.iter()
        .map(|&x| (1.0 + if mean > 0.0 { x / mean } else { 0.0 }).powf(exponent))
        .collect()
}
