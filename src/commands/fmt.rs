//! `arbor fmt [--check] FILE|DIR...`: rewrites `.tree` files in their canonical layout.
//!
//! A file is replaced atomically (a temporary file in the same folder, fsync, rename), and a
//! file with errors is never touched: its diagnostics are reported instead.

use std::fs;
use std::path::{Path, PathBuf};

use lang::{FileId, Sources};

use super::Outcome;
use crate::fs_loader::describe_io_error;
use crate::output::{eprint_str, print_str, shown};
use crate::report::{self, Style};
use crate::tree_files::{all_files, collect_inputs, report_io_error};

pub use lang::fmt::format_source;

/// Rewrite `.tree` files in the canonical layout, comments kept.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Write nothing; list the files that would change and exit with 1 if there are any
    #[arg(long)]
    pub check: bool,

    /// Files to format, or folders to search for `*.tree` files
    #[arg(required = true, value_name = "FILE|DIR")]
    pub paths: Vec<PathBuf>,
}

pub fn run(args: &Args) -> Outcome {
    let (inputs, all_read) = collect_inputs(&args.paths);
    let mut outcome = if all_read { Outcome::Clean } else { Outcome::Failed };
    let style = Style::for_stderr();
    for path in all_files(&inputs) {
        outcome = outcome.and(format_file(&path, args.check, style));
    }
    outcome
}

fn format_file(path: &Path, check: bool, style: Style) -> Outcome {
    let bytes = match fs::read(path) {
        Ok(bytes) => bytes,
        Err(err) => {
            report_io_error(path, &describe_io_error(&err));
            return Outcome::Failed;
        }
    };
    let (text, bad_utf8) = lang::scan::decode(FileId(0), &bytes);
    let result = match bad_utf8 {
        Some(diag) => Err(vec![diag]),
        None => format_source(&text),
    };
    match result {
        Err(mut diags) => {
            let mut sources = Sources::new();
            let file = sources.add(shown(path), text);
            for diag in &mut diags {
                diag.file = file;
                diag.notes.iter_mut().for_each(|note| note.0 = file);
            }
            diags.sort_by_key(|d| (d.span.start, d.span.end));
            eprint_str(&report::render(&sources, &diags, style));
            eprint_str(&format!("error: `{}` has errors; it was not formatted\n", shown(path)));
            Outcome::Errors
        }
        Ok(formatted) if formatted == text => Outcome::Clean,
        Ok(_) if check => {
            print_str(&format!("would reformat: {}\n", shown(path)));
            Outcome::Errors
        }
        Ok(formatted) => match stdx::fs::write_atomically(path, formatted.as_bytes()) {
            Ok(()) => {
                print_str(&format!("reformatted: {}\n", shown(path)));
                Outcome::Clean
            }
            Err(err) => {
                eprint_str(&format!("error: cannot write `{}`: {}\n", shown(path), describe_io_error(&err)));
                Outcome::Failed
            }
        },
    }
}
