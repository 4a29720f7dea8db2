//! Tests that need what a user installs apart — a model fetched by `arbor models install`,
//! a data set beside the repository — and pass without it, but never silently: the skip is
//! written to the process's stderr, past the test harness's capture, so that `cargo test`
//! shows it. With `ARBOR_REQUIRE_MODELS=1` (`.ci/run` sets it) a missing model fails the
//! test instead, so that CI cannot pass without running them.
//!
//! The root crate's tests include this file too (`#[path]`), which is why it names no crate.

#![allow(dead_code, reason = "each test binary that includes this uses a part of it")]

use std::io::Write as _;

/// The variable that turns a missing model from a skip into a failure.
pub const REQUIRE_MODELS: &str = "ARBOR_REQUIRE_MODELS";

/// Writes `SKIPPED: {test}: {why}` where `cargo test` shows it even when the test passes.
pub fn skip(test: &str, why: &str) {
    let _ = writeln!(std::io::stderr(), "SKIPPED: {test}: {why}");
}

/// Whether `test` must be skipped because `model` is not installed (`installed` says whether
/// it is): writes the skip line, or panics when [`REQUIRE_MODELS`] is `1`.
pub fn skip_without_model(test: &str, model: &str, installed: bool) -> bool {
    if installed {
        return false;
    }
    let why = format!("the {model} model is not installed (install it with `arbor models install {model}`)");
    if std::env::var_os(REQUIRE_MODELS).is_some_and(|v| v == "1") {
        panic!("{test}: {why}, and {REQUIRE_MODELS}=1 requires it");
    }
    skip(test, &why);
    true
}
