//! Times one single-source propagation: `time_one MESH VERTEX`.
use halfedge::{SurfacePoint, VertexId};
use ich::{GeodesicSolver, Options};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let soup = halfedge::io::read_path(&args[1]).unwrap();
    let src: u32 = args[2].parse().unwrap();
    let (mesh, geom) = soup.to_mesh().unwrap();
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let t = std::time::Instant::now();
    let f = solver
        .solve(
            &[SurfacePoint::at_vertex(&mesh, VertexId(src)).unwrap()],
            &Options::default(),
        )
        .unwrap();
    let max = f
        .distances()
        .iter()
        .cloned()
        .filter(|d| d.is_finite())
        .fold(0.0, f64::max);
    println!(
        "{} V, {:.1} ms, max {max}, {:?}",
        mesh.n_vertices(),
        t.elapsed().as_secs_f64() * 1e3,
        f.stats
    );
}
