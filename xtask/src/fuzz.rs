//! `cargo xtask fuzz`: structure-aware mutation fuzzing of the readers, the sites-file
//! parser and the pipeline, on the stable toolchain (no coverage instrumentation: the
//! feedback is the set of distinct outcomes, an error kind or a successful parse, and
//! inputs that reach a new one join the corpus).
//!
//! Every input is a pure function of `(seed, execution number)`, so a finding (a panic, or a
//! broken invariant) is reproduced by `--replay N` with the same seed and target, even after
//! an abort that a panic hook cannot see (an allocation failure). Findings are written to
//! `target/fuzz/findings/` for the regression tests (`crates/halfedge/tests/fuzz_regressions.rs`).

mod exercise;

use anyhow::{Result, bail};
use exercise::{Fixtures, Outcome, Rng, exercise};
use halfedge::io::{Attributes, write_path};
use std::collections::HashSet;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The fuzz targets, in the order `all` runs them.
pub const TARGETS: [&str; 11] = [
    "obj",
    "off",
    "ply-ascii",
    "ply-le",
    "ply-be",
    "stl-ascii",
    "stl-binary",
    "gltf",
    "glb",
    "sites",
    "pipeline",
];

/// Most inputs kept beside the seeds (those that reached a new outcome).
const MAX_CORPUS: usize = 4096;

/// What `cargo xtask fuzz` was asked to do.
pub struct FuzzOptions {
    /// Targets to run (names of [`TARGETS`]).
    pub targets: Vec<String>,
    /// Wall time per target.
    pub seconds: f64,
    /// The generator's seed.
    pub seed: u64,
    /// Run only this execution (of the one target given), printing the input and outcome.
    pub replay: Option<u64>,
}

/// Runs the fuzz targets of `options`.
pub fn run(root: &Path, options: &FuzzOptions) -> Result<()> {
    let findings_dir = root.join("target/fuzz/findings");
    let fx = Fixtures::load(root)?;
    let mut total_findings = 0;
    for target in &options.targets {
        let seeds = seed_corpus(&fx, target)?;
        if let Some(n) = options.replay {
            let (input, outcome) = replay(target, &seeds, &fx, options.seed, n);
            println!("{target} #{n}: {} bytes", input.len());
            println!(
                "{}",
                String::from_utf8_lossy(&input[..input.len().min(2000)])
            );
            println!("outcome: {outcome:?}");
            continue;
        }
        let previous_hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let report = fuzz_target(target, &seeds, &fx, options, &findings_dir);
        std::panic::set_hook(previous_hook);
        let report = report?;
        println!(
            "| {target} | {} | {} | {} | {} |",
            report.executions, report.corpus, report.outcomes, report.findings
        );
        total_findings += report.findings;
    }
    if total_findings > 0 {
        bail!(
            "{total_findings} finding(s) written to {}",
            findings_dir.display()
        );
    }
    Ok(())
}

/// Writes the seed corpus of each of `targets` into `dir/TARGET/` (`seed-NNN` files), for
/// AFL (`cargo xtask afl`): the same seeds as the mutation fuzzer's, and for `pipeline`
/// sixteen of its generated cases (its seeds are only mesh numbers).
pub fn write_seeds(root: &Path, dir: &Path, targets: &[String]) -> Result<()> {
    let fx = Fixtures::load(root)?;
    for target in targets {
        let mut seeds = seed_corpus(&fx, target)?;
        if target == "pipeline" {
            let mut rng = Rng(0x5eed);
            seeds = (0..16).map(|_| pipeline_input(&mut rng, &seeds)).collect();
        }
        let out = dir.join(target);
        if out.exists() {
            std::fs::remove_dir_all(&out)?;
        }
        std::fs::create_dir_all(&out)?;
        for (i, s) in seeds.iter().enumerate() {
            std::fs::write(out.join(format!("seed-{i:03}")), s)?;
        }
    }
    Ok(())
}

