//! The intrinsic CVT against analytic expectations: on the flat square it is the Euclidean
//! CVT (compared with a direct Euclidean Lloyd from the same start), Lloyd never raises the
//! energy, L-BFGS gets lower in fewer evaluations, and results do not depend on the thread
//! count.

use cvt_opt::{Cancel, Method, Options, PLATEAU_WINDOW, StopReason, optimize};
use halfedge::SurfacePoint;
use test_support::{SplitMix64, fixture, fixture_positions};

/// The Euclidean Voronoi cell of site `i` in the unit square, by half-plane clipping.
fn euclidean_cell(sites: &[[f64; 2]], i: usize) -> Vec<[f64; 2]> {
    let mut poly = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let p = sites[i];
    for (j, q) in sites.iter().enumerate() {
        if j == i {
            continue;
        }
        // Keep x with (x - m) . (q - p) <= 0, m the midpoint.
        let n = [q[0] - p[0], q[1] - p[1]];
        let m = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
        let f = |x: [f64; 2]| (x[0] - m[0]) * n[0] + (x[1] - m[1]) * n[1];
        let mut out = Vec::new();
        for k in 0..poly.len() {
            let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
            let (fa, fb) = (f(a), f(b));
            if fa <= 0.0 {
                out.push(a);
            }
            if (fa < 0.0) != (fb < 0.0) && fa != fb {
                let t = fa / (fa - fb);
                out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
            }
        }
        poly = out;
    }
    poly
}

fn centroid(poly: &[[f64; 2]]) -> [f64; 2] {
    let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let c = p[0] * q[1] - q[0] * p[1];
        a += c;
        cx += (p[0] + q[0]) * c;
        cy += (p[1] + q[1]) * c;
    }
    [cx / (3.0 * a), cy / (3.0 * a)]
}

#[test]
fn flat_square_lloyd_equals_euclidean_lloyd_and_never_raises_the_energy() {
    let (pos, mesh, geom) = fixture_positions("flat_grid.obj");
    let mut rng = SplitMix64::new(21);
    let start: Vec<SurfacePoint> = (0..10).map(|_| rng.face_point(&mesh)).collect();
    let iters = 8;
    let options = Options {
        method: Method::Lloyd,
        max_iterations: iters,
        tolerance: Some(0.0),
        ..Options::default()
    };
    let out = optimize(&mesh, &geom, &start, &options, |_| {}).unwrap();
    assert_eq!(out.iterations.len(), iters + 1);
    for w in out.iterations.windows(2) {
        assert!(
            w[1].energy <= w[0].energy * (1.0 + 1e-12),
            "energy rose: {} -> {}",
            w[0].energy,
            w[1].energy
        );
    }
    // Direct Euclidean Lloyd from the same start.
    let mut e: Vec<[f64; 2]> = start
        .iter()
        .map(|s| {
            let p = s.position(&mesh, &pos);
            [p.x, p.y]
        })
        .collect();
    for _ in 0..iters {
        e = (0..e.len())
            .map(|i| centroid(&euclidean_cell(&e, i)))
            .collect();
    }
    let edge = geom.mean_edge_length();
    let mut worst: f64 = 0.0;
    for (s, want) in out.sites.iter().zip(&e) {
        let p = s.position(&mesh, &pos);
        worst = worst.max((p.x - want[0]).hypot(p.y - want[1]) / edge);
    }
    eprintln!(
        "flat Lloyd vs Euclidean Lloyd after {iters} iterations: worst {worst:.2e} mean edges"
    );
    assert!(
        worst < 1e-9,
        "intrinsic Lloyd differs from Euclidean Lloyd by {worst:e} edges"
    );
}

