//! Exponential-map benchmark on the committed icosphere fixture (1280 faces, unit sphere):
//! one trace of about 10 face crossings (length 5 mean edge lengths) from a face point, and
//! a batch of 1000 such traces from random face points in random directions.

use criterion::{Criterion, criterion_group, criterion_main};
use expmap::exp_map;
use halfedge::{FaceId, SurfacePoint};
use std::hint::black_box;
use test_support::{SplitMix64, fixture};

fn traces(c: &mut Criterion) {
    let (mesh, geom) = fixture("icosphere.obj");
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

    let mut rng = SplitMix64::new(0x5eed);
    let batch: Vec<(SurfacePoint, [f64; 2])> = (0..1000)
        .map(|_| {
            let p = rng.face_point(&mesh);
            let phi = std::f64::consts::TAU * rng.next_f64();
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
