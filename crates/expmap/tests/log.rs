//! The log map ([`expmap::LogMap`]) against analytic answers: Euclidean coordinates on the
//! flat grids, unrolled coordinates on the cylinder and the cone (apex source, rescaled
//! angles), the inverse of the exponential map on curved meshes, and convergence to the
//! smooth sphere's log map under refinement.

mod common;

use common::*;
use expmap::{LogMap, exp_map, log_from_field};
use glam::{DVec2, DVec3};
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint, VertexId};
use ich::{GeodesicSolver, Options};
use std::f64::consts::{PI, TAU};
use test_support::{SplitMix64, fixture_soup};

// ---------------------------------------------------------------------------------------
// Flat grids.
// ---------------------------------------------------------------------------------------

/// Centres of every kind on a flat grid: an interior vertex, a boundary (side) vertex, a
/// point on an interior edge, a point on a boundary edge, and face points.
fn flat_centres(mesh: &Mesh, pos: &[DVec3], rng: &mut SplitMix64) -> Vec<SurfacePoint> {
    let near = |x: f64, y: f64, interior: bool| {
        mesh.vertices()
            .filter(|&v| mesh.is_boundary_vertex(v) != interior)
            .min_by(|&a, &b| {
                let da = (pos[a.idx()] - DVec3::new(x, y, 0.0)).length();
                let db = (pos[b.idx()] - DVec3::new(x, y, 0.0)).length();
                da.total_cmp(&db)
            })
            .unwrap()
    };
    let inner = near(0.45, 0.55, true);
    let side = near(0.4, 0.0, false);
    let h = mesh.outgoing(inner).next().unwrap();
    let boundary = mesh.halfedges().find(|&h| mesh.twin(h).is_none()).unwrap();
    let mut out = vec![
        SurfacePoint::at_vertex(mesh, inner).unwrap(),
        SurfacePoint::at_vertex(mesh, side).unwrap(),
        SurfacePoint::on_edge(h, 0.37),
        SurfacePoint::on_edge(boundary, 0.61),
    ];
    for _ in 0..3 {
        out.push(rng.face_point(mesh));
    }
    out
}

#[test]
fn flat_grids_log_map_is_euclidean_in_the_tangent_frame_of_face_edge_and_vertex_centres() {
    for name in ["flat_grid.obj", "flat_grid_jittered.obj"] {
        let (soup, mesh, geom) = fixture_soup(name);
        let pos = soup.positions();
        let edge = geom.mean_edge_length();
        let mut rng = SplitMix64::new(11);
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        let mut worst: f64 = 0.0;
        for x in flat_centres(&mesh, &pos, &mut rng) {
            let log = LogMap::with_solver(&mut solver, &geom, &x, f64::INFINITY).unwrap();
            let xp = x.position(&mesh, &pos);
            let mut check = |q: &SurfacePoint, got: [f64; 2], what: &str| {
                let want = flat_frame_from_3d(&mesh, &geom, &pos, &x, q.position(&mesh, &pos) - xp);
                let err = dist(got, want) / edge.max(len(want));
                worst = worst.max(err);
                assert!(
                    err <= 1e-12,
                    "{name} {what}: {got:?} vs {want:?} (centre {x:?})"
                );
            };
            for _ in 0..400 {
                let q = rng.face_point(&mesh);
                check(&q, log.point(&q).unwrap(), "face point");
                let q = rng.edge_point(&mesh);
                check(&q, log.point(&q).unwrap(), "edge point");
            }
            assert_eq!(log.vertices().count(), mesh.n_vertices());
            for (v, l) in log.vertices() {
                let q = SurfacePoint::at_vertex(&mesh, v).unwrap();
                check(&q, l, "vertex");
                // The vertex answer and the point answer agree.
                check(&q, log.point(&q).unwrap(), "vertex as a point");
            }
        }
        eprintln!("{name}: worst log-map error {worst:.2e} (relative to max(|log|, edge))");
    }
}

