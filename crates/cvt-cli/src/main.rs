//! `icvt`: exact geodesics, geodesic Voronoi diagrams and intrinsic CVT remeshing on
//! triangle meshes. This binary is the only place the stages are glued together; each
//! stage is a library crate usable on its own.

#[macro_use]
mod output;

mod geodesic;
mod info;
mod input;
mod plot;
mod quality;
mod remesh;
mod render;
mod render_cmd;
mod sites;
mod voronoi;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Exact geodesics and intrinsic centroidal Voronoi tessellation on triangle meshes.
#[derive(Parser, Debug)]
#[command(name = "icvt", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Mesh statistics and validation: vertices, faces, components, boundary loops,
    /// genus, Euler characteristic, bounding box, edge lengths, and every problem found.
    /// Exits with code 1 when the mesh is not a valid manifold triangle mesh.
    Info(info::InfoArgs),
    /// Exact geodesic distances from one or more surface points to every vertex (and to
    /// any points asked with --at), each vertex labelled with its nearest source.
    Geodesic(geodesic::GeodesicArgs),
    /// Triangle quality: Q = 2√3·S/(p·h) (min and mean), smallest angles, the share of
    /// triangles with an angle below 30° and the number of irregular (valence ≠ 6) interior
    /// vertices. The mesh must be valid (see `icvt info`).
    Quality(quality::QualityArgs),
    /// The exact geodesic Voronoi diagram of sites (a sites file or a number of random
    /// sites): the cells as coloured pieces (PLY with a per-face `cell` property), the dual
    /// triangulation (OBJ), and a report of non-disk and empty cells, coincident sites and
    /// the dual's genus and manifold problems. Exits 0 even when the dual is not a manifold.
    Voronoi(voronoi::VoronoiArgs),
    /// Isotropic (or density-adapted) remeshing by intrinsic CVT: sites optimised on the
    /// surface by L-BFGS (default) or Lloyd on exact geodesic Voronoi cells, output the
    /// dual triangulation. Exit code 0 when the output is a valid manifold dual, 3 when
    /// it was written but has problems (non-disk cells, non-manifold edges: see the
    /// report), 1 on errors.
    Remesh(Box<remesh::RemeshArgs>),
    /// A picture (PNG) of any mesh, drawn offscreen: the surface shaded with a headlight,
    /// in the file's colours (PLY vertex or face colours), or a per-vertex scalar from
    /// --scalar as a colour map with iso-lines, or plain grey; optionally its wireframe.
    Render(render_cmd::RenderArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info(args) => info::run(&args),
        Command::Geodesic(args) => geodesic::run(&args),
        Command::Quality(args) => quality::run(&args),
        Command::Voronoi(args) => voronoi::run(&args),
        Command::Remesh(args) => remesh::run(&args),
        Command::Render(args) => render_cmd::run(&args),
    };
    match result {
        Ok(code) => code,
        Err(e) if output::is_broken_pipe(&e) => ExitCode::from(output::BROKEN_PIPE),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
