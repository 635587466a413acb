//! The optimiser's settings and results, the checks on them, and the run state every
//! method shares; the methods live in `lloyd`, `lbfgs` and `lbfgsb`.

mod lbfgs;
#[cfg(feature = "lbfgsb")]
mod lbfgsb;
mod lloyd;
mod polygon;

use crate::boundary::{Boundary, Motion};
use crate::energy::{Evaluation, StageTimes, evaluate};
use crate::{DensityProblem, Error};
use expmap::{Trace, exp_map};
use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint};
use ich::GeodesicSolver;

/// The optimisation method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// Lloyd iteration: every site moves to its cell's centre of mass.
    #[default]
    Lloyd,
    /// Riemannian L-BFGS on the CVT energy.
    Lbfgs,
    /// The paper's route through L-BFGS-B (the `lbfgsb` crate, feature `lbfgsb`): base
    /// points fixed, tangent offsets optimised, sites = exp(offsets) inside each evaluation,
    /// gradients carried back to the base by parallel transport, and a restart from the
    /// current sites whenever an offset grows past half a cell.
    LbfgsB,
}

/// The centre Lloyd moves each site to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Center {
    /// The cell's tangent-plane centre of mass at its site, integrated over the exact
    /// pieces (degree-2 rule on the log map of the multi-source field): the exact Lloyd
    /// step of the energy, and no extra propagation. Default.
    #[default]
    Area,
    /// The paper's Section 3.4: the Riemannian centre (Karcher mean) of the cell's corners,
    /// then the centre of mass of the corner polygon in that tangent plane. Costs a few
    /// local propagations per cell; cells with fewer than three corners or touching the
    /// mesh boundary use [`Center::Area`].
    Polygon,
}

/// Settings of [`optimize`].
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Lloyd or L-BFGS.
    pub method: Method,
    /// Lloyd's centre.
    pub center: Center,
    /// Iteration cap (accepted steps; L-BFGS line-search trials do not count).
    pub max_iterations: usize,
    /// Stopping tolerance; `None` for the method's default: Lloyd stops when the mean site
    /// displacement is below `1e-4` of the mean cell size `sqrt(area / sites)`, L-BFGS when
    /// the gradient norm is below `1e-4` of its first value.
    pub tolerance: Option<f64>,
    /// Energy plateau test: stop when the energy fell by less than this fraction of its
    /// value [`PLATEAU_WINDOW`] accepted iterations ago, `(E_{k−5} − E_k) / E_{k−5} <
    /// plateau`, whichever of this and [`Options::tolerance`] comes first. `None` turns it
    /// off (the run then ends by the tolerance or the cap). Default [`DEFAULT_PLATEAU`].
    /// Lloyd and L-BFGS only; L-BFGS-B keeps its own tests.
    pub plateau: Option<f64>,
    /// Wall-time budget of the run: no iteration starts after it has passed, an
    /// evaluation under way then is given up (its step dropped), and the run ends with
    /// the sites so far ([`StopReason::TimeBudget`]). The first evaluation and the exact
    /// one after the coarse phase are always finished (the result needs them), so a run
    /// can overrun by those. `None` for no budget. Lloyd and L-BFGS only.
    pub time_budget: Option<std::time::Duration>,
    /// A token another thread (a Ctrl-C handler, a GUI, a Python caller) can trigger: no
    /// iteration starts after it was, an evaluation under way then is given up (its step
    /// dropped; a watchdog thread looks at the token every [`WATCH_PERIOD`]), and the run
    /// ends with the sites so far ([`StopReason::Cancelled`]). The first evaluation and
    /// the exact one after the coarse phase are always finished. Lloyd and L-BFGS only.
    pub cancel: Option<Cancel>,
    /// Memory guard: no iteration starts once the process's resident set size
    /// ([`crate::memory::resident_bytes`]) exceeds this many bytes, and an evaluation under
    /// way is given up once it does (a watchdog thread reads the resident size every
    /// [`WATCH_PERIOD`]); the run ends with the sites so far ([`StopReason::MemoryLimit`]).
    /// The first evaluation and the exact one after the coarse phase are always finished
    /// (the result needs them). `None` for no limit; never triggers where the resident
    /// size cannot be read. Lloyd and L-BFGS only.
    pub max_resident: Option<u64>,
    /// Per-vertex density (linear on faces); `None` for uniform.
    pub density: Option<Vec<f64>>,
    /// Boundary-conforming run ([`crate::boundary`]): sites on these boundary loops and
    /// crease curves stay where they are, and a free site whose step meets the boundary
    /// goes half way there (a crease does not stop it).
    /// `None`: every site is free (a site on the boundary may leave it). Lloyd and L-BFGS
    /// only.
    pub boundary: Option<Boundary>,
    /// L-BFGS memory (stored pairs).
    pub memory: usize,
    /// Diagram extraction settings (the exact phase's, see [`Options::coarse_chord`]).
    pub diagram: gvd::Options,
    /// Chord tolerance of the diagrams of the run's first phase, relative to the mean edge
    /// length as [`gvd::Options::chord_tolerance`]. Those diagrams have the same exact
    /// distances, bisector points on edges and branch points; only the polylines between
    /// them are coarser, which makes them 0.5–0.75× as costly. The run iterates on them
    /// until a stopping test ([`Options::tolerance`], [`Options::plateau`], or a line-search
    /// stall) is met, re-evaluates the sites with [`Options::diagram`] (one more
    /// evaluation, whose record replaces the last iteration's, and the observer is called
    /// again for it; [`Iteration::coarse`] is false from there on) and goes on until a
    /// stopping test is met again, so that it always ends on the exact energy. When the run
    /// ends in the first phase by the cap, the time budget or cancellation, the sites are
    /// still re-evaluated, so [`Outcome::last`] and the last iteration are exact. `None`,
    /// or a value no larger than the diagram's own, for a single phase. Default
    /// [`DEFAULT_COARSE_CHORD`]. Lloyd and L-BFGS only; L-BFGS-B runs a single phase.
    pub coarse_chord: Option<f64>,
}

