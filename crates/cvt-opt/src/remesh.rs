//! The whole remesh as one library call ([`Remesher`]): optimise from given starting
//! sites with one or more methods, and repair the closed-ball property by adding sites
//! (Liu et al. 2015) until the dual is a valid manifold or the rounds run out — what
//! `icvt remesh` does between reading the mesh and writing the dual.

use crate::energy::Evaluation;
use crate::optimize::{Saver, optimize_from};
use crate::{Checkpoint, Error, Iteration, Method, Options, Outcome};
use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint};
use std::time::Instant;

/// Rounds of the closed-ball repair [`Remesher::fix_topology`] allows by default (each
/// adds a site to every offending cell and optimises again).
pub const DEFAULT_FIX_ROUNDS: usize = 8;

/// A configured remesh of one mesh; [`Remesher::run`] runs it from starting sites
/// ([`crate::init::starting_sites`] draws them).
///
/// ```
/// use cvt_opt::{Method, Options, Remesher, init::{Init, starting_sites}};
/// # let soup = halfedge::TriangleSoup::from_positions(
/// #     &[[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0],
/// #       [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]],
/// #     vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]],
/// # );
/// # let (mesh, geometry) = soup.to_mesh()?;
/// // `mesh`, `geometry`: a closed octahedron (halfedge::io::read_path reads files).
/// let start = starting_sites(&mesh, &geometry, 6, Init::Random, 1)?;
/// let options = Options { method: Method::Lbfgs, max_iterations: 20, ..Options::default() };
/// let remesh = Remesher::new(&mesh, &geometry).options(options).fix_topology(true).run(&start)?;
/// let dual = remesh.outcome().last.diagram.dual();
/// assert_eq!(dual.triangles.len(), 2 * remesh.outcome().sites.len() - 4); // closed, genus 0
/// assert!(dual.problems.is_empty());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct Remesher<'a> {
    mesh: &'a Mesh,
    geometry: &'a IntrinsicGeometry,
    options: Options,
    methods: Vec<Method>,
    fix_rounds: usize,
}

/// Where a run's checkpoints go: every so many accepted iterations, to this sink.
pub type CheckpointSink<'f> = (usize, &'f mut dyn FnMut(&Checkpoint));

/// One accepted iteration of a [`Remesher`] run, for progress reports and plots.
#[derive(Clone, Copy, Debug)]
pub struct Step<'s> {
    /// Repair round (0: the first optimisation).
    pub round: usize,
    /// Index of the method in [`Remesher::methods`].
    pub run: usize,
    /// The method of this run.
    pub method: Method,
    /// The iteration's record (iteration 0 is the run's start).
    pub iteration: &'s Iteration,
    /// The sites after it.
    pub sites: &'s [SurfacePoint],
    /// Their evaluation (field, diagram, cell integrals).
    pub evaluation: &'s Evaluation,
}

/// One optimisation of the last round.
#[derive(Clone, Debug)]
pub struct Run {
    /// Its method.
    pub method: Method,
    /// What it gave.
    pub outcome: Outcome,
    /// Its wall time in seconds (the observer's time included).
    pub seconds: f64,
}

/// Result of [`Remesher::run`].
#[derive(Clone, Debug)]
pub struct Remesh {
    /// The last round's runs, one per method, in [`Remesher::methods`] order; the last is
    /// the result.
    pub runs: Vec<Run>,
    /// Sites the closed-ball repair added over all rounds.
    pub sites_added: usize,
    /// Repair rounds made (0 when the first optimisation needed none).
    pub rounds: usize,
    /// Starting sites dropped because they stood at the same point as an earlier one
    /// ([`crate::init::merge_duplicates`]); indices into the starting sites given.
    pub duplicates: Vec<crate::init::Duplicate>,
}

impl Remesh {
    /// The result: the last method's outcome of the last round.
    pub fn outcome(&self) -> &Outcome {
        &self
            .runs
            .last()
            .expect("a remesh has at least one run")
            .outcome
    }
}

impl<'a> Remesher<'a> {
    /// A remesh of `mesh` with the default [`Options`] (Lloyd), no repair.
    pub fn new(mesh: &'a Mesh, geometry: &'a IntrinsicGeometry) -> Self {
        let options = Options::default();
        Remesher {
            mesh,
            geometry,
            methods: vec![options.method],
            options,
            fix_rounds: 0,
        }
    }