#[test]
fn sphere_lloyd_never_raises_the_energy() {
    let (mesh, geom) = fixture("icosphere.obj");
    let mut rng = SplitMix64::new(8);
    let start: Vec<SurfacePoint> = (0..40).map(|_| rng.face_point(&mesh)).collect();
    let options = Options {
        max_iterations: 15,
        tolerance: Some(0.0),
        ..Options::default()
    };
    let out = optimize(&mesh, &geom, &start, &options, |_| {}).unwrap();
    for w in out.iterations.windows(2) {
        assert!(
            w[1].energy <= w[0].energy * (1.0 + 1e-12),
            "energy rose: {} -> {}",
            w[0].energy,
            w[1].energy
        );
    }
    let dual = out.last.diagram.dual();
    assert!(dual.is_valid(), "{:?}", dual.problems);
    assert_eq!(dual.genus, Some(0));
}

#[test]
fn stop_reason_says_whether_the_cap_or_the_tolerance_ended_the_run() {
    let (mesh, geom) = fixture("icosphere.obj");
    let mut rng = SplitMix64::new(8);
    let start: Vec<SurfacePoint> = (0..40).map(|_| rng.face_point(&mesh)).collect();
    for method in [Method::Lloyd, Method::Lbfgs] {
        let capped = Options {
            method,
            max_iterations: 3,
            tolerance: Some(0.0),
            ..Options::default()
        };
        let out = optimize(&mesh, &geom, &start, &capped, |_| {}).unwrap();
        assert_eq!(out.stop, StopReason::IterationCap, "{method:?}");
        assert!(!out.converged);
        assert_eq!(out.iterations.len(), 4, "{method:?}: start + 3 iterations");
        // A tolerance every start meets ends the run before its first step.
        let loose = Options {
            method,
            max_iterations: 3,
            tolerance: Some(1e6),
            ..Options::default()
        };
        let out = optimize(&mesh, &geom, &start, &loose, |_| {}).unwrap();
        assert_eq!(out.stop, StopReason::Tolerance, "{method:?}");
        assert!(out.converged);
        assert_eq!(out.iterations.len(), 1, "{method:?}: the start only");
    }
}

#[test]
fn an_energy_plateau_a_spent_time_budget_or_a_passed_memory_limit_ends_the_run_with_its_reason() {
    let (mesh, geom) = fixture("icosphere.obj");
    let mut rng = SplitMix64::new(8);
    let start: Vec<SurfacePoint> = (0..40).map(|_| rng.face_point(&mesh)).collect();
    for method in [Method::Lloyd, Method::Lbfgs] {
        let eps = 1e-3;
        let options = Options {
            method,
            max_iterations: 200,
            tolerance: Some(0.0),
            plateau: Some(eps),
            coarse_chord: None,
            ..Options::default()
        };
        let out = optimize(&mesh, &geom, &start, &options, |_| {}).unwrap();
        assert_eq!(out.stop, StopReason::EnergyPlateau, "{method:?}");
        assert!(!out.converged);
        let e: Vec<f64> = out.iterations.iter().map(|i| i.energy).collect();
        let k = e.len() - 1;
        assert!(k > PLATEAU_WINDOW && k < 200, "{method:?}: {k} iterations");
        let gain = |j: usize| (e[j - PLATEAU_WINDOW] - e[j]) / e[j - PLATEAU_WINDOW];
        assert!(
            gain(k) < eps,
            "{method:?}: the last window gained {}",
            gain(k)
        );
        for j in PLATEAU_WINDOW..k {
            assert!(
                gain(j) >= eps,
                "{method:?}: iteration {j} gained {} already",
                gain(j)
            );
        }
        // Without the test the same run goes on to the cap.
        let off = Options {
            plateau: None,
            max_iterations: k + 3,
            ..options
        };
        let out = optimize(&mesh, &geom, &start, &off, |_| {}).unwrap();
        assert_eq!(out.stop, StopReason::IterationCap, "{method:?}");
        assert_eq!(out.iterations.len(), k + 4);
    }
    // A budget already spent ends the run after its start, with the start's sites.
    for method in [Method::Lloyd, Method::Lbfgs] {
        let spent = Options {
            method,
            time_budget: Some(std::time::Duration::ZERO),
            ..Options::default()
        };
        let out = optimize(&mesh, &geom, &start, &spent, |_| {}).unwrap();
        assert_eq!(out.stop, StopReason::TimeBudget, "{method:?}");
        assert_eq!(out.iterations.len(), 1);
        assert_eq!(out.sites, start);
    }
    // A resident-size limit already passed ends the run after its start (Linux, where
    // the resident size can be read).
    if cvt_opt::memory::resident_bytes().is_some() {
        for method in [Method::Lloyd, Method::Lbfgs] {
            let small = Options {
                method,
                max_resident: Some(1),
                ..Options::default()
            };
            let out = optimize(&mesh, &geom, &start, &small, |_| {}).unwrap();
            assert_eq!(out.stop, StopReason::MemoryLimit, "{method:?}");
            assert_eq!(out.iterations.len(), 1);
            assert_eq!(out.sites, start);
        }
    } else {
        eprintln!("skipped the memory limit: the resident size cannot be read here");
    }
    // A plateau that is not a finite fraction >= 0 is refused.
    for bad in [-1e-3, f64::NAN, f64::INFINITY] {
        let options = Options {
            plateau: Some(bad),
            ..Options::default()
        };
        assert!(matches!(
            optimize(&mesh, &geom, &start, &options, |_| {}),
            Err(cvt_opt::Error::InvalidOption { .. })
        ));
    }
}

