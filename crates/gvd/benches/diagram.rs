//! Diagram extraction benchmarks, given the distance field: `gvd::compute` only, the
//! propagation (with kept windows) is done once outside the timed loop and its time
//! printed.
//!
//! - 1500 random sites (uniform by area, fixed seed) on turbineblade from the shared
//!   meshes (`../shared/meshes`, beside the workspace); without it the benchmark prints a
//!   SKIPPED line and measures fixtures/double_torus.obj with 200 sites instead;
//! - 100 random sites on fixtures/icosphere.obj.

use criterion::{Criterion, criterion_group, criterion_main};
use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint};
use ich::{DistanceField, GeodesicSolver, Options};
use std::hint::black_box;
use std::time::{Duration, Instant};
use test_support::{fixture, shared_path, try_load, uniform_by_area};

/// Propagates once with kept windows, printing the time.
fn field(
    name: &str,
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
    sites: &[SurfacePoint],
) -> DistanceField {
    let options = Options {
        keep_windows: true,
        ..Options::default()
    };
    let start = Instant::now();
    let field = GeodesicSolver::new(mesh, geom)
        .solve(sites, &options)
        .expect("propagates");
    eprintln!(
        "{name}: {} vertices, {} faces, {} sites: propagation with kept windows {:.3} s \
         ({} windows)",
        mesh.n_vertices(),
        mesh.n_faces(),
        sites.len(),
        start.elapsed().as_secs_f64(),
        field.stats.windows_created
    );
    field
}

fn bench_one(c: &mut Criterion, name: &str, mesh: &Mesh, geom: &IntrinsicGeometry, n: usize) {
    // Uniform by area: a face by binary search in the cumulative areas, a point uniform in
    // it by the square-root trick (as `icvt voronoi --sites N`).
    let sites = uniform_by_area(mesh, geom, n, 0x5eed);
    let field = field(name, mesh, geom, &sites);
    let options = gvd::Options::default();
    let start = Instant::now();
    let d = gvd::compute(mesh, geom, &field, &options).expect("diagram");
    let dual = d.dual();
    eprintln!(
        "{name}: first extraction {:.3} s; {} pieces, {} branch points, {:?}; dual {} \
         triangles, genus {:?}, {} problems",
        start.elapsed().as_secs_f64(),
        d.pieces.len(),
        d.branch_points.len(),
        d.stats,
        dual.triangles.len(),
        dual.genus,
        dual.problems.len()
    );
    let mut g = c.benchmark_group("diagram");
    g.sample_size(10);
    g.warm_up_time(Duration::from_secs(1));
    g.measurement_time(Duration::from_secs(10));
    g.bench_function(format!("{name}_{n}"), |b| {
        b.iter(|| black_box(gvd::compute(mesh, geom, &field, &options).expect("diagram")))
    });
    g.finish();
}

fn large(c: &mut Criterion) {
    let blade = shared_path("meshes/turbineblade.obj");
    match try_load(&blade) {
        Some((mesh, geom)) => bench_one(c, "turbineblade", &mesh, &geom, 1500),
        None => {
            eprintln!(
                "SKIPPED: {} not found; measuring double_torus with 200 sites instead",
                blade.display()
            );
            let (mesh, geom) = fixture("double_torus.obj");
            bench_one(c, "double_torus", &mesh, &geom, 200);
        }
    }
}

fn small(c: &mut Criterion) {
    let (mesh, geom) = fixture("icosphere.obj");
    bench_one(c, "icosphere", &mesh, &geom, 100);
}

criterion_group!(benches, small, large);
criterion_main!(benches);
