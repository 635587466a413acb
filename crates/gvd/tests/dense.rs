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

mod common;

use common::{kept_field, probe_pieces};
use test_support::{load, shared_dir, uniform_by_area};

/// The diagram of `n` sites uniform by area on the shared mesh `name`, checked: no
/// triangle labelled by centroid, every branch point exact, no misplaced piece.
fn dense_sites_are_solved_exactly(name: &str, n: usize) {
    let Some(shared) = shared_dir() else { return };
    let (mesh, geom) = load(shared.join("meshes").join(format!("{name}.obj")));
    // Sites uniform by area from the seed the diagnostic uses (tests/diagnose.rs).
    let sites = uniform_by_area(&mesh, &geom, n, 0x5eed);
    let field = kept_field(&mesh, &geom, &sites);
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
    let misplaced: Vec<(usize, u32, f64)> = probe_pieces(&d, &field, &mesh, &geom)
        .into_iter()
        .filter(|p| p.excess > 1e-5)
        .map(|p| (p.piece, d.pieces[p.piece].face.0, p.excess))
        .collect();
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
