//! Departure angles at the source: what turns the kept windows into a log map.
//!
//! Every window's source image `S` is the true source unfolded into the window's frame, so
//! the direction at the source of the geodesic to a point `x` the window lights is the
//! direction of `x − S` in that frame, turned by the rotation from the window's frame to the
//! source's tangent frame ([`halfedge::tangent`]). That rotation is accumulated once per
//! window, parents first (a child's frame is its parent's turned by the angle of the child's
//! edge in the parent's face). Windows that descend from a pseudo-source vertex `v` carry
//! geodesics through `v`: their departure angle is `v`'s own.

use crate::NONE;
use crate::field::{Slots, Via};
use crate::solver::Frame;
use crate::window::Window;
use halfedge::{HalfedgeId, IntrinsicGeometry, Location, Mesh, SurfacePoint, VertexId};
use std::f64::consts::PI;

/// Per-window rotation data, built once when windows are kept.
#[derive(Clone, Debug, Default)]
pub(crate) struct Angles {
    /// Rotation from the window's frame to its root window's frame (for a root seeded in a
    /// face, to the source's tangent frame directly).
    rel: Vec<f64>,
    /// Root window (the first window of the chain).
    root: Vec<u32>,
    /// Departure angle (tangent frame of the source) of every reached vertex, by slot
    /// (see [`Slots`]); NaN at sources and unreached vertices.
    vertex: Vec<f64>,
    slots: Slots,
    /// In a merged split field ([`Angles::merge`]): per window that starts at a
    /// pseudo-source vertex, that vertex's departure angle in the window's own part (the
    /// merged `vertex` holds the angle of the part that won the vertex). Empty otherwise.
    pseudo_root: Vec<f64>,
}

/// Wraps an angle to `(−π, π]`.
fn wrap(a: f64) -> f64 {
    let mut a = a % (2.0 * PI);
    if a > PI {
        a -= 2.0 * PI;
    } else if a <= -PI {
        a += 2.0 * PI;
    }
    a
}

/// Inputs shared by the angle computations.
pub(crate) struct Ctx<'a> {
    pub mesh: &'a Mesh,
    pub geometry: &'a IntrinsicGeometry,
    pub frames: &'a [Frame],
    pub windows: &'a [Window],
    pub sources: &'a [SurfacePoint],
    pub distance: &'a [f64],
    pub via: &'a [Via],
}

/// The vertex a root window was emitted from, if it is the (vertex) source itself.
fn source_vertex_root(mesh: &Mesh, sources: &[SurfacePoint], w: &Window) -> Option<VertexId> {
    if w.parent != NONE || w.pseudo == NONE {
        return None;
    }
    let v = VertexId(w.pseudo);
    (sources[w.source as usize].as_vertex(mesh) == Some(v)).then_some(v)
}

/// Rotation from the layout frame of face `g` (a face holding source `s`, an edge or face
/// point) to the source's tangent frame: 0 in the source's own face, the unfolding across
/// the source's edge in the other one.
pub(crate) fn face_to_source(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    s: &SurfacePoint,
    g: halfedge::FaceId,
) -> f64 {
    if g == s.face {
        return 0.0;
    }
    let Location::Edge(h, _) = s.location(mesh) else {
        return 0.0;
    };
    let Some(t) = mesh.twin(h) else {
        return 0.0;
    };
    let cf = geometry.face_layout(mesh, h.face());
    let cg = geometry.face_layout(mesh, t.face());
    let (i, j) = (h.corner(), t.corner());
    // Direction tip(h) -> tail(h) in both faces (tail(t) = tip(h)).
    let (p, q) = (cf[i], cf[(i + 1) % 3]);
    let (q2, p2) = (cg[j], cg[(j + 1) % 3]);
    (p[1] - q[1]).atan2(p[0] - q[0]) - (p2[1] - q2[1]).atan2(p2[0] - q2[0])
}

