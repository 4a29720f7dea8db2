//! `arbor run FILE.tree | MISSION_DIR`: checks and compiles a program, then ticks tree
//! `main`, printing the trace. A `.tree` file alone runs with the built-in leaves and the
//! skills that need no simulator; a mission folder (`mission.tree` + `world.yaml`), or a
//! file with `--world`, runs against the simulator (`crate::mission`).
//!
//! Exit codes: 0 the root succeeded, 1 it failed, 3 it was still RUNNING when a limit
//! stopped it, 2 the program has errors, a file cannot be read, or a fault happened.

use std::path::PathBuf;
use std::process::ExitCode;

use runtime::run::{RunOptions, RunSummary, DEFAULT_MAX_TICKS};
use runtime::{Status, Time, TraceMode};

use crate::arg_values::{parse_duration, BackendArg};
use crate::mission::{self, Mission, MissionOptions, Trace};
use crate::mock_rules::MockRulesError;
use crate::output::{eprint_str, print_str, shown};
use crate::picture;
use crate::program::{self, EntryFile};
use crate::report::Style;

/// Run a program's `tree main` and print what happens.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// The program: a `.tree` file with a `tree main`, or a mission folder holding
    /// `mission.tree` and `world.yaml`
    #[arg(value_name = "FILE.tree|MISSION_DIR")]
    pub file: PathBuf,

    /// Run against this world instead of the mission folder's `world.yaml` (with a `.tree`
    /// file: run it against this world)
    #[arg(long, value_name = "WORLD.yaml")]
    pub world: Option<PathBuf>,

    /// Draw the run against the world into this picture: a `.svg` or `.png` file [default
    /// for a mission folder: `last_run.svg` in the folder]
    #[arg(long, value_name = "out.svg|out.png")]
    pub render: Option<PathBuf>,

    /// Draw no picture of a mission folder's run
    #[arg(long, conflicts_with = "render")]
    pub no_render: bool,

    /// Speak for the visitor: each line typed on stdin is said by the person nearest the
    /// robot, and the mission runs in real time; the trace is the dialogue (or JSON lines,
    /// with `--trace json`)
    #[arg(long)]
    pub interactive: bool,

    /// Width of the picture in pixels
    #[arg(long, default_value_t = 1400, value_parser = clap::value_parser!(u32).range(240..=8000))]
    pub width: u32,

    /// Stop after this many ticks [default: when the root finishes, at most 100000 ticks]
    #[arg(long, value_name = "N", conflicts_with = "until")]
    pub ticks: Option<u64>,

    /// Stop once this much simulated time has passed: `30s`, `500ms`, `2min`
    #[arg(long, value_name = "DURATION", value_parser = parse_duration)]
    pub until: Option<f64>,

    /// Ticks per simulated second
    #[arg(long, default_value_t = 10.0, value_parser = parse_hz)]
    pub hz: f64,

    /// Seed for the simulated world, instead of its own `seed` (people, sensor noise);
    /// without a world nothing is random, and it changes nothing
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,

    /// The face database to read and enrol into, kept after the run [default: a scratch
    /// copy of the world's `faces` file, so every run starts alike]
    #[arg(long, value_name = "FILE.yaml")]
    pub faces: Option<PathBuf>,

    /// The model behind `classify_intent` [default: the sentence encoder when installed
    /// (`arbor models install minilm`), else the built-in one]
    #[arg(long, value_enum)]
    pub intents: Option<BackendArg>,

    /// Replace skills by test doubles from this rules file (docs/TESTING.md): scripted
    /// statuses and outputs, every call recorded in the trace; a rule for a skill nobody
    /// declares declares it for the run
    #[arg(long, value_name = "RULES.yaml")]
    pub mock: Option<PathBuf>,

    /// What to print while running: the `story` (what is said, the world's events, each
    /// skill's outcome in one line), the full trace as `text` or `json` lines, or `none`
    /// (only what the robot and people say, and faults)
    #[arg(long, value_enum, default_value_t = TraceFormat::Story)]
    pub trace: TraceFormat,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TraceFormat {
    Story,
    Text,
    Json,
    None,
}

fn parse_hz(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(hz) if hz > 0.0 && hz <= 10_000.0 => Ok(hz),
        Ok(_) => Err("the tick rate must be above 0 and at most 10000 Hz".to_owned()),
        Err(_) => Err(format!("`{text}` is not a number")),
    }
}

