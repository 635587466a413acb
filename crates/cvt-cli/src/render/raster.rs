//! Drawing a [`Scene`]: the orthographic camera of one view, the painter's algorithm with
//! tiny-skia, supersampling and averaging down, and the PNG output.

use super::colour::{VIRIDIS, colormap, shade};
use super::options::RenderOptions;
use super::scene::face_normal;
use super::scene::{Scene, TriPaint};
use super::{BACKGROUND, UNREACHED};
use anyhow::{Context, bail, ensure};
use glam::DVec3;
use std::path::Path;
use tiny_skia::{
    FillRule, GradientStop, LinearGradient, Paint, PathBuilder, Pixmap, Point, Shader, SpreadMode,
    Stroke, Transform,
};

/// The camera of one view: orthonormal basis, centre and screen mapping.
struct Camera {
    right: DVec3,
    up: DVec3,
    eye: DVec3,
    centre: DVec3,
    scale: f64,
    offset: (f64, f64),
}

impl Camera {
    /// The camera at `azimuth` (and the options' elevation, zoom and up axis) fitting
    /// `points` (inside the box `lo`..`hi`) into a picture of `size`.
    fn new(
        azimuth: f64,
        options: &RenderOptions,
        points: &[DVec3],
        (lo, hi): (DVec3, DVec3),
        size: (f64, f64),
    ) -> Camera {
        let (elevation, zoom, up_axis) = (options.elevation, options.zoom, options.up);
        let (az, el) = (azimuth.to_radians(), elevation.to_radians());
        let eye = DVec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
        let world_up = if elevation.abs() > 89.9 {
            DVec3::new(-az.sin(), 0.0, -az.cos()) * elevation.signum()
        } else {
            DVec3::Y
        };
        let right = world_up.cross(eye).normalize_or(DVec3::X);
        let up = eye.cross(right);
        let (eye, right, up) = (
            up_axis.to_world(eye),
            up_axis.to_world(right),
            up_axis.to_world(up),
        );
        let centre = (lo + hi) * 0.5;
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in points {
            let d = *p - centre;
            let (x, y) = (d.dot(right), d.dot(up));
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if x0 > x1 {
            (x0, x1, y0, y1) = (-1.0, 1.0, -1.0, 1.0);
        }
        let margin = 0.92;
        let w = (x1 - x0).max(1e-300);
        let h = (y1 - y0).max(1e-300);
        let mut scale = margin * (size.0 / w).min(size.1 / h);
        if !scale.is_finite() || scale <= 0.0 {
            scale = 1.0;
        }
        scale *= zoom;
        let mid = ((x0 + x1) * 0.5, (y0 + y1) * 0.5);
        Camera {
            right,
            up,
            eye,
            centre,
            scale,
            offset: (size.0 * 0.5 - mid.0 * scale, size.1 * 0.5 + mid.1 * scale),
        }
    }

    fn project(&self, p: DVec3) -> Point {
        let d = p - self.centre;
        Point::from_xy(
            (self.offset.0 + d.dot(self.right) * self.scale) as f32,
            (self.offset.1 - d.dot(self.up) * self.scale) as f32,
        )
    }

    fn depth(&self, p: DVec3) -> f64 {
        (p - self.centre).dot(self.eye)
    }
}

/// Supersampling factor: pictures are drawn this many times larger and averaged down.
const SUPERSAMPLE: u32 = 2;

/// Renders the scene: one view, or a grid of `options.views` views turning about +Y.
///
/// # Errors
/// When the picture cannot be allocated.
pub fn render(scene: &Scene, options: &RenderOptions) -> anyhow::Result<Pixmap> {
    let n = options.views.max(1);
    let cols = (n as f64).sqrt().ceil() as u32;
    let rows = n.div_ceil(cols);
    let (pw, ph) = (options.width / cols, options.height / rows);
    ensure!(
        pw >= 8 && ph >= 8,
        "--size {}x{} is too small for {n} views",
        options.width,
        options.height
    );
    let mut out = Pixmap::new(options.width, options.height).context("allocating the picture")?;
    out.fill(shade(BACKGROUND, 1.0));
    for k in 0..n {
        let az = options.azimuth + 360.0 * k as f64 / n as f64;
        let panel = render_view(scene, az, options, pw, ph)?;
        let (x0, y0) = ((k % cols) * pw, (k / cols) * ph);
        let src = panel.data();
        let w = options.width as usize;
        let dst = out.data_mut();
        for y in 0..ph as usize {
            let from = y * pw as usize * 4;
            let to = ((y0 as usize + y) * w + x0 as usize) * 4;
            dst[to..to + pw as usize * 4].copy_from_slice(&src[from..from + pw as usize * 4]);
        }
    }
    Ok(out)
}

/// One thing to paint, by index into its list in the scene.
enum Item {
    Triangle(usize),
    Segment(usize),
    Marker(usize),
}

/// Draws one view of the scene at `azimuth`, `width` by `height` pixels: the camera fitted
/// to the scene, the items painted back to front at [`SUPERSAMPLE`] times the size, then
/// averaged down.
fn render_view(
    scene: &Scene,
    azimuth: f64,
    options: &RenderOptions,
    width: u32,
    height: u32,
) -> anyhow::Result<Pixmap> {
    let ss = SUPERSAMPLE;
    let (bw, bh) = (width * ss, height * ss);
    let mut big = Pixmap::new(bw, bh).context("allocating the picture")?;
    big.fill(shade(BACKGROUND, 1.0));

    let all = fitted_points(scene);
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in &all {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    if all.is_empty() {
        return Ok(downsample(&big, width, height));
    }
    let cam = Camera::new(azimuth, options, &all, (lo, hi), (bw as f64, bh as f64));
    let base = (width.min(height) as f32 / 400.0).max(1.0) * ss as f32;

    // A closed surface whose triangles face inwards is drawn as if they faced outwards.
    let sign = if scene.closed && scene.orientation() < 0.0 {
        -1.0
    } else {
        1.0
    };
    let eye = cam.eye * sign;
    let items = painter_order(scene, &cam, eye, line_bias(scene));
    let (lo_s, hi_s) = scene.scalar_range.unwrap_or((0.0, 1.0));
    let span = if hi_s > lo_s { hi_s - lo_s } else { 1.0 };
    for (_, item) in &items {
        match *item {
            Item::Triangle(i) => paint_triangle(&mut big, scene, i, &cam, eye, (lo_s, span)),
            Item::Segment(i) => paint_segment(&mut big, scene, i, &cam, base),
            Item::Marker(i) => paint_marker(&mut big, scene, i, &cam, base),
        }
    }
    Ok(downsample(&big, width, height))
}

/// The points the camera fits: the triangles' corners, or (without triangles) the
/// segments' ends and the markers; the finite ones only.
fn fitted_points(scene: &Scene) -> Vec<DVec3> {
    let points: Vec<DVec3> = scene.triangles.iter().flat_map(|t| t.p).collect();
    let all: Vec<DVec3> = if points.is_empty() {
        scene
            .segments
            .iter()
            .flat_map(|s| s.p)
            .chain(scene.markers.iter().map(|m| m.p))
            .collect()
    } else {
        points
    };
    all.into_iter().filter(|p| p.is_finite()).collect()
}

/// How much nearer than they are lines and markers are painted: a typical edge length
/// (the median of the triangles' first sides), so that the triangles around them do not
/// cover them; 0 without triangles.
fn line_bias(scene: &Scene) -> f64 {
    let mut edges: Vec<f64> = scene
        .triangles
        .iter()
        .map(|t| (t.p[1] - t.p[0]).length())
        .filter(|l| l.is_finite())
        .collect();
    if edges.is_empty() {
        0.0
    } else {
        let mid = edges.len() / 2;
        *edges.select_nth_unstable_by(mid, f64::total_cmp).1
    }
}

/// The visible items with their depths (segments `bias` nearer, markers twice that), far
/// to near: the painter's order. On a closed surface, triangles, segments and markers
/// facing away from `eye` are left out.
fn painter_order(scene: &Scene, cam: &Camera, eye: DVec3, bias: f64) -> Vec<(f64, Item)> {
    let mut items: Vec<(f64, Item)> = Vec::new();
    for (i, t) in scene.triangles.iter().enumerate() {
        if !t.p.iter().all(|p| p.is_finite()) {
            continue;
        }
        if scene.closed && face_normal(&t.p).dot(eye) <= 0.0 {
            continue;
        }
        let z = t.p.iter().map(|&p| cam.depth(p)).sum::<f64>() / 3.0;
        items.push((z, Item::Triangle(i)));
    }
    let visible = |n: DVec3| !scene.closed || n == DVec3::ZERO || n.dot(eye) > 0.0;
    for (i, s) in scene.segments.iter().enumerate() {
        if s.p.iter().all(|p| p.is_finite()) && visible(s.normal) {
            let z = (cam.depth(s.p[0]) + cam.depth(s.p[1])) * 0.5;
            items.push((z + bias, Item::Segment(i)));
        }
    }
    for (i, m) in scene.markers.iter().enumerate() {
        if m.p.is_finite() && visible(m.normal) {
            items.push((cam.depth(m.p) + 2.0 * bias, Item::Marker(i)));
        }
    }
    items.sort_by(|a, b| a.0.total_cmp(&b.0));
    items
}

/// Paints triangle `i` of the scene, shaded by its normal's angle to `eye`: its colour, or
/// its scalar (normalised by `(lo, span)`) through the colour map.
fn paint_triangle(
    big: &mut Pixmap,
    scene: &Scene,
    i: usize,
    cam: &Camera,
    eye: DVec3,
    (lo_s, span): (f64, f64),
) {
    let t = &scene.triangles[i];
    let n = face_normal(&t.p).normalize_or_zero();
    let c = n.dot(eye);
    let k = if c >= 0.0 {
        0.3 + 0.7 * c
    } else {
        0.6 * (0.3 + 0.7 * -c)
    };
    let q = t.p.map(|p| cam.project(p));
    let mut pb = PathBuilder::new();
    pb.move_to(q[0].x, q[0].y);
    pb.line_to(q[1].x, q[1].y);
    pb.line_to(q[2].x, q[2].y);
    pb.close();
    let Some(path) = pb.finish() else { return };
    let shader = match t.paint {
        TriPaint::Color(col) => Shader::SolidColor(shade(col, k)),
        TriPaint::Scalar(s) => {
            if s.iter().any(|x| !x.is_finite()) {
                Shader::SolidColor(shade(UNREACHED, k))
            } else {
                let tv = s.map(|x| (x - lo_s) / span);
                scalar_shader(q, tv, k)
            }
        }
    };
    let paint = Paint {
        shader,
        anti_alias: false,
        ..Paint::default()
    };
    big.fill_path(
        &path,
        &paint,
        FillRule::Winding,
        Transform::identity(),
        None,
    );
}

/// Paints segment `i` of the scene, its width scaled by `base`, with round caps.
fn paint_segment(big: &mut Pixmap, scene: &Scene, i: usize, cam: &Camera, base: f32) {
    let s = &scene.segments[i];
    let (a, b) = (cam.project(s.p[0]), cam.project(s.p[1]));
    let mut pb = PathBuilder::new();
    pb.move_to(a.x, a.y);
    pb.line_to(b.x, b.y);
    let Some(path) = pb.finish() else { return };
    let paint = Paint {
        shader: Shader::SolidColor(shade(s.color, 1.0)),
        ..Paint::default()
    };
    let stroke = Stroke {
        width: (s.width * base).max(0.5),
        line_cap: tiny_skia::LineCap::Round,
        ..Stroke::default()
    };
    big.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
}

/// Paints marker `i` of the scene: a disc of its colour, its radius scaled by `base`,
/// ringed in white.
fn paint_marker(big: &mut Pixmap, scene: &Scene, i: usize, cam: &Camera, base: f32) {
    let m = &scene.markers[i];
    let c = cam.project(m.p);
    let r = (m.radius * base).max(1.0);
    let Some(path) = PathBuilder::from_circle(c.x, c.y, r) else {
        return;
    };
    let mut paint = Paint {
        shader: Shader::SolidColor(shade(m.color, 1.0)),
        ..Paint::default()
    };
    big.fill_path(
        &path,
        &paint,
        FillRule::Winding,
        Transform::identity(),
        None,
    );
    paint.shader = Shader::SolidColor(shade([255, 255, 255], 1.0));
    let stroke = Stroke {
        width: (0.35 * r).max(1.0),
        ..Stroke::default()
    };
    big.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
}

/// The shader of a triangle whose normalised scalar is `t` at its projected corners `q`:
/// the scalar is affine over the triangle, so a linear gradient along its screen-space
/// gradient, with the colour map's stops between the corner values, is exact.
fn scalar_shader(q: [Point; 3], t: [f64; 3], k: f64) -> Shader<'static> {
    let (tmin, tmax) = (
        t.iter().copied().fold(f64::INFINITY, f64::min),
        t.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let flat = || Shader::SolidColor(shade(colormap((t[0] + t[1] + t[2]) / 3.0), k));
    if !(tmax - tmin > 1e-9) {
        return flat();
    }
    // Screen-space gradient g of t: t(x) = t0 + g·(x - q0).
    let (e1, e2) = (
        (f64::from(q[1].x - q[0].x), f64::from(q[1].y - q[0].y)),
        (f64::from(q[2].x - q[0].x), f64::from(q[2].y - q[0].y)),
    );
    let det = e1.0 * e2.1 - e1.1 * e2.0;
    if det.abs() < 1e-9 {
        return flat();
    }
    let (d1, d2) = (t[1] - t[0], t[2] - t[0]);
    let g = ((d1 * e2.1 - d2 * e1.1) / det, (e1.0 * d2 - e2.0 * d1) / det);
    let g2 = g.0 * g.0 + g.1 * g.1;
    if !(g2 > 0.0) || !g2.is_finite() {
        return flat();
    }
    let at = |v: f64| {
        let u = (v - t[0]) / g2;
        Point::from_xy(
            (f64::from(q[0].x) + g.0 * u) as f32,
            (f64::from(q[0].y) + g.1 * u) as f32,
        )
    };
    let (start, end) = (at(tmin), at(tmax));
    let mut stops = vec![GradientStop::new(0.0, shade(colormap(tmin), k))];
    let knots = (VIRIDIS.len() - 1) as f64;
    let first = (tmin.clamp(0.0, 1.0) * knots).floor() as usize + 1;
    for j in first..VIRIDIS.len() - 1 {
        let v = j as f64 / knots;
        if v >= tmax {
            break;
        }
        let pos = ((v - tmin) / (tmax - tmin)) as f32;
        stops.push(GradientStop::new(pos, shade(colormap(v), k)));
    }
    stops.push(GradientStop::new(1.0, shade(colormap(tmax), k)));
    LinearGradient::new(start, end, stops, SpreadMode::Pad, Transform::identity())
        .unwrap_or_else(flat)
}

/// Averages `SUPERSAMPLE`² blocks (the picture is opaque, so premultiplied is plain).
fn downsample(big: &Pixmap, width: u32, height: u32) -> Pixmap {
    let ss = SUPERSAMPLE as usize;
    let (w, h) = (width as usize, height as usize);
    let bw = w * ss;
    let src = big.data();
    let mut data = vec![0u8; w * h * 4];
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0u32; 4];
            for dy in 0..ss {
                for dx in 0..ss {
                    let i = ((y * ss + dy) * bw + x * ss + dx) * 4;
                    for c in 0..4 {
                        acc[c] += u32::from(src[i + c]);
                    }
                }
            }
            let n = (ss * ss) as u32;
            for c in 0..4 {
                data[(y * w + x) * 4 + c] = ((acc[c] + n / 2) / n) as u8;
            }
        }
    }
    match tiny_skia::IntSize::from_wh(width, height).and_then(|s| Pixmap::from_vec(data, s)) {
        Some(p) => p,
        None => big.clone(),
    }
}

/// Encodes the picture as PNG and writes it atomically.
///
/// # Errors
/// When encoding or writing fails (the target is then untouched).
pub fn write_png(path: &Path, pixmap: &Pixmap) -> anyhow::Result<()> {
    let bytes = pixmap
        .encode_png()
        .map_err(|e| anyhow::anyhow!("encoding {}: {e}", path.display()))?;
    halfedge::io::write_atomic(path, |w| w.write_all(&bytes))
        .with_context(|| format!("writing {}", path.display()))
}

/// Renders the scene and writes it as PNG.
///
/// # Errors
/// See [`render`] and [`write_png`].
pub fn preview(path: &Path, scene: &Scene, options: &RenderOptions) -> anyhow::Result<()> {
    if scene.triangles.is_empty() && scene.segments.is_empty() && scene.markers.is_empty() {
        bail!("{}: nothing to draw", path.display());
    }
    let pixmap = render(scene, options)?;
    write_png(path, &pixmap)
}
