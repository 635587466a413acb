//! `expmap`: discrete exponential and log maps, Riemannian centers and tangent-plane
//! centroids on triangle meshes, built on the windows of `ich`.
//!
//! Not built yet: see the project's issue on `expmap`.
