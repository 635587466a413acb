//! Times one propagation: `time_one MESH VERTEX` (single source) or
//! `time_one MESH rN` (N random vertex sources, the bench's generator), optionally `keep`
//! (keep windows) and `pN` (split into N parts), and prints the window counters.
use halfedge::{Mesh, SurfacePoint, VertexId};
use ich::{GeodesicSolver, Options};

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

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let soup = halfedge::io::read_path(&args[1]).unwrap();
    let (mesh, geom) = soup.to_mesh().unwrap();
    let sources = match args[2].strip_prefix('r') {
        Some(n) => random_vertices(&mesh, n.parse().unwrap()),
        None => vec![SurfacePoint::at_vertex(&mesh, VertexId(args[2].parse().unwrap())).unwrap()],
    };
    let keep = args[3..].iter().any(|a| a == "keep");
    // `pN`: split into N parts (default: as `Options::parts` = 0 picks).
    let parts = args[3..]
        .iter()
        .find_map(|a| a.strip_prefix('p').and_then(|n| n.parse().ok()))
        .unwrap_or(0);
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    let options = Options {
        keep_windows: keep,
        parts,
        ..Options::default()
    };
    let mut best = f64::INFINITY;
    let mut field = None;
    for _ in 0..3 {
        let t = std::time::Instant::now();
        field = Some(solver.solve(&sources, &options).unwrap());
        best = best.min(t.elapsed().as_secs_f64());
    }
    let f = field.unwrap();
    let sum: f64 = f
        .distances()
        .iter()
        .cloned()
        .filter(|d| d.is_finite())
        .sum();
    println!(
        "{} V, {} sources, best of 3 {:.1} ms, sum {sum:.12e}, {:?}",
        mesh.n_vertices(),
        sources.len(),
        best * 1e3,
        f.stats
    );
}
