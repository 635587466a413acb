//! The convergence curve of one run, for choosing a stopping rule: per accepted iteration
//! the diagram evaluations so far, the energy (scale-free), its relative decrease over the
//! last `PLATEAU_WINDOW` iterations, the gradient norm, and the dual's quality (Q_avg,
//! Q_min, smallest angle, mean smallest angle), as tab-separated columns.
//!
//! `cargo run --release -p cvt-opt --example convergence -- MESH SITES [lloyd|lbfgs] [MAX_ITER] [SEED]`

use cvt_opt::init::{Init, starting_sites};
use cvt_opt::{Method, Options, PLATEAU_WINDOW, optimize_observed, quality::mesh_quality};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: convergence MESH SITES [lloyd|lbfgs] [MAX_ITER] [SEED]";
    let path = args.first().ok_or(usage)?;
    let n: usize = args.get(1).ok_or(usage)?.parse()?;
    let method = match args.get(2).map(String::as_str) {
        None | Some("lbfgs") => Method::Lbfgs,
        Some("lloyd") => Method::Lloyd,
        Some(m) => return Err(format!("unknown method {m}; {usage}").into()),
    };
    let max_iterations: usize = args.get(3).map_or(Ok(100), |s| s.parse())?;
    let seed: u64 = args.get(4).map_or(Ok(0), |s| s.parse())?;
    let soup = halfedge::io::read_path(path)?;
    let (mesh, geometry) = soup.to_mesh()?;
    let positions = soup.positions();
    let start = starting_sites(&mesh, &geometry, n, Init::Random, seed)?;
    let options = Options {
        method,
        max_iterations,
        tolerance: Some(0.0),
        plateau: None,
        ..Options::default()
    };
    println!(
        "iteration\tevaluations\tenergy\tdecrease_5\tgrad_norm\tq_avg\tq_min\ttheta_min\ttheta_avg"
    );
    let mut energies = Vec::new();
    let mut k = 0;
    optimize_observed(&mesh, &geometry, &start, &options, |it, sites, ev| {
        energies.push(it.energy);
        let decrease = energies
            .len()
            .checked_sub(PLATEAU_WINDOW + 1)
            .map_or(f64::NAN, |i| (energies[i] - it.energy) / energies[i]);
        let p: Vec<[f64; 3]> = sites
            .iter()
            .map(|s| s.position(&mesh, &positions).to_array())
            .collect();
        let q = mesh_quality(&p, &ev.diagram.dual().triangles);
        println!(
            "{k}\t{}\t{:.12e}\t{decrease:.3e}\t{:.3e}\t{:.4}\t{:.4}\t{:.2}\t{:.2}",
            it.evaluations,
            it.energy,
            it.grad_norm,
            q.q_avg,
            q.q_min,
            q.angle_min_deg,
            q.angle_avg_deg
        );
        k += 1;
    })?;
    Ok(())
}
