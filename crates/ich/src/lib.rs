//! `ich`: exact multi-source polyhedral geodesic distances by window propagation
//! (Chen–Han windows with Xin–Wang's filtering rule, propagated in per-half-edge batches
//! ordered by a priority queue).
//!
//! Input: a [`halfedge::Mesh`] with its [`halfedge::IntrinsicGeometry`] (edge lengths
//! only) and any number of sources given as [`halfedge::SurfacePoint`]s (vertex, edge or
//! face points). One run of [`GeodesicSolver::solve`] propagates every source at once; each
//! window carries its source's index, so each vertex gets the exact distance to its
//! *nearest* source and that source's index ([`DistanceField`]). With
//! [`Options::keep_windows`] the surviving windows are kept per face, and
//! [`DistanceField::query`] answers the distance, nearest source and geodesic direction at
//! any surface point exactly; [`DistanceField::path`] traces the geodesic back.
//!
//! Pruning: a window entering face ABC is dropped only when one of the face's vertices
//! provably reaches every point the window could light at least as fast (Xin–Wang's rule,
//! applied across all sources), and trimmed where another window on the same half-edge is
//! strictly shorter. Saddle vertices (angle sum > 2π) and boundary vertices with angle sum
//! > π become pseudo-sources, so geodesics bend around them.
//!
//! Order: windows wait on their half-edge, and the priority queue (an indexed heap) holds
//! half-edges, each under the least minimum distance of its waiting windows, plus the
//! pseudo-source vertices. Popping a half-edge propagates all its waiting windows
//! together, after comparing them with one another (a batch, as in VTP's window lists,
//! Qin et al. 2016, but keyed by distance). Keys are bucketed (four mean edges
//! wide) and a bucket pops in index order: with many sources, exact distance order jumps
//! from front to front and misses the cache at every step. No rule of the propagation
//! needs the exact order: the filter and the trimming compare real path lengths, a vertex
//! whose distance falls emits again, and a pseudo-source reached by a tied arrival after
//! it emitted emits again over the directions that arrival opens. The early stops use
//! the popped bucket's lower bound, below which nothing is queued any more. When no
//! windows are kept, the slots of propagated windows are reused, so the live set stays
//! small.
//!
//! Parallelism: a run with many sources is split ([`Options::parts`]; two parts by
//! default from [`AUTO_SPLIT_SOURCES`] sources on, without a radius limit or kept
//! windows): the sources are grouped into bands across the surface, each group
//! propagates as one rayon task, every vertex starting from an edge-path upper bound of
//! its distance to all sources (a real path length, so the filter stays exact and a
//! group's windows stop where another group's sources are nearer), and each vertex takes
//! the nearest answer. Split with kept windows (asked for), the field holds every group's
//! windows, so point queries, paths and the log map answer as for one run. The result
//! depends on the number of parts, never on the number of threads.
//!
//! ```
//! use halfedge::{TriangleSoup, SurfacePoint, VertexId};
//! use ich::{GeodesicSolver, Options};
//! // A flat unit square: distances are Euclidean.
//! let soup = TriangleSoup::from_positions(
//!     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
//!     vec![[0, 1, 2], [0, 2, 3]],
//! );
//! let (mesh, geometry) = soup.to_mesh()?;
//! let mut solver = GeodesicSolver::new(&mesh, &geometry);
//! let source = SurfacePoint::at_vertex(&mesh, VertexId(0)).unwrap();
//! let field = solver.solve(&[source], &Options::default())?;
//! assert!((field.distance(VertexId(2)) - 2f64.sqrt()).abs() < 1e-15);
//! assert_eq!(field.nearest_source(VertexId(2)), Some(0));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod angles;
mod query;
mod queue;
mod split;
mod window;

use halfedge::{FaceId, HalfedgeId, IntrinsicGeometry, Location, Mesh, SurfacePoint, VertexId};
use queue::BucketQueue;
use window::{Window, line_hit, to_frame_len};

pub use query::{Candidate, FaceCandidates, GeodesicPath, LogQuery, PointQuery};

pub(crate) const NONE: u32 = u32::MAX;

/// A pseudo-source that emitted from its arrival and ties as they were (see
/// `Bufs::emitted`).
const UNSAVED: u32 = u32::MAX - 1;

/// Width of the queue's distance buckets, in mean edge lengths. Within a bucket,
/// half-edges pop in index order, which walks memory in order where exact distance order
/// jumps between fronts (many sources); every rule of the propagation holds in any order,
/// so this trades a few more windows for fewer cache misses.
const BUCKET: f64 = 4.0;

/// Relative distance (to the edge length) within which a window's interval end or the
/// ray through a face's apex counts as reaching the vertex. Rounding in the unfolding is
/// about 1e-15 relative; the distance error this admits is at most `2 · SNAP · len`.
const SNAP: f64 = 1e-11;

/// Length of a 2D vector. Mesh coordinates are far from overflow, so plain `sqrt` serves
/// (libm's `hypot` was a tenth of the run time).
#[inline]
fn len2(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}

/// Relative difference within which two arrivals at a pseudo-source vertex count as a tie
/// (both incoming directions then shape the region the vertex must light).
const TIE: f64 = 1e-10;

/// Batch runs: how many neighbours on each side (in the order along the edge) a waiting
/// window is compared with. One is enough: two kept 0.5% fewer windows on horse (2.831 M
/// against 2.846 M) for 4% more instructions on kitten; none doubles horse's windows.
const PAIR_SCAN: usize = 1;

/// Angular slack (radians) added to a pseudo-source's shadow on each side.
const ARC_SLACK: f64 = 1e-9;

/// What can go wrong when solving.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A source is not a valid point of the mesh.
    #[error("source {index}: {reason}")]
    InvalidSource {
        /// Position of the source in the list.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// No sources were given.
    #[error("no sources given")]
    NoSources,
    /// An option is out of range (e.g. a negative or NaN maximum distance).
    #[error("invalid option: {reason}")]
    InvalidOption {
        /// What is wrong.
        reason: String,
    },
    /// A target vertex or face does not exist.
    #[error("invalid target: {reason}")]
    InvalidTarget {
        /// What is wrong.
        reason: String,
    },
}

/// Options of one propagation.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Keep the windows of every face so that [`DistanceField::query`] and
    /// [`DistanceField::path`] can answer at any surface point. Off: vertex distances only,
    /// less memory.
    pub keep_windows: bool,
    /// Stop propagating beyond this distance; vertices farther away stay unreached
    /// (infinite).
    pub max_distance: f64,
    /// Stop as soon as all these vertices have their final distance (empty: run to the
    /// end). Other vertices may then hold upper bounds only.
    pub targets: Vec<VertexId>,
    /// Stop as soon as the distance at every point of these faces is final (with
    /// `keep_windows`, point queries on them are then exact). Combined with `targets`:
    /// both must be met.
    pub target_faces: Vec<FaceId>,
    /// Into how many parts a run is split, each propagated as a task of rayon's pool
    /// (see [`GeodesicSolver::solve`]): 0 (the default) splits into [`AUTO_PARTS`] from
    /// [`AUTO_SPLIT_SOURCES`] sources on when there is no `max_distance` (a split run
    /// costs O(n), a radius-limited one O(reached)) and no windows are kept (merging the
    /// parts' windows copies them: about 1.65× the memory of one run), 1 runs unsplit; at
    /// most one part per source and [`MAX_PARTS`] in all (each part holds its own O(n)
    /// arrays). A run that stops at targets is never split. Exact either way; the result
    /// depends on the number of parts, never on the number of threads.
    pub parts: usize,
}

/// Parts that [`Options::parts`] = 0 splits a run into: measured best on two cores
/// (docs/BENCHMARKS.md); more parts on more cores are for the caller to ask.
pub const AUTO_PARTS: usize = 2;

/// Most parts a run is split into, whatever [`Options::parts`] asks.
pub const MAX_PARTS: usize = 32;

/// Sources from which [`Options::parts`] = 0 splits a run: with fewer, parts rarely get
/// regions of equal size, and the bound pass is paid for little.
pub const AUTO_SPLIT_SOURCES: usize = 8;

