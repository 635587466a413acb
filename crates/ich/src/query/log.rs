//! The log map of a source at surface points: [`DistanceField::log`], [`FaceLog`].

use super::{Best, FaceView, bary_in_face, point_in_layout};
use crate::field::DistanceField;
use crate::window::to_frame;
use halfedge::{FaceId, HalfedgeId, IntrinsicGeometry, Mesh, SurfacePoint, VertexId};

/// The log map at one surface point; see [`DistanceField::log`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogQuery {
    /// Geodesic distance to the source.
    pub distance: f64,
    /// Index of the source.
    pub source: usize,
    /// Departure angle of the geodesic at the source, in the source's tangent frame.
    pub angle: f64,
}

impl LogQuery {
    /// The point as a tangent vector at the source: `distance · (cos angle, sin angle)`.
    pub fn vector(&self) -> [f64; 2] {
        let (s, c) = self.angle.sin_cos();
        [self.distance * c, self.distance * s]
    }
}

/// One source's log map at many points of one face, with what every query reads of the
/// face computed once; see [`DistanceField::face_log`].
#[derive(Clone, Debug)]
pub struct FaceLog<'a> {
    field: &'a DistanceField,
    view: FaceView,
    source: u32,
    /// Per window of the view: its [`crate::angles::Angles::direct_rotation`], computed
    /// once per face for [`FaceLog::log_vector`].
    rotations: Vec<Option<[f64; 2]>>,
}

impl FaceLog<'_> {
    /// The face.
    pub fn face(&self) -> FaceId {
        self.view.face
    }

    /// Moves the view to face `f` (same source), reusing its buffers: the same as a new
    /// [`DistanceField::face_log`] there. `false`, leaving the view as it was, for a face
    /// out of range.
    pub fn move_to(&mut self, mesh: &Mesh, geometry: &IntrinsicGeometry, f: FaceId) -> bool {
        if f.idx() >= mesh.n_faces() {
            return false;
        }
        self.field
            .face_view_into(mesh, geometry, f, Some(self.source), &mut self.view);
        self.field.rotations_into(&self.view, &mut self.rotations);
        true
    }

    /// The log map of this source at the point of barycentric coordinates `bary` of the
    /// face as a tangent vector at the source, with its length (the distance): the same
    /// as [`FaceLog::log`] and [`LogQuery::vector`] up to rounding, without an angle. On a
    /// window reached straight from the source, the vector is the window's rotation (one
    /// per face) applied to the point's offset from the unfolded source.
    pub fn log_vector(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        bary: [f64; 3],
    ) -> Option<(f64, [f64; 2])> {
        let field = self.field;
        let (distance, _, _, how, x, c) =
            field.best_in_view(&self.view, bary, Some(self.source))?;
        if let Best::Window(wi, _) = how
            && let Some(j) = self.view.windows.iter().position(|w| w.0 == wi)
            && let Some(Some([cr, sr])) = self.rotations.get(j)
        {
            let w = &field.windows[wi as usize];
            let i = HalfedgeId(w.he).corner();
            let xl = to_frame(x, c[i], c[(i + 1) % 3]);
            let d = [xl[0] - w.sx, xl[1].max(0.0) - w.sy];
            let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
            if !(len > 0.0) {
                return Some((distance, [0.0, 0.0]));
            }
            let k = distance / len;
            return Some((
                distance,
                [k * (cr * d[0] - sr * d[1]), k * (sr * d[0] + cr * d[1])],
            ));
        }
        let l = field.log_in_view(mesh, geometry, &self.view, bary, Some(self.source))?;
        Some((l.distance, l.vector()))
    }

    /// [`DistanceField::log_from`] of this source at the point of barycentric coordinates
    /// `bary` of the face: the same answer, bit for bit.
    pub fn log(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        bary: [f64; 3],
    ) -> Option<LogQuery> {
        self.field
            .log_in_view(mesh, geometry, &self.view, bary, Some(self.source))
    }
}

impl DistanceField {
    /// The log map of the nearest source at `p`: distance, source and the departure angle
    /// of the geodesic at the source, in the source's tangent frame ([`halfedge::tangent`]),
    /// so that `distance · (cos angle, sin angle)` is `p`'s tangent vector at the source.
    /// Requires kept windows; `None` where unreachable. A geodesic through a pseudo-source
    /// vertex (saddle or boundary corner) gets that vertex's departure angle.
    pub fn log(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        p: &SurfacePoint,
    ) -> Option<LogQuery> {
        self.log_filtered(mesh, geometry, p, None)
    }