impl Options {
    /// Why work that began at `started` must not start another step: the token was
    /// triggered ([`StopReason::Cancelled`]), the time budget ran out
    /// ([`StopReason::TimeBudget`]) or the resident size passed its limit
    /// ([`StopReason::MemoryLimit`]).
    pub(crate) fn interruption(&self, started: std::time::Instant) -> Option<StopReason> {
        if self.time_budget.is_some_and(|b| started.elapsed() >= b) {
            Some(StopReason::TimeBudget)
        } else {
            self.watched_stop()
        }
    }

    /// The stops a watchdog looks for during an evaluation: the token triggered
    /// ([`StopReason::Cancelled`]) or the resident size above its limit
    /// ([`StopReason::MemoryLimit`]).
    fn watched_stop(&self) -> Option<StopReason> {
        if self.cancel.as_ref().is_some_and(Cancel::is_cancelled) {
            Some(StopReason::Cancelled)
        } else if self
            .max_resident
            .is_some_and(|limit| crate::memory::resident_bytes().is_some_and(|rss| rss > limit))
        {
            Some(StopReason::MemoryLimit)
        } else {
            None
        }
    }

    /// Runs `work` (an evaluation holding `interrupt`) while a watchdog thread looks at
    /// [`Options::cancel`] and [`Options::max_resident`] every [`WATCH_PERIOD`] and
    /// triggers `interrupt` when either says stop; returns `work`'s result and the stop
    /// the watchdog saw, if any.
    fn watched<T>(
        &self,
        interrupt: &ich::Interrupt,
        work: impl FnOnce() -> T,
    ) -> (T, Option<StopReason>) {
        let done = std::sync::atomic::AtomicBool::new(false);
        std::thread::scope(|scope| {
            let watcher = scope.spawn(|| {
                while !done.load(std::sync::atomic::Ordering::Relaxed) {
                    if let Some(stop) = self.watched_stop() {
                        interrupt.trigger();
                        return Some(stop);
                    }
                    std::thread::park_timeout(WATCH_PERIOD);
                }
                None
            });
            let out = work();
            done.store(true, std::sync::atomic::Ordering::Relaxed);
            watcher.thread().unpark();
            (out, watcher.join().ok().flatten())
        })
    }
}

/// How often the watchdog of an evaluation ([`Options::cancel`], [`Options::max_resident`])
/// looks at the token and reads the resident size.
pub const WATCH_PERIOD: std::time::Duration = std::time::Duration::from_millis(20);

impl Default for Options {
    fn default() -> Self {
        Options {
            method: Method::Lloyd,
            center: Center::Area,
            max_iterations: 100,
            tolerance: None,
            plateau: Some(DEFAULT_PLATEAU),
            time_budget: None,
            cancel: None,
            max_resident: None,
            density: None,
            boundary: None,
            memory: 7,
            diagram: gvd::Options::default(),
            coarse_chord: Some(DEFAULT_COARSE_CHORD),
        }
    }
}

