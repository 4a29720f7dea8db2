//! How an error without a place in a file is told on stderr: `error: message`, then
//! `  = hint: …` when a hint helps. Errors with places are rendered by `crate::report`.

use std::fmt::Display;

/// `error: {message}` and, with a hint, `  = hint: {hint}`, each line ended.
pub fn error_report(message: &dyn Display, hint: Option<&str>) -> String {
    match hint {
        Some(hint) => format!("error: {message}\n  = hint: {hint}\n"),
        None => format!("error: {message}\n"),
    }
}
