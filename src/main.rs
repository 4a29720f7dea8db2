//! `arbor`: check, format and draw `.tree` behaviour trees for social robots.

#![warn(clippy::unwrap_used, clippy::expect_used, clippy::wildcard_enum_match_arm)]

use std::process::ExitCode;

use arbor::commands::{self, Outcome};
use clap::{Parser, Subcommand};

/// Arbor: a behaviour-tree language for social robots.
///
/// Write trees in `.tree` files; `arbor check` reports every mistake at once, with
/// `file:line:col`, the source line and a hint.
#[derive(Debug, Parser)]
#[command(name = "arbor", version, arg_required_else_help = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Check `.tree` programs and report every mistake at once
    ///
    /// Exits with 0 when there are no errors (warnings allowed), 1 when there are errors,
    /// and 2 when a file cannot be read or the command line is wrong.
    Check(commands::check::Args),
    /// Rewrite `.tree` files in the canonical layout, comments kept
    ///
    /// Files with errors are reported and left untouched. With `--check`, nothing is
    /// written: the files that would change are listed and the exit code is 1.
    Fmt(commands::fmt::Args),
    /// Draw the trees of a file as text, Graphviz dot or a Mermaid flowchart
    Tree(commands::tree::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome: Outcome = match &cli.command {
        Command::Check(args) => commands::check::run(args),
        Command::Fmt(args) => commands::fmt::run(args),
        Command::Tree(args) => commands::tree::run(args),
    };
    outcome.into()
}
