//! Indexed triangles as read from a file, before validation: [`TriangleSoup`], and
//! [`inspect`], which lists every problem at once without assuming a manifold.

use crate::error::Error;
use crate::geometry::{IntrinsicGeometry, distance, has_repeated_index, has_zero_area};
use crate::mesh::Mesh;
use std::collections::HashMap;

/// Vertices (in any dimension) and triangles exactly as given, in the input's own order.
///
/// Nothing is welded, dropped or reordered: vertex `i` is the `i`-th vertex of the file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleSoup {
    /// Coordinates per vertex (3 for ordinary meshes; `nOFF` files may have any number).
    pub dim: usize,
    /// `dim` coordinates per vertex, vertex after vertex.
    pub coords: Vec<f64>,
    /// Corner vertex indices of each triangle, counter-clockwise. Indices may be out of
    /// range or repeated here; [`inspect`] reports them.
    pub faces: Vec<[u32; 3]>,
    /// Where each element came from, when read from a file.
    pub provenance: Option<Provenance>,
}

/// Where the elements of a [`TriangleSoup`] stand in their source file.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Provenance {
    /// 1-based line (text formats) or record number (binary formats) of each vertex.
    pub vertex_lines: Vec<u32>,
    /// 1-based line or record number of the polygon each triangle came from.
    pub face_lines: Vec<u32>,
    /// Number of polygons with more than three corners that were fan-triangulated.
    pub triangulated_polygons: usize,
    /// `"line"` for text formats, `"record"` for binary ones.
    pub unit: &'static str,
}

impl TriangleSoup {
    /// A soup of 3D positions and triangles, with no provenance.
    pub fn from_positions(positions: &[[f64; 3]], faces: Vec<[u32; 3]>) -> Self {
        TriangleSoup {
            dim: 3,
            coords: positions.iter().flatten().copied().collect(),
            faces,
            provenance: None,
        }
    }
    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.coords.len().checked_div(self.dim).unwrap_or(0)
    }
    /// The coordinates of vertex `v`.
    pub fn vertex(&self, v: usize) -> &[f64] {
        &self.coords[v * self.dim..(v + 1) * self.dim]
    }
    /// The 3D position of vertex `v`: the first three coordinates, padded with zeros.
    pub fn position(&self, v: usize) -> glam::DVec3 {
        let c = self.vertex(v);
        let get = |i: usize| c.get(i).copied().unwrap_or(0.0);
        glam::DVec3::new(get(0), get(1), get(2))
    }
    /// All 3D positions (see [`TriangleSoup::position`]).
    pub fn positions(&self) -> Vec<glam::DVec3> {
        (0..self.n_vertices()).map(|v| self.position(v)).collect()
    }
    /// Builds the half-edge mesh and its intrinsic geometry.
    ///
    /// # Errors
    /// [`Error::Empty`] without faces, then the first error of [`Mesh::from_triangles`]
    /// and [`IntrinsicGeometry::from_coords`]. Use [`inspect`] to list all problems.
    pub fn to_mesh(&self) -> Result<(Mesh, IntrinsicGeometry), Error> {
        if self.faces.is_empty() {
            return Err(Error::Empty);
        }
        let mesh = Mesh::from_triangles(self.n_vertices(), &self.faces)?;
        let geometry = IntrinsicGeometry::from_coords(&mesh, &self.coords, self.dim)?;
        Ok((mesh, geometry))
    }
    /// The source line (or record) of face `f`, when known.
    pub fn face_line(&self, f: usize) -> Option<u32> {
        self.provenance.as_ref()?.face_lines.get(f).copied()
    }
    /// The source line (or record) of vertex `v`, when known.
    pub fn vertex_line(&self, v: usize) -> Option<u32> {
        self.provenance.as_ref()?.vertex_lines.get(v).copied()
    }
}