/// Accepted iterations over which [`Options::plateau`] measures the energy's decrease.
pub const PLATEAU_WINDOW: usize = 5;

/// The default [`Options::plateau`]: measured on bunny, kitten and fertility
/// (docs/BENCHMARKS.md, "Stopping"), where the dual's quality stops changing before the
/// energy's decrease over five iterations falls below it.
pub const DEFAULT_PLATEAU: f64 = 1e-4;

/// The default [`Options::coarse_chord`]: measured on the spring, bunny, kitten and
/// fertility (docs/BENCHMARKS.md, "Coarse first phase"), where it makes a whole run
/// 1.1–1.6× faster and ends at the same quality.
pub const DEFAULT_COARSE_CHORD: f64 = 1e-3;

/// Why [`optimize`] stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum StopReason {
    /// The method's stopping test was met ([`Options::tolerance`]).
    Tolerance,
    /// The line search found no step that lowers the energy enough, even from a fresh
    /// L-BFGS memory (for L-BFGS-B: a round from the current sites improved nothing).
    LineSearchStall,
    /// [`Options::max_iterations`] accepted iterations were made.
    IterationCap,
    /// The energy fell by less than [`Options::plateau`] over the last
    /// [`PLATEAU_WINDOW`] accepted iterations.
    EnergyPlateau,
    /// [`Options::time_budget`] ran out.
    TimeBudget,
    /// [`Options::cancel`] was triggered.
    Cancelled,
    /// The resident size passed [`Options::max_resident`].
    MemoryLimit,
}

/// A cancellation token: cheap to clone (all clones are the same token), safe to trigger
/// from any thread, and never reset. Two tokens are equal when they are the same token.
#[derive(Clone, Debug, Default)]
pub struct Cancel(std::sync::Arc<std::sync::atomic::AtomicBool>);

impl Cancel {
    /// A token not yet triggered.
    pub fn new() -> Self {
        Cancel::default()
    }

    /// Triggers the token: every run holding it stops before its next iteration.
    pub fn cancel(&self) {
        self.0.store(true, std::sync::atomic::Ordering::Relaxed);
    }

    /// Whether the token was triggered.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
}

impl PartialEq for Cancel {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

impl StopReason {
    /// The reason as a short lower-case name (`tolerance`, `line search stall`,
    /// `iteration cap`, `energy plateau`, `time budget`, `cancelled`), as the CLI prints and
    /// reports it.
    pub fn name(self) -> &'static str {
        match self {
            StopReason::Tolerance => "tolerance",
            StopReason::LineSearchStall => "line search stall",
            StopReason::IterationCap => "iteration cap",
            StopReason::EnergyPlateau => "energy plateau",
            StopReason::TimeBudget => "time budget",
            StopReason::Cancelled => "cancelled",
            StopReason::MemoryLimit => "memory limit",
        }
    }
}

/// An L-BFGS pair: step `s`, gradient change `y` (per-site tangent vectors) and
/// `1 / (s · y)`.
pub type Pair = (Vec<[f64; 2]>, Vec<[f64; 2]>, f64);

/// The optimiser's state after an accepted iteration: enough to go on as if the run had
/// not stopped (the evaluation at `sites` is computed again, which is deterministic). Taken
/// every few iterations by [`crate::Remesher::run_checkpointed`], continued by
/// [`crate::Remesher::resume`]; the CLI stores it as `--checkpoint` and reads it back with
/// `--resume`.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// The method that runs (Lloyd or L-BFGS).
    pub method: Method,
    /// The sites after the last accepted iteration.
    pub sites: Vec<SurfacePoint>,
    /// Every accepted iteration so far, starting with the start.
    pub iterations: Vec<Iteration>,
    /// Diagram evaluations so far.
    pub evaluations: usize,
    /// The gradient norm at the run's start (L-BFGS's tolerance is relative to it).
    pub first_gradient: f64,
    /// Index in `iterations` of the current phase's first iteration.
    pub phase_start: usize,
    /// Whether the run is in its coarse first phase.
    pub coarse: bool,
    /// L-BFGS's stored pairs `(s, y, 1/(s·y))`, oldest first (empty for Lloyd).
    pub pairs: Vec<Pair>,
    /// [`Checkpoint::fingerprint`] of the mesh and settings it was taken with.
    pub fingerprint: u64,
}

