//! Deterministic procedural test meshes (`cargo xtask fixtures`).
//!
//! Every fixture is generated from scratch here, with its own OBJ/OFF/PLY text writer, so the
//! committed files stay byte-identical whatever happens to the workspace's mesh writers.
//! Randomness comes from a hand-written splitmix64 seeded per fixture; coordinates are rounded
//! to 12 decimal places and printed with Rust's shortest round-trip `{}` formatting.
//!
//! The `tests` submodule regenerates everything into a temporary directory, compares it with
//! the committed `fixtures/` folder byte for byte, and checks each mesh with its own small
//! topology/geometry code.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

#[cfg(test)]
mod tests;

/// Name of the generated index file inside the fixtures folder.
pub const README: &str = "README.md";

/// Spring parameters (shared with the tests).
pub mod spring {
    /// Tube radius.
    pub const TUBE_RADIUS: f64 = 0.1;
    /// Helix (coil) radius.
    pub const HELIX_RADIUS: f64 = 1.0;
    /// Axial distance between consecutive turns: 2r plus a gap of 2% of r.
    pub const PITCH: f64 = 0.202;
    /// Nominal gap between adjacent turns, `PITCH - 2 * TUBE_RADIUS`.
    pub const NOMINAL_GAP: f64 = PITCH - 2.0 * TUBE_RADIUS;
    /// Number of turns.
    pub const TURNS: usize = 4;
    /// Segments along the helix per turn (rings per turn).
    pub const PER_TURN: usize = 48;
    /// Segments around the tube.
    pub const AROUND: usize = 16;
}

/// The directory holding the committed fixtures: `<workspace root>/fixtures`.
pub fn default_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives one level below the workspace root")
        .join("fixtures")
}

/// One generated file.
pub struct Fixture {
    /// File name inside the fixtures folder.
    pub file: &'static str,
    /// One-line description (also in the file's first comment line).
    pub description: String,
    /// Exact file contents.
    pub bytes: Vec<u8>,
    /// Further header comment lines (without `# `).
    pub notes: Vec<String>,
    /// Topology summary of good meshes (`None` for the deliberately broken files).
    pub stats: Option<Stats>,
    /// What is wrong with a broken file (`None` for good meshes).
    pub defect: Option<&'static str>,
}

/// Topological summary computed from the generated connectivity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stats {
    /// Vertex count.
    pub v: usize,
    /// Undirected edge count.
    pub e: usize,
    /// Face count.
    pub f: usize,
    /// Euler characteristic `V - E + F`.
    pub chi: i64,
    /// Number of boundary loops.
    pub boundary_loops: usize,
    /// Number of connected components.
    pub components: usize,
    /// Genus, from `chi = 2c - 2g - b`.
    pub genus: i64,
}

/// An indexed triangle mesh, 0-based.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertex positions.
    pub verts: Vec<[f64; 3]>,
    /// Triangles, counter-clockwise seen from outside (or from +z for flat patches).
    pub faces: Vec<[u32; 3]>,
}

impl Mesh {
    fn add(&mut self, p: [f64; 3]) -> u32 {
        self.verts.push(p);
        (self.verts.len() - 1) as u32
    }

    fn tri(&mut self, a: u32, b: u32, c: u32) {
        self.faces.push([a, b, c]);
    }

    /// Splits the counter-clockwise quad `p0 p1 p2 p3` along `p0-p2` (`diag02`) or `p1-p3`.
    fn quad(&mut self, p0: u32, p1: u32, p2: u32, p3: u32, diag02: bool) {
        if diag02 {
            self.tri(p0, p1, p2);
            self.tri(p0, p2, p3);
        } else {
            self.tri(p0, p1, p3);
            self.tri(p1, p2, p3);
        }
    }

    /// The `n × n` cells of a grid of `(n + 1)²` vertices numbered by `id(i, j)`, each split
    /// along the diagonal that alternates like a chessboard (`p0-p2` where `i + j` is even).
    fn quad_grid(&mut self, n: usize, id: impl Fn(usize, usize) -> u32) {
        for j in 0..n {
            for i in 0..n {
                self.quad(
                    id(i, j),
                    id(i + 1, j),
                    id(i + 1, j + 1),
                    id(i, j + 1),
                    (i + j) % 2 == 0,
                );
            }
        }
    }

    /// Rounds all coordinates to 12 decimals (and turns `-0` into `0`), so the text is short
    /// and exactly what the tests read back.
    fn quantize(mut self) -> Mesh {
        for p in &mut self.verts {
            for x in p.iter_mut() {
                *x = quantize(*x);
            }
        }
        self
    }

    /// V, E, F, Euler characteristic, boundary loops, components and genus.
    pub fn stats(&self) -> Stats {
        let mut edge_use: BTreeMap<(u32, u32), usize> = BTreeMap::new();
        for f in &self.faces {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                *edge_use.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        let n = self.verts.len();
        let mut comp = UnionFind::new(n);
        for f in &self.faces {
            comp.union(f[0] as usize, f[1] as usize);
            comp.union(f[0] as usize, f[2] as usize);
        }
        let mut loops = UnionFind::new(n);
        let mut on_boundary = BTreeSet::new();
        for (&(a, b), &uses) in &edge_use {
            if uses == 1 {
                loops.union(a as usize, b as usize);
                on_boundary.insert(a as usize);
                on_boundary.insert(b as usize);
            }
        }
        let boundary_loops = on_boundary
            .iter()
            .map(|&v| loops.find(v))
            .collect::<BTreeSet<_>>()
            .len();
        let components = (0..n).map(|v| comp.find(v)).collect::<BTreeSet<_>>().len();
        let (v, e, f) = (n, edge_use.len(), self.faces.len());
        let chi = v as i64 - e as i64 + f as i64;
        let genus = (2 * components as i64 - boundary_loops as i64 - chi) / 2;
        Stats {
            v,
            e,
            f,
            chi,
            boundary_loops,
            components,
            genus,
        }
    }
}

struct UnionFind(Vec<usize>);

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind((0..n).collect())
    }
    fn find(&mut self, mut x: usize) -> usize {
        while self.0[x] != x {
            self.0[x] = self.0[self.0[x]];
            x = self.0[x];
        }
        x
    }
    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.0[ra.max(rb)] = ra.min(rb);
        }
    }
}

/// Rounds to 12 decimal places; `-0` becomes `0`.
pub fn quantize(x: f64) -> f64 {
    let r = (x * 1e12).round() / 1e12;
    if r == 0.0 { 0.0 } else { r }
}

