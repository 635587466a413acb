//! `icvt geodesic`: output formats, point queries and errors, on the committed fixtures.

use serde_json::Value;
use std::path::Path;

mod common;
use common::icvt;
use test_support::{fixture_path, require_shared};

#[test]
fn geodesic_writes_csv_with_nearest_source_and_answers_point_queries_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("d.csv");
    let grid = fixture_path("flat_grid.obj");
    // Vertex j*17+i is (i/16, j/16, 0).
    let (code, stdout, stderr) = icvt(&[
        "geodesic",
        grid.to_str().unwrap(),
        "--source",
        "v:0",
        "--source",
        "v:288",
        "--at",
        "v:16",
        "--at",
        "f:0:0.5,0.5,0",
        "--json",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let r: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(r["vertices"], 289);
    // The corners (1,0) and (0,1) are farthest from both sources.
    assert!((r["max_distance"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert!(r["time_s"].as_f64().unwrap() >= 0.0);
    let at = r["at"].as_array().unwrap();
    assert_eq!(at.len(), 2);
    assert!((at[0]["distance"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert_eq!(at[0]["source"], 0); // (1,0): distance 1 to both; the lower index wins
    assert!((at[1]["distance"].as_f64().unwrap() - 1.0 / 32.0).abs() < 1e-12);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("vertex,distance,source"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 289);
    assert_eq!(rows[0], vec!["0", "0", "0"]);
    assert_eq!(rows[288], vec!["288", "0", "1"]);
    let d: f64 = rows[18][1].parse().unwrap(); // (1/16, 1/16)
    assert!((d - 2f64.sqrt() / 16.0).abs() < 1e-15);
}

#[test]
fn geodesic_writes_ply_with_distance_and_source_properties() {
    let dir = tempfile::tempdir().unwrap();
    let ply = dir.path().join("d.ply");
    let (code, _, stderr) = icvt(&[
        "geodesic",
        fixture_path("icosphere.obj").to_str().unwrap(),
        "--source",
        "f:3:0.2,0.3,0.5",
        "--out",
        ply.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let bytes = std::fs::read(&ply).unwrap();
    let header = String::from_utf8_lossy(&bytes[..400.min(bytes.len())]).into_owned();
    assert!(header.contains("property double distance"), "{header}");
    assert!(header.contains("property int source"), "{header}");
    let soup = halfedge::io::read_path(&ply).unwrap();
    assert_eq!(soup.n_vertices(), 642);
}

#[test]
fn unreached_vertices_are_inf_with_source_minus_one() {
    // Two copies of a tetrahedron-like patch: build a two-component OBJ.
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("two.obj");
    std::fs::write(
        &obj,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 0 0\nv 6 0 0\nv 5 1 0\nf 1 2 3\nf 4 5 6\n",
    )
    .unwrap();
    let csv = dir.path().join("d.csv");
    let (code, stdout, stderr) = icvt(&[
        "geodesic",
        obj.to_str().unwrap(),
        "--source",
        "v:0",
        "--at",
        "f:1:0.3,0.3,0.4",
        "--json",
        "--out",
        csv.to_str().unwrap(),
    ]);
    // Written and right, but not complete: exit code 3, with a warning.
    assert_eq!(code, 3, "{stderr}");
    assert!(
        stderr.contains("3 of 6 vertices and 1 of 1 asked points are unreached"),
        "{stderr}"
    );
    let r: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(r["at"][0]["distance"], Value::Null);
    assert_eq!(r["at"][0]["source"], -1);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.contains("\n3,inf,-1\n"), "{text}");
}

#[test]
fn bad_sources_and_broken_meshes_are_named_errors_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d.csv");
    let grid = fixture_path("flat_grid.obj");
    for spec in [
        "v:999",
        "f:0:0.5,0.6,0.2",
        "x:1",
        "f:0:a,b,c",
        "f:5000:1,0,0",
    ] {
        let (code, _, stderr) = icvt(&[
            "geodesic",
            grid.to_str().unwrap(),
            "--source",
            spec,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 1, "{spec}");
        assert!(stderr.contains(spec), "{spec}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!out.exists(), "no output on error");
    }
    let (code, _, stderr) = icvt(&[
        "geodesic",
        fixture_path("broken_nonmanifold_edge.obj")
            .to_str()
            .unwrap(),
        "--source",
        "v:0",
    ]);
    assert_eq!(code, 1);
    assert!(stderr.contains("non manifold edge"), "{stderr}");
}

#[test]
fn messy_suzanne_is_a_clear_error_and_runs_after_explicit_repair() {
    let Some(shared) = require_shared("meshes/suzanne_messy.obj") else {
        return;
    };
    let mesh = shared.join("meshes/suzanne_messy.obj");
    let (code, _, stderr) = icvt(&["geodesic", mesh.to_str().unwrap(), "--source", "v:0"]);
    assert_eq!(code, 1);
    assert!(stderr.contains("non manifold edge"), "{stderr}");
    let (code, stdout, stderr) = icvt(&[
        "geodesic",
        mesh.to_str().unwrap(),
        "--repair",
        "--source",
        "v:0",
        "--json",
    ]);
    // Several components after repair and one source: the others unreached, exit code 3.
    assert_eq!(code, 3, "{stderr}");
    assert!(!stderr.contains("panicked"));
    let r: Value = serde_json::from_str(&stdout).unwrap();
    let max = r["max_distance"].as_f64().unwrap();
    assert!(max > 0.0 && max < 10.0, "{max}");
    // Several components after repair: the others are unreached, not at distance 0.
    assert!(r["unreached_vertices"].as_u64().unwrap() > 0);
}

/// `--parts`: a run split into 3 parts writes the distances of one run (to 1e-12) and
/// answers the same point query; more parts than allowed is an error naming the limit.
#[test]
fn geodesic_parts_split_the_run_without_changing_distances_and_reject_too_many() {
    let dir = tempfile::tempdir().unwrap();
    let torus = fixture_path("torus.obj");
    let run = |parts: &str, out: &Path| {
        let mut args = vec!["geodesic", torus.to_str().unwrap()];
        let sources: Vec<String> = (0..12).map(|i| format!("v:{}", i * 37)).collect();
        for s in &sources {
            args.extend(["--source", s.as_str()]);
        }
        args.extend(["--at", "f:5:0.2,0.3,0.5", "--json", "--parts", parts]);
        args.extend(["--out", out.to_str().unwrap()]);
        let (code, stdout, stderr) = icvt(&args);
        assert_eq!(code, 0, "{stderr}");
        let r: Value = serde_json::from_str(&stdout).unwrap();
        let text = std::fs::read_to_string(out).unwrap();
        let d: Vec<f64> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
            .collect();
        (d, r["at"][0]["distance"].as_f64().unwrap())
    };
    let (one, at_one) = run("1", &dir.path().join("one.csv"));
    let (split, at_split) = run("3", &dir.path().join("split.csv"));
    assert_eq!(one.len(), split.len());
    for (v, (a, b)) in split.iter().zip(&one).enumerate() {
        assert!(
            (a - b).abs() <= 1e-12 * b.max(1.0),
            "vertex {v}: {a} split, {b} one run"
        );
    }
    assert!((at_split - at_one).abs() <= 1e-12 * at_one.max(1.0));
    let (code, _, stderr) = icvt(&[
        "geodesic",
        torus.to_str().unwrap(),
        "--source",
        "v:0",
        "--parts",
        "1000",
    ]);
    assert_ne!(code, 0);
    assert!(stderr.contains("--parts 1000: at most 32"), "{stderr}");
}
