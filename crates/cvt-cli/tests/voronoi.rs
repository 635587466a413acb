//! `icvt voronoi`: the diagram, its coloured cells PLY and dual OBJ, determinism and
//! errors, on the committed fixtures.

use halfedge::io::read_path;
use halfedge::{SurfacePoint, VertexId};
use serde_json::Value;
use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};

mod common;
use common::{icvt, s};
use test_support::fixture_path;

/// The faces of a cells PLY as written by `icvt voronoi` (binary little endian): corner
/// indices, colour and the `cell` property, read by a small parser of that header.
struct CellsPly {
    n_vertices: usize,
    faces: Vec<([u32; 3], [u8; 3], i32)>,
}

fn read_cells_ply(path: &Path) -> CellsPly {
    let bytes = std::fs::read(path).unwrap();
    let end = b"end_header\n";
    let at = bytes
        .windows(end.len())
        .position(|w| w == end)
        .expect("end_header")
        + end.len();
    let header = std::str::from_utf8(&bytes[..at]).unwrap();
    assert!(
        header.contains("format binary_little_endian 1.0"),
        "{header}"
    );
    let mut n_vertices = 0;
    let mut n_faces = 0;
    let mut vertex_size = 0;
    let mut face_props: Vec<String> = Vec::new();
    let mut element = "";
    for line in header.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            ["element", "vertex", n] => {
                element = "vertex";
                n_vertices = n.parse().unwrap();
            }
            ["element", "face", n] => {
                element = "face";
                n_faces = n.parse().unwrap();
            }
            ["property", "list", "uchar", "int", "vertex_indices"] => {
                face_props.push("vertex_indices".into())
            }
            ["property", ty, name] => {
                let size = match *ty {
                    "double" => 8,
                    "float" | "int" => 4,
                    "uchar" => 1,
                    t => panic!("unexpected type {t}"),
                };
                if element == "vertex" {
                    vertex_size += size;
                } else {
                    face_props.push(format!("{ty} {name}"));
                }
            }
            _ => {}
        }
    }
    assert_eq!(
        face_props,
        [
            "vertex_indices",
            "uchar red",
            "uchar green",
            "uchar blue",
            "int cell"
        ]
    );
    let mut pos = at + n_vertices * vertex_size;
    let int = |b: &[u8], p: usize| i32::from_le_bytes(b[p..p + 4].try_into().unwrap());
    let mut faces = Vec::with_capacity(n_faces);
    for _ in 0..n_faces {
        assert_eq!(bytes[pos], 3);
        let idx = [0, 1, 2].map(|k| int(&bytes, pos + 1 + 4 * k) as u32);
        let rgb = [bytes[pos + 13], bytes[pos + 14], bytes[pos + 15]];
        let cell = int(&bytes, pos + 16);
        faces.push((idx, rgb, cell));
        pos += 20;
    }
    assert_eq!(pos, bytes.len(), "trailing bytes");
    CellsPly { n_vertices, faces }
}

