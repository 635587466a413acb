//! Opt-in repair of a [`TriangleSoup`] that lists every change it makes.

use crate::geometry::{has_repeated_index, has_zero_area};
use crate::soup::{Provenance, TriangleSoup, corner_fans, position_key, sorted_halfedges};
use std::collections::HashMap;

/// Which repairs to apply; all are on by default. Repair runs only when asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RepairOptions {
    /// Merge vertices at bit-identical positions into the first of them.
    pub weld_duplicate_positions: bool,
    /// Drop faces with an out-of-range or repeated index, or zero area.
    pub drop_degenerate_faces: bool,
    /// Drop faces with the same vertex set as an earlier face.
    pub drop_duplicate_faces: bool,
    /// Give each extra fan of a non-manifold vertex its own copy of the vertex.
    pub split_non_manifold_vertices: bool,
    /// Remove vertices no face uses (renumbering the rest, order kept).
    pub drop_unreferenced_vertices: bool,
}

impl Default for RepairOptions {
    fn default() -> Self {
        RepairOptions {
            weld_duplicate_positions: true,
            drop_degenerate_faces: true,
            drop_duplicate_faces: true,
            split_non_manifold_vertices: true,
            drop_unreferenced_vertices: true,
        }
    }
}

/// One change made by [`repair`]. Indices are those of the input unless said otherwise.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum RepairChange {
    /// `vertex` was merged into `into` (same position).
    WeldedVertex {
        /// The merged vertex.
        vertex: u32,
        /// The vertex it was merged into.
        into: u32,
    },
    /// A face was dropped.
    DroppedFace {
        /// The input face.
        face: u32,
        /// Its source line, when known.
        line: Option<u32>,
        /// Why: `"index_out_of_range"`, `"repeated_index"`, `"zero_area"` or
        /// `"duplicate_face"`.
        reason: &'static str,
    },
    /// A non-manifold vertex got a copy for one of its extra fans.
    SplitVertex {
        /// The vertex (input index, or after welding).
        vertex: u32,
        /// The new vertex's index in the output.
        copy: u32,
        /// How many faces moved to the copy.
        faces: usize,
    },
    /// An unreferenced vertex was removed.
    DroppedVertex {
        /// The input vertex.
        vertex: u32,
    },
}

impl std::fmt::Display for RepairChange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let at = |line: &Option<u32>| line.map(|l| format!(" (line {l})")).unwrap_or_default();
        match self {
            RepairChange::WeldedVertex { vertex, into } => {
                write!(
                    f,
                    "welded vertex {vertex} into vertex {into} (same position)"
                )
            }
            RepairChange::DroppedFace { face, line, reason } => {
                write!(f, "dropped face {face}{}: {reason}", at(line))
            }
            RepairChange::SplitVertex {
                vertex,
                copy,
                faces,
            } => write!(
                f,
                "split non-manifold vertex {vertex}: {faces} faces moved to new vertex {copy}"
            ),
            RepairChange::DroppedVertex { vertex } => {
                write!(f, "dropped unreferenced vertex {vertex}")
            }
        }
    }
}

/// The result of [`repair`].
#[derive(Clone, Debug, PartialEq)]
pub struct Repair {
    /// The repaired soup. Check it with [`crate::inspect`]: repair cannot fix everything
    /// (non-manifold edges, inconsistent orientation, non-finite coordinates remain).
    pub soup: TriangleSoup,
    /// Every change, in the order made.
    pub changes: Vec<RepairChange>,
    /// For each output vertex, the input vertex it comes from.
    pub vertex_origin: Vec<u32>,
    /// For each output face, the input face it comes from.
    pub face_origin: Vec<u32>,
}

