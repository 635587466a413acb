//! Convergence plots of `icvt remesh --plot` (SVG, drawn with `plotters`): the energy
//! relative to the start and the gradient norm (log scale) against diagram evaluations,
//! one line per optimiser, so that Lloyd and L-BFGS compare at equal cost (the paper's
//! Fig. 7), and the dual triangulation's quality per iteration — Q_avg and the mean
//! smallest angle over 60° (the paper's Fig. 10).

use anyhow::{Context, anyhow, ensure};
use cvt_opt::Iteration;
use plotters::prelude::*;
use std::path::Path;

/// Colours of the runs, in order (Tableau blue and orange, then green and red).
const RUN_COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
];

/// Checks that a plot path ends in `.svg`.
///
/// # Errors
/// When it does not (PNG plots are not offered: text in bitmaps would need system fonts).
pub fn check_svg(path: &Path) -> anyhow::Result<()> {
    let ok = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    ensure!(
        ok,
        "--plot {}: plots are written as SVG (the name must end in .svg)",
        path.display()
    );
    Ok(())
}

/// The plot as SVG text: charts sharing the x axis (diagram evaluations so far): the
/// energy divided by the first run's initial energy, the gradient norm on a log scale, and
/// (when given) the quality per iteration.
/// One point of a run's quality curve: diagram evaluations so far, Q_avg, and the mean
/// smallest angle in degrees.
pub type QualityPoint = [f64; 3];

