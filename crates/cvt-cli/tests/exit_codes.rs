//! The exit code of every outcome of every command, as docs/RELIABILITY.md lists them:
//! 0 a complete result, 1 an error (nothing written), 2 a usage error, 3 outputs written
//! but not the result asked for (130 after Ctrl-C is tested in tests/remesh.rs).

mod common;

use common::{icvt, s};
use test_support::fixture_path;

/// Runs `icvt` and returns its exit code and stderr.
fn code(args: &[&str]) -> (i32, String) {
    let (code, _, stderr) = icvt(args);
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    (code, stderr)
}

fn fixture(name: &str) -> String {
    fixture_path(name).to_str().unwrap().to_owned()
}

#[test]
fn info_exits_0_for_a_valid_mesh_1_for_an_invalid_or_unreadable_one_2_for_usage() {
    assert_eq!(code(&["info", &fixture("torus.obj")]).0, 0);
    assert_eq!(
        code(&["info", &fixture("broken_nonmanifold_edge.obj")]).0,
        1
    );
    assert_eq!(code(&["info", &fixture("broken_truncated.ply")]).0, 1);
    assert_eq!(code(&["info", "/nonexistent/mesh.obj"]).0, 1);
    assert_eq!(code(&["info"]).0, 2);
}

#[test]
fn geodesic_exits_3_when_a_vertex_or_point_is_unreached_and_1_for_a_bad_source() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d.csv");
    assert_eq!(
        code(&[
            "geodesic",
            &fixture("torus.obj"),
            "--source",
            "v:0",
            "--out",
            s(&out)
        ])
        .0,
        0
    );
    // Two components, a source in one: written, but the other is unreached.
    let two = dir.path().join("two.obj");
    std::fs::write(
        &two,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 0 0\nv 6 0 0\nv 5 1 0\nf 1 2 3\nf 4 5 6\n",
    )
    .unwrap();
    let partial = dir.path().join("p.csv");
    let (c, stderr) = code(&["geodesic", s(&two), "--source", "v:0", "--out", s(&partial)]);
    assert_eq!(c, 3, "{stderr}");
    assert!(partial.exists());
    let missing = dir.path().join("m.csv");
    let (c, _) = code(&[
        "geodesic",
        &fixture("torus.obj"),
        "--source",
        "v:99999",
        "--out",
        s(&missing),
    ]);
    assert_eq!(c, 1);
    assert!(!missing.exists(), "an error writes nothing");
    assert_eq!(code(&["geodesic", &fixture("torus.obj"), "--bogus"]).0, 2);
}

#[test]
fn voronoi_exits_3_when_the_dual_asked_for_is_not_a_triangulation() {
    let dir = tempfile::tempdir().unwrap();
    let (cells, dual) = (dir.path().join("c.ply"), dir.path().join("d.obj"));
    let ico = fixture("icosphere.obj");
    let run = |n: &str| {
        code(&[
            "voronoi",
            &ico,
            "--sites",
            n,
            "--out",
            s(&cells),
            "--dual",
            s(&dual),
        ])
    };
    assert_eq!(run("40").0, 0);
    // Two cells have no triangle between them: both files written, exit code 3.
    let (c, stderr) = run("2");
    assert_eq!(c, 3, "{stderr}");
    assert!(
        stderr.contains("not a valid manifold triangulation"),
        "{stderr}"
    );
    assert!(cells.exists() && dual.exists());
    // Without --dual the diagram of two sites is the whole answer.
    assert_eq!(
        code(&["voronoi", &ico, "--sites", "2", "--out", s(&cells)]).0,
        0
    );
    assert_eq!(
        code(&["voronoi", &ico, "--sites", "0", "--out", s(&cells)]).0,
        1
    );
}

