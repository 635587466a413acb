//! Split runs ([`Options::parts`]): the same exact distances as one run, a nearest source
//! that is truly nearest, and results that do not depend on the number of threads.

mod common;

use common::vertex;
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint, VertexId};
use ich::{DistanceField, GeodesicSolver, Options};
use test_support::{SplitMix64, fixture};

/// A torus (saddles), the L-shape (boundary, reflex corner) and a sphere, with how many
/// sources each gets.
const MESHES: [(&str, usize); 3] = [
    ("torus.obj", 60),
    ("l_shape.obj", 25),
    ("icosphere.obj", 40),
];

/// A mix of vertex, edge and face sources, with one vertex given twice (the copies may
/// land in different parts).
fn mixed_sources(mesh: &Mesh, count: usize, seed: u64) -> Vec<SurfacePoint> {
    let mut rng = SplitMix64::new(seed);
    let mut out = Vec::new();
    while out.len() < count {
        let f = FaceId(rng.index(mesh.n_faces()) as u32);
        let p = match out.len() % 3 {
            0 => vertex(mesh, rng.index(mesh.n_vertices()) as u32),
            1 => SurfacePoint::on_edge(f.halfedge(rng.index(3)), 0.1 + 0.8 * rng.next_f64()),
            _ => {
                let (a, b) = (rng.next_f64() * 0.5, rng.next_f64() * 0.5);
                SurfacePoint::new(mesh, f, [1.0 - a - b, a, b]).unwrap()
            }
        };
        out.push(p);
    }
    out.push(out[0]);
    out
}

fn solve(mesh: &Mesh, geom: &IntrinsicGeometry, s: &[SurfacePoint], parts: usize) -> DistanceField {
    let options = Options {
        parts,
        ..Options::default()
    };
    GeodesicSolver::new(mesh, geom).solve(s, &options).unwrap()
}

/// Split into 2, 3 and 7 parts against one run, on a torus (saddles), a mesh with a
/// boundary and a reflex corner, and a sphere: every distance agrees to 1e-12, and where
/// the nearest source differs, both sources are equally near (a tie), checked by solving
/// from each alone.
#[test]
fn split_runs_give_the_distances_of_one_run_and_truly_nearest_sources() {
    for (name, count) in MESHES {
        let (mesh, geom) = fixture(name);
        let edge = geom.mean_edge_length();
        let sources = mixed_sources(&mesh, count, 7);
        let one = solve(&mesh, &geom, &sources, 1);
        assert_eq!(
            one.stats.windows_created,
            solve(&mesh, &geom, &sources, 1).stats.windows_created
        );
        for parts in [2, 3, 7] {
            let split = solve(&mesh, &geom, &sources, parts);
            let mut differ = Vec::new();
            for v in mesh.vertices() {
                let (a, b) = (split.distance(v), one.distance(v));
                assert!(
                    (a - b).abs() <= 1e-12 * b.max(edge),
                    "{name}, {parts} parts, vertex {v}: {a} split, {b} in one run"
                );
                let (sa, sb) = (split.nearest_source(v), one.nearest_source(v));
                assert!(sa.is_some(), "{name}, {parts} parts: vertex {v} unreached");
                if sa != sb {
                    differ.push((v, sa.unwrap(), sb.unwrap()));
                }
            }
            for (v, sa, sb) in differ {
                let da = solve(&mesh, &geom, &[sources[sa]], 1).distance(v);
                let db = solve(&mesh, &geom, &[sources[sb]], 1).distance(v);
                assert!(
                    (da - db).abs() <= 1e-9 * db.max(edge),
                    "{name}, {parts} parts, vertex {v}: source {sa} at {da}, source {sb} at {db}"
                );
            }
        }
    }
}

