//! One CVT evaluation, `cvt_opt::evaluate` (propagation with kept windows, exact diagram,
//! per-cell integrals), at fixed random sites (uniform by area, splitmix64 seed 0x5eed):
//! bunny with 500 sites, kitten, horse and horse_l1 with 1500. bunny, kitten and horse
//! come from the shared meshes (`../shared/meshes`, beside the workspace); horse_l1 is
//! horse after one Loop subdivision, written by `cargo xtask meshes` into
//! `target/bench-meshes`. A missing mesh prints a SKIPPED line. The time split of the
//! first evaluation (propagation, diagram, integrals) is printed before each benchmark.

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use halfedge::io::read_path;
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint};
use ich::GeodesicSolver;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

fn load(path: &Path, hint: &str) -> Option<(Mesh, IntrinsicGeometry)> {
    let Ok(soup) = read_path(path) else {
        eprintln!("SKIPPED: {} not found{hint}", path.display());
        return None;
    };
    Some(soup.to_mesh().expect("a valid mesh"))
}

/// `n` sites uniform by area, as `icvt remesh --init random` draws them: a face by binary
/// search in the cumulative areas, a point uniform in it by the square-root trick.
fn random_sites(mesh: &Mesh, geom: &IntrinsicGeometry, n: usize, seed: u64) -> Vec<SurfacePoint> {
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let cumulative: Vec<f64> = mesh
        .faces()
        .scan(0.0, |total, f| {
            *total += geom.face_area(f);
            Some(*total)
        })
        .collect();
    let total = *cumulative.last().expect("faces");
    (0..n)
        .map(|_| {
            let t = next() * total;
            let f = cumulative
                .partition_point(|&c| c <= t)
                .min(mesh.n_faces() - 1);
            let (r, v) = (next().sqrt(), next());
            SurfacePoint::new(mesh, FaceId(f as u32), [1.0 - r, r * (1.0 - v), r * v])
                .expect("valid barycentrics")
        })
        .collect()
}

fn bench_one(c: &mut Criterion, name: &str, path: &Path, hint: &str, n: usize) {
    let Some((mesh, geom)) = load(path, hint) else {
        return;
    };
    let sites = random_sites(&mesh, &geom, n, 0x5eed);
    let options = gvd::Options::default();
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let first =
        cvt_opt::evaluate(&mesh, &geom, &mut solver, &sites, None, &options).expect("evaluates");
    eprintln!(
        "{name}: {} vertices, {} faces, {n} sites: first evaluation {:.3} s (propagation \
         {:.3}, diagram {:.3}, integrals {:.3}), {} windows, energy {:.6e}",
        mesh.n_vertices(),
        mesh.n_faces(),
        first.time.iter().sum::<f64>(),
        first.time[0],
        first.time[1],
        first.time[2],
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
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let shared = |name: &str| root.join(format!("../shared/meshes/{name}.obj"));
    bench_one(c, "bunny", &shared("bunny"), "", 500);
    bench_one(c, "kitten", &shared("kitten"), "", 1500);
    bench_one(c, "horse", &shared("horse"), "", 1500);
    let horse_l1 = root.join("target/bench-meshes/horse_l1.obj");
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
