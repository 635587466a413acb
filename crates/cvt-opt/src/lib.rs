//! `cvt-opt`: intrinsic centroidal Voronoi tessellation by Lloyd iteration and L-BFGS on
//! the CVT energy, sites moving as surface points.
//!
//! The energy of sites `x_i` is `F = Σ_i ∫_{Ω_i} ρ(y) d(y, x_i)² dσ(y)` with `Ω_i` the exact
//! geodesic Voronoi cells ([`gvd`]) and `d` the exact geodesic distance ([`ich`]). Its
//! gradient at `x_i`, in `x_i`'s tangent plane ([`halfedge::tangent`]), is
//! `2·m_i·(x_i − c_i) = −2 ∫_{Ω_i} ρ log_{x_i}(y)`, with `c_i` the cell's tangent-plane
//! centre of mass. Every step moves sites along geodesics with the exponential map
//! ([`expmap::exp_map`]), so they cross faces, edges and vertices freely and are never
//! snapped to vertices.
//!
//! - [`Method::Lloyd`] (paper Algorithm 1): `x_i ← exp_{x_i}(c_i)`, with `c_i` from the
//!   log map of the cell's exact pieces (the area-weighted centre, see [`energy`]).
//! - [`Method::Lbfgs`] (paper Algorithm 3): a Riemannian L-BFGS two-loop recursion on the
//!   stacked tangent gradients, steps by the exponential map (retraction), stored pairs
//!   carried along by parallel transport of each site's frame ([`expmap::Trace::transport`]),
//!   and a backtracking (Armijo) line search along the retraction.
//!
//! Determinism: per-cell integrals are computed in parallel but each one sequentially over
//! its pieces, and collected in site order; no reduction's order depends on scheduling.
//!
//! [`quality`] re-exports the triangle-mesh quality metrics of the paper's Section 5.2, which
//! live in [`halfedge::quality`].
//!
//! The whole remesh of `icvt remesh` is [`Remesher`]: starting sites ([`init`]: uniform by
//! area or farthest-point), an optional density ([`density`]), one or more methods, and the
//! closed-ball repair that adds sites until the dual is a valid manifold. A remesh of the
//! torus fixture, as `icvt remesh torus.obj --sites 200 --method lbfgs --fix-topology` does:
//!
//! ```
//! use cvt_opt::{Method, Options, Remesher, init::{Init, starting_sites}};
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/torus.obj");
//! let (mesh, geometry) = halfedge::io::read_path(path)?.to_mesh()?;
//! let start = starting_sites(&mesh, &geometry, 200, Init::Random, 0)?;
//! let options = Options { method: Method::Lbfgs, max_iterations: 40, ..Options::default() };
//! let remesh = Remesher::new(&mesh, &geometry).options(options).fix_topology(true).run(&start)?;
//! let (outcome, dual) = (remesh.outcome(), remesh.outcome().last.diagram.dual());
//! assert!(dual.problems.is_empty()); // a closed manifold of genus 1: two triangles a site
//! assert_eq!(dual.triangles.len(), 2 * outcome.sites.len());
//! println!("{:?} after {} iterations", outcome.stop, outcome.iterations.len() - 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod boundary;
pub mod density;
pub mod energy;
pub mod init;
pub mod memory;
mod optimize;
pub mod quality;
mod remesh;

pub use energy::{CellMoments, Evaluation, StageTimes, evaluate};
pub use optimize::{
    Cancel, Center, Checkpoint, DEFAULT_COARSE_CHORD, DEFAULT_PLATEAU, Iteration, Method, Options,
    Outcome, PLATEAU_WINDOW, Pair, StopReason, WATCH_PERIOD, optimize, optimize_observed,
};
pub use remesh::{
    CheckpointSink, DEFAULT_FIX_ROUNDS, Remesh, Remesher, Run, Step, closed_ball_offenders,
};

/// What is wrong with a density (see [`Error::Density`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DensityProblem {
    /// Not one value per mesh vertex.
    #[error("{values} values for {vertices} vertices")]
    WrongLength {
        /// Values given.
        values: usize,
        /// Mesh vertices.
        vertices: usize,
    },
    /// A value is negative, NaN or infinite.
    #[error("value {value} at vertex {vertex} (must be finite and >= 0)")]
    BadValue {
        /// The vertex.
        vertex: usize,
        /// Its value.
        value: f64,
    },
    /// Every value is 0.
    #[error("every value is 0")]
    AllZero,
}

/// Why an optimisation cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// No sites.
    #[error("no sites given")]
    NoSites,
    /// The density has the wrong length or bad values.
    #[error("density: {0}")]
    Density(DensityProblem),
    /// A numeric option is out of range (NaN, infinite, or negative; `coarse_chord` also
    /// zero).
    #[error("invalid option: {option} {value}")]
    InvalidOption {
        /// The option's field name in [`Options`].
        option: &'static str,
        /// The value given.
        value: f64,
    },
    /// The method asked for is not compiled in.
    #[error("{method:?} needs cvt-opt built with the `{feature}` feature")]
    MethodUnavailable {
        /// The method asked for.
        method: Method,
        /// The cargo feature that provides it.
        feature: &'static str,
    },
    /// The geodesic propagation failed.
    #[error("geodesic propagation")]
    Geodesic(#[from] ich::Error),
    /// The diagram failed.
    #[error("Voronoi diagram")]
    Diagram(#[from] gvd::Error),
    /// The energy of the start is not a finite number: its fourth powers of lengths
    /// overflow or underflow (edges beyond about 1e±75). The metric is scale-free: scale
    /// the mesh by a power of two first (exact), as `icvt` does.
    #[error(
        "the CVT energy is {energy} at this mesh's scale (lengths^4 overflow or underflow); \
         scale the mesh by a power of two first"
    )]
    EnergyOverflow {
        /// The energy found.
        energy: f64,
    },
    /// A [`Checkpoint`] that does not belong to this run: another mesh, other settings,
    /// or a remesh of several methods or with the topology repair (which are not
    /// checkpointed).
    #[error("the checkpoint does not fit this run: {0}")]
    CheckpointMismatch(String),
    /// A boundary-conforming run ([`Options::boundary`]) with [`Method::LbfgsB`], which
    /// moves sites by its own offsets: use Lloyd or L-BFGS.
    #[error("a boundary-conforming run needs Lloyd or L-BFGS, not L-BFGS-B")]
    BoundaryWithLbfgsB,
}

impl Error {
    /// Whether this is an evaluation given up at its deadline (`ich::Error::Deadline` or
    /// `gvd::Error::Deadline`), not a failure.
    pub fn is_deadline(&self) -> bool {
        matches!(
            self,
            Error::Geodesic(ich::Error::Deadline) | Error::Diagram(gvd::Error::Deadline)
        )
    }

    /// Whether this is an evaluation given up because its interrupt was triggered
    /// (`ich::Error::Interrupted` or `gvd::Error::Interrupted`), not a failure.
    pub fn is_interrupted(&self) -> bool {
        matches!(
            self,
            Error::Geodesic(ich::Error::Interrupted) | Error::Diagram(gvd::Error::Interrupted)
        )
    }
}
