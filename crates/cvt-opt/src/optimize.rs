//! Lloyd iteration and Riemannian L-BFGS on the intrinsic CVT energy.

use crate::Error;
use crate::energy::{Evaluation, evaluate};
use expmap::{Trace, exp_map};
use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint};
use ich::GeodesicSolver;
use rayon::prelude::*;
use std::collections::VecDeque;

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
    /// Per-vertex density (linear on faces); `None` for uniform.
    pub density: Option<Vec<f64>>,
    /// L-BFGS memory (stored pairs).
    pub memory: usize,
    /// Diagram extraction settings.
    pub diagram: gvd::Options,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            method: Method::Lloyd,
            center: Center::Area,
            max_iterations: 100,
            tolerance: None,
            density: None,
            memory: 7,
            diagram: gvd::Options::default(),
        }
    }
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
    /// Seconds of propagation, diagram and integrals spent in this iteration.
    pub time_s: [f64; 3],
}

/// Result of [`optimize`].
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Final sites.
    pub sites: Vec<SurfacePoint>,
    /// Per iteration, starting with the initial sites.
    pub iterations: Vec<Iteration>,
    /// Whether the stopping test was met before the cap.
    pub converged: bool,
    /// Total energy evaluations (each one a propagation and a diagram).
    pub diagram_evaluations: usize,
    /// The evaluation at the final sites (field, diagram, cell integrals).
    pub last: Evaluation,
}

/// One stored L-BFGS pair: step `s`, gradient change `y` (per-site tangent vectors) and
/// `1 / (s · y)`.
type Pair = (Vec<[f64; 2]>, Vec<[f64; 2]>, f64);

fn norm2(v: &[[f64; 2]]) -> f64 {
    v.iter()
        .map(|u| u[0] * u[0] + u[1] * u[1])
        .sum::<f64>()
        .sqrt()
}