impl Checkpoint {
    /// A hash of what a run's trajectory depends on: the mesh (its triangles and edge
    /// lengths, to the bit) and the settings (method, centre, tolerance, plateau, coarse
    /// chord, memory, diagram chord, density, boundary loops and corners, crease curves),
    /// but not the iteration cap or the time budget, which a resumed run may change.
    pub fn fingerprint(mesh: &Mesh, geometry: &IntrinsicGeometry, options: &Options) -> u64 {
        // FNV-1a over the little-endian bytes: stable across builds and versions, so a
        // checkpoint file stays readable.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: u64| {
            for b in x.to_le_bytes() {
                h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        eat(mesh.n_vertices() as u64);
        for t in mesh.triangles() {
            t.iter().for_each(|&v| eat(u64::from(v)));
        }
        for e in 0..mesh.n_edges() {
            let h = mesh.edge_halfedge(halfedge::EdgeId(e as u32));
            eat(geometry.halfedge_length(mesh, h).to_bits());
        }
        eat(match options.method {
            Method::Lloyd => 1,
            Method::Lbfgs => 2,
            Method::LbfgsB => 3,
        });
        eat(match options.center {
            Center::Area => 1,
            Center::Polygon => 2,
        });
        for x in [
            options.tolerance,
            options.plateau,
            options.coarse_chord,
            Some(options.diagram.chord_tolerance),
        ] {
            eat(x.map_or(u64::MAX, f64::to_bits));
        }
        eat(options.memory as u64);
        if let Some(d) = &options.density {
            d.iter().for_each(|x| eat(x.to_bits()));
        }
        if let Some(b) = &options.boundary {
            eat(0xB0);
            eat(b.n_loops() as u64);
            b.corners().for_each(|v| eat(u64::from(v.0)));
            // Only with creases, so that the fingerprints of runs without stay as they were.
            if b.n_creases() > 0 {
                eat(0xC5);
                eat(b.n_creases() as u64);
                eat(b.n_crease_edges() as u64);
                b.crease_corners().for_each(|v| eat(u64::from(v.0)));
            }
        }
        h
    }
}

/// Where [`State`] sends a [`Checkpoint`] every `every` accepted iterations.
pub(crate) struct Saver<'s> {
    pub every: usize,
    pub save: &'s mut dyn FnMut(&Checkpoint),
    pub fingerprint: u64,
}

/// One accepted iteration (iteration 0 is the start).
#[derive(Clone, Debug, PartialEq)]
pub struct Iteration {
    /// CVT energy divided by the mesh area squared.
    pub energy: f64,
    /// Norm of the stacked tangent gradients, divided by area^1.5 (scale-free).
    pub grad_norm: f64,
    /// Mean site displacement of the step that led here, relative to the mean cell size.
    pub displacement: f64,
    /// Diagram evaluations so far (line-search trials included).
    pub evaluations: usize,
    /// Seconds of propagation, diagram and integrals spent in this iteration (its
    /// line-search trials included).
    pub time_s: StageTimes,
    /// Whether its diagram had the first phase's coarse polylines
    /// ([`Options::coarse_chord`]); the energy of such an iteration is that of the coarse
    /// diagram.
    pub coarse: bool,
}

/// Result of [`optimize`].
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Final sites.
    pub sites: Vec<SurfacePoint>,
    /// Per iteration, starting with the initial sites.
    pub iterations: Vec<Iteration>,
    /// Whether the stopping test was met before the cap (`stop` is
    /// [`StopReason::Tolerance`]).
    pub converged: bool,
    /// Why the optimisation stopped.
    pub stop: StopReason,
    /// Total energy evaluations (each one a propagation and a diagram).
    pub diagram_evaluations: usize,
    /// The evaluation at the final sites (field, diagram, cell integrals).
    pub last: Evaluation,
}

/// Optimises the sites; `progress` is called after every accepted iteration.
///
/// # Errors
/// [`Error::NoSites`], [`Error::Density`] for a density of the wrong length or with
/// negative or non-finite values, [`Error::InvalidOption`], and propagation or diagram
/// failures.
pub fn optimize(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    start: &[SurfacePoint],
    options: &Options,
    mut progress: impl FnMut(&Iteration),
) -> Result<Outcome, Error> {
    optimize_observed(mesh, geometry, start, options, |it, _, _| progress(it))
}

