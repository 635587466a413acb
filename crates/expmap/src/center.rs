//! Centres of mass in a tangent plane: the weighted Karcher mean of surface points (the
//! paper's Algorithm 2), the centroid of a polygon given by its corners in a tangent plane
//! (Section 3.4), and the area-weighted centre of a region given as triangle pieces.

use crate::{Error, WeightProblem, exp_map};
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint, VertexId};
use ich::{GeodesicSolver, Options};
use std::f64::consts::{PI, TAU};

/// `b` as a point of the planar triangle `c`.
fn point_in_layout(c: &[[f64; 2]; 3], b: [f64; 3]) -> [f64; 2] {
    [
        b[0] * c[0][0] + b[1] * c[1][0] + b[2] * c[2][0],
        b[0] * c[0][1] + b[1] * c[1][1] + b[2] * c[2][1],
    ]
}

/// Options of [`karcher_mean`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KarcherOptions {
    /// Stop once the mean log vector is shorter than this many mean edge lengths.
    /// Default 1e-10.
    pub tolerance: f64,
    /// Most moves `x ← exp_x(v)` before giving up (`converged` false). Default 50.
    pub max_iterations: usize,
}

impl Default for KarcherOptions {
    fn default() -> Self {
        KarcherOptions {
            tolerance: 1e-10,
            max_iterations: 50,
        }
    }
}

/// Result of [`karcher_mean`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Karcher {
    /// The mean.
    pub point: SurfacePoint,
    /// Moves made (`x ← exp_x(v)`, or to a vertex).
    pub iterations: usize,
    /// Whether the last mean log vector was below the tolerance.
    pub converged: bool,
    /// Length of the weighted mean log vector at [`Karcher::point`] (absolute units; at
    /// a vertex, the steepest descent slope of the energy divided by `Σ wᵢ`).
    pub residual: f64,
    /// Exact propagations run (one per evaluation: moves, halved moves and vertex tests).
    pub propagations: usize,
}

