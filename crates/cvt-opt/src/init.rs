//! Starting sites: uniform by area ([`halfedge::sampling::random_sites`]) or farthest-point
//! sampling by exact geodesic distance ([`farthest_point_sites`]).

use crate::Error;
use halfedge::sampling::random_sites;
use halfedge::{IntrinsicGeometry, Location, Mesh, SurfacePoint};
use std::collections::HashMap;

/// How the starting sites of a remesh are drawn ([`starting_sites`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Init {
    /// Uniform by area ([`halfedge::sampling::random_sites`]).
    #[default]
    Random,
    /// Farthest-point sampling ([`farthest_point_sites`]).
    FarthestPoint,
}

/// `n` starting sites drawn by `init` from `seed` (deterministic).
///
/// # Errors
/// As [`farthest_point_sites`] for [`Init::FarthestPoint`].
pub fn starting_sites(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    n: usize,
    init: Init,
    seed: u64,
) -> Result<Vec<SurfacePoint>, Error> {
    match init {
        Init::Random => Ok(random_sites(mesh, geometry, n, seed)),
        Init::FarthestPoint => farthest_point_sites(mesh, geometry, n, seed),
    }
}

/// Farthest-point sampling: the first site is [`random_sites`]' first for `seed`; each
/// new site is the centroid of the face farthest from the sites so far (by the sum of its
/// corners' exact geodesic distances; the lower face index on a tie). Each step
/// propagates only from the newest site, within the current largest distance.
///
/// # Errors
/// [`Error::NoSites`] for an empty mesh; a propagation failure as [`Error::Geodesic`].
pub fn farthest_point_sites(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    n: usize,
    seed: u64,
) -> Result<Vec<SurfacePoint>, Error> {
    let mut sites = random_sites(mesh, geometry, n.min(1), seed);
    if n > 0 && sites.is_empty() {
        return Err(Error::NoSites);
    }
    let mut dist = vec![f64::INFINITY; mesh.n_vertices()];
    let mut solver = ich::GeodesicSolver::new(mesh, geometry);
    while let Some(&last) = sites.last() {
        if sites.len() >= n {
            break;
        }
        let radius = dist
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .fold(0.0, f64::max);
        let options = ich::Options {
            max_distance: if sites.len() == 1 {
                f64::INFINITY
            } else {
                radius
            },
            ..ich::Options::default()
        };
        let field = solver.solve(&[last], &options)?;
        for (d, &e) in dist.iter_mut().zip(field.distances()) {
            *d = d.min(e);
        }
        let corner_sum = |f| -> f64 { mesh.face_vertices(f).iter().map(|v| dist[v.idx()]).sum() };
        let far = mesh
            .faces()
            .max_by(|&a, &b| corner_sum(a).total_cmp(&corner_sum(b)).then(b.0.cmp(&a.0)))
            .ok_or(Error::NoSites)?;
        sites.push(SurfacePoint::face_centroid(far));
    }
    Ok(sites)
}

/// A site that stands at the same surface point as an earlier one of its list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Duplicate {
    /// Its index in the list given.
    pub index: usize,
    /// The index of the earlier site at the same point.
    pub same_as: usize,
}

/// `sites` without the sites that stand at the same point as an earlier one, and the list of
/// those. The same point is the same vertex, the same edge at the same parameter (either
/// face's view of it), or the same face with the same barycentric coordinates: exact
/// equality, as two sites at one point have one cell between them.
pub fn merge_duplicates(
    mesh: &Mesh,
    sites: &[SurfacePoint],
) -> (Vec<SurfacePoint>, Vec<Duplicate>) {
    let mut first: HashMap<(u8, u32, [u64; 3]), usize> = HashMap::with_capacity(sites.len());
    let mut kept = Vec::with_capacity(sites.len());
    let mut duplicates = Vec::new();
    for (index, s) in sites.iter().enumerate() {
        let key = match s.location(mesh) {
            Location::Vertex(v) => (0, v.0, [0; 3]),
            Location::Edge(h, t) => {
                // The parameter from the edge's lower-numbered vertex.
                let t = if mesh.tail(h) < mesh.tip(h) {
                    t
                } else {
                    1.0 - t
                };
                (1, mesh.edge(h).0, [t.to_bits(), 0, 0])
            }
            Location::Face(f, b) => (2, f.0, b.map(f64::to_bits)),
        };
        match first.get(&key) {
            Some(&same_as) => duplicates.push(Duplicate { index, same_as }),
            None => {
                first.insert(key, index);
                kept.push(*s);
            }
        }
    }
    (kept, duplicates)
}

#[cfg(test)]
mod tests {
    use super::*;
    use halfedge::{FaceId, TriangleSoup};

    #[test]
    fn duplicates_are_the_same_vertex_edge_point_or_face_point_from_any_face() {
        // Two triangles sharing the edge 1-2.
        let (mesh, _) = TriangleSoup::from_positions(
            &[
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [1, 3, 2]],
        )
        .to_mesh()
        .unwrap();
        let p = |f: u32, b: [f64; 3]| SurfacePoint::new(&mesh, FaceId(f), b).unwrap();
        let sites = [
            p(0, [0.0, 1.0, 0.0]),   // vertex 1
            p(1, [1.0, 0.0, 0.0]),   // vertex 1 again, from face 1
            p(0, [0.0, 0.25, 0.75]), // edge 1-2, a quarter of the way from 1
            p(1, [0.25, 0.0, 0.75]), // the same edge point from face 1
            p(0, [0.2, 0.3, 0.5]),   // inside face 0
            p(0, [0.2, 0.3, 0.5]),   // the same
            p(0, [0.2, 0.5, 0.3]),   // another
        ];
        let (kept, duplicates) = merge_duplicates(&mesh, &sites);
        assert_eq!(kept, vec![sites[0], sites[2], sites[4], sites[6]]);
        assert_eq!(
            duplicates,
            vec![
                Duplicate {
                    index: 1,
                    same_as: 0
                },
                Duplicate {
                    index: 3,
                    same_as: 2
                },
                Duplicate {
                    index: 5,
                    same_as: 4
                },
            ]
        );
    }
}