impl Default for Options {
    fn default() -> Self {
        Options {
            keep_windows: false,
            max_distance: f64::INFINITY,
            targets: Vec::new(),
            target_faces: Vec::new(),
            parts: 0,
        }
    }
}

/// Counters of one propagation, for benchmarks and diagnostics. A split run
/// ([`Options::parts`]) sums its parts' counters: a vertex that emits as a pseudo-source
/// in two parts counts in each.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Windows created.
    pub windows_created: usize,
    /// Windows that passed the filter and were propagated.
    pub windows_propagated: usize,
    /// Pseudo-source vertices that emitted windows.
    pub pseudo_sources: usize,
    /// Windows emitted by pseudo-source vertices.
    pub pseudo_windows: usize,
    /// Pseudo-sources that emitted again over new directions: a tied arrival reached
    /// them after they emitted.
    pub pseudo_repeats: usize,
}

/// Where a field stores each vertex's entries: at the vertex's index (dense), or, for a
/// run that reached few vertices (a radius-limited one), at its position among the reached
/// vertices, sorted (sparse), so that the field costs O(k) for k reached vertices.
#[derive(Clone, Debug, Default)]
pub(crate) struct Slots {
    sparse: Option<Vec<u32>>,
}

impl Slots {
    /// The slot of vertex (or face) `v`; `None` if a sparse index does not hold it.
    #[inline]
    pub(crate) fn get(&self, v: u32) -> Option<usize> {
        match &self.sparse {
            None => Some(v as usize),
            Some(ids) => ids.binary_search(&v).ok(),
        }
    }
    /// The entry of `v` in `values` (stored by slot), or `missing`.
    #[inline]
    pub(crate) fn read<T: Copy>(&self, values: &[T], v: u32, missing: T) -> T {
        self.get(v)
            .and_then(|s| values.get(s))
            .copied()
            .unwrap_or(missing)
    }
    fn memory_bytes(&self) -> usize {
        self.sparse.as_ref().map_or(0, |ids| ids.capacity() * 4)
    }
}

/// Result of one propagation: exact distance and nearest source per vertex, and the kept
/// windows for point queries when asked for.
#[derive(Clone, Debug)]
pub struct DistanceField {
    /// Vertex slots of `distance`, `source` and `vertex_via`.
    slots: Slots,
    n_vertices: usize,
    distance: Vec<f64>,
    source: Vec<u32>,
    /// All vertex distances of a sparse field, built on the first [`DistanceField::distances`].
    dense: std::sync::OnceLock<Vec<f64>>,
    sources: Vec<SurfacePoint>,
    /// Kept windows (all of them when `keep_windows`), and per face slot (`face_slots`)
    /// the range of `face_windows` listing the windows that light it.
    windows: Vec<Window>,
    face_slots: Slots,
    face_start: Vec<u32>,
    face_windows: Vec<u32>,
    /// For path tracing: per vertex slot, the window or pseudo-source that set its distance.
    vertex_via: Vec<Via>,
    /// Per face, the sources lying in it (face or edge points), for point queries.
    face_sources: std::collections::BTreeMap<u32, Vec<u32>>,
    kept: bool,
    /// Departure angles at the sources (log map), built with the kept windows.
    angles: angles::Angles,
    /// Counters.
    pub stats: Stats,
}

/// How a vertex got its distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Via {
    /// Not reached.
    None,
    /// Directly from source `k` (in the same face, or the source itself).
    Source(u32),
    /// Lit by window `w`.
    Window(u32),
    /// Along an edge from vertex `v`.
    Vertex(u32),
}

impl DistanceField {
    /// The field of a split run: per vertex, the nearest of the parts' answers (the
    /// lower source index on a tie), their counters summed, and, when the parts kept
    /// windows, all their windows (renumbered: part after part) with each vertex's path
    /// and departure angle taken from the part that won it.
    fn nearest_of(mesh: &Mesh, sources: Vec<SurfacePoint>, parts: Vec<DistanceField>) -> Self {
        let n = mesh.n_vertices();
        let mut distance = vec![f64::INFINITY; n];
        let mut source = vec![NONE; n];
        let mut winner = vec![u8::MAX; n];
        let mut stats = Stats::default();
        for (i, part) in parts.iter().enumerate() {
            for (v, ((d, s), w)) in distance
                .iter_mut()
                .zip(source.iter_mut())
                .zip(winner.iter_mut())
                .enumerate()
            {
                let (pd, ps) = (part.dist(v as u32), part.src(v as u32));
                if ps != NONE && (pd < *d || (pd == *d && ps < *s)) {
                    *d = pd;
                    *s = ps;
                    *w = i as u8;
                }
            }
            let t = part.stats;
            stats.windows_created += t.windows_created;
            stats.windows_propagated += t.windows_propagated;
            stats.pseudo_sources += t.pseudo_sources;
            stats.pseudo_windows += t.pseudo_windows;
            stats.pseudo_repeats += t.pseudo_repeats;
        }
        let kept = !parts.is_empty() && parts.iter().all(|p| p.kept);
        let mut field = DistanceField {
            slots: Slots::default(),
            n_vertices: n,
            distance,
            source,
            dense: std::sync::OnceLock::new(),
            face_sources: query::face_sources(mesh, &sources),
            sources,
            windows: Vec::new(),
            face_slots: Slots::default(),
            face_start: Vec::new(),
            face_windows: Vec::new(),
            vertex_via: Vec::new(),
            kept,
            angles: angles::Angles::default(),
            stats,
        };
        if !kept {
            return field;
        }
        // Window indices of part i start at offset[i] (all parts' windows together stay
        // far below u32::MAX: 2^31 windows would take over 100 GB).
        let mut offset = Vec::with_capacity(parts.len());
        let mut total = 0u32;
        for p in &parts {
            offset.push(total);
            total += p.windows.len() as u32;
        }
        let shift = |i: usize, wi: u32| if wi == NONE { NONE } else { wi + offset[i] };
        field.vertex_via = (0..n)
            .map(|v| match winner[v] {
                u8::MAX => Via::None,
                i => match parts[i as usize].via_of(v as u32) {
                    Via::Window(wi) => Via::Window(shift(i as usize, wi)),
                    via => via,
                },
            })
            .collect();
        let nf = mesh.n_faces();
        let mut start = Vec::with_capacity(nf + 1);
        let mut list = Vec::new();
        start.push(0u32);
        for f in mesh.faces() {
            for (i, p) in parts.iter().enumerate() {
                list.extend(p.windows_of(f).iter().map(|&wi| shift(i, wi)));
            }
            start.push(list.len() as u32);
        }
        field.face_start = start;
        field.face_windows = list;
        let angle_parts: Vec<_> = parts
            .iter()
            .zip(&offset)
            .map(|(p, &o)| (&p.angles, &p.windows[..], o))
            .collect();
        field.angles = angles::Angles::merge(&angle_parts, &winner);
        let mut windows = Vec::with_capacity(total as usize);
        for (i, p) in parts.into_iter().enumerate() {
            windows.extend(p.windows.into_iter().map(|mut w| {
                w.parent = shift(i, w.parent);
                w
            }));
        }
        field.windows = windows;
        field
    }

