//! `icvt remesh`: intrinsic CVT of the surface and its dual triangulation, the remeshing a
//! user runs.

use crate::input::load_valid;
use crate::sites::{SitesArg, parse_sites_file};
use anyhow::Context;
use clap::{Args, ValueEnum};
use cvt_opt::{Iteration, Method, Options, Outcome, Remesher};
use halfedge::io::{Attributes, write_atomic, write_path};
use halfedge::{IntrinsicGeometry, Mesh};
use serde_json::{Value, json};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

mod checkpoint;
mod report;
use report::{OutputDual, print_summary, report_json};

/// How initial sites are placed when `--sites` is a count.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Init {
    /// Uniform random by area (seeded).
    Random,
    /// Farthest-point sampling by exact geodesic distance, from one seeded random point.
    Fps,
}

/// What happens to the input's boundary loops.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BoundaryArg {
    /// Kept as curves of the output: sites placed on each loop (its corners among them)
    /// stay there, and the output's boundary vertices lie on the input's boundary.
    Keep,
    /// Ignored: every site moves freely (the output's boundary runs inside the input's).
    Free,
}

/// `--creases ANGLE|off`: the dihedral angle in degrees above which an edge is a crease
/// edge, or none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CreaseAngle(pub Option<f64>);

/// Parses `--creases`: `off`, or an angle in degrees strictly between 0 and 180.
pub fn parse_crease_angle(s: &str) -> Result<CreaseAngle, String> {
    if s.eq_ignore_ascii_case("off") {
        return Ok(CreaseAngle(None));
    }
    let a: f64 = s
        .parse()
        .map_err(|_| format!("`{s}`: give a dihedral angle in degrees, or `off`"))?;
    if !(a > 0.0 && a < 180.0) {
        return Err(format!(
            "`{s}`: the angle must be strictly between 0 and 180 degrees"
        ));
    }
    Ok(CreaseAngle(Some(a)))
}

/// Which optimiser runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Lloyd iteration (paper Algorithm 1).
    Lloyd,
    /// Riemannian L-BFGS (paper Algorithm 3).
    Lbfgs,
    /// Both from the same start; both are reported, the output comes from L-BFGS.
    Both,
    /// The paper's route through L-BFGS-B (the `lbfgsb` crate): fixed base points, tangent
    /// offsets optimised, restarted when offsets pass half a cell. Needs icvt built with
    /// `--features lbfgsb` (which needs libclang).
    #[value(name = "lbfgsb")]
    LbfgsB,
}

/// Lloyd's centre.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CenterArg {
    /// Tangent-plane centre of mass over the exact cell pieces (default: exact Lloyd step,
    /// no extra propagation).
    Area,
    /// The paper's polygon centre: Karcher mean of the cell corners, then the corner
    /// polygon's centre of mass in that tangent plane (a few local propagations per cell).
    Polygon,
}

