//! Tangent frames at surface points: the one convention every later stage (log map, exp
//! map, optimizer) uses to turn a direction on the surface into a 2D vector.
//!
//! - **Face or edge point** `p` (not at a vertex): the frame of [`IntrinsicGeometry::face_layout`]
//!   of `p.face` — corner 0 at the origin, the x axis along corner 0 → corner 1, corner 2 at
//!   positive y. A direction into a neighbouring face (from an edge point) is the one the
//!   neighbour has once unfolded across the shared edge.
//! - **Vertex** `v`: angles are measured counter-clockwise from the first outgoing half-edge
//!   of [`Mesh::outgoing`] (at a boundary vertex, the boundary half-edge that starts the fan)
//!   and, at an interior vertex, rescaled by `2π / angle_sum(v)` so that the directions
//!   around a cone or saddle vertex fill exactly one circle ([`IntrinsicGeometry::angle_scale`]).
//!   At a boundary vertex angles are not rescaled: they run over `[0, angle_sum]`.

use crate::{FaceId, HalfedgeId, IntrinsicGeometry, Location, Mesh, SurfacePoint, VertexId};
use std::f64::consts::TAU;

/// The frame a tangent vector at a surface point is expressed in (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TangentFrame {
    /// The layout frame of this face ([`IntrinsicGeometry::face_layout`]).
    Face(FaceId),
    /// The polar frame of this vertex: angle 0 along its first outgoing half-edge, angles
    /// multiplied by `scale` (`2π / angle_sum` inside, 1 on the boundary).
    Vertex {
        /// The vertex.
        vertex: VertexId,
        /// Factor from the actual angle around the vertex to the frame's angle.
        scale: f64,
    },
}

impl SurfacePoint {
    /// The tangent frame at this point (see [`crate::tangent`]).
    pub fn tangent_frame(&self, mesh: &Mesh, geometry: &IntrinsicGeometry) -> TangentFrame {
        match self.location(mesh) {
            Location::Vertex(v) => TangentFrame::Vertex {
                vertex: v,
                scale: geometry.angle_scale(mesh, v),
            },
            _ => TangentFrame::Face(self.face),
        }
    }
}

impl IntrinsicGeometry {
    /// Factor from actual angles around `v` to its tangent frame's angles: `2π / angle_sum`
    /// at an interior vertex, 1 at a boundary or isolated vertex.
    pub fn angle_scale(&self, mesh: &Mesh, v: VertexId) -> f64 {
        let total = self.angle_sum(v);
        if mesh.is_boundary_vertex(v) || mesh.is_isolated(v) || !(total > 0.0) {
            1.0
        } else {
            TAU / total
        }
    }

    /// Actual (unscaled) angle at `tail(h)` from the vertex's first outgoing half-edge to
    /// the outgoing half-edge `h`, counter-clockwise: the sum of the corner angles before
    /// `h` in [`Mesh::outgoing`] order.
    pub fn corner_start(&self, mesh: &Mesh, h: HalfedgeId) -> f64 {
        let mut start = 0.0;
        for g in mesh.outgoing(mesh.tail(h)) {
            if g == h {
                return start;
            }
            start += self.corner_angle(g);
        }
        start
    }

    /// The outgoing half-edge of `v` whose corner contains the actual angle `alpha`
    /// (in `[0, angle_sum)`, clamped), and the angle measured inside that corner from the
    /// half-edge. `None` for an isolated vertex.
    pub fn corner_at_angle(
        &self,
        mesh: &Mesh,
        v: VertexId,
        alpha: f64,
    ) -> Option<(HalfedgeId, f64)> {
        let mut start = 0.0;
        let mut last = None;
        for g in mesh.outgoing(v) {
            let a = self.corner_angle(g);
            if alpha < start + a {
                return Some((g, (alpha - start).max(0.0)));
            }
            last = Some((g, a));
            start += a;
        }
        last
    }
}

#[cfg(test)]
mod tests {
    use crate::{SurfacePoint, TangentFrame, TriangleSoup, VertexId};

    #[test]
    fn interior_vertex_of_a_cone_gets_a_full_circle_and_corner_lookup_inverts_corner_start() {
        // A pyramid apex: four faces around vertex 0, angle sum below 2π.
        let soup = TriangleSoup::from_positions(
            &[
                [0.0, 0.0, 1.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [-1.0, 0.0, 0.0],
                [0.0, -1.0, 0.0],
            ],
            vec![
                [0, 1, 2],
                [0, 2, 3],
                [0, 3, 4],
                [0, 4, 1],
                [1, 4, 3],
                [1, 3, 2],
            ],
        );
        let (mesh, geom) = soup.to_mesh().unwrap();
        let v = VertexId(0);
        let total = geom.angle_sum(v);
        assert!(total < std::f64::consts::TAU);
        let p = SurfacePoint::at_vertex(&mesh, v).unwrap();
        match p.tangent_frame(&mesh, &geom) {
            TangentFrame::Vertex { vertex, scale } => {
                assert_eq!(vertex, v);
                assert!((scale * total - std::f64::consts::TAU).abs() < 1e-14);
            }
            other => panic!("expected a vertex frame, got {other:?}"),
        }
        for h in mesh.outgoing(v) {
            let s = geom.corner_start(&mesh, h);
            let (g, inside) = geom.corner_at_angle(&mesh, v, s + 1e-9).unwrap();
            assert_eq!(g, h);
            assert!((inside - 1e-9).abs() < 1e-15);
        }
    }
}
