//! `icvt voronoi`: the exact geodesic Voronoi diagram of sites, written as coloured cell
//! pieces, with its dual triangulation and a validity report.

use crate::input::load_valid;
use crate::sites::parse_sites_arg;
use anyhow::Context;
use clap::Args;
use halfedge::Mesh;
use halfedge::io::{Attributes, Format, Values, write_path};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `icvt voronoi`.
#[derive(Args, Debug)]
pub struct VoronoiArgs {
    /// Mesh file.
    pub mesh: PathBuf,
    /// The sites: a whole number N for N random sites uniform by area (see --seed), or a
    /// CSV file of `face,b0,b1,b2` lines (0-based face in file order, barycentric
    /// coordinates of its corners in file order; an optional header line, blank lines and
    /// `#` comments are ignored). A file named only by digits can be given as `./NAME`.
    #[arg(long, value_name = "FILE_OR_COUNT", allow_hyphen_values = true)]
    pub sites: String,
    /// Seed of the random sites (splitmix64; the same seed gives the same sites).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write the cells: every piece of the diagram as a triangle, with a per-face `cell`
    /// property (site index, -1 where no site reaches) and per-face colours that differ
    /// between neighbouring cells. PLY keeps both; glTF/GLB (`cells.glb`) keeps the
    /// colours as per-vertex `COLOR_0`, each piece with its own three vertices, so any
    /// viewer shows the cells, and `_CELL`; OBJ only the geometry.
    #[arg(long, value_name = "CELLS.ply")]
    pub out: PathBuf,
    /// Write the dual triangulation: one vertex per site in site order (at the site's
    /// position) and one triangle per Voronoi vertex, as OBJ (or .ply, .gltf, .glb).
    #[arg(long, value_name = "DUAL.obj")]
    pub dual: Option<PathBuf>,
    /// Print a JSON report on stdout instead of the text summary.
    #[arg(long)]
    pub json: bool,
    /// Draw a picture of the diagram (PNG): the cells in their colours (neighbours never
    /// share one), the bisectors as dark lines and the sites as black dots.
    #[arg(long, value_name = "FILE.png")]
    pub preview: Option<PathBuf>,
    /// Camera and size of --preview.
    #[command(flatten)]
    pub view: crate::render::ViewArgs,
    /// Repair the mesh first (see `icvt info --repair`); face indices of a sites file
    /// then refer to the repaired mesh.
    #[arg(long)]
    pub repair: bool,
    /// Wall-time limit in seconds, counted from the start of the command: a propagation
    /// or diagram still running then is given up, with an error (exit code 1) and nothing
    /// written.
    #[arg(long = "max-time", value_name = "SECONDS")]
    pub max_time: Option<f64>,
}

/// Twelve well-separated colours for the cells (Tableau 10 without its grey, and two of
/// its lighter companions).
const PALETTE: [[u8; 3]; 12] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [188, 189, 34],
    [23, 190, 207],
    [174, 199, 232],
    [255, 187, 120],
    [152, 223, 138],
];

/// Colour of pieces that no site reaches.
const UNREACHED_COLOR: [u8; 3] = [96, 96, 96];

/// The `k`-th colour: the palette, then (only when a cell has twelve or more neighbours
/// that already took every palette colour) further hues by the golden angle, made distinct
/// from every colour before them.
fn color(k: usize, extra: &mut Vec<[u8; 3]>) -> [u8; 3] {
    if k < PALETTE.len() {
        return PALETTE[k];
    }
    while extra.len() <= k - PALETTE.len() {
        let i = PALETTE.len() + extra.len();
        let mut hue = (i as f64 * 0.618_033_988_749_895).fract();
        let c = loop {
            let c = hsv(hue, 0.55, 0.85);
            if !PALETTE.contains(&c) && !extra.contains(&c) && c != UNREACHED_COLOR {
                break c;
            }
            hue = (hue + 0.001).fract();
        };
        extra.push(c);
    }
    extra[k - PALETTE.len()]
}

fn hsv(h: f64, s: f64, v: f64) -> [u8; 3] {
    let h6 = h * 6.0;
    let f = h6.fract();
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f)));
    let (r, g, b) = match h6 as u32 % 6 {
        0 => (v, t, p),
        1 => (q, v, p),
        2 => (p, v, t),
        3 => (p, q, v),
        4 => (t, p, v),
        _ => (v, p, q),
    };
    [r, g, b].map(|x| (x * 255.0).round() as u8)
}

