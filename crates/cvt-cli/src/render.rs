//! Offscreen pictures of surfaces: camera, projection, headlight shading, colour maps and
//! drawing, shared by `icvt render` and the `--preview` option of `geodesic`, `voronoi`
//! and `remesh`.
//!
//! A [`Scene`] holds triangles (each with a flat colour or a scalar per corner), line
//! segments and point markers in 3D. [`render`] projects it orthographically, sorts every
//! primitive by depth and paints them far to near with `tiny-skia` (the painter's
//! algorithm): triangles facing away from the camera are culled when the surface is closed
//! and drawn darker (both sides shown) when it has a boundary. Painting is exact for convex
//! and nearly convex shapes and good for the usual surfaces; where two surfaces interpenetrate
//! or a long triangle overlaps a nearer one the order can be wrong. Lines and markers are
//! painted a little in front of the surface they lie on, so that they are not hidden by
//! their own triangles. The image is drawn at twice its size without anti-aliasing (no
//! seams between triangles) and averaged down, which anti-aliases everything.
//!
//! The camera (orthographic) looks at the centre of the surface's bounding box along a
//! direction given by an azimuth about the up axis (+Y by default, `--up`; with +Y up, 0°
//! looks from +Z towards -Z and 90° from +X) and an elevation above the plane across it,
//! and fits the screen-space bounding box of the surface with a small margin; the default
//! single view is azimuth 30°, elevation 20°.

use anyhow::{Context, bail, ensure};
use clap::Args;
use glam::DVec3;
use std::path::Path;
use tiny_skia::{
    Color, FillRule, GradientStop, LinearGradient, Paint, PathBuilder, Pixmap, Point, Shader,
    SpreadMode, Stroke, Transform,
};

/// Default azimuth and elevation (degrees) of a single view.
pub const DEFAULT_VIEW: (f64, f64) = (30.0, 20.0);
/// Background colour of every picture.
pub const BACKGROUND: [u8; 3] = [255, 255, 255];
/// Colour of the plain shaded surface.
pub const SURFACE: [u8; 3] = [200, 200, 200];
/// Colour of the colour map's iso-lines.
pub const ISO_COLOR: [u8; 3] = [0, 0, 0];
/// Colour of unreached (infinite or NaN) scalar values.
pub const UNREACHED: [u8; 3] = [128, 128, 128];

/// Camera and image options shared by every command that draws a picture.
#[derive(Args, Debug, Clone)]
pub struct ViewArgs {
    /// Picture size in pixels, `WIDTHxHEIGHT` (16 to 4096 each); with --views the panels
    /// share it.
    #[arg(long, default_value = "800x800", value_name = "WxH")]
    pub size: String,
    /// Camera direction `AZIMUTH,ELEVATION` in degrees: azimuth about the +Y axis (0 looks
    /// from +Z, 90 from +X), elevation above the XZ plane (-90 to 90). Default 30,20 for
    /// one view; with --views N the panels turn by 360/N degrees from this azimuth (0 when
    /// --view is not given).
    #[arg(long, value_name = "AZ,EL", allow_hyphen_values = true)]
    pub view: Option<String>,
    /// Number of views in one picture (1 to 16), in a grid (4: 2x2 at azimuths 0, 90, 180,
    /// 270).
    #[arg(long, default_value_t = 1)]
    pub views: u32,
    /// Magnification about the centre of each view (0.1 to 100; 1 fits the surface).
    #[arg(long, default_value_t = 1.0)]
    pub zoom: f64,
    /// The axis shown pointing up; the azimuth turns about it (with `z`, azimuth 0 looks
    /// from +X and 90 from +Y; with `x`, 0 looks from +Y).
    #[arg(long, value_enum, default_value = "y")]
    pub up: Up,
}

/// The world axis drawn pointing up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Up {
    /// +X up.
    X,
    /// +Y up (the usual for OBJ files).
    #[default]
    Y,
    /// +Z up (CAD and scanner files).
    Z,
}

