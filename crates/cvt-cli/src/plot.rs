//! Convergence plots of `icvt remesh --plot` (SVG or PNG, drawn with `plotters`): the energy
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

/// What a plot file is written as, from its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlotFormat {
    /// Scalable vector graphics (text stays text).
    Svg,
    /// A bitmap, with the labels drawn from the embedded font.
    Png,
}

/// The format named by a plot path's extension (`.svg` or `.png`).
///
/// # Errors
/// For any other extension.
pub fn plot_format(path: &Path) -> anyhow::Result<PlotFormat> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("svg") => Ok(PlotFormat::Svg),
        Some("png") => Ok(PlotFormat::Png),
        _ => Err(anyhow!(
            "--plot {}: plots are written as SVG or PNG (the name must end in .svg or .png)",
            path.display()
        )),
    }
}

/// DejaVu Sans cut to the characters the plots use (see `assets/LICENSE-DejaVu.txt`):
/// bitmaps need glyphs, and a fresh machine is not sure to have system fonts.
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans-subset.ttf");

/// Registers the embedded font as plotters' `sans-serif` (once per process).
fn register_font() -> anyhow::Result<()> {
    static DONE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    ensure!(ok, "the embedded plot font could not be read");
    Ok(())
}

/// One point of a run's quality curve: diagram evaluations so far, Q_avg, and the mean
/// smallest angle in degrees.
pub type QualityPoint = [f64; 3];

/// Width of every plot, in pixels (SVG user units).
const WIDTH: u32 = 800;

/// Height of a plot: two charts, or three with the quality chart.
fn height(quality: &[&[QualityPoint]]) -> u32 {
    if quality.iter().any(|q| !q.is_empty()) {
        940
    } else {
        640
    }
}

/// A line (with dots) of one run on one chart, labelled for the legend.
struct Curve {
    label: String,
    color: RGBColor,
    width: u32,
    dots: bool,
    points: Vec<(f64, f64)>,
}

/// Draws one chart of the plot: axes with their descriptions, the curves, a legend.
fn chart<DB: DrawingBackend, Y>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    x_range: std::ops::Range<f64>,
    y_range: Y,
    y_desc: &str,
    y_format: Option<&dyn Fn(&f64) -> String>,
    curves: &[Curve],
    legend: SeriesLabelPosition,
) -> anyhow::Result<()>
where
    Y: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
    Y::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let err = |e: &dyn std::fmt::Display| anyhow!("drawing the plot: {e}");
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(x_range, y_range)
        .map_err(|e| err(&e))?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc("diagram evaluations")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_desc(y_desc);
    if let Some(f) = y_format {
        mesh.y_label_formatter(f);
    }
    mesh.draw().map_err(|e| err(&e))?;
    for c in curves {
        let style = c.color.stroke_width(c.width);
        chart
            .draw_series(LineSeries::new(c.points.iter().copied(), style))
            .map_err(|e| err(&e))?
            .label(c.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        if c.dots {
            let fill = c.color.filled();
            chart
                .draw_series(c.points.iter().map(|&p| Circle::new(p, 2, fill)))
                .map_err(|e| err(&e))?;
        }
    }
    chart
        .configure_series_labels()
        .position(legend)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    Ok(())
}

/// The range of the finite values of `v` (with `fallback` when there are none or they
/// are all equal).
fn span(v: impl Iterator<Item = f64>, fallback: impl Fn(f64) -> (f64, f64)) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if hi > lo { (lo, hi) } else { fallback(lo) }
}

