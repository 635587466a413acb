//! Splitting a many-source run into parts: an edge-path upper bound of every vertex's
//! distance to all sources, and groups of sources whose regions are compact.

use halfedge::{Location, Mesh, SurfacePoint};

use crate::NONE;
use crate::solver::{MeshTables, corner_distances};

/// Relative slack added to the edge-path bound: a window's distance and the sum of edge
/// lengths along the same straight path round differently (by ~1e-13 relative, and up to
/// `2 · SNAP · len` where an interval end snaps to a vertex), and a vertex whose true
/// distance came out above its bound would be lost.
const BOUND_SLACK: f64 = 1e-9;

/// Width of the bound pass's buckets, in mean edge lengths.
const BOUND_BUCKET: f64 = 0.5;

/// Buckets of the bound pass at most: farther distances share the last one (still exact:
/// the pass corrects labels in any order; only its speed depends on the order).
const MAX_BOUND_BUCKETS: usize = 1 << 16;

/// The edge-path distance of every vertex to its nearest source (through the source's
/// face for an edge or face point, exactly), raised by [`BOUND_SLACK`] (infinite where no
/// source reaches), and at most `parts` groups of source indices ([`group`]).
///
/// A label-correcting pass over distance buckets (Dial's buckets, [`BOUND_BUCKET`] wide):
/// a vertex is queued again whenever its label falls, and a bucket is walked in the order
/// it was filled; a stale entry (its vertex since lowered into another bucket) is skipped.
/// `buckets` is scratch kept between runs (left empty).
pub(crate) fn split_sources(
    tables: &MeshTables<'_>,
    buckets: &mut Vec<Vec<u32>>,
    sources: &[SurfacePoint],
    parts: usize,
) -> (Vec<f64>, Vec<Vec<u32>>) {
    let mesh = tables.mesh;
    let n = mesh.n_vertices();
    // Label and distance side by side: one cache line per relaxation.
    let mut lab = vec![(f64::INFINITY, NONE); n];
    let mean = tables.geometry.mean_edge_length();
    let inv = if mean > 0.0 && mean.is_finite() {
        1.0 / (BOUND_BUCKET * mean)
    } else {
        0.0
    };
    let bucket_of = |d: f64| ((d * inv) as usize).min(MAX_BOUND_BUCKETS - 1);
    let relax = |lab: &mut [(f64, u32)], buckets: &mut Vec<Vec<u32>>, v: u32, d: f64, k: u32| {
        let e = &mut lab[v as usize];
        if d < e.0 || (d == e.0 && k < e.1) {
            *e = (d, k);
            let b = bucket_of(d);
            if buckets.len() <= b {
                buckets.resize_with(b + 1, Vec::new);
            }
            buckets[b].push(v);
        }
    };
    for (k, p) in sources.iter().enumerate() {
        let k = k as u32;
        match p.location(mesh) {
            Location::Vertex(v) => relax(&mut lab, buckets, v.0, 0.0, k),
            _ => {
                // The source's corners, computed as `seed_in_face` computes them.
                let (corners, q) = tables.face_point(p.face, p.bary);
                let d = corner_distances(corners, q);
                for (v, d) in mesh.face_vertices(p.face).into_iter().zip(d) {
                    relax(&mut lab, buckets, v.0, d, k);
                }
            }
        }
    }
    let adj = tables.adjacency();
    let mut b = 0;
    while b < buckets.len() {
        let mut i = 0;
        while i < buckets[b].len() {
            let v = buckets[b][i] as usize;
            i += 1;
            let (d, k) = lab[v];
            if bucket_of(d) != b {
                continue;
            }
            let range = adj.start[v] as usize..adj.start[v + 1] as usize;
            for (&u, &l) in adj.nbr[range.clone()].iter().zip(&adj.len[range]) {
                relax(&mut lab, buckets, u, d + l, k);
            }
        }
        buckets[b].clear();
        b += 1;
    }
    let slack = BOUND_SLACK * mean;
    let bound = lab
        .iter()
        .map(|&(d, _)| d + BOUND_SLACK * d + slack)
        .collect();
    let label: Vec<u32> = lab.iter().map(|&(_, k)| k).collect();
    (bound, group(mesh, &adj.rank, sources, &label, parts))
}

