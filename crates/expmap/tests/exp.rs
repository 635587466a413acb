//! The exponential map against analytic answers on the committed fixtures: straight lines
//! on the flat grids, helices on the unrolled cylinder, straight lines (and the
//! Polthier–Schmies turn at the apex) on the unrolled cone; exact lengths and valid end
//! points on the icosphere; boundary stops and vertex pass-through.
//!
//! The cylinder and cone fixtures store coordinates rounded to 12 decimals, which makes
//! them very slightly non-developable (angle defects of order 1e-12 at every vertex). The
//! analytic tests therefore rebuild the positions from the fixtures' documented formulas
//! (unrounded) on the fixtures' own connectivity; separate tests run the rounded files with
//! a tolerance that accounts for the rounding.

mod common;

use common::{flat_frame_from_3d, flat_frame_to_3d, len};
use expmap::{Trace, exp_map};
use glam::{DVec2, DVec3};
use halfedge::{FaceId, IntrinsicGeometry, Location, Mesh, SurfacePoint, TangentFrame, VertexId};
use std::f64::consts::{PI, TAU};
use test_support::{SplitMix64, fixture, fixture_soup};

fn assert_valid_point(mesh: &Mesh, p: &SurfacePoint, what: &str) {
    assert!(p.face.idx() < mesh.n_faces(), "{what}: face {}", p.face);
    assert!(
        p.bary.iter().all(|b| b.is_finite() && *b >= 0.0),
        "{what}: {:?}",
        p.bary
    );
    let s: f64 = p.bary.iter().sum();
    assert!((s - 1.0).abs() <= 4e-16, "{what}: bary sum {s}");
}

// ---------------------------------------------------------------------------------------
// Flat meshes: tangent frames as 3D vectors in the z = 0 plane.
// ---------------------------------------------------------------------------------------

/// Distance from `s` along the unit vector `d` to the boundary of the unit square.
fn distance_to_square_boundary(s: DVec3, d: DVec3) -> f64 {
    let mut t = f64::INFINITY;
    for (x, dx) in [(s.x, d.x), (s.y, d.y)] {
        if dx > 0.0 {
            t = t.min((1.0 - x) / dx);
        } else if dx < 0.0 {
            t = t.min(-x / dx);
        }
    }
    t
}

#[derive(Default)]
struct Worst {
    position: f64,
    length: f64,
    transport: f64,
}

impl Worst {
    fn report(&self, what: &str) {
        eprintln!(
            "{what}: worst position error {:.2e}, length error {:.2e}, transport error {:.2e} (relative)",
            self.position, self.length, self.transport
        );
    }
}

#[test]
fn flat_grids_map_face_edge_and_vertex_starts_along_straight_lines_with_exact_length_and_transport()
{
    for name in ["flat_grid.obj", "flat_grid_jittered.obj"] {
        let (soup, mesh, geom) = fixture_soup(name);
        let pos = soup.positions();
        let edge = geom.mean_edge_length();
        let mut rng = SplitMix64::new(11);
        let mut worst = Worst::default();
        let mut through = 0;
        let mut cases = 0;
        for i in 0..3000 {
            let start = rng.any_point(&mesh, i);
            let s = start.position(&mesh, &pos);
            // A random frame direction; at a boundary vertex only those into the surface.
            let phi = rng.range(0.0, TAU);
            let unit = [phi.cos(), phi.sin()];
            let d = flat_frame_to_3d(&mesh, &geom, &pos, &start, unit);
            let room = distance_to_square_boundary(s, d);
            if !(room > 1e-3) {
                continue; // points out of the square (boundary starts)
            }
            let r = rng.range(0.0, 0.98) * room;
            let v = [r * unit[0], r * unit[1]];
            let trace = exp_map(&mesh, &geom, &start, v);
            cases += 1;
            let what = format!("{name} case {i} from {start:?} along {v:?}");
            assert!(!trace.hit_boundary, "{what}");
            assert_valid_point(&mesh, &trace.end, &what);
            let scale = r.max(edge);
            let want = s + r * d;
            let got = trace.end.position(&mesh, &pos);
            let err = (got - want).length() / scale;
            worst.position = worst.position.max(err);
            assert!(err <= 1e-12, "{what}: end {got} vs {want} (rel {err:.2e})");
            let lerr = (trace.length - r).abs() / r;
            worst.length = worst.length.max(lerr);
            assert!(lerr <= 1e-12, "{what}: length {} vs {r}", trace.length);
            assert_eq!(trace.path.first(), Some(&start));
            assert_eq!(trace.path.last(), Some(&trace.end));
            through += usize::from(trace.through_vertex);
            // End direction and transport: the same 3D vectors as at the start.
            let end_dir = flat_frame_to_3d(&mesh, &geom, &pos, &trace.end, trace.end_direction);
            assert!(
                (end_dir - d).length() <= 1e-12,
                "{what}: end direction {end_dir} vs {d}"
            );
            let psi = rng.range(0.0, TAU);
            let u = [2.5 * psi.cos(), 2.5 * psi.sin()];
            let u3 = flat_frame_to_3d(&mesh, &geom, &pos, &start, u);
            let moved = flat_frame_to_3d(&mesh, &geom, &pos, &trace.end, trace.transport(u));
            let terr = (moved - u3).length() / 2.5;
            worst.transport = worst.transport.max(terr);
            assert!(terr <= 1e-12, "{what}: transport {moved} vs {u3}");
        }
        assert!(cases > 2500, "{name}: only {cases} cases");
        worst.report(&format!(
            "{name} ({cases} traces, {through} through a vertex)"
        ));
    }
}

