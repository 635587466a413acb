//! Boundary-conforming CVT: the input's boundary loops as curves the output keeps
//! ([`Boundary`]), with their corners.
//!
//! The sites on a loop are placed once, as the one-dimensional CVT of the loop: every
//! corner (where the loop turns by more than [`DEFAULT_CORNER_ANGLE_DEG`] over about one
//! output edge), and between consecutive corners points equally spaced in `∫ρ^¼ ds` (arc
//! length for a uniform density: the spacing a 2D CVT of density ρ has inside), as many
//! as the output edge length gives. They stay there: the interior sites' CVT is
//! optimised with the boundary sites fixed (a free site whose step meets the boundary
//! goes half way there), so the cells stay the exact geodesic Voronoi cells
//! on the input — nothing is clipped, the distances run inside the surface. Letting the
//! boundary sites slide along the loop by the projected gradient was tried and measured
//! worse (smallest angles of 9–33° against 36–40° at 500 and 2000 sites on the open
//! fixtures; docs/BENCHMARKS.md, "Open surfaces"). [`close_boundary_gaps`] then makes the
//! dual's boundary the chain of consecutive boundary sites.

use glam::DVec3;
use halfedge::{HalfedgeId, IntrinsicGeometry, Location, Mesh, SurfacePoint, VertexId};
use std::f64::consts::PI;

/// The default corner angle of [`Boundary::new`]: a loop corner turns by more than this
/// (degrees) over a stretch of about one output edge.
pub const DEFAULT_CORNER_ANGLE_DEG: f64 = 45.0;

/// The boundary loops of a mesh as arc-length curves, with their corners.
#[derive(Clone, Debug, PartialEq)]
pub struct Boundary {
    /// Each loop's boundary half-edges in order (the surface on their left) and the arc
    /// length at the start of each.
    loops: Vec<Curve>,
    /// Per half-edge: whether it lies on a loop (a boundary half-edge).
    on_loop: Vec<bool>,
    /// Per vertex: whether it is a corner (a fixed site when a site stands on it).
    corner: Vec<bool>,
    /// Crease curves ([`Boundary::with_creases`]): chains of crease edges between crease
    /// corners, or closed.
    creases: Vec<Chain>,
    /// Per half-edge: whether its edge lies on a crease curve.
    on_crease: Vec<bool>,
    /// Per vertex: whether it is a crease corner (an end of a crease curve).
    crease_corner: Vec<bool>,
}

/// One crease curve.
#[derive(Clone, Debug, PartialEq)]
struct Chain {
    curve: Curve,
    /// Whether it closes on itself (no corner).
    closed: bool,
}

/// The vertices whose flag is set, in order.
fn flagged(flags: &[bool]) -> impl Iterator<Item = VertexId> + '_ {
    (0..flags.len())
        .filter(|&v| flags[v])
        .map(|v| VertexId(v as u32))
}

/// One boundary loop.
#[derive(Clone, Debug, PartialEq)]
struct Curve {
    halfedges: Vec<HalfedgeId>,
    /// Arc length at the start of each half-edge; one more entry, the loop's length.
    start: Vec<f64>,
}

impl Curve {
    /// The curve along `halfedges`, with the arc length at the start of each.
    fn new(mesh: &Mesh, geometry: &IntrinsicGeometry, halfedges: Vec<HalfedgeId>) -> Self {
        let mut start = Vec::with_capacity(halfedges.len() + 1);
        start.push(0.0);
        for &h in &halfedges {
            start.push(start[start.len() - 1] + geometry.halfedge_length(mesh, h));
        }
        Curve { halfedges, start }
    }

    fn length(&self) -> f64 {
        self.start[self.start.len() - 1]
    }

    /// `W(s) = ∫ ρ^¼ ds` at each vertex of the curve (trapezoids along each edge; `density`
    /// per vertex, 1 without one), one entry per vertex from the first half-edge's tail to
    /// the last one's tip (on a loop, the last is the first again).
    fn cumulative_weight(&self, mesh: &Mesh, density: Option<&[f64]>) -> Vec<f64> {
        let weight = |v: VertexId| density.map_or(1.0, |d| d[v.idx()].max(0.0).powf(0.25));
        let mut cum = vec![0.0; self.halfedges.len() + 1];
        for (k, &h) in self.halfedges.iter().enumerate() {
            let l = self.start[k + 1] - self.start[k];
            cum[k + 1] = cum[k] + 0.5 * (weight(mesh.tail(h)) + weight(mesh.tip(h))) * l;
        }
        cum
    }

