//! `arbor eval nav`: measures navigation over many random episodes (`crate::nav_eval`);
//! `arbor eval tracking`: measures the people tracker (`crate::tracking_eval`);
//! `arbor eval intents`: measures intent recognition on labelled sentences.
//!
//! Prints a line saying so when people ignore the robot (`--people-ignore-robot`), one
//! row per episode as it finishes (in episode order), the summary table, and last the
//! summary line: `success: 0.99 collisions: 0 timeouts: 0 path_ratio: 1.08
//! intimate_intrusions: 0 (100 episodes)`. Exit codes: 0 the evaluation ran, 2 the world
//! cannot be loaded or an episode could not be set up.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

use std::sync::Arc;

use skills::dialogue::intent::builtin::BuiltinModel;
use skills::dialogue::intent::calibration::Calibration;
use skills::dialogue::intent::evaluation::Evaluation;
use skills::dialogue::intent::{self, Backend, Intent, IntentError, IntentModel};
use skills::dialogue::intent_data;
use skills::intention::model::IntentionModel;
use skills::motion::metrics::{self, EpisodeMetrics};

use crate::arg_values::BackendArg;
use crate::error_report::error_report;
use crate::intention_data::DataOptions;
use crate::intention_eval;
use crate::nav_eval::{self, EvalOptions};
use crate::output::{eprint_str, print_str, shown};
use crate::report::Style;
use crate::tracking_eval::{self, TrackingOptions};
use crate::{confusion_plot, picture, plot};

/// The world `arbor eval nav` uses without `--world`: the station hall, built in so that
/// the command works from any folder.
const STATION: &str = include_str!("../../examples/station/world.yaml");

/// Measure a skill on generated episodes: what `arbor eval` takes as its subcommand.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum What {
    /// Navigation among moving people: success, collisions, path ratio, Hall-zone intrusions
    Nav(NavArgs),
    /// The people tracker against the simulator's truth: CLEAR-MOT's MOTA, MOTP, id switches
    ///
    /// The world's people are replaced by `--people` wanderers and the robot patrols among
    /// them, tracking from its camera and laser. Ends with the line
    /// `mota: 0.xxx motp: 0.xxx id_switches: N (F frames)`.
    Tracking(TrackingArgs),
    /// Intent recognition on labelled sentences: precision, recall, confusion, accuracy
    ///
    /// Each FILE is a TSV with a header naming the columns `text` and `intent` (or
    /// `label`). Ends with the line `accuracy: 0.xxx (N sentences)`.
    Intents(IntentsArgs),
    /// The intention network on walks generated afresh: precision, recall, confusion, the
    /// hard pairs, the early-prediction curve
    ///
    /// Ends with the line `accuracy: 0.xxx (N windows)`, over windows of 32 frames.
    Intention(IntentionArgs),
    /// The corridor greeter mission on generated visits: did it greet the right people
    /// and nobody else?
    ///
    /// Three visitors an episode, each acting out an interaction drawn at random. Ends with
    /// the line `right: 0.xxx (N visitors)`.
    #[command(name = "corridor_greeter")]
    CorridorGreeter(GreeterArgs),
    /// Touch anticipation on the contact study's held-out participants: the per-horizon
    /// table, the contacts foreseen, the feints, the ablations
    ///
    /// Ends with the line `mcc_all: 0.xxx mcc_t1: 0.xxx (N steps)`.
    Contact(super::eval_contact::ContactArgs),
    /// The safe arm mission on generated approaches: touches foreseen in time, feints that
    /// made the arm fold for nothing
    ///
    /// One participant an episode, drawn as the contact study draws them. Ends with the
    /// line `anticipated: 0.xxx needless: 0.xxx (N episodes)`.
    #[command(name = "safe_arm")]
    SafeArm(SafeArmArgs),
    /// Where `approach` stops, against each simulated person's own comfort band, in the
    /// living room and the station: the learned model with and without profiles, and the
    /// fixed formula
    ///
    /// One person an episode, drawn from the proxemics study's population with the
    /// evaluation's seed. Ends with the line `in_band: 0.xxx too_close: 0.xxx intimate: N
    /// (N approaches)`.
    Approach(ApproachArgs),
    /// The goal HMM behind `estimate_goal` on trajectories tracked afresh in the living
    /// room: accuracy against the share of the walk observed, the confusion at half way
    ///
    /// Ends with the line `accuracy: 0.xxx (N trajectories)`, at 50 % observed.
    Goal(GoalArgs),
    /// The reshaping mission (examples/reshape) on generated visitors, beside a baseline
    /// that drives straight to the desired place and beside robots that stand still
    ///
    /// Each visitor comes in meaning to go to the coffee table or the bookshelf and meets
    /// each crew in turn; success is their reaching the work table within 120 s. Ends with
    /// the line `success: 0.xx baseline: 0.xx none: 0.xx (N episodes)`.
    Reshape(ReshapeArgs),
}

