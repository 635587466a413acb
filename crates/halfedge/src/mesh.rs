//! Half-edge connectivity of an oriented manifold triangle mesh (with or without boundary).

use crate::error::Error;
use crate::ids::{EdgeId, FaceId, HalfedgeId, NONE, VertexId};

/// Connectivity of an oriented 2-manifold triangle mesh, possibly with boundary and several
/// components, stored as structure-of-arrays of `u32`.
///
/// Half-edges are implicit in the face list: half-edge `3f + i` runs from corner `i` of face
/// `f` to corner `i + 1`, so `next`, `prev` and `face` are arithmetic. Boundary half-edges
/// are not stored: a half-edge on the boundary simply has no twin. Isolated (unreferenced)
/// vertices are kept, with no half-edge.
///
/// **Invariant:** every edge has one or two half-edges, two half-edges of an edge run in
/// opposite directions, and the faces around every vertex form a single fan (a disk, or a
/// half-disk at the boundary). [`Mesh::from_triangles`] rejects anything else.
///
/// Memory: 36 bytes per face for corners, twins and half-edge→edge, plus 4 bytes per edge
/// and per vertex (about 44 bytes per face on a closed mesh).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mesh {
    corners: Vec<[u32; 3]>,
    twin: Vec<u32>,
    he_edge: Vec<u32>,
    edge_he: Vec<u32>,
    /// First outgoing half-edge of each vertex in counter-clockwise order: for a boundary
    /// vertex, the outgoing half-edge that lies on the boundary.
    vertex_he: Vec<u32>,
}