#[test]
fn flat_grid_ray_exactly_through_grid_vertices_continues_straight() {
    let (soup, mesh, geom) = fixture_soup("flat_grid.obj");
    let pos = soup.positions();
    let n = 16.0;
    let vertex = |i: u32, j: u32| SurfacePoint::at_vertex(&mesh, VertexId(j * 17 + i)).unwrap();
    // (start, 3D direction (unnormalised), length): along the diagonal edges from the
    // corner; along a grid line from an interior vertex; slope 1/2 from a vertex (through a
    // vertex every second column, crossing faces between); from a face point aimed at a
    // vertex.
    let face_start = {
        let p = DVec3::new(3.3 / n, 2.6 / n, 0.0);
        locate_flat(&mesh, &pos, p)
    };
    let cases = [
        (vertex(0, 0), DVec3::new(1.0, 1.0, 0.0), 0.9 * 2f64.sqrt()),
        (vertex(3, 8), DVec3::new(1.0, 0.0, 0.0), 10.5 / n),
        (
            vertex(2, 5),
            DVec3::new(2.0, 1.0, 0.0),
            11.3 / n * 5f64.sqrt() / 2.0,
        ),
        (
            face_start,
            DVec3::new(5.0 / n, 4.0 / n, 0.0) - DVec3::new(3.3 / n, 2.6 / n, 0.0),
            0.6,
        ),
    ];
    for (k, (start, dir, r)) in cases.into_iter().enumerate() {
        let d = dir.normalize();
        let f = flat_frame_from_3d(&mesh, &geom, &pos, &start, d);
        let v = [r * f[0], r * f[1]];
        let trace = exp_map(&mesh, &geom, &start, v);
        let s = start.position(&mesh, &pos);
        let want = s + r * d;
        let got = trace.end.position(&mesh, &pos);
        let err = (got - want).length();
        eprintln!(
            "case {k}: {} vertices passed, end error {err:.2e}",
            trace
                .path
                .iter()
                .filter(|p| p.as_vertex(&mesh).is_some())
                .count()
                - usize::from(start.as_vertex(&mesh).is_some())
        );
        assert!(trace.through_vertex, "case {k}: no vertex passed");
        assert!(!trace.hit_boundary, "case {k}");
        assert!(err <= 1e-12 * r, "case {k}: end {got} vs {want}");
        assert!((trace.length - r).abs() <= 1e-12 * r, "case {k}");
        // Every vertex on the path lies on the straight line.
        for p in &trace.path {
            let q = p.position(&mesh, &pos) - s;
            assert!(
                q.cross(d).length() <= 1e-12,
                "case {k}: path point {q} off the line"
            );
        }
        let end_dir = flat_frame_to_3d(&mesh, &geom, &pos, &trace.end, trace.end_direction);
        assert!((end_dir - d).length() <= 1e-12, "case {k}: end direction");
    }
}

/// The face point at 3D position `p` of a flat mesh (brute force).
fn locate_flat(mesh: &Mesh, pos: &[DVec3], p: DVec3) -> SurfacePoint {
    for f in mesh.faces() {
        let [a, b, c] = mesh.face_vertices(f).map(|v| pos[v.idx()]);
        let area = (b - a).cross(c - a).z;
        let w = [
            (b - p).cross(c - p).z / area,
            (c - p).cross(a - p).z / area,
            (a - p).cross(b - p).z / area,
        ];
        if w.iter().all(|&x| x > 0.0) {
            return SurfacePoint::new(mesh, f, w).unwrap();
        }
    }
    panic!("{p} is not strictly inside a face");
}