#[derive(Debug, Clone, clap::Args)]
pub struct ReshapeArgs {
    /// How many visitors (each meets all three crews)
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub episodes: u64,

    /// The seed of the visitors and their worlds (the mission was tuned on 2101;
    /// docs/SKILLS.md logs each read of another)
    #[arg(long, default_value_t = 2101)]
    pub seed: u64,

    /// Also run the example as it ships and draw it into this folder: `reshape_run.png`
    /// (the room and everyone's ways) and `reshape_timeline.png` (each robot's estimate
    /// of the visitor's intention over time, her mood, the robots' reads)
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
}

#[derive(Debug, Clone, clap::Args)]
pub struct GoalArgs {
    /// How many trajectories (a quarter to each intention)
    #[arg(long, default_value_t = 400)]
    pub episodes: usize,

    /// The seed of the people and their walks (training walks seed 1; docs/SKILLS.md logs
    /// each read of a held-out seed)
    #[arg(long, default_value_t = 9101)]
    pub seed: u64,

    /// The model to measure [default: the shipped skills/models/goal.safetensors]
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
}

#[derive(Debug, Clone, clap::Args)]
pub struct ApproachArgs {
    /// How many approaches (each is run once per model)
    #[arg(long, default_value_t = 60)]
    pub episodes: usize,

    /// The seed of the people and where they stand (8001 was the development seed, 9001
    /// and 9002 were each read once: docs/SKILLS.md)
    #[arg(long, default_value_t = 9002)]
    pub seed: u64,

    /// Also print one line per approach: where it stopped, the person's band, what the
    /// model said
    #[arg(long)]
    pub each: bool,
}

#[derive(Debug, Clone, clap::Args)]
pub struct SafeArmArgs {
    /// How many approaches, one participant each
    #[arg(long, default_value_t = 50)]
    pub episodes: usize,

    /// The seed of the participants (the contact study trains on seed 1)
    #[arg(long, default_value_t = 6001)]
    pub seed: u64,
}

#[derive(Debug, Clone, clap::Args)]
pub struct GreeterArgs {
    /// How many episodes of three visitors
    #[arg(long, default_value_t = 50)]
    pub episodes: usize,

    /// The seed of the visitors
    #[arg(long, default_value_t = 2001)]
    pub seed: u64,
}

#[derive(Debug, Clone, clap::Args)]
pub struct IntentionArgs {
    /// How many walks to generate (nine interactions a person)
    #[arg(long, default_value_t = 90)]
    pub episodes: usize,

    /// The seed of the people and their walks (training uses 1 unless told otherwise)
    #[arg(long, default_value_t = 1001)]
    pub seed: u64,

    /// Also measure people drawn outside the training ranges and a noisier camera
    #[arg(long)]
    pub shift: bool,

    /// Weights to measure [default: the shipped skills/models/intention.safetensors]
    #[arg(long, value_name = "FILE.safetensors")]
    pub model: Option<PathBuf>,

