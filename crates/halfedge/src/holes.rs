//! Hole filling: closing the boundary loops of a mesh up to a given perimeter, as a
//! remesher that closes small holes of a scan before remeshing does.

use crate::{IntrinsicGeometry, Mesh, TriangleSoup};

/// A boundary loop that [`fill_holes`] closed.
#[derive(Clone, Debug, PartialEq)]
pub struct FilledHole {
    /// The loop's vertices, in the loop's order (surface on the left).
    pub vertices: Vec<u32>,
    /// Its perimeter, in the geometry's units.
    pub perimeter: f64,
    /// The vertex added at the loop's centroid for a fan (`None` for a loop of three
    /// vertices, closed by one triangle).
    pub centre: Option<u32>,
}

/// The soup of `mesh` (built from `soup`, with `geometry`) with every boundary loop of
/// perimeter at most `max_perimeter` (in `geometry`'s units) closed, and those loops.
///
/// A loop of three vertices gets one triangle; a longer one a fan of triangles around a new
/// vertex at the mean of its vertices' coordinates. The new triangles run each boundary
/// edge the other way, so the orientation stays consistent and each closed loop leaves no
/// boundary. The fan is intrinsic as everything else here: a hole whose centroid makes a
/// flat or inverted triangle in space still gives positive edge lengths unless a fan
/// triangle is degenerate, which [`crate::inspect`] on the result reports (zero-area face).
/// The input's vertices keep their indices; new vertices follow them.
pub fn fill_holes(
    soup: &TriangleSoup,
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    max_perimeter: f64,
) -> (TriangleSoup, Vec<FilledHole>) {
    let mut out = soup.clone();
    out.provenance = None;
    let mut filled = Vec::new();
    for lp in mesh.boundary_loops() {
        let perimeter: f64 = lp.iter().map(|&h| geometry.halfedge_length(mesh, h)).sum();
        if !(perimeter <= max_perimeter) || lp.len() < 3 {
            continue;
        }
        let vertices: Vec<u32> = lp.iter().map(|&h| mesh.tail(h).0).collect();
        let centre = if lp.len() == 3 {
            // v0 -> v1 -> v2 on the boundary: the triangle (v0, v2, v1) runs each edge back.
            out.faces.push([vertices[0], vertices[2], vertices[1]]);
            None
        } else {
            let c = out.n_vertices() as u32;
            let dim = out.dim;
            let mut mean = vec![0.0; dim];
            for &v in &vertices {
                for (m, x) in mean.iter_mut().zip(soup.vertex(v as usize)) {
                    *m += x;
                }
            }
            let n = vertices.len() as f64;
            out.coords.extend(mean.iter().map(|m| m / n));
            for &h in &lp {
                out.faces.push([mesh.tip(h).0, mesh.tail(h).0, c]);
            }
            Some(c)
        };
        filled.push(FilledHole {
            vertices,
            perimeter,
            centre,
        });
    }
    (out, filled)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube without its top (a square hole, perimeter 4) and without one bottom
    /// triangle (a triangular hole, perimeter 2 + √2), the two holes sharing no vertex.
    fn holed_cube() -> TriangleSoup {
        TriangleSoup::from_positions(
            &[
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
                [1.0, 0.0, 1.0],
                [1.0, 1.0, 1.0],
                [0.0, 1.0, 1.0],
            ],
            vec![
                [0, 3, 2],
                [0, 1, 5],
                [0, 5, 4],
                [3, 7, 6],
                [3, 6, 2],
                [0, 4, 7],
                [0, 7, 3],
                [1, 2, 6],
                [1, 6, 5],
            ],
        )
    }

    #[test]
    fn a_triangular_and_a_square_hole_close_into_a_valid_closed_mesh_of_genus_0() {
        let soup = holed_cube();
        let (mesh, geometry) = soup.to_mesh().expect("an open valid mesh");
        assert_eq!(mesh.boundary_loops().len(), 2);
        let (closed, filled) = fill_holes(&soup, &mesh, &geometry, f64::INFINITY);
        assert_eq!(filled.len(), 2);
        let counts: Vec<(usize, bool)> = filled
            .iter()
            .map(|h| (h.vertices.len(), h.centre.is_some()))
            .collect();
        assert!(
            counts.contains(&(3, false)) && counts.contains(&(4, true)),
            "{counts:?}"
        );
        let report = crate::inspect(&closed);
        assert!(report.is_valid(), "{:?}", report.problems);
        assert_eq!(report.boundary_loops, 0);
        assert_eq!(report.genus, Some(0));
        assert_eq!(closed.n_vertices(), 9);
        assert_eq!(closed.vertex(8), &[0.5, 0.5, 1.0]);
        for h in &filled {
            let expect = if h.vertices.len() == 3 {
                2.0 + 2f64.sqrt()
            } else {
                4.0
            };
            assert!((h.perimeter - expect).abs() < 1e-12, "{h:?}");
        }
    }

    #[test]
    fn only_the_holes_within_the_perimeter_are_closed() {
        let soup = holed_cube();
        let (mesh, geometry) = soup.to_mesh().expect("an open valid mesh");
        // The triangle's perimeter is 2 + √2 ≈ 3.41, the square's 4.
        let (partly, filled) = fill_holes(&soup, &mesh, &geometry, 3.9);
        assert_eq!(filled.len(), 1);
        assert_eq!(filled[0].vertices.len(), 3);
        assert_eq!(crate::inspect(&partly).boundary_loops, 1);
        let (same, none) = fill_holes(&soup, &mesh, &geometry, 1.0);
        assert!(none.is_empty());
        assert_eq!(same.faces, soup.faces);
    }
}
