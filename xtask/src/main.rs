//! Project automation for the icvt workspace: `cargo xtask <command>`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Result, bail};

mod afl;
mod bench;
mod crosscheck;
mod fixtures;
mod fuzz;
mod gallery;
mod meshes;
mod surface_distance;
mod tidy;

const HELP: &str = "\
cargo xtask <command> [options]

Commands:
  fixtures [--out DIR] [--check]
      Write the deterministic procedural test meshes into DIR (default: <workspace>/fixtures).
      With --check, regenerate into a scratch directory and fail if DIR differs (byte for
      byte, or in its set of files) instead of writing.
  gallery [--out DIR] [--meshes DIR]
      Build the release icvt binary and draw the pictures of docs/gallery into DIR (default:
      <workspace>/docs/gallery): CVT cells and remeshed dual of the shared bunny (from DIR
      given by --meshes, default <workspace>/../shared/meshes; the genus3 fixture when it is
      missing), the spring's remesh close-up, a geodesic distance map and the L-BFGS vs
      Lloyd convergence plot. Each icvt command is printed as it runs.
  bench [--meshes DIR] [--bench-meshes DIR] [--peer vorpalite=PATH] [--runs N] [--iters K]
        [--only NAME@SITES,...] [--quick]
      Build the release icvt binary and measure the whole pipeline on the shared meshes
      (default DIR <workspace>/../shared/meshes; the subdivided rows from --bench-meshes,
      default <workspace>/target/bench-meshes, skipped when absent): single-source geodesics
      on horse and turbineblade, and `icvt remesh` with its defaults (--iters K: exactly K
      iterations) on the vorpalite table's meshes and site counts plus fertility_l2@1500,
      horse_l1@1500 and horse_l2@5000. --peer vorpalite=PATH: a vorpalite binary you built,
      run isotropic (pts=N remesh:anisotropy=0) alternating with icvt, N runs each (default
      3), fastest kept; both outputs get the same quality, genus, Hausdorff distance and area
      measures, and the ratio and the criteria checks are printed. --only: just these rows.
      --quick: bunny@500 and kitten@500, one run. Prints the Markdown tables of
      docs/BENCHMARKS.md.
  meshes [--shared DIR] [--out DIR] [--only NAME...]
      Write large benchmark meshes derived from the shared meshes (DIR given by --shared,
      default <workspace>/../shared/meshes) by Loop subdivision into the --out DIR (default
      <workspace>/target/bench-meshes; never committed): NAME_l1.obj and NAME_l2.obj after
      one and two rounds. Default: bunny, kitten, fertility, horse and turbineblade at level
      1, fertility and horse at level 2. --only NAME_lN... writes just those (any shared
      mesh, any level >= 1); a bare NAME means its default levels, or level 1. Files newer
      than their input are skipped (delete one to rebuild it).
  crosscheck [--shared DIR] [--quick] [--only GROUP]
      Run every exactness cross-check and print one Markdown table (check, mesh, n, worst
      error, tolerance, result): geodesics against DIR/reference/geodesic (default DIR
      $ICVT_SHARED_DIR, else <workspace>/../shared) and analytic cases, cell areas against
      the mesh area, the flat grids' cells against the Euclidean Voronoi cells, evaluate's
      energies, masses and moments against an adaptive quadrature, output genus against
      input genus. Exits non-zero when a check fails; without DIR, runs the fixture-only
      checks. --quick: small meshes only. --only GROUP (repeatable): geodesic, cell areas,
      flat Voronoi, quadrature, genus.
  fuzz [TARGET...] [--seconds S] [--seed N] [--replay N]
      Structure-aware mutation fuzzing on the stable toolchain (no coverage
      instrumentation; inputs that reach a new outcome join the corpus): TARGETs obj, off,
      ply-ascii, ply-le, ply-be, stl-ascii, stl-binary, gltf, glb (the readers, then
      inspection, repair and the mesh build), sites (the sites-file parser), pipeline
      (geodesics, diagram, dual and one optimiser step on perturbed small fixtures); default
      all. Runs each for S seconds (default 60) from seed N (default 0) and prints a table
      row per target (executions, corpus, distinct outcomes, findings). A panic or a broken
      invariant is written to target/fuzz/findings/ and makes the command fail. Every input
      is a function of the seed and its execution number: --replay N reruns execution N of
      the one TARGET given and prints it. Run it in release (`cargo run --release -p xtask
      -- fuzz`).
  afl [TARGET...] [--seconds S] [--jobs J]
      Coverage-guided fuzzing with AFL++ on the stable toolchain (needs `cargo install
      cargo-afl`): the TARGETs of `fuzz`, each input through the same checks; writes the
      seeds to target/afl/seeds/, builds the harness xtask/afl with `cargo afl build`, runs
      `cargo afl fuzz` for S seconds per target (default 300), J targets at once (default
      2), and prints a row per target (executions, corpus, edge coverage, crashes, hangs).
      Fails when a target saved a crash or a hang (kept in target/afl/out/TARGET/).
  tidy
      Check that the docs are true to the code (reads files, builds nothing): every crate,
      subcommand and bench named in docs/ARCHITECTURE.md (and subcommands in the README),
      every `icvt` subcommand and flag the README names declared, every `Error::Variant`
      ARCHITECTURE.md names declared, every workspace dependency used, no absolute path of
      one machine in a tracked text file. Exits non-zero listing each drift.
  help, --help, -h
      Print this text.
