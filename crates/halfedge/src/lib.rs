//! `halfedge`: the mesh stage of icvt — a compact half-edge triangle mesh with intrinsic
//! geometry, validation that names every problem, an explicit repair, and file I/O.
//!
//! Data flows `file -> TriangleSoup -> (inspect | repair) -> Mesh + IntrinsicGeometry`:
//!
//! - [`TriangleSoup`]: vertices (any dimension) and triangles exactly in the file's order.
//!   [`io::read_path`] (feature `io`) reads OBJ, OFF/nOFF, PLY, STL and glTF/GLB into one.
//! - [`inspect`]: every problem (non-manifold edges and vertices, orientation, degenerate
//!   and duplicate faces, non-finite coordinates, unreferenced vertices, ...) with its count
//!   and first offending element, plus components, boundary loops, χ and genus, computed on
//!   the face list alone so a broken file still gets its numbers.
//! - [`repair()`]: opt-in fixes that report every change; nothing is repaired silently.
//!   [`fill_holes`] closes boundary loops up to a perimeter (opt-in too).
//! - [`Mesh`]: connectivity (typed `u32` ids, structure-of-arrays, implicit half-edges),
//!   and [`IntrinsicGeometry`]: edge lengths, corner angles, face areas, angle sums. The
//!   algorithms of the later stages use only these, never positions.
//! - [`info::MeshReport`]: the report `icvt info` prints (counts, topology, bounding box,
//!   problems, repair changes), `serde::Serialize` with the feature `serde`.
//! - [`quality`]: triangle-mesh quality (Frey–Borouchaki `Q`, smallest angles, irregular
//!   vertices), as reported in Section 5.2 of the paper.
//! - [`SurfacePoint`]: a face and barycentric coordinates; vertex and edge points are its
//!   special cases ([`Location`]); [`sampling`] draws them at random, uniformly by area.
//!
//! ```
//! use halfedge::{Mesh, IntrinsicGeometry, TriangleSoup, VertexId, inspect};
//! // A unit square made of two triangles.
//! let soup = TriangleSoup::from_positions(
//!     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
//!     vec![[0, 1, 2], [0, 2, 3]],
//! );
//! let report = inspect(&soup);
//! assert!(report.is_valid());
//! assert_eq!((report.boundary_loops, report.euler_characteristic), (1, 1));
//! let (mesh, geometry) = soup.to_mesh()?;
//! assert_eq!(mesh.n_edges(), 5);
//! assert!((geometry.total_area() - 1.0).abs() < 1e-15);
//! assert!((geometry.angle_sum(VertexId(0)) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
//! # Ok::<(), halfedge::Error>(())
//! ```

mod error;
mod geometry;
mod holes;
mod ids;
pub mod info;
mod mesh;
mod point;
pub mod quality;
mod repair;
pub mod sampling;
mod soup;
pub mod tangent;

#[cfg(feature = "io")]
pub mod io;

pub use error::{Error, PointProblem};
pub use geometry::{IntrinsicGeometry, corner_angle, triangle_area};
pub use holes::{FilledHole, fill_holes};
pub use ids::{EdgeId, FaceId, HalfedgeId, VertexId};
pub use mesh::{ComponentTopology, Components, Mesh, Outgoing};
pub use point::{Location, SurfacePoint};
pub use repair::{Repair, RepairChange, RepairOptions, repair};
pub use soup::{
    ComponentStats, Inspection, LengthStats, Problem, ProblemKind, Provenance, TriangleSoup,
    inspect,
};
pub use tangent::TangentFrame;