    /// The optimiser's settings; its method becomes the only method.
    pub fn options(mut self, options: Options) -> Self {
        self.methods = vec![options.method];
        self.options = options;
        self
    }

    /// Runs each of `methods` in turn from the same starting sites (the others for
    /// comparison: `icvt remesh --method both`); the last gives the result. An empty list
    /// keeps the current one.
    pub fn methods(mut self, methods: &[Method]) -> Self {
        if !methods.is_empty() {
            self.methods = methods.to_vec();
        }
        self
    }

    /// The methods that will run.
    pub fn method_list(&self) -> &[Method] {
        &self.methods
    }

    /// With `true`, repairs the closed-ball property for up to [`DEFAULT_FIX_ROUNDS`]
    /// rounds (no round starts once [`Options::time_budget`], counted for the whole
    /// remesh, has run out or [`Options::cancel`] was triggered): while a cell is not a disk or meets another along more than one arc (a
    /// problem of the dual), a site is added to every such cell at the centroid of its
    /// piece farthest from its site, and the methods run again from the sites so far.
    pub fn fix_topology(mut self, on: bool) -> Self {
        self.fix_rounds = if on { DEFAULT_FIX_ROUNDS } else { 0 };
        self
    }

    /// Runs the remesh from `start`; sites at the same point as an earlier one are merged
    /// first (listed in [`Remesh::duplicates`]).
    ///
    /// # Errors
    /// As [`crate::optimize()`].
    pub fn run(&self, start: &[SurfacePoint]) -> Result<Remesh, Error> {
        self.run_observed(start, |_| {})
    }