#[test]
fn a_coarse_first_phase_hands_over_to_exact_diagrams_and_ends_on_the_exact_energy() {
    let (mesh, geom) = fixture("icosphere.obj");
    let mut rng = SplitMix64::new(8);
    let start: Vec<SurfacePoint> = (0..40).map(|_| rng.face_point(&mesh)).collect();
    // The energy of a fresh exact evaluation at some sites.
    let exact = |sites: &[SurfacePoint]| {
        let mut solver = ich::GeodesicSolver::new(&mesh, &geom);
        let diagram = gvd::Options::default();
        cvt_opt::evaluate(&mesh, &geom, &mut solver, sites, None, &diagram)
            .unwrap()
            .energy
    };
    for method in [Method::Lloyd, Method::Lbfgs] {
        let options = Options {
            method,
            max_iterations: 200,
            tolerance: Some(0.0),
            plateau: Some(1e-3),
            coarse_chord: Some(1e-2),
            ..Options::default()
        };
        let out = optimize(&mesh, &geom, &start, &options, |_| {}).unwrap();
        assert_eq!(out.stop, StopReason::EnergyPlateau, "{method:?}");
        let its = &out.iterations;
        let k = its.len() - 1;
        // Coarse iterations first, long enough for their own plateau, then exact ones to
        // the end, long enough for the exact plateau.
        let switch = its.iter().position(|i| !i.coarse).unwrap();
        assert!(switch > PLATEAU_WINDOW, "{method:?}: switched at {switch}");
        assert!(its[..switch].iter().all(|i| i.coarse));
        assert!(its[switch..].iter().all(|i| !i.coarse));
        assert!(k - switch >= PLATEAU_WINDOW, "{method:?}: {switch} of {k}");
        // The last evaluation is an exact one, bit for bit.
        assert_eq!(out.last.energy, exact(&out.sites), "{method:?}");
        let recorded = its[k].energy * geom.total_area().powi(2);
        assert!(
            (recorded - out.last.energy).abs() <= 1e-14 * out.last.energy,
            "{method:?}: the last record {recorded} is not the last evaluation {}",
            out.last.energy
        );
        if method == Method::Lloyd {
            // One evaluation per iteration, and one more for the switch.
            assert_eq!(out.diagram_evaluations, its.len() + 1);
        }
    }
    // A run capped in the first phase keeps its cap and still ends on an exact evaluation.
    let capped = Options {
        max_iterations: 3,
        tolerance: Some(0.0),
        plateau: None,
        coarse_chord: Some(1e-2),
        ..Options::default()
    };
    let out = optimize(&mesh, &geom, &start, &capped, |_| {}).unwrap();
    assert_eq!(out.stop, StopReason::IterationCap);
    assert_eq!(out.iterations.len(), 4);
    assert!(out.iterations[..3].iter().all(|i| i.coarse));
    assert!(!out.iterations[3].coarse);
    assert_eq!(out.last.energy, exact(&out.sites));
    // Without a coarse phase no iteration is coarse.
    let single = Options {
        coarse_chord: None,
        ..capped.clone()
    };
    let out = optimize(&mesh, &geom, &start, &single, |_| {}).unwrap();
    assert!(out.iterations.iter().all(|i| !i.coarse));
    assert_eq!(out.diagram_evaluations, 4);
    // A coarse chord that is not a finite tolerance > 0 is refused.
    for bad in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let options = Options {
            coarse_chord: Some(bad),
            ..Options::default()
        };
        assert!(matches!(
            optimize(&mesh, &geom, &start, &options, |_| {}),
            Err(cvt_opt::Error::InvalidOption { .. })
        ));
    }
}

