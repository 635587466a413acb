//! Helpers shared by the exponential-map, log-map and centre-of-mass tests (fixtures,
//! shared meshes and the random number generator come from `test-support`): the curved
//! meshes, random tangent vectors, icospheres built in the test, flat-frame conversions.

#![allow(dead_code)]

use glam::DVec3;
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint, TangentFrame, TriangleSoup};
use std::f64::consts::TAU;
use test_support::{SplitMix64, fixture_soup, shared_mesh_soup};

/// The icosphere fixture and the shared bunny and kitten (when present), with names.
/// A shared mesh that is absent is skipped with a SKIPPED line (a failure under `CI=true`).
pub fn curved_meshes() -> Vec<(String, TriangleSoup, Mesh, IntrinsicGeometry)> {
    let (s, m, g) = fixture_soup("icosphere.obj");
    let mut out = vec![("icosphere.obj".to_string(), s, m, g)];
    for name in ["bunny.obj", "kitten.obj"] {
        if let Some((s, m, g)) = shared_mesh_soup(name) {
            out.push((name.to_string(), s, m, g));
        }
    }
    out
}

/// Random tangent vectors, for the tests' [`SplitMix64`].
pub trait RandomVector {
    /// A vector of length in `[lo, hi]` in a uniformly random direction.
    fn vector(&mut self, lo: f64, hi: f64) -> [f64; 2];
}

impl RandomVector for SplitMix64 {
    fn vector(&mut self, lo: f64, hi: f64) -> [f64; 2] {
        let phi = self.range(0.0, TAU);
        let r = self.range(lo, hi);
        [r * phi.cos(), r * phi.sin()]
    }
}

pub fn len(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

pub fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// An icosphere of the unit sphere: the icosahedron subdivided `levels` times, midpoints
/// projected to the sphere (the fixture's construction).
pub fn icosphere(levels: usize) -> (Vec<DVec3>, Mesh, IntrinsicGeometry) {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let mut pos: Vec<DVec3> = [
        [-1.0, phi, 0.0],
        [1.0, phi, 0.0],
        [-1.0, -phi, 0.0],
        [1.0, -phi, 0.0],
        [0.0, -1.0, phi],
        [0.0, 1.0, phi],
        [0.0, -1.0, -phi],
        [0.0, 1.0, -phi],
        [phi, 0.0, -1.0],
        [phi, 0.0, 1.0],
        [-phi, 0.0, -1.0],
        [-phi, 0.0, 1.0],
    ]
    .iter()
    .map(|&p| DVec3::from(p).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut midpoint = |pos: &mut Vec<DVec3>, a: u32, b: u32| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                pos.push((pos[a as usize] + pos[b as usize]).normalize());
                pos.len() as u32 - 1
            })
        };
        let old = std::mem::take(&mut faces);
        for [a, b, c] in old {
            let ab = midpoint(&mut pos, a, b);
            let bc = midpoint(&mut pos, b, c);
            let ca = midpoint(&mut pos, c, a);
            faces.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
    }
    let mesh = Mesh::from_triangles(pos.len(), &faces).unwrap();
    let geom = IntrinsicGeometry::from_positions(&mesh, &pos).unwrap();
    (pos, mesh, geom)
}

/// The face point where the ray from the origin along `d` meets a mesh of a sphere around
/// the origin (brute force).
pub fn ray_point(mesh: &Mesh, pos: &[DVec3], d: DVec3) -> SurfacePoint {
    for f in mesh.faces() {
        let [a, b, c] = mesh.face_vertices(f).map(|v| pos[v.idx()]);
        let w = [b.cross(c).dot(d), c.cross(a).dot(d), a.cross(b).dot(d)];
        if w.iter().all(|&x| x > 0.0) {
            let s = w[0] + w[1] + w[2];
            return SurfacePoint::new(mesh, f, w.map(|x| x / s)).unwrap();
        }
    }
    panic!("ray {d} meets no face strictly inside");
}

/// The 3D vector a tangent vector `v` of `p`'s frame stands for, on a mesh in the z = 0
/// plane oriented counter-clockwise seen from +z.
pub fn flat_frame_to_3d(
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
    pos: &[DVec3],
    p: &SurfacePoint,
    v: [f64; 2],
) -> DVec3 {
    match p.tangent_frame(mesh, geom) {
        TangentFrame::Face(f) => {
            let [a, b, _] = mesh.face_vertices(f);
            let x = (pos[b.idx()] - pos[a.idx()]).normalize();
            let y = DVec3::Z.cross(x);
            v[0] * x + v[1] * y
        }
        TangentFrame::Vertex { vertex, scale } => {
            let h = mesh.vertex_halfedge(vertex).unwrap();
            let e = (pos[mesh.tip(h).idx()] - pos[vertex.idx()]).normalize();
            let a = v[1].atan2(v[0]) / scale;
            let (s, c) = a.sin_cos();
            len(v) * DVec3::new(c * e.x - s * e.y, s * e.x + c * e.y, 0.0)
        }
    }
}

/// The inverse of [`flat_frame_to_3d`]: the frame vector of 3D vector `d` (z = 0) at `p`.
pub fn flat_frame_from_3d(
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
    pos: &[DVec3],
    p: &SurfacePoint,
    d: DVec3,
) -> [f64; 2] {
    match p.tangent_frame(mesh, geom) {
        TangentFrame::Face(f) => {
            let [a, b, _] = mesh.face_vertices(f);
            let x = (pos[b.idx()] - pos[a.idx()]).normalize();
            let y = DVec3::Z.cross(x);
            [d.dot(x), d.dot(y)]
        }
        TangentFrame::Vertex { vertex, scale } => {
            let h = mesh.vertex_halfedge(vertex).unwrap();
            let e = (pos[mesh.tip(h).idx()] - pos[vertex.idx()]).normalize();
            let mut a = (e.x * d.y - e.y * d.x).atan2(e.dot(d));
            if a < 0.0 {
                a += TAU;
            }
            let a = a * scale;
            [d.length() * a.cos(), d.length() * a.sin()]
        }
    }
}

/// The face point at 3D position `p` (z = 0) of a flat mesh (brute force; the first face
/// holding it, boundary included).
pub fn locate_flat(mesh: &Mesh, pos: &[DVec3], p: DVec3) -> SurfacePoint {
    let mut best: Option<(f64, FaceId, [f64; 3])> = None;
    for f in mesh.faces() {
        let [a, b, c] = mesh.face_vertices(f).map(|v| pos[v.idx()]);
        let area = (b - a).cross(c - a).z;
        let w = [
            (b - p).cross(c - p).z / area,
            (c - p).cross(a - p).z / area,
            (a - p).cross(b - p).z / area,
        ];
        let worst = w.iter().copied().fold(f64::INFINITY, f64::min);
        if best.is_none_or(|(b, _, _)| worst > b) {
            best = Some((worst, f, w));
        }
    }
    let (worst, f, w) = best.unwrap();
    assert!(worst > -1e-12, "{p} is outside the mesh");
    SurfacePoint::new(mesh, f, w.map(|x| x.max(0.0))).unwrap()
}
