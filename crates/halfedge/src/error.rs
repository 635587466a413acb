//! The crate's error type.

/// What is wrong with a face list, a geometry or a surface point, and where.
///
/// Indices are 0-based positions in the input (the file's own order).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The mesh has no faces.
    #[error("empty mesh: no faces")]
    Empty,
    /// More elements than `u32` ids can address.
    #[error("mesh too large: {vertices} vertices, {faces} faces (ids are u32)")]
    TooLarge {
        /// Vertex count.
        vertices: usize,
        /// Face count.
        faces: usize,
    },
    /// A face refers to a vertex that does not exist.
    #[error("face {face} refers to vertex {index}, but there are only {vertices} vertices")]
    IndexOutOfRange {
        /// The face.
        face: usize,
        /// The out-of-range vertex index.
        index: usize,
        /// Number of vertices.
        vertices: usize,
    },
    /// A face uses the same vertex twice.
    #[error("face {face} is degenerate: it uses the same vertex twice")]
    RepeatedIndex {
        /// The face.
        face: usize,
    },
    /// An edge is shared by more than two faces.
    #[error(
        "non-manifold edge ({}, {}): shared by {faces} faces, first face {first_face}",
        edge.0, edge.1
    )]
    NonManifoldEdge {
        /// The edge's vertices (smaller first).
        edge: (usize, usize),
        /// How many faces use it.
        faces: usize,
        /// The first face using it.
        first_face: usize,
    },
    /// Two faces traverse their shared edge in the same direction.
    #[error(
        "faces {faces} and {other_face} traverse edge ({}, {}) in the same direction: \
         inconsistent orientation or duplicate face",
        edge.0, edge.1
    )]
    InconsistentOrientation {
        /// The first face.
        faces: usize,
        /// The second face.
        other_face: usize,
        /// The shared edge's vertices (smaller first).
        edge: (usize, usize),
    },
    /// The faces around a vertex form more than one fan (e.g. two cones touching at a tip).
    #[error("non-manifold vertex {vertex}: its faces form more than one fan")]
    NonManifoldVertex {
        /// The vertex.
        vertex: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFiniteCoordinate {
        /// The vertex.
        vertex: usize,
    },
    /// The position array does not fit the mesh.
    #[error("expected {expected} values, got {got}")]
    WrongLength {
        /// Expected array length.
        expected: usize,
        /// Given array length.
        got: usize,
    },
    /// An edge length is not finite and positive.
    #[error("edge {edge} has invalid length {length}")]
    InvalidEdgeLength {
        /// The edge.
        edge: usize,
        /// The length given.
        length: f64,
    },
    /// A face has zero area (its edge lengths fail the strict triangle inequality).
    #[error("face {face} is degenerate: zero area (collinear or coincident corners)")]
    DegenerateFace {
        /// The face.
        face: usize,
    },
    /// A surface point is not in the mesh or its barycentric coordinates are invalid.
    #[error("invalid surface point on face {face}: {problem}")]
    InvalidSurfacePoint {
        /// The face named by the point.
        face: usize,
        /// What is wrong.
        problem: PointProblem,
    },
}

/// What is wrong with a surface point (see [`Error::InvalidSurfacePoint`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PointProblem {
    /// The face does not exist.
    #[error("the mesh has {faces} faces")]
    NoSuchFace {
        /// How many faces the mesh has.
        faces: usize,
    },
    /// A barycentric coordinate is NaN or infinite.
    #[error("non-finite barycentric coordinates {bary:?}")]
    NonFinite {
        /// The coordinates given.
        bary: [f64; 3],
    },
    /// A barycentric coordinate is negative beyond rounding (-1e-12).
    #[error("negative barycentric coordinate in {bary:?}")]
    Negative {
        /// The coordinates given.
        bary: [f64; 3],
    },
    /// The coordinates do not sum to 1 (within 1e-9).
    #[error("barycentric coordinates {bary:?} sum to {sum}, not 1")]
    BadSum {
        /// The coordinates given.
        bary: [f64; 3],
        /// Their sum.
        sum: f64,
    },
}
