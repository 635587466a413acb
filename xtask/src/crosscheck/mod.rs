//! `cargo xtask crosscheck`: every exactness cross-check of the workspace in one run, as one
//! Markdown table (check, mesh, n, worst error, tolerance, pass/fail).
//!
//! - geodesics ([`geodesic`]): `ich` against the independent exact codes of
//!   `../shared/reference/geodesic` (MMP, cross-checked by VTP and Xin's ICH) and against
//!   analytic distances: flat patches (Euclidean), the L-shape (around the reflex corner),
//!   the cylinder (unrolled strip), the cone (unrolled sector) and the icosphere's
//!   icosahedral symmetry;
//! - cell areas ([`cells`]): the exact Voronoi cells of `gvd` sum to the mesh area, and the
//!   icosphere's twelve icosahedron-vertex cells are equal;
//! - flat Voronoi ([`flat`]): on the planar grids every geodesic cell is the Euclidean one,
//!   clipped to the grid's rectangle by half-planes and integrated in closed form: area,
//!   centroid (through `cvt_opt::evaluate`'s tangent moment and through the Lloyd step by
//!   `expmap::exp_map`) and second moment (the energy);
//! - quadrature ([`quadrature`]): `cvt_opt::evaluate`'s per-cell mass, moment and energy
//!   against an independent globally adaptive quadrature of the same pieces over point
//!   queries `DistanceField::log_from`;
//! - genus ([`genus`]): the remeshed dual of an L-BFGS CVT against the input's genus.
//!
//! Without `../shared` (or `$ICVT_SHARED_DIR`, or `--shared DIR`) it says so and runs the
//! fixture-only checks (an error under `CI=true`, as for the tests). Exits non-zero when
//! any check fails (a panic inside a library counts as a failed row, not a crash).

mod cells;
mod flat;
mod genus;
mod geodesic;
mod quadrature;

use anyhow::{Result, bail};
use halfedge::io::read_path;
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint};
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `cargo xtask crosscheck`.
pub struct CrosscheckOptions {
    /// The shared folder (default `<workspace>/../shared`).
    pub shared: Option<PathBuf>,
    /// A subset: small meshes only.
    pub quick: bool,
    /// Only the check groups whose names contain one of these.
    pub only: Vec<String>,
}

/// One line of the table.
#[derive(Clone, Debug)]
pub struct Row {
    /// What is compared.
    pub check: String,
    /// The mesh (file stem).
    pub mesh: String,
    /// How many values were compared (free text: counts and their kind).
    pub n: String,
    /// The worst error found, in the check's own measure.
    pub worst: f64,
    /// The largest error allowed.
    pub tolerance: f64,
    /// Whether the check passed (also false when it could not run).
    pub pass: bool,
}

impl Row {
    fn new(check: &str, mesh: &str, n: impl Into<String>, worst: f64, tolerance: f64) -> Row {
        Row {
            check: check.to_string(),
            mesh: mesh.to_string(),
            n: n.into(),
            worst,
            tolerance,
            // NaN fails.
            pass: worst <= tolerance,
        }
    }

    /// A row for a check that could not run (error or panic).
    fn broken(check: &str, mesh: &str, why: &str) -> Row {
        Row {
            check: check.to_string(),
            mesh: mesh.to_string(),
            n: format!("error: {}", why.replace('|', "/").replace('\n', " ")),
            worst: f64::NAN,
            tolerance: 0.0,
            pass: false,
        }
    }
}

/// Where the inputs are.
pub(crate) struct Inputs {
    /// `<workspace>/fixtures`.
    pub fixtures: PathBuf,
    /// `../shared`, when it has `meshes/` and `reference/geodesic/`.
    pub shared: Option<PathBuf>,
    /// Small subset.
    pub quick: bool,
}

impl Inputs {
    /// A committed fixture, as positions, mesh and geometry.
    pub fn fixture(&self, name: &str) -> Result<Loaded> {
        load(&self.fixtures.join(format!("{name}.obj")))
    }

