//! Extreme but finite scales: a mesh multiplied by any tenth power from 1e-150 to 1e150
//! (geodesics), by any 2^(50 k) from 2^-450 to 2^450 (remeshes, to the bit) or by 1e±100
//! (Voronoi areas, remeshes), gives the unit-scale
//! answer, scaled — never a silently wrong one (geodesic distances, Voronoi areas, remesh
//! quality and topology).

use serde_json::Value;
use std::path::{Path, PathBuf};

mod common;
use common::icvt;
use test_support::fixture_path;

/// The torus fixture with every coordinate multiplied by `s`, written into `dir`.
fn scaled_torus(dir: &Path, s: f64) -> PathBuf {
    let text = std::fs::read_to_string(fixture_path("torus.obj")).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        match line.strip_prefix("v ") {
            Some(rest) => {
                let x: Vec<f64> = rest
                    .split_whitespace()
                    .map(|t| t.parse::<f64>().unwrap() * s)
                    .collect();
                out += &format!("v {:e} {:e} {:e}\n", x[0], x[1], x[2]);
            }
            None => {
                out += line;
                out.push('\n');
            }
        }
    }
    let p = dir.join(format!("torus_{}.obj", s.to_bits()));
    std::fs::write(&p, out).unwrap();
    p
}

fn json(args: &[&str]) -> Value {
    let (code, stdout, stderr) = icvt(args);
    assert_eq!(code, 0, "{args:?}: {stderr}");
    serde_json::from_str(&stdout).unwrap()
}

fn report(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn geodesics_at_every_tenth_power_from_1e_minus150_to_1e150_are_the_unit_answer_scaled() {
    let dir = tempfile::tempdir().unwrap();
    let geodesic = |mesh: &Path| {
        json(&[
            "geodesic",
            mesh.to_str().unwrap(),
            "--source",
            "v:0",
            "--source",
            "f:100:0.2,0.3,0.5",
            "--at",
            "f:333:0.6,0.2,0.2",
            "--json",
        ])
    };
    let unit = geodesic(&scaled_torus(dir.path(), 1.0));
    for k in (-150..=150).step_by(10) {
        let s = format!("1e{k}").parse::<f64>().unwrap();
        let r = geodesic(&scaled_torus(dir.path(), s));
        assert_eq!(r["unreached_vertices"], 0, "scale {s:e}");
        let (a, b) = (
            r["max_distance"].as_f64().unwrap() / s,
            unit["max_distance"].as_f64().unwrap(),
        );
        assert!(
            (a / b - 1.0).abs() < 1e-9,
            "scale {s:e}: max distance {a} vs {b}"
        );
        let (a, b) = (
            r["at"][0]["distance"].as_f64().unwrap() / s,
            unit["at"][0]["distance"].as_f64().unwrap(),
        );
        assert!((a / b - 1.0).abs() < 1e-9, "scale {s:e}: at {a} vs {b}");
        assert_eq!(r["at"][0]["source"], unit["at"][0]["source"]);
    }
}

#[test]
fn remesh_and_voronoi_at_extreme_scales_match_the_unit_run() {
    let dir = tempfile::tempdir().unwrap();
    let remesh = |mesh: &Path, tag: &str| {
        let out = dir.path().join(format!("{tag}.obj"));
        let rep = dir.path().join(format!("{tag}.json"));
        let (code, _, stderr) = icvt(&[
            "remesh",
            mesh.to_str().unwrap(),
            "--sites",
            "120",
            "--max-iter",
            "10",
            "--out",
            out.to_str().unwrap(),
            "--report",
            rep.to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(code, 0, "{tag}: {stderr}");
        report(&rep)
    };
    let unit = remesh(&scaled_torus(dir.path(), 1.0), "unit");
    // Power-of-two scales are exact: the same run to the bit, from 2^-450 to 2^450 (those
    // within 2^±60 are computed at their scale, the others on a copy scaled back).
    for k in (-450..=450).step_by(50).chain([30, 332, -332]) {
        let (s, tag) = (2f64.powi(k), format!("two_to_{k}"));
        let tag = tag.as_str();
        let r = remesh(&scaled_torus(dir.path(), s), tag);
        assert_eq!(r["energy"], unit["energy"], "{tag}");
        assert_eq!(r["quality"]["q_avg"], unit["quality"]["q_avg"], "{tag}");
        assert_eq!(r["output"]["faces"], unit["output"]["faces"], "{tag}");
    }
    // Powers of ten round every coordinate (1e-16 relative), and ten iterations amplify
    // that: the same topology and iteration count, the quality within 1e-3.
    for (s, tag) in [(1e100, "big"), (1e-100, "small")] {
        let r = remesh(&scaled_torus(dir.path(), s), tag);
        assert_eq!(r["output"]["faces"], unit["output"]["faces"], "{tag}");
        assert_eq!(r["output"]["genus"], 1, "{tag}");
        assert_eq!(r["output"]["manifold"], true, "{tag}");
        assert_eq!(r["iterations"], unit["iterations"], "{tag}");
        let (q, q0) = (
            r["quality"]["q_avg"].as_f64().unwrap(),
            unit["quality"]["q_avg"].as_f64().unwrap(),
        );
        assert!((q - q0).abs() < 1e-3, "{tag}: Q_avg {q} vs {q0}");
        let (e, e0) = (
            r["energy"]
                .as_array()
                .unwrap()
                .last()
                .unwrap()
                .as_f64()
                .unwrap(),
            unit["energy"]
                .as_array()
                .unwrap()
                .last()
                .unwrap()
                .as_f64()
                .unwrap(),
        );
        assert!((e / e0 - 1.0).abs() < 1e-3, "{tag}: energy {e} vs {e0}");
    }
    let voronoi = |mesh: &Path, tag: &str| {
        let out = dir.path().join(format!("{tag}_cells.ply"));
        json(&[
            "voronoi",
            mesh.to_str().unwrap(),
            "--sites",
            "50",
            "--out",
            out.to_str().unwrap(),
            "--json",
        ])
    };
    let v0 = voronoi(&scaled_torus(dir.path(), 1.0), "unit");
    let v = voronoi(&scaled_torus(dir.path(), 1e100), "big");
    let area = |r: &Value| r["cells"]["area_sum"].as_f64().unwrap();
    assert!((area(&v) / 1e200 / area(&v0) - 1.0).abs() < 1e-9);
}
