//! A world file loaded for a run, or every problem in it, located.

use std::fs;
use std::path::{Path, PathBuf};

use sim::load::WorldDiagnostic;
use sim::Scenario;

use crate::error_report::error_report;
use crate::output::shown;
use crate::report::{self, Style};

/// Everything wrong with a world file; never empty.
#[derive(Debug, thiserror::Error)]
#[error("{} problem{} in {}; nothing was run", .diagnostics.len(), if .diagnostics.len() == 1 { "" } else { "s" }, shown(.path))]
pub struct WorldFileError {
    /// The world file as the command was given it.
    pub path: PathBuf,
    pub diagnostics: Vec<WorldDiagnostic>,
}

impl WorldFileError {
    /// The report for stderr: each problem at its place in `style`, then the count.
    pub fn render(&self, style: Style) -> String {
        let mut read = |p: &Path| fs::read_to_string(p).ok();
        let mut report = report::render_world(&self.diagnostics, &mut read, style);
        report.push_str(&error_report(self, None));
        report
    }
}

/// Loads the world file `path`.
pub fn load(path: &Path) -> Result<Scenario, WorldFileError> {
    sim::load::load_world(path).map_err(|err| WorldFileError { path: path.to_owned(), diagnostics: err.diagnostics })
}
