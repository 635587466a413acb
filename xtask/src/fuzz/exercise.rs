//! What one fuzz input goes through and the invariants checked on it, shared by `cargo
//! xtask fuzz` (structure-aware mutation, no instrumentation) and the coverage-guided AFL
//! harness in `xtask/afl` (which includes this file by path: keep it free of other
//! `xtask` modules).

use anyhow::Result;
use halfedge::io::{Format, read_bytes};
use halfedge::{SurfacePoint, TriangleSoup, inspect, repair};
use std::path::Path;

/// SplitMix64, seeded per execution.
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    pub(crate) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub(crate) fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    pub(crate) fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The committed fixtures the targets start from.
pub(crate) struct Fixtures {
    /// Small fixtures (flat grid, icosphere, L shape, cone, torus) as read.
    pub(crate) soups: Vec<TriangleSoup>,
    /// The mesh the sites target parses against (the flat grid).
    pub(crate) sites_mesh: halfedge::Mesh,
    /// The broken fixtures, as `(file name, bytes)`.
    pub(crate) broken: Vec<(String, Vec<u8>)>,
}

impl Fixtures {
    pub(crate) fn load(root: &Path) -> Result<Self> {
        let dir = root.join("fixtures");
        let mut soups = Vec::new();
        for name in ["flat_grid", "icosphere", "l_shape", "cone", "torus"] {
            soups.push(halfedge::io::read_path(dir.join(format!("{name}.obj")))?);
        }
        let sites_mesh = soups[0].to_mesh()?.0;
        let mut broken = Vec::new();
        for entry in std::fs::read_dir(&dir)?.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with("broken_") {
                broken.push((name, std::fs::read(entry.path())?));
            }
        }
        broken.sort();
        Ok(Fixtures {
            soups,
            sites_mesh,
            broken,
        })
    }
}

/// What one execution gave.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub(crate) enum Outcome {
    /// Accepted (with a coarse shape: the kind of result).
    Ok(String),
    /// Refused with an error of this kind (its message with digits removed).
    Refused(String),
    /// A panic or a broken invariant: a finding.
    Finding(String),
}

/// The error kind of a message: its words (letters only) outside backtick quotes, so that
/// the numbers, names and values it quotes do not make a new kind.
pub(crate) fn kind(message: &str) -> String {
    let mut out = String::new();
    let mut quoted = false;
    for c in message.chars() {
        if c == '`' {
            quoted = !quoted;
        } else if !quoted
            && (c.is_ascii_alphabetic() || c == ' ')
            && !(c == ' ' && out.ends_with(' '))
        {
            out.push(c);
        }
    }
    out.chars().take(60).collect()
}

/// `e` and its sources, joined by `: `.
pub(crate) fn chain(e: &dyn std::error::Error) -> String {
    let mut out = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        out += ": ";
        out += &c.to_string();
        cause = c.source();
    }
    out
}

/// Runs one input through its target; checks the invariants the target promises.
pub(crate) fn exercise(target: &str, input: &[u8], fx: &Fixtures) -> Outcome {
    match target {
        "sites" => exercise_sites(input, fx),
        "pipeline" => exercise_pipeline(input, fx),
        _ => {
            let format = match target {
                "obj" => Format::Obj,
                "off" => Format::Off,
                "stl-ascii" | "stl-binary" => Format::Stl,
                "gltf" => Format::Gltf,
                "glb" => Format::Glb,
                _ => Format::Ply,
            };
            match read_bytes(input, format) {
                Err(e) => Outcome::Refused(kind(&chain(&e))),
                Ok(soup) => exercise_soup(&soup),
            }
        }
    }
}

/// What every loaded soup goes through in `icvt`: inspection, repair, the mesh build. The
/// invariant: a soup that inspection passes builds a mesh (the CLI reports an internal
/// error otherwise), and the repaired soup too.
fn exercise_soup(soup: &TriangleSoup) -> Outcome {
    let inspection = inspect(soup);
    let built = soup.to_mesh();
    if inspection.is_valid()
        && let Err(e) = &built
    {
        return Outcome::Finding(format!("inspection passed but the mesh build refused: {e}"));
    }
    let repaired = repair(soup, &Default::default());
    let after = inspect(&repaired.soup);
    if after.is_valid()
        && let Err(e) = repaired.soup.to_mesh()
    {
        return Outcome::Finding(format!(
            "inspection passed after repair but the mesh build refused: {e}"
        ));
    }
    match built {
        Ok(_) => Outcome::Ok("mesh".into()),
        Err(e) => Outcome::Refused(kind(&chain(&e))),
    }
}

fn exercise_sites(input: &[u8], fx: &Fixtures) -> Outcome {
    let text = String::from_utf8_lossy(input);
    let mesh = &fx.sites_mesh;
    match halfedge::io::sites::parse_sites(&text, mesh) {
        Err(e) => Outcome::Refused(kind(&chain(&e))),
        Ok(sites) => {
            for s in &sites {
                let sum: f64 = s.bary.iter().sum();
                if !(s.face.idx() < mesh.n_faces()
                    && s.bary.iter().all(|b| b.is_finite() && *b >= 0.0)
                    && (sum - 1.0).abs() < 1e-12)
                {
                    return Outcome::Finding(format!("accepted an invalid site {s:?}"));
                }
            }
            Outcome::Ok(format!("sites {}", sites.len().min(3)))
        }
    }
}

