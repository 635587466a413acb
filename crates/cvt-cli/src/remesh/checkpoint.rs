//! `--checkpoint FILE` and `--resume FILE`: the optimiser's state ([`cvt_opt::Checkpoint`])
//! as JSON, every floating-point number stored as the 16 hex digits of its bits so that a
//! resumed run continues bit for bit.

use anyhow::Context;
use cvt_opt::{Checkpoint, Iteration, Method, StageTimes};
use halfedge::{FaceId, Mesh, SurfacePoint};
use serde_json::{Value, json};
use std::path::Path;

/// The format's name, the file's first key.
const FORMAT: &str = "icvt-checkpoint-1";

/// `x`'s bits as 16 hex digits.
fn bits(x: f64) -> String {
    format!("{:016x}", x.to_bits())
}

/// The JSON of `c`.
pub(super) fn to_json(c: &Checkpoint) -> Value {
    let vecs = |v: &[[f64; 2]]| -> Vec<String> { v.iter().flatten().map(|&x| bits(x)).collect() };
    json!({
        "format": FORMAT,
        "method": super::report::method_name(&c.method),
        "fingerprint": format!("{:016x}", c.fingerprint),
        "evaluations": c.evaluations,
        "first_gradient": bits(c.first_gradient),
        "phase_start": c.phase_start,
        "coarse": c.coarse,
        "sites": c.sites.iter().map(|s| json!([s.face.0, bits(s.bary[0]), bits(s.bary[1]), bits(s.bary[2])])).collect::<Vec<_>>(),
        "iterations": c.iterations.iter().map(|i| json!({
            "energy": bits(i.energy),
            "grad_norm": bits(i.grad_norm),
            "displacement": bits(i.displacement),
            "evaluations": i.evaluations,
            "time_s": [bits(i.time_s.geodesic), bits(i.time_s.diagram), bits(i.time_s.centers)],
            "coarse": i.coarse,
        })).collect::<Vec<_>>(),
        "pairs": c.pairs.iter().map(|(s, y, rho)| json!({"s": vecs(s), "y": vecs(y), "rho": bits(*rho)})).collect::<Vec<_>>(),
    })
}

/// Writes `c` to `path` atomically.
pub(super) fn write(path: &Path, c: &Checkpoint) -> anyhow::Result<()> {
    let text = serde_json::to_string(&to_json(c))?;
    halfedge::io::write_atomic(path, |w| writeln!(w, "{text}"))
        .with_context(|| format!("writing the checkpoint {}", path.display()))
}

/// The float whose bits `v` holds.
fn float(v: &Value, what: &str) -> anyhow::Result<f64> {
    let s = v
        .as_str()
        .with_context(|| format!("{what}: expected 16 hex digits"))?;
    let b = u64::from_str_radix(s, 16).with_context(|| format!("{what}: `{s}` is not hex"))?;
    Ok(f64::from_bits(b))
}

/// A non-negative integer.
fn count(v: &Value, what: &str) -> anyhow::Result<usize> {
    v.as_u64()
        .map(|n| n as usize)
        .with_context(|| format!("{what}: expected a count"))
}

/// Per-site tangent vectors from flattened bits.
fn vectors(v: &Value, n: usize, what: &str) -> anyhow::Result<Vec<[f64; 2]>> {
    let a = v
        .as_array()
        .with_context(|| format!("{what}: expected a list"))?;
    anyhow::ensure!(
        a.len() == 2 * n,
        "{what}: {} numbers for {n} sites",
        a.len()
    );
    a.chunks_exact(2)
        .map(|c| Ok([float(&c[0], what)?, float(&c[1], what)?]))
        .collect()
}

/// Reads a checkpoint for a run on `mesh` (its sites checked to lie on it; that it belongs
/// to this mesh and these settings is checked by [`cvt_opt::Remesher::resume`]).
pub(super) fn read(path: &Path, mesh: &Mesh) -> anyhow::Result<Checkpoint> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--resume {}: cannot read the file", path.display()))?;
    let v: Value = serde_json::from_str(&text)
        .with_context(|| format!("--resume {}: not a checkpoint (JSON)", path.display()))?;
    parse(&v, mesh).with_context(|| format!("--resume {}", path.display()))
}

/// The checkpoint in `v`.
fn parse(v: &Value, mesh: &Mesh) -> anyhow::Result<Checkpoint> {
    anyhow::ensure!(
        v["format"] == FORMAT,
        "not an {FORMAT} file (format {})",
        v["format"]
    );
    let method = match v["method"].as_str() {
        Some("lloyd") => Method::Lloyd,
        Some("lbfgs") => Method::Lbfgs,
        other => anyhow::bail!("method {other:?}: only lloyd and lbfgs runs are checkpointed"),
    };
    let fingerprint = v["fingerprint"]
        .as_str()
        .and_then(|s| u64::from_str_radix(s, 16).ok())
        .context("fingerprint: expected 16 hex digits")?;
    let sites = v["sites"]
        .as_array()
        .context("sites: expected a list")?
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let what = format!("site {k}");
            let face = s[0].as_u64().with_context(|| format!("{what}: face"))?;
            let face = FaceId(u32::try_from(face).with_context(|| format!("{what}: face {face}"))?);
            let bary = [
                float(&s[1], &what)?,
                float(&s[2], &what)?,
                float(&s[3], &what)?,
            ];
            // The surface-point checks (face, finite, non-negative, sum 1); the file's
            // coordinates are kept to the bit (a resumed run must start where it stopped).
            SurfacePoint::new(mesh, face, bary).with_context(|| what.clone())?;
            Ok(SurfacePoint { face, bary })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    anyhow::ensure!(sites.len() >= 2, "fewer than 2 sites");
    let iterations = v["iterations"]
        .as_array()
        .context("iterations: expected a list")?
        .iter()
        .enumerate()
        .map(|(k, i)| {
            let what = format!("iteration {k}");
            let t = &i["time_s"];
            Ok(Iteration {
                energy: float(&i["energy"], &what)?,
                grad_norm: float(&i["grad_norm"], &what)?,
                displacement: float(&i["displacement"], &what)?,
                evaluations: count(&i["evaluations"], &what)?,
                time_s: StageTimes {
                    geodesic: float(&t[0], &what)?,
                    diagram: float(&t[1], &what)?,
                    centers: float(&t[2], &what)?,
                },
                coarse: i["coarse"]
                    .as_bool()
                    .with_context(|| format!("{what}: coarse"))?,
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    anyhow::ensure!(!iterations.is_empty(), "no iterations");
    let phase_start = count(&v["phase_start"], "phase_start")?;
    anyhow::ensure!(
        phase_start < iterations.len(),
        "phase_start {phase_start} past the {} iterations",
        iterations.len()
    );
    let pairs = v["pairs"]
        .as_array()
        .context("pairs: expected a list")?
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let what = format!("pair {k}");
            Ok((
                vectors(&p["s"], sites.len(), &what)?,
                vectors(&p["y"], sites.len(), &what)?,
                float(&p["rho"], &what)?,
            ))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(Checkpoint {
        method,
        sites,
        iterations,
        evaluations: count(&v["evaluations"], "evaluations")?,
        first_gradient: float(&v["first_gradient"], "first_gradient")?,
        phase_start,
        coarse: v["coarse"]
            .as_bool()
            .context("coarse: expected true or false")?,
        pairs,
        fingerprint,
    })
}
