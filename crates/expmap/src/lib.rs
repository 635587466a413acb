//! `expmap`: the discrete exponential and logarithm maps on triangle meshes, the
//! tangent-space tools of the intrinsic CVT pipeline.
//!
//! - [`exp_map`] traces the straightest geodesic from a [`halfedge::SurfacePoint`] along a
//!   tangent vector (given in the point's [`halfedge::tangent`] frame) and returns a
//!   [`Trace`]: the end point, the path of edge crossings, the arrival direction in the end
//!   point's frame and [`Trace::transport`], parallel transport along the trace. Geodesics
//!   cross vertices by Polthier and Schmies' straightest rule and stop at the boundary.
//! - [`LogMap`] is its inverse: one exact window propagation ([`ich`]) from a centre point,
//!   stopped at a radius, turns every surface point within the radius into its tangent
//!   vector at the centre (exact distance, exact departure angle of the shortest
//!   geodesic). [`log_from_field`] reads the same off a multi-source field, for one source
//!   (exact inside that source's Voronoi cell).
//! - Centres of mass in the tangent plane: [`karcher_mean`] (the paper's Algorithm 2, with a
//!   Newton correction for paths bent at saddles), [`polygon_centroid`] (Section 3.4) and
//!   [`area_weighted_center`] (a region given as triangle pieces, integrated exactly for an
//!   affine log map; [`area_weighted_center_adaptive`] subdivides where the log map jumps
//!   across the cut locus, for a reference value to ~1e-7 of the region's diameter).
//!
//! ## The polyhedral log map
//!
//! On a flat, cylindrical or conical patch the log map is the unrolled coordinates (the
//! tests check this to 1e-14). On a curved mesh it is exact for the *polyhedral* metric,
//! which has two features a smooth surface lacks:
//!
//! - **Cut rays behind vertices.** On a convex polyhedron no shortest path crosses a
//!   vertex, and the cut locus of the centre leaves every vertex along the ray pointing
//!   away from the centre. Across that ray the log map jumps by about (distance past the
//!   vertex) × (its angle defect); elsewhere it is affine on each face. A straightest
//!   geodesic ([`exp_map`]) passing close by a vertex crosses its ray and stops being
//!   shortest there: of 1000 random traces of up to 5 mean edges, 32 on the icosphere
//!   fixture, 64 on the bunny and 14 on the kitten ended at a point whose exact distance is
//!   below the traced length. `exp(log p) = p` holds everywhere else (measured error
//!   ≤ 1.3e-14 mean edges).
//!   Over a Voronoi-cell-sized region of the icosphere fixture the jumps make the degree-2
//!   rule of [`area_weighted_center`] err by 7e-6 to 3e-5 of the region's diameter;
//!   [`area_weighted_center_adaptive`] subdivides along them (≤ 5e-8 at tolerance 1e-8 mean
//!   edges and depth 8, for 400 to 1500 times the log evaluations).
//! - **Bends at saddles.** Shortest paths bend at saddle vertices; the log vector of a point
//!   behind a saddle points at the saddle.
//!
//! ## Convergence on the sphere
//!
//! The log map at the point of direction (0.3, 0.5, 0.8) of icospheres of the unit sphere
//! (built in the test `sphere_log_map_converges_to_the_smooth_log_map_under_refinement`),
//! against the smooth sphere's log map in the tangent frame closest to the face frame, over
//! the vertices within geodesic distance 0.5. Distances converge at second order; the
//! departure angle at first order (a geodesic running along a row of vertices passes them
//! all on one side and collects their concentrated curvature, which the smooth sphere
//! spreads on both sides), and with it the log vector:
//!
//! | level | V | mean edge h | vertices | max \|log − smooth\| | order | rms | order | max distance error | order | max angle error (rad) | order |
//! |---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|
//! | 2 | 162 | 0.2993 | 9 | 8.98e-3 | | 4.55e-3 | | 4.28e-3 | | 2.09e-2 | |
//! | 3 | 642 | 0.1507 | 39 | 5.34e-3 | 0.76 | 1.89e-3 | 1.28 | 1.13e-3 | 1.94 | 1.09e-2 | 0.95 |
//! | 4 | 2562 | 0.0755 | 154 | 2.12e-3 | 1.33 | 5.74e-4 | 1.73 | 3.32e-4 | 1.78 | 4.86e-3 | 1.17 |
//! | 5 | 10242 | 0.0378 | 629 | 1.32e-3 | 0.69 | 2.39e-4 | 1.26 | 8.56e-5 | 1.96 | 2.66e-3 | 0.87 |
//! | 6 | 40962 | 0.0189 | 2511 | 6.61e-4 | 1.00 | 7.84e-5 | 1.61 | 2.10e-5 | 2.03 | 1.40e-3 | 0.93 |
//!
//! ## Karcher means
//!
//! Where every shortest path is straight (on convex meshes) the energy is piecewise
//! quadratic and Algorithm 2 is Newton's method: measured on the icosphere fixture for 200
//! sets of 6 weighted points 2.5–3.5 mean edges around a centre, to `|v|` < 1e-10 mean
//! edges: 1–3 moves from the centre (median 2), 2–4 from one of the points. Where paths
//! bend at saddles the plain update overshoots and can cycle for ever (seen on the bunny);
//! with the Newton correction of [`karcher_mean`] the same test converges in 1–5 moves
//! for 197 (bunny), 198 (kitten) and 198 (torus) of 200 sets from the centre, at most 10.
//!
//! ## Cost
//!
//! A [`LogMap`] runs one [`ich`] propagation stopped at its radius: its geodesic work
//! follows the disk (about 250 windows for 50 vertices), not the mesh. The solver still
//! allocates and sweeps per-vertex, per-half-edge and per-face arrays once per run, about
//! 7 ns per mesh vertex, which dominates small disks on large meshes: measured (bench
//! `log`, solver reused) a 50-vertex disk takes 0.08 ms on the 642-vertex icosphere, 0.11 ms
//! on 10k vertices, 0.26 ms on 41k, 1.2 ms on 164k; an 800-vertex disk 5.5 ms on 10k and
//! 7.0 ms on 164k vertices. [`LogMap::new`] also builds the solver (linear: 0.5 ms on 10k,
//! 5.6 ms on 164k vertices); reuse one with [`LogMap::with_solver`].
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

