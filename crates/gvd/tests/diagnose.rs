//! Diagnostic, not a check (ignored by default): the pieces of one shared mesh's diagram
//! (the 500 sites of `tests/shared.rs`) whose points are nearer to another site, with what
//! tells the causes apart for each face holding one:
//!
//! - the corner labels, and the label sequence along each edge at the 7 default samples
//!   and densely (4000 points): a label change seen densely but not at the samples is a
//!   cell poking into the edge between two samples;
//! - the labels inside the face, densely: one seen nowhere on the boundary is an island,
//!   which boundary matching cannot see;
//! - the piece's share of the face area (slivers from centroid splits and the depth-limit
//!   fan are thin), its excess in mean edges and the site actually nearest.
//!
//! Then the dual's problems by kind, cells whose pieces are not connected, and, for each
//! dual edge used by more than two triangles, its branch points with the excess of the
//! nearest sites there (all of a branch point's sites at ~0 and the others above: a true
//! Voronoi vertex, so the fold is the metric's, not the diagram's).
//!
//! `GVD_DIAG_SITES_FILE=FILE` takes the sites from a CSV as `icvt remesh --sites-out` writes
//! it, e.g. those of a remesh whose dual was not a manifold.
//!
//! ```text
//! GVD_DIAG_MESH=dragon GVD_DIAG_TOL=1e-6 cargo test --release -p gvd --test diagnose \
//!     -- --ignored --nocapture
//! ```
//!
//! `GVD_DIAG_TOL` is in mean edge lengths (default 1e-5). Needs `../shared` beside the
//! checkout.

mod common;

use common::{kept_field, probe_pieces};
use halfedge::{FaceId, SurfacePoint};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use test_support::{face_points_as_drawn, shared_path, try_load, uniform_by_area};