/// What kind of problem [`inspect`] found. The snake_case names from
/// [`ProblemKind::name`] are stable: scripts rely on them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum ProblemKind {
    /// The file could not be parsed (see the line).
    ParseError,
    /// The file ended before the data its header announced.
    TruncatedFile,
    /// No faces.
    EmptyMesh,
    /// A face refers to a vertex that does not exist.
    IndexOutOfRange,
    /// A face uses the same vertex twice.
    RepeatedIndex,
    /// A face with the same vertex set as an earlier one.
    DuplicateFace,
    /// An edge shared by more than two faces.
    NonManifoldEdge,
    /// A vertex whose faces form more than one fan.
    NonManifoldVertex,
    /// Two faces traversing their shared edge in the same direction.
    InconsistentOrientation,
    /// A NaN or infinite coordinate.
    NonFiniteCoordinate,
    /// A face of zero area (collinear or coincident corners).
    ZeroAreaFace,
    /// A vertex no face uses (kept; it is never reached by anything).
    UnreferencedVertex,
    /// A vertex at exactly the same position as an earlier one (a seam or crack).
    DuplicatePosition,
}

impl ProblemKind {
    /// Stable snake_case name.
    pub fn name(self) -> &'static str {
        match self {
            ProblemKind::ParseError => "parse_error",
            ProblemKind::TruncatedFile => "truncated_file",
            ProblemKind::EmptyMesh => "empty_mesh",
            ProblemKind::IndexOutOfRange => "index_out_of_range",
            ProblemKind::RepeatedIndex => "repeated_index",
            ProblemKind::DuplicateFace => "duplicate_face",
            ProblemKind::NonManifoldEdge => "non_manifold_edge",
            ProblemKind::NonManifoldVertex => "non_manifold_vertex",
            ProblemKind::InconsistentOrientation => "inconsistent_orientation",
            ProblemKind::NonFiniteCoordinate => "non_finite_coordinate",
            ProblemKind::ZeroAreaFace => "zero_area_face",
            ProblemKind::UnreferencedVertex => "unreferenced_vertex",
            ProblemKind::DuplicatePosition => "duplicate_position",
        }
    }
    /// Whether this problem prevents building a [`Mesh`] with [`IntrinsicGeometry`].
    /// Unreferenced vertices and duplicate positions are warnings: the mesh still loads.
    pub fn is_error(self) -> bool {
        !matches!(
            self,
            ProblemKind::UnreferencedVertex | ProblemKind::DuplicatePosition
        )
    }
    /// Whether [`Problem::first`] is a vertex index (otherwise a face index, or the line
    /// for parse errors).
    pub fn first_is_vertex(self) -> bool {
        matches!(
            self,
            ProblemKind::NonManifoldVertex
                | ProblemKind::NonFiniteCoordinate
                | ProblemKind::UnreferencedVertex
                | ProblemKind::DuplicatePosition
        )
    }
}

/// One kind of problem: how often it occurs and where first.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// What is wrong.
    pub kind: ProblemKind,
    /// How many elements have it.
    pub count: usize,
    /// The first offending element: a face index, a vertex index (see
    /// [`ProblemKind::first_is_vertex`]), or the line for parse errors.
    pub first: usize,
    /// The source line (or binary record) of the first offending element, when known.
    pub line: Option<u32>,
    /// A sentence naming the problem and the first place it occurs.
    pub message: String,
}

/// Topology of one component as [`inspect`] counts it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ComponentStats {
    /// Referenced vertices.
    pub vertices: usize,
    /// Undirected edges.
    pub edges: usize,
    /// Faces.
    pub faces: usize,
    /// Edges with one face.
    pub boundary_edges: usize,
    /// Connected components of the boundary-edge graph.
    pub boundary_loops: usize,
    /// V − E + F.
    pub euler_characteristic: i64,
    /// (2 − χ − b) / 2 when the component is an oriented manifold, else `None`.
    pub genus: Option<i64>,
}

/// Summary statistics of an edge length distribution.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LengthStats {
    /// Shortest edge.
    pub min: f64,
    /// Median edge length.
    pub median: f64,
    /// Mean edge length.
    pub mean: f64,
    /// Longest edge.
    pub max: f64,
}