/// Weighted Karcher mean of `points`: a local minimiser of `F(x) = ½ Σ wᵢ d(x, pᵢ)²`
/// near `start`, by the paper's Algorithm 2 — from `start`, repeat
/// `v = Σ wᵢ log_x(pᵢ) / Σ wᵢ`, `x ← exp_x(v)` until `|v|` drops below the tolerance — with
/// the corrections a polyhedral surface needs at its vertices.
///
/// Each evaluation is one exact propagation from `x` ([`ich`], windows kept), stopped as
/// soon as the log map at the points is exact: the first once the faces holding the points
/// are final, the later ones at the previous farthest distance plus the length moved (the
/// triangle inequality bounds the new distances). So its cost follows the spread of the
/// points, not the mesh size (up to the solver's per-run linear setup, see the crate
/// docs).
///
/// - **Straight paths** (no vertex on the shortest path to `pᵢ`): `log_x(pᵢ)` is `pᵢ − x`
///   in a flat unfolding, its Jacobian is `−I`, and Algorithm 2's update is exactly
///   Newton's step: once no path changes its face sequence, the next move lands on the
///   mean. On convex meshes every shortest path is straight.
/// - **Paths bent at a saddle** `s` (or a reflex boundary corner) at distance `r`, with
///   total length `d`: `log_x(pᵢ) = d·u`, `u` the unit direction to `s`, with Jacobian
///   `−(u uᵀ + (d/r)(I − u uᵀ))`. The plain update then overshoots sideways by `d/r` and can
///   cycle for ever (measured on the bunny), so the move is the Newton step `H⁻¹ v`,
///   `H = Σ wᵢ Mᵢ / Σ wᵢ` with `Mᵢ = I` for straight paths (Algorithm 2 unchanged) and
///   `u uᵀ + (d/r)(I − u uᵀ)` for bent ones. A move that raises `F` (by more than 1e-12
///   relative) is halved, up to 30 times.
/// - **A minimum at a saddle vertex**: paths through `s` make `F` a cone `|x − s|` there,
///   so the minimum can sit exactly at `s`, where `|v|` does not vanish. When a bending
///   corner of `x`'s face is nearer than the next move, `s` itself is evaluated once and
///   taken (as one move) if it is the minimum.
/// - **At a vertex** `x` (a start or a trace ending there) the log vectors are in the
///   vertex's rescaled polar frame and their mean is not the gradient. There, the
///   directional derivative of `F` along every direction is computed exactly from the
///   points' distances and actual angles; the residual is the steepest descent slope
///   divided by `Σ wᵢ` (which equals `|v|` at a smooth point; 0 at a minimum at the vertex)
///   and the move follows the steepest descent direction with that length.
///
/// # Errors
/// [`Error::NoPoints`]; [`Error::InvalidWeights`] unless there is one finite,
/// non-negative weight per point with a positive sum; [`Error::InvalidPoint`] for an
/// invalid point, [`Error::Geodesic`] for an invalid start; [`Error::Unreachable`] for a
/// point in another component.
pub fn karcher_mean(
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    points: &[SurfacePoint],
    weights: &[f64],
    start: &SurfacePoint,
    options: &KarcherOptions,
) -> Result<Karcher, Error> {
    if points.is_empty() {
        return Err(Error::NoPoints);
    }
    if weights.len() != points.len() {
        return Err(Error::InvalidWeights {
            problem: WeightProblem::WrongLength {
                weights: weights.len(),
                points: points.len(),
            },
        });
    }
    if let Some(w) = weights.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
        return Err(Error::InvalidWeights {
            problem: WeightProblem::BadWeight { weight: *w },
        });
    }
    let total: f64 = weights.iter().sum();
    if !(total > 0.0 && total.is_finite()) {
        return Err(Error::InvalidWeights {
            problem: WeightProblem::BadSum { total },
        });
    }
    for (i, p) in points.iter().enumerate() {
        SurfacePoint::new(mesh, p.face, p.bary)
            .map_err(|source| Error::InvalidPoint { index: i, source })?;
    }
    let mut faces: Vec<FaceId> = points.iter().map(|p| p.face).collect();
    faces.sort_unstable();
    faces.dedup();
    let mut problem = Problem {
        mesh,
        geometry,
        points,
        weights,
        total,
        solver: GeodesicSolver::new(mesh, geometry),
        options: Options {
            keep_windows: true,
            target_faces: faces,
            ..Options::default()
        },
        propagations: 0,
        scale: geometry.mean_edge_length(),
    };
    let tolerance = options.tolerance * problem.scale;
    let mut cur = problem.evaluate(start, None)?;
    let mut iterations = 0;
    let mut tested: Vec<VertexId> = Vec::new();
    'moves: loop {
        let converged = cur.residual < tolerance;
        if converged || iterations >= options.max_iterations {
            return Ok(Karcher {
                point: cur.point,
                iterations,
                converged,
                residual: cur.residual,
                propagations: problem.propagations,
            });
        }
        let x = cur.point;
        if x.as_vertex(mesh).is_none() {
            let layout = geometry.face_layout(mesh, x.face);
            let at = point_in_layout(&layout, x.bary);
            let reach = cur.step[0].hypot(cur.step[1]);
            for (i, s) in mesh.face_vertices(x.face).into_iter().enumerate() {
                let gap = (at[0] - layout[i][0]).hypot(at[1] - layout[i][1]);
                let near = gap < reach;
                if near && bends(mesh, geometry, s) && !tested.contains(&s) {
                    tested.push(s);
                    let Some(sp) = SurfacePoint::at_vertex(mesh, s) else {
                        continue;
                    };
                    let e = problem.evaluate(&sp, Some(cur.farthest + gap))?;
                    if e.residual < tolerance {
                        cur = e;
                        iterations += 1;
                        continue 'moves;
                    }
                }
            }
        }
        let mut step = cur.step;
        let mut halvings = 0;
        let next = loop {
            let trace = exp_map(mesh, geometry, &x, step);
            let e = problem.evaluate(&trace.end, Some(cur.farthest + trace.length))?;
            if e.energy <= cur.energy * (1.0 + 1e-12) || halvings == 30 {
                break e;
            }
            step = step.map(|c| c / 2.0);
            halvings += 1;
        };
        cur = next;
        iterations += 1;
    }
}