#[test]
fn a_token_cancelled_during_a_run_stops_it_before_the_next_iteration() {
    let (mesh, geom) = fixture("icosphere.obj");
    let mut rng = SplitMix64::new(8);
    let start: Vec<SurfacePoint> = (0..40).map(|_| rng.face_point(&mesh)).collect();
    for method in [Method::Lloyd, Method::Lbfgs] {
        let cancel = Cancel::new();
        let options = Options {
            method,
            max_iterations: 50,
            tolerance: Some(0.0),
            plateau: None,
            cancel: Some(cancel.clone()),
            ..Options::default()
        };
        // Triggered from the progress callback once two iterations were accepted.
        let out = optimize(&mesh, &geom, &start, &options, |it| {
            if it.evaluations >= 3 {
                cancel.cancel();
            }
        })
        .unwrap();
        assert_eq!(out.stop, StopReason::Cancelled, "{method:?}");
        assert!(cancel.is_cancelled());
        let k = out.iterations.len() - 1;
        assert!((1..50).contains(&k), "{method:?}: {k} iterations");
        // The run stopped right after the iteration that triggered the token.
        assert!(out.iterations[k].evaluations >= 3);
        assert!(out.iterations[k - 1].evaluations < 3);
        // The same token stays triggered: a new run with it makes no step.
        let again = optimize(&mesh, &geom, &start, &options, |_| {}).unwrap();
        assert_eq!(again.stop, StopReason::Cancelled);
        assert_eq!(again.iterations.len(), 1);
        assert_eq!(again.sites, start);
        // Tokens compare by identity.
        assert_eq!(cancel, cancel.clone());
        assert_ne!(cancel, Cancel::new());
    }
}

#[test]
fn lbfgs_reaches_lloyds_energy_in_fewer_evaluations_on_the_torus() {
    let (mesh, geom) = fixture("torus.obj");
    let mut rng = SplitMix64::new(4);
    let start: Vec<SurfacePoint> = (0..80).map(|_| rng.face_point(&mesh)).collect();
    let lloyd = optimize(
        &mesh,
        &geom,
        &start,
        &Options {
            max_iterations: 40,
            tolerance: Some(0.0),
            ..Options::default()
        },
        |_| {},
    )
    .unwrap();
    let target = lloyd.iterations.last().unwrap().energy * (1.0 + 1e-6);
    let lbfgs = optimize(
        &mesh,
        &geom,
        &start,
        &Options {
            method: Method::Lbfgs,
            max_iterations: 60,
            tolerance: Some(0.0),
            ..Options::default()
        },
        |_| {},
    )
    .unwrap();
    let reached = lbfgs.iterations.iter().find(|it| it.energy <= target);
    eprintln!(
        "Lloyd 40 iterations: energy {:.10e}; L-BFGS: {:?}",
        target,
        lbfgs
            .iterations
            .iter()
            .map(|i| (i.evaluations, i.energy))
            .collect::<Vec<_>>()
    );
    let it = reached.expect("L-BFGS reaches Lloyd's final energy");
    assert!(
        it.evaluations < lloyd.diagram_evaluations,
        "{} vs {}",
        it.evaluations,
        lloyd.diagram_evaluations
    );
}