/// Arguments of `icvt remesh`.
#[derive(Args, Debug)]
pub struct RemeshArgs {
    /// Input mesh (OBJ, OFF, PLY, STL, glTF/GLB).
    pub mesh: PathBuf,
    /// Number of sites (placed by --init), or a CSV file of `face,b0,b1,b2` lines.
    #[arg(
        long,
        required_unless_present_any = ["edge_length", "resume"],
        conflicts_with = "edge_length"
    )]
    pub sites: Option<String>,
    /// Target mean edge length of the output instead of --sites: the site count is the
    /// mesh area over the area per vertex of an equilateral triangulation with edge L,
    /// `round(2·area / (√3·L²))`.
    #[arg(long = "edge-length", value_name = "L")]
    pub edge_length: Option<f64>,
    /// Placement of a number of sites.
    #[arg(long, value_enum, default_value = "random")]
    pub init: Init,
    /// Optimiser. L-BFGS is the default: it reaches Lloyd's energy in fewer diagram
    /// evaluations (docs/BENCHMARKS.md).
    #[arg(long, value_enum, default_value = "lbfgs")]
    pub method: MethodArg,
    /// Lloyd's centre (with --method lloyd or both).
    #[arg(long, value_enum, default_value = "area")]
    pub center: CenterArg,
    /// Seed of the random placement.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Iteration cap: a guard; runs normally end by --plateau or --tol first.
    #[arg(long = "max-iter", default_value_t = 200)]
    pub max_iter: usize,
    /// Stopping tolerance: Lloyd stops when the mean site displacement is below T times
    /// the mean cell size sqrt(area/sites) (default 1e-4); L-BFGS when the gradient norm is
    /// below T times its first value (default 1e-4).
    #[arg(long)]
    pub tol: Option<f64>,
    /// Energy plateau: stop when the energy fell by less than EPS (relative) over the last
    /// 5 iterations, whichever of this and --tol comes first; 0 turns the test off.
    #[arg(long, value_name = "EPS", default_value_t = cvt_opt::DEFAULT_PLATEAU)]
    pub plateau: f64,
    /// Chord tolerance of the first phase's diagrams, relative to the mean edge length:
    /// the run iterates on these cheaper diagrams (the same exact distances, bisector
    /// points and branch points; coarser polylines between them) until a stopping test is
    /// met, then on exact ones (chord 1e-6) until one is met again; 0 for exact diagrams
    /// throughout.
    #[arg(long = "coarse-chord", value_name = "TOL", default_value_t = cvt_opt::DEFAULT_COARSE_CHORD)]
    pub coarse_chord: f64,
    /// Wall-time budget of the optimisation in seconds: no iteration starts after it, an
    /// evaluation under way is given up, and the sites so far are the result (stop_reason
    /// "time budget"); the first evaluation and the exact one after the coarse phase are
    /// always finished.
    #[arg(long = "time-budget", value_name = "SECONDS")]
    pub time_budget: Option<f64>,
    /// Memory guard in MB: a run whose estimated peak memory is above it is refused before
    /// any work (exit code 1), and no iteration starts once the process's resident size
    /// passes it, the sites so far being the result (stop_reason "memory limit", a
    /// warning, exit code 0). Default: 90% of the machine's memory (Linux; no limit
    /// elsewhere).
    #[arg(long = "max-memory", value_name = "MB")]
    pub max_memory: Option<f64>,
    /// Density: a file with one value per vertex (one per line, file order), or
    /// `curvature[:EXP]`: (1 + |K|/mean|K|)^EXP with K the discrete Gaussian curvature
    /// (angle defect over a third of the incident area), EXP 1 by default.
    #[arg(long)]
    pub density: Option<String>,
    /// Insert sites where the closed-ball property fails (a cell that is not a disk, or two
    /// cells meeting along more than one arc), optimise again, and repeat until the dual is
    /// a valid manifold (at most 8 rounds); the report says how many sites were added.
    #[arg(long = "fix-topology")]
    pub fix_topology: bool,
    /// Output triangulation (OBJ, PLY or glTF/GLB by extension), written atomically.
    #[arg(long)]
    pub out: PathBuf,
    /// Mark the irregular vertices of the output: vertex colours (grey where the valence
    /// is 6 or the vertex is on the boundary, blue below 6, red above) in OBJ, PLY and
    /// glTF, and a `valence` vertex property in PLY (`_VALENCE` in glTF).
    #[arg(long = "mark-irregular")]
    pub mark_irregular: bool,
    /// Draw a picture of the output (PNG): the triangulation shaded, its wireframe over it,
    /// the irregular vertices as dots (blue: valence below 6, red: above) and the sites
    /// held on a boundary loop or a crease as amber dots.
    #[arg(long, value_name = "FILE.png")]
    pub preview: Option<PathBuf>,
    /// Plot the convergence (SVG or PNG, after the extension): energy relative to the
    /// start and gradient norm (log scale) against diagram evaluations, Lloyd and L-BFGS on
    /// the same axes with --method both, and the dual's quality per iteration.
    #[arg(long, value_name = "FILE.svg|FILE.png")]
    pub plot: Option<PathBuf>,
    /// Camera and size of --preview.
    #[command(flatten)]
    pub view: crate::render::ViewArgs,
    /// Write a JSON report here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Write the final sites as CSV `face,b0,b1,b2`.
    #[arg(long = "sites-out")]
    pub sites_out: Option<PathBuf>,
    /// Write the final cells as pieces coloured by cell (see `icvt voronoi --out`): PLY with
    /// a per-face `cell` property, or glTF/GLB with per-vertex colours for any viewer.
    #[arg(long = "cells-out")]
    pub cells_out: Option<PathBuf>,
    /// No progress bar or summary on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Repair the mesh first (see `icvt info --repair`).
    #[arg(long)]
    pub repair: bool,
    /// Close every boundary loop (hole) whose perimeter is at most P (in the file's units)
    /// before remeshing: a loop of three vertices by one triangle, a longer one by a fan
    /// around a new vertex at its centroid. Off by default (open surfaces stay open); the
    /// report lists the holes closed (`input.holes_filled`).
    #[arg(long = "fill-holes", value_name = "P")]
    pub fill_holes: Option<f64>,
    /// The input's boundary loops: `keep` places sites on each loop (as many as the output
    /// edge length gives along it, at least 3, and one at each corner, where the loop turns
    /// by more than 45 degrees over about one output edge) that stay there while the interior
    /// sites move, so the output keeps the loops; `free` lets every site move freely. Default: `keep`, unless the
    /// loops would take all the sites asked for (then `free`, with a warning). Nothing
    /// changes on a closed surface. The report says what was placed (`boundary`).
    #[arg(long, value_enum)]
    pub boundary: Option<BoundaryArg>,
    /// Keep sharp creases as edge chains of the output: an edge whose two faces' normals
    /// differ by more than ANGLE degrees is a crease edge; crease edges are chained into
    /// curves (a curve ends where one or three or more of them meet: a corner), curves
    /// shorter than 3 output edges are dropped, and sites are placed along each curve (one
    /// at each corner, then equally spaced) and stay there while the others move. The cells
    /// are not cut at a crease (the distances run across it). `off` (the default) keeps
    /// none. The report says what was found (`creases`).
    #[arg(long, value_name = "ANGLE|off", default_value = "off", value_parser = parse_crease_angle)]
    pub creases: CreaseAngle,
    /// Save the optimiser's state to FILE (atomically) every --checkpoint-every accepted
    /// iterations; `--resume FILE` continues from it to the same result, bit for bit, as
    /// the run would have reached without stopping. One method (lloyd or lbfgs), no
    /// --fix-topology.
    #[arg(long, value_name = "FILE")]
    pub checkpoint: Option<PathBuf>,
    /// Iterations between two checkpoints.
    #[arg(long = "checkpoint-every", value_name = "K", default_value_t = 10)]
    pub checkpoint_every: usize,
    /// Continue the run saved in FILE by --checkpoint (same mesh and settings; --max-iter
    /// and --time-budget may differ). The sites come from the file: no --sites.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["sites", "edge_length", "init"])]
    pub resume: Option<PathBuf>,
}

