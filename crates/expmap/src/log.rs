//! The discrete logarithm map: surface points as tangent vectors at a centre point, read off
//! one exact window propagation ([`ich`]) from the centre.
//!
//! The log vector of `p` at `x` is `d · (cos θ, sin θ)`: `d` the exact polyhedral geodesic
//! distance and `θ` the departure angle at `x` of the shortest geodesic to `p`, in `x`'s
//! tangent frame ([`halfedge::tangent`]). It is the inverse of [`crate::exp_map`] wherever
//! the shortest geodesic is the straightest one (on a convex polyhedron: everywhere
//! off the cut locus, since shortest paths never cross a vertex of positive curvature).

use crate::Error;
use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint, VertexId};
use ich::{DistanceField, GeodesicSolver, Options};

/// The log map of one centre point within a radius: one [`ich`] propagation from the
/// centre, stopped at the radius and with its windows kept.
///
/// The propagation only pops windows and vertices nearer than the radius, so its
/// geodesic work grows like `k log k` for the `k` vertices of the disk. (The solver
/// still allocates and sweeps per-vertex and per-face arrays once per run; see the crate
/// docs for measured costs.) Inside the disk every answer is exact; beyond it every query
/// returns `None`.
///
/// ```
/// use halfedge::{FaceId, SurfacePoint, TriangleSoup, VertexId};
/// use expmap::{LogMap, exp_map};
/// // A flat unit square: the log map is the Euclidean offset in the centre's face frame.
/// let soup = TriangleSoup::from_positions(
///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
///     vec![[0, 1, 2], [0, 2, 3]],
/// );
/// let (mesh, geometry) = soup.to_mesh()?;
/// let x = SurfacePoint::new(&mesh, FaceId(0), [0.5, 0.25, 0.25])?; // (0.5, 0.25)
/// let log = LogMap::new(&mesh, &geometry, &x, 0.6)?;
/// let v = log.vertex(VertexId(1)).unwrap(); // (1, 0)
/// assert!((v[0] - 0.5).abs() < 1e-15 && (v[1] + 0.25).abs() < 1e-15);
/// assert_eq!(log.vertex(VertexId(2)), None); // (1, 1) is 0.9 away
/// // The exponential map takes the vector back to the point.
/// let end = exp_map(&mesh, &geometry, &x, v).end;
/// assert_eq!(end.as_vertex(&mesh), Some(VertexId(1)));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct LogMap<'a> {
    mesh: &'a Mesh,
    geometry: &'a IntrinsicGeometry,
    center: SurfacePoint,
    radius: f64,
    field: DistanceField,
}

impl<'a> LogMap<'a> {
    /// The log map of `center` out to geodesic distance `radius` (`f64::INFINITY`: the
    /// whole component).
    ///
    /// Builds a fresh [`GeodesicSolver`] (a linear-time pass over the mesh); to compute
    /// many log maps on one mesh, build the solver once and use [`LogMap::with_solver`].
    ///
    /// # Errors
    /// [`Error::Geodesic`] for an invalid centre point or a negative or NaN radius.
    pub fn new(
        mesh: &'a Mesh,
        geometry: &'a IntrinsicGeometry,
        center: &SurfacePoint,
        radius: f64,
    ) -> Result<Self, Error> {
        let mut solver = GeodesicSolver::new(mesh, geometry);
        Self::with_solver(&mut solver, geometry, center, radius)
    }

    /// [`LogMap::new`] with a solver that is reused between calls. `geometry` must be the
    /// geometry the solver was built with.
    ///
    /// # Errors
    /// As [`LogMap::new`].
    pub fn with_solver(
        solver: &mut GeodesicSolver<'a>,
        geometry: &'a IntrinsicGeometry,
        center: &SurfacePoint,
        radius: f64,
    ) -> Result<Self, Error> {
        let options = Options {
            keep_windows: true,
            max_distance: radius,
            ..Options::default()
        };
        let field = solver.solve(std::slice::from_ref(center), &options)?;
        Ok(LogMap {
            mesh: solver.mesh(),
            geometry,
            center: field.sources()[0],
            radius,
            field,
        })
    }

    /// The centre point (as validated by the solver: barycentric coordinates normalised).
    pub fn center(&self) -> SurfacePoint {
        self.center
    }

    /// The radius the map was built for.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The underlying distance field (source 0 is the centre), for distances and
    /// [`DistanceField::path`]. Its values beyond the radius are upper bounds or infinite.
    pub fn field(&self) -> &DistanceField {
        &self.field
    }

    /// Tangent vector of vertex `v` at the centre, in the centre's tangent frame; `None`
    /// beyond the radius (or for a vertex that does not exist). Zero at the centre.
    pub fn vertex(&self, v: VertexId) -> Option<[f64; 2]> {
        if v.idx() >= self.mesh.n_vertices() {
            return None;
        }
        let d = self.field.distance(v);
        if !(d <= self.radius) {
            return None;
        }
        if d == 0.0 {
            return Some([0.0, 0.0]);
        }
        let (s, c) = self.field.vertex_angle(v)?.sin_cos();
        Some([d * c, d * s])
    }

    /// Tangent vector of the surface point `p` at the centre, in the centre's tangent
    /// frame; `None` beyond the radius (or for an invalid point).
    pub fn point(&self, p: &SurfacePoint) -> Option<[f64; 2]> {
        let q = self.field.log(self.mesh, self.geometry, p)?;
        (q.distance <= self.radius).then(|| q.vector())
    }

    /// Every vertex within the radius with its tangent vector ([`LogMap::vertex`]), in
    /// vertex order. Scans all vertices (linear in the mesh size, a few nanoseconds per
    /// vertex).
    pub fn vertices(&self) -> impl Iterator<Item = (VertexId, [f64; 2])> + '_ {
        self.mesh
            .vertices()
            .filter_map(move |v| self.vertex(v).map(|l| (v, l)))
    }
}

/// Tangent vector of `p` at source `source` of an existing field (kept windows required),
/// in the source's tangent frame: [`DistanceField::log_from`] as a vector.
///
/// Exact wherever `source` is the nearest source of `p` or tied with it (inside and on the
/// boundary of its Voronoi cell); elsewhere it may be the length of a longer path or `None`
/// (the source's windows there may have been pruned). `None` also without kept windows or
/// for an unknown source.
pub fn log_from_field(
    field: &DistanceField,
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    p: &SurfacePoint,
    source: usize,
) -> Option<[f64; 2]> {
    field
        .log_from(mesh, geometry, p, source)
        .map(|q| q.vector())
}
