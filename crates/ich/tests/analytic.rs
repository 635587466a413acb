//! Exactness on analytic cases built from the committed fixtures (flat, cylinder, cone),
//! multi-source labelling, point queries, unreachable components and solver reuse.

mod common;

use common::vertex;
use halfedge::{FaceId, SurfacePoint, VertexId};
use ich::{GeodesicSolver, Options};
use test_support::{SplitMix64, fixture, fixture_soup};

fn assert_close(what: &str, d: f64, want: f64, edge: f64, tol: f64) {
    let scale = want.max(edge);
    assert!(
        (d - want).abs() <= tol * scale,
        "{what}: {d} vs {want} (rel err {:.2e})",
        (d - want).abs() / scale
    );
}

#[test]
fn flat_grids_give_euclidean_distances_from_vertex_edge_and_face_sources() {
    for name in ["flat_grid.obj", "flat_grid_jittered.obj"] {
        let (soup, mesh, geom) = fixture_soup(name);
        let pos = soup.positions();
        let edge = geom.mean_edge_length();
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        let mut rng = SplitMix64::new(7);
        let sources = [
            vertex(&mesh, 0),
            vertex(&mesh, 144),
            vertex(&mesh, 8), // on the boundary
            SurfacePoint::on_edge(halfedge::HalfedgeId(301), 0.37),
            rng.face_point(&mesh),
        ];
        let keep = Options {
            keep_windows: true,
            ..Options::default()
        };
        for s in &sources {
            let field = solver.solve(&[*s], &keep).unwrap();
            let sp = s.position(&mesh, &pos);
            for v in mesh.vertices() {
                let want = pos[v.idx()].distance(sp);
                assert_close(
                    &format!("{name} vertex {v}"),
                    field.distance(v),
                    want,
                    edge,
                    1e-12,
                );
            }
            for _ in 0..200 {
                let p = rng.face_point(&mesh);
                let q = field.query(&mesh, &geom, &p).unwrap();
                let pp = p.position(&mesh, &pos);
                assert_close(
                    &format!("{name} point {p:?}"),
                    q.distance,
                    pp.distance(sp),
                    edge,
                    1e-12,
                );
                // The direction points away from the source: compare in 3D (z = 0 plane).
                let [a, b, _] = mesh.face_vertices(p.face).map(|v| pos[v.idx()]);
                let ex = (b - a).normalize();
                let ey = glam::DVec3::Z.cross(ex);
                let dir = ex * q.direction[0] + ey * q.direction[1];
                let want = (pp - sp).normalize();
                if pp.distance(sp) > 1e-9 {
                    assert!(
                        (dir - want).length() < 1e-9,
                        "{name}: direction {dir} vs {want}"
                    );
                }
            }
        }
    }
}

#[test]
fn multi_source_labels_each_vertex_with_its_nearest_source() {
    let (soup, mesh, geom) = fixture_soup("flat_grid_jittered.obj");
    let pos = soup.positions();
    let edge = geom.mean_edge_length();
    let mut rng = SplitMix64::new(11);
    let sources: Vec<SurfacePoint> = (0..12).map(|_| rng.face_point(&mesh)).collect();
    let sp: Vec<glam::DVec3> = sources.iter().map(|s| s.position(&mesh, &pos)).collect();
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let field = solver.solve(&sources, &Options::default()).unwrap();
    for v in mesh.vertices() {
        let (k, want) = sp
            .iter()
            .map(|s| pos[v.idx()].distance(*s))
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert_close(&format!("vertex {v}"), field.distance(v), want, edge, 1e-12);
        let got = field.nearest_source(v).unwrap();
        let second = pos[v.idx()].distance(sp[got]);
        assert!(
            got == k || (second - want).abs() < 1e-12 * edge,
            "vertex {v}: {got} vs {k}"
        );
    }
}

#[test]
fn cylinder_distances_equal_the_unrolled_strip() {
    let (soup, mesh, geom) = fixture_soup("cylinder.obj");
    let pos = soup.positions();
    let edge = geom.mean_edge_length();
    // Vertex j*32+k is at angle 2πk/32, height 2j/16; the 32-gon unrolls to a strip.
    let chord = pos[0].distance(pos[1]);
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    for src in [0u32, 7 * 32 + 5, 16 * 32 + 31] {
        let field = solver
            .solve(&[vertex(&mesh, src)], &Options::default())
            .unwrap();
        let (k0, z0) = ((src % 32) as f64, pos[src as usize].z);
        for v in mesh.vertices() {
            let (k, z) = ((v.0 % 32) as f64, pos[v.idx()].z);
            let want = [-32.0, 0.0, 32.0]
                .iter()
                .map(|w| (chord * (k - k0 + w)).hypot(z - z0))
                .fold(f64::INFINITY, f64::min);
            assert_close(
                &format!("source {src} vertex {v}"),
                field.distance(v),
                want,
                edge,
                1e-12,
            );
        }
    }
}