/// The colour of every cell (site order): neighbouring cells never share one. The same
/// colours go to the cells file and to the preview.
pub(crate) fn cell_colors(diagram: &gvd::Diagram) -> Vec<[u8; 3]> {
    let mut extra = Vec::new();
    gvd::greedy_coloring(&diagram.cell_adjacency(), PALETTE.len())
        .into_iter()
        .map(|k| color(k, &mut extra))
        .collect()
}

/// The colour of a piece's cell.
fn piece_color(cell: u32, colors: &[[u8; 3]]) -> [u8; 3] {
    if cell == gvd::UNREACHED {
        UNREACHED_COLOR
    } else {
        colors
            .get(cell as usize)
            .copied()
            .unwrap_or(UNREACHED_COLOR)
    }
}

/// A picture of the diagram: the pieces in their cell colours, the bisectors as dark
/// lines and the sites as black dots.
pub(crate) fn diagram_scene(
    mesh: &Mesh,
    positions: &[glam::DVec3],
    diagram: &gvd::Diagram,
) -> crate::render::Scene {
    use crate::render::{Marker, Scene, Segment, Tri, TriPaint, face_normal, is_closed};
    let colors = cell_colors(diagram);
    let normal_of = |f: halfedge::FaceId| {
        face_normal(&mesh.face_vertices(f).map(|v| positions[v.idx()])).normalize_or_zero()
    };
    let point = |q: u32| diagram.points[q as usize].position(mesh, positions);
    let mut scene = Scene {
        closed: is_closed(mesh.triangles()),
        ..Scene::default()
    };
    for p in &diagram.pieces {
        let [a, b, c] = p.points;
        if a == b || b == c || a == c {
            continue;
        }
        scene.triangles.push(Tri {
            p: p.points.map(point),
            paint: TriPaint::Color(piece_color(p.cell, &colors)),
        });
    }
    for b in &diagram.bisectors {
        for w in b.points.windows(2) {
            let n = normal_of(diagram.points[w[0] as usize].face)
                + normal_of(diagram.points[w[1] as usize].face);
            scene.segments.push(Segment {
                p: [point(w[0]), point(w[1])],
                normal: n,
                color: [30, 30, 30],
                width: 1.6,
            });
        }
    }
    for s in &diagram.sites {
        scene.markers.push(Marker {
            p: s.position(mesh, positions),
            normal: normal_of(s.face),
            color: [0, 0, 0],
            radius: 3.0,
        });
    }
    scene
}

fn check_writable(path: &Path, what: &str) -> anyhow::Result<()> {
    match Format::from_path(path) {
        Some(Format::Obj | Format::Ply | Format::Gltf | Format::Glb) => Ok(()),
        _ => anyhow::bail!(
            "{what} {}: unknown output format (expected .ply, .obj, .gltf or .glb)",
            path.display()
        ),
    }
}

/// The cells as a triangle mesh: one triangle per piece (pieces with a repeated point are
/// skipped), vertices shared by diagram point, with `cell` and colours per face.
fn cells_mesh(
    mesh: &Mesh,
    positions: &[glam::DVec3],
    diagram: &gvd::Diagram,
    colors: &[[u8; 3]],
) -> (Vec<glam::DVec3>, Vec<[u32; 3]>, Attributes) {
    let mut index = vec![u32::MAX; diagram.points.len()];
    let mut out_positions = Vec::new();
    let mut faces = Vec::with_capacity(diagram.pieces.len());
    let mut cells = Vec::with_capacity(diagram.pieces.len());
    let mut face_colors = Vec::with_capacity(diagram.pieces.len());
    for p in &diagram.pieces {
        let [a, b, c] = p.points;
        if a == b || b == c || a == c {
            continue;
        }
        let tri = p.points.map(|q| {
            let slot = &mut index[q as usize];
            if *slot == u32::MAX {
                *slot = out_positions.len() as u32;
                out_positions.push(diagram.points[q as usize].position(mesh, positions));
            }
            *slot
        });
        faces.push(tri);
        face_colors.push(piece_color(p.cell, colors));
        if p.cell == gvd::UNREACHED || p.cell as usize >= colors.len() {
            cells.push(-1);
        } else {
            cells.push(p.cell as i32);
        }
    }
    let attributes = Attributes {
        face_colors: Some(face_colors),
        face_values: vec![("cell".into(), Values::I32(cells))],
        ..Attributes::default()
    };
    (out_positions, faces, attributes)
}