    /// A shared mesh (`meshes/NAME.obj`).
    pub fn shared_mesh(&self, name: &str) -> Result<Loaded> {
        match &self.shared {
            Some(s) => load(&s.join("meshes").join(format!("{name}.obj"))),
            None => bail!("../shared is missing"),
        }
    }
}

/// A mesh as read: vertex positions, connectivity, edge lengths.
pub(crate) struct Loaded {
    pub positions: Vec<glam::DVec3>,
    pub mesh: Mesh,
    pub geometry: IntrinsicGeometry,
}

pub(crate) fn load(path: &Path) -> Result<Loaded> {
    let soup = read_path(path).map_err(|e| anyhow::anyhow!("reading {}: {e}", path.display()))?;
    let (mesh, geometry) = soup
        .to_mesh()
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(Loaded {
        positions: soup.positions(),
        mesh,
        geometry,
    })
}

/// Uniform numbers in [0, 1) from splitmix64 with `seed` (the tests' generator).
pub(crate) fn splitmix(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` sites uniform by area (as `icvt remesh --init random` and the benchmarks draw them).
pub(crate) fn uniform_sites(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    n: usize,
    seed: u64,
) -> Vec<SurfacePoint> {
    let mut next = splitmix(seed);
    let mut cumulative = Vec::with_capacity(mesh.n_faces());
    let mut total = 0.0;
    for f in mesh.faces() {
        total += geometry.face_area(f);
        cumulative.push(total);
    }
    (0..n)
        .map(|_| {
            let t = next() * total;
            let f = cumulative
                .partition_point(|&c| c <= t)
                .min(mesh.n_faces() - 1);
            let (r, v) = (next().sqrt(), next());
            SurfacePoint {
                face: FaceId(f as u32),
                bary: [1.0 - r, r * (1.0 - v), r * v],
            }
        })
        .collect()
}

/// The check groups, in order.
const GROUPS: [&str; 5] = [
    "geodesic",
    "cell areas",
    "flat Voronoi",
    "quadrature",
    "genus",
];

/// A check group: its name (for errors) and the function producing its rows.
type Group<'a> = (&'a str, Box<dyn Fn(&Inputs) -> Result<Vec<Row>> + 'a>);

/// `cargo xtask crosscheck [--shared DIR] [--quick]`; `help` is printed for `--help`.
pub fn cmd(args: &[String], help: &str) -> Result<()> {
    let mut options = CrosscheckOptions {
        shared: None,
        quick: false,
        only: Vec::new(),
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--shared" => match it.next() {
                Some(dir) => options.shared = Some(PathBuf::from(dir)),
                None => bail!("--shared needs a directory"),
            },
            "--quick" => options.quick = true,
            "--only" => match it.next() {
                Some(g) => options.only.push(g.clone()),
                None => bail!("--only needs a group: {}", GROUPS.join(", ")),
            },
            "--help" | "-h" => {
                print!("{help}");
                return Ok(());
            }
            other => bail!("unknown option `{other}` for `crosscheck`\n\n{help}"),
        }
    }
    run(&options)
}

/// Runs every check and prints the table; fails when a row fails.
pub fn run(options: &CrosscheckOptions) -> Result<()> {
    let started = Instant::now();
    let root = crate::gallery::root();
    // --shared, else $ICVT_SHARED_DIR (the tests' override), else ../shared.
    let shared_dir =
        options
            .shared
            .clone()
            .unwrap_or_else(|| match std::env::var_os("ICVT_SHARED_DIR") {
                Some(dir) if !dir.is_empty() => PathBuf::from(dir),
                _ => root.join("../shared"),
            });
    let present =
        shared_dir.join("meshes").is_dir() && shared_dir.join("reference/geodesic").is_dir();
    let shared = if present {
        Some(shared_dir)
    } else if std::env::var("CI").as_deref() == Ok("true") {
        bail!(
            "{} has no meshes/ and reference/geodesic/, and CI=true (where it must be there)",
            shared_dir.display()
        );
    } else {
        eprintln!(
            "note: {} has no meshes/ and reference/geodesic/: the checks against the shared \
             meshes and reference distances are skipped, running the fixture-only checks \
             (give --shared DIR or set ICVT_SHARED_DIR to point at it)",
            shared_dir.display()
        );
        None
    };
    let inputs = Inputs {
        fixtures: root.join("fixtures"),
        shared,
        quick: options.quick,
    };
    let groups: Vec<Group<'_>> = vec![
        (GROUPS[0], Box::new(geodesic::rows)),
        (GROUPS[1], Box::new(cells::rows)),
        (GROUPS[2], Box::new(flat::rows)),
        (GROUPS[3], Box::new(quadrature::rows)),
        (GROUPS[4], Box::new(genus::rows)),
    ];
    let mut rows = Vec::new();
    for (name, group) in &groups {
        if !options.only.is_empty() && !options.only.iter().any(|o| name.contains(o.as_str())) {
            continue;
        }
        let t = Instant::now();
        eprintln!("crosscheck: {name} ...");
        let got = std::panic::catch_unwind(AssertUnwindSafe(|| group(&inputs)));
        match got {
            Ok(Ok(r)) => rows.extend(r),
            Ok(Err(e)) => rows.push(Row::broken(name, "-", &format!("{e:#}"))),
            Err(p) => rows.push(Row::broken(name, "-", &panic_text(&p))),
        }
        eprintln!(
            "crosscheck: {name} done in {:.1} s",
            t.elapsed().as_secs_f64()
        );
    }
    print!("{}", table(&rows));
    let failed = rows.iter().filter(|r| !r.pass).count();
    let secs = started.elapsed().as_secs_f64();
    println!(
        "\n{} checks, {} failed; {:.1} s on {} threads{}{}",
        rows.len(),
        failed,
        secs,
        rayon::current_num_threads(),
        if options.quick { " (--quick)" } else { "" },
        if inputs.shared.is_none() {
            " (fixtures only: ../shared missing)"
        } else {
            ""
        }
    );
    if failed > 0 {
        bail!("{failed} cross-check(s) failed");
    }
    Ok(())
}

/// Runs `f`, turning an error or a panic into a failed row of `check` on `mesh`.
pub(crate) fn guarded(check: &str, mesh: &str, f: impl FnOnce() -> Result<Vec<Row>>) -> Vec<Row> {
    match std::panic::catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(r)) => r,
        Ok(Err(e)) => vec![Row::broken(check, mesh, &format!("{e:#}"))],
        Err(p) => vec![Row::broken(check, mesh, &panic_text(&p))],
    }
}

fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    let msg = p
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "unknown payload".into());
    format!("panic: {msg}")
}

/// The Markdown table of `rows`.
pub fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| check | mesh | n | worst error | tolerance | result |\n|---|---|---|---:|---:|---|\n",
    );
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            r.check,
            r.mesh,
            r.n,
            sci(r.worst),
            sci(r.tolerance),
            if r.pass { "pass" } else { "**FAIL**" }
        ));
    }
    s
}

/// `1.23e-15`, `0` for zero, `-` for NaN.
fn sci(x: f64) -> String {
    if x.is_nan() {
        "-".into()
    } else if x == 0.0 {
        "0".into()
    } else {
        format!("{x:.2e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_pass_at_the_tolerance_and_fail_above_it_or_on_nan() {
        assert!(Row::new("c", "m", "1", 1e-12, 1e-12).pass);
        assert!(!Row::new("c", "m", "1", 2e-12, 1e-12).pass);
        assert!(!Row::new("c", "m", "1", f64::NAN, 1e-12).pass);
        let t = table(&[
            Row::new("c", "m", "1", 0.0, 1e-12),
            Row::broken("c", "m", "a|b"),
        ]);
        assert!(t.contains("| c | m | 1 | 0 | 1.00e-12 | pass |"));
        assert!(t.contains("error: a/b"));
        assert!(t.contains("**FAIL**"));
    }
}