/// The parts run as tasks of rayon's pool; one thread or two give the same field, bit for
/// bit, and the same counters.
#[test]
fn split_runs_do_not_depend_on_the_number_of_threads() {
    let (mesh, geom) = fixture("double_torus.obj");
    let sources = mixed_sources(&mesh, 50, 11);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| solve(&mesh, &geom, &sources, 4))
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.stats, b.stats);
    for v in mesh.vertices() {
        assert_eq!(
            a.distance(v).to_bits(),
            b.distance(v).to_bits(),
            "vertex {v}"
        );
        assert_eq!(a.nearest_source(v), b.nearest_source(v), "vertex {v}");
    }
}

/// A split run on two components, the sources all on the first: the second stays
/// unreached (infinite, no source), and a radius limit holds in every part.
#[test]
fn split_runs_leave_unreached_vertices_infinite_and_keep_the_radius() {
    let (mesh, geom, n) = common::two_flat_grids();
    let sources: Vec<SurfacePoint> = (0..n).step_by(7).map(|v| vertex(&mesh, v)).collect();
    assert!(sources.len() >= ich::AUTO_SPLIT_SOURCES);
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let split = solver.solve(&sources, &Options::default()).unwrap();
    let one = solver
        .solve(
            &sources,
            &Options {
                parts: 1,
                ..Options::default()
            },
        )
        .unwrap();
    for v in 0..2 * n {
        let v = VertexId(v);
        assert_eq!(split.distance(v).is_finite(), v.0 < n, "vertex {v}");
        assert_eq!(split.nearest_source(v).is_some(), v.0 < n, "vertex {v}");
        assert!((split.distance(v) - one.distance(v)).abs() <= 1e-12 || v.0 >= n);
    }
    let radius = 0.5
        * split
            .distances()
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .fold(0.0, f64::max);
    let options = Options {
        max_distance: radius,
        parts: 3,
        ..Options::default()
    };
    let limited = solver.solve(&sources, &options).unwrap();
    for v in mesh.vertices() {
        let (d, full) = (limited.distance(v), split.distance(v));
        if full <= radius * (1.0 - 1e-9) {
            assert!(
                (d - full).abs() <= 1e-12,
                "vertex {v}: {d} limited, {full} full"
            );
        } else if full > radius * (1.0 + 1e-9) {
            assert!(d.is_infinite(), "vertex {v} beyond the radius at {d}");
        }
    }
    // Far more parts than allowed: capped, same distances.
    let many = solver
        .solve(
            &sources,
            &Options {
                parts: usize::MAX,
                ..Options::default()
            },
        )
        .unwrap();
    assert_eq!(many.distances().len(), split.distances().len());
    for v in mesh.vertices() {
        assert!(
            (many.distance(v) - one.distance(v)).abs() <= 1e-12 || v.0 >= n,
            "vertex {v}"
        );
    }
}

