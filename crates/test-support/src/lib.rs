//! What the tests, benchmarks and examples of every crate share (a development-only crate,
//! not published): one random number generator ([`SplitMix64`]), the loaders of the
//! committed fixtures and the shared meshes ([`fixtures`]), the finder of `../shared` with
//! its CI rule ([`shared`]), and random surface points ([`sites`]).

pub mod fixtures;
pub mod rng;
pub mod shared;
pub mod sites;

pub use fixtures::{
    fixture, fixture_path, fixture_positions, fixture_soup, fixtures_dir, load, load_positions,
    load_soup, shared_mesh, shared_mesh_soup, try_load,
};
pub use rng::SplitMix64;
pub use shared::{require_shared, shared_dir, shared_path, shared_root, workspace_root};
pub use sites::{
    Cumulative, distinct_vertices, face_points_as_drawn, uniform_by_area, uniform_by_area_as_drawn,
};