    /// Exact geodesic distance from `v` to its nearest source; infinite if unreached.
    #[inline]
    pub fn distance(&self, v: VertexId) -> f64 {
        self.dist(v.0)
    }
    /// All vertex distances (infinite where unreached). For a field that reached few
    /// vertices (radius-limited) the dense array is built on the first call.
    pub fn distances(&self) -> &[f64] {
        match &self.slots.sparse {
            None => &self.distance,
            Some(ids) => self.dense.get_or_init(|| {
                let mut all = vec![f64::INFINITY; self.n_vertices];
                for (&v, &d) in ids.iter().zip(&self.distance) {
                    all[v as usize] = d;
                }
                all
            }),
        }
    }
    /// Index (in the source list) of the nearest source of `v`; `None` if unreached.
    #[inline]
    pub fn nearest_source(&self, v: VertexId) -> Option<usize> {
        let s = self.src(v.0);
        (s != NONE).then_some(s as usize)
    }
    /// Distance of vertex `v` (infinite if unreached).
    #[inline]
    pub(crate) fn dist(&self, v: u32) -> f64 {
        self.slots.read(&self.distance, v, f64::INFINITY)
    }
    /// Nearest source of vertex `v` ([`NONE`] if unreached).
    #[inline]
    pub(crate) fn src(&self, v: u32) -> u32 {
        self.slots.read(&self.source, v, NONE)
    }
    /// How vertex `v` got its distance (kept windows only).
    pub(crate) fn via_of(&self, v: u32) -> Via {
        self.slots.read(&self.vertex_via, v, Via::None)
    }
    /// The kept windows lighting face `f`.
    pub(crate) fn windows_of(&self, f: FaceId) -> &[u32] {
        match self.face_slots.get(f.0) {
            Some(s) if s + 1 < self.face_start.len() => {
                &self.face_windows[self.face_start[s] as usize..self.face_start[s + 1] as usize]
            }
            _ => &[],
        }
    }
    /// The sources, as given.
    pub fn sources(&self) -> &[SurfacePoint] {
        &self.sources
    }
    /// Whether windows were kept (point queries and paths available).
    pub fn has_windows(&self) -> bool {
        self.kept
    }
    /// Memory held by the field, in bytes.
    pub fn memory_bytes(&self) -> usize {
        self.distance.capacity() * 8
            + self.source.capacity() * 4
            + self.slots.memory_bytes()
            + self.face_slots.memory_bytes()
            + self.dense.get().map_or(0, |d| d.capacity() * 8)
            + self.windows.capacity() * std::mem::size_of::<Window>()
            + (self.face_start.capacity() + self.face_windows.capacity()) * 4
            + self.vertex_via.capacity() * std::mem::size_of::<Via>()
            + self.angles.memory_bytes()
    }
}

/// Window slots at most (2^31, over 100 GB of windows: far beyond any mesh this runs on).
const MAX_WINDOWS: usize = 1 << 31;

/// What the queue holds: a half-edge with waiting windows, or a pseudo-source vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Event {
    Edge(u32),
    Vertex(u32),
}

/// A reusable exact geodesic solver for one mesh. Keeps its buffers between runs; every
/// run starts from a clean state, so reuse gives the same result as a fresh solver.
#[derive(Debug)]
pub struct GeodesicSolver<'a> {
    core: Core<'a>,
    /// One queue and set of working arrays per part of a split run (the first serves an
    /// unsplit one), kept between runs.
    work: Vec<Work>,
}

/// A part's queue and working arrays.
#[derive(Debug, Default)]
struct Work {
    heap: BucketQueue,
    scratch: Scratch,
    /// The bound pass's buckets ([`split::split_sources`]), kept for their capacity.
    buckets: Vec<Vec<u32>>,
}

/// What every run reads of the mesh (shared by the parts of a split run).
#[derive(Debug)]
struct Core<'a> {
    mesh: &'a Mesh,
    geometry: &'a IntrinsicGeometry,
    /// Vertices around which geodesics can bend.
    pseudo: Vec<bool>,
    /// Per half-edge, what the propagation reads of it, side by side (a face's three in
    /// 96 bytes: with many fronts every step lands somewhere new, and one cache line then
    /// serves what separate arrays would take three for).
    frames: Vec<Frame>,
    /// Per half-edge, the angle at its tail from the tail's first outgoing half-edge to it
    /// (summed in the same order as [`IntrinsicGeometry::corner_start`], so the same
    /// value): a pseudo-source finds its arrival's direction without walking its fan.
    corner_start: Vec<f64>,
    /// Width of the queue's distance buckets ([`BUCKET`] mean edges) and its inverse (0
    /// for a mesh without a usable edge length: one bucket, id order).
    bucket: f64,
    inv_bucket: f64,
    /// The vertex graph, for splitting runs (built on the first split run).
    adjacency: std::sync::OnceLock<split::Adjacency>,
}

/// A half-edge as the propagation sees it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    /// The apex of its face in its frame (tail at the origin, tip on the +x axis).
    pub c: [f64; 2],
    /// Its length (as the geometry has it).
    pub len: f64,
    /// Its twin, or [`NONE`] on the boundary.
    twin: u32,
    /// Its tail vertex.
    tail: u32,
}

/// A run's working arrays, lent to each [`Run`] and handed back clean.
#[derive(Debug, Default)]
struct Scratch {
    distance: Vec<f64>,
    source: Vec<u32>,
    via: Vec<Via>,
    arrival: Vec<Window>,
    apex_he: Vec<u32>,
    apex_q: Vec<f64>,
    edge_head: Vec<u32>,
    next_on_edge: Vec<u32>,
    windows: Vec<Window>,
    free: Vec<u32>,
    bufs: Bufs,
    /// Vertices whose entries differ from the clean state.
    touched_v: Vec<u32>,
    /// Half-edges that had waiting windows.
    touched_h: Vec<u32>,
}

/// Small per-run lists, kept between runs so that no event allocates.
#[derive(Debug, Default)]
struct Bufs {
    /// One half-edge's waiting windows: interval (to sort them along the edge) and slot.
    batch: Vec<(f64, f64, u32)>,
    /// Per vertex, the last of its tied arrivals in `ties` (else [`NONE`]).
    tie_head: Vec<u32>,
    /// Per pseudo-source vertex, what it has emitted at its current distance: [`NONE`]
    /// (nothing), [`UNSAVED`] (the arcs of its arrival and ties at that time), or an index
    /// into `ties`: the arcs of its tied arrivals below that index.
    emitted: Vec<u32>,
    /// Arrivals at pseudo-source vertices that tie with the recorded one, each with the
    /// index of the vertex's previous tie.
    ties: Vec<(Via, Window, u32)>,
    /// A pseudo-source's arrivals, the arcs they leave open, merged.
    vias: Vec<(Via, Window)>,
    arcs: Vec<(f64, f64)>,
    merged: Vec<(f64, f64)>,
    /// What a pseudo-source emitted before, when it emits again.
    old: Vec<(f64, f64)>,
    /// The part of one corner inside the arcs.
    pieces: Vec<(f64, f64)>,
    /// Per window of a batch, the parts where a neighbour beats it.
    cover: Vec<Cover>,
}

/// The parts of a window's interval where its neighbours along the edge are strictly
/// shorter: at most three per neighbour (two crossings), [`PAIR_SCAN`] neighbours a side.
#[derive(Clone, Copy, Debug, Default)]
struct Cover {
    n: u8,
    parts: [(f64, f64); 6 * PAIR_SCAN],
}

impl Cover {
    fn push(&mut self, a: f64, b: f64) {
        if (self.n as usize) < self.parts.len() {
            self.parts[self.n as usize] = (a, b);
            self.n += 1;
        }
    }
}

impl Scratch {
    /// Makes the arrays clean and sized for `n` vertices and `nh` half-edges: O(touched)
    /// after a run on the same mesh, O(n) the first time.
    fn prepare(&mut self, n: usize, nh: usize) {
        if self.distance.len() != n || self.edge_head.len() != nh {
            *self = Scratch {
                distance: vec![f64::INFINITY; n],
                source: vec![NONE; n],
                via: vec![Via::None; n],
                arrival: vec![Window::EMPTY; n],
                apex_he: vec![NONE; n],
                apex_q: vec![0.0; n],
                edge_head: vec![NONE; nh],
                bufs: Bufs {
                    tie_head: vec![NONE; n],
                    emitted: vec![NONE; n],
                    ..Bufs::default()
                },
                ..Scratch::default()
            };
            return;
        }
        for &v in &self.touched_v {
            let i = v as usize;
            self.bufs.tie_head[i] = NONE;
            self.bufs.emitted[i] = NONE;
            self.distance[i] = f64::INFINITY;
            self.source[i] = NONE;
            self.via[i] = Via::None;
            self.apex_he[i] = NONE;
        }
        for &h in &self.touched_h {
            self.edge_head[h as usize] = NONE;
        }
        self.touched_v.clear();
        self.touched_h.clear();
        self.next_on_edge.clear();
        self.windows.clear();
        self.free.clear();
        self.bufs.ties.clear();
    }
}