impl Up {
    /// Maps a direction of the Y-up camera frame to the world (a cyclic permutation of the
    /// axes, so handedness is kept).
    fn to_world(self, v: DVec3) -> DVec3 {
        match self {
            Up::Y => v,
            Up::Z => DVec3::new(v.z, v.x, v.y),
            Up::X => DVec3::new(v.y, v.z, v.x),
        }
    }
}

impl ViewArgs {
    /// The validated options.
    ///
    /// # Errors
    /// A message naming the bad option and what is expected.
    pub fn options(&self) -> anyhow::Result<RenderOptions> {
        let (width, height) = parse_size(&self.size)?;
        let explicit = self.view.as_deref().map(parse_view).transpose()?;
        ensure!(
            (1..=16).contains(&self.views),
            "--views {}: expected 1 to 16 views",
            self.views
        );
        ensure!(
            self.zoom.is_finite() && (0.1..=100.0).contains(&self.zoom),
            "--zoom {}: expected a number from 0.1 to 100",
            self.zoom
        );
        let (azimuth, elevation) = match explicit {
            Some(v) => v,
            None if self.views > 1 => (0.0, DEFAULT_VIEW.1),
            None => DEFAULT_VIEW,
        };
        Ok(RenderOptions {
            width,
            height,
            azimuth,
            elevation,
            views: self.views,
            zoom: self.zoom,
            up: self.up,
        })
    }
}

/// Parses `WxH`.
///
/// # Errors
/// When it is not two whole numbers from 16 to 4096 joined by `x`.
pub fn parse_size(s: &str) -> anyhow::Result<(u32, u32)> {
    let bad = || format!("--size {s}: expected WIDTHxHEIGHT in pixels, e.g. 800x800");
    let (w, h) = s.trim().split_once(['x', 'X']).with_context(bad)?;
    let w: u32 = w.trim().parse().with_context(bad)?;
    let h: u32 = h.trim().parse().with_context(bad)?;
    ensure!(
        (16..=4096).contains(&w) && (16..=4096).contains(&h),
        "--size {s}: width and height must be from 16 to 4096 pixels"
    );
    Ok((w, h))
}

/// Parses `AZ,EL` in degrees.
///
/// # Errors
/// When it is not two finite numbers, or the elevation is outside -90..=90.
pub fn parse_view(s: &str) -> anyhow::Result<(f64, f64)> {
    let bad = || format!("--view {s}: expected AZIMUTH,ELEVATION in degrees, e.g. 30,20");
    let (a, e) = s.split_once(',').with_context(bad)?;
    let a: f64 = a.trim().parse().with_context(bad)?;
    let e: f64 = e.trim().parse().with_context(bad)?;
    ensure!(a.is_finite() && e.is_finite(), "{}", bad());
    ensure!(
        (-90.0..=90.0).contains(&e),
        "--view {s}: the elevation must be from -90 to 90 degrees"
    );
    Ok((a, e))
}

/// Checks that a picture path ends in `.png`.
///
/// # Errors
/// When it does not.
pub fn check_png(path: &Path, option: &str) -> anyhow::Result<()> {
    let ok = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    ensure!(
        ok,
        "{option} {}: pictures are written as PNG (the name must end in .png)",
        path.display()
    );
    Ok(())
}

/// Validated camera and image options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Azimuth of the (first) view, degrees.
    pub azimuth: f64,
    /// Elevation, degrees.
    pub elevation: f64,
    /// Number of views in a grid.
    pub views: u32,
    /// Magnification.
    pub zoom: f64,
    /// The axis drawn pointing up.
    pub up: Up,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 800,
            height: 800,
            azimuth: DEFAULT_VIEW.0,
            elevation: DEFAULT_VIEW.1,
            views: 1,
            zoom: 1.0,
            up: Up::Y,
        }
    }
}

/// How a triangle is painted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TriPaint {
    /// One colour.
    Color([u8; 3]),
    /// A scalar per corner, shown through the colour map of [`Scene::scalar_range`].
    Scalar([f64; 3]),
}

/// A triangle of the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tri {
    /// Corners, counter-clockwise seen from the front.
    pub p: [DVec3; 3],
    /// Its paint.
    pub paint: TriPaint,
}

