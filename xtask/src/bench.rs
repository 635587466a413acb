//! `cargo xtask bench`: the whole-pipeline figures of docs/BENCHMARKS.md, measured by the
//! release `icvt` binary on the shared meshes.
//!
//! Geodesics: `icvt geodesic MESH --source v:0 --json` (single source, all vertices, no
//! windows kept) on horse and turbineblade, the `time_s` it reports. Remeshing: `icvt
//! remesh MESH --sites N --max-iter K --report R.json --quiet` (L-BFGS, random start, seed
//! 0; K = 35 by default, vorpalite's fixed 5 + 30) on the meshes and site counts of
//! `../shared/ANCHORS.md`'s vorpalite table, with the wall time measured around the process
//! and the quality, genus and manifold flag read from the report. Prints Markdown tables.

use anyhow::{Context, Result, ensure};
use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

/// Options of `cargo xtask bench`.
pub struct BenchOptions {
    /// Folder of the shared meshes.
    pub meshes: Option<PathBuf>,
    /// Remesh iterations.
    pub iters: usize,
    /// Only two small remesh cases and no geodesic run.
    pub quick: bool,
}

/// Builds `icvt` and runs the benchmarks.
pub fn run(options: &BenchOptions) -> Result<()> {
    let root = crate::gallery::root();
    let icvt = crate::gallery::build_icvt(&root)?;
    let meshes = options
        .meshes
        .clone()
        .unwrap_or_else(|| root.join("../shared/meshes"));
    ensure!(
        meshes.is_dir(),
        "{} not found (give --meshes DIR)",
        meshes.display()
    );
    let tmp = std::env::temp_dir().join(format!("icvt-bench-{}", std::process::id()));
    std::fs::create_dir_all(&tmp)?;

    if !options.quick {
        println!("| mesh | single-source geodesic s (icvt's time_s) |");
        println!("|---|---:|");
        for name in ["horse", "turbineblade"] {
            let mesh = meshes.join(format!("{name}.obj"));
            let out = Command::new(&icvt)
                .args([
                    "geodesic",
                    &mesh.display().to_string(),
                    "--source",
                    "v:0",
                    "--json",
                ])
                .output()
                .context("running icvt geodesic")?;
            ensure!(out.status.success(), "icvt geodesic failed on {name}");
            let v: Value = serde_json::from_slice(&out.stdout)?;
            println!(
                "| {name} | {:.3} |",
                v["time_s"].as_f64().unwrap_or(f64::NAN)
            );
        }
        println!();
    }

    let cases: &[(&str, usize)] = if options.quick {
        &[("bunny", 500), ("kitten", 500)]
    } else {
        &[
            ("bunny", 500),
            ("bunny", 1500),
            ("kitten", 500),
            ("kitten", 1500),
            ("fertility", 500),
            ("fertility", 1500),
            ("eight", 500),
            ("eight", 1500),
            ("spot", 1500),
            ("rocker_arm", 1500),
        ]
    };
    println!(
        "| mesh | sites | wall s | s / iteration | Q_avg | Q_min | min angle | mean min | valence ≠ 6 | genus out | manifold |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|");
    for &(name, n) in cases {
        let mesh = meshes.join(format!("{name}.obj"));
        let report = tmp.join(format!("{name}_{n}.json"));
        let out = tmp.join(format!("{name}_{n}.obj"));
        let t = Instant::now();
        let status = Command::new(&icvt)
            .args([
                "remesh",
                &mesh.display().to_string(),
                "--sites",
                &n.to_string(),
                "--max-iter",
                &options.iters.to_string(),
                // Exactly N iterations, like the peers' fixed counts.
                "--plateau",
                "0",
                "--out",
                &out.display().to_string(),
                "--report",
                &report.display().to_string(),
                "--quiet",
            ])
            .status()
            .context("running icvt remesh")?;
        let wall = t.elapsed().as_secs_f64();
        ensure!(
            status.code() == Some(0) || status.code() == Some(3),
            "icvt remesh failed on {name} with {n} sites"
        );
        let r: Value = serde_json::from_str(&std::fs::read_to_string(&report)?)?;
        let q = &r["quality"];
        let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
        println!(
            "| {name} | {n} | {wall:.2} | {:.3} | {:.3} | {:.3} | {:.1} | {:.1} | {} | {} | {} |",
            f(&r["time_s"]["per_iteration_mean"]),
            f(&q["q_avg"]),
            f(&q["q_min"]),
            f(&q["angle_min_deg"]),
            f(&q["angle_avg_deg"]),
            q["irregular_vertices"],
            r["output"]["genus"],
            if r["output"]["manifold"] == true {
                "yes"
            } else {
                "no"
            }
        );
    }
    let _ = std::fs::remove_dir_all(&tmp);
    Ok(())
}
