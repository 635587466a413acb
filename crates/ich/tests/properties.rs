//! Properties every exact distance field has, checked on fixtures: symmetry between two
//! surface points, invariance under renumbering the mesh (vertices, faces and each face's
//! first corner) and under rigid motions of its coordinates, and the 1-Lipschitz bound
//! along every edge.

use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint, TriangleSoup, VertexId};
use ich::{DistanceField, GeodesicSolver, Options};
use test_support::{SplitMix64, fixture, fixture_soup};

/// One source's field with kept windows, so that any surface point can be queried.
fn from_point(mesh: &Mesh, geom: &IntrinsicGeometry, p: SurfacePoint) -> DistanceField {
    let options = Options {
        keep_windows: true,
        ..Options::default()
    };
    GeodesicSolver::new(mesh, geom)
        .solve(&[p], &options)
        .unwrap()
}

/// `d(p, q) = d(q, p)` for 15 pairs of random face, edge and vertex points on a torus
/// (saddles), a sphere and a cone (its apex a cone point), each distance from a run of its
/// own source, to 1e-12 of the distance plus a mean edge.
#[test]
fn distances_between_two_surface_points_are_symmetric() {
    for name in ["torus.obj", "icosphere.obj", "cone.obj"] {
        let (mesh, geom) = fixture(name);
        let edge = geom.mean_edge_length();
        let mut rng = SplitMix64::new(17);
        for i in 0..15 {
            let p = rng.any_point(&mesh, i);
            let q = rng.any_point(&mesh, i + 1);
            let pq = from_point(&mesh, &geom, p).query(&mesh, &geom, &q).unwrap();
            let qp = from_point(&mesh, &geom, q).query(&mesh, &geom, &p).unwrap();
            assert!(
                (pq.distance - qp.distance).abs() <= 1e-12 * (pq.distance + edge),
                "{name} pair {i}: {} one way, {} the other",
                pq.distance,
                qp.distance
            );
        }
    }
}

/// The torus with its vertices renumbered at random, its faces shuffled and each face
/// starting at another corner: from the same sources (two face points, an edge point and a
/// vertex, carried over), every vertex's distance and nearest source and the point queries
/// at 200 random points (carried over) agree with the original's to 1e-13 of the distance
/// plus a mean edge.
#[test]
fn renumbering_the_mesh_changes_nothing_but_the_numbering() {
    let (soup, mesh, geom) = fixture_soup("torus.obj");
    let n = mesh.n_vertices();
    let mut rng = SplitMix64::new(3);
    // new id of each old vertex; new position of each old face and its first corner.
    let mut vmap: Vec<u32> = (0..n as u32).collect();
    let mut fmap: Vec<usize> = (0..mesh.n_faces()).collect();
    for i in (1..n).rev() {
        vmap.swap(i, rng.index(i + 1));
    }
    for i in (1..fmap.len()).rev() {
        fmap.swap(i, rng.index(i + 1));
    }
    let turn: Vec<usize> = (0..mesh.n_faces()).map(|_| rng.index(3)).collect();
    let positions = soup.positions();
    let mut new_positions = vec![[0.0; 3]; n];
    for (v, p) in positions.iter().enumerate() {
        new_positions[vmap[v] as usize] = [p.x, p.y, p.z];
    }
    let mut new_faces = vec![[0u32; 3]; mesh.n_faces()];
    for (f, face) in soup.faces.iter().enumerate() {
        let r = turn[f];
        new_faces[fmap[f]] = std::array::from_fn(|k| vmap[face[(k + r) % 3] as usize]);
    }
    let (new_mesh, new_geom) = TriangleSoup::from_positions(&new_positions, new_faces)
        .to_mesh()
        .unwrap();
    // A point of the original mesh on the renumbered one.
    let carry = |p: &SurfacePoint| {
        let r = turn[p.face.idx()];
        let bary = std::array::from_fn(|k| p.bary[(k + r) % 3]);
        SurfacePoint::new(&new_mesh, FaceId(fmap[p.face.idx()] as u32), bary).unwrap()
    };
    let sources = vec![
        rng.face_point(&mesh),
        rng.face_point(&mesh),
        rng.edge_point(&mesh),
        SurfacePoint::at_vertex(&mesh, VertexId(7)).unwrap(),
    ];
    let carried: Vec<SurfacePoint> = sources.iter().map(carry).collect();
    let options = Options {
        keep_windows: true,
        ..Options::default()
    };
    let old = GeodesicSolver::new(&mesh, &geom)
        .solve(&sources, &options)
        .unwrap();
    let new = GeodesicSolver::new(&new_mesh, &new_geom)
        .solve(&carried, &options)
        .unwrap();
    let edge = geom.mean_edge_length();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * (a + edge);
    for (v, &nv) in vmap.iter().enumerate() {
        let (a, b) = (old.distance(VertexId(v as u32)), new.distance(VertexId(nv)));
        assert!(close(a, b), "vertex {v}: {a} against {b}");
        let (sa, sb) = (
            old.nearest_source(VertexId(v as u32)).unwrap(),
            new.nearest_source(VertexId(nv)).unwrap(),
        );
        if sa != sb {
            // Only at a tie of the two sources.
            let own = |k: usize| from_point(&mesh, &geom, sources[k]).distance(VertexId(v as u32));
            assert!(
                close(own(sa), own(sb)),
                "vertex {v}: source {sa} against {sb}"
            );
        }
    }
    for i in 0..200 {
        let p = rng.any_point(&mesh, i);
        let (a, b) = (
            old.query(&mesh, &geom, &p).unwrap().distance,
            new.query(&new_mesh, &new_geom, &carry(&p))
                .unwrap()
                .distance,
        );
        assert!(close(a, b), "point {i}: {a} against {b}");
    }
}

