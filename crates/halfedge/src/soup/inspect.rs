//! [`inspect`]: every problem of a [`TriangleSoup`] and its topology, computed on the face
//! list alone, step by step (indices, vertices, duplicates, edges, fans, zero areas,
//! components, bounding box, edge lengths).

use super::{
    ComponentStats, Inspection, LengthStats, Problem, ProblemKind, TriangleSoup, UnionFind,
    corner_fans, position_key, sorted_halfedges,
};
use crate::geometry::{distance, has_repeated_index, has_zero_area};
use std::collections::HashMap;

#[derive(Default)]
struct Tally {
    count: usize,
    first: usize,
    detail: String,
}

impl Tally {
    fn hit(&mut self, element: usize, detail: impl FnOnce() -> String) {
        if self.count == 0 || element < self.first {
            self.first = element;
            self.detail = detail();
        }
        self.count += 1;
    }
}

/// The problems found so far, by kind.
#[derive(Default)]
struct Tallies(HashMap<ProblemKind, Tally>);

impl Tallies {
    fn hit(&mut self, kind: ProblemKind, element: usize, detail: impl FnOnce() -> String) {
        self.0.entry(kind).or_default().hit(element, detail);
    }

    fn found(&self, kind: ProblemKind) -> bool {
        self.0.contains_key(&kind)
    }

    /// The problems with their messages, errors first, then by kind.
    fn into_problems(self, soup: &TriangleSoup) -> Vec<Problem> {
        let mut problems: Vec<Problem> = self
            .0
            .into_iter()
            .map(|(kind, t)| {
                let line = if kind.first_is_vertex() {
                    soup.vertex_line(t.first)
                } else {
                    soup.face_line(t.first)
                };
                let what = if kind.first_is_vertex() {
                    "vertex"
                } else {
                    "face"
                };
                let at = line
                    .map(|l| {
                        let unit = soup.provenance.as_ref().map_or("line", |p| p.unit);
                        format!(" ({unit} {l})")
                    })
                    .unwrap_or_default();
                let message = if kind == ProblemKind::EmptyMesh {
                    "empty mesh: the input has no faces".to_string()
                } else {
                    format!(
                        "{}: {} element{}; first: {what} {}{at} {}",
                        kind.name().replace('_', " "),
                        t.count,
                        if t.count == 1 { "" } else { "s" },
                        t.first,
                        t.detail
                    )
                };
                Problem {
                    kind,
                    count: t.count,
                    first: t.first,
                    line,
                    message,
                }
            })
            .collect();
        problems.sort_by_key(|p| (!p.kind.is_error(), p.kind));
        problems
    }
}

/// Lists every problem of `soup` (each kind with its count and first offending element)
/// and its topology, without assuming it is a manifold.
pub fn inspect(soup: &TriangleSoup) -> Inspection {
    let n_v = soup.n_vertices();
    let n_f = soup.faces.len();
    let mut tallies = Tallies::default();
    if n_f == 0 {
        tallies.hit(ProblemKind::EmptyMesh, 0, || {
            "the input has no faces".into()
        });
    }
    // Faces usable for topology: indices in range.
    let in_range = check_indices(soup, &mut tallies);
    let referenced = referenced_vertices(soup, &in_range);
    let finite: Vec<bool> = (0..n_v)
        .map(|v| soup.vertex(v).iter().all(|x| x.is_finite()))
        .collect();
    check_vertices(soup, &referenced, &finite, &mut tallies);
    check_duplicate_positions(soup, &mut tallies);
    check_duplicate_faces(soup, &in_range, &mut tallies);

    // Edges: the half-edges sorted by undirected key.
    let hes = sorted_halfedges(&soup.faces, &in_range);
    let mut vertex_uf = UnionFind::new(n_v);
    for (f, face) in soup.faces.iter().enumerate() {
        if in_range[f] {
            vertex_uf.union(face[0], face[1]);
            vertex_uf.union(face[0], face[2]);
        }
    }
    let mut edges = edge_pass(soup, &hes, &finite, &mut vertex_uf, &mut tallies);
    let non_manifold_vertex = check_fans(soup, &in_range, &hes, &mut tallies);
    drop(hes);
    check_zero_area(soup, &in_range, &finite, &mut tallies);

    let edge_problem = tallies.found(ProblemKind::NonManifoldEdge)
        || tallies.found(ProblemKind::InconsistentOrientation)
        || tallies.found(ProblemKind::DuplicateFace)
        || tallies.found(ProblemKind::RepeatedIndex);
    let (components, boundary_loops) = component_stats(
        soup,
        &in_range,
        &referenced,
        &non_manifold_vertex,
        &mut vertex_uf,
        &mut edges,
        edge_problem,
    );
    let referenced_vertices = referenced.iter().filter(|&&r| r).count();
    let euler = referenced_vertices as i64 - edges.n_edges as i64
        + (0..n_f).filter(|&f| in_range[f]).count() as i64;
    let genus = if components.iter().all(|c| c.genus.is_some()) && !components.is_empty() {
        Some(components.iter().filter_map(|c| c.genus).sum())
    } else {
        None
    };
    let bbox = bounding_box(soup, &referenced, &finite);
    let edge_stats = length_stats(&mut edges.lengths);

    Inspection {
        problems: tallies.into_problems(soup),
        vertices: n_v,
        faces: n_f,
        referenced_vertices,
        edges: edges.n_edges,
        boundary_edges: edges.n_boundary_edges,
        boundary_loops,
        components,
        euler_characteristic: euler,
        genus,
        bbox,
        edge_lengths: edge_stats,
    }
}

