//! Lloyd iteration: every site moves to its cell's centre of mass (paper Algorithm 1).

use super::{Center, Context, Iteration, State, StopReason, polygon};
use crate::Error;
use crate::energy::Evaluation;
use halfedge::SurfacePoint;
use rayon::prelude::*;

/// Runs Lloyd's iteration from `state` until the mean displacement falls below the
/// tolerance or the iteration cap is reached.
pub(super) fn run<'a>(
    ctx: &Context<'a>,
    state: &mut State<'_, '_>,
    progress: &mut impl FnMut(&Iteration, &[SurfacePoint], &Evaluation),
) -> Result<StopReason, Error> {
    let (mesh, geometry) = (ctx.mesh, ctx.geometry);
    let tol = ctx.options.tolerance.unwrap_or(1e-4);
    // `iterations` holds the start: accepted iterations are one fewer.
    while state.iterations.len() <= ctx.options.max_iterations {
        let ev = &state.ev;
        let mut centers: Vec<[f64; 2]> = ev.cells.iter().map(|c| c.center()).collect();
        if ctx.options.boundary.is_some() {
            for (c, s) in centers.iter_mut().zip(&state.sites) {
                *c = Context::project(&ctx.motion(s), *c);
            }
        }
        let mean = centers.iter().map(|c| c[0].hypot(c[1])).sum::<f64>()
            / state.sites.len() as f64
            / ctx.cell_size;
        if mean < tol {
            return Ok(StopReason::Tolerance);
        }
        if let Some(stop) = ctx.interrupted() {
            return Ok(stop);
        }
        let sites = &state.sites;
        let moved: Vec<SurfacePoint> = match ctx.options.center {
            Center::Area => sites
                .iter()
                .zip(&centers)
                .map(|(s, c)| ctx.step(s, *c).end())
                .collect(),
            Center::Polygon => (0..sites.len())
                .into_par_iter()
                .map(|i| {
                    if !matches!(ctx.motion(&sites[i]), crate::boundary::Motion::Free) {
                        return ctx.step(&sites[i], centers[i]).end();
                    }
                    polygon::center(mesh, geometry, ev, &sites[i], i)
                        .unwrap_or_else(|| ctx.step(&sites[i], centers[i]).end())
                })
                .collect(),
        };
        let ev = match ctx.step_evaluate(state.solver, &moved)? {
            Ok(ev) => ev,
            Err(stop) => return Ok(stop),
        };
        state.sites = moved;
        state.ev = ev;
        state.evaluations += 1;
        let it = ctx.record(&state.ev, mean, state.evaluations, state.ev.time);
        progress(&it, &state.sites, &state.ev);
        state.iterations.push(it);
        state.checkpoint(ctx, &[]);
        if state.plateaued(ctx.options.plateau) {
            return Ok(StopReason::EnergyPlateau);
        }
    }
    Ok(StopReason::IterationCap)
}
