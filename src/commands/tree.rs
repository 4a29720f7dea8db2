//! `arbor tree FILE`: draws the trees of a file as a user would draw them.

use std::fs;
use std::path::{Path, PathBuf};

use lang::CheckOptions;

use super::Outcome;
use crate::commands::check::check_file;
use crate::fs_loader::describe_io_error;
use crate::output::{eprint_str, print_str, shown};
use crate::report::{self, Style, Tally};
use crate::tree_files::report_io_error;

use lang::draw::{draw_file, DrawStyle};

/// Draw the trees of a file: as text, as Graphviz dot, or as a Mermaid flowchart.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// The file to draw; it is checked first, with what it imports
    #[arg(value_name = "FILE")]
    pub file: PathBuf,

    /// How to draw: `unicode` box lines, Graphviz `dot`, or a `mermaid` flowchart
    #[arg(long, value_enum, default_value_t = Format::Unicode)]
    pub format: Format,
}

/// The drawing formats of `arbor tree`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Box-drawing lines, for a terminal.
    Unicode,
    /// Graphviz: `arbor tree x.tree --format dot | dot -Tsvg`.
    Dot,
    /// A Mermaid flowchart, for Markdown.
    Mermaid,
}

impl Format {
    fn style(self) -> DrawStyle {
        match self {
            Format::Unicode => DrawStyle::Unicode,
            Format::Dot => DrawStyle::Dot,
            Format::Mermaid => DrawStyle::Mermaid,
        }
    }
}

pub fn run(args: &Args) -> Outcome {
    let path = &args.file;
    match fs::metadata(path) {
        Ok(meta) if meta.is_file() => {}
        Ok(_) => {
            report_io_error(path, "it is not a file");
            return Outcome::Failed;
        }
        Err(err) => {
            report_io_error(path, &describe_io_error(&err));
            return Outcome::Failed;
        }
    }
    let root = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_owned(),
        Some(_) | None => PathBuf::from("."),
    };
    let rel = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let (checked, entry) = match check_file(&root, &shown(&root), &rel, &CheckOptions::default()) {
        Ok(checked) => checked,
        Err(why) => {
            report_io_error(Path::new(path), &why);
            return Outcome::Failed;
        }
    };
    let mut tally = Tally { files_checked: checked.project.files.len(), ..Tally::default() };
    tally.add(&checked.diagnostics);
    if !checked.diagnostics.is_empty() {
        eprint_str(&report::render(&checked.project.sources, &checked.diagnostics, Style::for_stderr()));
    }
    if tally.errors > 0 {
        eprint_str(&format!("{}\n", tally.summary()));
        return Outcome::Errors;
    }
    let Some(file) = checked.project.file(entry) else {
        return Outcome::Failed;
    };
    print_str(&draw_file(&file.ast, args.format.style()));
    Outcome::Clean
}
