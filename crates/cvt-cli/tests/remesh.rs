//! `icvt remesh`: the remeshing a user runs, on the committed fixtures — valid closed
//! output of the input's genus, the report's stable keys, atomic outputs, the spring's
//! turns kept apart, and clear errors.

use halfedge::io::read_path;
use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint};
use serde_json::Value;
use std::path::Path;

mod common;
use common::icvt;
use test_support::fixture_path;

fn read_mesh(path: &Path) -> (Vec<glam::DVec3>, Mesh, IntrinsicGeometry) {
    let soup = read_path(path).unwrap();
    let (mesh, geom) = soup.to_mesh().unwrap();
    (soup.positions(), mesh, geom)
}

#[test]
fn remesh_of_the_torus_is_a_closed_genus_one_manifold_with_a_complete_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.obj");
    let report = dir.path().join("r.json");
    let sites = dir.path().join("s.csv");
    let cells = dir.path().join("c.ply");
    let (code, _, stderr) = icvt(&[
        "remesh",
        fixture_path("torus.obj").to_str().unwrap(),
        "--sites",
        "150",
        "--max-iter",
        "15",
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--sites-out",
        sites.to_str().unwrap(),
        "--cells-out",
        cells.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    for key in [
        "input",
        "sites",
        "method",
        "seed",
        "iterations",
        "diagram_evaluations",
        "converged",
        "stop_reason",
        "plateau",
        "energy",
        "grad_norm",
        "time_s",
        "quality",
        "output",
    ] {
        assert!(r.get(key).is_some(), "report lacks {key}");
    }
    for key in [
        "total",
        "geodesic",
        "diagram",
        "centers",
        "per_iteration_mean",
    ] {
        assert!(r["time_s"][key].is_number(), "time_s.{key}");
    }
    for key in [
        "q_min",
        "q_avg",
        "angle_min_deg",
        "angle_avg_deg",
        "pct_angle_below_30",
        "irregular_vertices",
    ] {
        assert!(r["quality"][key].is_number(), "quality.{key}");
    }
    assert_eq!(r["method"], "lbfgs");
    let stop = r["stop_reason"].as_str().unwrap();
    assert!(
        [
            "tolerance",
            "line search stall",
            "iteration cap",
            "energy plateau"
        ]
        .contains(&stop),
        "stop_reason {stop}"
    );
    assert_eq!(r["converged"] == true, stop == "tolerance");
    assert_eq!(r["sites"], 150);
    assert_eq!(r["input"]["genus"], 1);
    assert_eq!(r["output"]["genus"], 1);
    assert_eq!(r["output"]["manifold"], true);
    assert_eq!(
        r["energy"].as_array().unwrap().len(),
        r["iterations"].as_u64().unwrap() as usize + 1
    );
    // Energy decreases overall.
    let e: Vec<f64> = r["energy"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(e.last().unwrap() < &e[0]);
    // The output reads back as a valid closed mesh of genus 1 with one vertex per site.
    let (_, mesh, _) = read_mesh(&out);
    assert_eq!(mesh.n_vertices(), 150);
    let topo = mesh.topology();
    assert_eq!(topo.len(), 1);
    assert_eq!((topo[0].genus(), topo[0].boundary_loops), (1, 0));
    let lines = std::fs::read_to_string(&sites).unwrap();
    assert_eq!(lines.lines().count(), 151, "header + one line per site");
    assert!(cells.exists());
    // No temporary files left beside the outputs.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn remesh_is_reproducible_for_a_seed_and_both_reports_lloyd_and_lbfgs() {
    let dir = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for k in 0..2 {
        let out = dir.path().join(format!("o{k}.ply"));
        let report = dir.path().join(format!("r{k}.json"));
        let (code, _, stderr) = icvt(&[
            "remesh",
            fixture_path("icosphere.obj").to_str().unwrap(),
            "--sites",
            "60",
            "--seed",
            "7",
            "--method",
            "both",
            "--max-iter",
            "8",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{stderr}");
        assert!(stderr.is_empty(), "--quiet prints nothing: {stderr}");
        let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        assert!(r["runs"]["lloyd"]["energy"].is_array());
        assert!(r["runs"]["lbfgs"]["energy"].is_array());
        assert_eq!(
            r["runs"]["lloyd"]["energy"][0], r["runs"]["lbfgs"]["energy"][0],
            "same start"
        );
        outputs.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(outputs[0], outputs[1], "same seed, same bytes");
}

#[test]
fn spring_remesh_keeps_genus_zero_and_no_edge_joins_two_turns() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("spring.obj");
    let sites = dir.path().join("s.csv");
    let input = fixture_path("spring.obj");
    let (code, _, stderr) = icvt(&[
        "remesh",
        input.to_str().unwrap(),
        "--sites",
        "2000",
        "--max-iter",
        "10",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        "--sites-out",
        sites.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let (_, omesh, _) = read_mesh(&out);
    let topo = omesh.topology();
    assert_eq!(topo.len(), 1);
    assert_eq!((topo[0].genus(), topo[0].boundary_loops), (0, 0));
    // Each output edge: the exact geodesic distance on the input between its two sites is
    // at most twice its length (an edge across the 0.0019 gap between turns would be ~0.2
    // long but join points a whole turn apart along the surface).
    let (ipos, imesh, igeom) = read_mesh(&input);
    let site_points: Vec<SurfacePoint> = std::fs::read_to_string(&sites)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            SurfacePoint::new(&imesh, halfedge::FaceId(v[0] as u32), [v[1], v[2], v[3]]).unwrap()
        })
        .collect();
    let (opos, _, _) = read_mesh(&out);
    let mut solver = ich::GeodesicSolver::new(&imesh, &igeom);
    let mut edges: Vec<(u32, u32)> = omesh
        .edges()
        .map(|e| {
            let [a, b] = omesh.edge_vertices(e);
            (a.0.min(b.0), a.0.max(b.0))
        })
        .collect();
    edges.sort_unstable();
    let mut worst: f64 = 0.0;
    let mut by_start: std::collections::BTreeMap<u32, Vec<u32>> = Default::default();
    for (a, b) in edges {
        by_start.entry(a).or_default().push(b);
    }
    for (a, ends) in by_start {
        let options = ich::Options {
            keep_windows: true,
            target_faces: ends.iter().map(|&b| site_points[b as usize].face).collect(),
            ..ich::Options::default()
        };
        let field = solver.solve(&[site_points[a as usize]], &options).unwrap();
        for b in ends {
            let d = field
                .query(&imesh, &igeom, &site_points[b as usize])
                .unwrap()
                .distance;
            let len = (opos[a as usize] - opos[b as usize]).length();
            worst = worst.max(d / len);
            assert!(d <= 2.0 * len, "edge {a}-{b}: geodesic {d} vs length {len}");
        }
    }
    let _ = ipos;
    eprintln!("spring: worst geodesic / edge length ratio {worst:.3}");
}

#[test]
fn remesh_errors_name_the_problem_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.obj");
    let grid = fixture_path("flat_grid.obj");
    for (args, needle) in [
        (vec!["--sites", "0"], "at least 1"),
        (vec!["--sites", "1"], "at least 2"),
        (vec!["--sites", "10", "--tol=-1"], "--tol"),
        (vec!["--sites", "10", "--tol=nan"], "--tol"),
        (vec!["--sites", "10", "--plateau=-1"], "--plateau"),
        (vec!["--edge-length=-1"], "--edge-length"),
        (vec!["--edge-length", "1e9"], "at least 2"),
        (vec!["--sites", "10", "--time-budget=-1"], "--time-budget"),
        (vec!["--sites", "10", "--max-memory=-1"], "--max-memory"),
        (vec!["--sites", "10", "--max-memory=0"], "--max-memory"),
        (vec!["--sites", "10", "--plateau=inf"], "--plateau"),
        (
            vec!["--sites", "10", "--density", "curvature:x"],
            "not a number",
        ),
        (
            vec!["--sites", "10", "--density", "/nonexistent/d.txt"],
            "cannot read",
        ),
    ] {
        let mut a = vec![
            "remesh",
            grid.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend(args.iter());
        let (code, _, stderr) = icvt(&a);
        assert_eq!(code, 1, "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!out.exists(), "{args:?} wrote an output");
    }
    let (code, _, stderr) = icvt(&[
        "remesh",
        "/nonexistent.obj",
        "--sites",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(stderr.contains("nonexistent.obj"));
}

#[test]
fn a_density_file_concentrates_sites_where_the_density_is_high() {
    // Flat grid: density 9 on the left half (x < 0.5), 1 on the right. CVT point density
    // goes as rho^(1/2) in 2D, so the left half should hold clearly more than half the
    // sites (about 3/4 in the limit).
    let dir = tempfile::tempdir().unwrap();
    let grid = fixture_path("flat_grid.obj");
    let (pos, mesh, _) = read_mesh(&grid);
    let density = dir.path().join("rho.txt");
    let text: String = pos
        .iter()
        .map(|p| if p.x < 0.5 { "9\n" } else { "1\n" })
        .collect();
    std::fs::write(&density, text).unwrap();
    let out = dir.path().join("o.obj");
    let sites = dir.path().join("s.csv");
    let (code, _, stderr) = icvt(&[
        "remesh",
        grid.to_str().unwrap(),
        "--sites",
        "60",
        "--method",
        "lloyd",
        "--max-iter",
        "30",
        // The interior's share: the boundary sites (kept by default) are spaced by ρ^¼,
        // less contrast than the cells inside.
        "--boundary",
        "free",
        "--density",
        density.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        "--sites-out",
        sites.to_str().unwrap(),
    ]);
    assert!(code == 0 || code == 3, "{stderr}");
    let left = std::fs::read_to_string(&sites)
        .unwrap()
        .lines()
        .skip(1)
        .filter(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            let s = SurfacePoint::new(&mesh, halfedge::FaceId(v[0] as u32), [v[1], v[2], v[3]])
                .unwrap();
            s.position(&mesh, &pos).x < 0.5
        })
        .count();
    assert!(left >= 38, "{left} of 60 sites on the dense half");
    // A density file of the wrong length is an error naming the counts.
    std::fs::write(&density, "1\n2\n").unwrap();
    let (code, _, stderr) = icvt(&[
        "remesh",
        grid.to_str().unwrap(),
        "--sites",
        "10",
        "--density",
        density.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(
        stderr.contains("2 density values for 289 vertices"),
        "{stderr}"
    );
}

#[test]
fn fix_topology_inserts_sites_until_the_genus_three_dual_is_a_closed_manifold() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.obj");
    let report = dir.path().join("r.json");
    let input = fixture_path("genus3.obj");
    // Without the fix: too few sites for genus 3, reported, exit code 3.
    let (code, _, _) = icvt(&[
        "remesh",
        input.to_str().unwrap(),
        "--sites",
        "8",
        "--max-iter",
        "5",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(code, 3);
    assert!(!r["output"]["non_disk_cells"].as_array().unwrap().is_empty());
    // With it: sites are added and the output is a closed genus-3 manifold.
    let (code, _, stderr) = icvt(&[
        "remesh",
        input.to_str().unwrap(),
        "--sites",
        "8",
        "--max-iter",
        "5",
        "--quiet",
        "--fix-topology",
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(code, 0, "{stderr} {}", r["output"]);
    assert!(r["sites_added"].as_u64().unwrap() > 0);
    assert!(r["output"]["non_disk_cells"].as_array().unwrap().is_empty());
    assert_eq!(r["output"]["genus"], 3);
    assert_eq!(r["output"]["manifold"], true);
}

/// The report without its wall times, which differ between any two runs.
fn without_timings(mut r: Value) -> Value {
    fn strip(v: &mut Value) {
        if let Some(o) = v.as_object_mut() {
            o.remove("time_s");
            for (_, x) in o.iter_mut() {
                strip(x);
            }
        }
    }
    strip(&mut r);
    r
}

#[test]
fn the_library_remesher_gives_the_binarys_output_byte_for_byte() {
    // `icvt remesh` with farthest-point sites, a curvature density, L-BFGS and the
    // closed-ball repair, against cvt_opt::Remesher with the same settings.
    let dir = tempfile::tempdir().unwrap();
    let (out, report) = (dir.path().join("cli.obj"), dir.path().join("cli.json"));
    let sites_out = dir.path().join("cli.obj.csv");
    let path = fixture_path("torus.obj");
    let run = |out: &Path, report: &Path| {
        let (p, o, r) = (
            path.to_str().unwrap(),
            out.to_str().unwrap(),
            report.to_str().unwrap(),
        );
        icvt(&[
            "remesh",
            p,
            "--sites",
            "60",
            "--init",
            "fps",
            "--seed",
            "5",
            "--method",
            "lbfgs",
            "--density",
            "curvature:0.5",
            "--max-iter",
            "8",
            "--fix-topology",
            "--out",
            o,
            "--report",
            r,
            "--sites-out",
            &format!("{o}.csv"),
            "--quiet",
        ])
    };
    let (code, _, stderr) = run(&out, &report);
    assert_eq!(code, 0, "{stderr}");

    let (positions, mesh, geometry) = read_mesh(&path);
    let start =
        cvt_opt::init::starting_sites(&mesh, &geometry, 60, cvt_opt::init::Init::FarthestPoint, 5)
            .unwrap();
    let options = cvt_opt::Options {
        method: cvt_opt::Method::Lbfgs,
        max_iterations: 8,
        density: Some(cvt_opt::density::curvature_density(&mesh, &geometry, 0.5)),
        ..cvt_opt::Options::default()
    };
    let remesh = cvt_opt::Remesher::new(&mesh, &geometry)
        .options(options)
        .fix_topology(true)
        .run(&start)
        .unwrap();
    let outcome = remesh.outcome();
    let dual = outcome.last.diagram.dual();
    let vertices: Vec<glam::DVec3> = outcome
        .sites
        .iter()
        .map(|s| s.position(&mesh, &positions))
        .collect();
    let lib_out = dir.path().join("lib.obj");
    halfedge::io::write_path(
        &lib_out,
        &vertices,
        &dual.triangles,
        &halfedge::io::Attributes::default(),
    )
    .unwrap();
    assert_eq!(
        std::fs::read(&out).unwrap(),
        std::fs::read(&lib_out).unwrap(),
        "the output meshes differ"
    );
    let mut csv = String::from("face,b0,b1,b2\n");
    for s in &outcome.sites {
        csv += &format!("{},{},{},{}\n", s.face.0, s.bary[0], s.bary[1], s.bary[2]);
    }
    assert_eq!(std::fs::read_to_string(&sites_out).unwrap(), csv);

    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let energies: Vec<f64> = outcome.iterations.iter().map(|i| i.energy).collect();
    assert_eq!(r["energy"], serde_json::json!(energies));
    assert_eq!(r["stop_reason"], outcome.stop.name());
    assert_eq!(r["sites_added"], remesh.sites_added);
    assert_eq!(r["diagram_evaluations"], outcome.diagram_evaluations);
    // The same binary run twice gives the same report, less timings.
    let report2 = dir.path().join("cli2.json");
    let out2 = dir.path().join("cli2.obj");
    let (code, _, stderr) = run(&out2, &report2);
    assert_eq!(code, 0, "{stderr}");
    let mut r2: Value = serde_json::from_str(&std::fs::read_to_string(&report2).unwrap()).unwrap();
    r2["output"]["path"] = r["output"]["path"].clone();
    assert_eq!(without_timings(r), without_timings(r2));
}

#[test]
fn edge_length_sets_the_site_count_and_the_output_edges_come_out_near_it() {
    let dir = tempfile::tempdir().unwrap();
    let (out, report) = (dir.path().join("t.obj"), dir.path().join("r.json"));
    let path = fixture_path("torus.obj");
    let (_, _, geom) = read_mesh(&path);
    let l = 0.12;
    let expected = (2.0 * geom.total_area() / (3f64.sqrt() * l * l)).round() as u64;
    assert!((50..2000).contains(&expected), "{expected} sites");
    let (code, _, stderr) = icvt(&[
        "remesh",
        path.to_str().unwrap(),
        "--edge-length",
        &l.to_string(),
        "--max-iter",
        "30",
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["sites"], expected);
    assert_eq!(r["edge_length"], l);
    let soup = read_path(&out).unwrap();
    let p = soup.positions();
    let mut total = 0.0;
    let mut count = 0usize;
    for t in &soup.faces {
        for k in 0..3 {
            total += p[t[k] as usize].distance(p[t[(k + 1) % 3] as usize]);
            count += 1;
        }
    }
    let mean = total / count as f64;
    assert!(
        (mean / l - 1.0).abs() < 0.1,
        "mean output edge {mean} for --edge-length {l}"
    );
    // --sites and --edge-length together are a usage error.
    let (code, _, stderr) = icvt(&[
        "remesh",
        path.to_str().unwrap(),
        "--sites",
        "10",
        "--edge-length",
        "0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{stderr}");
}

/// `icvt remesh` of the torus with 100 sites and `extra` options: its exit code, stderr
/// and report; the output must exist.
fn torus_remesh_with(extra: &[&str]) -> (i32, String, Value) {
    let dir = tempfile::tempdir().unwrap();
    let (out, report) = (dir.path().join("t.obj"), dir.path().join("r.json"));
    let torus = fixture_path("torus.obj");
    let mut args = vec!["remesh", torus.to_str().unwrap(), "--sites", "100"];
    args.extend_from_slice(extra);
    args.extend([
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--quiet",
    ]);
    let (code, _, stderr) = icvt(&args);
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert!(out.exists(), "{stderr}");
    (code, stderr, r)
}

#[test]
fn a_spent_time_budget_ends_the_run_after_the_start_with_its_reason() {
    let (code, stderr, r) = torus_remesh_with(&["--time-budget", "0"]);
    assert!(code == 0 || code == 3, "{stderr}");
    assert_eq!(r["stop_reason"], "time budget");
    assert_eq!(r["iterations"], 0);
    assert_eq!(r["time_budget_s"], 0.0);
}

#[test]
fn a_run_estimated_above_the_memory_limit_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.obj");
    let torus = fixture_path("torus.obj");
    // The torus's 2304 faces and 100 sites are estimated at about 61 MB.
    let (code, _, stderr) = icvt(&[
        "remesh",
        torus.to_str().unwrap(),
        "--sites",
        "100",
        "--max-memory",
        "1",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("100 sites on 2304 faces")
            && stderr.contains("estimated to need about 61 MB")
            && stderr.contains("memory limit of 1 MB (--max-memory)"),
        "{stderr}"
    );
    assert!(!out.exists());
    // A million sites on the same torus: about 16 GB, above a limit of 10 GB.
    let (code, _, stderr) = icvt(&[
        "remesh",
        torus.to_str().unwrap(),
        "--sites",
        "1000000",
        "--max-memory",
        "10000",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("estimated to need about 16060 MB"),
        "{stderr}"
    );
    assert!(!out.exists());
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_the_run_writes_the_sites_so_far_and_exits_130() {
    let dir = tempfile::tempdir().unwrap();
    let (out, report) = (dir.path().join("t.obj"), dir.path().join("r.json"));
    // Lloyd with every stopping test off: it would run to the 100000-iteration cap.
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_icvt"))
        .args([
            "remesh",
            fixture_path("torus.obj").to_str().unwrap(),
            "--sites",
            "200",
            "--method",
            "lloyd",
            "--tol",
            "0",
            "--plateau",
            "0",
            "--max-iter",
            "100000",
            "--out",
            out.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
            "--quiet",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let sent = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let status = child.wait().unwrap();
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    assert_eq!(status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["stop_reason"], "cancelled");
    let iterations = r["iterations"].as_u64().unwrap();
    assert!(iterations < 100000, "{iterations}");
    assert_eq!(r["output"]["genus"], 1);
    assert!(out.exists());
}

#[test]
fn a_dual_without_triangles_is_not_a_success() {
    // Two sites on a square: two cells, no branch point, so no dual triangle.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("two.obj");
    let (code, _, stderr) = icvt(&[
        "remesh",
        fixture_path("flat_grid.obj").to_str().unwrap(),
        "--sites",
        "2",
        "--max-iter",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 3, "{stderr}");
    assert!(stderr.contains("no triangles"), "{stderr}");
}

/// The icosphere fixture without the faces around two far-apart vertices: two holes
/// (vertex-disjoint fans of 5 or 6 faces each), written to `path`.
fn holed_icosphere(path: &Path) {
    let soup = read_path(fixture_path("icosphere.obj")).unwrap();
    let pos = soup.positions();
    // The vertex with the largest z and the one with the smallest: opposite poles.
    let top = (0..pos.len())
        .max_by(|&a, &b| pos[a].z.total_cmp(&pos[b].z))
        .unwrap() as u32;
    let bottom = (0..pos.len())
        .min_by(|&a, &b| pos[a].z.total_cmp(&pos[b].z))
        .unwrap() as u32;
    let faces: Vec<[u32; 3]> = soup
        .faces
        .iter()
        .copied()
        .filter(|f| !f.contains(&top) && !f.contains(&bottom))
        .collect();
    assert!(faces.len() < soup.faces.len() - 8);
    halfedge::io::write_path(path, &pos, &faces, &Default::default()).unwrap();
}

#[test]
fn fill_holes_closes_the_holes_before_remeshing_and_the_output_is_closed() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("holed.obj");
    holed_icosphere(&input);
    let report = dir.path().join("r.json");
    let out = dir.path().join("o.obj");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "remesh",
            input.to_str().unwrap(),
            "--sites",
            "80",
            "--max-iter",
            "30",
            "--out",
            out.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
            "--quiet",
        ];
        args.extend_from_slice(extra);
        let (code, _, stderr) = icvt(&args);
        let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        (code, stderr, r)
    };
    let (code, stderr, r) = run(&["--fill-holes", "100"]);
    assert_eq!(code, 0, "{stderr}");
    let holes = r["input"]["holes_filled"].as_array().unwrap();
    assert_eq!(holes.len(), 2, "{r}");
    assert!(holes.iter().all(|h| h["vertices"].as_u64() >= Some(5)));
    assert_eq!(r["output"]["genus"], 0);
    assert_eq!(r["output"]["closed"], true, "{}", r["output"]);
    // A perimeter below both holes' closes none, and says so.
    let (_, _, r) = run(&["--fill-holes", "1e-6"]);
    assert_eq!(r["input"]["holes_filled"].as_array().unwrap().len(), 0);
    assert_eq!(r["output"]["closed"], false);
    // An impossible perimeter is refused before any work.
    let (code, _, stderr) = icvt(&[
        "remesh",
        input.to_str().unwrap(),
        "--sites",
        "10",
        "--out",
        dir.path().join("never.obj").to_str().unwrap(),
        "--fill-holes=0",
    ]);
    assert_eq!(code, 1);
    assert!(stderr.contains("--fill-holes 0"), "{stderr}");
    assert!(!dir.path().join("never.obj").exists());
}

#[test]
fn a_resumed_checkpoint_ends_where_the_uninterrupted_run_ends_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let torus = fixture_path("torus.obj").to_str().unwrap().to_string();
    let run = |method: &str, extra: &[String]| {
        let mut args: Vec<String> = ["remesh", &torus, "--method", method, "--quiet"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        args.extend_from_slice(extra);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        icvt(&refs)
    };
    let s = |v: &[&str]| -> Vec<String> { v.iter().map(|x| x.to_string()).collect() };
    for method in ["lbfgs", "lloyd"] {
        // Uninterrupted: 30 iterations.
        let (code, _, stderr) = run(
            method,
            &s(&[
                "--sites",
                "120",
                "--max-iter",
                "30",
                "--report",
                &p("a.json"),
                "--out",
                &p("a.obj"),
                "--sites-out",
                &p("a.csv"),
            ]),
        );
        assert_eq!(code, 0, "{stderr}");
        // Stopped at 17 iterations with a checkpoint every 5 (the last at 15), resumed.
        let (code, _, stderr) = run(
            method,
            &s(&[
                "--sites",
                "120",
                "--max-iter",
                "17",
                "--out",
                &p("b.obj"),
                "--checkpoint",
                &p("c.json"),
                "--checkpoint-every",
                "5",
            ]),
        );
        assert_eq!(code, 0, "{stderr}");
        let (code, _, stderr) = run(
            method,
            &s(&[
                "--resume",
                &p("c.json"),
                "--max-iter",
                "30",
                "--report",
                &p("r.json"),
                "--out",
                &p("r.obj"),
                "--sites-out",
                &p("r.csv"),
            ]),
        );
        assert_eq!(code, 0, "{stderr}");
        let read = |f: &str| std::fs::read(p(f)).unwrap();
        assert_eq!(read("a.obj"), read("r.obj"), "{method}");
        assert_eq!(read("a.csv"), read("r.csv"), "{method}");
        let json = |f: &str| -> Value { serde_json::from_slice(&read(f)).unwrap() };
        let (ja, jr) = (json("a.json"), json("r.json"));
        for key in [
            "energy",
            "grad_norm",
            "evaluations",
            "iterations",
            "stop_reason",
        ] {
            assert_eq!(ja[key], jr[key], "{method} {key}");
        }
    }
    // A checkpoint of one mesh does not resume another, nor another method.
    let (code, _, stderr) = icvt(&[
        "remesh",
        fixture_path("icosphere.obj").to_str().unwrap(),
        "--resume",
        &p("c.json"),
        "--method",
        "lloyd",
        "--out",
        &p("x.obj"),
    ]);
    assert_eq!(code, 1);
    assert!(stderr.contains("--resume"), "{stderr}");
    assert!(!dir.path().join("x.obj").exists());
    let (code, _, stderr) = icvt(&[
        "remesh",
        &torus,
        "--resume",
        &p("c.json"),
        "--method",
        "lbfgs",
        "--out",
        &p("x.obj"),
    ]);
    assert_eq!(code, 1);
    assert!(
        stderr.contains("Lloyd") && stderr.contains("Lbfgs"),
        "{stderr}"
    );
    // A checkpoint period of 0 would never save: refused.
    let (code, _, stderr) = icvt(&[
        "remesh",
        &torus,
        "--sites",
        "20",
        "--checkpoint",
        &p("z.json"),
        "--checkpoint-every",
        "0",
        "--out",
        &p("x.obj"),
    ]);
    assert_eq!(code, 1);
    assert!(stderr.contains("--checkpoint-every 0"), "{stderr}");
    assert!(!dir.path().join("x.obj").exists());
    // A site off its face (a negative barycentric coordinate) in an edited checkpoint is
    // refused with the site named, before anything is written.
    let mut c: Value = serde_json::from_slice(&std::fs::read(p("c.json")).unwrap()).unwrap();
    c["sites"][0][1] = Value::String(format!("{:016x}", (-0.5f64).to_bits()));
    std::fs::write(p("bad.json"), serde_json::to_vec(&c).unwrap()).unwrap();
    let (code, _, stderr) = icvt(&[
        "remesh",
        &torus,
        "--resume",
        &p("bad.json"),
        "--method",
        "lloyd",
        "--out",
        &p("x.obj"),
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("site 0"), "{stderr}");
    assert!(!dir.path().join("x.obj").exists());
}
