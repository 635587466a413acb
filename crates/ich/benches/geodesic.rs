//! Exact geodesic benchmarks on the shared meshes (`../shared/meshes`; without it the
//! benchmark says so and measures nothing):
//! - single source (vertex 0) to all vertices, distances only, on the meshes of
//!   ../shared/ANCHORS.md's table;
//! - nearest of 1000 random vertex sources on horse, split in two parts (the default,
//!   `Options::parts`) and in one run (`_one_part`, one thread);
//! - how multi-source time scales with the number of sources on turbineblade (default
//!   split; 1000 sources also in one run).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use halfedge::io::read_path;
use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint, VertexId};
use ich::{GeodesicSolver, Options};
use std::hint::black_box;
use std::path::Path;

fn load(name: &str) -> Option<(Mesh, IntrinsicGeometry)> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/meshes")
        .join(format!("{name}.obj"));
    let Ok(soup) = read_path(&path) else {
        eprintln!("SKIPPED: {} not found", path.display());
        return None;
    };
    soup.to_mesh().ok()
}

/// `count` distinct vertices drawn with splitmix64 (seed fixed).
fn random_vertices(mesh: &Mesh, count: usize) -> Vec<SurfacePoint> {
    let mut state = 0x5eed_u64;
    let mut chosen = std::collections::BTreeSet::new();
    while chosen.len() < count.min(mesh.n_vertices()) {
        state = state.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        chosen.insert(((z ^ (z >> 31)) % mesh.n_vertices() as u64) as u32);
    }
    chosen
        .into_iter()
        .filter_map(|v| SurfacePoint::at_vertex(mesh, VertexId(v)))
        .collect()
}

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
        let sources = random_vertices(&mesh, 1000);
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
            let sources = random_vertices(&mesh, count);
            g.bench_with_input(BenchmarkId::new("turbineblade", count), &sources, |b, s| {
                b.iter(|| black_box(solver.solve(s, &Options::default()).expect("solves")))
            });
        }
        let sources = random_vertices(&mesh, 1000);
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