/// splitmix64 (Steele, Lea, Flood 2014), written out so the sequence never changes.
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)` with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform in `[-1, 1)`.
    pub fn next_signed(&mut self) -> f64 {
        2.0 * self.next_f64() - 1.0
    }
}

// ---------------------------------------------------------------------------------------------
// Text writers
// ---------------------------------------------------------------------------------------------

fn header_line(stem: &str, description: &str) -> String {
    format!("# icvt fixture {stem}: {description} (generated by cargo xtask fixtures)\n")
}

/// OBJ text: the header line, extra `#` lines, `v x y z`, then 1-based `f a b c`.
fn obj_text(stem: &str, description: &str, notes: &[String], mesh: &Mesh) -> Vec<u8> {
    let mut s = header_line(stem, description);
    for n in notes {
        writeln!(s, "# {n}").unwrap();
    }
    for p in &mesh.verts {
        writeln!(s, "v {} {} {}", p[0], p[1], p[2]).unwrap();
    }
    for f in &mesh.faces {
        writeln!(s, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1).unwrap();
    }
    s.into_bytes()
}

// ---------------------------------------------------------------------------------------------
// Good meshes
// ---------------------------------------------------------------------------------------------

/// `(n+1)²` vertices on `[0,1]²`, index `j*(n+1)+i`, cells split along alternating diagonals
/// (checkerboard: cell `(i,j)` with `i+j` even uses the diagonal `(i,j)-(i+1,j+1)`).
fn flat_grid(n: usize) -> Mesh {
    let mut m = Mesh::default();
    for j in 0..=n {
        for i in 0..=n {
            m.add([i as f64 / n as f64, j as f64 / n as f64, 0.0]);
        }
    }
    m.quad_grid(n, |i, j| (j * (n + 1) + i) as u32);
    m
}

const SEED_JITTER: u64 = 0x1C57_F1A7_0000_0001;

fn flat_grid_jittered(n: usize) -> Mesh {
    let mut m = flat_grid(n);
    let h = 1.0 / n as f64;
    let amp = 0.3 * h;
    let mut rng = SplitMix64::new(SEED_JITTER);
    for j in 0..=n {
        for i in 0..=n {
            let p = &mut m.verts[j * (n + 1) + i];
            let on_x_side = i == 0 || i == n;
            let on_y_side = j == 0 || j == n;
            match (on_x_side, on_y_side) {
                (true, true) => {} // corner: fixed
                (true, false) => p[1] += amp * rng.next_signed(),
                (false, true) => p[0] += amp * rng.next_signed(),
                (false, false) => {
                    // Uniform in the disk of radius `amp` (rejection sampling).
                    let (dx, dy) = loop {
                        let (x, y) = (rng.next_signed(), rng.next_signed());
                        if x * x + y * y <= 1.0 {
                            break (x, y);
                        }
                    };
                    p[0] += amp * dx;
                    p[1] += amp * dy;
                }
            }
        }
    }
    m
}

fn l_shape() -> Mesh {
    let n = 16; // cells of 1/8 on [0,2]
    let mut m = Mesh::default();
    let mut index = vec![None; (n + 1) * (n + 1)];
    for j in 0..=n {
        for i in 0..=n {
            // Vertices with i > 8 && j > 8 lie in the removed square or on its far sides.
            if !(i > 8 && j > 8) {
                index[j * (n + 1) + i] = Some(m.add([i as f64 / 8.0, j as f64 / 8.0, 0.0]));
            }
        }
    }
    for j in 0..n {
        for i in 0..n {
            if i >= 8 && j >= 8 {
                continue; // cell inside [1,2]^2
            }
            let id = |a: usize, b: usize| index[b * (n + 1) + a].expect("corner of a kept cell");
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            m.quad(a, b, c, d, (i + j) % 2 == 0);
        }
    }
    m
}

fn ring(k: usize, n: usize) -> (f64, f64) {
    let t = 2.0 * PI * (k % n) as f64 / n as f64;
    (t.cos(), t.sin())
}

fn cylinder(around: usize, up: usize) -> Mesh {
    let mut m = Mesh::default();
    for j in 0..=up {
        for k in 0..around {
            let (c, s) = ring(k, around);
            m.add([c, s, 2.0 * j as f64 / up as f64]);
        }
    }
    let id = |k: usize, j: usize| (j * around + k % around) as u32;
    for j in 0..up {
        for k in 0..around {
            m.quad(id(k, j), id(k + 1, j), id(k + 1, j + 1), id(k, j + 1), true);
        }
    }
    m
}

/// [`cylinder`] closed by two flat caps: at each end, `rings - 1` rings of `around`
/// vertices at radii `(rings - i) / rings` inside the rim, quads split along alternating
/// diagonals, and a fan around the centre; both rims are creases of exactly 90 degrees.
fn capped_cylinder(around: usize, up: usize, rings: usize) -> Mesh {
    let mut m = cylinder(around, up);
    for (z, rim_row) in [(0.0, 0), (2.0, up)] {
        let top = z > 0.0;
        let mut rows: Vec<Vec<u32>> =
            vec![(0..around).map(|k| (rim_row * around + k) as u32).collect()];
        for i in 1..rings {
            let r = (rings - i) as f64 / rings as f64;
            rows.push(
                (0..around)
                    .map(|k| {
                        let (c, s) = ring(k, around);
                        m.add([r * c, r * s, z])
                    })
                    .collect(),
            );
        }
        let centre = m.add([0.0, 0.0, z]);
        for i in 0..rings - 1 {
            for k in 0..around {
                let (o0, o1) = (rows[i][k], rows[i][(k + 1) % around]);
                let (i0, i1) = (rows[i + 1][k], rows[i + 1][(k + 1) % around]);
                let diag = (i + k) % 2 == 0;
                if top {
                    m.quad(o0, o1, i1, i0, diag);
                } else {
                    m.quad(o1, o0, i0, i1, diag);
                }
            }
        }
        let inner = &rows[rings - 1];
        for k in 0..around {
            let (a, b) = (inner[k], inner[(k + 1) % around]);
            if top {
                m.tri(a, b, centre);
            } else {
                m.tri(b, a, centre);
            }
        }
    }
    m
}

fn cone(around: usize, rings: usize) -> Mesh {
    let mut m = Mesh::default();
    for j in 0..rings {
        let t = j as f64 / rings as f64; // 0 at the base, -> 1 at the apex
        for k in 0..around {
            let (c, s) = ring(k, around);
            m.add([(1.0 - t) * c, (1.0 - t) * s, t]);
        }
    }
    let apex = m.add([0.0, 0.0, 1.0]);
    let id = |k: usize, j: usize| (j * around + k % around) as u32;
    for j in 0..rings - 1 {
        for k in 0..around {
            m.quad(id(k, j), id(k + 1, j), id(k + 1, j + 1), id(k, j + 1), true);
        }
    }
    for k in 0..around {
        m.tri(id(k, rings - 1), id(k + 1, rings - 1), apex);
    }
    m
}

