//! Starting sites: uniform by area ([`halfedge::sampling::random_sites`]) or farthest-point
//! sampling by exact geodesic distance ([`farthest_point_sites`]).

use crate::Error;
use halfedge::sampling::random_sites;
use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint};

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
