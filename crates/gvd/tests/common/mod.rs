//! Helpers shared by the `gvd` integration tests (the folder of `../shared` and the site
//! generators come from `test-support`): the field with kept windows, and the probe that
//! finds pieces nearer to another site.
#![allow(dead_code)] // each test file uses some of them

use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint};
use ich::{DistanceField, GeodesicSolver, Options};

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