impl Mesh {
    /// Builds the connectivity of `faces` over `n_vertices` vertices.
    ///
    /// Each face lists its corners counter-clockwise; neighbours must agree on orientation.
    ///
    /// # Errors
    /// The first problem found, in face order: an index out of range, a face with a
    /// repeated index, an edge shared by more than two faces, two faces that traverse a
    /// shared edge in the same direction (inconsistent orientation or a duplicate face), a
    /// vertex whose faces form more than one fan, or more elements than `u32` ids can
    /// address. [`crate::inspect`] lists all problems of a face list at once.
    pub fn from_triangles(n_vertices: usize, faces: &[[u32; 3]]) -> Result<Mesh, Error> {
        if faces.len() > (u32::MAX / 3 - 1) as usize || n_vertices >= NONE as usize {
            return Err(Error::TooLarge {
                vertices: n_vertices,
                faces: faces.len(),
            });
        }
        for (f, face) in faces.iter().enumerate() {
            for &v in face {
                if v as usize >= n_vertices {
                    return Err(Error::IndexOutOfRange {
                        face: f,
                        index: v as usize,
                        vertices: n_vertices,
                    });
                }
            }
            if crate::geometry::has_repeated_index(face) {
                return Err(Error::RepeatedIndex { face: f });
            }
        }
        let n_he = faces.len() * 3;
        let tail = |h: usize| faces[h / 3][h % 3];
        let tip = |h: usize| faces[h / 3][(h % 3 + 1) % 3];

        // Outgoing half-edges grouped by tail vertex (counting sort, linear time).
        let mut start = vec![0u32; n_vertices + 1];
        for face in faces {
            for &v in face {
                start[v as usize + 1] += 1;
            }
        }
        for v in 0..n_vertices {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut outgoing = vec![0u32; n_he];
        for h in 0..n_he {
            let v = tail(h) as usize;
            outgoing[fill[v] as usize] = h as u32;
            fill[v] += 1;
        }
        drop(fill);
        let out_of = |v: u32| &outgoing[start[v as usize] as usize..start[v as usize + 1] as usize];

        let mut twin = vec![NONE; n_he];
        for (h, twin_h) in twin.iter_mut().enumerate() {
            let (a, b) = (tail(h), tip(h));
            // Another half-edge a->b: two faces traverse the edge the same way.
            for &g in out_of(a) {
                if g as usize != h && tip(g as usize) == b {
                    let uses = edge_uses(out_of(a), out_of(b), a, b, &tip);
                    if uses > 2 {
                        return Err(non_manifold_edge(h, a, b, uses));
                    }
                    return Err(Error::InconsistentOrientation {
                        faces: (h / 3).min(g as usize / 3),
                        other_face: (h / 3).max(g as usize / 3),
                        edge: (a.min(b) as usize, a.max(b) as usize),
                    });
                }
            }
            let mut found = NONE;
            for &g in out_of(b) {
                if tip(g as usize) == a {
                    if found != NONE {
                        let uses = edge_uses(out_of(a), out_of(b), a, b, &tip);
                        return Err(non_manifold_edge(h, a, b, uses));
                    }
                    found = g;
                }
            }
            *twin_h = found;
        }

        let mut he_edge = vec![NONE; n_he];
        let mut edge_he = Vec::with_capacity(n_he / 2 + n_he / 8);
        for h in 0..n_he {
            let t = twin[h];
            if t == NONE || (h as u32) < t {
                let e = edge_he.len() as u32;
                edge_he.push(h as u32);
                he_edge[h] = e;
                if t != NONE {
                    he_edge[t as usize] = e;
                }
            }
        }

        // First outgoing half-edge: the boundary one if any. Then check one fan per vertex.
        let mut vertex_he = vec![NONE; n_vertices];
        for v in 0..n_vertices as u32 {
            let outs = out_of(v);
            let Some(&first) = outs.first() else { continue };
            let mut chosen = first;
            let mut boundary_count = 0;
            for &h in outs {
                if twin[h as usize] == NONE {
                    boundary_count += 1;
                    chosen = h;
                }
            }
            if boundary_count > 1 {
                return Err(Error::NonManifoldVertex { vertex: v as usize });
            }
            vertex_he[v as usize] = chosen;
            // Rotate counter-clockwise: next outgoing = twin(prev(h)).
            let mut count = 1usize;
            let mut h = chosen;
            loop {
                let t = twin[HalfedgeId(h).prev().0 as usize];
                if t == NONE || t == chosen {
                    break;
                }
                h = t;
                count += 1;
                if count > outs.len() {
                    break;
                }
            }
            if count != outs.len() {
                return Err(Error::NonManifoldVertex { vertex: v as usize });
            }
        }

        Ok(Mesh {
            corners: faces.to_vec(),
            twin,
            he_edge,
            edge_he,
            vertex_he,
        })
    }

    /// Number of vertices, isolated ones included.
    #[inline]
    pub fn n_vertices(&self) -> usize {
        self.vertex_he.len()
    }
    /// Number of triangles.
    #[inline]
    pub fn n_faces(&self) -> usize {
        self.corners.len()
    }
    /// Number of undirected edges.
    #[inline]
    pub fn n_edges(&self) -> usize {
        self.edge_he.len()
    }
    /// Number of (interior-face) half-edges: `3 * n_faces`.
    #[inline]
    pub fn n_halfedges(&self) -> usize {
        self.twin.len()
    }
    /// All vertex ids.
    pub fn vertices(&self) -> impl ExactSizeIterator<Item = VertexId> + use<> {
        (0..self.n_vertices() as u32).map(VertexId)
    }
    /// All face ids.
    pub fn faces(&self) -> impl ExactSizeIterator<Item = FaceId> + use<> {
        (0..self.n_faces() as u32).map(FaceId)
    }
    /// All edge ids.
    pub fn edges(&self) -> impl ExactSizeIterator<Item = EdgeId> + use<> {
        (0..self.n_edges() as u32).map(EdgeId)
    }
    /// All half-edge ids.
    pub fn halfedges(&self) -> impl ExactSizeIterator<Item = HalfedgeId> + use<> {
        (0..self.n_halfedges() as u32).map(HalfedgeId)
    }
    /// The face list this mesh was built from (corner vertex indices, counter-clockwise).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.corners
    }

