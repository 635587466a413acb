//! Output genus against input genus: an L-BFGS CVT (`cvt_opt::optimize`, random start by
//! area), its dual triangulation read back as a mesh (`halfedge`'s own connectivity, not
//! `gvd`'s report) and its topology compared with the input's: the same components, each
//! closed, the same total genus.

use super::{Inputs, Loaded, Row, guarded, uniform_sites};
use anyhow::Result;
use cvt_opt::{Method, Options, optimize};
use halfedge::TriangleSoup;

pub fn rows(inputs: &Inputs) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    // (name, sites, iterations)
    let fixtures: &[(&str, usize, usize)] = if inputs.quick {
        &[("torus", 150, 15)]
    } else {
        &[
            ("torus", 150, 15),
            ("double_torus", 200, 15),
            ("genus3", 300, 15),
        ]
    };
    for &(name, n, iters) in fixtures {
        rows.extend(guarded("genus kept", name, || {
            remesh(name, &inputs.fixture(name)?, n, iters)
        }));
    }
    if inputs.shared.is_some() {
        let shared: &[(&str, usize, usize)] = if inputs.quick {
            &[("kitten", 500, 15)]
        } else {
            &[
                ("kitten", 500, 15),
                ("eight", 300, 15),
                ("fertility", 600, 15),
            ]
        };
        for &(name, n, iters) in shared {
            rows.extend(guarded("genus kept", name, || {
                remesh(name, &inputs.shared_mesh(name)?, n, iters)
            }));
        }
    }
    Ok(rows)
}

fn remesh(name: &str, m: &Loaded, n: usize, iters: usize) -> Result<Vec<Row>> {
    let input = m.mesh.topology();
    let genus_in: i64 = input.iter().map(|c| c.genus()).sum();
    let start = uniform_sites(&m.mesh, &m.geometry, n, 0);
    let options = Options {
        method: Method::Lbfgs,
        max_iterations: iters,
        ..Options::default()
    };
    let out = optimize(&m.mesh, &m.geometry, &start, &options, |_| {})?;
    let e: Vec<f64> = out.iterations.iter().map(|i| i.energy).collect();
    if let [.., a, b] = e[..] {
        eprintln!(
            "  {name}: L-BFGS energy {:.6e} -> {:.6e}; the last iteration lowered it by {:.1e} relative",
            e[0],
            b,
            (a - b) / b
        );
    }
    let dual = out.last.diagram.dual();
    let positions: Vec<[f64; 3]> = out
        .sites
        .iter()
        .map(|s| s.position(&m.mesh, &m.positions).to_array())
        .collect();
    let soup = TriangleSoup::from_positions(&positions, dual.triangles.clone());
    let what = format!(
        "{n} sites, {} iterations, genus {genus_in} in",
        out.iterations.len() - 1
    );
    let (mesh, _) = match soup.to_mesh() {
        Ok(x) => x,
        Err(e) => {
            return Ok(vec![Row {
                pass: false,
                ..Row::new(
                    "output genus = input genus",
                    name,
                    format!(
                        "{what}; the dual is no mesh: {e}; problems {:?}",
                        dual.problems
                    ),
                    f64::NAN,
                    0.0,
                )
            }]);
        }
    };
    let output = mesh.topology();
    let genus_out: i64 = output.iter().map(|c| c.genus()).sum();
    let open = output.iter().filter(|c| c.boundary_loops > 0).count();
    let mut notes = Vec::new();
    if output.len() != input.len() {
        notes.push(format!(
            "{} components out, {} in",
            output.len(),
            input.len()
        ));
    }
    if open > 0 {
        notes.push(format!("{open} open components"));
    }
    if !dual.is_valid() {
        notes.push(format!("dual problems {:?}", dual.problems));
    }
    if dual.genus != Some(genus_out) {
        notes.push(format!("gvd reports genus {:?}", dual.genus));
    }
    let error = (genus_out - genus_in).abs() as f64;
    let n_text = format!(
        "{what}, {genus_out} out{}",
        if notes.is_empty() {
            String::new()
        } else {
            format!("; {}", notes.join("; "))
        }
    );
    let mut row = Row::new("output genus = input genus", name, n_text, error, 0.0);
    row.pass &= notes.is_empty();
    Ok(vec![row])
}
