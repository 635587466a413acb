//! Pseudo-sources: vertices that emit windows (sources at a vertex, saddles and reflex
//! boundary vertices), over the directions their tied arrivals leave open.

use halfedge::{HalfedgeId, VertexId};

use crate::NONE;
use crate::field::Via;
use crate::interval::{insertion_sort, interval_less, subtract};
use crate::run::Run;
use crate::solver::UNSAVED;
use crate::window::Window;

/// Angular slack (radians) added to a pseudo-source's shadow on each side.
const ARC_SLACK: f64 = 1e-9;

/// Every direction around a vertex, as one arc.
const FULL_CIRCLE: [(f64, f64); 1] = [(f64::NEG_INFINITY, f64::INFINITY)];

impl Run<'_, '_> {
    /// A vertex at distance `d` emits windows onto the opposite edge of every face around it.
    pub(crate) fn emit_from_vertex(
        &mut self,
        v: u32,
        d: f64,
        k: u32,
        pseudo: u32,
        arcs: Option<&[(f64, f64)]>,
    ) {
        let mesh = self.tables.mesh;
        let geom = self.tables.geometry;
        let pseudo = if pseudo == NONE { v } else { pseudo };
        let mut start = 0.0;
        let mut pieces = std::mem::take(&mut self.lists.pieces);
        for h0 in mesh.outgoing(VertexId(v)) {
            let alpha = geom.corner_angle(h0);
            let (lo, hi) = (start, start + alpha);
            start = hi;
            // The part of this corner inside the arcs, relative to the corner's first edge.
            pieces.clear();
            match arcs {
                None => pieces.push((0.0, alpha)),
                Some(arcs) => {
                    for &(a, b) in arcs {
                        let (p0, p1) = (a.max(lo) - lo, b.min(hi) - lo);
                        if p1 >= p0 {
                            pieces.push((p0.max(0.0), p1.min(alpha)));
                        }
                    }
                }
            }
            // Paths along the fan's edges are valid upper bounds whatever the arcs; they
            // make the filter bite early.
            let w = mesh.tip(h0);
            let dw = d + self.tables.len(h0);
            self.update_vertex(w.0, dw, k, Via::Vertex(v), &Window::EMPTY);
            // The far end of a boundary fan's last edge (elsewhere it is the next corner's
            // tip).
            if mesh.twin(h0.prev()).is_none() {
                let opp = mesh.opposite_vertex(h0);
                let dopp = d + self.tables.len(h0.prev());
                self.update_vertex(opp.0, dopp, k, Via::Vertex(v), &Window::EMPTY);
            }
            if pieces.is_empty() {
                continue;
            }
            let e = h0.next();
            let Some(g) = self.tables.twin(e) else {
                continue;
            };
            let len = self.tables.len(e);
            let apex = self.tables.apex(e);
            // In e's frame (tip(h0) at 0, opp at len) v is the apex; a ray leaving v at
            // angle phi from v -> tip(h0) meets the edge at x(phi).
            let x_at = |phi: f64| -> f64 {
                if phi <= 0.0 {
                    return 0.0;
                }
                if phi >= alpha {
                    return len;
                }
                let (ux, uy) = (-apex[0], -apex[1]);
                let (sn, cs) = phi.sin_cos();
                let (dx, dy) = (ux * cs - uy * sn, ux * sn + uy * cs);
                if !(dy < 0.0) {
                    return len;
                }
                (apex[0] - apex[1] / dy * dx).clamp(0.0, len)
            };
            for &(p0, p1) in &pieces {
                let (x0, x1) = (x_at(p0), x_at(p1));
                self.stats.pseudo_windows += 1;
                // g runs the other way: x on e is len - x on g.
                self.add_window(Window {
                    he: g.0,
                    b0: len - x1,
                    b1: len - x0,
                    sx: len - apex[0],
                    sy: -apex[1],
                    sigma: d,
                    source: k,
                    parent: NONE,
                    pseudo,
                });
            }
        }
        self.lists.pieces = pieces;
    }

    /// Emits windows from pseudo-source `v` over the directions its arrivals leave open;
    /// queued again after it emitted (a tie that came later), only over the directions
    /// that are new.
    pub(crate) fn emit_pseudo_source(&mut self, v: u32) {
        let d = self.distance[v as usize];
        let k = self.source[v as usize];
        let emitted = self.lists.emitted[v as usize];
        let mut vias = std::mem::take(&mut self.lists.vias);
        let mut arcs = std::mem::take(&mut self.lists.arcs);
        let mut merged = std::mem::take(&mut self.lists.merged);
        vias.clear();
        vias.push((self.via[v as usize], self.arrival[v as usize]));
        self.push_ties(v, NONE, &mut vias);
        let all = self.open_arcs(v, &vias, &mut arcs, &mut merged);
        if emitted == NONE {
            self.stats.pseudo_sources += 1;
            self.emit_from_vertex(v, d, k, v, (!all).then_some(&merged[..]));
        } else if emitted != UNSAVED {
            // What it emitted: the arcs of its ties below `emitted` (its arrival then
            // among them), taken from what is open now.
            vias.clear();
            self.push_ties(v, emitted, &mut vias);
            let mut old = std::mem::take(&mut self.lists.old);
            if !self.open_arcs(v, &vias, &mut arcs, &mut old) {
                let now = std::mem::take(&mut merged);
                let open: &[(f64, f64)] = if all { &FULL_CIRCLE } else { &now };
                subtract(open, &old, &mut merged);
                if !merged.is_empty() {
                    self.stats.pseudo_repeats += 1;
                    self.emit_from_vertex(v, d, k, v, Some(&merged));
                }
            }
            self.lists.old = old;
        }
        self.lists.emitted[v as usize] = UNSAVED;
        self.lists.vias = vias;
        self.lists.arcs = arcs;
        self.lists.merged = merged;
    }

