//! The `.tree` language: parsing, checking and formatting, with no I/O of its own.
//!
//! Text goes in, an AST and diagnostics come out. Files are read through the
//! [`loader::Loader`] trait, node kinds and skill signatures come from a
//! [`catalog::Catalog`], so this crate never touches the file system, a clock or
//! the runtime.

pub mod ast;
pub mod catalog;
mod cores;
pub mod diag;
pub mod draw;
pub mod expr;
pub mod fmt;
pub mod parser;
pub mod project;
pub mod reference;
pub mod scan;
#[cfg(any(test, feature = "testgen"))]
pub mod testgen;

pub use ast::Span;
pub use diag::{Diagnostic, FileId, Severity, Sources};
pub use parser::parse;
pub mod check;

pub use check::{check, CheckOptions};
pub use project::{Loader, MemoryLoader, Project};

/// Loads `text` as the file `path` of an in-memory project, then checks it against
/// `catalog`. Returns the project (for its sources) and every diagnostic, parse and load
/// ones first, sorted by place.
pub fn check_source(
    path: &str,
    text: &str,
    catalog: &dyn catalog::Catalog,
    options: &CheckOptions,
) -> (Project, Vec<Diagnostic>) {
    let loader = MemoryLoader::new([(path, text)]);
    let mut project = Project::new("");
    let entry = project.add_text(&loader, path, text);
    let mut diags = project.diagnostics.clone();
    diags.extend(check(&project, entry, catalog, options));
    sort_diagnostics(&project, &mut diags);
    (project, diags)
}

/// Orders diagnostics by file and place, and drops exact repeats (a file imported
/// by two entries is checked twice).
pub fn sort_diagnostics(project: &Project, diags: &mut Vec<Diagnostic>) {
    diags.sort_by(|a, b| {
        let pa = project.sources.get(a.file).map(|f| f.path.as_str());
        let pb = project.sources.get(b.file).map(|f| f.path.as_str());
        (pa, a.span.start, a.span.end, a.code, &a.message).cmp(&(pb, b.span.start, b.span.end, b.code, &b.message))
    });
    diags.dedup();
}
