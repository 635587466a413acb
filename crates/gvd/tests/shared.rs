//! The diagram on every shared closed mesh: cell areas sum to the mesh area, and points of
//! every cell's pieces are nearest to their own site (up to the chord tolerance of curved
//! bisectors). Needs `../shared` beside the checkout: prints SKIPPED without it, fails under
//! CI=true.

mod common;

use common::{kept_field, probe_pieces};
use halfedge::SurfacePoint;
use test_support::{Cumulative, SplitMix64, face_points_as_drawn, load, shared_dir};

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
        let (mesh, geom) = load(shared.join("meshes").join(format!("{name}.obj")));
        // 500 sites at deterministic pseudo-random face points (uniform by face).
        let sites = face_points_as_drawn(&mesh, 500, 99);
        let field = kept_field(&mesh, &geom, &sites);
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
        let probes = probe_pieces(&d, &field, &mesh, &geom);
        let worst = probes.iter().map(|p| p.excess).fold(0.0, f64::max);
        let misplaced = probes.iter().filter(|p| p.excess > 1e-5).count();
        let tol = 1e-5 * edge;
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
    let mut rng = SplitMix64::new(0x1234_5678);
    let (mut slivers, mut sliver_worst, mut points) = (0usize, 0.0f64, 0usize);
    let mut cands = Vec::new();
    for (ci, cell) in d.cells.iter().enumerate() {
        if cell.pieces.is_empty() || !(cell.area > 0.0) {
            continue;
        }
        let areas = Cumulative::new(cell.pieces.iter().map(|&pi| d.pieces[pi as usize].area));
        for _ in 0..100 {
            let p = &d.pieces[cell.pieces[areas.pick(&mut rng)] as usize];
            let w = rng.sqrt_trick_bary();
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