#[test]
fn flat_grid_vectors_leaving_the_square_stop_on_the_boundary_with_hit_boundary() {
    for name in ["flat_grid.obj", "flat_grid_jittered.obj"] {
        let (soup, mesh, geom) = fixture_soup(name);
        let pos = soup.positions();
        let mut rng = SplitMix64::new(5);
        let mut worst: f64 = 0.0;
        for i in 0..1000 {
            let start = rng.any_point(&mesh, i);
            let s = start.position(&mesh, &pos);
            let phi = rng.range(0.0, TAU);
            let unit = [phi.cos(), phi.sin()];
            let d = flat_frame_to_3d(&mesh, &geom, &pos, &start, unit);
            let room = distance_to_square_boundary(s, d);
            if !(room > 1e-3) {
                continue;
            }
            let r = room + rng.range(0.01, 1.0);
            let trace = exp_map(&mesh, &geom, &start, [r * unit[0], r * unit[1]]);
            let what = format!("{name} case {i} from {start:?}");
            assert!(trace.hit_boundary, "{what}");
            assert!(trace.length < r, "{what}");
            let lerr = (trace.length - room).abs();
            let got = trace.end.position(&mesh, &pos);
            let perr = (got - (s + room * d)).length();
            worst = worst.max(lerr).max(perr);
            assert!(
                lerr <= 1e-12 && perr <= 1e-12,
                "{what}: {lerr:.2e} {perr:.2e}"
            );
            assert_valid_point(&mesh, &trace.end, &what);
            // The end lies on a boundary edge or at a boundary vertex.
            match trace.end.location(&mesh) {
                Location::Edge(h, _) => assert!(mesh.twin(h).is_none(), "{what}"),
                Location::Vertex(v) => assert!(mesh.is_boundary_vertex(v), "{what}"),
                Location::Face(..) => panic!("{what}: ended inside a face"),
            }
            let end_dir = flat_frame_to_3d(&mesh, &geom, &pos, &trace.end, trace.end_direction);
            assert!((end_dir - d).length() <= 1e-12, "{what}: end direction");
        }
        eprintln!("{name}: worst boundary stop error {worst:.2e}");
    }

    let (soup, mesh, geom) = fixture_soup("flat_grid.obj");
    let pos = soup.positions();
    // Aimed exactly at the corner (1, 1): stops at the vertex, with the vertex frame.
    let start = locate_flat(&mesh, &pos, DVec3::new(0.61, 0.52, 0.0));
    let corner = VertexId(16 * 17 + 16);
    let d = (pos[corner.idx()] - start.position(&mesh, &pos)).normalize();
    let f = flat_frame_from_3d(&mesh, &geom, &pos, &start, d);
    let trace = exp_map(&mesh, &geom, &start, [f[0], f[1]]);
    assert!(trace.hit_boundary);
    assert_eq!(trace.end.as_vertex(&mesh), Some(corner));
    assert!(matches!(
        trace.end.tangent_frame(&mesh, &geom),
        TangentFrame::Vertex { .. }
    ));
    let end_dir = flat_frame_to_3d(&mesh, &geom, &pos, &trace.end, trace.end_direction);
    assert!(
        (end_dir - d).length() <= 1e-12,
        "corner end direction {end_dir} vs {d}"
    );
    assert!((trace.length - (0.39f64.powi(2) + 0.48f64.powi(2)).sqrt()).abs() < 1e-12);

    // From a boundary edge point or a boundary vertex, pointing out: no move at all.
    let bottom = mesh
        .halfedges()
        .find(|&h| mesh.twin(h).is_none() && pos[mesh.tail(h).idx()].y == 0.0)
        .unwrap();
    let on_edge = SurfacePoint::on_edge(bottom, 0.3);
    let out = flat_frame_from_3d(&mesh, &geom, &pos, &on_edge, DVec3::new(0.3, -1.0, 0.0));
    let trace = exp_map(&mesh, &geom, &on_edge, out);
    assert!(trace.hit_boundary && trace.length == 0.0 && trace.end == on_edge);
    let side = SurfacePoint::at_vertex(&mesh, VertexId(5)).unwrap(); // (5/16, 0)
    let out = flat_frame_from_3d(&mesh, &geom, &pos, &side, DVec3::new(0.2, -1.0, 0.0));
    let trace = exp_map(&mesh, &geom, &side, out);
    assert!(trace.hit_boundary && trace.length == 0.0 && trace.end == side);
    // Along the boundary from a boundary vertex: runs along the boundary edge and stops at
    // the next (boundary) vertex.
    let along = flat_frame_from_3d(&mesh, &geom, &pos, &side, DVec3::new(0.5, 0.0, 0.0));
    let trace = exp_map(&mesh, &geom, &side, along);
    assert!(trace.hit_boundary);
    assert_eq!(trace.end.as_vertex(&mesh), Some(VertexId(6)));
    assert!((trace.length - 1.0 / 16.0).abs() < 1e-15);
    // The other way: frame angle π = the vertex's angle sum, along the last boundary edge.
    let trace = exp_map(&mesh, &geom, &side, [-0.5, 0.0]);
    assert!(trace.hit_boundary);
    assert_eq!(trace.end.as_vertex(&mesh), Some(VertexId(4)));
    assert!((trace.length - 1.0 / 16.0).abs() < 1e-15);
    // From a boundary edge point along the edge, either way, with the direction off the
    // edge by rounding only: reaches the edge's end vertex and stops there.
    for (sign, tip) in [(1.0, mesh.tip(bottom)), (-1.0, mesh.tail(bottom))] {
        let e = pos[mesh.tip(bottom).idx()] - pos[mesh.tail(bottom).idx()];
        for wobble in [0.0, 1e-17, -1e-17] {
            let d = sign * e.normalize() + DVec3::new(0.0, wobble, 0.0);
            let v = flat_frame_from_3d(&mesh, &geom, &pos, &on_edge, d);
            let trace = exp_map(&mesh, &geom, &on_edge, v);
            assert!(
                trace.hit_boundary,
                "along the boundary edge ({sign}, {wobble})"
            );
            assert_eq!(trace.end.as_vertex(&mesh), Some(tip), "({sign}, {wobble})");
            let want = if sign > 0.0 { 0.7 } else { 0.3 } * e.length();
            assert!((trace.length - want).abs() < 1e-15, "({sign}, {wobble})");
        }
    }
}

#[test]
fn degenerate_inputs_return_the_start_without_panicking() {
    let (mesh, geom) = fixture("icosphere.obj");
    let p = SurfacePoint::new(&mesh, FaceId(3), [0.2, 0.3, 0.5]).unwrap();
    for v in [
        [0.0, 0.0],
        [f64::NAN, 1.0],
        [1.0, f64::INFINITY],
        [f64::MAX, f64::MAX],
    ] {
        let t = exp_map(&mesh, &geom, &p, v);
        assert_eq!((t.end, t.length, t.path.len()), (p, 0.0, 1), "{v:?}");
        assert!(!t.hit_boundary && !t.through_vertex);
        assert_eq!(t.transport([0.3, -0.4]), [0.3, -0.4]);
    }
    let bad = [
        SurfacePoint {
            face: FaceId(99_999),
            bary: [1.0, 0.0, 0.0],
        },
        SurfacePoint {
            face: FaceId(0),
            bary: [f64::NAN, 0.5, 0.5],
        },
        SurfacePoint {
            face: FaceId(0),
            bary: [-0.5, 0.5, 1.0],
        },
        SurfacePoint {
            face: FaceId(0),
            bary: [0.0, 0.0, 0.0],
        },
    ];
    for b in bad {
        let t = exp_map(&mesh, &geom, &b, [0.1, 0.0]);
        assert_eq!(t.length, 0.0);
        assert_eq!(t.end.face, b.face);
        assert_eq!(t.end.bary.map(f64::to_bits), b.bary.map(f64::to_bits));
        assert_eq!(t.path.len(), 1);
    }
    // A very long trace on a closed mesh finishes and keeps its length.
    let t = exp_map(&mesh, &geom, &p, [300.0, 1.0]);
    assert!(!t.hit_boundary);
    assert!(
        (t.length - 300.0f64.hypot(1.0)).abs() < 1e-9,
        "{}",
        t.length
    );
}

