//! The dual of the diagram: one triangle per Voronoi vertex, checked for being a manifold.

use crate::{Diagram, UNREACHED};
use std::collections::{BTreeMap, BTreeSet};

/// What is wrong with a dual triangulation, naming the sites at fault.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DualProblem {
    /// A dual edge used by more than two triangles, or twice in the same direction
    /// (two cells meeting along more than one bisector, or inconsistently).
    NonManifoldEdge {
        /// The two sites.
        sites: [u32; 2],
        /// How many triangles use it.
        triangles: usize,
    },
    /// The triangles around a site do not form one fan.
    NonManifoldVertex {
        /// The site.
        site: u32,
    },
    /// A site with a non-empty cell that no dual triangle uses.
    SiteNotInDual {
        /// The site.
        site: u32,
    },
    /// A cell that is not a topological disk.
    NonDiskCell {
        /// The site.
        site: u32,
    },
    /// A Voronoi vertex whose cells repeat (a cell touching itself around it).
    DegenerateVertex {
        /// The sites around it.
        sites: Vec<u32>,
    },
}

/// The dual triangulation of a diagram.
#[derive(Clone, Debug, PartialEq)]
pub struct Dual {
    /// Triangles over site indices, counter-clockwise as the input surface.
    pub triangles: Vec<[u32; 3]>,
    /// Sites used by at least one triangle.
    pub vertices: usize,
    /// Undirected edges.
    pub edges: usize,
    /// Every edge has one or two triangles (opposite directions) and every vertex one fan.
    pub manifold: bool,
    /// No edge with a single triangle.
    pub closed: bool,
    /// Connected components.
    pub components: usize,
    /// V − E + F.
    pub euler_characteristic: i64,
    /// Total genus `(2·components − χ) / 2`, when the dual is a closed manifold.
    pub genus: Option<i64>,
    /// Everything wrong, by site.
    pub problems: Vec<DualProblem>,
}

impl Dual {
    /// Whether the dual is a valid closed manifold of every cell being a disk.
    pub fn is_valid(&self) -> bool {
        self.problems.is_empty() && self.manifold
    }
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

impl Diagram {
    /// The dual: each Voronoi vertex with sites `s0, s1, .., sk` (counter-clockwise)
    /// gives the triangles of a fan from its smallest site — one triangle for the usual
    /// degree 3, a consistent split for co-circular sites. Along a mesh boundary no
    /// triangle is added: cells that meet the boundary give dual boundary edges between
    /// cells adjacent along it.
    pub fn dual(&self) -> Dual {
        let n = self.sites.len();
        let mut triangles = Vec::new();
        let mut problems = Vec::new();
        for b in &self.branch_points {
            let s = &b.sites;
            if s.len() < 3 || s.contains(&UNREACHED) {
                continue;
            }
            let mut uniq = s.clone();
            uniq.sort_unstable();
            uniq.dedup();
            if uniq.len() != s.len() {
                problems.push(DualProblem::DegenerateVertex { sites: s.clone() });
                continue;
            }
            let start = (0..s.len()).min_by_key(|&i| s[i]).unwrap_or(0);
            let r: Vec<u32> = (0..s.len()).map(|i| s[(start + i) % s.len()]).collect();
            for i in 1..r.len() - 1 {
                triangles.push([r[0], r[i], r[i + 1]]);
            }
        }
        // Edges and their directed uses.
        let mut uses: BTreeMap<(u32, u32), (usize, usize)> = BTreeMap::new();
        for t in &triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let e = uses.entry((a.min(b), a.max(b))).or_insert((0, 0));
                if a < b {
                    e.0 += 1;
                } else {
                    e.1 += 1;
                }
            }
        }
        let mut manifold = true;
        let mut closed = true;
        for (&(a, b), &(f, r)) in &uses {
            if f + r > 2 || f > 1 || r > 1 {
                manifold = false;
                problems.push(DualProblem::NonManifoldEdge {
                    sites: [a, b],
                    triangles: f + r,
                });
            } else if f + r == 1 {
                closed = false;
            }
        }
        // Vertex fans: the link of each site must be connected.
        let mut link: BTreeMap<u32, Vec<(u32, u32)>> = BTreeMap::new();
        for t in &triangles {
            for k in 0..3 {
                link.entry(t[k])
                    .or_default()
                    .push((t[(k + 1) % 3], t[(k + 2) % 3]));
            }
        }
        let mut used = vec![false; n];
        for (&v, edges) in &link {
            used[v as usize] = true;
            let mut verts: BTreeSet<u32> = BTreeSet::new();
            for &(a, b) in edges {
                verts.insert(a);
                verts.insert(b);
            }
            let idx: BTreeMap<u32, u32> = verts
                .iter()
                .enumerate()
                .map(|(i, &x)| (x, i as u32))
                .collect();
            let mut parent: Vec<u32> = (0..verts.len() as u32).collect();
            for &(a, b) in edges {
                let (ra, rb) = (find(&mut parent, idx[&a]), find(&mut parent, idx[&b]));
                parent[ra as usize] = rb;
            }
            let roots: BTreeSet<u32> = (0..verts.len() as u32)
                .map(|i| find(&mut parent, i))
                .collect();
            if roots.len() != 1 {
                manifold = false;
                problems.push(DualProblem::NonManifoldVertex { site: v });
            }
        }
        for (i, c) in self.cells.iter().enumerate() {
            if c.pieces.is_empty() {
                continue;
            }
            if !used[i] {
                problems.push(DualProblem::SiteNotInDual { site: i as u32 });
            }
            if !c.is_disk {
                problems.push(DualProblem::NonDiskCell { site: i as u32 });
            }
        }
        // Components.
        let mut parent: Vec<u32> = (0..n as u32).collect();
        for t in &triangles {
            for k in 1..3 {
                let (ra, rb) = (find(&mut parent, t[0]), find(&mut parent, t[k]));
                parent[ra as usize] = rb;
            }
        }
        let components: BTreeSet<u32> = (0..n as u32)
            .filter(|&i| used[i as usize])
            .map(|i| find(&mut parent, i))
            .collect();
        let vertices = used.iter().filter(|&&u| u).count();
        let chi = vertices as i64 - uses.len() as i64 + triangles.len() as i64;
        let genus = (manifold && closed && !triangles.is_empty())
            .then(|| (2 * components.len() as i64 - chi) / 2);
        Dual {
            triangles,
            vertices,
            edges: uses.len(),
            manifold,
            closed,
            components: components.len(),
            euler_characteristic: chi,
            genus,
            problems,
        }
    }
}