/// Tallies out-of-range and repeated indices; returns which faces have every index in
/// range (the faces topology is computed on).
fn check_indices(soup: &TriangleSoup, tallies: &mut Tallies) -> Vec<bool> {
    let n_v = soup.n_vertices();
    let mut in_range = vec![true; soup.faces.len()];
    for (f, face) in soup.faces.iter().enumerate() {
        if let Some(&v) = face.iter().find(|&&v| v as usize >= n_v) {
            in_range[f] = false;
            tallies.hit(ProblemKind::IndexOutOfRange, f, || {
                format!("refers to vertex {v}, but there are {n_v} vertices")
            });
        } else if has_repeated_index(face) {
            tallies.hit(ProblemKind::RepeatedIndex, f, || {
                format!("uses vertex indices {face:?}")
            });
        }
    }
    in_range
}

/// Which vertices the faces with indices in range use.
fn referenced_vertices(soup: &TriangleSoup, in_range: &[bool]) -> Vec<bool> {
    let mut referenced = vec![false; soup.n_vertices()];
    for (f, face) in soup.faces.iter().enumerate() {
        if in_range[f] {
            for &v in face {
                referenced[v as usize] = true;
            }
        }
    }
    referenced
}

/// Tallies unreferenced vertices and referenced ones with non-finite coordinates.
fn check_vertices(
    soup: &TriangleSoup,
    referenced: &[bool],
    finite: &[bool],
    tallies: &mut Tallies,
) {
    for v in 0..soup.n_vertices() {
        if !referenced[v] {
            tallies.hit(ProblemKind::UnreferencedVertex, v, || {
                "is used by no face (kept)".into()
            });
        } else if !finite[v] {
            tallies.hit(ProblemKind::NonFiniteCoordinate, v, || {
                format!("has coordinates {:?}", soup.vertex(v))
            });
        }
    }
}

/// Tallies vertices at bit-identical positions, over all vertices.
fn check_duplicate_positions(soup: &TriangleSoup, tallies: &mut Tallies) {
    let n_v = soup.n_vertices();
    let mut seen_pos: HashMap<Vec<u64>, usize> = HashMap::with_capacity(n_v);
    for v in 0..n_v {
        let key = position_key(soup.vertex(v));
        if let Some(&u) = seen_pos.get(&key) {
            tallies.hit(ProblemKind::DuplicatePosition, v, || {
                format!("is at the same position as vertex {u}")
            });
        } else {
            seen_pos.insert(key, v);
        }
    }
}

/// Tallies faces with the same vertex set as an earlier face.
fn check_duplicate_faces(soup: &TriangleSoup, in_range: &[bool], tallies: &mut Tallies) {
    let mut keyed: Vec<([u32; 3], u32)> = (0..soup.faces.len())
        .filter(|&f| in_range[f])
        .map(|f| {
            let mut k = soup.faces[f];
            k.sort_unstable();
            (k, f as u32)
        })
        .collect();
    keyed.sort_unstable();
    for w in keyed.windows(2) {
        if w[0].0 == w[1].0 {
            let (a, b) = (w[0].1, w[1].1);
            tallies.hit(ProblemKind::DuplicateFace, b as usize, || {
                format!("has the same vertices as face {a}")
            });
        }
    }
}

