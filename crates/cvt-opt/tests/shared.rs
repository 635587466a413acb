//! Remeshing quality on the shared real meshes (the paper's Table 1 level) and L-BFGS
//! against Lloyd from the same start (the paper's Fig. 7). Needs `../shared` beside the
//! checkout: prints SKIPPED without it, fails under CI=true.

use cvt_opt::quality::mesh_quality;
use cvt_opt::{Method, Options, optimize};
use halfedge::io::read_path;
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint};
use std::path::{Path, PathBuf};

fn shared_dir() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared");
    if dir.join("meshes").is_dir() {
        return Some(dir);
    }
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!("../shared is missing at {} and CI=true", dir.display());
    }
    eprintln!("SKIPPED: ../shared not found at {}", dir.display());
    None
}

fn load(shared: &Path, name: &str) -> (Vec<glam::DVec3>, Mesh, IntrinsicGeometry) {
    let soup = read_path(shared.join("meshes").join(name)).unwrap();
    let (mesh, geom) = soup.to_mesh().unwrap();
    (soup.positions(), mesh, geom)
}

/// Uniform random sites by area (splitmix64), as `icvt remesh --init random` does.
fn random_sites(mesh: &Mesh, geom: &IntrinsicGeometry, n: usize, seed: u64) -> Vec<SurfacePoint> {
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut cum = Vec::with_capacity(mesh.n_faces());
    let mut total = 0.0;
    for f in mesh.faces() {
        total += geom.face_area(f);
        cum.push(total);
    }
    (0..n)
        .map(|_| {
            let t = next() * total;
            let f = cum.partition_point(|&c| c <= t).min(mesh.n_faces() - 1);
            let r = next().sqrt();
            let v = next();
            SurfacePoint {
                face: FaceId(f as u32),
                bary: [1.0 - r, r * (1.0 - v), r * v],
            }
        })
        .collect()
}

#[test]
fn remeshing_reaches_the_papers_quality_and_keeps_the_genus_on_shared_meshes() {
    let Some(shared) = shared_dir() else { return };
    for (name, n, genus) in [
        ("eight.obj", 500, 2),
        ("kitten.obj", 1000, 1),
        ("bunny.obj", 1500, 0),
        ("fertility.obj", 2000, 4),
    ] {
        let (pos, mesh, geom) = load(&shared, name);
        let start = random_sites(&mesh, &geom, n, 0);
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
        let (_, mesh, geom) = load(&shared, name);
        let start = random_sites(&mesh, &geom, n, 0);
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