/// One evaluation of the Karcher energy at a point.
struct Evaluation {
    /// The point (as validated by the solver).
    point: SurfacePoint,
    /// `½ Σ wᵢ dᵢ² / Σ wᵢ`.
    energy: f64,
    /// `|v|` (at a vertex: the steepest descent slope over `Σ wᵢ`).
    residual: f64,
    /// The next move, in the point's tangent frame.
    step: [f64; 2],
    /// The largest distance to a point.
    farthest: f64,
}

struct Problem<'m, 'p> {
    mesh: &'m Mesh,
    geometry: &'m IntrinsicGeometry,
    points: &'p [SurfacePoint],
    weights: &'p [f64],
    total: f64,
    solver: GeodesicSolver<'m>,
    options: Options,
    propagations: usize,
    /// Mean edge length, for the slack of the distance bound.
    scale: f64,
}

impl Problem<'_, '_> {
    /// The energy, residual and next move at `x`. `bound`, an upper bound on the distance
    /// from `x` to every point (the previous point's farthest distance plus the length
    /// moved), stops the propagation there; without it, the propagation stops once the
    /// points' faces are final. Either way the log map at the points is exact.
    fn evaluate(&mut self, x: &SurfacePoint, bound: Option<f64>) -> Result<Evaluation, Error> {
        let (mesh, geometry) = (self.mesh, self.geometry);
        self.options.max_distance =
            bound.map_or(f64::INFINITY, |b| b * (1.0 + 1e-9) + 1e-9 * self.scale);
        let field = self.solver.solve(std::slice::from_ref(x), &self.options)?;
        self.propagations += 1;
        let x = field.sources()[0];
        let mut logs = Vec::with_capacity(self.points.len());
        let mut energy = 0.0;
        for (i, (p, w)) in self.points.iter().zip(self.weights).enumerate() {
            let q = field
                .log(mesh, geometry, p)
                .ok_or(Error::Unreachable { index: i })?;
            energy += w * q.distance * q.distance;
            logs.push(q);
        }
        let energy = 0.5 * energy / self.total;
        let farthest = logs.iter().map(|q| q.distance).fold(0.0, f64::max);
        if let Some(u) = x.as_vertex(mesh) {
            // Directional derivatives at the vertex, in actual angles.
            let scale = geometry.angle_scale(mesh, u);
            let theta = geometry.angle_sum(u);
            let boundary = mesh.is_boundary_vertex(u);
            let terms: Vec<(f64, f64)> = logs
                .iter()
                .zip(self.weights)
                .filter(|(q, _)| q.distance > 0.0)
                .map(|(q, w)| {
                    let a = q.angle / scale;
                    let a = if boundary {
                        a.clamp(0.0, theta)
                    } else {
                        a.rem_euclid(theta)
                    };
                    (a, w * q.distance)
                })
                .collect();
            let (g, beta) = steepest_descent(&terms, theta, boundary);
            let residual = (-g).max(0.0) / self.total;
            let (sb, cb) = (beta * scale).sin_cos();
            return Ok(Evaluation {
                point: x,
                energy,
                residual,
                step: [residual * cb, residual * sb],
                farthest,
            });
        }
        let (mut v, mut h) = ([0.0; 2], [0.0; 3]);
        for ((q, p), w) in logs.iter().zip(self.points).zip(self.weights) {
            let l = q.vector();
            v[0] += w * l[0];
            v[1] += w * l[1];
            // Mᵢ as (xx, xy, yy).
            let m = match first_bend(&field, mesh, geometry, p) {
                Some(r) if r > 0.0 && q.distance > r => {
                    let (s, c) = q.angle.sin_cos();
                    let a = q.distance / r;
                    [c * c + a * s * s, (1.0 - a) * c * s, s * s + a * c * c]
                }
                _ => [1.0, 0.0, 1.0],
            };
            for k in 0..3 {
                h[k] += w * m[k];
            }
        }
        let v = v.map(|c| c / self.total);
        let h = h.map(|c| c / self.total);
        let det = h[0] * h[2] - h[1] * h[1];
        let step = if det > 0.0 {
            [
                (h[2] * v[0] - h[1] * v[1]) / det,
                (h[0] * v[1] - h[1] * v[0]) / det,
            ]
        } else {
            v
        };
        Ok(Evaluation {
            point: x,
            energy,
            residual: v[0].hypot(v[1]),
            step,
            farthest,
        })
    }
}

