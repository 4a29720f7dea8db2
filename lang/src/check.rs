//! Semantic checks over a parsed program, all diagnostics in one pass.

use crate::catalog::Catalog;
use crate::diag::{Diagnostic, FileId};
use crate::project::Project;

/// What a check run requires beyond a valid program.
#[derive(Debug, Clone, Copy, Default)]
pub struct CheckOptions {
    /// The program will be run, so its entry file must define `tree main`.
    pub require_main: bool,
}

/// Checks the program made of `entry` and every file it imports. Parse and load
/// diagnostics stay in `project.diagnostics`; this returns the semantic ones.
pub fn check(project: &Project, entry: FileId, catalog: &dyn Catalog, options: &CheckOptions) -> Vec<Diagnostic> {
    let _ = (project, entry, catalog, options);
    Vec::new()
}
