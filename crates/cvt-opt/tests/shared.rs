//! Remeshing quality on the shared real meshes (the paper's Table 1 level) and L-BFGS
//! against Lloyd from the same start (the paper's Fig. 7). Needs `../shared` beside the
//! checkout: prints SKIPPED without it, fails under CI=true.

use cvt_opt::quality::mesh_quality;
use cvt_opt::{Method, Options, optimize};
use test_support::{load, load_positions, shared_dir, uniform_by_area_as_drawn};

#[test]
fn remeshing_reaches_the_papers_quality_and_keeps_the_genus_on_shared_meshes() {
    let Some(shared) = shared_dir() else { return };
    for (name, n, genus) in [
        ("eight.obj", 500, 2),
        ("kitten.obj", 1000, 1),
        ("bunny.obj", 1500, 0),
        ("fertility.obj", 2000, 4),
    ] {
        let (pos, mesh, geom) = load_positions(shared.join("meshes").join(name));
        // Uniform by area, barycentrics as drawn (as `icvt remesh --init random` does).
        let start = uniform_by_area_as_drawn(&mesh, &geom, n, 0);
        let options = Options {
            method: Method::Lbfgs,
            max_iterations: 80,
            ..Options::default()
        };
        let t = std::time::Instant::now();
        let out = optimize(&mesh, &geom, &start, &options, |_| {}).unwrap();
        let dual = out.last.diagram.dual();
        let p: Vec<[f64; 3]> = out
            .sites
            .iter()
            .map(|s| s.position(&mesh, &pos).to_array())
            .collect();
        let q = mesh_quality(&p, &dual.triangles);
        eprintln!(
            "{name}: {n} sites, {} iterations, {} evaluations, {:.1}s: Q_avg {:.4} Q_min {:.4} \
             mean min angle {:.2} min angle {:.2} below30 {:.2}% irregular {}; genus {:?} manifold {} closed {}",
            out.iterations.len() - 1,
            out.diagram_evaluations,
            t.elapsed().as_secs_f64(),
            q.q_avg,
            q.q_min,
            q.angle_avg_deg,
            q.angle_min_deg,
            q.pct_angle_below_30,
            q.irregular_vertices,
            dual.genus,
            dual.manifold,
            dual.closed
        );
        assert!(
            dual.is_valid() && dual.closed,
            "{name}: {:?}",
            dual.problems
        );
        assert_eq!(dual.genus, Some(genus), "{name}: genus");
        assert!(q.q_avg >= 0.91, "{name}: Q_avg {}", q.q_avg);
        assert!(
            q.angle_avg_deg >= 52.0,
            "{name}: mean min angle {}",
            q.angle_avg_deg
        );
        assert!(
            q.angle_min_deg >= 25.0,
            "{name}: smallest angle {}",
            q.angle_min_deg
        );
    }
}

#[test]
fn lbfgs_reaches_lloyds_final_energy_in_fewer_evaluations_on_kitten_and_fertility() {
    let Some(shared) = shared_dir() else { return };
    for (name, n) in [("kitten.obj", 1000), ("fertility.obj", 2000)] {
        let (mesh, geom) = load(shared.join("meshes").join(name));
        let start = uniform_by_area_as_drawn(&mesh, &geom, n, 0);
        let run = |method, iters| {
            optimize(
                &mesh,
                &geom,
                &start,
                &Options {
                    method,
                    max_iterations: iters,
                    tolerance: Some(0.0),
                    ..Options::default()
                },
                |_| {},
            )
            .unwrap()
        };
        let lloyd = run(Method::Lloyd, 40);
        let target = lloyd.iterations.last().unwrap().energy * (1.0 + 1e-6);
        let lbfgs = run(Method::Lbfgs, 40);
        let curve = |o: &cvt_opt::Outcome| {
            o.iterations
                .iter()
                .map(|i| format!("{}:{:.8e}", i.evaluations, i.energy))
                .collect::<Vec<_>>()
                .join(" ")
        };
        eprintln!("{name} Lloyd (evaluations:energy): {}", curve(&lloyd));
        eprintln!("{name} L-BFGS (evaluations:energy): {}", curve(&lbfgs));
        let reached = lbfgs.iterations.iter().find(|i| i.energy <= target);
        let it = reached.unwrap_or_else(|| panic!("{name}: L-BFGS did not reach {target}"));
        eprintln!(
            "{name}: L-BFGS reached Lloyd's 40-iteration energy after {} evaluations (Lloyd: {})",
            it.evaluations, lloyd.diagram_evaluations
        );
        assert!(it.evaluations < lloyd.diagram_evaluations);
    }
}