/// What one pass over the undirected edges counts.
struct EdgeTally {
    n_edges: usize,
    n_boundary_edges: usize,
    /// Boundary vertices joined along boundary edges: its sets are the boundary loops.
    boundary_uf: UnionFind,
    on_boundary: Vec<bool>,
    /// Lengths of the edges whose ends are finite.
    lengths: Vec<f64>,
    /// (edges, boundary edges) per vertex-component root.
    comp_edges: HashMap<u32, (usize, usize)>,
}

/// Counts the edges (`hes` grouped by undirected key) and tallies inconsistently oriented
/// and non-manifold edges.
fn edge_pass(
    soup: &TriangleSoup,
    hes: &[(u64, u32)],
    finite: &[bool],
    vertex_uf: &mut UnionFind,
    tallies: &mut Tallies,
) -> EdgeTally {
    let n_v = soup.n_vertices();
    let tail = |h: u32| soup.faces[h as usize / 3][h as usize % 3];
    let mut e = EdgeTally {
        n_edges: 0,
        n_boundary_edges: 0,
        boundary_uf: UnionFind::new(n_v),
        on_boundary: vec![false; n_v],
        lengths: Vec::new(),
        comp_edges: HashMap::new(),
    };
    let mut i = 0;
    while i < hes.len() {
        let mut j = i + 1;
        while j < hes.len() && hes[j].0 == hes[i].0 {
            j += 1;
        }
        let group = &hes[i..j];
        let (a, b) = ((group[0].0 >> 32) as u32, group[0].0 as u32);
        e.n_edges += 1;
        let root = vertex_uf.find(a);
        let ce = e.comp_edges.entry(root).or_default();
        ce.0 += 1;
        if finite[a as usize] && finite[b as usize] {
            e.lengths
                .push(distance(soup.vertex(a as usize), soup.vertex(b as usize)));
        }
        let first_face = (group[0].1 / 3) as usize;
        match group.len() {
            1 => {
                e.n_boundary_edges += 1;
                ce.1 += 1;
                e.boundary_uf.union(a, b);
                e.on_boundary[a as usize] = true;
                e.on_boundary[b as usize] = true;
            }
            2 => {
                if tail(group[0].1) == tail(group[1].1) {
                    let second = (group[1].1 / 3) as usize;
                    tallies.hit(ProblemKind::InconsistentOrientation, second, || {
                        format!(
                            "traverses edge ({a}, {b}) in the same direction as face {first_face}"
                        )
                    });
                }
            }
            k => {
                tallies.hit(ProblemKind::NonManifoldEdge, first_face, || {
                    format!("has edge ({a}, {b}), which is shared by {k} faces")
                });
            }
        }
        i = j;
    }
    e
}

/// Tallies non-manifold vertices (more than one fan of corners); returns which vertices
/// are.
fn check_fans(
    soup: &TriangleSoup,
    in_range: &[bool],
    hes: &[(u64, u32)],
    tallies: &mut Tallies,
) -> Vec<bool> {
    let n_v = soup.n_vertices();
    let fans = corner_fans(&soup.faces, in_range, hes);
    let mut fan_root = vec![u32::MAX; n_v];
    let mut non_manifold_vertex = vec![false; n_v];
    for (f, face) in soup.faces.iter().enumerate() {
        if !in_range[f] {
            continue;
        }
        for (c, &v) in face.iter().enumerate() {
            let r = fans[3 * f + c];
            let slot = &mut fan_root[v as usize];
            if *slot == u32::MAX {
                *slot = r;
            } else if *slot != r {
                non_manifold_vertex[v as usize] = true;
            }
        }
    }
    for (v, &nm) in non_manifold_vertex.iter().enumerate() {
        if nm {
            tallies.hit(ProblemKind::NonManifoldVertex, v, || {
                "has faces that form more than one fan".into()
            });
        }
    }
    non_manifold_vertex
}

