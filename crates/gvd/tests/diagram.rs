//! Exactness of the geodesic Voronoi diagram on analytic cases: the flat grid against a
//! direct Euclidean Voronoi/Delaunay computation, the icosphere with the icosahedron's
//! vertices as sites, closed surfaces of genus 1 and 2, and area and labelling checks.

use glam::DVec3;
use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint, VertexId};
use test_support::{SplitMix64, fixture, fixture_positions};

mod common;

fn diagram(
    mesh: &Mesh,
    geom: &IntrinsicGeometry,
    sites: &[SurfacePoint],
) -> (ich::DistanceField, gvd::Diagram) {
    let field = common::kept_field(mesh, geom, sites);
    let d = gvd::compute(mesh, geom, &field, &gvd::Options::default()).unwrap();
    (field, d)
}

#[test]
fn flat_grid_bisectors_branch_points_and_dual_match_the_euclidean_voronoi_diagram() {
    for name in ["flat_grid.obj", "flat_grid_jittered.obj"] {
        let (pos, mesh, geom) = fixture_positions(name);
        let mut rng = SplitMix64::new(3);
        let sites: Vec<SurfacePoint> = (0..12).map(|_| rng.face_point(&mesh)).collect();
        let sp: Vec<DVec3> = sites.iter().map(|s| s.position(&mesh, &pos)).collect();
        let (_, d) = diagram(&mesh, &geom, &sites);
        let nearest = |x: DVec3| -> f64 {
            sp.iter()
                .map(|s| (*s - x).length())
                .fold(f64::INFINITY, f64::min)
        };
        let mut worst: f64 = 0.0;
        for b in &d.bisectors {
            for &p in &b.points {
                let x = d.points[p as usize].position(&mesh, &pos);
                let (dl, dr) = (
                    (sp[b.left as usize] - x).length(),
                    (sp[b.right as usize] - x).length(),
                );
                let e = (dl - dr).abs().max(dl - nearest(x));
                worst = worst.max(e);
            }
        }
        assert!(
            worst < 1e-12,
            "{name}: bisector point off the Euclidean bisector by {worst:.2e}"
        );
        let mut worst_b: f64 = 0.0;
        for b in &d.branch_points {
            assert!(b.exact, "{name}: branch point not exact");
            let x = d.points[b.point as usize].position(&mesh, &pos);
            let ds: Vec<f64> = b
                .sites
                .iter()
                .map(|&s| (sp[s as usize] - x).length())
                .collect();
            for &v in &ds {
                worst_b = worst_b.max((v - ds[0]).abs()).max(v - nearest(x));
            }
        }
        assert!(worst_b < 1e-12, "{name}: branch point error {worst_b:.2e}");
        // Dual = Delaunay: no site strictly inside any dual triangle's circumcircle.
        let dual = d.dual();
        assert!(!dual.triangles.is_empty());
        for t in &dual.triangles {
            let [a, b, c] = t.map(|i| sp[i as usize]);
            // Circumcentre in the plane z = 0.
            let (ax, ay, bx, by, cx, cy) = (a.x, a.y, b.x, b.y, c.x, c.y);
            let den = 2.0 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by));
            let ux = ((ax * ax + ay * ay) * (by - cy)
                + (bx * bx + by * by) * (cy - ay)
                + (cx * cx + cy * cy) * (ay - by))
                / den;
            let uy = ((ax * ax + ay * ay) * (cx - bx)
                + (bx * bx + by * by) * (ax - cx)
                + (cx * cx + cy * cy) * (bx - ax))
                / den;
            let centre = DVec3::new(ux, uy, 0.0);
            let r = (a - centre).length();
            for (i, s) in sp.iter().enumerate() {
                if !t.contains(&(i as u32)) {
                    assert!(
                        (*s - centre).length() > r - 1e-12,
                        "{name}: site {i} inside circumcircle of {t:?}"
                    );
                }
            }
            // Counter-clockwise like the surface (normal +z).
            assert!(
                (b - a).cross(c - a).z > 0.0,
                "{name}: dual triangle {t:?} is clockwise"
            );
        }
        let total: f64 = d.cells.iter().map(|c| c.area).sum();
        assert!(
            (total - geom.total_area()).abs() < 1e-12 * geom.total_area(),
            "{name}: areas sum {total}"
        );
        // Flat bisectors are straight: every point of every piece is in the right cell.
        for p in &d.pieces {
            for b in [[1.0 / 3.0; 3], [0.8, 0.1, 0.1], [0.1, 0.1, 0.8]] {
                let x: DVec3 = (0..3)
                    .map(|k| {
                        let q = SurfacePoint {
                            face: p.face,
                            bary: p.bary[k],
                        };
                        q.position(&mesh, &pos) * b[k]
                    })
                    .sum();
                let own = (sp[p.cell as usize] - x).length();
                assert!(
                    own <= nearest(x) + 1e-12,
                    "{name}: piece of cell {} misplaced",
                    p.cell
                );
            }
        }
        eprintln!(
            "{name}: worst bisector error {worst:.2e}, branch {worst_b:.2e}, {} dual triangles, stats {:?}",
            dual.triangles.len(),
            d.stats
        );
    }
}

#[test]
fn icosphere_with_icosahedron_vertex_sites_has_twelve_equal_pentagons_and_an_icosahedron_dual() {
    let (mesh, geom) = fixture("icosphere.obj");
    let sites: Vec<SurfacePoint> = (0..12)
        .map(|v| SurfacePoint::at_vertex(&mesh, VertexId(v)).unwrap())
        .collect();
    let (_, d) = diagram(&mesh, &geom, &sites);
    let area = geom.total_area();
    for (i, c) in d.cells.iter().enumerate() {
        assert!(
            (c.area - area / 12.0).abs() < 1e-9 * area,
            "cell {i} area {} vs {}",
            c.area,
            area / 12.0
        );
        assert!(c.is_disk, "cell {i} not a disk");
        assert_eq!(c.corners.len(), 5, "cell {i} corners");
    }
    let dual = d.dual();
    assert_eq!(dual.triangles.len(), 20);
    assert_eq!(dual.genus, Some(0));
    assert!(dual.is_valid(), "{:?}", dual.problems);
}

