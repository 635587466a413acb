//! `ich`: exact multi-source polyhedral geodesic distances by window propagation
//! (Chen–Han windows with Xin–Wang's filtering rule, propagated in per-half-edge batches
//! ordered by a priority queue).
//!
//! Input: a [`halfedge::Mesh`] with its [`halfedge::IntrinsicGeometry`] (edge lengths
//! only) and any number of sources given as [`halfedge::SurfacePoint`]s (vertex, edge or
//! face points). One run of [`GeodesicSolver::solve`] propagates every source at once; each
//! window carries its source's index, so each vertex gets the exact distance to its
//! *nearest* source and that source's index ([`DistanceField`]). With
//! [`Options::keep_windows`] the surviving windows are kept per face, and
//! [`DistanceField::query`] answers the distance, nearest source and geodesic direction at
//! any surface point exactly; [`DistanceField::path`] traces the geodesic back.
//!
//! Pruning: a window entering face ABC is dropped only when one of the face's vertices
//! provably reaches every point the window could light at least as fast (Xin–Wang's rule,
//! applied across all sources), and trimmed where another window on the same half-edge is
//! strictly shorter. Saddle vertices (angle sum > 2π) and boundary vertices with angle sum
//! > π become pseudo-sources, so geodesics bend around them.
//!
//! Order: windows wait on their half-edge, and the priority queue (an indexed heap) holds
//! half-edges, each under the least minimum distance of its waiting windows, plus the
//! pseudo-source vertices. Popping a half-edge propagates all its waiting windows
//! together, after comparing them with one another (a batch, as in VTP's window lists,
//! Qin et al. 2016, but keyed by distance). Keys are bucketed (four mean edges
//! wide) and a bucket pops in index order: with many sources, exact distance order jumps
//! from front to front and misses the cache at every step. No rule of the propagation
//! needs the exact order: the filter and the trimming compare real path lengths, a vertex
//! whose distance falls emits again, and a pseudo-source reached by a tied arrival after
//! it emitted emits again over the directions that arrival opens. The early stops use
//! the popped bucket's lower bound, below which nothing is queued any more. When no
//! windows are kept, the slots of propagated windows are reused, so the live set stays
//! small.
//!
//! Parallelism: a run with many sources is split ([`Options::parts`]; two parts by
//! default from [`AUTO_SPLIT_SOURCES`] sources on, or [`AUTO_SPLIT_KEPT_SOURCES`] with
//! kept windows, without a radius limit): the sources are grouped into bands across the surface, each group
//! propagates as one rayon task, every vertex starting from an edge-path upper bound of
//! its distance to all sources (a real path length, so the filter stays exact and a
//! group's windows stop where another group's sources are nearer), and each vertex takes
//! the nearest answer. Split with kept windows (asked for), the field holds every group's
//! windows, so point queries, paths and the log map answer as for one run. The result
//! depends on the number of parts, never on the number of threads.
//!
//! ```
//! use halfedge::{TriangleSoup, SurfacePoint, VertexId};
//! use ich::{GeodesicSolver, Options};
//! // A flat unit square: distances are Euclidean.
//! let soup = TriangleSoup::from_positions(
//!     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
//!     vec![[0, 1, 2], [0, 2, 3]],
//! );
//! let (mesh, geometry) = soup.to_mesh()?;
//! let mut solver = GeodesicSolver::new(&mesh, &geometry);
//! let source = SurfacePoint::at_vertex(&mesh, VertexId(0)).unwrap();
//! let field = solver.solve(&[source], &Options::default())?;
//! assert!((field.distance(VertexId(2)) - 2f64.sqrt()).abs() < 1e-15);
//! assert_eq!(field.nearest_source(VertexId(2)), Some(0));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod angles;
mod api;
mod field;
mod filter;
mod interval;
mod propagate;
mod pseudo_source;
mod query;
mod queue;
mod run;
mod seed;
mod solver;
mod split;
mod window;

pub use api::{
    AUTO_PARTS, AUTO_SPLIT_KEPT_SOURCES, AUTO_SPLIT_SOURCES, Error, Interrupt, MAX_PARTS, Options,
    Stats,
};
pub use field::DistanceField;
pub use query::{Candidate, EdgePath, FaceCandidates, FaceLog, GeodesicPath, LogQuery, PointQuery};
pub use solver::GeodesicSolver;

/// The index that stands for no vertex, half-edge, window or source.
pub(crate) const NONE: u32 = u32::MAX;