    /// The arc length where `cum` ([`Curve::cumulative_weight`]) reaches `target` (taken
    /// modulo its total).
    fn arc_at(&self, cum: &[f64], target: f64) -> f64 {
        let n = self.halfedges.len();
        let total = cum[n];
        let target = if total > 0.0 {
            target.rem_euclid(total)
        } else {
            0.0
        };
        let k = cum
            .partition_point(|&x| x <= target)
            .saturating_sub(1)
            .min(n - 1);
        let seg = cum[k + 1] - cum[k];
        let f = if seg > 0.0 {
            (target - cum[k]) / seg
        } else {
            0.0
        };
        self.start[k] + f * (self.start[k + 1] - self.start[k])
    }

    /// The point at arc length `s` (modulo the length) on its edge, or exactly at the
    /// edge's end within 1e-6 of the edge's length of it (a site a rounding away from a
    /// vertex makes a sliver of a cell there).
    fn point(&self, mesh: &Mesh, s: f64) -> SurfacePoint {
        let (k, t) = self.locate(s);
        let h = self.halfedges[k];
        let snap = |v| SurfacePoint::at_vertex(mesh, v);
        if t < 1e-6 {
            snap(mesh.tail(h)).unwrap_or_else(|| SurfacePoint::on_edge(h, t))
        } else if t > 1.0 - 1e-6 {
            snap(mesh.tip(h)).unwrap_or_else(|| SurfacePoint::on_edge(h, t))
        } else {
            SurfacePoint::on_edge(h, t)
        }
    }

    /// The half-edge holding arc length `s` (taken modulo the loop's length) and the
    /// parameter along it.
    fn locate(&self, s: f64) -> (usize, f64) {
        let len = self.length();
        let s = s.rem_euclid(len);
        let k = self.start.partition_point(|&a| a <= s).saturating_sub(1);
        let k = k.min(self.halfedges.len() - 1);
        let l = self.start[k + 1] - self.start[k];
        (k, ((s - self.start[k]) / l).clamp(0.0, 1.0))
    }
}

/// How a site may move in a boundary-conforming run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// Anywhere on the surface.
    Free,
    /// Not at all: a site on a boundary loop or a crease curve.
    Fixed,
}

impl Boundary {
    /// The boundary loops of `mesh` with their corners: a boundary vertex is a corner when
    /// the loop turns (geodesic curvature, `π −` the vertex's angle sum, summed over the
    /// loop's vertices within `stretch / 2` of it along the loop) by more than
    /// `corner_angle_deg` degrees and it turns most there within that stretch (so a jagged
    /// scan boundary does not make every vertex a corner). `stretch` is about one output
    /// edge. A mesh without boundary gives no loops.
    pub fn new(
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        stretch: f64,
        corner_angle_deg: f64,
    ) -> Self {
        let mut on_loop = vec![false; mesh.n_halfedges()];
        let mut loops = Vec::new();
        for h0 in mesh.halfedges() {
            if mesh.twin(h0).is_some() || on_loop[h0.idx()] {
                continue;
            }
            let mut halfedges = Vec::new();
            let mut h = h0;
            loop {
                on_loop[h.idx()] = true;
                halfedges.push(h);
                let Some(next) = next_boundary(mesh, h) else {
                    break;
                };
                if next == h0 || on_loop[next.idx()] {
                    break;
                }
                h = next;
            }
            loops.push(Curve::new(mesh, geometry, halfedges));
        }
        let mut corner = vec![false; mesh.n_vertices()];
        let limit = corner_angle_deg.to_radians();
        for c in &loops {
            let n = c.halfedges.len();
            // Turning at each loop vertex (the tail of each half-edge).
            let turn: Vec<f64> = c
                .halfedges
                .iter()
                .map(|&h| PI - geometry.angle_sum(mesh.tail(h)))
                .collect();
            for k in 0..n {
                let near = window(c, k, stretch / 2.0);
                let sum: f64 = near.iter().map(|&j| turn[j]).sum();
                // The vertex turning most in its window (the lower index on a tie).
                let most = near
                    .iter()
                    .copied()
                    .max_by(|&i, &j| turn[i].abs().total_cmp(&turn[j].abs()).then(j.cmp(&i)));
                if sum.abs() > limit && most == Some(k) {
                    corner[mesh.tail(c.halfedges[k]).idx()] = true;
                }
            }
        }
        Self {
            loops,
            on_loop,
            corner,
            creases: Vec::new(),
            on_crease: vec![false; mesh.n_halfedges()],
            crease_corner: vec![false; mesh.n_vertices()],
        }
    }

