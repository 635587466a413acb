//! Geodesic distances against `../shared/reference/geodesic` (independent exact codes) and
//! against analytic answers on the fixtures and the two shared flat cases.
//!
//! Errors are relative: `|d − want| / max(want, mean edge length)`, as in `ich`'s tests.

use super::{Inputs, Loaded, Row, guarded, load, splitmix};
use anyhow::{Context, Result};
use glam::DVec3;
use halfedge::{FaceId, HalfedgeId, Mesh, SurfacePoint, VertexId};
use ich::{GeodesicSolver, Options};
use rayon::prelude::*;
use serde_json::Value;

/// Entries an independent exact code confirmed (VTP or Xin's ICH agree with MMP).
const TOL_CONFIRMED: f64 = 1e-9;
/// Entries only MMP produced.
const TOL_PRIMARY_ONLY: f64 = 1e-7;
/// Flat and cylindrical analytic cases (exact up to rounding).
const TOL_ANALYTIC: f64 = 1e-12;
/// The cone: the fixture's coordinates are rounded to 12 decimals, so its panels are off
/// the ideal cone's by ~2e-12 absolute (as `ich`'s analytic test allows).
const TOL_CONE: f64 = 1e-10;

/// Spread of the icosphere's symmetric distances: its coordinates, like the cone's, are
/// rounded to 12 decimals, so the classes agree to ~1e-12, not to rounding.
const TOL_SYMMETRY: f64 = 1e-10;

/// The quick subset of the reference meshes.
const QUICK: [&str; 3] = ["bunny", "kitten", "fertility"];

