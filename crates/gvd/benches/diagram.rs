//! Diagram extraction benchmarks, given the distance field: `gvd::compute` only, the
//! propagation (with kept windows) is done once outside the timed loop and its time
//! printed.
//!
//! - 1500 random sites (uniform by area, fixed seed) on turbineblade from the shared
//!   meshes (`../shared/meshes`, beside the workspace); without it the benchmark prints a
//!   SKIPPED line and measures fixtures/double_torus.obj with 200 sites instead;
//! - 100 random sites on fixtures/icosphere.obj.

use criterion::{Criterion, criterion_group, criterion_main};
use halfedge::io::read_path;
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint};
use ich::{DistanceField, GeodesicSolver, Options};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn load(path: &Path) -> Option<(Mesh, IntrinsicGeometry)> {
    let soup = read_path(path).ok()?;
    soup.to_mesh().ok()
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

/// splitmix64, for reproducible sites.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` sites uniform by area: a face by binary search in the cumulative areas, a point
/// uniform in it by the square-root trick (as `icvt voronoi --sites N`).
fn random_sites(mesh: &Mesh, geom: &IntrinsicGeometry, n: usize, seed: u64) -> Vec<SurfacePoint> {
    let mut cumulative = Vec::with_capacity(mesh.n_faces());
    let mut total = 0.0;
    for f in mesh.faces() {
        total += geom.face_area(f);
        cumulative.push(total);
    }
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            let t = rng.next() * total;
            let f = cumulative
                .partition_point(|&c| c <= t)
                .min(mesh.n_faces() - 1);
            let r = rng.next().sqrt();
            let v = rng.next();
            SurfacePoint::new(mesh, FaceId(f as u32), [1.0 - r, r * (1.0 - v), r * v])
                .expect("valid barycentrics")
        })
        .collect()
}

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
    let sites = random_sites(mesh, geom, n, 0x5eed);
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
    let blade =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/meshes/turbineblade.obj");
    match load(&blade) {
        Some((mesh, geom)) => bench_one(c, "turbineblade", &mesh, &geom, 1500),
        None => {
            eprintln!(
                "SKIPPED: {} not found; measuring double_torus with 200 sites instead",
                blade.display()
            );
            let (mesh, geom) = load(&fixture("double_torus.obj")).expect("fixture");
            bench_one(c, "double_torus", &mesh, &geom, 200);
        }
    }
}

fn small(c: &mut Criterion) {
    let (mesh, geom) = load(&fixture("icosphere.obj")).expect("fixture");
    bench_one(c, "icosphere", &mesh, &geom, 100);
}

criterion_group!(benches, small, large);
criterion_main!(benches);
