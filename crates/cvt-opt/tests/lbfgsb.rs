//! The paper's L-BFGS-B route (feature `lbfgsb`): fixed base points, tangent offsets
//! optimised by the `lbfgsb` crate, re-based when offsets grow — against Lloyd and the
//! Riemannian L-BFGS from the same start. Run with `cargo test -p cvt-opt --features lbfgsb`.
#![cfg(feature = "lbfgsb")]

use cvt_opt::{Method, Options, optimize};
use test_support::{face_points_as_drawn, fixture};

#[test]
fn lbfgsb_lowers_the_energy_below_lloyds_and_is_compared_with_the_riemannian_lbfgs() {
    let (mesh, geom) = fixture("torus.obj");
    // 80 sites uniform by face, barycentrics as drawn.
    let start = face_points_as_drawn(&mesh, 80, 4);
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
    let lb = run(Method::LbfgsB, 60);
    let rl = run(Method::Lbfgs, 60);
    let reach = |o: &cvt_opt::Outcome| {
        o.iterations
            .iter()
            .find(|i| i.energy <= target)
            .map(|i| i.evaluations)
    };
    eprintln!(
        "torus 80 sites: Lloyd 40 iterations = {} evaluations; L-BFGS-B reaches it after {:?} (final {:.6e} after {}); Riemannian L-BFGS after {:?} (final {:.6e} after {})",
        lloyd.diagram_evaluations,
        reach(&lb),
        lb.iterations.last().unwrap().energy,
        lb.diagram_evaluations,
        reach(&rl),
        rl.iterations.last().unwrap().energy,
        rl.diagram_evaluations
    );
    let e: Vec<f64> = lb.iterations.iter().map(|i| i.energy).collect();
    assert!(
        e.windows(2).all(|w| w[1] < w[0]),
        "accepted L-BFGS-B points lower the energy"
    );
    assert!(
        reach(&lb).is_some(),
        "L-BFGS-B reaches Lloyd's 40-iteration energy"
    );
    assert!(lb.last.diagram.dual().is_valid());
}
