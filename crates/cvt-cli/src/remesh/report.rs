//! The JSON report (`--report`) and the summary on stderr of `icvt remesh`.

use super::*;

/// JSON of one run.
pub(super) fn run_json(out: &Outcome, method: &str, total_s: f64) -> Value {
    let its = &out.iterations;
    let mut sum = cvt_opt::StageTimes::default();
    for i in its {
        sum += i.time_s;
    }
    let n = its.len().max(1) as f64;
    json!({
        "method": method,
        "iterations": its.len().saturating_sub(1),
        "diagram_evaluations": out.diagram_evaluations,
        "converged": out.converged,
        "stop_reason": out.stop.name(),
        "energy": its.iter().map(|i| i.energy).collect::<Vec<_>>(),
        "grad_norm": its.iter().map(|i| i.grad_norm).collect::<Vec<_>>(),
        "evaluations": its.iter().map(|i| i.evaluations).collect::<Vec<_>>(),
        "coarse_iterations": its.iter().skip(1).filter(|i| i.coarse).count(),
        "time_s": {
            "total": total_s,
            "geodesic": sum.geodesic,
            "diagram": sum.diagram,
            "centers": sum.centers,
            "per_iteration_mean": sum.total() / n,
        },
    })
}

/// What the report and the summary say of the output triangulation (the dual of the last
/// diagram).
pub(super) struct OutputDual {
    pub(super) vertices: usize,
    pub(super) faces: usize,
    pub(super) genus: Option<i64>,
    pub(super) manifold: bool,
    pub(super) closed: bool,
    /// Number of validity problems.
    pub(super) problems: usize,
    /// The first problem as `{:?}` prints an `Option` of it.
    pub(super) first_problem: String,
    /// Whether the output is what `icvt remesh` promises (exit code 0).
    pub(super) triangulation: bool,
}

/// The name of a method in the report.
pub(super) fn method_name(m: &Method) -> &'static str {
    match m {
        Method::Lloyd => "lloyd",
        Method::Lbfgs => "lbfgs",
        Method::LbfgsB => "lbfgsb",
    }
}

/// The JSON report: the last run (see [`run_json`]), then the input, the options, the
/// output and, with more than one run, every run.
pub(super) fn report_json(
    args: &RemeshArgs,
    mesh: &Mesh,
    optimised: &Optimised,
    method: Method,
    quality: &cvt_opt::quality::Quality,
    output: &OutputDual,
    total: f64,
) -> anyhow::Result<Value> {
    let (_, out, run_s) = optimised.runs.last().context("no run")?;
    let diagram = &out.last.diagram;
    let topo = mesh.topology();
    let mut report = run_json(out, method_name(&method), total);
    if let Some(t) = report.get_mut("time_s").and_then(Value::as_object_mut) {
        // The last run's optimisation alone (no reading, validation or writing).
        t.insert("optimise".into(), json!(run_s));
    }
    let obj = report.as_object_mut().context("report")?;
    obj.insert(
        "input".into(),
        json!({
            "path": args.mesh.display().to_string(),
            "vertices": mesh.n_vertices(),
            "faces": mesh.n_faces(),
            "genus": topo.iter().map(|c| c.genus()).sum::<i64>(),
            "components": topo.len(),
        }),
    );
    obj.insert("sites".into(), json!(out.sites.len()));
    obj.insert("seed".into(), json!(args.seed));
    obj.insert("plateau".into(), json!(args.plateau));
    obj.insert("coarse_chord".into(), json!(args.coarse_chord));
    obj.insert("edge_length".into(), json!(args.edge_length));
    obj.insert("time_budget_s".into(), json!(args.time_budget));
    obj.insert("sites_added".into(), json!(optimised.added));
    let comps = mesh.components();
    if comps.count > 1 {
        // How many sites each component holds, in the order of its first face.
        let mut per = vec![0usize; comps.count];
        for s in &out.sites {
            per[comps.face_component[s.face.idx()] as usize] += 1;
        }
        obj.insert("sites_per_component".into(), json!(per));
    }
    obj.insert(
        "duplicates_merged".into(),
        json!(
            optimised
                .duplicates
                .iter()
                .map(|d| [d.index, d.same_as])
                .collect::<Vec<_>>()
        ),
    );
    obj.insert("quality".into(), serde_json::to_value(quality)?);
    obj.insert(
        "output".into(),
        json!({
            "path": args.out.display().to_string(),
            "vertices": output.vertices,
            "faces": output.faces,
            "genus": output.genus,
            "manifold": output.manifold,
            "closed": output.closed,
            "non_disk_cells": diagram.non_disk_cells(),
            "empty_cells": diagram.empty_cells(),
            "problems": output.problems,
        }),
    );
    if optimised.runs.len() > 1 {
        let all: serde_json::Map<String, Value> = optimised
            .runs
            .iter()
            .map(|(m, o, t)| (method_name(m).to_string(), run_json(o, method_name(m), *t)))
            .collect();
        obj.insert("runs".into(), Value::Object(all));
    }
    Ok(report)
}

/// The summary on stderr: the run, the output and its quality, then an error when the
/// output is empty and a warning when it is not a valid manifold.
pub(super) fn print_summary(
    out: &Outcome,
    output: &OutputDual,
    quality: &cvt_opt::quality::Quality,
    total: f64,
) {
    let diagram = &out.last.diagram;
    eprintln!(
        "{} sites, {} iterations ({} diagram evaluations, {}), energy {:.6e}; output {} \
         vertices, {} faces, genus {}, {}; Q_avg {:.3}, min angle {:.1}°; {:.2}s",
        out.sites.len(),
        out.iterations.len().saturating_sub(1),
        out.diagram_evaluations,
        out.stop.name(),
        out.iterations.last().map_or(f64::NAN, |i| i.energy),
        output.vertices,
        output.faces,
        output.genus.map_or("-".to_string(), |g| g.to_string()),
        if output.manifold {
            "manifold"
        } else {
            "NOT manifold"
        },
        quality.q_avg,
        quality.angle_min_deg,
        total
    );
    if output.faces == 0 {
        eprintln!(
            "error: the dual has no triangles ({} of {} cells empty): the output is empty \
             (exit code 3)",
            diagram.empty_cells().len(),
            out.sites.len()
        );
    }
    if output.problems != 0 {
        eprintln!(
            "warning: the dual is not a valid manifold: {} problem(s), e.g. {}; non-disk \
             cells {:?} (try more sites or --fix-topology)",
            output.problems,
            output.first_problem,
            diagram.non_disk_cells()
        );
    }
}
