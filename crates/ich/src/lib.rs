//! `ich`: exact multi-source polyhedral geodesics by window propagation (ICH).
//!
//! Input: a [`halfedge::Mesh`] with intrinsic geometry and a set of source
//! [`halfedge::SurfacePoint`]s. Output: exact distances, nearest-source ids and the
//! kept windows that answer distance queries at any surface point.
//!
//! Not built yet: see the project's issue on `ich`. Nothing in this crate is public
//! until it is exact and tested.
