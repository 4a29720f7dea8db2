//! `arbor train goal`: the HMM behind `estimate_goal`, trained with Baum–Welch on
//! trajectories the living room's robot tracked (`crate::goal_data`), measured on the
//! validation trajectories (one in five) and written as safetensors.
//!
//! Every setting that shapes the model is a flag, so that a choice can be made on
//! validation and repeated; the shipped model's settings are the defaults. Exit codes: 0
//! trained and written, 2 on errors.

#![allow(clippy::disallowed_methods, reason = "training times are reported to people; no tree sees them")]

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use skills::goal::model::{GoalModel, GoalModelError, Intention, Settings};
use skills::goal::observation::Observation;

use crate::error_report::error_report;
use crate::goal_data::{self, GoalDataError, Split, DISCOVERING, GOALS};
use crate::goal_eval;
use crate::output::{eprint_str, print_str, shown};

/// Where the shipped model lives, from a checkout's root.
pub const SHIPPED: &str = "skills/models/goal.safetensors";

#[derive(Debug, Clone, clap::Args)]
pub struct GoalArgs {
    /// The seed of the people and their walks
    #[arg(long, default_value_t = 1)]
    pub seed: u64,

    /// How many trajectories (a quarter to each intention; one in five is validation)
    #[arg(long, default_value_t = 2000)]
    pub episodes: usize,

    /// The side of a grid cell, metres
    #[arg(long, default_value_t = 0.5)]
    pub cell: f64,

    /// Heading sectors (standing still is one more)
    #[arg(long, default_value_t = 16)]
    pub sectors: usize,

    /// Hidden states per place walked to
    #[arg(long, default_value_t = Settings::default().phases)]
    pub phases: usize,

    /// Hidden states of discovering (wandering)
    #[arg(long, default_value_t = Settings::default().wander_phases)]
    pub wander_phases: usize,

    /// The least emission probability, before renormalising
    #[arg(long, default_value_t = Settings::default().floor)]
    pub floor: f64,

    /// Baum–Welch rounds
    #[arg(long, default_value_t = Settings::default().iterations)]
    pub iterations: usize,

    /// The share of each emission lent to the neighbouring cells after each round
    #[arg(long, default_value_t = Settings::default().spread)]
    pub spread: f64,

    /// P(changing intention) per observation
    #[arg(long, default_value_t = Settings::default().switch)]
    pub switch: f64,

    /// Leave out a sample whose symbol is the one before's (the model reads the cells and
    /// headings gone through, not how long each took)
    #[arg(long)]
    pub collapse_repeats: bool,

    /// Where to write the model [default: skills/models/goal.safetensors]
    #[arg(long, short = 'o', value_name = "FILE")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, thiserror::Error)]
pub enum TrainGoalError {
    #[error("{0}")]
    Data(#[from] GoalDataError),
    #[error("{0}")]
    Model(#[from] GoalModelError),
    #[error("the grid is not usable: {0}")]
    Grid(String),
    #[error("no folder `{0}` to write the model into; give `--out FILE`")]
    NoFolder(String),
    #[error("cannot write {path}: {source}")]
    Write { path: String, source: std::io::Error },
}

/// The symbols of the living room for these settings.
pub fn observation(cell: f64, sectors: usize) -> Result<Observation, TrainGoalError> {
    let room = goal_data::living_room();
    let observation = Observation { width: room.size.x, depth: room.size.y, cell, sectors, moving_above: 0.2 };
    observation.check().map_err(|e| TrainGoalError::Grid(e.to_string()))?;
    Ok(observation)
}

pub fn run(args: &GoalArgs) -> ExitCode {
    match train(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprint_str(&error_report(&err, None));
            ExitCode::from(2)
        }
    }
}

fn train(args: &GoalArgs) -> Result<(), TrainGoalError> {
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from(SHIPPED));
    let folder = out.parent().map(PathBuf::from).unwrap_or_default();
    if !folder.as_os_str().is_empty() && !folder.is_dir() {
        return Err(TrainGoalError::NoFolder(shown(&folder)));
    }
    let observation = observation(args.cell, args.sectors)?;
    let settings = Settings {
        phases: args.phases,
        wander_phases: args.wander_phases,
        floor: args.floor,
        iterations: args.iterations,
        spread: args.spread,
        switch: args.switch,
        collapse_repeats: args.collapse_repeats,
    };
    let started = Instant::now();
    eprint_str(&format!("walking {} trajectories in the living room (seed {}) …\n", args.episodes, args.seed));
    let episodes = goal_data::generate(args.episodes, args.seed, |_| ())?;
    print_str(&data_summary(&episodes));
    let trajectories: Vec<(usize, Vec<usize>)> = episodes
        .iter()
        .filter(|e| goal_data::split_of(e.index) == Split::Train)
        .map(|e| (e.goal, goal_eval::symbols(&observation, e).0))
        .collect();
    let intentions =
        GOALS.iter().enumerate().map(|(i, g)| Intention { label: g.to_string(), wanders: i == DISCOVERING }).collect();
    let model = GoalModel::train(observation, intentions, &trajectories, &settings)?;
    let validation =
        goal_eval::evaluate(&model, episodes.iter().filter(|e| goal_data::split_of(e.index) == Split::Validation))?;
    print_str(&format!(
        "model: {} intentions ({} phases a place, {} discovering), {} symbols ({} m cells, {} headings and standing), {} Baum–Welch rounds, \
         spread {}, switch {}, repeats {}\n\nvalidation:\n{}\nat 50 % observed:\n{}\nat 80 % observed:\n{}validation accuracy: {:.3} at 50 % observed, {:.3} at 80 % ({} trajectories)\n",
        GOALS.len(),
        settings.phases,
        settings.wander_phases,
        observation.symbols(),
        observation.cell,
        observation.sectors,
        settings.iterations,
        settings.spread,
        settings.switch,
        if settings.collapse_repeats { "collapsed" } else { "kept" },
        goal_eval::curve_table(&validation),
        validation.confusion.table("trajectories"),
        validation.confusion_late.table("trajectories"),
        validation.accuracy(5),
        validation.accuracy(8),
        validation.trajectories()
    ));
    stdx::fs::write_atomically(&out, &model.to_bytes()?)
        .map_err(|source| TrainGoalError::Write { path: shown(&out), source })?;
    print_str(&format!("wrote {} in {:.0} s\n", shown(&out), started.elapsed().as_secs_f64()));
    Ok(())
}

/// How many trajectories of each intention, how long, how often the tracker lost someone.
pub fn data_summary(episodes: &[goal_data::Episode]) -> String {
    let validation = episodes.iter().filter(|e| goal_data::split_of(e.index) == Split::Validation).count();
    let samples: usize = episodes.iter().map(|e| e.walk).sum();
    let changes: usize = episodes.iter().map(|e| e.track_changes).sum();
    let lost = episodes.iter().filter(|e| !e.arrived).count();
    format!(
        "trajectories: {} ({} training, {} validation), {:.1} s walked on average, {} track changes, {} did not arrive\n",
        episodes.len(),
        episodes.len() - validation,
        validation,
        samples as f64 / episodes.len().max(1) as f64 / goal_data::HZ,
        changes,
        lost
    )
}