// ---------------------------------------------------------------------------------------
// Developable surfaces: cylinder and cone, compared with their unrolled planes.
// ---------------------------------------------------------------------------------------

const AROUND: usize = 32;

/// Cylinder positions from the fixture's formula: vertex j*32+k is
/// (cos(2πk/32), sin(2πk/32), 2j/16).
fn cylinder_exact(n_vertices: usize) -> Vec<DVec3> {
    (0..n_vertices)
        .map(|v| {
            let (j, k) = (v / AROUND, v % AROUND);
            let t = TAU * k as f64 / AROUND as f64;
            DVec3::new(t.cos(), t.sin(), 2.0 * j as f64 / 16.0)
        })
        .collect()
}

/// Cone positions from the fixture's formula: vertex j*32+k (j < 16) is
/// ((1-j/16)cos(2πk/32), (1-j/16)sin(2πk/32), j/16); the last vertex is the apex (0,0,1).
fn cone_exact(n_vertices: usize) -> Vec<DVec3> {
    (0..n_vertices)
        .map(|v| {
            if v == n_vertices - 1 {
                return DVec3::new(0.0, 0.0, 1.0);
            }
            let (j, k) = (v / AROUND, v % AROUND);
            let t = TAU * k as f64 / AROUND as f64;
            let r = 1.0 - j as f64 / 16.0;
            DVec3::new(r * t.cos(), r * t.sin(), j as f64 / 16.0)
        })
        .collect()
}

/// An unrolling of a developable fixture: each vertex's place in the plane, per face (the
/// seam k = 31 | 0 is unrolled as k = 31 | 32), and the way back to 3D.
trait Unrolled {
    /// The three corners of `f` in the plane.
    fn corners(&self, mesh: &Mesh, f: FaceId) -> [DVec2; 3];
    /// The surface point (3D) at plane point `q` (any unrolled copy).
    fn to_3d(&self, q: DVec2) -> DVec3;

    /// `p` in the plane.
    fn point(&self, mesh: &Mesh, p: &SurfacePoint) -> DVec2 {
        let c = self.corners(mesh, p.face);
        c[0] * p.bary[0] + c[1] * p.bary[1] + c[2] * p.bary[2]
    }
    /// Rotation angle from `f`'s layout frame to the plane (the layout's x axis runs from
    /// corner 0 to corner 1).
    fn layout_rotation(&self, mesh: &Mesh, f: FaceId) -> f64 {
        let c = self.corners(mesh, f);
        let e = c[1] - c[0];
        assert!(
            (c[1] - c[0]).perp_dot(c[2] - c[0]) > 0.0,
            "unrolling flips face {f}"
        );
        e.y.atan2(e.x)
    }
}

/// Polar angle in [0, 2π) (the unrolled cone occupies angles [0, Θ), Θ < 2π).
fn polar_angle(q: DVec2) -> f64 {
    let a = q.y.atan2(q.x);
    if a < 0.0 { a + TAU } else { a }
}

fn rotate(v: DVec2, a: f64) -> DVec2 {
    DVec2::from_angle(a).rotate(v)
}

/// Cylinder unrolled: vertex (j, k) at (k·chord, 2j/16).
struct Cylinder {
    chord: f64,
}

impl Unrolled for Cylinder {
    fn corners(&self, mesh: &Mesh, f: FaceId) -> [DVec2; 3] {
        let vs = mesh
            .face_vertices(f)
            .map(|v| (v.idx() / AROUND, v.idx() % AROUND));
        let wrap = vs.iter().any(|v| v.1 == AROUND - 1) && vs.iter().any(|v| v.1 == 0);
        vs.map(|(j, k)| {
            let k = if wrap && k == 0 { AROUND } else { k };
            DVec2::new(k as f64 * self.chord, 2.0 * j as f64 / 16.0)
        })
    }
    fn to_3d(&self, q: DVec2) -> DVec3 {
        let u = q.x / self.chord;
        let k = u.floor();
        let frac = u - k;
        let k = k.rem_euclid(AROUND as f64);
        let a0 = TAU * k / AROUND as f64;
        let a1 = TAU * (k + 1.0) / AROUND as f64;
        let p =
            (1.0 - frac) * DVec2::new(a0.cos(), a0.sin()) + frac * DVec2::new(a1.cos(), a1.sin());
        DVec3::new(p.x, p.y, q.y)
    }
}

/// Cone unrolled about the apex: vertex (j, k) at radius (1-j/16)√2, angle k·γ, where γ
/// is the angle at the apex between rulings k and k+1; the apex at the origin.
struct Cone {
    gamma: f64,
    apex: usize,
}

impl Cone {
    fn new(n_vertices: usize) -> Self {
        let c = (TAU / AROUND as f64).cos();
        Cone {
            gamma: ((c + 1.0) / 2.0).acos(),
            apex: n_vertices - 1,
        }
    }
    fn total(&self) -> f64 {
        AROUND as f64 * self.gamma
    }
    /// 3D point at unrolled radius `r` and (unwrapped) angle `psi`.
    fn polar_to_3d(&self, r: f64, psi: f64) -> DVec3 {
        let psi = psi.rem_euclid(self.total());
        let k = (psi / self.gamma).floor().min(AROUND as f64 - 1.0);
        let lambda = psi - k * self.gamma;
        let s2 = 2f64.sqrt();
        let b = r * lambda.sin() / (s2 * self.gamma.sin());
        let a = (r * lambda.cos() - b * s2 * self.gamma.cos()) / s2;
        let ruling = |k: f64| {
            let t = TAU * k / AROUND as f64;
            DVec3::new(t.cos(), t.sin(), -1.0)
        };
        DVec3::new(0.0, 0.0, 1.0) + a * ruling(k) + b * ruling(k + 1.0)
    }
}

