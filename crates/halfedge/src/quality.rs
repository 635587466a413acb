//! Triangle-mesh quality metrics, as reported in Section 5.2 of "Intrinsic computation of
//! centroidal Voronoi tessellation (CVT) on meshes".
//!
//! * The quality of a triangle is `Q = 2√3·S / (p·h)` (Frey and Borouchaki), with `S` its
//!   area, `p` its **half**-perimeter and `h` the length of its longest edge: 1 for an
//!   equilateral triangle, 0 for a degenerate one.
//! * `θ_min` is the smallest angle of a triangle; the paper's `θ_avg` is the mean over the
//!   triangles of their smallest angle.
//! * A vertex is irregular when it is interior and its valence is not 6.
//!
//! Everything is computed in `f64` from the 3D positions, and no result is ever NaN:
//! degenerate triangles (zero area, repeated corners, non-finite coordinates) have quality 0
//! and smallest angle 0. Both metrics are scale invariant, so each triangle is rescaled by
//! its largest coordinate difference first, which keeps tiny and huge triangles away from
//! underflow and overflow.

use std::f64::consts::PI;

/// Quality statistics of a triangle mesh (see [`mesh_quality`]).
///
/// Angles are in degrees. With no triangles every field is zero.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Quality {
    /// Number of triangles measured.
    pub triangles: usize,
    /// Smallest [`triangle_quality`] over the triangles.
    pub q_min: f64,
    /// Mean [`triangle_quality`] over the triangles.
    pub q_avg: f64,
    /// Smallest angle of all triangles, in degrees.
    pub angle_min_deg: f64,
    /// Mean over the triangles of each triangle's smallest angle, in degrees (the paper's
    /// `θ_avg`).
    pub angle_avg_deg: f64,
    /// Percentage (0 to 100) of the triangles whose smallest angle is below 30°.
    pub pct_angle_below_30: f64,
    /// Number of interior vertices whose valence (number of distinct neighbours) is not 6.
    ///
    /// A vertex is interior when it lies on no boundary edge, a boundary edge being an
    /// undirected edge used by exactly one triangle. Vertices used by no triangle are ignored.
    pub irregular_vertices: usize,
}