    /// This boundary with the crease curves of `mesh` (vertex `positions`, the only place
    /// where the embedding is read): an interior edge is a crease edge when the normals of
    /// its two faces differ by more than `angle_deg` degrees; crease edges are chained
    /// through vertices where exactly two of them meet, a chain ends where one or three
    /// or more meet (a crease corner, a fixed site), and chains shorter than `min_length`
    /// are dropped (noise on a scan). The cells are not cut at a crease: the metric is the
    /// same on both sides, so the distances, the cells and the energy are those of the
    /// uncut surface; only the sites on the creases are fixed.
    pub fn with_creases(
        mut self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        positions: &[DVec3],
        angle_deg: f64,
        min_length: f64,
    ) -> Self {
        let normal = |f: halfedge::FaceId| {
            let [a, b, c] = mesh.face_vertices(f).map(|v| positions[v.idx()]);
            (b - a).cross(c - a)
        };
        let mut crease = vec![false; mesh.n_halfedges()];
        for h in mesh.halfedges() {
            let Some(t) = mesh.twin(h) else { continue };
            if t.0 < h.0 {
                continue;
            }
            let (n1, n2) = (normal(h.face()), normal(t.face()));
            let angle = n1.cross(n2).length().atan2(n1.dot(n2)).to_degrees();
            if angle > angle_deg {
                crease[h.idx()] = true;
                crease[t.idx()] = true;
            }
        }
        // Crease edges at each vertex (one crease half-edge leaves each end of an edge).
        let mut degree = vec![0u32; mesh.n_vertices()];
        for h in mesh.halfedges().filter(|h| crease[h.idx()]) {
            degree[mesh.tail(h).idx()] += 1;
        }
        let mut used = vec![false; mesh.n_halfedges()];
        let mut chains: Vec<Vec<HalfedgeId>> = Vec::new();
        let mut walk = |h0: HalfedgeId, used: &mut Vec<bool>| {
            let mut hs = Vec::new();
            let mut h = h0;
            loop {
                used[h.idx()] = true;
                if let Some(t) = mesh.twin(h) {
                    used[t.idx()] = true;
                }
                hs.push(h);
                let v = mesh.tip(h);
                if degree[v.idx()] != 2 {
                    break;
                }
                match mesh.outgoing(v).find(|g| crease[g.idx()] && !used[g.idx()]) {
                    Some(g) => h = g,
                    None => break,
                }
            }
            chains.push(hs);
        };
        // Open chains from their ends, then the closed ones.
        for v in mesh.vertices() {
            if degree[v.idx()] == 0 || degree[v.idx()] == 2 {
                continue;
            }
            let starts: Vec<HalfedgeId> = mesh.outgoing(v).filter(|g| crease[g.idx()]).collect();
            for g in starts {
                if !used[g.idx()] {
                    walk(g, &mut used);
                }
            }
        }
        for h in mesh.halfedges() {
            if crease[h.idx()] && !used[h.idx()] {
                walk(h, &mut used);
            }
        }
        for hs in chains {
            let curve = Curve::new(mesh, geometry, hs);
            if curve.length() < min_length {
                continue;
            }
            let first = mesh.tail(curve.halfedges[0]);
            let last = mesh.tip(curve.halfedges[curve.halfedges.len() - 1]);
            let closed = first == last && degree[first.idx()] == 2;
            for &h in &curve.halfedges {
                self.on_crease[h.idx()] = true;
                if let Some(t) = mesh.twin(h) {
                    self.on_crease[t.idx()] = true;
                }
            }
            if !closed {
                self.crease_corner[first.idx()] = true;
                self.crease_corner[last.idx()] = true;
            }
            self.creases.push(Chain { curve, closed });
        }
        self
    }

    /// Forgets the loops (a run that keeps creases but lets the boundary go).
    fn drop_loops(&mut self, mesh: &Mesh) {
        self.loops.clear();
        self.on_loop = vec![false; mesh.n_halfedges()];
        self.corner = vec![false; mesh.n_vertices()];
    }