/// The cone and the torus turned about an oblique axis and moved: every vertex's distance
/// from three face points agrees with the original's to 1e-12 of the distance plus a mean
/// edge (the edge lengths themselves change by rounding only).
#[test]
fn rigid_motions_change_distances_by_rounding_only() {
    for name in ["cone.obj", "torus.obj"] {
        let (soup, mesh, geom) = fixture_soup(name);
        let motion =
            glam::DMat3::from_axis_angle(glam::DVec3::new(1.0, 2.0, -0.5).normalize(), 0.7);
        let shift = glam::DVec3::new(3.5, -120.25, 0.125);
        let moved: Vec<[f64; 3]> = soup
            .positions()
            .iter()
            .map(|&p| (motion * p + shift).to_array())
            .collect();
        let (moved_mesh, moved_geom) = TriangleSoup::from_positions(&moved, soup.faces.clone())
            .to_mesh()
            .unwrap();
        let mut rng = SplitMix64::new(23);
        let sources: Vec<SurfacePoint> = (0..3).map(|_| rng.face_point(&mesh)).collect();
        let carried: Vec<SurfacePoint> = sources
            .iter()
            .map(|p| SurfacePoint::new(&moved_mesh, p.face, p.bary).unwrap())
            .collect();
        let a = GeodesicSolver::new(&mesh, &geom)
            .solve(&sources, &Options::default())
            .unwrap();
        let b = GeodesicSolver::new(&moved_mesh, &moved_geom)
            .solve(&carried, &Options::default())
            .unwrap();
        let edge = geom.mean_edge_length();
        for v in 0..mesh.n_vertices() {
            let (x, y) = (
                a.distance(VertexId(v as u32)),
                b.distance(VertexId(v as u32)),
            );
            assert!(
                (x - y).abs() <= 1e-12 * (x + edge),
                "{name} vertex {v}: {x} against {y}"
            );
        }
    }
}

