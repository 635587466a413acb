//! Helpers shared by the `icvt` integration tests: running the binary (fixture paths come
//! from `test-support`).
#![allow(dead_code)] // each test file uses some of them

use std::path::Path;
use std::process::Command;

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
