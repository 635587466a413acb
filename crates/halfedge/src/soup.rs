//! Indexed triangles as read from a file, before validation: [`TriangleSoup`], and
//! [`inspect`], which lists every problem at once without assuming a manifold.

use crate::error::Error;
use crate::geometry::IntrinsicGeometry;
use crate::mesh::Mesh;

mod inspect;
pub use inspect::inspect;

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
    /// The soup with every coordinate divided by `unit` (exact for a power of two, as
    /// [`Inspection::working_unit`] gives).
    pub fn scaled(&self, unit: f64) -> TriangleSoup {
        TriangleSoup {
            coords: self.coords.iter().map(|x| x / unit).collect(),
            ..self.clone()
        }
    }

    /// [`TriangleSoup::to_mesh`] in units of `unit` (the coordinates divided by it, as
    /// [`TriangleSoup::scaled`]; the soup itself for 1), the unit
    /// [`Inspection::working_unit`] gives.
    ///
    /// # Errors
    /// As [`TriangleSoup::to_mesh`].
    pub fn to_mesh_in(&self, unit: f64) -> Result<(Mesh, IntrinsicGeometry), Error> {
        if unit == 1.0 {
            self.to_mesh()
        } else {
            self.scaled(unit).to_mesh()
        }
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
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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

    /// The unit to compute in: 1 for every mesh whose bounding-box diagonal is within
    /// `2^±60` (the coordinates are then used as they are), else the power of two
    /// `2^⌊log2 diagonal⌋`, by which the coordinates are divided
    /// ([`TriangleSoup::scaled`], exact) so that squared lengths neither overflow nor
    /// underflow. Lengths computed in it are multiplied by it to come back to the file's.
    pub fn working_unit(&self) -> f64 {
        /// Largest |log2 diagonal| used as it is.
        const NORMAL_SCALE: i32 = 60;
        let Some((lo, hi)) = &self.bbox else {
            return 1.0;
        };
        // Half extents: `h − l` overflows for coordinates near ±f64::MAX, halves never do.
        let extent: Vec<f64> = hi.iter().zip(lo).map(|(h, l)| 0.5 * h - 0.5 * l).collect();
        let m = extent.iter().copied().fold(0.0, f64::max);
        if !(m > 0.0 && m.is_finite()) {
            return 1.0;
        }
        let half_diagonal = m * extent.iter().map(|e| (e / m) * (e / m)).sum::<f64>().sqrt();
        if !half_diagonal.is_finite() {
            return 1.0;
        }
        // A diagonal beyond f64::MAX (coordinates near it of both signs) gets 2^1023.
        let exponent = (half_diagonal.log2().floor() as i32 + 1).min(1023);
        if exponent.abs() <= NORMAL_SCALE {
            1.0
        } else {
            2f64.powi(exponent)
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit right triangle scaled by `s`.
    fn triangle(s: f64) -> TriangleSoup {
        TriangleSoup::from_positions(
            &[[0.0, 0.0, 0.0], [s, 0.0, 0.0], [0.0, s, 0.0]],
            vec![[0, 1, 2]],
        )
    }

    #[test]
    fn working_unit_is_one_at_ordinary_scales_and_a_power_of_two_beyond_2_pow_60() {
        for s in [1e-15, 1.0, 1e15] {
            assert_eq!(crate::inspect(&triangle(s)).working_unit(), 1.0, "{s}");
        }
        // Diagonal sqrt(2)·2^70 and sqrt(2)·2^-70: the unit brings it into [1, 2).
        for e in [70, -70, 1000, -1000] {
            let soup = triangle(2f64.powi(e));
            let unit = crate::inspect(&soup).working_unit();
            assert_eq!(unit, 2f64.powi(e));
            let scaled = soup.scaled(unit);
            assert_eq!(scaled.coords, triangle(1.0).coords);
        }
        // Near f64::MAX the extent itself overflows a double; the halves do not.
        let huge = TriangleSoup::from_positions(
            &[[-1e308, 0.0, 0.0], [1e308, 0.0, 0.0], [0.0, 1e308, 0.0]],
            vec![[0, 1, 2]],
        );
        let unit = crate::inspect(&huge).working_unit();
        assert!(unit > 1e300 && unit.is_finite(), "{unit}");
    }
}
