//! Exact geodesic benchmarks on the shared meshes (`../shared/meshes`; without it the
//! benchmark says so and measures nothing):
//! - single source (vertex 0) to all vertices, distances only, on the meshes of
//!   ../shared/ANCHORS.md's table;
//! - nearest of 1000 random vertex sources on horse, split in two parts (the default,
//!   `Options::parts`) and in one run (`_one_part`, one thread);
//! - how multi-source time scales with the number of sources on turbineblade (default
//!   split; 1000 sources also in one run).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint, VertexId};
use ich::{GeodesicSolver, Options};
use std::hint::black_box;
use test_support::{distinct_vertices, shared_path, try_load};

fn load(name: &str) -> Option<(Mesh, IntrinsicGeometry)> {
    let path = shared_path(format!("meshes/{name}.obj"));
    let loaded = try_load(&path);
    if loaded.is_none() {
        eprintln!(
            "SKIPPED: {} not found (or not a valid mesh)",
            path.display()
        );
    }
    loaded
}

/// The seed of the random vertex sources (`test_support::distinct_vertices`).
const SEED: u64 = 0x5eed;

fn single_source(c: &mut Criterion) {
    let mut g = c.benchmark_group("single_source_vertex0");
    g.sample_size(10);
    for name in [
        "eight_small",
        "kitten_small",
        "bunny",
        "fertility",
        "eight",
        "kitten",
        "rocker_arm",
        "dragon",
        "horse",
        "turbineblade",
    ] {
        let Some((mesh, geom)) = load(name) else {
            return;
        };
        let source = [SurfacePoint::at_vertex(&mesh, VertexId(0)).expect("vertex 0 is used")];
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        g.bench_function(name, |b| {
            b.iter(|| black_box(solver.solve(&source, &Options::default()).expect("solves")))
        });
    }
    g.finish();
}

fn multi_source(c: &mut Criterion) {
    let mut g = c.benchmark_group("multi_source");
    g.sample_size(10);
    if let Some((mesh, geom)) = load("horse") {
        let sources = distinct_vertices(&mesh, 1000, SEED);
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        g.bench_function("horse_1000", |b| {
            b.iter(|| black_box(solver.solve(&sources, &Options::default()).expect("solves")))
        });
        let one = Options {
            parts: 1,
            ..Options::default()
        };
        g.bench_function("horse_1000_one_part", |b| {
            b.iter(|| black_box(solver.solve(&sources, &one).expect("solves")))
        });
    }
    if let Some((mesh, geom)) = load("turbineblade") {
        let mut solver = GeodesicSolver::new(&mesh, &geom);
        for count in [10, 100, 1000, 10000] {
            let sources = distinct_vertices(&mesh, count, SEED);
            g.bench_with_input(BenchmarkId::new("turbineblade", count), &sources, |b, s| {
                b.iter(|| black_box(solver.solve(s, &Options::default()).expect("solves")))
            });
        }
        let sources = distinct_vertices(&mesh, 1000, SEED);
        let one = Options {
            parts: 1,
            ..Options::default()
        };
        g.bench_function("turbineblade_1000_one_part", |b| {
            b.iter(|| black_box(solver.solve(&sources, &one).expect("solves")))
        });
    }
    g.finish();
}

criterion_group!(benches, single_source, multi_source);
criterion_main!(benches);