/// The plot as SVG text (see [`write_plot`]); `quality` holds one curve per run (it may be
/// empty, then the quality chart is left out).
///
/// # Errors
/// When a run has no iteration or drawing fails.
pub fn plot_svg(
    runs: &[(&str, &[Iteration])],
    quality: &[&[QualityPoint]],
    title: &str,
) -> anyhow::Result<String> {
    let first = runs
        .first()
        .and_then(|r| r.1.first())
        .context("nothing to plot")?;
    let e0 = if first.energy > 0.0 && first.energy.is_finite() {
        first.energy
    } else {
        1.0
    };
    let finite = |v: f64| v.is_finite();
    let xmax = runs
        .iter()
        .flat_map(|r| r.1.iter().map(|i| i.evaluations))
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let energies: Vec<f64> = runs
        .iter()
        .flat_map(|r| r.1.iter().map(|i| i.energy / e0))
        .filter(|&v| finite(v))
        .collect();
    let (mut elo, mut ehi) = energies
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if !(ehi > elo) {
        (elo, ehi) = (elo - 0.05, elo + 0.05);
    }
    let pad = (ehi - elo) * 0.05;
    let (elo, ehi) = (elo - pad, ehi + pad);
    let grads: Vec<f64> = runs
        .iter()
        .flat_map(|r| r.1.iter().map(|i| i.grad_norm))
        .filter(|&v| finite(v) && v > 0.0)
        .collect();
    let (mut glo, mut ghi) = grads
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if !(ghi > glo) {
        (glo, ghi) = if glo.is_finite() {
            (glo / 2.0, glo * 2.0)
        } else {
            (1e-3, 1.0)
        };
    }
    let (glo, ghi) = (glo / 1.5, ghi * 1.5);

    let err = |e: &dyn std::fmt::Display| anyhow!("drawing the plot: {e}");
    let mut svg = String::new();
    {
        let with_quality = quality.iter().any(|q| !q.is_empty());
        let height = if with_quality { 940 } else { 640 };
        let root = SVGBackend::with_string(&mut svg, (800, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root
            .titled(title, ("sans-serif", 20))
            .map_err(|e| err(&e))?;
        let (top, rest) = root.split_vertically(300);
        let (bottom, third) = rest.split_vertically(300);

        let mut chart = ChartBuilder::on(&top)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..xmax, elo..ehi)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("diagram evaluations")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_desc("energy / initial energy")
            .draw()
            .map_err(|e| err(&e))?;
        for (k, (name, its)) in runs.iter().enumerate() {
            let color = RUN_COLORS[k % RUN_COLORS.len()];
            let pts: Vec<(f64, f64)> = its
                .iter()
                .map(|i| (i.evaluations as f64, i.energy / e0))
                .filter(|p| finite(p.1))
                .collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                .map_err(|e| err(&e))?
                .label(*name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 2, color.filled())))
                .map_err(|e| err(&e))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;

        let mut chart = ChartBuilder::on(&bottom)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..xmax, (glo..ghi).log_scale())
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("diagram evaluations")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_desc("gradient norm (log)")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(|e| err(&e))?;
        for (k, (name, its)) in runs.iter().enumerate() {
            let color = RUN_COLORS[k % RUN_COLORS.len()];
            let pts: Vec<(f64, f64)> = its
                .iter()
                .map(|i| (i.evaluations as f64, i.grad_norm))
                .filter(|p| finite(p.1) && p.1 > 0.0)
                .collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                .map_err(|e| err(&e))?
                .label(*name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 2, color.filled())))
                .map_err(|e| err(&e))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
        if with_quality {
            let mut chart = ChartBuilder::on(&third)
                .margin(12)
                .x_label_area_size(36)
                .y_label_area_size(64)
                .build_cartesian_2d(0.0..xmax, 0.5..1.0)
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc("diagram evaluations")
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_desc("Q_avg (solid), mean min angle / 60° (thin)")
                .draw()
                .map_err(|e| err(&e))?;
            for (k, ((name, _), q)) in runs.iter().zip(quality).enumerate() {
                let color = RUN_COLORS[k % RUN_COLORS.len()];
                let qa: Vec<(f64, f64)> = q.iter().map(|p| (p[0], p[1].clamp(0.5, 1.0))).collect();
                let an: Vec<(f64, f64)> = q
                    .iter()
                    .map(|p| (p[0], (p[2] / 60.0).clamp(0.5, 1.0)))
                    .collect();
                chart
                    .draw_series(LineSeries::new(qa, color.stroke_width(2)))
                    .map_err(|e| err(&e))?
                    .label(format!("{name} Q_avg"))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
                chart
                    .draw_series(LineSeries::new(an, color.stroke_width(1)))
                    .map_err(|e| err(&e))?
                    .label(format!("{name} min angle / 60°"))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(1))
                    });
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// Writes the plot of [`plot_svg`] atomically.
///
/// # Errors
/// See [`plot_svg`]; or when the file cannot be written (it is then untouched).
pub fn write_plot(
    path: &Path,
    runs: &[(&str, &[Iteration])],
    quality: &[&[QualityPoint]],
    title: &str,
) -> anyhow::Result<()> {
    let svg = plot_svg(runs, quality, title)?;
    halfedge::io::write_atomic(path, |w| w.write_all(svg.as_bytes()))
        .with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn it(energy: f64, grad_norm: f64, evaluations: usize) -> Iteration {
        Iteration {
            energy,
            grad_norm,
            displacement: 0.0,
            evaluations,
            time_s: [0.0; 3],
        }
    }

    #[test]
    fn two_runs_make_one_svg_with_both_legends() {
        let a = [it(2.0, 1.0, 1), it(1.5, 0.1, 2), it(1.4, 0.01, 3)];
        let b = [it(2.0, 1.0, 1), it(1.41, 0.001, 4)];
        let qa = [[1.0, 0.8, 45.0], [2.0, 0.9, 50.0]];
        let qb = [[1.0, 0.8, 45.0], [3.0, 0.92, 52.0]];
        let svg = plot_svg(&[("lloyd", &a), ("lbfgs", &b)], &[&qa, &qb], "t").unwrap();
        assert!(svg.contains("Q_avg"), "the quality chart is drawn");
        assert!(svg.starts_with("<svg"), "{}", &svg[..50]);
        assert!(svg.contains("lloyd") && svg.contains("lbfgs"));
        assert!(svg.contains("diagram evaluations"));
        assert!(svg.matches("<polyline").count() >= 4);
    }

    #[test]
    fn degenerate_runs_still_plot() {
        let a = [it(0.0, 0.0, 0)];
        assert!(plot_svg(&[("lloyd", &a)], &[], "t").is_ok());
        assert!(plot_svg(&[], &[], "t").is_err());
    }
}
