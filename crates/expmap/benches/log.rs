//! Log-map and Karcher-mean benchmarks.
//!
//! - On the committed icosphere fixture (642 vertices): the log map of a disk reaching
//!   about 50 vertices (radius set from the distances), with a fresh solver and with a
//!   reused one; and the Karcher mean of 6 points about 3 mean edges around a centre.
//! - Scaling: the same ~50-vertex disk (and a ~800-vertex one) on icospheres of 10k, 41k
//!   and 164k vertices built here, and on ../shared/meshes/turbineblade.obj (99.5k
//!   vertices) when present: the radius-limited propagation should not grow with the mesh.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use expmap::{KarcherOptions, LogMap, exp_map, karcher_mean};
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint};
use ich::GeodesicSolver;
use std::hint::black_box;
use std::time::Duration;
use test_support::{fixture, load, shared_path};

/// The test helpers (icospheres built the fixture's way, among others).
#[path = "../tests/common/mod.rs"]
mod common;

/// The radius that reaches `k` vertices from `x` (the k-th smallest vertex distance, plus
/// a hair).
fn radius_for(mesh: &Mesh, geom: &IntrinsicGeometry, x: &SurfacePoint, k: usize) -> f64 {
    let log = LogMap::new(mesh, geom, x, f64::INFINITY).unwrap();
    let mut d: Vec<f64> = log.field().distances().to_vec();
    d.sort_by(f64::total_cmp);
    d[k - 1] * (1.0 + 1e-9)
}

fn icosphere_fixture(c: &mut Criterion) {
    let (mesh, geom) = fixture("icosphere.obj");
    let edge = geom.mean_edge_length();
    let x = SurfacePoint::new(&mesh, FaceId(17), [0.2, 0.3, 0.5]).unwrap();
    let radius = radius_for(&mesh, &geom, &x, 50);
    let probe = LogMap::new(&mesh, &geom, &x, radius).unwrap();
    eprintln!(
        "icosphere: disk radius {radius:.4} ({:.2} mean edges) reaches {} vertices; {} windows created",
        radius / edge,
        probe.vertices().count(),
        probe.field().stats.windows_created
    );
    c.bench_function("log_map_disk_50_vertices_icosphere_new_solver", |b| {
        b.iter(|| LogMap::new(&mesh, &geom, black_box(&x), radius).unwrap())
    });
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    c.bench_function("log_map_disk_50_vertices_icosphere_reused_solver", |b| {
        b.iter(|| LogMap::with_solver(&mut solver, &geom, black_box(&x), radius).unwrap())
    });
    let ring: Vec<_> = (0..50)
        .filter_map(|v| probe.vertex(halfedge::VertexId(v)))
        .collect();
    eprintln!("  ({} of the first 50 vertex ids inside)", ring.len());

    let points: Vec<SurfacePoint> = (0..6)
        .map(|j| {
            let a = std::f64::consts::TAU * j as f64 / 6.0 + 0.2 * (j as f64).sin();
            let r = (2.5 + 0.2 * j as f64) * edge;
            exp_map(&mesh, &geom, &x, [r * a.cos(), r * a.sin()]).end
        })
        .collect();
    let weights = [1.0, 0.7, 1.3, 0.9, 1.1, 1.0];
    let options = KarcherOptions::default();
    let k = karcher_mean(&mesh, &geom, &points, &weights, &x, &options).unwrap();
    eprintln!(
        "karcher: {} moves, {} propagations, residual {:.1e} edge",
        k.iterations,
        k.propagations,
        k.residual / edge
    );
    c.bench_function("karcher_mean_6_points_icosphere", |b| {
        b.iter(|| karcher_mean(&mesh, &geom, black_box(&points), &weights, &x, &options).unwrap())
    });
}

fn scaling(c: &mut Criterion) {
    let mut meshes: Vec<(String, Mesh, IntrinsicGeometry)> = [5, 6, 7]
        .into_iter()
        .map(|l| {
            let (_, m, g) = common::icosphere(l);
            (format!("icosphere{}", m.n_vertices()), m, g)
        })
        .collect();
    let blade = shared_path("meshes/turbineblade.obj");
    if blade.exists() {
        let (m, g) = load(&blade);
        meshes.push(("turbineblade99519".into(), m, g));
    } else {
        eprintln!(
            "SKIPPED turbineblade scaling: {} not found",
            blade.display()
        );
    }
    let mut group = c.benchmark_group("log_map_disk_scaling");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(2));
    for (name, mesh, geom) in &meshes {
        let x = SurfacePoint::new(mesh, FaceId(17), [0.2, 0.3, 0.5]).unwrap();
        let t = std::time::Instant::now();
        let mut solver = GeodesicSolver::new(mesh, geom);
        let setup = t.elapsed();
        for k in [50, 800] {
            let radius = radius_for(mesh, geom, &x, k);
            let probe = LogMap::with_solver(&mut solver, geom, &x, radius).unwrap();
            eprintln!(
                "{name}: k {k}: radius {:.2} mean edges, {} vertices reached, {} windows; GeodesicSolver::new {:.2} ms",
                radius / geom.mean_edge_length(),
                probe.vertices().count(),
                probe.field().stats.windows_created,
                setup.as_secs_f64() * 1e3
            );
            group.bench_with_input(
                BenchmarkId::new(format!("reused_solver_k{k}"), name),
                &radius,
                |b, &r| {
                    b.iter(|| LogMap::with_solver(&mut solver, geom, black_box(&x), r).unwrap())
                },
            );
        }
        let radius = radius_for(mesh, geom, &x, 50);
        group.bench_with_input(
            BenchmarkId::new("new_solver_k50", name),
            &radius,
            |b, &r| b.iter(|| LogMap::new(mesh, geom, black_box(&x), r).unwrap()),
        );
    }
    group.finish();
}

criterion_group!(benches, icosphere_fixture, scaling);
criterion_main!(benches);
