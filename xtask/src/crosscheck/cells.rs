//! Voronoi cell areas: the cells of `gvd::compute` tile the mesh (their areas sum to the
//! mesh area), every piece is nearest to its own site, and on the icosphere the twelve
//! cells of the icosahedron's vertices are equal.

use super::{Inputs, Loaded, Row, guarded, uniform_sites};
use anyhow::Result;
use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint, VertexId};
use ich::{DistanceField, GeodesicSolver, Options};

/// Relative error of the sum of the cell areas (exact pieces: rounding only).
const TOL_SUM: f64 = 1e-12;
/// Own-site excess at a piece's interior point, in mean edges: pieces follow bisector
/// chords within `chord_tolerance` (1e-6 edges) of the curves, so a point may be nearer
/// to the neighbour by up to twice that; `gvd`'s shared test allows 1e-5.
const TOL_EXCESS: f64 = 1e-5;
/// Icosphere cells against a twelfth of the area, relative (the fixture's coordinates are
/// rounded to 12 decimals; `gvd`'s test allows 1e-9 of the whole area).
const TOL_ICOSPHERE: f64 = 1e-9;

const SITES: usize = 500;

pub fn rows(inputs: &Inputs) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    let fixtures = [
        "flat_grid",
        "cylinder",
        "torus",
        "double_torus",
        "genus3",
        "spring",
    ];
    for name in fixtures {
        rows.extend(guarded("cell areas", name, || {
            area_sum(name, &inputs.fixture(name)?)
        }));
    }
    if inputs.shared.is_some() {
        let shared: &[&str] = if inputs.quick {
            &["bunny", "kitten"]
        } else {
            &[
                "bunny",
                "kitten",
                "kitten_small",
                "fertility",
                "eight",
                "spot",
                "rocker_arm",
                "dragon",
                "lion_reference",
                "face_open",
            ]
        };
        for name in shared {
            rows.extend(guarded("cell areas", name, || {
                area_sum(name, &inputs.shared_mesh(name)?)
            }));
        }
    }
    rows.extend(guarded("icosphere cells", "icosphere", || {
        icosphere(inputs)
    }));
    Ok(rows)
}

fn kept_field(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    sites: &[SurfacePoint],
) -> Result<DistanceField> {
    let options = Options {
        keep_windows: true,
        ..Options::default()
    };
    Ok(GeodesicSolver::new(mesh, geometry).solve(sites, &options)?)
}

/// 500 sites uniform by area: the sum of the cell areas against the mesh area, and the
/// own site's excess over the nearest distance at one interior point of every piece.
fn area_sum(name: &str, m: &Loaded) -> Result<Vec<Row>> {
    let (mesh, geometry) = (&m.mesh, &m.geometry);
    let sites = uniform_sites(mesh, geometry, SITES, 99);
    let field = kept_field(mesh, geometry, &sites)?;
    let d = gvd::compute(mesh, geometry, &field, &gvd::Options::default())?;
    let total: f64 = d.cells.iter().map(|c| c.area).sum();
    let area = geometry.total_area();
    let edge = geometry.mean_edge_length();
    let mut cands = Vec::new();
    let mut excess = 0.0f64;
    for (i, p) in d.pieces.iter().enumerate() {
        let w = [[0.6, 0.2, 0.2], [0.2, 0.6, 0.2], [0.2, 0.2, 0.6]][i % 3];
        let bary: [f64; 3] = std::array::from_fn(|j| (0..3).map(|k| w[k] * p.bary[k][j]).sum());
        let q = SurfacePoint { face: p.face, bary };
        let best = field
            .query(mesh, geometry, &q)
            .map_or(f64::NAN, |b| b.distance);
        field.candidates(mesh, geometry, &q, &mut cands);
        let own = cands
            .iter()
            .find(|c| c.source == p.cell as usize)
            .map_or(f64::INFINITY, |c| c.distance);
        let e = (own - best) / edge;
        excess = if e.is_nan() {
            f64::INFINITY
        } else {
            excess.max(e)
        };
    }
    let approx = d.stats.approximate_triangles;
    let note = if approx > 0 {
        format!(", {approx} triangles labelled by centroid")
    } else {
        String::new()
    };
    Ok(vec![
        Row::new(
            "cell areas sum vs mesh area",
            name,
            format!("{SITES} cells{note}"),
            (total - area).abs() / area,
            TOL_SUM,
        ),
        Row::new(
            "own site nearest in every piece (excess, edges)",
            name,
            format!("{} pieces", d.pieces.len()),
            excess,
            TOL_EXCESS,
        ),
    ])
}

/// The icosahedron's vertices as sites: twelve equal cells.
fn icosphere(inputs: &Inputs) -> Result<Vec<Row>> {
    let m = inputs.fixture("icosphere")?;
    let sites: Vec<SurfacePoint> = (0..12)
        .map(|v| SurfacePoint::at_vertex(&m.mesh, VertexId(v)))
        .collect::<Option<_>>()
        .ok_or_else(|| anyhow::anyhow!("icosphere vertex 0..11 missing"))?;
    let field = kept_field(&m.mesh, &m.geometry, &sites)?;
    let d = gvd::compute(&m.mesh, &m.geometry, &field, &gvd::Options::default())?;
    let want = m.geometry.total_area() / 12.0;
    let worst = d
        .cells
        .iter()
        .map(|c| (c.area - want).abs() / want)
        .fold(0.0, f64::max);
    Ok(vec![Row::new(
        "cell areas vs area/12 (icosahedron sites)",
        "icosphere",
        format!("{} cells", d.cells.len()),
        worst,
        TOL_ICOSPHERE,
    )])
}
