//! Hostile meshes and sites that must succeed (a correct result, not an error): slivers with
//! angles below 1e-6 rad, an edge 1e-12 of the mean, a needle fan of valence 2000, sites
//! exactly on vertices and edges, all sites in one face, many sites per face (upsampling).
//! Each runs the remesh library entry point and checks what a correct result must satisfy:
//! the cells cover the mesh (areas sum to its area), the energy is finite and does not
//! rise, the sites are valid surface points.

use cvt_opt::{Method, Options, Remesher, evaluate};
use halfedge::{FaceId, IntrinsicGeometry, Mesh, SurfacePoint, TriangleSoup, VertexId};
use ich::GeodesicSolver;
use test_support::SplitMix64;

/// A planar `n` × `n` grid of unit squares, each split by its (i, j)–(i+1, j+1) diagonal.
fn grid(n: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            positions.push([i as f64, j as f64, 0.0]);
        }
    }
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut faces = Vec::new();
    for j in 0..n {
        for i in 0..n {
            faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (positions, faces)
}

fn build(positions: &[[f64; 3]], faces: Vec<[u32; 3]>) -> (Mesh, IntrinsicGeometry) {
    TriangleSoup::from_positions(positions, faces)
        .to_mesh()
        .expect("a valid mesh")
}

fn smallest_angle(mesh: &Mesh, geometry: &IntrinsicGeometry) -> f64 {
    mesh.faces()
        .flat_map(|f| (0..3).map(move |k| f.halfedge(k)))
        .map(|h| geometry.corner_angle(h))
        .fold(f64::INFINITY, f64::min)
}

/// Remeshes from `sites` with `method` for `iterations` and checks the result.
fn remesh_and_check(
    what: &str,
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    sites: &[SurfacePoint],
    method: Method,
    iterations: usize,
) -> cvt_opt::Remesh {
    let options = Options {
        method,
        max_iterations: iterations,
        ..Options::default()
    };
    let remesh = Remesher::new(mesh, geometry)
        .options(options)
        .run(sites)
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    let out = remesh.outcome();
    let area: f64 = out.last.diagram.pieces.iter().map(|p| p.area).sum();
    let total = geometry.total_area();
    assert!(
        (area - total).abs() <= 1e-12 * total,
        "{what}: cell areas sum to {area}, the mesh area is {total}"
    );
    let first = out.iterations[0].energy;
    let last = out.iterations[out.iterations.len() - 1].energy;
    assert!(
        last.is_finite() && last > 0.0 && last <= first,
        "{what}: energy {first} -> {last}"
    );
    for s in &out.sites {
        assert!(
            SurfacePoint::new(mesh, s.face, s.bary).is_ok(),
            "{what}: site {s:?}"
        );
    }
    remesh
}

fn random_face_points(mesh: &Mesh, n: usize, seed: u64) -> Vec<SurfacePoint> {
    let mut rng = SplitMix64::new(seed);
    (0..n).map(|_| rng.face_point(mesh)).collect()
}

#[test]
fn a_grid_with_a_sliver_of_angle_below_1e_minus_7_rad_remeshes_correctly() {
    let (mut positions, faces) = grid(8);
    // Interior vertex (4, 4) moved to 1e-8 from the edge (3, 3)-(3, 4) of its face
    // [(3, 3), (4, 4), (3, 4)]: that face becomes a sliver with two angles of about 2e-8
    // rad; the vertex stays inside its (convex) star, so no face flips.
    let v = 4 * 9 + 4;
    positions[v] = [3.0 + 1e-8, 3.5, 0.0];
    let (mesh, geometry) = build(&positions, faces);
    let theta = smallest_angle(&mesh, &geometry);
    assert!(theta < 1e-7, "the sliver's smallest angle is {theta}");
    for method in [Method::Lloyd, Method::Lbfgs] {
        let sites = random_face_points(&mesh, 20, 3);
        remesh_and_check("sliver", &mesh, &geometry, &sites, method, 15);
    }
}

#[test]
fn a_grid_with_an_edge_1e_minus_12_of_the_mean_remeshes_correctly() {
    let (mut positions, faces) = grid(8);
    // Interior vertex (4, 4) moved to 1e-12 from its neighbour (5, 4), along the edge.
    let v = 4 * 9 + 4;
    positions[v] = [5.0 - 1e-12, 4.0, 0.0];
    let (mesh, geometry) = build(&positions, faces);
    let shortest = mesh
        .faces()
        .flat_map(|f| (0..3).map(move |k| f.halfedge(k)))
        .map(|h| geometry.halfedge_length(&mesh, h))
        .fold(f64::INFINITY, f64::min);
    assert!(
        shortest < 1e-11 * geometry.mean_edge_length(),
        "shortest edge {shortest}"
    );
    let sites = random_face_points(&mesh, 20, 5);
    remesh_and_check("short edge", &mesh, &geometry, &sites, Method::Lloyd, 15);
}

#[test]
fn a_needle_fan_of_valence_2000_gives_exact_distances_and_a_correct_remesh() {
    // A unit disk: a centre vertex joined to 2000 rim vertices.
    let k = 2000;
    let mut positions = vec![[0.0, 0.0, 0.0]];
    for i in 0..k {
        let a = std::f64::consts::TAU * i as f64 / k as f64;
        positions.push([a.cos(), a.sin(), 0.0]);
    }
    let faces: Vec<[u32; 3]> = (0..k as u32)
        .map(|i| [0, 1 + i, 1 + (i + 1) % k as u32])
        .collect();
    let (mesh, geometry) = build(&positions, faces);
    let centre = SurfacePoint::at_vertex(&mesh, VertexId(0)).unwrap();
    let field = GeodesicSolver::new(&mesh, &geometry)
        .solve(&[centre], &ich::Options::default())
        .unwrap();
    for v in 1..=k {
        let d = field.distance(VertexId(v as u32));
        assert!((d - 1.0).abs() <= 1e-12, "rim vertex {v}: distance {d}");
    }
    let mut sites = random_face_points(&mesh, 30, 7);
    sites.push(centre);
    remesh_and_check("needle fan", &mesh, &geometry, &sites, Method::Lloyd, 10);
}

#[test]
fn sites_exactly_on_vertices_and_edges_remesh_correctly() {
    let (mesh, geometry) = test_support::fixture("torus.obj");
    let mut sites = Vec::new();
    for f in (0..mesh.n_faces()).step_by(mesh.n_faces() / 12) {
        let face = FaceId(f as u32);
        sites.push(SurfacePoint::new(&mesh, face, [1.0, 0.0, 0.0]).unwrap());
        sites.push(SurfacePoint::new(&mesh, face, [0.0, 0.5, 0.5]).unwrap());
    }
    sites.dedup_by(|a, b| a.location(&mesh) == b.location(&mesh));
    let diagram = gvd::Options::default();
    let mut solver = GeodesicSolver::new(&mesh, &geometry);
    let ev = evaluate(&mesh, &geometry, &mut solver, &sites, None, &diagram).unwrap();
    let area: f64 = ev.diagram.pieces.iter().map(|p| p.area).sum();
    assert!((area - geometry.total_area()).abs() <= 1e-12 * geometry.total_area());
    for (i, s) in sites.iter().enumerate() {
        // Every site is in its own cell: its distance to itself is 0 and it wins there.
        let q = ev.field.query(&mesh, &geometry, s).unwrap();
        assert!(q.distance.abs() <= 1e-12, "site {i}: {q:?}");
    }
    remesh_and_check(
        "vertex and edge sites",
        &mesh,
        &geometry,
        &sites,
        Method::Lbfgs,
        10,
    );
}

#[test]
fn all_sites_in_one_face_spread_over_the_whole_sphere() {
    let (mesh, geometry) = test_support::fixture("icosphere.obj");
    let mut rng = SplitMix64::new(11);
    let sites: Vec<SurfacePoint> = (0..24)
        .map(|_| {
            let (u, v) = (rng.range(0.05, 0.45), rng.range(0.05, 0.45));
            SurfacePoint::new(&mesh, FaceId(0), [1.0 - u - v, u, v]).unwrap()
        })
        .collect();
    let remesh = remesh_and_check("one face", &mesh, &geometry, &sites, Method::Lloyd, 80);
    let out = remesh.outcome();
    // Spread: every cell holds area, and the dual is a closed genus-0 triangulation.
    let masses: Vec<f64> = (0..out.sites.len())
        .map(|c| {
            out.last.diagram.cells[c]
                .pieces
                .iter()
                .map(|&p| out.last.diagram.pieces[p as usize].area)
                .sum()
        })
        .collect();
    let mean = geometry.total_area() / out.sites.len() as f64;
    assert!(
        masses.iter().all(|&m| m > 0.2 * mean),
        "cell areas over the mean: {:?}",
        masses.iter().map(|m| m / mean).collect::<Vec<_>>()
    );
    let dual = out.last.diagram.dual();
    assert!(dual.problems.is_empty(), "{:?}", dual.problems);
    assert_eq!(dual.triangles.len(), 2 * out.sites.len() - 4);
}

#[test]
fn duplicate_sites_are_merged_and_listed() {
    let (mesh, geometry) = test_support::fixture("torus.obj");
    let mut sites = random_face_points(&mesh, 30, 13);
    // Site 30 repeats site 4; site 31 is vertex 0 and site 32 the same vertex from another
    // of its faces.
    sites.push(sites[4]);
    let v0 = VertexId(0);
    let faces: Vec<FaceId> = mesh.vertex_faces(v0).take(2).collect();
    for f in faces {
        let k = mesh.face_vertices(f).iter().position(|&v| v == v0).unwrap();
        let mut b = [0.0; 3];
        b[k] = 1.0;
        sites.push(SurfacePoint::new(&mesh, f, b).unwrap());
    }
    let remesh = remesh_and_check("duplicates", &mesh, &geometry, &sites, Method::Lloyd, 10);
    assert_eq!(
        remesh.duplicates,
        vec![
            cvt_opt::init::Duplicate {
                index: 30,
                same_as: 4
            },
            cvt_opt::init::Duplicate {
                index: 32,
                same_as: 31
            },
        ]
    );
    assert_eq!(remesh.outcome().sites.len(), 31);
}

#[test]
fn a_mesh_of_a_thousand_closed_components_gets_at_least_four_sites_in_each() {
    // 1000 octahedra of radii 0.01..10 (areas over six orders of magnitude), apart.
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    let octa = [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    for c in 0..1000u32 {
        let r = 0.01 * 1000f64.powf(f64::from(c) / 999.0);
        let x = 30.0 * f64::from(c);
        for p in [
            [r, 0.0, 0.0],
            [-r, 0.0, 0.0],
            [0.0, r, 0.0],
            [0.0, -r, 0.0],
            [0.0, 0.0, r],
            [0.0, 0.0, -r],
        ] {
            positions.push([p[0] + x, p[1], p[2]]);
        }
        faces.extend(octa.iter().map(|f| f.map(|v| v + 6 * c)));
    }
    let (mesh, geometry) = build(&positions, faces);
    let n = 3000;
    let shares = cvt_opt::init::component_shares(&mesh, &geometry, n);
    assert_eq!(shares.len(), 1000);
    assert!(shares.iter().all(|&s| s >= 4), "{shares:?}");
    // The biggest octahedra hold most of the area and get more than the minimum.
    assert!(shares[999] > 4 && shares[999] >= shares[0]);
    let start =
        cvt_opt::init::starting_sites(&mesh, &geometry, n, cvt_opt::init::Init::Random, 0).unwrap();
    assert_eq!(start.len(), shares.iter().sum::<usize>());
    let comps = mesh.components();
    let mut per = vec![0usize; comps.count];
    for s in &start {
        per[comps.face_component[s.face.idx()] as usize] += 1;
    }
    assert_eq!(per, shares);
    remesh_and_check(
        "1000 components",
        &mesh,
        &geometry,
        &start,
        Method::Lloyd,
        3,
    );
}

#[test]
fn upsampling_a_twelve_triangle_cube_to_600_sites_gives_a_closed_genus_0_remesh() {
    // 50 sites per face: every face holds many cells, most of them whole.
    let positions: Vec<[f64; 3]> = (0..8)
        .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
        .collect();
    let faces = vec![
        [0, 3, 1],
        [0, 2, 3],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [1, 3, 7],
        [1, 7, 5],
        [3, 2, 6],
        [3, 6, 7],
        [2, 0, 4],
        [2, 4, 6],
    ];
    let (mesh, geometry) = build(&positions, faces);
    assert_eq!(mesh.n_faces(), 12);
    assert_eq!(mesh.n_vertices(), 8);
    let sites = random_face_points(&mesh, 600, 5);
    let remesh = remesh_and_check("cube", &mesh, &geometry, &sites, Method::Lloyd, 20);
    let out = remesh.outcome();
    assert_eq!(out.sites.len(), 600);
    assert!(
        out.last.diagram.cells.iter().all(|c| c.area > 0.0),
        "an empty cell"
    );
    assert_eq!(out.last.diagram.stats.approximate_triangles, 0);
    let dual = out.last.diagram.dual();
    assert!(dual.problems.is_empty(), "{:?}", dual.problems);
    assert_eq!(dual.genus, Some(0));
    assert_eq!(dual.triangles.len(), 2 * 600 - 4);
}