/// The site count of `--edge-length L` (in the file's units) on a mesh of area `area` (in
/// units of `unit`, see [`crate::input::Valid`]): the area over the area per vertex of an
/// equilateral triangulation with edge `L` (`√3/2 · L²`), rounded.
fn sites_for_edge_length(l: f64, unit: f64, area: f64) -> anyhow::Result<usize> {
    anyhow::ensure!(
        l.is_finite() && l > 0.0,
        "--edge-length {l}: must be a finite length > 0"
    );
    let n = cvt_opt::init::sites_for_edge_length(l / unit, area);
    let area = area * unit * unit;
    anyhow::ensure!(
        n >= 2.0,
        "--edge-length {l}: gives {n} sites on a mesh of area {area:.6e}; at least 2 are \
         needed (a shorter length gives more)"
    );
    anyhow::ensure!(
        n <= crate::sites::MAX_RANDOM_SITES as f64,
        "--edge-length {l}: gives {n:.0} sites on a mesh of area {area:.6e}, more than {} \
         (a longer length gives fewer)",
        crate::sites::MAX_RANDOM_SITES
    );
    Ok(n as usize)
}

/// A token that the first Ctrl-C triggers (the run gives up the evaluation under way,
/// unless it is the first or the exact one after the coarse phase, and the outputs of the
/// sites so far are written); a second Ctrl-C exits at once with 130.
/// Where no handler can be installed the token is simply never triggered.
fn ctrl_c_token() -> cvt_opt::Cancel {
    let token = cvt_opt::Cancel::new();
    let handler = token.clone();
    let installed = ctrlc::set_handler(move || {
        if handler.is_cancelled() {
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: stopping with the sites so far (Ctrl-C again to quit now)");
        handler.cancel();
    });
    if let Err(e) = installed {
        eprintln!("warning: Ctrl-C will quit at once ({e})");
    }
    token
}

/// Per-vertex density from `--density`.
fn density(spec: &str, mesh: &Mesh, geometry: &IntrinsicGeometry) -> anyhow::Result<Vec<f64>> {
    if let Some(rest) = spec.strip_prefix("curvature") {
        let exp: f64 = match rest.strip_prefix(':') {
            Some(e) => e
                .parse()
                .with_context(|| format!("--density {spec}: `{e}` is not a number"))?,
            None if rest.is_empty() => 1.0,
            None => anyhow::bail!("--density {spec}: expected curvature or curvature:EXP"),
        };
        anyhow::ensure!(
            exp.is_finite(),
            "--density {spec}: the exponent must be finite"
        );
        return Ok(cvt_opt::density::curvature_density(mesh, geometry, exp));
    }
    let path = Path::new(spec);
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--density {}: cannot read the file", path.display()))?;
    let mut values = Vec::with_capacity(mesh.n_vertices());
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() {
            continue;
        }
        let v: f64 = t.parse().with_context(|| {
            format!("{}: line {}: `{t}` is not a number", path.display(), i + 1)
        })?;
        anyhow::ensure!(
            v.is_finite() && v >= 0.0,
            "{}: line {}: density {v} must be finite and >= 0",
            path.display(),
            i + 1
        );
        values.push(v);
    }
    anyhow::ensure!(
        values.len() == mesh.n_vertices(),
        "{}: {} density values for {} vertices",
        path.display(),
        values.len(),
        mesh.n_vertices()
    );
    Ok(values)
}

