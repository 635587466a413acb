//! `icvt info` against the shared real meshes (their catalog), the committed fixtures and
//! the broken inputs.

use serde_json::Value;
use std::process::Command;
use test_support::{fixtures_dir, require_shared};

fn icvt_info(args: &[&str]) -> (i32, Value, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_icvt"))
        .arg("info")
        .args(args)
        .output()
        .expect("run icvt");
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let json = if args.contains(&"--json") {
        serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("bad JSON ({e}): {stdout}"))
    } else {
        Value::Null
    };
    (out.status.code().unwrap_or(-1), json, stderr)
}

fn problem<'a>(report: &'a Value, kind: &str) -> Option<&'a Value> {
    report["problems"]
        .as_array()?
        .iter()
        .find(|p| p["kind"] == kind)
}

#[test]
fn info_reproduces_the_catalog_topology_of_every_shared_mesh() {
    let Some(shared) = require_shared("meshes/catalog.json") else {
        return;
    };
    let catalog: Value =
        serde_json::from_str(&std::fs::read_to_string(shared.join("meshes/catalog.json")).unwrap())
            .unwrap();
    let mut checked = 0;
    for entry in catalog.as_array().unwrap() {
        let name = entry["name"].as_str().unwrap();
        if name.ends_with("_messy") {
            continue;
        }
        let path = shared.join("meshes").join(entry["file"].as_str().unwrap());
        let (code, r, stderr) = icvt_info(&[path.to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "{name}: {stderr}");
        let s = &entry["stats"];
        assert_eq!(r["vertices"], s["V"], "{name} V");
        assert_eq!(r["faces"], s["F"], "{name} F");
        assert_eq!(r["edges"], s["E"], "{name} E");
        assert_eq!(r["components"], s["components"], "{name} components");
        assert_eq!(
            r["boundary_loops"], s["boundary_loops"],
            "{name} boundary loops"
        );
        assert_eq!(
            r["euler_characteristic"], s["euler_characteristic"],
            "{name} Euler characteristic"
        );
        if !s["total_genus_if_closed_manifold"].is_null() {
            assert_eq!(
                r["genus"], s["total_genus_if_closed_manifold"],
                "{name} genus"
            );
        }
        assert_eq!(r["manifold"], true, "{name}");
        let diag = r["bbox"]["diagonal"].as_f64().unwrap();
        let want = s["bbox_diag"].as_f64().unwrap();
        assert!(
            (diag - want).abs() <= 1e-12 * want,
            "{name} bbox diagonal {diag} vs {want}"
        );
        let min_len = r["edge_length"]["min"].as_f64().unwrap();
        let want = s["edge_len_min"].as_f64().unwrap();
        assert!(
            (min_len - want).abs() <= 1e-12 * want,
            "{name} min edge {min_len} vs {want}"
        );
        checked += 1;
    }
    assert_eq!(checked, 14);
}

#[test]
fn face_indices_are_the_file_order_of_face_and_vertex_lines() {
    let Some(shared) = require_shared("meshes/catalog.json") else {
        return;
    };
    for name in ["bunny", "horse", "lion_pose06"] {
        let path = shared.join("meshes").join(format!("{name}.obj"));
        let text = std::fs::read_to_string(&path).unwrap();
        let soup = halfedge::io::read_path(&path).unwrap();
        let v_lines: Vec<&str> = text.lines().filter(|l| l.starts_with("v ")).collect();
        let f_lines: Vec<&str> = text.lines().filter(|l| l.starts_with("f ")).collect();
        assert_eq!(soup.faces.len(), f_lines.len());
        for k in [0, f_lines.len() / 3, f_lines.len() - 1] {
            let idx: Vec<u32> = f_lines[k][2..]
                .split_whitespace()
                .map(|t| t.parse::<u32>().unwrap() - 1)
                .collect();
            assert_eq!(soup.faces[k].to_vec(), idx, "{name} face {k}");
            for &v in &idx {
                let coords: Vec<f64> = v_lines[v as usize][2..]
                    .split_whitespace()
                    .map(|t| t.parse().unwrap())
                    .collect();
                assert_eq!(
                    soup.vertex(v as usize),
                    coords.as_slice(),
                    "{name} vertex {v}"
                );
            }
        }
    }
}

#[test]
fn messy_suzanne_is_rejected_with_named_problems_and_repair_lists_its_changes() {
    let Some(shared) = require_shared("meshes/catalog.json") else {
        return;
    };
    let path = shared.join("meshes/suzanne_messy.obj");
    let (code, r, stderr) = icvt_info(&[path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 1);
    assert!(stderr.contains("non manifold edge"), "{stderr}");
    assert_eq!(r["manifold"], false);
    // The catalog's counts: nm-edges 1, nm-verts 2, dup-faces 1, dup-positions 2.
    let nm = problem(&r, "non_manifold_edge").unwrap();
    assert_eq!(nm["count"], 1);
    assert_eq!(nm["first_element"], "face");
    assert!(nm["line"].as_u64().unwrap() > 0);
    assert_eq!(problem(&r, "non_manifold_vertex").unwrap()["count"], 2);
    assert_eq!(problem(&r, "duplicate_face").unwrap()["count"], 1);
    assert_eq!(problem(&r, "duplicate_position").unwrap()["count"], 2);
    assert_eq!(r["components"], 3);
    assert_eq!(r["boundary_loops"], 4);
    assert_eq!(r["euler_characteristic"], 3);

    let (code, r, _) = icvt_info(&[path.to_str().unwrap(), "--json", "--repair"]);
    let changes = r["repair"]["list"].as_array().unwrap();
    assert!(!changes.is_empty());
    assert!(
        changes
            .iter()
            .any(|c| c.as_str().unwrap().contains("duplicate_face")),
        "{changes:?}"
    );
    // Either it loads now, or it names what repair could not fix.
    if code == 0 {
        assert_eq!(r["manifold"], true);
    } else {
        assert!(
            r["problems"]
                .as_array()
                .unwrap()
                .iter()
                .any(|p| p["severity"] == "error")
        );
    }
}

#[test]
fn broken_fixtures_fail_with_their_named_problem_and_still_print_json() {
    let fixtures = fixtures_dir();
    let cases = [
        ("broken_nonmanifold_edge.obj", "non_manifold_edge"),
        ("broken_degenerate_face.obj", "zero_area_face"),
        ("broken_repeated_index.obj", "repeated_index"),
        ("broken_nan_vertex.obj", "non_finite_coordinate"),
        ("broken_truncated.off", "truncated_file"),
        ("broken_truncated.ply", "truncated_file"),
    ];
    for (file, kind) in cases {
        let path = fixtures.join(file);
        assert!(path.is_file(), "missing fixture {file}");
        let (code, r, stderr) = icvt_info(&[path.to_str().unwrap(), "--json"]);
        assert_eq!(code, 1, "{file}");
        assert_eq!(r["manifold"], false, "{file}");
        let p = problem(&r, kind).unwrap_or_else(|| panic!("{file}: no {kind} in {r}"));
        assert!(p["count"].as_u64().unwrap() >= 1);
        assert!(!p["first"].is_null(), "{file}: {p}");
        assert!(!stderr.contains("panicked"), "{file}: {stderr}");
        // Text mode fails the same way.
        let (code, _, stderr) = icvt_info(&[path.to_str().unwrap()]);
        assert_eq!(code, 1, "{file}");
        assert!(stderr.contains("error:"), "{file}: {stderr}");
    }
}

#[test]
fn good_fixtures_load_with_their_expected_genus() {
    let fixtures = fixtures_dir();
    let cases = [
        ("flat_grid.obj", 1, 0, 1),
        ("flat_grid_jittered.obj", 1, 0, 1),
        ("l_shape.obj", 1, 0, 1),
        ("cylinder.obj", 0, 0, 2),
        ("cone.obj", 1, 0, 1),
        ("icosphere.obj", 2, 0, 0),
        ("uv_sphere.obj", 2, 0, 0),
        ("torus.obj", 0, 1, 0),
        ("double_torus.obj", -2, 2, 0),
        ("genus3.obj", -4, 3, 0),
        ("spring.obj", 2, 0, 0),
    ];
    for (file, chi, genus, loops) in cases {
        let path = fixtures.join(file);
        let (code, r, stderr) = icvt_info(&[path.to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "{file}: {stderr}");
        assert_eq!(r["euler_characteristic"], chi, "{file}");
        assert_eq!(r["genus"], genus, "{file}");
        assert_eq!(r["boundary_loops"], loops, "{file}");
        assert_eq!(r["components"], 1, "{file}");
        assert!(
            r["problems"].as_array().unwrap().is_empty(),
            "{file}: {}",
            r["problems"]
        );
    }
}

#[test]
fn missing_file_and_unknown_extension_are_clear_errors_not_panics() {
    let (code, r, stderr) = icvt_info(&["/nonexistent/mesh.obj", "--json"]);
    assert_eq!(code, 1);
    assert_eq!(problem(&r, "io_error").unwrap()["severity"], "error");
    assert!(stderr.contains("/nonexistent/mesh.obj"), "{stderr}");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("mesh.xyz");
    std::fs::write(&p, "x").unwrap();
    let (code, r, _) = icvt_info(&[p.to_str().unwrap(), "--json"]);
    assert_eq!(code, 1);
    assert!(problem(&r, "unknown_format").is_some());
}

#[test]
fn repair_fixes_broken_fixtures_it_can_and_names_what_it_cannot() {
    let fixtures = fixtures_dir();
    // (file, loads after repair, a word the change list or problems must contain)
    let cases = [
        ("broken_degenerate_face.obj", true, "zero_area"),
        ("broken_repeated_index.obj", true, "repeated_index"),
        (
            "broken_nonmanifold_edge.obj",
            true,
            "split non-manifold vertex",
        ),
        ("broken_nan_vertex.obj", false, "non_finite_coordinate"),
        ("broken_truncated.ply", false, "truncated_file"),
    ];
    for (file, loads, word) in cases {
        let path = fixtures.join(file);
        let (code, r, _) = icvt_info(&[path.to_str().unwrap(), "--json", "--repair"]);
        assert_eq!(code == 0, loads, "{file}: {r}");
        assert_eq!(r["manifold"], loads, "{file}");
        let text = r.to_string();
        assert!(text.contains(word), "{file}: no `{word}` in {text}");
    }
}
