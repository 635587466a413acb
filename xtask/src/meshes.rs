//! `cargo xtask meshes`: large benchmark meshes derived from the shared meshes by Loop
//! subdivision, written under `<workspace>/target/bench-meshes/` (never committed).
//!
//! `NAME_lN.obj` is `../shared/meshes/NAME.obj` after N rounds of Loop subdivision (Loop
//! 1987) with Warren's weights. An old vertex of valence n moves to `(1 − nβ)·v + β·Σ
//! neighbours`, β = 3/(8n) for n > 3 and 3/16 for n = 3; a new edge vertex is
//! `3/8·(a + b) + 1/8·(c + d)` with c, d the opposite corners. On a boundary, edge vertices
//! are midpoints and boundary vertices move to `1/8·b₁ + 6/8·v + 1/8·b₂`. Each triangle
//! becomes four with its orientation: V' = V + E, F' = 4F. Old vertices keep their indices
//! and edge vertex e is `V + e`, the edges numbered in order of (smaller, larger) endpoint,
//! so the output is a pure function of the input. Files are read and written (atomically,
//! coordinates with shortest round-trip formatting) by the halfedge crate.

use anyhow::{Context, Result, bail, ensure};
use glam::DVec3;
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime};

use crate::fixtures::Mesh;

/// The meshes written when `--only` is not given: (shared mesh, level).
const DEFAULT: &[(&str, u32)] = &[
    ("bunny", 1),
    ("kitten", 1),
    ("fertility", 1),
    ("fertility", 2),
    ("horse", 1),
    ("horse", 2),
    ("turbineblade", 1),
];

/// Vertex and face counts of the outputs the issues refer to, checked before writing.
const EXPECTED: &[(&str, usize, usize)] = &[
    ("fertility_l2.obj", 71_994, 144_000),
    ("horse_l1.obj", 193_934, 387_864),
    ("horse_l2.obj", 775_730, 1_551_456),
];

/// Options of `cargo xtask meshes`.
pub struct MeshesOptions {
    /// Folder of the shared meshes (default `<workspace>/../shared/meshes`).
    pub shared: Option<PathBuf>,
    /// Output folder (default `<workspace>/target/bench-meshes`).
    pub out: Option<PathBuf>,
    /// `NAME_lN` or `NAME` (its default levels, or level 1) to write instead of the
    /// default set.
    pub only: Vec<String>,
}

/// One output file.
#[derive(Clone, Debug, PartialEq)]
struct Target {
    base: String,
    level: u32,
}

impl Target {
    fn file(&self) -> String {
        format!("{}_l{}.obj", self.base, self.level)
    }
}

/// The targets `only` names (the default set when empty), in order, without repeats.
fn select(only: &[String]) -> Result<Vec<Target>> {
    let default = |base: &str, level: u32| Target {
        base: base.to_string(),
        level,
    };
    let mut out: Vec<Target> = Vec::new();
    let mut push = |t: Target| {
        if !out.contains(&t) {
            out.push(t);
        }
    };
    if only.is_empty() {
        DEFAULT.iter().for_each(|d| push(default(d.0, d.1)));
    }
    for name in only {
        let name = name.strip_suffix(".obj").unwrap_or(name);
        let level = name
            .rsplit_once("_l")
            .and_then(|(base, l)| Some((base, l.parse::<u32>().ok()?)));
        match level {
            Some((_, 0)) => bail!("`{name}`: the level must be at least 1"),
            Some((base, level)) => push(default(base, level)),
            None if DEFAULT.iter().any(|d| d.0 == name) => DEFAULT
                .iter()
                .filter(|d| d.0 == name)
                .for_each(|d| push(default(d.0, d.1))),
            None => push(default(name, 1)),
        }
    }
    Ok(out)
}