#[test]
fn flat_grid_log_map_stops_at_its_radius() {
    let (soup, mesh, geom) = fixture_soup("flat_grid.obj");
    let pos = soup.positions();
    let mut rng = SplitMix64::new(2);
    for (i, x) in flat_centres(&mesh, &pos, &mut rng).into_iter().enumerate() {
        let radius = 0.1 + 0.05 * i as f64;
        let log = LogMap::new(&mesh, &geom, &x, radius).unwrap();
        assert_eq!(log.radius(), radius);
        let xp = x.position(&mesh, &pos);
        let mut inside = 0;
        for v in mesh.vertices() {
            let d = (pos[v.idx()] - xp).length();
            if (d - radius).abs() < 1e-9 {
                continue;
            }
            assert_eq!(log.vertex(v).is_some(), d < radius, "vertex {v} at {d}");
            inside += usize::from(d < radius);
        }
        assert!(
            log.vertices()
                .all(|(v, l)| len(l) <= radius && log.vertex(v) == Some(l))
        );
        assert!(log.vertices().count() >= inside);
        for _ in 0..300 {
            let q = rng.face_point(&mesh);
            let d = (q.position(&mesh, &pos) - xp).length();
            if (d - radius).abs() > 1e-9 {
                assert_eq!(log.point(&q).is_some(), d < radius);
            }
        }
        assert_eq!(log.vertex(VertexId(mesh.n_vertices() as u32)), None);
    }
    // Invalid radius or centre: the solver's error.
    let x = SurfacePoint::face_centroid(FaceId(0));
    assert!(matches!(
        LogMap::new(&mesh, &geom, &x, f64::NAN),
        Err(expmap::Error::Geodesic(_))
    ));
    let bad = SurfacePoint {
        face: FaceId(mesh.n_faces() as u32),
        bary: [1.0, 0.0, 0.0],
    };
    assert!(LogMap::new(&mesh, &geom, &bad, 1.0).is_err());
}

#[test]
fn flat_grids_exp_of_log_and_log_of_exp_are_identities() {
    for name in ["flat_grid.obj", "flat_grid_jittered.obj"] {
        let (soup, mesh, geom) = fixture_soup(name);
        let pos = soup.positions();
        let edge = geom.mean_edge_length();
        let mut rng = SplitMix64::new(7);
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        let (mut worst_el, mut worst_le, mut cases, mut along_boundary) = (0.0f64, 0.0f64, 0, 0);
        for x in flat_centres(&mesh, &pos, &mut rng) {
            let log = LogMap::with_solver(&mut solver, &geom, &x, f64::INFINITY).unwrap();
            let xp = x.position(&mesh, &pos);
            for i in 0..500 {
                // exp(log(p)) = p.
                let p = rng.any_point(&mesh, i);
                let l = log.point(&p).unwrap();
                let t = exp_map(&mesh, &geom, &x, l);
                let pp = p.position(&mesh, &pos);
                let err = (t.end.position(&mesh, &pos) - pp).length() / len(l).max(edge);
                if t.hit_boundary && err > 1e-12 {
                    // The segment runs along the boundary: the trace stops at the first
                    // boundary vertex (exp_map's rule), so there is nothing to compare.
                    let side = |a: f64, b: f64| (a == b) && (a == 0.0 || a == 1.0);
                    assert!(
                        side(xp.x, pp.x) || side(xp.y, pp.y),
                        "{name}: trace to {p:?} from {x:?} stopped on the boundary at {}",
                        t.end.position(&mesh, &pos)
                    );
                    along_boundary += 1;
                    continue;
                }
                worst_el = worst_el.max(err);
                assert!(
                    err <= 1e-12,
                    "{name}: exp(log({p:?})) off by {err:.2e} (centre {x:?})"
                );
                // log(exp(v)) = v for vectors whose segment stays in the square.
                let v = rng.vector(0.0, 0.8);
                let d = flat_frame_to_3d(&mesh, &geom, &pos, &x, v);
                let e = xp + d;
                if !(e.x > 1e-9 && e.x < 1.0 - 1e-9 && e.y > 1e-9 && e.y < 1.0 - 1e-9) {
                    continue;
                }
                cases += 1;
                let t = exp_map(&mesh, &geom, &x, v);
                assert!(!t.hit_boundary);
                let back = log.point(&t.end).unwrap();
                let err = dist(back, v) / len(v).max(edge);
                worst_le = worst_le.max(err);
                assert!(
                    err <= 1e-12,
                    "{name}: log(exp({v:?})) = {back:?} (centre {x:?})"
                );
            }
        }
        assert!(cases > 1000 && along_boundary < 100);
        eprintln!(
            "{name}: worst |exp(log p) - p| {worst_el:.2e} ({along_boundary} points skipped: segment along the boundary), |log(exp v) - v| {worst_le:.2e} ({cases} vectors), relative to max(length, edge)"
        );
    }
}