/// Whether shortest paths can bend at `v`: a saddle, or a boundary vertex with angle sum
/// above π (the pseudo-sources of [`ich`]).
/// Angle sums within 1e-9 relative of flat (2π inside, π on the boundary) count as flat:
/// rounding makes planar vertices "saddles" by 1e-15.
fn bends(mesh: &Mesh, geometry: &IntrinsicGeometry, v: VertexId) -> bool {
    let flat = if mesh.is_boundary_vertex(v) { PI } else { TAU };
    !mesh.is_isolated(v) && geometry.angle_sum(v) > flat * (1.0 + 1e-9)
}

/// Distance from the source to the first vertex on the shortest path to `p` where the path
/// can bend ([`bends`]); `None` for a path that bends nowhere.
fn first_bend(
    field: &ich::DistanceField,
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    p: &SurfacePoint,
) -> Option<f64> {
    let path = field.path(mesh, geometry, p)?;
    let n = path.points.len();
    // The points run from p to the source; walk back from the source.
    path.points[..n.saturating_sub(1)]
        .iter()
        .rev()
        .find_map(|q| {
            let v = q.as_vertex(mesh)?;
            bends(mesh, geometry, v).then(|| field.distance(v))
        })
}

/// The steepest descent at a vertex of angle sum `theta`: the minimum over directions `β`
/// (actual angle) of the directional derivative `g(β) = −Σ cᵢ cos(min(δᵢ(β), π))` of the
/// energy, `δᵢ` the angle between `β` and the direction `αᵢ` of point `i` (around the
/// circle of length `theta`, or within `[0, theta]` on the boundary) and `cᵢ = wᵢ dᵢ`;
/// beyond π the path from the moved point still runs through the vertex, so its length
/// grows at rate 1. Returns `(g_min, β)`. Exact: between breakpoints (`αᵢ ± π`, the
/// antipodes `αᵢ + theta/2`, the ends of a boundary range), `g` is `−A cos(β − φ) + const`.
fn steepest_descent(terms: &[(f64, f64)], theta: f64, boundary: bool) -> (f64, f64) {
    let diff = |b: f64, a: f64| {
        if boundary {
            b - a
        } else {
            let t = (b - a).rem_euclid(theta);
            if t <= theta / 2.0 { t } else { t - theta }
        }
    };
    let g = |b: f64| -> f64 {
        terms
            .iter()
            .map(|&(a, c)| -c * diff(b, a).abs().min(PI).cos())
            .sum()
    };
    let wrap = |b: f64| {
        if boundary {
            b.clamp(0.0, theta)
        } else {
            b.rem_euclid(theta)
        }
    };
    let mut breaks: Vec<f64> = vec![0.0];
    if boundary {
        breaks.push(theta);
    }
    for &(a, _) in terms {
        breaks.extend([wrap(a + PI), wrap(a - PI), wrap(a + theta / 2.0)]);
    }
    breaks.sort_by(f64::total_cmp);
    breaks.dedup();
    let mut candidates = breaks.clone();
    let n = breaks.len();
    let intervals = if boundary { n - 1 } else { n };
    for k in 0..intervals {
        let lo = breaks[k];
        let hi = if k + 1 < n {
            breaks[k + 1]
        } else {
            breaks[0] + theta
        };
        let mid = 0.5 * (lo + hi);
        // The active terms near `mid`, unwrapped: −Σ cᵢ cos(β − aᵢ) = −A cos(β − φ).
        let (mut zx, mut zy) = (0.0, 0.0);
        for &(a, c) in terms {
            let d = diff(wrap(mid), a);
            if d.abs() < PI {
                let a_near = mid - d;
                zx += c * a_near.cos();
                zy += c * a_near.sin();
            }
        }
        if zx == 0.0 && zy == 0.0 {
            continue;
        }
        let phi = zy.atan2(zx);
        let k2 = ((mid - phi) / TAU).round();
        for m in [-1.0, 0.0, 1.0] {
            let b = phi + (k2 + m) * TAU;
            if b > lo && b < hi {
                candidates.push(wrap(b));
            }
        }
    }
    candidates
        .into_iter()
        .map(|b| (g(b), b))
        .min_by(|x, y| x.0.total_cmp(&y.0))
        .unwrap_or((0.0, 0.0))
}