/// Tallies of one target's run.
struct Report {
    executions: u64,
    corpus: usize,
    outcomes: usize,
    findings: usize,
}

fn fuzz_target(
    target: &str,
    seeds: &[Vec<u8>],
    fx: &Fixtures,
    options: &FuzzOptions,
    findings_dir: &Path,
) -> Result<Report> {
    let started = Instant::now();
    let budget = Duration::from_secs_f64(options.seconds);
    let mut corpus: Vec<Vec<u8>> = Vec::new();
    let mut outcomes: HashSet<Outcome> = HashSet::new();
    let mut findings = 0;
    let mut n = 0u64;
    while started.elapsed() < budget {
        let (input, outcome) = one_execution(target, seeds, &corpus, fx, options.seed, n);
        if let Outcome::Finding(what) = &outcome {
            std::fs::create_dir_all(findings_dir)?;
            let path = findings_dir.join(format!("{target}-{}-{n}.bin", options.seed));
            std::fs::write(&path, &input)?;
            eprintln!("finding: {target} #{n}: {what} ({})", path.display());
            findings += 1;
        }
        if outcomes.insert(outcome) && corpus.len() < MAX_CORPUS {
            corpus.push(input);
        }
        n += 1;
    }
    Ok(Report {
        executions: n,
        corpus: seeds.len() + corpus.len(),
        outcomes: outcomes.len(),
        findings,
    })
}

/// Execution `n` of a run with `seed`, as the run made it: the corpus grows in execution
/// order, so it is rebuilt by running executions `0..n` first.
fn replay(target: &str, seeds: &[Vec<u8>], fx: &Fixtures, seed: u64, n: u64) -> (Vec<u8>, Outcome) {
    let mut corpus: Vec<Vec<u8>> = Vec::new();
    let mut seen = HashSet::new();
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    for k in 0..n {
        let (input, outcome) = one_execution(target, seeds, &corpus, fx, seed, k);
        if seen.insert(outcome) && corpus.len() < MAX_CORPUS {
            corpus.push(input);
        }
    }
    std::panic::set_hook(hook);
    one_execution(target, seeds, &corpus, fx, seed, n)
}

/// Execution `n` of a run with `seed`: its input (a stack of mutations of a seed or of a
/// corpus entry, or a pipeline case) and what it gave.
fn one_execution(
    target: &str,
    seeds: &[Vec<u8>],
    corpus: &[Vec<u8>],
    fx: &Fixtures,
    seed: u64,
    n: u64,
) -> (Vec<u8>, Outcome) {
    let mut rng = Rng(seed ^ n.wrapping_mul(0xA076_1D64_78BD_642F));
    let input = if target == "pipeline" {
        pipeline_input(&mut rng, seeds)
    } else {
        let pool = if !corpus.is_empty() && rng.below(2) == 0 {
            corpus
        } else {
            seeds
        };
        let mut data = pool[rng.below(pool.len())].clone();
        let binary = matches!(target, "ply-le" | "ply-be" | "stl-binary" | "glb");
        for _ in 0..1 + rng.below(4) {
            mutate(&mut data, &mut rng, seeds, binary);
        }
        data
    };
    let outcome = match catch_unwind(AssertUnwindSafe(|| exercise(target, &input, fx))) {
        Ok(o) => o,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                .unwrap_or_default();
            Outcome::Finding(format!("panic: {msg}"))
        }
    };
    (input, outcome)
}

// ---- inputs ----------------------------------------------------------------------------

/// Replacements for a number token of a text format.
const NUMBERS: [&str; 18] = [
    "0",
    "-1",
    "1",
    "3",
    "-0",
    "2147483648",
    "4294967295",
    "4294967296",
    "18446744073709551615",
    "99999999999999999999",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "0.5",
    "1e400",
];

/// 32-bit words a binary format is seeded with.
const WORDS: [u32; 10] = [
    0,
    1,
    3,
    0xFFFF_FFFF,
    0x7FFF_FFFF,
    0x8000_0000,
    0x7FC0_0000, // f32 NaN
    0x7F80_0000, // f32 inf
    0x0000_0100,
    0x0100_0000,
];