";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: &[String]) -> Result<()> {
    match args.first().map(String::as_str) {
        None | Some("help" | "--help" | "-h") => {
            print!("{HELP}");
            Ok(())
        }
        Some("fixtures") => fixtures_cmd(&args[1..]),
        Some("gallery") => gallery_cmd(&args[1..]),
        Some("bench") => bench_cmd(&args[1..]),
        Some("meshes") => meshes_cmd(&args[1..]),
        Some("crosscheck") => crosscheck::cmd(&args[1..], HELP),
        Some("fuzz") => fuzz_cmd(&args[1..]),
        Some("afl") => afl_cmd(&args[1..]),
        Some("tidy") => match args.get(1).map(String::as_str) {
            None => tidy::run(
                fixtures::default_dir()
                    .parent()
                    .expect("the fixtures folder lies in the workspace root"),
            ),
            Some("--help" | "-h") => {
                print!("{HELP}");
                Ok(())
            }
            Some(other) => bail!("unknown option `{other}` for `tidy`\n\n{HELP}"),
        },
        Some(other) => bail!("unknown command `{other}`\n\n{HELP}"),
    }
}

fn afl_cmd(args: &[String]) -> Result<()> {
    let mut options = afl::AflOptions {
        targets: Vec::new(),
        seconds: 300,
        jobs: 2,
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--seconds" => match it.next().map(|n| n.parse::<u64>()) {
                Some(Ok(s)) if s > 0 => options.seconds = s,
                _ => bail!("--seconds needs a whole number > 0"),
            },
            "--jobs" => match it.next().map(|n| n.parse::<usize>()) {
                Some(Ok(j)) if j > 0 => options.jobs = j,
                _ => bail!("--jobs needs a whole number > 0"),
            },
            "--help" | "-h" => {
                print!("{HELP}");
                return Ok(());
            }
            t if fuzz::TARGETS.contains(&t) => options.targets.push(t.to_owned()),
            other => bail!("unknown target or option `{other}` for `afl`\n\n{HELP}"),
        }
    }
    if options.targets.is_empty() {
        options.targets = fuzz::TARGETS.iter().map(|t| (*t).to_owned()).collect();
    }
    let root = fixtures::default_dir();
    let root = root
        .parent()
        .expect("the fixtures folder lies in the workspace root");
    afl::run(root, &options)
}

fn fuzz_cmd(args: &[String]) -> Result<()> {
    let mut options = fuzz::FuzzOptions {
        targets: Vec::new(),
        seconds: 60.0,
        seed: 0,
        replay: None,
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--seconds" => match it.next().map(|n| n.parse::<f64>()) {
                Some(Ok(s)) if s > 0.0 && s.is_finite() => options.seconds = s,
                _ => bail!("--seconds needs a positive number"),
            },
            "--seed" => match it.next().map(|n| n.parse::<u64>()) {
                Some(Ok(n)) => options.seed = n,
                _ => bail!("--seed needs a whole number"),
            },
            "--replay" => match it.next().map(|n| n.parse::<u64>()) {
                Some(Ok(n)) => options.replay = Some(n),
                _ => bail!("--replay needs an execution number"),
            },
            "--help" | "-h" => {
                print!("{HELP}");
                return Ok(());
            }
            t if fuzz::TARGETS.contains(&t) => options.targets.push(t.to_owned()),
            "all" => options
                .targets
                .extend(fuzz::TARGETS.iter().map(|t| (*t).to_owned())),
            other => bail!("unknown target or option `{other}` for `fuzz`\n\n{HELP}"),
        }
    }
    if options.targets.is_empty() {
        options.targets = fuzz::TARGETS.iter().map(|t| (*t).to_owned()).collect();
    }
    if options.replay.is_some() && options.targets.len() != 1 {
        bail!("--replay needs exactly one target");
    }
    let root = fixtures::default_dir();
    let root = root
        .parent()
        .expect("the fixtures folder lies in the workspace root");
    println!("| target | executions | corpus | outcomes | findings |");
    println!("|---|---:|---:|---:|---:|");
    fuzz::run(root, &options)
}