/// Centre of mass of the polygon with these corners in a tangent plane (Section 3.4 of
/// the paper): the shoelace sums `A = ½ Σ cross(cᵢ, cᵢ₊₁)` and
/// `C = Σ (cᵢ + cᵢ₊₁) cross(cᵢ, cᵢ₊₁) / (6A)` over every edge *including the closing edge*
/// from the last corner back to the first. Either orientation; any simple polygon, convex
/// or not. `None` for fewer than three corners, non-finite corners, or an area that
/// rounding cannot tell from zero.
pub fn polygon_centroid(corners: &[[f64; 2]]) -> Option<[f64; 2]> {
    let k = corners.len();
    if k < 3 || corners.iter().flatten().any(|c| !c.is_finite()) {
        return None;
    }
    // Relative to the corner mean: the sums then carry no cancellation from a far origin.
    let o = corners
        .iter()
        .fold([0.0, 0.0], |a, c| [a[0] + c[0], a[1] + c[1]])
        .map(|s| s / k as f64);
    let (mut twice_area, mut magnitude, mut cx, mut cy) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..k {
        let a = [corners[i][0] - o[0], corners[i][1] - o[1]];
        let b = corners[(i + 1) % k];
        let b = [b[0] - o[0], b[1] - o[1]];
        let cross = a[0] * b[1] - a[1] * b[0];
        twice_area += cross;
        magnitude += cross.abs();
        cx += (a[0] + b[0]) * cross;
        cy += (a[1] + b[1]) * cross;
    }
    if !(twice_area.abs() > 64.0 * f64::EPSILON * magnitude) {
        return None;
    }
    Some([
        o[0] + cx / (3.0 * twice_area),
        o[1] + cy / (3.0 * twice_area),
    ])
}

