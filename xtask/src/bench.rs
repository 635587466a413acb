//! `cargo xtask bench`: the whole-pipeline figures of docs/BENCHMARKS.md, measured by the
//! release `icvt` binary on the shared meshes, side by side with a peer remesher.
//!
//! Geodesics: `icvt geodesic MESH --source v:0 --json` (single source, all vertices, no
//! windows kept) on horse and turbineblade, the `time_s` it reports.
//!
//! Remeshing, per row (mesh, sites): `icvt remesh MESH --sites N --out OUT --report R
//! --quiet` with icvt's defaults (its stopping rule; `--iters K` runs exactly K iterations
//! instead), and, with `--peer vorpalite=PATH`, `PATH MESH OUT pts=N
//! remesh:anisotropy=0` (isotropic, its default 5 Lloyd + 30 L-BFGS iterations). The two
//! alternate, `--runs` times each (default 3), and the fastest wall time of each is kept,
//! measured around the process. Both outputs are then measured the same way: quality by
//! `icvt quality --json`, genus by `icvt info --json`, the symmetric Hausdorff distance to
//! the input (in % of the input's bounding-box diagonal) and the area error by
//! [`crate::surface_distance`], the peak resident size by sampling `/proc/PID/status`.
//! Prints Markdown tables and, with a peer, the checks of the whole-run criteria.

use crate::surface_distance::{Surface, hausdorff};
use anyhow::{Context, Result, bail, ensure};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Options of `cargo xtask bench`.
pub struct BenchOptions {
    /// Folder of the shared meshes.
    pub meshes: Option<PathBuf>,
    /// Folder of the subdivided meshes of `cargo xtask meshes`.
    pub bench_meshes: Option<PathBuf>,
    /// A vorpalite binary to compare with.
    pub peer: Option<PathBuf>,
    /// Runs of each tool per row; the fastest is kept.
    pub runs: usize,
    /// A fixed iteration count for icvt instead of its stopping rule.
    pub iters: Option<usize>,
    /// Only these rows (mesh, sites).
    pub only: Vec<(String, usize)>,
    /// Two small rows, one run, no geodesic table.
    pub quick: bool,
}

/// The rows: `../shared/ANCHORS.md`'s vorpalite table, then the subdivided meshes.
const ROWS: &[(&str, usize)] = &[
    ("bunny", 500),
    ("bunny", 1500),
    ("bunny", 5000),
    ("kitten", 500),
    ("kitten", 1500),
    ("kitten", 5000),
    ("fertility", 500),
    ("fertility", 1500),
    ("fertility", 5000),
    ("eight", 500),
    ("eight", 1500),
    ("eight", 5000),
    ("horse", 1500),
    ("horse", 5000),
    ("turbineblade", 1500),
    ("turbineblade", 5000),
    ("spot", 500),
    ("spot", 1500),
    ("spot", 5000),
    ("dragon", 500),
    ("dragon", 1500),
    ("dragon", 5000),
    ("rocker_arm", 500),
    ("rocker_arm", 1500),
    ("rocker_arm", 5000),
    ("lion_reference", 500),
    ("lion_reference", 1500),
    ("lion_reference", 5000),
    ("fertility_l2", 1500),
    ("horse_l1", 1500),
    ("horse_l2", 5000),
];

/// One row's measures: icvt's, and the peer's when there is one.
struct Row {
    name: String,
    sites: usize,
    ours: Measured,
    peer: Option<Measured>,
}

/// What one tool's output on one row measured.
struct Measured {
    wall: f64,
    peak_mb: f64,
    vertices: u64,
    genus: Option<i64>,
    quality: Value,
    /// Why the output is not a valid manifold triangulation (`None` when it is): icvt's
    /// `quality` and `info` refuse such a file, so its quality is then icvt's report's.
    invalid: Option<String>,
    hausdorff_pct: f64,
    area_err_pct: f64,
    /// icvt's report (`None` for the peer).
    report: Option<Value>,
}

