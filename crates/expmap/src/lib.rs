//! `expmap`: the discrete exponential map on triangle meshes, the tangent-space tool of the
//! intrinsic CVT pipeline.
//!
//! - [`exp_map`] traces the straightest geodesic from a [`halfedge::SurfacePoint`] along a
//!   tangent vector (given in the point's [`halfedge::tangent`] frame) and returns a
//!   [`Trace`]: the end point, the path of edge crossings, the arrival direction in the end
//!   point's frame and [`Trace::transport`], parallel transport along the trace. Geodesics
//!   cross vertices by Polthier and Schmies' straightest rule and stop at the boundary.
//!
//! Everything works from the metric alone ([`halfedge::IntrinsicGeometry`]: edge lengths and
//! face layouts), never from vertex positions.
//!
//! ```
//! use halfedge::{SurfacePoint, TriangleSoup, FaceId};
//! use expmap::exp_map;
//! // A flat unit square: the exponential map is a translation.
//! let soup = TriangleSoup::from_positions(
//!     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
//!     vec![[0, 1, 2], [0, 2, 3]],
//! );
//! let (mesh, geometry) = soup.to_mesh()?;
//! // Face 0 is laid out with corner 0 = (0,0) at the origin and corner 1 = (1,0) on +x.
//! let start = SurfacePoint::new(&mesh, FaceId(0), [0.5, 0.25, 0.25])?; // (0.5, 0.25)
//! let trace = exp_map(&mesh, &geometry, &start, [-0.25, 0.5]);
//! let end = trace.end.position(&mesh, &soup.positions());
//! assert!((end - glam::DVec3::new(0.25, 0.75, 0.0)).length() < 1e-15);
//! assert_eq!(trace.end.face, FaceId(1));
//! assert!((trace.length - 0.5590169943749475).abs() < 1e-15);
//! # Ok::<(), halfedge::Error>(())
//! ```

mod trace;

pub use trace::{Trace, VERTEX_SNAP, exp_map};
