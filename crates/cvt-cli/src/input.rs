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
