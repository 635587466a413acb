//! Loading benchmarks: parse `turbineblade.obj` (199k faces) and build the half-edge
//! structure. Target: under 150 ms together; connectivity under 100 bytes per face.
//!
//! Needs `../shared/meshes` beside the checkout; without it the benchmark says so and
//! measures nothing.

use criterion::{Criterion, criterion_group, criterion_main};
use halfedge::io::{Format, read_bytes, read_path};
use halfedge::{IntrinsicGeometry, Mesh, inspect};
use std::hint::black_box;
use test_support::shared_path;

fn load(c: &mut Criterion) {
    for name in ["turbineblade", "horse"] {
        let path = shared_path(format!("meshes/{name}.obj"));
        let Ok(bytes) = std::fs::read(&path) else {
            eprintln!("SKIPPED: {} not found", path.display());
            return;
        };
        let soup = read_bytes(&bytes, Format::Obj).expect("shared mesh parses");
        let mesh = Mesh::from_triangles(soup.n_vertices(), &soup.faces).expect("valid mesh");
        eprintln!(
            "{name}: {} faces, connectivity {:.1} bytes/face",
            mesh.n_faces(),
            mesh.connectivity_bytes() as f64 / mesh.n_faces() as f64
        );
        let mut g = c.benchmark_group(name);
        g.sample_size(20);
        g.bench_function("read_file_and_build_halfedge", |b| {
            b.iter(|| {
                let soup = read_path(&path).expect("parses");
                black_box(Mesh::from_triangles(soup.n_vertices(), &soup.faces).expect("valid"))
            })
        });
        g.bench_function("parse_obj_from_memory", |b| {
            b.iter(|| black_box(read_bytes(&bytes, Format::Obj).expect("parses")))
        });
        g.bench_function("build_halfedge", |b| {
            b.iter(|| {
                black_box(Mesh::from_triangles(soup.n_vertices(), &soup.faces).expect("valid"))
            })
        });
        g.bench_function("intrinsic_geometry", |b| {
            b.iter(|| {
                black_box(IntrinsicGeometry::from_coords(&mesh, &soup.coords, 3).expect("valid"))
            })
        });
        g.bench_function("inspect_all_problems", |b| {
            b.iter(|| black_box(inspect(&soup)))
        });
        g.finish();
    }
}

criterion_group!(benches, load);
criterion_main!(benches);