impl Unrolled for Cone {
    fn corners(&self, mesh: &Mesh, f: FaceId) -> [DVec2; 3] {
        let ks: Vec<usize> = mesh
            .face_vertices(f)
            .iter()
            .filter(|v| v.idx() != self.apex)
            .map(|v| v.idx() % AROUND)
            .collect();
        let wrap = ks.contains(&(AROUND - 1)) && ks.contains(&0);
        mesh.face_vertices(f).map(|v| {
            if v.idx() == self.apex {
                return DVec2::ZERO;
            }
            let (j, k) = (v.idx() / AROUND, v.idx() % AROUND);
            let k = if wrap && k == 0 { AROUND } else { k };
            let r = (1.0 - j as f64 / 16.0) * 2f64.sqrt();
            r * DVec2::from_angle(k as f64 * self.gamma)
        })
    }
    fn to_3d(&self, q: DVec2) -> DVec3 {
        self.polar_to_3d(q.length(), polar_angle(q))
    }
}

/// Traces `v` (plane vector) from face point `start` and compares the end with the
/// unrolled straight line; returns the position error.
fn unrolled_line_error(
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
    pos: &[DVec3],
    plane: &impl Unrolled,
    start: &SurfacePoint,
    v_plane: DVec2,
    want_end: DVec3,
) -> (Trace, f64) {
    let rot = plane.layout_rotation(mesh, start.face);
    let v = rotate(v_plane, -rot);
    let trace = exp_map(mesh, geom, start, [v.x, v.y]);
    let err = (trace.end.position(mesh, pos) - want_end).length();
    (trace, err)
}

fn check_cylinder_helices(pos: &[DVec3], mesh: &Mesh, geom: &IntrinsicGeometry, tol: f64) -> f64 {
    let plane = Cylinder {
        chord: 2.0 * (PI / AROUND as f64).sin(),
    };
    let edge = geom.mean_edge_length();
    let mut rng = SplitMix64::new(23);
    let mut worst: f64 = 0.0;
    let mut cases = 0;
    while cases < 500 {
        let start = rng.face_point(mesh);
        let q0 = plane.point(mesh, &start);
        // Helices: any slope, up to about 1.3 turns around, staying within 0 < z < 2.
        let phi = rng.range(0.0, TAU);
        let dir = DVec2::from_angle(phi);
        let r = rng.range(0.1, 8.0);
        let z1 = q0.y + r * dir.y;
        if !(0.02..1.98).contains(&z1) {
            continue;
        }
        cases += 1;
        let want = plane.to_3d(q0 + r * dir);
        let (trace, err) = unrolled_line_error(mesh, geom, pos, &plane, &start, r * dir, want);
        let what = format!("helix {cases} from {start:?}, plane vector {}", r * dir);
        assert!(!trace.hit_boundary, "{what}");
        assert!(!trace.through_vertex, "{what}: passed a vertex");
        assert!(
            (trace.length - r).abs() <= 1e-12 * r,
            "{what}: length {}",
            trace.length
        );
        worst = worst.max(err / edge);
        assert!(err <= tol * edge, "{what}: end error {err:.2e}");
        // Transport and end direction: constant vectors of the plane.
        let rot_end = plane.layout_rotation(mesh, trace.end.face);
        let e = rotate(DVec2::from(trace.end_direction), rot_end);
        assert!(
            (e - dir).length() <= tol,
            "{what}: end direction {e} vs {dir}"
        );
        let u = DVec2::new(0.3, -1.2);
        let u_start = rotate(u, -plane.layout_rotation(mesh, start.face));
        let moved = rotate(DVec2::from(trace.transport(u_start.to_array())), rot_end);
        assert!(
            (moved - u).length() <= tol * u.length(),
            "{what}: transport {moved}"
        );
    }
    worst
}

#[test]
fn cylinder_helices_match_the_unrolled_cylinder_to_1e12_edge() {
    let (soup, mesh, _) = fixture_soup("cylinder.obj");
    let pos = cylinder_exact(mesh.n_vertices());
    for (a, b) in pos.iter().zip(soup.positions()) {
        assert!(
            (*a - b).length() < 1e-12,
            "formula does not match the fixture"
        );
    }
    let geom = IntrinsicGeometry::from_positions(&mesh, &pos).unwrap();
    let worst = check_cylinder_helices(&pos, &mesh, &geom, 1e-12);
    eprintln!("cylinder (unrounded positions): worst end error {worst:.2e} edge");
}

#[test]
fn cylinder_fixture_as_stored_matches_the_unrolled_cylinder_to_its_rounding() {
    // The stored coordinates are rounded to 12 decimals: edge lengths err by up to ~1e-12
    // (relative ~1e-11) and vertices carry angle defects of that order, which a long helix
    // integrates into end errors of order 1e-11 edge (measured: about 1.1e-11). The bound
    // below is the rounding's, not the tracer's, precision.
    let (soup, mesh, geom) = fixture_soup("cylinder.obj");
    let worst = check_cylinder_helices(&soup.positions(), &mesh, &geom, 1e-9);
    eprintln!("cylinder (stored, rounded positions): worst end error {worst:.2e} edge");
}

