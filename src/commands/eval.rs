//! `arbor eval nav`: measures navigation over many random episodes (`crate::nav_eval`);
//! `arbor eval intents`: measures intent recognition on labelled sentences.
//!
//! Prints one row per episode as it finishes (in episode order), the summary table, and
//! last the summary line: `success: 0.99 collisions: 0 timeouts: 0 path_ratio: 1.08
//! intimate_intrusions: 0 (100 episodes)`. Exit codes: 0 the evaluation ran, 2 the world
//! cannot be loaded or an episode could not be set up.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

use std::sync::Arc;

use skills::dialogue::intent::builtin::BuiltinModel;
use skills::dialogue::intent::evaluation::Evaluation;
use skills::dialogue::intent::{self, Backend, IntentModel};
use skills::dialogue::intent_data;
use skills::motion::metrics::{self, EpisodeMetrics};

use super::{eprint_str, print_str};
use crate::nav_eval::{self, EvalOptions};
use crate::report::Style;

/// The world `arbor eval nav` uses without `--world`: the station hall, built in so that
/// the command works from any folder.
const STATION: &str = include_str!("../../examples/station/world.yaml");

/// Measure a skill on generated episodes.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub what: What,
}

#[derive(Debug, Clone, clap::Subcommand)]
pub enum What {
    /// Navigation among moving people: success, collisions, path ratio, Hall-zone intrusions
    Nav(NavArgs),
    /// Intent recognition on labelled sentences: precision, recall, confusion, accuracy
    ///
    /// Each FILE is a TSV with a header naming the columns `text` and `intent` (or
    /// `label`). Ends with the line `accuracy: 0.xxx (N sentences)`.
    Intents(IntentsArgs),
}

#[derive(Debug, Clone, clap::Args)]
pub struct IntentsArgs {
    /// TSV files of labelled sentences, measured together
    #[arg(required = true, value_name = "FILE.tsv")]
    pub files: Vec<PathBuf>,

    /// Which model answers [default: the sentence encoder when installed, else builtin]
    #[arg(long, value_enum)]
    pub backend: Option<BackendArg>,

    /// Weights to measure instead of the shipped ones (as `arbor train intent` writes them)
    #[arg(long, value_name = "FILE.safetensors")]
    pub model: Option<PathBuf>,

    /// How many wrongly labelled sentences to list
    #[arg(long, default_value_t = 20)]
    pub mistakes: usize,
}

/// An intent backend on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendArg {
    /// Hashed word and character n-grams into a small network, shipped in the binary
    Builtin,
    /// The all-MiniLM-L6-v2 sentence encoder with a trained head (`arbor models install minilm`)
    Minilm,
}

impl BackendArg {
    pub fn backend(self) -> Backend {
        match self {
            BackendArg::Builtin => Backend::Builtin,
            BackendArg::Minilm => Backend::Minilm,
        }
    }
}

#[derive(Debug, Clone, clap::Args)]
pub struct NavArgs {
    /// The world to drive in [default: the built-in station hall, examples/station]
    #[arg(long, value_name = "WORLD.yaml")]
    pub world: Option<PathBuf>,

    /// How many episodes
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub episodes: u64,

    /// Seed of the episodes' starts, goals and people
    #[arg(long, default_value_t = 1)]
    pub seed: u64,

    /// Moving people per episode, replacing the world's own
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(0..=200))]
    pub people: u64,

    /// Control steps per second (the tree's tick rate in a mission)
    #[arg(long, default_value_t = 10.0)]
    pub hz: f64,

    /// Print only the summary line
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: &Args) -> ExitCode {
    match &args.what {
        What::Nav(nav) => run_nav(nav),
        What::Intents(intents) => run_intents(intents),
    }
}