fn dot(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(u, v)| u[0] * v[0] + u[1] * v[1])
        .sum()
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
    mut progress: impl FnMut(&Iteration, &[SurfacePoint], &Evaluation),
) -> Result<Outcome, Error> {
    if start.is_empty() {
        return Err(Error::NoSites);
    }
    if let Some(d) = &options.density {
        if d.len() != mesh.n_vertices() {
            return Err(Error::Density(format!(
                "{} values for {} vertices",
                d.len(),
                mesh.n_vertices()
            )));
        }
        if let Some(i) = d.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(Error::Density(format!(
                "value {} at vertex {i} (must be finite and >= 0)",
                d[i]
            )));
        }
        if !d.iter().any(|&x| x > 0.0) {
            return Err(Error::Density("every value is 0".into()));
        }
    }
    if let Some(t) = options.tolerance
        && !(t >= 0.0 && t.is_finite())
    {
        return Err(Error::InvalidOption(format!("tolerance {t}")));
    }
    let area = geometry.total_area();
    let cell_size = (area / start.len() as f64).sqrt();
    let mut solver = GeodesicSolver::new(mesh, geometry);
    let density = options.density.as_deref();
    let eval = |solver: &mut GeodesicSolver<'_>, sites: &[SurfacePoint]| {
        evaluate(mesh, geometry, solver, sites, density, &options.diagram)
    };
    let record =
        |ev: &Evaluation, displacement: f64, evaluations: usize, time: [f64; 3]| Iteration {
            energy: ev.energy / (area * area),
            grad_norm: ev.gradient_norm() / area.powf(1.5),
            displacement,
            evaluations,
            time_s: time,
        };
    let mut sites = start.to_vec();
    let mut ev = eval(&mut solver, &sites)?;
    let mut evaluations = 1;
    let mut iterations = vec![record(&ev, 0.0, evaluations, ev.time)];
    progress(&iterations[0], &sites, &ev);
    let mut converged = false;
    match options.method {
        Method::Lloyd => {
            let tol = options.tolerance.unwrap_or(1e-4);
            for _ in 0..options.max_iterations {
                let centers: Vec<[f64; 2]> = ev.cells.iter().map(|c| c.center()).collect();
                let mean = centers.iter().map(|c| c[0].hypot(c[1])).sum::<f64>()
                    / sites.len() as f64
                    / cell_size;
                if mean < tol {
                    converged = true;
                    break;
                }
                sites = match options.center {
                    Center::Area => sites
                        .iter()
                        .zip(&centers)
                        .map(|(s, c)| exp_map(mesh, geometry, s, *c).end)
                        .collect(),
                    Center::Polygon => (0..sites.len())
                        .into_par_iter()
                        .map(|i| {
                            polygon_center(mesh, geometry, &ev, &sites[i], i).unwrap_or_else(|| {
                                exp_map(mesh, geometry, &sites[i], centers[i]).end
                            })
                        })
                        .collect(),
                };
                ev = eval(&mut solver, &sites)?;
                evaluations += 1;
                let it = record(&ev, mean, evaluations, ev.time);
                progress(&it, &sites, &ev);
                iterations.push(it);
            }
        }
        Method::Lbfgs => {
            let tol = options.tolerance.unwrap_or(1e-4);
            let g0 = ev.gradient_norm();
            let mut g: Vec<[f64; 2]> = ev.cells.iter().map(|c| c.gradient()).collect();
            let mut hist: VecDeque<Pair> = VecDeque::new();
            for _ in 0..options.max_iterations {
                if !(g0 > 0.0) || norm2(&g) <= tol * g0 {
                    converged = true;
                    break;
                }
                // Initial inverse Hessian: the CVT Hessian is close to 2·m_i per site, which
                // makes the first step exactly Lloyd's.
                let mean_mass =
                    ev.cells.iter().map(|c| c.mass).sum::<f64>() / ev.cells.len() as f64;
                let h0: Vec<f64> = ev
                    .cells
                    .iter()
                    .map(|c| 1.0 / (2.0 * if c.mass > 0.0 { c.mass } else { mean_mass }))
                    .collect();
                let mut d = two_loop(&g, &hist, &h0);
                let mut slope = dot(&g, &d);
                if !(slope < 0.0) {
                    hist.clear();
                    d = two_loop(&g, &hist, &h0);
                    slope = dot(&g, &d);
                }
                // Steps longer than a cell are not trusted.
                let longest = d.iter().map(|u| u[0].hypot(u[1])).fold(0.0, f64::max);
                let mut alpha: f64 = if longest > cell_size {
                    cell_size / longest
                } else {
                    1.0
                };
                let mut accepted = None;
                let mut time = [0.0; 3];
                for _ in 0..20 {
                    let traces: Vec<Trace> = sites
                        .iter()
                        .zip(&d)
                        .map(|(s, u)| exp_map(mesh, geometry, s, [alpha * u[0], alpha * u[1]]))
                        .collect();
                    let trial: Vec<SurfacePoint> = traces.iter().map(|t| t.end).collect();
                    let ev2 = eval(&mut solver, &trial)?;
                    evaluations += 1;
                    for (t, dt) in time.iter_mut().zip(ev2.time) {
                        *t += dt;
                    }
                    if ev2.energy <= ev.energy + 1e-4 * alpha * slope {
                        accepted = Some((traces, trial, ev2));
                        break;
                    }
                    alpha *= 0.5;
                }
                let Some((traces, trial, ev2)) = accepted else {
                    if hist.is_empty() {
                        break;
                    }
                    hist.clear();
                    continue;
                };
                let g2: Vec<[f64; 2]> = ev2.cells.iter().map(|c| c.gradient()).collect();
                let transport = |v: &[[f64; 2]]| -> Vec<[f64; 2]> {
                    v.iter()
                        .zip(&traces)
                        .map(|(u, t)| t.transport(*u))
                        .collect()
                };
                let s: Vec<[f64; 2]> = transport(
                    &d.iter()
                        .map(|u| [alpha * u[0], alpha * u[1]])
                        .collect::<Vec<_>>(),
                );
                let gt = transport(&g);
                let y: Vec<[f64; 2]> = g2
                    .iter()
                    .zip(&gt)
                    .map(|(a, b)| [a[0] - b[0], a[1] - b[1]])
                    .collect();
                for pair in hist.iter_mut() {
                    pair.0 = transport(&pair.0);
                    pair.1 = transport(&pair.1);
                }
                let sy = dot(&s, &y);
                if sy > 1e-12 * norm2(&s) * norm2(&y) {
                    hist.push_back((s, y, 1.0 / sy));
                    if hist.len() > options.memory.max(1) {
                        hist.pop_front();
                    }
                }
                let moved =
                    traces.iter().map(|t| t.length).sum::<f64>() / sites.len() as f64 / cell_size;
                sites = trial;
                ev = ev2;
                g = g2;
                let it = record(&ev, moved, evaluations, time);
                progress(&it, &sites, &ev);
                iterations.push(it);
            }
        }
        Method::LbfgsB => {
            #[cfg(not(feature = "lbfgsb"))]
            {
                return Err(Error::InvalidOption(
                    "Method::LbfgsB needs cvt-opt built with the `lbfgsb` feature".into(),
                ));
            }
            #[cfg(feature = "lbfgsb")]
            {
                let tol = options.tolerance.unwrap_or(1e-4);
                let g0 = ev.gradient_norm();
                let h = cell_size;
                // Dimensionless variables (offsets in cell sizes) and energy.
                let scale_f = 1.0 / (area * h * h);
                let mut rounds = 0;
                while iterations.len() <= options.max_iterations && rounds < 10_000 {
                    rounds += 1;
                    if !(g0 > 0.0) || ev.gradient_norm() <= tol * g0 {
                        converged = true;
                        break;
                    }
                    let base = sites.clone();
                    let mut best: Option<(Vec<SurfacePoint>, Evaluation)> = None;
                    let mut finished = false;
                    let mut first = true;
                    let mut failure: Option<Error> = None;
                    {
                        let current = &ev;
                        let eval_fn = |z: &[f64], gz: &mut [f64]| -> anyhow::Result<f64> {
                            let at_base = first && z.iter().all(|&x| x == 0.0);
                            first = false;
                            let traces: Vec<Trace> = base
                                .iter()
                                .enumerate()
                                .map(|(i, b)| {
                                    exp_map(mesh, geometry, b, [z[2 * i] * h, z[2 * i + 1] * h])
                                })
                                .collect();
                            let owned = if at_base {
                                None
                            } else {
                                let trial: Vec<SurfacePoint> =
                                    traces.iter().map(|t| t.end).collect();
                                match eval(&mut solver, &trial) {
                                    Ok(e) => Some(e),
                                    Err(e) => {
                                        failure = Some(e);
                                        anyhow::bail!("evaluation failed");
                                    }
                                }
                            };
                            if owned.is_some() {
                                evaluations += 1;
                            }
                            let e2 = owned.as_ref().unwrap_or(current);
                            for (i, (c, t)) in e2.cells.iter().zip(&traces).enumerate() {
                                // The gradient at the moved site, carried back to the base
                                // frame.
                                let back = t.transport_back(c.gradient());
                                gz[2 * i] = back[0] * h * scale_f;
                                gz[2 * i + 1] = back[1] * h * scale_f;
                            }
                            let f = e2.energy * scale_f;
                            let improved = owned.is_some()
                                && e2.energy < current.energy
                                && best.as_ref().is_none_or(|(_, b)| e2.energy < b.energy);
                            if improved {
                                let moved = traces.iter().map(|t| t.length).sum::<f64>()
                                    / base.len() as f64
                                    / h;
                                let it = record(e2, moved, evaluations, e2.time);
                                let trial: Vec<SurfacePoint> =
                                    traces.iter().map(|t| t.end).collect();
                                progress(&it, &trial, e2);
                                iterations.push(it);
                                let gn = e2.gradient_norm();
                                if let Some(e) = owned {
                                    best = Some((trial, e));
                                }
                                if gn <= tol * g0 {
                                    finished = true;
                                    anyhow::bail!("converged");
                                }
                                if iterations.len() > options.max_iterations {
                                    anyhow::bail!("iteration cap");
                                }
                                let far = z
                                    .chunks_exact(2)
                                    .map(|u| u[0].hypot(u[1]))
                                    .fold(0.0, f64::max);
                                if far > 0.5 {
                                    anyhow::bail!("re-base");
                                }
                            }
                            Ok(f)
                        };
                        let problem =
                            lbfgsb::LbfgsbProblem::build(vec![0.0; 2 * base.len()], eval_fn);
                        let param = lbfgsb::LbfgsbParameter {
                            m: options.memory.max(1),
                            factr: 1e7,
                            pgtol: 0.0,
                            iprint: -1,
                        };
                        let mut state = lbfgsb::LbfgsbState::new(problem, param);
                        // Err is how the callback stops it (converged, cap, re-base).
                        let _ = state.minimize();
                    }
                    if let Some(e) = failure {
                        return Err(e);
                    }
                    match best {
                        Some((s2, e2)) => {
                            sites = s2;
                            ev = e2;
                            if finished {
                                converged = true;
                                break;
                            }
                        }
                        // No improvement from this base: L-BFGS-B stopped on its own tests.
                        None => break,
                    }
                }
            }
        }
    }
    Ok(Outcome {
        sites,
        iterations,
        converged,
        diagram_evaluations: evaluations,
        last: ev,
    })
}

