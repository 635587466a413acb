//! Boundary-conforming runs (`cvt_opt::boundary`): the loops and corners found, the sites
//! placed on them, the optimiser leaving them in place, and the dual closed onto them.

use cvt_opt::boundary::{
    Boundary, Creases, Features, Motion, close_boundary_gaps, starting_sites, starting_sites_with,
};
use cvt_opt::init::{Init, edge_length_for_sites};
use cvt_opt::{Method, Options, optimize};
use halfedge::Location;
use test_support::{fixture, fixture_soup};

#[test]
fn loops_and_corners_of_the_square_the_annulus_the_holed_sphere_and_a_closed_torus() {
    let (soup, mesh, geometry) = fixture_soup("flat_grid.obj");
    let b = Boundary::new(&mesh, &geometry, 0.1, 45.0);
    assert_eq!(b.n_loops(), 1);
    let corners: Vec<[f64; 3]> = mesh
        .vertices()
        .filter(|&v| b.is_corner(v))
        .map(|v| soup.position(v.idx()).to_array())
        .collect();
    assert_eq!(corners.len(), 4, "{corners:?}");
    for c in &corners {
        assert!(
            (c[0] == 0.0 || c[0] == 1.0) && (c[1] == 0.0 || c[1] == 1.0),
            "{c:?}"
        );
    }
    let (mesh, geometry) = fixture("annulus.obj");
    let b = Boundary::new(&mesh, &geometry, 0.1, 45.0);
    assert_eq!(b.n_loops(), 2);
    assert!(
        mesh.vertices().all(|v| !b.is_corner(v)),
        "a circle has no corner"
    );
    let (mesh, geometry) = fixture("torus.obj");
    assert_eq!(Boundary::new(&mesh, &geometry, 0.1, 45.0).n_loops(), 0);
    // The holed sphere's smallest hole is one triangle: its three vertices are corners,
    // and it gets three sites even where the spacing asks for fewer.
    let (mesh, geometry) = fixture("sphere_holes.obj");
    let spacing = edge_length_for_sites(100.0, geometry.total_area());
    let b = Boundary::new(&mesh, &geometry, spacing, 45.0);
    assert_eq!(b.n_loops(), 3);
    let sites = b.sites(&mesh, spacing, None);
    assert!(sites.iter().all(|s| b.motion(&mesh, s) == Motion::Fixed));
    assert!(sites.len() >= 9, "{} sites on three loops", sites.len());
}

#[test]
fn sites_on_a_side_are_equally_spaced_and_a_density_packs_them_where_it_is_high() {
    let (soup, mesh, geometry) = fixture_soup("flat_grid.obj");
    let b = Boundary::new(&mesh, &geometry, 0.125, 45.0);
    let positions = soup.positions();
    let on_bottom = |sites: &[halfedge::SurfacePoint]| -> Vec<f64> {
        let mut x: Vec<f64> = sites
            .iter()
            .map(|s| s.position(&mesh, &positions))
            .filter(|p| p.y.abs() < 1e-12)
            .map(|p| p.x)
            .collect();
        x.sort_by(f64::total_cmp);
        x
    };
    let x = on_bottom(&b.sites(&mesh, 0.125, None));
    assert_eq!(x.len(), 9, "{x:?}");
    for (i, xi) in x.iter().enumerate() {
        assert!((xi - i as f64 / 8.0).abs() < 1e-12, "{x:?}");
    }
    // Density 16 on the left half, 1 on the right: spacing as ρ^(-1/4), so twice as many
    // sites per unit length where x < 0.5 (between the corners, away from x = 0.5).
    let rho: Vec<f64> = (0..mesh.n_vertices())
        .map(|v| if positions[v].x < 0.5 { 16.0 } else { 1.0 })
        .collect();
    let x = on_bottom(&b.sites(&mesh, 0.125, Some(&rho)));
    let left = x.iter().filter(|&&t| t > 0.0 && t < 0.45).count();
    let right = x.iter().filter(|&&t| t > 0.55 && t < 1.0).count();
    assert!(left >= 2 * right - 1, "{x:?}");
}