/// Builds `icvt` and runs the benchmarks.
pub fn run(options: &BenchOptions) -> Result<()> {
    let root = crate::gallery::root();
    let icvt = crate::gallery::build_icvt(&root)?;
    let meshes = options
        .meshes
        .clone()
        .unwrap_or_else(|| root.join("../shared/meshes"));
    ensure!(
        meshes.is_dir(),
        "{} not found (give --meshes DIR)",
        meshes.display()
    );
    let bench_meshes = options
        .bench_meshes
        .clone()
        .unwrap_or_else(|| root.join("target/bench-meshes"));
    if let Some(peer) = &options.peer {
        ensure!(peer.is_file(), "peer binary {} not found", peer.display());
    }
    let tmp = std::env::temp_dir().join(format!("icvt-bench-{}", std::process::id()));
    std::fs::create_dir_all(&tmp)?;
    let result = run_in(options, &icvt, &meshes, &bench_meshes, &tmp);
    let _ = std::fs::remove_dir_all(&tmp);
    result
}

fn run_in(
    options: &BenchOptions,
    icvt: &Path,
    meshes: &Path,
    bench_meshes: &Path,
    tmp: &Path,
) -> Result<()> {
    if !options.quick && options.only.is_empty() {
        geodesic_table(icvt, meshes)?;
    }
    let rows: Vec<(String, usize)> = if !options.only.is_empty() {
        options.only.clone()
    } else if options.quick {
        vec![("bunny".into(), 500), ("kitten".into(), 500)]
    } else {
        ROWS.iter().map(|&(m, n)| (m.to_string(), n)).collect()
    };
    let runs = if options.quick { 1 } else { options.runs };
    let mode = match options.iters {
        Some(k) => format!("exactly {k} iterations"),
        None => "its default stopping rule".to_string(),
    };
    println!(
        "Remeshing: icvt with {mode}{}; fastest of {runs} run(s) each, alternating.\n",
        if options.peer.is_some() {
            ", vorpalite isotropic (remesh:anisotropy=0) with its defaults"
        } else {
            ""
        }
    );
    println!(
        "| mesh | sites | tool | wall s | × peer | peak MB | V out | genus in→out | Q_avg | Q_min | θmin ° | mean θmin ° | valence ≠ 6 | Hausdorff % diag | area err % | iterations (stop) | geodesic / diagram / centers s |"
    );
    println!("|---|---:|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---|---|");
    let mut pairs = Vec::new();
    let mut failed = Vec::new();
    for (name, n) in &rows {
        let mesh = [meshes, bench_meshes]
            .iter()
            .map(|d| d.join(format!("{name}.obj")))
            .find(|p| p.is_file());
        let Some(mesh) = mesh else {
            eprintln!(
                "skipping {name}@{n}: {name}.obj is in neither {} nor {} (run `cargo xtask meshes` for the subdivided ones)",
                meshes.display(),
                bench_meshes.display()
            );
            continue;
        };
        // A row that cannot be measured is reported and the bench goes on.
        let (ours, peer) = match measure_row(options, icvt, &mesh, name, *n, runs, tmp) {
            Ok(m) => m,
            Err(e) => {
                println!("| {name} | {n} | not measured: {} |", first_line(&e));
                failed.push(format!("{name}@{n}: not measured: {e:#}"));
                continue;
            }
        };
        pairs.push(Row {
            name: name.clone(),
            sites: *n,
            ours,
            peer,
        });
    }
    if options.peer.is_some() {
        print_checks(&pairs);
    }
    if !failed.is_empty() {
        println!("\nrows not measured ({}):", failed.len());
        for line in &failed {
            println!("- {line}");
        }
        bail!("{} row(s) could not be measured", failed.len());
    }
    Ok(())
}