/// With 40 sources on the torus, the distances at the two ends of every edge differ by at
/// most its length (to 1e-12 of it), and so do the point queries at 9 points along each
/// edge from one end to the next.
#[test]
fn distances_are_one_lipschitz_along_every_edge() {
    let (mesh, geom) = fixture("torus.obj");
    let sources = test_support::uniform_by_area(&mesh, &geom, 40, 5);
    let options = Options {
        keep_windows: true,
        ..Options::default()
    };
    let field = GeodesicSolver::new(&mesh, &geom)
        .solve(&sources, &options)
        .unwrap();
    for h in mesh.halfedges() {
        let len = geom.halfedge_length(&mesh, h);
        let at = |t: f64| {
            let p = SurfacePoint::on_edge(h, t);
            field.query(&mesh, &geom, &p).unwrap().distance
        };
        let ends = [field.distance(mesh.tail(h)), field.distance(mesh.tip(h))];
        assert!(
            (ends[0] - ends[1]).abs() <= len * (1.0 + 1e-12),
            "half-edge {h:?}: {ends:?} over {len}"
        );
        let mut last = at(0.0);
        for k in 1..=10 {
            let d = at(k as f64 / 10.0);
            assert!(
                (d - last).abs() <= 0.1 * len * (1.0 + 1e-12) + 1e-15 * d,
                "half-edge {h:?} at {k}/10: {last} then {d}"
            );
            last = d;
        }
    }
}

/// `Options::deadline`: an instant already past stops the run with `Error::Deadline`
/// (unsplit and split, windows kept or not), and one far away changes nothing (the same
/// distances to the bit as without a deadline).
#[test]
fn a_past_deadline_stops_the_run_and_a_far_one_changes_nothing() {
    let (mesh, geom) = test_support::fixture("spring.obj");
    let sites = test_support::uniform_by_area(&mesh, &geom, 300, 5);
    let mut solver = ich::GeodesicSolver::new(&mesh, &geom);
    for (keep, parts) in [(false, 1), (true, 1), (true, 2)] {
        let plain = ich::Options {
            keep_windows: keep,
            parts,
            ..ich::Options::default()
        };
        let past = ich::Options {
            deadline: Some(std::time::Instant::now()),
            ..plain.clone()
        };
        assert_eq!(
            solver.solve(&sites, &past).err(),
            Some(ich::Error::Deadline),
            "keep {keep}, parts {parts}"
        );
        let far = ich::Options {
            deadline: Some(std::time::Instant::now() + std::time::Duration::from_secs(3600)),
            ..plain.clone()
        };
        let a = solver.solve(&sites, &plain).unwrap();
        let b = solver.solve(&sites, &far).unwrap();
        assert_eq!(a.distances(), b.distances(), "keep {keep}, parts {parts}");
    }
}

/// `Options::interrupt`: a token already triggered stops the run with
/// `Error::Interrupted` (unsplit and split, windows kept or not), and one never triggered
/// changes nothing (the same distances to the bit as without a token).
#[test]
fn a_triggered_interrupt_stops_the_run_and_an_idle_one_changes_nothing() {
    let (mesh, geom) = test_support::fixture("spring.obj");
    let sites = test_support::uniform_by_area(&mesh, &geom, 300, 5);
    let mut solver = ich::GeodesicSolver::new(&mesh, &geom);
    let triggered = ich::Interrupt::new();
    triggered.trigger();
    for (keep, parts) in [(false, 1), (true, 1), (true, 2)] {
        let plain = ich::Options {
            keep_windows: keep,
            parts,
            ..ich::Options::default()
        };
        let stopped = ich::Options {
            interrupt: Some(triggered.clone()),
            ..plain.clone()
        };
        assert_eq!(
            solver.solve(&sites, &stopped).err(),
            Some(ich::Error::Interrupted),
            "keep {keep}, parts {parts}"
        );
        let idle = ich::Options {
            interrupt: Some(ich::Interrupt::new()),
            ..plain.clone()
        };
        let a = solver.solve(&sites, &plain).unwrap();
        let b = solver.solve(&sites, &idle).unwrap();
        assert_eq!(a.distances(), b.distances(), "keep {keep}, parts {parts}");
    }
}
