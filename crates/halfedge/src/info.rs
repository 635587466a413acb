//! The report `icvt info` prints: a mesh file's counts, topology, bounding box, edge
//! lengths, area, problems and repair changes, as one typed value ([`MeshReport`]).
//!
//! With the feature `serde` every type here is `serde::Serialize`, fields in the order
//! they are declared; counts that need a parsed file are `None` (JSON `null`) when it did
//! not parse.

use crate::geometry::IntrinsicGeometry;
use crate::repair::Repair;
use crate::soup::{ComponentStats, Inspection, LengthStats, TriangleSoup};

/// A mesh file's statistics and problems.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct MeshReport {
    /// The file, as given.
    pub file: String,
    /// Vertices in the file (unreferenced ones included); `None` if it did not parse.
    pub vertices: Option<usize>,
    /// Triangles (after fan triangulation); `None` if the file did not parse.
    pub faces: Option<usize>,
    /// Coordinates per vertex; `None` if the file did not parse.
    pub dimension: Option<usize>,
    /// Vertices used by a face; `None` if the file did not parse.
    pub referenced_vertices: Option<usize>,
    /// Undirected edges; `None` if the file did not parse.
    pub edges: Option<usize>,
    /// Edges with one face; `None` if the file did not parse.
    pub boundary_edges: Option<usize>,
    /// Face components; `None` if the file did not parse.
    pub components: Option<usize>,
    /// Boundary loops; `None` if the file did not parse.
    pub boundary_loops: Option<usize>,
    /// V − E + F; `None` if the file did not parse.
    pub euler_characteristic: Option<i64>,
    /// The genus, when every component is an oriented manifold.
    pub genus: Option<i64>,
    /// Whether the mesh was built (the input is a valid manifold).
    pub manifold: bool,
    /// Each component's topology.
    pub component_list: Vec<ComponentStats>,
    /// Bounding box of the referenced vertices with finite coordinates.
    pub bbox: Option<BoundingBox>,
    /// Edge length statistics over the edges whose ends are finite.
    pub edge_length: Option<LengthStats>,
    /// Polygons with more than three corners that were fan-triangulated, when the soup
    /// has provenance.
    pub triangulated_polygons: Option<usize>,
    /// Total area of the mesh, when it was built.
    pub area: Option<f64>,
    /// Every problem: the inspection's (errors first), then the read error if any.
    pub problems: Vec<ReportedProblem>,
    /// What an explicit repair changed, when one was asked for (absent, not `null`, from
    /// the serialized report otherwise).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub repair: Option<RepairSummary>,
}

/// A bounding box, per coordinate.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BoundingBox {
    /// Smallest coordinates.
    pub min: Vec<f64>,
    /// Largest coordinates.
    pub max: Vec<f64>,
    /// Length of the diagonal.
    pub diagonal: f64,
}

/// One problem kind as reported: an inspection [`crate::Problem`] or the read error.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ReportedProblem {
    /// Stable snake_case name ([`crate::ProblemKind::name`], or the read error's kind).
    pub kind: &'static str,
    /// `"error"` or `"warning"`.
    pub severity: &'static str,
    /// How many elements have it.
    pub count: usize,
    /// The first offending element (for a read error, its line or byte, when known).
    pub first: Option<u64>,
    /// What `first` counts: `"vertex"`, `"face"` or `"line"` (read errors).
    pub first_element: &'static str,
    /// The source line (or record, or byte) of the first offending element, when known.
    pub line: Option<u64>,
    /// A sentence naming the problem and where it first occurs.
    pub message: String,
}

/// The changes of an explicit repair.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct RepairSummary {
    /// Number of changes.
    pub changes: usize,
    /// Each change, as a sentence, in the order made.
    pub list: Vec<String>,
}