#[test]
#[ignore = "diagnostic: prints the misplaced pieces of one shared mesh"]
fn misplaced_pieces_of_one_shared_mesh_with_their_faces_labels() {
    let name = std::env::var("GVD_DIAG_MESH").unwrap_or_else(|_| "dragon".into());
    let tol_edges: f64 = std::env::var("GVD_DIAG_TOL")
        .ok()
        .and_then(|x| x.parse().ok())
        .unwrap_or(1e-5);
    let path = shared_path(format!("meshes/{name}.obj"));
    let Some((mesh, geom)) = try_load(&path) else {
        eprintln!(
            "SKIPPED: {} not found (or not a valid mesh)",
            path.display()
        );
        return;
    };
    // The sites of tests/shared.rs, or GVD_DIAG_SITES sites uniform by area from seed
    // GVD_DIAG_SEED (as the benchmark draws them).
    let uniform: Option<(usize, u64)> = std::env::var("GVD_DIAG_SITES")
        .ok()
        .and_then(|n| n.parse().ok())
        .map(|n| {
            let seed = std::env::var("GVD_DIAG_SEED")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(0x5eed);
            (n, seed)
        });
    // GVD_DIAG_SITES_FILE: `icvt remesh --sites-out`'s CSV (face,b0,b1,b2), e.g. the
    // sites of a remesh whose dual was not a manifold.
    let sites = match (std::env::var("GVD_DIAG_SITES_FILE").ok(), uniform) {
        (Some(file), _) => read_sites(&file),
        (None, None) => face_points_as_drawn(&mesh, 500, 99),
        (None, Some((n, seed))) => uniform_by_area(&mesh, &geom, n, seed),
    };
    let field = kept_field(&mesh, &geom, &sites);
    let d = gvd::compute(&mesh, &geom, &field, &gvd::Options::default()).unwrap();
    let edge = geom.mean_edge_length();
    let label = |q: &SurfacePoint| {
        field
            .query(&mesh, &geom, q)
            .map_or(u32::MAX, |r| r.source as u32)
    };

    // Misplaced pieces, sampled as in tests/shared.rs.
    let mut cands = Vec::new();
    let mut faces: BTreeMap<u32, usize> = BTreeMap::new();
    let mut worst: f64 = 0.0;
    for probe in probe_pieces(&d, &field, &mesh, &geom) {
        let (i, excess) = (probe.piece, probe.excess);
        let p = &d.pieces[i];
        worst = worst.max(excess);
        if excess > tol_edges {
            *faces.entry(p.face.0).or_default() += 1;
            println!(
                "piece {i}: face {} cell {} nearest {} area/face {:.2e} excess {excess:.2e} edges",
                p.face.0,
                p.cell,
                probe.nearest,
                p.area / geom.face_area(p.face)
            );
        }
    }
    for (&f, &count) in &faces {
        let f = FaceId(f);
        let corners: Vec<u32> = mesh
            .face_vertices(f)
            .iter()
            .map(|&v| d.vertex_cell[v.idx()])
            .collect();
        let runs = |n: usize, h| {
            let mut seq: Vec<u32> = Vec::new();
            for i in 1..n {
                let l = label(&SurfacePoint::on_edge(h, i as f64 / n as f64));
                if seq.last() != Some(&l) {
                    seq.push(l);
                }
            }
            seq
        };
        if std::env::var("GVD_DIAG_GAPS").is_ok() {
            for k in 0..3 {
                let h = f.halfedge(k);
                let len = geom.halfedge_length(&mesh, h);
                let mut prev = u32::MAX;
                for i in 0..=4000 {
                    let t = i as f64 / 4000.0;
                    let l = label(&SurfacePoint::on_edge(h, t));
                    if l != prev {
                        println!(
                            "  edge {k} (length {:.3} edges): from t {t:.5} label {l}",
                            len / edge
                        );
                        prev = l;
                    }
                }
                for i in 0..=8 {
                    let t = i as f64 / 8.0;
                    let mut all: BTreeMap<usize, f64> = BTreeMap::new();
                    let twin = mesh.twin(h);
                    for (g, s) in std::iter::once((h, t)).chain(twin.map(|g| (g, 1.0 - t))) {
                        field.candidates(&mesh, &geom, &SurfacePoint::on_edge(g, s), &mut cands);
                        for c in &cands {
                            let e = all.entry(c.source).or_insert(f64::INFINITY);
                            *e = e.min(c.distance);
                        }
                    }
                    let low = all.values().copied().fold(f64::INFINITY, f64::min);
                    let gaps: Vec<String> = all
                        .iter()
                        .map(|(&k, &v)| format!("{k}:{:.2e}", (v - low) / edge))
                        .collect();
                    println!("  edge {k} t {t}: gaps in edges {gaps:?}");
                }
            }
        }
        let coarse: Vec<Vec<u32>> = (0..3).map(|k| runs(8, f.halfedge(k))).collect();
        let dense: Vec<Vec<u32>> = (0..3).map(|k| runs(4000, f.halfedge(k))).collect();
        let mut inner = BTreeSet::new();
        let n = 200;
        for i in 1..n {
            for j in 1..n - i {
                let (a, b) = (i as f64 / n as f64, j as f64 / n as f64);
                inner.insert(label(&SurfacePoint {
                    face: f,
                    bary: [a, b, 1.0 - a - b],
                }));
            }
        }
        let boundary: BTreeSet<u32> = dense.iter().flatten().chain(&corners).copied().collect();
        let islands: Vec<u32> = inner.difference(&boundary).copied().collect();
        println!(
            "face {}: {count} misplaced; corners {corners:?}; edges at the samples {coarse:?}, \
             densely {dense:?}; inside {inner:?}, islands {islands:?}",
            f.0
        );
    }
    println!(
        "{name}: {} misplaced pieces in {} faces at {tol_edges:e} edges, worst excess {worst:.2e} edges, {:?}",
        faces.values().sum::<usize>(),
        faces.len(),
        d.stats
    );

    // The dual's problems by kind, and cells in several pieces (never right: a geodesic
    // Voronoi cell is connected).
    let dual = d.dual();
    let mut kinds: BTreeMap<String, usize> = BTreeMap::new();
    for pr in &dual.problems {
        let k = format!("{pr:?}");
        *kinds
            .entry(k.split([' ', '{']).next().unwrap_or_default().to_string())
            .or_default() += 1;
    }
    // Each non-manifold dual edge's branch points: is each a true Voronoi vertex (its
    // sites tied, nearest of all) or a defect of the diagram?
    let mut at_branch = Vec::new();
    for pr in &dual.problems {
        let gvd::DualProblem::NonManifoldEdge { sites: [a, b], .. } = pr else {
            continue;
        };
        println!("non-manifold dual edge {a}-{b}:");
        for bp in &d.branch_points {
            if !(bp.sites.contains(a) && bp.sites.contains(b)) {
                continue;
            }
            let q = &d.points[bp.point as usize];
            field.candidates(&mesh, &geom, q, &mut at_branch);
            let mut ds: Vec<(usize, f64)> =
                at_branch.iter().map(|c| (c.source, c.distance)).collect();
            ds.sort_by(|x, y| x.1.total_cmp(&y.1));
            let near: Vec<String> = ds
                .iter()
                .take(5)
                .map(|(s, dist)| format!("{s}: {:.3e}", (dist - ds[0].1) / edge))
                .collect();
            println!(
                "  branch point {} sites {:?} exact {} face {} bary {:.4?}; nearest, excess in edges: {}",
                bp.point,
                bp.sites,
                bp.exact,
                q.face.0,
                q.bary,
                near.join(", ")
            );
        }
    }
    let mut split_cells = Vec::new();
    for (ci, c) in d.cells.iter().enumerate() {
        let mut parent: Vec<usize> = (0..c.pieces.len()).collect();
        fn root(p: &mut [usize], mut x: usize) -> usize {
            while p[x] != x {
                p[x] = p[p[x]];
                x = p[x];
            }
            x
        }
        let mut by_point: HashMap<u32, usize> = HashMap::new();
        for (i, &pi) in c.pieces.iter().enumerate() {
            for &q in &d.pieces[pi as usize].points {
                match by_point.get(&q) {
                    Some(&j) => {
                        let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                        parent[a] = b;
                    }
                    None => {
                        by_point.insert(q, i);
                    }
                }
            }
        }
        let roots: BTreeSet<usize> = (0..c.pieces.len()).map(|i| root(&mut parent, i)).collect();
        if roots.len() > 1 {
            split_cells.push(ci);
        }
    }
    let non_disk: Vec<(u32, i64, usize)> = d
        .non_disk_cells()
        .iter()
        .map(|&c| {
            let cell = &d.cells[c as usize];
            (c, cell.euler_characteristic, cell.boundary.len())
        })
        .collect();
    println!(
        "dual problems {kinds:?}; cells in several pieces {split_cells:?}; non-disk cells \
         (site, chi, loops) {non_disk:?}"
    );
}

/// Reads a CSV of sites as `icvt remesh --sites-out` writes it: a `face,b0,b1,b2` header,
/// then one site a line.
fn read_sites(path: &str) -> Vec<SurfacePoint> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.trim().parse().unwrap()).collect();
            SurfacePoint {
                face: FaceId(v[0] as u32),
                bary: [v[1], v[2], v[3]],
            }
        })
        .collect()
}
