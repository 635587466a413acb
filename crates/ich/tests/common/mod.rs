//! Helpers shared by `ich`'s integration tests: vertex sources and a mesh of two components
//! (fixtures and random points come from `test-support`).
#![allow(dead_code)]

use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint, TriangleSoup, VertexId};
use test_support::fixture_soup;

/// Vertex `v` as a source point.
pub fn vertex(mesh: &Mesh, v: u32) -> SurfacePoint {
    SurfacePoint::at_vertex(mesh, VertexId(v)).unwrap()
}

/// The flat grid and a copy of it 5 units above: two components; the copy's vertices
/// follow the grid's (vertex `v` of the copy is `v + n`). Returns the mesh and `n`.
pub fn two_flat_grids() -> (Mesh, IntrinsicGeometry, u32) {
    let (soup, _, _) = fixture_soup("flat_grid.obj");
    let n = soup.n_vertices() as u32;
    let mut coords = soup.coords.clone();
    coords.extend(
        soup.coords
            .iter()
            .enumerate()
            .map(|(i, &c)| if i % 3 == 2 { c + 5.0 } else { c }),
    );
    let mut faces = soup.faces.clone();
    faces.extend(soup.faces.iter().map(|f| f.map(|v| v + n)));
    let two = TriangleSoup {
        dim: 3,
        coords,
        faces,
        provenance: None,
    };
    let (mesh, geom) = two.to_mesh().unwrap();
    (mesh, geom, n)
}
