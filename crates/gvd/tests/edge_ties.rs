//! Bisectors that lie on a mesh edge: two sites that are mirror images across the edge's
//! line tie all along a stretch of it, and the edge's envelope gives that stretch to one
//! of the two. The diagram must still be exact on both sides, with the stretch's ends as
//! Voronoi vertices on the edge (a symmetric corner of a flat part, as a remesh with kept
//! boundaries makes: the case that ended an L-shape remesh with exit code 3).

use glam::{DVec2, DVec3};
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint};
use test_support::{fixture, fixture_positions};

mod common;

fn diagram(mesh: &Mesh, geom: &IntrinsicGeometry, sites: &[SurfacePoint]) -> gvd::Diagram {
    let field = common::kept_field(mesh, geom, sites);
    gvd::compute(mesh, geom, &field, &gvd::Options::default()).unwrap()
}

/// The point `x` of the plane z = 0 as a surface point of face `f` (panics if outside).
fn in_face(mesh: &Mesh, pos: &[DVec3], f: FaceId, x: DVec2) -> SurfacePoint {
    let [a, b, c] = mesh.face_vertices(f).map(|v| pos[v.idx()].truncate());
    let cross = |u: DVec2, v: DVec2| u.perp_dot(v);
    let area = cross(b - a, c - a);
    let wa = cross(b - x, c - x) / area;
    let wb = cross(c - x, a - x) / area;
    let bary = [wa, wb, 1.0 - wa - wb];
    assert!(bary.iter().all(|&w| w > 0.0), "{x} outside face {f:?}");
    SurfacePoint::new(mesh, f, bary).unwrap()
}

/// What the diagram of `sites` on the flat unit grid must be: exact to the Euclidean one
/// (branch points equidistant from their sites and nearest, every piece in its site's
/// cell, the areas summing to 1), no triangle left at the depth limit, a valid dual.
fn check_euclidean(
    what: &str,
    mesh: &Mesh,
    pos: &[DVec3],
    sites: &[SurfacePoint],
    d: &gvd::Diagram,
) {
    let sp: Vec<DVec3> = sites.iter().map(|s| s.position(mesh, pos)).collect();
    let nearest = |x: DVec3| {
        sp.iter()
            .map(|s| (*s - x).length())
            .fold(f64::INFINITY, f64::min)
    };
    assert_eq!(d.stats.approximate_triangles, 0, "{what}: {:?}", d.stats);
    for b in &d.branch_points {
        assert!(b.exact, "{what}: branch point not exact");
        let x = d.points[b.point as usize].position(mesh, pos);
        for &s in &b.sites {
            let e = (sp[s as usize] - x).length() - nearest(x);
            assert!(
                e.abs() < 1e-12,
                "{what}: branch point {:?} off by {e:.2e}",
                b.sites
            );
        }
    }
    for p in &d.pieces {
        let x: DVec3 = (0..3)
            .map(|k| {
                SurfacePoint {
                    face: p.face,
                    bary: p.bary[k],
                }
                .position(mesh, pos)
                    / 3.0
            })
            .sum();
        let own = (sp[p.cell as usize] - x).length();
        assert!(
            own <= nearest(x) + 1e-12,
            "{what}: piece of cell {} misplaced",
            p.cell
        );
    }
    let total: f64 = d.cells.iter().map(|c| c.area).sum();
    assert!((total - 1.0).abs() < 1e-12, "{what}: areas sum to {total}");
    let dual = d.dual();
    assert!(dual.problems.is_empty(), "{what}: {:?}", dual.problems);
}