/// With kept windows, a split field answers like one run at random surface points: the
/// same distance (1e-12), a nearest source that one run's candidates put at the same
/// distance, the same log map where the nearest source is the same, a path as long as
/// the distance that ends at the source it names, and the same candidate distance of
/// that source; on a torus (saddles), the L-shape (boundary, reflex corner) and a sphere.
#[test]
fn split_runs_with_kept_windows_answer_queries_paths_and_logs_as_one_run() {
    for (name, count) in MESHES {
        let (mesh, geom) = fixture(name);
        let edge = geom.mean_edge_length();
        let sources = mixed_sources(&mesh, count, 5);
        let keep = |parts| Options {
            keep_windows: true,
            parts,
            ..Options::default()
        };
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        let one = solver.solve(&sources, &keep(1)).unwrap();
        let split = solver.solve(&sources, &keep(3)).unwrap();
        assert!(split.has_windows());
        let mut rng = SplitMix64::new(99);
        let (mut same, mut cands) = (0, Vec::new());
        for _ in 0..400 {
            let p = rng.face_point(&mesh);
            let (a, b) = (
                split.query(&mesh, &geom, &p).unwrap(),
                one.query(&mesh, &geom, &p).unwrap(),
            );
            let tol = 1e-12 * b.distance.max(edge);
            assert!(
                (a.distance - b.distance).abs() <= tol,
                "{name} at {p:?}: {a:?} split, {b:?} one run"
            );
            one.candidates(&mesh, &geom, &p, &mut cands);
            let offer = cands
                .iter()
                .find(|c| c.source == a.source)
                .map(|c| c.distance);
            assert!(
                offer.is_some_and(|d| (d - a.distance).abs() <= 1e-9 * b.distance.max(edge)),
                "{name} at {p:?}: split names source {}, one run offers {offer:?} for it",
                a.source
            );
            if a.source == b.source {
                same += 1;
                let (la, lb) = (
                    split.log(&mesh, &geom, &p).unwrap().vector(),
                    one.log(&mesh, &geom, &p).unwrap().vector(),
                );
                let gap = (la[0] - lb[0]).hypot(la[1] - lb[1]);
                assert!(
                    gap <= 1e-9 * b.distance.max(edge),
                    "{name} at {p:?}: log {la:?} split, {lb:?} one run"
                );
                let (ca, cb) = (
                    split.log_from(&mesh, &geom, &p, a.source).unwrap().vector(),
                    one.log_from(&mesh, &geom, &p, a.source).unwrap().vector(),
                );
                assert!((ca[0] - cb[0]).hypot(ca[1] - cb[1]) <= 1e-9 * b.distance.max(edge));
            }
            let path = split.path(&mesh, &geom, &p).unwrap();
            assert!(
                (path.length - a.distance).abs() <= 1e-9 * a.distance.max(edge),
                "{name} at {p:?}: path {} long, distance {}",
                path.length,
                a.distance
            );
            let end = path.points.last().unwrap();
            let want = &sources[path.source];
            let at_source = match (end.as_vertex(&mesh), want.as_vertex(&mesh)) {
                (Some(a), Some(b)) => a == b,
                _ => {
                    end.face == want.face
                        && (0..3).all(|i| (end.bary[i] - want.bary[i]).abs() <= 1e-12)
                }
            };
            assert!(
                at_source,
                "{name} at {p:?}: path ends at {end:?}, not at its source {want:?}"
            );
        }
        assert!(
            same > 300,
            "{name}: only {same} of 400 points with the same nearest source"
        );
    }
}

/// Kept windows with many sources (300 on the torus: split automatically, and windows
/// that are nowhere nearest dropped): at 400 random surface points the point query gives
/// the least of the 300 sources' own distances there (each from a run of that source
/// alone) to 1e-12 mean edges, and a nearest source at that distance; one run and a run
/// split into two parts answer alike.
#[test]
fn kept_windows_answer_point_queries_as_the_nearest_single_source_runs() {
    let (mesh, geom) = fixture("torus.obj");
    let edge = geom.mean_edge_length();
    let sources = test_support::uniform_by_area(&mesh, &geom, 300, 11);
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let kept = |parts| Options {
        keep_windows: true,
        parts,
        ..Options::default()
    };
    let fields = [
        solver.solve(&sources, &kept(0)).unwrap(),
        solver.solve(&sources, &kept(1)).unwrap(),
        solver.solve(&sources, &kept(2)).unwrap(),
    ];
    let singles: Vec<DistanceField> = sources
        .iter()
        .map(|s| solver.solve(std::slice::from_ref(s), &kept(1)).unwrap())
        .collect();
    let mut rng = SplitMix64::new(5);
    for i in 0..400 {
        let p = rng.any_point(&mesh, i);
        let own: Vec<f64> = singles
            .iter()
            .map(|f| f.query(&mesh, &geom, &p).unwrap().distance)
            .collect();
        let least = own.iter().copied().fold(f64::INFINITY, f64::min);
        for (j, field) in fields.iter().enumerate() {
            let q = field.query(&mesh, &geom, &p).unwrap();
            assert!(
                (q.distance - least).abs() <= 1e-12 * edge,
                "field {j}, point {i}: {} against {least}",
                q.distance
            );
            assert!(
                (own[q.source] - least).abs() <= 1e-12 * edge,
                "field {j}, point {i}: source {} at {} against {least}",
                q.source,
                own[q.source]
            );
        }
    }
}
