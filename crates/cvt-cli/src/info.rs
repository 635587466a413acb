//! `icvt info`: statistics and validation of a mesh file.

use crate::input::{Loaded, load};
use clap::Args;
use halfedge::info::MeshReport;
use serde_json::Value;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `icvt info`.
#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Mesh file (.obj, .off, .ply, .stl, .gltf, .glb).
    pub mesh: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Repair first (weld duplicate positions, drop degenerate and duplicate faces, split
    /// non-manifold vertices, drop unreferenced vertices), listing every change.
    #[arg(long)]
    pub repair: bool,
    /// Also count the creases that `icvt remesh --creases ANGLE` would find: edges whose two
    /// faces' normals differ by more than ANGLE degrees, chained into curves (ends where one
    /// or three or more meet are corners). Every curve is counted here; the remesh drops
    /// those shorter than 3 output edges. `off` (the default): not counted.
    #[arg(long, value_name = "ANGLE|off", default_value = "off", value_parser = crate::remesh::parse_crease_angle)]
    pub creases: crate::remesh::CreaseAngle,
}

/// Runs `icvt info`; exit code 1 when the mesh is not valid.
pub fn run(args: &InfoArgs) -> anyhow::Result<ExitCode> {
    let loaded = load(&args.mesh, args.repair);
    // Through a `serde_json::Value`, whose object keys are sorted: the report's form since
    // before the report was typed.
    let mut report = serde_json::to_value(report(&args.mesh, &loaded))?;
    if let (Some(angle), Some((mesh, geometry)), Some(soup)) =
        (args.creases.0, &loaded.mesh, &loaded.soup)
        && let Some(r) = report.as_object_mut()
    {
        let b = cvt_opt::boundary::Boundary::new(mesh, geometry, 0.0, 180.0).with_creases(
            mesh,
            geometry,
            &soup.positions(),
            angle,
            0.0,
        );
        r.insert(
            "creases".into(),
            serde_json::json!({"angle_deg": angle, "edges": b.n_crease_edges(),
                               "curves": b.n_creases(), "corners": b.crease_corners().count()}),
        );
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_text(&report);
    }
    if loaded.mesh.is_some() {
        Ok(ExitCode::SUCCESS)
    } else {
        for line in loaded.error_lines() {
            eprintln!("error: {}: {line}", args.mesh.display());
        }
        if !args.repair && loaded.read_error.is_none() {
            eprintln!("hint: `icvt info --repair` shows what an explicit repair would change");
        }
        Ok(ExitCode::from(1))
    }
}

/// The typed report ([`MeshReport`]) on what [`load`] gave.
fn report(path: &std::path::Path, loaded: &Loaded) -> MeshReport {
    let report = MeshReport::new(
        path.display().to_string(),
        loaded.soup.as_ref(),
        &loaded.inspection,
        loaded.repair.as_ref(),
        loaded.mesh.as_ref().map(|(_, g)| g),
    );
    match &loaded.read_error {
        Some(e) => report.with_read_error(e),
        None => report,
    }
}

fn print_text(r: &Value) {
    let s = |k: &str| match &r[k] {
        Value::Null => "-".to_string(),
        v => v.to_string(),
    };
    outln!("file                  {}", r["file"].as_str().unwrap_or(""));
    outln!(
        "vertices              {} (referenced {})",
        s("vertices"),
        s("referenced_vertices")
    );
    outln!("faces                 {}", s("faces"));
    outln!(
        "edges                 {} (boundary {})",
        s("edges"),
        s("boundary_edges")
    );
    outln!("components            {}", s("components"));
    outln!("boundary loops        {}", s("boundary_loops"));
    outln!("euler characteristic  {}", s("euler_characteristic"));
    outln!("genus                 {}", s("genus"));
    outln!("manifold              {}", s("manifold"));
    if let Some(d) = r["dimension"].as_u64().filter(|&d| d != 3) {
        outln!("dimension             {d}");
    }
    if let Value::Object(b) = &r["bbox"] {
        outln!("bbox min              {}", b["min"]);
        outln!("bbox max              {}", b["max"]);
        outln!("bbox diagonal         {}", b["diagonal"]);
    }
    if let Value::Object(l) = &r["edge_length"] {
        outln!(
            "edge length           min {} median {} mean {} max {}",
            l["min"],
            l["median"],
            l["mean"],
            l["max"]
        );
    }
    if let Some(a) = r["area"].as_f64() {
        outln!("area                  {a}");
    }
    if let Some(n) = r["triangulated_polygons"].as_u64().filter(|&n| n > 0) {
        outln!("triangulated polygons {n} (fan from the first corner)");
    }
    if let Value::Object(rep) = &r["repair"] {
        outln!("repair                {} changes", rep["changes"]);
        for c in rep["list"].as_array().into_iter().flatten() {
            outln!("  {}", c.as_str().unwrap_or(""));
        }
    }
    if let Value::Object(c) = &r["creases"] {
        outln!(
            "creases               {} edges, {} curves, {} corners (above {} degrees)",
            c["edges"],
            c["curves"],
            c["corners"],
            c["angle_deg"]
        );
    }
    let problems = r["problems"].as_array().cloned().unwrap_or_default();
    if problems.is_empty() {
        outln!("problems              none");
    } else {
        outln!("problems");
        for p in problems {
            outln!(
                "  {:7} {}",
                p["severity"].as_str().unwrap_or(""),
                p["message"].as_str().unwrap_or("")
            );
        }
    }
}