/// Writes the requested subdivided meshes, skipping those newer than their input.
pub fn run(options: &MeshesOptions) -> Result<()> {
    let root = crate::gallery::root();
    let shared = options
        .shared
        .clone()
        .unwrap_or_else(|| root.join("../shared/meshes"));
    ensure!(
        shared.is_dir(),
        "shared meshes folder {} not found: these meshes are derived from ../shared/meshes \
         (see its CATALOG.md); give its location with --shared DIR",
        shared.display()
    );
    let out = options
        .out
        .clone()
        .unwrap_or_else(|| root.join("target").join("bench-meshes"));
    let targets = select(&options.only)?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;

    let mut bases: Vec<&str> = Vec::new();
    for t in &targets {
        if !bases.contains(&t.base.as_str()) {
            bases.push(&t.base);
        }
    }
    for base in bases {
        let input = shared.join(format!("{base}.obj"));
        ensure!(
            input.is_file(),
            "{} not found (no shared mesh `{base}`; see {})",
            input.display(),
            shared.join("CATALOG.md").display()
        );
        let input_time = modified(&input)?;
        let wanted: Vec<&Target> = targets.iter().filter(|t| t.base == base).collect();
        let stale = |t: &Target| !modified(&out.join(t.file())).is_ok_and(|m| m > input_time);
        for t in wanted.iter().filter(|t| !stale(t)) {
            println!("{:<22} up to date", t.file());
        }
        let Some(top) = wanted.iter().filter(|t| stale(t)).map(|t| t.level).max() else {
            continue;
        };
        let mut mesh = read(&input)?;
        for level in 1..=top {
            let start = Instant::now();
            mesh =
                subdivide(&mesh).with_context(|| format!("subdividing {base} to level {level}"))?;
            let seconds = start.elapsed().as_secs_f64();
            let Some(t) = wanted.iter().find(|t| t.level == level && stale(t)) else {
                continue;
            };
            let (v, f) = (mesh.verts.len(), mesh.faces.len());
            if let Some(&(_, ev, ef)) = EXPECTED.iter().find(|e| e.0 == t.file()) {
                ensure!(
                    (v, f) == (ev, ef),
                    "{}: {v} vertices and {f} faces, expected {ev} and {ef}",
                    t.file()
                );
            }
            let start = Instant::now();
            let path = out.join(t.file());
            write(&path, &mesh)?;
            println!(
                "{:<22} V={v:>9} F={f:>9}  subdivide {seconds:.2} s, write {:.2} s",
                t.file(),
                start.elapsed().as_secs_f64()
            );
        }
    }
    println!("meshes in {}", out.display());
    Ok(())
}