/// [`optimize`] with an observer that also sees, at every accepted iteration, the sites
/// and their evaluation (field, diagram, cell integrals) — for example to measure the dual
/// triangulation's quality per iteration (the paper's Fig. 10).
///
/// # Errors
/// As [`optimize`].
pub fn optimize_observed(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    start: &[SurfacePoint],
    options: &Options,
    progress: impl FnMut(&Iteration, &[SurfacePoint], &Evaluation),
) -> Result<Outcome, Error> {
    let mut solver = GeodesicSolver::new(mesh, geometry);
    optimize_with(&mut solver, mesh, geometry, start, options, progress)
}

/// [`optimize_observed`] on a solver prepared by the caller (a [`crate::Remesher`] keeps
/// one for all its runs and rounds); the results do not depend on what it solved before.
pub(crate) fn optimize_with(
    solver: &mut GeodesicSolver<'_>,
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    start: &[SurfacePoint],
    options: &Options,
    progress: impl FnMut(&Iteration, &[SurfacePoint], &Evaluation),
) -> Result<Outcome, Error> {
    optimize_from(solver, mesh, geometry, start, None, None, options, progress)
}

/// [`optimize_with`] from `start`, or from `resume` (whose sites then replace `start`),
/// sending checkpoints to `saver`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn optimize_from<'s>(
    solver: &'s mut GeodesicSolver<'_>,
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    start: &[SurfacePoint],
    resume: Option<&Checkpoint>,
    saver: Option<Saver<'s>>,
    options: &Options,
    mut progress: impl FnMut(&Iteration, &[SurfacePoint], &Evaluation),
) -> Result<Outcome, Error> {
    let start = resume.map_or(start, |c| &c.sites[..]);
    check(mesh, start, options)?;
    let area = geometry.total_area();
    let two_phases = options.method != Method::LbfgsB
        && options
            .coarse_chord
            .is_some_and(|c| c > options.diagram.chord_tolerance);
    let ctx = Context {
        started: std::time::Instant::now(),
        mesh,
        geometry,
        options,
        area,
        cell_size: (area / start.len() as f64).sqrt(),
        coarse: std::sync::atomic::AtomicBool::new(two_phases),
    };
    let sites = start.to_vec();
    let mut state = if let Some(c) = resume {
        // The evaluation at the checkpoint's sites, in its phase, is the one the run had.
        ctx.coarse
            .store(c.coarse && two_phases, std::sync::atomic::Ordering::Relaxed);
        let ev = ctx.evaluate(solver, &sites)?;
        State {
            solver,
            sites,
            ev,
            evaluations: c.evaluations,
            iterations: c.iterations.clone(),
            first_gradient: c.first_gradient,
            phase_start: c.phase_start,
            pairs: c.pairs.clone(),
            saver,
        }
    } else {
        let ev = ctx.evaluate(solver, &sites)?;
        if !(ev.energy.is_finite() && ev.energy > 0.0)
            && ev.diagram.pieces.iter().any(|p| p.area > 0.0)
        {
            return Err(Error::EnergyOverflow { energy: ev.energy });
        }
        let evaluations = 1;
        let iterations = vec![ctx.record(&ev, 0.0, evaluations, ev.time)];
        progress(&iterations[0], &sites, &ev);
        let first_gradient = lbfgs::norm2(&ctx.gradients(&ev, &sites));
        State {
            solver,
            sites,
            ev,
            evaluations,
            iterations,
            first_gradient,
            phase_start: 0,
            pairs: Vec::new(),
            saver,
        }
    };
    let mut stop = run_method(&ctx, &mut state, &mut progress)?;
    if ctx.is_coarse() {
        // The switch to the exact diagrams: the same sites evaluated again, in place of
        // the last iteration's coarse evaluation (an extra evaluation, not an iteration).
        ctx.coarse
            .store(false, std::sync::atomic::Ordering::Relaxed);
        let ev = ctx.evaluate(state.solver, &state.sites)?;
        state.evaluations += 1;
        let last = state.iterations.len() - 1;
        let mut time = state.iterations[last].time_s;
        time += ev.time;
        let displacement = state.iterations[last].displacement;
        state.ev = ev;
        state.iterations[last] = ctx.record(&state.ev, displacement, state.evaluations, time);
        progress(&state.iterations[last], &state.sites, &state.ev);
        state.phase_start = last;
        if !matches!(
            stop,
            StopReason::IterationCap
                | StopReason::TimeBudget
                | StopReason::Cancelled
                | StopReason::MemoryLimit
        ) {
            stop = run_method(&ctx, &mut state, &mut progress)?;
        }
    }
    Ok(Outcome {
        sites: state.sites,
        iterations: state.iterations,
        converged: stop == StopReason::Tolerance,
        stop,
        diagram_evaluations: state.evaluations,
        last: state.ev,
    })
}