/// Geodesics, diagram, dual and one optimiser step on a perturbed small mesh. Invariants:
/// no panic; a diagram's cells cover the reached area (sum to the mesh area when every
/// site's component is reached, 1e-9 relative); an optimiser error is a typed refusal.
fn exercise_pipeline(input: &[u8], fx: &Fixtures) -> Outcome {
    if input.len() < 13 {
        return Outcome::Refused("short".into());
    }
    let meshes = &fx.soups;
    let base = &meshes[input[0] as usize % meshes.len()];
    let mut rng = Rng(u64::from_le_bytes(input[1..9].try_into().unwrap_or([0; 8])));
    let mut soup = base.clone();
    let scale = 2f64.powi(i32::from(input[10]) - 128)
        * if input[9].is_multiple_of(2) {
            1.0
        } else {
            10f64.powi(i32::from(input[10] % 7))
        };
    let n_v = soup.n_vertices();
    match input[9] % 6 {
        0 => {}
        1 => {
            // Jitter every vertex by up to a tenth of the bounding box.
            for c in &mut soup.coords {
                *c += (rng.unit() - 0.5) * 0.1;
            }
        }
        2 => {
            // Move one vertex onto another (degenerate faces).
            let (a, b) = (rng.below(n_v), rng.below(n_v));
            for k in 0..3 {
                soup.coords[3 * a + k] = soup.coords[3 * b + k];
            }
        }
        3 => {
            // A sliver: one vertex pushed nearly onto a neighbour.
            let (a, b) = (rng.below(n_v), rng.below(n_v));
            for k in 0..3 {
                let (pa, pb) = (soup.coords[3 * a + k], soup.coords[3 * b + k]);
                soup.coords[3 * a + k] = pb + (pa - pb) * 1e-9;
            }
        }
        4 => {
            // Drop a face (a hole, or a non-manifold vertex).
            let f = rng.below(soup.faces.len());
            soup.faces.remove(f);
        }
        _ => {
            // Flip a face (non-orientable or inconsistent).
            let f = rng.below(soup.faces.len());
            soup.faces[f].swap(0, 1);
        }
    }
    for c in &mut soup.coords {
        *c *= scale;
    }
    let outcome = exercise_soup(&soup);
    if matches!(outcome, Outcome::Finding(_)) {
        return outcome;
    }
    let (mesh, geometry) = match soup.to_mesh() {
        Ok(m) => m,
        Err(e) => return Outcome::Refused(kind(&chain(&e))),
    };
    let n_sites = usize::from(input[11]);
    let mut sites = Vec::with_capacity(n_sites);
    for _ in 0..n_sites {
        let f = halfedge::FaceId(rng.below(mesh.n_faces()) as u32);
        let b = match rng.below(4) {
            0 => [1.0, 0.0, 0.0],
            1 => [0.5, 0.5, 0.0],
            _ => {
                let (u, v) = (rng.unit(), rng.unit());
                let (u, v) = if u + v > 1.0 {
                    (1.0 - u, 1.0 - v)
                } else {
                    (u, v)
                };
                [1.0 - u - v, u, v]
            }
        };
        match SurfacePoint::new(&mesh, f, b) {
            Ok(p) => sites.push(p),
            Err(e) => return Outcome::Finding(format!("a valid barycentric point refused: {e}")),
        }
    }
    if rng.below(4) == 0 && sites.len() > 1 {
        let d = sites[0];
        sites.push(d); // a duplicate site
    }
    let options = ich::Options {
        keep_windows: true,
        ..ich::Options::default()
    };
    let field = match ich::GeodesicSolver::new(&mesh, &geometry).solve(&sites, &options) {
        Ok(f) => f,
        Err(e) => return Outcome::Refused(kind(&chain(&e))),
    };
    let diagram = match gvd::compute(&mesh, &geometry, &field, &gvd::Options::default()) {
        Ok(d) => d,
        Err(e) => return Outcome::Refused(kind(&chain(&e))),
    };
    let area: f64 = diagram.pieces.iter().map(|p| p.area).sum();
    let total = geometry.total_area();
    let all_reached = mesh.vertices().all(|v| field.nearest_source(v).is_some());
    if all_reached && !((area - total).abs() <= 1e-9 * total) {
        return Outcome::Finding(format!(
            "cell areas sum to {area}, the mesh area is {total} (relative {:.2e})",
            (area - total).abs() / total
        ));
    }
    let _ = diagram.dual();
    if input[12] % 4 >= 2 {
        return Outcome::Ok("diagram".into());
    }
    let method = if input[12].is_multiple_of(2) {
        cvt_opt::Method::Lloyd
    } else {
        cvt_opt::Method::Lbfgs
    };
    let opt = cvt_opt::Options {
        method,
        max_iterations: 1,
        ..cvt_opt::Options::default()
    };
    match cvt_opt::optimize(&mesh, &geometry, &sites, &opt, |_| {}) {
        Ok(o) => Outcome::Ok(format!("optimised {:?}", o.stop)),
        Err(e) => Outcome::Refused(kind(&chain(&e))),
    }
}
