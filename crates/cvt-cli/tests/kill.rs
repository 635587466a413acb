//! Nothing lost: a remesh stopped by a signal at a random moment leaves, at its output path,
//! either the file that was there before or a complete new one, never a partial one; the
//! temporary files of killed writers are removed by the next write there.

mod common;

use common::{icvt, s};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;
use test_support::{SplitMix64, fixture_path};

/// `icvt remesh` of the torus fixture, 200 sites, seed `seed`, into `out`.
fn remesh(out: &Path, seed: &str) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_icvt"));
    c.args([
        "remesh",
        fixture_path("torus.obj").to_str().unwrap(),
        "--sites",
        "200",
        "--max-iter",
        "15",
        "--seed",
        seed,
        "--out",
        s(out),
        "--quiet",
    ])
    .stderr(Stdio::null());
    c
}

/// Whether `bytes` are a whole remesh output: an OBJ that reads, with the 200 vertices.
fn complete(bytes: &[u8], dir: &Path) -> bool {
    let check = dir.join("check.obj");
    std::fs::write(&check, bytes).unwrap();
    halfedge::io::read_path(&check)
        .is_ok_and(|soup| soup.n_vertices() == 200 && !soup.faces.is_empty())
}

/// 20 trials (fixed seed), SIGKILL and SIGINT in turn, each at a random moment between the
/// start and 1.2 times an uninterrupted run's time: after SIGKILL the output is byte for
/// byte the previous file or the uninterrupted run's; after SIGINT (which writes the sites
/// so far and exits 130) the previous file or a complete output. At the end one more
/// uninterrupted write leaves no temporary file behind.
#[cfg(target_os = "linux")]
#[test]
fn a_remesh_stopped_at_random_moments_leaves_the_previous_file_or_a_complete_new_one() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.obj");
    // The previous file (seed 1), and what an uninterrupted run with seed 2 writes.
    assert!(remesh(&out, "1").status().unwrap().success());
    let previous = std::fs::read(&out).unwrap();
    let t0 = Instant::now();
    assert!(remesh(&out, "2").status().unwrap().success());
    let run = t0.elapsed();
    let finished = std::fs::read(&out).unwrap();
    assert_ne!(previous, finished);
    let mut rng = SplitMix64::new(2026);
    let mut before = previous.clone();
    std::fs::write(&out, &before).unwrap();
    let (mut kept, mut replaced) = (0, 0);
    for trial in 0..20 {
        let mut child = remesh(&out, "2").spawn().unwrap();
        std::thread::sleep(run.mul_f64(1.2 * rng.next_f64()));
        let sigint = trial % 2 == 1;
        if sigint {
            let _ = Command::new("kill")
                .args(["-INT", &child.id().to_string()])
                .status();
        } else {
            let _ = child.kill();
        }
        let status = child.wait().unwrap();
        let now = std::fs::read(&out).unwrap();
        if now == before {
            kept += 1;
        } else {
            replaced += 1;
            if sigint {
                assert!(
                    complete(&now, dir.path()),
                    "trial {trial} (SIGINT, {status}): an incomplete output"
                );
            } else {
                assert_eq!(
                    now, finished,
                    "trial {trial} (SIGKILL, {status}): a partial output"
                );
            }
        }
        before = now;
    }
    eprintln!("{kept} trials left the previous file, {replaced} a new one");
    // One more write removes what the killed writers left.
    assert!(remesh(&out, "1").status().unwrap().success());
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    let (code, _, _) = icvt(&["info", s(&out)]);
    assert_eq!(code, 0);
}
