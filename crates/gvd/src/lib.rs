//! `gvd`: the exact geodesic Voronoi diagram of surface sites (bisectors on edges,
//! branch points in faces), its cells and the dual intrinsic Delaunay triangulation.
//!
//! Not built yet: see the project's issue on `gvd`.
