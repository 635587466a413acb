//! Propagation: queueing a window on its half-edge, popping a half-edge's batch (its
//! windows trimmed against one another), and splitting a window onto the two far edges of
//! the face it enters.

use halfedge::{HalfedgeId, VertexId};

use crate::NONE;
use crate::field::Via;
use crate::interval::{Cover, compare_pair, sort_batch, trim_covered};
use crate::run::{Event, Run};
use crate::window::{Window, line_hit, norm2d, to_frame_len};

/// Relative distance (to the edge length) within which a window's interval end or the
/// ray through a face's apex counts as reaching the vertex. Rounding in the unfolding is
/// about 1e-15 relative; the distance error this admits is at most `2 · SNAP · len`.
const SNAP: f64 = 1e-11;

/// Batch runs: how many neighbours on each side (in the order along the edge) a waiting
/// window is compared with. One is enough: two kept 0.5% fewer windows on horse (2.831 M
/// against 2.846 M) for 4% more instructions on kitten; none doubles horse's windows.
pub(crate) const PAIR_SCAN: usize = 1;

/// Window slots at most (2^31, over 100 GB of windows: far beyond any mesh this runs on).
const MAX_WINDOWS: usize = 1 << 31;

impl Run<'_, '_> {
    /// Queues a window after updating the vertices its interval touches.
    pub(crate) fn add_window(&mut self, w: Window) {
        if !(w.b1 > w.b0) || !(w.sy <= 0.0) {
            return;
        }
        // A useless window holds no shortest path to any point, its interval ends included
        // (the filter is strict), so it need not even update them.
        let mut w = w;
        let Some(key) = self.xin_wang_filter(&mut w) else {
            return;
        };
        if !(key <= self.max_distance) {
            return;
        }
        let reuse = if !self.keep { self.free.pop() } else { None };
        if reuse.is_none() && self.windows.len() >= MAX_WINDOWS {
            // 2^31 windows (over 100 GB): far beyond any mesh this runs on.
            return;
        }
        let h = HalfedgeId(w.he);
        let len = self.tables.len(h);
        let idx = reuse.unwrap_or(self.windows.len() as u32);
        // An interval end within rounding of a vertex lights the vertex: a ray exactly
        // through a vertex otherwise falls between two windows and lights neither.
        let snap = SNAP * len;
        if w.b0 <= snap {
            let d = w.distance_at(0.0, 0.0);
            let v = self.tables.tail(h);
            self.update_vertex(v, d, w.source, Via::Window(idx), &w);
        }
        if w.b1 >= len - snap {
            let d = w.distance_at(len, 0.0);
            let v = self.tables.tip(h);
            self.update_vertex(v, d, w.source, Via::Window(idx), &w);
        }
        let head = self.edge_head[w.he as usize];
        if head == NONE {
            self.touched_h.push(w.he);
        }
        if reuse.is_some() {
            self.windows[idx as usize] = w;
            self.next_on_edge[idx as usize] = head;
        } else {
            self.windows.push(w);
            self.next_on_edge.push(head);
        }
        self.edge_head[w.he as usize] = idx;
        self.stats.windows_created += 1;
        // Light the apex of the face the window enters now rather than when it is popped:
        // earlier vertex distances make the filter bite on the windows created meanwhile.
        let c = self.tables.apex(h);
        let xc = w.sx + (c[0] - w.sx) * (-w.sy) / (c[1] - w.sy);
        if xc >= w.b0 - snap && xc <= w.b1 + snap {
            let d = w.sigma + norm2d(c[0] - w.sx, c[1] - w.sy);
            let vc = self.tables.opposite(h);
            if self.update_vertex(vc, d, w.source, Via::Window(idx), &w) {
                self.apex_he[vc as usize] = w.he;
                self.apex_q[vc as usize] = xc;
            }
        }
        // Waits on its half-edge, which is queued under its least waiting key.
        self.push(key, Event::Edge(w.he));
    }

    /// Propagates every window waiting on half-edge `he`, in one go.
    pub(crate) fn propagate_list(&mut self, he: u32) {
        // The waiting windows with their intervals, sorted along the edge on these copied
        // keys (the comparisons then read no window).
        let mut batch = std::mem::take(&mut self.lists.batch);
        batch.clear();
        let mut wi = std::mem::replace(&mut self.edge_head[he as usize], NONE);
        while wi != NONE {
            let w = &self.windows[wi as usize];
            batch.push((w.b0, w.b1, wi));
            wi = self.next_on_edge[wi as usize];
        }
        // Windows on the same half-edge beat one another: trim each to where no other is
        // strictly shorter, comparing with its neighbours along the edge.
        if batch.len() > 1 {
            sort_batch(&mut batch);
            // Each pair of neighbours is compared once, both ways, on the windows as they
            // came: a window's distance is a real path length all over its interval, so a
            // part of another where it is strictly shorter is never a shortest path, trimmed
            // or not (and at any point the shortest window is beaten by none).
            let m = batch.len();
            let mut cover = std::mem::take(&mut self.lists.cover);
            cover.clear();
            cover.resize(m, Cover::default());
            for i in 0..m {
                let a = self.windows[batch[i].2 as usize];
                if !(a.b1 > a.b0) {
                    continue;
                }
                for (j, &(_, _, bj)) in batch.iter().enumerate().take(i + PAIR_SCAN + 1).skip(i + 1)
                {
                    let b = &self.windows[bj as usize];
                    if b.b1 > b.b0 {
                        let (left, right) = cover.split_at_mut(j);
                        compare_pair(&a, b, &mut left[i], &mut right[0]);
                    }
                }
            }
            for (c, &(_, _, wi)) in cover.iter_mut().zip(&batch) {
                if c.n > 0 {
                    let w = &mut self.windows[wi as usize];
                    if trim_covered(w, &mut c.parts[..c.n as usize]) {
                        w.b1 = w.b0;
                    }
                }
            }
            self.lists.cover = cover;
        }
        for &(_, _, wi) in &batch {
            if self.windows[wi as usize].b1 > self.windows[wi as usize].b0 {
                self.propagate(wi);
            }
            if !self.keep {
                self.free.push(wi);
            }
        }
        self.lists.batch = batch;
    }

