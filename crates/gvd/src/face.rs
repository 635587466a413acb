//! The diagram inside one mesh face: its boundary's label sequence (corner labels and the
//! exact bisector points on its edges), then one of three exact cases — one cell, one
//! bisector curve between two cells, or branch points where three or more cells meet
//! (reduced ear by ear to branch points of three) — or, when
//! the face holds more than that, a split at the centroid into three triangles that are
//! solved the same way (the face's own edges are never split, so neighbours agree).
//!
//! The labels alone do not always tell how the bisector points connect: the same two
//! cells crossing a triangle twice pair up in two ways (a band of one cell, or two bays of
//! it), and a pairing can fit the labels but not the geometry (two branch points sharing a
//! cell, seen as one curve and a bay). So every curve is traced by exact points on
//! normals to its chords, and a pairing counts only if every normal meets the bisector
//! and every chord has the left cell on its left and the right cell on its right; the
//! triangle is split when no pairing passes. Centroid splits keep the face's edges whole,
//! so they cannot separate two curves that both run along an edge; a triangle still
//! unsolved at the depth limit is labelled by fan (not exact, counted).

use crate::eval::Eval;
use halfedge::FaceId;

/// Identity of a diagram point, shared by every piece that uses it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum PointId {
    /// A mesh vertex.
    Vertex(u32),
    /// The `i`-th bisector point of a mesh edge.
    Edge(u32, u32),
    /// A point inside a face, by the bits of its last two barycentric coordinates.
    Face(u32, u64, u64),
}

/// A point of the face with its identity.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FacePoint {
    pub bary: [f64; 3],
    pub key: PointId,
}

/// A bisector point on a segment, at parameter `s` from its start: where the nearest site
/// switches from `before` to `after`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SiteSwitch {
    pub s: f64,
    pub pt: FacePoint,
    pub before: u32,
    pub after: u32,
}

/// Largest sagitta, over its chord's length, of an arc whose points
/// [`FaceCtx::arc`] places from the winning paths alone.
const ARC_SAGITTA: f64 = 0.05;

/// Most extra samples one segment may get from [`samples`].
const MAX_EXTRA_SAMPLES: usize = 96;

/// A point of a curve being refined, in the face layout, with the curve's unit tangent
/// there and the two sites' winning paths there ([`PairModel`]), if known.
type End = ([f64; 2], Option<[f64; 2]>, Option<PairModel>);

/// `(d_a − d_b, d_a − d_c)` at a point and its Jacobian (rows: the two differences).
type Residual = ([f64; 2], [[f64; 2]; 2]);

/// A sample of a segment: parameter, nearest site, every site's candidate distance.
type Sample = (f64, u32, u32, u32);

/// Labels along a segment of length `length` for finding its label changes: the ends
/// (labels `la`, `lb`), the parameters `ts` (sorted, inside), and more where a cell could
/// lie between two samples unseen. `eval(t, out)` gives the nearest site at `t` and every
/// site's candidate distance there (`out`, by site).
///
/// A site `c` that is nearest at neither of two samples `length · Δt` apart can still be
/// nearest between them only if its distance gaps to the nearest distance at the two add
/// up to at most `2 · length · Δt` (all distances are 1-Lipschitz along the segment; a
/// site without a candidate at one sample counts a gap of 0 there). Such intervals are
/// halved, the one with the smallest ratio of gaps to bound first, down to `2^-12` of the
/// segment and at most [`MAX_EXTRA_SAMPLES`] times, so that a cell poking into the segment
/// between two samples of another, or hiding between two others, is sampled. This finds a
/// cell whose stretch of the segment is longer than its distance gap at the samples
/// around it (budget allowing); it is a search, not a proof: the candidate distances of a
/// site away from its own cell are upper bounds (pruned windows), and the same two cells
/// crossing three times between two samples are not looked for.
pub(crate) fn samples(
    ts: &[f64],
    la: u32,
    lb: u32,
    length: f64,
    mut eval: impl FnMut(f64, &mut Vec<(u32, f64)>) -> u32,
) -> Vec<(f64, u32)> {
    use std::cmp::Reverse;
    // Each sample's by-site list is a range of one buffer.
    let mut pts: Vec<Sample> = Vec::with_capacity(ts.len() + 8);
    let mut lists: Vec<(u32, f64)> = Vec::new();
    let mut buf = Vec::new();
    let keep = |pts: &mut Vec<Sample>, lists: &mut Vec<(u32, f64)>, buf: &[(u32, f64)], t, l| {
        let start = lists.len() as u32;
        lists.extend_from_slice(buf);
        pts.push((t, l, start, lists.len() as u32));
    };
    eval(0.0, &mut buf);
    keep(&mut pts, &mut lists, &buf, 0.0, la);
    for &t in ts {
        let l = eval(t, &mut buf);
        keep(&mut pts, &mut lists, &buf, t, l);
    }
    eval(1.0, &mut buf);
    keep(&mut pts, &mut lists, &buf, 1.0, lb);
    // Suspect intervals by score (gaps over bound, in [0, 1]: its bits order as the
    // value), then by their ends' indices into `pts`.
    let mut heap = std::collections::BinaryHeap::new();
    let suspect = |pts: &[Sample], lists: &[(u32, f64)], i: usize, j: usize| {
        let dt = (pts[j].0 - pts[i].0).abs();
        let list = |k: usize| &lists[pts[k].2 as usize..pts[k].3 as usize];
        (dt > 1.0 / 4096.0)
            .then(|| hidden_cell((pts[i].1, list(i)), (pts[j].1, list(j)), 2.0 * length * dt))
            .flatten()
            .map(|score| Reverse((score.to_bits(), i, j)))
    };
    for i in 0..pts.len() - 1 {
        heap.extend(suspect(&pts, &lists, i, i + 1));
    }
    let mut extra = 0;
    while extra < MAX_EXTRA_SAMPLES
        && let Some(Reverse((_, i, j))) = heap.pop()
    {
        let t = 0.5 * (pts[i].0 + pts[j].0);
        let l = eval(t, &mut buf);
        keep(&mut pts, &mut lists, &buf, t, l);
        extra += 1;
        let k = pts.len() - 1;
        heap.extend(suspect(&pts, &lists, i, k));
        heap.extend(suspect(&pts, &lists, k, j));
    }
    let mut out: Vec<(f64, u32)> = pts.into_iter().map(|(t, l, _, _)| (t, l)).collect();
    out.sort_by(|x, y| x.0.total_cmp(&y.0));
    out
}

/// How likely a site nearest at neither sample is to be nearest between them: the
/// smallest ratio of its gaps to the nearest distance at the two samples (0 where it has
/// no candidate) to `bound`, if at most 1.
fn hidden_cell(a: (u32, &[(u32, f64)]), b: (u32, &[(u32, f64)]), bound: f64) -> Option<f64> {
    let low = |s: &[(u32, f64)]| s.iter().map(|e| e.1).fold(f64::INFINITY, f64::min);
    let (da, db) = (low(a.1), low(b.1));
    if !(da.is_finite() && db.is_finite() && bound > 0.0) {
        return None;
    }
    let mut best: Option<f64> = None;
    let mut consider = |k: u32, ga: f64, gb: f64| {
        if k != a.0 && k != b.0 {
            let score = ((ga + gb) / bound).max(0.0);
            if score <= 1.0 && best.is_none_or(|s| score < s) {
                best = Some(score);
            }
        }
    };
    let (mut i, mut j) = (0, 0);
    while i < a.1.len() || j < b.1.len() {
        let ka = a.1.get(i).map_or(u32::MAX, |e| e.0);
        let kb = b.1.get(j).map_or(u32::MAX, |e| e.0);
        if ka < kb {
            consider(ka, a.1[i].1 - da, 0.0);
            i += 1;
        } else if kb < ka {
            consider(kb, 0.0, b.1[j].1 - db);
            j += 1;
        } else {
            consider(ka, a.1[i].1 - da, b.1[j].1 - db);
            i += 1;
            j += 1;
        }
    }
    best
}

