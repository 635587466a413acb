//! Half-edge connectivity, intrinsic geometry and surface points on small hand-made meshes.

use halfedge::{
    Error, FaceId, HalfedgeId, IntrinsicGeometry, Location, Mesh, ProblemKind, SurfacePoint,
    TriangleSoup, VertexId, inspect,
};
use std::f64::consts::PI;

/// An n×n grid of unit cells in the plane z = 0, vertex (i, j) at index j*(n+1)+i.
fn grid(n: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut pos = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            pos.push([i as f64, j as f64, 0.0]);
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut faces = Vec::new();
    for j in 0..n {
        for i in 0..n {
            faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (pos, faces)
}

fn tetrahedron() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let pos = vec![
        [1.0, 1.0, 1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
    ];
    let faces = vec![[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]];
    (pos, faces)
}

#[test]
fn one_ring_of_interior_vertex_is_a_closed_counter_clockwise_cycle() {
    let (pos, faces) = grid(2);
    let mesh = Mesh::from_triangles(pos.len(), &faces).unwrap();
    let centre = VertexId(4);
    assert!(!mesh.is_boundary_vertex(centre));
    let ring: Vec<VertexId> = mesh.vertex_neighbors(centre).collect();
    assert_eq!(ring.len(), 6);
    // Counter-clockwise: the polar angles of the neighbours increase (cyclically).
    let angle = |v: VertexId| {
        let p = pos[v.idx()];
        (p[1] - 1.0).atan2(p[0] - 1.0)
    };
    let mut turns = 0.0;
    for k in 0..ring.len() {
        let mut d = angle(ring[(k + 1) % ring.len()]) - angle(ring[k]);
        if d < 0.0 {
            d += 2.0 * PI;
        }
        assert!(d > 0.0 && d < PI, "neighbours not in ccw order: {ring:?}");
        turns += d;
    }
    assert!((turns - 2.0 * PI).abs() < 1e-12);
}

#[test]
fn one_ring_of_boundary_vertex_runs_from_boundary_edge_to_boundary_edge() {
    let (pos, faces) = grid(2);
    let mesh = Mesh::from_triangles(pos.len(), &faces).unwrap();
    // Vertex 1 = (1, 0): on the bottom side, neighbours 2, (2,1)=5, (1,1)=4, 0.
    let v = VertexId(1);
    assert!(mesh.is_boundary_vertex(v));
    let first = mesh.vertex_halfedge(v).unwrap();
    assert!(
        mesh.twin(first).is_none(),
        "first outgoing half-edge lies on the boundary"
    );
    let ring: Vec<u32> = mesh.vertex_neighbors(v).map(|v| v.0).collect();
    assert_eq!(ring, vec![2, 5, 4, 0]);
    assert_eq!(mesh.vertex_faces(v).count(), 3);
    // Corner (0, 0) with a single face: two neighbours.
    let ring0: Vec<u32> = mesh.vertex_neighbors(VertexId(0)).map(|v| v.0).collect();
    assert_eq!(ring0.len(), 3, "{ring0:?}");
    assert_eq!(mesh.valence(VertexId(2)), 2);
}

#[test]
fn boundary_loop_of_grid_walks_all_boundary_edges_with_surface_on_the_left() {
    let (pos, faces) = grid(3);
    let mesh = Mesh::from_triangles(pos.len(), &faces).unwrap();
    let loops = mesh.boundary_loops();
    assert_eq!(loops.len(), 1);
    assert_eq!(loops[0].len(), 12);
    for w in loops[0].windows(2) {
        assert_eq!(mesh.tip(w[0]), mesh.tail(w[1]), "loop is connected");
    }
    // Counter-clockwise around the square: signed area of the loop polygon is positive.
    let area: f64 = loops[0]
        .iter()
        .map(|&h| {
            let (a, b) = (pos[mesh.tail(h).idx()], pos[mesh.tip(h).idx()]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum();
    assert!((area / 2.0 - 9.0).abs() < 1e-12);
}

#[test]
fn closed_tetrahedron_has_genus_zero_and_no_boundary() {
    let (pos, faces) = tetrahedron();
    let mesh = Mesh::from_triangles(pos.len(), &faces).unwrap();
    assert_eq!(mesh.n_edges(), 6);
    assert!(mesh.boundary_loops().is_empty());
    let topo = mesh.topology();
    assert_eq!(topo.len(), 1);
    assert_eq!(topo[0].euler_characteristic(), 2);
    assert_eq!(topo[0].genus(), 0);
    for v in mesh.vertices() {
        assert_eq!(mesh.valence(v), 3);
        assert!(!mesh.is_boundary_vertex(v));
    }
    for h in mesh.halfedges() {
        let t = mesh.twin(h).unwrap();
        assert_eq!(mesh.twin(t), Some(h));
        assert_eq!((mesh.tail(t), mesh.tip(t)), (mesh.tip(h), mesh.tail(h)));
        assert_eq!(mesh.edge(h), mesh.edge(t));
    }
}

#[test]
fn two_components_and_an_isolated_vertex_are_kept() {
    let (mut pos, mut faces) = tetrahedron();
    let (p2, f2) = tetrahedron();
    let base = pos.len() as u32;
    pos.extend(p2.iter().map(|p| [p[0] + 5.0, p[1], p[2]]));
    faces.extend(f2.iter().map(|f| f.map(|v| v + base)));
    pos.push([9.0, 9.0, 9.0]);
    let mesh = Mesh::from_triangles(pos.len(), &faces).unwrap();
    assert_eq!(mesh.n_vertices(), 9);
    assert!(mesh.is_isolated(VertexId(8)));
    assert_eq!(mesh.vertex_neighbors(VertexId(8)).count(), 0);
    let comps = mesh.components();
    assert_eq!(comps.count, 2);
    let topo = mesh.topology();
    assert!(topo.iter().all(|t| t.euler_characteristic() == 2));
    let soup = TriangleSoup::from_positions(&pos, faces);
    let report = inspect(&soup);
    assert!(report.is_valid(), "an unreferenced vertex is a warning");
    let p = report.problem(ProblemKind::UnreferencedVertex).unwrap();
    assert_eq!((p.count, p.first), (1, 8));
    assert_eq!(report.genus, Some(0));
    assert_eq!(report.components.len(), 2);
}

#[test]
fn builder_rejects_non_manifold_edge_bowtie_vertex_and_flipped_face() {
    let faces = [[0, 1, 2], [1, 0, 3], [0, 1, 4]];
    assert!(matches!(
        Mesh::from_triangles(5, &faces),
        Err(Error::NonManifoldEdge {
            edge: (0, 1),
            faces: 3,
            ..
        })
    ));
    let bowtie = [[0, 1, 2], [0, 3, 4]];
    assert!(matches!(
        Mesh::from_triangles(5, &bowtie),
        Err(Error::NonManifoldVertex { vertex: 0 })
    ));
    let flipped = [[0, 1, 2], [0, 1, 3]];
    assert!(matches!(
        Mesh::from_triangles(4, &flipped),
        Err(Error::InconsistentOrientation {
            faces: 0,
            other_face: 1,
            edge: (0, 1)
        })
    ));
    assert!(matches!(
        Mesh::from_triangles(3, &[[0, 1, 3]]),
        Err(Error::IndexOutOfRange {
            face: 0,
            index: 3,
            vertices: 3
        })
    ));
    assert!(matches!(
        Mesh::from_triangles(3, &[[0, 1, 1]]),
        Err(Error::RepeatedIndex { face: 0 })
    ));
}

#[test]
fn inspection_counts_each_problem_and_names_the_first() {
    // Two closed fans glued at vertex 0 (a bowtie of two tetrahedra) plus a flipped pair.
    let (pos, faces) = tetrahedron();
    let mut all_pos = pos.clone();
    let mut all_faces = faces.clone();
    all_pos.extend(pos.iter().skip(1).map(|p| [p[0] + 3.0, p[1], p[2]]));
    let map = |v: u32| if v == 0 { 0 } else { v + 3 };
    all_faces.extend(faces.iter().map(|f| f.map(map)));
    let soup = TriangleSoup::from_positions(&all_pos, all_faces);
    let r = inspect(&soup);
    assert!(!r.is_valid());
    let p = r.problem(ProblemKind::NonManifoldVertex).unwrap();
    assert_eq!((p.count, p.first), (1, 0));
    assert_eq!(r.genus, None);
    assert!(Mesh::from_triangles(soup.n_vertices(), &soup.faces).is_err());
}

#[test]
fn geometry_from_edge_lengths_equals_geometry_from_positions() {
    let (pos, faces) = grid(3);
    let mesh = Mesh::from_triangles(pos.len(), &faces).unwrap();
    let dpos: Vec<glam::DVec3> = pos.iter().map(|&p| glam::DVec3::from_array(p)).collect();
    let g = IntrinsicGeometry::from_positions(&mesh, &dpos).unwrap();
    let g2 = IntrinsicGeometry::from_edge_lengths(&mesh, g.edge_lengths().to_vec()).unwrap();
    assert_eq!(g, g2);
    assert!((g.total_area() - 9.0).abs() < 1e-13);
    // Interior vertices of a flat grid: angle sum 2π; boundary side vertices π; corners π/2 or π/4·k.
    assert!((g.angle_sum(VertexId(5)) - 2.0 * PI).abs() < 1e-14);
    assert!(g.angle_defect(&mesh, VertexId(5)).abs() < 1e-14);
    assert!((g.angle_sum(VertexId(1)) - PI).abs() < 1e-14);
    assert!((g.angle_sum(VertexId(0)) - PI / 2.0).abs() < 1e-14);
    assert!(!g.is_saddle(&mesh, VertexId(5)));
}

#[test]
fn geometry_in_four_dimensions_matches_the_padded_three_dimensional_one() {
    let (pos, faces) = tetrahedron();
    let mesh = Mesh::from_triangles(pos.len(), &faces).unwrap();
    let c3: Vec<f64> = pos.iter().flatten().copied().collect();
    let c4: Vec<f64> = pos.iter().flat_map(|p| [p[0], p[1], p[2], 0.0]).collect();
    let g3 = IntrinsicGeometry::from_coords(&mesh, &c3, 3).unwrap();
    let g4 = IntrinsicGeometry::from_coords(&mesh, &c4, 4).unwrap();
    assert_eq!(g3.edge_lengths(), g4.edge_lengths());
    // Regular tetrahedron: every corner angle π/3, angle sum π, defect π.
    for h in mesh.halfedges() {
        assert!((g3.corner_angle(h) - PI / 3.0).abs() < 1e-15);
    }
    assert!((g3.angle_defect(&mesh, VertexId(0)) - PI).abs() < 1e-14);
}

#[test]
fn saddle_vertex_has_angle_sum_above_two_pi() {
    // A hexagonal fan with alternating heights (monkey saddle).
    let mut pos = vec![[0.0, 0.0, 0.0]];
    for k in 0..6 {
        let a = k as f64 * PI / 3.0;
        pos.push([a.cos(), a.sin(), if k % 2 == 0 { 0.5 } else { -0.5 }]);
    }
    let faces: Vec<[u32; 3]> = (0..6).map(|k| [0, 1 + k, 1 + (k + 1) % 6]).collect();
    let mesh = Mesh::from_triangles(pos.len(), &faces).unwrap();
    let dpos: Vec<glam::DVec3> = pos.iter().map(|&p| glam::DVec3::from_array(p)).collect();
    let g = IntrinsicGeometry::from_positions(&mesh, &dpos).unwrap();
    assert!(g.angle_sum(VertexId(0)) > 2.0 * PI);
    assert!(g.is_saddle(&mesh, VertexId(0)));
    assert!(
        !g.is_saddle(&mesh, VertexId(1)),
        "boundary vertices are not saddles"
    );
}

#[test]
fn geometry_rejects_degenerate_faces_and_bad_lengths() {
    let mesh = Mesh::from_triangles(3, &[[0, 1, 2]]).unwrap();
    assert!(matches!(
        IntrinsicGeometry::from_coords(&mesh, &[0.0, 0.0, 1.0, 0.0, 2.0, 0.0], 2),
        Err(Error::DegenerateFace { face: 0 })
    ));
    assert!(matches!(
        IntrinsicGeometry::from_coords(&mesh, &[0.0, 0.0, f64::NAN, 0.0, 2.0, 0.0], 2),
        Err(Error::NonFiniteCoordinate { vertex: 1 })
    ));
    assert!(matches!(
        IntrinsicGeometry::from_edge_lengths(&mesh, vec![1.0, -1.0, 1.0]),
        Err(Error::InvalidEdgeLength { edge: 1, .. })
    ));
    assert!(matches!(
        IntrinsicGeometry::from_edge_lengths(&mesh, vec![1.0, 1.0]),
        Err(Error::WrongLength {
            expected: 3,
            got: 2
        })
    ));
}

#[test]
fn surface_points_classify_as_vertex_edge_or_face_and_interpolate_positions() {
    let (pos, faces) = grid(1);
    let mesh = Mesh::from_triangles(pos.len(), &faces).unwrap();
    let dpos: Vec<glam::DVec3> = pos.iter().map(|&p| glam::DVec3::from_array(p)).collect();
    let v = SurfacePoint::at_vertex(&mesh, VertexId(3)).unwrap();
    assert_eq!(v.as_vertex(&mesh), Some(VertexId(3)));
    assert_eq!(v.position(&mesh, &dpos), glam::DVec3::new(1.0, 1.0, 0.0));
    let h = HalfedgeId(0); // face 0 corner 0 -> corner 1: (0,0) -> (1,0)
    let e = SurfacePoint::on_edge(h, 0.25);
    let (h2, t) = e.as_edge(&mesh).unwrap();
    assert_eq!((h2, t), (h, 0.25));
    assert_eq!(e.position(&mesh, &dpos), glam::DVec3::new(0.25, 0.0, 0.0));
    let f = SurfacePoint::new(&mesh, FaceId(1), [0.2, 0.3, 0.5]).unwrap();
    assert!(matches!(f.location(&mesh), Location::Face(FaceId(1), _)));
    assert!(SurfacePoint::new(&mesh, FaceId(2), [1.0, 0.0, 0.0]).is_err());
    assert!(SurfacePoint::new(&mesh, FaceId(0), [0.5, 0.6, 0.0]).is_err());
    assert!(SurfacePoint::new(&mesh, FaceId(0), [f64::NAN, 0.5, 0.5]).is_err());
    assert!(SurfacePoint::new(&mesh, FaceId(0), [-0.1, 0.6, 0.5]).is_err());
}

#[test]
fn connectivity_uses_under_one_hundred_bytes_per_face() {
    let (pos, faces) = grid(40);
    let mesh = Mesh::from_triangles(pos.len(), &faces).unwrap();
    let per_face = mesh.connectivity_bytes() as f64 / mesh.n_faces() as f64;
    assert!(per_face < 100.0, "{per_face} bytes per face");
}