/// What [`write_cells`] wrote.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct CellsWritten {
    /// Triangles (pieces) written.
    pub pieces: usize,
    /// Distinct colours given to cells.
    pub colors: usize,
}

/// Writes a diagram's cells atomically to `path` (format by extension; PLY keeps
/// everything): every piece as a triangle at its 3D position interpolated in `positions`
/// (the mesh file's vertex positions), vertices shared by diagram point, a per-face `cell`
/// property (the site index, -1 where no site reaches) and per-face colours from a greedy
/// colouring of the cell adjacency in site order, so that neighbouring cells never share a
/// colour. Deterministic: the same diagram gives the same bytes.
///
/// # Errors
/// When the file cannot be written (the target is then untouched) or the extension names
/// no writable format.
pub(crate) fn write_cells(
    path: &Path,
    mesh: &Mesh,
    positions: &[glam::DVec3],
    diagram: &gvd::Diagram,
) -> anyhow::Result<CellsWritten> {
    let colors = cell_colors(diagram);
    let (cell_positions, faces, attributes) = cells_mesh(mesh, positions, diagram, &colors);
    write_path(path, &cell_positions, &faces, &attributes)
        .with_context(|| format!("writing the cells to {}", path.display()))?;
    Ok(CellsWritten {
        pieces: faces.len(),
        colors: colors
            .iter()
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
    })
}

/// Runs `icvt voronoi`: options checked, mesh and sites loaded, the diagram computed,
/// the files written, then the report (JSON or text) and the exit code.
pub fn run(args: &VoronoiArgs) -> anyhow::Result<ExitCode> {
    let deadline = crate::input::deadline(args.max_time, std::time::Instant::now())?;
    let view = check_options(args)?;
    let (soup, mesh, geometry, unit) = load_valid(&args.mesh, args.repair)?.into_parts();
    let sites = parse_sites_arg(&args.sites, &mesh, &geometry, args.seed)?;
    let (diagram, times) = compute_diagram(&mesh, &geometry, &sites, deadline).map_err(|e| {
        crate::input::explain_max_time(e, args.max_time, "the propagation or the diagram")
    })?;
    let dual = diagram.dual();
    let positions = soup.positions();
    let written = write_outputs(args, &view, &mesh, &positions, &diagram, &dual)?;
    let areas = CellAreas::of(&diagram, geometry.total_area(), unit);
    let problem_details: Vec<String> = dual
        .problems
        .iter()
        .take(20)
        .map(|p| format!("{p:?}"))
        .collect();
    let summary = Summary {
        sites: sites.len(),
        diagram: &diagram,
        dual: &dual,
        times,
        areas,
        written,
        problem_details: &problem_details,
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report_json(&summary))?);
    } else {
        print_text(args, &mesh, &summary);
    }
    // A dual asked for and written, but not a valid triangulation (or none at all).
    if args.dual.is_some() && !is_triangulation(&dual) {
        eprintln!(
            "warning: the dual written is not a valid manifold triangulation ({} triangles, {} problems; try more sites); exit code 3",
            dual.triangles.len(),
            dual.problems.len()
        );
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}

/// Checks the output names (`--out`, `--dual`, `--preview`) and the view before any work;
/// returns the view.
fn check_options(args: &VoronoiArgs) -> anyhow::Result<crate::render::RenderOptions> {
    check_writable(&args.out, "--out")?;
    if let Some(d) = &args.dual {
        check_writable(d, "--dual")?;
    }
    let view = args.view.options()?;
    if let Some(p) = &args.preview {
        crate::render::check_png(p, "--preview")?;
    }
    Ok(view)
}

/// Wall times of the computation, in seconds.
#[derive(Clone, Copy, Debug)]
struct Times {
    /// Propagation and diagram together.
    total: f64,
    /// The propagation alone.
    propagation: f64,
}