#[test]
fn results_are_bit_identical_with_one_three_and_eight_threads() {
    let (mesh, geom) = fixture("double_torus.obj");
    let mut rng = SplitMix64::new(9);
    let start: Vec<SurfacePoint> = (0..60).map(|_| rng.face_point(&mesh)).collect();
    let mut results = Vec::new();
    for threads in [1, 3, 8] {
        for method in [Method::Lloyd, Method::Lbfgs] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let out = pool.install(|| {
                optimize(
                    &mesh,
                    &geom,
                    &start,
                    &Options {
                        method,
                        max_iterations: 4,
                        ..Options::default()
                    },
                    |_| {},
                )
                .unwrap()
            });
            let bits: Vec<u64> = out
                .sites
                .iter()
                .flat_map(|s| {
                    [
                        s.face.0 as u64,
                        s.bary[0].to_bits(),
                        s.bary[1].to_bits(),
                        s.bary[2].to_bits(),
                    ]
                })
                .chain(out.iterations.iter().map(|i| i.energy.to_bits()))
                .collect();
            results.push((threads, method, bits));
        }
    }
    for r in &results[2..] {
        let base = results.iter().find(|b| b.1 == r.1).unwrap();
        assert!(
            base.2 == r.2,
            "{:?} with {} threads differs from 1 thread",
            r.1,
            r.0
        );
    }
}

#[test]
fn polygon_centre_and_area_centre_lloyd_both_lower_the_energy_to_within_a_percent() {
    let (mesh, geom) = fixture("icosphere.obj");
    let mut rng = SplitMix64::new(12);
    let start: Vec<SurfacePoint> = (0..40).map(|_| rng.face_point(&mesh)).collect();
    let run = |center| {
        optimize(
            &mesh,
            &geom,
            &start,
            &Options {
                center,
                max_iterations: 10,
                tolerance: Some(0.0),
                ..Options::default()
            },
            |_| {},
        )
        .unwrap()
    };
    let area = run(cvt_opt::Center::Area);
    let poly = run(cvt_opt::Center::Polygon);
    let e = |o: &cvt_opt::Outcome| o.iterations.iter().map(|i| i.energy).collect::<Vec<_>>();
    eprintln!("energy per iteration, area centre:    {:?}", e(&area));
    eprintln!("energy per iteration, polygon centre: {:?}", e(&poly));
    let (ea, ep) = (e(&area), e(&poly));
    assert!(
        ep.last().unwrap() < &ep[0],
        "polygon-centre Lloyd lowers the energy"
    );
    assert!(ea.last().unwrap() < &ea[0]);
    // Both are approximations of the Riemannian centre of mass; they end close.
    assert!((ea.last().unwrap() / ep.last().unwrap() - 1.0).abs() < 0.01);
    assert!(poly.last.diagram.dual().is_valid());
}