/// The icosahedron's vertices before normalisation, in index order (`(±1, ±φ, 0)`,
/// `(0, ±1, ±φ)`, `(±φ, 0, ±1)`); its 20 faces are listed counter-clockwise from outside.
pub const ICOSAHEDRON_ORDER: &str = "0:(-1,phi,0) 1:(1,phi,0) 2:(-1,-phi,0) 3:(1,-phi,0) \
     4:(0,-1,phi) 5:(0,1,phi) 6:(0,-1,-phi) 7:(0,1,-phi) \
     8:(phi,0,-1) 9:(phi,0,1) 10:(-phi,0,-1) 11:(-phi,0,1)";

fn icosphere(levels: usize) -> Mesh {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let raw = [
        [-1.0, phi, 0.0],
        [1.0, phi, 0.0],
        [-1.0, -phi, 0.0],
        [1.0, -phi, 0.0],
        [0.0, -1.0, phi],
        [0.0, 1.0, phi],
        [0.0, -1.0, -phi],
        [0.0, 1.0, -phi],
        [phi, 0.0, -1.0],
        [phi, 0.0, 1.0],
        [-phi, 0.0, -1.0],
        [-phi, 0.0, 1.0],
    ];
    let mut m = Mesh {
        verts: raw.iter().map(|&p| normalize(p)).collect(),
        faces: vec![
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ],
    };
    for _ in 0..levels {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let old = std::mem::take(&mut m.faces);
        let mut midpoint = |m: &mut Mesh, a: u32, b: u32| -> u32 {
            let key = (a.min(b), a.max(b));
            if let Some(&v) = mid.get(&key) {
                return v;
            }
            let (pa, pb) = (m.verts[a as usize], m.verts[b as usize]);
            let v = m.add(normalize([pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2]]));
            mid.insert(key, v);
            v
        };
        for [a, b, c] in old {
            let ab = midpoint(&mut m, a, b);
            let bc = midpoint(&mut m, b, c);
            let ca = midpoint(&mut m, c, a);
            m.tri(a, ab, ca);
            m.tri(b, bc, ab);
            m.tri(c, ca, bc);
            m.tri(ab, bc, ca);
        }
    }
    m
}

fn normalize(p: [f64; 3]) -> [f64; 3] {
    let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    [p[0] / l, p[1] / l, p[2] / l]
}

/// A flat annulus at z=0: radii 0.5 to 1, `around` vertices per ring, `rings` bands;
/// vertex `j*around+k` at radius `0.5 + 0.5 j/rings`, angle `2pi k/around`.
fn annulus(around: usize, rings: usize) -> Mesh {
    let mut m = Mesh::default();
    for j in 0..=rings {
        let r = 0.5 + 0.5 * j as f64 / rings as f64;
        for k in 0..around {
            let (c, s) = ring(k, around);
            m.add([r * c, r * s, 0.0]);
        }
    }
    let id = |k: usize, j: usize| (j * around + k % around) as u32;
    for j in 0..rings {
        for k in 0..around {
            // Counter-clockwise seen from +z: outward, then around, then back in.
            m.quad(
                id(k, j),
                id(k, j + 1),
                id(k + 1, j + 1),
                id(k + 1, j),
                (k + j) % 2 == 0,
            );
        }
    }
    m
}

/// The icosphere of `levels` with three holes of different sizes: the one face nearest to
/// +x (a triangle, edges about 0.15), the faces whose centroid is within 0.35 rad of +y,
/// and those within 0.7 rad of -z; unreferenced vertices dropped (order kept).
fn sphere_with_holes(levels: usize) -> Mesh {
    let full = icosphere(levels);
    let centroid_dir = |f: &[u32; 3]| {
        let c = [0, 1, 2].map(|k| (0..3).map(|i| full.verts[f[i] as usize][k]).sum::<f64>() / 3.0);
        normalize(c)
    };
    let nearest_x = (0..full.faces.len())
        .max_by(|&a, &b| {
            centroid_dir(&full.faces[a])[0].total_cmp(&centroid_dir(&full.faces[b])[0])
        })
        .expect("faces");
    let keep: Vec<[u32; 3]> = full
        .faces
        .iter()
        .enumerate()
        .filter(|&(i, f)| {
            let d = centroid_dir(f);
            i != nearest_x && d[1] < 0.35f64.cos() && -d[2] < 0.7f64.cos()
        })
        .map(|(_, f)| *f)
        .collect();
    let mut new_id = vec![u32::MAX; full.verts.len()];
    let mut m = Mesh::default();
    for (v, p) in full.verts.iter().enumerate() {
        if keep.iter().any(|f| f.contains(&(v as u32))) {
            new_id[v] = m.add(*p);
        }
    }
    for f in keep {
        m.tri(
            new_id[f[0] as usize],
            new_id[f[1] as usize],
            new_id[f[2] as usize],
        );
    }
    m
}

/// The cube `[0,1]^3` with each face an `n` x `n` grid (alternating diagonals) whose interior
/// vertices are jittered in the face's plane by up to 0.3 cell (splitmix64, `SEED_BOX`): its
/// 12 edges are creases of exactly 90 degrees. Vertices on the cube's edges are shared.
fn jittered_box(n: usize) -> Mesh {
    let mut m = Mesh::default();
    let mut at: std::collections::HashMap<[usize; 3], u32> = std::collections::HashMap::new();
    let mut rng = SplitMix64::new(SEED_BOX);
    let h = 1.0 / n as f64;
    // Each face: an axis, a side, and two in-plane axes ordered so that (u, v, normal) is
    // right-handed (counter-clockwise seen from outside).
    let faces: [(usize, usize, usize, usize); 6] = [
        (2, 0, 1, 0), // z = 0: normal -z, (u, v) = (y, x)
        (2, n, 0, 1), // z = 1: normal +z, (u, v) = (x, y)
        (1, 0, 0, 2), // y = 0: normal -y, (u, v) = (x, z)
        (1, n, 2, 0), // y = 1: normal +y, (u, v) = (z, x)
        (0, 0, 2, 1), // x = 0: normal -x, (u, v) = (z, y)
        (0, n, 1, 2), // x = 1: normal +x, (u, v) = (y, z)
    ];
    for &(axis, side, ua, va) in &faces {
        let mut grid = vec![0u32; (n + 1) * (n + 1)];
        for j in 0..=n {
            for i in 0..=n {
                let mut key = [0usize; 3];
                key[axis] = side;
                key[ua] = i;
                key[va] = j;
                let interior = i > 0 && i < n && j > 0 && j < n;
                let id = if interior {
                    let mut p = key.map(|x| x as f64 * h);
                    p[ua] += 0.3 * h * rng.next_signed();
                    p[va] += 0.3 * h * rng.next_signed();
                    m.add(p)
                } else {
                    *at.entry(key)
                        .or_insert_with(|| m.add(key.map(|x| x as f64 * h)))
                };
                grid[j * (n + 1) + i] = id;
            }
        }
        m.quad_grid(n, |i, j| grid[j * (n + 1) + i]);
    }
    m
}

