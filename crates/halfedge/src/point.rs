//! [`SurfacePoint`]: the one location type (vertex, edge point or face point).

use crate::error::{Error, PointProblem};
use crate::ids::{FaceId, HalfedgeId, VertexId};
use crate::mesh::Mesh;
use glam::DVec3;

/// A point on the surface, stored as a face and barycentric coordinates that weight the
/// face's corners in the order of [`Mesh::face_vertices`].
///
/// Vertex and edge points are the special cases with one or two non-zero coordinates; see
/// [`SurfacePoint::location`]. Points move continuously across faces: nothing snaps them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// The face holding the point.
    pub face: FaceId,
    /// Barycentric coordinates, non-negative, summing to 1.
    pub bary: [f64; 3],
}

/// A [`SurfacePoint`] classified by the smallest element that holds it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Location {
    /// Exactly at a vertex.
    Vertex(VertexId),
    /// On an edge: at `tail(h) + t · (tip(h) − tail(h))`, `0 < t < 1`.
    Edge(HalfedgeId, f64),
    /// Strictly inside a face.
    Face(FaceId, [f64; 3]),
}

impl SurfacePoint {
    /// The point of `face` with barycentric coordinates `bary`, after checking them.
    ///
    /// Coordinates within 1e-12 of a valid point are renormalised (negative values
    /// clamped to 0, then divided by the sum).
    ///
    /// # Errors
    /// [`Error::InvalidSurfacePoint`] if the face does not exist or the coordinates are
    /// not finite, clearly negative, or do not sum to 1.
    pub fn new(mesh: &Mesh, face: FaceId, bary: [f64; 3]) -> Result<Self, Error> {
        let bad = |problem: PointProblem| Error::InvalidSurfacePoint {
            face: face.idx(),
            problem,
        };
        if face.idx() >= mesh.n_faces() {
            return Err(bad(PointProblem::NoSuchFace {
                faces: mesh.n_faces(),
            }));
        }
        if bary.iter().any(|b| !b.is_finite()) {
            return Err(bad(PointProblem::NonFinite { bary }));
        }
        if bary.iter().any(|&b| b < -1e-12) {
            return Err(bad(PointProblem::Negative { bary }));
        }
        let sum: f64 = bary.iter().sum();
        if (sum - 1.0).abs() > 1e-9 {
            return Err(bad(PointProblem::BadSum { bary, sum }));
        }
        let clamped = bary.map(|b| b.max(0.0));
        let s: f64 = clamped.iter().sum();
        Ok(SurfacePoint {
            face,
            bary: clamped.map(|b| b / s),
        })
    }

    /// The point at vertex `v`, expressed in its first face; `None` for an isolated vertex.
    pub fn at_vertex(mesh: &Mesh, v: VertexId) -> Option<Self> {
        let h = mesh.vertex_halfedge(v)?;
        let mut bary = [0.0; 3];
        bary[h.corner()] = 1.0;
        Some(SurfacePoint {
            face: h.face(),
            bary,
        })
    }

    /// The point at parameter `t` ∈ [0, 1] along half-edge `h` (0 at its tail).
    pub fn on_edge(h: HalfedgeId, t: f64) -> Self {
        let t = t.clamp(0.0, 1.0);
        let mut bary = [0.0; 3];
        bary[h.corner()] = 1.0 - t;
        bary[(h.corner() + 1) % 3] = t;
        SurfacePoint {
            face: h.face(),
            bary,
        }
    }

    /// The point of face `f` at its centroid.
    pub fn face_centroid(f: FaceId) -> Self {
        SurfacePoint {
            face: f,
            bary: [1.0 / 3.0; 3],
        }
    }

    /// Classifies the point by its exact zero coordinates.
    pub fn location(&self, mesh: &Mesh) -> Location {
        let zeros = self.bary.iter().filter(|&&b| b == 0.0).count();
        match zeros {
            2 => {
                let i = self.bary.iter().position(|&b| b != 0.0).unwrap_or(0);
                Location::Vertex(mesh.face_vertices(self.face)[i])
            }
            1 => {
                let k = self.bary.iter().position(|&b| b == 0.0).unwrap_or(0);
                // The edge opposite corner k runs from corner k+1 to corner k+2.
                let h = self.face.halfedge((k + 1) % 3);
                let (b_tail, b_tip) = (self.bary[(k + 1) % 3], self.bary[(k + 2) % 3]);
                Location::Edge(h, b_tip / (b_tail + b_tip))
            }
            _ => Location::Face(self.face, self.bary),
        }
    }

    /// The vertex this point is at, if it is exactly at one.
    pub fn as_vertex(&self, mesh: &Mesh) -> Option<VertexId> {
        match self.location(mesh) {
            Location::Vertex(v) => Some(v),
            _ => None,
        }
    }

    /// The half-edge and parameter of this point if it lies strictly inside an edge.
    pub fn as_edge(&self, mesh: &Mesh) -> Option<(HalfedgeId, f64)> {
        match self.location(mesh) {
            Location::Edge(h, t) => Some((h, t)),
            _ => None,
        }
    }

    /// The point's 3D position, interpolated from the corner positions.
    pub fn position(&self, mesh: &Mesh, positions: &[DVec3]) -> DVec3 {
        let [a, b, c] = mesh.face_vertices(self.face);
        positions[a.idx()] * self.bary[0]
            + positions[b.idx()] * self.bary[1]
            + positions[c.idx()] * self.bary[2]
    }
}
