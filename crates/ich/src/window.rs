//! Windows and the planar geometry of propagating them across one triangle.

/// A window: an interval of a half-edge's edge lit by one (pseudo-)source, unfolded.
///
/// Coordinates are those of the half-edge's frame: its tail at the origin, its tip at
/// `(len, 0)`, its face (the one the window propagates into) at `y > 0`, so the unfolded
/// source lies at `y <= 0`. The distance at a point `p` the window lights is
/// `sigma + |p - (sx, sy)|`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Window {
    /// The half-edge whose face the window lights.
    pub he: u32,
    /// Interval start along the half-edge, from its tail.
    pub b0: f64,
    /// Interval end.
    pub b1: f64,
    /// Unfolded source, x.
    pub sx: f64,
    /// Unfolded source, y (≤ 0).
    pub sy: f64,
    /// Distance from the real source to the unfolded (pseudo-)source.
    pub sigma: f64,
    /// Index of the source (position in the caller's source list).
    pub source: u32,
    /// The window this one was propagated from, or [`crate::NONE`] if it starts at a
    /// source or pseudo-source.
    pub parent: u32,
    /// The vertex the window starts at (a source vertex or a pseudo-source), or
    /// [`crate::NONE`] (a face or edge source, or a propagated window).
    pub pseudo: u32,
}

impl Window {
    /// A placeholder (empty interval on half-edge 0) for slots that hold no window.
    pub const EMPTY: Window = Window {
        he: 0,
        b0: 0.0,
        b1: 0.0,
        sx: 0.0,
        sy: 0.0,
        sigma: 0.0,
        source: crate::NONE,
        parent: crate::NONE,
        pseudo: crate::NONE,
    };
    /// Distance lit at `(x, y)` in the half-edge's frame.
    #[inline]
    pub fn distance_at(&self, x: f64, y: f64) -> f64 {
        self.sigma + ((x - self.sx) * (x - self.sx) + (y - self.sy) * (y - self.sy)).sqrt()
    }
    /// Whether the point `(x, y)` (in the face, `y >= 0`) lies in the window's light cone:
    /// on the ray from the source through a point of the interval.
    pub fn sees(&self, x: f64, y: f64) -> Option<f64> {
        let slack = self.slack();
        if !self.crosses_within(x, y, self.b0 - slack, self.b1 + slack) {
            return None;
        }
        // Where the line source -> p crosses y = 0 (divided only for a point inside).
        let t = -self.sy / (y - self.sy);
        Some(self.sx + t * (x - self.sx))
    }
    /// Whether the ray from the source through `(x, y)` (`y` above the source) crosses the
    /// edge within `[lo, hi]`: the crossing is `xc = m / dy` with `dy > 0`, tested without
    /// dividing.
    #[inline]
    pub fn crosses_within(&self, x: f64, y: f64, lo: f64, hi: f64) -> bool {
        let dy = y - self.sy;
        if !(dy > 0.0) {
            return false;
        }
        let m = self.sx * dy - self.sy * (x - self.sx);
        m >= lo * dy && m <= hi * dy
    }
    /// How far past its interval's ends [`Window::sees`] still counts a ray as the
    /// window's (rounding of the crossing point).
    #[inline]
    pub fn slack(&self) -> f64 {
        1e-12 * (self.b1 - self.b0).max(self.b1.abs())
    }
}

/// 2D cross product.
#[inline]
pub(crate) fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

#[inline]
pub(crate) fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

/// Parameter `s` along segment `p -> q` where the line through `s0` and `x` meets it.
#[inline]
pub(crate) fn line_hit(s0: [f64; 2], x: [f64; 2], p: [f64; 2], q: [f64; 2]) -> f64 {
    let d = sub(x, s0);
    let den = cross(sub(q, p), d);
    if den == 0.0 {
        return f64::NAN;
    }
    cross(sub(s0, p), d) / den
}

/// Coordinates of point `pt` in the frame with origin `p`, x axis towards `q`, and y axis
/// the x axis turned counter-clockwise.
#[inline]
pub(crate) fn to_frame(pt: [f64; 2], p: [f64; 2], q: [f64; 2]) -> [f64; 2] {
    let d = sub(q, p);
    to_frame_len(pt, p, q, (d[0] * d[0] + d[1] * d[1]).sqrt())
}

/// [`to_frame`] given `len = |q − p|` (an edge's length, which the propagation knows: a
/// square root saved per window).
#[inline]
pub(crate) fn to_frame_len(pt: [f64; 2], p: [f64; 2], q: [f64; 2], len: f64) -> [f64; 2] {
    let d = sub(q, p);
    let u = [d[0] / len, d[1] / len];
    let r = sub(pt, p);
    [r[0] * u[0] + r[1] * u[1], -r[0] * u[1] + r[1] * u[0]]
}

/// Length of a 2D vector. Mesh coordinates are far from overflow, so plain `sqrt` serves
/// (libm's `hypot` was a tenth of the run time).
#[inline]
pub(crate) fn norm2d(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}