fn check_cone(
    pos: &[DVec3],
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
    tol: f64,
    far_aim: bool,
) -> [f64; 3] {
    let plane = Cone::new(mesh.n_vertices());
    let apex = VertexId(plane.apex as u32);
    let edge = geom.mean_edge_length();
    assert!((geom.angle_sum(apex) - plane.total()).abs() < 1e3 * tol);
    let mut rng = SplitMix64::new(31);
    let mut worst = [0.0f64; 3];

    // 1. From the apex, in its rescaled polar frame: frame angle phi is the actual angle
    // phi / scale from the first outgoing half-edge, scale = 2π / angle sum.
    let start = SurfacePoint::at_vertex(mesh, apex).unwrap();
    let TangentFrame::Vertex { scale, .. } = start.tangent_frame(mesh, geom) else {
        panic!("the apex has a vertex frame");
    };
    assert!((scale - TAU / plane.total()).abs() < 1e3 * tol);
    let h0 = mesh.vertex_halfedge(apex).unwrap();
    let psi0 = (mesh.tip(h0).idx() % AROUND) as f64 * plane.gamma;
    for i in 0..300 {
        let phi = if i < 8 {
            // Frame angle iπ/4 is the actual angle iΘ/8: exactly along every fourth ruling
            // (edge out of the apex), through the ring vertices on it.
            i as f64 * PI / 4.0
        } else if i < 16 {
            // Halfway between two rulings.
            (i - 8) as f64 * PI / 4.0 + PI / 64.0
        } else {
            rng.range(0.0, TAU)
        };
        let r = rng.range(0.05, 1.3);
        let trace = exp_map(mesh, geom, &start, [r * phi.cos(), r * phi.sin()]);
        let want = plane.polar_to_3d(r, psi0 + phi / scale);
        let err = (trace.end.position(mesh, pos) - want).length();
        worst[0] = worst[0].max(err / edge);
        assert!(!trace.hit_boundary, "apex ray {i}");
        assert!((trace.length - r).abs() <= 1e-12 * r, "apex ray {i}");
        assert!(
            err <= tol * edge,
            "apex ray {i} at frame angle {phi}: end error {err:.2e}"
        );
        // Transport: the angle to the ray is kept; in the plane the ray is straight.
        let e = rotate(
            DVec2::from(trace.end_direction),
            plane.layout_rotation(mesh, trace.end.face),
        );
        let q_end = plane.point(mesh, &trace.end);
        assert!(
            (e - q_end.normalize()).length() <= tol,
            "apex ray {i}: end direction"
        );
    }

    // 2. Lines around the apex from face points: passing it at distance 0.02..0.2 on
    // either side and sweeping up to about 2.9 rad, across the seam.
    let mut cases = 0;
    while cases < 300 {
        let start = rng.face_point(mesh);
        let q0 = plane.point(mesh, &start);
        let r0 = q0.length();
        if !(0.15..0.8).contains(&r0) {
            continue;
        }
        cases += 1;
        let miss =
            rng.range(0.02, 0.2).min(0.9 * r0) * if rng.next_f64() < 0.5 { 1.0 } else { -1.0 };
        // Direction: toward the point at distance |miss| from the apex beside it.
        let towards = -q0 / r0;
        let ang = (miss / r0).asin();
        let dir = rotate(towards, ang);
        let length = rng.range(1.0, 2.0) * r0 * ang.cos();
        let q1 = q0 + length * dir;
        let sweep = q0.perp_dot(q1).atan2(q0.dot(q1));
        let want = plane.polar_to_3d(q1.length(), polar_angle(q0) + sweep);
        let (trace, err) = unrolled_line_error(mesh, geom, pos, &plane, &start, length * dir, want);
        worst[1] = worst[1].max(err / edge);
        let what = format!("line {cases} from {start:?} missing the apex by {miss}");
        assert!(!trace.hit_boundary, "{what}");
        assert!((trace.length - length).abs() <= 1e-12 * length, "{what}");
        assert!(err <= tol * edge, "{what}: end error {err:.2e}");
    }

    // 3. Straight at the apex from a face point: Polthier–Schmies leaves at half the angle
    // sum from the back-direction, i.e. straight on in the unrolled plane, turned by Θ/2.
    // Aimed from afar through the unrolled plane (`far_aim`; on the rounded fixture such a
    // ray misses the apex by about 1e-12, more than the snapping distance), and from
    // inside the apex's faces aimed with the face's own layout.
    for i in 0..100 {
        let far = i % 2 == 0;
        if far && !far_aim {
            continue;
        }
        let (start, v) = if far {
            let p = loop {
                let p = rng.face_point(mesh);
                if (0.15..1.0).contains(&plane.point(mesh, &p).length()) {
                    break p;
                }
            };
            let q0 = plane.point(mesh, &p);
            let d = rotate(-q0.normalize(), -plane.layout_rotation(mesh, p.face));
            (p, d)
        } else {
            let h = mesh
                .outgoing(apex)
                .nth(rng.index(mesh.valence(apex)))
                .unwrap();
            let (a, b) = (rng.range(0.05, 0.9), rng.next_f64());
            let mut bary = [0.0; 3];
            bary[h.corner()] = 1.0 - a;
            bary[(h.corner() + 1) % 3] = a * b;
            bary[(h.corner() + 2) % 3] = a * (1.0 - b);
            let p = SurfacePoint::new(mesh, h.face(), bary).unwrap();
            let layout = geom.face_layout(mesh, h.face());
            let at: DVec2 = (0..3).map(|c| bary[c] * DVec2::from(layout[c])).sum();
            (p, (DVec2::from(layout[h.corner()]) - at).normalize())
        };
        let q0 = plane.point(mesh, &start);
        let r0 = q0.length();
        let length = r0 + rng.range(0.05, 0.3);
        let want = plane.polar_to_3d(length - r0, polar_angle(q0) + plane.total() / 2.0);
        let trace = exp_map(mesh, geom, &start, (length * v).to_array());
        let err = (trace.end.position(mesh, pos) - want).length();
        worst[2] = worst[2].max(err / edge);
        let what = format!("ray {i} at the apex (from afar: {far})");
        assert!(trace.through_vertex, "{what}");
        assert!(
            trace.path.iter().any(|p| p.as_vertex(mesh) == Some(apex)),
            "{what}"
        );
        assert!((trace.length - length).abs() <= 1e-12 * length, "{what}");
        assert!(err <= tol * edge, "{what}: end error {err:.2e}");
    }
    worst
}