impl Ctx<'_> {
    fn source_vertex_root(&self, w: &Window) -> Option<VertexId> {
        source_vertex_root(self.mesh, self.sources, w)
    }

    fn face_to_source(&self, k: usize, g: halfedge::FaceId) -> f64 {
        face_to_source(self.mesh, self.geometry, &self.sources[k], g)
    }

    /// Rotation data for every window, parents first: per window its rotation to its
    /// root's frame and its root. Each window's own turn (an `atan2`) is computed in
    /// parallel; the sums along parent chains then run in index order (parents come
    /// first), so the result does not depend on the thread count.
    fn windows(&self) -> (Vec<f64>, Vec<u32>) {
        use rayon::prelude::*;
        let n = self.windows.len();
        // A root's rotation, or a child's turn from its parent.
        let turn: Vec<f64> = self
            .windows
            .par_iter()
            .with_min_len(4096)
            .map(|w| self.window_turn(w))
            .collect();
        let mut rel = vec![0.0; n];
        let mut root = vec![NONE; n];
        for (wi, w) in self.windows.iter().enumerate() {
            if w.parent == NONE {
                root[wi] = wi as u32;
                rel[wi] = turn[wi];
            } else {
                let p = w.parent as usize;
                rel[wi] = rel[p] + turn[wi];
                root[wi] = root[p];
            }
        }
        (rel, root)
    }

    /// For a root window, its rotation to the source's frame; for a child, the turn from
    /// its parent's frame to its own.
    fn window_turn(&self, w: &Window) -> f64 {
        let g = HalfedgeId(w.he);
        if w.parent == NONE {
            if self.source_vertex_root(w).is_some() {
                // Emitted by the source vertex v on the edge opposite it: v = S. The
                // frame's x axis points at tip(h0) where h0 = prev(twin(g)) leaves v.
                let len = self.geometry.halfedge_length(self.mesh, g);
                let to_tip = (-w.sy).atan2(len - w.sx);
                // `window_angle` adds the corner's start and the vertex scale.
                return -to_tip;
            }
            if w.pseudo == NONE {
                // Seeded in the face across g from a face or edge source: the frame's
                // origin is tail(g) = tip(h), its x axis points at tail(h).
                if let Some(h) = self.mesh.twin(g) {
                    let c = self.geometry.face_layout(self.mesh, h.face());
                    let i = h.corner();
                    let (a, b) = (c[i], c[(i + 1) % 3]);
                    return (a[1] - b[1]).atan2(a[0] - b[0])
                        + self.face_to_source(w.source as usize, h.face());
                }
            }
            return 0.0;
        }
        let pw = &self.windows[w.parent as usize];
        let ph = HalfedgeId(pw.he);
        let Frame { c, len, .. } = self.frames[ph.idx()];
        // The child's edge runs a -> c (twin of prev) or c -> b (twin of next).
        if self.mesh.twin(ph.prev()) == Some(g) {
            c[1].atan2(c[0])
        } else {
            (-c[1]).atan2(len - c[0])
        }
    }
}

impl Angles {
    /// The angles of a split run's parts merged: windows renumbered part after part (each
    /// part's windows, angles and index offset), each vertex's angle from the part that
    /// won it (`winner`, `u8::MAX`: none).
    pub(crate) fn merge(parts: &[(&Angles, &[Window], u32)], winner: &[u8]) -> Angles {
        let mut merged = Angles::default();
        for &(a, windows, off) in parts {
            merged.rel.extend_from_slice(&a.rel);
            merged.root.extend(
                a.root
                    .iter()
                    .map(|&r| if r == NONE { NONE } else { r + off }),
            );
            merged.pseudo_root.extend(windows.iter().map(|w| {
                if w.parent == NONE && w.pseudo != NONE {
                    a.vertex_at(w.pseudo)
                } else {
                    f64::NAN
                }
            }));
        }
        merged.vertex = winner
            .iter()
            .enumerate()
            .map(|(v, &i)| match i {
                u8::MAX => f64::NAN,
                i => parts[i as usize].0.vertex_at(v as u32),
            })
            .collect();
        merged
    }

    /// Heap bytes held.
    pub(crate) fn memory_bytes(&self) -> usize {
        self.rel.capacity() * 8
            + self.pseudo_root.capacity() * 8
            + self.root.capacity() * 4
            + self.vertex.capacity() * 8
            + self.slots.memory_bytes()
    }

    /// The departure angle of the geodesic to vertex `v` (NaN where there is none).
    pub(crate) fn vertex_at(&self, v: u32) -> f64 {
        self.slots.read(&self.vertex, v, f64::NAN)
    }

    /// Builds the rotation data and the departure angles of the `reached` vertices
    /// (`ctx.distance` finite), stored by `slots` (`n_slots` of them).
    pub(crate) fn build(ctx: &Ctx<'_>, reached: &[u32], slots: Slots, n_slots: usize) -> Angles {
        let (rel, root) = ctx.windows();
        let mut angles = Angles {
            rel,
            root,
            vertex: vec![f64::NAN; n_slots],
            slots,
            pseudo_root: Vec::new(),
        };
        // Vertices in order of distance: a vertex's angle depends only on nearer vertices.
        let mut order: Vec<u32> = reached
            .iter()
            .copied()
            .filter(|&v| ctx.distance[v as usize].is_finite())
            .collect();
        order.sort_by(|&a, &b| {
            ctx.distance[a as usize]
                .total_cmp(&ctx.distance[b as usize])
                .then(a.cmp(&b))
        });
        for v in order {
            let a = angles.vertex_angle(ctx, VertexId(v));
            if let Some(s) = angles.slots.get(v) {
                angles.vertex[s] = a;
            }
        }
        angles
    }