/// One mutation of `data`.
fn mutate(data: &mut Vec<u8>, rng: &mut Rng, seeds: &[Vec<u8>], binary: bool) {
    let len = data.len();
    let pos = rng.below(len + 1);
    match rng.below(if binary { 8 } else { 9 }) {
        0 if len > 0 => data[pos.min(len - 1)] ^= 1 << rng.below(8),
        1 if len > 0 => {
            let b = [
                0u8, 0xFF, b'\n', b' ', b'-', b'9', b'e', b'.', b'/', b'"', b'{',
            ];
            data[pos.min(len - 1)] = b[rng.below(b.len())];
        }
        2 => data.truncate(pos),
        3 if len > 0 => {
            let end = (pos + 1 + rng.below(64)).min(len);
            data.drain(pos.min(len - 1)..end);
        }
        4 if len > 0 => {
            let start = rng.below(len);
            let end = (start + 1 + rng.below(256)).min(len);
            let chunk = data[start..end].to_vec();
            data.splice(pos..pos, chunk);
        }
        5 => {
            // Splice a chunk of another seed.
            let other = &seeds[rng.below(seeds.len())];
            if !other.is_empty() {
                let start = rng.below(other.len());
                let end = (start + 1 + rng.below(256)).min(other.len());
                data.splice(pos..pos, other[start..end].iter().copied());
            }
        }
        6 | 7 if binary && len >= 4 => {
            let at = rng.below(len - 3);
            let w = WORDS[rng.below(WORDS.len())];
            let bytes = if rng.below(2) == 0 {
                w.to_le_bytes()
            } else {
                w.to_be_bytes()
            };
            data[at..at + 4].copy_from_slice(&bytes);
        }
        _ => replace_number(data, rng),
    }
}

/// Replaces one number token (a run of digits, signs, dots and exponents) of a text input.
fn replace_number(data: &mut Vec<u8>, rng: &mut Rng) {
    let is_num = |b: u8| b.is_ascii_digit() || matches!(b, b'-' | b'+' | b'.' | b'e' | b'E');
    let starts: Vec<usize> = (0..data.len())
        .filter(|&i| data[i].is_ascii_digit() && (i == 0 || !is_num(data[i - 1])))
        .collect();
    if starts.is_empty() {
        return;
    }
    let start = starts[rng.below(starts.len())];
    let mut end = start;
    while end < data.len() && is_num(data[end]) {
        end += 1;
    }
    let with = NUMBERS[rng.below(NUMBERS.len())].as_bytes();
    data.splice(start..end, with.iter().copied());
}

/// A pipeline input: a small fixture, perturbed, with a scale, sites and options, as the
/// bytes the pipeline target decodes (so that findings are files like the others).
fn pipeline_input(rng: &mut Rng, seeds: &[Vec<u8>]) -> Vec<u8> {
    let mut out = Vec::new();
    out.push(rng.below(seeds.len()) as u8); // mesh
    out.extend_from_slice(&rng.next().to_le_bytes()); // perturbation seed
    out.push(rng.below(6) as u8); // perturbation kind
    out.push(rng.below(256) as u8); // scale exponent (biased)
    out.push(1 + rng.below(40) as u8); // sites
    out.push(rng.below(4) as u8); // method and chord
    out
}