/// A line segment drawn over the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// End points.
    pub p: [DVec3; 2],
    /// Surface normal where it lies (zero when unknown): on a closed surface a segment
    /// whose normal faces away from the camera is not drawn.
    pub normal: DVec3,
    /// Colour.
    pub color: [u8; 3],
    /// Width in multiples of the base line width (1/400 of the smaller panel side).
    pub width: f32,
}

/// A round marker (a site, a source, an irregular vertex).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Marker {
    /// Position.
    pub p: DVec3,
    /// Surface normal there (zero when unknown), culled like [`Segment::normal`].
    pub normal: DVec3,
    /// Fill colour.
    pub color: [u8; 3],
    /// Radius in multiples of the base line width.
    pub radius: f32,
}

/// Everything one picture shows.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    /// The surface.
    pub triangles: Vec<Tri>,
    /// Lines over it.
    pub segments: Vec<Segment>,
    /// Markers over it.
    pub markers: Vec<Marker>,
    /// Whether the surface is closed (back faces are then culled).
    pub closed: bool,
    /// Range of the colour map for [`TriPaint::Scalar`] triangles (min, max).
    pub scalar_range: Option<(f64, f64)>,
}

/// Face normal (not normalised: twice the area).
pub fn face_normal(p: &[DVec3; 3]) -> DVec3 {
    (p[1] - p[0]).cross(p[2] - p[0])
}

/// Whether every edge of the triangles is shared by exactly two of them (index triangles).
pub fn is_closed(faces: &[[u32; 3]]) -> bool {
    let mut count: std::collections::HashMap<(u32, u32), u32> = Default::default();
    for f in faces {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    !faces.is_empty() && count.values().all(|&c| c == 2)
}

/// Per-vertex normals (area-weighted face normals), zero for unused vertices.
pub fn vertex_normals(positions: &[DVec3], faces: &[[u32; 3]]) -> Vec<DVec3> {
    let mut n = vec![DVec3::ZERO; positions.len()];
    for f in faces {
        let p = f.map(|v| positions[v as usize]);
        let fnrm = face_normal(&p);
        for &v in f {
            n[v as usize] += fnrm;
        }
    }
    n
}

impl Scene {
    /// A scene of a plain indexed surface, every triangle in `color` (faces with an index
    /// out of range are skipped). `closed` is found from the faces.
    pub fn surface(positions: &[DVec3], faces: &[[u32; 3]], color: [u8; 3]) -> Scene {
        let valid: Vec<[u32; 3]> = faces
            .iter()
            .copied()
            .filter(|f| f.iter().all(|&v| (v as usize) < positions.len()))
            .collect();
        Scene {
            triangles: valid
                .iter()
                .map(|f| Tri {
                    p: f.map(|v| positions[v as usize]),
                    paint: TriPaint::Color(color),
                })
                .collect(),
            closed: is_closed(&valid),
            ..Scene::default()
        }
    }

    /// Signed volume enclosed by the triangles, times six (negative when a closed surface
    /// faces inwards).
    fn orientation(&self) -> f64 {
        let c = self.triangles.first().map_or(DVec3::ZERO, |t| t.p[0]);
        self.triangles
            .iter()
            .map(|t| (t.p[0] - c).dot((t.p[1] - c).cross(t.p[2] - c)))
            .filter(|v| v.is_finite())
            .sum()
    }

    /// Adds every edge of the indexed triangles once, as a wireframe.
    pub fn add_wireframe(
        &mut self,
        positions: &[DVec3],
        faces: &[[u32; 3]],
        color: [u8; 3],
        width: f32,
    ) {
        let mut edges: std::collections::BTreeMap<(u32, u32), DVec3> = Default::default();
        for f in faces {
            if f.iter().any(|&v| v as usize >= positions.len()) {
                continue;
            }
            let n = face_normal(&f.map(|v| positions[v as usize])).normalize_or_zero();
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_default() += n;
            }
        }
        for ((a, b), n) in edges {
            self.segments.push(Segment {
                p: [positions[a as usize], positions[b as usize]],
                normal: n,
                color,
                width,
            });
        }
    }

    /// Sets the colour map's range to the finite values of the scalar triangles (when not
    /// set already) and adds `levels` iso-lines evenly spaced inside it.
    pub fn add_iso_lines(&mut self, levels: usize, width: f32) {
        let range = self.scalar_range.or_else(|| {
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for t in &self.triangles {
                if let TriPaint::Scalar(s) = t.paint {
                    for x in s.into_iter().filter(|x| x.is_finite()) {
                        lo = lo.min(x);
                        hi = hi.max(x);
                    }
                }
            }
            (lo <= hi).then_some((lo, hi))
        });
        self.scalar_range = range;
        let Some((lo, hi)) = range else { return };
        if levels == 0 || !(hi > lo) {
            return;
        }
        let mut new = Vec::new();
        for t in &self.triangles {
            let TriPaint::Scalar(s) = t.paint else {
                continue;
            };
            if s.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let normal = face_normal(&t.p);
            for l in 1..=levels {
                let level = lo + (hi - lo) * l as f64 / (levels + 1) as f64;
                let mut cut = Vec::with_capacity(2);
                for k in 0..3 {
                    let (a, b) = (k, (k + 1) % 3);
                    let (sa, sb) = (s[a], s[b]);
                    if (sa < level) != (sb < level) {
                        let u = (level - sa) / (sb - sa);
                        cut.push(t.p[a].lerp(t.p[b], u));
                    }
                }
                if let [a, b] = cut[..] {
                    new.push(Segment {
                        p: [a, b],
                        normal,
                        color: ISO_COLOR,
                        width,
                    });
                }
            }
        }
        self.segments.extend(new);
    }
}

