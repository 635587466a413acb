//! The candidate paths along a mesh edge, as functions of the arc length:
//! [`DistanceField::edge_paths`].

use super::{bary_in_face, edge_frames, point_in_layout, unfolded_source};
use crate::NONE;
use crate::field::DistanceField;
use halfedge::{HalfedgeId, IntrinsicGeometry, Mesh};

/// One candidate path restricted to a mesh edge; see [`DistanceField::edge_paths`].
///
/// Along the half-edge, at arc length `t` from its tail, the path's length is
/// `sigma + sqrt((t − p)² + q²)` for `t` in `[lo, hi]` (where the path reaches the edge).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgePath {
    /// Index of the source.
    pub source: usize,
    /// Length of the path up to the point it comes straight from (a source: 0; a corner:
    /// its distance; a window: its pseudo-source's distance).
    pub sigma: f64,
    /// That point's position along the half-edge (from its tail).
    pub p: f64,
    /// That point's distance from the edge's line.
    pub q: f64,
    /// Start of the stretch of the edge the path reaches.
    pub lo: f64,
    /// End of that stretch.
    pub hi: f64,
}

impl EdgePath {
    /// The path's length at arc length `t` (inside `[lo, hi]`).
    #[inline]
    pub fn distance_at(&self, t: f64) -> f64 {
        let d = t - self.p;
        self.sigma + (d * d + self.q * self.q).sqrt()
    }
}

impl DistanceField {
    /// Every candidate path of [`DistanceField::candidates`] at the points of half-edge
    /// `h`'s edge, from both faces along it, as functions of the arc length from `h`'s tail
    /// (`0..=length`): the sources lying in either face, the faces' corners and the kept
    /// windows lighting them, each with the stretch of the edge it reaches (a window's by
    /// the same light-cone test as [`FaceCandidates::candidates`], which is affine in the
    /// arc length along a line). The smallest of them at a point is the candidates' nearest
    /// distance there, to rounding; appended to `out` after clearing it.
    ///
    /// [`FaceCandidates::candidates`]: super::FaceCandidates::candidates
    pub fn edge_paths(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        h: HalfedgeId,
        out: &mut Vec<EdgePath>,
    ) {
        out.clear();
        if h.face().idx() >= mesh.n_faces() {
            return;
        }
        let length = geometry.halfedge_length(mesh, h);
        for (g, flip) in std::iter::once((h, false)).chain(mesh.twin(h).map(|t| (t, true))) {
            let start = out.len();
            self.edge_paths_in_face(mesh, geometry, g, out);
            if flip {
                // Arc length along the twin runs from h's tip.
                for e in &mut out[start..] {
                    e.p = length - e.p;
                    (e.lo, e.hi) = (length - e.hi, length - e.lo);
                }
            }
        }
    }

    /// [`DistanceField::edge_paths`] from the one face of half-edge `g`, in `g`'s arc
    /// length.
    fn edge_paths_in_face(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        g: HalfedgeId,
        out: &mut Vec<EdgePath>,
    ) {
        let f = g.face();
        let i = g.corner();
        let c = geometry.face_layout(mesh, f);
        let length = geometry.halfedge_length(mesh, g);
        let a = c[i];
        let b = c[(i + 1) % 3];
        let d = [b[0] - a[0], b[1] - a[1]];
        let len = crate::window::norm2d(d[0], d[1]);
        if !(len > 0.0) {
            return;
        }
        let u = [d[0] / len, d[1] / len];
        // A point of the layout in the edge's frame: along, and off the line.
        let local = |x: [f64; 2]| {
            let r = [x[0] - a[0], x[1] - a[1]];
            (r[0] * u[0] + r[1] * u[1], r[0] * u[1] - r[1] * u[0])
        };
        let whole = |k: u32, sigma: f64, x: [f64; 2], out: &mut Vec<EdgePath>| {
            if k == NONE || !sigma.is_finite() {
                return;
            }
            let (p, q) = local(x);
            out.push(EdgePath {
                source: k as usize,
                sigma,
                p,
                q,
                lo: 0.0,
                hi: length,
            });
        };
        if let Some(ks) = self.face_sources.get(&f.0) {
            for &k in ks {
                if let Some(bary) = bary_in_face(mesh, &self.sources[k as usize], f) {
                    whole(k, 0.0, point_in_layout(&c, bary), out);
                }
            }
        }
        for (j, v) in mesh.face_vertices(f).into_iter().enumerate() {
            whole(self.src(v.0), self.dist(v.0), c[j], out);
        }
        if !self.kept {
            return;
        }
        let frames = edge_frames(&c);
        for &wi in self.windows_of(f) {
            let w = &self.windows[wi as usize];
            if w.source == NONE || !w.sigma.is_finite() {
                continue;
            }
            let j = HalfedgeId(w.he).corner();
            let (o, uj) = frames[j];
            // The edge's point at arc length t in the window's frame, affine in t:
            // xl = x0 + x1·t, yl = y0 + y1·t (yl is clamped at 0 by the point test, which
            // only moves points of the face a rounding off its side).
            let r0 = [a[0] - o[0], a[1] - o[1]];
            let (x0, x1) = (r0[0] * uj[0] + r0[1] * uj[1], u[0] * uj[0] + u[1] * uj[1]);
            let (y0, y1) = (-r0[0] * uj[1] + r0[1] * uj[0], -u[0] * uj[1] + u[1] * uj[0]);
            // dy = yl − sy > 0; m = sx·dy − sy·(xl − sx) within [lo·dy, hi·dy].
            let slack = w.slack();
            let (wlo, whi) = (w.b0 - slack, w.b1 + slack);
            let dy = (y0 - w.sy, y1);
            let m = (w.sx * dy.0 - w.sy * (x0 - w.sx), w.sx * dy.1 - w.sy * x1);
            let mut lo = 0.0f64;
            let mut hi = length;
            let mut keep = |g0: f64, g1: f64, strict: bool| {
                // g0 + g1·t >= 0 (> 0 when strict).
                if g1 == 0.0 {
                    if g0 < 0.0 || (strict && g0 <= 0.0) || g0.is_nan() {
                        hi = f64::NEG_INFINITY;
                    }
                } else {
                    let t = -g0 / g1;
                    if g1 > 0.0 {
                        lo = lo.max(t);
                    } else {
                        hi = hi.min(t);
                    }
                }
            };
            keep(dy.0, dy.1, true);
            keep(m.0 - wlo * dy.0, m.1 - wlo * dy.1, false);
            keep(whi * dy.0 - m.0, whi * dy.1 - m.1, false);
            if !(lo <= hi) {
                continue;
            }
            let s = unfolded_source((o, uj), w);
            let (p, q) = local(s);
            out.push(EdgePath {
                source: w.source as usize,
                sigma: w.sigma,
                p,
                q,
                lo,
                hi,
            });
        }
    }
}