/// Groups the sources by where they lie along `rank` (a breadth-first order of the
/// vertices from a far vertex, [`Adjacency::rank`]: bands across the surface), cut into
/// `parts` runs of about equal region size (`label`: each vertex's nearest source by edge
/// paths). A source without a region (a duplicate) joins a group all the same.
fn group(
    mesh: &Mesh,
    rank: &[u32],
    sources: &[SurfacePoint],
    label: &[u32],
    parts: usize,
) -> Vec<Vec<u32>> {
    let mut weight = vec![0usize; sources.len()];
    for &k in label {
        if k != NONE {
            weight[k as usize] += 1;
        }
    }
    let mut order: Vec<(u32, u32)> = sources
        .iter()
        .enumerate()
        .map(|(k, p)| (rank[mesh.face_vertices(p.face)[0].idx()], k as u32))
        .collect();
    order.sort_unstable();
    let total: usize = weight.iter().sum::<usize>().max(1);
    let mut groups: Vec<Vec<u32>> = vec![Vec::new(); parts];
    let mut acc = 0usize;
    for &(_, k) in &order {
        let g = (acc * parts / total).min(parts - 1);
        groups[g].push(k);
        acc += weight[k as usize];
    }
    groups.retain(|g| !g.is_empty());
    for g in &mut groups {
        g.sort_unstable();
    }
    groups
}

/// The mesh's vertex graph in compressed rows (built on the first split run).
#[derive(Debug)]
pub(crate) struct Adjacency {
    /// Per vertex, where its neighbours start in `nbr` and `len` (`n + 1` entries).
    start: Vec<u32>,
    /// Neighbours (across every edge, boundary edges both ways) and edge lengths.
    nbr: Vec<u32>,
    len: Vec<f64>,
    /// Per vertex, its position in a breadth-first order from a far vertex, component by
    /// component (a double sweep: the last vertex a first search reaches).
    pub(crate) rank: Vec<u32>,
}

impl Adjacency {
    /// Builds it from the mesh's fans (O(n)): each vertex's neighbours in fan order, the
    /// far end of a boundary fan's last edge included.
    pub(crate) fn build(tables: &MeshTables<'_>) -> Self {
        let mesh = tables.mesh;
        let n = mesh.n_vertices();
        let mut start = Vec::with_capacity(n + 1);
        let mut nbr = Vec::with_capacity(mesh.n_halfedges() + n / 8);
        let mut len = Vec::with_capacity(mesh.n_halfedges() + n / 8);
        start.push(0u32);
        for v in mesh.vertices() {
            for h in mesh.outgoing(v) {
                let e = &tables.frames[h.idx()];
                nbr.push(tables.frames[h.next().idx()].tail);
                len.push(e.len);
                let p = &tables.frames[h.prev().idx()];
                if p.twin == NONE {
                    nbr.push(p.tail);
                    len.push(p.len);
                }
            }
            start.push(nbr.len() as u32);
        }
        let mut adj = Adjacency {
            start,
            nbr,
            len,
            rank: Vec::new(),
        };
        adj.rank = adj.bfs_rank();
        adj
    }

    fn neighbours(&self, v: usize) -> &[u32] {
        &self.nbr[self.start[v] as usize..self.start[v + 1] as usize]
    }

    /// Appends to `order` the vertices reached from `from` breadth first, marking them in
    /// `seen` (`from` must be unmarked).
    fn sweep(&self, from: u32, seen: &mut [bool], order: &mut Vec<u32>) {
        let mut i = order.len();
        seen[from as usize] = true;
        order.push(from);
        while i < order.len() {
            for &u in self.neighbours(order[i] as usize) {
                if !seen[u as usize] {
                    seen[u as usize] = true;
                    order.push(u);
                }
            }
            i += 1;
        }
    }

    /// Breadth-first ranks from a far vertex of each component: a first sweep from the
    /// component's least vertex finds the vertex it reaches last, the second starts there.
    fn bfs_rank(&self) -> Vec<u32> {
        let n = self.start.len() - 1;
        // Components are disjoint: one marker array serves every probe.
        let (mut probed, mut ranked) = (vec![false; n], vec![false; n]);
        let (mut probe, mut order) = (Vec::new(), Vec::with_capacity(n));
        for v0 in 0..n {
            if ranked[v0] {
                continue;
            }
            probe.clear();
            self.sweep(v0 as u32, &mut probed, &mut probe);
            let far = probe[probe.len() - 1];
            self.sweep(far, &mut ranked, &mut order);
        }
        let mut rank = vec![NONE; n];
        for (r, &v) in order.iter().enumerate() {
            rank[v as usize] = r as u32;
        }
        rank
    }
}
