//! `icvt geodesic`: exact geodesic distances from surface points.

use crate::input::{load_valid, parse_point};
use anyhow::Context;
use clap::Args;
use halfedge::io::{Attributes, Values, write_atomic, write_path};
use halfedge::{SurfacePoint, VertexId};
use ich::{DistanceField, GeodesicSolver, Options, PointQuery};
use serde_json::json;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `icvt geodesic`.
#[derive(Args, Debug)]
pub struct GeodesicArgs {
    /// Mesh file.
    pub mesh: PathBuf,
    /// A source point (repeatable): `v:INDEX` or `f:FACE:B0,B1,B2` (0-based, file order).
    #[arg(long = "source", required = true)]
    pub sources: Vec<String>,
    /// Ask for the distance at a surface point (repeatable), same syntax as --source.
    #[arg(long = "at")]
    pub at: Vec<String>,
    /// Write per-vertex distances: CSV `vertex,distance,source`, or a PLY with `distance`
    /// and `source` vertex properties when the name ends in `.ply`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Draw a picture of the distances (PNG): a colour map (viridis, 0 at the nearest
    /// source to the largest distance) with iso-lines, the sources as black dots.
    #[arg(long, value_name = "FILE.png")]
    pub preview: Option<PathBuf>,
    /// Number of iso-lines in --preview, evenly spaced between 0 and the largest distance
    /// (0 for none).
    #[arg(long, default_value_t = 10)]
    pub iso: usize,
    /// Camera and size of --preview.
    #[command(flatten)]
    pub view: crate::render::ViewArgs,
    /// Split the run into this many parts propagated in parallel (0: automatic, two parts
    /// from 8 sources on; 1: one run). Exact either way; the result depends on this number,
    /// not on the number of threads.
    #[arg(long, default_value_t = 0)]
    pub parts: usize,
    /// Print a JSON summary (vertices, max_distance, time_s, at) on stdout.
    #[arg(long)]
    pub json: bool,
    /// Repair the mesh first (see `icvt info --repair`); indices then refer to the
    /// repaired mesh.
    #[arg(long)]
    pub repair: bool,
    /// Wall-time limit in seconds, counted from the start of the command: a propagation
    /// still running then is given up, with an error (exit code 1) and nothing written.
    #[arg(long = "max-time", value_name = "SECONDS")]
    pub max_time: Option<f64>,
}