/// Applies the chosen repairs to a copy of `soup` and reports each change.
pub fn repair(soup: &TriangleSoup, options: &RepairOptions) -> Repair {
    let n_v = soup.n_vertices();
    let mut w = Work {
        dim: soup.dim,
        n_v,
        coords: soup.coords.clone(),
        vertex_origin: (0..n_v as u32).collect(),
        faces: soup.faces.clone(),
        face_origin: (0..soup.faces.len() as u32).collect(),
        welded: vec![false; n_v],
        changes: Vec::new(),
    };
    if options.weld_duplicate_positions {
        w.weld(soup);
    }
    w.drop_faces(soup, options);
    if options.split_non_manifold_vertices {
        w.split_non_manifold_vertices();
    }
    if options.drop_unreferenced_vertices {
        w.drop_unreferenced_vertices();
    }
    let Work {
        dim,
        coords,
        vertex_origin,
        faces,
        face_origin,
        changes,
        ..
    } = w;
    let provenance = soup.provenance.as_ref().map(|p| Provenance {
        vertex_lines: vertex_origin
            .iter()
            .map(|&v| p.vertex_lines.get(v as usize).copied().unwrap_or(0))
            .collect(),
        face_lines: face_origin
            .iter()
            .map(|&f| p.face_lines.get(f as usize).copied().unwrap_or(0))
            .collect(),
        triangulated_polygons: p.triangulated_polygons,
        unit: p.unit,
    });
    Repair {
        soup: TriangleSoup {
            dim,
            coords,
            faces,
            provenance,
        },
        changes,
        vertex_origin,
        face_origin,
    }
}

/// The soup being repaired, with where its elements come from.
struct Work {
    dim: usize,
    /// Vertices in the input.
    n_v: usize,
    coords: Vec<f64>,
    /// For each current vertex, the input vertex it comes from.
    vertex_origin: Vec<u32>,
    faces: Vec<[u32; 3]>,
    /// For each current face, the input face it comes from.
    face_origin: Vec<u32>,
    /// Which input vertices were welded into another.
    welded: Vec<bool>,
    changes: Vec<RepairChange>,
}

impl Work {
    /// Merges each vertex into the first at its bit-identical position.
    fn weld(&mut self, soup: &TriangleSoup) {
        let n_v = self.n_v;
        let mut first: HashMap<Vec<u64>, u32> = HashMap::with_capacity(n_v);
        let mut map: Vec<u32> = (0..n_v as u32).collect();
        for (v, slot) in map.iter_mut().enumerate() {
            let key = position_key(soup.vertex(v));
            let into = *first.entry(key).or_insert(v as u32);
            if into != v as u32 {
                *slot = into;
                self.welded[v] = true;
                self.changes.push(RepairChange::WeldedVertex {
                    vertex: v as u32,
                    into,
                });
            }
        }
        for face in &mut self.faces {
            for v in face.iter_mut() {
                if (*v as usize) < n_v {
                    *v = map[*v as usize];
                }
            }
        }
    }

    /// Drops the degenerate and the duplicate faces, as the options say.
    fn drop_faces(&mut self, soup: &TriangleSoup, options: &RepairOptions) {
        let mut keep = vec![true; self.faces.len()];
        if options.drop_degenerate_faces {
            self.mark_degenerate_faces(soup, &mut keep);
        }
        if options.drop_duplicate_faces {
            self.mark_duplicate_faces(soup, &mut keep);
        }
        let mut kept_faces = Vec::with_capacity(self.faces.len());
        let mut kept_origin = Vec::with_capacity(self.faces.len());
        for (f, face) in self.faces.iter().enumerate() {
            if keep[f] {
                kept_faces.push(*face);
                kept_origin.push(self.face_origin[f]);
            }
        }
        self.faces = kept_faces;
        self.face_origin = kept_origin;
    }

    /// Clears `keep` for faces with an out-of-range or repeated index or zero area.
    fn mark_degenerate_faces(&mut self, soup: &TriangleSoup, keep: &mut [bool]) {
        let (n_v, dim) = (self.n_v, self.dim);
        for (f, face) in self.faces.iter().enumerate() {
            let reason = if face.iter().any(|&v| v as usize >= n_v) {
                Some("index_out_of_range")
            } else if has_repeated_index(face) {
                Some("repeated_index")
            } else {
                let p = face.map(|v| &self.coords[v as usize * dim..(v as usize + 1) * dim]);
                let finite = p.iter().all(|c| c.iter().all(|x| x.is_finite()));
                (finite && has_zero_area(p[0], p[1], p[2])).then_some("zero_area")
            };
            if let Some(reason) = reason {
                keep[f] = false;
                self.changes.push(RepairChange::DroppedFace {
                    face: self.face_origin[f],
                    line: soup.face_line(self.face_origin[f] as usize),
                    reason,
                });
            }
        }
    }

