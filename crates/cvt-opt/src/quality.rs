//! Triangle-mesh quality metrics, as reported in Section 5.2 of the paper: they live in
//! [`halfedge::quality`] (the measure of a mesh, not of the optimiser) and are re-exported
//! here under their old paths.

pub use halfedge::quality::{
    Quality, interior_valences, mesh_quality, min_angle, triangle_quality,
};