    /// The number of crease curves.
    pub fn n_creases(&self) -> usize {
        self.creases.len()
    }

    /// The number of mesh edges on the crease curves.
    pub fn n_crease_edges(&self) -> usize {
        self.creases.iter().map(|c| c.curve.halfedges.len()).sum()
    }

    /// The crease corners (ends of crease curves), in vertex order.
    pub fn crease_corners(&self) -> impl Iterator<Item = VertexId> + '_ {
        flagged(&self.crease_corner)
    }

    /// Whether the run keeps anything: a loop or a crease curve.
    pub fn is_empty(&self) -> bool {
        self.loops.is_empty() && self.creases.is_empty()
    }

    /// The sites on the crease curves for an output edge of about `spacing`: every crease
    /// corner once, and along each curve points equally spaced in `∫ρ^¼ ds` between its
    /// ends (as many stretches as its length over `spacing`, rounded, at least one), or
    /// around a closed curve at least three, starting 0.382 of a spacing past its first
    /// vertex (as on a loop without corners).
    pub fn crease_sites(
        &self,
        mesh: &Mesh,
        spacing: f64,
        density: Option<&[f64]>,
    ) -> Vec<SurfacePoint> {
        let mut out = Vec::new();
        let mut placed = vec![false; mesh.n_vertices()];
        for chain in &self.creases {
            let c = &chain.curve;
            let cum = c.cumulative_weight(mesh, density);
            let total = cum[cum.len() - 1];
            let m = (c.length() / spacing).round() as usize;
            if chain.closed {
                let m = m.max(3);
                for i in 0..m {
                    let target = total * (i as f64 + 0.381_966) / m as f64;
                    out.push(c.point(mesh, c.arc_at(&cum, target)));
                }
                continue;
            }
            let ends = [
                mesh.tail(c.halfedges[0]),
                mesh.tip(c.halfedges[c.halfedges.len() - 1]),
            ];
            for v in ends {
                if !placed[v.idx()]
                    && let Some(p) = SurfacePoint::at_vertex(mesh, v)
                {
                    placed[v.idx()] = true;
                    out.push(p);
                }
            }
            for i in 1..m.max(1) {
                let target = total * i as f64 / m as f64;
                out.push(c.point(mesh, c.arc_at(&cum, target)));
            }
        }
        out
    }

    /// The number of boundary loops.
    pub fn n_loops(&self) -> usize {
        self.loops.len()
    }

    /// Whether `v` is a corner.
    pub fn is_corner(&self, v: VertexId) -> bool {
        self.corner.get(v.idx()).copied().unwrap_or(false)
    }

    /// The corners, in vertex order.
    pub fn corners(&self) -> impl Iterator<Item = VertexId> + '_ {
        flagged(&self.corner)
    }

    /// Per site, whether it lies on a loop.
    pub fn on_loops(&self, mesh: &Mesh, sites: &[SurfacePoint]) -> Vec<bool> {
        sites.iter().map(|s| self.on_a_loop(mesh, s)).collect()
    }

    /// Per site, whether it lies on a crease curve.
    pub fn on_creases(&self, mesh: &Mesh, sites: &[SurfacePoint]) -> Vec<bool> {
        sites.iter().map(|s| self.on_a_crease(mesh, s)).collect()
    }

    /// Whether `site` is on a boundary loop (on a boundary edge or at a boundary vertex).
    fn on_a_loop(&self, mesh: &Mesh, site: &SurfacePoint) -> bool {
        match site.location(mesh) {
            Location::Vertex(v) => mesh
                .outgoing(v)
                .next()
                .is_some_and(|h| self.on_loop[h.idx()]),
            Location::Edge(h, _) => self.on_loop[h.idx()],
            Location::Face(..) => false,
        }
    }

    /// Whether `site` is on a crease curve (on a crease edge or at one of its vertices).
    fn on_a_crease(&self, mesh: &Mesh, site: &SurfacePoint) -> bool {
        if self.creases.is_empty() {
            return false;
        }
        match site.location(mesh) {
            Location::Vertex(v) => mesh.outgoing(v).any(|h| self.on_crease[h.idx()]),
            Location::Edge(h, _) => self.on_crease[h.idx()],
            Location::Face(..) => false,
        }
    }

    /// How `site` may move: not at all on a boundary loop (on a boundary edge or at a
    /// boundary vertex) or a crease curve, freely elsewhere.
    pub fn motion(&self, mesh: &Mesh, site: &SurfacePoint) -> Motion {
        if self.on_a_loop(mesh, site) || self.on_a_crease(mesh, site) {
            Motion::Fixed
        } else {
            Motion::Free
        }
    }

    /// The sites on the loops for an output edge of about `spacing` (see the module
    /// docs): every corner, and between consecutive corners (around the whole loop where it
    /// has none) points equally spaced in `∫ρ^¼ ds` (`density` per vertex, linear along each
    /// edge; arc length without one), as many as the stretch's length over `spacing`
    /// (rounded), and at least three on each loop. On a loop without corners the points
    /// start 0.382 of a spacing past its first vertex (so that no two sites' bisector
    /// passes exactly through a vertex of an evenly divided loop); a point within 1e-6 of
    /// an edge's length of a vertex is put on the vertex.
    pub fn sites(&self, mesh: &Mesh, spacing: f64, density: Option<&[f64]>) -> Vec<SurfacePoint> {
        let mut out = Vec::new();
        for c in &self.loops {
            let n = c.halfedges.len();
            let len = c.length();
            // W(s) = ∫ ρ^¼ ds at each loop vertex, one more entry for the loop's end.
            let cum = c.cumulative_weight(mesh, density);
            let total = cum[n];
            let at = |target: f64| c.arc_at(&cum, target);
            let corners: Vec<usize> = (0..n)
                .filter(|&k| self.corner[mesh.tail(c.halfedges[k]).idx()])
                .collect();
            // Stretches between consecutive corners (the whole loop without corners), as
            // (start vertex or arc length, W at start, W at end, arc length).
            let mut stretches: Vec<(Option<usize>, f64, f64, f64)> = Vec::new();
            if corners.is_empty() {
                stretches.push((None, 0.0, total, len));
            } else {
                for (j, &k) in corners.iter().enumerate() {
                    let next = corners[(j + 1) % corners.len()];
                    let (w0, mut w1) = (cum[k], cum[next]);
                    let mut l = c.start[next] - c.start[k];
                    if j + 1 == corners.len() {
                        w1 += total;
                        l += len;
                    }
                    stretches.push((Some(k), w0, w1, l));
                }
            }
            let mut counts: Vec<usize> = stretches
                .iter()
                .map(|s| ((s.3 / spacing).round() as usize).max(1))
                .collect();
            let mut sum: usize = counts.iter().sum();
            while sum < 3 {
                counts[0] += 1;
                sum += 1;
            }
            for (&(corner, w0, w1, _), &m) in stretches.iter().zip(&counts) {
                if let Some(k) = corner
                    && let Some(p) = SurfacePoint::at_vertex(mesh, mesh.tail(c.halfedges[k]))
                {
                    out.push(p);
                }
                let first = usize::from(corner.is_some());
                for i in first..m.max(first) {
                    // Around a loop without corners the sites start a generic fraction of
                    // a spacing past its first vertex: equally spaced from a vertex, the
                    // bisector of two of them would often pass exactly through another
                    // vertex (a tie the diagram has to break, measured to end in a
                    // degenerate Voronoi vertex on the annulus at 1500 sites and more).
                    let shift = if corner.is_none() { 0.381_966 } else { 0.0 };
                    let target = w0 + (w1 - w0) * (i as f64 + shift) / m as f64;
                    out.push(c.point(mesh, at(target)));
                }
            }
        }
        out
    }
}