impl<'a> GeodesicSolver<'a> {
    /// Prepares a solver: classifies saddle and reflex boundary vertices and lays out every
    /// face once (O(n)).
    pub fn new(mesh: &'a Mesh, geometry: &'a IntrinsicGeometry) -> Self {
        let two_pi = 2.0 * std::f64::consts::PI;
        let pseudo = mesh
            .vertices()
            .map(|v| {
                let s = geometry.angle_sum(v);
                if mesh.is_boundary_vertex(v) {
                    s > std::f64::consts::PI
                } else {
                    s > two_pi
                }
            })
            .collect();
        let frames = mesh
            .halfedges()
            .map(|h| {
                let l = geometry.halfedge_length(mesh, h);
                let b = geometry.halfedge_length(mesh, h.prev());
                let a = geometry.halfedge_length(mesh, h.next());
                let cx = (l * l + b * b - a * a) / (2.0 * l);
                let cy = 2.0 * geometry.face_area(h.face()) / l;
                Frame {
                    c: [cx, cy],
                    len: l,
                    twin: mesh.twin(h).map_or(NONE, |t| t.0),
                    tail: mesh.tail(h).0,
                }
            })
            .collect();
        let mut corner_start = vec![0.0; mesh.n_halfedges()];
        for v in mesh.vertices() {
            let mut start = 0.0;
            for g in mesh.outgoing(v) {
                corner_start[g.idx()] = start;
                start += geometry.corner_angle(g);
            }
        }
        let bucket = BUCKET * geometry.mean_edge_length();
        let (bucket, inv_bucket) = if bucket > 0.0 && bucket.is_finite() {
            (bucket, 1.0 / bucket)
        } else {
            (0.0, 0.0)
        };
        GeodesicSolver {
            core: Core {
                mesh,
                geometry,
                pseudo,
                frames,
                corner_start,
                bucket,
                inv_bucket,
                adjacency: std::sync::OnceLock::new(),
            },
            work: Vec::new(),
        }
    }

    /// The mesh this solver works on.
    pub fn mesh(&self) -> &'a Mesh {
        self.core.mesh
    }

    /// Whether geodesics may bend at `v` (saddle, or boundary vertex with angle > π).
    pub fn is_pseudo_source_vertex(&self, v: VertexId) -> bool {
        self.core.pseudo[v.idx()]
    }

    /// Exact distances from all `sources` at once.
    ///
    /// With many sources the run is split ([`Options::parts`]): the sources are grouped
    /// into compact parts, each part propagates on its own thread, every vertex starting
    /// from an edge-path upper bound of its distance to *all* sources (so that a part's
    /// windows stop where another part's sources are nearer), and each vertex takes the
    /// nearest of the parts' answers. Exact either way; the result depends on the number of
    /// parts, never on the number of threads.
    ///
    /// # Errors
    /// [`Error::NoSources`], or [`Error::InvalidSource`] for a point outside the mesh or
    /// with invalid barycentric coordinates.
    pub fn solve(
        &mut self,
        sources: &[SurfacePoint],
        options: &Options,
    ) -> Result<DistanceField, Error> {
        if sources.is_empty() {
            return Err(Error::NoSources);
        }
        let mesh = self.core.mesh;
        let mut checked = Vec::with_capacity(sources.len());
        for (i, s) in sources.iter().enumerate() {
            let p = SurfacePoint::new(mesh, s.face, s.bary).map_err(|e| Error::InvalidSource {
                index: i,
                reason: e.to_string(),
            })?;
            checked.push(p);
        }
        if options.max_distance.is_nan() || options.max_distance < 0.0 {
            return Err(Error::InvalidOption {
                reason: format!("max_distance {} (must be >= 0)", options.max_distance),
            });
        }
        if let Some(f) = options
            .target_faces
            .iter()
            .find(|f| f.idx() >= mesh.n_faces())
        {
            return Err(Error::InvalidTarget {
                reason: format!("face {f} does not exist ({} faces)", mesh.n_faces()),
            });
        }
        if let Some(v) = options
            .targets
            .iter()
            .find(|v| v.idx() >= mesh.n_vertices())
        {
            return Err(Error::InvalidTarget {
                reason: format!("vertex {v} does not exist ({} vertices)", mesh.n_vertices()),
            });
        }
        let parts = parts_for(checked.len(), options);
        if self.work.len() < parts {
            self.work.resize_with(parts, Work::default);
        }
        if parts <= 1 {
            let own: Vec<u32> = (0..checked.len() as u32).collect();
            let field = run_part(&self.core, &mut self.work[0], &checked, &own, None, options);
            return Ok(field);
        }
        let (bound, groups) =
            split::split_sources(&self.core, &mut self.work[0].buckets, &checked, parts);
        let core = &self.core;
        use rayon::prelude::*;
        let fields: Vec<DistanceField> = self.work[..groups.len()]
            .par_iter_mut()
            .zip(groups.par_iter())
            .map(|(work, own)| run_part(core, work, &checked, own, Some(&bound), options))
            .collect();
        Ok(DistanceField::nearest_of(mesh, checked, fields))
    }
}

/// How many parts a run of `n_sources` sources is split into ([`Options::parts`]).
fn parts_for(n_sources: usize, options: &Options) -> usize {
    if !options.targets.is_empty() || !options.target_faces.is_empty() {
        return 1;
    }
    let parts = match options.parts {
        // A radius-limited run costs O(reached); the bound pass would make it O(n). Kept
        // windows are merged by copying, which took 1.65x the memory of one run (10
        // sources on turbineblade) for 10% of the time: asked for, not automatic.
        0 if n_sources >= AUTO_SPLIT_SOURCES
            && options.max_distance.is_infinite()
            && !options.keep_windows =>
        {
            AUTO_PARTS
        }
        0 => 1,
        p => p,
    };
    parts.min(n_sources).clamp(1, MAX_PARTS)
}

impl Core<'_> {
    /// Face `f` laid out in the frame of its half-edge 0 (its corners) and its point of
    /// barycentric coordinates `bary` there.
    fn face_point(&self, f: FaceId, bary: [f64; 3]) -> ([[f64; 2]; 3], [f64; 2]) {
        let h0 = f.halfedge(0);
        let (l0, c) = (self.len(h0), self.apex(h0));
        let p = [bary[1] * l0 + bary[2] * c[0], bary[2] * c[1]];
        ([[0.0, 0.0], [l0, 0.0], c], p)
    }

    /// The vertex graph ([`split::Adjacency`]), built on first use.
    fn adjacency(&self) -> &split::Adjacency {
        self.adjacency.get_or_init(|| split::Adjacency::build(self))
    }

    /// The queue bucket of distance `key` (saturating: huge keys share the queue's last
    /// bucket; NaN goes to bucket 0, where it joins the current one).
    #[inline]
    fn prio(&self, key: f64) -> u32 {
        (key * self.inv_bucket) as u32
    }

    /// The apex of half-edge `h`'s face in `h`'s frame.
    #[inline]
    fn apex(&self, h: HalfedgeId) -> [f64; 2] {
        self.frames[h.idx()].c
    }

    /// The length of half-edge `h`'s edge (as the geometry has it).
    #[inline]
    fn len(&self, h: HalfedgeId) -> f64 {
        self.frames[h.idx()].len
    }

    /// `h`'s twin ([`Mesh::twin`]).
    #[inline]
    fn twin(&self, h: HalfedgeId) -> Option<HalfedgeId> {
        let t = self.frames[h.idx()].twin;
        (t != NONE).then_some(HalfedgeId(t))
    }

    /// `h`'s tail, tip and opposite vertex ([`Mesh::tail`], [`Mesh::tip`],
    /// [`Mesh::opposite_vertex`]).
    #[inline]
    fn tail(&self, h: HalfedgeId) -> u32 {
        self.frames[h.idx()].tail
    }
    #[inline]
    fn tip(&self, h: HalfedgeId) -> u32 {
        self.frames[h.next().idx()].tail
    }
    #[inline]
    fn opp(&self, h: HalfedgeId) -> u32 {
        self.frames[h.prev().idx()].tail
    }
}

