//! The log map read off the kept windows ([`ich::DistanceField::log`]): on flat meshes it
//! equals Euclidean coordinates in the source's tangent frame; on the cone it equals the
//! unrolled polar angle rescaled by 2π / angle sum.

use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint, VertexId};
use ich::{GeodesicSolver, Options};
use test_support::{SplitMix64, fixture_soup};

fn xy(p: glam::DVec3) -> [f64; 2] {
    [p.x, p.y]
}

/// The expected tangent vector of `q` at source `s` on a flat mesh in the z = 0 plane.
fn flat_expected(
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
    pos: &[glam::DVec3],
    s: &SurfacePoint,
    q: &SurfacePoint,
) -> [f64; 2] {
    let d = xy(q.position(mesh, pos) - s.position(mesh, pos));
    let axis = match s.tangent_frame(mesh, geom) {
        halfedge::TangentFrame::Face(f) => {
            let [a, b, _] = mesh.face_vertices(f);
            xy(pos[b.idx()] - pos[a.idx()])
        }
        halfedge::TangentFrame::Vertex { vertex, .. } => {
            let h = mesh.outgoing(vertex).next().unwrap();
            xy(pos[mesh.tip(h).idx()] - pos[vertex.idx()])
        }
    };
    let n = axis[0].hypot(axis[1]);
    let u = [axis[0] / n, axis[1] / n];
    [d[0] * u[0] + d[1] * u[1], -d[0] * u[1] + d[1] * u[0]]
}

#[test]
fn flat_grid_log_map_is_euclidean_in_the_source_tangent_frame_for_face_edge_and_vertex_sources() {
    for name in ["flat_grid.obj", "flat_grid_jittered.obj"] {
        let (soup, mesh, geom) = fixture_soup(name);
        let pos = soup.positions();
        let edge = geom.mean_edge_length();
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        let mut rng = SplitMix64::new(11);
        let options = Options {
            keep_windows: true,
            ..Options::default()
        };
        let mut worst: f64 = 0.0;
        // An interior vertex, a point on an interior edge, and face points.
        let centre = mesh
            .vertices()
            .filter(|&v| !mesh.is_boundary_vertex(v))
            .min_by(|&a, &b| {
                let da = (pos[a.idx()] - glam::DVec3::new(0.5, 0.5, 0.0)).length();
                let db = (pos[b.idx()] - glam::DVec3::new(0.5, 0.5, 0.0)).length();
                da.total_cmp(&db)
            })
            .unwrap();
        let vsrc = SurfacePoint::at_vertex(&mesh, centre).unwrap();
        let h = mesh.outgoing(centre).next().unwrap();
        let esrc = SurfacePoint::on_edge(h, 0.37);
        let mut sources = vec![vsrc, esrc];
        for _ in 0..3 {
            sources.push(rng.face_point(&mesh));
        }
        for s in &sources {
            let field = solver.solve(&[*s], &options).unwrap();
            for _ in 0..300 {
                let q = rng.face_point(&mesh);
                let got = field.log(&mesh, &geom, &q).unwrap();
                let v = got.vector();
                let want = flat_expected(&mesh, &geom, &pos, s, &q);
                let err = (v[0] - want[0]).hypot(v[1] - want[1]) / edge.max(got.distance);
                worst = worst.max(err);
                assert!(
                    err < 1e-12,
                    "{name}: log {v:?} vs {want:?} (source {s:?}, point {q:?})"
                );
            }
            for vtx in mesh.vertices() {
                let q = SurfacePoint::at_vertex(&mesh, vtx).unwrap();
                if field.distance(vtx) == 0.0 {
                    continue;
                }
                let got = field.log(&mesh, &geom, &q).unwrap().vector();
                let want = flat_expected(&mesh, &geom, &pos, s, &q);
                let err = (got[0] - want[0]).hypot(got[1] - want[1]) / edge;
                assert!(err < 1e-12, "{name}: vertex {vtx}: {got:?} vs {want:?}");
                let a = field.vertex_angle(vtx).unwrap();
                let want_a = want[1].atan2(want[0]);
                let da = (a - want_a).rem_euclid(std::f64::consts::TAU);
                assert!(
                    da.min(std::f64::consts::TAU - da) < 1e-10,
                    "{name}: vertex angle {vtx}"
                );
            }
        }
        eprintln!("{name}: worst log-map error {worst:.2e} (relative to max(d, edge))");
    }
}