    /// Also draw the confusion matrix into this picture (`.png` or `.svg`)
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

#[derive(Debug, Clone, clap::Args)]
pub struct TrackingArgs {
    /// The world to track in [default: the built-in station hall, examples/station]
    #[arg(long, value_name = "WORLD.yaml")]
    pub world: Option<PathBuf>,

    /// Wandering people, replacing the world's own
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(0..=200))]
    pub people: u64,

    /// Simulated seconds to track for
    #[arg(long, default_value_t = 300.0)]
    pub seconds: f64,

    /// Seed of the people and the patrol
    #[arg(long, default_value_t = 1)]
    pub seed: u64,

    /// Frames per second
    #[arg(long, default_value_t = 10.0)]
    pub hz: f64,

    /// A track this near a person (metres) can be theirs
    #[arg(long, default_value_t = 0.5)]
    pub threshold: f64,

    /// The robot stands at its start instead of patrolling
    #[arg(long)]
    pub still: bool,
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

    /// Also print the reliability table (expected calibration error) and accuracy
    /// against coverage for thresholds from 0 to 0.9, to choose a `min_confidence`
    #[arg(long)]
    pub calibration: bool,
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

    /// People walk as if the robot were not there (CrowdNav's "invisible robot")
    ///
    /// They neither step aside nor stop for it, and walk into it: avoiding them is the
    /// robot's job alone. A world file can say so too (`people_ignore_robot: true`).
    #[arg(long)]
    pub people_ignore_robot: bool,

    /// Print only the summary line
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(what: &What) -> ExitCode {
    match what {
        What::Nav(nav) => run_nav(nav),
        What::Tracking(tracking) => run_tracking(tracking),
        What::Intents(intents) => run_intents(intents),
        What::Intention(intention) => run_intention(intention),
        What::CorridorGreeter(greeter) => run_greeter(greeter),
        What::Contact(contact) => super::eval_contact::run(contact),
        What::SafeArm(args) => run_safe_arm(args),
        What::Approach(args) => run_approach(args),
        What::Goal(args) => run_goal(args),
        What::Reshape(args) => run_reshape(args),
    }
}

/// Sentences classified between two steps of the progress bar.
const EVAL_BATCH: usize = 128;

/// The shipped test files are spent on purpose only: a read is said, so that it is logged.
const TEST_SPLIT_NOTE: &str =
    "note: this is the shipped test split; read it to report, never to tune, and log the read \
                               in docs/SKILLS.md (\"Reads of the test files\")\n";

fn run_intents(args: &IntentsArgs) -> ExitCode {
    let mut examples = Vec::new();
    let test_splits: Vec<Vec<intent_data::Example>> =
        intent_data::TEST_SPLITS.iter().filter_map(|name| intent_data::builtin_split(name).ok()).collect();
    for file in &args.files {
        match intent_data::read_file(file) {
            Ok(read) => {
                if test_splits.contains(&read) {
                    eprint_str(&format!("{}: {TEST_SPLIT_NOTE}", file.display()));
                }
                examples.extend(read)
            }
            Err(err) => {
                eprint_str(&format!("error: {err}\n"));
                return ExitCode::from(2);
            }
        }
    }
    let model = match load_intent_model(args.backend.map(BackendArg::backend), args.model.as_deref()) {
        Ok(model) => model,
        Err(err) => {
            eprint_str(&error_report(&err, None));
            return ExitCode::from(2);
        }
    };
    let texts: Vec<&str> = examples.iter().map(|e| e.text.as_str()).collect();
    // in batches, so that a bar can count a long file's sentences
    let bar = crate::output::progress(texts.len(), "sentences");
    let mut probabilities = Vec::with_capacity(texts.len());
    for batch in texts.chunks(EVAL_BATCH) {
        match model.probabilities(batch) {
            Ok(rows) => probabilities.extend(rows),
            Err(why) => {
                bar.finish_and_clear();
                eprint_str(&format!("error: the model failed: {why}\n"));
                return ExitCode::from(2);
            }
        }
        bar.inc(batch.len() as u64);
    }
    bar.finish_and_clear();
    let threshold = model.threshold();
    let predicted = Intent::decide_all(&probabilities, threshold);
    let evaluation = Evaluation::new(&examples, &predicted);
    let calibration = match args.calibration {
        true => format!("{}\n", Calibration::new(&examples, &probabilities, threshold).render()),
        false => String::new(),
    };
    print_str(&format!(
        "backend: {} (unknown below {threshold:.3})\n\n{calibration}{}",
        model.backend().name(),
        evaluation.render(args.mistakes)
    ));
    ExitCode::SUCCESS
}