fn bench_cmd(args: &[String]) -> Result<()> {
    let mut options = bench::BenchOptions {
        meshes: None,
        bench_meshes: None,
        peer: None,
        runs: 3,
        iters: None,
        only: Vec::new(),
        quick: false,
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--meshes" => match it.next() {
                Some(dir) => options.meshes = Some(PathBuf::from(dir)),
                None => bail!("--meshes needs a directory"),
            },
            "--bench-meshes" => match it.next() {
                Some(dir) => options.bench_meshes = Some(PathBuf::from(dir)),
                None => bail!("--bench-meshes needs a directory"),
            },
            "--peer" => match it.next().and_then(|p| p.strip_prefix("vorpalite=")) {
                Some(path) if !path.is_empty() => options.peer = Some(PathBuf::from(path)),
                _ => bail!("--peer needs vorpalite=PATH (the only peer the bench drives)"),
            },
            "--runs" => match it.next().map(|n| n.parse::<usize>()) {
                Some(Ok(n)) if n > 0 => options.runs = n,
                _ => bail!("--runs needs a positive number"),
            },
            "--iters" => match it.next().map(|n| n.parse::<usize>()) {
                Some(Ok(n)) if n > 0 => options.iters = Some(n),
                _ => bail!("--iters needs a positive number"),
            },
            "--only" => match it.next() {
                Some(spec) => options.only = bench::parse_only(spec)?,
                None => bail!("--only needs NAME@SITES[,NAME@SITES...]"),
            },
            "--quick" => options.quick = true,
            "--help" | "-h" => {
                print!("{HELP}");
                return Ok(());
            }
            other => bail!("unknown option `{other}` for `bench`\n\n{HELP}"),
        }
    }
    bench::run(&options)
}

fn meshes_cmd(args: &[String]) -> Result<()> {
    let mut options = meshes::MeshesOptions {
        shared: None,
        out: None,
        only: Vec::new(),
    };
    let mut it = args.iter().peekable();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--shared" => match it.next() {
                Some(dir) => options.shared = Some(PathBuf::from(dir)),
                None => bail!("--shared needs a directory"),
            },
            "--out" => match it.next() {
                Some(dir) => options.out = Some(PathBuf::from(dir)),
                None => bail!("--out needs a directory"),
            },
            "--only" => {
                let before = options.only.len();
                while let Some(name) = it.next_if(|n| !n.starts_with('-')) {
                    options.only.push(name.clone());
                }
                if options.only.len() == before {
                    bail!("--only needs at least one mesh name, e.g. horse_l2");
                }
            }
            "--help" | "-h" => {
                print!("{HELP}");
                return Ok(());
            }
            other => bail!("unknown option `{other}` for `meshes`\n\n{HELP}"),
        }
    }
    meshes::run(&options)
}

fn gallery_cmd(args: &[String]) -> Result<()> {
    let mut out = gallery::default_dir();
    let mut meshes = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => match it.next() {
                Some(dir) => out = PathBuf::from(dir),
                None => bail!("--out needs a directory"),
            },
            "--meshes" => match it.next() {
                Some(dir) => meshes = Some(PathBuf::from(dir)),
                None => bail!("--meshes needs a directory"),
            },
            "--help" | "-h" => {
                print!("{HELP}");
                return Ok(());
            }
            other => bail!("unknown option `{other}` for `gallery`\n\n{HELP}"),
        }
    }
    gallery::run(&out, meshes)
}

fn fixtures_cmd(args: &[String]) -> Result<()> {
    let mut out = fixtures::default_dir();
    let mut check = false;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => match it.next() {
                Some(dir) => out = PathBuf::from(dir),
                None => bail!("--out needs a directory"),
            },
            "--check" => check = true,
            "--help" | "-h" => {
                print!("{HELP}");
                return Ok(());
            }
            other => bail!("unknown option `{other}` for `fixtures`\n\n{HELP}"),
        }
    }
    if check {
        fixtures::check(&out)?;
        println!("fixtures in {} are up to date", out.display());
        return Ok(());
    }
    let extra = fixtures::write_all(&out)?;
    for f in fixtures::generate() {
        let size = f.bytes.len();
        match f.stats {
            Some(s) => println!(
                "{:<28} {:>8} B  V={} E={} F={} chi={} genus={} boundary loops={}",
                f.file, size, s.v, s.e, s.f, s.chi, s.genus, s.boundary_loops
            ),
            None => println!("{:<28} {:>8} B", f.file, size),
        }
    }
    for e in extra {
        eprintln!(
            "warning: {} is not produced by the generator",
            out.join(e).display()
        );
    }
    println!("wrote fixtures to {}", out.display());
    Ok(())
}