/// The loop vertices within arc length `reach` of vertex `k` (the tail of half-edge `k`),
/// both ways, `k` included, each once.
fn window(c: &Curve, k: usize, reach: f64) -> Vec<usize> {
    let n = c.halfedges.len();
    let len = c.length();
    let mut out = vec![k];
    let (mut f, mut b) = (1, 1);
    while f + b <= n {
        let j = (k + f) % n;
        let d = (c.start[j] - c.start[k]).rem_euclid(len);
        if d > reach {
            break;
        }
        out.push(j);
        f += 1;
    }
    while f + b <= n {
        let j = (k + n - b) % n;
        let d = (c.start[k] - c.start[j]).rem_euclid(len);
        if d > reach {
            break;
        }
        out.push(j);
        b += 1;
    }
    out
}

/// The boundary half-edge that follows boundary half-edge `h` (from its tip), walking the
/// tip's fan.
fn next_boundary(mesh: &Mesh, h: HalfedgeId) -> Option<HalfedgeId> {
    let v = mesh.tip(h);
    // At a boundary vertex, the first outgoing half-edge lies on the boundary.
    let first = mesh.outgoing(v).next()?;
    mesh.twin(first).is_none().then_some(first)
}

/// Closes the dual's boundary onto the boundary sites: wherever the dual's boundary runs
/// from boundary site `a` through sites that are not on the input's boundary (`on_boundary`
/// false: an interior cell reaching the boundary between two boundary cells) to boundary
/// site `b`, the polygon between that path and the edge `a → b` is filled by a fan of
/// triangles from `a`, oriented as the rest. Afterwards every boundary vertex of the dual
/// is a boundary site, and its boundary edges join consecutive boundary sites. Returns the
/// number of triangles added; leaves `triangles` unchanged (and returns 0) where the
/// dual's boundary is not a set of simple cycles or a cycle has no boundary site.
pub fn close_boundary_gaps(triangles: &mut Vec<[u32; 3]>, on_boundary: &[bool]) -> usize {
    use std::collections::{BTreeMap, BTreeSet};
    let mut directed: BTreeSet<(u32, u32)> = BTreeSet::new();
    for t in triangles.iter() {
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]));
        }
    }
    // Boundary edges (mesh on their left): no reverse.
    let mut next: BTreeMap<u32, u32> = BTreeMap::new();
    for &(a, b) in &directed {
        if !directed.contains(&(b, a)) && next.insert(a, b).is_some() {
            return 0; // a vertex starts two boundary edges: not simple cycles
        }
    }
    let on = |v: u32| on_boundary.get(v as usize).copied().unwrap_or(false);
    let mut added = Vec::new();
    let mut seen: BTreeSet<u32> = BTreeSet::new();
    for &start in next.keys() {
        if seen.contains(&start) {
            continue;
        }
        // The cycle through `start`.
        let mut cycle = vec![start];
        seen.insert(start);
        let mut v = next[&start];
        while v != start {
            if !seen.insert(v) {
                return 0;
            }
            cycle.push(v);
            let Some(&w) = next.get(&v) else { return 0 };
            v = w;
        }
        let Some(first) = cycle.iter().position(|&v| on(v)) else {
            continue;
        };
        cycle.rotate_left(first);
        let n = cycle.len();
        let mut i = 0;
        while i < n {
            // A run of interior vertices after boundary site cycle[i].
            let mut j = i + 1;
            while j < n && !on(cycle[j]) {
                j += 1;
            }
            let a = cycle[i];
            let b = cycle[j % n];
            if j > i + 1 && a != b {
                // Chain a = c0, c1..cm, b = c(m+1); fan (c0, c(k+1), c(k)).
                let chain: Vec<u32> = (i..=j).map(|k| cycle[k % n]).collect();
                for k in 1..chain.len() - 1 {
                    added.push([chain[0], chain[k + 1], chain[k]]);
                }
            }
            i = j;
        }
    }
    let count = added.len();
    triangles.extend(added);
    count
}

