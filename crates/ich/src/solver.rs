//! The solver and its state: [`GeodesicSolver`] (new, solve, how many parts), what every
//! run reads of the mesh (shared by the parts of a split run), and the working arrays a
//! run borrows and hands back.

use halfedge::{FaceId, HalfedgeId, IntrinsicGeometry, Mesh, SurfacePoint, VertexId};

use crate::api::{
    AUTO_PARTS, AUTO_SPLIT_KEPT_SOURCES, AUTO_SPLIT_SOURCES, Error, MAX_PARTS, Options,
};
use crate::field::{DistanceField, Via};
use crate::interval::Cover;
use crate::queue::BucketQueue;
use crate::run::run_part;
use crate::window::Window;
use crate::{NONE, split};

/// A pseudo-source that emitted from its arrival and ties as they were (see
/// `RunLists::emitted`).
pub(crate) const UNSAVED: u32 = u32::MAX - 1;

/// Width of the queue's distance buckets, in mean edge lengths. Within a bucket,
/// half-edges pop in index order, which walks memory in order where exact distance order
/// jumps between fronts (many sources); every rule of the propagation holds in any order,
/// so this trades a few more windows for fewer cache misses.
const BUCKET: f64 = 4.0;

/// A reusable exact geodesic solver for one mesh. Keeps its buffers between runs; every
/// run starts from a clean state, so reuse gives the same result as a fresh solver.
#[derive(Debug)]
pub struct GeodesicSolver<'a> {
    tables: MeshTables<'a>,
    /// One queue and set of working arrays per part of a split run (the first serves an
    /// unsplit one), kept between runs.
    work: Vec<Work>,
}

/// A part's queue and working arrays.
#[derive(Debug, Default)]
pub(crate) struct Work {
    pub(crate) heap: BucketQueue,
    pub(crate) scratch: Scratch,
    /// The bound pass's buckets ([`split::split_sources`]), kept for their capacity.
    pub(crate) buckets: Vec<Vec<u32>>,
}

/// What every run reads of the mesh (shared by the parts of a split run).
#[derive(Debug)]
pub(crate) struct MeshTables<'a> {
    pub(crate) mesh: &'a Mesh,
    pub(crate) geometry: &'a IntrinsicGeometry,
    /// Vertices around which geodesics can bend.
    pub(crate) pseudo: Vec<bool>,
    /// Per half-edge, what the propagation reads of it, side by side (a face's three in
    /// 96 bytes: with many fronts every step lands somewhere new, and one cache line then
    /// serves what separate arrays would take three for).
    pub(crate) frames: Vec<Frame>,
    /// Per half-edge, the angle at its tail from the tail's first outgoing half-edge to it
    /// (summed in the same order as [`IntrinsicGeometry::corner_start`], so the same
    /// value): a pseudo-source finds its arrival's direction without walking its fan.
    pub(crate) corner_start: Vec<f64>,
    /// Width of the queue's distance buckets ([`BUCKET`] mean edges) and its inverse (0
    /// for a mesh without a usable edge length: one bucket, id order).
    pub(crate) bucket: f64,
    pub(crate) inv_bucket: f64,
    /// The mean edge length (the scale of the kept windows' margin, `Run::drop_dominated`).
    pub(crate) mean_edge: f64,
    /// The vertex graph, for splitting runs (built on the first split run).
    pub(crate) adjacency: std::sync::OnceLock<split::Adjacency>,
}

/// A half-edge as the propagation sees it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    /// The apex of its face in its frame (tail at the origin, tip on the +x axis).
    pub c: [f64; 2],
    /// Its length (as the geometry has it).
    pub len: f64,
    /// Its twin, or [`NONE`] on the boundary.
    pub(crate) twin: u32,
    /// Its tail vertex.
    pub(crate) tail: u32,
}

/// A run's working arrays, lent to each [`Run`](crate::run::Run) and handed back clean.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    pub(crate) distance: Vec<f64>,
    pub(crate) source: Vec<u32>,
    pub(crate) via: Vec<Via>,
    pub(crate) arrival: Vec<Window>,
    pub(crate) apex_he: Vec<u32>,
    pub(crate) apex_q: Vec<f64>,
    pub(crate) edge_head: Vec<u32>,
    pub(crate) next_on_edge: Vec<u32>,
    pub(crate) windows: Vec<Window>,
    pub(crate) free: Vec<u32>,
    pub(crate) lists: RunLists,
    /// Vertices whose entries differ from the clean state.
    pub(crate) touched_v: Vec<u32>,
    /// Half-edges that had waiting windows.
    pub(crate) touched_h: Vec<u32>,
}

