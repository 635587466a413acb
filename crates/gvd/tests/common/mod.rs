//! Helpers shared by the `gvd` integration tests that read `../shared`: its folder, the
//! deterministic site generators, and the probe that finds pieces nearer to another site.
#![allow(dead_code)] // each test file uses some of them

use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint};
use ich::{DistanceField, GeodesicSolver, Options};
use std::path::{Path, PathBuf};

/// `../shared` beside the checkout, or `None` with a visible SKIPPED line (a panic under
/// `CI=true`, where it must be there).
pub fn shared_dir() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared");
    if dir.join("meshes").is_dir() {
        return Some(dir);
    }
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!("../shared is missing at {} and CI=true", dir.display());
    }
    eprintln!("SKIPPED: ../shared not found at {}", dir.display());
    None
}

/// Uniform numbers in [0, 1) from splitmix64 with `seed`.
pub fn splitmix(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` sites at uniform random faces, uniform inside each (the shared test's sites).
pub fn random_face_sites(mesh: &Mesh, n: usize, seed: u64) -> Vec<SurfacePoint> {
    let mut next = splitmix(seed);
    (0..n)
        .map(|_| {
            let f = ((next() * mesh.n_faces() as f64) as u32).min(mesh.n_faces() as u32 - 1);
            let (a, b) = (next(), next());
            let (a, b) = if a + b > 1.0 {
                (1.0 - a, 1.0 - b)
            } else {
                (a, b)
            };
            SurfacePoint {
                face: FaceId(f),
                bary: [1.0 - a - b, a, b],
            }
        })
        .collect()
}

/// `n` sites uniform by area (as the benchmark and `icvt voronoi --sites N` draw them).
pub fn uniform_sites(
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
    n: usize,
    seed: u64,
) -> Vec<SurfacePoint> {
    let mut next = splitmix(seed);
    let mut cumulative = Vec::with_capacity(mesh.n_faces());
    let mut total = 0.0;
    for f in mesh.faces() {
        total += geom.face_area(f);
        cumulative.push(total);
    }
    (0..n)
        .map(|_| {
            let t = next() * total;
            let f = cumulative
                .partition_point(|&c| c <= t)
                .min(mesh.n_faces() - 1);
            let r = next().sqrt();
            let v = next();
            SurfacePoint::new(mesh, FaceId(f as u32), [1.0 - r, r * (1.0 - v), r * v]).unwrap()
        })
        .collect()
}

/// The multi-source field of `sites` with every window kept (what `gvd::compute` needs).
pub fn kept_field(mesh: &Mesh, geom: &IntrinsicGeometry, sites: &[SurfacePoint]) -> DistanceField {
    let options = Options {
        keep_windows: true,
        ..Options::default()
    };
    GeodesicSolver::new(mesh, geom)
        .solve(sites, &options)
        .unwrap()
}

/// One probed piece: how much farther its own site is than the nearest one (in mean
/// edges) at an interior point of it, and which site is nearest there.
pub struct Probe {
    pub piece: usize,
    pub excess: f64,
    pub nearest: usize,
}

/// Probes every piece of `d` at one interior point (weights 0.6/0.2/0.2, the heavy corner
/// turning with the piece index).
pub fn probe_pieces(
    d: &gvd::Diagram,
    field: &DistanceField,
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
) -> Vec<Probe> {
    let edge = geom.mean_edge_length();
    let mut cands = Vec::new();
    d.pieces
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let w = [[0.6, 0.2, 0.2], [0.2, 0.6, 0.2], [0.2, 0.2, 0.6]][i % 3];
            let bary: [f64; 3] = std::array::from_fn(|j| (0..3).map(|k| w[k] * p.bary[k][j]).sum());
            let q = SurfacePoint { face: p.face, bary };
            let best = field.query(mesh, geom, &q).unwrap();
            field.candidates(mesh, geom, &q, &mut cands);
            let own = cands
                .iter()
                .find(|c| c.source == p.cell as usize)
                .map_or(f64::INFINITY, |c| c.distance);
            Probe {
                piece: i,
                excess: (own - best.distance) / edge,
                nearest: best.source,
            }
        })
        .collect()
}