/// Seed of the jittered box's interior vertices.
const SEED_BOX: u64 = 0x1C57_B0C5_0000_0001;

fn uv_sphere(longitudes: usize, bands: usize) -> Mesh {
    let mut m = Mesh::default();
    let north = m.add([0.0, 0.0, 1.0]);
    for j in 1..bands {
        let theta = PI * j as f64 / bands as f64;
        let (z, rho) = (theta.cos(), theta.sin());
        for k in 0..longitudes {
            let (c, s) = ring(k, longitudes);
            m.add([rho * c, rho * s, z]);
        }
    }
    let south = m.add([0.0, 0.0, -1.0]);
    // Ring r = 1..bands-1 (north to south), longitude k.
    let id = |k: usize, r: usize| (1 + (r - 1) * longitudes + k % longitudes) as u32;
    for k in 0..longitudes {
        m.tri(id(k, 1), id(k + 1, 1), north);
    }
    for r in 1..bands - 1 {
        for k in 0..longitudes {
            // East then north is counter-clockwise seen from outside.
            m.quad(id(k, r + 1), id(k + 1, r + 1), id(k + 1, r), id(k, r), true);
        }
    }
    for k in 0..longitudes {
        m.tri(south, id(k + 1, bands - 1), id(k, bands - 1));
    }
    m
}

fn torus(major: f64, minor: f64, nu: usize, nv: usize) -> Mesh {
    let mut m = Mesh::default();
    for j in 0..nv {
        let (cv, sv) = ring(j, nv);
        for i in 0..nu {
            let (cu, su) = ring(i, nu);
            let rho = major + minor * cv;
            m.add([rho * cu, rho * su, minor * sv]);
        }
    }
    let id = |i: usize, j: usize| ((j % nv) * nu + i % nu) as u32;
    for j in 0..nv {
        for i in 0..nu {
            m.quad(id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1), true);
        }
    }
    m
}

/// Shape of a genus-g "cookie": a rounded-rectangle plate with round holes, in cell units.
pub struct Plate {
    /// Half extents of the superellipse `|x/a|^4 + |y/b|^4 <= 1` (cells).
    pub half: (f64, f64),
    /// Hole centres on the x axis (cells).
    pub holes_x: &'static [f64],
    /// Hole radius (cells).
    pub hole_radius: f64,
    /// Thickness (cells, one wall layer each).
    pub layers: i32,
    /// Plain (shrinking) Laplacian iterations first, to wash out the staircase.
    pub laplacian: usize,
    /// Taubin λ|μ iterations after that.
    pub taubin: usize,
}

/// Cell size of the plates.
const PLATE_CELL: f64 = 0.125;

/// The plate's cells are the unit grid cells whose centres lie inside the superellipse and
/// outside every hole disk: a staircase approximation. The closed surface is made of the top
/// and bottom faces of those cells plus side walls (`layers` rows of quads) along every edge
/// between a kept and a dropped cell; as long as the holes stay several cells apart from each
/// other and from the rim the cell set has no pinch vertices, so the surface is a closed
/// 2-manifold of genus `holes`. A few plain Laplacian steps then wash out the staircase and
/// Taubin λ|μ smoothing rounds the edges without shrinking much further. Coordinates are
/// scaled by `PLATE_CELL` and centred on the origin.
fn plate(spec: &Plate) -> Mesh {
    let layers = spec.layers;
    let (a, b) = spec.half;
    let (nx, ny) = ((2.0 * a).ceil() as i32, (2.0 * b).ceil() as i32);
    let (ox, oy) = (nx as f64 / 2.0, ny as f64 / 2.0);
    let h = PLATE_CELL;
    let inside = |i: i32, j: i32| {
        let (x, y) = (i as f64 + 0.5 - ox, j as f64 + 0.5 - oy);
        (0..nx).contains(&i)
            && (0..ny).contains(&j)
            && (x / a).powi(4) + (y / b).powi(4) <= 1.0
            && spec
                .holes_x
                .iter()
                .all(|&cx| (x - cx).powi(2) + y * y > spec.hole_radius.powi(2))
    };
    let mut m = Mesh::default();
    let mut ids: BTreeMap<(i32, i32, i32), u32> = BTreeMap::new();
    let mut vid = |m: &mut Mesh, i: i32, j: i32, l: i32| -> u32 {
        *ids.entry((i, j, l)).or_insert_with(|| {
            m.add([
                (i as f64 - ox) * h,
                (j as f64 - oy) * h,
                (l as f64 - layers as f64 / 2.0) * h,
            ])
        })
    };
    for j in 0..ny {
        for i in 0..nx {
            if !inside(i, j) {
                continue;
            }
            let d = (i + j) % 2 == 0;
            // Top, counter-clockwise from +z.
            let (a, b, c, e) = (
                vid(&mut m, i, j, layers),
                vid(&mut m, i + 1, j, layers),
                vid(&mut m, i + 1, j + 1, layers),
                vid(&mut m, i, j + 1, layers),
            );
            m.quad(a, b, c, e, d);
            // Bottom, counter-clockwise from -z.
            let (a, b, c, e) = (
                vid(&mut m, i, j, 0),
                vid(&mut m, i, j + 1, 0),
                vid(&mut m, i + 1, j + 1, 0),
                vid(&mut m, i + 1, j, 0),
            );
            m.quad(a, b, c, e, d);
            // Walls along cell edges whose other side is outside; the edge a->b has the cell
            // on its left, so (a,l) (b,l) (b,l+1) (a,l+1) faces outward.
            let edges = [
                ((i, j), (i + 1, j), (i, j - 1)),
                ((i + 1, j), (i + 1, j + 1), (i + 1, j)),
                ((i + 1, j + 1), (i, j + 1), (i, j + 1)),
                ((i, j + 1), (i, j), (i - 1, j)),
            ];
            for ((ai, aj), (bi, bj), (oi, oj)) in edges {
                if inside(oi, oj) {
                    continue;
                }
                for l in 0..layers {
                    let p0 = vid(&mut m, ai, aj, l);
                    let p1 = vid(&mut m, bi, bj, l);
                    let p2 = vid(&mut m, bi, bj, l + 1);
                    let p3 = vid(&mut m, ai, aj, l + 1);
                    m.quad(p0, p1, p2, p3, (ai + aj + l) % 2 == 0);
                }
            }
        }
    }
    // μ = 0 makes the second half-step a no-op: plain Laplacian smoothing.
    taubin(&mut m, spec.laplacian, LAPLACIAN, 0.0);
    taubin(&mut m, spec.taubin, TAUBIN.0, TAUBIN.1);
    m
}