/// Runs the chosen method from `state` until one of its stopping tests is met.
fn run_method<'a>(
    ctx: &Context<'a>,
    state: &mut State<'_, '_>,
    progress: &mut impl FnMut(&Iteration, &[SurfacePoint], &Evaluation),
) -> Result<StopReason, Error> {
    Ok(match ctx.options.method {
        Method::Lloyd => lloyd::run(ctx, state, progress)?,
        Method::Lbfgs => lbfgs::run(ctx, state, progress)?,
        Method::LbfgsB => {
            #[cfg(not(feature = "lbfgsb"))]
            {
                return Err(Error::MethodUnavailable {
                    method: Method::LbfgsB,
                    feature: "lbfgsb",
                });
            }
            #[cfg(feature = "lbfgsb")]
            lbfgsb::run(ctx, state, progress)?
        }
    })
}

/// Rejects an empty start, a bad density and a bad tolerance.
fn check(mesh: &Mesh, start: &[SurfacePoint], options: &Options) -> Result<(), Error> {
    if start.is_empty() {
        return Err(Error::NoSites);
    }
    if options.boundary.is_some() && options.method == Method::LbfgsB {
        return Err(Error::BoundaryWithLbfgsB);
    }
    if let Some(d) = &options.density {
        if d.len() != mesh.n_vertices() {
            return Err(Error::Density(DensityProblem::WrongLength {
                values: d.len(),
                vertices: mesh.n_vertices(),
            }));
        }
        if let Some(i) = d.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(Error::Density(DensityProblem::BadValue {
                vertex: i,
                value: d[i],
            }));
        }
        if !d.iter().any(|&x| x > 0.0) {
            return Err(Error::Density(DensityProblem::AllZero));
        }
    }
    if let Some(t) = options.tolerance
        && !(t >= 0.0 && t.is_finite())
    {
        return Err(Error::InvalidOption {
            option: "tolerance",
            value: t,
        });
    }
    if let Some(p) = options.plateau
        && !(p >= 0.0 && p.is_finite())
    {
        return Err(Error::InvalidOption {
            option: "plateau",
            value: p,
        });
    }
    if let Some(c) = options.coarse_chord
        && !(c > 0.0 && c.is_finite())
    {
        return Err(Error::InvalidOption {
            option: "coarse_chord",
            value: c,
        });
    }
    Ok(())
}

/// One site's move in a step of a method.
enum Step {
    /// Along a geodesic (the exponential map).
    Trace(Trace),
    /// Not at all.
    Stay(SurfacePoint),
}

impl Step {
    /// Where the site ends.
    fn end(&self) -> SurfacePoint {
        match self {
            Step::Trace(t) => t.end,
            Step::Stay(end) => *end,
        }
    }

    /// The length moved.
    fn length(&self) -> f64 {
        match self {
            Step::Trace(t) => t.length,
            Step::Stay(_) => 0.0,
        }
    }

    /// A tangent vector at the start carried to the end (parallel transport along the
    /// geodesic).
    fn transport(&self, u: [f64; 2]) -> [f64; 2] {
        match self {
            Step::Trace(t) => t.transport(u),
            Step::Stay(_) => u,
        }
    }
}

/// What every method reads: the mesh, the settings and the run's scales.
struct Context<'a> {
    /// When the run started (for [`Options::time_budget`]).
    started: std::time::Instant,
    mesh: &'a Mesh,
    geometry: &'a IntrinsicGeometry,
    options: &'a Options,
    /// The mesh area.
    area: f64,
    /// The mean cell size `sqrt(area / sites)`.
    cell_size: f64,
    /// Whether the run is in its first phase, on coarse diagrams ([`Options::coarse_chord`]).
    coarse: std::sync::atomic::AtomicBool,
}

impl<'a> Context<'a> {
    /// How `site` may move ([`Options::boundary`]; free without it).
    fn motion(&self, site: &SurfacePoint) -> Motion {
        match &self.options.boundary {
            Some(b) => b.motion(self.mesh, site),
            None => Motion::Free,
        }
    }

    /// `v` restricted to what `motion` allows: itself, or zero.
    fn project(motion: &Motion, v: [f64; 2]) -> [f64; 2] {
        match motion {
            Motion::Free => v,
            Motion::Fixed => [0.0, 0.0],
        }
    }