/// The seed corpus of `target`: the small fixtures written in its format, and the broken
/// fixtures of that format.
fn seed_corpus(fx: &Fixtures, target: &str) -> Result<Vec<Vec<u8>>> {
    let mut seeds = Vec::new();
    let scratch = std::env::temp_dir().join(format!("icvt-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&scratch)?;
    for (i, soup) in fx.soups.iter().enumerate() {
        let positions: Vec<[f64; 3]> = (0..soup.n_vertices())
            .map(|v| soup.position(v).to_array())
            .collect();
        let bytes = match target {
            "off" => off_text(&positions, &soup.faces),
            "ply-ascii" => ply(&positions, &soup.faces, "ascii"),
            "ply-le" => ply(&positions, &soup.faces, "binary_little_endian"),
            "ply-be" => ply(&positions, &soup.faces, "binary_big_endian"),
            "stl-ascii" => stl_ascii(&positions, &soup.faces),
            "stl-binary" => stl_binary(&positions, &soup.faces),
            "sites" => sites_text(i),
            "pipeline" => vec![i as u8],
            ext => write_with_halfedge(&scratch, ext, &positions, &soup.faces)?,
        };
        seeds.push(bytes);
    }
    let _ = std::fs::remove_dir_all(&scratch);
    let broken_ext = match target {
        "obj" => "obj",
        "off" => "off",
        "ply-ascii" => "ply",
        _ => "-",
    };
    for (name, bytes) in &fx.broken {
        if name.ends_with(broken_ext) {
            seeds.push(bytes.clone());
        }
    }
    Ok(seeds)
}

fn write_with_halfedge(
    dir: &Path,
    ext: &str,
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
) -> Result<Vec<u8>> {
    let path: PathBuf = dir.join(format!("seed.{ext}"));
    let p: Vec<glam::DVec3> = positions.iter().map(|&a| glam::DVec3::from(a)).collect();
    write_path(&path, &p, faces, &Attributes::default())?;
    Ok(std::fs::read(&path)?)
}

fn off_text(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> Vec<u8> {
    let mut s = format!("OFF\n{} {} 0\n", positions.len(), faces.len());
    for p in positions {
        s += &format!("{} {} {}\n", p[0], p[1], p[2]);
    }
    for f in faces {
        s += &format!("3 {} {} {}\n", f[0], f[1], f[2]);
    }
    s.into_bytes()
}

fn ply(positions: &[[f64; 3]], faces: &[[u32; 3]], encoding: &str) -> Vec<u8> {
    let mut out = format!(
        "ply\nformat {encoding} 1.0\nelement vertex {}\nproperty float x\nproperty float y\n\
         property float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        positions.len(),
        faces.len()
    )
    .into_bytes();
    let big = encoding == "binary_big_endian";
    let f32b = |x: f32| {
        if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    let i32b = |x: i32| {
        if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    for p in positions {
        if encoding == "ascii" {
            out.extend(format!("{} {} {}\n", p[0], p[1], p[2]).bytes());
        } else {
            for &c in p {
                out.extend(f32b(c as f32));
            }
        }
    }
    for f in faces {
        if encoding == "ascii" {
            out.extend(format!("3 {} {} {}\n", f[0], f[1], f[2]).bytes());
        } else {
            out.push(3);
            for &v in f {
                out.extend(i32b(v as i32));
            }
        }
    }
    out
}

fn stl_ascii(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> Vec<u8> {
    let mut s = String::from("solid fuzz\n");
    for f in faces {
        s += "facet normal 0 0 0\nouter loop\n";
        for &v in f {
            let p = positions[v as usize];
            s += &format!("vertex {} {} {}\n", p[0], p[1], p[2]);
        }
        s += "endloop\nendfacet\n";
    }
    s += "endsolid fuzz\n";
    s.into_bytes()
}

fn stl_binary(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out.extend((faces.len() as u32).to_le_bytes());
    for f in faces {
        out.extend([0u8; 12]);
        for &v in f {
            for c in positions[v as usize] {
                out.extend((c as f32).to_le_bytes());
            }
        }
        out.extend([0u8; 2]);
    }
    out
}

fn sites_text(i: usize) -> Vec<u8> {
    [
        "face,b0,b1,b2\n0,1,0,0\n3,0.2,0.3,0.5\n",
        "# sites\n\n5,0.25,0.25,0.5\n7,0,0,1\n",
        "1,0.333333333333,0.333333333333,0.333333333334\n",
        "face,b0,b1,b2\n2,0.5,0.5,0\n2,0.5,0.5,0\n",
    ][i % 4]
        .as_bytes()
        .to_vec()
}