/// One propagation from the sources `own` (indices into `sources`, which every window
/// and vertex carries), on `work`'s queue and arrays. With `bound` (an upper bound of every
/// vertex's distance to all sources, from [`split::split_sources`]) vertices start at it
/// with no source: windows that cannot beat it stop, and a vertex this part's sources do
/// not bring below it stays unreached.
fn run_part(
    core: &Core<'_>,
    work: &mut Work,
    sources: &[SurfacePoint],
    own: &[u32],
    bound: Option<&[f64]>,
    options: &Options,
) -> DistanceField {
    let mesh = core.mesh;
    work.heap.reset(mesh.n_halfedges() + mesh.n_vertices());
    work.scratch.prepare(mesh.n_vertices(), mesh.n_halfedges());
    let sc = std::mem::take(&mut work.scratch);
    let mut run = Run {
        solver: core,
        heap: &mut work.heap,
        distance: sc.distance,
        source: sc.source,
        via: sc.via,
        arrival: sc.arrival,
        apex_he: sc.apex_he,
        apex_q: sc.apex_q,
        edge_head: sc.edge_head,
        next_on_edge: sc.next_on_edge,
        windows: sc.windows,
        kept: Vec::new(),
        stats: Stats::default(),
        max_distance: options.max_distance,
        keep: options.keep_windows,
        free: sc.free,
        bufs: sc.bufs,
        touched_v: sc.touched_v,
        touched_h: sc.touched_h,
    };
    if let Some(bound) = bound {
        for (v, (d, &u)) in run.distance.iter_mut().zip(bound).enumerate() {
            if u.is_finite() {
                *d = u;
                run.touched_v.push(v as u32);
            }
        }
    }
    for &k in own {
        run.seed(k, &sources[k as usize]);
    }
    let mut remaining_targets: Vec<VertexId> = options.targets.clone();
    let n_halfedges = mesh.n_halfedges() as u32;
    while let Some((prio, id)) = run.heap.pop() {
        // Every key still queued, or queued from now on, is at least this (a bucket
        // below the popped one, so that rounding in the bucketing cannot matter).
        let key = (prio as f64 - 1.0).max(0.0) * run.solver.bucket;
        if key > run.max_distance {
            break;
        }
        if !remaining_targets.is_empty() || !options.target_faces.is_empty() {
            remaining_targets.retain(|&t| run.distance[t.idx()] > key);
            // A point of face f is within the longest edge of a corner, so nothing
            // popped at or beyond max corner distance + longest edge can improve it.
            let faces_done = options.target_faces.iter().all(|&f| {
                let corners = mesh.face_vertices(f).map(|v| run.distance[v.idx()]);
                let longest = (0..3)
                    .map(|i| run.solver.geometry.halfedge_length(mesh, f.halfedge(i)))
                    .fold(0.0, f64::max);
                key >= corners.iter().copied().fold(0.0, f64::max) + longest
            });
            if remaining_targets.is_empty() && faces_done {
                break;
            }
        }
        if id < n_halfedges {
            run.propagate_list(id);
        } else {
            // Queued once, and again whenever its distance falls or a tie comes late.
            run.emit_pseudo_source(id - n_halfedges);
        }
    }
    if bound.is_some() {
        // Vertices left at their starting bound: not reached by this part.
        for &v in &run.touched_v {
            if run.source[v as usize] == NONE {
                run.distance[v as usize] = f64::INFINITY;
            }
        }
    }
    let (field, scratch) = run.finish(sources.to_vec());
    work.scratch = scratch;
    field
}

struct Run<'s, 'a> {
    solver: &'s Core<'a>,
    heap: &'s mut BucketQueue,
    distance: Vec<f64>,
    source: Vec<u32>,
    via: Vec<Via>,
    /// Per pseudo-source vertex, a copy of the window that set its distance (window slots
    /// are reused when no windows are kept, so `via` alone cannot be followed).
    arrival: Vec<Window>,
    /// Per vertex lit as the apex of a window's face: that window's half-edge (else
    /// [`NONE`]) and where the ray to the apex crosses it (Chen–Han's one angle, one split).
    apex_he: Vec<u32>,
    apex_q: Vec<f64>,
    /// Per half-edge, the last window waiting on it (created, not yet propagated); the
    /// waiting windows chain to the previous one through `next_on_edge`.
    edge_head: Vec<u32>,
    next_on_edge: Vec<u32>,
    windows: Vec<Window>,
    /// Indices of windows that passed the filter (they light their face).
    kept: Vec<u32>,
    stats: Stats,
    max_distance: f64,
    keep: bool,
    /// Window slots free for reuse (runs that keep no windows).
    free: Vec<u32>,
    bufs: Bufs,
    /// Vertices written this run, and half-edges that had waiting windows (to reset).
    touched_v: Vec<u32>,
    touched_h: Vec<u32>,
}

impl Run<'_, '_> {
    /// Queues `event` under `key` (or lowers its key).
    fn push(&mut self, key: f64, event: Event) {
        let id = match event {
            Event::Edge(he) => he,
            Event::Vertex(v) => self.solver.mesh.n_halfedges() as u32 + v,
        };
        let prio = self.solver.prio(key);
        self.heap.push_or_decrease(id, prio);
    }

    /// Lowers `v`'s distance to `d` if that is shorter (reached through `via`; `win` is
    /// the window for [`Via::Window`]); returns whether it did.
    fn update_vertex(&mut self, v: u32, d: f64, source: u32, via: Via, win: &Window) -> bool {
        let i = v as usize;
        let cur = self.distance[i];
        if d < cur && d <= self.max_distance {
            if self.solver.pseudo[i] {
                // Keep the replaced arrival if it ties: both directions bound the shadow.
                if cur - d <= TIE * d && self.source[i] != NONE {
                    // (Saving what was emitted keeps the replaced arrival already.)
                    if !self.save_emitted(v) && !self.continues(&self.arrival[i], win) {
                        let (via, arrival) = (self.via[i], self.arrival[i]);
                        self.add_tie(v, via, arrival);
                    }
                } else {
                    self.bufs.tie_head[i] = NONE;
                    self.bufs.emitted[i] = NONE;
                }
                self.arrival[i] = *win;
                self.push(d, Event::Vertex(v));
            }
            if cur == f64::INFINITY {
                self.touched_v.push(v);
            }
            self.distance[i] = d;
            self.source[i] = source;
            self.via[i] = via;
            self.apex_he[i] = NONE;
            true
        } else {
            // A later arrival within `TIE` of the recorded one (not one beyond the radius
            // limit at a vertex nothing has reached: that is no tie, and the vertex is not
            // in this run's reset list).
            if self.solver.pseudo[i]
                && cur.is_finite()
                && d >= cur
                && d - cur <= TIE * cur
                && self.source[i] != NONE
            {
                let head = self.bufs.tie_head[i];
                let repeats = self.continues(&self.arrival[i], win)
                    || (head != NONE && self.continues(&self.bufs.ties[head as usize].1, win));
                if !repeats {
                    // A tie arriving after the vertex emitted (its bucket popped before the
                    // window that brings it): queue the vertex again for the new directions.
                    let late = self.bufs.emitted[i] != NONE;
                    self.save_emitted(v);
                    self.add_tie(v, via, *win);
                    if late {
                        self.push(cur, Event::Vertex(v));
                    }
                }
            }
            false
        }
    }

    /// Whether `win` is a child of a window with the same unfolded source as `arrival` (same
    /// half-edge, source point and σ): then both reach a vertex along the same straight
    /// segment in that frame, so a tie between them adds no direction. (A child is created
    /// while its parent is propagated, before the parent's slot can be reused.)
    fn continues(&self, arrival: &Window, win: &Window) -> bool {
        if win.parent == NONE {
            return false;
        }
        let p = &self.windows[win.parent as usize];
        p.he == arrival.he
            && p.sx == arrival.sx
            && p.sy == arrival.sy
            && p.sigma == arrival.sigma
            && p.source == arrival.source
    }