#[test]
fn cone_distances_equal_the_unrolled_sector() {
    let (soup, mesh, geom) = fixture_soup("cone.obj");
    let pos = soup.positions();
    let edge = geom.mean_edge_length();
    let apex = VertexId(mesh.n_vertices() as u32 - 1);
    let total = geom.angle_sum(apex);
    assert!(total < 2.0 * std::f64::consts::PI);
    // Vertex j*32+k lies on generator k at distance r from the apex; the cone unrolls to a
    // sector where generator k is at the summed apex angles of the panels before it (about
    // k·Θ/32; the mesh's own angles, since fixture coordinates are rounded to 1e-12).
    let r = |v: VertexId| pos[v.idx()].distance(pos[apex.idx()]);
    let mut generator_angle = vec![0.0; 32];
    let mut acc = 0.0;
    for h in mesh.outgoing(apex) {
        generator_angle[(mesh.tip(h).0 % 32) as usize] = acc;
        acc += geom.corner_angle(h);
    }
    let phi = |v: VertexId| generator_angle[(v.0 % 32) as usize];
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    for src in [apex.0, 8 * 32 + 3, 3 * 32 + 20] {
        let s = VertexId(src);
        let field = solver
            .solve(&[vertex(&mesh, src)], &Options::default())
            .unwrap();
        for v in mesh.vertices() {
            let want = if s == apex {
                r(v)
            } else if v == apex {
                r(s)
            } else {
                let dphi = (phi(v) - phi(s)).abs();
                let dphi = dphi.min(total - dphi);
                if dphi >= std::f64::consts::PI {
                    r(v) + r(s)
                } else {
                    (r(v) * r(v) + r(s) * r(s) - 2.0 * r(v) * r(s) * dphi.cos())
                        .max(0.0)
                        .sqrt()
                }
            };
            // The fixture's coordinates are rounded to 12 decimals, so its panels are not
            // exactly the ideal cone's: the formula is off by up to ~2e-12 absolute.
            assert_close(
                &format!("source {src} vertex {v}"),
                field.distance(v),
                want,
                edge,
                1e-10,
            );
        }
    }
}

#[test]
fn unreachable_component_is_infinite_with_no_source() {
    let (mesh, geom, n) = common::two_flat_grids();
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let field = solver
        .solve(&[vertex(&mesh, 0)], &Options::default())
        .unwrap();
    assert!(field.distance(VertexId(n + 3)).is_infinite());
    assert_eq!(field.nearest_source(VertexId(n + 3)), None);
    assert!(field.distance(VertexId(3)).is_finite());
}

#[test]
fn reused_solver_gives_the_same_field_as_a_fresh_one() {
    let (mesh, geom) = fixture("torus.obj");
    let mut reused = GeodesicSolver::new(&mesh, &geom);
    let _ = reused
        .solve(
            &[vertex(&mesh, 100), vertex(&mesh, 900)],
            &Options::default(),
        )
        .unwrap();
    let a = reused
        .solve(&[vertex(&mesh, 5)], &Options::default())
        .unwrap();
    let b = GeodesicSolver::new(&mesh, &geom)
        .solve(&[vertex(&mesh, 5)], &Options::default())
        .unwrap();
    assert_eq!(a.distances(), b.distances());
}

#[test]
fn face_candidates_agree_with_point_queries_at_every_point_of_the_face() {
    // The per-face evaluator (laid out once) must give, at each point, the nearest
    // source's exact distance as its smallest candidate, one entry per source in order.
    let (mesh, geom) = fixture("torus.obj");
    let sources: Vec<SurfacePoint> = [3, 150, 420, 777]
        .iter()
        .map(|&v| vertex(&mesh, v % mesh.n_vertices() as u32))
        .collect();
    let field = GeodesicSolver::new(&mesh, &geom)
        .solve(
            &sources,
            &Options {
                keep_windows: true,
                ..Options::default()
            },
        )
        .unwrap();
    let mut out = Vec::new();
    let mut one = Vec::new();
    let mut checked = 0;
    for f in mesh.faces() {
        let fc = field.face_candidates(&mesh, &geom, f);
        assert_eq!(fc.face(), f);
        for bary in [
            [0.2, 0.3, 0.5],
            [0.6, 0.2, 0.2],
            [1.0, 0.0, 0.0],
            [0.5, 0.5, 0.0],
        ] {
            fc.candidates(bary, &mut out);
            let p = SurfacePoint { face: f, bary };
            field.candidates(&mesh, &geom, &p, &mut one);
            assert_eq!(out, one, "face {f}");
            let q = field.query(&mesh, &geom, &p).unwrap();
            let best = out.iter().map(|c| c.distance).fold(f64::INFINITY, f64::min);
            assert_eq!(best, q.distance, "face {f} {bary:?}");
            assert!(out.windows(2).all(|w| w[0].source < w[1].source));
            assert!(
                out.iter()
                    .any(|c| c.source == q.source && c.distance == q.distance)
            );
            checked += 1;
        }
    }
    assert!(checked > 1000);
}