fn run_intents(args: &IntentsArgs) -> ExitCode {
    let mut examples = Vec::new();
    for file in &args.files {
        match intent_data::read_file(file) {
            Ok(read) => examples.extend(read),
            Err(err) => {
                eprint_str(&format!("error: {err}\n"));
                return ExitCode::from(2);
            }
        }
    }
    let model = match load_intent_model(args.backend.map(BackendArg::backend), args.model.as_deref()) {
        Ok(model) => model,
        Err(why) => {
            eprint_str(&format!("error: {why}\n"));
            return ExitCode::from(2);
        }
    };
    let texts: Vec<&str> = examples.iter().map(|e| e.text.as_str()).collect();
    let predicted = match model.classify(&texts) {
        Ok(predicted) => predicted,
        Err(why) => {
            eprint_str(&format!("error: the model failed: {why}\n"));
            return ExitCode::from(2);
        }
    };
    let evaluation = Evaluation::new(&examples, &predicted);
    print_str(&format!(
        "backend: {} (unknown below {:.3})\n\n{}",
        model.backend().name(),
        model.threshold(),
        evaluation.render(args.mistakes)
    ));
    ExitCode::SUCCESS
}

/// The model to measure: weights from `weights` for `backend` (builtin when unnamed), the
/// shipped model of `backend`, or the preferred one.
fn load_intent_model(backend: Option<Backend>, weights: Option<&Path>) -> Result<Arc<dyn IntentModel>, String> {
    match (backend, weights) {
        (Some(Backend::Minilm), Some(path)) => {
            let bytes = std::fs::read(path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
            intent::minilm_with_head(&bytes).map_err(|e| e.to_string())
        }
        (Some(Backend::Builtin) | None, Some(path)) => {
            let bytes = std::fs::read(path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
            let model = BuiltinModel::from_bytes(&bytes).map_err(|e| format!("`{}`: {e}", path.display()))?;
            Ok(Arc::new(model))
        }
        (Some(backend), None) => intent::load(backend).map_err(|e| e.to_string()),
        (None, None) => intent::load_preferred().map(|(model, _)| model).map_err(|e| e.to_string()),
    }
}

fn run_nav(args: &NavArgs) -> ExitCode {
    if !(args.hz.is_finite() && args.hz >= 1.0 && args.hz <= 100.0) {
        eprint_str("error: `--hz` must be from 1 to 100 control steps per second\n");
        return ExitCode::from(2);
    }
    let scenario = match &args.world {
        Some(path) => super::sim::load(path, Style::for_stderr()),
        None => sim::load::parse_world(STATION, Path::new("examples/station/world.yaml"))
            .map_err(|err| format!("error: the built-in station world does not load: {:?}\n", err.diagnostics)),
    };
    let scenario = match scenario {
        Ok(scenario) => scenario,
        Err(report) => {
            eprint_str(&report);
            return ExitCode::from(2);
        }
    };
    let options =
        EvalOptions { episodes: args.episodes as usize, seed: args.seed, people: args.people as usize, hz: args.hz };
    if !args.quiet {
        print_str(&format!("{}\n", metrics::episode_header()));
    }
    // rows are printed in episode order as soon as every earlier episode is done
    let pending: Mutex<(usize, Vec<Option<EpisodeMetrics>>)> =
        Mutex::new((0, (0..options.episodes).map(|_| None).collect()));
    let results = nav_eval::evaluate(scenario, &options, |index, episode| {
        let mut pending = pending.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(slot) = pending.1.get_mut(index) {
            *slot = Some(episode.clone());
        }
        let mut text = String::new();
        while let Some(Some(ready)) = pending.1.get(pending.0) {
            text.push_str(&format!("{}\n", metrics::episode_row(pending.0, ready)));
            pending.0 += 1;
        }
        if !args.quiet && !text.is_empty() {
            print_str(&text);
        }
    });
    let episodes = match results {
        Ok(episodes) => episodes,
        Err(why) => {
            eprint_str(&format!("error: {why}\n"));
            return ExitCode::from(2);
        }
    };
    let summary = metrics::summarise(&episodes);
    if !args.quiet {
        print_str(&format!("\n{}\n", summary.table()));
    }
    print_str(&format!("{}\n", summary.line()));
    ExitCode::SUCCESS
}