    /// Clears `keep` for kept faces with the same vertex set as an earlier kept face.
    fn mark_duplicate_faces(&mut self, soup: &TriangleSoup, keep: &mut [bool]) {
        let mut seen: HashMap<[u32; 3], u32> = HashMap::new();
        for (f, face) in self.faces.iter().enumerate() {
            if !keep[f] {
                continue;
            }
            let mut k = *face;
            k.sort_unstable();
            if seen.insert(k, f as u32).is_some() {
                keep[f] = false;
                self.changes.push(RepairChange::DroppedFace {
                    face: self.face_origin[f],
                    line: soup.face_line(self.face_origin[f] as usize),
                    reason: "duplicate_face",
                });
            }
        }
    }

    /// Gives each fan of a vertex but its first a copy of the vertex.
    fn split_non_manifold_vertices(&mut self) {
        let (n_v, dim) = (self.n_v, self.dim);
        let usable: Vec<bool> = self
            .faces
            .iter()
            .map(|f| f.iter().all(|&v| (v as usize) < n_v))
            .collect();
        let hes = sorted_halfedges(&self.faces, &usable);
        let fans = corner_fans(&self.faces, &usable, &hes);
        // Per vertex: fan representative -> vertex index (the first fan keeps the vertex).
        let mut fan_vertex: HashMap<(u32, u32), u32> = HashMap::new();
        let mut first_fan: Vec<u32> = vec![u32::MAX; n_v];
        let mut moved: Vec<usize> = Vec::new();
        let mut split_of: Vec<u32> = Vec::new();
        for f in 0..self.faces.len() {
            if !usable[f] {
                continue;
            }
            for c in 0..3 {
                let v = self.faces[f][c];
                let r = fans[3 * f + c];
                if first_fan[v as usize] == u32::MAX {
                    first_fan[v as usize] = r;
                }
                if first_fan[v as usize] == r {
                    continue;
                }
                let copy = *fan_vertex.entry((v, r)).or_insert_with(|| {
                    let copy = self.vertex_origin.len() as u32;
                    self.vertex_origin.push(self.vertex_origin[v as usize]);
                    let c: Vec<f64> =
                        self.coords[v as usize * dim..(v as usize + 1) * dim].to_vec();
                    self.coords.extend_from_slice(&c);
                    moved.push(0);
                    split_of.push(v);
                    copy
                });
                moved[(copy as usize) - n_v] += 1;
                self.faces[f][c] = copy;
            }
        }
        for (k, &v) in split_of.iter().enumerate() {
            self.changes.push(RepairChange::SplitVertex {
                vertex: v,
                copy: (n_v + k) as u32,
                faces: moved[k],
            });
        }
    }

    /// Removes the vertices no face uses, renumbering the rest in order; welded vertices
    /// go without a change of their own.
    fn drop_unreferenced_vertices(&mut self) {
        let (n_v, dim) = (self.n_v, self.dim);
        let total = self.vertex_origin.len();
        let mut used = vec![false; total];
        for face in &self.faces {
            for &v in face {
                if (v as usize) < total {
                    used[v as usize] = true;
                }
            }
        }
        if !used.iter().any(|u| !u) {
            return;
        }
        let mut new_index = vec![u32::MAX; total];
        let mut new_coords = Vec::with_capacity(self.coords.len());
        let mut new_origin = Vec::with_capacity(total);
        for v in 0..total {
            if used[v] {
                new_index[v] = new_origin.len() as u32;
                new_origin.push(self.vertex_origin[v]);
                new_coords.extend_from_slice(&self.coords[v * dim..(v + 1) * dim]);
            } else if v < n_v && !self.welded[v] {
                self.changes
                    .push(RepairChange::DroppedVertex { vertex: v as u32 });
            }
        }
        for face in &mut self.faces {
            for v in face.iter_mut() {
                if (*v as usize) < total {
                    *v = new_index[*v as usize];
                }
            }
        }
        self.coords = new_coords;
        self.vertex_origin = new_origin;
    }
}
