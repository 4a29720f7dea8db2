//! A program made ready to run: its files loaded from disk, checked against the skills of
//! a registry, and compiled to a `runtime::Tree`.
//!
//! `arbor run`, `arbor test`, `arbor bench` and a mission's set-up all start here; errors
//! come back as a [`ProgramError`], rendered by whoever prints them.

use std::path::{Path, PathBuf};

use lang::{CheckOptions, Diagnostic, Project, Sources};
use runtime::{CompileOptions, Registry};

use crate::error_report::error_report;
use crate::fs_loader::{describe_io_error, FsLoader};
use crate::output::{eprint_str, shown};
use crate::report::{self, Style, Tally};

/// Why a program could not be made ready to run.
#[derive(Debug, thiserror::Error)]
pub enum ProgramError {
    /// The project root or a file of the program cannot be read.
    #[error("cannot read `{path}`: {why}")]
    Unreadable { path: String, why: String },
    /// The checker or the compiler found errors: what they found, and for the checker the
    /// tally line (`1 error in 1 file`) that ends the report.
    #[error("{}", Self::report(sources, diagnostics, tally.as_deref(), Style::PLAIN))]
    Rejected { sources: Sources, diagnostics: Vec<Diagnostic>, tally: Option<String> },
}

impl ProgramError {
    /// The report for stderr, diagnostics in `style`.
    pub fn render(&self, style: Style) -> String {
        match self {
            ProgramError::Unreadable { .. } => error_report(self, None),
            ProgramError::Rejected { sources, diagnostics, tally } => {
                Self::report(sources, diagnostics, tally.as_deref(), style)
            }
        }
    }

    fn report(sources: &Sources, diagnostics: &[Diagnostic], tally: Option<&str>, style: Style) -> String {
        let mut report = String::new();
        if !diagnostics.is_empty() {
            report.push_str(&report::render(sources, diagnostics, style));
        }
        if let Some(tally) = tally {
            report.push_str(&format!("{tally}\n"));
        }
        report
    }
}

/// The skills a program can use without a world.
pub fn registry() -> Registry {
    let mut registry = Registry::new();
    skills::register_all(&mut registry);
    registry
}

/// Where a program starts: its entry file, under the folder its imports may not leave.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EntryFile {
    pub root: PathBuf,
    /// The root as messages show it: file names are shown as `root_shown/rel`.
    pub root_shown: String,
    /// The entry file's path under `root`.
    pub rel: String,
}

impl EntryFile {
    /// The file `path`, its folder the root.
    pub fn at(path: &Path) -> EntryFile {
        let root = match path.parent() {
            Some(parent) if !parent.as_os_str().is_empty() => parent.to_owned(),
            Some(_) | None => PathBuf::from("."),
        };
        let rel = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        EntryFile::in_folder(&root, &rel)
    }

    /// The file `rel` under `root`.
    pub fn in_folder(root: &Path, rel: &str) -> EntryFile {
        EntryFile { root: root.to_owned(), root_shown: shown(root), rel: rel.to_owned() }
    }
}

/// Loads, checks and compiles the program that starts at `entry`, with the skills of
/// `registry`. Warnings are printed on stderr in `style` as they are found, and the
/// program goes on to be compiled.
pub fn prepare(entry: &EntryFile, registry: &Registry, style: Style) -> Result<runtime::Tree, ProgramError> {
    let EntryFile { root, root_shown, rel } = entry;
    let unreadable = |path: String, why: String| ProgramError::Unreadable { path, why };
    let loader = FsLoader::new(root).map_err(|err| unreadable(root_shown.clone(), describe_io_error(&err)))?;
    let mut project = Project::new(root_shown);
    let entry = project.load_entry(&loader, rel).map_err(|why| unreadable(project.display_path(rel), why))?;
    let mut diagnostics = project.diagnostics.clone();
    diagnostics.extend(lang::check(&project, entry, registry, &CheckOptions { require_main: true }));
    lang::sort_diagnostics(&project, &mut diagnostics);
    let mut tally = Tally { files_checked: project.files.len(), ..Tally::default() };
    tally.add(&diagnostics);
    if tally.errors > 0 {
        return Err(ProgramError::Rejected { sources: project.sources, diagnostics, tally: Some(tally.summary()) });
    }
    // warnings are shown, and the run goes on
    if !diagnostics.is_empty() {
        eprint_str(&report::render(&project.sources, &diagnostics, style));
    }
    runtime::compile(&project, entry, registry, &CompileOptions::default())
        .map_err(|diagnostics| ProgramError::Rejected { sources: project.sources.clone(), diagnostics, tally: None })
}