/// Why the model to measure did not load.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("cannot read `{}`: {source}", .path.display())]
    Unreadable { path: PathBuf, source: std::io::Error },
    /// The weights file is not the built-in model's.
    #[error("`{}`: {fault}", .path.display())]
    NotBuiltinWeights { path: PathBuf, fault: IntentError },
    #[error(transparent)]
    Model(#[from] IntentError),
}

/// The model to measure: weights from `weights` for `backend` (builtin when unnamed), the
/// shipped model of `backend`, or the preferred one.
fn load_intent_model(backend: Option<Backend>, weights: Option<&Path>) -> Result<Arc<dyn IntentModel>, ModelError> {
    let read =
        |path: &Path| std::fs::read(path).map_err(|source| ModelError::Unreadable { path: path.to_owned(), source });
    match (backend, weights) {
        (Some(Backend::Minilm), Some(path)) => Ok(intent::minilm_with_head(&read(path)?)?),
        (Some(Backend::Builtin) | None, Some(path)) => {
            let model = BuiltinModel::from_bytes(&read(path)?)
                .map_err(|fault| ModelError::NotBuiltinWeights { path: path.to_owned(), fault })?;
            Ok(Arc::new(model))
        }
        (Some(backend), None) => Ok(intent::load(backend)?),
        (None, None) => Ok(intent::load_preferred().map(|(model, _)| model)?),
    }
}

/// The world named by `--world`, or the built-in station hall; a world that does not load
/// is reported on stderr and ends the command with exit code 2.
fn load_world(world: Option<&Path>) -> Result<sim::Scenario, ExitCode> {
    let loaded = match world {
        Some(path) => crate::world_file::load(path).map_err(|err| err.render(Style::for_stderr())),
        None => sim::load::parse_world(STATION, Path::new("examples/station/world.yaml"))
            .map_err(|err| format!("error: the built-in station world does not load: {:?}\n", err.diagnostics)),
    };
    loaded.map_err(|report| {
        eprint_str(&report);
        ExitCode::from(2)
    })
}

fn run_greeter(args: &GreeterArgs) -> ExitCode {
    print_str(&format!(
        "running the corridor greeter on {} episodes of 3 visitors (seed {}) …\n",
        args.episodes, args.seed
    ));
    match crate::greeter_eval::evaluate(args.episodes, args.seed) {
        // a generated world that does not load says why, each problem in full
        Err(crate::greeter_eval::GreeterEvalError::Mission(err)) => {
            eprint_str(&err.render(Style::PLAIN));
            ExitCode::from(2)
        }
        report => print_report(report.map(|report| report.render())),
    }
}

fn run_safe_arm(args: &SafeArmArgs) -> ExitCode {
    print_str(&format!("running the safe arm on {} approaches (seed {}) …\n", args.episodes, args.seed));
    match crate::safe_arm_eval::evaluate(args.episodes, args.seed) {
        Err(crate::safe_arm_eval::SafeArmEvalError::Mission(err)) => {
            eprint_str(&err.render(Style::PLAIN));
            ExitCode::from(2)
        }
        report => print_report(report.map(|episodes| crate::safe_arm_eval::render(&episodes, args.seed))),
    }
}