/// Tallies faces of zero area (with finite corners and distinct indices).
fn check_zero_area(soup: &TriangleSoup, in_range: &[bool], finite: &[bool], tallies: &mut Tallies) {
    for (f, face) in soup.faces.iter().enumerate() {
        if !in_range[f] || face.iter().any(|&v| !finite[v as usize]) {
            continue;
        }
        if has_repeated_index(face) {
            continue;
        }
        let p = face.map(|v| soup.vertex(v as usize));
        if has_zero_area(p[0], p[1], p[2]) {
            tallies.hit(ProblemKind::ZeroAreaFace, f, || {
                format!("has zero area (corners {face:?} are collinear or coincident)")
            });
        }
    }
}

/// The face components (through shared vertices) with their counts and genus, and the
/// number of boundary loops. A genus is known when no edge-level problem was found
/// (`edge_problem`) and the component has no non-manifold vertex.
fn component_stats(
    soup: &TriangleSoup,
    in_range: &[bool],
    referenced: &[bool],
    non_manifold_vertex: &[bool],
    vertex_uf: &mut UnionFind,
    edges: &mut EdgeTally,
    edge_problem: bool,
) -> (Vec<ComponentStats>, usize) {
    let mut comp_index: HashMap<u32, usize> = HashMap::new();
    let mut components: Vec<ComponentStats> = Vec::new();
    let mut comp_of_root = |root: u32, components: &mut Vec<ComponentStats>| -> usize {
        *comp_index.entry(root).or_insert_with(|| {
            components.push(ComponentStats::default());
            components.len() - 1
        })
    };
    for (f, face) in soup.faces.iter().enumerate() {
        if in_range[f] {
            let c = comp_of_root(vertex_uf.find(face[0]), &mut components);
            components[c].faces += 1;
        }
    }
    let mut comp_has_problem = vec![false; components.len()];
    let mut loop_roots: HashMap<u32, ()> = HashMap::new();
    for v in 0..soup.n_vertices() {
        if !referenced[v] {
            continue;
        }
        let c = comp_of_root(vertex_uf.find(v as u32), &mut components);
        components[c].vertices += 1;
        if non_manifold_vertex[v] {
            comp_has_problem[c] = true;
        }
        if edges.on_boundary[v] {
            let r = edges.boundary_uf.find(v as u32);
            if loop_roots.insert(r, ()).is_none() {
                components[c].boundary_loops += 1;
            }
        }
    }
    for (&root, &(e, be)) in &edges.comp_edges {
        let c = comp_of_root(root, &mut components);
        components[c].edges += e;
        components[c].boundary_edges += be;
    }
    for (c, comp) in components.iter_mut().enumerate() {
        comp.euler_characteristic = comp.vertices as i64 - comp.edges as i64 + comp.faces as i64;
        // Edge-level problems are not attributed per component; they void every genus.
        comp.genus = (!comp_has_problem[c] && !edge_problem)
            .then(|| (2 - comp.euler_characteristic - comp.boundary_loops as i64) / 2);
    }
    (components, loop_roots.len())
}

/// The bounding box (min, max per coordinate) of the referenced vertices with finite
/// coordinates.
fn bounding_box(
    soup: &TriangleSoup,
    referenced: &[bool],
    finite: &[bool],
) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut bbox: Option<(Vec<f64>, Vec<f64>)> = None;
    for v in (0..soup.n_vertices()).filter(|&v| referenced[v] && finite[v]) {
        let p = soup.vertex(v);
        match &mut bbox {
            None => bbox = Some((p.to_vec(), p.to_vec())),
            Some((lo, hi)) => {
                for k in 0..p.len() {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
        }
    }
    bbox
}

/// Min, median, mean and max of edge lengths (sorted in place); `None` without any.
fn length_stats(edge_lengths: &mut [f64]) -> Option<LengthStats> {
    (!edge_lengths.is_empty()).then(|| {
        edge_lengths.sort_unstable_by(f64::total_cmp);
        let n = edge_lengths.len();
        let median = if n % 2 == 1 {
            edge_lengths[n / 2]
        } else {
            0.5 * (edge_lengths[n / 2 - 1] + edge_lengths[n / 2])
        };
        LengthStats {
            min: edge_lengths[0],
            median,
            mean: edge_lengths.iter().sum::<f64>() / n as f64,
            max: edge_lengths[n - 1],
        }
    })
}