#[test]
fn degree_two_energy_rule_agrees_with_a_refined_integration_of_the_exact_cells() {
    // The energy's quadrature (degree-2 interior rule on every exact piece) against the
    // same integrand on pieces refined three times by midpoint subdivision (64 sub-triangles
    // per piece): on the flat grid the integrand is a quadratic (exact), on the icosphere the
    // log map is affine inside each window's region, so the difference comes only from pieces
    // that straddle window boundaries.
    for (name, n, tol) in [("flat_grid.obj", 12, 1e-12), ("icosphere.obj", 30, 1e-4)] {
        let (mesh, geom) = fixture(name);
        let mut rng = SplitMix64::new(31);
        let sites: Vec<SurfacePoint> = (0..n).map(|_| rng.face_point(&mesh)).collect();
        let mut solver = ich::GeodesicSolver::new(&mesh, &geom);
        let ev = cvt_opt::evaluate(
            &mesh,
            &geom,
            &mut solver,
            &sites,
            None,
            &gvd::Options::default(),
        )
        .unwrap();
        let rule = [
            [2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0],
            [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
            [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0],
        ];
        let mut fine = 0.0;
        for p in &ev.diagram.pieces {
            if p.cell as usize >= n {
                continue;
            }
            // Three levels of midpoint subdivision in barycentric coordinates of the face.
            let mut tris = vec![p.bary];
            for _ in 0..3 {
                let mut next = Vec::with_capacity(tris.len() * 4);
                for t in &tris {
                    let m = |a: [f64; 3], b: [f64; 3]| -> [f64; 3] {
                        std::array::from_fn(|j| 0.5 * (a[j] + b[j]))
                    };
                    let (ab, bc, ca) = (m(t[0], t[1]), m(t[1], t[2]), m(t[2], t[0]));
                    next.extend([[t[0], ab, ca], [ab, t[1], bc], [ca, bc, t[2]], [ab, bc, ca]]);
                }
                tris = next;
            }
            let w = p.area / tris.len() as f64 / 3.0;
            for t in &tris {
                for r in rule {
                    let bary: [f64; 3] =
                        std::array::from_fn(|j| (0..3).map(|k| r[k] * t[k][j]).sum());
                    let q = SurfacePoint { face: p.face, bary };
                    let l = ev
                        .field
                        .log_from(&mesh, &geom, &q, p.cell as usize)
                        .unwrap();
                    fine += w * l.distance * l.distance;
                }
            }
        }
        let rel = (ev.energy - fine).abs() / fine;
        eprintln!(
            "{name}: degree-2 rule energy {:.12e}, refined {:.12e}, relative difference {rel:.2e}",
            ev.energy, fine
        );
        assert!(rel < tol, "{name}: {rel:e}");
    }
}

/// An evaluation whose interrupt (`gvd::Options::interrupt`, which reaches the propagation
/// too) was triggered is given up with an error that `Error::is_interrupted` tells from a
/// failure and from a deadline. This is how a cancel token or the memory guard cuts an
/// evaluation under way.
#[test]
fn an_evaluation_whose_interrupt_was_triggered_is_given_up_not_failed() {
    let (mesh, geom) = fixture("spring.obj");
    let sites = test_support::uniform_by_area(&mesh, &geom, 300, 9);
    let mut solver = ich::GeodesicSolver::new(&mesh, &geom);
    let interrupt = ich::Interrupt::new();
    interrupt.trigger();
    let stopped = gvd::Options {
        interrupt: Some(interrupt),
        ..gvd::Options::default()
    };
    let err = cvt_opt::evaluate(&mesh, &geom, &mut solver, &sites, None, &stopped).unwrap_err();
    assert!(err.is_interrupted() && !err.is_deadline(), "{err:?}");
    assert!(!cvt_opt::Error::NoSites.is_interrupted());
}

/// An evaluation whose deadline (`gvd::Options::deadline`, which bounds the propagation
/// too) has passed is given up with an error that `Error::is_deadline` tells from a
/// failure; one whose deadline is far gives the same energy and cells as none. This is how
/// a run's time budget cuts an evaluation under way.
#[test]
fn an_evaluation_past_its_deadline_is_given_up_and_a_far_deadline_changes_nothing() {
    let (mesh, geom) = fixture("spring.obj");
    let sites = test_support::uniform_by_area(&mesh, &geom, 300, 9);
    let mut solver = ich::GeodesicSolver::new(&mesh, &geom);
    let past = gvd::Options {
        deadline: Some(std::time::Instant::now()),
        ..gvd::Options::default()
    };
    let err = cvt_opt::evaluate(&mesh, &geom, &mut solver, &sites, None, &past).unwrap_err();
    assert!(err.is_deadline(), "{err:?}");
    assert!(!cvt_opt::Error::NoSites.is_deadline());
    let far = gvd::Options {
        deadline: Some(std::time::Instant::now() + std::time::Duration::from_secs(3600)),
        ..gvd::Options::default()
    };
    let a = cvt_opt::evaluate(
        &mesh,
        &geom,
        &mut solver,
        &sites,
        None,
        &gvd::Options::default(),
    )
    .unwrap();
    let b = cvt_opt::evaluate(&mesh, &geom, &mut solver, &sites, None, &far).unwrap();
    assert_eq!(a.energy.to_bits(), b.energy.to_bits());
    assert_eq!(a.diagram.pieces, b.diagram.pieces);
}