#[test]
fn cone_apex_log_map_rescales_the_unrolled_angle_to_a_full_circle() {
    let (soup, mesh, geom) = fixture_soup("cone.obj");
    let pos = soup.positions();
    let apex = VertexId(mesh.n_vertices() as u32 - 1);
    let total = geom.angle_sum(apex);
    let scale = std::f64::consts::TAU / total;
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let options = Options {
        keep_windows: true,
        ..Options::default()
    };
    let s = SurfacePoint::at_vertex(&mesh, apex).unwrap();
    let field = solver.solve(&[s], &options).unwrap();
    // Vertex j*32+k sits on generator k, a straight line through the apex; the triangles
    // between generators k and k+1 are coplanar, so the cone unrolls sector by sector, each
    // of apex angle total/32. The log angle of a point between generators k and k+1 is
    // (actual angle of generator k from the first outgoing half-edge + the planar angle
    // from generator k) * scale.
    let mut out = mesh.outgoing(apex);
    let k0 = mesh.tip(out.next().unwrap()).0 as i64 % 32;
    let k1 = mesh.tip(out.next().unwrap()).0 as i64 % 32;
    let dir: i64 = if (k1 - k0).rem_euclid(32) == 1 { 1 } else { -1 };
    let beta = total / 32.0;
    let apex_p = pos[apex.idx()];
    let generator = |k: i64| {
        let a = 2.0 * std::f64::consts::PI * k as f64 / 32.0;
        glam::DVec3::new(a.cos(), a.sin(), 0.0) - apex_p
    };
    let mut rng = SplitMix64::new(5);
    let mut worst: f64 = 0.0;
    for _ in 0..500 {
        let q = rng.face_point(&mesh);
        let got = field.log(&mesh, &geom, &q).unwrap();
        let ks: Vec<i64> = mesh
            .face_vertices(q.face)
            .iter()
            .filter(|&&v| v != apex)
            .map(|v| v.0 as i64 % 32)
            .collect();
        // The sector's first generator in the ccw order around the apex.
        let lo = if ks.iter().all(|&k| k == ks[0]) {
            ks[0]
        } else {
            let (a, b) = (
                ks.iter().copied().min().unwrap(),
                ks.iter().copied().max().unwrap(),
            );
            let (a, b) = if b - a > 1 { (b, a) } else { (a, b) }; // wrap 31 -> 0
            if dir == 1 { a } else { b }
        };
        let w = q.position(&mesh, &pos) - apex_p;
        let g = generator(lo);
        let planar = g.cross(w).length().atan2(g.dot(w));
        let steps = ((lo - k0) * dir).rem_euclid(32) as f64;
        let want = (steps * beta + planar) * scale;
        let d = (got.angle - want).rem_euclid(std::f64::consts::TAU);
        let err = d.min(std::f64::consts::TAU - d);
        worst = worst.max(err);
        assert!(
            err < 1e-12,
            "log angle {} vs unrolled {want} at {q:?}",
            got.angle
        );
        assert!((got.distance - w.length()).abs() < 1e-12);
    }
    eprintln!("cone apex: worst log-angle error {worst:.2e} rad");
}

/// `FaceLog::log_vector` (a rotation per window and face, no angle) against
/// `FaceLog::log` then `LogQuery::vector` (an angle per point) at random points of every
/// face, for every site whose paths reach the face: the same vector to rounding, on
/// curved meshes with saddles (pseudo-sources) and on the cone (its apex a source vertex).
#[test]
fn log_vector_equals_the_log_query_vector_on_curved_meshes() {
    for name in ["torus.obj", "double_torus.obj", "spring.obj", "cone.obj"] {
        let (mesh, geom) = test_support::fixture(name);
        let edge = geom.mean_edge_length();
        let sites = test_support::uniform_by_area(&mesh, &geom, 40, 7);
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        let options = Options {
            keep_windows: true,
            ..Options::default()
        };
        let field = solver.solve(&sites, &options).unwrap();
        let mut rng = SplitMix64::new(3);
        let (mut worst, mut checked) = (0.0f64, 0usize);
        let mut near = Vec::new();
        for f in mesh.faces() {
            field.face_candidate_sources(&mesh, f, &mut near);
            for &k in &near {
                let view = field.face_log(&mesh, &geom, f, k).unwrap();
                for _ in 0..4 {
                    let (u, v) = (rng.next_f64(), rng.next_f64());
                    let (u, v) = if u + v > 1.0 {
                        (1.0 - u, 1.0 - v)
                    } else {
                        (u, v)
                    };
                    let bary = [1.0 - u - v, u, v];
                    let Some(l) = view.log(&mesh, &geom, bary) else {
                        assert!(view.log_vector(&mesh, &geom, bary).is_none());
                        continue;
                    };
                    let (d, got) = view.log_vector(&mesh, &geom, bary).unwrap();
                    let want = l.vector();
                    assert_eq!(d, l.distance, "{name}: face {f:?} site {k}");
                    worst = worst.max((got[0] - want[0]).hypot(got[1] - want[1]) / edge);
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000, "{name}: only {checked} points checked");
        assert!(
            worst <= 1e-12,
            "{name}: log vectors differ by {worst:e} mean edges"
        );
    }
}