/// The diagram of `sites`: distances propagated with kept windows, then the diagram
/// extracted from them.
fn compute_diagram(
    mesh: &Mesh,
    geometry: &halfedge::IntrinsicGeometry,
    sites: &[halfedge::SurfacePoint],
    deadline: Option<std::time::Instant>,
) -> anyhow::Result<(gvd::Diagram, Times)> {
    let start = std::time::Instant::now();
    let options = ich::Options {
        keep_windows: true,
        deadline,
        ..Default::default()
    };
    let field = ich::GeodesicSolver::new(mesh, geometry)
        .solve(sites, &options)
        .context("propagating distances from the sites")?;
    let propagation = start.elapsed().as_secs_f64();
    let diagram_options = gvd::Options {
        deadline,
        ..gvd::Options::default()
    };
    let diagram = gvd::compute(mesh, geometry, &field, &diagram_options)
        .context("extracting the Voronoi diagram")?;
    let total = start.elapsed().as_secs_f64();
    drop(field);
    Ok((diagram, Times { total, propagation }))
}

/// Writes the cells (`--out`) and, when asked for, the dual (`--dual`) and the preview.
fn write_outputs(
    args: &VoronoiArgs,
    view: &crate::render::RenderOptions,
    mesh: &Mesh,
    positions: &[glam::DVec3],
    diagram: &gvd::Diagram,
    dual: &gvd::Dual,
) -> anyhow::Result<CellsWritten> {
    let written = write_cells(&args.out, mesh, positions, diagram)?;
    if let Some(path) = &args.dual {
        let site_positions: Vec<_> = diagram
            .sites
            .iter()
            .map(|s| s.position(mesh, positions))
            .collect();
        write_path(
            path,
            &site_positions,
            &dual.triangles,
            &Attributes::default(),
        )
        .with_context(|| format!("writing the dual to {}", path.display()))?;
    }
    if let Some(p) = &args.preview {
        crate::render::preview(p, &diagram_scene(mesh, positions, diagram), view)?;
    }
    Ok(written)
}

/// The cells' areas in the file's units (`unit` is 1 but for extreme scales).
#[derive(Clone, Copy, Debug)]
struct CellAreas {
    min: f64,
    max: f64,
    sum: f64,
    /// The mesh's area.
    mesh: f64,
}

impl CellAreas {
    /// The areas of the diagram's cells, the mesh's being `mesh_area` (in units of `unit`).
    fn of(diagram: &gvd::Diagram, mesh_area: f64, unit: f64) -> CellAreas {
        let areas: Vec<f64> = diagram.cells.iter().map(|c| c.area * unit * unit).collect();
        CellAreas {
            min: areas.iter().copied().fold(f64::INFINITY, f64::min),
            max: areas.iter().copied().fold(0.0, f64::max),
            sum: areas.iter().sum(),
            mesh: mesh_area * unit * unit,
        }
    }
}

/// What the report says: the diagram, its dual and what was written.
struct Summary<'a> {
    /// The number of sites given.
    sites: usize,
    diagram: &'a gvd::Diagram,
    dual: &'a gvd::Dual,
    times: Times,
    areas: CellAreas,
    written: CellsWritten,
    /// The dual's first 20 problems, as `{:?}` prints them.
    problem_details: &'a [String],
}

/// The report of `--json`.
fn report_json(s: &Summary<'_>) -> serde_json::Value {
    let (diagram, dual, areas) = (s.diagram, s.dual, &s.areas);
    let (time_s, propagation_s) = (s.times.total, s.times.propagation);
    json!({
        "sites": s.sites,
        "time_s": time_s,
        "propagation_s": propagation_s,
        "diagram_s": time_s - propagation_s,
        "non_disk_cells": diagram.non_disk_cells(),
        "empty_cells": diagram.empty_cells(),
        "coincident_sites": diagram.coincident_sites,
        "dual": {
            "vertices": dual.vertices,
            "faces": dual.triangles.len(),
            "edges": dual.edges,
            "genus": dual.genus,
            "manifold": dual.manifold,
            "closed": dual.closed,
            "components": dual.components,
            "euler_characteristic": dual.euler_characteristic,
            "problems": dual.problems.len(),
            "problem_details": s.problem_details,
        },
        "cells": {
            "count": diagram.cells.len(),
            "area_min": areas.min,
            "area_max": areas.max,
            "area_sum": areas.sum,
            "mesh_area": areas.mesh,
        },
        "stats": {
            "mixed_faces": diagram.stats.mixed_faces,
            "splits": diagram.stats.splits,
            "approximate_triangles": diagram.stats.approximate_triangles,
        },
        "pieces": s.written.pieces,
        "branch_points": diagram.branch_points.len(),
        "colors": s.written.colors,
    })
}

