//! The subcommands of `arbor`, one file each, and how a command ends: its exit code.

pub mod bench;
pub mod check;
pub mod data;
pub mod docs;
pub mod eval;
pub mod eval_contact;
pub mod faces;
pub mod fmt;
pub mod models;
pub mod run;
pub mod sim;
pub mod test;
pub mod train;
pub mod train_contact;
pub mod train_goal;
pub mod train_intention;
pub mod train_proxemics;
pub mod tree;

use std::process::ExitCode;

/// How a command ended, from best to worst; its exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    /// 0: nothing wrong (warnings allowed).
    Clean,
    /// 1: the input has errors (or, for `fmt --check`, would change).
    Errors,
    /// 2: a usage or I/O error: a missing file, an unreadable folder.
    Failed,
}

impl Outcome {
    pub fn code(self) -> u8 {
        match self {
            Outcome::Clean => 0,
            Outcome::Errors => 1,
            Outcome::Failed => 2,
        }
    }

    /// The worse of two outcomes.
    pub fn and(self, other: Outcome) -> Outcome {
        self.max(other)
    }
}

impl From<Outcome> for ExitCode {
    fn from(outcome: Outcome) -> ExitCode {
        ExitCode::from(outcome.code())
    }
}