/// Runs `icvt geodesic`: options checked, mesh and points loaded, distances propagated,
/// the files written, then the report and the exit code.
pub fn run(args: &GeodesicArgs) -> anyhow::Result<ExitCode> {
    let deadline = crate::input::deadline(args.max_time, std::time::Instant::now())?;
    let view = check_options(args)?;
    let (soup, mesh, geometry, unit) = load_valid(&args.mesh, args.repair)?.into_parts();
    let sources = parse_points(&mesh, &args.sources)?;
    let at = parse_points(&mesh, &args.at)?;
    let solved = solve(args, &mesh, &geometry, unit, &sources, &at, deadline)
        .map_err(|e| crate::input::explain_max_time(e, args.max_time, "the propagation"))?;
    let distances = &solved.distances;
    if let Some(out) = &args.out {
        write_distances(out, &soup, &mesh, &solved)?;
    }
    if let Some(p) = &args.preview {
        write_preview(p, &view, &soup, &mesh, &sources, distances, args.iso)?;
    }
    // Vertices no source reaches (none in their component).
    let unreached = distances.iter().filter(|d| !d.is_finite()).count();
    let max_distance = distances
        .iter()
        .copied()
        .filter(|d| d.is_finite())
        .fold(0.0, f64::max);
    if args.json {
        let report = report_json(&mesh, &solved, sources.len(), max_distance, unreached);
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_text(args, &mesh, &solved, sources.len(), max_distance);
    }
    // Unreached vertices or points (no source in their component): the outputs are written
    // and right, but not complete.
    let answers = &solved.answers;
    let unanswered = answers.iter().filter(|a| a.is_none()).count();
    if unreached > 0 || unanswered > 0 {
        eprintln!(
            "warning: {unreached} of {} vertices and {unanswered} of {} asked points are unreached (no source in their component): distance inf, source -1; exit code 3",
            distances.len(),
            answers.len()
        );
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}

/// Checks the view, `--preview`'s name, `--parts` and `--iso` before any work; returns the
/// view.
fn check_options(args: &GeodesicArgs) -> anyhow::Result<crate::render::RenderOptions> {
    let view = args.view.options()?;
    if let Some(p) = &args.preview {
        crate::render::check_png(p, "--preview")?;
    }
    anyhow::ensure!(
        args.parts <= ich::MAX_PARTS,
        "--parts {}: at most {} parts",
        args.parts,
        ich::MAX_PARTS
    );
    anyhow::ensure!(
        args.iso <= 1000,
        "--iso {}: at most 1000 iso-lines",
        args.iso
    );
    Ok(view)
}

/// The surface points of `specs` (`--source` or `--at`), in order.
fn parse_points(mesh: &halfedge::Mesh, specs: &[String]) -> anyhow::Result<Vec<SurfacePoint>> {
    specs
        .iter()
        .map(|s| parse_point(mesh, s))
        .collect::<anyhow::Result<Vec<_>>>()
}

/// The propagation's results, in the file's units.
struct Solved {
    field: DistanceField,
    /// The answer at each `--at` point.
    answers: Vec<Option<PointQuery>>,
    /// Per vertex (`unit` is 1 but for extreme scales).
    distances: Vec<f64>,
    /// Wall time of the propagation and the queries, in seconds.
    time_s: f64,
}

/// Propagates from `sources` (windows kept when there are points `at` to answer) and
/// answers at those points.
fn solve(
    args: &GeodesicArgs,
    mesh: &halfedge::Mesh,
    geometry: &halfedge::IntrinsicGeometry,
    unit: f64,
    sources: &[SurfacePoint],
    at: &[SurfacePoint],
    deadline: Option<std::time::Instant>,
) -> anyhow::Result<Solved> {
    let start = std::time::Instant::now();
    let mut solver = GeodesicSolver::new(mesh, geometry);
    let options = Options {
        keep_windows: !at.is_empty(),
        parts: args.parts,
        deadline,
        ..Options::default()
    };
    let field = solver.solve(sources, &options)?;
    let answers: Vec<_> = at
        .iter()
        .map(|p| {
            field.query(mesh, geometry, p).map(|mut q| {
                q.distance *= unit;
                q
            })
        })
        .collect();
    // Distances in the file's units (`unit` is 1 but for extreme scales).
    let distances: Vec<f64> = field.distances().iter().map(|d| d * unit).collect();
    let time_s = start.elapsed().as_secs_f64();
    Ok(Solved {
        field,
        answers,
        distances,
        time_s,
    })
}

/// `--out`: per-vertex distances and nearest sources, as PLY properties or CSV.
fn write_distances(
    out: &Path,
    soup: &halfedge::TriangleSoup,
    mesh: &halfedge::Mesh,
    solved: &Solved,
) -> anyhow::Result<()> {
    let (field, distances) = (&solved.field, &solved.distances);
    let source_of = |v: VertexId| field.nearest_source(v).map_or(-1, |s| s as i64);
    let is_ply = out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ply"));
    if is_ply {
        let attributes = Attributes {
            vertex_values: vec![
                ("distance".into(), Values::F64(distances.clone())),
                (
                    "source".into(),
                    Values::I32(mesh.vertices().map(|v| source_of(v) as i32).collect()),
                ),
            ],
            ..Attributes::default()
        };
        write_path(out, &soup.positions(), mesh.triangles(), &attributes)?;
    } else {
        write_atomic(out, |w: &mut dyn Write| {
            writeln!(w, "vertex,distance,source")?;
            for v in mesh.vertices() {
                let d = distances[v.idx()];
                if d.is_finite() {
                    writeln!(w, "{},{},{}", v.0, d, source_of(v))?;
                } else {
                    writeln!(w, "{},inf,-1", v.0)?;
                }
            }
            Ok(())
        })
        .with_context(|| format!("writing {}", out.display()))?;
    }
    Ok(())
}

/// `--preview`: the distances as a colour map with `iso` iso-lines, the sources as dots.
fn write_preview(
    path: &Path,
    view: &crate::render::RenderOptions,
    soup: &halfedge::TriangleSoup,
    mesh: &halfedge::Mesh,
    sources: &[SurfacePoint],
    distances: &[f64],
    iso: usize,
) -> anyhow::Result<()> {
    let positions = soup.positions();
    let mut scene = crate::render::scalar_scene(&positions, mesh.triangles(), distances);
    scene.scalar_range = Some((
        0.0,
        distances
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .fold(0.0, f64::max),
    ));
    scene.add_iso_lines(iso, 0.9);
    for s in sources {
        let [a, b, c] = mesh.face_vertices(s.face).map(|v| positions[v.idx()]);
        scene.markers.push(crate::render::Marker {
            p: s.position(mesh, &positions),
            normal: crate::render::face_normal(&[a, b, c]),
            color: [0, 0, 0],
            radius: 3.5,
        });
    }
    crate::render::preview(path, &scene, view)
}

/// The summary of `--json`.
fn report_json(
    mesh: &halfedge::Mesh,
    solved: &Solved,
    n_sources: usize,
    max_distance: f64,
    unreached: usize,
) -> serde_json::Value {
    let at_json: Vec<_> = solved
        .answers
        .iter()
        .map(|a| match a {
            Some(q) => json!({"distance": q.distance, "source": q.source}),
            None => json!({"distance": null, "source": -1}),
        })
        .collect();
    json!({
        "vertices": mesh.n_vertices(),
        "sources": n_sources,
        "max_distance": max_distance,
        "unreached_vertices": unreached,
        "time_s": solved.time_s,
        "windows": solved.field.stats.windows_created,
        "at": at_json,
    })
}

/// The text summary on stdout: the run, then the answer at each `--at` point.
fn print_text(
    args: &GeodesicArgs,
    mesh: &halfedge::Mesh,
    solved: &Solved,
    n_sources: usize,
    max_distance: f64,
) {
    outln!(
        "{} vertices, {} sources, max distance {}, {:.3} s",
        mesh.n_vertices(),
        n_sources,
        readable(max_distance),
        solved.time_s
    );
    for (spec, a) in args.at.iter().zip(&solved.answers) {
        match a {
            Some(q) => outln!(
                "at {spec}: distance {} (source {})",
                readable(q.distance),
                q.source
            ),
            None => outln!("at {spec}: unreached"),
        }
    }
}

/// A number as Rust prints it (shortest round-trip), in scientific notation outside
/// 1e-4 ≤ |x| < 1e9 so that extreme scales stay readable.
fn readable(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}