/// Reverses a segment's bisector points (the same segment walked the other way).
pub(crate) fn reversed(list: &[SiteSwitch]) -> Vec<SiteSwitch> {
    list.iter()
        .rev()
        .map(|w| SiteSwitch {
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
    pub corners: [FacePoint; 3],
}

/// A branch point (Voronoi vertex) with the cells around it, counter-clockwise.
#[derive(Clone, Debug)]
pub(crate) struct RawBranch {
    pub pt: FacePoint,
    pub sites: Vec<u32>,
    pub exact: bool,
}

/// A bisector polyline with the cell on its left and on its right.
#[derive(Clone, Debug)]
pub(crate) struct RawCurve {
    pub left: u32,
    pub right: u32,
    pub pts: Vec<FacePoint>,
}

/// Everything one face contributes.
#[derive(Clone, Debug, Default)]
pub(crate) struct FaceOut {
    /// The cell that holds the whole face, as one piece with the face's corners, when no
    /// bisector enters it (then `pieces` is empty: most faces allocate nothing).
    pub whole: Option<u32>,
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
fn centroid(corners: &[FacePoint; 3]) -> [f64; 3] {
    std::array::from_fn(|j| (corners[0].bary[j] + corners[1].bary[j] + corners[2].bary[j]) / 3.0)
}

fn lerp(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    [
        a[0] + (b[0] - a[0]) * s,
        a[1] + (b[1] - a[1]) * s,
        a[2] + (b[2] - a[2]) * s,
    ]
}

/// The length of `(x, y)`: `sqrt(x² + y²)`, several times cheaper than `f64::hypot`, as
/// `ich` computes its distances (squares overflow only for coordinates beyond 1e150).
fn norm(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}

/// Removes repeats of a cyclic sequence: consecutive equal entries, and the last entries
/// equal to the first.
fn dedup_cyclic(seq: &mut Vec<u32>) {
    seq.dedup();
    while seq.len() > 1 && seq.first() == seq.last() {
        seq.pop();
    }
}

fn cross2(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

impl FaceCtx<'_, '_> {
    pub fn face_key(&self, bary: [f64; 3]) -> PointId {
        PointId::Face(self.f.0, bary[1].to_bits(), bary[2].to_bits())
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
    pub fn segment_switches(
        &mut self,
        a: FacePoint,
        la: u32,
        b: FacePoint,
        lb: u32,
    ) -> Vec<SiteSwitch> {
        let n = self.samples.max(1);
        let (pa, pb) = (self.to2d(a.bary), self.to2d(b.bary));
        let length = norm(pb[0] - pa[0], pb[1] - pa[1]);
        let ts: Vec<f64> = (1..n).map(|i| i as f64 / n as f64).collect();
        let f = self.f;
        let ev = &mut *self.ev;
        let pts = samples(&ts, la, lb, length, |t, out| {
            ev.sites(f, lerp(a.bary, b.bary, t), out)
        });
        let mut out = Vec::new();
        for w in pts.windows(2) {
            self.find(a.bary, b.bary, w[0].0, w[1].0, w[0].1, w[1].1, &mut out);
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
        out: &mut Vec<SiteSwitch>,
    ) {
        let (mut lo, mut la) = (lo, la);
        for _ in 0..64 {
            if la == lb {
                return;
            }
            let (l, h, lab) = self.switch_on_segment(a, b, lo, hi, la, lb);
            let s = 0.5 * (l + h);
            let bary = lerp(a, b, s);
            out.push(SiteSwitch {
                s,
                pt: FacePoint {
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

    /// Stretches of the face's sides where the edge's cell ties with the cell just inside
    /// this face: a bisector lying on mesh edges (two sites mirror images across their
    /// line, as at a symmetric corner of a flat grid, or along a chain of grid diagonals).
    /// The edge's envelope gives such a stretch to one of the two (the other's distance
    /// equals it to rounding), which is right for the face on that one's side and leaves
    /// the other face a cell of zero width along its side that no split can separate.
    ///
    /// Every arc of a side (between two consecutive points of it: corners and bisector
    /// points) whose cell `x` differs from the nearest site `y` just inside the face
    /// (probed 1e-4 of the way from the arc's middle to the face's centroid), with `x` and
    /// `y` tied to the tie tolerance at the arc's middle and quarters, is given to `y`
    /// here; the neighbour across keeps `x`. Then each bisector point of a side separates
    /// its new cells in this face and its old ones across the edge: where those are three
    /// or more, it is a Voronoi vertex on the edge (a branch point, the cells in
    /// counter-clockwise order); where it is left with one cell on both sides here, it
    /// stays a point of this face's boundary (shared with the pieces across). A corner
    /// takes the cell of the arc after it; where the arc before it now ends in another,
    /// the bisector between the two leaves the edge at that vertex, and a bisector point
    /// at the corner is added to the end of the side before it. Called once, on the whole
    /// face (its sides are mesh edges) with a corner on an edge where two sites have paths
    /// of the same function ([`crate::edge::switches`]), which a tie needs; every arc of
    /// its three sides is looked at (a tie along one edge reaches the faces around its
    /// ends).
    pub fn resolve_edge_ties(
        &mut self,
        corners: &[FacePoint; 3],
        labels: &mut [u32; 3],
        edges: &mut [Vec<SiteSwitch>; 3],
    ) {
        let centre = centroid(corners);
        let mut changed = false;
        let mut new: [Vec<u32>; 3] = Default::default();
        for k in 0..3 {
            let side = &edges[k];
            let n = side.len();
            let point = |j: usize| match j {
                0 => corners[k].bary,
                j if j > n => corners[(k + 1) % 3].bary,
                j => side[j - 1].pt.bary,
            };
            for j in 0..=n {
                let x = if j == 0 { labels[k] } else { side[j - 1].after };
                let (a, b) = (point(j), point(j + 1));
                let mut cell = x;
                if x != crate::UNREACHED {
                    let mid = lerp(a, b, 0.5);
                    let y = self.label(lerp(mid, centre, 1e-4));
                    if y != x
                        && y != crate::UNREACHED
                        && [0.25, 0.5, 0.75].iter().all(|&t| {
                            let d = self.ev.difference(self.f, lerp(a, b, t), x, y);
                            d.abs() <= self.tie_tol && self.ev.last_is_tie(self.tie_tol)
                        })
                    {
                        cell = y;
                        changed = true;
                    }
                }
                new[k].push(cell);
            }
        }
        if !changed {
            return;
        }
        for k in 0..3 {
            for (i, w) in edges[k].iter_mut().enumerate() {
                let (na, nb) = (new[k][i], new[k][i + 1]);
                if (na, nb) == (w.before, w.after) {
                    continue;
                }
                // Counter-clockwise around the point, from straight ahead along the side:
                // this face's cell after it, before it, then across the edge before, after.
                let mut ring = vec![nb, na, w.before, w.after];
                dedup_cyclic(&mut ring);
                let mut distinct = ring.clone();
                distinct.sort_unstable();
                distinct.dedup();
                if ring.len() >= 3
                    && distinct.len() == ring.len()
                    && !ring.contains(&crate::UNREACHED)
                {
                    self.out.branches.push(RawBranch {
                        pt: w.pt,
                        sites: ring,
                        exact: true,
                    });
                }
                (w.before, w.after) = (na, nb);
            }
        }
        for k in 0..3 {
            labels[k] = new[k][0];
        }
        for k in 0..3 {
            let prev = (k + 2) % 3;
            let arriving = new[prev].last().copied().unwrap_or(labels[k]);
            if arriving != labels[k] {
                edges[prev].push(SiteSwitch {
                    s: 1.0,
                    pt: corners[k],
                    before: arriving,
                    after: labels[k],
                });
            }
        }
    }

    /// Solves one triangle of the face: `corners` counter-clockwise with their labels,
    /// `edges[k]` the bisector points of the side `corners[k] -> corners[k+1]`.
    pub fn triangle(
        &mut self,
        corners: [FacePoint; 3],
        labels: [u32; 3],
        edges: [Vec<SiteSwitch>; 3],
        depth: u32,
    ) {
        // The boundary walked counter-clockwise: (point, label of the arc after it,
        // switch index or None for a corner).
        let mut items: Vec<(FacePoint, u32, bool)> =
            Vec::with_capacity(3 + edges.iter().map(Vec::len).sum::<usize>());
        let mut consistent = true;
        for k in 0..3 {
            items.push((corners[k], labels[k], false));
            let mut cur = labels[k];
            for w in &edges[k] {
                if w.before != cur {
                    consistent = false;
                }
                // A bisector point with the same cell on both sides (left so by
                // `resolve_edge_ties`) is a point of the boundary, not a switch.
                items.push((w.pt, w.after, w.before != w.after));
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
        if simple {
            let m = switches.len();
            // before/after labels of each switch, in boundary order.
            let lab: Vec<(u32, u32)> = (0..m)
                .map(|n| {
                    let prev = switches[(n + m - 1) % m];
                    (items[prev].1, items[switches[n]].1)
                })
                .collect();
            // Where the labels allow several pairings, the first whose curves can be
            // traced and pass the chord checks.
            for (partner, unmatched) in &match_switches(&lab) {
                if self.curves_and_branch(&items, &switches, &corners, &lab, partner, unmatched) {
                    return;
                }
            }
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
        let centre = FacePoint {
            bary: cb,
            key: self.face_key(cb),
        };
        let ring: Vec<FacePoint> = items.iter().map(|it| it.0).collect();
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
        dedup_cyclic(&mut seq);
        if seq.len() >= 3 {
            self.out.branches.push(RawBranch {
                pt: FacePoint {
                    bary: cb,
                    key: self.face_key(cb),
                },
                sites: seq,
                exact: false,
            });
        }
    }

    /// Works out the bisector network inside the triangle from its boundary and one
    /// pairing of its bisector points ([`match_switches`]): paired points are joined by
    /// curves; the rest, three or more, meet in a network of branch points and inner
    /// bisectors ([`FaceCtx::reduce`]: each branch point a true tie of its three cells as
    /// the nearest sites, the empty-circle test). Then
    /// traces every curve, checks its chords (the left cell just left of each midpoint,
    /// the right cell just right of it) and walks the regions. `false`, with nothing
    /// added to the output, when the boundary does not fit these patterns or a curve does
    /// not check out (the caller tries another pairing or splits the triangle).
    #[allow(clippy::too_many_arguments)]
    fn curves_and_branch(
        &mut self,
        items: &[(FacePoint, u32, bool)],
        switches: &[usize],
        corners: &[FacePoint; 3],
        lab: &[(u32, u32)],
        partner: &[Option<usize>],
        unmatched: &[usize],
    ) -> bool {
        // All or nothing: a failed attempt leaves no pieces or curves behind.
        let (np, nc, nb) = (
            self.out.pieces.len(),
            self.out.curves.len(),
            self.out.branches.len(),
        );
        let ok = self.curves_and_branch_inner(items, switches, corners, lab, partner, unmatched);
        if !ok {
            self.out.pieces.truncate(np);
            self.out.curves.truncate(nc);
            self.out.branches.truncate(nb);
        }
        ok
    }

    #[allow(clippy::too_many_arguments)]
    fn curves_and_branch_inner(
        &mut self,
        items: &[(FacePoint, u32, bool)],
        switches: &[usize],
        corners: &[FacePoint; 3],
        lab: &[(u32, u32)],
        partner: &[Option<usize>],
        unmatched: &[usize],
    ) -> bool {
        let m = switches.len();
        let u = unmatched;
        let k = u.len();
        if k == 1 || k == 2 {
            return false;
        }
        if k > 0 && !(0..k).all(|i| lab[u[(i + 1) % k]].0 == lab[u[i]].1) {
            return false;
        }
        // Nodes: switches 0..m, then branch points m, m + 1, ...
        let mut branches: Vec<(FacePoint, Vec<u32>)> = Vec::new();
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
        if k > 0 && !self.reduce(u, lab, &pt, m, corners, &mut branches, &mut links) {
            return false;
        }
        let node_pt = |n: usize, branches: &[(FacePoint, Vec<u32>)]| {
            if n < m { pt(n) } else { branches[n - m].0 }
        };
        // Trace every curve, and check each chord: just left of its midpoint (by a
        // thousandth of its length, at least 4 chord tolerances, beyond the curve's
        // distance from the chord) the nearest site must not be the right-hand cell, nor
        // the left-hand one just right of it. A chord that jumps across a cell (a curve
        // joined to the wrong partner, or traced onto another branch) has the same cell on
        // both sides and fails; a third cell there (near a branch point) is allowed.
        let mut traced: Vec<Vec<FacePoint>> = Vec::with_capacity(links.len());
        let mut curves = Vec::with_capacity(links.len());
        for &(a, b, left, right) in &links {
            let (p, q) = (node_pt(a, &branches), node_pt(b, &branches));
            let Some(c) = self.curve(p, q, left, right, corners) else {
                return false;
            };
            let mut pts = Vec::with_capacity(c.pts.len() + 2);
            pts.push(p);
            pts.extend(c.pts.iter().copied());
            pts.push(q);
            // Segments inside an arc were checked with it.
            let mut runs = c.checked.iter().peekable();
            for (i, w) in pts.windows(2).enumerate() {
                while runs.next_if(|r| r.1 <= i).is_some() {}
                if runs.peek().is_some_and(|r| r.0 <= i) {
                    continue;
                }
                let (u, v) = (self.to2d(w[0].bary), self.to2d(w[1].bary));
                let d = [v[0] - u[0], v[1] - u[1]];
                let len = norm(d[0], d[1]);
                if !(len > 0.0) {
                    continue;
                }
                let mid = [0.5 * (u[0] + v[0]), 0.5 * (u[1] + v[1])];
                if !self.sides_hold(mid, d, len, left, right) {
                    return false;
                }
            }
            curves.push(RawCurve { left, right, pts });
            traced.push(c.pts);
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
            let mut poly: Vec<FacePoint> = Vec::new();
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
            let exact = self.is_tie(&x, &sites);
            self.out.branches.push(RawBranch {
                pt: x,
                sites,
                exact,
            });
        }
        true
    }

    /// The bisector network of the unpaired bisector points `u` (in boundary order, each
    /// from the cell before it to the one after, those cells chaining around): the cells
    /// after them form a polygon, reduced one step at a time to nothing. A cell `B`
    /// between two nodes `A | B` and `B | A` is a bay: the two are joined by a curve and
    /// the `A`s merge. Otherwise three consecutive cells `A, B, C` (all distinct then) whose
    /// branch point solves exactly inside the triangle — a true tie of the three as the
    /// nearest sites, so a vertex of the diagram, and with `B` bordering only `A` and `C`
    /// an ear of the network — take their two nodes there and leave the branch point as
    /// the node `A | C` in their place. The last three cells meet at one branch point.
    /// Branch points and curves go to `branches` (node `m + i`) and `links`; `false` when
    /// no ear solves.
    #[allow(clippy::too_many_arguments)]
    fn reduce(
        &mut self,
        u: &[usize],
        lab: &[(u32, u32)],
        pt: &dyn Fn(usize) -> FacePoint,
        m: usize,
        corners: &[FacePoint; 3],
        branches: &mut Vec<(FacePoint, Vec<u32>)>,
        links: &mut Vec<(usize, usize, u32, u32)>,
    ) -> bool {
        // The polygon: (node, its point, cell before it, cell after it).
        let mut poly: Vec<(usize, FacePoint, u32, u32)> =
            u.iter().map(|&n| (n, pt(n), lab[n].0, lab[n].1)).collect();
        // Ears that did not solve, by their two nodes (they stay the same until one of the
        // nodes is replaced).
        let mut failed: Vec<(usize, usize)> = Vec::new();
        let mut guard = 0;
        while poly.len() >= 2 {
            guard += 1;
            if guard > 4 * u.len() + 4 {
                return false;
            }
            let len = poly.len();
            // A bay: nodes A | B and B | A next to each other.
            if let Some(i) = (0..len).find(|&i| {
                let (p, q) = (&poly[i], &poly[(i + 1) % len]);
                p.2 == q.3 && p.3 == q.2
            }) {
                let j = (i + 1) % len;
                links.push((poly[i].0, poly[j].0, poly[i].2, poly[i].3));
                let (hi, lo) = (i.max(j), i.min(j));
                poly.remove(hi);
                poly.remove(lo);
                continue;
            }
            if len == 3 {
                let sites: Vec<u32> = poly.iter().map(|p| p.3).collect();
                let start: Vec<FacePoint> = poly.iter().map(|p| p.1).collect();
                let Some(x) = self.branch(&start, &sites, corners) else {
                    return false;
                };
                branches.push((x, sites));
                for p in &poly {
                    links.push((p.0, m + branches.len() - 1, p.2, p.3));
                }
                return true;
            }
            // An ear: nodes A | B and B | C next to each other.
            let mut done = false;
            for i in 0..len {
                let j = (i + 1) % len;
                let (p, q) = (poly[i], poly[j]);
                if failed.contains(&(p.0, q.0)) {
                    continue;
                }
                let sites = [p.2, p.3, q.3];
                let Some(x) = self.branch(&[p.1, q.1], &sites, corners) else {
                    failed.push((p.0, q.0));
                    continue;
                };
                branches.push((x, sites.to_vec()));
                let node = m + branches.len() - 1;
                links.push((p.0, node, p.2, p.3));
                links.push((q.0, node, q.2, q.3));
                poly[i] = (node, x, p.2, q.3);
                poly.remove(j);
                done = true;
                break;
            }
            if !done {
                return false;
            }
        }
        true
    }

    fn split(
        &mut self,
        corners: [FacePoint; 3],
        labels: [u32; 3],
        edges: [Vec<SiteSwitch>; 3],
        depth: u32,
    ) {
        self.out.splits += 1;
        let mb = centroid(&corners);
        let m = FacePoint {
            bary: mb,
            key: self.face_key(mb),
        };
        let lm = self.label(mb);
        let spokes: Vec<Vec<SiteSwitch>> = (0..3)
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
    fn tri_bary(&self, corners: &[FacePoint; 3], x: [f64; 2]) -> [f64; 3] {
        let a = self.to2d(corners[0].bary);
        let b = self.to2d(corners[1].bary);
        let c = self.to2d(corners[2].bary);
        let area = cross2([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
        let wa = cross2([b[0] - x[0], b[1] - x[1]], [c[0] - x[0], c[1] - x[1]]) / area;
        let wb = cross2([c[0] - x[0], c[1] - x[1]], [a[0] - x[0], a[1] - x[1]]) / area;
        [wa, wb, 1.0 - wa - wb]
    }

    /// Triangulates a polygon of face points (counter-clockwise) into pieces of `cell`.
    fn polygon(&mut self, poly: &[FacePoint], cell: u32) {
        // Drop repeated consecutive points (a switch exactly at a corner).
        let mut pts: Vec<FacePoint> = Vec::with_capacity(poly.len());
        for p in poly {
            if pts.last().is_none_or(|q: &FacePoint| q.key != p.key) {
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
                match merged_triangulation(&xy) {
                    Some(t) => tris = t,
                    None => self.out.approximate += 1,
                }
            }
        }
        self.out.pieces.reserve(tris.len() / 3);
        for t in tris.chunks_exact(3) {
            self.out.pieces.push(RawPiece {
                cell,
                corners: [pts[t[0]], pts[t[1]], pts[t[2]]],
            });
        }
    }

    /// Interior points of the bisector of cells `a` (left) and `b` (right) from `p` to
    /// `q`, refined until every chord is within the tolerance of the curve; `None` when
    /// the refinement cannot follow one bisector curve from `p` to `q` (a normal to a
    /// chord that meets no `a | b` bisector inside the triangle: the two points are not
    /// on one curve there).
    fn curve(
        &mut self,
        p: FacePoint,
        q: FacePoint,
        a: u32,
        b: u32,
        tri: &[FacePoint; 3],
    ) -> Option<Trace> {
        let mut out = Trace::default();
        let f = self.f;
        let end = |ctx: &mut Self, x: FacePoint| {
            ctx.ev.difference(f, x.bary, a, b);
            let y = ctx.to2d(x.bary);
            (
                y,
                ctx.ev.last_tangent(a, b),
                ctx.ev.last_pair_model(a, b, y),
            )
        };
        let (p2, q2) = (end(self, p), end(self, q));
        self.refine(p2, q2, a, b, tri, 0, &mut out).then_some(out)
    }

    /// One step of [`FaceCtx::curve`]: the bisector point on the normal through the
    /// chord's midpoint, then both halves; `false` when the curve cannot be followed.
    #[allow(clippy::too_many_arguments)]
    fn refine(
        &mut self,
        (p, tp, mp): End,
        (q, tq, mq): End,
        a: u32,
        b: u32,
        tri: &[FacePoint; 3],
        depth: u32,
        out: &mut Trace,
    ) -> bool {
        // A hyperbola arc is within tolerance of its chord after a few halvings; the caps
        // only bound the work at a kink of the curve (where two windows of a site meet).
        if depth > 16 || out.pts.len() > 512 {
            return true;
        }
        let m = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
        let d = [q[0] - p[0], q[1] - p[1]];
        let len = norm(d[0], d[1]);
        // A chord no longer than the tolerance is within it of anything between its ends
        // (and too short for a normal search: switches a rounding apart at a corner).
        if !(len > self.chord_tol) {
            return true;
        }
        let n = [-d[1] / len, d[0] / len];
        // Where the normal line through m leaves the triangle.
        let (mut s0, mut s1) = (f64::NEG_INFINITY, f64::INFINITY);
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
        // The midpoint of a chord along a side of the triangle can land a rounding outside.
        if !(s0 <= 1e-9 * len && s1 >= -1e-9 * len) {
            return false;
        }
        let (s0, s1) = (s0.min(0.0), s1.max(0.0));
        // The bisector point on the normal within a chord's length of m; failing that,
        // within four (across a sharp kink, where a site's windows change, the curve's
        // corner can lie farther from the chord than the chord is long).
        let mut found = None;
        let mut last = None;
        for reach in [1.0, 4.0] {
            let range = (s0.max(-reach * len), s1.min(reach * len));
            if last == Some(range) {
                break;
            }
            last = Some(range);
            // The chord's ends' winning paths are tried first within a chord's length.
            let models = if reach == 1.0 { [mp, mq] } else { [None, None] };
            found = self.normal_root(m, n, len, range, a, b, models);
            if found.is_some() {
                break;
            }
        }
        let at = |s: f64| [m[0] + n[0] * s, m[1] + n[1] * s];
        let Some((lo, hi)) = found else {
            return false;
        };
        let s = 0.5 * (lo + hi);
        let x = at(s);
        let tx = self.ev.last_tangent(a, b);
        let mx = self.ev.last_pair_model(a, b, x);
        if s.abs() <= self.chord_tol {
            // The curve passes within tolerance of the chord's midpoint. A curve that
            // crosses its chord there, or bends away from it nearer an end (at a kink where
            // a site's windows change, or an inflection), strays from it elsewhere, so the
            // chord is kept only when the curve's tangents at x and at both ends (normal to
            // the difference of the two sites' gradients) are along the chord: within 4
            // tolerances over its length at x, 8 at the ends (an arc's end tangents turn
            // about 4 sagittas over its length from its chord).
            let u = [d[0] / len, d[1] / len];
            let within = |t: Option<[f64; 2]>, k: f64| {
                t.is_none_or(|t| {
                    t[0] * u[0] + t[1] * u[1] > 0.0
                        && cross2(t, u).abs() * len <= k * self.chord_tol
                })
            };
            if within(tx, 4.0) && within(tp, 8.0) && within(tq, 8.0) {
                return true;
            }
        }
        if let (Some(mp), Some(mq)) = (mp, mq)
            && let Some(k) = self.kink((a, b), p, mp, q, mq, len, tri)
        {
            // The chord needs refining, and one site's winning path differs between its
            // ends: the curve is the bisector of the paths winning at p up to the corner,
            // and of those winning at q after it, each side refined on its own paths.
            let bary = self.to_bary(k.x);
            let kp = (k.x, Some(k.tangents[0]), Some(k.models[0]));
            let kq = (k.x, Some(k.tangents[1]), Some(k.models[1]));
            if !self.refine((p, tp, Some(mp)), kp, a, b, tri, depth + 1, out) {
                return false;
            }
            out.pts.push(FacePoint {
                bary,
                key: self.face_key(bary),
            });
            return self.refine(kq, (q, tq, Some(mq)), a, b, tri, depth + 1, out);
        }
        if let (Some(m0), Some(m1), Some(m2)) = (mp, mq, mx)
            && s.abs() <= ARC_SAGITTA * len
            && m1.same_as(&m0, self.scale())
            && m2.same_as(&m0, self.scale())
            && self.arc((a, b), (p, x, q), m0, tri, out)
        {
            return true;
        }
        if !self.refine((p, tp, mp), (x, tx, mx), a, b, tri, depth + 1, out) {
            return false;
        }
        let bary = self.to_bary(x);
        out.pts.push(FacePoint {
            bary,
            key: self.face_key(bary),
        });
        self.refine((x, tx, mx), (q, tq, mq), a, b, tri, depth + 1, out)
    }

    /// The check of every chord (direction `d`, length `len`) of a curve with cell `left` on its left and
    /// `right` on its right, at `at` (the chord's midpoint, or the curve's point over it):
    /// just left of it, by a thousandth of the chord's length and at least 4 chord
    /// tolerances, the nearest site must not be `right`, nor `left` just right of it.
    /// Points outside the face are not checked.
    fn sides_hold(&mut self, at: [f64; 2], d: [f64; 2], len: f64, left: u32, right: u32) -> bool {
        let off = (1e-3 * len).max(4.0 * self.chord_tol);
        let nl = [at[0] - d[1] / len * off, at[1] + d[0] / len * off];
        let nr = [at[0] + d[1] / len * off, at[1] - d[0] / len * off];
        let (bl, br) = (self.to_bary(nl), self.to_bary(nr));
        if bl.iter().chain(&br).any(|&w| w < 0.0) {
            return true;
        }
        !(self.label(bl) == right || self.label(br) == left)
    }

    /// The `a | b` bisector from `p` through `x` to `q` where the same two paths win at
    /// all three (`model`): the curve is that pair's tie (a line or a hyperbola branch),
    /// so its points to the chord tolerance are roots of the model on normals to chords,
    /// found without evaluating the field; each is then checked by one evaluation (the
    /// model's difference vanishes on the true candidates there and the two sites tie as
    /// the nearest), and the sides at `x` by the labels a little off the curve, as every
    /// chord is checked ([`FaceCtx::curves_and_branch`]), once for the whole arc. `false`,
    /// adding nothing, when a point fails (another path of a site wins somewhere along
    /// it, or the arc leaves the triangle): the caller refines as for any chord.
    fn arc(
        &mut self,
        (a, b): (u32, u32),
        (p, x, q): ([f64; 2], [f64; 2], [f64; 2]),
        model: PairModel,
        tri: &[FacePoint; 3],
        out: &mut Trace,
    ) -> bool {
        let mut pts: Vec<[f64; 2]> = Vec::new();
        if !(self.densify(model, p, x, 0, &mut pts) && {
            pts.push(x);
            self.densify(model, x, q, 0, &mut pts)
        }) {
            return false;
        }
        // The model's roots are exact to rounding, so the true candidates' difference there
        // is rounding too, which grows with the distances: far below the ties' tolerance.
        let ftol = 1e-3 * self.tie_tol;
        let mut barys = Vec::with_capacity(pts.len());
        for &y in &pts {
            if self.tri_bary(tri, y).iter().any(|&w| w < -1e-12) {
                return false;
            }
            let by = self.to_bary(y);
            if by.iter().any(|&w| w < -1e-12) {
                return false;
            }
            let g = self.ev.difference(self.f, by, a, b);
            if !(g.abs() <= ftol && self.ev.last_is_tie(self.tie_tol)) {
                return false;
            }
            barys.push(by);
        }
        // The sides, just off the curve at x across the chord p -> q.
        let d = [q[0] - p[0], q[1] - p[1]];
        if !self.sides_hold(x, d, norm(d[0], d[1]), a, b) {
            return false;
        }
        // Indices in the curve's points (its start first): p is the last point so far.
        let first = out.pts.len();
        for by in barys {
            out.pts.push(FacePoint {
                bary: by,
                key: self.face_key(by),
            });
        }
        out.checked.push((first, out.pts.len() + 1));
        true
    }

    /// The model's curve between its points `u` and `v`: the root on the normal through the
    /// chord's midpoint, then both halves, until the curve is within the chord tolerance
    /// of the midpoint; the interior points into `pts` in order. `false` where the normal
    /// meets no root within half a chord or the halving goes deeper than 24 levels.
    fn densify(
        &self,
        model: PairModel,
        u: [f64; 2],
        v: [f64; 2],
        depth: u32,
        pts: &mut Vec<[f64; 2]>,
    ) -> bool {
        let d = [v[0] - u[0], v[1] - u[1]];
        let len = norm(d[0], d[1]);
        if !(len > self.chord_tol) {
            return true;
        }
        if depth > 24 {
            return false;
        }
        let m = [0.5 * (u[0] + v[0]), 0.5 * (u[1] + v[1])];
        let n = [-d[1] / len, d[0] / len];
        let Some(s) = model.root_on_line(m, n, -0.5 * len, 0.5 * len) else {
            return false;
        };
        if s.abs() <= self.chord_tol {
            return true;
        }
        let y = [m[0] + n[0] * s, m[1] + n[1] * s];
        if !self.densify(model, u, y, depth + 1, pts) {
            return false;
        }
        pts.push(y);
        self.densify(model, y, v, depth + 1, pts)
    }

    /// Where the `a | b` bisector between the chord ends `p` and `q` bends because one
    /// site's winning path changes there: `mp` and `mq` are the paths winning at the two
    /// ends, and when exactly one site's differs, the curve's corner is the tie of the
    /// three paths (that site's two and the other site's one), solved in closed form by
    /// Newton on the three frozen paths. Accepted only inside the triangle, between the
    /// ends along the chord and within a chord's length of it, where one evaluation finds
    /// both sites' candidate distances equal to the three paths' common value (so no
    /// other path of either site is shorter there), the two sites nearest, and the curve
    /// on either side of the corner running from `p` towards `q`; `None` otherwise (the
    /// caller refines at the chord's midpoint as for any chord).
    #[allow(clippy::too_many_arguments)]
    fn kink(
        &mut self,
        (a, b): (u32, u32),
        p: [f64; 2],
        mp: PairModel,
        q: [f64; 2],
        mq: PairModel,
        len: f64,
        tri: &[FacePoint; 3],
    ) -> Option<Kink> {
        let scale = self.scale();
        let same = |x: ([f64; 2], f64), y: ([f64; 2], f64)| same_path(x, y, scale);
        let frozen = |(s, sigma): ([f64; 2], f64)| Frozen { s, sigma };
        // The changing site's two paths first, then the other site's.
        let (fz, a_changes) = match (same(mp.a, mq.a), same(mp.b, mq.b)) {
            (false, true) => ([frozen(mp.a), frozen(mq.a), frozen(mp.b)], true),
            (true, false) => ([frozen(mp.b), frozen(mq.b), frozen(mp.a)], false),
            _ => return None,
        };
        let m = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
        let x = if fz
            .iter()
            .all(|f| (f.sigma - fz[0].sigma).abs() <= 1e-12 * scale)
        {
            // Three paths with the same offset tie at their sources' circumcentre.
            circumcentre(fz.map(|f| f.s))?
        } else if let Some(ray) = continuation(fz[0], fz[1], scale) {
            // One path goes on straight through the other's origin: they tie all along
            // the ray beyond it (a tangency, where Newton crawls), so the corner is where
            // the ray meets the bisector.
            let model = PairModel {
                a: (fz[0].s, fz[0].sigma),
                b: (fz[2].s, fz[2].sigma),
            };
            let reach = norm(m[0] - ray.0[0], m[1] - ray.0[1]) + 2.0 * len;
            let t = model.root_on_line(ray.0, ray.1, 0.0, reach)?;
            [ray.0[0] + t * ray.1[0], ray.0[1] + t * ray.1[1]]
        } else {
            frozen_newton(&fz, m, len)?
        };
        let u = [(q[0] - p[0]) / len, (q[1] - p[1]) / len];
        let r = [x[0] - p[0], x[1] - p[1]];
        let along = r[0] * u[0] + r[1] * u[1];
        if !(along > 0.0 && along < len && cross2(u, r).abs() <= len) {
            return None;
        }
        if self.tri_bary(tri, x).iter().any(|&w| w < -1e-9) {
            return None;
        }
        let bary = self.to_bary(x);
        if bary.iter().any(|&w| w < -1e-12) {
            return None;
        }
        // One evaluation: both sites' candidates are the three paths' common value.
        let value = fz[0].at(x).0;
        self.ev.difference(self.f, bary, a, b);
        let (da, db) = self.ev.last_pair_distances();
        let tol = self.tie_tol;
        if !((da - value).abs() <= tol && (db - value).abs() <= tol && self.ev.last_is_tie(tol)) {
            return None;
        }
        // The curve's tangent on each side (normal to the difference of the winning
        // paths' gradients, `a` on its left), both running from p towards q.
        let tangent = |ga: [f64; 2], gb: [f64; 2]| {
            let n = [ga[0] - gb[0], ga[1] - gb[1]];
            let l = norm(n[0], n[1]);
            (l > 0.0).then(|| [-n[1] / l, n[0] / l])
        };
        let g: [[f64; 2]; 3] = std::array::from_fn(|i| fz[i].at(x).1);
        let (before, after) = if a_changes {
            (tangent(g[0], g[2])?, tangent(g[1], g[2])?)
        } else {
            (tangent(g[2], g[0])?, tangent(g[2], g[1])?)
        };
        let forward = |t: [f64; 2]| t[0] * u[0] + t[1] * u[1] > 0.0;
        if !(forward(before) && forward(after)) {
            return None;
        }
        // A chord tolerance back along the curve and on along it, the paths that win at
        // p and at q must win (a window's light cone can end between p and the corner
        // without any tie: another path of the site takes over there, and the three paths'
        // tie alone would not show it). A stretch shorter than that moves the curve by
        // less than the tolerance.
        let step = self.chord_tol;
        for (t, sign, model) in [(before, -1.0, mp), (after, 1.0, mq)] {
            let y = [x[0] + sign * step * t[0], x[1] + sign * step * t[1]];
            let by = self.to_bary(y);
            if by.iter().any(|&w| w < -1e-12) {
                return None;
            }
            self.ev.difference(self.f, by, a, b);
            let here = self.ev.last_pair_model(a, b, y)?;
            if !(here.same_as(&model, scale) && self.ev.last_is_tie(tol)) {
                return None;
            }
        }
        Some(Kink {
            x,
            tangents: [before, after],
            models: [mp, mq],
        })
    }

    /// The `a | b` bisector point on the line `m + s·n` for `s` in `range` (which holds
    /// 0) where the curve from the chord's start to its end crosses it: `n` is the chord's
    /// left normal, so the curve, with `a` on its left, crosses from the start's side to
    /// the end's there (its tangent, normal to the difference of the two gradients, points
    /// along the chord); a crossing the other way belongs to the curve beyond an end (at a
    /// sharp kink it can be the nearer one). First false position on `d_a − d_b` from `m`
    /// to the end of opposite sign, its root counting only if a and b tie there as the
    /// nearest sites (a candidate pruned away can fake a sign change); else the `a | b`
    /// label changes among 16 samples, nearest `m` first, bisected. Before all that, the
    /// tie of the paths that win at the chord's ends (`models`, closed form), where the
    /// line crosses it once in `range`, is the root when one evaluation there finds the
    /// same conditions met (`d_a − d_b` within the root tolerance of zero, a true tie as
    /// the nearest sites, the crossing in the chord's direction): along a bisector the
    /// winning paths seldom change, so one evaluation usually does instead of four or
    /// more. Returns the final bracket on `s`, with the last evaluation at its middle.
    #[allow(clippy::too_many_arguments)]
    fn normal_root(
        &mut self,
        m: [f64; 2],
        n: [f64; 2],
        len: f64,
        range: (f64, f64),
        a: u32,
        b: u32,
        models: [Option<PairModel>; 2],
    ) -> Option<(f64, f64)> {
        let (s0, s1) = range;
        let at = |s: f64| [m[0] + n[0] * s, m[1] + n[1] * s];
        let f = self.f;
        let g = |ctx: &mut Self, s: f64| -> f64 {
            let bary = ctx.to_bary(at(s));
            ctx.ev.difference(f, bary, a, b)
        };
        // The chord's direction, and whether the curve at the last evaluation crosses the
        // normal along it.
        let along = [n[1], -n[0]];
        let forward = |ctx: &Self| {
            ctx.ev
                .last_tangent(a, b)
                .is_none_or(|t| t[0] * along[0] + t[1] * along[1] > 0.0)
        };
        let ftol = 1e-5 * self.tie_tol;
        for (i, model) in models.iter().enumerate() {
            let Some(model) = model else { continue };
            if i == 1 && models[0].is_some_and(|m0| m0 == *model) {
                continue;
            }
            if let Some(sm) = model.root_on_line(m, n, s0, s1) {
                let gs = g(self, sm);
                if gs.abs() <= ftol && self.ev.last_is_tie(self.tie_tol) && forward(self) {
                    return Some((sm, sm));
                }
            }
        }
        let g0 = g(self, s0);
        let g1 = g(self, s1);
        let gm = g(self, 0.0);
        if gm == 0.0 {
            if self.ev.last_is_tie(self.tie_tol) && forward(self) {
                return Some((0.0, 0.0));
            }
        } else {
            let bracket = if gm.signum() != g0.signum() && !g0.is_nan() {
                Some((s0, 0.0, g0, gm))
            } else if gm.signum() != g1.signum() && !g1.is_nan() {
                Some((0.0, s1, gm, g1))
            } else {
                None
            };
            if let Some((mut lo, mut hi, mut glo, mut ghi)) = bracket {
                let xtol = 1e-15 * len;
                // The two sites' paths that win at m, as exact distance functions along the
                // normal: where they tie is the root when the same paths win there, which
                // one evaluation checks; otherwise it still narrows the bracket.
                let mut found = None;
                let model = self.ev.last_pair_model(a, b, m);
                if let Some(sm) = model.and_then(|p| p.root_on_line(m, n, lo, hi)) {
                    let gs = g(self, sm);
                    if gs.abs() <= ftol {
                        found = Some((sm, sm));
                    } else if !gs.is_nan() {
                        if (gs < 0.0) == (glo < 0.0) {
                            (lo, glo) = (sm, gs);
                        } else {
                            (hi, ghi) = (sm, gs);
                        }
                    }
                }
                let (lo, hi) = found.unwrap_or_else(|| {
                    let (lo, hi) = root(|t| g(self, t), lo, hi, glo, ghi, xtol, ftol);
                    g(self, 0.5 * (lo + hi));
                    (lo, hi)
                });
                if self.ev.last_is_tie(self.tie_tol) && forward(self) {
                    return Some((lo, hi));
                }
            }
        }
        let k = 16;
        let ss: Vec<f64> = (0..=k)
            .map(|i| s0 + (s1 - s0) * i as f64 / k as f64)
            .collect();
        let labels: Vec<u32> = ss
            .iter()
            .map(|&t| self.label(self.to_bary(at(t))))
            .collect();
        let mut changes: Vec<(f64, usize)> = (0..k)
            .filter(|&i| {
                let pair = (labels[i], labels[i + 1]);
                pair == (a, b) || pair == (b, a)
            })
            .map(|i| ((0.5 * (ss[i] + ss[i + 1])).abs(), i))
            .collect();
        changes.sort_by(|x, y| x.0.total_cmp(&y.0));
        for (_, i) in changes {
            let (lo, hi, _) = bisect(
                |t| self.ev.label(f, self.to_bary(at(t))),
                ss[i],
                ss[i + 1],
                labels[i],
                labels[i + 1],
            );
            g(self, 0.5 * (lo + hi));
            if forward(self) {
                return Some((lo, hi));
            }
        }
        None
    }

    /// The point equidistant to the three `sites` and no nearer to any other, inside the
    /// triangle `tri`, by damped Newton steps on the exact distance functions; `None` if
    /// no start converges to such a point.
    ///
    /// A site's candidate distance away from its own cell can come from another window
    /// than near the branch point (a jump where a pruned window ends), so the Newton path
    /// from a single start can stall on the wrong piece of a distance function. The
    /// starts are the centroid of `start` and the points of `start` nudged towards it,
    /// tried in the order of their residuals (the nearest to a tie of all three first);
    /// the iterates may leave the triangle (not the face) on the way, and each result is
    /// accepted only if it is a true tie of the three as the nearest sites, inside the
    /// triangle. When none is, Newton runs again on each site's distance frozen as one
    /// unfolded path ([`FaceCtx::branch_frozen`]), for a site whose candidate is missing
    /// on part of the neighbourhood.
    fn branch(
        &mut self,
        start: &[FacePoint],
        sites: &[u32],
        tri: &[FacePoint; 3],
    ) -> Option<FacePoint> {
        let (a, b, c) = (sites[0], sites[1], sites[2]);
        let mut centroid = [0.0, 0.0];
        for s in start {
            let p = self.to2d(s.bary);
            centroid[0] += p[0] / start.len() as f64;
            centroid[1] += p[1] / start.len() as f64;
        }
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
        let mut ranked: Vec<(f64, [f64; 2], Residual)> = starts
            .iter()
            .filter_map(|&x| {
                let v = self.residual(x, a, b, c)?;
                Some((norm(v.0[0], v.0[1]), x, v))
            })
            .collect();
        ranked.sort_by(|p, q| p.0.total_cmp(&q.0));
        let mut tried: Vec<[f64; 2]> = Vec::new();
        for (_, x0, v0) in ranked {
            let x = self.newton(x0, v0, a, b, c);
            // Starts that end at the same point are not retried.
            if tried.contains(&x) {
                continue;
            }
            tried.push(x);
            if let Some(p) = self.accept_branch(x, a, b, c, tri) {
                return Some(p);
            }
            if tried.len() >= 4 {
                break;
            }
        }
        let nodes: Vec<[f64; 2]> = start.iter().map(|s| self.to2d(s.bary)).collect();
        self.branch_frozen(&nodes, &starts, [a, b, c], tri)
    }

    /// [`FaceCtx::branch`] where Newton on the candidate distances cannot get there: a
    /// site's candidate exists only where its windows survived pruning (where it is
    /// nearest or tied, and wherever else they happen to reach), so near a branch point
    /// one of the three can be missing on part of the neighbourhood (its window trimmed
    /// along a ray through the junction) and the residual is undefined there. Instead,
    /// each site's distance is frozen, at the starts where it has a candidate (the
    /// bisector points where it is nearest or tied first), as the single straight
    /// unfolded path giving that candidate ([`Frozen`], smooth and defined everywhere),
    /// and Newton runs on those; a site can switch windows within the face, so a few
    /// combinations are tried. Each solution is polished on the true candidates where all
    /// three exist and accepted only as a true tie of the three as the nearest sites
    /// ([`FaceCtx::accept_branch`]).
    fn branch_frozen(
        &mut self,
        nodes: &[[f64; 2]],
        starts: &[[f64; 2]],
        sites: [u32; 3],
        tri: &[FacePoint; 3],
    ) -> Option<FacePoint> {
        let [a, b, c] = sites;
        let scale = self.scale();
        // Per site: its frozen functions at the bisector points (failing those, at the
        // other starts), with their gaps to the nearest distance where they were taken,
        // smallest gap first, distinct ones only.
        let mut options: [Vec<(f64, Frozen)>; 3] = Default::default();
        for (opts, &k) in options.iter_mut().zip(&sites) {
            for pass in [nodes, starts] {
                for &x in pass {
                    let Some((gap, fz)) = self.freeze(x, k) else {
                        continue;
                    };
                    let same = |o: &(f64, Frozen)| {
                        (o.1.sigma - fz.sigma).abs() <= 1e-9 * scale
                            && norm(o.1.s[0] - fz.s[0], o.1.s[1] - fz.s[1]) <= 1e-9 * scale
                    };
                    match opts.iter_mut().find(|o| same(o)) {
                        Some(o) => o.0 = o.0.min(gap),
                        None => opts.push((gap, fz)),
                    }
                }
                if !opts.is_empty() {
                    break;
                }
            }
            if opts.is_empty() {
                return None;
            }
            opts.sort_by(|p, q| p.0.total_cmp(&q.0));
            opts.truncate(2);
        }
        let mut tried: Vec<[f64; 2]> = Vec::new();
        for fa in &options[0] {
            for fb in &options[1] {
                for fc in &options[2] {
                    let fz = [fa.1, fb.1, fc.1];
                    let Some(x0) = starts
                        .iter()
                        .map(|&x| {
                            let r = frozen_residual(&fz, x).0;
                            (norm(r[0], r[1]), x)
                        })
                        .filter(|e| e.0.is_finite())
                        .min_by(|p, q| p.0.total_cmp(&q.0))
                        .map(|e| e.1)
                    else {
                        continue;
                    };
                    let Some(x) = frozen_newton(&fz, x0, scale) else {
                        continue;
                    };
                    if tried.contains(&x) {
                        continue;
                    }
                    tried.push(x);
                    if self.tri_bary(tri, x).iter().any(|&w| w < -1e-9) {
                        continue;
                    }
                    // Polish on the true candidates where all three reach (the frozen
                    // functions are those candidates only where their windows light).
                    if self.to_bary(x).iter().all(|&w| w >= -1e-12)
                        && let Some(v) = self.residual(x, a, b, c)
                    {
                        let y = self.newton(x, v, a, b, c);
                        if let Some(p) = self.accept_branch(y, a, b, c, tri) {
                            return Some(p);
                        }
                    }
                    if let Some(p) = self.accept_branch(x, a, b, c, tri) {
                        return Some(p);
                    }
                }
            }
        }
        None
    }

    /// The size of the face: its longest side from corner 0.
    fn scale(&self) -> f64 {
        self.layout[1][0].max(norm(self.layout[2][0], self.layout[2][1]))
    }

    /// Site `k`'s candidate at `x` (face layout) as one straight unfolded path, with the
    /// candidate's gap to the nearest distance there; `None` where `k` has no candidate,
    /// or where no nearby second candidate (a small step across the path, either side)
    /// comes from the same path. The unfolded source lies on the line back along each
    /// candidate's gradient; the two lines meet at it, and the two candidates agreeing on
    /// its offset `sigma` (distance minus the straight part) confirms the path is one.
    fn freeze(&mut self, x: [f64; 2], k: u32) -> Option<(f64, Frozen)> {
        let scale = self.scale();
        let bary = self.to_bary(x);
        if bary.iter().any(|&w| w < -1e-12) {
            return None;
        }
        let (v, near) = self.ev.site(self.f, bary, k)?;
        let gap = v.distance - near;
        let g = v.gradient;
        if g == [0.0, 0.0] {
            // At the site itself, or a corner it reaches through.
            return Some((
                gap,
                Frozen {
                    s: x,
                    sigma: v.distance,
                },
            ));
        }
        for h in [1e-3, -1e-3, 1e-5, -1e-5] {
            let x2 = [x[0] - g[1] * h * scale, x[1] + g[0] * h * scale];
            let b2 = self.to_bary(x2);
            if b2.iter().any(|&w| w < -1e-12) {
                continue;
            }
            let Some((v2, _)) = self.ev.site(self.f, b2, k) else {
                continue;
            };
            let g2 = v2.gradient;
            let den = cross2(g, g2);
            if !(den.abs() > 1e-10) {
                continue;
            }
            // x − t·g = x2 − t2·g2.
            let w = [x[0] - x2[0], x[1] - x2[1]];
            let t = cross2(w, g2) / den;
            let t2 = cross2(w, g) / den;
            if !(t > 0.0 && t2 > 0.0) {
                continue;
            }
            let (s1, s2) = (v.distance - t, v2.distance - t2);
            if (s1 - s2).abs() > 1e-9 * scale.max(v.distance) {
                continue;
            }
            return Some((
                gap,
                Frozen {
                    s: [x[0] - t * g[0], x[1] - t * g[1]],
                    sigma: s1,
                },
            ));
        }
        None
    }

    /// Whether the `sites` tie at `p` as the nearest ones, within the tie tolerance (one
    /// evaluation of the candidates there).
    fn is_tie(&mut self, p: &FacePoint, sites: &[u32]) -> bool {
        let mut all = Vec::new();
        self.ev.sites(self.f, p.bary, &mut all);
        let near = all.iter().map(|e| e.1).fold(f64::INFINITY, f64::min);
        sites.iter().all(|&k| {
            all.iter()
                .find(|e| e.0 == k)
                .is_some_and(|e| (e.1 - near).abs() <= self.tie_tol)
        })
    }

    /// `(d_a − d_b, d_a − d_c)` and its Jacobian at a point of the face layout, if all
    /// three sites reach it.
    fn residual(&mut self, x: [f64; 2], a: u32, b: u32, c: u32) -> Option<Residual> {
        let bary = self.to_bary(x);
        let [va, vb, vc] = self.ev.values(self.f, bary, [a, b, c])?;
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
    }

    /// Damped Newton iteration for the tie of `a`, `b`, `c` from `x` (residual `v`),
    /// staying inside the face; returns where it stops (converged, or stalled).
    fn newton(&mut self, mut x: [f64; 2], v: Residual, a: u32, b: u32, c: u32) -> [f64; 2] {
        let scale = self.scale();
        let mut v = v;
        for _ in 0..80 {
            // Damped step: stay inside the face and reduce the residual (or move by a
            // rounding-sized step).
            let step = damped_step(x, v, 40, 1e-15 * scale, |xn| {
                if self.to_bary(xn).iter().all(|&w| w >= -1e-12) {
                    self.residual(xn, a, b, c)
                } else {
                    None
                }
            });
            let Step::Moved(xn, vn) = step else {
                break;
            };
            let moved = norm(xn[0] - x[0], xn[1] - x[1]);
            x = xn;
            v = vn;
            if moved <= 1e-15 * scale || norm(v.0[0], v.0[1]) == 0.0 {
                break;
            }
        }
        x
    }

    /// The face point at `x` if it lies in the triangle `tri` and the three sites tie
    /// there as the nearest ones.
    fn accept_branch(
        &mut self,
        x: [f64; 2],
        a: u32,
        b: u32,
        c: u32,
        tri: &[FacePoint; 3],
    ) -> Option<FacePoint> {
        let tb = self.tri_bary(tri, x);
        if tb.iter().any(|&w| w < -1e-9) {
            return None;
        }
        let bary = self.to_bary(x);
        let [va, vb, vc] = self.ev.values(self.f, bary, [a, b, c])?;
        let near = self.ev.last_nearest();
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
        Some(FacePoint {
            bary: b,
            key: self.face_key(b),
        })
    }
}

/// One site's distance near a point as a single straight unfolded path in the face
/// layout: `sigma + |x − s|`, the form of every candidate path (a window's unfolded source
/// and offset, a corner and its distance, a site in the face); smooth away from `s` and
/// defined beyond the path's light cone.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Frozen {
    /// The unfolded (pseudo-)source.
    s: [f64; 2],
    /// Its distance from the site.
    sigma: f64,
}

impl Frozen {
    /// The distance at `x` and its gradient (zero at `s`).
    fn at(&self, x: [f64; 2]) -> (f64, [f64; 2]) {
        let r = [x[0] - self.s[0], x[1] - self.s[1]];
        let l = norm(r[0], r[1]);
        let g = if l > 0.0 {
            [r[0] / l, r[1] / l]
        } else {
            [0.0, 0.0]
        };
        (self.sigma + l, g)
    }
}

/// `(d_a − d_b, d_a − d_c)` and its Jacobian for three frozen distance functions.
fn frozen_residual(f: &[Frozen; 3], x: [f64; 2]) -> Residual {
    let (da, ga) = f[0].at(x);
    let (db, gb) = f[1].at(x);
    let (dc, gc) = f[2].at(x);
    (
        [da - db, da - dc],
        [
            [ga[0] - gb[0], ga[1] - gb[1]],
            [ga[0] - gc[0], ga[1] - gc[1]],
        ],
    )
}

/// Damped Newton iteration for the tie of three frozen distance functions from `x`,
/// within a few face sizes (`scale`) of it; the converged point, if any.
fn frozen_newton(f: &[Frozen; 3], mut x: [f64; 2], scale: f64) -> Option<[f64; 2]> {
    let x0 = x;
    let mut v = frozen_residual(f, x);
    for _ in 0..100 {
        if norm(v.0[0], v.0[1]) == 0.0 {
            break;
        }
        let (xn, vn) = match damped_step(x, v, 50, 0.0, |xn| Some(frozen_residual(f, xn))) {
            Step::Singular => return None,
            Step::Stalled => break,
            Step::Moved(xn, vn) => (xn, vn),
        };
        let moved = norm(xn[0] - x[0], xn[1] - x[1]);
        x = xn;
        v = vn;
        if norm(x[0] - x0[0], x[1] - x0[1]) > 4.0 * scale {
            return None;
        }
        if moved <= 1e-16 * scale {
            break;
        }
    }
    (x[0].is_finite() && x[1].is_finite()).then_some(x)
}

/// Where two paths of one site tie along a ray: when the path with the larger offset
/// starts at a point of the other's straight path (its origin lies at the offsets'
/// difference from the other's origin), the two are equal exactly on the ray from that
/// origin away from the other's. The ray's start and unit direction.
fn continuation(f: Frozen, g: Frozen, scale: f64) -> Option<([f64; 2], [f64; 2])> {
    let (near, far) = if f.sigma <= g.sigma { (f, g) } else { (g, f) };
    let gap = far.sigma - near.sigma;
    let d = [far.s[0] - near.s[0], far.s[1] - near.s[1]];
    let l = norm(d[0], d[1]);
    (gap > 1e-9 * scale && (l - gap).abs() <= 1e-9 * scale).then(|| (far.s, [d[0] / l, d[1] / l]))
}

/// The centre of the circle through three points, if they are not collinear.
fn circumcentre([a, b, c]: [[f64; 2]; 3]) -> Option<[f64; 2]> {
    let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
    let d = 2.0 * cross2(u, v);
    let (uu, vv) = (u[0] * u[0] + u[1] * u[1], v[0] * v[0] + v[1] * v[1]);
    let x = [(v[1] * uu - u[1] * vv) / d, (u[0] * vv - v[0] * uu) / d];
    (x[0].is_finite() && x[1].is_finite()).then(|| [a[0] + x[0], a[1] + x[1]])
}

/// What one damped Newton step did.
enum Step {
    /// The Jacobian is singular (or the step not finite).
    Singular,
    /// No step length reduced the residual.
    Stalled,
    /// Moved to this point, with its residual.
    Moved([f64; 2], Residual),
}

/// One damped Newton step for a 2 × 2 residual `(r, j)` at `x`: the full step, halved up to
/// `halvings` times, until `at` (the residual at a trial point, `None` where it is not
/// allowed) shows a smaller residual, or the trial step is no longer than `tiny`.
fn damped_step(
    x: [f64; 2],
    (r, j): Residual,
    halvings: usize,
    tiny: f64,
    mut at: impl FnMut([f64; 2]) -> Option<Residual>,
) -> Step {
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    if !(det.abs() > 1e-300) {
        return Step::Singular;
    }
    let dx = (j[1][1] * r[0] - j[0][1] * r[1]) / det;
    let dy = (-j[1][0] * r[0] + j[0][0] * r[1]) / det;
    if !(dx.is_finite() && dy.is_finite()) {
        return Step::Singular;
    }
    let r_norm = norm(r[0], r[1]);
    let mut lambda = 1.0;
    for _ in 0..halvings {
        let xn = [x[0] - lambda * dx, x[1] - lambda * dy];
        if let Some(v) = at(xn)
            && (norm(v.0[0], v.0[1]) < r_norm || lambda * norm(dx, dy) <= tiny)
        {
            return Step::Moved(xn, v);
        }
        lambda *= 0.5;
    }
    Step::Stalled
}

/// The interior points of a curve being traced, with the runs of its segments already
/// checked as one arc ([`FaceCtx::arc`]): `(first, last)` indices into the curve's points
/// with both ends (so `pts[i - 1]` is the `i`-th point of the curve after its start).
#[derive(Default)]
struct Trace {
    pts: Vec<FacePoint>,
    checked: Vec<(usize, usize)>,
}

/// Whether two paths (unfolded source, offset) are the same, to rounding at `scale`.
fn same_path(x: ([f64; 2], f64), y: ([f64; 2], f64), scale: f64) -> bool {
    (x.1 - y.1).abs() <= 1e-12 * scale && norm(x.0[0] - y.0[0], x.0[1] - y.0[1]) <= 1e-12 * scale
}

/// A corner of a bisector curve where one site's winning path changes
/// ([`FaceCtx::kink`]).
struct Kink {
    /// The corner, in the face layout.
    x: [f64; 2],
    /// The curve's unit tangents just before and just after it.
    tangents: [[f64; 2]; 2],
    /// The winning paths before and after it.
    models: [PairModel; 2],
}

/// Two sites' distances near a point as the paths that win there: `σ + |y − c|` each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PairModel {
    pub a: ([f64; 2], f64),
    pub b: ([f64; 2], f64),
}

impl PairModel {
    /// Whether both sites' paths are the same as `other`'s, to rounding at `scale`.
    fn same_as(&self, other: &PairModel, scale: f64) -> bool {
        same_path(self.a, other.a, scale) && same_path(self.b, other.b, scale)
    }

    /// `d_a − d_b` by the model at `y`, and its derivative along `n`.
    fn at(&self, y: [f64; 2], n: [f64; 2]) -> (f64, f64) {
        let part = |(c, sigma): ([f64; 2], f64)| {
            let r = [y[0] - c[0], y[1] - c[1]];
            let d = (r[0] * r[0] + r[1] * r[1]).sqrt();
            let slope = if d > 0.0 {
                (r[0] * n[0] + r[1] * n[1]) / d
            } else {
                0.0
            };
            (sigma + d, slope)
        };
        let (da, sa) = part(self.a);
        let (db, sb) = part(self.b);
        (da - db, sa - sb)
    }

    /// The model's root on the line `m + s·n` strictly inside `(lo, hi)`, where it changes
    /// sign: Newton steps kept inside the bracket (halving when a step leaves it).
    pub fn root_on_line(&self, m: [f64; 2], n: [f64; 2], lo: f64, hi: f64) -> Option<f64> {
        let at = |s: f64| self.at([m[0] + n[0] * s, m[1] + n[1] * s], n);
        let (mut lo, mut hi) = (lo, hi);
        let (hlo, hhi) = (at(lo).0, at(hi).0);
        if !(hlo.is_finite() && hhi.is_finite()) || (hlo < 0.0) == (hhi < 0.0) {
            return None;
        }
        let negative_low = hlo < 0.0;
        let tol = 1e-15 * (hi - lo);
        let mut s = 0.5 * (lo + hi);
        for _ in 0..40 {
            let (h, dh) = at(s);
            if h == 0.0 {
                break;
            }
            if (h < 0.0) == negative_low {
                lo = s;
            } else {
                hi = s;
            }
            let newton = s - h / dh;
            let next = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let step = (next - s).abs();
            s = next;
            if !(step > tol) {
                break;
            }
        }
        // Inside the bracket, so inside the one given.
        Some(s).filter(|s| s.is_finite())
    }
}

/// Non-crossing pairings of the bisector points around a boundary: point `i` (labels
/// `x | y`) pairs with a later `j` (`y | x`) when everything between them pairs up too.
/// Returns each point's partner and the unpaired points in order, for every distinct
/// pairing with the fewest unpaired points (over all rotations of the start). More than one
/// when the labels alone cannot tell how the curves connect, e.g. the same two cells
/// crossing the triangle twice (a thin band of one cell, or two bays of it); the caller
/// traces each and keeps the one whose curves check out.
fn match_switches(lab: &[(u32, u32)]) -> Vec<(Vec<Option<usize>>, Vec<usize>)> {
    let m = lab.len();
    let mut best: Vec<(Vec<Option<usize>>, Vec<usize>)> = Vec::new();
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
        let rest: Vec<usize> = (0..m).filter(|&n| partner[n].is_none()).collect();
        match best.first() {
            Some(b) if rest.len() > b.1.len() => {}
            Some(b) if rest.len() == b.1.len() => {
                if best.iter().all(|b| b.0 != partner) {
                    best.push((partner, rest));
                }
            }
            _ => best = vec![(partner, rest)],
        }
    }
    best
}

/// Points of the boundary cycle from item `i` to item `j` inclusive, going forward.
fn cyclic(items: &[(FacePoint, u32, bool)], i: usize, j: usize) -> Vec<FacePoint> {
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
    for t in tris.chunks_exact(3) {
        let (a, b, c) = (xy[t[0]], xy[t[1]], xy[t[2]]);
        if cross2([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]) < 0.0 {
            return false;
        }
    }
    let edges = tris
        .chunks_exact(3)
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])));
    if n <= SMALL_POLYGON {
        // The directed edges as bits of an n × n matrix.
        let mut bits = [0u64; SMALL_POLYGON * SMALL_POLYGON / 64];
        let bit = |a: usize, b: usize| (a * n + b) / 64;
        let mask = |a: usize, b: usize| 1u64 << ((a * n + b) % 64);
        for (a, b) in edges.clone() {
            if bits[bit(a, b)] & mask(a, b) != 0 {
                return false;
            }
            bits[bit(a, b)] |= mask(a, b);
        }
        let has = |a: usize, b: usize| bits[bit(a, b)] & mask(a, b) != 0;
        edges
            .into_iter()
            .all(|(a, b)| (b == (a + 1) % n) != has(b, a))
            && (0..n).all(|i| has(i, (i + 1) % n))
    } else {
        let mut keys: Vec<u64> = edges.map(|(a, b)| (a as u64) << 32 | b as u64).collect();
        keys.sort_unstable();
        if keys.windows(2).any(|w| w[0] == w[1]) {
            return false;
        }
        let has = |a: usize, b: usize| keys.binary_search(&((a as u64) << 32 | b as u64)).is_ok();
        keys.iter().all(|&e| {
            let (a, b) = ((e >> 32) as usize, (e & 0xffff_ffff) as usize);
            (b == (a + 1) % n) != has(b, a)
        }) && (0..n).all(|i| has(i, (i + 1) % n))
    }
}

/// Largest polygon whose triangulation [`valid_triangulation`] checks in a bit matrix.
const SMALL_POLYGON: usize = 64;

/// A triangulation of the polygon `xy` whose consecutive corners may coincide (to 1e-13 of
/// its size: distinct points at one place, such as a bisector point at a mesh vertex kept
/// beside the vertex): the polygon without the repeats, triangulated by ear clipping and
/// checked, then one sliver of no area per repeat, `(kept, repeat, next)`, so that every
/// corner stays a corner of a piece (the pieces across the edge share them). `None` when
/// there is no repeat or the reduced polygon does not triangulate either.
fn merged_triangulation(xy: &[[f64; 2]]) -> Option<Vec<usize>> {
    let n = xy.len();
    let size = xy
        .iter()
        .flat_map(|p| [p[0].abs(), p[1].abs()])
        .fold(0.0, f64::max);
    let near = |a: [f64; 2], b: [f64; 2]| norm(a[0] - b[0], a[1] - b[1]) <= 1e-13 * size;
    // The first corner of the reduced polygon: one not repeating its predecessor.
    let first = (0..n).find(|&i| !near(xy[(i + n - 1) % n], xy[i]))?;
    let mut kept: Vec<usize> = Vec::with_capacity(n);
    // (position in `kept` of the corner repeated, its repeats) in boundary order.
    let mut riders: Vec<(usize, Vec<usize>)> = Vec::new();
    for step in 0..n {
        let i = (first + step) % n;
        match kept.last() {
            Some(&k) if near(xy[k], xy[i]) => {
                let at = kept.len() - 1;
                match riders.last_mut() {
                    Some((owner, list)) if *owner == at => list.push(i),
                    _ => riders.push((at, vec![i])),
                }
            }
            _ => kept.push(i),
        }
    }
    if riders.is_empty() || kept.len() < 3 {
        return None;
    }
    let small: Vec<[f64; 2]> = kept.iter().map(|&i| xy[i]).collect();
    let t = ear_clip(&small);
    if !valid_triangulation(&t, &small) {
        return None;
    }
    let mut out: Vec<usize> = t.iter().map(|&i| kept[i]).collect();
    for (at, list) in &riders {
        let next = kept[(at + 1) % kept.len()];
        let mut prev = kept[*at];
        for &r in list {
            out.extend([prev, r, next]);
            prev = r;
        }
    }
    Some(out)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A regular `n`-gon, counter-clockwise, and its fan triangulation from corner 0.
    fn ngon_fan(n: usize) -> (Vec<[f64; 2]>, Vec<usize>) {
        let xy = (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                [a.cos(), a.sin()]
            })
            .collect();
        let tris = (1..n - 1).flat_map(|i| [0, i, i + 1]).collect();
        (xy, tris)
    }

    #[test]
    fn valid_triangulation_accepts_fans_and_rejects_broken_ones_small_and_large() {
        // 10 corners use the bit matrix, 100 the sorted keys.
        for n in [10, 100] {
            let (xy, tris) = ngon_fan(n);
            assert!(valid_triangulation(&tris, &xy), "fan of {n}");
            // A triangle repeated in place of another: an edge twice, one missing.
            let mut twice = tris.clone();
            twice[3..6].copy_from_slice(&tris[0..3]);
            assert!(!valid_triangulation(&twice, &xy), "repeated triangle, {n}");
            // A clockwise triangle.
            let mut flipped = tris.clone();
            flipped.swap(1, 2);
            assert!(
                !valid_triangulation(&flipped, &xy),
                "clockwise triangle, {n}"
            );
            // Too few triangles.
            assert!(
                !valid_triangulation(&tris[3..], &xy),
                "missing triangle, {n}"
            );
            // The right count but a diagonal fan from two corners that overlap: the
            // triangles (0, 1, 2) and (0, 1, 3) share the boundary edge 0 -> 1.
            let mut overlap = tris.clone();
            overlap[3..6].copy_from_slice(&[0, 1, 3]);
            assert!(!valid_triangulation(&overlap, &xy), "overlap, {n}");
        }
    }

    #[test]
    fn the_same_two_cells_crossing_twice_pair_up_both_ways() {
        // a | b, b | a, a | b, b | a around a triangle: two bays of b, or a band of b.
        let band = match_switches(&[(0, 1), (1, 0), (0, 1), (1, 0)]);
        assert_eq!(band.len(), 2);
        assert!(
            band.iter()
                .all(|(p, rest)| rest.is_empty() && p.iter().all(Option::is_some))
        );
        assert_ne!(band[0].0, band[1].0);
        // Three cells around a branch point: one way, all unpaired.
        let three = match_switches(&[(0, 1), (1, 2), (2, 0)]);
        assert_eq!(three.len(), 1);
        assert_eq!(three[0].1, vec![0, 1, 2]);
    }

    #[test]
    fn circumcentre_is_equidistant_from_three_points_and_none_for_collinear_ones() {
        let pts = [[0.3, -1.2], [2.5, 0.7], [-0.4, 1.9]];
        let c = circumcentre(pts).unwrap();
        let d: Vec<f64> = pts.iter().map(|p| norm(p[0] - c[0], p[1] - c[1])).collect();
        assert!(
            (d[0] - d[1]).abs() < 1e-14 && (d[0] - d[2]).abs() < 1e-14,
            "{d:?}"
        );
        assert!(circumcentre([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]).is_none());
    }

    #[test]
    fn continuation_is_the_ray_where_a_path_through_another_origin_ties_with_it() {
        // A path from the origin, and one from (3, 4) at offset 5: it goes on straight
        // through the first one's line, so the two tie on the ray beyond (3, 4).
        let near = Frozen {
            s: [0.0, 0.0],
            sigma: 0.0,
        };
        let far = Frozen {
            s: [3.0, 4.0],
            sigma: 5.0,
        };
        let (start, dir) = continuation(near, far, 1.0).unwrap();
        assert_eq!(start, [3.0, 4.0]);
        assert!((dir[0] - 0.6).abs() < 1e-15 && (dir[1] - 0.8).abs() < 1e-15);
        for t in [0.5, 2.0, 7.0] {
            let x = [start[0] + t * dir[0], start[1] + t * dir[1]];
            assert!((near.at(x).0 - far.at(x).0).abs() < 1e-14);
        }
        // Off the ray the farther path is longer; and an offset that does not match the
        // origins' distance is no continuation.
        assert!(far.at([5.0, 0.0]).0 > near.at([5.0, 0.0]).0);
        let off = Frozen {
            s: [3.0, 4.0],
            sigma: 4.0,
        };
        assert!(continuation(near, off, 1.0).is_none());
        assert_eq!(continuation(far, near, 1.0).map(|r| r.0), Some([3.0, 4.0]));
    }

    #[test]
    fn frozen_newton_finds_the_tie_of_three_unfolded_paths() {
        // Three point sources with offsets: the tie of sigma_k + |x - s_k|, from a start
        // away from it, to rounding.
        let f = [
            Frozen {
                s: [0.0, -1.0],
                sigma: 0.25,
            },
            Frozen {
                s: [2.0, -0.5],
                sigma: 0.0,
            },
            Frozen {
                s: [1.0, 3.0],
                sigma: 0.5,
            },
        ];
        let x = frozen_newton(&f, [0.3, 0.2], 1.0).unwrap();
        let d: Vec<f64> = f.iter().map(|g| g.at(x).0).collect();
        assert!(
            (d[0] - d[1]).abs() < 1e-14 && (d[0] - d[2]).abs() < 1e-14,
            "{d:?}"
        );
        // Parallel unit gradients everywhere (collinear sources, equal offsets): no tie.
        let line = [
            Frozen {
                s: [0.0, 0.0],
                sigma: 0.0,
            },
            Frozen {
                s: [-1.0, 0.0],
                sigma: 1.0,
            },
            Frozen {
                s: [-2.0, 0.0],
                sigma: 2.0,
            },
        ];
        let stop = frozen_newton(&line, [1.0, 0.0], 1.0);
        assert!(stop.is_none_or(|x| x[0].is_finite()));
    }

    #[test]
    fn samples_find_a_cell_poking_in_between_two_samples_of_another() {
        // Site 1 is nearest only on t in (0.5616, 0.5636), between the samples 0.5 and
        // 0.625 of a unit segment where site 0 is nearest.
        let eval = |near: f64| {
            move |t: f64, out: &mut Vec<(u32, f64)>| -> u32 {
                let (d0, d1) = (0.5 + 0.1 * t, near + (t - 0.5625).abs());
                out.clear();
                out.extend([(0, d0), (1, d1)]);
                if d1 < d0 { 1 } else { 0 }
            }
        };
        let ts: Vec<f64> = (1..8).map(|i| i as f64 / 8.0).collect();
        let pts = samples(&ts, 0, 0, 1.0, eval(0.55525));
        assert!(pts.iter().any(|&(_, l)| l == 1), "{pts:?}");
        assert!(pts.windows(2).all(|w| w[0].0 < w[1].0));
        // A site far away everywhere adds no samples.
        let pts = samples(&ts, 0, 0, 1.0, eval(10.0));
        assert_eq!(pts.len(), ts.len() + 2);
        // Nor does a site nearest at a sample.
        let pts = samples(&ts, 0, 0, 1.0, eval(0.0));
        assert_eq!(pts.len(), ts.len() + 2);
    }
}