/// What [`inspect`] found: problems and topology, computed on the face list alone (no
/// manifold assumption), so a broken file still gets its numbers.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Inspection {
    /// Every problem kind found, errors first, with counts and first occurrence.
    pub problems: Vec<Problem>,
    /// Vertices in the input (unreferenced ones included).
    pub vertices: usize,
    /// Triangles in the input.
    pub faces: usize,
    /// Vertices used by at least one face.
    pub referenced_vertices: usize,
    /// Undirected edges.
    pub edges: usize,
    /// Edges with one face.
    pub boundary_edges: usize,
    /// Boundary loops: connected components of the boundary-edge graph.
    pub boundary_loops: usize,
    /// Face components, connected through shared vertices.
    pub components: Vec<ComponentStats>,
    /// V − E + F over referenced vertices.
    pub euler_characteristic: i64,
    /// Sum of the components' genus when every component is an oriented manifold.
    pub genus: Option<i64>,
    /// Bounding box (min, max) over referenced vertices with finite coordinates, per
    /// coordinate.
    pub bbox: Option<(Vec<f64>, Vec<f64>)>,
    /// Edge length statistics over edges whose ends are finite.
    pub edge_lengths: Option<LengthStats>,
}

impl Inspection {
    /// Whether no error-level problem was found (the mesh loads as a valid manifold).
    pub fn is_valid(&self) -> bool {
        !self.problems.iter().any(|p| p.kind.is_error())
    }
    /// The problem of `kind`, if found.
    pub fn problem(&self, kind: ProblemKind) -> Option<&Problem> {
        self.problems.iter().find(|p| p.kind == kind)
    }
}

pub(crate) struct UnionFind(Vec<u32>);

impl UnionFind {
    pub(crate) fn new(n: usize) -> Self {
        UnionFind((0..n as u32).collect())
    }
    pub(crate) fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let p = self.0[x as usize];
            self.0[x as usize] = self.0[p as usize];
            x = p;
        }
        x
    }
    pub(crate) fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            // Smaller root wins: deterministic and independent of call order for the sets.
            let (lo, hi) = (ra.min(rb), ra.max(rb));
            self.0[hi as usize] = lo;
        }
    }
}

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
type Tallies = HashMap<ProblemKind, Tally>;

/// Counts one `kind` problem at `element`; `detail` describes it, asked for only when
/// `element` is the first so far.
fn tally(
    tallies: &mut Tallies,
    kind: ProblemKind,
    element: usize,
    detail: impl FnOnce() -> String,
) {
    tallies.entry(kind).or_default().hit(element, detail);
}