/// Small per-run lists, kept between runs so that no event allocates.
#[derive(Debug, Default)]
pub(crate) struct RunLists {
    /// One half-edge's waiting windows: interval (to sort them along the edge) and slot.
    pub(crate) batch: Vec<(f64, f64, u32)>,
    /// Per vertex, the last of its tied arrivals in `ties` (else [`NONE`]).
    pub(crate) tie_head: Vec<u32>,
    /// Per pseudo-source vertex, what it has emitted at its current distance: [`NONE`]
    /// (nothing), [`UNSAVED`] (the arcs of its arrival and ties at that time), or an index
    /// into `ties`: the arcs of its tied arrivals below that index.
    pub(crate) emitted: Vec<u32>,
    /// Arrivals at pseudo-source vertices that tie with the recorded one, each with the
    /// index of the vertex's previous tie.
    pub(crate) ties: Vec<(Via, Window, u32)>,
    /// A pseudo-source's arrivals, the arcs they leave open, merged.
    pub(crate) vias: Vec<(Via, Window)>,
    pub(crate) arcs: Vec<(f64, f64)>,
    pub(crate) merged: Vec<(f64, f64)>,
    /// What a pseudo-source emitted before, when it emits again.
    pub(crate) old: Vec<(f64, f64)>,
    /// The part of one corner inside the arcs.
    pub(crate) pieces: Vec<(f64, f64)>,
    /// Per window of a batch, the parts where a neighbour beats it.
    pub(crate) cover: Vec<Cover>,
}

impl Scratch {
    /// Makes the arrays clean and sized for `n` vertices and `nh` half-edges: O(touched)
    /// after a run on the same mesh, O(n) the first time.
    pub(crate) fn prepare(&mut self, n: usize, nh: usize) {
        if self.distance.len() != n || self.edge_head.len() != nh {
            *self = Scratch {
                distance: vec![f64::INFINITY; n],
                source: vec![NONE; n],
                via: vec![Via::None; n],
                arrival: vec![Window::EMPTY; n],
                apex_he: vec![NONE; n],
                apex_q: vec![0.0; n],
                edge_head: vec![NONE; nh],
                lists: RunLists {
                    tie_head: vec![NONE; n],
                    emitted: vec![NONE; n],
                    ..RunLists::default()
                },
                ..Scratch::default()
            };
            return;
        }
        for &v in &self.touched_v {
            let i = v as usize;
            self.lists.tie_head[i] = NONE;
            self.lists.emitted[i] = NONE;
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
        self.lists.ties.clear();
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
        let mean_edge = geometry.mean_edge_length();
        let bucket = BUCKET * mean_edge;
        let (bucket, inv_bucket) = if bucket > 0.0 && bucket.is_finite() {
            (bucket, 1.0 / bucket)
        } else {
            (0.0, 0.0)
        };
        GeodesicSolver {
            tables: MeshTables {
                mesh,
                geometry,
                pseudo,
                frames,
                corner_start,
                bucket,
                inv_bucket,
                mean_edge,
                adjacency: std::sync::OnceLock::new(),
            },
            work: Vec::new(),
        }
    }

    /// The mesh this solver works on.
    pub fn mesh(&self) -> &'a Mesh {
        self.tables.mesh
    }

    /// Whether geodesics may bend at `v` (saddle, or boundary vertex with angle > π).
    pub fn is_pseudo_source_vertex(&self, v: VertexId) -> bool {
        self.tables.pseudo[v.idx()]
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
        let mesh = self.tables.mesh;
        let mut checked = Vec::with_capacity(sources.len());
        for (i, s) in sources.iter().enumerate() {
            let p = SurfacePoint::new(mesh, s.face, s.bary)
                .map_err(|source| Error::InvalidSource { index: i, source })?;
            checked.push(p);
        }
        if options.max_distance.is_nan() || options.max_distance < 0.0 {
            return Err(Error::InvalidMaxDistance {
                max_distance: options.max_distance,
            });
        }
        if let Some(f) = options
            .target_faces
            .iter()
            .find(|f| f.idx() >= mesh.n_faces())
        {
            return Err(Error::InvalidTargetFace {
                face: *f,
                faces: mesh.n_faces(),
            });
        }
        if let Some(v) = options
            .targets
            .iter()
            .find(|v| v.idx() >= mesh.n_vertices())
        {
            return Err(Error::InvalidTargetVertex {
                vertex: *v,
                vertices: mesh.n_vertices(),
            });
        }
        let parts = parts_for(checked.len(), options);
        if self.work.len() < parts {
            self.work.resize_with(parts, Work::default);
        }
        if parts <= 1 {
            let own: Vec<u32> = (0..checked.len() as u32).collect();
            return run_part(
                &self.tables,
                &mut self.work[0],
                &checked,
                &own,
                None,
                options,
            )
            .ok_or_else(|| given_up(options));
        }
        let (bound, groups) =
            split::split_sources(&self.tables, &mut self.work[0].buckets, &checked, parts);
        let tables = &self.tables;
        use rayon::prelude::*;
        let fields: Option<Vec<DistanceField>> = self.work[..groups.len()]
            .par_iter_mut()
            .zip(groups.par_iter())
            .map(|(work, own)| run_part(tables, work, &checked, own, Some(&bound), options))
            .collect();
        let fields = fields.ok_or_else(|| given_up(options))?;
        Ok(DistanceField::nearest_of(mesh, checked, fields))
    }
}