#[test]
fn a_bisector_along_a_mesh_edge_is_exact_and_its_ends_are_voronoi_vertices_on_the_edge() {
    let (pos, mesh, geom) = fixture_positions("flat_grid.obj");
    // A diagonal and an axis-aligned interior edge of the 16×16 grid, each walked both ways.
    let mut tried = 0;
    for h in mesh.halfedges() {
        let Some(t) = mesh.twin(h) else { continue };
        let (a, b) = (pos[mesh.tail(h).idx()], pos[mesh.tip(h).idx()]);
        let centre = (a + b) * 0.5;
        if (centre.truncate() - DVec2::new(0.5, 0.5)).length() > 0.09 {
            continue;
        }
        tried += 1;
        let (a2, b2) = (a.truncate(), b.truncate());
        let along = b2 - a2;
        // Toward the face of `h` (counter-clockwise: its interior is on the left).
        let normal = along.perp() / along.length();
        let p = a2 + 0.4 * along + 0.1 * along.length() * normal;
        let q = a2 + 0.4 * along - 0.1 * along.length() * normal;
        let sites = vec![
            SurfacePoint::new(&mesh, h.face(), {
                let mut w = [0.0; 3];
                w[h.corner()] = 1.0;
                w
            })
            .unwrap(),
            in_face(&mesh, &pos, h.face(), p),
            in_face(&mesh, &pos, t.face(), q),
            SurfacePoint::new(&mesh, h.face(), {
                let mut w = [0.0; 3];
                w[(h.corner() + 1) % 3] = 1.0;
                w
            })
            .unwrap(),
        ];
        let d = diagram(&mesh, &geom, &sites);
        check_euclidean(&format!("{h:?}"), &mesh, &pos, &sites, &d);
        let dual = d.dual();
        // The two Voronoi vertices at the ends of the stretch, each a dual triangle.
        for want in [[0, 1, 2], [1, 2, 3]] {
            assert!(
                dual.triangles.iter().any(|t| {
                    let mut s = *t;
                    s.sort_unstable();
                    s == want
                }),
                "{h:?}: no dual triangle {want:?} in {:?}",
                dual.triangles
            );
        }
    }
    assert!(tried >= 4, "only {tried} edges near the centre");
}

/// The surface point of the flat grid at `x` (strictly inside a face).
fn at(mesh: &Mesh, pos: &[DVec3], x: DVec2) -> SurfacePoint {
    let f = mesh
        .faces()
        .find(|&f| {
            let [a, b, c] = mesh.face_vertices(f).map(|v| pos[v.idx()].truncate());
            let area = (b - a).perp_dot(c - a);
            let wa = (b - x).perp_dot(c - x) / area;
            let wb = (c - x).perp_dot(a - x) / area;
            wa > 0.0 && wb > 0.0 && wa + wb < 1.0
        })
        .unwrap_or_else(|| panic!("{x} is not strictly inside a face"));
    in_face(mesh, pos, f, x)
}

#[test]
fn a_bisector_along_a_chain_of_mesh_edges_through_vertices_is_exact() {
    // The grid's diagonals (i, i)-(i+1, i+1) line up along y = x: two sites mirrored
    // across it tie on a chain of edges and at every vertex between them, so most of the
    // stretches run from corner to corner with no bisector point, and the bisector leaves
    // the chain at vertices into the faces beside it.
    let (pos, mesh, geom) = fixture_positions("flat_grid.obj");
    for (p, q) in [(0.31, 0.52), (0.23, 0.61), (0.41, 0.47)] {
        let sites = vec![
            at(&mesh, &pos, DVec2::new(p, q)),
            at(&mesh, &pos, DVec2::new(q, p)),
            at(&mesh, &pos, DVec2::new(0.9, 0.93)),
            at(&mesh, &pos, DVec2::new(0.07, 0.11)),
        ];
        let d = diagram(&mesh, &geom, &sites);
        check_euclidean(&format!("({p}, {q})"), &mesh, &pos, &sites, &d);
        // The mirrored pair's cells meet (along y = x): a dual edge between sites 0 and 1.
        let dual = d.dual();
        assert!(
            dual.triangles
                .iter()
                .any(|t| t.contains(&0) && t.contains(&1)),
            "({p}, {q}): {:?}",
            dual.triangles
        );
    }
}

#[test]
fn the_l_shape_sites_whose_remesh_ended_with_exit_3_give_an_exact_valid_dual() {
    let (mesh, geom) = fixture("l_shape.obj");
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/l_shape_500_corner_ties.csv"
    );
    let sites: Vec<SurfacePoint> = std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            SurfacePoint::new(&mesh, FaceId(v[0] as u32), [v[1], v[2], v[3]]).unwrap()
        })
        .collect();
    assert_eq!(sites.len(), 500);
    let d = diagram(&mesh, &geom, &sites);
    assert_eq!(d.stats.approximate_triangles, 0, "{:?}", d.stats);
    assert!(d.branch_points.iter().all(|b| b.exact));
    let total: f64 = d.cells.iter().map(|c| c.area).sum();
    assert!((total - geom.total_area()).abs() < 1e-12 * geom.total_area());
    let dual = d.dual();
    assert!(dual.problems.is_empty(), "{:?}", dual.problems);
    assert!(dual.manifold);
    assert_eq!(dual.vertices, 500);
}
