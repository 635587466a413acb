//! The diagram inside one mesh face: its boundary's label sequence (corner labels and the
//! exact bisector points on its edges), then one of three exact cases — one cell, one
//! bisector curve between two cells, or a branch point where three cells meet — or, when
//! the face holds more than that, a split at the centroid into three triangles that are
//! solved the same way (the face's own edges are never split, so neighbours agree).

use crate::eval::Eval;
use halfedge::FaceId;

/// Identity of a diagram point, shared by every piece that uses it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum Key {
    /// A mesh vertex.
    Vertex(u32),
    /// The `i`-th bisector point of a mesh edge.
    Edge(u32, u32),
    /// A point inside a face, by the bits of its last two barycentric coordinates.
    Face(u32, u64, u64),
}

/// A point of the face with its identity.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pt {
    pub bary: [f64; 3],
    pub key: Key,
}

/// A bisector point on a segment, at parameter `s` from its start.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Switch {
    pub s: f64,
    pub pt: Pt,
    pub before: u32,
    pub after: u32,
}

/// Reverses a segment's bisector points (the same segment walked the other way).
pub(crate) fn reversed(list: &[Switch]) -> Vec<Switch> {
    list.iter()
        .rev()
        .map(|w| Switch {
            s: 1.0 - w.s,
            pt: w.pt,
            before: w.after,
            after: w.before,
        })
        .collect()
}

/// A piece: a triangle of face points inside one cell.
#[derive(Clone, Debug)]
pub(crate) struct RawPiece {
    pub cell: u32,
    pub corners: [Pt; 3],
}

/// A branch point (Voronoi vertex) with the cells around it, counter-clockwise.
#[derive(Clone, Debug)]
pub(crate) struct RawBranch {
    pub pt: Pt,
    pub sites: Vec<u32>,
    pub exact: bool,
}

/// A bisector polyline with the cell on its left and on its right.
#[derive(Clone, Debug)]
pub(crate) struct RawCurve {
    pub left: u32,
    pub right: u32,
    pub pts: Vec<Pt>,
}

/// Everything one face contributes.
#[derive(Clone, Debug, Default)]
pub(crate) struct FaceOut {
    pub pieces: Vec<RawPiece>,
    pub branches: Vec<RawBranch>,
    pub curves: Vec<RawCurve>,
    /// Triangles labelled by their centroid at the depth limit (not exact).
    pub approximate: usize,
    /// Centroid splits made.
    pub splits: usize,
}

/// Settings for one face.
pub(crate) struct FaceCtx<'a, 'b> {
    pub ev: &'b mut Eval<'a>,
    pub f: FaceId,
    pub layout: [[f64; 2]; 3],
    /// Largest allowed distance between a chord's midpoint and the bisector.
    pub chord_tol: f64,
    /// Tolerance on distance ties (branch point check).
    pub tie_tol: f64,
    pub max_depth: u32,
    pub samples: usize,
    /// Sites strictly inside the face: index and barycentric coordinates.
    pub sites_inside: Vec<(u32, [f64; 3])>,
    pub out: FaceOut,
}

/// Barycentric coordinates (in the face) of the centroid of a triangle of face points.
fn centroid(corners: &[Pt; 3]) -> [f64; 3] {
    std::array::from_fn(|j| (corners[0].bary[j] + corners[1].bary[j] + corners[2].bary[j]) / 3.0)
}

fn lerp(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    [
        a[0] + (b[0] - a[0]) * s,
        a[1] + (b[1] - a[1]) * s,
        a[2] + (b[2] - a[2]) * s,
    ]
}