/// Why a run gave up: its interrupt, else its deadline.
fn given_up(options: &Options) -> Error {
    if options.interrupt.as_ref().is_some_and(|i| i.is_triggered()) {
        Error::Interrupted
    } else {
        Error::Deadline
    }
}

/// How many parts a run of `n_sources` sources is split into ([`Options::parts`]).
fn parts_for(n_sources: usize, options: &Options) -> usize {
    if !options.targets.is_empty() || !options.target_faces.is_empty() {
        return 1;
    }
    let auto_from = if options.keep_windows {
        AUTO_SPLIT_KEPT_SOURCES
    } else {
        AUTO_SPLIT_SOURCES
    };
    let parts = match options.parts {
        // A radius-limited run costs O(reached); the bound pass would make it O(n). With
        // kept windows, each part's windows reach past its region, which with few sources
        // costs much memory (+47% at 50 sources on turbineblade): split from many.
        0 if options.max_distance.is_infinite() && n_sources >= auto_from => AUTO_PARTS,
        0 => 1,
        p => p,
    };
    parts.min(n_sources).clamp(1, MAX_PARTS)
}

impl MeshTables<'_> {
    /// Face `f` laid out in the frame of its half-edge 0 (its corners) and its point of
    /// barycentric coordinates `bary` there.
    pub(crate) fn face_point(&self, f: FaceId, bary: [f64; 3]) -> ([[f64; 2]; 3], [f64; 2]) {
        let h0 = f.halfedge(0);
        let (l0, c) = (self.len(h0), self.apex(h0));
        let p = [bary[1] * l0 + bary[2] * c[0], bary[2] * c[1]];
        ([[0.0, 0.0], [l0, 0.0], c], p)
    }

    /// The vertex graph ([`split::Adjacency`]), built on first use.
    pub(crate) fn adjacency(&self) -> &split::Adjacency {
        self.adjacency.get_or_init(|| split::Adjacency::build(self))
    }

    /// The queue bucket of distance `key` (saturating: huge keys share the queue's last
    /// bucket; NaN goes to bucket 0, where it joins the current one).
    #[inline]
    pub(crate) fn bucket_of(&self, key: f64) -> u32 {
        (key * self.inv_bucket) as u32
    }

    /// The apex of half-edge `h`'s face in `h`'s frame.
    #[inline]
    pub(crate) fn apex(&self, h: HalfedgeId) -> [f64; 2] {
        self.frames[h.idx()].c
    }

    /// The length of half-edge `h`'s edge (as the geometry has it).
    #[inline]
    pub(crate) fn len(&self, h: HalfedgeId) -> f64 {
        self.frames[h.idx()].len
    }

    /// `h`'s twin ([`Mesh::twin`]).
    #[inline]
    pub(crate) fn twin(&self, h: HalfedgeId) -> Option<HalfedgeId> {
        let t = self.frames[h.idx()].twin;
        (t != NONE).then_some(HalfedgeId(t))
    }

    /// `h`'s tail, tip and opposite vertex ([`Mesh::tail`], [`Mesh::tip`],
    /// [`Mesh::opposite_vertex`]).
    #[inline]
    pub(crate) fn tail(&self, h: HalfedgeId) -> u32 {
        self.frames[h.idx()].tail
    }
    #[inline]
    pub(crate) fn tip(&self, h: HalfedgeId) -> u32 {
        self.frames[h.next().idx()].tail
    }
    #[inline]
    pub(crate) fn opposite(&self, h: HalfedgeId) -> u32 {
        self.frames[h.prev().idx()].tail
    }
}

/// The distances from `p` to the three `corners` (of [`MeshTables::face_point`]).
pub(crate) fn corner_distances(corners: [[f64; 2]; 3], p: [f64; 2]) -> [f64; 3] {
    corners.map(|c| (p[0] - c[0]).hypot(p[1] - c[1]))
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert!(solver.tables.bucket > 0.0);
        // One run each (no split), so that only the order differs.
        let one = Options {
            parts: 1,
            ..Options::default()
        };
        let coarse = solver.solve(&sources, &one).unwrap();
        solver.tables.bucket = 1e-6 * geom.mean_edge_length();
        solver.tables.inv_bucket = 1.0 / solver.tables.bucket;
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