    /// The three corners of `f`, counter-clockwise.
    #[inline]
    pub fn face_vertices(&self, f: FaceId) -> [VertexId; 3] {
        let [a, b, c] = self.corners[f.idx()];
        [VertexId(a), VertexId(b), VertexId(c)]
    }
    /// The vertex a half-edge starts at.
    #[inline]
    pub fn tail(&self, h: HalfedgeId) -> VertexId {
        VertexId(self.corners[h.idx() / 3][h.corner()])
    }
    /// The vertex a half-edge points to.
    #[inline]
    pub fn tip(&self, h: HalfedgeId) -> VertexId {
        VertexId(self.corners[h.idx() / 3][(h.corner() + 1) % 3])
    }
    /// The vertex of `face(h)` opposite to `h`.
    #[inline]
    pub fn opposite_vertex(&self, h: HalfedgeId) -> VertexId {
        VertexId(self.corners[h.idx() / 3][(h.corner() + 2) % 3])
    }
    /// The half-edge of the neighbouring face running the other way, `None` on the boundary.
    #[inline]
    pub fn twin(&self, h: HalfedgeId) -> Option<HalfedgeId> {
        let t = self.twin[h.idx()];
        (t != NONE).then_some(HalfedgeId(t))
    }
    /// The undirected edge of a half-edge.
    #[inline]
    pub fn edge(&self, h: HalfedgeId) -> EdgeId {
        EdgeId(self.he_edge[h.idx()])
    }
    /// A half-edge of `e`: the first one in half-edge order (so the only one on the boundary).
    #[inline]
    pub fn edge_halfedge(&self, e: EdgeId) -> HalfedgeId {
        HalfedgeId(self.edge_he[e.idx()])
    }
    /// The two end vertices of `e` (tail and tip of [`Mesh::edge_halfedge`]).
    #[inline]
    pub fn edge_vertices(&self, e: EdgeId) -> [VertexId; 2] {
        let h = self.edge_halfedge(e);
        [self.tail(h), self.tip(h)]
    }
    /// Whether `e` has a single face.
    #[inline]
    pub fn is_boundary_edge(&self, e: EdgeId) -> bool {
        self.twin[self.edge_he[e.idx()] as usize] == NONE
    }
    /// The first outgoing half-edge of `v` in counter-clockwise order (the boundary one for
    /// a boundary vertex), `None` for an isolated vertex.
    #[inline]
    pub fn vertex_halfedge(&self, v: VertexId) -> Option<HalfedgeId> {
        let h = self.vertex_he[v.idx()];
        (h != NONE).then_some(HalfedgeId(h))
    }
    /// Whether `v` lies on the boundary (isolated vertices are not boundary vertices).
    #[inline]
    pub fn is_boundary_vertex(&self, v: VertexId) -> bool {
        let h = self.vertex_he[v.idx()];
        h != NONE && self.twin[h as usize] == NONE
    }
    /// Whether `v` belongs to no face.
    #[inline]
    pub fn is_isolated(&self, v: VertexId) -> bool {
        self.vertex_he[v.idx()] == NONE
    }

