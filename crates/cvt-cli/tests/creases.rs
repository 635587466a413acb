//! `icvt remesh --creases ANGLE`: the output keeps the input's sharp creases as chains of
//! its edges (the jittered box's twelve 90° edges, the capped cylinder's two rims), no
//! triangle cuts across a crease, and the quality stays that of a smooth run; `off` (the
//! default) changes nothing.

use halfedge::io::read_path;
use serde_json::Value;
use std::collections::HashMap;

mod common;
use common::{icvt, s};
use test_support::fixture_path;

/// Vertex positions and triangles of a mesh file.
fn read(path: &std::path::Path) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let soup = read_path(path).unwrap();
    let positions = (0..soup.n_vertices())
        .map(|v| soup.position(v).to_array())
        .collect();
    (positions, soup.faces.clone())
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// The edges of a triangle list, each once, smaller index first, with their faces.
fn edges(faces: &[[u32; 3]]) -> HashMap<[u32; 2], Vec<usize>> {
    let mut out: HashMap<[u32; 2], Vec<usize>> = HashMap::new();
    for (i, f) in faces.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            out.entry([a.min(b), a.max(b)]).or_default().push(i);
        }
    }
    out
}

/// The edges whose two faces' normals differ by more than `angle` degrees, computed here
/// independently of the library.
fn crease_edges(positions: &[[f64; 3]], faces: &[[u32; 3]], angle: f64) -> Vec<[u32; 2]> {
    let normal = |f: &[u32; 3]| {
        let [a, b, c] = f.map(|v| positions[v as usize]);
        cross(sub(b, a), sub(c, a))
    };
    let mut out: Vec<[u32; 2]> = edges(faces)
        .into_iter()
        .filter(|(_, fs)| fs.len() == 2)
        .filter(|(_, fs)| {
            let (n1, n2) = (normal(&faces[fs[0]]), normal(&faces[fs[1]]));
            norm(cross(n1, n2)).atan2(dot(n1, n2)).to_degrees() > angle
        })
        .map(|(e, _)| e)
        .collect();
    out.sort_unstable();
    out
}

fn distance_to_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let ab = sub(b, a);
    let t = (dot(sub(p, a), ab) / dot(ab, ab)).clamp(0.0, 1.0);
    norm(sub(
        [a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]],
        p,
    ))
}

/// The one-sided Hausdorff distance from the input's crease edges (11 points along each)
/// to the output's edges, in output mean edge lengths.
fn crease_to_output_edges(input: &std::path::Path, output: &std::path::Path) -> f64 {
    let (vi, fi) = read(input);
    let (vo, fo) = read(output);
    let out_edges: Vec<[u32; 2]> = edges(&fo).into_keys().collect();
    let mean = out_edges
        .iter()
        .map(|e| norm(sub(vo[e[1] as usize], vo[e[0] as usize])))
        .sum::<f64>()
        / out_edges.len() as f64;
    let mut worst: f64 = 0.0;
    for e in crease_edges(&vi, &fi, 60.0) {
        let (a, b) = (vi[e[0] as usize], vi[e[1] as usize]);
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            let p = [
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ];
            let d = out_edges
                .iter()
                .map(|e| distance_to_segment(p, vo[e[0] as usize], vo[e[1] as usize]))
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(d);
        }
    }
    worst / mean
}