/// The mark of an irregular valence: blue below 6, red above; `None` for regular and
/// boundary vertices.
fn valence_color(valence: Option<u32>) -> Option<[u8; 3]> {
    match valence {
        Some(v) if v < 6 => Some([40, 90, 230]),
        Some(v) if v > 6 => Some([220, 40, 40]),
        _ => None,
    }
}

/// Runs `icvt remesh`: options checked, mesh loaded, starting sites placed, the
/// optimisation run under the progress bar, then the outputs, the report and the summary.
pub fn run(args: &RemeshArgs) -> anyhow::Result<ExitCode> {
    let t0 = Instant::now();
    let view = args.view.options()?;
    check_picture_names(args)?;
    let valid = load_valid(&args.mesh, args.repair)?;
    check_numbers(args)?;
    let (valid, filled) = match args.fill_holes {
        Some(p) => crate::input::fill_holes(valid, p, &args.mesh)?,
        None => (valid, Vec::new()),
    };
    let (soup, mesh, geometry, unit) = valid.into_parts();
    let resume = args
        .resume
        .as_deref()
        .map(|p| checkpoint::read(p, &mesh))
        .transpose()?;
    let density = args
        .density
        .as_deref()
        .map(|d| density(d, &mesh, &geometry))
        .transpose()?;
    let positions = soup.positions();
    let features = features(args, &positions);
    let (sites, boundary) = match &resume {
        Some(c) => (
            c.sites.clone(),
            cvt_opt::boundary::for_sites_with(&mesh, &geometry, &c.sites, features),
        ),
        None => starting_sites(args, &mesh, &geometry, unit, density.as_deref(), features)?,
    };
    // L-BFGS-B moves sites by its own offsets: it keeps no boundary and no crease.
    let loops = boundary.filter(|_| args.method != MethodArg::LbfgsB);
    let boundary_report = loops.as_ref().filter(|b| b.n_loops() > 0).map(|b| {
        let on = b.on_loops(&mesh, &sites).iter().filter(|&&x| x).count();
        json!({"loops": b.n_loops(), "sites": on, "corners": b.corners().count()})
    });
    let creases_report = args.creases.0.map(|angle| match &loops {
        Some(b) => {
            let on = b.on_creases(&mesh, &sites).iter().filter(|&&x| x).count();
            json!({"angle_deg": angle, "edges": b.n_crease_edges(), "curves": b.n_creases(),
                   "corners": b.crease_corners().count(), "sites": on})
        }
        None => json!({"angle_deg": angle, "edges": 0, "curves": 0, "corners": 0, "sites": 0}),
    });
    let bar = progress_bar(args);
    let methods = methods(args.method);
    let limit = memory_limit(args);
    check_memory_estimate(mesh.n_faces(), sites.len(), limit, args)?;
    let remesher = Remesher::new(&mesh, &geometry)
        .options(Options {
            boundary: loops.clone(),
            ..optimiser_options(args, &methods, density, limit)
        })
        .methods(&methods)
        .fix_topology(args.fix_topology);
    let plot_positions = args.plot.as_ref().map(|_| &positions[..]);
    let optimised = optimise(
        &remesher,
        methods.len(),
        &sites,
        &mesh,
        plot_positions,
        bar.as_ref(),
        args,
        resume.as_ref(),
    )?;
    let (method, out, _) = optimised.runs.last().context("no run")?;
    let diagram = &out.last.diagram;
    let mut dual = diagram.dual();
    if let Some(b) = &loops {
        cvt_opt::boundary::close_boundary_gaps(&mut dual.triangles, &b.on_loops(&mesh, &out.sites));
    }
    let fixed: Vec<bool> = match &loops {
        Some(b) => out
            .sites
            .iter()
            .map(|s| b.motion(&mesh, s) == cvt_opt::boundary::Motion::Fixed)
            .collect(),
        None => vec![false; out.sites.len()],
    };
    let site_pos: Vec<glam::DVec3> = out
        .sites
        .iter()
        .map(|s| s.position(&mesh, &positions))
        .collect();
    write_outputs(
        args,
        &view,
        &Written {
            mesh: &mesh,
            positions: &positions,
            optimised: &optimised,
            site_pos: &site_pos,
            triangles: &dual.triangles,
            fixed: &fixed,
        },
    )?;
    let tri_pos: Vec<[f64; 3]> = site_pos.iter().map(|p| [p.x, p.y, p.z]).collect();
    let quality = cvt_opt::quality::mesh_quality(&tri_pos, &dual.triangles);
    let output = OutputDual {
        vertices: dual.vertices,
        faces: dual.triangles.len(),
        genus: dual.genus,
        manifold: dual.manifold,
        closed: dual.closed,
        problems: dual.problems.len(),
        first_problem: format!("{:?}", dual.problems.first()),
        triangulation: crate::voronoi::is_triangulation(&dual),
    };
    let total = t0.elapsed().as_secs_f64();
    let mut report = report_json(args, &mesh, &optimised, *method, &quality, &output, total)?;
    if let Some(r) = report.as_object_mut() {
        r.insert("boundary".into(), boundary_report.unwrap_or(Value::Null));
        r.insert("creases".into(), creases_report.unwrap_or(Value::Null));
    }
    if let Some(input) = report.get_mut("input").and_then(Value::as_object_mut) {
        input.insert(
            "holes_filled".into(),
            json!(
                filled
                    .iter()
                    .map(|h| json!({"vertices": h.vertices.len(), "perimeter": h.perimeter * unit}))
                    .collect::<Vec<_>>()
            ),
        );
    }
    if let Some(p) = &args.report {
        let text = serde_json::to_string_pretty(&report)?;
        write_atomic(p, |w| writeln!(w, "{text}"))
            .with_context(|| format!("writing {}", p.display()))?;
    }
    if !args.quiet {
        if args.fill_holes.is_some() {
            eprintln!(
                "--fill-holes: closed {} hole(s) before remeshing",
                filled.len()
            );
        }
        print_summary(out, &output, &quality, total);
    }
    if out.stop == cvt_opt::StopReason::MemoryLimit {
        eprintln!(
            "warning: stopped at the memory limit (resident size above {} MB): the result is \
             the sites so far",
            limit.map_or(f64::INFINITY, |b| b as f64 / 1e6)
        );
    }
    Ok(if out.stop == cvt_opt::StopReason::Cancelled {
        ExitCode::from(130)
    } else if output.triangulation {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

/// The resident-size limit in bytes that `--max-memory` (or its default, 90% of the
/// machine's memory) sets; `None` where the machine's memory cannot be read.
fn memory_limit(args: &RemeshArgs) -> Option<u64> {
    match args.max_memory {
        Some(mb) => Some((mb * 1e6) as u64),
        None => cvt_opt::memory::total_memory_bytes().map(|t| t / 10 * 9),
    }
}

/// Refuses a run whose estimated peak memory ([`cvt_opt::memory::estimate_bytes`]) is
/// above the limit, before any work, naming both and what to change.
fn check_memory_estimate(
    faces: usize,
    sites: usize,
    limit: Option<u64>,
    args: &RemeshArgs,
) -> anyhow::Result<()> {
    let Some(limit) = limit else { return Ok(()) };
    let estimate = cvt_opt::memory::estimate_bytes(faces, sites);
    let mb = |b: u64| b as f64 / 1e6;
    let whence = if args.max_memory.is_some() {
        "--max-memory"
    } else {
        "the default --max-memory, 90% of this machine's memory"
    };
    anyhow::ensure!(
        estimate <= limit,
        "{sites} sites on {faces} faces: a remesh is estimated to need about {:.0} MB \
         (docs/RELIABILITY.md, \"Bounded memory\"), more than the memory limit of {:.0} MB \
         ({whence}); use fewer sites or a coarser mesh, or raise --max-memory",
        mb(estimate),
        mb(limit)
    );
    Ok(())
}

/// Checks the names of the pictures asked for (`--preview`, `--plot`) before any work.
fn check_picture_names(args: &RemeshArgs) -> anyhow::Result<()> {
    if let Some(p) = &args.preview {
        crate::render::check_png(p, "--preview")?;
    }
    if let Some(p) = &args.plot {
        crate::plot::plot_format(p)?;
    }
    Ok(())
}

/// Checks the numeric options: the iteration cap and the non-negative finite tolerances.
fn check_numbers(args: &RemeshArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.max_iter <= 100_000,
        "--max-iter {} (at most 100000)",
        args.max_iter
    );
    anyhow::ensure!(
        args.plateau.is_finite() && args.plateau >= 0.0,
        "--plateau {}: must be finite and >= 0",
        args.plateau
    );
    anyhow::ensure!(
        args.coarse_chord.is_finite() && args.coarse_chord >= 0.0,
        "--coarse-chord {}: must be finite and >= 0",
        args.coarse_chord
    );
    if let Some(t) = args.tol {
        anyhow::ensure!(
            t.is_finite() && t >= 0.0,
            "--tol {t}: must be finite and >= 0"
        );
    }
    if let Some(t) = args.time_budget {
        anyhow::ensure!(
            t.is_finite() && t >= 0.0,
            "--time-budget {t}: must be a finite number of seconds >= 0"
        );
    }
    anyhow::ensure!(
        args.checkpoint_every >= 1,
        "--checkpoint-every {}: must be at least 1",
        args.checkpoint_every
    );
    if let Some(mb) = args.max_memory {
        anyhow::ensure!(
            mb.is_finite() && mb > 0.0 && mb <= 1e12,
            "--max-memory {mb}: must be a number of megabytes > 0"
        );
    }
    Ok(())
}

/// The starting sites: from `--sites` (a count placed by `--init`, or a sites file) or the
/// count `--edge-length` gives; at least two. Under `--boundary keep` on an open mesh,
/// a count is shared between the boundary loops (placed by
/// [`cvt_opt::boundary::Boundary::sites`]) and the interior, and the loops are returned.
fn starting_sites(
    args: &RemeshArgs,
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    unit: f64,
    density: Option<&[f64]>,
    features: cvt_opt::boundary::Features<'_>,
) -> anyhow::Result<(
    Vec<halfedge::SurfacePoint>,
    Option<cvt_opt::boundary::Boundary>,
)> {
    let sites_spec = match (&args.sites, args.edge_length) {
        (Some(s), _) => s.clone(),
        (None, Some(l)) => sites_for_edge_length(l, unit, geometry.total_area())?.to_string(),
        (None, None) => anyhow::bail!("give --sites N|FILE or --edge-length L"),
    };
    let (sites, boundary) = match SitesArg::parse(&sites_spec)? {
        SitesArg::Count(n) => {
            let init = match args.init {
                Init::Random => cvt_opt::init::Init::Random,
                Init::Fps => cvt_opt::init::Init::FarthestPoint,
            };
            anyhow::ensure!(
                n >= 2,
                "--sites {sites_spec}: at least 2 sites are needed for a tessellation"
            );
            if !features.loops && features.creases.is_none() {
                let sites = cvt_opt::init::starting_sites(mesh, geometry, n, init, args.seed)?;
                (sites, None)
            } else {
                let start = cvt_opt::boundary::starting_sites_with(
                    mesh, geometry, n, init, args.seed, density, features,
                )?;
                if let Some(k) = start.too_few {
                    let what = if features.creases.is_some() {
                        "the boundary loops and creases"
                    } else {
                        "the boundary loops"
                    };
                    anyhow::ensure!(
                        args.boundary.is_none() && features.creases.is_none(),
                        "--sites {n}: {what} take {k} sites at this spacing; ask for more \
                         sites, or give --boundary free (and --creases off)"
                    );
                    if !args.quiet {
                        eprintln!(
                            "warning: --sites {n} is too few to keep the boundary loops (they \
                             take {k} sites at this spacing): every site moves freely, as with \
                             --boundary free"
                        );
                    }
                }
                (start.sites, start.boundary)
            }
        }
        SitesArg::File(path) => {
            let sites = parse_sites_file(path, mesh)?;
            let boundary = cvt_opt::boundary::for_sites_with(mesh, geometry, &sites, features);
            (sites, boundary)
        }
    };
    anyhow::ensure!(
        sites.len() >= 2,
        "--sites {sites_spec}: at least 2 sites are needed for a tessellation"
    );
    Ok((sites, boundary))
}

/// What the run keeps: the loops unless `--boundary free`, the creases of `--creases`
/// (read on `positions`, per vertex).
fn features<'p>(
    args: &RemeshArgs,
    positions: &'p [glam::DVec3],
) -> cvt_opt::boundary::Features<'p> {
    cvt_opt::boundary::Features {
        loops: args.boundary != Some(BoundaryArg::Free),
        creases: args.creases.0.map(|angle_deg| cvt_opt::boundary::Creases {
            positions,
            angle_deg,
        }),
    }
}