    /// Outgoing half-edges of `v` in counter-clockwise order. At a boundary vertex the first
    /// one lies on the boundary and the fan is walked to the other boundary edge.
    pub fn outgoing(&self, v: VertexId) -> Outgoing<'_> {
        let h = self.vertex_he[v.idx()];
        Outgoing {
            mesh: self,
            first: h,
            next: h,
        }
    }
    /// Faces around `v`, counter-clockwise (the faces of [`Mesh::outgoing`]).
    pub fn vertex_faces(&self, v: VertexId) -> impl Iterator<Item = FaceId> + '_ {
        self.outgoing(v).map(HalfedgeId::face)
    }
    /// Neighbouring vertices of `v`, counter-clockwise. At a boundary vertex this includes
    /// the far end of the last boundary edge, which no outgoing half-edge reaches.
    pub fn vertex_neighbors(&self, v: VertexId) -> impl Iterator<Item = VertexId> + '_ {
        let last = self
            .vertex_halfedge(v)
            .filter(|&h| self.twin(h).is_none())
            .and_then(|_| self.outgoing(v).last())
            .map(|h| self.opposite_vertex(h));
        self.outgoing(v).map(|h| self.tip(h)).chain(last)
    }
    /// Number of edges at `v`.
    pub fn valence(&self, v: VertexId) -> usize {
        self.vertex_neighbors(v).count()
    }

    /// The boundary loops, each as its half-edges in order (surface on the left), starting
    /// from the boundary half-edge with the smallest id; loops sorted by that id.
    pub fn boundary_loops(&self) -> Vec<Vec<HalfedgeId>> {
        let mut seen = vec![false; self.n_halfedges()];
        let mut loops = Vec::new();
        for h0 in 0..self.n_halfedges() {
            if self.twin[h0] != NONE || seen[h0] {
                continue;
            }
            let mut lp = Vec::new();
            let mut h = h0 as u32;
            while !seen[h as usize] {
                seen[h as usize] = true;
                lp.push(HalfedgeId(h));
                h = self.vertex_he[self.tip(HalfedgeId(h)).idx()];
            }
            loops.push(lp);
        }
        loops
    }

    /// Connected components (faces connected through shared edges; on a manifold mesh this
    /// equals connection through shared vertices).
    pub fn components(&self) -> Components {
        let mut face_component = vec![NONE; self.n_faces()];
        let mut count = 0u32;
        let mut stack = Vec::new();
        for f0 in 0..self.n_faces() {
            if face_component[f0] != NONE {
                continue;
            }
            face_component[f0] = count;
            stack.push(f0 as u32);
            while let Some(f) = stack.pop() {
                for i in 0..3 {
                    let t = self.twin[f as usize * 3 + i];
                    if t != NONE && face_component[t as usize / 3] == NONE {
                        face_component[t as usize / 3] = count;
                        stack.push(t / 3);
                    }
                }
            }
            count += 1;
        }
        Components {
            face_component,
            count: count as usize,
        }
    }

    /// Per-component Euler characteristic, boundary loops and genus.
    pub fn topology(&self) -> Vec<ComponentTopology> {
        let comps = self.components();
        let mut out = vec![ComponentTopology::default(); comps.count];
        for (f, &c) in comps.face_component.iter().enumerate() {
            out[c as usize].faces += 1;
            for i in 0..3 {
                let h = f * 3 + i;
                let t = self.twin[h];
                if t == NONE || (h as u32) < t {
                    out[c as usize].edges += 1;
                }
            }
        }
        for v in self.vertices() {
            if let Some(h) = self.vertex_halfedge(v) {
                out[comps.face_component[h.idx() / 3] as usize].vertices += 1;
            }
        }
        for lp in self.boundary_loops() {
            out[comps.face_component[lp[0].idx() / 3] as usize].boundary_loops += 1;
        }
        out
    }

    /// Memory held by the connectivity arrays, in bytes.
    pub fn connectivity_bytes(&self) -> usize {
        self.corners.capacity() * 12
            + (self.twin.capacity() + self.he_edge.capacity() + self.edge_he.capacity()) * 4
            + self.vertex_he.capacity() * 4
    }
}

fn edge_uses(out_a: &[u32], out_b: &[u32], a: u32, b: u32, tip: &impl Fn(usize) -> u32) -> usize {
    out_a.iter().filter(|&&g| tip(g as usize) == b).count()
        + out_b.iter().filter(|&&g| tip(g as usize) == a).count()
}

fn non_manifold_edge(h: usize, a: u32, b: u32, faces: usize) -> Error {
    Error::NonManifoldEdge {
        edge: (a.min(b) as usize, a.max(b) as usize),
        faces,
        first_face: h / 3,
    }
}

/// Iterator over the outgoing half-edges of a vertex; see [`Mesh::outgoing`].
#[derive(Clone, Debug)]
pub struct Outgoing<'a> {
    mesh: &'a Mesh,
    first: u32,
    next: u32,
}

impl Iterator for Outgoing<'_> {
    type Item = HalfedgeId;
    fn next(&mut self) -> Option<HalfedgeId> {
        if self.next == NONE {
            return None;
        }
        let h = HalfedgeId(self.next);
        let t = self.mesh.twin[h.prev().idx()];
        self.next = if t == self.first { NONE } else { t };
        Some(h)
    }
}

/// Face components of a mesh; see [`Mesh::components`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Components {
    /// Component index of each face, numbered in order of each component's first face.
    pub face_component: Vec<u32>,
    /// Number of components.
    pub count: usize,
}

/// Topological summary of one connected component; see [`Mesh::topology`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ComponentTopology {
    /// Vertices of the component.
    pub vertices: usize,
    /// Undirected edges of the component.
    pub edges: usize,
    /// Faces of the component.
    pub faces: usize,
    /// Boundary loops of the component.
    pub boundary_loops: usize,
}

impl ComponentTopology {
    /// Euler characteristic V − E + F.
    pub fn euler_characteristic(&self) -> i64 {
        self.vertices as i64 - self.edges as i64 + self.faces as i64
    }
    /// Genus g from χ = 2 − 2g − b (orientable surface).
    pub fn genus(&self) -> i64 {
        (2 - self.euler_characteristic() - self.boundary_loops as i64) / 2
    }
}