#[test]
fn an_optimised_run_leaves_the_boundary_sites_in_place_and_keeps_the_free_ones_inside() {
    let (mesh, geometry) = fixture("annulus.obj");
    for method in [Method::Lloyd, Method::Lbfgs] {
        let start = starting_sites(&mesh, &geometry, 150, Init::Random, 3, None).unwrap();
        let b = start.boundary.clone().expect("the annulus is open");
        let on = b.on_loops(&mesh, &start.sites);
        assert!(on.iter().filter(|&&x| x).count() >= 6);
        let options = Options {
            method,
            max_iterations: 15,
            boundary: start.boundary.clone(),
            ..Options::default()
        };
        let out = optimize(&mesh, &geometry, &start.sites, &options, |_| {}).unwrap();
        for (i, (a, z)) in start.sites.iter().zip(&out.sites).enumerate() {
            if on[i] {
                assert_eq!(a, z, "{method:?}: boundary site {i} moved");
            } else {
                let inside = match z.location(&mesh) {
                    Location::Vertex(v) => !mesh.is_boundary_vertex(v),
                    Location::Edge(h, _) => mesh.twin(h).is_some(),
                    Location::Face(..) => true,
                };
                assert!(inside, "{method:?}: free site {i} ended on the boundary");
            }
        }
        let e: Vec<f64> = out.iterations.iter().map(|it| it.energy).collect();
        assert!(e[e.len() - 1] < e[0], "{method:?}: {e:?}");
        // The closed dual: every boundary vertex is a boundary site.
        let mut triangles = out.last.diagram.dual().triangles;
        close_boundary_gaps(&mut triangles, &b.on_loops(&mesh, &out.sites));
        let mut count = std::collections::HashMap::new();
        for t in &triangles {
            for k in 0..3 {
                let (a, c) = (t[k], t[(k + 1) % 3]);
                *count.entry((a.min(c), a.max(c))).or_insert(0) += 1;
            }
        }
        for (&(a, c), &n) in &count {
            if n == 1 {
                assert!(on[a as usize] && on[c as usize], "{method:?}: edge {a}-{c}");
            }
        }
    }
    // L-BFGS-B keeps no boundary.
    let start = starting_sites(&mesh, &geometry, 100, Init::Random, 3, None).unwrap();
    let options = Options {
        method: Method::LbfgsB,
        boundary: start.boundary,
        ..Options::default()
    };
    assert!(matches!(
        optimize(&mesh, &geometry, &start.sites, &options, |_| {}),
        Err(cvt_opt::Error::BoundaryWithLbfgsB)
    ));
}

#[test]
fn closing_the_gaps_fans_the_interior_vertices_off_the_boundary_chain() {
    // A strip of two triangles whose boundary runs 0 → 1 → 2 → 3 → 0 with vertex 1
    // interior: the fan (0, 2, 1) makes the boundary 0 → 2 → 3 → 0.
    let mut t = vec![[0, 1, 3], [1, 2, 3]];
    let on = [true, false, true, true];
    assert_eq!(close_boundary_gaps(&mut t, &on), 1);
    assert_eq!(t[2], [0, 2, 1]);
    // Nothing to do when every boundary vertex is a boundary site.
    let mut t = vec![[0, 1, 3], [1, 2, 3]];
    assert_eq!(close_boundary_gaps(&mut t, &[true; 4]), 0);
    assert_eq!(t.len(), 2);
}

/// The vertex positions of a fixture, as `[x, y, z]`.
fn positions(name: &str) -> Vec<glam::DVec3> {
    let (soup, _, _) = fixture_soup(name);
    soup.positions()
}