#[test]
fn log_from_field_reads_one_source_of_a_multi_source_field_inside_its_cell() {
    let (soup, mesh, geom) = fixture_soup("flat_grid_jittered.obj");
    let pos = soup.positions();
    let edge = geom.mean_edge_length();
    let mut rng = SplitMix64::new(19);
    let sources: Vec<SurfacePoint> = (0..6).map(|i| rng.any_point(&mesh, i)).collect();
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let options = Options {
        keep_windows: true,
        ..Options::default()
    };
    let field = solver.solve(&sources, &options).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let q = rng.face_point(&mesh);
        let k = field.query(&mesh, &geom, &q).unwrap().source;
        let s = &sources[k];
        let got = log_from_field(&field, &mesh, &geom, &q, k).unwrap();
        let want = flat_frame_from_3d(
            &mesh,
            &geom,
            &pos,
            s,
            q.position(&mesh, &pos) - s.position(&mesh, &pos),
        );
        let err = dist(got, want) / edge.max(len(want));
        worst = worst.max(err);
        assert!(err <= 1e-12, "source {k} at {q:?}: {got:?} vs {want:?}");
    }
    assert_eq!(log_from_field(&field, &mesh, &geom, &sources[0], 6), None);
    // Without kept windows there is no log map.
    let bare = solver.solve(&sources, &Options::default()).unwrap();
    assert_eq!(log_from_field(&bare, &mesh, &geom, &sources[1], 0), None);
    eprintln!("multi-source field, own cells: worst log error {worst:.2e}");
}

// ---------------------------------------------------------------------------------------
// Cylinder and cone, unrolled. Positions are rebuilt from the fixtures' formulas (the
// stored files are rounded to 12 decimals, which makes them very slightly curved; see
// tests/exp.rs).
// ---------------------------------------------------------------------------------------

const AROUND: usize = 32;

/// Rotates `v` by angle `a`.
fn rotate(v: DVec2, a: f64) -> DVec2 {
    DVec2::from_angle(a).rotate(v)
}

/// Corners of face `f` in an unrolling where vertex `v` sits at `place(j, k)` (ring j,
/// generator k), the seam k = 31 | 0 unrolled as 31 | 32.
fn unrolled_corners(
    mesh: &Mesh,
    f: FaceId,
    apex: Option<usize>,
    place: impl Fn(usize, usize) -> DVec2,
) -> [DVec2; 3] {
    let vs = mesh.face_vertices(f);
    let ks: Vec<usize> = vs
        .iter()
        .filter(|v| Some(v.idx()) != apex)
        .map(|v| v.idx() % AROUND)
        .collect();
    let wrap = ks.contains(&(AROUND - 1)) && ks.contains(&0);
    vs.map(|v| {
        if Some(v.idx()) == apex {
            return DVec2::ZERO;
        }
        let (j, k) = (v.idx() / AROUND, v.idx() % AROUND);
        place(j, if wrap && k == 0 { AROUND } else { k })
    })
}

fn in_plane(corners: [DVec2; 3], p: &SurfacePoint) -> DVec2 {
    corners[0] * p.bary[0] + corners[1] * p.bary[1] + corners[2] * p.bary[2]
}

/// Angle of the x axis of `p`'s tangent frame in the unrolling (and the frame's angle
/// scale): the face layout's corner 0 -> 1, or the vertex's first outgoing half-edge.
fn frame_axis(
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
    p: &SurfacePoint,
    corners: impl Fn(FaceId) -> [DVec2; 3],
) -> (f64, f64) {
    let (f, i, scale) = match p.as_vertex(mesh) {
        Some(v) => {
            let h = mesh.outgoing(v).next().unwrap();
            (h.face(), h.corner(), geom.angle_scale(mesh, v))
        }
        None => (p.face, 0, 1.0),
    };
    let c = corners(f);
    let e = c[(i + 1) % 3] - c[i];
    (e.y.atan2(e.x), scale)
}