#[test]
fn cone_apex_starts_with_rescaled_angles_and_lines_around_and_through_the_apex_match_the_unrolled_cone()
 {
    let (soup, mesh, _) = fixture_soup("cone.obj");
    let pos = cone_exact(mesh.n_vertices());
    for (a, b) in pos.iter().zip(soup.positions()) {
        assert!(
            (*a - b).length() < 1e-12,
            "formula does not match the fixture"
        );
    }
    let geom = IntrinsicGeometry::from_positions(&mesh, &pos).unwrap();
    let [apex, around, through] = check_cone(&pos, &mesh, &geom, 1e-12, true);
    eprintln!(
        "cone (unrounded positions): worst end error / edge: from the apex {apex:.2e}, around it {around:.2e}, through it {through:.2e}"
    );
}

#[test]
fn cone_fixture_as_stored_matches_the_unrolled_cone_to_its_rounding() {
    // As for the cylinder: the rounded coordinates bound the agreement (measured: about
    // 7e-11 edge for lines around the apex), and rays are aimed at the apex only from
    // inside its faces.
    let (soup, mesh, geom) = fixture_soup("cone.obj");
    let [apex, around, through] = check_cone(&soup.positions(), &mesh, &geom, 1e-9, false);
    eprintln!(
        "cone (stored, rounded positions): worst end error / edge: from the apex {apex:.2e}, around it {around:.2e}, through it {through:.2e}"
    );
}

// ---------------------------------------------------------------------------------------
// Icosphere: a closed curved mesh.
// ---------------------------------------------------------------------------------------

#[test]
fn icosphere_random_traces_have_exact_length_valid_ends_unit_directions_and_retrace_back() {
    let (soup, mesh, geom) = fixture_soup("icosphere.obj");
    let pos = soup.positions();
    let edge = geom.mean_edge_length();
    let mut rng = SplitMix64::new(3);
    let (mut worst_len, mut worst_unit, mut worst_back) = (0.0f64, 0.0f64, 0.0f64);
    let mut crossings = 0;
    let mut through = 0;
    let n = 3000;
    for i in 0..n {
        let start = rng.any_point(&mesh, i);
        let phi = rng.range(0.0, TAU);
        let r = rng.range(0.0, 5.0) * edge;
        let v = [r * phi.cos(), r * phi.sin()];
        let trace = exp_map(&mesh, &geom, &start, v);
        let what = format!("case {i} from {start:?} along {v:?}");
        assert!(!trace.hit_boundary, "{what}");
        let lerr = (trace.length - len(v)).abs() / len(v);
        worst_len = worst_len.max(lerr);
        assert!(
            lerr <= 1e-12,
            "{what}: length {} vs {}",
            trace.length,
            len(v)
        );
        assert_valid_point(&mesh, &trace.end, &what);
        for p in &trace.path {
            assert_valid_point(&mesh, p, &what);
        }
        let uerr = (len(trace.end_direction) - 1.0).abs();
        worst_unit = worst_unit.max(uerr);
        assert!(
            uerr <= 1e-14,
            "{what}: |end direction| = {}",
            len(trace.end_direction)
        );
        let u = trace.transport([0.7, -0.2]);
        assert!((len(u) - len([0.7, -0.2])).abs() < 1e-14, "{what}");
        crossings += trace.path.len() - 2;
        through += usize::from(trace.through_vertex);
        // Tracing back from the end along the reversed end direction returns to the start.
        let back = [-r * trace.end_direction[0], -r * trace.end_direction[1]];
        let retrace = exp_map(&mesh, &geom, &trace.end, back);
        let err = (retrace.end.position(&mesh, &pos) - start.position(&mesh, &pos)).length();
        worst_back = worst_back.max(err / edge);
        assert!(
            err <= 1e-9 * edge,
            "{what}: retrace misses the start by {err:.2e}"
        );
    }
    eprintln!(
        "icosphere: {n} traces, {:.1} crossings on average, {through} through a vertex; worst length error {worst_len:.2e}, |end direction| - 1 {worst_unit:.2e}, retrace error {worst_back:.2e} edge",
        crossings as f64 / n as f64
    );
}

// ---------------------------------------------------------------------------------------
// A saddle vertex, given by edge lengths alone.
// ---------------------------------------------------------------------------------------

/// Polar coordinates (actual angle from the first outgoing half-edge, distance) of a point
/// of a face around `v`, from the face's layout.
fn polar_around(
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
    v: VertexId,
    p: &SurfacePoint,
) -> (f64, f64) {
    let c = mesh
        .face_vertices(p.face)
        .iter()
        .position(|&w| w == v)
        .expect("the point's face touches the vertex");
    let layout = geom.face_layout(mesh, p.face).map(DVec2::from);
    let x: DVec2 = (0..3).map(|i| p.bary[i] * layout[i]).sum();
    let rel = x - layout[c];
    let u = layout[(c + 1) % 3] - layout[c];
    let angle = u.perp_dot(rel).atan2(u.dot(rel));
    (
        geom.corner_start(mesh, p.face.halfedge(c)) + angle,
        rel.length(),
    )
}

