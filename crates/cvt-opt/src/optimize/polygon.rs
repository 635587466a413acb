//! The paper's polygon centre (Section 3.4): the Riemannian centre of a cell's corners,
//! then the centre of mass of the corner polygon in that tangent plane.

use crate::energy::Evaluation;
use expmap::exp_map;
use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint};

/// The paper's polygon centre of cell `i`, or `None` where it does not apply.
pub(super) fn center(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    ev: &Evaluation,
    site: &SurfacePoint,
    i: usize,
) -> Option<SurfacePoint> {
    let d = &ev.diagram;
    let cell = &d.cells[i];
    if cell.boundary.len() != 1 || cell.corners.len() < 3 {
        return None;
    }
    let on_mesh_boundary = cell.boundary[0].iter().any(|&p| {
        let q = &d.points[p as usize];
        match q.location(mesh) {
            halfedge::Location::Vertex(v) => mesh.is_boundary_vertex(v),
            halfedge::Location::Edge(h, _) => mesh.twin(h).is_none(),
            halfedge::Location::Face(..) => false,
        }
    });
    if on_mesh_boundary {
        return None;
    }
    let corners: Vec<SurfacePoint> = cell
        .corners
        .iter()
        .map(|&b| d.points[d.branch_points[b as usize].point as usize])
        .collect();
    let reach = corners
        .iter()
        .filter_map(|c| ev.field.log_from(mesh, geometry, c, i).map(|l| l.distance))
        .fold(0.0, f64::max);
    let weights = vec![1.0; corners.len()];
    let k = expmap::karcher_mean(
        mesh,
        geometry,
        &corners,
        &weights,
        site,
        &expmap::KarcherOptions::default(),
    )
    .ok()?;
    let log = expmap::LogMap::new(mesh, geometry, &k.point, 3.0 * reach).ok()?;
    let poly: Vec<[f64; 2]> = corners
        .iter()
        .map(|c| log.point(c))
        .collect::<Option<_>>()?;
    let c = expmap::polygon_centroid(&poly)?;
    Some(exp_map(mesh, geometry, &k.point, c).end)
}
