//! `arbor docs [--check] [--out FILE]`: writes the node and skill reference from the specs.
//!
//! The reference (`docs/REFERENCE.md`) is `lang::reference::markdown` over the node kinds
//! and `skills::SKILLS`, so what a node does is written once, in its spec. `--check`
//! writes nothing and fails, naming the first line that differs, when the file is not what
//! the specs give, as `arbor fmt --check` does for `.tree` files.

use std::fs;
use std::path::PathBuf;

use super::Outcome;
use crate::fs_loader::describe_io_error;
use crate::output::{eprint_str, print_str, shown};

/// Write the node and skill reference from the specs
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Write nothing; exit with 1 and name the first difference when the file is stale
    #[arg(long)]
    pub check: bool,

    /// Where the reference lives
    #[arg(long, value_name = "FILE", default_value = "docs/REFERENCE.md")]
    pub out: PathBuf,
}

/// The reference as the specs give it.
pub fn reference() -> String {
    let skills: Vec<_> = skills::SKILLS.iter().map(|entry| entry.spec).collect();
    lang::reference::markdown(&skills)
}

pub fn run(args: &Args) -> Outcome {
    let wanted = reference();
    let path = shown(&args.out);
    if args.check {
        return match fs::read_to_string(&args.out) {
            Ok(found) if found == wanted => Outcome::Clean,
            Ok(found) => {
                let line = first_difference(&found, &wanted);
                print_str(&format!("stale: {path} differs from the specs at line {line}; run `arbor docs`\n"));
                Outcome::Errors
            }
            Err(err) => {
                eprint_str(&format!("error: cannot read `{path}`: {}\n", describe_io_error(&err)));
                Outcome::Failed
            }
        };
    }
    if fs::read_to_string(&args.out).is_ok_and(|found| found == wanted) {
        return Outcome::Clean;
    }
    match stdx::fs::write_atomically(&args.out, wanted.as_bytes()) {
        Ok(()) => {
            print_str(&format!("wrote: {path}\n"));
            Outcome::Clean
        }
        Err(err) => {
            eprint_str(&format!("error: cannot write `{path}`: {}\n", describe_io_error(&err)));
            Outcome::Failed
        }
    }
}

/// The 1-based number of the first line where `found` and `wanted` differ.
fn first_difference(found: &str, wanted: &str) -> usize {
    let mut found_lines = found.lines();
    let mut wanted_lines = wanted.lines();
    let mut line = 1;
    loop {
        match (found_lines.next(), wanted_lines.next()) {
            (Some(a), Some(b)) if a == b => line += 1,
            (None, None) => return line,
            (Some(_) | None, Some(_) | None) => return line,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::first_difference;

    #[test]
    fn the_first_difference_is_named_by_its_line() {
        assert_eq!(first_difference("a\nb\nc\n", "a\nb\nd\n"), 3);
        assert_eq!(first_difference("a\n", "a\nb\n"), 2);
        assert_eq!(first_difference("", "a"), 1);
    }
}