/// A scene of an indexed surface coloured by a scalar per vertex (infinite or NaN values
/// in grey); faces with an index out of range of `positions` or `values` are skipped.
pub fn scalar_scene(positions: &[DVec3], faces: &[[u32; 3]], values: &[f64]) -> Scene {
    let n = positions.len().min(values.len());
    let valid: Vec<[u32; 3]> = faces
        .iter()
        .copied()
        .filter(|f| f.iter().all(|&v| (v as usize) < n))
        .collect();
    Scene {
        triangles: valid
            .iter()
            .map(|f| Tri {
                p: f.map(|v| positions[v as usize]),
                paint: TriPaint::Scalar(f.map(|v| values[v as usize])),
            })
            .collect(),
        closed: is_closed(&valid),
        ..Scene::default()
    }
}

/// Viridis, sampled at nine evenly spaced stops.
const VIRIDIS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [71, 44, 122],
    [59, 81, 139],
    [44, 113, 142],
    [33, 144, 141],
    [39, 173, 129],
    [92, 200, 99],
    [170, 220, 50],
    [253, 231, 37],
];

/// The colour map (viridis) at `t` in 0..=1 (clamped).
pub fn colormap(t: f64) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    std::array::from_fn(|k| (a[k] as f64 * (1.0 - f) + b[k] as f64 * f).round() as u8)
}

fn shade(c: [u8; 3], k: f64) -> Color {
    let [r, g, b] = c.map(|x| (x as f64 * k).round().clamp(0.0, 255.0) as u8);
    Color::from_rgba8(r, g, b, 255)
}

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