/// The progress bar on stderr, unless `--quiet` or stderr is no terminal.
fn progress_bar(args: &RemeshArgs) -> Option<indicatif::ProgressBar> {
    (!args.quiet && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(args.max_iter as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{prefix} [{elapsed_precise}] {bar:30} {pos}/{len} {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    })
}

/// The optimisers `--method` runs, in order; the last one gives the output.
fn methods(method: MethodArg) -> Vec<Method> {
    match method {
        MethodArg::Lloyd => vec![Method::Lloyd],
        MethodArg::Lbfgs => vec![Method::Lbfgs],
        MethodArg::Both => vec![Method::Lloyd, Method::Lbfgs],
        MethodArg::LbfgsB => vec![Method::LbfgsB],
    }
}

/// The optimiser's options from the arguments, with the Ctrl-C token and the resident-size
/// `limit` installed.
fn optimiser_options(
    args: &RemeshArgs,
    methods: &[Method],
    density: Option<Vec<f64>>,
    limit: Option<u64>,
) -> Options {
    Options {
        method: methods[methods.len() - 1],
        center: match args.center {
            CenterArg::Area => cvt_opt::Center::Area,
            CenterArg::Polygon => cvt_opt::Center::Polygon,
        },
        max_iterations: args.max_iter,
        tolerance: args.tol,
        plateau: (args.plateau > 0.0).then_some(args.plateau),
        coarse_chord: (args.coarse_chord > 0.0).then_some(args.coarse_chord),
        time_budget: args.time_budget.map(std::time::Duration::from_secs_f64),
        max_resident: limit,
        cancel: Some(ctrl_c_token()),
        density,
        ..Options::default()
    }
}

/// What the optimisation gives: every run, the sites the topology repair added, and (for
/// `--plot`) the dual's quality per accepted iteration of each run of the last round.
struct Optimised {
    /// Per run: its method, outcome and wall time in seconds.
    runs: Vec<(Method, Outcome, f64)>,
    /// Sites added by `--fix-topology`.
    added: usize,
    /// Starting sites merged into an earlier one at the same point.
    duplicates: Vec<cvt_opt::init::Duplicate>,
    /// Per run, `[evaluations, Q_avg, mean angle]` at every accepted iteration.
    quality: Vec<Vec<crate::plot::QualityPoint>>,
}

/// Runs the remesher (`n_runs` runs per round) from `sites`, advancing the progress bar and, when `plot_positions`
/// (the mesh file's vertex positions) is given, measuring each accepted iteration's dual.
#[allow(clippy::too_many_arguments)]
fn optimise(
    remesher: &Remesher<'_>,
    n_runs: usize,
    sites: &[halfedge::SurfacePoint],
    mesh: &Mesh,
    plot_positions: Option<&[glam::DVec3]>,
    bar: Option<&indicatif::ProgressBar>,
    args: &RemeshArgs,
    resume: Option<&cvt_opt::Checkpoint>,
) -> anyhow::Result<Optimised> {
    let max_iter = args.max_iter;
    // Per run, the dual's quality at every accepted iteration (only for --plot), of the
    // last repair round.
    let mut run_quality: Vec<Vec<crate::plot::QualityPoint>> = vec![Vec::new(); n_runs];
    let mut current = None;
    let mut run_start = Instant::now();
    // Checkpoints go to --checkpoint; the first failed write is reported after the run.
    let mut save_error: Option<anyhow::Error> = None;
    let mut save = |c: &cvt_opt::Checkpoint| {
        if let Some(path) = &args.checkpoint
            && save_error.is_none()
            && let Err(e) = checkpoint::write(path, c)
        {
            save_error = Some(e);
        }
    };
    let every = args.checkpoint_every;
    let observe = |step: &cvt_opt::Step<'_>| {
        if current != Some((step.round, step.run)) {
            if current.is_some_and(|(round, _)| round != step.round) {
                run_quality.iter_mut().for_each(Vec::clear);
            }
            current = Some((step.round, step.run));
            run_start = Instant::now();
            if let Some(b) = bar {
                b.reset();
                b.set_prefix(format!("{:?}", step.method));
            }
        }
        let it = step.iteration;
        if let Some(pos) = plot_positions {
            let dual = step.evaluation.diagram.dual();
            let p: Vec<[f64; 3]> = step
                .sites
                .iter()
                .map(|s| s.position(mesh, pos).to_array())
                .collect();
            let q = cvt_opt::quality::mesh_quality(&p, &dual.triangles);
            run_quality[step.run].push([it.evaluations as f64, q.q_avg, q.angle_avg_deg]);
        }
        if let Some(b) = bar {
            b.set_position((it.evaluations as u64).min(max_iter as u64));
            b.set_message(format!(
                "energy {:.6e}  |g| {:.2e}  {:.2}s",
                it.energy,
                it.grad_norm,
                run_start.elapsed().as_secs_f64()
            ));
        }
    };
    let remesh = match (resume, &args.checkpoint) {
        (Some(c), Some(_)) => remesher.resume(c, Some((every, &mut save)), observe)?,
        (Some(c), None) => remesher.resume(c, None, observe)?,
        (None, Some(_)) => remesher.run_checkpointed(sites, (every, &mut save), observe)?,
        (None, None) => remesher.run_observed(sites, observe)?,
    };
    if let Some(e) = save_error {
        eprintln!("warning: {e:#}");
    }
    let runs = remesh
        .runs
        .into_iter()
        .map(|r| (r.method, r.outcome, r.seconds))
        .collect();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if !remesh.duplicates.is_empty() {
        let listed: Vec<String> = remesh
            .duplicates
            .iter()
            .take(10)
            .map(|d| format!("{} = {}", d.index, d.same_as))
            .collect();
        eprintln!(
            "warning: {} duplicate site(s) merged into the earlier site at the same point \
             (0-based indices of the sites given): {}{}",
            remesh.duplicates.len(),
            listed.join(", "),
            if remesh.duplicates.len() > 10 {
                ", ..."
            } else {
                ""
            }
        );
    }
    Ok(Optimised {
        runs,
        added: remesh.sites_added,
        duplicates: remesh.duplicates,
        quality: run_quality,
    })
}