/// The text summary on stdout.
fn print_text(args: &VoronoiArgs, mesh: &Mesh, s: &Summary<'_>) {
    let (diagram, dual, areas) = (s.diagram, s.dual, &s.areas);
    let (time_s, propagation_s) = (s.times.total, s.times.propagation);
    let (area_min, area_max, area_sum) = (areas.min, areas.max, areas.sum);
    let non_disk = diagram.non_disk_cells();
    let empty = diagram.empty_cells();
    let list = |v: &[u32]| {
        let shown: Vec<String> = v.iter().take(10).map(u32::to_string).collect();
        let more = if v.len() > 10 { ", ..." } else { "" };
        format!("{}{more}", shown.join(", "))
    };
    outln!(
        "{}: {} sites on {} vertices, {} faces",
        args.mesh.display(),
        s.sites,
        mesh.n_vertices(),
        mesh.n_faces()
    );
    outln!(
        "cells       area min {area_min:.6e}, max {area_max:.6e}, sum {area_sum:.6e} \
         (mesh {:.6e})",
        areas.mesh
    );
    if !empty.is_empty() {
        outln!("empty cells {} ({})", empty.len(), list(&empty));
    }
    if !non_disk.is_empty() {
        outln!("not disks   {} ({})", non_disk.len(), list(&non_disk));
    }
    if !diagram.coincident_sites.is_empty() {
        outln!(
            "coincident  {} pairs of sites",
            diagram.coincident_sites.len()
        );
    }
    let shape = match (dual.manifold, dual.closed, dual.genus) {
        (true, true, Some(g)) => format!("closed manifold, genus {g}"),
        (true, false, _) => "manifold with boundary".to_string(),
        (true, true, None) => "manifold".to_string(),
        (false, ..) => "NOT a manifold".to_string(),
    };
    outln!(
        "dual        {} vertices, {} triangles, {} edges: {shape}",
        dual.vertices,
        dual.triangles.len(),
        dual.edges
    );
    if !dual.problems.is_empty() {
        outln!("problems    {}:", dual.problems.len());
        for p in s.problem_details.iter().take(5) {
            outln!("  {p}");
        }
    }
    outln!(
        "time        {time_s:.3} s (propagation {propagation_s:.3} s, diagram {:.3} s; \
         {} mixed faces, {} splits, {} approximate triangles)",
        time_s - propagation_s,
        diagram.stats.mixed_faces,
        diagram.stats.splits,
        diagram.stats.approximate_triangles
    );
    outln!(
        "wrote       {} ({} pieces, {} colours)",
        args.out.display(),
        s.written.pieces,
        s.written.colors
    );
    if let Some(d) = &args.dual {
        outln!("wrote       {}", d.display());
    }
    if let Some(p) = &args.preview {
        outln!("wrote       {}", p.display());
    }
}

/// Whether a dual is what `--dual` and `icvt remesh` promise: triangles, and no problem
/// (every cell a disk, every edge and vertex manifold).
pub(crate) fn is_triangulation(dual: &gvd::Dual) -> bool {
    dual.problems.is_empty() && !dual.triangles.is_empty()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_colours_separate_neighbours_even_beyond_the_palette() {
        // A wheel: hub 0 adjacent to 20 rim cells in a cycle, plus a 14-clique.
        let n = 21 + 14;
        let mut adj = vec![Vec::new(); n];
        let mut link = |a: usize, b: usize| {
            adj[a].push(b as u32);
            adj[b].push(a as u32);
        };
        for i in 1..=20 {
            link(0, i);
            link(i, if i == 20 { 1 } else { i + 1 });
        }
        for a in 21..n {
            for b in a + 1..n {
                link(a, b);
            }
        }
        let c = gvd::greedy_coloring(&adj, PALETTE.len());
        assert_eq!(c, gvd::greedy_coloring(&adj, PALETTE.len()));
        let mut extra = Vec::new();
        let rgb: Vec<[u8; 3]> = c.iter().map(|&k| color(k, &mut extra)).collect();
        for (a, ns) in adj.iter().enumerate() {
            for &b in ns {
                assert_ne!(rgb[a], rgb[b as usize], "{a} {b}");
            }
        }
        assert_eq!(c[0], 0);
        assert!(c.iter().max().copied() == Some(13));
    }
}