/// Measures one row: both tools `runs` times, alternating, then their outputs.
fn measure_row(
    options: &BenchOptions,
    icvt: &Path,
    mesh: &Path,
    name: &str,
    n: usize,
    runs: usize,
    tmp: &Path,
) -> Result<(Measured, Option<Measured>)> {
    let input_soup =
        halfedge::io::read_path(mesh).with_context(|| format!("reading {}", mesh.display()))?;
    let input = Surface::new(&input_soup)?;
    let genus_in = info_genus(icvt, mesh)?;
    let ours_out = tmp.join(format!("{name}_{n}_icvt.obj"));
    let report = tmp.join(format!("{name}_{n}_icvt.json"));
    let peer_out = tmp.join(format!("{name}_{n}_peer.obj"));

    let mut ours_cmd = Command::new(icvt);
    ours_cmd
        .arg("remesh")
        .arg(mesh)
        .args(["--sites", &n.to_string()]);
    if let Some(k) = options.iters {
        // Exactly K iterations, like the peers' fixed counts.
        ours_cmd.args(["--max-iter", &k.to_string(), "--plateau", "0"]);
    }
    ours_cmd
        .arg("--out")
        .arg(&ours_out)
        .arg("--report")
        .arg(&report)
        .arg("--quiet");

    let (mut ours_best, mut peer_best) = ((f64::INFINITY, 0.0), (f64::INFINITY, 0.0));
    for _ in 0..runs {
        if let Some(peer) = &options.peer {
            let mut cmd = Command::new(peer);
            cmd.arg(mesh)
                .arg(&peer_out)
                .arg(format!("pts={n}"))
                .arg("remesh:anisotropy=0");
            let (wall, peak, code) = timed(cmd)?;
            ensure!(
                code == Some(0),
                "the peer exited with {code:?} on {name}@{n}"
            );
            peer_best = (peer_best.0.min(wall), f64::max(peer_best.1, peak));
        }
        let (wall, peak, code) = timed(ours_cmd_clone(&ours_cmd))?;
        ensure!(
            code == Some(0) || code == Some(3),
            "icvt remesh exited with {code:?} on {name}@{n}"
        );
        ours_best = (ours_best.0.min(wall), f64::max(ours_best.1, peak));
    }
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report)?)?;
    let ours = measure_output(icvt, &input, &ours_out, ours_best, Some(r))?;
    let peer = match options.peer {
        Some(_) => Some(measure_output(icvt, &input, &peer_out, peer_best, None)?),
        None => None,
    };
    print_line(name, n, "icvt", &ours, peer.as_ref(), genus_in);
    if let Some(p) = &peer {
        print_line(name, n, "vorpalite", p, None, genus_in);
    }
    Ok((ours, peer))
}

/// A copy of a command (std's `Command` is not `Clone`).
fn ours_cmd_clone(cmd: &Command) -> Command {
    let mut c = Command::new(cmd.get_program());
    c.args(cmd.get_args());
    c
}

/// Runs a command with its output discarded; returns the wall time, the peak resident
/// size in MB (`VmHWM`, sampled every 10 ms) and the exit code.
fn timed(mut cmd: Command) -> Result<(f64, f64, Option<i32>)> {
    let t = Instant::now();
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .with_context(|| format!("starting {}", cmd.get_program().display()))?;
    let status_path = PathBuf::from(format!("/proc/{}/status", child.id()));
    let mut peak_kb = 0u64;
    let status = loop {
        if let Some(s) = child.try_wait()? {
            break s;
        }
        if let Some(kb) = std::fs::read_to_string(&status_path).ok().and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        }) {
            peak_kb = peak_kb.max(kb);
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    Ok((
        t.elapsed().as_secs_f64(),
        peak_kb as f64 / 1024.0,
        status.code(),
    ))
}

