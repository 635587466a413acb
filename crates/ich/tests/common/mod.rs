//! Helpers shared by `ich`'s integration tests: fixtures, reproducible random points, and a
//! mesh of two components.
#![allow(dead_code)]

use halfedge::io::read_path;
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint, TriangleSoup, VertexId};
use std::path::Path;

/// A committed fixture (`fixtures/NAME`), as read and as a mesh.
pub fn fixture(name: &str) -> (TriangleSoup, Mesh, IntrinsicGeometry) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name);
    let soup = read_path(&path).unwrap();
    let (mesh, geom) = soup.to_mesh().unwrap();
    (soup, mesh, geom)
}

/// Vertex `v` as a source point.
pub fn vertex(mesh: &Mesh, v: u32) -> SurfacePoint {
    SurfacePoint::at_vertex(mesh, VertexId(v)).unwrap()
}

/// The flat grid and a copy of it 5 units above: two components; the copy's vertices
/// follow the grid's (vertex `v` of the copy is `v + n`). Returns the mesh and `n`.
pub fn two_flat_grids() -> (Mesh, IntrinsicGeometry, u32) {
    let (soup, _, _) = fixture("flat_grid.obj");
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

/// splitmix64, for reproducible random numbers and points.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in 0..n.
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }

    /// A uniform point of a random face.
    pub fn point(&mut self, mesh: &Mesh) -> SurfacePoint {
        let f = FaceId(self.below(mesh.n_faces()) as u32);
        let (a, b) = (self.next(), self.next());
        let (a, b) = if a + b > 1.0 {
            (1.0 - a, 1.0 - b)
        } else {
            (a, b)
        };
        SurfacePoint::new(mesh, f, [1.0 - a - b, a, b]).unwrap()
    }
}