/// The paper's polygon centre of cell `i`, or `None` where it does not apply.
fn polygon_center(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    ev: &Evaluation,
    site: &SurfacePoint,
    i: usize,
) -> Option<SurfacePoint> {
    let d = &ev.diagram;
    let cell = &d.cells[i];
    if cell.boundary.len() != 1 || cell.corners.len() < 3 {
        return None;
    }
    let on_mesh_boundary = cell.boundary[0].iter().any(|&p| {
        let q = &d.points[p as usize];
        match q.location(mesh) {
            halfedge::Location::Vertex(v) => mesh.is_boundary_vertex(v),
            halfedge::Location::Edge(h, _) => mesh.twin(h).is_none(),
            halfedge::Location::Face(..) => false,
        }
    });
    if on_mesh_boundary {
        return None;
    }
    let corners: Vec<SurfacePoint> = cell
        .corners
        .iter()
        .map(|&b| d.points[d.branch_points[b as usize].point as usize])
        .collect();
    let reach = corners
        .iter()
        .filter_map(|c| ev.field.log_from(mesh, geometry, c, i).map(|l| l.distance))
        .fold(0.0, f64::max);
    let weights = vec![1.0; corners.len()];
    let k = expmap::karcher_mean(
        mesh,
        geometry,
        &corners,
        &weights,
        site,
        &expmap::KarcherOptions::default(),
    )
    .ok()?;
    let log = expmap::LogMap::new(mesh, geometry, &k.point, 3.0 * reach).ok()?;
    let poly: Vec<[f64; 2]> = corners
        .iter()
        .map(|c| log.point(c))
        .collect::<Option<_>>()?;
    let c = expmap::polygon_centroid(&poly)?;
    Some(exp_map(mesh, geometry, &k.point, c).end)
}

