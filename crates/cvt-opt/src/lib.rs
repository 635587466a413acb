//! `cvt-opt`: intrinsic centroidal Voronoi tessellation by Lloyd iteration and
//! L-BFGS on the CVT energy, sites moving as surface points.
//!
//! Not built yet: see the project's issue on `cvt-opt`.