/// The three edge vectors `b - a`, `c - b`, `a - c`, divided by their largest absolute
/// component; `None` when a coordinate difference is not finite or all corners coincide.
fn scaled_edges(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Option<[[f64; 3]; 3]> {
    let sub = |p: [f64; 3], q: [f64; 3]| [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
    let mut e = [sub(b, a), sub(c, b), sub(a, c)];
    let mut scale = 0.0f64;
    for x in e.iter().flatten() {
        if !x.is_finite() {
            return None; // NaN or infinite coordinates (or an overflowing difference)
        }
        scale = scale.max(x.abs());
    }
    if !(scale > 0.0) {
        return None;
    }
    for x in e.iter_mut().flatten() {
        *x /= scale;
    }
    Some(e)
}

fn dot(u: [f64; 3], v: [f64; 3]) -> f64 {
    u[0] * v[0] + u[1] * v[1] + u[2] * v[2]
}

fn cross(u: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

fn norm(u: [f64; 3]) -> f64 {
    dot(u, u).sqrt()
}

/// The quality `Q = 2√3·S / (p·h)` of the triangle `abc`: `S` its area, `p` its half-perimeter,
/// `h` its longest edge.
///
/// `Q` is 1 for an equilateral triangle and decreases to 0 as the triangle degenerates; it is
/// exactly 0 for zero-area triangles and for triangles with a non-finite coordinate, and is
/// clamped to `[0, 1]` against rounding. The area is half the norm of the cross product of the
/// two shortest edge vectors (after rescaling, see the module documentation), which stays
/// accurate for needles and caps where Heron's formula on rounded side lengths gives 0.
pub fn triangle_quality(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let Some(e) = scaled_edges(a, b, c) else {
        return 0.0;
    };
    let mut edges = e.map(|v| (norm(v), v));
    edges.sort_by(|x, y| y.0.total_cmp(&x.0)); // longest first
    let [(longest, _), (middle, u), (shortest, v)] = edges;
    // Any two edges of a triangle share a corner; the cross product of the two shortest
    // loses the least to cancellation.
    let area = 0.5 * norm(cross(u, v));
    if !(area > 0.0) {
        return 0.0;
    }
    let half_perimeter = 0.5 * (longest + middle + shortest);
    let q = 2.0 * 3f64.sqrt() * area / (half_perimeter * longest);
    if q.is_finite() {
        q.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// The smallest interior angle of the triangle `abc`, in radians (0 to π/3).
///
/// Each corner angle is `atan2(|u × v|, u · v)` of its two edge vectors, which stays accurate
/// for angles near 0 and π where `acos` does not. Degenerate triangles (collinear or repeated
/// corners) and triangles with a non-finite coordinate give 0.
pub fn min_angle(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let Some([ab, bc, ca]) = scaled_edges(a, b, c) else {
        return 0.0;
    };
    let neg = |u: [f64; 3]| [-u[0], -u[1], -u[2]];
    let angle = |u: [f64; 3], v: [f64; 3]| norm(cross(u, v)).atan2(dot(u, v));
    let at_a = angle(ab, neg(ca));
    let at_b = angle(bc, neg(ab));
    let at_c = angle(ca, neg(bc));
    let m = at_a.min(at_b).min(at_c);
    if m.is_finite() {
        m.clamp(0.0, PI / 3.0)
    } else {
        0.0
    }
}

/// Quality statistics of the triangle mesh `positions`, `triangles` (see [`Quality`] for the
/// definition of each field).
///
/// Triangles are measured with [`triangle_quality`] and [`min_angle`]. A triangle with a corner
/// index outside `positions` counts as degenerate (quality 0, smallest angle 0) and takes no
/// part in the valence and boundary computation; edges joining a vertex to itself (repeated
/// corners) are ignored there. Runs in `O(F log F)` for `F` triangles.
pub fn mesh_quality(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Quality {
    let n = triangles.len();
    if n == 0 {
        return Quality {
            triangles: 0,
            q_min: 0.0,
            q_avg: 0.0,
            angle_min_deg: 0.0,
            angle_avg_deg: 0.0,
            pct_angle_below_30: 0.0,
            irregular_vertices: 0,
        };
    }
    let mut q_min = f64::INFINITY;
    let mut q_sum = 0.0;
    let mut angle_min = f64::INFINITY;
    let mut angle_sum = 0.0;
    let mut below_30 = 0usize;
    for t in triangles {
        let corners = t.map(|v| positions.get(v as usize).copied());
        let (q, angle_deg) = match corners {
            [Some(a), Some(b), Some(c)] => {
                (triangle_quality(a, b, c), min_angle(a, b, c).to_degrees())
            }
            _ => (0.0, 0.0),
        };
        q_min = q_min.min(q);
        q_sum += q;
        angle_min = angle_min.min(angle_deg);
        angle_sum += angle_deg;
        if angle_deg < 30.0 {
            below_30 += 1;
        }
    }

    let irregular_vertices = interior_valences(positions.len(), triangles)
        .iter()
        .filter(|v| v.is_some_and(|k| k != 6))
        .count();

    let nf = n as f64;
    Quality {
        triangles: n,
        q_min,
        q_avg: q_sum / nf,
        angle_min_deg: angle_min,
        angle_avg_deg: angle_sum / nf,
        pct_angle_below_30: 100.0 * below_30 as f64 / nf,
        irregular_vertices,
    }
}

/// The valence (number of distinct neighbours) of every interior vertex of `triangles`:
/// `None` for vertices on the boundary (an edge used by exactly one triangle) and for
/// vertices no triangle uses. Triangles with a corner out of range are left out; edges
/// joining a vertex to itself (repeated corners) are ignored. `O(F log F)`.
pub fn interior_valences(n_vertices: usize, triangles: &[[u32; 3]]) -> Vec<Option<u32>> {
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(3 * triangles.len());
    let mut used = vec![false; n_vertices];
    for t in triangles {
        if t.iter().any(|&v| v as usize >= n_vertices) {
            continue;
        }
        for k in 0..3 {
            let (u, v) = (t[k], t[(k + 1) % 3]);
            used[u as usize] = true;
            if u != v {
                edges.push((u.min(v), u.max(v)));
            }
        }
    }
    // Each distinct undirected edge adds one distinct neighbour to both ends; the edges used
    // by exactly one triangle are the boundary.
    edges.sort_unstable();
    let mut valence = vec![0u32; n_vertices];
    let mut on_boundary = vec![false; n_vertices];
    for run in edges.chunk_by(|x, y| x == y) {
        let (u, v) = run[0];
        valence[u as usize] += 1;
        valence[v as usize] += 1;
        if run.len() == 1 {
            on_boundary[u as usize] = true;
            on_boundary[v as usize] = true;
        }
    }
    (0..n_vertices)
        .map(|v| (used[v] && !on_boundary[v]).then_some(valence[v]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn equilateral() -> [[f64; 3]; 3] {
        [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 3f64.sqrt() / 2.0, 0.0],
        ]
    }

    /// Six equilateral triangles around vertex 0 (or `k` isoceles ones for `k != 6`), as a fan
    /// of vertices `0, 1..=k` on the unit circle.
    fn fan(k: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let mut p = vec![[0.0, 0.0, 0.0]];
        for i in 0..k {
            let a = 2.0 * PI * f64::from(i) / f64::from(k);
            p.push([a.cos(), a.sin(), 0.0]);
        }
        let t = (0..k).map(|i| [0, i + 1, (i + 1) % k + 1]).collect();
        (p, t)
    }

    #[test]
    fn equilateral_triangle_has_quality_one() {
        let [a, b, c] = equilateral();
        assert!((triangle_quality(a, b, c) - 1.0).abs() <= 1e-15);
        // Scale, translation and corner order do not matter.
        let s = |p: [f64; 3]| p.map(|x| 1e-9 * x + 3.0e-9);
        assert!((triangle_quality(s(c), s(a), s(b)) - 1.0).abs() <= 1e-12);
        let big = |p: [f64; 3]| p.map(|x| 1e200 * x);
        assert!((triangle_quality(big(a), big(b), big(c)) - 1.0).abs() <= 1e-15);
        assert!((min_angle(a, b, c) - PI / 3.0).abs() <= 1e-15);
    }

    #[test]
    fn right_isoceles_triangle_quality_matches_closed_form() {
        // Legs 1, hypotenuse √2: S = 1/2, p = (2 + √2)/2, h = √2.
        let s2 = 2f64.sqrt();
        let want = 2.0 * 3f64.sqrt() * 0.5 / ((2.0 + s2) / 2.0 * s2);
        // = √3 (√2 − 1) ≈ 0.717439
        assert!((want - 3f64.sqrt() * (s2 - 1.0)).abs() < 1e-15);
        let q = triangle_quality([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert!((q - want).abs() <= 1e-15, "{q} vs {want}");
        let a = min_angle([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert!((a - PI / 4.0).abs() <= 1e-15);
    }

    #[test]
    fn degenerate_triangles_have_zero_quality_and_angle_and_no_nan() {
        let o = [0.0, 0.0, 0.0];
        let cases = [
            // collinear, distinct corners
            [o, [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
            [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [3.0, 3.0, 3.0]],
            // two or three coincident corners
            [o, o, [1.0, 0.0, 0.0]],
            [o, o, o],
            // non-finite coordinates
            [o, [1.0, 0.0, 0.0], [0.0, f64::NAN, 0.0]],
            [o, [1.0, 0.0, 0.0], [0.0, f64::INFINITY, 0.0]],
        ];
        for [a, b, c] in cases {
            let q = triangle_quality(a, b, c);
            let m = min_angle(a, b, c);
            assert_eq!(q, 0.0, "{a:?} {b:?} {c:?}");
            assert_eq!(m, 0.0, "{a:?} {b:?} {c:?}");
        }
        // A needle is poor but not NaN.
        let q = triangle_quality(o, [1.0, 0.0, 0.0], [0.5, 1e-12, 0.0]);
        assert!(q > 0.0 && q < 1e-11, "{q}");
        let m = mesh_quality(&[o, [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]], &[[0, 1, 2]]);
        assert_eq!((m.q_min, m.q_avg, m.angle_min_deg), (0.0, 0.0, 0.0));
        assert_eq!(m.pct_angle_below_30, 100.0);
    }

    #[test]
    fn min_angle_of_30_60_90_triangle_is_30_degrees() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [3f64.sqrt(), 0.0, 0.0], [0.0, 1.0, 0.0]);
        for (x, y, z) in [(a, b, c), (b, c, a), (c, a, b), (a, c, b)] {
            let m = min_angle(x, y, z);
            assert!((m - PI / 6.0).abs() <= 1e-15, "{m}");
        }
        // And in 3D, rotated out of the plane.
        let r = |p: [f64; 3]| [p[0], 0.6 * p[1], 0.8 * p[1]];
        assert!((min_angle(r(a), r(b), r(c)) - PI / 6.0).abs() <= 1e-15);
    }

    #[test]
    fn min_angle_is_accurate_for_tiny_angles() {
        // acos would lose about half the digits here.
        let eps = 1e-10;
        let m = min_angle([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, eps, 0.0]);
        assert!((m - eps.atan()).abs() <= 1e-24, "{m}");
    }

    #[test]
    fn regular_hexagon_fan_has_no_irregular_vertex_and_ignores_boundary() {
        let (p, t) = fan(6);
        let q = mesh_quality(&p, &t);
        assert_eq!(q.triangles, 6);
        // The centre has valence 6; the rim vertices have valence 3 but are on the boundary.
        assert_eq!(q.irregular_vertices, 0);
        assert!((q.q_min - 1.0).abs() < 1e-15 && (q.q_avg - 1.0).abs() < 1e-15);
        assert!((q.angle_min_deg - 60.0).abs() < 1e-12);
        assert!((q.angle_avg_deg - 60.0).abs() < 1e-12);
        assert_eq!(q.pct_angle_below_30, 0.0);
    }

    #[test]
    fn five_fan_centre_is_the_one_irregular_vertex() {
        let (p, t) = fan(5);
        assert_eq!(mesh_quality(&p, &t).irregular_vertices, 1);
        let (p, t) = fan(7);
        assert_eq!(mesh_quality(&p, &t).irregular_vertices, 1);
        // Closing the 5-fan into a pentagonal bipyramid: every vertex is interior; the two
        // apexes have valence 5 and the rim vertices valence 4.
        let (mut p, mut t) = fan(5);
        p.push([0.0, 0.0, -1.0]);
        p[0][2] = 1.0;
        t.extend((0..5).map(|i| [6, (i + 1) % 5 + 1, i + 1]));
        assert_eq!(mesh_quality(&p, &t).irregular_vertices, 7);
    }

    #[test]
    fn vertices_used_by_no_triangle_are_ignored() {
        let (mut p, t) = fan(5);
        p.push([9.0, 9.0, 9.0]); // used by no triangle
        assert_eq!(mesh_quality(&p, &t).irregular_vertices, 1);
    }

    #[test]
    fn pct_angle_below_30_counts_triangles_on_a_mixed_set() {
        let o = [0.0, 0.0, 0.0];
        let p = vec![
            o,
            [1.0, 0.0, 0.0],
            [0.5, 3f64.sqrt() / 2.0, 0.0], // 0 1 2: equilateral, 60°
            [0.0, 1.0, 0.0],               // 0 1 3: right isoceles, 45°
            [1.0, 0.2, 0.0],               // 0 1 4: about 11.3°
            [2.0, 0.0, 0.0],               // 0 1 5: collinear, 0°
        ];
        let t = [[0, 1, 2], [0, 1, 3], [0, 1, 4], [0, 1, 5]];
        let q = mesh_quality(&p, &t);
        assert_eq!(q.triangles, 4);
        assert_eq!(q.pct_angle_below_30, 50.0);
        assert_eq!(q.angle_min_deg, 0.0);
        assert_eq!(q.q_min, 0.0);
        let small = 0.2f64.atan().to_degrees();
        let want = (60.0 + 45.0 + small + 0.0) / 4.0;
        assert!(
            (q.angle_avg_deg - want).abs() < 1e-12,
            "{}",
            q.angle_avg_deg
        );
        let qs: f64 = t
            .iter()
            .map(|t| triangle_quality(p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]))
            .sum();
        assert!((q.q_avg - qs / 4.0).abs() < 1e-15);
    }

    #[test]
    fn empty_mesh_gives_all_zeros() {
        let q = mesh_quality(&[[0.0; 3]; 3], &[]);
        assert_eq!(
            q,
            Quality {
                triangles: 0,
                q_min: 0.0,
                q_avg: 0.0,
                angle_min_deg: 0.0,
                angle_avg_deg: 0.0,
                pct_angle_below_30: 0.0,
                irregular_vertices: 0,
            }
        );
    }

    #[test]
    fn out_of_range_indices_count_as_degenerate_without_panicking() {
        let [a, b, c] = equilateral();
        let q = mesh_quality(&[a, b, c], &[[0, 1, 2], [0, 1, 7]]);
        assert_eq!(q.triangles, 2);
        assert_eq!(q.q_min, 0.0);
        assert!((q.q_avg - 0.5).abs() < 1e-15);
        assert_eq!(q.pct_angle_below_30, 50.0);
        assert_eq!(q.irregular_vertices, 0);
    }

    #[test]
    fn nan_coordinates_never_produce_nan_statistics() {
        let (mut p, t) = fan(6);
        p[0][1] = f64::NAN;
        let q = mesh_quality(&p, &t);
        for x in [
            q.q_min,
            q.q_avg,
            q.angle_min_deg,
            q.angle_avg_deg,
            q.pct_angle_below_30,
        ] {
            assert!(!x.is_nan());
        }
        assert_eq!(q.q_avg, 0.0);
        assert_eq!(q.pct_angle_below_30, 100.0);
    }
}