fn cross2(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

impl FaceCtx<'_, '_> {
    pub fn face_key(&self, bary: [f64; 3]) -> Key {
        Key::Face(self.f.0, bary[1].to_bits(), bary[2].to_bits())
    }

    fn to2d(&self, b: [f64; 3]) -> [f64; 2] {
        let c = &self.layout;
        [
            b[0] * c[0][0] + b[1] * c[1][0] + b[2] * c[2][0],
            b[0] * c[0][1] + b[1] * c[1][1] + b[2] * c[2][1],
        ]
    }

    fn to_bary(&self, x: [f64; 2]) -> [f64; 3] {
        let c = &self.layout;
        let b2 = x[1] / c[2][1];
        let b1 = (x[0] - b2 * c[2][0]) / c[1][0];
        [1.0 - b1 - b2, b1, b2]
    }

    fn label(&mut self, b: [f64; 3]) -> u32 {
        self.ev.label(self.f, b)
    }

    /// Bisector points on the segment `a -> b` of the face (not a mesh edge), found by
    /// sampling and bisecting the nearest-site label to rounding.
    pub fn segment_switches(&mut self, a: Pt, la: u32, b: Pt, lb: u32) -> Vec<Switch> {
        let n = self.samples.max(1);
        let mut out = Vec::new();
        let mut prev = (0.0, la);
        for i in 1..=n {
            let s = i as f64 / n as f64;
            let l = if i == n {
                lb
            } else {
                self.label(lerp(a.bary, b.bary, s))
            };
            self.find(a.bary, b.bary, prev.0, s, prev.1, l, &mut out);
            prev = (s, l);
        }
        out
    }

    /// Appends the label changes between parameters `lo` (label `la`) and `hi` (`lb`).
    #[allow(clippy::too_many_arguments)]
    fn find(
        &mut self,
        a: [f64; 3],
        b: [f64; 3],
        lo: f64,
        hi: f64,
        la: u32,
        lb: u32,
        out: &mut Vec<Switch>,
    ) {
        let (mut lo, mut la) = (lo, la);
        for _ in 0..64 {
            if la == lb {
                return;
            }
            let (l, h, lab) = self.switch_on_segment(a, b, lo, hi, la, lb);
            let s = 0.5 * (l + h);
            let bary = lerp(a, b, s);
            out.push(Switch {
                s,
                pt: Pt {
                    bary,
                    key: self.face_key(bary),
                },
                before: la,
                after: lab,
            });
            // A third cell between: go on from the switch to the end.
            lo = h;
            la = lab;
        }
    }

    /// The first label change on the segment `a -> b` between parameters `lo` (label
    /// `la`) and `hi` (`lb`): a root of `d_la − d_lb` by false position when the change is
    /// directly from `la` to `lb` (a few evaluations), else bisection on the label.
    fn switch_on_segment(
        &mut self,
        a: [f64; 3],
        b: [f64; 3],
        lo: f64,
        hi: f64,
        la: u32,
        lb: u32,
    ) -> (f64, f64, u32) {
        let f = self.f;
        let ftol = 1e-5 * self.tie_tol;
        let g = |ev: &mut Eval<'_>, t: f64| ev.difference(f, lerp(a, b, t), la, lb);
        let (glo, ghi) = (g(self.ev, lo), g(self.ev, hi));
        if glo <= 0.0 && ghi >= 0.0 {
            let (l, h) = root(|t| g(self.ev, t), lo, hi, glo, ghi, 1e-16, ftol);
            g(self.ev, 0.5 * (l + h));
            if self.ev.last_is_tie(self.tie_tol) {
                return (l, h, lb);
            }
        }
        bisect(|t| self.ev.label(f, lerp(a, b, t)), lo, hi, la, lb)
    }

    /// Solves one triangle of the face: `corners` counter-clockwise with their labels,
    /// `edges[k]` the bisector points of the side `corners[k] -> corners[k+1]`.
    pub fn triangle(
        &mut self,
        corners: [Pt; 3],
        labels: [u32; 3],
        edges: [Vec<Switch>; 3],
        depth: u32,
    ) {
        // The boundary walked counter-clockwise: (point, label of the arc after it,
        // switch index or None for a corner).
        let mut items: Vec<(Pt, u32, bool)> = Vec::new();
        let mut consistent = true;
        for k in 0..3 {
            items.push((corners[k], labels[k], false));
            let mut cur = labels[k];
            for w in &edges[k] {
                if w.before != cur {
                    consistent = false;
                }
                items.push((w.pt, w.after, true));
                cur = w.after;
            }
            if cur != labels[(k + 1) % 3] {
                consistent = false;
            }
        }
        let switches: Vec<usize> = (0..items.len()).filter(|&i| items[i].2).collect();
        let mut distinct: Vec<u32> = items.iter().map(|it| it.1).collect();
        distinct.sort_unstable();
        distinct.dedup();
        let island = self
            .sites_inside
            .iter()
            .any(|&(k, b)| !distinct.contains(&k) && inside(self.tri_bary(&corners, self.to2d(b))));
        let simple = consistent && !island;
        if simple && switches.is_empty() {
            self.polygon(&items.iter().map(|it| it.0).collect::<Vec<_>>(), labels[0]);
            return;
        }
        if simple && self.curves_and_branch(&items, &switches, &corners) {
            return;
        }
        if depth < self.max_depth {
            self.split(corners, labels, edges, depth);
            return;
        }
        // Depth limit: a fan from the centroid over every boundary point, each fan triangle
        // labelled by the nearest site at its own centroid (reported as approximate; the
        // triangle has 3^-depth of the face's area, but centroid splits can leave it long
        // and thin, so the error is bounded by its diameter, not by its area).
        self.out.approximate += 1;
        let cb = centroid(&corners);
        let centre = Pt {
            bary: cb,
            key: self.face_key(cb),
        };
        let ring: Vec<Pt> = items.iter().map(|it| it.0).collect();
        for i in 0..ring.len() {
            let (p, q) = (ring[i], ring[(i + 1) % ring.len()]);
            if p.key == q.key {
                continue;
            }
            let c: [f64; 3] = std::array::from_fn(|j| (cb[j] + p.bary[j] + q.bary[j]) / 3.0);
            let l = self.label(c);
            self.out.pieces.push(RawPiece {
                cell: l,
                corners: [centre, p, q],
            });
        }
        let mut seq: Vec<u32> = items.iter().map(|it| it.1).collect();
        seq.dedup();
        while seq.len() > 1 && seq.first() == seq.last() {
            seq.pop();
        }
        if seq.len() >= 3 {
            self.out.branches.push(RawBranch {
                pt: Pt {
                    bary: cb,
                    key: self.face_key(cb),
                },
                sites: seq,
                exact: false,
            });
        }
    }

    /// Works out the bisector network inside the triangle from its boundary: bisector
    /// points pair into curves (one with `x | y` meets one with `y | x`, without
    /// crossings); the rest, three or four with distinct cells, meet at one branch point
    /// or at two joined by an inner bisector (the pair whose empty-circle test passes).
    /// Then traces every curve and walks the regions. `false` when the boundary does not
    /// fit these patterns (the caller splits the triangle).
    fn curves_and_branch(
        &mut self,
        items: &[(Pt, u32, bool)],
        switches: &[usize],
        corners: &[Pt; 3],
    ) -> bool {
        let m = switches.len();
        // before/after labels of each switch, in boundary order.
        let lab: Vec<(u32, u32)> = (0..m)
            .map(|n| {
                let prev = switches[(n + m - 1) % m];
                (items[prev].1, items[switches[n]].1)
            })
            .collect();
        let Some((partner, unmatched)) = match_switches(&lab) else {
            return false;
        };
        let u = &unmatched;
        let k = u.len();
        if !(k == 0 || k == 3 || k == 4) {
            return false;
        }
        if k > 0 {
            let ok = (0..k).all(|i| lab[u[(i + 1) % k]].0 == lab[u[i]].1);
            let mut ls: Vec<u32> = u.iter().map(|&n| lab[n].1).collect();
            ls.sort_unstable();
            ls.dedup();
            if !ok || ls.len() != k {
                return false;
            }
        }
        // Nodes: switches 0..m, then branch points m, m+1.
        let mut branches: Vec<(Pt, Vec<u32>)> = Vec::new();
        // Curves: (from node, to node, left, right).
        let mut links: Vec<(usize, usize, u32, u32)> = Vec::new();
        for n in 0..m {
            if let Some(q) = partner[n]
                && q > n
            {
                links.push((n, q, lab[n].0, lab[n].1));
            }
        }
        let pt = |n: usize| items[switches[n]].0;
        let start: Vec<Pt> = u.iter().map(|&n| pt(n)).collect();
        if k == 3 {
            let sites: Vec<u32> = u.iter().map(|&n| lab[n].1).collect();
            let Some(x) = self.branch(&start, &sites, corners) else {
                return false;
            };
            branches.push((x, sites));
            for &n in u {
                links.push((n, m, lab[n].0, lab[n].1));
            }
        } else if k == 4 {
            // Regions L_i = after(u_i); try the inner bisector L0 | L2, then L1 | L3.
            let l: Vec<u32> = u.iter().map(|&n| lab[n].1).collect();
            let mut done = false;
            for rot in 0..2 {
                let (a, b, c, d) = (l[rot], l[rot + 1], l[(rot + 2) % 4], l[(rot + 3) % 4]);
                let Some(x) = self.branch(&start, &[a, b, c], corners) else {
                    continue;
                };
                let Some(y) = self.branch(&start, &[c, d, a], corners) else {
                    continue;
                };
                branches.push((x, vec![a, b, c]));
                branches.push((y, vec![c, d, a]));
                // Switches u_{rot+1} (a|b) and u_{rot+2} (b|c) go to x; the other two to y.
                for (i, &n) in u.iter().enumerate() {
                    let to = if i == (rot + 1) % 4 || i == (rot + 2) % 4 {
                        m
                    } else {
                        m + 1
                    };
                    links.push((n, to, lab[n].0, lab[n].1));
                }
                // Inner bisector from x (next to b) to y (next to d): with a, b, c, d
                // counter-clockwise, a is on its left and c on its right.
                links.push((m, m + 1, a, c));
                done = true;
                break;
            }
            if !done {
                return false;
            }
        }
        let node_pt = |n: usize, branches: &[(Pt, Vec<u32>)]| {
            if n < m { pt(n) } else { branches[n - m].0 }
        };
        // Trace every curve, and check each chord: just left of its midpoint the nearest
        // site must not be the right-hand cell while just right of it is the left-hand one
        // (a curve traced onto the wrong branch); a failed check splits the triangle.
        let mut traced: Vec<Vec<Pt>> = Vec::with_capacity(links.len());
        let mut curves = Vec::with_capacity(links.len());
        for &(a, b, left, right) in &links {
            let (p, q) = (node_pt(a, &branches), node_pt(b, &branches));
            let c = self.curve(p, q, left, right, corners);
            let mut pts = vec![p];
            pts.extend(c.iter().copied());
            pts.push(q);
            for w in pts.windows(2) {
                let (u, v) = (self.to2d(w[0].bary), self.to2d(w[1].bary));
                let d = [v[0] - u[0], v[1] - u[1]];
                let len = d[0].hypot(d[1]);
                if !(len > 0.0) {
                    continue;
                }
                let mid = [0.5 * (u[0] + v[0]), 0.5 * (u[1] + v[1])];
                let off = 1e-3 * len;
                let nl = [mid[0] - d[1] / len * off, mid[1] + d[0] / len * off];
                let nr = [mid[0] + d[1] / len * off, mid[1] - d[0] / len * off];
                let (bl, br) = (self.to_bary(nl), self.to_bary(nr));
                if bl.iter().chain(&br).any(|&x| x < 0.0) {
                    continue;
                }
                if self.label(bl) == right && self.label(br) == left {
                    return false;
                }
            }
            curves.push(RawCurve { left, right, pts });
            traced.push(c);
        }
        self.out.curves.extend(curves);
        // The curve at each switch.
        let mut at_switch = vec![usize::MAX; m];
        for (ci, &(a, b, _, _)) in links.iter().enumerate() {
            if a < m {
                at_switch[a] = ci;
            }
            if b < m {
                at_switch[b] = ci;
            }
        }
        if at_switch.contains(&usize::MAX) {
            return false;
        }
        // Walk each region keeping it on the left: a boundary arc from a switch to the
        // next, then the curves from that switch through branch points (choosing at each
        // branch the other curve bordering the region) back to a switch.
        let mut used = vec![false; m];
        for first in 0..m {
            if used[first] {
                continue;
            }
            let cell = lab[first].1;
            let mut poly: Vec<Pt> = Vec::new();
            let mut n = first;
            let mut guard = 0;
            loop {
                guard += 1;
                if guard > 4 * m + 8 {
                    return false;
                }
                used[n] = true;
                let next = (n + 1) % m;
                let mut arc = cyclic(items, switches[n], switches[next]);
                arc.pop();
                poly.extend(arc);
                // Follow curves from switch `next` until a switch is reached.
                let mut node = next;
                let mut ci = at_switch[next];
                let mut steps = 0;
                let end = loop {
                    steps += 1;
                    if steps > links.len() + 2 {
                        return false;
                    }
                    let (a, b, left, right) = links[ci];
                    let forward = a == node;
                    // The region must be on the left of the direction walked.
                    let on_left = if forward { left } else { right };
                    if on_left != cell {
                        return false;
                    }
                    poly.push(node_pt(node, &branches));
                    if forward {
                        poly.extend(traced[ci].iter().copied());
                    } else {
                        poly.extend(traced[ci].iter().rev().copied());
                    }
                    node = if forward { b } else { a };
                    if node < m {
                        break node;
                    }
                    // At a branch point: the other curve there that borders `cell`.
                    let Some(cj) = links.iter().enumerate().position(|(cj, l)| {
                        cj != ci && (l.0 == node || l.1 == node) && (l.2 == cell || l.3 == cell)
                    }) else {
                        return false;
                    };
                    ci = cj;
                };
                if end == first {
                    break;
                }
                n = end;
            }
            self.polygon(&poly, cell);
        }
        for (x, sites) in branches {
            self.out.branches.push(RawBranch {
                pt: x,
                sites,
                exact: true,
            });
        }
        true
    }

    fn split(&mut self, corners: [Pt; 3], labels: [u32; 3], edges: [Vec<Switch>; 3], depth: u32) {
        self.out.splits += 1;
        let mb = centroid(&corners);
        let m = Pt {
            bary: mb,
            key: self.face_key(mb),
        };
        let lm = self.label(mb);
        let spokes: Vec<Vec<Switch>> = (0..3)
            .map(|k| self.segment_switches(corners[k], labels[k], m, lm))
            .collect();
        let [e0, e1, e2] = edges;
        let sides = [e0, e1, e2];
        for (k, side) in sides.into_iter().enumerate() {
            let k1 = (k + 1) % 3;
            self.triangle(
                [corners[k], corners[k1], m],
                [labels[k], labels[k1], lm],
                [side, spokes[k1].clone(), reversed(&spokes[k])],
                depth + 1,
            );
        }
    }

    /// Barycentric coordinates of the 2D point `x` in the sub-triangle `corners`.
    fn tri_bary(&self, corners: &[Pt; 3], x: [f64; 2]) -> [f64; 3] {
        let a = self.to2d(corners[0].bary);
        let b = self.to2d(corners[1].bary);
        let c = self.to2d(corners[2].bary);
        let area = cross2([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
        let wa = cross2([b[0] - x[0], b[1] - x[1]], [c[0] - x[0], c[1] - x[1]]) / area;
        let wb = cross2([c[0] - x[0], c[1] - x[1]], [a[0] - x[0], a[1] - x[1]]) / area;
        [wa, wb, 1.0 - wa - wb]
    }

    /// Triangulates a polygon of face points (counter-clockwise) into pieces of `cell`.
    fn polygon(&mut self, poly: &[Pt], cell: u32) {
        // Drop repeated consecutive points (a switch exactly at a corner).
        let mut pts: Vec<Pt> = Vec::with_capacity(poly.len());
        for p in poly {
            if pts.last().is_none_or(|q: &Pt| q.key != p.key) {
                pts.push(*p);
            }
        }
        while pts.len() > 1 && pts.first().map(|p| p.key) == pts.last().map(|p| p.key) {
            pts.pop();
        }
        if pts.len() < 3 {
            return;
        }
        if pts.len() == 3 {
            self.out.pieces.push(RawPiece {
                cell,
                corners: [pts[0], pts[1], pts[2]],
            });
            return;
        }
        let xy: Vec<[f64; 2]> = pts.iter().map(|p| self.to2d(p.bary)).collect();
        let flat: Vec<f64> = xy.iter().flat_map(|p| *p).collect();
        let mut tris = earcutr::earcut(&flat, &[], 2).unwrap_or_default();
        if !valid_triangulation(&tris, &xy) {
            // Earcut drops collinear points and can repeat slivers on the dense, nearly
            // collinear chains of a curve; the pieces must tile exactly (their edges are
            // shared with the neighbours), so fall back to plain ear clipping with the
            // same orientation tests, which keeps every vertex.
            tris = ear_clip(&xy);
            if !valid_triangulation(&tris, &xy) {
                self.out.approximate += 1;
            }
        }
        for t in tris.chunks_exact(3) {
            self.out.pieces.push(RawPiece {
                cell,
                corners: [pts[t[0]], pts[t[1]], pts[t[2]]],
            });
        }
    }

    /// Interior points of the bisector of cells `a` (left) and `b` (right) from `p` to
    /// `q`, refined until every chord is within the tolerance of the curve.
    fn curve(&mut self, p: Pt, q: Pt, a: u32, b: u32, tri: &[Pt; 3]) -> Vec<Pt> {
        let mut out = Vec::new();
        let (p2, q2) = (self.to2d(p.bary), self.to2d(q.bary));
        self.refine(p2, q2, a, b, tri, 0, &mut out);
        out
    }

    #[allow(clippy::too_many_arguments)]
    fn refine(
        &mut self,
        p: [f64; 2],
        q: [f64; 2],
        a: u32,
        b: u32,
        tri: &[Pt; 3],
        depth: u32,
        out: &mut Vec<Pt>,
    ) {
        // A hyperbola arc is within tolerance of its chord after a few halvings; the caps
        // only guard against a search that lands on another branch.
        if depth > 16 || out.len() > 512 {
            return;
        }
        let m = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
        let d = [q[0] - p[0], q[1] - p[1]];
        let len = d[0].hypot(d[1]);
        if !(len > 0.0) {
            return;
        }
        let n = [-d[1] / len, d[0] / len];
        // Where the normal line through m leaves the triangle.
        let (mut s0, mut s1) = (-len, len);
        let c: Vec<[f64; 2]> = tri.iter().map(|t| self.to2d(t.bary)).collect();
        for k in 0..3 {
            let (u, v) = (c[k], c[(k + 1) % 3]);
            let e = [v[0] - u[0], v[1] - u[1]];
            // Inside: cross(e, x - u) >= 0 (counter-clockwise triangle).
            let f0 = cross2(e, [m[0] - u[0], m[1] - u[1]]);
            let fn_ = cross2(e, n);
            if fn_.abs() < 1e-300 {
                continue;
            }
            let t = -f0 / fn_;
            if fn_ > 0.0 {
                s0 = s0.max(t);
            } else {
                s1 = s1.min(t);
            }
        }
        if !(s0 <= 0.0 && s1 >= 0.0) {
            return;
        }
        let at = |s: f64| [m[0] + n[0] * s, m[1] + n[1] * s];
        let f = self.f;
        let g = |ctx: &mut Self, s: f64| -> f64 {
            let bary = ctx.to_bary(at(s));
            ctx.ev.difference(f, bary, a, b)
        };
        let g0 = g(self, s0);
        let g1 = g(self, s1);
        let gm = g(self, 0.0);
        if gm == 0.0 {
            return;
        }
        // The root lies where the sign changes; m's sign picks the side. False position on
        // d_a − d_b first; its root counts only if a and b tie there as the nearest sites
        // (a candidate pruned away can fake a sign change).
        let bracket = if gm.signum() != g0.signum() && !g0.is_nan() {
            Some((s0, 0.0))
        } else if gm.signum() != g1.signum() && !g1.is_nan() {
            Some((0.0, s1))
        } else {
            None
        };
        let mut found = None;
        if let Some((lo, hi)) = bracket {
            let (glo, ghi) = (g(self, lo), g(self, hi));
            let xtol = 1e-15 * len;
            let ftol = 1e-5 * self.tie_tol;
            let (lo, hi) = root(|t| g(self, t), lo, hi, glo, ghi, xtol, ftol);
            g(self, 0.5 * (lo + hi));
            if self.ev.last_is_tie(self.tie_tol) {
                found = Some((lo, hi));
            }
        }
        if found.is_none() {
            // Sample the normal for an a | b label change nearest m and bisect the label.
            let n = 16;
            let ss: Vec<f64> = (0..=n)
                .map(|i| s0 + (s1 - s0) * i as f64 / n as f64)
                .collect();
            let labels: Vec<u32> = ss
                .iter()
                .map(|&t| self.label(self.to_bary(at(t))))
                .collect();
            let mut best: Option<(f64, usize)> = None;
            for i in 0..n {
                let pair = (labels[i], labels[i + 1]);
                if pair == (a, b) || pair == (b, a) {
                    let dist = (0.5 * (ss[i] + ss[i + 1])).abs();
                    if best.is_none_or(|(d, _)| dist < d) {
                        best = Some((dist, i));
                    }
                }
            }
            let Some((_, i)) = best else { return };
            let la = labels[i];
            let (lo, hi, _) = bisect(
                |t| self.ev.label(f, self.to_bary(at(t))),
                ss[i],
                ss[i + 1],
                la,
                labels[i + 1],
            );
            found = Some((lo, hi));
        }
        let Some((lo, hi)) = found else { return };
        let s = 0.5 * (lo + hi);
        let x = at(s);
        if s.abs() <= self.chord_tol || s.abs() > 0.5 * len {
            return;
        }
        self.refine(p, x, a, b, tri, depth + 1, out);
        let bary = self.to_bary(x);
        out.push(Pt {
            bary,
            key: self.face_key(bary),
        });
        self.refine(x, q, a, b, tri, depth + 1, out);
    }

    /// The point equidistant to the three `sites` and no nearer to any other, by damped
    /// Newton steps on the exact distance functions from the centroid of `start`; `None`
    /// if it does not converge inside the triangle.
    fn branch(&mut self, start: &[Pt], sites: &[u32], tri: &[Pt; 3]) -> Option<Pt> {
        let (a, b, c) = (sites[0], sites[1], sites[2]);
        let mut x = [0.0, 0.0];
        for s in start {
            let p = self.to2d(s.bary);
            x[0] += p[0] / start.len() as f64;
            x[1] += p[1] / start.len() as f64;
        }
        let scale = self.layout[1][0].max(self.layout[2][0].hypot(self.layout[2][1]));
        let f = self.f;
        // Residual and Jacobian of (d_a − d_b, d_a − d_c) at a point, if all three reach it.
        let eval = |ctx: &mut Self, x: [f64; 2]| -> Option<([f64; 2], [[f64; 2]; 2])> {
            let bary = ctx.to_bary(x);
            let va = ctx.ev.value(f, bary, a)?;
            let vb = ctx.ev.value(f, bary, b)?;
            let vc = ctx.ev.value(f, bary, c)?;
            Some((
                [va.distance - vb.distance, va.distance - vc.distance],
                [
                    [
                        va.gradient[0] - vb.gradient[0],
                        va.gradient[1] - vb.gradient[1],
                    ],
                    [
                        va.gradient[0] - vc.gradient[0],
                        va.gradient[1] - vc.gradient[1],
                    ],
                ],
            ))
        };
        // Start at the centroid of the bisector points; where one of the sites reaches only
        // a sliver of the triangle (no candidate at the centroid), start from the bisector
        // points themselves, nudged towards the centroid, where all of them are close.
        let centroid = x;
        let mut starts = vec![centroid];
        for s in start {
            let p = self.to2d(s.bary);
            for w in [0.999, 0.99, 0.9] {
                starts.push([
                    w * p[0] + (1.0 - w) * centroid[0],
                    w * p[1] + (1.0 - w) * centroid[1],
                ]);
            }
        }
        let (mut r, mut j) = starts.iter().find_map(|&s0| {
            let v = eval(self, s0)?;
            x = s0;
            Some(v)
        })?;
        for _ in 0..80 {
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if !(det.abs() > 1e-300) {
                return None;
            }
            let dx = (j[1][1] * r[0] - j[0][1] * r[1]) / det;
            let dy = (-j[1][0] * r[0] + j[0][0] * r[1]) / det;
            if !(dx.is_finite() && dy.is_finite()) {
                return None;
            }
            // Damped step: stay inside the triangle and reduce the residual.
            let norm = r[0].hypot(r[1]);
            let mut lambda = 1.0;
            let mut accepted = None;
            for _ in 0..40 {
                let xn = [x[0] - lambda * dx, x[1] - lambda * dy];
                let tb = self.tri_bary(tri, xn);
                if tb.iter().all(|&w| w >= -1e-12)
                    && let Some((rn, jn)) = eval(self, xn)
                    && (rn[0].hypot(rn[1]) < norm || lambda * dx.hypot(dy) <= 1e-15 * scale)
                {
                    accepted = Some((xn, rn, jn));
                    break;
                }
                lambda *= 0.5;
            }
            let Some((xn, rn, jn)) = accepted else {
                break;
            };
            let moved = (xn[0] - x[0]).hypot(xn[1] - x[1]);
            x = xn;
            r = rn;
            j = jn;
            if moved <= 1e-15 * scale || r[0].hypot(r[1]) == 0.0 {
                break;
            }
        }
        let tb = self.tri_bary(tri, x);
        if tb.iter().any(|&w| w < -1e-9) {
            return None;
        }
        let bary = self.to_bary(x);
        let va = self.ev.value(f, bary, a)?;
        let vb = self.ev.value(f, bary, b)?;
        let vc = self.ev.value(f, bary, c)?;
        let near = self.ev.nearest_distance(f, bary);
        let tol = self.tie_tol;
        if (va.distance - vb.distance).abs() > tol
            || (va.distance - vc.distance).abs() > tol
            || near < va.distance - tol
        {
            return None;
        }
        // Clamp into the face (rounding can leave it a hair outside).
        let mut b = bary.map(|w| w.max(0.0));
        let sum: f64 = b.iter().sum();
        b.iter_mut().for_each(|w| *w /= sum);
        Some(Pt {
            bary: b,
            key: self.face_key(b),
        })
    }
}

/// Non-crossing pairing of the bisector points around a boundary: point `i` (labels
/// `x | y`) pairs with a later `j` (`y | x`) when everything between them pairs up too.
/// Returns each point's partner and the unpaired points in order, trying every rotation
/// and keeping the one with the fewest unpaired points; `None` when two different pairings
/// are equally good.
fn match_switches(lab: &[(u32, u32)]) -> Option<(Vec<Option<usize>>, Vec<usize>)> {
    let m = lab.len();
    let mut best: Option<(Vec<Option<usize>>, Vec<usize>)> = None;
    let mut ambiguous = false;
    for rot in 0..m.max(1) {
        let mut partner = vec![None; m];
        let mut stack: Vec<usize> = Vec::new();
        for step in 0..m {
            let n = (rot + step) % m;
            if let Some(&top) = stack.last()
                && lab[top].0 == lab[n].1
                && lab[top].1 == lab[n].0
            {
                stack.pop();
                partner[top] = Some(n);
                partner[n] = Some(top);
            } else {
                stack.push(n);
            }
        }
        let mut rest: Vec<usize> = (0..m).filter(|&n| partner[n].is_none()).collect();
        rest.sort_unstable();
        match &best {
            Some(b) if rest.len() == b.1.len() && partner != b.0 => ambiguous = true,
            Some(b) if rest.len() >= b.1.len() => {}
            _ => {
                best = Some((partner, rest));
                ambiguous = false;
            }
        }
    }
    // Two different pairings of the same quality (the same two cells crossing the
    // triangle twice): the labels alone cannot tell; the caller splits the triangle.
    if ambiguous {
        return None;
    }
    best
}

/// Points of the boundary cycle from item `i` to item `j` inclusive, going forward.
fn cyclic(items: &[(Pt, u32, bool)], i: usize, j: usize) -> Vec<Pt> {
    let n = items.len();
    let mut out = vec![items[i].0];
    let mut k = i;
    while k != j {
        k = (k + 1) % n;
        out.push(items[k].0);
    }
    out
}

fn inside(b: [f64; 3]) -> bool {
    b.iter().all(|&w| w > 0.0)
}

/// Bisection on a label: `lo` has label `la`, `hi` another; returns the final bracket and
/// the label at its upper end.
pub(crate) fn bisect(
    mut label: impl FnMut(f64) -> u32,
    lo: f64,
    hi: f64,
    la: u32,
    lb: u32,
) -> (f64, f64, u32) {
    let (mut lo, mut hi, mut lh) = (lo, hi, lb);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let l = label(mid);
        if l == la {
            lo = mid;
        } else {
            hi = mid;
            lh = l;
        }
    }
    (lo, hi, lh)
}

/// A root of the continuous `f` on `[lo, hi]`, where `f(lo)` and `f(hi)` (given) have
/// opposite signs (infinities allowed): Illinois false position, falling back to halving
/// when a value is infinite. Stops when `|f| <= ftol`, when the bracket is narrower than
/// `xtol`, or when it cannot shrink. Returns the final bracket.
pub(crate) fn root(
    mut f: impl FnMut(f64) -> f64,
    lo: f64,
    hi: f64,
    flo: f64,
    fhi: f64,
    xtol: f64,
    ftol: f64,
) -> (f64, f64) {
    let (mut lo, mut hi, mut flo, mut fhi) = (lo, hi, flo, fhi);
    let mut side = 0i8;
    for _ in 0..200 {
        if hi - lo <= xtol {
            break;
        }
        let mut mid = 0.5 * (lo + hi);
        if flo.is_finite() && fhi.is_finite() && flo != fhi {
            let m = (lo * fhi - hi * flo) / (fhi - flo);
            if m > lo && m < hi {
                mid = m;
            }
        }
        if !(mid > lo && mid < hi) {
            break;
        }
        let fm = f(mid);
        if fm.is_nan() {
            // No information: halve towards the end with a finite value.
            if flo.is_finite() {
                hi = mid;
            } else {
                lo = mid;
            }
            side = 0;
            continue;
        }
        if fm.abs() <= ftol {
            return (mid, mid);
        }
        if (fm < 0.0) == (flo < 0.0) {
            lo = mid;
            flo = fm;
            if side == -1 && fhi.is_finite() {
                fhi *= 0.5;
            }
            side = -1;
        } else {
            hi = mid;
            fhi = fm;
            if side == 1 && flo.is_finite() {
                flo *= 0.5;
            }
            side = 1;
        }
    }
    (lo, hi)
}

/// Whether `tris` (indices into the polygon `xy`, counter-clockwise) triangulates it
/// exactly: `n − 2` triangles, none clockwise, every polygon edge used once in its own
/// direction and every other edge twice in opposite directions.
fn valid_triangulation(tris: &[usize], xy: &[[f64; 2]]) -> bool {
    let n = xy.len();
    if tris.len() != 3 * (n - 2) {
        return false;
    }
    let mut edges: Vec<(usize, usize)> = Vec::with_capacity(tris.len());
    for t in tris.chunks_exact(3) {
        let (a, b, c) = (xy[t[0]], xy[t[1]], xy[t[2]]);
        if cross2([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]) < 0.0 {
            return false;
        }
        for k in 0..3 {
            edges.push((t[k], t[(k + 1) % 3]));
        }
    }
    edges.sort_unstable();
    if edges.windows(2).any(|w| w[0] == w[1]) {
        return false;
    }
    let has = |e: (usize, usize)| edges.binary_search(&e).is_ok();
    for &(a, b) in &edges {
        let boundary = b == (a + 1) % n;
        if boundary == has((b, a)) {
            return false;
        }
    }
    (0..n).all(|i| has((i, (i + 1) % n)))
}

/// Ear clipping of a simple counter-clockwise polygon, keeping every vertex: repeatedly
/// cut a convex corner whose triangle holds no other remaining vertex (collinear corners
/// are cut last, as zero-area ears).
fn ear_clip(xy: &[[f64; 2]]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..xy.len()).collect();
    let mut out = Vec::with_capacity(3 * xy.len());
    let orient = |a: usize, b: usize, c: usize| {
        let (p, q, r) = (xy[a], xy[b], xy[c]);
        cross2([q[0] - p[0], q[1] - p[1]], [r[0] - p[0], r[1] - p[1]])
    };
    while idx.len() > 3 {
        let m = idx.len();
        let mut cut = None;
        for strict in [true, false] {
            for i in 0..m {
                let (a, b, c) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
                let o = orient(a, b, c);
                if (strict && !(o > 0.0)) || o < 0.0 {
                    continue;
                }
                let blocked = idx.iter().any(|&v| {
                    v != a
                        && v != b
                        && v != c
                        && orient(a, b, v) >= 0.0
                        && orient(b, c, v) >= 0.0
                        && orient(c, a, v) >= 0.0
                        && o > 0.0
                });
                if !blocked {
                    cut = Some(i);
                    break;
                }
            }
            if cut.is_some() {
                break;
            }
        }
        let i = cut.unwrap_or(0);
        let (a, b, c) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
        out.extend([a, b, c]);
        idx.remove(i);
    }
    out.extend(idx);
    out
}
