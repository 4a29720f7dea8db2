//! The `arbor` command line as a library: the subcommands, the diagnostic renderer and the
//! file-system loader, so that integration and snapshot tests can call them directly.

#![warn(clippy::unwrap_used, clippy::expect_used, clippy::wildcard_enum_match_arm)]

pub mod approach_eval;
pub mod arg_values;
pub mod commands;
pub mod confusion_plot;
pub mod contact_data;
pub mod contact_eval;
pub mod contact_plot;
pub mod error_report;
pub mod fs_loader;
pub mod goal_data;
pub mod goal_eval;
pub mod greeter_eval;
pub mod intention_data;
pub mod intention_eval;
pub mod mission;
pub mod mock_rules;
pub mod nav_eval;
pub mod output;
pub mod parallel;
pub mod picture;
pub mod plot;
pub mod program;
pub mod proxemics_data;
pub mod proxemics_plot;
pub mod repl;
pub mod report;
pub mod reshape_eval;
pub mod reshape_plot;
pub mod robot;
pub mod safe_arm_eval;
pub mod tracking_eval;
pub mod tree_files;
pub mod world_file;
