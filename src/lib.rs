//! The `arbor` command line as a library: the subcommands, the diagnostic renderer and the
//! file-system loader, so that integration and snapshot tests can call them directly.

#![warn(clippy::unwrap_used, clippy::expect_used, clippy::wildcard_enum_match_arm)]

/// The one atomic writer is `stdx::fs::write_atomically`; this path stays until the
/// commands in `src/commands/` call it there.
pub mod atomic_file {
    pub use stdx::fs::write_atomically;
}
pub mod commands;
pub mod fs_loader;
pub mod mission;
pub mod mock_rules;
pub mod nav_eval;
pub mod repl;
pub mod report;
pub mod robot;
pub mod tracking_eval;
