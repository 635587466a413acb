//! Compares distances on a flat mesh with an analytic reference file:
//! `flat_check MESH.obj REF.json`.
use halfedge::{SurfacePoint, VertexId};
use ich::{GeodesicSolver, Options};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let soup = halfedge::io::read_path(&args[1]).unwrap();
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&args[2]).unwrap()).unwrap();
    let (mesh, geom) = soup.to_mesh().unwrap();
    let p = soup.positions();
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    for s in r["sources"].as_array().unwrap() {
        let src = s["source"].as_u64().unwrap() as u32;
        let f = solver
            .solve(
                &[SurfacePoint::at_vertex(&mesh, VertexId(src)).unwrap()],
                &Options::default(),
            )
            .unwrap();
        let mut bad = 0;
        for (v, want) in s["analytic_all_vertices"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
        {
            let want = want.as_f64().unwrap();
            let d = f.distance(VertexId(v as u32));
            if (d - want).abs() > 1e-12 * want.max(0.05) {
                bad += 1;
                if bad < 6 {
                    println!("src {src} v {v} {:?} d {d} want {want}", p[v]);
                }
            }
        }
        println!("src {src}: bad {bad}, {:?}", f.stats);
    }
}