enum Item {
    Tri(usize),
    Seg(usize),
    Mark(usize),
}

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
    let all: Vec<DVec3> = all.into_iter().filter(|p| p.is_finite()).collect();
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
    // Lines and markers are painted as if this much nearer than they are: a typical edge
    // length, so that the triangles around them do not cover them.
    let mut edges: Vec<f64> = scene
        .triangles
        .iter()
        .map(|t| (t.p[1] - t.p[0]).length())
        .filter(|l| l.is_finite())
        .collect();
    let bias = if edges.is_empty() {
        0.0
    } else {
        let mid = edges.len() / 2;
        *edges.select_nth_unstable_by(mid, f64::total_cmp).1
    };
    let base = (width.min(height) as f32 / 400.0).max(1.0) * ss as f32;

    // A closed surface whose triangles face inwards is drawn as if they faced outwards.
    let sign = if scene.closed && scene.orientation() < 0.0 {
        -1.0
    } else {
        1.0
    };
    let eye = cam.eye * sign;
    let mut items: Vec<(f64, Item)> = Vec::new();
    for (i, t) in scene.triangles.iter().enumerate() {
        if !t.p.iter().all(|p| p.is_finite()) {
            continue;
        }
        if scene.closed && face_normal(&t.p).dot(eye) <= 0.0 {
            continue;
        }
        let z = t.p.iter().map(|&p| cam.depth(p)).sum::<f64>() / 3.0;
        items.push((z, Item::Tri(i)));
    }
    let visible = |n: DVec3| !scene.closed || n == DVec3::ZERO || n.dot(eye) > 0.0;
    for (i, s) in scene.segments.iter().enumerate() {
        if s.p.iter().all(|p| p.is_finite()) && visible(s.normal) {
            let z = (cam.depth(s.p[0]) + cam.depth(s.p[1])) * 0.5;
            items.push((z + bias, Item::Seg(i)));
        }
    }
    for (i, m) in scene.markers.iter().enumerate() {
        if m.p.is_finite() && visible(m.normal) {
            items.push((cam.depth(m.p) + 2.0 * bias, Item::Mark(i)));
        }
    }
    items.sort_by(|a, b| a.0.total_cmp(&b.0));

    let (lo_s, hi_s) = scene.scalar_range.unwrap_or((0.0, 1.0));
    let span = if hi_s > lo_s { hi_s - lo_s } else { 1.0 };
    for (_, item) in &items {
        match *item {
            Item::Tri(i) => {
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
                let Some(path) = pb.finish() else { continue };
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
            Item::Seg(i) => {
                let s = &scene.segments[i];
                let (a, b) = (cam.project(s.p[0]), cam.project(s.p[1]));
                let mut pb = PathBuilder::new();
                pb.move_to(a.x, a.y);
                pb.line_to(b.x, b.y);
                let Some(path) = pb.finish() else { continue };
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
            Item::Mark(i) => {
                let m = &scene.markers[i];
                let c = cam.project(m.p);
                let r = (m.radius * base).max(1.0);
                let Some(path) = PathBuilder::from_circle(c.x, c.y, r) else {
                    continue;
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
        }
    }
    Ok(downsample(&big, width, height))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_views_parse_or_explain() {
        assert_eq!(parse_size("640x480").unwrap(), (640, 480));
        assert!(parse_size("640").is_err());
        assert!(parse_size("0x10").is_err());
        assert!(parse_size("axb").is_err());
        assert_eq!(parse_view("-45,10").unwrap(), (-45.0, 10.0));
        assert!(parse_view("10,95").is_err());
        assert!(parse_view("nan,0").is_err());
        assert!(parse_view("10").is_err());
    }

    #[test]
    fn colormap_ends_and_clamps() {
        assert_eq!(colormap(0.0), VIRIDIS[0]);
        assert_eq!(colormap(1.0), VIRIDIS[8]);
        assert_eq!(colormap(2.0), VIRIDIS[8]);
        assert_eq!(colormap(f64::NAN), VIRIDIS[0]);
    }

    #[test]
    fn a_triangle_facing_the_camera_is_drawn_and_centred() {
        let p = [
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(1.0, -1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let scene = Scene::surface(&p, &[[0, 1, 2]], [255, 0, 0]);
        let options = RenderOptions {
            width: 64,
            height: 64,
            azimuth: 0.0,
            elevation: 0.0,
            ..RenderOptions::default()
        };
        let img = render(&scene, &options).unwrap();
        let px = img.pixel(32, 40).unwrap();
        assert!(px.red() > 200 && px.green() < 30, "{px:?}");
        let corner = img.pixel(1, 1).unwrap();
        assert_eq!(corner.red(), 255);
        assert_eq!(corner.green(), 255);
    }
}