#[test]
fn a_radius_limited_run_agrees_with_a_full_one_inside_the_radius() {
    // A run that reaches few vertices stores them sparsely and resets only what it
    // touched; it must answer exactly like a full run inside its radius, before and after
    // other runs on the same solver.
    let (mesh, geom) = fixture("icosphere.obj");
    let edge = geom.mean_edge_length();
    let keep = Options {
        keep_windows: true,
        ..Options::default()
    };
    let src = [vertex(&mesh, 7)];
    let full = GeodesicSolver::new(&mesh, &geom)
        .solve(&src, &keep)
        .unwrap();
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let _ = solver.solve(&[vertex(&mesh, 300)], &keep).unwrap();
    let radius = 3.0 * edge;
    let limited = solver
        .solve(
            &src,
            &Options {
                max_distance: radius,
                ..keep.clone()
            },
        )
        .unwrap();
    let mut inside = 0;
    for v in mesh.vertices() {
        let (a, b) = (full.distance(v), limited.distance(v));
        if a <= radius {
            inside += 1;
            assert_eq!(a, b, "vertex {v}");
            assert_eq!(full.nearest_source(v), limited.nearest_source(v));
            assert_eq!(full.vertex_angle(v), limited.vertex_angle(v), "vertex {v}");
        } else {
            assert!(
                b.is_infinite() || b > radius,
                "vertex {v}: {b} beyond the radius"
            );
        }
        assert_eq!(limited.distances()[v.idx()], b);
    }
    assert!(
        inside >= 10 && inside * 8 < mesh.n_vertices(),
        "{inside} vertices inside"
    );
    // Point queries in faces well inside the radius are the full run's.
    for f in mesh.faces() {
        if mesh
            .face_vertices(f)
            .iter()
            .all(|&v| full.distance(v) <= 0.6 * radius)
        {
            let p = SurfacePoint {
                face: f,
                bary: [0.2, 0.3, 0.5],
            };
            let (a, b) = (
                full.query(&mesh, &geom, &p).unwrap(),
                limited.query(&mesh, &geom, &p).unwrap(),
            );
            assert!((a.distance - b.distance).abs() <= 1e-15 * edge, "face {f}");
        }
    }
    // And the solver is clean afterwards: a full run equals a fresh one.
    let again = solver.solve(&src, &keep).unwrap();
    assert_eq!(again.distances(), full.distances());
}

#[test]
fn radius_limited_runs_on_a_mesh_with_saddles_leave_the_solver_clean() {
    // Arrivals beyond the radius at saddle vertices (pseudo-sources) once left tie records
    // at vertices the run never reached, so the next run read them (a panic, or a wrong
    // shadow). The torus's inner ring is all saddles.
    let (mesh, geom) = fixture("torus.obj");
    let edge = geom.mean_edge_length();
    let solver_pseudo = GeodesicSolver::new(&mesh, &geom);
    assert!(
        mesh.vertices()
            .filter(|&v| solver_pseudo.is_pseudo_source_vertex(v))
            .count()
            > 10
    );
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let full_options = Options::default();
    // Limited runs back to back (large radius first, so later runs have fewer ties), then
    // a full one.
    let n = mesh.n_vertices() as u32;
    for (k, s) in [3u32, 40, 77, 150, 201, 260, 333].into_iter().enumerate() {
        let src = [vertex(&mesh, s % n)];
        let limited = solver
            .solve(
                &src,
                &Options {
                    max_distance: (8.0 - k as f64) * edge,
                    ..Options::default()
                },
            )
            .unwrap();
        let fresh = GeodesicSolver::new(&mesh, &geom)
            .solve(&src, &full_options)
            .unwrap();
        for v in mesh.vertices() {
            let d = limited.distance(v);
            if d.is_finite() {
                assert_eq!(d, fresh.distance(v), "source {s}, vertex {v}");
            }
        }
    }
    let src = [vertex(&mesh, 11)];
    let fresh = GeodesicSolver::new(&mesh, &geom)
        .solve(&src, &full_options)
        .unwrap();
    let reused = solver.solve(&src, &full_options).unwrap();
    assert_eq!(reused.distances(), fresh.distances());
}