/// A sites file `face,b0,b1,b2` of the given vertices of a fixture.
fn vertex_sites_file(dir: &Path, mesh_name: &str, vertices: &[u32]) -> PathBuf {
    let (mesh, _) = read_path(fixture_path(mesh_name))
        .unwrap()
        .to_mesh()
        .unwrap();
    let mut text = String::from("face,b0,b1,b2\n");
    for &v in vertices {
        let p = SurfacePoint::at_vertex(&mesh, VertexId(v)).unwrap();
        let [a, b, c] = p.bary;
        text.push_str(&format!("{},{a},{b},{c}\n", p.face.0));
    }
    let path = dir.join("sites.csv");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn icosphere_with_icosahedron_vertex_sites_gives_an_icosahedron_dual_and_coloured_cells() {
    let dir = tempfile::tempdir().unwrap();
    let sites = vertex_sites_file(dir.path(), "icosphere.obj", &(0..12).collect::<Vec<_>>());
    let cells = dir.path().join("cells.ply");
    let dual = dir.path().join("dual.obj");
    let (code, stdout, stderr) = icvt(&[
        "voronoi",
        s(&fixture_path("icosphere.obj")),
        "--sites",
        s(&sites),
        "--out",
        s(&cells),
        "--dual",
        s(&dual),
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let r: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(r["sites"], 12);
    assert!(r["time_s"].as_f64().unwrap() >= 0.0);
    assert_eq!(r["dual"]["faces"], 20);
    assert_eq!(r["dual"]["vertices"], 12);
    assert_eq!(r["dual"]["genus"], 0);
    assert_eq!(r["dual"]["manifold"], true);
    assert_eq!(r["dual"]["closed"], true);
    assert_eq!(r["dual"]["problems"], 0);
    assert_eq!(r["non_disk_cells"], serde_json::json!([]));
    assert_eq!(r["empty_cells"], serde_json::json!([]));
    assert_eq!(r["coincident_sites"], serde_json::json!([]));
    assert_eq!(r["stats"]["approximate_triangles"], 0);
    for k in ["mixed_faces", "splits"] {
        assert!(r["stats"][k].is_u64(), "{k}");
    }
    let (min, max, sum) = (
        r["cells"]["area_min"].as_f64().unwrap(),
        r["cells"]["area_max"].as_f64().unwrap(),
        r["cells"]["area_sum"].as_f64().unwrap(),
    );
    assert!(
        (max - min).abs() < 1e-9 * sum,
        "equal pentagons: {min} {max}"
    );
    assert!((sum / 12.0 - min).abs() < 1e-9 * sum);

    // The cells PLY: twelve cells, and neighbouring pieces of different cells (sharing a
    // vertex pair) never share a colour.
    let ply = read_cells_ply(&cells);
    let labels: BTreeSet<i32> = ply.faces.iter().map(|f| f.2).collect();
    assert_eq!(labels, (0..12).collect::<BTreeSet<i32>>());
    let mut color_of: HashMap<i32, [u8; 3]> = HashMap::new();
    for &(_, rgb, cell) in &ply.faces {
        assert_eq!(
            *color_of.entry(cell).or_insert(rgb),
            rgb,
            "one colour a cell"
        );
    }
    let mut edge_cells: HashMap<(u32, u32), Vec<i32>> = HashMap::new();
    for &(idx, _, cell) in &ply.faces {
        assert!(idx.iter().all(|&i| (i as usize) < ply.n_vertices));
        for k in 0..3 {
            let (a, b) = (idx[k], idx[(k + 1) % 3]);
            edge_cells
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push(cell);
        }
    }
    let mut adjacent = BTreeSet::new();
    for cells in edge_cells.values() {
        assert!(cells.len() <= 2, "a closed surface's edge has two pieces");
        if cells.len() == 2 && cells[0] != cells[1] {
            adjacent.insert((cells[0].min(cells[1]), cells[0].max(cells[1])));
        }
    }
    // The icosahedron's 30 edges are the cell adjacencies.
    assert_eq!(adjacent.len(), 30, "{adjacent:?}");
    for &(a, b) in &adjacent {
        assert_ne!(color_of[&a], color_of[&b], "cells {a} and {b}");
    }
    // Every edge of the closed surface has exactly two pieces.
    assert!(edge_cells.values().all(|c| c.len() == 2));

    // The dual OBJ: the sites in order and the 20 triangles.
    let dual_soup = read_path(&dual).unwrap();
    assert_eq!(dual_soup.n_vertices(), 12);
    assert_eq!(dual_soup.faces.len(), 20);
    let fixture_soup = read_path(fixture_path("icosphere.obj")).unwrap();
    for v in 0..12 {
        let d = dual_soup.position(v) - fixture_soup.position(v);
        assert!(d.length() < 1e-12, "site {v} at its vertex");
    }
    let (dual_mesh, _) = dual_soup.to_mesh().expect("the dual is a valid mesh");
    let topology = dual_mesh.topology();
    assert_eq!(topology.len(), 1);
    assert_eq!(topology[0].genus(), 0);
    assert_eq!(topology[0].boundary_loops, 0);
}

#[test]
fn coincident_sites_get_an_empty_cell_and_still_a_dual_vertex_line() {
    let dir = tempfile::tempdir().unwrap();
    let mut vs: Vec<u32> = (0..12).collect();
    vs.push(3);
    let sites = vertex_sites_file(dir.path(), "icosphere.obj", &vs);
    let cells = dir.path().join("cells.ply");
    let dual = dir.path().join("dual.obj");
    let (code, stdout, stderr) = icvt(&[
        "voronoi",
        s(&fixture_path("icosphere.obj")),
        "--sites",
        s(&sites),
        "--out",
        s(&cells),
        "--dual",
        s(&dual),
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let r: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(r["sites"], 13);
    assert_eq!(r["coincident_sites"], serde_json::json!([[3, 12]]));
    assert_eq!(r["empty_cells"], serde_json::json!([12]));
    assert_eq!(r["dual"]["faces"], 20);
    assert_eq!(r["cells"]["area_min"], 0.0);
    let text = std::fs::read_to_string(&dual).unwrap();
    assert_eq!(text.lines().filter(|l| l.starts_with("v ")).count(), 13);
    assert_eq!(text.lines().filter(|l| l.starts_with("f ")).count(), 20);
}

#[test]
fn random_sites_on_the_torus_give_genus_one_and_the_same_seed_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let run = |tag: &str, seed: &str| {
        let cells = dir.path().join(format!("cells_{tag}.ply"));
        let dual = dir.path().join(format!("dual_{tag}.obj"));
        let (code, stdout, stderr) = icvt(&[
            "voronoi",
            s(&fixture_path("torus.obj")),
            "--sites",
            "60",
            "--seed",
            seed,
            "--out",
            s(&cells),
            "--dual",
            s(&dual),
            "--json",
        ]);
        assert_eq!(code, 0, "{stderr}");
        let r: Value = serde_json::from_str(&stdout).unwrap();
        (
            r,
            std::fs::read(&cells).unwrap(),
            std::fs::read(&dual).unwrap(),
        )
    };
    let (r1, cells1, dual1) = run("a", "1");
    assert_eq!(r1["sites"], 60);
    assert_eq!(r1["dual"]["genus"], 1, "{r1}");
    assert_eq!(r1["dual"]["manifold"], true);
    assert_eq!(r1["non_disk_cells"], serde_json::json!([]));
    let area = r1["cells"]["area_sum"].as_f64().unwrap();
    let mesh_area = r1["cells"]["mesh_area"].as_f64().unwrap();
    assert!((area - mesh_area).abs() < 1e-9 * mesh_area);
    let (r2, cells2, dual2) = run("b", "1");
    assert!(cells1 == cells2, "same seed, same cells file");
    assert!(dual1 == dual2, "same seed, same dual file");
    assert_eq!(r1["dual"], r2["dual"]);
    let (_, cells3, _) = run("c", "2");
    assert!(cells1 != cells3, "another seed, other sites");

    // Text mode: a short summary.
    let (code, stdout, stderr) = icvt(&[
        "voronoi",
        s(&fixture_path("torus.obj")),
        "--sites",
        "60",
        "--seed",
        "1",
        "--out",
        s(&dir.path().join("t.ply")),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("genus 1"), "{stdout}");
    assert!(stdout.contains("60 sites"), "{stdout}");
}

#[test]
fn bad_sites_and_missing_meshes_are_named_errors_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cells.ply");
    let dual = dir.path().join("dual.obj");
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "face,b0,b1,b2\n0,1,0,0\n1,0.5,zero,0.5\n").unwrap();
    let ico = fixture_path("icosphere.obj");
    let fail = |args: &[&str]| {
        let (code, stdout, stderr) = icvt(args);
        assert_eq!(code, 1, "{args:?}: {stdout}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!out.exists() && !dual.exists(), "no output on error");
        stderr
    };
    let base = |sites: &str| {
        vec![
            "voronoi".to_string(),
            s(&ico).to_string(),
            "--sites".into(),
            sites.to_string(),
            "--out".into(),
            s(&out).to_string(),
            "--dual".into(),
            s(&dual).to_string(),
        ]
    };
    fn args(v: &[String]) -> Vec<&str> {
        v.iter().map(String::as_str).collect()
    }

    let e = fail(&args(&base(s(&bad))));
    assert!(e.contains("line 3"), "{e}");
    assert!(e.contains("bad.csv"), "{e}");
    assert!(e.contains("zero"), "{e}");
    assert!(e.contains("not a number"), "{e}");

    std::fs::write(&bad, "0,1,0,0\n99999,1,0,0\n").unwrap();
    let e = fail(&args(&base(s(&bad))));
    assert!(
        e.contains("line 2") && e.contains("face 99999 does not exist"),
        "{e}"
    );

    let e = fail(&args(&base("0")));
    assert!(e.contains("--sites 0") && e.contains("at least 1"), "{e}");
    let e = fail(&args(&base("-4")));
    assert!(e.contains("at least 1"), "{e}");
    let e = fail(&args(&base("20000000")));
    assert!(e.contains("at most 10000000"), "{e}");
    let e = fail(&args(&base(s(&dir.path().join("absent.csv")))));
    assert!(e.contains("absent.csv"), "{e}");

    let mut v = base("5");
    v[1] = s(&dir.path().join("missing.obj")).to_string();
    let e = fail(&args(&v));
    assert!(e.contains("missing.obj"), "{e}");

    let mut v = base("5");
    v[1] = s(&fixture_path("broken_nonmanifold_edge.obj")).to_string();
    fail(&args(&v));

    let mut v = base("5");
    v[5] = s(&dir.path().join("cells.xyz")).to_string();
    let e = fail(&args(&v));
    assert!(e.contains("cells.xyz"), "{e}");
}
