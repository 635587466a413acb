//! `icvt info`: statistics and validation of a mesh file.

use crate::input::{Loaded, load};
use clap::Args;
use serde_json::{Value, json};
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
}

/// Runs `icvt info`; exit code 1 when the mesh is not valid.
pub fn run(args: &InfoArgs) -> anyhow::Result<ExitCode> {
    let loaded = load(&args.mesh, args.repair);
    let report = report_json(&args.mesh, &loaded);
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

fn report_json(path: &std::path::Path, loaded: &Loaded) -> Value {
    let ins = &loaded.inspection;
    let mut problems: Vec<Value> = ins
        .problems
        .iter()
        .map(|p| {
            json!({
                "kind": p.kind.name(),
                "severity": if p.kind.is_error() { "error" } else { "warning" },
                "count": p.count,
                "first": p.first,
                "first_element": if p.kind.first_is_vertex() { "vertex" } else { "face" },
                "line": p.line,
                "message": p.message,
            })
        })
        .collect();
    if let Some(e) = &loaded.read_error {
        problems.push(json!({
            "kind": e.kind_name(),
            "severity": "error",
            "count": 1,
            "first": e.line(),
            "first_element": "line",
            "line": e.line(),
            "message": e.to_string(),
        }));
    }
    let parsed = loaded.soup.is_some();
    let opt = |v: Value| if parsed { v } else { Value::Null };
    let bbox = ins.bbox.as_ref().map(|(lo, hi)| {
        let diag = lo
            .iter()
            .zip(hi)
            .map(|(a, b)| (b - a) * (b - a))
            .sum::<f64>()
            .sqrt();
        json!({"min": lo, "max": hi, "diagonal": diag})
    });
    let soup = loaded.soup.as_ref();
    let mut report = json!({
        "file": path.display().to_string(),
        "vertices": opt(json!(ins.vertices)),
        "faces": opt(json!(ins.faces)),
        "dimension": soup.map(|s| s.dim),
        "referenced_vertices": opt(json!(ins.referenced_vertices)),
        "edges": opt(json!(ins.edges)),
        "boundary_edges": opt(json!(ins.boundary_edges)),
        "components": opt(json!(ins.components.len())),
        "boundary_loops": opt(json!(ins.boundary_loops)),
        "euler_characteristic": opt(json!(ins.euler_characteristic)),
        "genus": ins.genus,
        "manifold": loaded.mesh.is_some(),
        "component_list": ins.components.iter().map(|c| json!({
            "vertices": c.vertices, "edges": c.edges, "faces": c.faces,
            "boundary_edges": c.boundary_edges, "boundary_loops": c.boundary_loops,
            "euler_characteristic": c.euler_characteristic, "genus": c.genus,
        })).collect::<Vec<_>>(),
        "bbox": bbox,
        "edge_length": ins.edge_lengths.map(|l| json!({
            "min": l.min, "median": l.median, "mean": l.mean, "max": l.max
        })),
        "triangulated_polygons": soup
            .and_then(|s| s.provenance.as_ref())
            .map(|p| p.triangulated_polygons),
        "area": loaded.mesh.as_ref().map(|(_, g)| g.total_area()),
        "problems": problems,
    });
    if let Some(r) = &loaded.repair {
        report["repair"] = json!({
            "changes": r.changes.len(),
            "list": r.changes.iter().map(|c| c.to_string()).collect::<Vec<_>>(),
        });
    }
    report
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
