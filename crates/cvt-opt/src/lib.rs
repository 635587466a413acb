//! `cvt-opt`: intrinsic centroidal Voronoi tessellation by Lloyd iteration and
//! L-BFGS on the CVT energy, sites moving as surface points.
//!
//! Built so far: [`quality`], the triangle-mesh quality metrics used to evaluate remeshing
//! results (the paper's Section 5.2). The optimisation itself is not built yet: see the
//! project's issue on `cvt-opt`.

pub mod quality;