#[test]
fn reusing_window_slots_gives_the_same_distances_as_keeping_every_window() {
    // Without kept windows the solver recycles the slots of propagated windows; the
    // arrival directions at pseudo-sources and the one-angle-one-split rule must not read a
    // recycled slot. Sources on saddles and near-flat vertices of a curved mesh exercise
    // both.
    for name in ["torus.obj", "genus3.obj", "icosphere.obj"] {
        let (mesh, geom) = fixture(name);
        let sources: Vec<SurfacePoint> = [0, 17, 123]
            .iter()
            .map(|&v| vertex(&mesh, v % mesh.n_vertices() as u32))
            .collect();
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        let plain = solver.solve(&sources, &Options::default()).unwrap();
        let kept = solver
            .solve(
                &sources,
                &Options {
                    keep_windows: true,
                    ..Options::default()
                },
            )
            .unwrap();
        assert_eq!(plain.distances(), kept.distances(), "{name}");
        assert!(plain.stats.windows_created > 0);
    }
}

#[test]
fn equidistant_vertices_and_adjacent_sources_are_all_reached() {
    // The icosphere is full of exact ties; a queue ordered by distance alone drops them.
    let (mesh, geom) = fixture("icosphere.obj");
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let field = solver
        .solve(&[vertex(&mesh, 0)], &Options::default())
        .unwrap();
    assert!(field.distances().iter().all(|d| d.is_finite()));
    // Symmetry: the antipode of vertex 0 is at the largest distance, below π.
    let max = field.distances().iter().copied().fold(0.0, f64::max);
    assert!(max < std::f64::consts::PI && max > 3.0, "{max}");
    let n0: Vec<VertexId> = mesh.vertex_neighbors(VertexId(0)).collect();
    let field = solver
        .solve(
            &[vertex(&mesh, 0), vertex(&mesh, n0[0].0)],
            &Options::default(),
        )
        .unwrap();
    assert_eq!(field.distance(VertexId(0)), 0.0);
    assert_eq!(field.distance(n0[0]), 0.0);
    assert_eq!(field.nearest_source(n0[0]), Some(1));
    assert!(field.distances().iter().all(|d| d.is_finite()));
}

#[test]
fn invalid_sources_options_and_targets_are_typed_errors_with_their_cause() {
    use halfedge::PointProblem;
    use ich::Error;
    use std::error::Error as _;
    let (mesh, geom) = fixture("flat_grid.obj");
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    assert_eq!(
        solver.solve(&[], &Options::default()).unwrap_err(),
        Error::NoSources
    );
    let bad = SurfacePoint {
        face: FaceId(99_999),
        bary: [1.0, 0.0, 0.0],
    };
    let e = solver
        .solve(&[vertex(&mesh, 0), bad], &Options::default())
        .unwrap_err();
    match &e {
        Error::InvalidSource {
            index: 1,
            source:
                halfedge::Error::InvalidSurfacePoint {
                    face: 99_999,
                    problem: PointProblem::NoSuchFace { faces },
                },
        } => assert_eq!(*faces, mesh.n_faces()),
        other => panic!("{other:?}"),
    }
    // The cause is reachable as the error's source, and is not repeated in its message.
    assert_eq!(e.to_string(), "source 1");
    let cause = e.source().expect("a source").to_string();
    assert!(
        cause.contains("face 99999") && cause.contains("faces"),
        "{cause}"
    );
    let nan = SurfacePoint {
        face: FaceId(0),
        bary: [f64::NAN, 0.5, 0.5],
    };
    assert!(matches!(
        solver.solve(&[nan], &Options::default()),
        Err(Error::InvalidSource {
            index: 0,
            source: halfedge::Error::InvalidSurfacePoint {
                problem: PointProblem::NonFinite { .. },
                ..
            }
        })
    ));
    for bad in [f64::NAN, -1.0] {
        let options = Options {
            max_distance: bad,
            ..Options::default()
        };
        match solver.solve(&[vertex(&mesh, 0)], &options) {
            Err(Error::InvalidMaxDistance { max_distance }) => {
                assert!(max_distance.is_nan() || max_distance == bad)
            }
            other => panic!("{other:?}"),
        }
    }
    let far_vertex = Options {
        targets: vec![VertexId(mesh.n_vertices() as u32)],
        ..Options::default()
    };
    assert!(matches!(
        solver.solve(&[vertex(&mesh, 0)], &far_vertex),
        Err(Error::InvalidTargetVertex { vertices, .. }) if vertices == mesh.n_vertices()
    ));
    let far_face = Options {
        target_faces: vec![FaceId(mesh.n_faces() as u32)],
        ..Options::default()
    };
    assert!(matches!(
        solver.solve(&[vertex(&mesh, 0)], &far_face),
        Err(Error::InvalidTargetFace { faces, .. }) if faces == mesh.n_faces()
    ));
}