/// The start of a remesh of `n` sites that keeps the boundary ([`starting_sites`]).
#[derive(Clone, Debug)]
pub struct Start {
    /// The boundary sites (first) and the interior ones.
    pub sites: Vec<SurfacePoint>,
    /// The loops, for [`crate::Options::boundary`]; `None` on a closed mesh or when the
    /// loops would take every site.
    pub boundary: Option<Boundary>,
    /// When the loops would take every site: how many they would take (the start is then
    /// the free one, `n` sites by `init`).
    pub too_few: Option<usize>,
}

/// `n` starting sites that keep the boundary of an open `mesh`: the loops' sites
/// ([`Boundary::sites`] for the output edge length of `n` sites, corners judged over that
/// length with [`DEFAULT_CORNER_ANGLE_DEG`]), then the rest placed by `init` from `seed`.
/// On a closed mesh, or when the loops would take all `n`, the `n` sites of `init` alone
/// (see [`Start::too_few`]). [`starting_sites_with`] also keeps creases.
///
/// # Errors
/// As [`crate::init::starting_sites`].
pub fn starting_sites(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    n: usize,
    init: crate::init::Init,
    seed: u64,
    density: Option<&[f64]>,
) -> Result<Start, crate::Error> {
    starting_sites_with(mesh, geometry, n, init, seed, density, Features::LOOPS)
}

