//! The result of a run ([`DistanceField`]): per-vertex distances and nearest sources,
//! stored densely or by sorted slot, the kept windows per face, and the merge of a split
//! run's parts.

use halfedge::{FaceId, Mesh, SurfacePoint, VertexId};

use crate::api::Stats;
use crate::window::Window;
use crate::{NONE, angles, query};

/// Where a field stores each vertex's entries: at the vertex's index (dense), or, for a
/// run that reached few vertices (a radius-limited one), at its position among the reached
/// vertices, sorted (sparse), so that the field costs O(k) for k reached vertices.
#[derive(Clone, Debug, Default)]
pub(crate) struct Slots {
    pub(crate) sparse: Option<Vec<u32>>,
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
    pub(crate) fn memory_bytes(&self) -> usize {
        self.sparse.as_ref().map_or(0, |ids| ids.capacity() * 4)
    }
}

/// Result of one propagation: exact distance and nearest source per vertex, and the kept
/// windows for point queries when asked for.
#[derive(Clone, Debug)]
pub struct DistanceField {
    /// Vertex slots of `distance`, `source` and `vertex_via`.
    pub(crate) slots: Slots,
    pub(crate) n_vertices: usize,
    pub(crate) distance: Vec<f64>,
    pub(crate) source: Vec<u32>,
    /// All vertex distances of a sparse field, built on the first [`DistanceField::distances`].
    pub(crate) dense: std::sync::OnceLock<Vec<f64>>,
    pub(crate) sources: Vec<SurfacePoint>,
    /// Kept windows (all of them when `keep_windows`), and per face slot (`face_slots`)
    /// the range of `face_windows` listing the windows that light it.
    pub(crate) windows: Vec<Window>,
    pub(crate) face_slots: Slots,
    pub(crate) face_start: Vec<u32>,
    pub(crate) face_windows: Vec<u32>,
    /// For path tracing: per vertex slot, the window or pseudo-source that set its distance.
    pub(crate) vertex_via: Vec<Via>,
    /// Per face, the sources lying in it (face or edge points), for point queries.
    pub(crate) face_sources: std::collections::BTreeMap<u32, Vec<u32>>,
    pub(crate) kept: bool,
    /// Departure angles at the sources (log map), built with the kept windows.
    pub(crate) angles: angles::Angles,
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
    pub(crate) fn nearest_of(
        mesh: &Mesh,
        sources: Vec<SurfacePoint>,
        parts: Vec<DistanceField>,
    ) -> Self {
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
        // The first part's windows stay where they are (their indices do not move); the
        // others are appended one part at a time, each freed once moved, so the peak is the
        // total plus one part, not twice the total.
        let mut parts = parts.into_iter().enumerate();
        let mut windows = parts.next().map(|(_, p)| p.windows).unwrap_or_default();
        windows.reserve_exact(total as usize - windows.len());
        for (i, p) in parts {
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