pub fn run(args: &Args) -> ExitCode {
    match Mission::find(&args.file, args.world.as_deref()) {
        Ok(Some(mission)) => return run_mission(args, &mission),
        Ok(None) => {}
        Err(err) => {
            eprint_str(&err.render(Style::for_stderr()));
            return ExitCode::from(2);
        }
    }
    if let Some(render) = &args.render {
        eprint_str(&format!(
            "error: `--render {}` draws a run against a world\n  = hint: run a mission folder, or add `--world WORLD.yaml`\n",
            shown(render)
        ));
        return ExitCode::from(2);
    }
    if args.interactive {
        eprint_str("error: `--interactive` speaks for a person in a world\n  = hint: run a mission folder, or add `--world WORLD.yaml`\n");
        return ExitCode::from(2);
    }
    let mut registry = program::registry();
    match load_mocks(args) {
        Ok(Some(mocks)) => {
            for name in registry.set_mocks(mocks) {
                eprint_str(&format!("note: `{name}` is declared by a mock rule for this run\n"));
            }
        }
        Ok(None) => {}
        Err(err) => {
            eprint_str(&err.render());
            return ExitCode::from(2);
        }
    }
    let style = Style::for_stderr();
    let mut tree = match program::prepare(&EntryFile::at(&args.file), &registry, style) {
        Ok(tree) => tree,
        Err(err) => {
            eprint_str(&err.render(style));
            return ExitCode::from(2);
        }
    };
    warn_unmatched(registry.mocks(), args);
    tree.set_trace(if args.trace == TraceFormat::None { TraceMode::Off } else { TraceMode::On });
    let options = RunOptions { max_ticks: args.ticks, until: args.until.map(Time::from_secs_f64), hz: args.hz };
    let mut stdout_open = true;
    let summary = runtime::run::run(&mut tree, &options, |tree, events| {
        if !stdout_open || events.is_empty() {
            return;
        }
        let mut out = String::new();
        let story = match args.trace {
            TraceFormat::Story => Trace::Story,
            TraceFormat::Text | TraceFormat::Json | TraceFormat::None => Trace::Text,
        };
        let bound = crate::mission::skill_outcomes(tree, &events, story);
        for event in &events {
            match args.trace {
                TraceFormat::Text => {
                    out.push_str(&tree.format_event(event));
                    out.push('\n');
                }
                TraceFormat::Story => {
                    if let Some(line) = crate::mission::story_line(tree, event, None, &bound, None) {
                        out.push_str(&line);
                        out.push('\n');
                    }
                }
                TraceFormat::Json => {
                    out.push_str(&tree.event_json(event).to_string());
                    out.push('\n');
                }
                TraceFormat::None => match &event.kind {
                    runtime::EventKind::Say(text) => out.push_str(&format!("robot: {text}\n")),
                    runtime::EventKind::Fault(_) => eprint_str(&format!("{}\n", tree.format_event(event))),
                    runtime::EventKind::Status { .. }
                    | runtime::EventKind::Write { .. }
                    | runtime::EventKind::Log(_)
                    | runtime::EventKind::Failed(_)
                    | runtime::EventKind::Mock(_) => {}
                },
            }
        }
        stdout_open = print_str(&out);
    });
    finish(args, &summary)
}

/// The rules of `--mock`, read.
fn load_mocks(args: &Args) -> Result<Option<std::sync::Arc<runtime::mock::Mocks>>, MockRulesError> {
    let Some(rules) = &args.mock else { return Ok(None) };
    let rules = crate::mock_rules::load(rules)?;
    Ok(Some(std::sync::Arc::new(runtime::mock::Mocks::new(rules))))
}

/// A warning for each `--mock` rule that replaced no node.
fn warn_unmatched(mocks: Option<&std::sync::Arc<runtime::mock::Mocks>>, args: &Args) {
    let (Some(mocks), Some(rules)) = (mocks, &args.mock) else { return };
    for rule in mocks.unmatched() {
        eprint_str(&format!("warning: the mock rule for {} in `{}` matches no node\n", rule.describe(), shown(rules)));
    }
}

/// The picture of a mission folder's last run, in the folder.
pub const LAST_RUN: &str = "last_run.svg";

