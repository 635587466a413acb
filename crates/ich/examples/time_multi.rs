//! Times a multi-source propagation from `count` random vertices: `time_multi MESH COUNT`.
use halfedge::{SurfacePoint, VertexId};
use ich::{GeodesicSolver, Options};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let soup = halfedge::io::read_path(&args[1]).expect("mesh");
    let count: usize = args[2].parse().expect("count");
    let (mesh, geom) = soup.to_mesh().expect("valid mesh");
    let mut state = 0x5eed_u64;
    let mut chosen = std::collections::BTreeSet::new();
    while chosen.len() < count.min(mesh.n_vertices()) {
        state = state.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        chosen.insert(((z ^ (z >> 31)) % mesh.n_vertices() as u64) as u32);
    }
    let sources: Vec<SurfacePoint> = chosen
        .into_iter()
        .filter_map(|v| SurfacePoint::at_vertex(&mesh, VertexId(v)))
        .collect();
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let t = std::time::Instant::now();
    let f = solver.solve(&sources, &Options::default()).expect("solves");
    println!(
        "{} V, {} sources, {:.1} ms, {:?}",
        mesh.n_vertices(),
        sources.len(),
        t.elapsed().as_secs_f64() * 1e3,
        f.stats
    );
}