/// What the outputs are made of: the last run's result on the mesh.
struct Written<'a> {
    mesh: &'a Mesh,
    /// The mesh file's vertex positions.
    positions: &'a [glam::DVec3],
    optimised: &'a Optimised,
    /// The final sites' positions: the output's vertices.
    site_pos: &'a [glam::DVec3],
    /// The dual's triangles: the output's faces.
    triangles: &'a [[u32; 3]],
    /// Per site, whether it was held on a boundary loop or a crease.
    fixed: &'a [bool],
}

/// Writes the triangulation (`--out`) and whichever of `--preview`, `--plot`,
/// `--sites-out` and `--cells-out` are asked for.
fn write_outputs(
    args: &RemeshArgs,
    view: &crate::render::RenderOptions,
    w: &Written<'_>,
) -> anyhow::Result<()> {
    let (_, out, _) = w.optimised.runs.last().context("no run")?;
    let valence = cvt_opt::quality::interior_valences(w.site_pos.len(), w.triangles);
    write_path(
        &args.out,
        w.site_pos,
        w.triangles,
        &output_attributes(args.mark_irregular, &valence),
    )
    .with_context(|| format!("writing {}", args.out.display()))?;
    if let Some(p) = &args.preview {
        write_preview(p, view, w, &valence)?;
    }
    if let Some(p) = &args.plot {
        write_convergence_plot(p, &args.mesh, w.optimised, out.sites.len())?;
    }
    if let Some(p) = &args.sites_out {
        write_atomic(p, |file| {
            writeln!(file, "face,b0,b1,b2")?;
            for s in &out.sites {
                writeln!(
                    file,
                    "{},{},{},{}",
                    s.face.0, s.bary[0], s.bary[1], s.bary[2]
                )?;
            }
            Ok(())
        })
        .with_context(|| format!("writing {}", p.display()))?;
    }
    if let Some(p) = &args.cells_out {
        crate::voronoi::write_cells(p, w.mesh, w.positions, &out.last.diagram)?;
    }
    Ok(())
}