/// Runs a tree against a world: the trace, the world's summary line, the picture.
fn run_mission(args: &Args, mission: &Mission) -> ExitCode {
    let style = Style::for_stderr();
    // a mission folder's run is drawn unless asked not to: the picture is half of what
    // happened
    let render = match (&args.render, args.no_render || !args.file.is_dir()) {
        (Some(path), _) => Some(path.clone()),
        (None, false) => Some(mission.root.join(LAST_RUN)),
        (None, true) => None,
    };
    let format = match render.as_deref().map(picture::Format::of).transpose() {
        Ok(format) => format,
        Err(err) => {
            eprint_str(&err.render());
            return ExitCode::from(2);
        }
    };
    let mocks = match load_mocks(args) {
        Ok(mocks) => mocks,
        Err(err) => {
            eprint_str(&err.render());
            return ExitCode::from(2);
        }
    };
    let setup = mission::Setup {
        seed: args.seed,
        faces: args.faces.clone(),
        intents: args.intents.map(BackendArg::backend),
        mocks: mocks.clone(),
    };
    let prepared = match mission::prepare(mission, &setup, style) {
        Ok(prepared) => prepared,
        Err(err) => {
            eprint_str(&err.render(style));
            return ExitCode::from(2);
        }
    };
    warn_unmatched(mocks.as_ref(), args);
    if prepared.ignored_commands > 0 {
        eprint_str(&format!(
            "note: the world's {} scripted robot command{} ignored (they are for `arbor sim`): the tree drives the robot\n",
            prepared.ignored_commands,
            if prepared.ignored_commands == 1 { " is" } else { "s are" }
        ));
    }
    for note in prepared.intent_backend.iter().cloned().chain(prepared.faces_note()) {
        eprint_str(&format!("note: {note}\n"));
    }
    // typing with every status change scrolling past is no conversation
    let trace = match (args.trace, args.interactive) {
        (TraceFormat::Json, _) => Trace::Json,
        (TraceFormat::Story | TraceFormat::Text | TraceFormat::None, true) | (TraceFormat::None, false) => {
            Trace::Dialogue
        }
        (TraceFormat::Text, false) => Trace::Text,
        (TraceFormat::Story, false) => Trace::Story,
    };
    let typed = args.interactive.then(|| {
        eprint_str("note: interactive: type what the visitor nearest the robot says, one line at a time\n");
        let (send, receive) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in std::io::stdin().lines() {
                let Ok(line) = line else { break };
                if send.send(line).is_err() {
                    break;
                }
            }
        });
        receive
    });
    let options = MissionOptions {
        run: RunOptions { max_ticks: args.ticks, until: args.until.map(Time::from_secs_f64), hz: args.hz },
        seed: args.seed,
        trace,
    };
    let mut stdout_open = true;
    let end = prepared.run_with_input(&options, typed, |text| {
        if stdout_open {
            stdout_open = print_str(text);
        }
    });
    if args.trace != TraceFormat::Json {
        print_str(&format!("{}\n", end.world_line));
    }
    if let (Some(path), Some(format)) = (&render, format) {
        let options = sim::render::RenderOptions { width_px: args.width, ..sim::render::RenderOptions::default() };
        match picture::write(path, &end.scenario, &end.recording, &options, format) {
            Ok(()) => eprint_str(&format!("wrote {}\n", shown(path))),
            Err(err) => {
                eprint_str(&err.render());
                return ExitCode::from(2);
            }
        }
    }
    finish(args, &end.summary)
}

/// Prints the summary and says why a run that still runs stopped; the exit code.
fn finish(args: &Args, summary: &RunSummary) -> ExitCode {
    match args.trace {
        TraceFormat::Json => {
            let line = serde_json::json!({
                "summary": {
                    "ticks": summary.ticks,
                    "status": summary.status.name(),
                    "time": summary.time.as_secs_f64(),
                    "faults": summary.faults,
                }
            });
            print_str(&format!("{line}\n"));
        }
        TraceFormat::Story | TraceFormat::Text | TraceFormat::None => {
            print_str(&format!("{}\n", summary.line()));
        }
    }
    if summary.status == Status::Running {
        let limit = match (args.ticks, args.until) {
            (Some(n), _) => format!("--ticks {n}"),
            (None, Some(_)) => "--until".to_owned(),
            (None, None) => format!("the default limit of {DEFAULT_MAX_TICKS} ticks (set --ticks or --until)"),
        };
        eprint_str(&format!(
            "note: `main` is still RUNNING after {} ticks ({}); stopped by {limit}, and everything running was halted\n",
            summary.ticks, summary.time
        ));
    }
    if summary.faults > 0 {
        eprint_str(&format!(
            "error: {} fault{} during the run (see the `fault:` lines)\n",
            summary.faults,
            if summary.faults == 1 { "" } else { "s" }
        ));
        return ExitCode::from(2);
    }
    ExitCode::from(match summary.status {
        Status::Success => 0,
        Status::Failure => 1,
        Status::Running | Status::Idle => 3,
    })
}