#[test]
fn cylinder_log_map_equals_unrolled_coordinates() {
    let (soup, mesh, _) = fixture_soup("cylinder.obj");
    let pos: Vec<DVec3> = (0..mesh.n_vertices())
        .map(|v| {
            let (j, k) = (v / AROUND, v % AROUND);
            let t = TAU * k as f64 / AROUND as f64;
            DVec3::new(t.cos(), t.sin(), 2.0 * j as f64 / 16.0)
        })
        .collect();
    for (a, b) in pos.iter().zip(soup.positions()) {
        assert!(
            (*a - b).length() < 1e-12,
            "formula does not match the fixture"
        );
    }
    let geom = IntrinsicGeometry::from_positions(&mesh, &pos).unwrap();
    let edge = geom.mean_edge_length();
    let chord = 2.0 * (PI / AROUND as f64).sin();
    let circumference = AROUND as f64 * chord;
    let corners = |f: FaceId| {
        unrolled_corners(&mesh, f, None, |j, k| {
            DVec2::new(k as f64 * chord, 2.0 * j as f64 / 16.0)
        })
    };
    let mut rng = SplitMix64::new(13);
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let (mut worst, mut cases) = (0.0f64, 0);
    for i in 0..9 {
        let x = rng.any_point(&mesh, i);
        let log = LogMap::with_solver(&mut solver, &geom, &x, f64::INFINITY).unwrap();
        let q0 = in_plane(corners(x.face), &x);
        let (axis, scale) = frame_axis(&mesh, &geom, &x, corners);
        assert!((scale - 1.0).abs() < 1e-14);
        let mut check = |q: &SurfacePoint, got: [f64; 2]| {
            let mut d = in_plane(corners(q.face), q) - q0;
            d.x -= circumference * (d.x / circumference).round();
            if (d.x.abs() - circumference / 2.0).abs() < 1e-6 {
                return; // two shortest paths, one around each side
            }
            let want = rotate(d, -axis);
            let err = (DVec2::from(got) - want).length() / edge.max(want.length());
            worst = worst.max(err);
            cases += 1;
            assert!(err <= 1e-12, "centre {x:?}, point {q:?}: {got:?} vs {want}");
        };
        for k in 0..300 {
            let q = rng.any_point(&mesh, k);
            check(&q, log.point(&q).unwrap());
        }
        for (v, l) in log.vertices() {
            check(&SurfacePoint::at_vertex(&mesh, v).unwrap(), l);
        }
    }
    eprintln!(
        "cylinder: {cases} log vectors, worst error {worst:.2e} (relative to max(|log|, edge))"
    );
}

#[test]
fn cone_apex_log_map_equals_unrolled_polar_coordinates_with_rescaled_angles() {
    let (soup, mesh, _) = fixture_soup("cone.obj");
    let n = mesh.n_vertices();
    let pos: Vec<DVec3> = (0..n)
        .map(|v| {
            if v == n - 1 {
                return DVec3::new(0.0, 0.0, 1.0);
            }
            let (j, k) = (v / AROUND, v % AROUND);
            let t = TAU * k as f64 / AROUND as f64;
            let r = 1.0 - j as f64 / 16.0;
            DVec3::new(r * t.cos(), r * t.sin(), j as f64 / 16.0)
        })
        .collect();
    for (a, b) in pos.iter().zip(soup.positions()) {
        assert!(
            (*a - b).length() < 1e-12,
            "formula does not match the fixture"
        );
    }
    let geom = IntrinsicGeometry::from_positions(&mesh, &pos).unwrap();
    let edge = geom.mean_edge_length();
    // The sectors between generators are planar with apex angle gamma; generator k lies at
    // unrolled angle k·gamma, ring j at radius (1 - j/16)·√2.
    let gamma = (((TAU / AROUND as f64).cos() + 1.0) / 2.0).acos();
    let apex = VertexId(n as u32 - 1);
    let total = geom.angle_sum(apex);
    assert!((total - AROUND as f64 * gamma).abs() < 1e-13);
    let corners = |f: FaceId| {
        unrolled_corners(&mesh, f, Some(apex.idx()), |j, k| {
            (1.0 - j as f64 / 16.0) * 2f64.sqrt() * DVec2::from_angle(k as f64 * gamma)
        })
    };
    let x = SurfacePoint::at_vertex(&mesh, apex).unwrap();
    let (axis, scale) = frame_axis(&mesh, &geom, &x, corners);
    assert!((scale - TAU / total).abs() < 1e-14 && scale > 1.2);
    let log = LogMap::new(&mesh, &geom, &x, f64::INFINITY).unwrap();
    let mut rng = SplitMix64::new(5);
    let mut worst: f64 = 0.0;
    let mut check = |q: &SurfacePoint, got: [f64; 2]| {
        let u = in_plane(corners(q.face), q);
        let mut a = u.y.atan2(u.x);
        if a < 0.0 {
            a += TAU;
        }
        let phi = (a - axis).rem_euclid(total) * scale;
        let want = u.length() * DVec2::from_angle(phi);
        let err = (DVec2::from(got) - want).length() / edge.max(want.length());
        worst = worst.max(err);
        assert!(err <= 1e-12, "point {q:?}: {got:?} vs {want}");
    };
    for k in 0..1500 {
        let q = rng.any_point(&mesh, k);
        check(&q, log.point(&q).unwrap());
    }
    for (v, l) in log.vertices() {
        check(&SurfacePoint::at_vertex(&mesh, v).unwrap(), l);
    }
    eprintln!("cone apex: worst log error {worst:.2e} (relative to max(|log|, edge))");
}