mod center;
mod log;
mod trace;

pub use center::{
    CenterStats, Karcher, KarcherOptions, area_weighted_center, area_weighted_center_adaptive,
    karcher_mean, polygon_centroid,
};
pub use log::{LogMap, log_from_field};
pub use trace::{Trace, VERTEX_SNAP, exp_map};

/// What is wrong with weights, areas or the adaptive tolerance (see
/// [`Error::InvalidWeights`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WeightProblem {
    /// Not one weight per point.
    #[error("{weights} weights for {points} points")]
    WrongLength {
        /// Weights given.
        weights: usize,
        /// Points given.
        points: usize,
    },
    /// A weight is negative, NaN or infinite.
    #[error("weight {weight} (must be finite and >= 0)")]
    BadWeight {
        /// The weight.
        weight: f64,
    },
    /// The weights do not have a finite positive sum.
    #[error("weights sum to {total}")]
    BadSum {
        /// Their sum.
        total: f64,
    },
    /// A piece's area is negative, NaN or infinite.
    #[error("piece {piece} has area {area}")]
    BadArea {
        /// The piece.
        piece: usize,
        /// Its area.
        area: f64,
    },
    /// The pieces' areas sum to zero.
    #[error("the pieces have no area")]
    NoArea,
    /// The adaptive rule's tolerance is negative or NaN.
    #[error("tolerance {tolerance} (must be >= 0)")]
    BadTolerance {
        /// The tolerance.
        tolerance: f64,
    },
}

/// What can go wrong in the log map and the centres of mass.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The geodesic propagation rejected its input (invalid centre point, negative or NaN
    /// radius).
    #[error(transparent)]
    Geodesic(#[from] ich::Error),
    /// No points were given.
    #[error("no points given")]
    NoPoints,
    /// A point is not a valid surface point of the mesh.
    #[error("point {index}")]
    InvalidPoint {
        /// Position of the point in the list.
        index: usize,
        /// What is wrong with it.
        source: halfedge::Error,
    },
    /// Weights or areas are missing, negative, non-finite or sum to zero (or the tolerance
    /// of [`area_weighted_center_adaptive`] is negative or NaN).
    #[error("invalid weights: {problem}")]
    InvalidWeights {
        /// What is wrong.
        problem: WeightProblem,
    },
    /// The log map has no value at this point or piece (unreachable from the centre).
    #[error("point or piece {index} is not reachable from the centre")]
    Unreachable {
        /// Position of the point or piece in the list.
        index: usize,
    },
    /// The corners of this piece name different faces.
    #[error("piece {index}: corners in different faces")]
    MixedFaces {
        /// Position of the piece in the list.
        index: usize,
    },
}
