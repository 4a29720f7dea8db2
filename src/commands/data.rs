//! `arbor data check`: held-out intent sentences that a model has, in effect, already seen
//! in training (`skills::dialogue::data_hygiene`).

use std::path::{Path, PathBuf};

use skills::dialogue::data_hygiene::{find_leaks, LeakKind, Sourced};
use skills::dialogue::intent_data::{self, DataError, Example, TRAINING_SPLITS};

use super::Outcome;
use crate::output::{eprint_str, print_str};

#[derive(Debug, clap::Subcommand)]
pub enum What {
    /// Find held-out sentences equal to, contained in, or a few letters from a training one
    ///
    /// Checks each held-out file (by default the shipped validation and test files)
    /// against the shipped training files (CLINC150's training split among them, which the
    /// MiniLM head learns from) and any `--training` file, after normalising both (lower case, no apostrophes, punctuation
    /// as spaces). Prints each leak and a summary. Exits with 0 when there is none, 1 when
    /// there are some, and 2 when a file cannot be read.
    Check(CheckArgs),
}

#[derive(Debug, Clone, clap::Args)]
pub struct CheckArgs {
    /// Held-out TSV files (`text` and `label` columns) [default: the shipped validation and
    /// test files]
    pub held_out: Vec<PathBuf>,

    /// More training files to check against, besides the shipped ones; sentences repeated
    /// within one are read once
    #[arg(long, value_name = "FILE.tsv")]
    pub training: Vec<PathBuf>,
}

pub fn run(what: &What) -> Outcome {
    match what {
        What::Check(args) => check(args),
    }
}

fn sourced(origin: &str, examples: Vec<Example>) -> impl Iterator<Item = Sourced> + '_ {
    examples.into_iter().map(move |example| Sourced { origin: origin.to_owned(), example })
}

fn shown(path: &Path) -> String {
    path.display().to_string()
}

fn read_all(args: &CheckArgs) -> Result<(Vec<Sourced>, Vec<Sourced>), DataError> {
    let mut training = Vec::new();
    for name in TRAINING_SPLITS {
        training.extend(sourced(name, intent_data::builtin_split(name)?));
    }
    training.extend(sourced("clinc150", intent_data::builtin_clinc_train()?));
    for path in &args.training {
        let (examples, _) = intent_data::read_extra_file(path)?;
        training.extend(sourced(&shown(path), examples));
    }
    let mut held_out = Vec::new();
    if args.held_out.is_empty() {
        for name in intent_data::VALIDATION_SPLITS.iter().chain(&intent_data::TEST_SPLITS) {
            held_out.extend(sourced(name, intent_data::builtin_split(name)?));
        }
    }
    for path in &args.held_out {
        held_out.extend(sourced(&shown(path), intent_data::read_file(path)?));
    }
    Ok((held_out, training))
}

fn check(args: &CheckArgs) -> Outcome {
    let (held_out, training) = match read_all(args) {
        Ok(read) => read,
        Err(err) => {
            eprint_str(&format!("error: {err}\n"));
            return Outcome::Failed;
        }
    };
    let leaks = find_leaks(&held_out, &training);
    let mut out = String::new();
    for leak in &leaks {
        out.push_str(&leak.line());
        out.push('\n');
    }
    let count = |f: fn(&LeakKind) -> bool| leaks.iter().filter(|l| f(&l.kind)).count();
    out.push_str(&format!(
        "leaks: {} of {} held-out sentences ({} equal, {} contained, {} reordered, {} near), against {} training sentences\n",
        leaks.len(),
        held_out.len(),
        count(|k| matches!(k, LeakKind::Equal)),
        count(|k| matches!(k, LeakKind::Contained)),
        count(|k| matches!(k, LeakKind::Reordered)),
        count(|k| matches!(k, LeakKind::Near { .. })),
        training.len()
    ));
    print_str(&out);
    if leaks.is_empty() {
        Outcome::Clean
    } else {
        Outcome::Errors
    }
}
