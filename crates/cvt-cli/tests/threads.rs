//! Determinism through the binary: the thread count changes no output byte and no report
//! value other than the timings.

mod common;

use common::s;
use serde_json::Value;
use std::process::Command;
use test_support::fixture_path;

/// `icvt remesh` of the torus with 300 sites (enough for the propagation with kept windows
/// to be split in two parts) and 8 iterations, on 1, 2 and 8 threads (`RAYON_NUM_THREADS`):
/// the OBJ and the sites CSV are byte-identical, and the reports equal once `time_s` and
/// the output's path are removed.
#[test]
fn remesh_outputs_and_reports_do_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let run = |threads: usize| {
        let (out, sites, report) = (
            dir.path().join(format!("t{threads}.obj")),
            dir.path().join(format!("s{threads}.csv")),
            dir.path().join(format!("r{threads}.json")),
        );
        let status = Command::new(env!("CARGO_BIN_EXE_icvt"))
            .env("RAYON_NUM_THREADS", threads.to_string())
            .args([
                "remesh",
                fixture_path("torus.obj").to_str().unwrap(),
                "--sites",
                "300",
                "--max-iter",
                "8",
                "--out",
                s(&out),
                "--sites-out",
                s(&sites),
                "--report",
                s(&report),
                "--quiet",
            ])
            .status()
            .unwrap();
        assert!(status.success(), "{threads} threads: {status}");
        let mut r: Value =
            serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        r.as_object_mut().unwrap().remove("time_s");
        // The output's path is this run's own.
        r["output"].as_object_mut().unwrap().remove("path");
        (
            std::fs::read(&out).unwrap(),
            std::fs::read(&sites).unwrap(),
            r,
        )
    };
    let one = run(1);
    for threads in [2, 8] {
        let other = run(threads);
        assert!(one.0 == other.0, "{threads} threads: the OBJ differs");
        assert!(one.1 == other.1, "{threads} threads: the sites differ");
        assert_eq!(one.2, other.2, "{threads} threads: the report differs");
    }
}
