//! `cargo xtask afl`: coverage-guided fuzzing with AFL++ through cargo-afl, on the stable
//! toolchain. The harness (`xtask/afl`, outside the workspace) runs each input through
//! the same checks as `cargo xtask fuzz` (`fuzz/exercise.rs`); this command writes the
//! seed corpora, builds the harness with AFL's instrumentation (`cargo afl build`), runs
//! `cargo afl fuzz` for each target (`jobs` at a time) and prints a table row per target
//! from AFL's `fuzzer_stats`. Crashes and hangs stay in `target/afl/out/TARGET/default/`.

use anyhow::{Context, Result, bail};
use std::path::Path;
use std::process::{Child, Command};

/// What `cargo xtask afl` was asked to do.
pub struct AflOptions {
    /// Targets to run (names of [`crate::fuzz::TARGETS`]).
    pub targets: Vec<String>,
    /// Wall time per target.
    pub seconds: u64,
    /// Targets fuzzed at once (one core each).
    pub jobs: usize,
}

/// Runs the targets of `options` under AFL++ and prints their table.
pub fn run(root: &Path, options: &AflOptions) -> Result<()> {
    let base = root.join("target/afl");
    let seeds = base.join("seeds");
    crate::fuzz::write_seeds(root, &seeds, &options.targets)?;
    let build = base.join("build");
    let status = Command::new("cargo")
        .args(["afl", "build", "--release", "--manifest-path"])
        .arg(root.join("xtask/afl/Cargo.toml"))
        .env("CARGO_TARGET_DIR", &build)
        .status()
        .context("running `cargo afl build` (install it with `cargo install cargo-afl`)")?;
    if !status.success() {
        bail!("`cargo afl build` failed (is cargo-afl installed? `cargo install cargo-afl`)");
    }
    let binary = build.join("release/icvt-afl");
    println!("| target | executions | corpus | edges covered | crashes | hangs |");
    println!("|---|---:|---:|---:|---:|---:|");
    let mut failures = 0;
    std::fs::create_dir_all(base.join("out"))?;
    for batch in options.targets.chunks(options.jobs.max(1)) {
        let mut children: Vec<(&String, Child)> = Vec::new();
        for target in batch {
            let out = base.join("out").join(target);
            if out.exists() {
                std::fs::remove_dir_all(&out)?;
            }
            let log = std::fs::File::create(base.join(format!("{target}.log")))?;
            let child = Command::new("cargo")
                .args(["afl", "fuzz", "-i"])
                .arg(seeds.join(target))
                .arg("-o")
                .arg(&out)
                .args(["-V", &options.seconds.to_string()])
                // A pipeline input runs a propagation, a diagram and an optimiser step:
                // up to seconds on a perturbed mesh, far beyond AFL's automatic timeout
                // (a few hundred ms), so only an input past 10 s counts as a hang.
                .args(if target == "pipeline" {
                    &["-t", "10000"][..]
                } else {
                    &[][..]
                })
                .arg("--")
                .arg(&binary)
                .env("ICVT_FUZZ_TARGET", target)
                .env("ICVT_ROOT", root)
                .env("AFL_NO_UI", "1")
                .env("AFL_SKIP_CPUFREQ", "1")
                .env("AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES", "1")
                .stdout(log.try_clone()?)
                .stderr(log)
                .spawn()
                .context("running `cargo afl fuzz`")?;
            children.push((target, child));
        }
        for (target, mut child) in children {
            let status = child.wait()?;
            let stats = base.join("out").join(target).join("default/fuzzer_stats");
            let text = std::fs::read_to_string(&stats).with_context(|| {
                format!(
                    "{target}: no {} (AFL exited with {status}; see {})",
                    stats.display(),
                    base.join(format!("{target}.log")).display()
                )
            })?;
            let field = |name: &str| {
                text.lines()
                    .find_map(|l| {
                        let (k, v) = l.split_once(':')?;
                        (k.trim() == name).then(|| v.trim().to_owned())
                    })
                    .unwrap_or_else(|| "?".into())
            };
            let (crashes, hangs) = (field("saved_crashes"), field("saved_hangs"));
            if crashes != "0" || hangs != "0" {
                failures += 1;
            }
            println!(
                "| {target} | {} | {} | {} | {crashes} | {hangs} |",
                field("execs_done"),
                field("corpus_count"),
                field("bitmap_cvg"),
            );
        }
    }
    if failures > 0 {
        bail!(
            "{failures} target(s) saved crashes or hangs: see {}",
            base.join("out").display()
        );
    }
    Ok(())
}
