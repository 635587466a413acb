//! Helpers shared by the `icvt` integration tests: fixture paths and running the binary.
#![allow(dead_code)] // each test file uses some of them

use std::path::{Path, PathBuf};
use std::process::Command;

/// Path of a bundled fixture mesh.
pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

/// Runs `icvt` with `args`: exit code (-1 if killed), stdout, stderr.
pub fn icvt(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_icvt"))
        .args(args)
        .output()
        .expect("run icvt");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A temporary path as an argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