    /// Before `v`'s arrivals change after it emitted: keeps its recorded arrival among its
    /// ties and marks every tie so far as emitted; returns whether it had to keep it.
    fn save_emitted(&mut self, v: u32) -> bool {
        if self.bufs.emitted[v as usize] != UNSAVED {
            return false;
        }
        let (via, arrival) = (self.via[v as usize], self.arrival[v as usize]);
        self.add_tie(v, via, arrival);
        self.bufs.emitted[v as usize] = self.bufs.ties.len() as u32;
        true
    }

    /// Records an arrival at pseudo-source `v` that ties with its recorded one.
    fn add_tie(&mut self, v: u32, via: Via, win: Window) {
        let b = &mut self.bufs;
        let prev = b.tie_head[v as usize];
        b.tie_head[v as usize] = b.ties.len() as u32;
        b.ties.push((via, win, prev));
    }

    /// Queues a window after updating the vertices its interval touches.
    fn add_window(&mut self, w: Window) {
        if !(w.b1 > w.b0) || !(w.sy <= 0.0) {
            return;
        }
        // A useless window holds no shortest path to any point, its interval ends included
        // (the filter is strict), so it need not even update them.
        let mut w = w;
        let Some(key) = self.useful(&mut w) else {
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
        let len = self.solver.len(h);
        let idx = reuse.unwrap_or(self.windows.len() as u32);
        // An interval end within rounding of a vertex lights the vertex: a ray exactly
        // through a vertex otherwise falls between two windows and lights neither.
        let snap = SNAP * len;
        if w.b0 <= snap {
            let d = w.distance_at(0.0, 0.0);
            let v = self.solver.tail(h);
            self.update_vertex(v, d, w.source, Via::Window(idx), &w);
        }
        if w.b1 >= len - snap {
            let d = w.distance_at(len, 0.0);
            let v = self.solver.tip(h);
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
        let c = self.solver.apex(h);
        let xc = w.sx + (c[0] - w.sx) * (-w.sy) / (c[1] - w.sy);
        if xc >= w.b0 - snap && xc <= w.b1 + snap {
            let d = w.sigma + len2(c[0] - w.sx, c[1] - w.sy);
            let vc = self.solver.opp(h);
            if self.update_vertex(vc, d, w.source, Via::Window(idx), &w) {
                self.apex_he[vc as usize] = w.he;
                self.apex_q[vc as usize] = xc;
            }
        }
        // Waits on its half-edge, which is queued under its least waiting key.
        self.push(key, Event::Edge(w.he));
    }

    /// Propagates every window waiting on half-edge `he`, in one go.
    fn propagate_list(&mut self, he: u32) {
        // The waiting windows with their intervals, sorted along the edge on these copied
        // keys (the comparisons then read no window).
        let mut batch = std::mem::take(&mut self.bufs.batch);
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
            let mut cover = std::mem::take(&mut self.bufs.cover);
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
            self.bufs.cover = cover;
        }
        for &(_, _, wi) in &batch {
            if self.windows[wi as usize].b1 > self.windows[wi as usize].b0 {
                self.propagate(wi);
            }
            if !self.keep {
                self.free.push(wi);
            }
        }
        self.bufs.batch = batch;
    }

    /// Starts the propagation from source `k`.
    fn seed(&mut self, k: u32, p: &SurfacePoint) {
        let mesh = self.solver.mesh;
        match p.location(mesh) {
            Location::Vertex(v) => {
                if self.source[v.idx()] != NONE && self.distance[v.idx()] == 0.0 {
                    // Another source at the same vertex came first and wins the tie.
                    return;
                }
                if self.distance[v.idx()] == f64::INFINITY {
                    self.touched_v.push(v.0);
                }
                self.distance[v.idx()] = 0.0;
                self.source[v.idx()] = k;
                self.via[v.idx()] = Via::Source(k);
                self.emit_from_vertex(v.0, 0.0, k, NONE, None);
            }
            Location::Edge(h, t) => {
                let faces = [Some(h), mesh.twin(h)];
                for g in faces.into_iter().flatten() {
                    // Express the point in face(g); the twin runs the other way.
                    let q = SurfacePoint::on_edge(g, if g == h { t } else { 1.0 - t });
                    self.seed_in_face(k, g.face(), q.bary);
                }
            }
            Location::Face(f, bary) => self.seed_in_face(k, f, bary),
        }
    }

    /// Windows from a point of face `f` (inside it or on its boundary) onto its edges.
    fn seed_in_face(&mut self, k: u32, f: FaceId, bary: [f64; 3]) {
        let mesh = self.solver.mesh;
        let (corners, p) = self.solver.face_point(f, bary);
        for (v, d) in mesh
            .face_vertices(f)
            .into_iter()
            .zip(corner_distances(corners, p))
        {
            self.update_vertex(v.0, d, k, Via::Source(k), &Window::EMPTY);
        }
        for i in 0..3 {
            let h = f.halfedge(i);
            if bary[(i + 2) % 3] == 0.0 {
                // The point lies on this edge: no window crosses it.
                continue;
            }
            let Some(g) = mesh.twin(h) else { continue };
            let (a, b) = (corners[i], corners[(i + 1) % 3]);
            // In h's frame (tail a, tip b) the point is above; g's frame is flipped.
            let len = self.solver.len(h);
            let ph = to_frame_len(p, a, b, len);
            self.add_window(Window {
                he: g.0,
                b0: 0.0,
                b1: len,
                sx: len - ph[0],
                sy: (-ph[1]).min(0.0),
                sigma: 0.0,
                source: k,
                parent: NONE,
                pseudo: NONE,
            });
        }
    }

    /// A vertex at distance `d` emits windows onto the opposite edge of every face around it.
    fn emit_from_vertex(
        &mut self,
        v: u32,
        d: f64,
        k: u32,
        pseudo: u32,
        arcs: Option<&[(f64, f64)]>,
    ) {
        let mesh = self.solver.mesh;
        let geom = self.solver.geometry;
        let pseudo = if pseudo == NONE { v } else { pseudo };
        let mut start = 0.0;
        let mut pieces = std::mem::take(&mut self.bufs.pieces);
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
            let dw = d + self.solver.len(h0);
            self.update_vertex(w.0, dw, k, Via::Vertex(v), &Window::EMPTY);
            // The far end of a boundary fan's last edge (elsewhere it is the next corner's
            // tip).
            if mesh.twin(h0.prev()).is_none() {
                let opp = mesh.opposite_vertex(h0);
                let dopp = d + self.solver.len(h0.prev());
                self.update_vertex(opp.0, dopp, k, Via::Vertex(v), &Window::EMPTY);
            }
            if pieces.is_empty() {
                continue;
            }
            let e = h0.next();
            let Some(g) = self.solver.twin(e) else {
                continue;
            };
            let len = self.solver.len(e);
            let apex = self.solver.apex(e);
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
        self.bufs.pieces = pieces;
    }

    /// Emits windows from pseudo-source `v` over the directions its arrivals leave open;
    /// queued again after it emitted (a tie that came later), only over the directions
    /// that are new.
    fn emit_pseudo_source(&mut self, v: u32) {
        let d = self.distance[v as usize];
        let k = self.source[v as usize];
        let emitted = self.bufs.emitted[v as usize];
        let mut vias = std::mem::take(&mut self.bufs.vias);
        let mut arcs = std::mem::take(&mut self.bufs.arcs);
        let mut merged = std::mem::take(&mut self.bufs.merged);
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
            let mut old = std::mem::take(&mut self.bufs.old);
            if !self.open_arcs(v, &vias, &mut arcs, &mut old) {
                let now = std::mem::take(&mut merged);
                let open: &[(f64, f64)] = if all { &FULL_CIRCLE } else { &now };
                subtract(open, &old, &mut merged);
                if !merged.is_empty() {
                    self.stats.pseudo_repeats += 1;
                    self.emit_from_vertex(v, d, k, v, Some(&merged));
                }
            }
            self.bufs.old = old;
        }
        self.bufs.emitted[v as usize] = UNSAVED;
        self.bufs.vias = vias;
        self.bufs.arcs = arcs;
        self.bufs.merged = merged;
    }

