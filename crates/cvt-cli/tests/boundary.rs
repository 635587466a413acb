//! `icvt remesh` on open surfaces: the output keeps the input's boundary loops
//! (`--boundary`, kept by default), its boundary vertices lie on the input's boundary, the
//! corners are kept, and the area is kept; `--boundary free` is the old free run.

use halfedge::io::read_path;
use serde_json::Value;
use std::collections::HashMap;

mod common;
use common::{icvt, s};
use test_support::fixture_path;

/// Vertex positions and the boundary edges (edges of one face) of a mesh file.
fn boundary_of(path: &std::path::Path) -> (Vec<[f64; 3]>, Vec<[u32; 2]>, usize) {
    let soup = read_path(path).unwrap();
    let positions: Vec<[f64; 3]> = (0..soup.n_vertices())
        .map(|v| soup.position(v).to_array())
        .collect();
    let mut count: HashMap<[u32; 2], usize> = HashMap::new();
    for f in &soup.faces {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            *count.entry([a.min(b), a.max(b)]).or_default() += 1;
        }
    }
    let edges = count
        .into_iter()
        .filter(|&(_, n)| n == 1)
        .map(|(e, _)| e)
        .collect();
    (positions, edges, soup.faces.len())
}

fn distance_to_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let ab: Vec<f64> = (0..3).map(|k| b[k] - a[k]).collect();
    let ap: Vec<f64> = (0..3).map(|k| p[k] - a[k]).collect();
    let len2: f64 = ab.iter().map(|x| x * x).sum();
    let t = (ap.iter().zip(&ab).map(|(x, y)| x * y).sum::<f64>() / len2).clamp(0.0, 1.0);
    (0..3)
        .map(|k| (a[k] + t * ab[k] - p[k]).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn info(path: &std::path::Path) -> Value {
    let (code, out, err) = icvt(&["info", s(path), "--json"]);
    assert!(code == 0 || code == 1, "{err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn open_fixtures_keep_their_loops_genus_and_area_with_every_boundary_vertex_on_the_input_boundary()
{
    let dir = tempfile::tempdir().unwrap();
    for name in [
        "annulus.obj",
        "flat_grid.obj",
        "l_shape.obj",
        "sphere_holes.obj",
        "cylinder.obj",
    ] {
        let input = fixture_path(name);
        let out = dir.path().join(name);
        let report = dir.path().join("r.json");
        let (code, _, err) = icvt(&[
            "remesh",
            s(&input),
            "--sites",
            "200",
            "--max-iter",
            "30",
            "--out",
            s(&out),
            "--report",
            s(&report),
            "--quiet",
        ]);
        assert_eq!(code, 0, "{name}: {err}");
        let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        let (before, after) = (info(&input), info(&out));
        assert_eq!(
            r["boundary"]["loops"], before["boundary_loops"],
            "{name}: {}",
            r["boundary"]
        );
        assert_eq!(after["boundary_loops"], before["boundary_loops"], "{name}");
        assert_eq!(after["genus"], before["genus"], "{name}");
        assert_eq!(after["manifold"], true, "{name}");
        let (a0, a1) = (
            before["area"].as_f64().unwrap(),
            after["area"].as_f64().unwrap(),
        );
        assert!(
            (a1 - a0).abs() <= 0.02 * a0,
            "{name}: area {a1} against {a0}"
        );
        // Every output boundary vertex on the input's boundary (1e-12 mean edges).
        let (pi, bi, _) = boundary_of(&input);
        let (po, bo, _) = boundary_of(&out);
        let mean_edge = after["edge_length"]["mean"].as_f64().unwrap();
        let mut on = std::collections::BTreeSet::new();
        for e in &bo {
            on.extend(e.iter().copied());
        }
        assert_eq!(
            on.len() as u64,
            r["boundary"]["sites"].as_u64().unwrap(),
            "{name}: the output's boundary vertices are the boundary sites"
        );
        for &v in &on {
            let d = bi
                .iter()
                .map(|e| distance_to_segment(po[v as usize], pi[e[0] as usize], pi[e[1] as usize]))
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= 1e-12 * mean_edge,
                "{name}: vertex {v} is {d} off the boundary"
            );
        }
    }
}

#[test]
fn on_the_flat_square_the_boundary_sites_are_equally_spaced_with_the_corners_among_them() {
    let dir = tempfile::tempdir().unwrap();
    let input = fixture_path("flat_grid.obj");
    let out = dir.path().join("o.obj");
    let (code, _, err) = icvt(&[
        "remesh",
        s(&input),
        "--sites",
        "150",
        "--max-iter",
        "10",
        "--out",
        s(&out),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let (po, bo, _) = boundary_of(&out);
    let mut on = std::collections::BTreeSet::new();
    for e in &bo {
        on.extend(e.iter().copied());
    }
    // The unit square: each side's boundary vertices, sorted along it.
    let sides: [(usize, f64, usize); 4] = [(1, 0.0, 0), (1, 1.0, 0), (0, 0.0, 1), (0, 1.0, 1)];
    for (fixed, value, along) in sides {
        let mut t: Vec<f64> = on
            .iter()
            .map(|&v| po[v as usize])
            .filter(|p| (p[fixed] - value).abs() < 1e-12)
            .map(|p| p[along])
            .collect();
        t.sort_by(f64::total_cmp);
        assert!(t.len() >= 3, "side {fixed}={value}: {t:?}");
        assert!(
            t[0].abs() < 1e-12 && (t[t.len() - 1] - 1.0).abs() < 1e-12,
            "corners: {t:?}"
        );
        let gap = 1.0 / (t.len() - 1) as f64;
        for w in t.windows(2) {
            assert!(
                ((w[1] - w[0]) - gap).abs() <= 1e-3 * gap,
                "side {fixed}={value}: {t:?}"
            );
        }
    }
}

#[test]
fn boundary_free_lets_the_sites_leave_the_boundary_and_too_few_sites_fall_back_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let input = fixture_path("annulus.obj");
    let out = dir.path().join("o.obj");
    let report = dir.path().join("r.json");
    let (code, _, err) = icvt(&[
        "remesh",
        s(&input),
        "--sites",
        "120",
        "--max-iter",
        "10",
        "--boundary",
        "free",
        "--out",
        s(&out),
        "--report",
        s(&report),
        "--quiet",
    ]);
    assert!(code == 0 || code == 3, "{err}");
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert!(r["boundary"].is_null());
    // The free run's output shrinks inside the input (no vertex on its boundary).
    let (a0, a1) = (
        info(&input)["area"].as_f64().unwrap(),
        info(&out)["area"].as_f64().unwrap(),
    );
    assert!(a1 < 0.97 * a0, "{a1} against {a0}");
    // Six sites cannot keep two loops: a free run, and a warning that says so; with
    // `--boundary keep` asked for, an error.
    let (code, _, err) = icvt(&[
        "remesh",
        s(&input),
        "--sites",
        "6",
        "--max-iter",
        "2",
        "--out",
        s(&out),
    ]);
    assert!(code == 0 || code == 3, "{err}");
    assert!(err.contains("too few to keep the boundary loops"), "{err}");
    let (code, _, err) = icvt(&[
        "remesh",
        s(&input),
        "--sites",
        "6",
        "--boundary",
        "keep",
        "--out",
        s(&dir.path().join("never.obj")),
        "--quiet",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("the boundary loops take"), "{err}");
    assert!(!dir.path().join("never.obj").exists());
}