#[test]
fn fields_and_solvers_are_send_and_sync_and_parallel_queries_match_sequential_ones() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<ich::DistanceField>();
    assert_send_sync::<GeodesicSolver<'static>>();
    use rayon::prelude::*;
    let (mesh, geom) = fixture("torus.obj");
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let keep = Options {
        keep_windows: true,
        ..Options::default()
    };
    let field = solver.solve(&[vertex(&mesh, 17)], &keep).unwrap();
    let mut rng = SplitMix64::new(3);
    let points: Vec<SurfacePoint> = (0..500).map(|_| rng.face_point(&mesh)).collect();
    let seq: Vec<f64> = points
        .iter()
        .map(|p| field.query(&mesh, &geom, p).unwrap().distance)
        .collect();
    let par: Vec<f64> = points
        .par_iter()
        .map(|p| field.query(&mesh, &geom, p).unwrap().distance)
        .collect();
    assert_eq!(seq, par);
    // Independent solves in parallel, one solver per task.
    let dists: Vec<Vec<f64>> = [1u32, 50, 300]
        .par_iter()
        .map(|&v| {
            GeodesicSolver::new(&mesh, &geom)
                .solve(&[vertex(&mesh, v)], &Options::default())
                .unwrap()
                .distances()
                .to_vec()
        })
        .collect();
    let again = solver
        .solve(&[vertex(&mesh, 50)], &Options::default())
        .unwrap();
    assert_eq!(dists[1], again.distances());
}

#[test]
fn point_queries_at_vertices_equal_vertex_distances_and_paths_have_the_queried_length() {
    let (mesh, geom) = fixture("double_torus.obj");
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let keep = Options {
        keep_windows: true,
        ..Options::default()
    };
    let mut rng = SplitMix64::new(5);
    let src = rng.face_point(&mesh);
    let field = solver.solve(&[src], &keep).unwrap();
    let edge = geom.mean_edge_length();
    for v in (0..mesh.n_vertices() as u32).step_by(37) {
        let p = vertex(&mesh, v);
        let q = field.query(&mesh, &geom, &p).unwrap();
        assert_close(
            &format!("vertex {v}"),
            q.distance,
            field.distance(VertexId(v)),
            edge,
            1e-12,
        );
    }
    for _ in 0..50 {
        let p = rng.face_point(&mesh);
        let q = field.query(&mesh, &geom, &p).unwrap();
        let path = field.path(&mesh, &geom, &p).unwrap();
        assert_eq!(path.points.first(), Some(&p));
        assert_eq!(path.source, 0);
        assert_close("path length", path.length, q.distance, edge, 1e-9);
    }
}

#[test]
fn stopping_at_target_faces_and_vertices_keeps_their_answers_exact() {
    let (mesh, geom) = fixture("genus3.obj");
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let mut rng = SplitMix64::new(21);
    let src = rng.face_point(&mesh);
    let keep = Options {
        keep_windows: true,
        ..Options::default()
    };
    let full = solver.solve(&[src], &keep).unwrap();
    for _ in 0..20 {
        let p = rng.face_point(&mesh);
        let early = solver
            .solve(
                &[src],
                &Options {
                    target_faces: vec![p.face],
                    ..keep.clone()
                },
            )
            .unwrap();
        let a = full.query(&mesh, &geom, &p).unwrap().distance;
        let b = early.query(&mesh, &geom, &p).unwrap().distance;
        // The full run may answer from a window trimmed further: equal up to rounding.
        assert_close(
            &format!("point {p:?}"),
            b,
            a,
            geom.mean_edge_length(),
            1e-13,
        );
        assert!(early.stats.windows_created <= full.stats.windows_created);
        let v = mesh.face_vertices(p.face)[0];
        let early = solver
            .solve(
                &[src],
                &Options {
                    targets: vec![v],
                    ..Options::default()
                },
            )
            .unwrap();
        assert_close(
            "target vertex",
            early.distance(v),
            full.distance(v),
            1.0,
            1e-13,
        );
    }
    let bad = Options {
        target_faces: vec![FaceId(u32::MAX - 1)],
        ..Options::default()
    };
    assert!(solver.solve(&[src], &bad).is_err());
}