    /// [`Remesher::run`] with an observer called after every accepted iteration of every
    /// run of every round.
    ///
    /// # Errors
    /// As [`crate::optimize()`].
    pub fn run_observed(
        &self,
        start: &[SurfacePoint],
        observer: impl FnMut(&Step<'_>),
    ) -> Result<Remesh, Error> {
        self.run_inner(start, None, None, observer)
    }

    /// [`Remesher::run_observed`] that also hands a [`Checkpoint`] to `save`'s sink after
    /// every so many accepted iterations ([`Remesher::resume`] continues from one). Only a
    /// remesh of one method without the topology repair is checkpointed.
    ///
    /// # Errors
    /// [`Error::CheckpointMismatch`] for several methods or with the repair; then as
    /// [`crate::optimize()`].
    pub fn run_checkpointed(
        &self,
        start: &[SurfacePoint],
        save: CheckpointSink<'_>,
        observer: impl FnMut(&Step<'_>),
    ) -> Result<Remesh, Error> {
        self.check_checkpointable()?;
        self.run_inner(start, None, Some(save), observer)
    }

    /// Continues the run that took `checkpoint`, to the same result as if it had not
    /// stopped (the same sites, energies and output bit for bit; only the timings and
    /// [`Remesh::duplicates`], which the first run reported, differ), sending further
    /// checkpoints to `save`'s sink when given. The iteration cap and the
    /// time budget may differ from the first run's; everything else must be the same.
    ///
    /// # Errors
    /// [`Error::CheckpointMismatch`] when the checkpoint was taken on another mesh, with
    /// other settings or another method, or for several methods or with the repair; then
    /// as [`crate::optimize()`].
    pub fn resume(
        &self,
        checkpoint: &Checkpoint,
        save: Option<CheckpointSink<'_>>,
        observer: impl FnMut(&Step<'_>),
    ) -> Result<Remesh, Error> {
        self.check_checkpointable()?;
        if checkpoint.method != self.methods[0] {
            return Err(Error::CheckpointMismatch(format!(
                "it was taken by {:?}, this run is {:?}",
                checkpoint.method, self.methods[0]
            )));
        }
        let options = Options {
            method: self.methods[0],
            ..self.options.clone()
        };
        if Checkpoint::fingerprint(self.mesh, self.geometry, &options) != checkpoint.fingerprint {
            return Err(Error::CheckpointMismatch(
                "it was taken on another mesh or with other settings (method, centre, \
                 tolerance, plateau, coarse chord, memory, density, boundary)"
                    .to_string(),
            ));
        }
        self.run_inner(&checkpoint.sites, Some(checkpoint), save, observer)
    }

    /// Checkpoints cover one method without the repair.
    fn check_checkpointable(&self) -> Result<(), Error> {
        if self.methods.len() != 1 || self.fix_rounds != 0 {
            return Err(Error::CheckpointMismatch(
                "a remesh of several methods or with the topology repair is not checkpointed"
                    .to_string(),
            ));
        }
        Ok(())
    }

    /// The remesh from `start`, or from `resume` (one method, no repair), with checkpoints
    /// to `save` every so many iterations when given.
    fn run_inner(
        &self,
        start: &[SurfacePoint],
        resume: Option<&Checkpoint>,
        mut save: Option<CheckpointSink<'_>>,
        mut observer: impl FnMut(&Step<'_>),
    ) -> Result<Remesh, Error> {
        let started = Instant::now();
        // One solver for every run of every round: its per-mesh tables are built once.
        let mut solver = ich::GeodesicSolver::new(self.mesh, self.geometry);
        let (mut sites, duplicates) = if resume.is_some() {
            (start.to_vec(), Vec::new())
        } else {
            crate::init::merge_duplicates(self.mesh, start)
        };
        let mut sites_added = 0;
        let mut round = 0;
        loop {
            let mut runs = Vec::with_capacity(self.methods.len());
            for (run, &method) in self.methods.iter().enumerate() {
                let options = Options {
                    method,
                    // One budget for the whole remesh: each run gets what is left.
                    time_budget: self
                        .options
                        .time_budget
                        .map(|b| b.saturating_sub(started.elapsed())),
                    ..self.options.clone()
                };
                let saver = save.as_mut().map(|(every, f)| Saver {
                    every: *every,
                    save: &mut **f,
                    fingerprint: Checkpoint::fingerprint(self.mesh, self.geometry, &options),
                });
                let t = Instant::now();
                let outcome = optimize_from(
                    &mut solver,
                    self.mesh,
                    self.geometry,
                    &sites,
                    resume,
                    saver,
                    &options,
                    |iteration, now, evaluation| {
                        observer(&Step {
                            round,
                            run,
                            method,
                            iteration,
                            sites: now,
                            evaluation,
                        })
                    },
                )?;
                runs.push(Run {
                    method,
                    outcome,
                    seconds: t.elapsed().as_secs_f64(),
                });
            }
            let last = &runs[runs.len() - 1].outcome;
            let bad = closed_ball_offenders(&last.last.diagram);
            let interrupted = self.options.interruption(started).is_some();
            if round == self.fix_rounds || bad.is_empty() || interrupted {
                return Ok(Remesh {
                    runs,
                    sites_added,
                    rounds: round,
                    duplicates,
                });
            }
            let next = with_sites_in(self.mesh, self.geometry, last, &bad);
            sites_added += next.len() - last.sites.len();
            sites = next;
            round += 1;
        }
    }
}

/// The cells that break the closed-ball property, sorted: cells that are not disks, and
/// the cells of the dual's problems (two cells meeting along more than one arc, a site
/// whose triangles do not form one fan or that is in no triangle, a degenerate vertex).
pub fn closed_ball_offenders(diagram: &gvd::Diagram) -> Vec<u32> {
    let mut bad = diagram.non_disk_cells();
    for p in diagram.dual().problems {
        match p {
            gvd::DualProblem::NonManifoldEdge { sites, .. } => bad.extend(sites),
            gvd::DualProblem::NonManifoldVertex { site }
            | gvd::DualProblem::SiteNotInDual { site } => bad.push(site),
            gvd::DualProblem::DegenerateVertex { sites } => bad.extend(sites),
            _ => {}
        }
    }
    bad.sort_unstable();
    bad.dedup();
    bad
}

/// `outcome`'s sites and, for each cell of `cells`, a new site at the centroid of the
/// cell's piece farthest (by exact distance) from its site.
fn with_sites_in(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    outcome: &Outcome,
    cells: &[u32],
) -> Vec<SurfacePoint> {
    let d = &outcome.last.diagram;
    let mut next = outcome.sites.clone();
    for &c in cells {
        let far = d.cells[c as usize]
            .pieces
            .iter()
            .map(|&p| {
                let q = d.pieces[p as usize].centroid();
                let dist = outcome
                    .last
                    .field
                    .log_from(mesh, geometry, &q, c as usize)
                    .map_or(0.0, |l| l.distance);
                (q, dist)
            })
            .max_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((q, _)) = far {
            next.push(q);
        }
    }
    next
}