    /// [`DistanceField::log`] restricted to one source's paths: the log map of source
    /// `source` at `p`, exact wherever that source is nearest or tied.
    pub fn log_from(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        p: &SurfacePoint,
        source: usize,
    ) -> Option<LogQuery> {
        if source >= self.sources.len() {
            return None;
        }
        self.log_filtered(mesh, geometry, p, Some(source as u32))
    }

    /// Departure angle at its nearest source of the geodesic to vertex `v` (kept windows
    /// only; `None` at a source vertex or where unreached).
    pub fn vertex_angle(&self, v: VertexId) -> Option<f64> {
        if v.idx() >= self.n_vertices {
            return None;
        }
        Some(self.angles.vertex_at(v.0)).filter(|a| a.is_finite())
    }

    /// One source's paths (with `only`) into face `f`, for [`FaceLog::log`]; `None` without
    /// kept windows, for a face or source out of range.
    pub fn face_log(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        f: FaceId,
        source: usize,
    ) -> Option<FaceLog<'_>> {
        if !self.kept || f.idx() >= mesh.n_faces() || source >= self.sources.len() {
            return None;
        }
        let source = source as u32;
        let view = self.face_view(mesh, geometry, f, Some(source));
        let mut rotations = Vec::new();
        self.rotations_into(&view, &mut rotations);
        Some(FaceLog {
            field: self,
            view,
            source,
            rotations,
        })
    }

    /// Per window of `view`, its direct rotation ([`FaceLog::log_vector`]), into `out`.
    fn rotations_into(&self, view: &FaceView, out: &mut Vec<Option<[f64; 2]>>) {
        out.clear();
        out.extend(
            view.windows
                .iter()
                .map(|w| self.angles.direct_rotation(&self.windows, w.0)),
        );
    }

    fn log_filtered(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        p: &SurfacePoint,
        only: Option<u32>,
    ) -> Option<LogQuery> {
        if !self.kept || p.face.idx() >= mesh.n_faces() {
            return None;
        }
        let view = self.face_view(mesh, geometry, p.face, only);
        self.log_in_view(mesh, geometry, &view, p.bary, only)
    }

    /// [`DistanceField::log_filtered`] at a point of the view's face.
    fn log_in_view(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        view: &FaceView,
        bary: [f64; 3],
        only: Option<u32>,
    ) -> Option<LogQuery> {
        let (distance, source, _, how, x, c) = self.best_in_view(view, bary, only)?;
        let f = view.face;
        let angle = match how {
            Best::Source(k) => {
                let s = &self.sources[k as usize];
                let b = bary_in_face(mesh, s, f)?;
                let sp = point_in_layout(&c, b);
                if distance == 0.0 {
                    0.0
                } else {
                    (x[1] - sp[1]).atan2(x[0] - sp[0])
                        + crate::angles::face_to_source(mesh, geometry, s, f)
                }
            }
            Best::Vertex(v) => {
                let vid = VertexId(v);
                let k = self.src(v) as usize;
                if self.dist(v) == 0.0 && self.sources[k].as_vertex(mesh) == Some(vid) {
                    // p is in a face around the source vertex: its direction there.
                    let i = mesh.face_vertices(f).iter().position(|&u| u == vid)?;
                    let h = f.halfedge(i);
                    let e = [c[(i + 1) % 3][0] - c[i][0], c[(i + 1) % 3][1] - c[i][1]];
                    let d = [x[0] - c[i][0], x[1] - c[i][1]];
                    let inside = (e[0] * d[1] - e[1] * d[0]).atan2(e[0] * d[0] + e[1] * d[1]);
                    if distance == 0.0 {
                        0.0
                    } else {
                        (geometry.corner_start(mesh, h) + inside.max(0.0))
                            * geometry.angle_scale(mesh, vid)
                    }
                } else {
                    self.angles.vertex_at(v)
                }
            }
            Best::Window(wi, _) => {
                let w = &self.windows[wi as usize];
                let i = HalfedgeId(w.he).corner();
                let xl = to_frame(x, c[i], c[(i + 1) % 3]);
                self.angles.window_angle_in(
                    mesh,
                    geometry,
                    &self.windows,
                    &self.sources,
                    wi,
                    [xl[0], xl[1].max(0.0)],
                )
            }
        };
        let angle = if angle.is_finite() { angle } else { 0.0 };
        Some(LogQuery {
            distance,
            source,
            angle,
        })
    }
}
