//! Riemannian L-BFGS on the CVT energy (paper Algorithm 3): the two-loop recursion on the
//! stacked tangent gradients, steps by the exponential map, stored pairs carried by
//! parallel transport, Armijo backtracking along the retraction.

use super::{Context, Iteration, Pair, State, Step, StopReason};
use crate::Error;
use crate::StageTimes;
use crate::energy::Evaluation;
use halfedge::SurfacePoint;
use std::collections::VecDeque;

/// Runs Riemannian L-BFGS from `state` until the gradient norm falls below the tolerance
/// of its first value, the line search fails from a fresh memory, or the iteration cap is
/// reached.
pub(super) fn run<'a>(
    ctx: &Context<'a>,
    state: &mut State<'_, '_>,
    progress: &mut impl FnMut(&Iteration, &[SurfacePoint], &Evaluation),
) -> Result<StopReason, Error> {
    let options = ctx.options;
    let cell_size = ctx.cell_size;
    let tol = options.tolerance.unwrap_or(1e-4);
    let g0 = state.first_gradient;
    let mut g: Vec<[f64; 2]> = ctx.gradients(&state.ev, &state.sites);
    // Empty at a run's start; a resumed run's pairs otherwise.
    let mut hist: VecDeque<Pair> = std::mem::take(&mut state.pairs).into();
    // `iterations` holds the start: accepted iterations are one fewer.
    while state.iterations.len() <= options.max_iterations {
        if !(g0 > 0.0) || norm2(&g) <= tol * g0 {
            return Ok(StopReason::Tolerance);
        }
        if let Some(stop) = ctx.interrupted() {
            return Ok(stop);
        }
        let ev = &state.ev;
        // Initial inverse Hessian: the CVT Hessian is close to 2·m_i per site, which
        // makes the first step exactly Lloyd's.
        let mean_mass = ev.cells.iter().map(|c| c.mass).sum::<f64>() / ev.cells.len() as f64;
        let h0: Vec<f64> = ev
            .cells
            .iter()
            .map(|c| 1.0 / (2.0 * if c.mass > 0.0 { c.mass } else { mean_mass }))
            .collect();
        let mut d = two_loop(&g, &hist, &h0);
        if options.boundary.is_some() {
            for (u, s) in d.iter_mut().zip(&state.sites) {
                *u = Context::project(&ctx.motion(s), *u);
            }
        }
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
        let mut time = StageTimes::default();
        for _ in 0..20 {
            let traces: Vec<Step> = state
                .sites
                .iter()
                .zip(&d)
                .map(|(s, u)| ctx.step(s, [alpha * u[0], alpha * u[1]]))
                .collect();
            let trial: Vec<SurfacePoint> = traces.iter().map(Step::end).collect();
            let ev2 = match ctx.step_evaluate(state.solver, &trial)? {
                Ok(ev) => ev,
                Err(stop) => return Ok(stop),
            };
            state.evaluations += 1;
            time += ev2.time;
            if ev2.energy <= state.ev.energy + 1e-4 * alpha * slope {
                accepted = Some((traces, trial, ev2));
                break;
            }
            alpha *= 0.5;
        }
        let Some((traces, trial, ev2)) = accepted else {
            if hist.is_empty() {
                return Ok(StopReason::LineSearchStall);
            }
            hist.clear();
            continue;
        };
        let g2: Vec<[f64; 2]> = ctx.gradients(&ev2, &trial);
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
            traces.iter().map(Step::length).sum::<f64>() / state.sites.len() as f64 / cell_size;
        state.sites = trial;
        state.ev = ev2;
        g = g2;
        let it = ctx.record(&state.ev, moved, state.evaluations, time);
        progress(&it, &state.sites, &state.ev);
        state.iterations.push(it);
        state.checkpoint(ctx, hist.make_contiguous());
        if state.plateaued(ctx.options.plateau) {
            return Ok(StopReason::EnergyPlateau);
        }
    }
    Ok(StopReason::IterationCap)
}

/// The Euclidean norm of stacked tangent vectors.
pub(super) fn norm2(v: &[[f64; 2]]) -> f64 {
    v.iter()
        .map(|u| u[0] * u[0] + u[1] * u[1])
        .sum::<f64>()
        .sqrt()
}

/// The dot product of stacked tangent vectors.
fn dot(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(u, v)| u[0] * v[0] + u[1] * v[1])
        .sum()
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