fn run_approach(args: &ApproachArgs) -> ExitCode {
    print_str(&format!("running approach on {} people, four ways (seed {}) …\n", args.episodes, args.seed));
    match crate::approach_eval::evaluate(args.episodes, args.seed) {
        Err(crate::approach_eval::ApproachEvalError::Episode(crate::mission::generated::EpisodeError::Mission(
            err,
        ))) => {
            eprint_str(&err.render(Style::PLAIN));
            ExitCode::from(2)
        }
        report => print_report(report.map(|report| {
            let each = if args.each { crate::approach_eval::render_each(&report) } else { String::new() };
            each + crate::approach_eval::render(&report).as_str()
        })),
    }
}

fn run_goal(args: &GoalArgs) -> ExitCode {
    let model = match &args.model {
        None => skills::goal::shipped().map(|m| (*m).clone()),
        Some(path) => std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", shown(path))).and_then(|bytes| {
            skills::goal::model::GoalModel::from_bytes(&bytes).map_err(|e| format!("{}: {e}", shown(path)))
        }),
    };
    let model = match model {
        Ok(model) => model,
        Err(err) => {
            eprint_str(&format!("error: {err}\n"));
            return ExitCode::from(2);
        }
    };
    eprint_str(&format!("walking {} trajectories in the living room (seed {}) …\n", args.episodes, args.seed));
    print_report(
        crate::goal_data::generate(args.episodes, args.seed, |_| ())
            .map_err(|e| e.to_string())
            .and_then(|episodes| crate::goal_eval::evaluate(&model, &episodes).map_err(|e| e.to_string()))
            .map(|evaluation| crate::goal_eval::render(&evaluation)),
    )
}

fn run_reshape(args: &ReshapeArgs) -> ExitCode {
    if let Some(dir) = &args.plot {
        if let Err(err) = plot_reshape(dir) {
            eprint_str(&format!("error: {err}\n"));
            return ExitCode::from(2);
        }
    }
    eprint_str(&format!(
        "running {} visitors in the living room, each with the reshaping robots, the baseline and still robots (seed {}) …\n",
        args.episodes, args.seed
    ));
    match crate::reshape_eval::evaluate(args.episodes as usize, args.seed) {
        Err(crate::reshape_eval::ReshapeEvalError::Mission(err)) => {
            eprint_str(&err.render(Style::PLAIN));
            ExitCode::from(2)
        }
        report => print_report(report.map(|report| report.render())),
    }
}

/// The example's own run drawn into `dir`: the room, and the timeline.
fn plot_reshape(dir: &Path) -> Result<(), String> {
    if !dir.is_dir() {
        return Err(format!("`--plot {}` should be a folder that exists", shown(dir)));
    }
    let (trace, end) = crate::reshape_eval::example_run().map_err(|e| e.to_string())?;
    let run = dir.join("reshape_run.png");
    let options = sim::render::RenderOptions::default();
    picture::write(&run, &end.scenario, &end.recording, &options, picture::Format::Png).map_err(|e| e.render())?;
    let timeline = crate::reshape_plot::Timeline::read(&trace);
    let title = format!("examples/reshape: {}", end.world_line.split(';').next().unwrap_or("a run"));
    let path = dir.join("reshape_timeline.png");
    plot::write(&path, &timeline.plot(&title), picture::Format::Png).map_err(|e| e.render())?;
    eprint_str(&format!("wrote {} and {}\n", shown(&run), shown(&path)));
    Ok(())
}

/// A report printed, or the error that stopped it: exit 0 or 2.
fn print_report(report: Result<String, impl std::fmt::Display>) -> ExitCode {
    match report {
        Ok(text) => {
            print_str(&text);
            ExitCode::SUCCESS
        }
        Err(err) => {
            eprint_str(&format!("error: {err}\n"));
            ExitCode::from(2)
        }
    }
}