/// Crease curves shorter than this many output edges are dropped by
/// [`starting_sites_with`] and [`for_sites_with`] (on a scan they are noise).
pub const MIN_CREASE_EDGES: f64 = 3.0;

/// Crease detection: the vertex positions (the embedding, which the rest of the run never
/// reads) and the dihedral angle in degrees above which an edge is a crease edge
/// ([`Boundary::with_creases`]).
#[derive(Clone, Copy, Debug)]
pub struct Creases<'p> {
    /// Per vertex, its position.
    pub positions: &'p [DVec3],
    /// Dihedral angle (degrees) above which an edge is a crease edge.
    pub angle_deg: f64,
}

/// What a remesh keeps as curves of its output.
#[derive(Clone, Copy, Debug)]
pub struct Features<'p> {
    /// The boundary loops of an open mesh.
    pub loops: bool,
    /// The crease curves, detected with these settings.
    pub creases: Option<Creases<'p>>,
}

impl Features<'_> {
    /// The boundary loops only (the default of a remesh).
    pub const LOOPS: Features<'static> = Features {
        loops: true,
        creases: None,
    };
}

/// [`starting_sites`] keeping `features`: the loops' sites, then the crease curves' sites
/// ([`Boundary::crease_sites`], curves shorter than [`MIN_CREASE_EDGES`] output edges
/// dropped; a crease corner that is already a loop site is not added twice), then the rest
/// by `init`. When nothing is kept, or the kept curves would take all `n`, the `n` sites of
/// `init` alone.
///
/// # Errors
/// As [`crate::init::starting_sites`].
pub fn starting_sites_with(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    n: usize,
    init: crate::init::Init,
    seed: u64,
    density: Option<&[f64]>,
    features: Features<'_>,
) -> Result<Start, crate::Error> {
    let free = |too_few| -> Result<Start, crate::Error> {
        Ok(Start {
            sites: crate::init::starting_sites(mesh, geometry, n, init, seed)?,
            boundary: None,
            too_few,
        })
    };
    let Some(b) = kept_for(mesh, geometry, n, features) else {
        return free(None);
    };
    let spacing = crate::init::edge_length_for_sites(n as f64, geometry.total_area());
    let mut sites = b.sites(mesh, spacing, density);
    for p in b.crease_sites(mesh, spacing, density) {
        if !sites.contains(&p) {
            sites.push(p);
        }
    }
    if sites.len() >= n {
        return free(Some(sites.len()));
    }
    sites.extend(crate::init::starting_sites(
        mesh,
        geometry,
        n - sites.len(),
        init,
        seed,
    )?);
    Ok(Start {
        sites,
        boundary: Some(b),
        too_few: None,
    })
}

/// The curves `features` keeps on `mesh` for a run of `n` sites (corners and the shortest
/// crease over the output edge length of `n` sites); `None` when there are none.
fn kept_for(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    n: usize,
    features: Features<'_>,
) -> Option<Boundary> {
    if n == 0 {
        return None;
    }
    let spacing = crate::init::edge_length_for_sites(n as f64, geometry.total_area());
    let open = mesh.halfedges().any(|h| mesh.twin(h).is_none());
    let mut b = Boundary::new(mesh, geometry, spacing, DEFAULT_CORNER_ANGLE_DEG);
    if !(features.loops && open) {
        b.drop_loops(mesh);
    }
    if let Some(c) = features.creases {
        b = b.with_creases(
            mesh,
            geometry,
            c.positions,
            c.angle_deg,
            MIN_CREASE_EDGES * spacing,
        );
    }
    (!b.is_empty()).then_some(b)
}

/// The loops for a run from given `sites` (a sites file, a checkpoint): those of
/// [`starting_sites`] for their count, or `None` on a closed mesh or when no site lies on
/// a loop (the run is then a free one).
pub fn for_sites(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    sites: &[SurfacePoint],
) -> Option<Boundary> {
    for_sites_with(mesh, geometry, sites, Features::LOOPS)
}

/// [`for_sites`] keeping `features`: the curves of [`starting_sites_with`] for the sites'
/// count, or `None` when no site lies on one of them.
pub fn for_sites_with(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    sites: &[SurfacePoint],
    features: Features<'_>,
) -> Option<Boundary> {
    kept_for(mesh, geometry, sites.len(), features)
        .filter(|b| sites.iter().any(|s| b.motion(mesh, s) == Motion::Fixed))
}
