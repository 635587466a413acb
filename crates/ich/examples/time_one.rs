//! Times one propagation: `time_one MESH VERTEX` (single source) or
//! `time_one MESH rN` (N random vertex sources, the bench's generator), optionally `keep`
//! (keep windows) and `pN` (split into N parts), and prints the window counters.
use halfedge::{SurfacePoint, VertexId};
use ich::{GeodesicSolver, Options};
use test_support::distinct_vertices;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let soup = halfedge::io::read_path(&args[1]).unwrap();
    let (mesh, geom) = soup.to_mesh().unwrap();
    let sources = match args[2].strip_prefix('r') {
        Some(n) => distinct_vertices(&mesh, n.parse().unwrap(), 0x5eed),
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