fn run_intention(args: &IntentionArgs) -> ExitCode {
    // a picture that cannot be written is said before minutes of walks, not after
    let plot = match picture::plot_destination(args.plot.as_deref()) {
        Ok(plot) => plot,
        Err(err) => {
            eprint_str(&err.render());
            return ExitCode::from(2);
        }
    };
    let model = match &args.model {
        Some(path) => std::fs::read(path)
            .map_err(|e| format!("cannot read {}: {e}", shown(path)))
            .and_then(|bytes| IntentionModel::from_bytes(&bytes).map_err(|e| format!("{}: {e}", shown(path))))
            .map(Arc::new),
        None => skills::intention::predict_intention::shipped(),
    };
    let model = match model {
        Ok(model) => model,
        Err(why) => {
            eprint_str(&format!("error: {why}\n"));
            return ExitCode::from(2);
        }
    };
    let options = DataOptions { episodes: args.episodes, seed: args.seed, ..Default::default() };
    print_str(&format!(
        "generating {} walks (seed {}){} …\n",
        args.episodes,
        args.seed,
        if args.shift { " and as many by shifted people" } else { "" }
    ));
    let report = match intention_eval::evaluate(&model, &options, args.shift) {
        Ok(report) => report,
        Err(err) => return print_report(Err(err)),
    };
    if let Some((path, format)) = plot {
        let title = format!(
            "predict_intention: {} windows of {} walks (seed {})",
            report.confusion.total(),
            report.walks,
            report.seed
        );
        let plot = confusion_plot::ConfusionPlot { confusion: &report.confusion, title: &title };
        if let Err(err) = plot::write(path, &plot, format) {
            // the minutes of measuring are not lost with the picture
            print_str(&report.render());
            eprint_str(&err.render());
            return ExitCode::from(2);
        }
        print_str(&format!("wrote the confusion matrix to {}\n", shown(path)));
    }
    print_report(Ok::<_, std::convert::Infallible>(report.render()))
}

fn run_tracking(args: &TrackingArgs) -> ExitCode {
    if !(args.threshold.is_finite() && args.threshold > 0.0) {
        eprint_str(&format!("error: `--threshold` must be a distance above 0 m, found {}\n", args.threshold));
        return ExitCode::from(2);
    }
    let scenario = match load_world(args.world.as_deref()) {
        Ok(scenario) => scenario,
        Err(exit) => return exit,
    };
    let options = TrackingOptions {
        seconds: args.seconds,
        people: args.people as usize,
        seed: args.seed,
        hz: args.hz,
        threshold: args.threshold,
        patrol: !args.still,
    };
    print_str(&format!(
        "tracking: {}, {} people, {:.0} s at {} Hz, seed {}, the robot {}; a track within {:.2} m matches\n",
        scenario.name,
        options.people,
        options.seconds,
        options.hz,
        options.seed,
        if options.patrol { "patrols" } else { "stands still" },
        options.threshold
    ));
    match tracking_eval::evaluate(scenario, &options) {
        Ok(report) => {
            print_str(&report.render());
            ExitCode::SUCCESS
        }
        Err(err) => {
            eprint_str(&error_report(&err, None));
            ExitCode::from(2)
        }
    }
}

fn run_nav(args: &NavArgs) -> ExitCode {
    if !(args.hz.is_finite() && args.hz >= 1.0 && args.hz <= 100.0) {
        eprint_str("error: `--hz` must be from 1 to 100 control steps per second\n");
        return ExitCode::from(2);
    }
    let scenario = match load_world(args.world.as_deref()) {
        Ok(scenario) => scenario,
        Err(exit) => return exit,
    };
    let options = EvalOptions {
        episodes: args.episodes as usize,
        seed: args.seed,
        people: args.people as usize,
        hz: args.hz,
        // the world file may say so too
        people_ignore_robot: args.people_ignore_robot || scenario.people_ignore_robot,
    };
    if !args.quiet {
        if options.people_ignore_robot {
            print_str("people ignore the robot (an invisible robot, as CrowdNav evaluates it)\n");
        }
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
        Err(err) => {
            eprint_str(&error_report(&err, None));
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