fn json_of(icvt: &Path, args: &[&str], file: &Path) -> Result<Value> {
    let out = Command::new(icvt)
        .args(args)
        .arg(file)
        .arg("--json")
        .output()
        .context("running icvt")?;
    serde_json::from_slice(&out.stdout).with_context(|| {
        format!(
            "icvt {} {} gave no JSON: {}",
            args.join(" "),
            file.display(),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

fn info_genus(icvt: &Path, mesh: &Path) -> Result<Option<i64>> {
    Ok(json_of(icvt, &["info"], mesh)?["genus"].as_i64())
}

/// The first line of an error's innermost cause, for a table cell.
fn first_line(e: &anyhow::Error) -> String {
    let text = e.to_string();
    let cause = e.root_cause().to_string();
    let line = if cause.trim().is_empty() { text } else { cause };
    line.lines().next().unwrap_or("").replace('|', "/")
}

fn measure_output(
    icvt: &Path,
    input: &Surface,
    out: &Path,
    (wall, peak_mb): (f64, f64),
    report: Option<Value>,
) -> Result<Measured> {
    // An invalid output (say a non-manifold dual, icvt's exit code 3) is still measured:
    // its distances and area from the soup, its quality from icvt's own report if any.
    let (quality, genus, invalid) = match json_of(icvt, &["quality"], out) {
        Ok(q) => (q["quality"].clone(), info_genus(icvt, out)?, None),
        Err(e) => {
            let why = match report.as_ref().map(|r| &r["output"]) {
                Some(o) => format!(
                    "not a valid manifold: {} problem(s), non-disk cells {}, empty cells {}",
                    o["problems"],
                    o["non_disk_cells"].as_array().map_or(0, |a| a.len()),
                    o["empty_cells"].as_array().map_or(0, |a| a.len())
                ),
                None => format!("refused by icvt quality: {}", first_line(&e)),
            };
            let q = report
                .as_ref()
                .map_or(Value::Null, |r| r["quality"].clone());
            (q, None, Some(why))
        }
    };
    let soup =
        halfedge::io::read_path(out).with_context(|| format!("reading {}", out.display()))?;
    let surface = Surface::new(&soup)?;
    let diag = input.bbox_diagonal();
    Ok(Measured {
        wall,
        peak_mb,
        vertices: soup.n_vertices() as u64,
        genus,
        quality,
        invalid,
        hausdorff_pct: 100.0 * hausdorff(input, &surface) / diag,
        area_err_pct: 100.0 * (surface.area() - input.area()) / input.area(),
        report,
    })
}

fn print_line(
    name: &str,
    n: usize,
    tool: &str,
    m: &Measured,
    peer: Option<&Measured>,
    genus_in: Option<i64>,
) {
    let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    let g = |v: Option<i64>| v.map_or("?".to_string(), |g| g.to_string());
    let q = &m.quality;
    let (ratio, iters, split) = match &m.report {
        Some(r) => (
            peer.map_or(String::new(), |p| format!("{:.2}", m.wall / p.wall)),
            format!(
                "{} ({})",
                r["iterations"],
                r["stop_reason"].as_str().unwrap_or("?")
            ),
            format!(
                "{:.2} / {:.2} / {:.2}",
                f(&r["time_s"]["geodesic"]),
                f(&r["time_s"]["diagram"]),
                f(&r["time_s"]["centers"])
            ),
        ),
        None => (String::new(), "35 (fixed)".to_string(), String::new()),
    };
    println!(
        "| {name} | {n} | {tool} | {:.2} | {ratio} | {:.0} | {} | {}→{} | {:.3} | {:.3} | {:.1} | {:.1} | {} | {:.3} | {:+.2} | {iters} | {split} |",
        m.wall,
        m.peak_mb,
        m.vertices,
        g(genus_in),
        g(m.genus),
        f(&q["q_avg"]),
        f(&q["q_min"]),
        f(&q["angle_min_deg"]),
        f(&q["angle_avg_deg"]),
        q["irregular_vertices"],
        m.hausdorff_pct,
        m.area_err_pct,
    );
    if let Some(why) = &m.invalid {
        println!("|  |  | ↳ {tool} output {why} |");
    }
}

/// Prints the whole-run criteria of docs/BENCHMARKS.md, row by row against the peer.
fn print_checks(rows: &[Row]) {
    let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    let mut ratios = Vec::new();
    let mut failures = Vec::new();
    for Row {
        name,
        sites: n,
        ours,
        peer,
    } in rows
    {
        let Some(peer) = peer else { continue };
        let ratio = ours.wall / peer.wall;
        ratios.push(ratio);
        let mut fail = |what: String| failures.push(format!("{name}@{n}: {what}"));
        if ratio > 5.0 {
            fail(format!("{ratio:.2}× the peer's time (> 5×)"));
        }
        let (qa, qb) = (f(&ours.quality["q_avg"]), f(&peer.quality["q_avg"]));
        if qa < qb - 0.002 {
            fail(format!("Q_avg {qa:.3} < peer's {qb:.3} − 0.002"));
        }
        let (aa, ab) = (
            f(&ours.quality["angle_min_deg"]),
            f(&peer.quality["angle_min_deg"]),
        );
        if aa < ab - 2.0 {
            fail(format!("smallest angle {aa:.1}° < peer's {ab:.1}° − 2°"));
        }
        if let Some(why) = &ours.invalid {
            fail(format!("output {why}"));
        }
        if ours.vertices != *n as u64 {
            fail(format!("{} vertices for {n} sites", ours.vertices));
        }
        if ours.hausdorff_pct > peer.hausdorff_pct * 1.1 {
            fail(format!(
                "Hausdorff {:.3}% > peer's {:.3}% + 10%",
                ours.hausdorff_pct, peer.hausdorff_pct
            ));
        }
        if let Some(r) = &ours.report {
            let stop = r["stop_reason"].as_str().unwrap_or("?");
            if stop == "iteration cap" || stop == "time budget" {
                fail(format!("stopped by the {stop}"));
            }
        }
    }
    if ratios.is_empty() {
        return;
    }
    ratios.sort_by(f64::total_cmp);
    let median = if ratios.len() % 2 == 1 {
        ratios[ratios.len() / 2]
    } else {
        0.5 * (ratios[ratios.len() / 2 - 1] + ratios[ratios.len() / 2])
    };
    println!();
    println!(
        "icvt / vorpalite wall time over {} rows: median {median:.2}×, max {:.2}×, min {:.2}× (targets: median ≤ 3×, every row ≤ 5×)",
        ratios.len(),
        ratios[ratios.len() - 1],
        ratios[0]
    );
    if failures.is_empty() {
        println!("every row meets the per-row criteria");
    } else {
        println!("rows short of a criterion ({}):", failures.len());
        for line in &failures {
            println!("- {line}");
        }
    }
}

/// The single-source geodesic table.
fn geodesic_table(icvt: &Path, meshes: &Path) -> Result<()> {
    println!("| mesh | single-source geodesic s (icvt's time_s) |");
    println!("|---|---:|");
    for name in ["horse", "turbineblade"] {
        let mesh = meshes.join(format!("{name}.obj"));
        let v = json_of(icvt, &["geodesic", "--source", "v:0"], &mesh)?;
        println!(
            "| {name} | {:.3} |",
            v["time_s"].as_f64().unwrap_or(f64::NAN)
        );
    }
    println!();
    Ok(())
}

/// Parses `--only NAME@SITES,NAME@SITES`.
pub fn parse_only(spec: &str) -> Result<Vec<(String, usize)>> {
    spec.split(',')
        .map(|item| {
            let Some((name, n)) = item.split_once('@') else {
                bail!("`{item}`: expected NAME@SITES, e.g. bunny@1500");
            };
            let n: usize = n
                .parse()
                .ok()
                .filter(|&n| n > 0)
                .with_context(|| format!("`{item}`: SITES must be a positive number"))?;
            Ok((name.to_string(), n))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_takes_a_comma_list_of_name_at_sites_and_names_a_bad_item() {
        assert_eq!(
            parse_only("bunny@500,horse_l2@5000").unwrap(),
            vec![("bunny".to_string(), 500), ("horse_l2".to_string(), 5000)]
        );
        assert!(
            parse_only("bunny")
                .unwrap_err()
                .to_string()
                .contains("`bunny`")
        );
        assert!(parse_only("bunny@0").is_err());
        assert!(parse_only("bunny@x").is_err());
    }
}
