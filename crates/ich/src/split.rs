//! Splitting a many-source run into parts: an edge-path upper bound of every vertex's
//! distance to all sources, and groups of sources whose regions are compact.

use halfedge::{HalfedgeId, Location, Mesh, SurfacePoint};

use crate::queue::BucketQueue;
use crate::{Core, NONE};

/// Relative slack added to the edge-path bound: a window's distance and the sum of edge
/// lengths along the same straight path round differently (by ~1e-13 relative, and up to
/// `2 · SNAP · len` where an interval end snaps to a vertex), and a vertex whose true
/// distance came out above its bound would be lost.
const BOUND_SLACK: f64 = 1e-9;

/// Width of the bound pass's queue buckets, in mean edge lengths: within a bucket,
/// vertices pop in index order and are queued again when a shorter path comes later
/// (label correcting), which gives the same bounds as exact order.
const BOUND_BUCKET: f64 = 0.5;

/// The edge-path distance of every vertex to its nearest source (through the source's
/// face for an edge or face point, exactly), raised by [`BOUND_SLACK`] (infinite where no
/// source reaches), and at most `parts` groups of source indices ([`group`]). `heap` is
/// reset first and left empty.
pub(crate) fn split_sources(
    core: &Core<'_>,
    heap: &mut BucketQueue,
    sources: &[SurfacePoint],
    parts: usize,
) -> (Vec<f64>, Vec<Vec<u32>>) {
    let mesh = core.mesh;
    let n = mesh.n_vertices();
    // Vertex ids after the half-edges', as the propagation queues them (same queue size).
    let nh = mesh.n_halfedges() as u32;
    heap.reset(mesh.n_halfedges() + n);
    let mut dist = vec![f64::INFINITY; n];
    let mut label = vec![NONE; n];
    let mean = core.geometry.mean_edge_length();
    let inv = if mean > 0.0 && mean.is_finite() {
        1.0 / (BOUND_BUCKET * mean)
    } else {
        0.0
    };
    let relax =
        |dist: &mut [f64], label: &mut [u32], heap: &mut BucketQueue, v: u32, d: f64, k: u32| {
            let i = v as usize;
            if d < dist[i] || (d == dist[i] && k < label[i]) {
                dist[i] = d;
                label[i] = k;
                heap.push_or_decrease(nh + v, (d * inv) as u32);
            }
        };
    for (k, p) in sources.iter().enumerate() {
        let k = k as u32;
        match p.location(mesh) {
            Location::Vertex(v) => relax(&mut dist, &mut label, heap, v.0, 0.0, k),
            _ => {
                // The source's corners, in the layout `seed_in_face` uses.
                let f = p.face;
                let fr = &core.frames[f.halfedge(0).idx()];
                let (l0, c) = (fr.len, fr.c);
                let b = p.bary;
                let q = [b[1] * l0 + b[2] * c[0], b[2] * c[1]];
                let corners = [[0.0, 0.0], [l0, 0.0], c];
                for (v, corner) in mesh.face_vertices(f).into_iter().zip(corners) {
                    let d = (q[0] - corner[0]).hypot(q[1] - corner[1]);
                    relax(&mut dist, &mut label, heap, v.0, d, k);
                }
            }
        }
    }
    let adj = core.adjacency();
    while let Some((_, id)) = heap.pop() {
        let v = (id - nh) as usize;
        let (d, k) = (dist[v], label[v]);
        let range = adj.start[v] as usize..adj.start[v + 1] as usize;
        for (&u, &l) in adj.nbr[range.clone()].iter().zip(&adj.len[range]) {
            relax(&mut dist, &mut label, heap, u, d + l, k);
        }
    }
    let slack = BOUND_SLACK * mean;
    for d in dist.iter_mut() {
        *d += BOUND_SLACK * *d + slack;
    }
    (dist, group(mesh, &adj.rank, sources, &label, parts))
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
    /// Builds it from the propagation's half-edge frames (O(n)).
    pub(crate) fn build(core: &Core<'_>) -> Self {
        let n = core.mesh.n_vertices();
        let mut start = vec![0u32; n + 1];
        let tip = |i: usize| core.frames[HalfedgeId(i as u32).next().idx()].tail;
        for (i, fr) in core.frames.iter().enumerate() {
            start[fr.tail as usize + 1] += 1;
            if fr.twin == NONE {
                start[tip(i) as usize + 1] += 1;
            }
        }
        for v in 0..n {
            start[v + 1] += start[v];
        }
        let m = start[n] as usize;
        let (mut nbr, mut len) = (vec![0u32; m], vec![0.0; m]);
        let mut fill = start.clone();
        let mut put = |a: u32, b: u32, l: f64| {
            let at = fill[a as usize] as usize;
            nbr[at] = b;
            len[at] = l;
            fill[a as usize] += 1;
        };
        for (i, fr) in core.frames.iter().enumerate() {
            put(fr.tail, tip(i), fr.len);
            if fr.twin == NONE {
                put(tip(i), fr.tail, fr.len);
            }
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

    /// Breadth-first ranks from a far vertex of each component.
    fn bfs_rank(&self) -> Vec<u32> {
        let n = self.start.len() - 1;
        let mut rank = vec![NONE; n];
        let mut probe = vec![false; n];
        let mut queue = Vec::with_capacity(n);
        let mut order = Vec::new();
        for v0 in 0..n {
            if rank[v0] != NONE {
                continue;
            }
            // Components are disjoint: one marker array serves every probe.
            queue.clear();
            queue.push(v0 as u32);
            probe[v0] = true;
            let mut i = 0;
            while i < queue.len() {
                for &u in self.neighbours(queue[i] as usize) {
                    if !probe[u as usize] {
                        probe[u as usize] = true;
                        queue.push(u);
                    }
                }
                i += 1;
            }
            let far = queue[queue.len() - 1];
            let first = order.len();
            order.push(far);
            rank[far as usize] = 0;
            let mut i = first;
            while i < order.len() {
                for &u in self.neighbours(order[i] as usize) {
                    if rank[u as usize] == NONE {
                        rank[u as usize] = 0;
                        order.push(u);
                    }
                }
                i += 1;
            }
        }
        for (r, &v) in order.iter().enumerate() {
            rank[v as usize] = r as u32;
        }
        rank
    }
}
