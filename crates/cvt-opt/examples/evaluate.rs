//! Times repeated CVT evaluations (`cvt_opt::evaluate`: propagation with kept windows,
//! exact diagram, per-cell integrals) at fixed random sites, for profiling one stage at a
//! time: `cargo run --release -p cvt-opt --example evaluate -- MESH SITES [REPEATS]`.
//! Prints the split of each evaluation and the energy (which must not change between
//! builds that claim to be behaviour-free). The environment variable `CHORD` sets the
//! diagram's chord tolerance (relative to the mean edge length; default 1e-6); `CELLS`
//! prints the diagram's stats, its sizes (pieces, points, bisector polylines and their
//! points) and every cell's mass and energy on stderr.

use ich::GeodesicSolver;
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: evaluate MESH SITES [REPEATS]");
        std::process::exit(2);
    }
    let sites_n: usize = args[2].parse().expect("SITES is a count");
    let repeats: usize = args
        .get(3)
        .map_or(1, |r| r.parse().expect("REPEATS is a count"));
    let (mesh, geom) = test_support::load(Path::new(&args[1]));
    let sites = test_support::uniform_by_area(&mesh, &geom, sites_n, 0x5eed);
    let mut options = gvd::Options::default();
    if let Ok(t) = std::env::var("CHORD") {
        options.chord_tolerance = t.parse().unwrap();
    }
    let mut solver = GeodesicSolver::new(&mesh, &geom);
    for _ in 0..repeats {
        let e = cvt_opt::evaluate(&mesh, &geom, &mut solver, &sites, None, &options)
            .expect("evaluates");
        if std::env::var("CELLS").is_ok() {
            eprintln!("stats {:?}", e.diagram.stats);
            let curve_points: usize = e.diagram.bisectors.iter().map(|b| b.points.len()).sum();
            eprintln!(
                "pieces {} points {} bisectors {} bisector points {}",
                e.diagram.pieces.len(),
                e.diagram.points.len(),
                e.diagram.bisectors.len(),
                curve_points
            );
            for (i, c) in e.cells.iter().enumerate() {
                eprintln!("cell {i} {:.15e} {:.15e}", c.mass, c.energy);
            }
        }
        println!(
            "total {:.3} s: propagation {:.3}, diagram {:.3}, integrals {:.3}; energy {:.15e}",
            e.time.total(),
            e.time.geodesic,
            e.time.diagram,
            e.time.centers,
            e.energy
        );
    }
}
