//! One CVT evaluation, `cvt_opt::evaluate` (propagation with kept windows, exact diagram,
//! per-cell integrals), at fixed random sites (uniform by area, splitmix64 seed 0x5eed):
//! bunny with 500 sites, kitten, horse and horse_l1 with 1500. bunny, kitten and horse
//! come from the shared meshes (`../shared/meshes`, beside the workspace); horse_l1 is
//! horse after one Loop subdivision, written by `cargo xtask meshes` into
//! `target/bench-meshes`. A missing mesh prints a SKIPPED line. The time split of the
//! first evaluation (propagation, diagram, integrals) is printed before each benchmark.

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use halfedge::{IntrinsicGeometry, Mesh};
use ich::GeodesicSolver;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;
use test_support::{shared_path, uniform_by_area, workspace_root};

fn load(path: &Path, hint: &str) -> Option<(Mesh, IntrinsicGeometry)> {
    if !path.exists() {
        eprintln!("SKIPPED: {} not found{hint}", path.display());
        return None;
    }
    Some(test_support::load(path))
}

fn bench_one(c: &mut Criterion, name: &str, path: &Path, hint: &str, n: usize) {
    let Some((mesh, geom)) = load(path, hint) else {
        return;
    };
    // Uniform by area: a face by binary search in the cumulative areas, a point uniform in
    // it by the square-root trick.
    let sites = uniform_by_area(&mesh, &geom, n, 0x5eed);
    let options = gvd::Options::default();
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let first =
        cvt_opt::evaluate(&mesh, &geom, &mut solver, &sites, None, &options).expect("evaluates");
    eprintln!(
        "{name}: {} vertices, {} faces, {n} sites: first evaluation {:.3} s (propagation \
         {:.3}, diagram {:.3}, integrals {:.3}), {} windows, energy {:.6e}",
        mesh.n_vertices(),
        mesh.n_faces(),
        first.time.total(),
        first.time.geodesic,
        first.time.diagram,
        first.time.centers,
        first.field.stats.windows_created,
        first.energy
    );
    drop(first);
    let mut g = c.benchmark_group("evaluation");
    g.sample_size(10);
    g.sampling_mode(SamplingMode::Flat);
    g.warm_up_time(Duration::from_secs(1));
    g.measurement_time(Duration::from_secs(5));
    g.bench_function(format!("{name}_{n}"), |b| {
        b.iter(|| {
            black_box(
                cvt_opt::evaluate(&mesh, &geom, &mut solver, &sites, None, &options)
                    .expect("evaluates"),
            )
        })
    });
    g.finish();
}

fn evaluation(c: &mut Criterion) {
    let shared = |name: &str| shared_path(format!("meshes/{name}.obj"));
    bench_one(c, "bunny", &shared("bunny"), "", 500);
    bench_one(c, "kitten", &shared("kitten"), "", 1500);
    bench_one(c, "horse", &shared("horse"), "", 1500);
    let horse_l1 = workspace_root().join("target/bench-meshes/horse_l1.obj");
    bench_one(
        c,
        "horse_l1",
        &horse_l1,
        " (run `cargo xtask meshes`)",
        1500,
    );
}

criterion_group!(benches, evaluation);
criterion_main!(benches);