// ---------------------------------------------------------------------------------------
// Curved meshes: the log map inverts the exponential map.
// ---------------------------------------------------------------------------------------

/// Whether the geodesic from `p` back to the centre passes through a mesh vertex (the
/// end points excepted).
fn path_through_vertex(
    log: &LogMap<'_>,
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
    p: &SurfacePoint,
) -> bool {
    let path = log.field().path(mesh, geom, p).unwrap();
    let n = path.points.len();
    n > 2
        && path.points[1..n - 1]
            .iter()
            .any(|q| q.as_vertex(mesh).is_some())
}

#[test]
fn curved_meshes_exp_inverts_log_and_traces_are_never_longer_than_shortest_paths() {
    for (name, soup, mesh, geom) in curved_meshes() {
        let pos = soup.positions();
        let edge = geom.mean_edge_length();
        let radius = 5.0 * edge;
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        let mut rng = SplitMix64::new(29);
        let (mut worst_el, mut worst_len, mut worst_le) = (0.0f64, 0.0f64, 0.0f64);
        let (mut checked, mut skipped) = (0, 0);
        let (mut shortest, mut beyond_cut, mut via_vertex) = (0, 0, 0);
        for i in 0..1000 {
            let x = rng.any_point(&mesh, i);
            let log = LogMap::with_solver(&mut solver, &geom, &x, radius * (1.0 + 1e-9)).unwrap();
            // A random point p within 5 mean edges of x, and exp(log(p)).
            let p = exp_map(&mesh, &geom, &x, rng.vector(0.0, radius)).end;
            let l = log.point(&p).unwrap();
            let t = exp_map(&mesh, &geom, &x, l);
            if t.through_vertex || path_through_vertex(&log, &mesh, &geom, &p) {
                skipped += 1;
            } else {
                checked += 1;
                let err = (t.end.position(&mesh, &pos) - p.position(&mesh, &pos)).length() / edge;
                worst_el = worst_el.max(err);
                assert!(
                    err <= 1e-9,
                    "{name} case {i}: exp(log p) misses p by {err:.2e} edge"
                );
            }
            // A random vector v: the trace has length |v| and the exact distance to its end
            // is at most |v|; equal unless the trace crossed the cut locus.
            let v = rng.vector(0.0, radius);
            let t = exp_map(&mesh, &geom, &x, v);
            let lerr = (t.length - len(v)).abs() / len(v);
            worst_len = worst_len.max(lerr);
            assert!(
                !t.hit_boundary && lerr <= 1e-12,
                "{name} case {i}: length {}",
                t.length
            );
            let d = log.field().query(&mesh, &geom, &t.end).unwrap().distance;
            assert!(
                d <= len(v) * (1.0 + 1e-12),
                "{name} case {i}: distance {d} > |v| = {}",
                len(v)
            );
            if t.through_vertex {
                via_vertex += 1;
                continue;
            }
            let back = log.point(&t.end).unwrap();
            let e = dist(back, v) / edge;
            if e <= 1e-9 {
                // The trace is the shortest path: log(exp(v)) = v, distance = |v|.
                shortest += 1;
                worst_le = worst_le.max(e);
                assert!(
                    (d - len(v)).abs() <= 1e-12 * len(v),
                    "{name} case {i}: distance {d} vs |v| = {}",
                    len(v)
                );
            } else {
                // A shorter geodesic reaches the end: it passed a vertex on the other side.
                beyond_cut += 1;
                assert!(
                    d < len(v) * (1.0 - 1e-13),
                    "{name} case {i}: log jumps without a shorter path"
                );
            }
        }
        eprintln!(
            "{name}: exp(log p) = p for {checked} points (skipped {skipped} with a vertex on the path), worst error {worst_el:.2e} edge; \
             traces: worst length error {worst_len:.2e}, {shortest} shortest (worst |log(exp v) - v| {worst_le:.2e} edge), \
             {beyond_cut} past the cut locus (exact distance < |v|), {via_vertex} through a vertex"
        );
    }
}