#[test]
fn torus_and_double_torus_duals_are_closed_manifolds_of_genus_one_and_two() {
    for (name, genus, n) in [("torus.obj", 1, 60), ("double_torus.obj", 2, 120)] {
        let (mesh, geom) = fixture(name);
        let mut rng = SplitMix64::new(17);
        let sites: Vec<SurfacePoint> = (0..n).map(|_| rng.face_point(&mesh)).collect();
        let (field, d) = diagram(&mesh, &geom, &sites);
        let dual = d.dual();
        assert!(dual.is_valid(), "{name}: {:?}", dual.problems);
        assert_eq!(dual.genus, Some(genus), "{name}");
        let total: f64 = d.cells.iter().map(|c| c.area).sum();
        assert!((total - geom.total_area()).abs() < 1e-12 * geom.total_area());
        // Cells are right: at points of the pieces, the own site is nearest, up to the
        // bisector polylines' chord tolerance (curved bisectors are polylines whose
        // chords stay within `chord_tolerance` of the curve; pieces follow the chords).
        let edge = geom.mean_edge_length();
        let tol = 2.0 * gvd::Options::default().chord_tolerance * edge + 1e-12 * edge;
        for p in d.pieces.iter().step_by(7) {
            let b = [0.2, 0.3, 0.5];
            let bary: [f64; 3] = std::array::from_fn(|j| (0..3).map(|k| b[k] * p.bary[k][j]).sum());
            let q = SurfacePoint { face: p.face, bary };
            let got = field.query(&mesh, &geom, &q).unwrap();
            let mut cands = Vec::new();
            field.candidates(&mesh, &geom, &q, &mut cands);
            let own = cands
                .iter()
                .find(|c| c.source == p.cell as usize)
                .map(|c| c.distance);
            let own = own.expect("own site has a candidate in its piece");
            assert!(
                own <= got.distance + tol,
                "{name}: piece of cell {} is nearer to {}: {} vs {} (piece {:?})",
                p.cell,
                got.source,
                own,
                got.distance,
                p
            );
        }
        eprintln!("{name}: {} sites, stats {:?}", n, d.stats);
    }
}

#[test]
fn too_few_sites_on_genus_three_name_the_non_disk_cells() {
    let (mesh, geom) = fixture("genus3.obj");
    let mut rng = SplitMix64::new(5);
    let sites: Vec<SurfacePoint> = (0..4).map(|_| rng.face_point(&mesh)).collect();
    let (_, d) = diagram(&mesh, &geom, &sites);
    let bad = d.non_disk_cells();
    assert!(
        !bad.is_empty(),
        "4 cells on a genus-3 surface cannot all be disks"
    );
    let dual = d.dual();
    assert!(!dual.is_valid());
    for s in &bad {
        assert!(
            dual.problems
                .contains(&gvd::DualProblem::NonDiskCell { site: *s })
        );
    }
}

/// `Options::deadline`: an instant already past gives `Error::Deadline` and no diagram;
/// one far away gives the same diagram as none.
#[test]
fn a_past_deadline_gives_no_diagram_and_a_far_one_the_same_diagram() {
    let (mesh, geom) = test_support::fixture("spring.obj");
    let sites = test_support::uniform_by_area(&mesh, &geom, 300, 5);
    let field = common::kept_field(&mesh, &geom, &sites);
    let past = gvd::Options {
        deadline: Some(std::time::Instant::now()),
        ..gvd::Options::default()
    };
    assert_eq!(
        gvd::compute(&mesh, &geom, &field, &past).err(),
        Some(gvd::Error::Deadline)
    );
    let far = gvd::Options {
        deadline: Some(std::time::Instant::now() + std::time::Duration::from_secs(3600)),
        ..gvd::Options::default()
    };
    let a = gvd::compute(&mesh, &geom, &field, &gvd::Options::default()).unwrap();
    let b = gvd::compute(&mesh, &geom, &field, &far).unwrap();
    assert_eq!(a.pieces, b.pieces);
    assert_eq!(a.branch_points, b.branch_points);
}

/// `Options::interrupt`: a token already triggered gives `Error::Interrupted` and no
/// diagram; one never triggered gives the same diagram as none.
#[test]
fn a_triggered_interrupt_gives_no_diagram_and_an_idle_one_the_same_diagram() {
    let (mesh, geom) = test_support::fixture("spring.obj");
    let sites = test_support::uniform_by_area(&mesh, &geom, 300, 5);
    let field = common::kept_field(&mesh, &geom, &sites);
    let triggered = ich::Interrupt::new();
    triggered.trigger();
    let stopped = gvd::Options {
        interrupt: Some(triggered),
        ..gvd::Options::default()
    };
    assert_eq!(
        gvd::compute(&mesh, &geom, &field, &stopped).err(),
        Some(gvd::Error::Interrupted)
    );
    let idle = gvd::Options {
        interrupt: Some(ich::Interrupt::new()),
        ..gvd::Options::default()
    };
    let a = gvd::compute(&mesh, &geom, &field, &gvd::Options::default()).unwrap();
    let b = gvd::compute(&mesh, &geom, &field, &idle).unwrap();
    assert_eq!(a.pieces, b.pieces);
    assert_eq!(a.branch_points, b.branch_points);
}