#[test]
fn remesh_exits_3_for_an_empty_or_invalid_dual_and_1_for_a_broken_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let ico = fixture("icosphere.obj");
    let good = dir.path().join("r.obj");
    let args = ["--max-iter", "2", "--quiet"];
    let run = |n: &str, out: &std::path::Path| {
        let mut a = vec!["remesh", ico.as_str(), "--sites", n, "--out", s(out)];
        a.extend(args);
        code(&a)
    };
    assert_eq!(run("40", &good).0, 0);
    let empty = dir.path().join("e.obj");
    assert_eq!(run("2", &empty).0, 3);
    assert!(empty.exists(), "the output is written");
    let broken = dir.path().join("b.obj");
    let (c, _) = code(&[
        "remesh",
        &fixture("broken_nan_vertex.obj"),
        "--sites",
        "10",
        "--out",
        s(&broken),
    ]);
    assert_eq!(c, 1);
    assert!(!broken.exists(), "an error writes nothing");
}

#[test]
fn quality_and_render_exit_0_for_a_result_and_1_for_an_unusable_file() {
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(code(&["quality", &fixture("torus.obj")]).0, 0);
    assert_eq!(code(&["quality", &fixture("broken_truncated.ply")]).0, 1);
    let png = dir.path().join("t.png");
    assert_eq!(
        code(&["render", &fixture("torus.obj"), "--out", s(&png)]).0,
        0
    );
    // Render draws any readable file (triangles with a non-finite corner are left out).
    let nan = dir.path().join("n.png");
    assert_eq!(
        code(&[
            "render",
            &fixture("broken_nan_vertex.obj"),
            "--out",
            s(&nan)
        ])
        .0,
        0
    );
    let bad = dir.path().join("b.png");
    assert_eq!(
        code(&["render", &fixture("broken_truncated.ply"), "--out", s(&bad)]).0,
        1
    );
    assert!(!bad.exists());
}

#[test]
fn a_reader_closing_standard_output_early_ends_the_command_quietly_with_141() {
    // `icvt info --json | head -1`: the reader is gone before icvt writes its report. The
    // pipe's read end is closed before icvt starts, so that a fast command cannot write
    // into the pipe's buffer first (which succeeds, and exits 0).
    for args in [
        vec!["info", "--json"],
        vec!["quality", "--json"],
        vec!["geodesic", "--source", "v:0", "--json"],
    ] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_icvt"))
            .args(&args)
            .arg(fixture("torus.obj"))
            .stdout(writer)
            .stderr(std::process::Stdio::piped())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert_eq!(out.status.code(), Some(141), "{args:?}: {stderr}");
        assert!(stderr.is_empty(), "{args:?}: {stderr}");
    }
}

/// `--max-time` of `geodesic` and `voronoi`: a limit the computation cannot meet ends it
/// with exit code 1, a message naming the flag and no output; a generous one (even one too
/// large to represent as an instant) changes nothing; zero, negative or NaN limits are
/// refused before any work.
#[test]
fn max_time_stops_geodesic_and_voronoi_with_1_and_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    let spring = fixture("spring.obj");
    let cells = dir.path().join("cells.ply");
    let (c, stderr) = code(&[
        "voronoi",
        &spring,
        "--sites",
        "3000",
        "--max-time",
        "1e-6",
        "--out",
        s(&cells),
    ]);
    assert_eq!(c, 1, "{stderr}");
    assert!(stderr.contains("--max-time"), "{stderr}");
    assert!(!cells.exists());
    let dist = dir.path().join("d.csv");
    let (c, stderr) = code(&[
        "geodesic",
        &spring,
        "--source",
        "v:0",
        "--at",
        "f:0:0.2,0.3,0.5",
        "--max-time",
        "1e-6",
        "--out",
        s(&dist),
    ]);
    assert_eq!(c, 1, "{stderr}");
    assert!(stderr.contains("--max-time"), "{stderr}");
    assert!(!dist.exists());
    for generous in ["600", "1e300"] {
        let (c, stderr) = code(&[
            "voronoi",
            &spring,
            "--sites",
            "300",
            "--max-time",
            generous,
            "--out",
            s(&cells),
        ]);
        assert_eq!(c, 0, "{generous}: {stderr}");
    }
    for bad in ["0", "-1", "NaN", "inf"] {
        let (c, stderr) = code(&[
            "voronoi",
            &spring,
            "--sites",
            "300",
            &format!("--max-time={bad}"),
            "--out",
            s(&cells),
        ]);
        assert_eq!(c, 1, "{bad}: {stderr}");
        assert!(stderr.contains("--max-time"), "{bad}: {stderr}");
    }
}