/// Step of the plain Laplacian iterations.
const LAPLACIAN: f64 = 0.5;
/// Taubin (λ, μ).
const TAUBIN: (f64, f64) = (0.5, -0.53);

const DOUBLE_TORUS: Plate = Plate {
    half: (14.0, 8.0),
    holes_x: &[-6.0, 6.0],
    hole_radius: 3.6,
    layers: 4,
    laplacian: 8,
    taubin: 60,
};

const GENUS3: Plate = Plate {
    half: (20.0, 8.0),
    holes_x: &[-12.0, 0.0, 12.0],
    hole_radius: 3.6,
    layers: 4,
    laplacian: 8,
    taubin: 60,
};

fn plate_notes(spec: &Plate) -> Vec<String> {
    vec![format!(
        "cells of {PLATE_CELL} whose centres (in cell units, grid centred on the origin) satisfy |x/{}|^4+|y/{}|^4<=1 and lie outside disks of radius {} at x={:?}, y=0; top, bottom and {}-layer side walls; then {} plain Laplacian steps ({LAPLACIAN}) and {} Taubin iterations (lambda {}, mu {}), uniform weights, all vertices; centred on the origin",
        spec.half.0,
        spec.half.1,
        spec.hole_radius,
        spec.holes_x,
        spec.layers,
        spec.laplacian,
        spec.taubin,
        TAUBIN.0,
        TAUBIN.1
    )]
}

/// Taubin λ|μ smoothing with the uniform (umbrella) Laplacian on every vertex.
fn taubin(m: &mut Mesh, iterations: usize, lambda: f64, mu: f64) {
    let mut nbrs: Vec<BTreeSet<u32>> = vec![BTreeSet::new(); m.verts.len()];
    for f in &m.faces {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            nbrs[a as usize].insert(b);
            nbrs[b as usize].insert(a);
        }
    }
    let nbrs: Vec<Vec<u32>> = nbrs.into_iter().map(|s| s.into_iter().collect()).collect();
    for _ in 0..iterations {
        for factor in [lambda, mu] {
            let old = m.verts.clone();
            for (v, p) in m.verts.iter_mut().enumerate() {
                let mut avg = [0.0; 3];
                for &w in &nbrs[v] {
                    for k in 0..3 {
                        avg[k] += old[w as usize][k];
                    }
                }
                let n = nbrs[v].len() as f64;
                for k in 0..3 {
                    p[k] += factor * (avg[k] / n - old[v][k]);
                }
            }
        }
    }
}

/// Frenet point of the spring's helix at parameter `t` and the tube offset directions.
fn helix_frame(t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
    use spring::*;
    let hz = PITCH / (2.0 * PI);
    let (c, s) = (t.cos(), t.sin());
    let len = (HELIX_RADIUS * HELIX_RADIUS + hz * hz).sqrt();
    let centre = [HELIX_RADIUS * c, HELIX_RADIUS * s, hz * t];
    let normal = [-c, -s, 0.0];
    let binormal = [hz * s / len, -hz * c / len, HELIX_RADIUS / len];
    (centre, normal, binormal)
}

/// The parameter offset `s*` minimising `|c(t + 2π + s) - c(t)|` (independent of `t`):
/// adjacent turns of the helix are closest slightly before a full turn. Newton on
/// `R² sin s + h² (2π + s) = 0`.
pub fn closest_turn_offset() -> f64 {
    use spring::*;
    let hz = PITCH / (2.0 * PI);
    let (r2, h2) = (HELIX_RADIUS * HELIX_RADIUS, hz * hz);
    let mut s: f64 = 0.0;
    for _ in 0..50 {
        s -= (r2 * s.sin() + h2 * (2.0 * PI + s)) / (r2 * s.cos() + h2);
    }
    s
}

/// Distance between the tube surfaces of adjacent turns: `min_s |c(t+2π+s) - c(t)| - 2r`.
pub fn true_turn_gap() -> f64 {
    let s = closest_turn_offset();
    dist(helix_frame(2.0 * PI + s).0, helix_frame(0.0).0) - 2.0 * spring::TUBE_RADIUS
}

/// Helix parameter step between rings: `PER_TURN` steps span `2π + s*`, so ring `i + PER_TURN`
/// sits exactly where turn-to-turn distance is smallest and its bottom vertex faces the top
/// vertex of ring `i` (both along the binormal), making vertex pairs realise the gap.
pub fn spring_ring_step() -> f64 {
    (2.0 * PI + closest_turn_offset()) / spring::PER_TURN as f64
}

fn spring_mesh() -> Mesh {
    use spring::*;
    let rings = TURNS * PER_TURN + 1;
    let step = spring_ring_step();
    let mut m = Mesh::default();
    for i in 0..rings {
        let (c, n, b) = helix_frame(step * i as f64);
        for k in 0..AROUND {
            let (cp, sp) = ring(k, AROUND);
            m.add([
                c[0] + TUBE_RADIUS * (cp * n[0] + sp * b[0]),
                c[1] + TUBE_RADIUS * (cp * n[1] + sp * b[1]),
                c[2] + TUBE_RADIUS * (cp * n[2] + sp * b[2]),
            ]);
        }
    }
    let start = m.add(helix_frame(0.0).0);
    let end = m.add(helix_frame(step * (rings - 1) as f64).0);
    let id = |i: usize, k: usize| (i * AROUND + k % AROUND) as u32;
    for i in 0..rings - 1 {
        for k in 0..AROUND {
            // Around the tube, then along the helix, is counter-clockwise from outside.
            m.quad(
                id(i, k),
                id(i, k + 1),
                id(i + 1, k + 1),
                id(i + 1, k),
                (i + k) % 2 == 0,
            );
        }
    }
    for k in 0..AROUND {
        m.tri(start, id(0, k + 1), id(0, k));
        m.tri(end, id(rings - 1, k), id(rings - 1, k + 1));
    }
    m
}

/// Minimum distance between spring vertices whose ring indices differ by at least half a
/// turn (cap centres count as the first/last ring), i.e. vertices on adjacent turns.
pub fn spring_min_turn_gap(verts: &[[f64; 3]]) -> f64 {
    use spring::*;
    let rings = TURNS * PER_TURN + 1;
    let ring_of = |v: usize| {
        if v < rings * AROUND {
            v / AROUND
        } else if v == rings * AROUND {
            0
        } else {
            rings - 1
        }
    };
    let mut best = f64::INFINITY;
    for a in 0..verts.len() {
        for b in a + 1..verts.len() {
            if ring_of(a).abs_diff(ring_of(b)) < PER_TURN / 2 {
                continue;
            }
            best = best.min(dist(verts[a], verts[b]));
        }
    }
    best
}

