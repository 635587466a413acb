//! Loading meshes: the committed fixtures (`fixtures/*.obj` at the workspace root) and the
//! shared meshes (`../shared/meshes`), as a mesh and its intrinsic geometry, with the soup
//! as read or its positions when a test needs them.
//!
//! The loaders panic, naming the file, when it cannot be read or is not a valid mesh: a
//! fixture is always there, and a shared mesh is only loaded once [`crate::shared`] has
//! said the folder is present.

use crate::shared::{require_shared, workspace_root};
use glam::DVec3;
use halfedge::io::read_path;
use halfedge::{IntrinsicGeometry, Mesh, TriangleSoup};
use std::path::{Path, PathBuf};

/// The folder of the committed fixtures, `fixtures` at the workspace root.
pub fn fixtures_dir() -> PathBuf {
    workspace_root().join("fixtures")
}

/// The path of the committed fixture `name` (e.g. `torus.obj`), unchecked.
pub fn fixture_path(name: impl AsRef<Path>) -> PathBuf {
    fixtures_dir().join(name)
}

/// The mesh file at `path`, as read and as a mesh with its intrinsic geometry.
///
/// # Panics
/// When the file cannot be read or is not a valid mesh.
pub fn load_soup(path: impl AsRef<Path>) -> (TriangleSoup, Mesh, IntrinsicGeometry) {
    let path = path.as_ref();
    let soup = read_path(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let (mesh, geom) = soup
        .to_mesh()
        .unwrap_or_else(|e| panic!("{} is not a valid mesh: {e}", path.display()));
    (soup, mesh, geom)
}

/// The mesh file at `path` as a mesh and its intrinsic geometry.
///
/// # Panics
/// When the file cannot be read or is not a valid mesh.
pub fn load(path: impl AsRef<Path>) -> (Mesh, IntrinsicGeometry) {
    let (_, mesh, geom) = load_soup(path);
    (mesh, geom)
}

/// The mesh file at `path` with its vertex positions.
///
/// # Panics
/// When the file cannot be read or is not a valid mesh.
pub fn load_positions(path: impl AsRef<Path>) -> (Vec<DVec3>, Mesh, IntrinsicGeometry) {
    let (soup, mesh, geom) = load_soup(path);
    (soup.positions(), mesh, geom)
}

/// The mesh file at `path`, or `None` when it cannot be read or is not a valid mesh (for
/// benchmarks, which skip what is absent).
pub fn try_load(path: impl AsRef<Path>) -> Option<(Mesh, IntrinsicGeometry)> {
    read_path(path).ok()?.to_mesh().ok()
}

/// The committed fixture `name` (e.g. `torus.obj`) as a mesh and its intrinsic geometry.
///
/// # Panics
/// When the fixture cannot be read or is not a valid mesh.
pub fn fixture(name: impl AsRef<Path>) -> (Mesh, IntrinsicGeometry) {
    load(fixture_path(name))
}

/// The committed fixture `name`, as read and as a mesh.
///
/// # Panics
/// When the fixture cannot be read or is not a valid mesh.
pub fn fixture_soup(name: impl AsRef<Path>) -> (TriangleSoup, Mesh, IntrinsicGeometry) {
    load_soup(fixture_path(name))
}

/// The committed fixture `name` with its vertex positions.
///
/// # Panics
/// When the fixture cannot be read or is not a valid mesh.
pub fn fixture_positions(name: impl AsRef<Path>) -> (Vec<DVec3>, Mesh, IntrinsicGeometry) {
    load_positions(fixture_path(name))
}

/// The shared mesh `../shared/meshes/NAME` (e.g. `bunny.obj`), as read and as a mesh; when
/// it is absent, the rule of [`crate::shared`]: `None` after the SKIPPED line, a panic
/// under `CI=true`.
///
/// # Panics
/// When the mesh is absent under `CI=true`, or cannot be read or is not a valid mesh.
pub fn shared_mesh_soup(name: &str) -> Option<(TriangleSoup, Mesh, IntrinsicGeometry)> {
    let rel = Path::new("meshes").join(name);
    let shared = require_shared(&rel)?;
    Some(load_soup(shared.join(rel)))
}

/// The shared mesh `../shared/meshes/NAME` as a mesh and its intrinsic geometry, under the
/// rule of [`crate::shared`] (see [`shared_mesh_soup`]).
///
/// # Panics
/// When the mesh is absent under `CI=true`, or cannot be read or is not a valid mesh.
pub fn shared_mesh(name: &str) -> Option<(Mesh, IntrinsicGeometry)> {
    shared_mesh_soup(name).map(|(_, mesh, geom)| (mesh, geom))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixtures_load_with_their_soup_and_positions() {
        let (soup, mesh, geom) = fixture_soup("torus.obj");
        assert_eq!(soup.n_vertices(), mesh.n_vertices());
        let (pos, m, g) = fixture_positions("torus.obj");
        assert_eq!(pos, soup.positions());
        assert_eq!(m.n_faces(), mesh.n_faces());
        assert_eq!(g.total_area(), geom.total_area());
        let (m, _) = fixture("torus.obj");
        assert_eq!(m.n_faces(), mesh.n_faces());
        assert!(try_load(fixture_path("torus.obj")).is_some());
        assert!(try_load(fixture_path("no_such_fixture.obj")).is_none());
    }

    #[test]
    #[should_panic(expected = "no_such_fixture.obj")]
    fn a_missing_fixture_panics_naming_it() {
        fixture("no_such_fixture.obj");
    }
}