/// Barycentric coordinates, in a piece, of the three points of the degree-2 rule.
const RULE: [[f64; 3]; 3] = [
    [2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0],
    [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
    [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0],
];

/// Area-weighted centre of a region in a tangent plane: `∫ log(p) dA / ∫ dA` over the
/// region given as triangle `pieces`, each three corners in one face (all three with the
/// same [`SurfacePoint::face`]) and its true area.
///
/// Each piece is integrated with the degree-2 rule: `log` at the three interior points
/// with barycentric coordinates (2/3, 1/6, 1/6) and permutations in the piece, each with
/// weight area/3. This is exact wherever `log` is affine on the piece, as the exact
/// polyhedral log map is away from its cut locus. `log` maps a surface point to the
/// tangent plane, e.g. `|p| log_map.point(p)` ([`crate::LogMap`]) or
/// [`crate::log_from_field`] for a Voronoi cell's generator. Pieces of zero area are
/// skipped without calling `log`. The caller maps the returned vector back to the surface
/// with [`exp_map`].
///
/// Across the cut locus the exact log map jumps, and there the rule errs: by 7e-6 to 3e-5 of
/// the cell diameter on Voronoi-cell-sized regions of the icosphere fixture.
/// [`area_weighted_center_adaptive`] subdivides along the jumps, at several hundred times the
/// cost.
///
/// # Errors
/// [`Error::InvalidWeights`] for a negative or non-finite area or a zero total;
/// [`Error::MixedFaces`] for a piece whose corners name different faces;
/// [`Error::Unreachable`] where `log` returns `None` (the index is the piece's).
pub fn area_weighted_center(
    pieces: &[([SurfacePoint; 3], f64)],
    mut log: impl FnMut(&SurfacePoint) -> Option<[f64; 2]>,
) -> Result<[f64; 2], Error> {
    let (mut sum, mut total) = ([0.0; 2], 0.0);
    for (index, (corners, area)) in pieces.iter().enumerate() {
        let Some(face) = piece_face(index, corners, *area)? else {
            continue;
        };
        for r in RULE {
            let bary = std::array::from_fn(|j| {
                r[0] * corners[0].bary[j] + r[1] * corners[1].bary[j] + r[2] * corners[2].bary[j]
            });
            let l = log(&SurfacePoint { face, bary }).ok_or(Error::Unreachable { index })?;
            sum[0] += area / 3.0 * l[0];
            sum[1] += area / 3.0 * l[1];
        }
        total += area;
    }
    if !(total > 0.0) {
        return Err(Error::InvalidWeights {
            problem: WeightProblem::NoArea,
        });
    }
    Ok([sum[0] / total, sum[1] / total])
}

/// The face of piece `index` (`None` for a piece of zero area, which is skipped).
///
/// # Errors
/// [`Error::InvalidWeights`] for a negative or non-finite area, [`Error::MixedFaces`] for
/// corners in different faces.
fn piece_face(
    index: usize,
    corners: &[SurfacePoint; 3],
    area: f64,
) -> Result<Option<halfedge::FaceId>, Error> {
    if !(area.is_finite() && area >= 0.0) {
        return Err(Error::InvalidWeights {
            problem: WeightProblem::BadArea { piece: index, area },
        });
    }
    if area == 0.0 {
        return Ok(None);
    }
    let face = corners[0].face;
    if corners.iter().any(|c| c.face != face) {
        return Err(Error::MixedFaces { index });
    }
    Ok(Some(face))
}

/// Counters of one [`area_weighted_center_adaptive`] run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CenterStats {
    /// Calls of `log`: 6 per piece of positive area plus 9 per split, so
    /// `evaluations = 6 · pieces + 3 · (leaves − pieces)`.
    pub evaluations: usize,
    /// Sub-triangles whose degree-2 rule is summed: one per piece of positive area plus 3 per
    /// split.
    pub leaves: usize,
    /// Leaves at the depth limit where `log` still fails the affinity test (typically those
    /// crossed by a jump of the log map): 0 means every leaf passed a test.
    pub unresolved: usize,
}