/// Runs `icvt remesh FIXTURE --sites N --creases 60`: the report, and the output's path.
fn remesh_with_creases(
    dir: &std::path::Path,
    name: &str,
    sites: &str,
) -> (Value, std::path::PathBuf) {
    let out = dir.join(name);
    let report = dir.join(format!("{name}.json"));
    let (code, _, err) = icvt(&[
        "remesh",
        s(&fixture_path(name)),
        "--sites",
        sites,
        "--creases",
        "60",
        "--out",
        s(&out),
        "--report",
        s(&report),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{name}: {err}");
    let r = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    (r, out)
}

#[test]
fn the_box_keeps_its_twelve_creases_as_edge_chains_and_no_triangle_crosses_one() {
    let dir = tempfile::tempdir().unwrap();
    let (r, out) = remesh_with_creases(dir.path(), "box_jittered.obj", "500");
    let c = &r["creases"];
    assert_eq!(
        (&c["edges"], &c["curves"], &c["corners"]),
        (&Value::from(144), &Value::from(12), &Value::from(8)),
        "{c}"
    );
    assert_eq!(r["output"]["manifold"], Value::Bool(true), "{r}");
    assert_eq!(r["output"]["genus"], Value::from(0));
    let h = crease_to_output_edges(&fixture_path("box_jittered.obj"), &out);
    assert!(h <= 0.05, "crease to output edges {h} mean edges");
    // Every output triangle lies in one face of the cube: one that had corners on two
    // faces without an edge along the crease between them would not.
    let (vo, fo) = read(&out);
    let off = fo
        .iter()
        .filter(|t| {
            !(0..3).any(|axis| {
                [0.0, 1.0].iter().any(|&side: &f64| {
                    t.iter()
                        .all(|&v| (vo[v as usize][axis] - side).abs() < 1e-9)
                })
            })
        })
        .count();
    assert_eq!(off, 0, "{off} of {} triangles span two faces", fo.len());
    let q = &r["quality"];
    assert!(q["q_avg"].as_f64().unwrap() >= 0.90, "{q}");
    assert!(q["angle_min_deg"].as_f64().unwrap() >= 25.0, "{q}");
}

#[test]
fn the_capped_cylinder_keeps_both_rims_as_closed_edge_chains() {
    let dir = tempfile::tempdir().unwrap();
    let (r, out) = remesh_with_creases(dir.path(), "capped_cylinder.obj", "500");
    let c = &r["creases"];
    assert_eq!(
        (&c["edges"], &c["curves"], &c["corners"]),
        (&Value::from(64), &Value::from(2), &Value::from(0)),
        "{c}"
    );
    assert_eq!(r["output"]["manifold"], Value::Bool(true), "{r}");
    let h = crease_to_output_edges(&fixture_path("capped_cylinder.obj"), &out);
    assert!(h <= 0.05, "rims to output edges {h} mean edges");
    let q = &r["quality"];
    assert!(q["q_avg"].as_f64().unwrap() >= 0.90, "{q}");
    assert!(q["angle_min_deg"].as_f64().unwrap() >= 25.0, "{q}");
}

#[test]
fn creases_are_off_by_default_and_off_gives_the_default_run_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let input = fixture_path("box_jittered.obj");
    let mut outputs = Vec::new();
    for extra in [&[][..], &["--creases", "off"][..]] {
        let out = dir.path().join(format!("o{}.obj", outputs.len()));
        let report = dir.path().join("r.json");
        let mut args = vec![
            "remesh",
            s(&input),
            "--sites",
            "150",
            "--max-iter",
            "10",
            "--out",
            s(&out),
            "--report",
            s(&report),
            "--quiet",
        ];
        args.extend_from_slice(extra);
        let (code, _, err) = icvt(&args);
        assert_eq!(code, 0, "{err}");
        let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        assert_eq!(r["creases"], Value::Null);
        outputs.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(outputs[0], outputs[1]);
}

#[test]
fn a_crease_angle_outside_0_to_180_or_not_a_number_is_a_usage_error() {
    let input = fixture_path("box_jittered.obj");
    for bad in ["0", "180", "-5", "nan", "sharp"] {
        let flag = format!("--creases={bad}");
        let (code, _, err) = icvt(&[
            "remesh",
            s(&input),
            "--sites",
            "50",
            &flag,
            "--out",
            "never.obj",
        ]);
        assert_eq!(code, 2, "--creases {bad}: {err}");
        assert!(err.contains("--creases"), "--creases {bad}: {err}");
    }
}

#[test]
fn info_counts_the_creases_only_when_asked() {
    let input = fixture_path("box_jittered.obj");
    let (code, out, err) = icvt(&["info", s(&input), "--json", "--creases", "60"]);
    assert_eq!(code, 0, "{err}");
    let r: Value = serde_json::from_str(&out).unwrap();
    let c = &r["creases"];
    assert_eq!(
        (&c["edges"], &c["curves"], &c["corners"]),
        (&Value::from(144), &Value::from(12), &Value::from(8)),
        "{c}"
    );
    let (_, out, _) = icvt(&["info", s(&input), "--json"]);
    let r: Value = serde_json::from_str(&out).unwrap();
    assert!(r.get("creases").is_none(), "{r}");
}