fn modified(path: &Path) -> Result<SystemTime> {
    let meta = std::fs::metadata(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(meta.modified()?)
}

fn read(path: &Path) -> Result<Mesh> {
    let soup =
        halfedge::io::read_path(path).with_context(|| format!("reading {}", path.display()))?;
    ensure!(
        soup.dim == 3,
        "{}: {} coordinates per vertex",
        path.display(),
        soup.dim
    );
    Ok(Mesh {
        verts: soup.positions().into_iter().map(<[f64; 3]>::from).collect(),
        faces: soup.faces,
    })
}

fn write(path: &Path, mesh: &Mesh) -> Result<()> {
    let positions: Vec<DVec3> = mesh.verts.iter().map(|&p| DVec3::from(p)).collect();
    halfedge::io::write_path(path, &positions, &mesh.faces, &Default::default())
        .with_context(|| format!("writing {}", path.display()))
}

/// One round of Loop subdivision (see the module documentation).
///
/// # Errors
/// A face index out of range, a face with a repeated corner, or an edge of more than two
/// faces.
pub fn subdivide(mesh: &Mesh) -> Result<Mesh> {
    let n = mesh.verts.len();
    let p = |v: u32| DVec3::from(mesh.verts[v as usize]);
    // Corner k of face f stands for the edge from corner k to corner k + 1 (slot 3f + k).
    let mut slots = Vec::with_capacity(3 * mesh.faces.len());
    for (f, t) in mesh.faces.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            ensure!(
                (a as usize) < n && (b as usize) < n && a != b,
                "face {f} ({t:?}) has a corner out of range or repeated"
            );
            slots.push((a.min(b), a.max(b), (3 * f + k) as u32));
        }
    }
    slots.sort_unstable();
    let opposite = |slot: u32| p(mesh.faces[slot as usize / 3][(slot as usize % 3 + 2) % 3]);

    let mut edge_of = vec![0u32; slots.len()];
    let mut odd = Vec::new();
    let mut ring = vec![(0u32, DVec3::ZERO); n]; // valence and sum of neighbours
    let mut border = vec![(0u32, DVec3::ZERO); n]; // the same over boundary edges
    for group in slots.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        let (a, b) = (group[0].0, group[0].1);
        let (pa, pb) = (p(a), p(b));
        odd.push(match group {
            [s, t] => 0.375 * (pa + pb) + 0.125 * (opposite(s.2) + opposite(t.2)),
            [_] => {
                for (v, q) in [(a, pb), (b, pa)] {
                    border[v as usize].0 += 1;
                    border[v as usize].1 += q;
                }
                0.5 * (pa + pb)
            }
            _ => bail!(
                "edge {a}-{b} is shared by {} faces (not a manifold)",
                group.len()
            ),
        });
        for (v, q) in [(a, pb), (b, pa)] {
            ring[v as usize].0 += 1;
            ring[v as usize].1 += q;
        }
        for s in group {
            edge_of[s.2 as usize] = (odd.len() - 1) as u32;
        }
    }
    ensure!(
        n + odd.len() <= u32::MAX as usize,
        "{} vertices do not fit 32-bit indices",
        n + odd.len()
    );

    let even = (0..n).map(|v| {
        let (pv, (valence, sum), (on_border, border_sum)) = (p(v as u32), ring[v], border[v]);
        match (on_border, valence) {
            (2, _) => 0.75 * pv + 0.125 * border_sum,
            // A vertex where several boundary loops meet, or an unused one: kept.
            (1.., _) | (_, 0) => pv,
            (0, k) => {
                let beta = if k > 3 {
                    3.0 / (8.0 * k as f64)
                } else {
                    3.0 / 16.0
                };
                (1.0 - k as f64 * beta) * pv + beta * sum
            }
        }
    });
    let verts = even.chain(odd).map(<[f64; 3]>::from).collect();
    let mid = |f: usize, k: usize| n as u32 + edge_of[3 * f + k];
    let faces = mesh
        .faces
        .iter()
        .enumerate()
        .flat_map(|(f, t)| {
            let m = [mid(f, 0), mid(f, 1), mid(f, 2)];
            [
                [t[0], m[0], m[2]],
                [t[1], m[1], m[0]],
                [t[2], m[2], m[1]],
                m,
            ]
        })
        .collect();
    Ok(Mesh { verts, faces })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    fn tetrahedron() -> Mesh {
        Mesh {
            verts: vec![
                [1.0, 1.0, 1.0],
                [1.0, -1.0, -1.0],
                [-1.0, 1.0, -1.0],
                [-1.0, -1.0, 1.0],
            ],
            faces: vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
        }
    }

    fn octahedron() -> Mesh {
        let verts = vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        let mut faces = Vec::new();
        for (x, y) in [(0, 2), (2, 1), (1, 3), (3, 0)] {
            faces.push([x, y, 4]);
            faces.push([y, x, 5]);
        }
        Mesh { verts, faces }
    }

    /// Every directed edge is used once: the mesh is consistently oriented.
    fn oriented(mesh: &Mesh) -> bool {
        let directed: BTreeSet<(u32, u32)> = mesh
            .faces
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .collect();
        directed.len() == 3 * mesh.faces.len()
    }

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() < 1e-15)
    }

    #[test]
    fn closed_meshes_keep_closed_oriented_with_the_euler_characteristic_and_loop_counts() {
        for mesh in [tetrahedron(), octahedron()] {
            assert!(oriented(&mesh));
            let mut current = mesh;
            for _ in 0..2 {
                let before = current.stats();
                let next = subdivide(&current).unwrap();
                let after = next.stats();
                assert_eq!(after.v, before.v + before.e);
                assert_eq!(after.e, 2 * before.e + 3 * before.f);
                assert_eq!(after.f, 4 * before.f);
                assert_eq!((after.chi, after.genus, after.boundary_loops), (2, 0, 0));
                assert_eq!(after.components, 1);
                assert!(oriented(&next));
                current = next;
            }
        }
        let t1 = subdivide(&tetrahedron()).unwrap().stats();
        assert_eq!((t1.v, t1.e, t1.f), (10, 24, 16));
        let o2 = subdivide(&subdivide(&octahedron()).unwrap())
            .unwrap()
            .stats();
        assert_eq!((o2.v, o2.e, o2.f), (66, 192, 128));
    }

    #[test]
    fn positions_match_hand_computed_loop_values() {
        // Tetrahedron, valence 3, β = 3/16: (1,1,1) has neighbours summing to (-1,-1,-1),
        // so (1 - 9/16)·1 - 3/16 = 1/4. Edge (1,1,1)-(1,-1,-1), opposite corners
        // (-1,1,-1) and (-1,-1,1): 3/8·(2,0,0) + 1/8·(-2,0,0) = (1/2,0,0).
        let t = subdivide(&tetrahedron()).unwrap();
        assert!(close(t.verts[0], [0.25, 0.25, 0.25]));
        let e01 = t.faces[0][1] as usize; // face 0 = (0,1,2): midpoint of 0-1
        assert!(close(t.verts[e01], [0.5, 0.0, 0.0]));
        // Octahedron, valence 4, β = 3/32, neighbours of (1,0,0) sum to 0: 1 - 12/32 = 5/8.
        // Edge (1,0,0)-(0,1,0), opposite (0,0,±1): 3/8·(1,1,0).
        let o = subdivide(&octahedron()).unwrap();
        assert!(close(o.verts[0], [0.625, 0.0, 0.0]));
        assert!(close(o.verts[o.faces[0][1] as usize], [0.375, 0.375, 0.0]));
    }

    #[test]
    fn boundary_rules_use_midpoints_and_one_six_one_eighths() {
        let tri = Mesh {
            verts: vec![[0.0, 0.0, 0.0], [8.0, 0.0, 0.0], [0.0, 8.0, 0.0]],
            faces: vec![[0, 1, 2]],
        };
        let s = subdivide(&tri).unwrap();
        let st = s.stats();
        assert_eq!(
            (st.v, st.e, st.f, st.boundary_loops, st.chi),
            (6, 9, 4, 1, 1)
        );
        // 6/8·(0,0,0) + 1/8·(8,0,0) + 1/8·(0,8,0), and the midpoint of (0,0,0)-(8,0,0).
        assert!(close(s.verts[0], [1.0, 1.0, 0.0]));
        assert!(close(s.verts[s.faces[0][1] as usize], [4.0, 0.0, 0.0]));
        assert!(oriented(&s));
    }

    #[test]
    fn non_manifold_and_bad_faces_are_refused() {
        let mut fin = tetrahedron();
        fin.verts.push([0.0, 0.0, 5.0]);
        fin.faces.push([0, 1, 4]);
        let e = subdivide(&fin).unwrap_err().to_string();
        assert!(e.contains("shared by 3 faces"), "{e}");
        let mut bad = tetrahedron();
        bad.faces.push([0, 0, 1]);
        assert!(subdivide(&bad).is_err());
        bad.faces.pop();
        bad.faces.push([0, 1, 9]);
        assert!(subdivide(&bad).is_err());
    }

    #[test]
    fn only_selects_levels_and_defaults() {
        let names = |only: &[&str]| -> Vec<String> {
            let only: Vec<String> = only.iter().map(|s| s.to_string()).collect();
            select(&only).unwrap().iter().map(Target::file).collect()
        };
        assert_eq!(names(&["horse"]), ["horse_l1.obj", "horse_l2.obj"]);
        assert_eq!(
            names(&["turbineblade_l2", "dragon"]),
            ["turbineblade_l2.obj", "dragon_l1.obj"]
        );
        assert_eq!(names(&["horse_l2.obj", "horse_l2"]), ["horse_l2.obj"]);
        assert!(select(&["horse_l0".to_string()]).is_err());
        let all = select(&[]).unwrap();
        assert_eq!(all.len(), DEFAULT.len());
        assert!(EXPECTED.iter().all(|e| all.iter().any(|t| t.file() == e.0)));
    }
}