/// The output's attributes: with `--mark-irregular`, vertex colours by valence and the
/// `valence` vertex property (-1 on the boundary); none otherwise.
fn output_attributes(mark_irregular: bool, valence: &[Option<u32>]) -> Attributes {
    if !mark_irregular {
        return Attributes::default();
    }
    Attributes {
        vertex_colors: Some(
            valence
                .iter()
                .map(|v| valence_color(*v).unwrap_or([200, 200, 200]))
                .collect(),
        ),
        vertex_values: vec![(
            "valence".into(),
            halfedge::io::Values::I32(valence.iter().map(|v| v.map_or(-1, |x| x as i32)).collect()),
        )],
        ..Attributes::default()
    }
}

/// The colour of a site held on a boundary loop or a crease in `--preview`.
const FIXED_SITE: [u8; 3] = [235, 165, 0];

/// `--preview`: the output shaded, its wireframe, its irregular vertices as dots and the
/// sites held on a loop or a crease as amber dots.
fn write_preview(
    path: &Path,
    view: &crate::render::RenderOptions,
    w: &Written<'_>,
    valence: &[Option<u32>],
) -> anyhow::Result<()> {
    let (site_pos, triangles) = (w.site_pos, w.triangles);
    let mut scene = crate::render::Scene::surface(site_pos, triangles, crate::render::SURFACE);
    scene.add_wireframe(site_pos, triangles, [30, 30, 30], 0.8);
    let normals = crate::render::vertex_normals(site_pos, triangles);
    for (i, v) in valence.iter().enumerate() {
        let fixed = w.fixed.get(i).copied().unwrap_or(false);
        if let Some(color) = fixed.then_some(FIXED_SITE).or(valence_color(*v)) {
            scene.markers.push(crate::render::Marker {
                p: site_pos[i],
                normal: normals[i],
                color,
                radius: 2.2,
            });
        }
    }
    crate::render::preview(path, &scene, view)
}

/// `--plot`: every run's convergence and the dual's quality per iteration, titled by the
/// mesh file's name and the number of sites.
fn write_convergence_plot(
    path: &Path,
    mesh_path: &Path,
    optimised: &Optimised,
    n_sites: usize,
) -> anyhow::Result<()> {
    let name = |m: &Method| match m {
        Method::Lloyd => "Lloyd",
        Method::Lbfgs => "L-BFGS",
        Method::LbfgsB => "L-BFGS-B",
    };
    let series: Vec<(&str, &[Iteration])> = optimised
        .runs
        .iter()
        .map(|(m, o, _)| (name(m), o.iterations.as_slice()))
        .collect();
    let title = format!(
        "{}: {} sites",
        mesh_path
            .file_name()
            .map_or("mesh".into(), |n| n.to_string_lossy()),
        n_sites
    );
    let quality: Vec<&[crate::plot::QualityPoint]> =
        optimised.quality.iter().map(|q| q.as_slice()).collect();
    crate::plot::write_plot(path, &series, &quality, &title)
}
