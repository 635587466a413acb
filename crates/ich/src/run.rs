//! One run's loop: the run's state ([`Run`]), seeding a part and popping its queue
//! ([`run_part`]), lowering vertex distances and recording tied arrivals, and handing the
//! result back as a field.

use halfedge::{HalfedgeId, SurfacePoint, VertexId};

use crate::api::{Interrupt, Options, Stats};
use crate::field::{DistanceField, Slots, Via};
use crate::queue::BucketQueue;
use crate::solver::{MeshTables, RunLists, Scratch, UNSAVED, Work};
use crate::window::Window;
use crate::{NONE, angles, query};

/// Relative difference within which two arrivals at a pseudo-source vertex count as a tie
/// (both incoming directions then shape the region the vertex must light).
const TIE: f64 = 1e-10;

/// What the queue holds: a half-edge with waiting windows, or a pseudo-source vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Event {
    Edge(u32),
    Vertex(u32),
}

/// One propagation from the sources `own` (indices into `sources`, which every window
/// and vertex carries), on `work`'s queue and arrays. With `bound` (an upper bound of every
/// vertex's distance to all sources, from [`split::split_sources`]) vertices start at it
/// with no source: windows that cannot beat it stop, and a vertex this part's sources do
/// not bring below it stays unreached.
///
/// [`split::split_sources`]: crate::split::split_sources
pub(crate) fn run_part(
    tables: &MeshTables<'_>,
    work: &mut Work,
    sources: &[SurfacePoint],
    own: &[u32],
    bound: Option<&[f64]>,
    options: &Options,
) -> Option<DistanceField> {
    let mesh = tables.mesh;
    work.heap.reset(mesh.n_halfedges() + mesh.n_vertices());
    work.scratch.prepare(mesh.n_vertices(), mesh.n_halfedges());
    let sc = std::mem::take(&mut work.scratch);
    let mut run = Run {
        tables,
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
        lists: sc.lists,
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
    // Every this many seeds or popped windows the deadline and the interrupt are checked.
    const DEADLINE_STRIDE: usize = 4096;
    let past_deadline = || {
        options
            .interrupt
            .as_ref()
            .is_some_and(Interrupt::is_triggered)
            || options
                .deadline
                .is_some_and(|d| std::time::Instant::now() >= d)
    };
    let mut late = false;
    for (i, &k) in own.iter().enumerate() {
        if i % DEADLINE_STRIDE == DEADLINE_STRIDE - 1 && past_deadline() {
            late = true;
            break;
        }
        run.seed(k, &sources[k as usize]);
    }
    let mut remaining_targets: Vec<VertexId> = options.targets.clone();
    let n_halfedges = mesh.n_halfedges() as u32;
    let mut popped = 0usize;
    while !late && let Some((prio, id)) = run.heap.pop() {
        popped += 1;
        if popped.is_multiple_of(DEADLINE_STRIDE) && past_deadline() {
            late = true;
            break;
        }
        // Every key still queued, or queued from now on, is at least this (a bucket
        // below the popped one, so that rounding in the bucketing cannot matter).
        let key = (prio as f64 - 1.0).max(0.0) * run.tables.bucket;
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
                    .map(|i| run.tables.geometry.halfedge_length(mesh, f.halfedge(i)))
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
    (!late).then_some(field)
}

/// One propagation's state: the mesh tables and the part's queue, the vertex and window
/// arrays (taken from a [`Scratch`] and handed back by [`Run::finish`]), and the counters.
pub(crate) struct Run<'s, 'a> {
    pub(crate) tables: &'s MeshTables<'a>,
    pub(crate) heap: &'s mut BucketQueue,
    pub(crate) distance: Vec<f64>,
    pub(crate) source: Vec<u32>,
    pub(crate) via: Vec<Via>,
    /// Per pseudo-source vertex, a copy of the window that set its distance (window slots
    /// are reused when no windows are kept, so `via` alone cannot be followed).
    pub(crate) arrival: Vec<Window>,
    /// Per vertex lit as the apex of a window's face: that window's half-edge (else
    /// [`NONE`]) and where the ray to the apex crosses it (Chen–Han's one angle, one split).
    pub(crate) apex_he: Vec<u32>,
    pub(crate) apex_q: Vec<f64>,
    /// Per half-edge, the last window waiting on it (created, not yet propagated); the
    /// waiting windows chain to the previous one through `next_on_edge`.
    pub(crate) edge_head: Vec<u32>,
    pub(crate) next_on_edge: Vec<u32>,
    pub(crate) windows: Vec<Window>,
    /// Indices of windows that passed the filter (they light their face).
    pub(crate) kept: Vec<u32>,
    pub(crate) stats: Stats,
    pub(crate) max_distance: f64,
    pub(crate) keep: bool,
    /// Window slots free for reuse (runs that keep no windows).
    pub(crate) free: Vec<u32>,
    pub(crate) lists: RunLists,
    /// Vertices written this run, and half-edges that had waiting windows (to reset).
    pub(crate) touched_v: Vec<u32>,
    pub(crate) touched_h: Vec<u32>,
}

impl Run<'_, '_> {
    /// Queues `event` under `key` (or lowers its key).
    pub(crate) fn push(&mut self, key: f64, event: Event) {
        let id = match event {
            Event::Edge(he) => he,
            Event::Vertex(v) => self.tables.mesh.n_halfedges() as u32 + v,
        };
        let prio = self.tables.bucket_of(key);
        self.heap.push_or_decrease(id, prio);
    }

    /// Lowers `v`'s distance to `d` if that is shorter (reached through `via`; `win` is
    /// the window for [`Via::Window`]); returns whether it did.
    pub(crate) fn update_vertex(
        &mut self,
        v: u32,
        d: f64,
        source: u32,
        via: Via,
        win: &Window,
    ) -> bool {
        let i = v as usize;
        let cur = self.distance[i];
        if d < cur && d <= self.max_distance {
            if self.tables.pseudo[i] {
                // Keep the replaced arrival if it ties: both directions bound the shadow.
                if cur - d <= TIE * d && self.source[i] != NONE {
                    // (Saving what was emitted keeps the replaced arrival already.)
                    if !self.save_emitted(v) && !self.continues(&self.arrival[i], win) {
                        let (via, arrival) = (self.via[i], self.arrival[i]);
                        self.add_tie(v, via, arrival);
                    }
                } else {
                    self.lists.tie_head[i] = NONE;
                    self.lists.emitted[i] = NONE;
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
            if self.tables.pseudo[i]
                && cur.is_finite()
                && d >= cur
                && d - cur <= TIE * cur
                && self.source[i] != NONE
            {
                let head = self.lists.tie_head[i];
                let repeats = self.continues(&self.arrival[i], win)
                    || (head != NONE && self.continues(&self.lists.ties[head as usize].1, win));
                if !repeats {
                    // A tie arriving after the vertex emitted (its bucket popped before the
                    // window that brings it): queue the vertex again for the new directions.
                    let late = self.lists.emitted[i] != NONE;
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
        if self.lists.emitted[v as usize] != UNSAVED {
            return false;
        }
        let (via, arrival) = (self.via[v as usize], self.arrival[v as usize]);
        self.add_tie(v, via, arrival);
        self.lists.emitted[v as usize] = self.lists.ties.len() as u32;
        true
    }

    /// Records an arrival at pseudo-source `v` that ties with its recorded one.
    fn add_tie(&mut self, v: u32, via: Via, win: Window) {
        let b = &mut self.lists;
        let prev = b.tie_head[v as usize];
        b.tie_head[v as usize] = b.ties.len() as u32;
        b.ties.push((via, win, prev));
    }

    /// Drops from the kept windows those that are nowhere within a margin of the final
    /// distances in the face they light, so that no query reads them.
    ///
    /// A window on a half-edge of length `L` from `a` to `b` (final vertex distances `d_a`,
    /// `d_b`) gives the edge point at arc length `t` the distance `w(t) = σ + |t − s|`
    /// (`s` its unfolded source), and every point `x` it lights through that point
    /// `w(t) + |x − e(t)|`; the nearest distance is at most `tent(t) + |x − e(t)|` with
    /// `tent(t) = min(d_a + t, d_b + L − t)`, the paths through the edge's ends. So a window
    /// with `w > tent + margin` all over its interval loses by more than the margin at every
    /// point it lights. `w − tent` is convex (`w` is convex, the tent concave), and on the
    /// interval smallest at the tent's peak clamped into it: one evaluation decides. The
    /// margin, 1e-9 mean edge lengths, is far above the rounding of the distances, so a
    /// window that a nearest answer or a tie to rounding reads is kept; the others'
    /// candidates were upper bounds away from their cells anyway.
    fn drop_dominated(&mut self) {
        use rayon::prelude::*;
        let mesh = self.tables.mesh;
        let margin = 1e-9 * self.tables.mean_edge;
        let (distance, windows, tables) = (&self.distance, &self.windows, &self.tables);
        self.kept = self
            .kept
            .par_iter()
            .with_min_len(4096)
            .copied()
            .filter(|&wi| {
                let w = &windows[wi as usize];
                let h = HalfedgeId(w.he);
                let (a, b) = (distance[mesh.tail(h).idx()], distance[mesh.tip(h).idx()]);
                if !(a.is_finite() && b.is_finite()) {
                    return true;
                }
                let len = tables.len(h);
                let t = (0.5 * (b + len - a)).clamp(w.b0, w.b1);
                let tent = (a + t).min(b + len - t);
                !(w.distance_at(t, 0.0) > tent + margin)
            })
            .collect();
    }

    /// The field of this run, and its working arrays (to be reset by the next run).
    fn finish(mut self, sources: Vec<SurfacePoint>) -> (DistanceField, Scratch) {
        let mesh = self.tables.mesh;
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
        if self.keep {
            self.drop_dominated();
        }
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
                    geometry: self.tables.geometry,
                    frames: &self.tables.frames,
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
            lists: self.lists,
            touched_v: self.touched_v,
            touched_h: self.touched_h,
        };
        (field, scratch)
    }
}