/// Lists every problem of `soup` (each kind with its count and first offending element)
/// and its topology, without assuming it is a manifold.
///
/// The steps: faces' indices checked (those in range are used for the topology), vertices
/// and positions, duplicate faces, the edges (manifoldness, orientation, lengths,
/// boundary), the vertices' fans, zero-area faces, then the components, the bounding box,
/// the edge lengths and the problems' messages.
pub fn inspect(soup: &TriangleSoup) -> Inspection {
    let n_v = soup.n_vertices();
    let n_f = soup.faces.len();
    let mut tallies: Tallies = HashMap::new();
    if n_f == 0 {
        tally(&mut tallies, ProblemKind::EmptyMesh, 0, || {
            "the input has no faces".into()
        });
    }
    let in_range = faces_in_range(soup, &mut tallies);
    let (referenced, finite) = used_and_finite_vertices(soup, &in_range, &mut tallies);
    duplicate_positions(soup, &mut tallies);
    duplicate_faces(soup, &in_range, &mut tallies);

    // Edges: the half-edges sorted by undirected key.
    let hes = sorted_halfedges(&soup.faces, &in_range);
    let mut vertex_uf = UnionFind::new(n_v);
    for (f, face) in soup.faces.iter().enumerate() {
        if in_range[f] {
            vertex_uf.union(face[0], face[1]);
            vertex_uf.union(face[0], face[2]);
        }
    }
    let mut edges = scan_edges(soup, &hes, &finite, &mut vertex_uf, &mut tallies);

    // Non-manifold vertices: more than one fan of corners.
    let fans = corner_fans(&soup.faces, &in_range, &hes);
    drop(hes);
    let non_manifold_vertex = non_manifold_vertices(soup, &in_range, &fans, &mut tallies);
    zero_area_faces(soup, &in_range, &finite, &mut tallies);

    let edge_problem = tallies.contains_key(&ProblemKind::NonManifoldEdge)
        || tallies.contains_key(&ProblemKind::InconsistentOrientation)
        || tallies.contains_key(&ProblemKind::DuplicateFace)
        || tallies.contains_key(&ProblemKind::RepeatedIndex);
    let (components, boundary_loops) = components(
        soup,
        &in_range,
        &referenced,
        &non_manifold_vertex,
        &mut vertex_uf,
        &mut edges,
        edge_problem,
    );
    let referenced_vertices = referenced.iter().filter(|&&r| r).count();
    let euler = referenced_vertices as i64 - edges.count as i64
        + (0..n_f).filter(|&f| in_range[f]).count() as i64;
    let genus = if components.iter().all(|c| c.genus.is_some()) && !components.is_empty() {
        Some(components.iter().filter_map(|c| c.genus).sum())
    } else {
        None
    };
    let bbox = bounding_box(soup, &referenced, &finite);
    let edge_stats = length_stats(&mut edges.lengths);
    let problems = problems(soup, tallies);

    Inspection {
        problems,
        vertices: n_v,
        faces: n_f,
        referenced_vertices,
        edges: edges.count,
        boundary_edges: edges.boundary,
        boundary_loops,
        components,
        euler_characteristic: euler,
        genus,
        bbox,
        edge_lengths: edge_stats,
    }
}

/// Per face, whether all its indices are in range (such faces are used for the topology);
/// tallies indices out of range and repeated indices.
fn faces_in_range(soup: &TriangleSoup, tallies: &mut Tallies) -> Vec<bool> {
    let n_v = soup.n_vertices();
    let mut in_range = vec![true; soup.faces.len()];
    for (f, face) in soup.faces.iter().enumerate() {
        if let Some(&v) = face.iter().find(|&&v| v as usize >= n_v) {
            in_range[f] = false;
            tally(tallies, ProblemKind::IndexOutOfRange, f, || {
                format!("refers to vertex {v}, but there are {n_v} vertices")
            });
        } else if has_repeated_index(face) {
            tally(tallies, ProblemKind::RepeatedIndex, f, || {
                format!("uses vertex indices {face:?}")
            });
        }
    }
    in_range
}

/// Per vertex, whether a face in range uses it and whether its coordinates are finite;
/// tallies unreferenced vertices and (referenced) non-finite ones.
fn used_and_finite_vertices(
    soup: &TriangleSoup,
    in_range: &[bool],
    tallies: &mut Tallies,
) -> (Vec<bool>, Vec<bool>) {
    let n_v = soup.n_vertices();
    let mut referenced = vec![false; n_v];
    for (f, face) in soup.faces.iter().enumerate() {
        if in_range[f] {
            for &v in face {
                referenced[v as usize] = true;
            }
        }
    }
    let finite: Vec<bool> = (0..n_v)
        .map(|v| soup.vertex(v).iter().all(|x| x.is_finite()))
        .collect();
    for v in 0..n_v {
        if !referenced[v] {
            tally(tallies, ProblemKind::UnreferencedVertex, v, || {
                "is used by no face (kept)".into()
            });
        } else if !finite[v] {
            tally(tallies, ProblemKind::NonFiniteCoordinate, v, || {
                format!("has coordinates {:?}", soup.vertex(v))
            });
        }
    }
    (referenced, finite)
}