// ---------------------------------------------------------------------------------------
// Sphere: convergence to the smooth log map.
// ---------------------------------------------------------------------------------------

/// The smooth sphere's log map at unit vector `c` of unit vector `q`, in the tangent basis
/// `(t1, t2)` at `c`.
fn sphere_log(c: DVec3, t1: DVec3, t2: DVec3, q: DVec3) -> DVec2 {
    let theta = c.cross(q).length().atan2(c.dot(q));
    let dir = (q - c.dot(q) * c).normalize_or_zero();
    theta * DVec2::new(dir.dot(t1), dir.dot(t2))
}

#[test]
fn sphere_log_map_converges_to_the_smooth_log_map_under_refinement() {
    let c = DVec3::new(0.3, 0.5, 0.8).normalize();
    struct Row {
        level: usize,
        n: usize,
        h: f64,
        count: usize,
        max: f64,
        rms: f64,
        distance: f64,
        angle: f64,
    }
    let mut rows: Vec<Row> = Vec::new();
    for level in 2..=6 {
        let (pos, mesh, geom) = icosphere(level);
        let x = ray_point(&mesh, &pos, c);
        // The smooth tangent frame at c closest to x's face frame: its x axis projected.
        let [a, b, _] = mesh.face_vertices(x.face).map(|v| pos[v.idx()]);
        let e = b - a;
        let t1 = (e - e.dot(c) * c).normalize();
        let t2 = c.cross(t1);
        let log = LogMap::new(&mesh, &geom, &x, 0.6).unwrap();
        let mut row = Row {
            level,
            n: mesh.n_vertices(),
            h: geom.mean_edge_length(),
            count: 0,
            max: 0.0,
            rms: 0.0,
            distance: 0.0,
            angle: 0.0,
        };
        for v in mesh.vertices() {
            let want = sphere_log(c, t1, t2, pos[v.idx()]);
            if want.length() > 0.5 {
                continue;
            }
            let got = DVec2::from(log.vertex(v).unwrap());
            let err = (got - want).length();
            row.count += 1;
            row.max = row.max.max(err);
            row.rms += err * err;
            row.distance = row.distance.max((got.length() - want.length()).abs());
            row.angle = row.angle.max(got.angle_to(want).abs());
        }
        row.rms = (row.rms / row.count as f64).sqrt();
        rows.push(row);
    }
    let order = |i: usize, f: &dyn Fn(&Row) -> f64| {
        if i == 0 {
            "".to_string()
        } else {
            let (p, r) = (&rows[i - 1], &rows[i]);
            format!("{:.2}", (f(p) / f(r)).ln() / (p.h / r.h).ln())
        }
    };
    eprintln!(
        "| level | V | h (mean edge) | vertices | max error | order | rms error | order | max distance error | order | max angle error (rad) | order |"
    );
    eprintln!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (i, r) in rows.iter().enumerate() {
        eprintln!(
            "| {} | {} | {:.4} | {} | {:.2e} | {} | {:.2e} | {} | {:.2e} | {} | {:.2e} | {} |",
            r.level,
            r.n,
            r.h,
            r.count,
            r.max,
            order(i, &|r| r.max),
            r.rms,
            order(i, &|r| r.rms),
            r.distance,
            order(i, &|r| r.distance),
            r.angle,
            order(i, &|r| r.angle),
        );
    }
    // Distances converge at second order; the departure angle (and so the log vector) at
    // first order: a geodesic running along a row of vertices passes them all on one side
    // and collects their concentrated curvature, where the smooth sphere spreads it.
    for w in rows.windows(2) {
        let (p, r) = (&w[0], &w[1]);
        let ratio = p.h / r.h;
        assert!(
            p.distance / r.distance > ratio.powf(1.6),
            "distance error order < 1.6"
        );
        assert!(
            p.max > r.max && p.rms > r.rms,
            "the error grew under refinement"
        );
    }
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    let overall = (first.max / last.max).ln() / (first.h / last.h).ln();
    assert!(overall > 0.8, "overall order {overall:.2}");
}
