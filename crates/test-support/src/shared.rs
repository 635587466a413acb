//! `../shared`, the folder of real meshes and reference results beside the checkout, and
//! the rule for tests that need it.
//!
//! The rule: a test that needs `../shared` runs when it is there; when it is absent the
//! test prints `SKIPPED: ../shared not found at …` (visible with `--nocapture` and in the
//! output of a failing run) and passes, except under `CI=true`, where the absence fails
//! the test, so that CI cannot pass by skipping. Benchmarks and examples do not apply the
//! rule: they take [`shared_path`] and say themselves what they skip.

use std::path::{Path, PathBuf};

/// The environment variable that, when set, names the shared folder in place of
/// `../shared` beside the workspace (to run against another copy, or to check the rule
/// by pointing it at a folder that does not exist).
pub const SHARED_DIR_VAR: &str = "ICVT_SHARED_DIR";

/// The workspace root (the folder of the root `Cargo.toml`), from this crate's
/// `CARGO_MANIFEST_DIR` (`crates/test-support`): no absolute path of one machine.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Where the shared folder is expected: `$ICVT_SHARED_DIR` when set (and not empty),
/// else `../shared` beside the workspace root. Whether it exists is not checked.
pub fn shared_root() -> PathBuf {
    match std::env::var_os(SHARED_DIR_VAR) {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => workspace_root().join("../shared"),
    }
}

/// `rel` inside the shared folder (e.g. `meshes/horse.obj`), unchecked: for benchmarks
/// and examples, which skip on their own terms.
pub fn shared_path(rel: impl AsRef<Path>) -> PathBuf {
    shared_root().join(rel)
}

/// Whether this is a CI run: the environment variable `CI` is exactly `true`.
pub fn is_ci() -> bool {
    std::env::var("CI").as_deref() == Ok("true")
}

/// The shared folder, if `needed` (a path inside it, e.g. `meshes` or
/// `reference/geodesic`) exists; otherwise the rule of this module: under `CI=true` a
/// panic, else `None` after printing the SKIPPED line. Tests write
/// `let Some(shared) = require_shared("meshes") else { return };`.
///
/// # Panics
/// When `needed` is missing and `CI=true`.
pub fn require_shared(needed: impl AsRef<Path>) -> Option<PathBuf> {
    let root = shared_root();
    if root.join(needed.as_ref()).exists() {
        return Some(root);
    }
    eprintln!("{}", missing(&root, needed.as_ref(), is_ci()));
    None
}

/// The shared folder if its `meshes` folder is there ([`require_shared`]`("meshes")`),
/// with the same rule.
///
/// # Panics
/// When it is missing and `CI=true`.
pub fn shared_dir() -> Option<PathBuf> {
    require_shared("meshes")
}

/// The rule for a missing `needed` in `root`: the SKIPPED line to print, or a panic when
/// `ci`.
fn missing(root: &Path, needed: &Path, ci: bool) -> String {
    let at = if root.is_dir() {
        format!("{} (no {})", root.display(), needed.display())
    } else {
        root.display().to_string()
    };
    if ci {
        panic!("../shared is missing at {at} and CI=true");
    }
    format!("SKIPPED: ../shared not found at {at}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_shared_folder_is_skipped_outside_ci() {
        let root = Path::new("/nonexistent/icvt-shared");
        assert_eq!(
            missing(root, Path::new("meshes"), false),
            "SKIPPED: ../shared not found at /nonexistent/icvt-shared"
        );
        // A folder that exists but lacks what is needed names what is missing.
        let here = Path::new(env!("CARGO_MANIFEST_DIR"));
        let line = missing(here, Path::new("meshes/catalog.json"), false);
        assert!(
            line.starts_with("SKIPPED: ../shared not found at "),
            "{line}"
        );
        assert!(line.ends_with("(no meshes/catalog.json)"), "{line}");
    }

    #[test]
    #[should_panic(expected = "../shared is missing at /nonexistent/icvt-shared and CI=true")]
    fn a_missing_shared_folder_fails_under_ci() {
        missing(
            Path::new("/nonexistent/icvt-shared"),
            Path::new("meshes"),
            true,
        );
    }

    #[test]
    fn the_shared_folder_is_found_from_the_workspace_root() {
        assert!(workspace_root().join("Cargo.toml").is_file());
        assert!(workspace_root().join("fixtures").is_dir());
        if std::env::var_os(SHARED_DIR_VAR).is_none() {
            assert_eq!(shared_root(), workspace_root().join("../shared"));
        }
        assert_eq!(
            shared_path("meshes/horse.obj"),
            shared_root().join("meshes/horse.obj")
        );
    }
}