/// Tallies vertices at the same position as an earlier one (bit-identical), over all
/// vertices.
fn duplicate_positions(soup: &TriangleSoup, tallies: &mut Tallies) {
    let n_v = soup.n_vertices();
    let mut seen_pos: HashMap<Vec<u64>, usize> = HashMap::with_capacity(n_v);
    for v in 0..n_v {
        let key = position_key(soup.vertex(v));
        if let Some(&u) = seen_pos.get(&key) {
            tally(tallies, ProblemKind::DuplicatePosition, v, || {
                format!("is at the same position as vertex {u}")
            });
        } else {
            seen_pos.insert(key, v);
        }
    }
}

/// Tallies faces (in range) with the same vertex set as an earlier one.
fn duplicate_faces(soup: &TriangleSoup, in_range: &[bool], tallies: &mut Tallies) {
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
            tally(tallies, ProblemKind::DuplicateFace, b as usize, || {
                format!("has the same vertices as face {a}")
            });
        }
    }
}

/// What the pass over the edges finds.
struct EdgeScan {
    /// Number of edges.
    count: usize,
    /// Number of boundary edges (one face).
    boundary: usize,
    /// Lengths of the edges whose ends are finite.
    lengths: Vec<f64>,
    /// Vertices joined along boundary edges: one set per boundary loop.
    boundary_uf: UnionFind,
    /// Per vertex, whether a boundary edge ends there.
    on_boundary: Vec<bool>,
    /// Per component (by its root in the vertex union-find): edges and boundary edges.
    comp_edges: HashMap<u32, (usize, usize)>,
}

/// The edges, from the half-edges `hes` sorted by undirected key: counted, measured and
/// their boundary followed; tallies edges a face traverses in the same direction as its
/// neighbour and edges of more than two faces.
fn scan_edges(
    soup: &TriangleSoup,
    hes: &[(u64, u32)],
    finite: &[bool],
    vertex_uf: &mut UnionFind,
    tallies: &mut Tallies,
) -> EdgeScan {
    let n_v = soup.n_vertices();
    let tail = |h: u32| soup.faces[h as usize / 3][h as usize % 3];
    let mut scan = EdgeScan {
        count: 0,
        boundary: 0,
        lengths: Vec::new(),
        boundary_uf: UnionFind::new(n_v),
        on_boundary: vec![false; n_v],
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
        scan.count += 1;
        let root = vertex_uf.find(a);
        let ce = scan.comp_edges.entry(root).or_default();
        ce.0 += 1;
        if finite[a as usize] && finite[b as usize] {
            scan.lengths
                .push(distance(soup.vertex(a as usize), soup.vertex(b as usize)));
        }
        let first_face = (group[0].1 / 3) as usize;
        match group.len() {
            1 => {
                scan.boundary += 1;
                ce.1 += 1;
                scan.boundary_uf.union(a, b);
                scan.on_boundary[a as usize] = true;
                scan.on_boundary[b as usize] = true;
            }
            2 => {
                if tail(group[0].1) == tail(group[1].1) {
                    let second = (group[1].1 / 3) as usize;
                    tally(
                        tallies,
                        ProblemKind::InconsistentOrientation,
                        second,
                        || {
                            format!(
                                "traverses edge ({a}, {b}) in the same direction as face {first_face}"
                            )
                        },
                    );
                }
            }
            k => {
                tally(tallies, ProblemKind::NonManifoldEdge, first_face, || {
                    format!("has edge ({a}, {b}), which is shared by {k} faces")
                });
            }
        }
        i = j;
    }
    scan
}

/// Per vertex, whether its corners (of faces in range) form more than one fan (`fans`:
/// the fan of every corner); tallies those vertices.
fn non_manifold_vertices(
    soup: &TriangleSoup,
    in_range: &[bool],
    fans: &[u32],
    tallies: &mut Tallies,
) -> Vec<bool> {
    let n_v = soup.n_vertices();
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
            tally(tallies, ProblemKind::NonManifoldVertex, v, || {
                "has faces that form more than one fan".into()
            });
        }
    }
    non_manifold_vertex
}