    /// The cells' gradients at `sites`, restricted to what each site may do.
    fn gradients(&self, ev: &Evaluation, sites: &[SurfacePoint]) -> Vec<[f64; 2]> {
        ev.cells
            .iter()
            .zip(sites)
            .map(|(c, s)| Self::project(&self.motion(s), c.gradient()))
            .collect()
    }

    /// Moves `site` by tangent vector `v` as its motion allows: the exponential map for a
    /// free site (in a boundary-conforming run only half way to the boundary when the
    /// geodesic meets it), not at all for a fixed one.
    fn step(&self, site: &SurfacePoint, v: [f64; 2]) -> Step {
        match (&self.options.boundary, self.motion(site)) {
            (None, _) => Step::Trace(exp_map(self.mesh, self.geometry, site, v)),
            (Some(_), Motion::Fixed) => Step::Stay(*site),
            (Some(_), Motion::Free) => {
                let t = exp_map(self.mesh, self.geometry, site, v);
                if !t.hit_boundary {
                    return Step::Trace(t);
                }
                // Stopped by the boundary: half way there instead, so the site stays
                // inside (on the boundary it would split a boundary site's cell).
                let len = v[0].hypot(v[1]);
                let f = if len > 0.0 { 0.5 * t.length / len } else { 0.0 };
                Step::Trace(exp_map(
                    self.mesh,
                    self.geometry,
                    site,
                    [f * v[0], f * v[1]],
                ))
            }
        }
    }

    /// Why the run must stop before its next iteration ([`Options::interruption`]).
    fn interrupted(&self) -> Option<StopReason> {
        self.options.interruption(self.started)
    }

    /// Whether the run is in its coarse first phase.
    fn is_coarse(&self) -> bool {
        self.coarse.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// One evaluation (propagation, diagram, integrals) at `sites`, on the coarse
    /// diagrams in the first phase.
    fn evaluate(
        &self,
        solver: &mut GeodesicSolver<'_>,
        sites: &[SurfacePoint],
    ) -> Result<Evaluation, Error> {
        self.evaluate_until(solver, sites, None, None)
    }

    /// [`Context::evaluate`] given up at `deadline` (`None`: the diagram options' own) or
    /// once `interrupt` is triggered.
    fn evaluate_until(
        &self,
        solver: &mut GeodesicSolver<'_>,
        sites: &[SurfacePoint],
        deadline: Option<std::time::Instant>,
        interrupt: Option<&ich::Interrupt>,
    ) -> Result<Evaluation, Error> {
        let chord_tolerance = match self.options.coarse_chord {
            Some(c) if self.is_coarse() => c,
            _ => self.options.diagram.chord_tolerance,
        };
        let diagram = gvd::Options {
            chord_tolerance,
            deadline: deadline.or(self.options.diagram.deadline),
            interrupt: interrupt
                .cloned()
                .or(self.options.diagram.interrupt.clone()),
            ..self.options.diagram.clone()
        };
        evaluate(
            self.mesh,
            self.geometry,
            solver,
            sites,
            self.options.density.as_deref(),
            &diagram,
        )
    }

    /// [`Context::evaluate`] for a step of a method, bounded by the time budget, the
    /// cancel token and the memory limit: `Err(reason)` inside when one of them stopped it
    /// (the step is dropped, and the run ends with the sites so far). The first
    /// evaluation and the exact one after the coarse phase are never cut: the run's
    /// result needs them.
    fn step_evaluate(
        &self,
        solver: &mut GeodesicSolver<'_>,
        sites: &[SurfacePoint],
    ) -> Result<Result<Evaluation, StopReason>, Error> {
        let deadline = self
            .options
            .time_budget
            .and_then(|b| self.started.checked_add(b));
        let watch = self.options.cancel.is_some() || self.options.max_resident.is_some();
        let (result, seen) = if watch {
            let interrupt = ich::Interrupt::new();
            self.options.watched(&interrupt, || {
                self.evaluate_until(solver, sites, deadline, Some(&interrupt))
            })
        } else {
            (self.evaluate_until(solver, sites, deadline, None), None)
        };
        match result {
            Ok(ev) => Ok(Ok(ev)),
            Err(e) if e.is_interrupted() => Ok(Err(seen.unwrap_or(StopReason::Cancelled))),
            Err(e) if e.is_deadline() => Ok(Err(StopReason::TimeBudget)),
            Err(e) => Err(e),
        }
    }

    /// The scale-free record of an accepted iteration.
    fn record(
        &self,
        ev: &Evaluation,
        displacement: f64,
        evaluations: usize,
        time: StageTimes,
    ) -> Iteration {
        Iteration {
            energy: ev.energy / (self.area * self.area),
            grad_norm: ev.gradient_norm() / self.area.powf(1.5),
            displacement,
            evaluations,
            time_s: time,
            coarse: self.is_coarse(),
        }
    }
}

/// What a method changes as it runs: the solver, the current sites and their evaluation,
/// the evaluation count and the accepted iterations.
struct State<'s, 'a> {
    solver: &'s mut GeodesicSolver<'a>,
    sites: Vec<SurfacePoint>,
    ev: Evaluation,
    evaluations: usize,
    iterations: Vec<Iteration>,
    /// The gradient norm at the start of the run (L-BFGS's tolerance is relative to it).
    first_gradient: f64,
    /// Index in `iterations` of the first iteration of the current phase (the plateau test
    /// compares energies of one phase only).
    phase_start: usize,
    /// L-BFGS's stored pairs at a resumed start (taken by the method when it begins).
    pairs: Vec<Pair>,
    /// Where checkpoints go, if anywhere.
    saver: Option<Saver<'s>>,
}

impl State<'_, '_> {
    /// Sends a checkpoint when the accepted iterations so far are a multiple of the
    /// saver's period; `pairs` are L-BFGS's stored pairs (none for Lloyd).
    fn checkpoint(&mut self, ctx: &Context<'_>, pairs: &[Pair]) {
        let Some(saver) = self.saver.as_mut() else {
            return;
        };
        let done = self.iterations.len() - 1;
        if saver.every == 0 || !done.is_multiple_of(saver.every) {
            return;
        }
        (saver.save)(&Checkpoint {
            method: ctx.options.method,
            sites: self.sites.clone(),
            iterations: self.iterations.clone(),
            evaluations: self.evaluations,
            first_gradient: self.first_gradient,
            phase_start: self.phase_start,
            coarse: ctx.is_coarse(),
            pairs: pairs.to_vec(),
            fingerprint: saver.fingerprint,
        });
    }

