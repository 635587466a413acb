//! `icvt quality` on the committed fixtures, against hand-derived values and a direct
//! `cvt_opt::quality::mesh_quality` call, and its errors.

use serde_json::Value;

mod common;
use common::icvt;
use test_support::fixture_path;

fn quality_json(name: &str) -> Value {
    let path = fixture_path(name);
    let (code, stdout, stderr) = icvt(&["quality", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{name}: {stderr}");
    serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("bad JSON ({e}): {stdout}"))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

const QUALITY_KEYS: [&str; 7] = [
    "angle_avg_deg",
    "angle_min_deg",
    "irregular_vertices",
    "pct_angle_below_30",
    "q_avg",
    "q_min",
    "triangles",
];

/// The JSON has exactly the keys `quality`, `vertices`, `faces`, and `quality` exactly the
/// fields of `cvt_opt::quality::Quality`.
fn assert_shape(r: &Value) {
    let mut top: Vec<&str> = r.as_object().unwrap().keys().map(String::as_str).collect();
    top.sort_unstable();
    assert_eq!(top, ["faces", "quality", "vertices"]);
    let mut keys: Vec<&str> = r["quality"]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    assert_eq!(keys, QUALITY_KEYS);
}

#[test]
fn flat_grid_is_all_right_isoceles_with_every_interior_vertex_irregular() {
    let r = quality_json("flat_grid.obj");
    assert_shape(&r);
    assert_eq!(r["vertices"], 289);
    assert_eq!(r["faces"], 512);
    let q = &r["quality"];
    assert_eq!(q["triangles"], 512);
    // Every cell of side 1/16 is split into two right isoceles triangles (legs 1, hypotenuse
    // √2 up to scale): S = 1/2, p = (2 + √2)/2, h = √2, so Q = 2√3·S/(p·h) = √3(√2 − 1).
    let s2 = 2f64.sqrt();
    let want = 2.0 * 3f64.sqrt() * 0.5 / ((2.0 + s2) / 2.0 * s2);
    assert!((f(&q["q_min"]) - want).abs() < 1e-14, "{}", q["q_min"]);
    assert!((f(&q["q_avg"]) - want).abs() < 1e-14, "{}", q["q_avg"]);
    assert!((f(&q["angle_min_deg"]) - 45.0).abs() < 1e-12);
    assert!((f(&q["angle_avg_deg"]) - 45.0).abs() < 1e-12);
    assert_eq!(f(&q["pct_angle_below_30"]), 0.0);
    // Checkerboard diagonals: around interior vertex (i, j) the four cells' diagonals all
    // pass through it when i + j is even (valence 8) and none does when i + j is odd
    // (valence 4). So all 15 x 15 interior vertices are irregular; the 64 boundary vertices
    // are not counted.
    assert_eq!(q["irregular_vertices"], 225);
    // Same connectivity, jittered positions: same count, poorer triangles.
    let j = quality_json("flat_grid_jittered.obj");
    assert_eq!(j["quality"]["irregular_vertices"], 225);
    assert!(f(&j["quality"]["q_min"]) < want);
}

#[test]
fn icosphere_is_nearly_equilateral_with_the_twelve_icosahedron_vertices_irregular() {
    let r = quality_json("icosphere.obj");
    assert_shape(&r);
    assert_eq!(r["vertices"], 642);
    assert_eq!(r["faces"], 1280);
    let q = &r["quality"];
    assert_eq!(q["triangles"], 1280);
    let (q_min, q_avg) = (f(&q["q_min"]), f(&q["q_avg"]));
    assert!(q_avg > 0.9 && q_avg <= 1.0, "{q_avg}");
    assert!(q_min > 0.8 && q_min <= q_avg, "{q_min}");
    let (a_min, a_avg) = (f(&q["angle_min_deg"]), f(&q["angle_avg_deg"]));
    assert!(
        a_min > 50.0 && a_min <= a_avg && a_avg <= 60.0,
        "{a_min} {a_avg}"
    );
    assert_eq!(f(&q["pct_angle_below_30"]), 0.0);
    // Subdivision keeps the 12 original vertices at valence 5; every new one has valence 6.
    // The sphere is closed, so all vertices are interior.
    assert_eq!(q["irregular_vertices"], 12);

    // The command measures the file's positions and triangles as read.
    let soup = halfedge::io::read_path(fixture_path("icosphere.obj")).unwrap();
    let positions: Vec<[f64; 3]> = soup.positions().iter().map(|p| p.to_array()).collect();
    let direct = cvt_opt::quality::mesh_quality(&positions, &soup.faces);
    assert_eq!(q["triangles"], direct.triangles);
    assert_eq!(q["irregular_vertices"], direct.irregular_vertices);
    for (key, want) in [
        ("q_min", direct.q_min),
        ("q_avg", direct.q_avg),
        ("angle_min_deg", direct.angle_min_deg),
        ("angle_avg_deg", direct.angle_avg_deg),
        ("pct_angle_below_30", direct.pct_angle_below_30),
    ] {
        let got = f(&q[key]);
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1.0),
            "{key}: {got} vs {want}"
        );
    }
}

#[test]
fn quality_text_summary_names_every_metric() {
    let path = fixture_path("flat_grid.obj");
    let (code, stdout, stderr) = icvt(&["quality", path.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    for needle in [
        "triangles             512",
        "Q min                 0.717439",
        "Q avg                 0.717439",
        "min angle             45.0000 deg",
        "avg min angle         45.0000 deg",
        "0.00% of triangles",
        "irregular vertices    225",
    ] {
        assert!(stdout.contains(needle), "missing `{needle}` in:\n{stdout}");
    }
    assert!(
        serde_json::from_str::<Value>(&stdout).is_err(),
        "text, not JSON"
    );
}

#[test]
fn quality_of_a_missing_file_exits_1_naming_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no_such_mesh.obj");
    let (code, stdout, stderr) = icvt(&["quality", missing.to_str().unwrap(), "--json"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stdout.is_empty(), "{stdout}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(stderr.contains(missing.to_str().unwrap()), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn quality_of_broken_meshes_exits_1_with_the_problem() {
    for (name, says) in [
        ("broken_nonmanifold_edge.obj", "non"),
        ("broken_nan_vertex.obj", "NaN"),
        ("broken_truncated.ply", "broken_truncated.ply"),
    ] {
        let path = fixture_path(name);
        let (code, stdout, stderr) = icvt(&["quality", path.to_str().unwrap()]);
        assert_eq!(code, 1, "{name}: {stderr}");
        assert!(stdout.is_empty(), "{name}: {stdout}");
        assert!(stderr.starts_with("error: "), "{name}: {stderr}");
        assert!(stderr.contains(name), "{name}: {stderr}");
        assert!(stderr.contains(says), "{name}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
    }
}