pub fn rows(inputs: &Inputs) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    if let Some(shared) = &inputs.shared {
        let dir = shared.join("reference/geodesic");
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .with_context(|| format!("reading {}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "json"))
            .collect();
        files.sort();
        for path in files {
            let stem = path.file_stem().unwrap_or_default().to_string_lossy();
            if inputs.quick && !QUICK.contains(&stem.as_ref()) {
                continue;
            }
            rows.extend(guarded("geodesic vs reference", &stem, || {
                reference(shared, &path)
            }));
        }
        for name in ["flat_square_jittered", "l_shape"] {
            rows.extend(guarded("geodesic vs analytic", name, || {
                shared_analytic(&shared.join("reference/geodesic/analytic"), name)
            }));
        }
    }
    for name in ["flat_grid", "flat_grid_jittered"] {
        rows.extend(guarded("geodesic vs analytic (Euclidean)", name, || {
            flat(inputs, name)
        }));
    }
    rows.extend(guarded(
        "geodesic vs analytic (unrolled)",
        "cylinder",
        || cylinder(inputs),
    ));
    rows.extend(guarded("geodesic vs analytic (unrolled)", "cone", || {
        cone(inputs)
    }));
    rows.extend(guarded(
        "geodesic icosahedral symmetry",
        "icosphere",
        || icosphere(inputs),
    ));
    Ok(rows)
}

fn read_json(path: &std::path::Path) -> Result<Value> {
    // Python's json writes `Infinity`/`NaN` (in diagnostics fields only).
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading {}", path.display()))?
        .replace(": Infinity", ": null")
        .replace(": NaN", ": null");
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

fn agreeing(v: &Value) -> bool {
    match v {
        Value::Array(a) => !a.is_empty(),
        Value::Number(n) => n.as_u64().unwrap_or(0) > 0,
        _ => false,
    }
}

fn vertex(mesh: &Mesh, v: u64) -> Result<SurfacePoint> {
    SurfacePoint::at_vertex(mesh, VertexId(v as u32))
        .with_context(|| format!("vertex {v} is isolated or out of range"))
}

fn u64s(v: &Value) -> Result<Vec<u64>> {
    v.as_array()
        .context("expected an array")?
        .iter()
        .map(|x| x.as_u64().context("expected an index"))
        .collect()
}

fn f64s(v: &Value) -> Result<Vec<f64>> {
    v.as_array()
        .context("expected an array")?
        .iter()
        .map(|x| x.as_f64().context("expected a number"))
        .collect()
}

fn bary(v: &Value) -> Result<[f64; 3]> {
    let b = f64s(v)?;
    anyhow::ensure!(b.len() == 3, "barycentrics need 3 numbers");
    Ok([b[0], b[1], b[2]])
}

/// One reference problem: which sources, and which answers to compare.
enum Task {
    /// Vertex sources; compare vertex distances at `targets`.
    Vertices {
        sources: Vec<u64>,
        want: Vec<f64>,
        confirmed: bool,
    },
    /// Face-point source; compare a point query at `dst`.
    Pair {
        src: SurfacePoint,
        dst: SurfacePoint,
        want: f64,
        confirmed: bool,
    },
}

/// One mesh of the reference: single sources, nearest of ten sources, point pairs.
fn reference(shared: &std::path::Path, path: &std::path::Path) -> Result<Vec<Row>> {
    let r = read_json(path)?;
    let name = r["mesh"].as_str().unwrap_or("?").to_string();
    if r["single_source"].is_null() {
        // suzanne_messy: every exact code crashed there, so there is nothing to compare.
        eprintln!("  {name}: no exact reference (skipped)");
        return Ok(Vec::new());
    }
    let file = r["file"].as_str().context("no `file`")?;
    let Loaded { mesh, geometry, .. } = load(&shared.join("meshes").join(file))?;
    let edge = geometry.mean_edge_length();
    let targets = u64s(&r["targets"])?;
    let mut tasks = Vec::new();
    for ss in r["single_source"].as_array().context("single_source")? {
        tasks.push(Task::Vertices {
            sources: vec![ss["source"].as_u64().context("source")?],
            want: f64s(&ss["dist"])?,
            confirmed: agreeing(&ss["independent_codes_agreeing"]),
        });
    }
    let ms = &r["multi_source_nearest"];
    tasks.push(Task::Vertices {
        sources: u64s(&ms["sources"])?,
        want: f64s(&ms["dist"])?,
        confirmed: agreeing(&ms["independent_codes_agreeing"]),
    });
    for pp in r["point_to_point"].as_array().context("point_to_point")? {
        let face = |k: &str| -> Result<FaceId> {
            Ok(FaceId(pp[k].as_u64().context("face index")? as u32))
        };
        tasks.push(Task::Pair {
            src: SurfacePoint::new(&mesh, face("src_face")?, bary(&pp["src_bary"])?)?,
            dst: SurfacePoint::new(&mesh, face("dst_face")?, bary(&pp["dst_bary"])?)?,
            want: pp["dist"].as_f64().context("dist")?,
            confirmed: agreeing(&pp["independent_codes_agreeing"]),
        });
    }
    // Independent solves in parallel, one solver each. (got, want, confirmed)
    let results: Vec<Result<Vec<(f64, f64, bool)>>> = tasks
        .par_iter()
        .map(|task| {
            let mut solver = GeodesicSolver::new(&mesh, &geometry);
            match task {
                Task::Vertices {
                    sources,
                    want,
                    confirmed,
                } => {
                    let s: Vec<SurfacePoint> = sources
                        .iter()
                        .map(|&v| vertex(&mesh, v))
                        .collect::<Result<_>>()?;
                    let field = solver.solve(&s, &Options::default())?;
                    anyhow::ensure!(want.len() == targets.len(), "dist and targets differ");
                    Ok(targets
                        .iter()
                        .zip(want)
                        .map(|(&t, &w)| (field.distance(VertexId(t as u32)), w, *confirmed))
                        .collect())
                }
                Task::Pair {
                    src,
                    dst,
                    want,
                    confirmed,
                } => {
                    let options = Options {
                        keep_windows: true,
                        target_faces: vec![dst.face],
                        ..Options::default()
                    };
                    let field = solver.solve(&[*src], &options)?;
                    let q = field
                        .query(&mesh, &geometry, dst)
                        .context("point query found no path")?;
                    Ok(vec![(q.distance, *want, *confirmed)])
                }
            }
        })
        .collect();
    let (mut worst, mut n) = ([0.0f64; 2], [0usize; 2]);
    for res in results {
        for (d, want, confirmed) in res? {
            let k = usize::from(!confirmed);
            let e = (d - want).abs() / want.max(edge);
            // NaN (a missing answer) is worse than anything.
            worst[k] = if e.is_nan() {
                f64::INFINITY
            } else {
                worst[k].max(e)
            };
            n[k] += 1;
        }
    }
    let mut rows = vec![Row::new(
        "geodesic vs reference (cross-checked)",
        &name,
        format!("{} distances", n[0]),
        worst[0],
        TOL_CONFIRMED,
    )];
    if n[1] > 0 {
        rows.push(Row::new(
            "geodesic vs reference (MMP only)",
            &name,
            format!("{} distances", n[1]),
            worst[1],
            TOL_PRIMARY_ONLY,
        ));
    }
    Ok(rows)
}

/// `analytic/NAME`: Euclidean distances (jittered square) and around the reflex corner
/// (L-shape) at every vertex.
fn shared_analytic(dir: &std::path::Path, name: &str) -> Result<Vec<Row>> {
    let r = read_json(&dir.join(format!("{name}.json")))?;
    let Loaded { mesh, geometry, .. } = load(&dir.join(format!("{name}.obj")))?;
    let edge = geometry.mean_edge_length();
    let mut solver = GeodesicSolver::new(&mesh, &geometry);
    let (mut worst, mut n) = (0.0f64, 0);
    for s in r["sources"].as_array().context("sources")? {
        let src = vertex(&mesh, s["source"].as_u64().context("source")?)?;
        let field = solver.solve(&[src], &Options::default())?;
        for (v, want) in f64s(&s["analytic_all_vertices"])?.into_iter().enumerate() {
            let d = field.distance(VertexId(v as u32));
            worst = worst.max(rel(d, want, edge));
            n += 1;
        }
    }
    Ok(vec![Row::new(
        "geodesic vs analytic",
        name,
        format!("{n} distances"),
        worst,
        TOL_ANALYTIC,
    )])
}

/// `|d − want| / max(want, edge)`, infinite for NaN.
fn rel(d: f64, want: f64, edge: f64) -> f64 {
    let e = (d - want).abs() / want.max(edge);
    if e.is_nan() { f64::INFINITY } else { e }
}

/// A uniform point of a uniformly random face.
fn random_point(mesh: &Mesh, next: &mut impl FnMut() -> f64) -> SurfacePoint {
    let f = ((next() * mesh.n_faces() as f64) as usize).min(mesh.n_faces() - 1);
    let (a, b) = (next(), next());
    let (a, b) = if a + b > 1.0 {
        (1.0 - a, 1.0 - b)
    } else {
        (a, b)
    };
    SurfacePoint {
        face: FaceId(f as u32),
        bary: [1.0 - a - b, a, b],
    }
}

/// The flat grids: vertex, boundary-vertex, edge-point and face-point sources; distances at
/// every vertex and point queries at 200 random points each, against the Euclidean ones.
fn flat(inputs: &Inputs, name: &str) -> Result<Vec<Row>> {
    let Loaded {
        positions,
        mesh,
        geometry,
    } = inputs.fixture(name)?;
    let edge = geometry.mean_edge_length();
    let mut next = splitmix(7);
    let sources = [
        vertex(&mesh, 0)?,
        vertex(&mesh, 144)?,
        vertex(&mesh, 8)?, // on the boundary
        SurfacePoint::on_edge(HalfedgeId(301), 0.37),
        random_point(&mesh, &mut next),
    ];
    let keep = Options {
        keep_windows: true,
        ..Options::default()
    };
    let mut solver = GeodesicSolver::new(&mesh, &geometry);
    let (mut worst, mut n) = (0.0f64, 0);
    for s in &sources {
        let field = solver.solve(&[*s], &keep)?;
        let sp = s.position(&mesh, &positions);
        for v in mesh.vertices() {
            worst = worst.max(rel(
                field.distance(v),
                positions[v.idx()].distance(sp),
                edge,
            ));
            n += 1;
        }
        for _ in 0..200 {
            let p = random_point(&mesh, &mut next);
            let d = field
                .query(&mesh, &geometry, &p)
                .map_or(f64::NAN, |q| q.distance);
            worst = worst.max(rel(d, p.position(&mesh, &positions).distance(sp), edge));
            n += 1;
        }
    }
    Ok(vec![Row::new(
        "geodesic vs analytic (Euclidean)",
        name,
        format!("{n} distances"),
        worst,
        TOL_ANALYTIC,
    )])
}

/// The open cylinder: vertex j·32+k at angle 2πk/32, height 2j/16; distances on the
/// unrolled strip (three copies of the 32-gon's perimeter).
fn cylinder(inputs: &Inputs) -> Result<Vec<Row>> {
    let Loaded {
        positions,
        mesh,
        geometry,
    } = inputs.fixture("cylinder")?;
    let edge = geometry.mean_edge_length();
    let chord = positions[0].distance(positions[1]);
    let mut solver = GeodesicSolver::new(&mesh, &geometry);
    let (mut worst, mut n) = (0.0f64, 0);
    for src in [0u32, 7 * 32 + 5, 16 * 32 + 31] {
        let field = solver.solve(&[vertex(&mesh, src as u64)?], &Options::default())?;
        let (k0, z0) = ((src % 32) as f64, positions[src as usize].z);
        for v in mesh.vertices() {
            let (k, z) = ((v.0 % 32) as f64, positions[v.idx()].z);
            let want = [-32.0, 0.0, 32.0]
                .iter()
                .map(|w| (chord * (k - k0 + w)).hypot(z - z0))
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(rel(field.distance(v), want, edge));
            n += 1;
        }
    }
    Ok(vec![Row::new(
        "geodesic vs analytic (unrolled)",
        "cylinder",
        format!("{n} distances"),
        worst,
        TOL_ANALYTIC,
    )])
}

/// The open cone: vertex j·32+k on generator k at its distance from the apex; the cone
/// unrolls to a sector where generator k lies at the summed apex angles before it.
fn cone(inputs: &Inputs) -> Result<Vec<Row>> {
    let Loaded {
        positions,
        mesh,
        geometry,
    } = inputs.fixture("cone")?;
    let edge = geometry.mean_edge_length();
    let apex = VertexId(mesh.n_vertices() as u32 - 1);
    let total = geometry.angle_sum(apex);
    let r = |v: VertexId| positions[v.idx()].distance(positions[apex.idx()]);
    let mut generator = [0.0f64; 32];
    let mut acc = 0.0;
    for h in mesh.outgoing(apex) {
        generator[(mesh.tip(h).0 % 32) as usize] = acc;
        acc += geometry.corner_angle(h);
    }
    let phi = |v: VertexId| generator[(v.0 % 32) as usize];
    let mut solver = GeodesicSolver::new(&mesh, &geometry);
    let (mut worst, mut n) = (0.0f64, 0);
    for s in [apex, VertexId(8 * 32 + 3), VertexId(3 * 32 + 20)] {
        let field = solver.solve(&[vertex(&mesh, s.0 as u64)?], &Options::default())?;
        for v in mesh.vertices() {
            let want = if s == apex {
                r(v)
            } else if v == apex {
                r(s)
            } else {
                let dphi = (phi(v) - phi(s)).abs();
                let dphi = dphi.min(total - dphi);
                if dphi >= std::f64::consts::PI {
                    r(v) + r(s)
                } else {
                    (r(v) * r(v) + r(s) * r(s) - 2.0 * r(v) * r(s) * dphi.cos())
                        .max(0.0)
                        .sqrt()
                }
            };
            worst = worst.max(rel(field.distance(v), want, edge));
            n += 1;
        }
    }
    Ok(vec![Row::new(
        "geodesic vs analytic (unrolled)",
        "cone",
        format!("{n} distances"),
        worst,
        TOL_CONE,
    )])
}

/// The icosphere has no closed-form polyhedral distance, but its twelve icosahedron
/// vertices (0..11) are equivalent under the icosahedral group: the 30 icosahedron-edge
/// pairs are at one distance, the 6 antipodal pairs at another, the 30 remaining pairs at
/// a third. Worst spread within each class (relative to its mean), and every distance from
/// those twelve at least the chord (a lower bound).
fn icosphere(inputs: &Inputs) -> Result<Vec<Row>> {
    let Loaded {
        positions,
        mesh,
        geometry,
    } = inputs.fixture("icosphere")?;
    let twelve: Vec<DVec3> = positions[..12].to_vec();
    let chord_edge = (0..12)
        .flat_map(|i| (0..12).map(move |j| (i, j)))
        .filter(|(i, j)| i != j)
        .map(|(i, j)| twelve[i].distance(twelve[j]))
        .fold(f64::INFINITY, f64::min);
    let fields: Vec<Vec<f64>> = (0..12u32)
        .into_par_iter()
        .map(|s| -> Result<Vec<f64>> {
            let field = GeodesicSolver::new(&mesh, &geometry)
                .solve(&[vertex(&mesh, s as u64)?], &Options::default())?;
            Ok(field.distances().to_vec())
        })
        .collect::<Result<_>>()?;
    // Class of pair (i, j): by chord length, edge / antipodal / other.
    let mut classes: [Vec<f64>; 3] = Default::default();
    let mut below_chord = 0.0f64;
    for (i, d) in fields.iter().enumerate() {
        for j in (i + 1)..12 {
            let c = twelve[i].distance(twelve[j]);
            let k = if c < 1.01 * chord_edge {
                0
            } else if c > 1.99 {
                1
            } else {
                2
            };
            classes[k].push(d[j]);
        }
        for (v, p) in positions.iter().enumerate() {
            below_chord =
                below_chord.max((twelve[i].distance(*p) - d[v]) / geometry.mean_edge_length());
        }
    }
    let mut spread = 0.0f64;
    let counts: Vec<usize> = classes.iter().map(Vec::len).collect();
    anyhow::ensure!(
        counts == [30, 6, 30],
        "icosahedron vertex pairs fall into classes {counts:?}, not [30, 6, 30]"
    );
    for c in &classes {
        let mean = c.iter().sum::<f64>() / c.len() as f64;
        let (lo, hi) = c
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        spread = spread.max((hi - lo) / mean);
    }
    Ok(vec![
        Row::new(
            "geodesic icosahedral symmetry (spread)",
            "icosphere",
            "66 vertex pairs in 3 classes",
            spread,
            TOL_SYMMETRY,
        ),
        Row::new(
            "geodesic ≥ chord (excess, mean edges)",
            "icosphere",
            format!("{} distances", 12 * positions.len()),
            below_chord.max(0.0),
            TOL_ANALYTIC,
        ),
    ])
}
