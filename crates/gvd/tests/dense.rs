//! Dense sites, where several cells meet in one face and branch points sit near face
//! edges: 1500 sites uniform by area on the shared dragon (the case whose branch point
//! Newton solve stalled against a face edge from its first start and fell back to the
//! depth-limit fan), and 3000 on the shared small kitten (a thin cell poking into a face
//! across one edge, whose branch point lies where one of its three sites has no candidate
//! on part of the neighbourhood: that site's window was pruned along a ray through the
//! junction). Every triangle must be solved exactly (no centroid labelling), every branch
//! point must be exact, and every piece must be nearest to its own site (up to the chord
//! tolerance of curved bisectors). Needs `../shared` beside the checkout: prints SKIPPED
//! without it, fails under CI=true.

use halfedge::io::read_path;
use halfedge::{FaceId, SurfacePoint};
use ich::{GeodesicSolver, Options};
use std::path::{Path, PathBuf};

fn shared_dir() -> Option<PathBuf> {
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

/// The diagram of `n` sites uniform by area on the shared mesh `name`, checked: no
/// triangle labelled by centroid, every branch point exact, no misplaced piece.
fn dense_sites_are_solved_exactly(name: &str, n: usize) {
    let Some(shared) = shared_dir() else { return };
    let soup = read_path(shared.join("meshes").join(format!("{name}.obj"))).unwrap();
    let (mesh, geom) = soup.to_mesh().unwrap();
    // Sites uniform by area from the seed the diagnostic uses (tests/diagnose.rs).
    let mut state = 0x5eedu64;
    let mut next = || {
        state = state.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut cumulative = Vec::with_capacity(mesh.n_faces());
    let mut total = 0.0;
    for f in mesh.faces() {
        total += geom.face_area(f);
        cumulative.push(total);
    }
    let sites: Vec<SurfacePoint> = (0..n)
        .map(|_| {
            let t = next() * total;
            let f = cumulative
                .partition_point(|&c| c <= t)
                .min(mesh.n_faces() - 1);
            let r = next().sqrt();
            let v = next();
            SurfacePoint::new(&mesh, FaceId(f as u32), [1.0 - r, r * (1.0 - v), r * v]).unwrap()
        })
        .collect();
    let options = Options {
        keep_windows: true,
        ..Options::default()
    };
    let field = GeodesicSolver::new(&mesh, &geom)
        .solve(&sites, &options)
        .unwrap();
    let d = gvd::compute(&mesh, &geom, &field, &gvd::Options::default()).unwrap();
    assert_eq!(
        d.stats.approximate_triangles, 0,
        "{name}: triangles labelled by centroid: {:?}",
        d.stats
    );
    assert!(
        d.branch_points.iter().all(|b| b.exact),
        "{name}: inexact branch points"
    );
    let edge = geom.mean_edge_length();
    let tol = 1e-5 * edge;
    let mut cands = Vec::new();
    let mut misplaced = Vec::new();
    for (i, p) in d.pieces.iter().enumerate() {
        let w = [[0.6, 0.2, 0.2], [0.2, 0.6, 0.2], [0.2, 0.2, 0.6]][i % 3];
        let bary: [f64; 3] = std::array::from_fn(|j| (0..3).map(|k| w[k] * p.bary[k][j]).sum());
        let q = SurfacePoint { face: p.face, bary };
        let best = field.query(&mesh, &geom, &q).unwrap().distance;
        field.candidates(&mesh, &geom, &q, &mut cands);
        let own = cands
            .iter()
            .find(|c| c.source == p.cell as usize)
            .map_or(f64::INFINITY, |c| c.distance);
        if own > best + tol {
            misplaced.push((i, p.face.0, (own - best) / edge));
        }
    }
    assert!(
        misplaced.is_empty(),
        "{name}: pieces nearer to another site (piece, face, excess in edges): {misplaced:?}"
    );
}

#[test]
fn dense_sites_on_the_dragon_are_solved_exactly_with_no_misplaced_pieces() {
    dense_sites_are_solved_exactly("dragon", 1500);
}

#[test]
fn dense_sites_on_the_small_kitten_are_solved_exactly_with_no_misplaced_pieces() {
    dense_sites_are_solved_exactly("kitten_small", 3000);
}
