//! Point queries and geodesic paths back to the nearest source:
//! [`DistanceField::query`], [`DistanceField::path`].

use super::{Best, bary_in_face, point_in_layout};
use crate::NONE;
use crate::field::{DistanceField, Via};
use crate::window::to_frame;
use halfedge::{FaceId, HalfedgeId, IntrinsicGeometry, Location, Mesh, SurfacePoint, VertexId};

/// The answer at one surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointQuery {
    /// Exact geodesic distance to the nearest source.
    pub distance: f64,
    /// Index of the nearest source.
    pub source: usize,
    /// Unit direction of the geodesic at the point, pointing away from the source (the
    /// distance gradient), in the frame of the point's face: corner 0 at the origin,
    /// corner 1 on the positive x axis, corner 2 at positive y. Zero at a source.
    pub direction: [f64; 2],
}

/// A geodesic from a surface point back to its nearest source.
#[derive(Clone, Debug, PartialEq)]
pub struct GeodesicPath {
    /// The points where the path crosses edges or passes vertices, from the query point
    /// (first) to the source (last). Consecutive points share a face.
    pub points: Vec<SurfacePoint>,
    /// Length of the path (equals the queried distance up to rounding).
    pub length: f64,
    /// Index of the source reached.
    pub source: usize,
}

impl DistanceField {
    /// Distance, nearest source and geodesic direction at any surface point, exactly, from
    /// the windows kept on its face (requires [`crate::Options::keep_windows`]; without
    /// windows the answer is the upper bound through the face's vertices and sources).
    /// `None` where no source is reachable.
    pub fn query(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        p: &SurfacePoint,
    ) -> Option<PointQuery> {
        if p.face.idx() >= mesh.n_faces() {
            return None;
        }
        self.best_at(mesh, geometry, p)
            .map(|(distance, source, direction, _)| PointQuery {
                distance,
                source,
                direction,
            })
    }

    /// The geodesic from `p` back to its nearest source, as edge crossings and vertices
    /// (requires [`crate::Options::keep_windows`]). `None` where no source is reachable or
    /// windows were not kept.
    pub fn path(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        p: &SurfacePoint,
    ) -> Option<GeodesicPath> {
        if !self.kept || p.face.idx() >= mesh.n_faces() {
            return None;
        }
        let (_, mut source, _, how) = self.best_at(mesh, geometry, p)?;
        let mut points = vec![*p];
        let mut step = Some(how);
        let mut guard = self.windows.len() + 2 * mesh.n_vertices() + 8;
        while let Some(s) = step {
            guard = guard.checked_sub(1)?;
            step = match s {
                Best::Source(k) => {
                    points.push(self.sources[k as usize]);
                    source = k as usize;
                    None
                }
                Best::Vertex(v) => {
                    let pt = SurfacePoint::at_vertex(mesh, VertexId(v))?;
                    points.push(pt);
                    match self.via_of(v) {
                        Via::None => return None,
                        Via::Source(k) => {
                            if self.dist(v) > 0.0 {
                                points.push(self.sources[k as usize]);
                            }
                            source = k as usize;
                            None
                        }
                        Via::Vertex(u) => Some(Best::Vertex(u)),
                        Via::Window(wi) => {
                            let w = &self.windows[wi as usize];
                            let h = HalfedgeId(w.he);
                            let len = geometry.halfedge_length(mesh, h);
                            let at = if mesh.tail(h).0 == v {
                                [0.0, 0.0]
                            } else if mesh.tip(h).0 == v {
                                [len, 0.0]
                            } else {
                                let c = geometry.face_layout(mesh, h.face());
                                let i = h.corner();
                                to_frame(c[(i + 2) % 3], c[i], c[(i + 1) % 3])
                            };
                            let xc = w.sees(at[0], at[1].max(0.0)).unwrap_or(at[0]);
                            if at[1] == 0.0 {
                                // The vertex is an end of the window's own interval.
                                self.parent_step(
                                    mesh,
                                    geometry,
                                    wi,
                                    at[0],
                                    &mut points,
                                    &mut source,
                                )
                            } else {
                                Some(Best::Window(wi, xc))
                            }
                        }
                    }
                }
                Best::Window(wi, xc) => {
                    let w = &self.windows[wi as usize];
                    let h = HalfedgeId(w.he);
                    let len = geometry.halfedge_length(mesh, h);
                    let t = (xc / len).clamp(0.0, 1.0);
                    points.push(SurfacePoint::on_edge(h, t));
                    self.parent_step(mesh, geometry, wi, xc, &mut points, &mut source)
                }
            };
        }
        let mut length = 0.0;
        let positions = |q: &SurfacePoint, f: FaceId| -> Option<[f64; 2]> {
            let b = bary_in_face(mesh, q, f)?;
            Some(point_in_layout(&geometry.face_layout(mesh, f), b))
        };
        for pair in points.windows(2) {
            let f = common_face(mesh, &pair[0], &pair[1]).unwrap_or(pair[0].face);
            if let (Some(a), Some(b)) = (positions(&pair[0], f), positions(&pair[1], f)) {
                length += (a[0] - b[0]).hypot(a[1] - b[1]);
            }
        }
        Some(GeodesicPath {
            points,
            length,
            source,
        })
    }

    /// From the point at `x` on window `wi`'s edge, the next step back: into the parent
    /// window, the pseudo-source vertex, or the source (then pushed, and its index put in
    /// `source`).
    fn parent_step(
        &self,
        mesh: &Mesh,
        geometry: &IntrinsicGeometry,
        wi: u32,
        x: f64,
        points: &mut Vec<SurfacePoint>,
        source: &mut usize,
    ) -> Option<Best> {
        let w = &self.windows[wi as usize];
        if w.parent == NONE {
            if w.pseudo != NONE {
                return Some(Best::Vertex(w.pseudo));
            }
            points.push(self.sources[w.source as usize]);
            *source = w.source as usize;
            return None;
        }
        let pw = &self.windows[w.parent as usize];
        let ph = HalfedgeId(pw.he);
        let len = geometry.halfedge_length(mesh, ph);
        let c = geometry.face_layout(mesh, ph.face());
        let i = ph.corner();
        let apex = to_frame(c[(i + 2) % 3], c[i], c[(i + 1) % 3]);
        let g = HalfedgeId(w.he);
        let lg = geometry.halfedge_length(mesh, g);
        let t = (x / lg).clamp(0.0, 1.0);
        // g is the twin of prev(ph) (edge A -> C) or of next(ph) (edge C -> B).
        let pos = if mesh.twin(ph.prev()) == Some(g) {
            [apex[0] * t, apex[1] * t]
        } else {
            [apex[0] + (len - apex[0]) * t, apex[1] * (1.0 - t)]
        };
        let xc = pw.sees(pos[0], pos[1].max(0.0)).unwrap_or(pos[0]);
        Some(Best::Window(w.parent, xc))
    }
}

fn common_face(mesh: &Mesh, a: &SurfacePoint, b: &SurfacePoint) -> Option<FaceId> {
    let faces_of = |p: &SurfacePoint| -> Vec<FaceId> {
        match p.location(mesh) {
            Location::Vertex(v) => mesh.vertex_faces(v).collect(),
            Location::Edge(h, _) => {
                let mut f = vec![h.face()];
                if let Some(t) = mesh.twin(h) {
                    f.push(t.face());
                }
                f
            }
            Location::Face(f, _) => vec![f],
        }
    };
    let fb = faces_of(b);
    faces_of(a).into_iter().find(|f| fb.contains(f))
}