    /// Appends `v`'s tied arrivals with an index below `below` in `ties` ([`NONE`]: all).
    fn push_ties(&self, v: u32, below: u32, vias: &mut Vec<(Via, Window)>) {
        let mut t = self.bufs.tie_head[v as usize];
        while t != NONE {
            let (via, win, prev) = self.bufs.ties[t as usize];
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
        let total = self.solver.geometry.angle_sum(VertexId(v));
        let boundary = self.solver.mesh.is_boundary_vertex(VertexId(v));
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
        let mesh = self.solver.mesh;
        let geom = self.solver.geometry;
        let start = |h: HalfedgeId| self.solver.corner_start[h.idx()];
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
                let len = self.solver.len(h);
                let s = [w.sx, w.sy];
                // The corner of h's face at v starts at the half-edge leaving v in it.
                if self.solver.opp(h) == v {
                    let c = self.solver.apex(h);
                    // From C: ccw from C -> A.
                    return Some(
                        start(h.prev()) + angle([-c[0], -c[1]], [s[0] - c[0], s[1] - c[1]]),
                    );
                }
                if self.solver.tail(h) == v {
                    // Arrives through the face across h, just clockwise of A -> B.
                    // -|sy|: a source exactly on the edge line (+0.0) must not flip to +π.
                    return Some(start(h) + (-s[1].abs()).atan2(s[0]));
                }
                if self.solver.tip(h) == v {
                    let hb = h.next();
                    let end = start(hb) + geom.corner_angle(hb);
                    return Some(end + s[1].abs().atan2(len - s[0]));
                }
                None
            }
        }
    }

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
    fn useful(&self, w: &mut Window) -> Option<f64> {
        let h = HalfedgeId(w.he);
        let len = self.solver.len(h);
        let da = self.distance[self.solver.tail(h) as usize];
        let db = self.distance[self.solver.tip(h) as usize];
        let dc = self.distance[self.solver.opp(h) as usize];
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
        let c = self.solver.apex(h);
        // `|C q| >= c_y`, so the minimum below is at most `min(d0, d1) − c_y`: a C no
        // nearer than that cannot beat the window (this skips the square roots).
        if dc < d0.min(d1) - c[1] {
            let mut gmin = (d0 - len2(w.b0 - c[0], c[1])).min(d1 - len2(w.b1 - c[0], c[1]));
            // Mirror of C below the edge; S strictly between the edge and C' gives the minimum.
            let (mx, my) = (c[0], -c[1]);
            // (`sy == 0`: the line meets the edge at S itself, t = 0.)
            if w.sy > my && w.sy <= 0.0 {
                let t = -w.sy / (w.sy - my);
                let xq = w.sx + t * (w.sx - mx);
                if xq > w.b0 && xq < w.b1 {
                    gmin = gmin.min(w.sigma - len2(w.sx - mx, w.sy - my));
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

    /// Splits window `wi` onto the two far edges of the face it enters (cut where another
    /// window reaches the apex sooner), as children.
    fn propagate(&mut self, wi: u32) {
        let w = self.windows[wi as usize];
        let h = HalfedgeId(w.he);
        let len = self.solver.len(h);
        let c = self.solver.apex(h);
        let vc = VertexId(self.solver.opp(h));
        // No second filter here: the one at creation (`add_window`), with the apex lit at
        // the same time, leaves almost nothing for it (62 of 360 k windows on kitten), and
        // it cost a tenth of the run.
        let dist = |p: [f64; 2], q: [f64; 2]| len2(p[0] - q[0], p[1] - q[1]);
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
            if let Some(g) = self.solver.twin(h.prev()) {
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
            if let Some(g) = self.solver.twin(h.next()) {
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
        let lg = self.solver.len(g);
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

    /// The field of this run, and its working arrays (to be reset by the next run).
    fn finish(mut self, sources: Vec<SurfacePoint>) -> (DistanceField, Scratch) {
        let mesh = self.solver.mesh;
        let n = mesh.n_vertices();
        // Few vertices reached (a radius-limited run): store them sparsely, so the field
        // costs O(k), not O(n).
        let sparse = self.touched_v.len() * 8 < n;
        let (slots, reached): (Slots, Vec<u32>) = if sparse {
            let mut ids = self.touched_v.clone();
            ids.sort_unstable();
            ids.dedup();
            (
                Slots {
                    sparse: Some(ids.clone()),
                },
                ids,
            )
        } else {
            (Slots::default(), Vec::new())
        };
        let take = |v: &[f64]| -> Vec<f64> {
            if sparse {
                reached.iter().map(|&u| v[u as usize]).collect()
            } else {
                v.to_vec()
            }
        };
        let distance = take(&self.distance);
        let source: Vec<u32> = if sparse {
            reached.iter().map(|&u| self.source[u as usize]).collect()
        } else {
            self.source.clone()
        };
        let vertex_via: Vec<Via> = match (self.keep, sparse) {
            (false, _) => Vec::new(),
            (true, true) => reached.iter().map(|&u| self.via[u as usize]).collect(),
            (true, false) => self.via.clone(),
        };
        let (windows, face_slots, face_start, face_windows) = if self.keep {
            // Kept windows grouped by face (counting sort over the faces they light).
            let face_of = |wi: u32| HalfedgeId(self.windows[wi as usize].he).face().0;
            let face_slots = if sparse {
                let mut faces: Vec<u32> = self.kept.iter().map(|&wi| face_of(wi)).collect();
                faces.sort_unstable();
                faces.dedup();
                Slots {
                    sparse: Some(faces),
                }
            } else {
                Slots::default()
            };
            let n_slots = face_slots
                .sparse
                .as_ref()
                .map_or(mesh.n_faces(), |faces| faces.len());
            let slot = |wi: u32| face_slots.get(face_of(wi)).unwrap_or(0);
            let mut count = vec![0u32; n_slots + 1];
            for &wi in &self.kept {
                count[slot(wi) + 1] += 1;
            }
            for f in 0..n_slots {
                count[f + 1] += count[f];
            }
            let mut fill = count.clone();
            let mut list = vec![0u32; self.kept.len()];
            for &wi in &self.kept {
                let f = slot(wi);
                list[fill[f] as usize] = wi;
                fill[f] += 1;
            }
            (std::mem::take(&mut self.windows), face_slots, count, list)
        } else {
            (Vec::new(), Slots::default(), Vec::new(), Vec::new())
        };
        let face_sources = query::face_sources(mesh, &sources);
        let angles = if self.keep {
            let n_slots = distance.len();
            angles::Angles::build(
                &angles::Ctx {
                    mesh,
                    geometry: self.solver.geometry,
                    frames: &self.solver.frames,
                    windows: &windows,
                    sources: &sources,
                    distance: &self.distance,
                    via: &self.via,
                },
                if sparse { &reached } else { &self.touched_v },
                slots.clone(),
                n_slots,
            )
        } else {
            angles::Angles::default()
        };
        let field = DistanceField {
            angles,
            face_sources,
            slots,
            n_vertices: n,
            distance,
            source,
            dense: std::sync::OnceLock::new(),
            sources,
            windows,
            face_slots,
            face_start,
            face_windows,
            vertex_via,
            kept: self.keep,
            stats: self.stats,
        };
        // Hand the working arrays back for the next run (they are reset there).
        let scratch = Scratch {
            distance: self.distance,
            source: self.source,
            via: self.via,
            arrival: self.arrival,
            apex_he: self.apex_he,
            apex_q: self.apex_q,
            edge_head: self.edge_head,
            next_on_edge: self.next_on_edge,
            windows: self.windows,
            free: self.free,
            bufs: self.bufs,
            touched_v: self.touched_v,
            touched_h: self.touched_h,
        };
        (field, scratch)
    }
}

/// The distances from `p` to the three `corners` (of [`Core::face_point`]).
fn corner_distances(corners: [[f64; 2]; 3], p: [f64; 2]) -> [f64; 3] {
    corners.map(|c| (p[0] - c[0]).hypot(p[1] - c[1]))
}

/// Every direction around a vertex, as one arc.
const FULL_CIRCLE: [(f64, f64); 1] = [(f64::NEG_INFINITY, f64::INFINITY)];

/// The parts of `a` outside `b` (both sorted, disjoint interval lists), into `out`.
fn subtract(a: &[(f64, f64)], b: &[(f64, f64)], out: &mut Vec<(f64, f64)>) {
    out.clear();
    let mut j = 0;
    for &(mut lo, hi) in a {
        while j < b.len() && b[j].1 <= lo {
            j += 1;
        }
        let mut i = j;
        while i < b.len() && b[i].0 < hi {
            if b[i].0 > lo {
                out.push((lo, b[i].0));
            }
            lo = lo.max(b[i].1);
            i += 1;
        }
        if lo < hi {
            out.push((lo, hi));
        }
    }
}

/// Sorts a batch along the edge (by interval start, then end). Windows reach a half-edge
/// mostly in order along it (the list holds them newest first), so an insertion sort over
/// the reversed list does little work; a long batch goes to the library sort.
fn sort_batch(batch: &mut [(f64, f64, u32)]) {
    if batch.len() > 48 {
        batch.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        return;
    }
    batch.reverse();
    insertion_sort(batch, |a, b| interval_less((a.0, a.1), (b.0, b.1)));
}

/// Intervals in order of start, then end.
#[inline]
fn interval_less(a: (f64, f64), b: (f64, f64)) -> bool {
    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
}

/// Sorts a short or nearly sorted slice (the library sort's set-up costs more there).
fn insertion_sort<T: Copy>(v: &mut [T], less: impl Fn(&T, &T) -> bool) {
    for i in 1..v.len() {
        let x = v[i];
        let mut j = i;
        while j > 0 && less(&x, &v[j - 1]) {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = x;
    }
}

/// Whether the intervals `covered` (where other windows beat `w`) cover all of `w`'s
/// interval; trims the covered ends of `w` otherwise.
fn trim_covered(w: &mut Window, covered: &mut [(f64, f64)]) -> bool {
    if covered.is_empty() {
        return false;
    }
    covered.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    // Merge in place, then see what is left of [b0, b1].
    let mut m = 0;
    for i in 0..covered.len() {
        let (a, b) = covered[i];
        if m > 0 && a <= covered[m - 1].1 {
            covered[m - 1].1 = covered[m - 1].1.max(b);
        } else {
            covered[m] = (a, b);
            m += 1;
        }
    }
    let merged = &covered[..m];
    if merged.iter().any(|&(a, b)| a <= w.b0 && b >= w.b1) {
        return true;
    }
    if let Some(&(a, b)) = merged.first()
        && a <= w.b0
        && b > w.b0
    {
        w.b0 = b;
    }
    if let Some(&(a, b)) = merged.last()
        && b >= w.b1
        && a < w.b1
    {
        w.b1 = a;
    }
    !(w.b1 > w.b0)
}

/// Compares two windows on the same half-edge over their common interval: appends to
/// `ca` the parts where `b` is strictly shorter than `a`, and to `cb` those where `a` is.
/// The two distance functions cross where `|S − X| − |S' − X| = σ' − σ`, at most two points
/// of the edge (a hyperbola meets a line); between crossings the sign is read at the
/// midpoint, and the ends must agree (not strictly), so rounding in a root cannot hand a
/// part to the wrong window.
fn compare_pair(a: &Window, b: &Window, ca: &mut Cover, cb: &mut Cover) {
    let lo = a.b0.max(b.b0);
    let hi = a.b1.min(b.b1);
    if !(hi > lo) {
        return;
    }
    let (w, other) = (a, b);
    let k = other.sigma - w.sigma;
    let alpha = -2.0 * (w.sx - other.sx);
    let beta = w.sx * w.sx + w.sy * w.sy - other.sx * other.sx - other.sy * other.sy;
    let bk = beta - k * k;
    let qa = alpha * alpha - 4.0 * k * k;
    let qb = 2.0 * alpha * bk + 8.0 * k * k * other.sx;
    let qc = bk * bk - 4.0 * k * k * (other.sx * other.sx + other.sy * other.sy);
    // The roots, in order (NaN when absent).
    let (mut r0, mut r1) = (f64::NAN, f64::NAN);
    if qa.abs() > 1e-300 {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let sq = disc.sqrt();
            // Numerically stable pair of roots.
            let q = -0.5 * (qb + qb.signum() * sq);
            if q != 0.0 {
                (r0, r1) = (q / qa, qc / q);
            } else {
                r0 = -qb / (2.0 * qa);
            }
        }
    } else if qb != 0.0 {
        r0 = -qc / qb;
    }
    if r1 < r0 {
        (r0, r1) = (r1, r0);
    }
    let mut cuts = [lo; 4];
    let mut n = 1;
    for r in [r0, r1] {
        if r > lo && r < hi && r > cuts[n - 1] {
            cuts[n] = r;
            n += 1;
        }
    }
    cuts[n] = hi;
    n += 1;
    // Distances at the cuts, each computed once for both directions.
    let mut da = [0.0; 4];
    let mut db = [0.0; 4];
    for i in 0..n {
        da[i] = a.distance_at(cuts[i], 0.0);
        db[i] = b.distance_at(cuts[i], 0.0);
    }
    for i in 0..n - 1 {
        let m = 0.5 * (cuts[i] + cuts[i + 1]);
        let (ma, mb) = (a.distance_at(m, 0.0), b.distance_at(m, 0.0));
        if mb < ma && db[i] <= da[i] && db[i + 1] <= da[i + 1] {
            ca.push(cuts[i], cuts[i + 1]);
        } else if ma < mb && da[i] <= db[i] && da[i + 1] <= db[i + 1] {
            cb.push(cuts[i], cuts[i + 1]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subtract_keeps_the_parts_of_a_outside_b() {
        let mut out = Vec::new();
        subtract(
            &[(0.0, 10.0), (20.0, 30.0)],
            &[(2.0, 3.0), (9.0, 21.0)],
            &mut out,
        );
        assert_eq!(out, vec![(0.0, 2.0), (3.0, 9.0), (21.0, 30.0)]);
        subtract(&[(0.0, 1.0)], &[(-1.0, 2.0)], &mut out);
        assert!(out.is_empty());
        subtract(
            &[(f64::NEG_INFINITY, f64::INFINITY)],
            &[(0.0, 1.0), (2.0, 3.0)],
            &mut out,
        );
        assert_eq!(
            out,
            vec![(f64::NEG_INFINITY, 0.0), (1.0, 2.0), (3.0, f64::INFINITY)]
        );
        subtract(&[(0.0, 1.0)], &[], &mut out);
        assert_eq!(out, vec![(0.0, 1.0)]);
    }

    /// The bucketed order must give the distances of (nearly) exact distance order: one run
    /// with the default buckets, one with buckets a millionth of a mean edge wide, on a
    /// mesh with saddle vertices (the torus's inner ring) and many sources.
    #[test]
    fn bucketed_order_gives_the_distances_of_exact_order() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/torus.obj");
        let (mesh, geom) = halfedge::io::read_path(&path).unwrap().to_mesh().unwrap();
        let mut state = 0x1234_u64;
        let sources: Vec<SurfacePoint> = (0..40)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let f = FaceId((state >> 33) as u32 % mesh.n_faces() as u32);
                let (u, w) = ((state >> 11) as f64 / (1u64 << 53) as f64, 0.3);
                SurfacePoint::new(&mesh, f, [u * (1.0 - w), (1.0 - u) * (1.0 - w), w]).unwrap()
            })
            .collect();
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        assert!(solver.core.bucket > 0.0);
        // One run each (no split), so that only the order differs.
        let one = Options {
            parts: 1,
            ..Options::default()
        };
        let coarse = solver.solve(&sources, &one).unwrap();
        solver.core.bucket = 1e-6 * geom.mean_edge_length();
        solver.core.inv_bucket = 1.0 / solver.core.bucket;
        let fine = solver.solve(&sources, &one).unwrap();
        assert!(fine.stats.pseudo_sources > 0, "no saddle vertex reached");
        for v in mesh.vertices() {
            let (a, b) = (coarse.distance(v), fine.distance(v));
            assert!(
                (a - b).abs() <= 1e-12 * b.max(geom.mean_edge_length()),
                "vertex {v}: {a} bucketed, {b} exact order"
            );
        }
    }
}