    /// Whether the energy fell by less than `plateau` (relative) over the last
    /// [`PLATEAU_WINDOW`] accepted iterations; never before that many were made in the
    /// current phase.
    fn plateaued(&self, plateau: Option<f64>) -> bool {
        let (Some(eps), Some(i)) = (
            plateau,
            self.iterations
                .len()
                .checked_sub(PLATEAU_WINDOW + 1)
                .filter(|&i| i >= self.phase_start),
        ) else {
            return false;
        };
        let (before, now) = (
            self.iterations[i].energy,
            self.iterations[self.iterations.len() - 1].energy,
        );
        before > 0.0 && (before - now) < eps * before
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Waits (at most 10 s) until `interrupt` is triggered; whether it was.
    fn wait_for(interrupt: &ich::Interrupt) -> bool {
        let t0 = std::time::Instant::now();
        while !interrupt.is_triggered() && t0.elapsed().as_secs() < 10 {
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        interrupt.is_triggered()
    }

    #[test]
    fn the_watchdog_triggers_the_interrupt_on_a_cancel_or_a_passed_memory_limit_only() {
        // Cancelled during the work: the watchdog sees it within its period.
        let cancel = Cancel::new();
        let options = Options {
            cancel: Some(cancel.clone()),
            ..Options::default()
        };
        let interrupt = ich::Interrupt::new();
        let (seen_trigger, stop) = options.watched(&interrupt, || {
            std::thread::sleep(3 * WATCH_PERIOD);
            cancel.cancel();
            wait_for(&interrupt)
        });
        assert!(seen_trigger);
        assert_eq!(stop, Some(StopReason::Cancelled));

        // A memory limit the process is already above (Linux, where it can be read).
        if crate::memory::resident_bytes().is_some() {
            let options = Options {
                max_resident: Some(1),
                ..Options::default()
            };
            let interrupt = ich::Interrupt::new();
            let (seen_trigger, stop) = options.watched(&interrupt, || wait_for(&interrupt));
            assert!(seen_trigger);
            assert_eq!(stop, Some(StopReason::MemoryLimit));
        }

        // Neither: the work runs to its end untouched, and the watchdog ends with it.
        let options = Options {
            cancel: Some(Cancel::new()),
            max_resident: Some(u64::MAX),
            ..Options::default()
        };
        let interrupt = ich::Interrupt::new();
        let (value, stop) = options.watched(&interrupt, || {
            std::thread::sleep(3 * WATCH_PERIOD);
            42
        });
        assert_eq!((value, stop), (42, None));
        assert!(!interrupt.is_triggered());
    }
}