/// [`area_weighted_center`] with adaptive subdivision, for a log map that is only
/// *piecewise* affine, such as the exact polyhedral log map with its jumps across the cut
/// locus: `∫ log(p) dA / ∫ dA` over the same triangle `pieces`.
///
/// `log` is evaluated at the corners and edge midpoints of each piece. A sub-triangle whose
/// midpoint values are all within `tolerance` (in `log`'s units, e.g. 1e-8 mean edge lengths)
/// of the means of their edges' corner values counts as affine and is a leaf. Otherwise it is
/// split into 4 by its edge midpoints (in the face's barycentric coordinates: each child has a
/// quarter of the area), which costs 9 new calls (corner and midpoint values are reused by the
/// children; nothing is shared across pieces). If the 9 new values are all within `tolerance`
/// of the quadratic interpolant of the 6 old ones, the 4 children are leaves (a smooth but
/// curved log map, as in the rescaled frame at a vertex); if not, each child is tested in turn,
/// down to `max_depth` levels (values above 24 act as 24), where a sub-triangle is a leaf
/// whatever its deviation and is counted in [`CenterStats::unresolved`]. Leaves are integrated
/// by the degree-2 edge-midpoint rule (`log` at the three edge midpoints, weights area/3; exact
/// for quadratic maps).
///
/// Guarantees:
/// - Where `log` is affine to within `tolerance` on every piece, no piece is split (6 calls
///   per piece) and the result equals [`area_weighted_center`]'s up to rounding and the
///   tolerance (both rules are exact for affine maps).
/// - A straight jump line through a sub-triangle separates its corners, so the affinity test
///   sees it unless the jump is below about 2 · `tolerance` at the corners (near the vertex
///   that a cut ray of a convex polyhedron leaves, where the jump vanishes); and a jump confined
///   to one corner's neighbourhood still shows among the 9 new values. So the error is
///   confined to leaves where `log` is affine or quadratic to about `tolerance` (an error of
///   that order per unit area) and to the unresolved leaves along the cuts, whose total area
///   halves with each extra level of `max_depth`. This is an argument, not a bound checked at
///   run time.
/// - Measured on the icosphere fixture (test
///   `icosphere_adaptive_area_weighted_center_agrees_with_a_converged_brute_force`, 6 cells
///   of about 110 pieces, diameter 7 mean edges): with `tolerance` 1e-8 mean edges and
///   `max_depth` 8, within 5e-8 cell diameters of a converged reference, where
///   [`area_weighted_center`] is 7e-6 to 3e-5 off.
///
/// Cost: `6 + 3 (leaves − 1)` calls per piece, at most `6 + 3 (4^max_depth − 1)`; a cut
/// crossing a piece costs about 2^`max_depth` times a few splits, and a cut-free piece 6 calls.
/// The measured run above took 1.1e5–5.4e5 calls per cell (the degree-2 rule: 3 per piece), so
/// this is a reference integrator rather than one for an optimizer's inner loop.
///
/// # Errors
/// As [`area_weighted_center`]; also [`Error::InvalidWeights`] for a negative or NaN
/// `tolerance`.
pub fn area_weighted_center_adaptive(
    pieces: &[([SurfacePoint; 3], f64)],
    mut log: impl FnMut(&SurfacePoint) -> Option<[f64; 2]>,
    tolerance: f64,
    max_depth: u32,
) -> Result<([f64; 2], CenterStats), Error> {
    if !(tolerance >= 0.0) {
        return Err(Error::InvalidWeights {
            problem: WeightProblem::BadTolerance { tolerance },
        });
    }
    let max_depth = max_depth.min(24);
    let mut stats = CenterStats::default();
    let (mut sum, mut total) = ([0.0; 2], 0.0);
    for (index, (corners, area)) in pieces.iter().enumerate() {
        let Some(face) = piece_face(index, corners, *area)? else {
            continue;
        };
        let mut eval = |bary: [f64; 3]| {
            stats.evaluations += 1;
            log(&SurfacePoint { face, bary }).ok_or(Error::Unreachable { index })
        };
        let b = corners.map(|c| c.bary);
        let mut f = [[0.0; 2]; 3];
        let mut m = [[0.0; 2]; 3];
        for k in 0..3 {
            f[k] = eval(b[k])?;
        }
        for k in 0..3 {
            m[k] = eval(midpoint(b[k], b[(k + 1) % 3]))?;
        }
        let mut piece = Subdivision {
            tolerance,
            max_depth,
            eval: &mut eval,
            sum: [0.0; 2],
            leaves: 0,
            unresolved: 0,
        };
        piece.integrate(&Node { b, f, m }, *area, 0)?;
        let (s, leaves, unresolved) = (piece.sum, piece.leaves, piece.unresolved);
        stats.leaves += leaves;
        stats.unresolved += unresolved;
        sum[0] += s[0];
        sum[1] += s[1];
        total += area;
    }
    if !(total > 0.0) {
        return Err(Error::InvalidWeights {
            problem: WeightProblem::NoArea,
        });
    }
    Ok(([sum[0] / total, sum[1] / total], stats))
}

fn midpoint(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|j| 0.5 * (a[j] + b[j]))
}

/// A sub-triangle of a piece: corner coordinates in the face, the log at the corners, and
/// the log at the midpoint of edge `(k, k + 1)` as `m[k]`.
struct Node {
    b: [[f64; 3]; 3],
    f: [[f64; 2]; 3],
    m: [[f64; 2]; 3],
}

/// The recursion of [`area_weighted_center_adaptive`] over one piece.
struct Subdivision<'e, E> {
    tolerance: f64,
    max_depth: u32,
    eval: &'e mut E,
    sum: [f64; 2],
    leaves: usize,
    unresolved: usize,
}

