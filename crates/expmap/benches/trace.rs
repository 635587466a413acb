//! Exponential-map benchmark on the committed icosphere fixture (1280 faces, unit sphere):
//! one trace of about 10 face crossings (length 5 mean edge lengths) from a face point, and
//! a batch of 1000 such traces from random face points in random directions.

use criterion::{Criterion, criterion_group, criterion_main};
use expmap::exp_map;
use halfedge::io::read_path;
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint};
use std::hint::black_box;
use std::path::Path;

fn load() -> (Mesh, IntrinsicGeometry) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/icosphere.obj");
    let soup = read_path(&path).expect("fixtures/icosphere.obj loads");
    soup.to_mesh().expect("icosphere is a valid mesh")
}

/// splitmix64 in [0, 1).
fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

fn traces(c: &mut Criterion) {
    let (mesh, geom) = load();
    let edge = geom.mean_edge_length();
    let start = SurfacePoint::new(&mesh, FaceId(17), [0.2, 0.3, 0.5]).unwrap();
    let v = [5.0 * edge * 0.8, 5.0 * edge * 0.6];
    let probe = exp_map(&mesh, &geom, &start, v);
    eprintln!(
        "single trace: length {:.4} ({} path points, {} face crossings)",
        probe.length,
        probe.path.len(),
        probe.path.len() - 2
    );
    c.bench_function("icosphere_trace_5_edges", |b| {
        b.iter(|| exp_map(&mesh, &geom, black_box(&start), black_box(v)))
    });

    let mut state = 0x5eed_u64;
    let batch: Vec<(SurfacePoint, [f64; 2])> = (0..1000)
        .map(|_| {
            let f = (uniform(&mut state) * mesh.n_faces() as f64) as u32;
            let (a, b) = (uniform(&mut state), uniform(&mut state));
            let (a, b) = if a + b > 1.0 {
                (1.0 - a, 1.0 - b)
            } else {
                (a, b)
            };
            let p = SurfacePoint::new(&mesh, FaceId(f), [1.0 - a - b, a, b]).unwrap();
            let phi = std::f64::consts::TAU * uniform(&mut state);
            (p, [5.0 * edge * phi.cos(), 5.0 * edge * phi.sin()])
        })
        .collect();
    let crossings: usize = batch
        .iter()
        .map(|(p, v)| exp_map(&mesh, &geom, p, *v).path.len() - 2)
        .sum();
    eprintln!(
        "batch: 1000 random traces of 5 mean edges, {:.1} face crossings on average",
        crossings as f64 / 1000.0
    );
    c.bench_function("icosphere_1000_random_traces_5_edges", |b| {
        b.iter(|| {
            batch
                .iter()
                .map(|(p, v)| exp_map(&mesh, &geom, black_box(p), black_box(*v)).length)
                .sum::<f64>()
        })
    });
}

criterion_group!(benches, traces);
criterion_main!(benches);
