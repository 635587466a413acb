//! Cross-checks against `../shared/reference/geodesic`: exact distances from independent
//! exact codes (MMP, VTP, Xin's ICH) and analytic flat cases.

use halfedge::{FaceId, Mesh, SurfacePoint, VertexId};
use ich::{GeodesicSolver, Options};
use serde_json::Value;
use test_support::{load, require_shared};

fn agreeing(v: &Value) -> usize {
    match v {
        Value::Array(a) => a.len(),
        Value::Number(n) => n.as_u64().unwrap_or(0) as usize,
        _ => 0,
    }
}

fn vertex_source(mesh: &Mesh, v: u64) -> SurfacePoint {
    SurfacePoint::at_vertex(mesh, VertexId(v as u32)).unwrap()
}

#[test]
fn distances_match_independent_exact_codes_on_every_shared_mesh() {
    let Some(shared) = require_shared("reference/geodesic") else {
        return;
    };
    let mut worst_report = Vec::new();
    let mut failures = Vec::new();
    let mut entries = 0;
    let mut dir: Vec<_> = std::fs::read_dir(shared.join("reference/geodesic"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    dir.sort();
    for path in dir {
        // The files come from Python's json, which writes `Infinity`/`NaN` (only in
        // diagnostics fields); JSON has no such tokens.
        let text = std::fs::read_to_string(&path)
            .unwrap()
            .replace(": Infinity", ": null")
            .replace(": NaN", ": null");
        let r: Value = serde_json::from_str(&text).unwrap();
        let name = r["mesh"].as_str().unwrap().to_string();
        if r["single_source"].is_null() {
            continue; // suzanne_messy: no exact reference exists.
        }
        let started = std::time::Instant::now();
        let (mesh, geom) = load(shared.join("meshes").join(r["file"].as_str().unwrap()));
        let edge = geom.mean_edge_length();
        let targets: Vec<usize> = r["targets"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t.as_u64().unwrap() as usize)
            .collect();
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        let mut worst = 0.0f64;
        let mut check = |what: String, d: f64, want: f64, confirmed: bool| {
            let scale = want.max(edge);
            let tol = if confirmed { 1e-9 } else { 1e-7 } * scale;
            let err = (d - want).abs();
            worst = worst.max(err / scale);
            if !(err <= tol) {
                failures.push(format!(
                    "{name} {what}: {d} vs {want} (err {:.2e} rel)",
                    err / scale
                ));
            }
        };
        for ss in r["single_source"].as_array().unwrap() {
            let s = ss["source"].as_u64().unwrap();
            let field = solver
                .solve(&[vertex_source(&mesh, s)], &Options::default())
                .unwrap();
            let confirmed = agreeing(&ss["independent_codes_agreeing"]) > 0;
            for (k, want) in ss["dist"].as_array().unwrap().iter().enumerate() {
                let t = targets[k];
                let d = field.distance(VertexId(t as u32));
                check(
                    format!("source {s} target {t}"),
                    d,
                    want.as_f64().unwrap(),
                    confirmed,
                );
                entries += 1;
            }
        }
        let ms = &r["multi_source_nearest"];
        let sources: Vec<SurfacePoint> = ms["sources"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| vertex_source(&mesh, s.as_u64().unwrap()))
            .collect();
        let field = solver.solve(&sources, &Options::default()).unwrap();
        let confirmed = agreeing(&ms["independent_codes_agreeing"]) > 0;
        for (k, want) in ms["dist"].as_array().unwrap().iter().enumerate() {
            let t = targets[k];
            let d = field.distance(VertexId(t as u32));
            check(
                format!("multi-source target {t}"),
                d,
                want.as_f64().unwrap(),
                confirmed,
            );
            entries += 1;
        }
        let keep = Options {
            keep_windows: true,
            ..Options::default()
        };
        for (k, pp) in r["point_to_point"].as_array().unwrap().iter().enumerate() {
            let bary = |v: &Value| -> [f64; 3] {
                let a = v.as_array().unwrap();
                [
                    a[0].as_f64().unwrap(),
                    a[1].as_f64().unwrap(),
                    a[2].as_f64().unwrap(),
                ]
            };
            let src = SurfacePoint::new(
                &mesh,
                FaceId(pp["src_face"].as_u64().unwrap() as u32),
                bary(&pp["src_bary"]),
            )
            .unwrap();
            let dst = SurfacePoint::new(
                &mesh,
                FaceId(pp["dst_face"].as_u64().unwrap() as u32),
                bary(&pp["dst_bary"]),
            )
            .unwrap();
            let early = Options {
                target_faces: vec![dst.face],
                ..keep.clone()
            };
            let field = solver.solve(&[src], &early).unwrap();
            let q = field.query(&mesh, &geom, &dst).unwrap();
            let confirmed = agreeing(&pp["independent_codes_agreeing"]) > 0;
            check(
                format!("point pair {k}"),
                q.distance,
                pp["dist"].as_f64().unwrap(),
                confirmed,
            );
            entries += 1;
        }
        let line = format!(
            "{name}: worst rel err {worst:.2e} ({:.1} s)",
            started.elapsed().as_secs_f64()
        );
        eprintln!("{line}");
        worst_report.push(line);
    }
    eprintln!("{}", worst_report.join("\n"));
    assert!(entries > 1000, "only {entries} entries checked");
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures[..failures.len().min(30)].join("\n")
    );
}

#[test]
fn flat_analytic_cases_are_euclidean_or_around_the_reflex_corner() {
    let Some(shared) = require_shared("reference/geodesic") else {
        return;
    };
    for name in ["flat_square_jittered", "l_shape"] {
        let dir = shared.join("reference/geodesic/analytic");
        let r: Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap(),
        )
        .unwrap();
        let (mesh, geom) = load(dir.join(format!("{name}.obj")));
        let edge = geom.mean_edge_length();
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        let mut worst = 0.0f64;
        for s in r["sources"].as_array().unwrap() {
            let src = s["source"].as_u64().unwrap();
            let field = solver
                .solve(&[vertex_source(&mesh, src)], &Options::default())
                .unwrap();
            for (v, want) in s["analytic_all_vertices"]
                .as_array()
                .unwrap()
                .iter()
                .enumerate()
            {
                let want = want.as_f64().unwrap();
                let d = field.distance(VertexId(v as u32));
                let err = (d - want).abs() / want.max(edge);
                worst = worst.max(err);
                assert!(
                    err <= 1e-12,
                    "{name} source {src} vertex {v}: {d} vs {want}"
                );
            }
        }
        eprintln!("{name}: worst rel err {worst:.2e}");
    }
}
