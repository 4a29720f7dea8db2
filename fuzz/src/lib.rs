//! What every fuzz target checks on a text: parse and check never panic, and a program
//! the checker accepts formats, to a fixed point.

use lang::{CheckOptions, Severity};

/// Checks `text` as a file of its own; when it has no errors, formats it and asserts that
/// formatting succeeds and that formatting the result again changes nothing. Texts with
/// semantic errors but valid syntax are formatted too, and must be fixed points as well.
pub fn exercise(text: &str) {
    let (_project, diags) = lang::check_source("fuzz.tree", text, &CheckOptions::default());
    let clean = !diags.iter().any(|d| d.severity == Severity::Error);
    let once = match lang::fmt::format_source(text) {
        Ok(once) => once,
        Err(errors) => {
            assert!(!clean, "a program without errors does not format: {errors:?}");
            return;
        }
    };
    match lang::fmt::format_source(&once) {
        Ok(twice) => assert_eq!(once, twice, "fmt is not a fixed point"),
        Err(errors) => panic!("formatted text does not parse: {errors:?}\n--- formatted:\n{once}"),
    }
}