#[test]
fn saddle_vertex_of_seven_equilateral_triangles_turns_rays_by_half_its_angle_sum() {
    // Seven unit equilateral triangles around vertex 0: angle sum 7π/3 > 2π.
    let faces: Vec<[u32; 3]> = (1..=7).map(|i| [0, i, i % 7 + 1]).collect();
    let mesh = Mesh::from_triangles(8, &faces).unwrap();
    let geom = IntrinsicGeometry::from_edge_lengths(&mesh, vec![1.0; mesh.n_edges()]).unwrap();
    let center = VertexId(0);
    let total = geom.angle_sum(center);
    assert!((total - 7.0 * PI / 3.0).abs() < 1e-14 && geom.is_saddle(&mesh, center));
    let wrap = |a: f64| {
        let d = a.rem_euclid(total);
        d.min(total - d)
    };
    let mut rng = SplitMix64::new(41);
    let mut worst: f64 = 0.0;
    // From a face point straight at the centre and on: leaves at back-direction + Θ/2.
    for i in 0..200 {
        let f = FaceId(rng.index(7) as u32);
        let (a, b) = (rng.range(0.1, 0.6), rng.next_f64());
        let start = SurfacePoint::new(&mesh, f, [1.0 - a, a * b, a * (1.0 - b)]).unwrap();
        let (beta, r0) = polar_around(&mesh, &geom, center, &start);
        let layout = geom.face_layout(&mesh, f).map(DVec2::from);
        let x: DVec2 = (0..3).map(|k| start.bary[k] * layout[k]).sum();
        let beyond = rng.range(0.05, 0.8);
        let v = (layout[0] - x).normalize() * (r0 + beyond);
        let trace = exp_map(&mesh, &geom, &start, v.to_array());
        assert!(trace.through_vertex && !trace.hit_boundary, "ray {i}");
        assert!((trace.length - (r0 + beyond)).abs() < 1e-14, "ray {i}");
        let (angle, radius) = polar_around(&mesh, &geom, center, &trace.end);
        let err = wrap(angle - (beta + total / 2.0)).max((radius - beyond).abs());
        worst = worst.max(err);
        assert!(
            err < 1e-12,
            "ray {i}: end at angle {angle}, radius {radius}; want {}, {beyond}",
            beta + total / 2.0
        );
    }
    // From the centre, in its rescaled frame (scale 2π/Θ < 1): frame angle φ is the actual
    // angle φ/scale.
    let start = SurfacePoint::at_vertex(&mesh, center).unwrap();
    let scale = geom.angle_scale(&mesh, center);
    for i in 0..200 {
        let phi = rng.range(0.0, TAU);
        let r = rng.range(0.05, 0.8);
        let trace = exp_map(&mesh, &geom, &start, [r * phi.cos(), r * phi.sin()]);
        let (angle, radius) = polar_around(&mesh, &geom, center, &trace.end);
        let err = wrap(angle - phi / scale).max((radius - r).abs());
        worst = worst.max(err);
        assert!(err < 1e-12, "ray {i} from the centre at frame angle {phi}");
    }
    eprintln!("saddle: worst end error {worst:.2e}");
}

// ---------------------------------------------------------------------------------------
// Every other fixture: invariants only.
// ---------------------------------------------------------------------------------------

#[test]
fn random_traces_on_every_fixture_keep_their_invariants() {
    for name in [
        "l_shape.obj",
        "uv_sphere.obj",
        "torus.obj",
        "double_torus.obj",
        "genus3.obj",
        "spring.obj",
    ] {
        let (mesh, geom) = fixture(name);
        let edge = geom.mean_edge_length();
        let mut rng = SplitMix64::new(97);
        let (mut traces, mut through, mut boundary) = (0, 0, 0);
        for i in 0..1500 {
            let start = rng.any_point(&mesh, i);
            // Every tenth vertex start leaves exactly along an edge (frame angle of an
            // outgoing half-edge), passing through the vertex at its far end.
            let phi = match start.as_vertex(&mesh) {
                Some(v) if i % 10 == 2 => {
                    let h = mesh
                        .outgoing(v)
                        .nth(rng.index(mesh.outgoing(v).count()))
                        .unwrap();
                    geom.corner_start(&mesh, h) * geom.angle_scale(&mesh, v)
                }
                _ => rng.range(0.0, TAU),
            };
            let r = rng.range(0.0, 40.0) * edge;
            let v = [r * phi.cos(), r * phi.sin()];
            let trace = exp_map(&mesh, &geom, &start, v);
            let what = format!("{name} case {i} from {start:?} along {v:?}");
            traces += 1;
            through += usize::from(trace.through_vertex);
            boundary += usize::from(trace.hit_boundary);
            assert_valid_point(&mesh, &trace.end, &what);
            for p in &trace.path {
                assert_valid_point(&mesh, p, &what);
            }
            assert!(
                trace.length <= r * (1.0 + 1e-12),
                "{what}: length {}",
                trace.length
            );
            if !trace.hit_boundary {
                assert!(
                    (trace.length - r).abs() <= 1e-12 * r,
                    "{what}: length {}",
                    trace.length
                );
            }
            assert!((len(trace.end_direction) - 1.0).abs() <= 1e-14, "{what}");
            assert_eq!(trace.path.last(), Some(&trace.end), "{what}");
        }
        eprintln!(
            "{name}: {traces} traces, {through} through a vertex, {boundary} stopped on the boundary"
        );
    }
}

#[test]
fn transport_back_inverts_transport_on_icosphere_traces() {
    let (mesh, geom) = fixture("icosphere.obj");
    let edge = geom.mean_edge_length();
    let mut k = 0u32;
    for f in (0..mesh.n_faces() as u32).step_by(37) {
        k += 1;
        let start = SurfacePoint::new(&mesh, FaceId(f), [0.5, 0.3, 0.2]).unwrap();
        let a = 0.7 * k as f64;
        let t: Trace = exp_map(
            &mesh,
            &geom,
            &start,
            [3.0 * edge * a.cos(), 3.0 * edge * a.sin()],
        );
        for u in [[1.0, 0.0], [0.3, -2.0], [-1.5, 0.25]] {
            let back = t.transport_back(t.transport(u));
            assert!(
                (back[0] - u[0]).hypot(back[1] - u[1]) < 1e-14,
                "{u:?} -> {back:?}"
            );
        }
    }
}