/// L-BFGS two-loop recursion: `−H g` from the stored pairs `(s, y, 1/(s·y))`, oldest
/// first, with the per-site diagonal `h0` as the initial inverse Hessian.
fn two_loop(g: &[[f64; 2]], hist: &VecDeque<Pair>, h0: &[f64]) -> Vec<[f64; 2]> {
    let mut q: Vec<[f64; 2]> = g.to_vec();
    let mut alphas = Vec::with_capacity(hist.len());
    for (s, y, rho) in hist.iter().rev() {
        let a = rho * dot(s, &q);
        for (qi, yi) in q.iter_mut().zip(y) {
            qi[0] -= a * yi[0];
            qi[1] -= a * yi[1];
        }
        alphas.push(a);
    }
    let mut r: Vec<[f64; 2]> = q
        .iter()
        .zip(h0)
        .map(|(u, h)| [u[0] * h, u[1] * h])
        .collect();
    for ((s, y, rho), a) in hist.iter().zip(alphas.iter().rev()) {
        let b = rho * dot(y, &r);
        for (ri, si) in r.iter_mut().zip(s) {
            ri[0] += (a - b) * si[0];
            ri[1] += (a - b) * si[1];
        }
    }
    r.iter().map(|u| [-u[0], -u[1]]).collect()
}