    /// Departure angle at the source of the geodesic to vertex `v` (from its `via`).
    fn vertex_angle(&self, ctx: &Ctx<'_>, v: VertexId) -> f64 {
        let mesh = ctx.mesh;
        match ctx.via[v.idx()] {
            Via::None => f64::NAN,
            Via::Source(k) => {
                let s = &ctx.sources[k as usize];
                if ctx.distance[v.idx()] == 0.0 {
                    return f64::NAN;
                }
                // v is a corner of the source's face or, for an edge source, of the face
                // across the edge.
                let mut faces = vec![s.face];
                if let Location::Edge(h, _) = s.location(mesh)
                    && let Some(t) = mesh.twin(h)
                {
                    faces.push(t.face());
                }
                for f in faces {
                    let Some(i) = mesh.face_vertices(f).iter().position(|&u| u == v) else {
                        continue;
                    };
                    let Some(b) = crate::query::bary_in_face(mesh, s, f) else {
                        continue;
                    };
                    let c = ctx.geometry.face_layout(mesh, f);
                    let sp = crate::query::point_in_layout(&c, b);
                    let d = [c[i][0] - sp[0], c[i][1] - sp[1]];
                    return d[1].atan2(d[0]) + ctx.face_to_source(k as usize, f);
                }
                f64::NAN
            }
            Via::Vertex(u) => {
                let u = VertexId(u);
                if ctx.distance[u.idx()] == 0.0
                    && let Via::Source(k) = ctx.via[u.idx()]
                    && ctx.sources[k as usize].as_vertex(mesh) == Some(u)
                {
                    // Straight along the edge u -> v from the source vertex u.
                    let mut start = 0.0;
                    let mut found = None;
                    for g in mesh.outgoing(u) {
                        if mesh.tip(g) == v {
                            found = Some(start);
                            break;
                        }
                        start += ctx.geometry.corner_angle(g);
                    }
                    let actual = found.unwrap_or(start);
                    return actual * ctx.geometry.angle_scale(mesh, u);
                }
                self.vertex_at(u.0)
            }
            Via::Window(wi) => {
                let w = &ctx.windows[wi as usize];
                let h = HalfedgeId(w.he);
                let len = ctx.geometry.halfedge_length(mesh, h);
                let at = if mesh.tail(h) == v {
                    [0.0, 0.0]
                } else if mesh.tip(h) == v {
                    [len, 0.0]
                } else {
                    ctx.frames[h.idx()].c
                };
                self.window_angle(ctx, wi, at)
            }
        }
    }

    /// Departure angle at the source of the geodesic that window `wi` carries to the point
    /// `x` of its frame.
    pub(crate) fn window_angle(&self, ctx: &Ctx<'_>, wi: u32, x: [f64; 2]) -> f64 {
        self.window_angle_in(ctx.mesh, ctx.geometry, ctx.windows, ctx.sources, wi, x)
    }

    /// [`Angles::window_angle`] with only what a query has at hand.
    /// For a window whose chain starts at the source itself (no pseudo-source on the
    /// way), the rotation from its frame to the source's tangent frame as `(cos, sin)`:
    /// the log map over its light cone is then that rotation of `x − s` for `s` its
    /// unfolded source. `None` for other windows (their angle depends on the
    /// pseudo-source).
    pub(crate) fn direct_rotation(&self, windows: &[Window], wi: u32) -> Option<[f64; 2]> {
        let r = *self.root.get(wi as usize)?;
        if r == NONE || windows[r as usize].pseudo != NONE {
            return None;
        }
        let (s, c) = self.rel[wi as usize].sin_cos();
        Some([c, s])
    }

    pub(crate) fn window_angle_in(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        windows: &[Window],
        sources: &[SurfacePoint],
        wi: u32,
        x: [f64; 2],
    ) -> f64 {
        let w = &windows[wi as usize];
        let r = self.root[wi as usize];
        if r == NONE {
            return f64::NAN;
        }
        let rw = &windows[r as usize];
        let a = (x[1] - w.sy).atan2(x[0] - w.sx) + self.rel[wi as usize];
        if rw.pseudo == NONE {
            return wrap(a);
        }
        if let Some(v) = source_vertex_root(mesh, sources, rw) {
            // Angle inside the corner of h0 (between 0 and the corner angle), then the
            // corner's start, then the vertex frame's scale.
            let g = HalfedgeId(rw.he);
            let h0 = mesh
                .twin(g)
                .map(|e| e.prev())
                .filter(|h0| mesh.tail(*h0) == v);
            let start = h0.map_or(0.0, |h0| geometry.corner_start(mesh, h0));
            let inside = wrap(a).max(0.0);
            return (start + inside) * geometry.angle_scale(mesh, v);
        }
        match self.pseudo_root.get(r as usize) {
            Some(&a) => a,
            None => self.vertex_at(rw.pseudo),
        }
    }
}
