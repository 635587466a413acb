//! The AFL++ harness of `cargo xtask afl`: one binary for every target, chosen by the
//! `ICVT_FUZZ_TARGET` variable (the names of `cargo xtask fuzz`), with the committed
//! fixtures read from `ICVT_ROOT/fixtures`. Each input goes through the same
//! `exercise` as the structure-aware fuzzer (`xtask/src/fuzz/exercise.rs`, included by
//! path), and a broken invariant panics, which AFL records as a crash.

#[path = "../../src/fuzz/exercise.rs"]
#[allow(dead_code)]
mod exercise;

use exercise::{Fixtures, Outcome, exercise};

fn main() {
    let target = std::env::var("ICVT_FUZZ_TARGET").expect("ICVT_FUZZ_TARGET names the target");
    let root = std::env::var("ICVT_ROOT").expect("ICVT_ROOT is the workspace root");
    let fx = Fixtures::load(std::path::Path::new(&root)).expect("the fixtures load");
    afl::fuzz!(|data: &[u8]| {
        if let Outcome::Finding(what) = exercise(&target, data, &fx) {
            panic!("{target}: {what}");
        }
    });
}
