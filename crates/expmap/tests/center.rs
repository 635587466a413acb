//! Centres of mass in the tangent plane: the Karcher mean ([`expmap::karcher_mean`]) of
//! symmetric point sets and its iteration counts on cell-sized sets, the polygon centroid
//! ([`expmap::polygon_centroid`]) against an independent fan computation, and the
//! area-weighted centre ([`expmap::area_weighted_center`] and its adaptive variant
//! [`expmap::area_weighted_center_adaptive`]) against the Euclidean centroid, a brute-force
//! integration and a converged reference.

mod common;

use common::*;
use expmap::{
    Error, KarcherOptions, LogMap, area_weighted_center, area_weighted_center_adaptive, exp_map,
    karcher_mean, polygon_centroid,
};
use glam::{DVec2, DVec3};
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint};
use ich::GeodesicSolver;
use std::f64::consts::TAU;
use std::time::Instant;
use test_support::{SplitMix64, fixture, fixture_soup};

/// Histogram of iteration counts as "n×count" pairs.
fn histogram(counts: &[usize]) -> String {
    let max = counts.iter().copied().max().unwrap_or(0);
    (0..=max)
        .filter_map(|n| {
            let c = counts.iter().filter(|&&k| k == n).count();
            (c > 0).then(|| format!("{n} moves: {c}"))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

// ---------------------------------------------------------------------------------------
// Karcher mean.
// ---------------------------------------------------------------------------------------

#[test]
fn flat_grid_karcher_mean_of_points_symmetric_about_c_is_c_from_a_start_at_one_of_the_points() {
    for name in ["flat_grid.obj", "flat_grid_jittered.obj"] {
        let (soup, mesh, geom) = fixture_soup(name);
        let pos = soup.positions();
        let edge = geom.mean_edge_length();
        let mut rng = SplitMix64::new(3);
        let (mut worst, mut moves) = (0.0f64, Vec::new());
        for _ in 0..100 {
            let c = DVec3::new(rng.range(0.25, 0.75), rng.range(0.25, 0.75), 0.0);
            let mut points = Vec::new();
            let mut weights = Vec::new();
            for _ in 0..3 {
                let u = rng.vector(0.5 * edge, 3.0 * edge);
                let u = DVec3::new(u[0], u[1], 0.0);
                let w = rng.range(0.5, 1.5);
                points.push(locate_flat(&mesh, &pos, c + u));
                points.push(locate_flat(&mesh, &pos, c - u));
                weights.extend([w, w]);
            }
            let start = points[0];
            let k = karcher_mean(
                &mesh,
                &geom,
                &points,
                &weights,
                &start,
                &KarcherOptions::default(),
            )
            .unwrap();
            let err = (k.point.position(&mesh, &pos) - c).length() / edge;
            worst = worst.max(err);
            assert!(
                k.converged && err <= 1e-9,
                "{name}: mean {k:?} is {err:.2e} edge from {c}"
            );
            assert!(k.residual < 1e-10 * edge);
            moves.push(k.iterations);
        }
        eprintln!(
            "{name}: worst distance to c {worst:.2e} edge; {}",
            histogram(&moves)
        );
        assert!(moves.iter().all(|&m| m <= 2));
    }
}

/// Whether `p = exp_c(v)` is well clear of the cut locus of `c` and of the points near
/// `c` the iteration passes: `log_c(p)` must be `v` (the trace is shortest), and `v` must
/// keep away from the ray behind every vertex `u` nearer than `p` (the cut locus of a
/// convex polyhedron leaves every vertex along that ray, and the ray turns by
/// `δx / |u − c|` when the centre moves by `δx`): margin 0.03 + 0.02 |v| / |u| edges.
fn clear_of_the_cut_locus(log: &LogMap<'_>, p: &SurfacePoint, v: [f64; 2], edge: f64) -> bool {
    if log.point(p).is_none_or(|l| dist(l, v) > 1e-12 * edge) {
        return false;
    }
    log.vertices().all(|(_, lu)| {
        let r = len(lu);
        if r == 0.0 || r >= len(v) {
            return true;
        }
        let u = [lu[0] / r, lu[1] / r];
        let along = v[0] * u[0] + v[1] * u[1];
        let perp = (u[0] * v[1] - u[1] * v[0]).abs();
        along <= r || perp >= (0.03 + 0.02 * len(v) / r) * edge
    })
}

#[test]
fn icosphere_karcher_mean_of_points_on_a_small_circle_is_its_centre_from_a_start_on_the_circle() {
    let (soup, mesh, geom) = fixture_soup("icosphere.obj");
    let pos = soup.positions();
    let edge = geom.mean_edge_length();
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let mut rng = SplitMix64::new(17);
    let (mut worst, mut moves, mut skipped) = (0.0f64, Vec::new(), 0);
    while moves.len() < 300 {
        // Six points at distance r around c, at equal angles: exp_c of v_i with Σ v_i = 0.
        // c is a critical point of the (polyhedral) Karcher energy when every log_c(p_i)
        // is v_i again, i.e. no trace crossed the cut locus. It is the one the iteration
        // finds when moreover no p_i lies near the cut locus of c: otherwise the energy, a
        // minimum of two smooth branches there, has a second local minimum near c (seen:
        // 6e-3 edge away, with the other geodesic to one p_i), so such circles are
        // skipped.
        // Face and edge centres only: at a vertex (a cone point, angle sum below 2π) the
        // rescaled frame makes Σ log_c(p_i) vanish, but c is then not the minimiser of
        // Σ w d²: moving off the apex shortens the paths to all six points at once.
        let c = rng.any_point(&mesh, moves.len() % 2);
        let r = rng.range(1.0, 3.0) * edge;
        let theta = rng.range(0.0, TAU);
        let vs: Vec<[f64; 2]> = (0..6)
            .map(|i| {
                let a = theta + TAU * i as f64 / 6.0;
                [r * a.cos(), r * a.sin()]
            })
            .collect();
        let points: Vec<SurfacePoint> = vs
            .iter()
            .map(|v| exp_map(&mesh, &geom, &c, *v).end)
            .collect();
        let log = LogMap::with_solver(&mut solver, &geom, &c, r + edge).unwrap();
        if !points
            .iter()
            .zip(&vs)
            .all(|(p, v)| clear_of_the_cut_locus(&log, p, *v, edge))
        {
            skipped += 1;
            continue;
        }
        let w: Vec<f64> = (0..3).map(|_| rng.range(0.5, 1.5)).collect();
        let weights = [w[0], w[1], w[2], w[0], w[1], w[2]];
        let k = karcher_mean(
            &mesh,
            &geom,
            &points,
            &weights,
            &points[0],
            &KarcherOptions::default(),
        )
        .unwrap();
        let err = (k.point.position(&mesh, &pos) - c.position(&mesh, &pos)).length() / edge;
        worst = worst.max(err);
        assert!(
            k.converged && err <= 1e-9,
            "mean {k:?} is {err:.2e} edge from {c:?} (r {r})"
        );
        moves.push(k.iterations);
    }
    eprintln!(
        "icosphere circles (r 1-3 edges, start on the circle): worst distance to the centre {worst:.2e} edge; {}; {skipped} circles skipped (a point near the cut locus)",
        histogram(&moves)
    );
}

#[test]
fn cell_sized_point_sets_converge_in_few_karcher_moves_at_most_five_on_a_convex_mesh() {
    let mut meshes = curved_meshes();
    let (s, m, g) = fixture_soup("torus.obj");
    meshes.push(("torus.obj".into(), s, m, g));
    let mut failures = Vec::new();
    for (name, _, mesh, geom) in meshes {
        let edge = geom.mean_edge_length();
        let mut rng = SplitMix64::new(41);
        // (start at the centre, start at a point) × (tolerance 1e-10, 1e-6 edge).
        let mut moves: [[Vec<usize>; 2]; 2] = Default::default();
        let mut propagations = [0usize; 2];
        let mut residual: f64 = 0.0;
        let n = 200;
        for i in 0..n {
            // Six points about 3 mean edges around c, as a Voronoi cell's sample.
            let c = rng.any_point(&mesh, i);
            let points: Vec<SurfacePoint> = (0..6)
                .map(|j| {
                    let a = TAU * j as f64 / 6.0 + rng.range(-0.3, 0.3);
                    let r = rng.range(2.5, 3.5) * edge;
                    exp_map(&mesh, &geom, &c, [r * a.cos(), r * a.sin()]).end
                })
                .collect();
            let weights: Vec<f64> = (0..6).map(|_| rng.range(0.5, 1.5)).collect();
            for (s, start) in [c, points[0]].iter().enumerate() {
                for (t, tolerance) in [1e-10, 1e-6].into_iter().enumerate() {
                    let options = KarcherOptions {
                        tolerance,
                        ..KarcherOptions::default()
                    };
                    let k = karcher_mean(&mesh, &geom, &points, &weights, start, &options).unwrap();
                    assert!(k.converged, "{name} case {i} start {s}: {k:?}");
                    if t == 0 {
                        residual = residual.max(k.residual / edge);
                        propagations[s] += k.propagations;
                    }
                    moves[s][t].push(k.iterations);
                }
            }
        }
        eprintln!(
            "{name}: Karcher moves (|v| < tolerance × mean edge), {n} sets of 6 points at 2.5-3.5 edges:"
        );
        for (s, what) in ["start at the centre", "start at a point"]
            .iter()
            .enumerate()
        {
            eprintln!(
                "  {what}: tolerance 1e-10: {} ({:.2} propagations per mean); tolerance 1e-6: {}",
                histogram(&moves[s][0]),
                propagations[s] as f64 / n as f64,
                histogram(&moves[s][1])
            );
        }
        eprintln!("  worst final residual {residual:.1e} edge");
        // On a convex mesh every shortest path is straight, Algorithm 2 is Newton's method
        // on a piecewise quadratic energy, and the moves are few. Where paths bend at
        // saddles the energy is not piecewise quadratic (|x − s| terms) and the bend
        // vertices change along the way: Newton then needs a few more moves in a tail.
        let convex = name == "icosphere.obj";
        for (s, m) in moves.iter().enumerate() {
            let over = m[0].iter().filter(|&&k| k > 5).count();
            let max = m[0].iter().copied().max().unwrap_or(0);
            let allowed = if convex { 0 } else { n / 10 };
            if over > allowed || max > 12 {
                failures.push(format!(
                    "{name} start {s}: {over} of {n} above 5 moves, max {max}"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

#[test]
fn karcher_mean_rejects_bad_input_and_reports_non_convergence() {
    let (mesh, geom) = fixture("icosphere.obj");
    let p = SurfacePoint::face_centroid(FaceId(3));
    let q = SurfacePoint::face_centroid(FaceId(40));
    let o = KarcherOptions::default();
    assert_eq!(
        karcher_mean(&mesh, &geom, &[], &[], &p, &o),
        Err(Error::NoPoints)
    );
    assert!(matches!(
        karcher_mean(&mesh, &geom, &[p, q], &[1.0], &p, &o),
        Err(Error::InvalidWeights { .. })
    ));
    assert!(matches!(
        karcher_mean(&mesh, &geom, &[p, q], &[1.0, -1.0], &p, &o),
        Err(Error::InvalidWeights { .. })
    ));
    assert!(matches!(
        karcher_mean(&mesh, &geom, &[p, q], &[0.0, 0.0], &p, &o),
        Err(Error::InvalidWeights { .. })
    ));
    let bad = SurfacePoint {
        face: FaceId(0),
        bary: [0.5, 0.7, 0.1],
    };
    assert!(matches!(
        karcher_mean(&mesh, &geom, &[p, bad], &[1.0, 1.0], &p, &o),
        Err(Error::InvalidPoint { index: 1, .. })
    ));
    assert!(matches!(
        karcher_mean(&mesh, &geom, &[p, q], &[1.0, 1.0], &bad, &o),
        Err(Error::Geodesic(_))
    ));
    // No moves allowed: not converged, the start returned with its residual.
    let zero = KarcherOptions {
        max_iterations: 0,
        ..o
    };
    let k = karcher_mean(&mesh, &geom, &[p, q], &[1.0, 1.0], &p, &zero).unwrap();
    assert!(!k.converged && k.iterations == 0 && k.point == p && k.residual > 0.0);
    // A point alone is its own mean, without a move.
    let k = karcher_mean(&mesh, &geom, &[q], &[2.0], &q, &o).unwrap();
    assert!(k.converged && k.iterations == 0 && k.point == q && k.residual == 0.0);
}

// ---------------------------------------------------------------------------------------
// Polygon centroid.
// ---------------------------------------------------------------------------------------

/// Centroid by an independent route: triangles fanned from corner 1, signed areas.
fn fan_centroid(corners: &[DVec2]) -> DVec2 {
    let o = corners[1];
    let (mut area, mut moment) = (0.0, DVec2::ZERO);
    for i in 0..corners.len() {
        let (a, b) = (corners[i], corners[(i + 1) % corners.len()]);
        let t = 0.5 * (a - o).perp_dot(b - o);
        area += t;
        moment += t * (o + a + b) / 3.0;
    }
    moment / area
}

/// A random convex polygon (points of an ellipse) or star-shaped, generally non-convex
/// polygon (random radii), counter-clockwise around `centre`, which it contains: 4 to 12
/// corners at stratified random angles (gaps below π).
fn random_polygon(rng: &mut SplitMix64, centre: DVec2, size: f64, convex: bool) -> Vec<DVec2> {
    let n = 4 + rng.index(9);
    let (ax, ay, rot) = (
        rng.range(0.5, 1.0),
        rng.range(0.3, 1.0),
        rng.range(0.0, TAU),
    );
    (0..n)
        .map(|k| {
            let a = (k as f64 + rng.range(0.25, 0.75)) * TAU / n as f64;
            let r = if convex { 1.0 } else { rng.range(0.3, 1.0) };
            centre
                + size * r * DVec2::from_angle(rot).rotate(DVec2::new(ax * a.cos(), ay * a.sin()))
        })
        .collect()
}

fn diameter(corners: &[DVec2]) -> f64 {
    let mut d: f64 = 0.0;
    for a in corners {
        for b in corners {
            d = d.max((*a - *b).length());
        }
    }
    d
}

#[test]
fn polygon_centroid_equals_an_independent_fan_centroid_for_convex_and_non_convex_polygons() {
    let mut rng = SplitMix64::new(23);
    let mut worst: f64 = 0.0;
    let mut non_convex = 0;
    // Plain tangent-plane polygons, near and far from the origin, either orientation.
    for i in 0..2000 {
        let centre = DVec2::new(rng.range(-50.0, 50.0), rng.range(-50.0, 50.0));
        let size = 10f64.powf(rng.range(-1.0, 1.0));
        let mut corners = random_polygon(&mut rng, centre, size, i % 2 == 0);
        if i % 3 == 0 {
            corners.reverse();
        }
        let is_convex = (0..corners.len()).all(|k| {
            let n = corners.len();
            let (a, b, c) = (corners[k], corners[(k + 1) % n], corners[(k + 2) % n]);
            (b - a).perp_dot(c - b) * if i % 3 == 0 { -1.0 } else { 1.0 } >= 0.0
        });
        non_convex += usize::from(!is_convex);
        let want = fan_centroid(&corners);
        let arr: Vec<[f64; 2]> = corners.iter().map(|c| c.to_array()).collect();
        let got = DVec2::from(polygon_centroid(&arr).unwrap());
        let err = (got - want).length() / diameter(&corners);
        worst = worst.max(err);
        assert!(err <= 1e-12, "polygon {i}: {got} vs {want} ({err:.2e})");
    }
    assert!(non_convex > 500);
    // On the flat grid: corners mapped by the log map of a centre point; the centroid is the
    // Euclidean centroid, expressed in the centre's tangent frame.
    let mut worst_grid: f64 = 0.0;
    for name in ["flat_grid.obj", "flat_grid_jittered.obj"] {
        let (soup, mesh, geom) = fixture_soup(name);
        let pos = soup.positions();
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        for i in 0..100 {
            let x = rng.any_point(&mesh, i);
            let log = LogMap::with_solver(&mut solver, &geom, &x, f64::INFINITY).unwrap();
            let corners = random_polygon(&mut rng, DVec2::splat(0.5), 0.45, i % 2 == 0);
            let logs: Vec<[f64; 2]> = corners
                .iter()
                .map(|c| log.point(&locate_flat(&mesh, &pos, c.extend(0.0))).unwrap())
                .collect();
            let got = DVec2::from(polygon_centroid(&logs).unwrap());
            let c3 = fan_centroid(&corners).extend(0.0) - x.position(&mesh, &pos);
            let want = DVec2::from(flat_frame_from_3d(&mesh, &geom, &pos, &x, c3));
            let err = (got - want).length() / diameter(&corners);
            worst_grid = worst_grid.max(err);
            assert!(err <= 1e-12, "{name} polygon {i}: {got} vs {want}");
        }
    }
    eprintln!(
        "polygon centroid: worst error {worst:.2e} ({non_convex} of 2000 non-convex), on the flat grids through the log map {worst_grid:.2e} (relative to the diameter)"
    );
}

#[test]
fn polygon_centroid_closes_the_polygon_from_the_last_corner_back_to_the_first() {
    // The unit square [5,6]×[3,4] and a triangle away from the origin. Sums that stop at
    // the last corner (i < k-1, no wrap) give area 3.5 and a centroid far outside the
    // square; with the closing edge, area 1 and centre (5.5, 3.5).
    let square = [[5.0, 3.0], [6.0, 3.0], [6.0, 4.0], [5.0, 4.0]];
    let open = |c: &[[f64; 2]]| {
        let (mut a, mut x, mut y) = (0.0, 0.0, 0.0);
        for i in 0..c.len() - 1 {
            let cr = c[i][0] * c[i + 1][1] - c[i + 1][0] * c[i][1];
            a += cr;
            x += (c[i][0] + c[i + 1][0]) * cr;
            y += (c[i][1] + c[i + 1][1]) * cr;
        }
        [x / (3.0 * a), y / (3.0 * a)]
    };
    let wrong = open(&square);
    assert!(
        dist(wrong, [5.5, 3.5]) > 0.1,
        "the open sums happen to agree: {wrong:?}"
    );
    let got = polygon_centroid(&square).unwrap();
    assert!(dist(got, [5.5, 3.5]) < 1e-14, "{got:?}");
    let triangle = [[10.0, -2.0], [13.0, -2.0], [10.0, 4.0]];
    let wrong = open(&triangle);
    let got = polygon_centroid(&triangle).unwrap();
    assert!(
        dist(got, [11.0, 0.0]) < 1e-14 && dist(wrong, [11.0, 0.0]) > 0.1,
        "{got:?}"
    );
    // Rotating the corner order (which corner closes the loop) changes nothing.
    for s in 0..4 {
        let mut c = square.to_vec();
        c.rotate_left(s);
        assert!(dist(polygon_centroid(&c).unwrap(), [5.5, 3.5]) < 1e-14);
    }
    // Degenerate inputs.
    assert_eq!(polygon_centroid(&[[0.0, 0.0], [1.0, 1.0]]), None);
    assert_eq!(
        polygon_centroid(&[[0.0, 0.0], [1.0, 1.0], [3.0, 3.0]]),
        None
    );
    assert_eq!(
        polygon_centroid(&[[0.0, 0.0], [f64::NAN, 1.0], [3.0, 0.0]]),
        None
    );
    // A tiny polygon far from the origin keeps its precision (relative threshold).
    let tiny: Vec<[f64; 2]> = square
        .iter()
        .map(|c| [1e3 + 1e-6 * c[0], 1e-6 * c[1]])
        .collect();
    let got = polygon_centroid(&tiny).unwrap();
    assert!(dist(got, [1e3 + 5.5e-6, 3.5e-6]) < 1e-15, "{got:?}");
}

// ---------------------------------------------------------------------------------------
// Area-weighted centre.
// ---------------------------------------------------------------------------------------

/// The part of triangle `t` inside triangle `clip` (both counter-clockwise), as a convex
/// polygon (Sutherland–Hodgman).
fn clip_triangle(t: [DVec2; 3], clip: [DVec2; 3]) -> Vec<DVec2> {
    let mut poly = t.to_vec();
    for k in 0..3 {
        let (a, b) = (clip[k], clip[(k + 1) % 3]);
        let side = |p: DVec2| (b - a).perp_dot(p - a);
        let mut out = Vec::new();
        for i in 0..poly.len() {
            let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
            let (sp, sq) = (side(p), side(q));
            if sp >= 0.0 {
                out.push(p);
            }
            if (sp >= 0.0) != (sq >= 0.0) {
                out.push(p + (q - p) * (sp / (sp - sq)));
            }
        }
        poly = out;
        if poly.is_empty() {
            break;
        }
    }
    poly
}

/// Barycentric coordinates of `p` in the planar triangle `c`, clamped and normalised.
fn bary_2d(c: [DVec2; 3], p: DVec2) -> [f64; 3] {
    let area = (c[1] - c[0]).perp_dot(c[2] - c[0]);
    let w = [
        (c[1] - p).perp_dot(c[2] - p) / area,
        (c[2] - p).perp_dot(c[0] - p) / area,
        (c[0] - p).perp_dot(c[1] - p) / area,
    ]
    .map(|x| x.max(0.0));
    let s = w[0] + w[1] + w[2];
    w.map(|x| x / s)
}

type Piece = ([SurfacePoint; 3], f64);

/// Pieces of a flat mesh covering the planar triangles `tris` (clipped to every face, fan
/// triangulated), with their Euclidean areas.
fn flat_pieces(mesh: &Mesh, pos: &[DVec3], tris: &[[DVec2; 3]]) -> Vec<Piece> {
    let mut pieces = Vec::new();
    for t in tris {
        for f in mesh.faces() {
            let c = mesh.face_vertices(f).map(|v| pos[v.idx()].truncate());
            let poly = clip_triangle(*t, c);
            for i in 1..poly.len().saturating_sub(1) {
                let tri = [poly[0], poly[i], poly[i + 1]];
                let area = 0.5 * (tri[1] - tri[0]).perp_dot(tri[2] - tri[0]);
                if area > 0.0 {
                    let corners = tri.map(|p| SurfacePoint {
                        face: f,
                        bary: bary_2d(c, p),
                    });
                    pieces.push((corners, area));
                }
            }
        }
    }
    pieces
}

#[test]
fn flat_grid_area_weighted_center_is_the_euclidean_centroid_of_a_triangulated_polygon() {
    let mut worst: f64 = 0.0;
    for name in ["flat_grid.obj", "flat_grid_jittered.obj"] {
        let (soup, mesh, geom) = fixture_soup(name);
        let pos = soup.positions();
        let mut rng = SplitMix64::new(31);
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        for i in 0..6 {
            // A convex or star-shaped region, triangulated by a fan from its centre.
            let centre = DVec2::new(rng.range(0.4, 0.6), rng.range(0.4, 0.6));
            let corners = random_polygon(&mut rng, centre, 0.35, i % 2 == 0);
            let tris: Vec<[DVec2; 3]> = (0..corners.len())
                .map(|k| [centre, corners[k], corners[(k + 1) % corners.len()]])
                .filter(|t| (t[1] - t[0]).perp_dot(t[2] - t[0]) > 0.0)
                .collect();
            let pieces = flat_pieces(&mesh, &pos, &tris);
            let x = rng.any_point(&mesh, i);
            let log = LogMap::with_solver(&mut solver, &geom, &x, f64::INFINITY).unwrap();
            let got = DVec2::from(area_weighted_center(&pieces, |p| log.point(p)).unwrap());
            let c3 = fan_centroid(&corners).extend(0.0) - x.position(&mesh, &pos);
            let want = DVec2::from(flat_frame_from_3d(&mesh, &geom, &pos, &x, c3));
            let err = (got - want).length() / diameter(&corners);
            worst = worst.max(err);
            assert!(
                err <= 1e-12,
                "{name} region {i} ({} pieces): {got} vs {want} ({err:.2e})",
                pieces.len()
            );
            // The log map is affine on the flat grid: the adaptive rule never splits.
            let edge = geom.mean_edge_length();
            let (got, stats) =
                area_weighted_center_adaptive(&pieces, |p| log.point(p), 1e-8 * edge, 8).unwrap();
            let err = (DVec2::from(got) - want).length() / diameter(&corners);
            worst = worst.max(err);
            assert!(
                err <= 1e-12 && stats.evaluations == 6 * pieces.len() && stats.unresolved == 0,
                "{name} region {i}, adaptive: {got:?} vs {want} ({err:.2e}), {stats:?}"
            );
        }
    }
    eprintln!("flat area-weighted centre: worst error {worst:.2e} of the region's diameter");
}

#[test]
fn area_weighted_center_checks_its_pieces() {
    let p = |f: u32, b: [f64; 3]| SurfacePoint {
        face: FaceId(f),
        bary: b,
    };
    let tri = [
        p(0, [1.0, 0.0, 0.0]),
        p(0, [0.0, 1.0, 0.0]),
        p(0, [0.0, 0.0, 1.0]),
    ];
    let id = |q: &SurfacePoint| Some([q.bary[1], q.bary[2]]);
    // One whole face mapped affinely: the centre is the image of the centroid.
    let c = area_weighted_center(&[(tri, 2.0)], id).unwrap();
    assert!(dist(c, [1.0 / 3.0, 1.0 / 3.0]) < 1e-15);
    let mixed = [tri[0], tri[1], p(1, [0.0, 0.0, 1.0])];
    assert_eq!(
        area_weighted_center(&[(tri, 1.0), (mixed, 1.0)], id),
        Err(Error::MixedFaces { index: 1 })
    );
    assert!(matches!(
        area_weighted_center(&[(tri, -1.0)], id),
        Err(Error::InvalidWeights { .. })
    ));
    assert!(matches!(
        area_weighted_center(&[(tri, 0.0)], id),
        Err(Error::InvalidWeights { .. })
    ));
    assert_eq!(
        area_weighted_center(&[(tri, 1.0), (tri, 1.0)], |q| (q.bary[0] < 0.6)
            .then_some([0.0; 2])),
        Err(Error::Unreachable { index: 0 })
    );
    // Zero-area pieces are skipped without evaluating the log map.
    let c = area_weighted_center(&[(mixed, 0.0), (tri, 1.0)], id).unwrap();
    assert!(dist(c, [1.0 / 3.0, 1.0 / 3.0]) < 1e-15);

    // The adaptive variant: the same checks, and its tolerance.
    let (c, stats) = area_weighted_center_adaptive(&[(tri, 2.0)], id, 0.0, 8).unwrap();
    assert!(dist(c, [1.0 / 3.0, 1.0 / 3.0]) < 1e-15);
    assert_eq!(
        (stats.evaluations, stats.leaves, stats.unresolved),
        (6, 1, 0)
    );
    assert_eq!(
        area_weighted_center_adaptive(&[(tri, 1.0), (mixed, 1.0)], id, 0.0, 8),
        Err(Error::MixedFaces { index: 1 })
    );
    for bad in [-1.0, f64::NAN] {
        assert!(matches!(
            area_weighted_center_adaptive(&[(tri, bad)], id, 0.0, 8),
            Err(Error::InvalidWeights { .. })
        ));
        assert!(matches!(
            area_weighted_center_adaptive(&[(tri, 1.0)], id, bad, 8),
            Err(Error::InvalidWeights { .. })
        ));
    }
    assert!(matches!(
        area_weighted_center_adaptive(&[(tri, 0.0)], id, 0.0, 8),
        Err(Error::InvalidWeights { .. })
    ));
    assert_eq!(
        area_weighted_center_adaptive(
            &[(tri, 1.0), (tri, 1.0)],
            |q| (q.bary[0] < 0.6).then_some([0.0; 2]),
            0.0,
            8
        ),
        Err(Error::Unreachable { index: 0 })
    );
    let (c, _) = area_weighted_center_adaptive(&[(mixed, 0.0), (tri, 1.0)], id, 0.0, 8).unwrap();
    assert!(dist(c, [1.0 / 3.0, 1.0 / 3.0]) < 1e-15);
    // A quadratic map: split once (its midpoints are off the corner means), then the nine
    // new values match the quadratic interpolant and the children's rule is exact.
    let quad = |q: &SurfacePoint| Some([q.bary[1] * q.bary[1], q.bary[1] * q.bary[2]]);
    let (c, stats) = area_weighted_center_adaptive(&[(tri, 1.0)], quad, 1e-12, 8).unwrap();
    assert!(dist(c, [1.0 / 6.0, 1.0 / 12.0]) < 1e-15, "{c:?}");
    assert_eq!(
        (stats.evaluations, stats.leaves, stats.unresolved),
        (15, 4, 0)
    );
    // A jump across the line b1 = 0.3 (an indicator): refined along the line down to the
    // depth limit, where the unresolved leaves are; the error shrinks with the depth.
    let step = |q: &SurfacePoint| Some([f64::from(u8::from(q.bary[1] > 0.3)), 0.0]);
    let want = 0.7f64 * 0.7; // the area fraction of {b1 > 0.3}
    let mut last = f64::INFINITY;
    for depth in [4, 8, 12] {
        let (c, stats) = area_weighted_center_adaptive(&[(tri, 1.0)], step, 1e-12, depth).unwrap();
        let err = (c[0] - want).abs();
        assert!(stats.unresolved > 0 && c[1] == 0.0, "{stats:?}");
        assert!(
            err < last / 4.0 || err < 1e-12,
            "depth {depth}: {err:.2e} after {last:.2e}"
        );
        assert_eq!(stats.evaluations, 6 + 3 * (stats.leaves - 1));
        last = err;
    }
    assert!(last < 1e-4, "{last:.2e}");
}

/// The four midpoint children of a piece.
fn split(t: &[SurfacePoint; 3]) -> [[SurfacePoint; 3]; 4] {
    let mid = |a: &SurfacePoint, b: &SurfacePoint| SurfacePoint {
        face: a.face,
        bary: std::array::from_fn(|j| 0.5 * (a.bary[j] + b.bary[j])),
    };
    let (ab, bc, ca) = (mid(&t[0], &t[1]), mid(&t[1], &t[2]), mid(&t[2], &t[0]));
    [[t[0], ab, ca], [ab, t[1], bc], [ca, bc, t[2]], [ab, bc, ca]]
}

/// Per piece, `∫ log dA` by the centroid rule on the piece refined `levels` times, and the
/// largest deviation of the sampled log from the affine interpolant of the piece's
/// corners (zero where the log map is affine on the piece).
fn brute_force(
    pieces: &[Piece],
    levels: usize,
    mut log: impl FnMut(&SurfacePoint) -> [f64; 2],
) -> Vec<([f64; 2], f64)> {
    pieces
        .iter()
        .map(|(t, area)| {
            let corners = t.map(|c| log(&c));
            let mut tris = vec![*t];
            for _ in 0..levels {
                tris = tris.iter().flat_map(split).collect();
            }
            let a = area / tris.len() as f64;
            let (mut sum, mut deviation) = ([0.0; 2], 0.0f64);
            for s in &tris {
                let c = SurfacePoint {
                    face: s[0].face,
                    bary: std::array::from_fn(|j| {
                        (s[0].bary[j] + s[1].bary[j] + s[2].bary[j]) / 3.0
                    }),
                };
                let l = log(&c);
                sum[0] += a * l[0];
                sum[1] += a * l[1];
                // The centroid's coordinates in the piece, from its face coordinates.
                let w = piece_coordinates(t, &c);
                let affine: [f64; 2] =
                    std::array::from_fn(|k| (0..3).map(|j| w[j] * corners[j][k]).sum());
                deviation = deviation.max(dist(l, affine));
            }
            (sum, deviation)
        })
        .collect()
}

/// Barycentric coordinates of `q` (same face) with respect to the piece `t`.
fn piece_coordinates(t: &[SurfacePoint; 3], q: &SurfacePoint) -> [f64; 3] {
    // Use the first two face coordinates as plane coordinates.
    let p = |s: &SurfacePoint| DVec2::new(s.bary[0], s.bary[1]);
    let (a, b, c, x) = (p(&t[0]), p(&t[1]), p(&t[2]), p(q));
    let det = (b - a).perp_dot(c - a);
    let wb = (x - a).perp_dot(c - a) / det;
    let wc = (b - a).perp_dot(x - a) / det;
    [1.0 - wb - wc, wb, wc]
}

/// A cell-sized region around a generator `x` of the icosphere fixture, as pieces: the faces
/// within 2.5 mean edges of `x` whole, and a random sub-triangle of each face reaching into
/// 3.5 edges. Its diameter is about 7 mean edges.
fn icosphere_cell(
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
    log: &LogMap<'_>,
    rng: &mut SplitMix64,
) -> Vec<Piece> {
    let edge = geom.mean_edge_length();
    let mut pieces: Vec<Piece> = Vec::new();
    for f in mesh.faces() {
        let d = mesh
            .face_vertices(f)
            .map(|v| log.vertex(v).map_or(f64::INFINITY, len));
        let whole = [0, 1, 2].map(|i| {
            let mut b = [0.0; 3];
            b[i] = 1.0;
            SurfacePoint { face: f, bary: b }
        });
        if d.iter().all(|&r| r <= 2.5 * edge) {
            pieces.push((whole, geom.face_area(f)));
        } else if d.iter().any(|&r| r <= 3.5 * edge) {
            let corners: [SurfacePoint; 3] = std::array::from_fn(|_| SurfacePoint {
                face: f,
                bary: rng.face_point(mesh).bary,
            });
            let b = corners.map(|c| DVec2::new(c.bary[0], c.bary[1]));
            let det = (b[1] - b[0]).perp_dot(b[2] - b[0]);
            let corners = if det < 0.0 {
                [corners[0], corners[2], corners[1]]
            } else {
                corners
            };
            pieces.push((corners, det.abs() * geom.face_area(f)));
        }
    }
    pieces
}

/// `Σ ∫ log dA / Σ area` from per-piece integrals.
fn cell_centre(b: &[([f64; 2], f64)], pieces: &[Piece]) -> [f64; 2] {
    let area: f64 = pieces.iter().map(|p| p.1).sum();
    let s = b
        .iter()
        .fold([0.0; 2], |a, (x, _)| [a[0] + x[0], a[1] + x[1]]);
    [s[0] / area, s[1] / area]
}

#[test]
fn icosphere_area_weighted_center_agrees_with_brute_force_integration_on_refined_pieces() {
    // The exact polyhedral log map is affine on each piece except across the cut locus of
    // the centre, which on a convex polyhedron leaves every vertex along the ray away from
    // the centre: there the log jumps by about (distance past the vertex) × (angle defect),
    // up to ~1e-2 edge on this mesh. Both the degree-2 rule and the refined centroid rule
    // are exact on affine pieces; on a piece crossed by a cut both err by up to
    // 2 · area · (deviation from affine). The test checks exactness on affine pieces (for
    // the adaptive rule too: no split, 6 calls per piece), the cell total against that
    // bound, and reports the totals. (Convergence to 1e-6 of the cell diameter: the test
    // icosphere_adaptive_area_weighted_center_agrees_with_a_converged_brute_force.)
    let (mesh, geom) = fixture("icosphere.obj");
    let edge = geom.mean_edge_length();
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let mut rng = SplitMix64::new(53);
    let diam = 7.0 * edge;
    let (mut worst_affine, mut worst4, mut worst6, mut worst46) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut worst_adaptive_affine = 0.0f64;
    let (mut n_pieces, mut n_cut) = (0, 0);
    for case in 0..12 {
        let x = rng.any_point(&mesh, case);
        let log = LogMap::with_solver(&mut solver, &geom, &x, 6.0 * edge).unwrap();
        let pieces = icosphere_cell(&mesh, &geom, &log, &mut rng);
        let area: f64 = pieces.iter().map(|p| p.1).sum();
        let lg = |p: &SurfacePoint| log.point(p).unwrap();
        let rule = area_weighted_center(&pieces, |p| log.point(p)).unwrap();
        let b4 = brute_force(&pieces, 4, lg);
        let b6 = brute_force(&pieces, 6, lg);
        let (c4, c6) = (cell_centre(&b4, &pieces), cell_centre(&b6, &pieces));
        let mut bound = 0.0;
        let mut affine: Vec<Piece> = Vec::new();
        for (piece, ((i4, _), (_, dev))) in pieces.iter().zip(b4.iter().zip(&b6)) {
            let own = area_weighted_center(std::slice::from_ref(piece), |p| log.point(p)).unwrap();
            let own = [own[0] * piece.1, own[1] * piece.1];
            n_pieces += 1;
            if *dev <= 1e-12 * edge {
                // Affine on the piece: the rule and the refined rule agree exactly.
                let e = dist(own, *i4) / (piece.1 * diam);
                worst_affine = worst_affine.max(e);
                assert!(e <= 1e-12, "case {case}: affine piece differs by {e:.2e}");
                affine.push(*piece);
            } else {
                n_cut += 1;
                bound += 4.0 * piece.1 * dev;
            }
        }
        if !affine.is_empty() {
            // The adaptive rule does not split affine pieces and agrees with the rule there.
            let (got, stats) =
                area_weighted_center_adaptive(&affine, |p| log.point(p), 1e-8 * edge, 8).unwrap();
            let want = area_weighted_center(&affine, |p| log.point(p)).unwrap();
            let e = dist(got, want) / diam;
            worst_adaptive_affine = worst_adaptive_affine.max(e);
            assert!(
                e <= 1e-12 && stats.evaluations == 6 * affine.len() && stats.leaves == affine.len(),
                "case {case}: adaptive on {} affine pieces: {e:.2e} off, {stats:?}",
                affine.len()
            );
        }
        let (e4, e6, e46) = (dist(rule, c4), dist(rule, c6), dist(c4, c6));
        assert!(
            e6 <= bound / area + 1e-12 * diam,
            "case {case}: {e6:.2e} above the bound {:.2e}",
            bound / area
        );
        worst4 = worst4.max(e4 / diam);
        worst6 = worst6.max(e6 / diam);
        worst46 = worst46.max(e46 / diam);
    }
    eprintln!(
        "icosphere area-weighted centre: {n_pieces} pieces in 12 cells, {n_cut} crossed by the cut locus; \
         affine pieces: rule = refined rule to {worst_affine:.1e}, adaptive = rule to {worst_adaptive_affine:.1e} \
         (no splits); cell centres (of the cell diameter 7 edges): \
         rule vs 4 levels {worst4:.2e}, rule vs 6 levels {worst6:.2e}, 4 vs 6 levels {worst46:.2e}"
    );
}

#[test]
fn icosphere_adaptive_area_weighted_center_agrees_with_a_converged_brute_force() {
    // The requirement: the area-weighted centre agrees with a brute-force integration on
    // refined pieces to 1e-6 of the cell diameter. The brute force (centroid rule on 4^k
    // sub-triangles per piece) converges only at first order across the jumps of the log
    // map at the cut locus: measured, 4 levels are up to 3.7e-6 away from 8 levels and
    // 6 levels 1.3e-6, so a check against 4 or 6 levels cannot resolve 1e-6. The checks,
    // per cell (the first cells of the test above: face, edge and vertex centres):
    // - adaptive (tolerance 1e-8 edge, depth 8) vs the 8-level brute force: ≤ 1e-6;
    // - that brute force vs a deep adaptive reference (tolerance 1e-10 edge, depth 12):
    //   ≤ 5e-7, i.e. the 8-level brute force is itself converged to well below 1e-6;
    // - adaptive vs that reference: ≤ 1e-7;
    // - the call count is 6 per piece plus 9 per split;
    // and, over the cells, that the degree-2 rule alone and the 4-level brute force are
    // more than 1e-6 from the reference somewhere (otherwise the test shows nothing).
    // About 17 s on 2 cores (the test profile is optimised), mostly the 8-level brute force
    // and the reference.
    let (mesh, geom) = fixture("icosphere.obj");
    let edge = geom.mean_edge_length();
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let mut rng = SplitMix64::new(53);
    let diam = 7.0 * edge;
    let cells = 6;
    let (mut worst_rule, mut worst4, mut worst8, mut worst_ad8, mut worst_ad) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut failures = Vec::new();
    for case in 0..cells {
        let x = rng.any_point(&mesh, case);
        let log = LogMap::with_solver(&mut solver, &geom, &x, 6.0 * edge).unwrap();
        let pieces = icosphere_cell(&mesh, &geom, &log, &mut rng);
        let lg = |p: &SurfacePoint| log.point(p).unwrap();
        let rule = area_weighted_center(&pieces, |p| log.point(p)).unwrap();
        let c4 = cell_centre(&brute_force(&pieces, 4, lg), &pieces);
        let c6 = cell_centre(&brute_force(&pieces, 6, lg), &pieces);
        let t = Instant::now();
        let c8 = cell_centre(&brute_force(&pieces, 8, lg), &pieces);
        let t8 = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let (reference, rs) =
            area_weighted_center_adaptive(&pieces, |p| log.point(p), 1e-10 * edge, 12).unwrap();
        let tr = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let (got, st) =
            area_weighted_center_adaptive(&pieces, |p| log.point(p), 1e-8 * edge, 8).unwrap();
        let ta = t.elapsed().as_secs_f64();
        let e = |c: [f64; 2]| dist(c, reference) / diam;
        let (e_rule, e4, e6, e8, e_ad) = (e(rule), e(c4), e(c6), e(c8), e(got));
        let e_ad8 = dist(got, c8) / diam;
        eprintln!(
            "cell {case} ({} pieces, centre {}): from the reference: rule {e_rule:.2e}, brute force 4/6/8 levels \
             {e4:.2e}/{e6:.2e}/{e8:.2e} (spreads 4-6 {:.2e}, 6-8 {:.2e}, 4-8 {:.2e}), adaptive {e_ad:.2e} \
             (vs 8 levels {e_ad8:.2e}); adaptive {} calls, {} leaves ({} unresolved), {ta:.2}s; \
             reference {} calls, {tr:.2}s; 8 levels {} calls, {t8:.2}s",
            pieces.len(),
            ["face", "edge", "vertex"][case % 3],
            dist(c4, c6) / diam,
            dist(c6, c8) / diam,
            dist(c4, c8) / diam,
            st.evaluations,
            st.leaves,
            st.unresolved,
            rs.evaluations,
            pieces.len() << 16,
        );
        let n = pieces.len();
        for (what, stats) in [("adaptive", st), ("reference", rs)] {
            if stats.evaluations != 6 * n + 3 * (stats.leaves - n)
                || stats.unresolved > stats.leaves
            {
                failures.push(format!(
                    "cell {case}: {what} counts {stats:?} for {n} pieces"
                ));
            }
        }
        if e_ad8 > 1e-6 {
            failures.push(format!("cell {case}: adaptive {e_ad8:.2e} from 8 levels"));
        }
        if e8 > 5e-7 {
            failures.push(format!("cell {case}: 8 levels {e8:.2e} from the reference"));
        }
        if e_ad > 1e-7 {
            failures.push(format!(
                "cell {case}: adaptive {e_ad:.2e} from the reference"
            ));
        }
        worst_rule = worst_rule.max(e_rule);
        worst4 = worst4.max(e4);
        worst8 = worst8.max(e8);
        worst_ad8 = worst_ad8.max(e_ad8);
        worst_ad = worst_ad.max(e_ad);
    }
    eprintln!(
        "adaptive area-weighted centre, {cells} cells (of the cell diameter): from the reference: \
         rule {worst_rule:.2e}, 4 levels {worst4:.2e}, 8 levels {worst8:.2e}, adaptive {worst_ad:.2e}; \
         adaptive vs 8 levels {worst_ad8:.2e}"
    );
    assert!(failures.is_empty(), "{failures:#?}");
    assert!(
        worst_rule > 1e-6 && worst4 > 1e-6,
        "the rule ({worst_rule:.2e}) or 4 levels ({worst4:.2e}) already within 1e-6: the cells test nothing"
    );
}
