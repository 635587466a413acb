//! Reading a mesh file into a validated mesh, with an optional explicit repair.

use halfedge::io::{ReadError, read_path};
use halfedge::{
    Inspection, IntrinsicGeometry, Mesh, Problem, ProblemKind, Repair, RepairOptions, TriangleSoup,
    inspect, repair,
};
use std::path::Path;

/// Everything learnt while loading a mesh file.
pub struct Loaded {
    /// The soup as read (after repair when asked for); `None` if the file did not parse.
    pub soup: Option<TriangleSoup>,
    /// The read error, if the file did not parse.
    pub read_error: Option<ReadError>,
    /// Problems and topology of `soup`.
    pub inspection: Inspection,
    /// What repair changed, when asked for.
    pub repair: Option<Repair>,
    /// The half-edge mesh, when the input is valid.
    pub mesh: Option<(Mesh, IntrinsicGeometry)>,
}

impl Loaded {
    /// Error-level problems, or the read error, as one message per line.
    pub fn error_lines(&self) -> Vec<String> {
        if let Some(e) = &self.read_error {
            return vec![e.to_string()];
        }
        self.inspection
            .problems
            .iter()
            .filter(|p| p.kind.is_error())
            .map(|p| p.message.clone())
            .collect()
    }
}

/// Reads, inspects, optionally repairs, and builds the mesh when it is valid.
pub fn load(path: &Path, with_repair: bool) -> Loaded {
    let soup = match read_path(path) {
        Ok(s) => s,
        Err(e) => {
            return Loaded {
                soup: None,
                inspection: Inspection::default(),
                read_error: Some(e),
                repair: None,
                mesh: None,
            };
        }
    };
    let (soup, repaired) = if with_repair {
        let r = repair(&soup, &RepairOptions::default());
        (r.soup.clone(), Some(r))
    } else {
        (soup, None)
    };
    let mut inspection = inspect(&soup);
    let mesh = if inspection.is_valid() {
        match soup.to_mesh() {
            Ok(m) => Some(m),
            Err(e) => {
                // inspect and the mesh builder disagree: report rather than hide it.
                inspection.problems.insert(
                    0,
                    Problem {
                        kind: ProblemKind::NonManifoldEdge,
                        count: 1,
                        first: 0,
                        line: None,
                        message: format!(
                            "internal: validation passed but the mesh builder refused: {e} \
                             (please file an issue)"
                        ),
                    },
                );
                None
            }
        }
    } else {
        None
    };
    Loaded {
        soup: Some(soup),
        read_error: None,
        inspection,
        repair: repaired,
        mesh,
    }
}

/// A valid mesh for the commands that compute on it: the soup as read (positions in the
/// file's units), the mesh, and its geometry in units of `unit` (see [`load_valid`]).
pub struct Valid {
    /// The soup as read (after repair when asked for).
    pub soup: TriangleSoup,
    /// The half-edge mesh.
    pub mesh: Mesh,
    /// The intrinsic geometry, lengths in units of `unit`.
    pub geometry: IntrinsicGeometry,
    /// The file's length of one geometry length unit: a computed length times `unit` (an
    /// area times `unit²`) is in the file's units. 1 for every mesh of ordinary size.
    pub unit: f64,
}

impl Valid {
    /// `(soup, mesh, geometry, unit)`.
    pub fn into_parts(self) -> (TriangleSoup, Mesh, IntrinsicGeometry, f64) {
        (self.soup, self.mesh, self.geometry, self.unit)
    }
}

/// Loads a mesh that must be valid, for the commands that compute on it.
///
/// The metric is scale-free, but a product of four lengths (an area by Heron's formula,
/// a CVT energy) overflows or underflows a double for edges beyond about 1e±75. So a mesh
/// whose bounding-box diagonal lies outside `[2^-60, 2^60]` gets its geometry from a copy
/// scaled by the power of two that brings the diagonal into `[1, 2)`
/// ([`halfedge::Inspection::working_unit`], [`halfedge::TriangleSoup::to_mesh_in`]): exact
/// (only the exponents move), so every result is the unit-scale one, and `unit` scales
/// lengths back.
pub fn load_valid(path: &Path, with_repair: bool) -> anyhow::Result<Valid> {
    let loaded = load(path, with_repair);
    let lines = loaded.error_lines();
    let unit = loaded.inspection.working_unit();
    match (loaded.soup, loaded.mesh) {
        (Some(soup), Some((mesh, geometry))) => {
            if unit == 1.0 {
                return Ok(Valid {
                    soup,
                    mesh,
                    geometry,
                    unit,
                });
            }
            let (mesh, geometry) = soup
                .to_mesh_in(unit)
                .map_err(|e| anyhow::anyhow!("{}: scaled by 1/{unit:e}: {e}", path.display()))?;
            Ok(Valid {
                soup,
                mesh,
                geometry,
                unit,
            })
        }
        _ => anyhow::bail!(
            "{}: not a valid manifold triangle mesh:\n  {}\n(`icvt info {}` lists every problem; \
             `--repair` applies an explicit repair)",
            path.display(),
            lines.join("\n  "),
            path.display()
        ),
    }
}