    /// Appends `v`'s tied arrivals with an index below `below` in `ties` ([`NONE`]: all).
    fn push_ties(&self, v: u32, below: u32, vias: &mut Vec<(Via, Window)>) {
        let mut t = self.lists.tie_head[v as usize];
        while t != NONE {
            let (via, win, prev) = self.lists.ties[t as usize];
            if t < below {
                vias.push((via, win));
            }
            t = prev;
        }
    }

    /// The directions around `v` that arrivals `vias` leave open to geodesics, merged and
    /// sorted into `merged` (`arcs` is scratch); returns `true` for every direction (an
    /// arrival whose direction cannot be told).
    fn open_arcs(
        &self,
        v: u32,
        vias: &[(Via, Window)],
        arcs: &mut Vec<(f64, f64)>,
        merged: &mut Vec<(f64, f64)>,
    ) -> bool {
        arcs.clear();
        merged.clear();
        let total = self.tables.geometry.angle_sum(VertexId(v));
        let boundary = self.tables.mesh.is_boundary_vertex(VertexId(v));
        let pi = std::f64::consts::PI;
        for &(via, win) in vias {
            let Some(t) = self.incoming_angle(v, via, &win) else {
                // Unknown arrival direction: light everything (always correct).
                return true;
            };
            // Geodesics through v leave at least π away from the arrival on both sides.
            if boundary {
                arcs.push((f64::NEG_INFINITY, t - pi + ARC_SLACK));
                arcs.push((t + pi - ARC_SLACK, f64::INFINITY));
            } else {
                let (a, b) = (t + pi - ARC_SLACK, t + total - pi + ARC_SLACK);
                for shift in [-total, 0.0, total] {
                    arcs.push((a + shift, b + shift));
                }
            }
        }
        // Ties often repeat a direction: merge overlapping arcs (one arrival's are in
        // order already).
        if vias.len() > 1 {
            insertion_sort(arcs, |a, b| interval_less((a.0, a.1), (b.0, b.1)));
        }
        for &(a, b) in arcs.iter() {
            match merged.last_mut() {
                Some(last) if a <= last.1 => last.1 = last.1.max(b),
                _ => merged.push((a, b)),
            }
        }
        false
    }

    /// The angle around `v` (measured counter-clockwise from its first outgoing half-edge,
    /// in `[0, angle sum]`) of the direction from `v` back along the geodesic that reached
    /// it (`win`: the window, for [`Via::Window`]), or `None` if it cannot be told.
    fn incoming_angle(&self, v: u32, via: Via, win: &Window) -> Option<f64> {
        let mesh = self.tables.mesh;
        let geom = self.tables.geometry;
        let start = |h: HalfedgeId| self.tables.corner_start[h.idx()];
        let angle =
            |e: [f64; 2], d: [f64; 2]| (e[0] * d[1] - e[1] * d[0]).atan2(e[0] * d[0] + e[1] * d[1]);
        match via {
            Via::None | Via::Source(_) => None,
            Via::Vertex(u) => {
                let mut last = None;
                for h in mesh.outgoing(VertexId(v)) {
                    if mesh.tip(h).0 == u {
                        return Some(start(h));
                    }
                    last = Some(h);
                }
                // The far end of a boundary fan's last edge.
                last.filter(|&h| mesh.opposite_vertex(h).0 == u)
                    .map(|h| start(h) + geom.corner_angle(h))
            }
            Via::Window(_) => {
                let w = win;
                let h = HalfedgeId(w.he);
                let len = self.tables.len(h);
                let s = [w.sx, w.sy];
                // The corner of h's face at v starts at the half-edge leaving v in it.
                if self.tables.opposite(h) == v {
                    let c = self.tables.apex(h);
                    // From C: ccw from C -> A.
                    return Some(
                        start(h.prev()) + angle([-c[0], -c[1]], [s[0] - c[0], s[1] - c[1]]),
                    );
                }
                if self.tables.tail(h) == v {
                    // Arrives through the face across h, just clockwise of A -> B.
                    // -|sy|: a source exactly on the edge line (+0.0) must not flip to +π.
                    return Some(start(h) + (-s[1].abs()).atan2(s[0]));
                }
                if self.tables.tip(h) == v {
                    let hb = h.next();
                    let end = start(hb) + geom.corner_angle(hb);
                    return Some(end + s[1].abs().atan2(len - s[0]));
                }
                None
            }
        }
    }
}