#[test]
fn creases_of_the_box_are_its_twelve_edges_with_eight_corners_and_the_capped_cylinders_its_two_rims()
 {
    let (mesh, geometry) = fixture("box_jittered.obj");
    let pos = positions("box_jittered.obj");
    let plain = Boundary::new(&mesh, &geometry, 0.1, 45.0);
    let b = plain
        .clone()
        .with_creases(&mesh, &geometry, &pos, 60.0, 0.0);
    assert_eq!(b.n_loops(), 0);
    assert_eq!((b.n_creases(), b.n_crease_edges()), (12, 144));
    let corners: Vec<[f64; 3]> = b
        .crease_corners()
        .map(|v| pos[v.idx()].to_array())
        .collect();
    assert_eq!(corners.len(), 8);
    assert!(
        corners
            .iter()
            .all(|c| c.iter().all(|&x| x == 0.0 || x == 1.0)),
        "{corners:?}"
    );
    // Above 90 degrees there is no crease; curves shorter than the minimum are dropped.
    let none = plain
        .clone()
        .with_creases(&mesh, &geometry, &pos, 95.0, 0.0);
    assert!(none.is_empty() && none.n_creases() == 0);
    let short = plain.with_creases(&mesh, &geometry, &pos, 60.0, 1.5);
    assert_eq!(short.n_creases(), 0, "every box edge is 1 long");

    let (mesh, geometry) = fixture("capped_cylinder.obj");
    let pos = positions("capped_cylinder.obj");
    let b =
        Boundary::new(&mesh, &geometry, 0.1, 45.0).with_creases(&mesh, &geometry, &pos, 60.0, 0.0);
    assert_eq!((b.n_creases(), b.n_crease_edges()), (2, 64));
    assert_eq!(b.crease_corners().count(), 0, "closed rims have no corner");
    // A smooth surface has none.
    let (torus, tg) = fixture("torus.obj");
    let tpos = positions("torus.obj");
    let t = Boundary::new(&torus, &tg, 0.1, 45.0).with_creases(&torus, &tg, &tpos, 60.0, 0.0);
    assert!(t.is_empty(), "a smooth torus has no crease at 60 degrees");
}

#[test]
fn crease_sites_lie_on_the_creases_equally_spaced_and_stay_put_in_a_run() {
    let (mesh, geometry) = fixture("box_jittered.obj");
    let pos = positions("box_jittered.obj");
    let features = Features {
        loops: true,
        creases: Some(Creases {
            positions: &pos,
            angle_deg: 60.0,
        }),
    };
    let start =
        starting_sites_with(&mesh, &geometry, 300, Init::Random, 5, None, features).unwrap();
    let b = start.boundary.clone().expect("the box has creases");
    let on = b.on_creases(&mesh, &start.sites);
    let spacing = edge_length_for_sites(300.0, geometry.total_area());
    let per_edge = (1.0 / spacing).round() as usize;
    // Eight corners, then per_edge − 1 points inside each of the twelve edges.
    assert_eq!(
        on.iter().filter(|&&x| x).count(),
        8 + 12 * (per_edge - 1),
        "spacing {spacing}"
    );
    assert!(on[..8 + 12 * (per_edge - 1)].iter().all(|&x| x));
    assert!(b.on_loops(&mesh, &start.sites).iter().all(|&x| !x));
    // Along the edge y = z = 0, the sites are equally spaced from x = 0 to x = 1.
    let (soup, _, _) = fixture_soup("box_jittered.obj");
    let p = soup.positions();
    let mut xs: Vec<f64> = start
        .sites
        .iter()
        .map(|s| s.position(&mesh, &p))
        .filter(|q| q.y.abs() < 1e-12 && q.z.abs() < 1e-12)
        .map(|q| q.x)
        .collect();
    xs.sort_by(f64::total_cmp);
    assert_eq!(xs.len(), per_edge + 1);
    for (i, x) in xs.iter().enumerate() {
        let want = i as f64 / per_edge as f64;
        assert!((x - want).abs() < 1e-9, "{xs:?}");
    }
    for method in [Method::Lloyd, Method::Lbfgs] {
        let options = Options {
            method,
            max_iterations: 10,
            boundary: start.boundary.clone(),
            ..Options::default()
        };
        let out = optimize(&mesh, &geometry, &start.sites, &options, |_| {}).unwrap();
        for (i, (a, z)) in start.sites.iter().zip(&out.sites).enumerate() {
            if on[i] {
                assert_eq!(a, z, "{method:?}: crease site {i} moved");
            }
        }
        let moved = start
            .sites
            .iter()
            .zip(&out.sites)
            .filter(|(a, z)| a != z)
            .count();
        assert!(moved > 150, "{method:?}: only {moved} free sites moved");
    }
}