    /// Splits window `wi` onto the two far edges of the face it enters (cut where another
    /// window reaches the apex sooner), as children.
    fn propagate(&mut self, wi: u32) {
        let w = self.windows[wi as usize];
        let h = HalfedgeId(w.he);
        let len = self.tables.len(h);
        let c = self.tables.apex(h);
        let vc = VertexId(self.tables.opposite(h));
        // No second filter here: the one at creation (`add_window`), with the apex lit at
        // the same time, leaves almost nothing for it (62 of 360 k windows on kitten), and
        // it cost a tenth of the run.
        let dist = |p: [f64; 2], q: [f64; 2]| norm2d(p[0] - q[0], p[1] - q[1]);
        self.stats.windows_propagated += 1;
        if self.keep {
            self.kept.push(wi);
        }

        let s = [w.sx, w.sy];
        let a = [0.0, 0.0];
        let b = [len, 0.0];
        // Where the ray from the source through the apex crosses the edge.
        let xc = w.sx + (c[0] - w.sx) * (-w.sy) / (c[1] - w.sy);
        // One angle, one split (Chen–Han): if another window on this edge reaches C
        // strictly sooner, its path q1 -> C crosses the face, and any ray of this window
        // crossing that segment is beaten there, so it is cut off on that side of q1.
        let mut left_end = w.b1.min(xc);
        let mut right_start = w.b0.max(xc);
        if xc > w.b0
            && xc < w.b1
            && self.apex_he[vc.idx()] == w.he
            && self.distance[vc.idx()] < w.sigma + dist(s, c)
        {
            let q1 = self.apex_q[vc.idx()];
            if q1 < xc {
                left_end = left_end.min(q1);
            } else {
                right_start = right_start.max(q1);
            }
        }
        // The apex was already lit when the window was created (`add_window`), with this
        // same value: trimming moves the interval, never the source.
        // Left part: rays through [b0, left_end] reach edge A -> C.
        if w.b0 < left_end {
            let s0 = line_hit(s, [w.b0, 0.0], a, c);
            let s1 = if left_end < xc {
                line_hit(s, [left_end, 0.0], a, c)
            } else {
                1.0
            };
            if let Some(g) = self.tables.twin(h.prev()) {
                self.child(&w, wi, g, a, c, s0, s1);
            }
        }
        // Right part: rays through [right_start, b1] reach edge C -> B.
        if w.b1 > right_start {
            let s0 = if right_start > xc {
                line_hit(s, [right_start, 0.0], c, b)
            } else {
                0.0
            };
            let s1 = line_hit(s, [w.b1, 0.0], c, b);
            if let Some(g) = self.tables.twin(h.next()) {
                self.child(&w, wi, g, c, b, s0, s1);
            }
        }
    }

    /// The child of `w` on half-edge `g`, whose edge runs from `p` to `q` in `w`'s frame,
    /// covering parameters `[s0, s1]` of it.
    #[allow(clippy::too_many_arguments)]
    fn child(
        &mut self,
        w: &Window,
        wi: u32,
        g: HalfedgeId,
        p: [f64; 2],
        q: [f64; 2],
        s0: f64,
        s1: f64,
    ) {
        if !(s0.is_finite() && s1.is_finite()) {
            return;
        }
        let lg = self.tables.len(g);
        let b0 = (s0.clamp(0.0, 1.0) * lg).min(lg);
        let b1 = (s1.clamp(0.0, 1.0) * lg).min(lg);
        let b1 = if s1 >= 1.0 { lg } else { b1 };
        if !(b1 > b0) {
            return;
        }
        let src = to_frame_len([w.sx, w.sy], p, q, lg);
        // In g's frame the far face is on the left; the source lies on our side (right).
        self.add_window(Window {
            he: g.0,
            b0,
            b1,
            sx: src[0],
            sy: src[1].min(0.0),
            sigma: w.sigma,
            source: w.source,
            parent: wi,
            pseudo: NONE,
        });
    }
}