impl<E: FnMut([f64; 3]) -> Result<[f64; 2], Error>> Subdivision<'_, E> {
    fn integrate(&mut self, n: &Node, area: f64, depth: u32) -> Result<(), Error> {
        let deviation = (0..3)
            .map(|k| {
                let (a, b) = (n.f[k], n.f[(k + 1) % 3]);
                (n.m[k][0] - 0.5 * (a[0] + b[0])).hypot(n.m[k][1] - 0.5 * (a[1] + b[1]))
            })
            .fold(0.0, f64::max);
        if deviation <= self.tolerance || depth >= self.max_depth {
            self.leaves += 1;
            if deviation > self.tolerance {
                self.unresolved += 1;
            }
            let q = rule(n, area);
            self.sum = [self.sum[0] + q[0], self.sum[1] + q[1]];
            return Ok(());
        }
        // Edge midpoints mb[k] of edge (k, k+1); new points: the quarter points next to
        // each corner (qa[k] towards corner k+1, qb[k] towards corner k-1) and the
        // midpoints r[k] of the medial edge (mb[k], mb[k-1]) opposite corner k.
        let mb: [[f64; 3]; 3] = std::array::from_fn(|k| midpoint(n.b[k], n.b[(k + 1) % 3]));
        let mut qa = [[0.0; 2]; 3];
        let mut qb = [[0.0; 2]; 3];
        let mut r = [[0.0; 2]; 3];
        for k in 0..3 {
            let prev = (k + 2) % 3;
            qa[k] = (self.eval)(midpoint(n.b[k], mb[k]))?;
            qb[k] = (self.eval)(midpoint(n.b[k], mb[prev]))?;
            r[k] = (self.eval)(midpoint(mb[k], mb[prev]))?;
        }
        // Corner child k: (corner k, mb[k], mb[k-1]); centre child (mb[0], mb[1], mb[2]),
        // whose edge (mb[k], mb[k+1]) is the medial edge opposite corner k+1.
        let children: [Node; 4] = std::array::from_fn(|k| {
            if k < 3 {
                let prev = (k + 2) % 3;
                Node {
                    b: [n.b[k], mb[k], mb[prev]],
                    f: [n.f[k], n.m[k], n.m[prev]],
                    m: [qa[k], r[k], qb[k]],
                }
            } else {
                Node {
                    b: mb,
                    f: n.m,
                    m: [r[1], r[2], r[0]],
                }
            }
        });
        // The new samples against the quadratic interpolant of the six old ones (Lagrange
        // weights at the quarter points and at the medial-edge midpoints).
        let mut surprise: f64 = 0.0;
        for k in 0..3 {
            let (next, prev) = ((k + 1) % 3, (k + 2) % 3);
            let predicted = [
                (
                    qa[k],
                    [(n.f[k], 0.375), (n.f[next], -0.125), (n.m[k], 0.75)],
                ),
                (
                    qb[k],
                    [(n.f[k], 0.375), (n.f[prev], -0.125), (n.m[prev], 0.75)],
                ),
            ];
            for (got, terms) in predicted {
                surprise = surprise.max(miss(got, &terms));
            }
            let terms = [
                (n.f[next], -0.125),
                (n.f[prev], -0.125),
                (n.m[k], 0.5),
                (n.m[prev], 0.5),
                (n.m[next], 0.25),
            ];
            surprise = surprise.max(miss(r[k], &terms));
        }
        if surprise <= self.tolerance {
            self.leaves += 4;
            for c in &children {
                let q = rule(c, area / 4.0);
                self.sum = [self.sum[0] + q[0], self.sum[1] + q[1]];
            }
            return Ok(());
        }
        for c in &children {
            self.integrate(c, area / 4.0, depth + 1)?;
        }
        Ok(())
    }
}

/// `|got − Σ wᵢ vᵢ|`.
fn miss(got: [f64; 2], terms: &[([f64; 2], f64)]) -> f64 {
    let p = terms
        .iter()
        .fold([0.0; 2], |a, (v, w)| [a[0] + w * v[0], a[1] + w * v[1]]);
    (got[0] - p[0]).hypot(got[1] - p[1])
}

/// The degree-2 edge-midpoint rule on a sub-triangle of this area: `∫ log dA`.
fn rule(n: &Node, area: f64) -> [f64; 2] {
    std::array::from_fn(|k| area / 3.0 * (n.m[0][k] + n.m[1][k] + n.m[2][k]))
}