impl MeshReport {
    /// The report on `file` from what loading it gave: the soup as read (after repair when
    /// asked for; `None` if the file did not parse), its inspection, the repair if one was
    /// asked for, and the geometry if the mesh was built. A read error is added with
    /// [`MeshReport::with_read_error`].
    pub fn new(
        file: String,
        soup: Option<&TriangleSoup>,
        inspection: &Inspection,
        repair: Option<&Repair>,
        geometry: Option<&IntrinsicGeometry>,
    ) -> MeshReport {
        let ins = inspection;
        let problems = ins
            .problems
            .iter()
            .map(|p| ReportedProblem {
                kind: p.kind.name(),
                severity: if p.kind.is_error() {
                    "error"
                } else {
                    "warning"
                },
                count: p.count,
                first: Some(p.first as u64),
                first_element: if p.kind.first_is_vertex() {
                    "vertex"
                } else {
                    "face"
                },
                line: p.line.map(u64::from),
                message: p.message.clone(),
            })
            .collect();
        let parsed = soup.is_some();
        let opt = |n: usize| parsed.then_some(n);
        let bbox = ins.bbox.as_ref().map(|(lo, hi)| {
            let diagonal = lo
                .iter()
                .zip(hi)
                .map(|(a, b)| (b - a) * (b - a))
                .sum::<f64>()
                .sqrt();
            BoundingBox {
                min: lo.clone(),
                max: hi.clone(),
                diagonal,
            }
        });
        MeshReport {
            file,
            vertices: opt(ins.vertices),
            faces: opt(ins.faces),
            dimension: soup.map(|s| s.dim),
            referenced_vertices: opt(ins.referenced_vertices),
            edges: opt(ins.edges),
            boundary_edges: opt(ins.boundary_edges),
            components: opt(ins.components.len()),
            boundary_loops: opt(ins.boundary_loops),
            euler_characteristic: parsed.then_some(ins.euler_characteristic),
            genus: ins.genus,
            manifold: geometry.is_some(),
            component_list: ins.components.clone(),
            bbox,
            edge_length: ins.edge_lengths,
            triangulated_polygons: soup
                .and_then(|s| s.provenance.as_ref())
                .map(|p| p.triangulated_polygons),
            area: geometry.map(IntrinsicGeometry::total_area),
            problems,
            repair: repair.map(|r| RepairSummary {
                changes: r.changes.len(),
                list: r.changes.iter().map(|c| c.to_string()).collect(),
            }),
        }
    }

    /// Adds the error that kept the file from being read, as the last problem.
    #[cfg(feature = "io")]
    pub fn with_read_error(mut self, error: &crate::io::ReadError) -> MeshReport {
        self.problems.push(ReportedProblem {
            kind: error.kind_name(),
            severity: "error",
            count: 1,
            first: error.line(),
            first_element: "line",
            line: error.line(),
            message: error.to_string(),
        });
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{RepairOptions, inspect, repair};

    #[test]
    fn a_square_reports_its_counts_box_and_area_and_an_unread_file_only_nulls() {
        let soup = TriangleSoup::from_positions(
            &[
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        let ins = inspect(&soup);
        let (_, g) = repair(&soup, &RepairOptions::default())
            .soup
            .to_mesh()
            .unwrap();
        let r = MeshReport::new("sq".into(), Some(&soup), &ins, None, Some(&g));
        assert_eq!(
            (r.vertices, r.faces, r.referenced_vertices, r.edges),
            (Some(5), Some(2), Some(4), Some(5))
        );
        assert_eq!(
            (r.boundary_loops, r.euler_characteristic),
            (Some(1), Some(1))
        );
        assert_eq!((r.genus, r.manifold, r.area), (Some(0), true, Some(1.0)));
        let bbox = r.bbox.unwrap();
        assert_eq!((bbox.min, bbox.max), (vec![0.0; 3], vec![1.0, 1.0, 0.0]));
        assert_eq!(bbox.diagonal, 2f64.sqrt());
        // Vertex 4 is unreferenced and at vertex 3's position: two warnings.
        let kinds: Vec<_> = r.problems.iter().map(|p| (p.kind, p.severity)).collect();
        assert_eq!(
            kinds,
            [
                ("unreferenced_vertex", "warning"),
                ("duplicate_position", "warning")
            ]
        );
        assert_eq!(r.problems[0].first, Some(4));

        let fixed = repair(&soup, &RepairOptions::default());
        let r = MeshReport::new(
            "sq".into(),
            Some(&fixed.soup),
            &inspect(&fixed.soup),
            Some(&fixed),
            None,
        );
        assert_eq!(r.repair.map(|s| s.changes), Some(1));
        assert!(!r.manifold);

        let r = MeshReport::new("x".into(), None, &Inspection::default(), None, None);
        assert_eq!(
            (r.vertices, r.edges, r.dimension, r.genus),
            (None, None, None, None)
        );
        assert!(r.problems.is_empty() && r.bbox.is_none() && r.repair.is_none());
    }
}
