//! The paper's route through L-BFGS-B (the `lbfgsb` crate, feature `lbfgsb`): base points
//! fixed, tangent offsets optimised, sites = exp(offsets) inside each evaluation, gradients
//! carried back to the base by parallel transport, and a restart from the current sites
//! whenever an offset grows past half a cell.

use super::{Context, Iteration, State, StopReason};
use crate::Error;
use crate::energy::Evaluation;
use expmap::{Trace, exp_map};
use halfedge::SurfacePoint;

/// Runs L-BFGS-B rounds from `state` until the gradient norm falls below the tolerance of
/// its first value, a round brings no improvement, or the iteration cap is reached.
pub(super) fn run<'a>(
    ctx: &Context<'a>,
    state: &mut State<'_, '_>,
    progress: &mut impl FnMut(&Iteration, &[SurfacePoint], &Evaluation),
) -> Result<StopReason, Error> {
    let (mesh, geometry, options) = (ctx.mesh, ctx.geometry, ctx.options);
    let area = ctx.area;
    let tol = options.tolerance.unwrap_or(1e-4);
    let g0 = state.ev.gradient_norm();
    let h = ctx.cell_size;
    // Dimensionless variables (offsets in cell sizes) and energy.
    let scale_f = 1.0 / (area * h * h);
    let mut rounds = 0;
    let mut stop = StopReason::IterationCap;
    while state.iterations.len() <= options.max_iterations && rounds < 10_000 {
        rounds += 1;
        if !(g0 > 0.0) || state.ev.gradient_norm() <= tol * g0 {
            stop = StopReason::Tolerance;
            break;
        }
        let base = state.sites.clone();
        let mut best: Option<(Vec<SurfacePoint>, Evaluation)> = None;
        let mut finished = false;
        let mut first = true;
        let mut failure: Option<Error> = None;
        {
            let current = &state.ev;
            let solver = &mut *state.solver;
            let evaluations = &mut state.evaluations;
            let iterations = &mut state.iterations;
            let eval_fn = |z: &[f64], gz: &mut [f64]| -> anyhow::Result<f64> {
                let at_base = first && z.iter().all(|&x| x == 0.0);
                first = false;
                let traces: Vec<Trace> = base
                    .iter()
                    .enumerate()
                    .map(|(i, b)| exp_map(mesh, geometry, b, [z[2 * i] * h, z[2 * i + 1] * h]))
                    .collect();
                let owned = if at_base {
                    None
                } else {
                    let trial: Vec<SurfacePoint> = traces.iter().map(|t| t.end).collect();
                    match ctx.evaluate(solver, &trial) {
                        Ok(e) => Some(e),
                        Err(e) => {
                            failure = Some(e);
                            anyhow::bail!("evaluation failed");
                        }
                    }
                };
                if owned.is_some() {
                    *evaluations += 1;
                }
                let e2 = owned.as_ref().unwrap_or(current);
                for (i, (c, t)) in e2.cells.iter().zip(&traces).enumerate() {
                    // The gradient at the moved site, carried back to the base frame.
                    let back = t.transport_back(c.gradient());
                    gz[2 * i] = back[0] * h * scale_f;
                    gz[2 * i + 1] = back[1] * h * scale_f;
                }
                let f = e2.energy * scale_f;
                let improved = owned.is_some()
                    && e2.energy < current.energy
                    && best.as_ref().is_none_or(|(_, b)| e2.energy < b.energy);
                if improved {
                    let moved =
                        traces.iter().map(|t| t.length).sum::<f64>() / base.len() as f64 / h;
                    let it = ctx.record(e2, moved, *evaluations, e2.time);
                    let trial: Vec<SurfacePoint> = traces.iter().map(|t| t.end).collect();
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
            let problem = lbfgsb::LbfgsbProblem::build(vec![0.0; 2 * base.len()], eval_fn);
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
                state.sites = s2;
                state.ev = e2;
                if finished {
                    stop = StopReason::Tolerance;
                    break;
                }
            }
            // No improvement from this base: L-BFGS-B stopped on its own tests.
            None => {
                stop = StopReason::LineSearchStall;
                break;
            }
        }
    }
    Ok(stop)
}