/// Sum of the corner angles at vertex `v`.
pub fn angle_sum(mesh: &Mesh, v: u32) -> f64 {
    let mut sum = 0.0;
    for f in &mesh.faces {
        if let Some(k) = f.iter().position(|&x| x == v) {
            let p = mesh.verts[v as usize];
            let a = mesh.verts[f[(k + 1) % 3] as usize];
            let b = mesh.verts[f[(k + 2) % 3] as usize];
            let (u, w) = (sub(a, p), sub(b, p));
            sum += norm(cross(u, w)).atan2(dot(u, w));
        }
    }
    sum
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

// ---------------------------------------------------------------------------------------------
// Broken inputs (hand-written text, one defect each)
// ---------------------------------------------------------------------------------------------

fn broken_obj(stem: &str, description: &str, body: &str) -> Vec<u8> {
    let mut s = header_line(stem, description);
    s.push_str(body);
    s.into_bytes()
}

/// A 3×3-vertex patch on `[0,2]²` (8 triangles), as OBJ text without header.
const PATCH_3X3: &str = "\
v 0 0 0
v 1 0 0
v 2 0 0
v 0 1 0
v 1 1 0
v 2 1 0
v 0 2 0
v 1 2 0
v 2 2 0
f 1 2 5
f 1 5 4
f 2 3 5
f 3 6 5
f 4 5 7
f 5 8 7
f 5 6 9
f 5 9 8
";

/// The unit cube's 8 corners and 12 outward triangles (0-based).
const CUBE_VERTS: [[u8; 3]; 8] = [
    [0, 0, 0],
    [1, 0, 0],
    [1, 1, 0],
    [0, 1, 0],
    [0, 0, 1],
    [1, 0, 1],
    [1, 1, 1],
    [0, 1, 1],
];
const CUBE_FACES: [[u8; 3]; 12] = [
    [0, 2, 1],
    [0, 3, 2],
    [4, 5, 6],
    [4, 6, 7],
    [0, 1, 5],
    [0, 5, 4],
    [3, 7, 6],
    [3, 6, 2],
    [0, 4, 7],
    [0, 7, 3],
    [1, 2, 6],
    [1, 6, 5],
];

/// Faces actually present in broken_truncated.off.
pub const OFF_FACES_PRESENT: usize = 7;
/// Complete face records present in broken_truncated.ply (a partial one follows).
pub const PLY_FACES_PRESENT: usize = 5;

fn broken_off(description: &str) -> Vec<u8> {
    let mut s = String::from("OFF\n");
    s.push_str(&header_line("broken_truncated.off", description));
    writeln!(s, "{} {} 18", CUBE_VERTS.len(), CUBE_FACES.len()).unwrap();
    for v in CUBE_VERTS {
        writeln!(s, "{} {} {}", v[0], v[1], v[2]).unwrap();
    }
    for f in &CUBE_FACES[..OFF_FACES_PRESENT] {
        writeln!(s, "3 {} {} {}", f[0], f[1], f[2]).unwrap();
    }
    s.into_bytes()
}

fn broken_ply(description: &str) -> Vec<u8> {
    let mut s = String::from("ply\nformat binary_little_endian 1.0\n");
    let header = header_line("broken_truncated.ply", description);
    writeln!(s, "comment {}", header.trim_start_matches("# ").trim_end()).unwrap();
    writeln!(s, "element vertex {}", CUBE_VERTS.len()).unwrap();
    s.push_str("property float x\nproperty float y\nproperty float z\n");
    writeln!(s, "element face {}", CUBE_FACES.len()).unwrap();
    s.push_str("property list uchar int vertex_indices\nend_header\n");
    let mut bytes = s.into_bytes();
    for v in CUBE_VERTS {
        for x in v {
            bytes.extend_from_slice(&f32::from(x).to_le_bytes());
        }
    }
    for f in &CUBE_FACES[..PLY_FACES_PRESENT] {
        bytes.push(3);
        for i in f {
            bytes.extend_from_slice(&i32::from(*i).to_le_bytes());
        }
    }
    // Half of the next record: its count byte and two of its three indices.
    let f = CUBE_FACES[PLY_FACES_PRESENT];
    bytes.push(3);
    bytes.extend_from_slice(&i32::from(f[0]).to_le_bytes());
    bytes.extend_from_slice(&i32::from(f[1]).to_le_bytes());
    bytes
}

// ---------------------------------------------------------------------------------------------
// The catalogue
// ---------------------------------------------------------------------------------------------

fn good(file: &'static str, description: &str, notes: Vec<String>, mesh: Mesh) -> Fixture {
    let mesh = mesh.quantize();
    let stem = file.trim_end_matches(".obj");
    Fixture {
        file,
        description: description.to_string(),
        bytes: obj_text(stem, description, &notes, &mesh),
        notes,
        stats: Some(mesh.stats()),
        defect: None,
    }
}

/// A broken file; its first comment line is `# icvt fixture NAME: <defect> (...)` where NAME is
/// the stem for OBJ files and the full file name for the OFF/PLY pair (whose stems coincide).
fn broken(file: &'static str, defect: &'static str) -> Fixture {
    let stem = file.trim_end_matches(".obj");
    let bytes = match file {
        "broken_nonmanifold_edge.obj" => broken_obj(
            stem,
            defect,
            "\
v 0 0 0
v 1 0 0
v 0.5 1 0
v 0.5 -1 0
v 0.5 0 1
v 1.5 1 0
v -0.5 1 0
f 1 2 3
f 2 1 4
f 1 2 5
f 2 6 3
f 1 3 7
",
        ),
        "broken_degenerate_face.obj" => broken_obj(stem, defect, &format!("{PATCH_3X3}f 3 2 1\n")),
        "broken_repeated_index.obj" => broken_obj(stem, defect, &format!("{PATCH_3X3}f 1 1 3\n")),
        "broken_nan_vertex.obj" => {
            broken_obj(stem, defect, &PATCH_3X3.replace("v 1 1 0", "v 1 nan 0"))
        }
        "broken_truncated.off" => broken_off(defect),
        "broken_truncated.ply" => broken_ply(defect),
        other => unreachable!("no generator for {other}"),
    };
    Fixture {
        file,
        description: defect.to_string(),
        bytes,
        notes: Vec::new(),
        stats: None,
        defect: Some(defect),
    }
}

fn cone_fixture() -> Fixture {
    let mesh = cone(32, 16).quantize();
    let sum = angle_sum(&mesh, (mesh.verts.len() - 1) as u32);
    good(
        "cone.obj",
        "open cone, apex (0,0,1) a single vertex, base circle radius 1 at z=0 (one boundary loop), 32 around x 16 rings",
        vec![
            "vertex j*32+k (j<16) is ((1-j/16)cos(2pi k/32), (1-j/16)sin(2pi k/32), j/16); the last vertex is the apex".into(),
            format!(
                "apex angle sum {} rad (2pi = {}; smooth cone 2pi/sqrt 2 = {})",
                quantize(sum),
                quantize(2.0 * PI),
                quantize(2.0 * PI / 2f64.sqrt())
            ),
        ],
        mesh,
    )
}

fn spring_fixture() -> Fixture {
    use spring::*;
    let mesh = spring_mesh().quantize();
    let gap = spring_min_turn_gap(&mesh.verts);
    good(
        "spring.obj",
        &format!(
            "coil spring: tube radius {TUBE_RADIUS} around a helix of radius {HELIX_RADIUS}, pitch {PITCH} (nominal gap {} = 2% of r), {TURNS} turns (less {} rad), fan-capped ends",
            quantize(NOMINAL_GAP),
            quantize(-(TURNS as f64) * closest_turn_offset()),
        ),
        vec![
            format!(
                "{AROUND} around the tube x {PER_TURN} per turn; helix c(t)=(cos t, sin t, {PITCH} t/2pi); ring i at t = i*{}, i = 0..{}, so {PER_TURN} rings span 2pi{} (the offset at which adjacent turns are closest); tube point c + r(cos a N + sin a B), a = 2pi k/{AROUND}, Frenet N, B",
                quantize(spring_ring_step()),
                TURNS * PER_TURN,
                quantize(closest_turn_offset()),
            ),
            format!(
                "true distance between adjacent turns' tubes: {}",
                quantize(true_turn_gap())
            ),
            format!(
                "ring i (0-based) holds vertices i*{AROUND}..; the last two vertices are the start and end cap centres"
            ),
            format!(
                "measured minimum distance between vertices on adjacent turns (ring indices >= {} apart): {}",
                PER_TURN / 2,
                quantize(gap)
            ),
        ],
        mesh,
    )
}

/// Every fixture, in README order, followed by the README itself.
pub fn generate() -> Vec<Fixture> {
    let mut out = vec![
        good(
            "flat_grid.obj",
            "unit square [0,1]^2 at z=0, 16x16 cells, each split along alternating (checkerboard) diagonals",
            vec!["vertex j*17+i (0-based) is (i/16, j/16, 0); cell (i,j) with i+j even uses diagonal (i,j)-(i+1,j+1), otherwise (i+1,j)-(i,j+1)".into()],
            flat_grid(16),
        ),
        good(
            "flat_grid_jittered.obj",
            "flat_grid with interior vertices jittered uniformly in a disk of radius 0.3 cell, boundary vertices slid along their side by up to 0.3 cell, corners fixed",
            vec![format!("splitmix64 seed {SEED_JITTER:#018x}; same connectivity and vertex order as flat_grid")],
            flat_grid_jittered(16),
        ),
        good(
            "l_shape.obj",
            "flat L-shaped patch [0,2]^2 minus [1,2]^2 at z=0 (reflex corner at (1,1)), cells of 1/8, alternating diagonals",
            vec!["vertices (i/8, j/8, 0) row by row (j outer), skipping i>8 && j>8; diagonals as in flat_grid".into()],
            l_shape(),
        ),
        good(
            "cylinder.obj",
            "open cylinder radius 1, axis z from 0 to 2, 32 around x 16 up, two boundary loops",
            vec!["vertex j*32+k is (cos(2pi k/32), sin(2pi k/32), 2j/16)".into()],
            cylinder(32, 16),
        ),
        cone_fixture(),
        good(
            "icosphere.obj",
            "unit icosphere: icosahedron subdivided 3 times (midpoints re-projected to the unit sphere at each level)",
            vec![
                format!("vertices 0..11 (0-based) are the icosahedron's, normalised: {ICOSAHEDRON_ORDER} with phi=(1+sqrt 5)/2"),
                "later vertices are edge midpoints in order of creation, level by level".into(),
            ],
            icosphere(3),
        ),
        good(
            "uv_sphere.obj",
            "unit UV sphere, 32 longitudes x 16 latitude bands, single-vertex poles",
            vec!["vertex 0 is the north pole (0,0,1), then 15 rings of 32 from north to south, the last vertex is the south pole".into()],
            uv_sphere(32, 16),
        ),
        good(
            "torus.obj",
            "torus around the z axis, major radius 1, minor radius 0.35, 48 x 24",
            vec!["vertex j*48+i is ((1+0.35cos v)cos u, (1+0.35cos v)sin u, 0.35 sin v), u=2pi i/48, v=2pi j/24".into()],
            torus(1.0, 0.35, 48, 24),
        ),
        good(
            "double_torus.obj",
            "closed genus-2 surface: a smoothed rounded-rectangle plate (3.5 x 2 x 0.5 before smoothing) with two round holes",
            plate_notes(&DOUBLE_TORUS),
            plate(&DOUBLE_TORUS),
        ),
        good(
            "genus3.obj",
            "closed genus-3 surface: a smoothed rounded-rectangle plate (5 x 2 x 0.5 before smoothing) with three round holes in a row",
            plate_notes(&GENUS3),
            plate(&GENUS3),
        ),
        spring_fixture(),
        good(
            "annulus.obj",
            "flat annulus at z=0, radii 0.5 to 1, 48 around x 8 bands, two boundary loops",
            vec!["vertex j*48+k is ((0.5+j/16)cos(2pi k/48), (0.5+j/16)sin(2pi k/48), 0); quads split along alternating diagonals".into()],
            annulus(48, 8),
        ),
        good(
            "sphere_holes.obj",
            "unit icosphere (3 subdivisions) with three holes: one triangle (edges about 0.15), a cap of 0.35 rad around +y and one of 0.7 rad around -z",
            vec!["the faces of icosphere.obj minus the one nearest +x and those whose centroid lies within the two caps; unreferenced vertices dropped, order kept".into()],
            sphere_with_holes(3),
        ),
        good(
            "box_jittered.obj",
            "unit cube [0,1]^3, each face a 12x12 grid with interior vertices jittered in its plane by up to 0.3 cell: 12 crease edges of exactly 90 degrees",
            vec![format!("splitmix64 seed {SEED_BOX:#018x}; faces z=0, z=1, y=0, y=1, x=0, x=1 in that order; vertices on the cube's edges shared")],
            jittered_box(12),
        ),
        good(
            "capped_cylinder.obj",
            "closed cylinder radius 1, axis z from 0 to 2: cylinder.obj with flat caps (3 inner rings of 32 and a centre fan each): two rim creases of exactly 90 degrees",
            vec!["vertices 0..543 as cylinder.obj; then the bottom cap (z=0) rings at radii 3/4, 1/2, 1/4 and its centre, then the top cap's (z=2) the same".into()],
            capped_cylinder(32, 16, 4),
        ),
        broken(
            "broken_nonmanifold_edge.obj",
            "non-manifold edge: edge 1-2 is shared by three triangles (faces 1, 2 and 3; two more faces complete the patch); otherwise valid",
        ),
        broken(
            "broken_degenerate_face.obj",
            "degenerate face: the last face `f 3 2 1` = (2,0,0) (1,0,0) (0,0,0) has three distinct but exactly collinear corners (zero area); otherwise a valid, consistently oriented patch",
        ),
        broken(
            "broken_repeated_index.obj",
            "repeated index: the last face `f 1 1 3` uses vertex 1 twice; otherwise a valid patch",
        ),
        broken(
            "broken_nan_vertex.obj",
            "NaN coordinate: vertex 5 (the patch centre, used by every face) has y = nan; otherwise a valid patch",
        ),
        broken(
            "broken_truncated.off",
            "truncated file: the header announces 8 vertices and 12 faces but the file ends after 7 complete faces (a unit cube otherwise)",
        ),
        broken(
            "broken_truncated.ply",
            "truncated file: binary_little_endian header announces 8 vertices and 12 faces but the data stops inside the 6th face record (a unit cube otherwise)",
        ),
    ];
    let readme = readme(&out);
    out.push(Fixture {
        file: README,
        description: "index of the fixtures".into(),
        bytes: readme.into_bytes(),
        notes: Vec::new(),
        stats: None,
        defect: None,
    });
    out
}

fn readme(fixtures: &[Fixture]) -> String {
    let mut s = String::new();
    s.push_str(
        "# Test fixtures\n\n\
         Generated by `cargo xtask fixtures` (xtask/src/fixtures.rs); do not edit by hand.\n\
         `cargo test -p xtask` regenerates everything and fails if any file here differs byte for\n\
         byte, or if a file is missing or extra. The generator uses its own text writers (not the\n\
         halfedge crate's), a hand-written splitmix64 for randomness, and coordinates rounded to\n\
         12 decimal places printed with Rust's shortest round-trip formatting.\n\n\
         OBJ files: first line `# icvt fixture NAME: description (generated by cargo xtask fixtures)`\n\
         (NAME is the file stem; for the OFF/PLY pair, the file name),\n\
         further `#` lines with details, then `v x y z`, then 1-based `f a b c`. Closed meshes are\n\
         oriented counter-clockwise seen from outside; flat patches counter-clockwise seen from +z.\n\
         Every good mesh is a 2-manifold (with boundary where stated) with no seams, no duplicate\n\
         vertex positions and no zero-area faces.\n\n\
         ## Good meshes\n\n\
         | file | V | E | F | χ | genus | boundary loops | description |\n\
         |---|---:|---:|---:|---:|---:|---:|---|\n",
    );
    for f in fixtures {
        if let Some(st) = f.stats {
            writeln!(
                s,
                "| `{}` | {} | {} | {} | {} | {} | {} | {} |",
                f.file, st.v, st.e, st.f, st.chi, st.genus, st.boundary_loops, f.description
            )
            .unwrap();
        }
    }
    s.push_str("\nIndices in these notes are 0-based; OBJ `f` records are 1-based.\n\n");
    for f in fixtures.iter().filter(|f| f.stats.is_some()) {
        writeln!(s, "- `{}`:", f.file).unwrap();
        for n in &f.notes {
            writeln!(s, "  - {n}").unwrap();
        }
    }
    s.push_str(
        "\n## Broken inputs\n\n\
         Each has exactly one kind of defect, stated in its first comment line (OFF: the line after\n\
         `OFF`; PLY: a `comment` line in the header), for testing readers' and validators' error\n\
         reporting. Indices in the defect texts are 1-based, as in the files.\n\n\
         | file | defect |\n|---|---|\n",
    );
    for f in fixtures {
        if let Some(d) = f.defect {
            writeln!(s, "| `{}` | {} |", f.file, d).unwrap();
        }
    }
    s
}

// ---------------------------------------------------------------------------------------------
// Writing and checking
// ---------------------------------------------------------------------------------------------

/// Writes every fixture into `dir` (created if needed); returns the names of files in `dir`
/// the generator does not produce (left alone).
pub fn write_all(dir: &Path) -> Result<Vec<String>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let fixtures = generate();
    for f in &fixtures {
        let path = dir.join(f.file);
        std::fs::write(&path, &f.bytes).with_context(|| format!("writing {}", path.display()))?;
    }
    let known: BTreeSet<&str> = fixtures.iter().map(|f| f.file).collect();
    Ok(list_dir(dir)?
        .into_iter()
        .filter(|n| !known.contains(n.as_str()))
        .collect())
}

