//! Starting sites: uniform by area ([`halfedge::sampling::random_sites`], shared out over
//! the components by [`component_shares`]) or farthest-point sampling by exact geodesic
//! distance ([`farthest_point_sites`]); [`merge_duplicates`] for sites given by the caller.

use crate::Error;
use halfedge::sampling::{SplitMix64, random_sites, random_sites_in};
use halfedge::{Components, FaceId, IntrinsicGeometry, Location, Mesh, SurfacePoint};
use std::collections::HashMap;

/// How the starting sites of a remesh are drawn ([`starting_sites`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Init {
    /// Uniform by area ([`halfedge::sampling::random_sites`]); on a mesh of several
    /// components, uniform over each with [`component_shares`] sites.
    #[default]
    Random,
    /// Farthest-point sampling ([`farthest_point_sites`]).
    FarthestPoint,
}

/// `n` starting sites drawn by `init` from `seed` (deterministic); with [`Init::Random`]
/// on a mesh of many small closed components, more ([`component_shares`]).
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
        Init::Random => Ok(random_sites_by_component(mesh, geometry, n, seed)),
        Init::FarthestPoint => farthest_point_sites(mesh, geometry, n, seed),
    }
}

/// The site count for a target mean output edge length `edge_length` on a surface of
/// area `area` (same units): the area over the area per vertex of an equilateral
/// triangulation with that edge, `√3/2 · L²`, rounded: `round(2·area / (√3·L²))`. The
/// caller checks that the count is usable (at least 2).
pub fn sites_for_edge_length(edge_length: f64, area: f64) -> f64 {
    (2.0 * area / (3f64.sqrt() * edge_length * edge_length)).round()
}

/// The edge length of an equilateral triangulation with `n` vertices over area `area`,
/// the inverse of [`sites_for_edge_length`]: `sqrt(2·area / (√3·n))`.
pub fn edge_length_for_sites(n: f64, area: f64) -> f64 {
    (2.0 * area / (3f64.sqrt() * n)).sqrt()
}

/// The fewest sites a closed component gets from [`component_shares`]: four, the vertices
/// of the smallest closed triangulation (a tetrahedron).
pub const MIN_SITES_PER_CLOSED_COMPONENT: usize = 4;

/// How many of `n` sites each connected component gets (in the order of
/// [`Mesh::components`]): a share proportional to its area (largest remainders), raised to
/// [`MIN_SITES_PER_CLOSED_COMPONENT`] for a closed component and to 1 for an open one, so
/// the total can exceed `n` when there are many small components.
pub fn component_shares(mesh: &Mesh, geometry: &IntrinsicGeometry, n: usize) -> Vec<usize> {
    shares(mesh, geometry, &mesh.components(), n)
}

/// [`component_shares`] for the mesh's `comps`.
fn shares(mesh: &Mesh, geometry: &IntrinsicGeometry, comps: &Components, n: usize) -> Vec<usize> {
    let mut area = vec![0.0; comps.count];
    let mut closed = vec![true; comps.count];
    for f in mesh.faces() {
        let c = comps.face_component[f.idx()] as usize;
        area[c] += geometry.face_area(f);
        if (0..3).any(|k| mesh.twin(f.halfedge(k)).is_none()) {
            closed[c] = false;
        }
    }
    let total: f64 = area.iter().sum();
    let exact: Vec<f64> = area.iter().map(|a| n as f64 * a / total).collect();
    let mut shares: Vec<usize> = exact.iter().map(|e| e.floor() as usize).collect();
    let mut order: Vec<usize> = (0..comps.count).collect();
    order.sort_by(|&a, &b| {
        let (ra, rb) = (exact[a] - exact[a].floor(), exact[b] - exact[b].floor());
        rb.total_cmp(&ra).then(a.cmp(&b))
    });
    let left = n.saturating_sub(shares.iter().sum());
    for &c in order.iter().take(left) {
        shares[c] += 1;
    }
    for (share, &closed) in shares.iter_mut().zip(&closed) {
        let least = if closed {
            MIN_SITES_PER_CLOSED_COMPONENT
        } else {
            1
        };
        *share = (*share).max(least);
    }
    shares
}

/// Uniform sites by area over each component, [`component_shares`] of them, from one
/// stream: on a connected mesh exactly [`random_sites`].
fn random_sites_by_component(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    n: usize,
    seed: u64,
) -> Vec<SurfacePoint> {
    let comps = mesh.components();
    if comps.count <= 1 || n == 0 {
        return random_sites(mesh, geometry, n, seed);
    }
    let shares = shares(mesh, geometry, &comps, n);
    let mut faces: Vec<Vec<FaceId>> = vec![Vec::new(); comps.count];
    for f in mesh.faces() {
        faces[comps.face_component[f.idx()] as usize].push(f);
    }
    let mut rng = SplitMix64::new(seed);
    let mut sites = Vec::with_capacity(shares.iter().sum());
    for (faces, &share) in faces.iter().zip(&shares) {
        random_sites_in(geometry, faces, share, &mut rng, &mut sites);
    }
    sites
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
    use halfedge::TriangleSoup;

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