/// Tallies faces (in range, with finite corners and three distinct indices) of zero area.
fn zero_area_faces(soup: &TriangleSoup, in_range: &[bool], finite: &[bool], tallies: &mut Tallies) {
    for (f, face) in soup.faces.iter().enumerate() {
        if !in_range[f] || face.iter().any(|&v| !finite[v as usize]) {
            continue;
        }
        if has_repeated_index(face) {
            continue;
        }
        let p = face.map(|v| soup.vertex(v as usize));
        if has_zero_area(p[0], p[1], p[2]) {
            tally(tallies, ProblemKind::ZeroAreaFace, f, || {
                format!("has zero area (corners {face:?} are collinear or coincident)")
            });
        }
    }
}

/// The connected components (faces, vertices, edges, boundary loops, χ, genus) and the
/// number of boundary loops in all. A component with a non-manifold vertex has no genus;
/// with `edge_problem` (edge-level problems are not attributed per component) none has.
fn components(
    soup: &TriangleSoup,
    in_range: &[bool],
    referenced: &[bool],
    non_manifold_vertex: &[bool],
    vertex_uf: &mut UnionFind,
    edges: &mut EdgeScan,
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
    for (root, (e, be)) in std::mem::take(&mut edges.comp_edges) {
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

/// The bounding box `(min, max)` of the referenced vertices with finite coordinates.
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

/// Minimum, median, mean and maximum of the edge lengths (sorted in place); `None`
/// without any.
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

/// The tallied problems with their messages (the first element's file line when known),
/// errors first, then by kind.
fn problems(soup: &TriangleSoup, tallies: Tallies) -> Vec<Problem> {
    let mut problems: Vec<Problem> = tallies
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

/// A vertex's coordinates as bits: equal keys mean bit-identical positions.
pub(crate) fn position_key(coords: &[f64]) -> Vec<u64> {
    coords.iter().map(|x| x.to_bits()).collect()
}

/// The half-edges `(undirected key, 3f + i)` of the faces with `usable[f]`, sorted by key so
/// that the uses of one edge are adjacent (and in half-edge order).
pub(crate) fn sorted_halfedges(faces: &[[u32; 3]], usable: &[bool]) -> Vec<(u64, u32)> {
    let mut hes: Vec<(u64, u32)> = Vec::with_capacity(3 * faces.len());
    for (f, face) in faces.iter().enumerate() {
        if !usable[f] {
            continue;
        }
        for i in 0..3 {
            let (a, b) = (face[i], face[(i + 1) % 3]);
            if a == b {
                continue;
            }
            hes.push((
                ((a.min(b) as u64) << 32) | a.max(b) as u64,
                (3 * f + i) as u32,
            ));
        }
    }
    hes.sort_unstable();
    hes
}

/// For every corner `3f + i`, a representative of its fan: the corners at one vertex that
/// are connected through faces sharing a two-face edge at that vertex. A vertex whose corners have
/// more than one representative is non-manifold.
pub(crate) fn corner_fans(faces: &[[u32; 3]], usable: &[bool], hes: &[(u64, u32)]) -> Vec<u32> {
    let mut uf = UnionFind::new(3 * faces.len());
    let corner_at = |h: u32, v: u32| -> u32 {
        let f = h / 3;
        3 * f + faces[f as usize].iter().position(|&x| x == v).unwrap_or(0) as u32
    };
    let mut i = 0;
    while i < hes.len() {
        let mut j = i + 1;
        while j < hes.len() && hes[j].0 == hes[i].0 {
            j += 1;
        }
        let (a, b) = ((hes[i].0 >> 32) as u32, hes[i].0 as u32);
        // Only a manifold edge (two faces) joins fans: the ends of an edge with three or
        // more faces are non-manifold vertices too.
        if j - i == 2 {
            let (g, h) = (hes[i].1, hes[i + 1].1);
            uf.union(corner_at(g, a), corner_at(h, a));
            uf.union(corner_at(g, b), corner_at(h, b));
        }
        i = j;
    }
    (0..3 * faces.len() as u32)
        .map(|c| {
            if usable[c as usize / 3] {
                uf.find(c)
            } else {
                u32::MAX
            }
        })
        .collect()
}
