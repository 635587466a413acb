//! Xin–Wang's filter: whether a window entering a face can still hold a shortest path,
//! with its interval narrowed to the part that can.

use halfedge::HalfedgeId;

use crate::run::Run;
use crate::window::{Window, norm2d};

impl Run<'_, '_> {
    /// Xin–Wang's filter: `None` if a vertex of the face the window enters reaches every
    /// point the window could light at least as fast (so the window can be dropped), else
    /// the window's least distance over its narrowed interval (its queue key).
    ///
    /// For the edge's ends A (tail) and B (tip) the test at the interval's far end from
    /// the vertex suffices: `d(A) + x - (σ + |S − (x, 0)|)` is non-decreasing in `x`, and a
    /// path A → q → p along the window's ray is never longer than A's straight path plus
    /// the ray. For the apex C the test uses the exact minimum over the interval of
    /// `σ + |S q| − |C q|`, which is at an end or at the point where the line through S and
    /// the mirror image C' of C meets the edge (value `σ − |S C'|`).
    ///
    /// The same monotonicity trims the interval: the part next to A where A's path is
    /// strictly shorter (an interval `[b0, x*)`), and likewise next to B, hold no shortest
    /// path (equality only at the crossing itself for a non-degenerate window), so the
    /// window keeps only the rest (`w` is narrowed in place).
    pub(crate) fn xin_wang_filter(&self, w: &mut Window) -> Option<f64> {
        let h = HalfedgeId(w.he);
        let len = self.tables.len(h);
        let da = self.distance[self.tables.tail(h) as usize];
        let db = self.distance[self.tables.tip(h) as usize];
        let dc = self.distance[self.tables.opposite(h) as usize];
        let mut d0 = w.distance_at(w.b0, 0.0);
        let mut d1 = w.distance_at(w.b1, 0.0);
        if da + w.b1 < d1 || db + (len - w.b0) < d0 {
            return None;
        }
        let (sx, sy) = (w.sx, w.sy);
        let r2 = sx * sx + sy * sy;
        if da + w.b0 < d0 {
            // dA + x = σ + |S − (x, 0)|  ⇔  x = (|S|² − k²) / (2 (k + sx)), k = dA − σ.
            let k = da - w.sigma;
            let x = (r2 - k * k) / (2.0 * (k + sx));
            if x > w.b0 && x < w.b1 {
                w.b0 = x;
                d0 = w.distance_at(x, 0.0);
            }
        }
        if db + (len - w.b1) < d1 {
            // dB + L − x = σ + |S − (x, 0)|  ⇔  x = (|S|² − m²) / (2 (sx − m)), m = dB + L − σ.
            let m = db + len - w.sigma;
            let x = (r2 - m * m) / (2.0 * (sx - m));
            if x > w.b0 && x < w.b1 {
                w.b1 = x;
                d1 = w.distance_at(x, 0.0);
            }
        }
        let c = self.tables.apex(h);
        // `|C q| >= c_y`, so the minimum below is at most `min(d0, d1) − c_y`: a C no
        // nearer than that cannot beat the window (this skips the square roots).
        if dc < d0.min(d1) - c[1] {
            let mut gmin = (d0 - norm2d(w.b0 - c[0], c[1])).min(d1 - norm2d(w.b1 - c[0], c[1]));
            // Mirror of C below the edge; S strictly between the edge and C' gives the minimum.
            let (mx, my) = (c[0], -c[1]);
            // (`sy == 0`: the line meets the edge at S itself, t = 0.)
            if w.sy > my && w.sy <= 0.0 {
                let t = -w.sy / (w.sy - my);
                let xq = w.sx + t * (w.sx - mx);
                if xq > w.b0 && xq < w.b1 {
                    gmin = gmin.min(w.sigma - norm2d(w.sx - mx, w.sy - my));
                }
            }
            if dc < gmin {
                return None;
            }
        }
        // The least distance over the (narrowed) interval, from the ends already computed.
        Some(if w.sx <= w.b0 {
            d0
        } else if w.sx >= w.b1 {
            d1
        } else {
            w.sigma + w.sy.abs()
        })
    }
}
