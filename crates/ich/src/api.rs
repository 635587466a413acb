//! The public types of a run: what can go wrong, its options, its counters, and the
//! constants that decide how a run is split into parts.

use halfedge::{FaceId, VertexId};

/// What can go wrong when solving.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A source is not a valid point of the mesh.
    #[error("source {index}")]
    InvalidSource {
        /// Position of the source in the list.
        index: usize,
        /// What is wrong with it.
        source: halfedge::Error,
    },
    /// No sources were given.
    #[error("no sources given")]
    NoSources,
    /// The maximum distance is negative or NaN.
    #[error("invalid option: max_distance {max_distance} (must be >= 0)")]
    InvalidMaxDistance {
        /// The value given.
        max_distance: f64,
    },
    /// A target face does not exist.
    #[error("invalid target: face {face} does not exist ({faces} faces)")]
    InvalidTargetFace {
        /// The face given.
        face: FaceId,
        /// How many faces the mesh has.
        faces: usize,
    },
    /// A target vertex does not exist.
    #[error("invalid target: vertex {vertex} does not exist ({vertices} vertices)")]
    InvalidTargetVertex {
        /// The vertex given.
        vertex: VertexId,
        /// How many vertices the mesh has.
        vertices: usize,
    },
    /// The run reached [`Options::deadline`] before it was complete (nothing is returned:
    /// a partial field would hold upper bounds only).
    #[error("stopped at the deadline before the propagation was complete")]
    Deadline,
    /// [`Options::interrupt`] was triggered before the run was complete (nothing is
    /// returned).
    #[error("interrupted before the propagation was complete")]
    Interrupted,
}

/// A token that stops work under way from another thread (a watchdog of the memory, a
/// Ctrl-C handler): cheap to clone (all clones are the same token), never reset. A run
/// holding it looks at it as often as at its deadline and gives up once it is triggered.
/// Two tokens are equal when they are the same token.
#[derive(Clone, Debug, Default)]
pub struct Interrupt(std::sync::Arc<std::sync::atomic::AtomicBool>);

impl Interrupt {
    /// A token not yet triggered.
    pub fn new() -> Self {
        Interrupt::default()
    }

    /// Triggers the token: every run holding it gives up soon after.
    pub fn trigger(&self) {
        self.0.store(true, std::sync::atomic::Ordering::Relaxed);
    }

    /// Whether the token was triggered.
    pub fn is_triggered(&self) -> bool {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
}

impl PartialEq for Interrupt {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

/// Options of one propagation.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Keep the windows of every face so that [`DistanceField::query`] and
    /// [`DistanceField::path`] can answer at any surface point. Off: vertex distances only,
    /// less memory.
    ///
    /// [`DistanceField::query`]: crate::DistanceField::query
    /// [`DistanceField::path`]: crate::DistanceField::path
    pub keep_windows: bool,
    /// Stop propagating beyond this distance; vertices farther away stay unreached
    /// (infinite).
    pub max_distance: f64,
    /// Stop as soon as all these vertices have their final distance (empty: run to the
    /// end). Other vertices may then hold upper bounds only.
    pub targets: Vec<VertexId>,
    /// Stop as soon as the distance at every point of these faces is final (with
    /// `keep_windows`, point queries on them are then exact). Combined with `targets`:
    /// both must be met.
    pub target_faces: Vec<FaceId>,
    /// Into how many parts a run is split, each propagated as a task of rayon's pool
    /// (see [`GeodesicSolver::solve`]): 0 (the default) splits into [`AUTO_PARTS`] from
    /// [`AUTO_SPLIT_SOURCES`] sources on when there is no `max_distance` (a split run
    /// costs O(n), a radius-limited one O(reached)), from [`AUTO_SPLIT_KEPT_SOURCES`] on
    /// when windows are kept (each part's windows reach past its region, which costs
    /// memory when the regions are few and large), 1 runs unsplit; at
    /// most one part per source and [`MAX_PARTS`] in all (each part holds its own O(n)
    /// arrays). A run that stops at targets is never split. Exact either way; the result
    /// depends on the number of parts, never on the number of threads.
    ///
    /// [`GeodesicSolver::solve`]: crate::GeodesicSolver::solve
    pub parts: usize,
    /// Give up at this instant with [`Error::Deadline`] (checked every few thousand
    /// windows, so a run overruns it by a few milliseconds at most): a bound on the work
    /// of one call, for callers that must answer in time. `None` (the default): no limit.
    pub deadline: Option<std::time::Instant>,
    /// Give up with [`Error::Interrupted`] once this token is triggered (looked at as
    /// often as the deadline). `None` (the default): never.
    pub interrupt: Option<Interrupt>,
}

/// Parts that [`Options::parts`] = 0 splits a run into: measured best on two cores
/// (docs/BENCHMARKS.md); more parts on more cores are for the caller to ask.
pub const AUTO_PARTS: usize = 2;

/// Sources from which [`Options::parts`] = 0 splits a run that keeps windows. Measured
/// (docs/BENCHMARKS.md, the CVT evaluation with two parts against one): peak memory
/// +47% at 50 sources and +15% at 500 on turbineblade, +4% at 1500 on horse, +9% at
/// 5000 on horse L2, for a propagation 0.58–0.78× as long.
pub const AUTO_SPLIT_KEPT_SOURCES: usize = 256;

/// Most parts a run is split into, whatever [`Options::parts`] asks.
pub const MAX_PARTS: usize = 32;

/// Sources from which [`Options::parts`] = 0 splits a run: with fewer, parts rarely get
/// regions of equal size, and the bound pass is paid for little.
pub const AUTO_SPLIT_SOURCES: usize = 8;

impl Default for Options {
    fn default() -> Self {
        Options {
            keep_windows: false,
            max_distance: f64::INFINITY,
            targets: Vec::new(),
            target_faces: Vec::new(),
            parts: 0,
            deadline: None,
            interrupt: None,
        }
    }
}

/// Counters of one propagation, for benchmarks and diagnostics. A split run
/// ([`Options::parts`]) sums its parts' counters: a vertex that emits as a pseudo-source
/// in two parts counts in each.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Windows created.
    pub windows_created: usize,
    /// Windows that passed the filter and were propagated.
    pub windows_propagated: usize,
    /// Pseudo-source vertices that emitted windows.
    pub pseudo_sources: usize,
    /// Windows emitted by pseudo-source vertices.
    pub pseudo_windows: usize,
    /// Pseudo-sources that emitted again over new directions: a tied arrival reached
    /// them after they emitted.
    pub pseudo_repeats: usize,
}
