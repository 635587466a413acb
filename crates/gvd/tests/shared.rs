//! The diagram on every shared closed mesh: cell areas sum to the mesh area, and points of
//! every cell's pieces are nearest to their own site (up to the chord tolerance of curved
//! bisectors). Needs `../shared` beside the checkout: prints SKIPPED without it, fails under
//! CI=true.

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

#[test]
fn cell_areas_sum_to_the_mesh_area_and_cells_are_right_on_every_shared_closed_mesh() {
    let Some(shared) = shared_dir() else { return };
    let names = [
        "bunny",
        "kitten",
        "kitten_small",
        "fertility",
        "eight",
        "eight_small",
        "spot",
        "rocker_arm",
        "dragon",
        "lion_reference",
        "horse",
        "turbineblade",
    ];
    for name in names {
        let soup = read_path(shared.join("meshes").join(format!("{name}.obj"))).unwrap();
        let (mesh, geom) = soup.to_mesh().unwrap();
        // 500 sites at deterministic pseudo-random face points.
        let mut state = 99u64;
        let mut next = || {
            state = state.wrapping_add(0x9e3779b97f4a7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let sites: Vec<SurfacePoint> = (0..500)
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
            .collect();
        let options = Options {
            keep_windows: true,
            ..Options::default()
        };
        let field = GeodesicSolver::new(&mesh, &geom)
            .solve(&sites, &options)
            .unwrap();
        // GVD_CHORD_TOL overrides the chord tolerance (for measuring its cost).
        let gopt = gvd::Options {
            chord_tolerance: std::env::var("GVD_CHORD_TOL")
                .ok()
                .and_then(|x| x.parse().ok())
                .unwrap_or(gvd::Options::default().chord_tolerance),
            ..gvd::Options::default()
        };
        let t = std::time::Instant::now();
        let d = gvd::compute(&mesh, &geom, &field, &gopt).unwrap();
        let secs = t.elapsed().as_secs_f64();
        let total: f64 = d.cells.iter().map(|c| c.area).sum();
        let area = geom.total_area();
        let rel = (total - area).abs() / area;
        assert!(
            rel < 1e-12,
            "{name}: cell areas sum to {total} vs {area} (rel {rel:e})"
        );
        let edge = geom.mean_edge_length();
        // Pieces follow the bisector polylines, whose chords are within `chord_tolerance`
        // (1e-6 edges) of the curves; a point that far off a bisector is nearer to its own
        // site than to the other by at most twice that (both distances are 1-Lipschitz).
        // The check allows 1e-5 edges and prints the worst.
        let tol = 1e-5 * edge;
        let mut worst: f64 = 0.0;
        let mut misplaced = 0usize;
        let mut cands = Vec::new();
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
            worst = worst.max((own - best) / edge);
            if own > best + tol {
                misplaced += 1;
            }
        }
        assert_eq!(
            misplaced, 0,
            "{name}: {misplaced} pieces nearer to another site than {tol:e} (worst {worst:e} edges)"
        );
        assert_eq!(
            d.stats.approximate_triangles, 0,
            "{name}: triangles labelled by centroid"
        );
        // The literal check: 100 points of each cell, uniform by area over its pieces, are
        // no farther from its site than from any other + 1e-12 mean edges. A point past
        // that lies in the sliver between a chord and its curve (within twice the chord
        // tolerance); anything more fails.
        let (slivers, sliver_worst, points) =
            random_point_check(name, &d, &field, &mesh, &geom, &gopt);
        let dual = d.dual();
        eprintln!(
            "{name}: 500 sites, diagram {secs:.3}s, area rel err {rel:.1e}, worst own-site excess {worst:.1e} edges, \
             {points} random points: {slivers} in chord slivers (worst {sliver_worst:.1e} edges), \
             stats {:?}, dual genus {:?} manifold {} problems {}",
            d.stats,
            dual.genus,
            dual.manifold,
            dual.problems.len()
        );
    }
}

/// Draws 100 points of every cell uniformly by area over its pieces (deterministic seed)
/// and checks each is nearest to its own site up to 1e-12 mean edges; a point beyond
/// that must lie within `2 · chord_tolerance` edges (the sliver between a bisector chord
/// and its curve). Returns the sliver points, their worst excess in edges, and the number
/// of points checked.
fn random_point_check(
    name: &str,
    d: &gvd::Diagram,
    field: &ich::DistanceField,
    mesh: &halfedge::Mesh,
    geom: &halfedge::IntrinsicGeometry,
    options: &gvd::Options,
) -> (usize, f64, usize) {
    let edge = geom.mean_edge_length();
    let mut state = 0x1234_5678u64;
    let mut next = || {
        state = state.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut slivers, mut sliver_worst, mut points) = (0usize, 0.0f64, 0usize);
    let mut cands = Vec::new();
    for (ci, cell) in d.cells.iter().enumerate() {
        if cell.pieces.is_empty() || !(cell.area > 0.0) {
            continue;
        }
        let mut cumulative = Vec::with_capacity(cell.pieces.len());
        let mut total = 0.0;
        for &pi in &cell.pieces {
            total += d.pieces[pi as usize].area;
            cumulative.push(total);
        }
        for _ in 0..100 {
            let t = next() * total;
            let k = cumulative
                .partition_point(|&c| c <= t)
                .min(cell.pieces.len() - 1);
            let p = &d.pieces[cell.pieces[k] as usize];
            let (r, v) = (next().sqrt(), next());
            let w = [1.0 - r, r * (1.0 - v), r * v];
            let bary: [f64; 3] = std::array::from_fn(|j| (0..3).map(|c| w[c] * p.bary[c][j]).sum());
            let q = SurfacePoint { face: p.face, bary };
            let best = field.query(mesh, geom, &q).unwrap().distance;
            field.candidates(mesh, geom, &q, &mut cands);
            let own = cands
                .iter()
                .find(|c| c.source == ci)
                .map_or(f64::INFINITY, |c| c.distance);
            points += 1;
            let excess = (own - best) / edge;
            if excess > 1e-12 {
                assert!(
                    excess <= 2.0 * options.chord_tolerance,
                    "{name}: a point of cell {ci} in face {} is {excess:e} edges nearer to \
                     another site (more than twice the chord tolerance)",
                    p.face.0
                );
                slivers += 1;
                sliver_worst = sliver_worst.max(excess);
            }
        }
    }
    (slivers, sliver_worst, points)
}