/// Sorted file names in `dir`.
pub fn list_dir(dir: &Path) -> Result<Vec<String>> {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let entry = entry?;
        if entry.file_type()?.is_file() {
            names.push(entry.file_name().to_string_lossy().into_owned());
        }
    }
    names.sort();
    Ok(names)
}

/// Compares two directories' file sets and contents; returns one line per difference.
pub fn diff_dirs(expected: &Path, actual: &Path) -> Result<Vec<String>> {
    let a: BTreeSet<String> = list_dir(expected)?.into_iter().collect();
    let b: BTreeSet<String> = list_dir(actual)?.into_iter().collect();
    let mut problems = Vec::new();
    for n in a.difference(&b) {
        problems.push(format!(
            "{n}: generated but missing from {}",
            actual.display()
        ));
    }
    for n in b.difference(&a) {
        problems.push(format!("{n}: in {} but not generated", actual.display()));
    }
    for n in a.intersection(&b) {
        let (x, y) = (
            std::fs::read(expected.join(n))?,
            std::fs::read(actual.join(n))?,
        );
        if x != y {
            let line = x
                .split(|&c| c == b'\n')
                .zip(y.split(|&c| c == b'\n'))
                .position(|(l, r)| l != r)
                .map_or_else(|| "length".to_string(), |i| format!("line {}", i + 1));
            problems.push(format!("{n}: differs (first difference at {line})"));
        }
    }
    Ok(problems)
}

/// Regenerates into a scratch directory and compares with `dir`.
pub fn check(dir: &Path) -> Result<()> {
    let scratch = ScratchDir::new("check")?;
    write_all(scratch.path())?;
    let problems = diff_dirs(scratch.path(), dir)?;
    if !problems.is_empty() {
        bail!(
            "fixtures in {} are stale (run `cargo xtask fixtures`):\n  {}",
            dir.display(),
            problems.join("\n  ")
        );
    }
    Ok(())
}

/// A uniquely named directory under the system temp dir, removed on drop.
pub struct ScratchDir(PathBuf);

impl ScratchDir {
    /// Creates `icvt-xtask-<tag>-<pid>-<n>` in the system temp dir.
    pub fn new(tag: &str) -> Result<Self> {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let path = std::env::temp_dir().join(format!(
            "icvt-xtask-{tag}-{}-{n}-{nanos}",
            std::process::id()
        ));
        std::fs::create_dir(&path).with_context(|| format!("creating {}", path.display()))?;
        Ok(ScratchDir(path))
    }
    /// The directory.
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
