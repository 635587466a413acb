//! Typed `u32` element ids.
//!
//! Ids are positions: a [`VertexId`] is the 0-based position of the vertex in the input
//! (the file's own order), a [`FaceId`] the position of the triangle, and the half-edges of
//! face `f` are `3f`, `3f+1`, `3f+2` (corner `i` to corner `i+1`).

macro_rules! id_type {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
        pub struct $name(pub u32);

        impl $name {
            /// The id as a `usize` index into per-element arrays.
            #[inline]
            pub fn idx(self) -> usize {
                self.0 as usize
            }
        }

        impl From<$name> for usize {
            #[inline]
            fn from(id: $name) -> usize {
                id.0 as usize
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{}", self.0)
            }
        }
    };
}

id_type!(
    /// A vertex: its 0-based position in the input vertex list.
    VertexId
);
id_type!(
    /// A triangle: its 0-based position in the input face list.
    FaceId
);
id_type!(
    /// A half-edge: `3 * face + corner`, running from that corner to the next one.
    HalfedgeId
);
id_type!(
    /// An undirected edge, numbered in order of first appearance over the half-edges.
    EdgeId
);

impl HalfedgeId {
    /// The face this half-edge belongs to.
    #[inline]
    pub fn face(self) -> FaceId {
        FaceId(self.0 / 3)
    }
    /// Which corner of its face (0, 1 or 2) this half-edge starts at.
    #[inline]
    pub fn corner(self) -> usize {
        (self.0 % 3) as usize
    }
    /// The next half-edge in the same face (counter-clockwise).
    #[inline]
    pub fn next(self) -> HalfedgeId {
        let c = self.0 % 3;
        HalfedgeId(self.0 - c + (c + 1) % 3)
    }
    /// The previous half-edge in the same face.
    #[inline]
    pub fn prev(self) -> HalfedgeId {
        let c = self.0 % 3;
        HalfedgeId(self.0 - c + (c + 2) % 3)
    }
}

impl FaceId {
    /// The half-edge of this face starting at corner `i` (0, 1 or 2).
    #[inline]
    pub fn halfedge(self, i: usize) -> HalfedgeId {
        debug_assert!(i < 3);
        HalfedgeId(self.0 * 3 + i as u32)
    }
}

/// Sentinel stored in the `u32` arrays for "none" (a boundary half-edge's missing twin,
/// an isolated vertex's missing half-edge).
pub(crate) const NONE: u32 = u32::MAX;