/// `valid` with its holes of perimeter at most `max_perimeter` (file units) closed
/// ([`halfedge::fill_holes`]), validated and built again as [`load_valid`] does, and the
/// holes closed; `path` names the file in messages.
pub fn fill_holes(
    valid: Valid,
    max_perimeter: f64,
    path: &Path,
) -> anyhow::Result<(Valid, Vec<halfedge::FilledHole>)> {
    anyhow::ensure!(
        max_perimeter.is_finite() && max_perimeter > 0.0,
        "--fill-holes {max_perimeter}: must be a finite perimeter > 0"
    );
    let (soup, filled) = halfedge::fill_holes(
        &valid.soup,
        &valid.mesh,
        &valid.geometry,
        max_perimeter / valid.unit,
    );
    if filled.is_empty() {
        return Ok((valid, filled));
    }
    let inspection = inspect(&soup);
    anyhow::ensure!(
        inspection.is_valid(),
        "{}: closing {} hole(s) with --fill-holes gave an invalid mesh: {}",
        path.display(),
        filled.len(),
        inspection
            .problems
            .iter()
            .filter(|p| p.kind.is_error())
            .map(|p| p.message.as_str())
            .collect::<Vec<_>>()
            .join("; ")
    );
    let unit = inspection.working_unit();
    let (mesh, geometry) = soup
        .to_mesh_in(unit)
        .map_err(|e| anyhow::anyhow!("{}: after --fill-holes: {e}", path.display()))?;
    Ok((
        Valid {
            soup,
            mesh,
            geometry,
            unit,
        },
        filled,
    ))
}

/// Parses a surface point: `v:INDEX` (a vertex) or `f:FACE:B0,B1,B2` (a face and
/// barycentric coordinates in the order of the face's corners in the file).
pub fn parse_point(mesh: &Mesh, spec: &str) -> anyhow::Result<halfedge::SurfacePoint> {
    use anyhow::Context;
    use halfedge::{FaceId, SurfacePoint, VertexId};
    if let Some(rest) = spec.strip_prefix("v:") {
        let v: usize = rest
            .parse()
            .with_context(|| format!("`{spec}`: `{rest}` is not a vertex index"))?;
        anyhow::ensure!(
            v < mesh.n_vertices(),
            "`{spec}`: vertex {v} does not exist (the mesh has {} vertices)",
            mesh.n_vertices()
        );
        return SurfacePoint::at_vertex(mesh, VertexId(v as u32))
            .with_context(|| format!("`{spec}`: vertex {v} is used by no face"));
    }
    if let Some(rest) = spec.strip_prefix("f:") {
        let (face, bary) = rest
            .split_once(':')
            .with_context(|| format!("`{spec}`: expected f:FACE:B0,B1,B2"))?;
        let f: usize = face
            .parse()
            .with_context(|| format!("`{spec}`: `{face}` is not a face index"))?;
        anyhow::ensure!(
            f < mesh.n_faces(),
            "`{spec}`: face {f} does not exist (the mesh has {} faces)",
            mesh.n_faces()
        );
        let b: Vec<f64> = bary
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("`{spec}`: barycentric coordinates must be numbers"))?;
        anyhow::ensure!(
            b.len() == 3,
            "`{spec}`: expected three barycentric coordinates"
        );
        return SurfacePoint::new(mesh, FaceId(f as u32), [b[0], b[1], b[2]])
            .with_context(|| format!("`{spec}`"));
    }
    anyhow::bail!("`{spec}`: a point is `v:INDEX` or `f:FACE:B0,B1,B2`")
}

/// `--max-time SECONDS` of `icvt geodesic` and `icvt voronoi`: the instant, counted from
/// `start`, at which the computation gives up (`None`: no limit; a limit too far away to
/// represent is none either).
pub fn deadline(
    max_time: Option<f64>,
    start: std::time::Instant,
) -> anyhow::Result<Option<std::time::Instant>> {
    let Some(t) = max_time else {
        return Ok(None);
    };
    anyhow::ensure!(
        t.is_finite() && t > 0.0,
        "--max-time {t}: must be a finite number of seconds > 0"
    );
    Ok(std::time::Duration::try_from_secs_f64(t)
        .ok()
        .and_then(|d| start.checked_add(d)))
}

/// `error` as the user should read it: a computation stopped by `--max-time` during `stage`
/// says so (and that nothing was written); any other error is left as it is.
pub fn explain_max_time(error: anyhow::Error, max_time: Option<f64>, stage: &str) -> anyhow::Error {
    let stopped = error.chain().any(|e| {
        matches!(e.downcast_ref::<ich::Error>(), Some(ich::Error::Deadline))
            || matches!(e.downcast_ref::<gvd::Error>(), Some(gvd::Error::Deadline))
    });
    if !stopped {
        return error;
    }
    anyhow::anyhow!(
        "--max-time {} s reached during {stage}; nothing written",
        max_time.unwrap_or(f64::NAN)
    )
}
