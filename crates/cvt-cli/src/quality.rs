//! `icvt quality`: triangle quality statistics of a mesh (the paper's Section 5.2 metrics).

use crate::input::load_valid;
use clap::Args;
use cvt_opt::quality::mesh_quality;
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `icvt quality`.
#[derive(Args, Debug)]
pub struct QualityArgs {
    /// Mesh file (.obj, .off, .ply, .stl, .gltf, .glb).
    pub mesh: PathBuf,
    /// Print one JSON object `{"quality": {...}, "vertices": N, "faces": M}` instead of text.
    #[arg(long)]
    pub json: bool,
    /// Repair the mesh first (see `icvt info --repair`) and measure the repaired mesh.
    #[arg(long)]
    pub repair: bool,
}

/// Runs `icvt quality`.
pub fn run(args: &QualityArgs) -> anyhow::Result<ExitCode> {
    let soup = load_valid(&args.mesh, args.repair)?.soup;
    let positions: Vec<[f64; 3]> = soup.positions().iter().map(|p| p.to_array()).collect();
    let q = mesh_quality(&positions, &soup.faces);
    if args.json {
        let report = json!({
            "quality": q,
            "vertices": soup.n_vertices(),
            "faces": soup.faces.len(),
        });
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        outln!("file                  {}", args.mesh.display());
        outln!(
            "vertices              {} (faces {})",
            soup.n_vertices(),
            soup.faces.len()
        );
        outln!("triangles             {}", q.triangles);
        outln!("Q min                 {:.6}", q.q_min);
        outln!("Q avg                 {:.6}", q.q_avg);
        outln!("min angle             {:.4} deg", q.angle_min_deg);
        outln!(
            "avg min angle         {:.4} deg (mean of each triangle's smallest angle)",
            q.angle_avg_deg
        );
        outln!(
            "min angle < 30 deg    {:.2}% of triangles",
            q.pct_angle_below_30
        );
        outln!(
            "irregular vertices    {} (interior, valence != 6)",
            q.irregular_vertices
        );
    }
    Ok(ExitCode::SUCCESS)
}