/// Draws the whole plot on `root`: charts sharing the x axis (diagram evaluations so far):
/// the energy divided by the first run's initial energy, the gradient norm on a log
/// scale, and (when `quality` has a curve) the quality per iteration.
fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    runs: &[(&str, &[Iteration])],
    quality: &[&[QualityPoint]],
    title: &str,
) -> anyhow::Result<()> {
    let err = |e: &dyn std::fmt::Display| anyhow!("drawing the plot: {e}");
    let first = runs
        .first()
        .and_then(|r| r.1.first())
        .context("nothing to plot")?;
    let e0 = if first.energy > 0.0 && first.energy.is_finite() {
        first.energy
    } else {
        1.0
    };
    let xmax = runs
        .iter()
        .flat_map(|r| r.1.iter().map(|i| i.evaluations))
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let all = |f: &dyn Fn(&Iteration) -> f64| -> Vec<f64> {
        runs.iter().flat_map(|r| r.1.iter().map(f)).collect()
    };
    let (elo, ehi) = span(all(&|i| i.energy / e0).into_iter(), |lo| {
        (lo - 0.05, lo + 0.05)
    });
    let pad = (ehi - elo) * 0.05;
    let grads = all(&|i| i.grad_norm);
    let (glo, ghi) = span(grads.into_iter().filter(|&g| g > 0.0), |lo| {
        if lo.is_finite() {
            (lo / 2.0, lo * 2.0)
        } else {
            (1e-3, 1.0)
        }
    });
    let curves = |value: &dyn Fn(&Iteration) -> f64| -> Vec<Curve> {
        runs.iter()
            .enumerate()
            .map(|(k, (name, its))| Curve {
                label: name.to_string(),
                color: RUN_COLORS[k % RUN_COLORS.len()],
                width: 2,
                dots: true,
                points: its
                    .iter()
                    .map(|i| (i.evaluations as f64, value(i)))
                    .filter(|p| p.1.is_finite())
                    .collect(),
            })
            .collect()
    };

    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 20))
        .map_err(|e| err(&e))?;
    let (top, rest) = root.split_vertically(300);
    let (middle, bottom) = rest.split_vertically(300);
    chart(
        &top,
        0.0..xmax,
        elo - pad..ehi + pad,
        "energy / initial energy",
        None,
        &curves(&|i| i.energy / e0),
        SeriesLabelPosition::UpperRight,
    )?;
    let mut grad_curves = curves(&|i| i.grad_norm);
    for c in &mut grad_curves {
        c.points.retain(|p| p.1 > 0.0);
    }
    chart(
        &middle,
        0.0..xmax,
        (glo / 1.5..ghi * 1.5).log_scale(),
        "gradient norm (log)",
        Some(&|v| format!("{v:.0e}")),
        &grad_curves,
        SeriesLabelPosition::UpperRight,
    )?;
    if quality.iter().any(|q| !q.is_empty()) {
        let mut lines = Vec::new();
        for (k, ((name, _), q)) in runs.iter().zip(quality).enumerate() {
            let color = RUN_COLORS[k % RUN_COLORS.len()];
            let line = |label: String, width, f: &dyn Fn(&QualityPoint) -> f64| Curve {
                label,
                color,
                width,
                dots: false,
                points: q.iter().map(|p| (p[0], f(p).clamp(0.5, 1.0))).collect(),
            };
            lines.push(line(format!("{name} Q_avg"), 2, &|p| p[1]));
            lines.push(line(format!("{name} min angle / 60°"), 1, &|p| {
                p[2] / 60.0
            }));
        }
        chart(
            &bottom,
            0.0..xmax,
            0.5..1.0,
            "Q_avg (solid), mean min angle / 60° (thin)",
            None,
            &lines,
            SeriesLabelPosition::LowerRight,
        )?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// The plot as SVG text (see [`draw`]); `quality` holds one curve per run (it may be
/// empty, then the quality chart is left out).
///
/// # Errors
/// When a run has no iteration or drawing fails.
pub fn plot_svg(
    runs: &[(&str, &[Iteration])],
    quality: &[&[QualityPoint]],
    title: &str,
) -> anyhow::Result<String> {
    register_font()?;
    let mut svg = String::new();
    let root = SVGBackend::with_string(&mut svg, (WIDTH, height(quality))).into_drawing_area();
    draw(root, runs, quality, title)?;
    Ok(svg)
}

/// The plot as a bitmap (see [`draw`]), its labels drawn with the embedded font.
///
/// # Errors
/// As [`plot_svg`].
pub fn plot_png(
    runs: &[(&str, &[Iteration])],
    quality: &[&[QualityPoint]],
    title: &str,
) -> anyhow::Result<tiny_skia::Pixmap> {
    register_font()?;
    let (w, h) = (WIDTH, height(quality));
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        draw(root, runs, quality, title)?;
    }
    let mut pixmap = tiny_skia::Pixmap::new(w, h).context("allocating the plot")?;
    for (px, c) in pixmap
        .data_mut()
        .chunks_exact_mut(4)
        .zip(rgb.chunks_exact(3))
    {
        px.copy_from_slice(&[c[0], c[1], c[2], 255]);
    }
    Ok(pixmap)
}

/// Writes the plot atomically, as SVG or PNG after the path's extension.
///
/// # Errors
/// See [`plot_svg`] and [`plot_format`]; or when the file cannot be written (it is then
/// untouched).
pub fn write_plot(
    path: &Path,
    runs: &[(&str, &[Iteration])],
    quality: &[&[QualityPoint]],
    title: &str,
) -> anyhow::Result<()> {
    let bytes = match plot_format(path)? {
        PlotFormat::Svg => plot_svg(runs, quality, title)?.into_bytes(),
        PlotFormat::Png => plot_png(runs, quality, title)?
            .encode_png()
            .map_err(|e| anyhow!("encoding {}: {e}", path.display()))?,
    };
    halfedge::io::write_atomic(path, |w| w.write_all(&bytes))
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
            time_s: cvt_opt::StageTimes::default(),
            coarse: false,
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
    fn png_plot_draws_the_curves_and_the_labels() {
        let a = [it(2.0, 1.0, 1), it(1.5, 0.1, 2), it(1.4, 0.01, 3)];
        let png = plot_png(&[("lloyd", &a)], &[], "a title").unwrap();
        assert_eq!((png.width(), png.height()), (800, 640), "two charts");
        let px: Vec<&[u8]> = png.data().chunks_exact(4).collect();
        let blue = px.iter().filter(|p| p[..3] == [31, 119, 180]).count();
        assert!(blue > 100, "{blue} pixels of the run's colour");
        let white = px.iter().filter(|p| p[..3] == [255, 255, 255]).count();
        assert!(white > px.len() / 2, "a white background");
        // Glyphs: the title band is white except for the title's text.
        let title = px[..800 * 28].iter().filter(|p| p[0] < 110).count();
        assert!(title > 50, "{title} dark title pixels");
    }

    #[test]
    fn plot_format_follows_the_extension() {
        assert_eq!(plot_format(Path::new("a.SVG")).unwrap(), PlotFormat::Svg);
        assert_eq!(plot_format(Path::new("a.png")).unwrap(), PlotFormat::Png);
        let e = plot_format(Path::new("a.pdf")).unwrap_err().to_string();
        assert!(e.contains("a.pdf") && e.contains(".svg or .png"), "{e}");
    }

    #[test]
    fn degenerate_runs_still_plot() {
        let a = [it(0.0, 0.0, 0)];
        assert!(plot_svg(&[("lloyd", &a)], &[], "t").is_ok());
        assert!(plot_svg(&[], &[], "t").is_err());
    }
}
