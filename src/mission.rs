//! A mission: a tree ticked against a simulated world.
//!
//! `arbor run MISSION_DIR` reads `mission.tree` and `world.yaml` from the folder, puts the
//! world behind the skills' `Robot` seam, and alternates: one tick of the tree, then the
//! world's physics steps up to the next tick (the tree at `--hz`, physics at the world's
//! own rate). The trace interleaves the tree's events with the world's (a person appears,
//! speaks, touches), and each skill's completion carries the robot's pose.

use std::path::{Path, PathBuf};
use std::sync::mpsc::Receiver;
use std::sync::{Arc, Mutex, MutexGuard};

use runtime::run::{RunOptions, RunSummary};
use runtime::{EventKind, NodeId, Registry, Status, TraceMode, Tree};
use sim::scenario::Command;
use sim::state::Event as WorldEvent;
use sim::{Recording, Scenario, World};
use skills::perception::Perception;

use crate::output::shown;
use crate::report::Style;
use crate::robot::WorldRobot;

/// Seconds between the poses a mission's picture is drawn from.
const SAMPLE_INTERVAL: f64 = 0.1;

/// The two files of a mission.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mission {
    /// The folder imports are resolved in.
    pub root: PathBuf,
    /// The tree's file name within `root`.
    pub tree: String,
    pub world: PathBuf,
}

impl Mission {
    /// The mission `path` names: a folder with `mission.tree` (and `world.yaml`, unless
    /// `world` is given), or a `.tree` file run against `world`. `None` for a `.tree` file
    /// without a world: a run without the simulator.
    pub fn find(path: &Path, world: Option<&Path>) -> Result<Option<Mission>, String> {
        if path.is_dir() {
            let tree = path.join("mission.tree");
            if !tree.is_file() {
                return Err(format!(
                    "error: no `mission.tree` in `{}`\n  = hint: a mission folder holds `mission.tree` and `world.yaml`; or run a `.tree` file\n",
                    shown(path)
                ));
            }
            let world = match world {
                Some(world) => world.to_owned(),
                None => {
                    let world = path.join("world.yaml");
                    if !world.is_file() {
                        return Err(format!(
                            "error: no `world.yaml` in `{}`\n  = hint: add one, or name a world with `--world WORLD.yaml`\n",
                            shown(path)
                        ));
                    }
                    world
                }
            };
            return Ok(Some(Mission { root: path.to_owned(), tree: "mission.tree".to_owned(), world }));
        }
        let Some(world) = world else { return Ok(None) };
        let root = match path.parent() {
            Some(parent) if !parent.as_os_str().is_empty() => parent.to_owned(),
            Some(_) | None => PathBuf::from("."),
        };
        let tree = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        Ok(Some(Mission { root, tree, world: world.to_owned() }))
    }
}

/// What a mission is set up with, beyond its files.
#[derive(Debug, Clone, Default)]
pub struct Setup {
    /// Instead of the world's own seed.
    pub seed: Option<u64>,
    /// The face database to use in place, instead of a scratch copy of the world's.
    pub faces: Option<PathBuf>,
    /// The intent backend; `None`: the sentence encoder when installed, else the built-in.
    pub intents: Option<skills::dialogue::intent::Backend>,
    /// Test doubles in place of skills (`--mock RULES.yaml`).
    pub mocks: Option<Arc<runtime::mock::Mocks>>,
}

/// How a mission runs and what it prints.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionOptions {
    pub run: RunOptions,
    /// Instead of the world's own seed.
    pub seed: Option<u64>,
    pub trace: Trace,
}

/// What the trace shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trace {
    Text,
    Json,
    /// Only what the robot and people say, and faults.
    Dialogue,
}

/// How a mission ended.
pub struct MissionEnd {
    pub summary: RunSummary,
    /// The run, for pictures.
    pub recording: Recording,
    pub scenario: Scenario,
    /// The summary line of the world: where the robot ended, how far it went.
    pub world_line: String,
}

/// A mission ready to run: the compiled tree and the world behind it.
pub struct Prepared {
    tree: Tree,
    world: Arc<Mutex<WorldRobot>>,
    /// The skills' people tracker, fed every tick.
    perception: Arc<Perception>,
    /// The world file's scripted robot commands, which a mission does not carry out.
    pub ignored_commands: usize,
    /// Which intent model `classify_intent` uses, when the tree calls it.
    pub intent_backend: Option<String>,
    /// The run's copy of the world's face database, removed when the run ends.
    scratch: Option<ScratchFaces>,
}

/// A copy of a face database in a fresh temporary folder, removed on drop.
pub(crate) struct ScratchFaces {
    /// The world's database, as the world file names it.
    original: PathBuf,
    /// The copy: the same file name in the temporary folder (which may not exist yet, as
    /// the original need not).
    path: PathBuf,
    dir: PathBuf,
}

impl ScratchFaces {
    fn copy_of(original: &Path) -> std::io::Result<ScratchFaces> {
        let name = original.file_name().map_or_else(|| "faces.yaml".into(), |n| n.to_owned());
        let mut attempt = 0u32;
        let dir = loop {
            let dir = std::env::temp_dir().join(format!("arbor-faces-{}-{attempt}", std::process::id()));
            match std::fs::create_dir(&dir) {
                Ok(()) => break dir,
                Err(err) if err.kind() == std::io::ErrorKind::AlreadyExists && attempt < 1000 => attempt += 1,
                Err(err) => return Err(err),
            }
        };
        let path = dir.join(name);
        if original.is_file() {
            if let Err(err) = std::fs::copy(original, &path) {
                let _ = std::fs::remove_dir_all(&dir);
                return Err(err);
            }
        }
        Ok(ScratchFaces { original: original.to_owned(), path, dir })
    }
}

impl Drop for ScratchFaces {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

impl Prepared {
    /// When the run works on a copy of the world's face database: a line saying so.
    pub fn faces_note(&self) -> Option<String> {
        self.scratch.as_ref().map(|scratch| {
            format!(
                "faces: enrolments go to a scratch copy of `{}` (`--faces FILE` keeps them)",
                shown(&scratch.original)
            )
        })
    }
}

/// Loads the world and the tree, registering the skills over the world.
///
/// The face database is `faces` when given, read and written in place. Otherwise it is a
/// scratch copy of the world's, so that a run's enrolments do not change the next run
/// (`Prepared::faces_note` says so).
pub fn prepare(mission: &Mission, setup: &Setup, style: Style) -> Result<Prepared, String> {
    let OpenWorld { world, registry, intents, perception, scratch, ignored_commands } =
        open_world(&mission.world, setup, style)?;
    let mut tree =
        crate::commands::run::prepare_in(&mission.root, &shown(&mission.root), &mission.tree, &registry, style)
            .map_err(|not_ready| not_ready.report)?;
    // `clock.hh_mm` reads the world's clock
    tree.set_start_of_day(lock(&world).world().time_of_day());
    // a `classify_intent` that a mock rule replaces needs no model
    let mocked = |id: NodeId| {
        registry.mocks().is_some_and(|mocks| mocks.rules().any(|r| r.matches("classify_intent", &tree.path(id))))
    };
    let uses_intents = (0..tree.node_count())
        .map(|i| NodeId(i as u32))
        .any(|id| tree.skill_name(id) == Some("classify_intent") && !mocked(id));
    // loads the model the tree's `classify_intent` nodes will use, and says which
    let intent_backend = match (uses_intents, setup.intents) {
        (true, None) => Some(intents.note()),
        (true, Some(backend)) => Some(format!("intents: the {} model (--intents)", backend.name())),
        (false, _) => None,
    };
    Ok(Prepared { tree, world, perception, ignored_commands, intent_backend, scratch })
}

/// A world loaded from its file, behind the skills' `Robot` seam, and the skills over it.
pub(crate) struct OpenWorld {
    pub world: Arc<Mutex<WorldRobot>>,
    /// Every skill, the robot's bound to `world`.
    pub registry: Registry,
    /// The model `classify_intent` uses.
    pub intents: Arc<skills::dialogue::classify_intent::SharedModel>,
    /// The people tracker the skills read, to be fed each sensor frame.
    pub perception: Arc<Perception>,
    /// The run's copy of the world's face database, removed on drop.
    pub scratch: Option<ScratchFaces>,
    /// The world file's scripted robot commands, which a tree run does not carry out.
    pub ignored_commands: usize,
}

/// Loads the world file `path` with `setup`'s seed and face database, and registers
/// the skills over it. Without `setup.faces`, enrolments go to a scratch copy of the
/// world's face database.
pub(crate) fn open_world(path: &Path, setup: &Setup, style: Style) -> Result<OpenWorld, String> {
    let mut scenario = crate::commands::sim::load(path, style)?;
    if let Some(seed) = setup.seed {
        scenario.seed = seed;
    }
    let mut scratch = None;
    match (setup.faces.as_deref(), &scenario.face_db) {
        (Some(faces), _) => scenario.face_db = Some(faces.to_owned()),
        (None, Some(world_faces)) => {
            let copy = ScratchFaces::copy_of(world_faces)
                .map_err(|why| format!("error: cannot make a scratch copy of the face database: {why}\n"))?;
            scenario.face_db = Some(copy.path.clone());
            scratch = Some(copy);
        }
        (None, None) => {}
    }
    let ignored_commands = scenario.commands.len();
    let mut world = World::new(scenario);
    // people who are there from the start are there for the first tick
    world.admit_people();
    let robot =
        WorldRobot::new(world).map_err(|err| format!("error: the world's map is too large to plan on: {err}\n"))?;
    let (world, shared) = robot.shared();
    let mut registry = Registry::new();
    skills::register_all(&mut registry);
    let intents = skills::register_intents(&mut registry, setup.intents);
    let perception = skills::register_robot(&mut registry, shared);
    if let Some(mocks) = &setup.mocks {
        registry.set_mocks(Arc::clone(mocks));
    }
    Ok(OpenWorld { world, registry, intents, perception, scratch, ignored_commands })
}

pub(crate) fn lock(world: &Mutex<WorldRobot>) -> MutexGuard<'_, WorldRobot> {
    world.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

impl Prepared {
    /// Runs the mission, handing each trace line to `out` as it happens.
    pub fn run(self, options: &MissionOptions, out: impl FnMut(&str)) -> MissionEnd {
        self.run_with_input(options, None, out)
    }

    /// Runs the mission; with `typed`, in real time, each line received from it said by the
    /// person nearest the robot (`arbor run --interactive`).
    pub fn run_with_input(
        mut self,
        options: &MissionOptions,
        typed: Option<Receiver<String>>,
        mut out: impl FnMut(&str),
    ) -> MissionEnd {
        // only `--interactive` reads it, to keep to the wall clock so that a person typing
        // can answer in time; a run without typed input never looks at it
        #[allow(clippy::disallowed_methods, reason = "pacing a run to a person, not a result")]
        let started = std::time::Instant::now();
        let tree = &mut self.tree;
        tree.set_trace(if options.trace == Trace::Dialogue { TraceMode::Off } else { TraceMode::On });
        let world = Arc::clone(&self.world);
        let perception = Arc::clone(&self.perception);
        let mut recording = Recording { interval: SAMPLE_INTERVAL, samples: Vec::new(), events: Vec::new() };
        recording.samples.push(lock(&world).world().sample());
        let mut next_sample = SAMPLE_INTERVAL;
        let mut shown_events = 0;
        let trace = options.trace;
        let summary = runtime::run::run_with(
            tree,
            &options.run,
            |tree, events| {
                let mut robot = lock(&world);
                // what happened in the world since the last tick came before this tick
                let mut text = world_lines(robot.world(), &mut shown_events, trace);
                for event in &events {
                    if let EventKind::Say(line) = &event.kind {
                        // people hear the robot and may answer
                        robot.world_mut().apply(&Command::Say(line.clone()));
                    }
                    if let Some(line) = tree_line(tree, event, &robot, trace) {
                        text.push_str(&line);
                        text.push('\n');
                    }
                }
                if !text.is_empty() {
                    out(&text);
                }
            },
            |next_tick| {
                let mut robot = lock(&world);
                let world = robot.world_mut();
                if let Some(typed) = &typed {
                    // keep to the wall clock, so that a person can answer in time
                    let ahead = next_tick.as_secs_f64() - started.elapsed().as_secs_f64();
                    if ahead > 0.0 {
                        std::thread::sleep(std::time::Duration::from_secs_f64(ahead));
                    }
                    while let Ok(line) = typed.try_recv() {
                        let line = line.trim();
                        if line.is_empty() {
                            continue;
                        }
                        let said = world.nearest_person().is_some_and(|person| world.say_as(person, line));
                        if !said {
                            crate::output::eprint_str("note: nobody is near the robot to say that\n");
                        }
                    }
                }
                let until = next_tick.as_secs_f64() - world.dt() * 0.5;
                // The world's scripted `commands` are for `arbor sim`; here the tree drives.
                while world.time() < until {
                    world.step();
                    if world.time() + 1e-9 >= next_sample {
                        recording.samples.push(world.sample());
                        next_sample += SAMPLE_INTERVAL;
                    }
                }
                // the tracker sees every tick's frame, whether or not a skill looks
                perception.update(&*robot);
            },
        );
        let robot = lock(&self.world);
        let world = robot.world();
        recording.samples.push(world.sample());
        recording.events = world.events().to_vec();
        let tail = world_lines(world, &mut shown_events, trace);
        if !tail.is_empty() {
            out(&tail);
        }
        MissionEnd {
            summary,
            world_line: world_summary(world, &recording),
            scenario: world.scenario().clone(),
            recording,
        }
    }
}

/// A tree event as a trace line; a skill's completion carries the robot's pose.
pub(crate) fn tree_line(tree: &Tree, event: &runtime::Event, robot: &WorldRobot, trace: Trace) -> Option<String> {
    let finished = matches!(event.kind, EventKind::Status { to: Status::Success | Status::Failure, .. })
        && tree.skill_name(event.node).is_some();
    let pose = robot.world().robot().pose;
    match trace {
        Trace::Text => {
            let mut line = tree.format_event(event);
            if finished {
                line.push_str(&format!(
                    " at ({:.2}, {:.2}, {:.0}°)",
                    pose.position.x,
                    pose.position.y,
                    pose.heading.to_degrees()
                ));
            }
            Some(line)
        }
        Trace::Json => {
            let mut value = tree.event_json(event);
            if let (true, Some(object)) = (finished, value.as_object_mut()) {
                object.insert("pose".into(), serde_json::json!([pose.position.x, pose.position.y, pose.heading]));
            }
            Some(value.to_string())
        }
        Trace::Dialogue => match &event.kind {
            EventKind::Say(text) => Some(format!("t={} robot: {text}", event.time)),
            EventKind::Fault(_) => Some(tree.format_event(event)),
            EventKind::Status { .. }
            | EventKind::Write { .. }
            | EventKind::Log(_)
            | EventKind::Failed(_)
            | EventKind::Mock(_) => None,
        },
    }
}

/// The world's events since the last call, as trace lines. What the robot said is
/// already in the tree's trace.
pub(crate) fn world_lines(world: &World, shown: &mut usize, trace: Trace) -> String {
    let mut text = String::new();
    for event in &world.events()[*shown..] {
        if matches!(event.event, WorldEvent::RobotSaid { .. }) {
            continue;
        }
        let time = runtime::Time::from_secs_f64(event.time);
        if trace == Trace::Dialogue {
            if let WorldEvent::Said { person, text: said } = &event.event {
                let name = world.people().get(*person).map_or("someone", |p| p.name.as_str());
                text.push_str(&format!("t={time} {name}: {said}\n"));
            }
            continue;
        }
        let line = world.event_line(event);
        let what = line.split_once("  ").map_or(line.as_str(), |(_, what)| what);
        match trace {
            Trace::Text | Trace::Dialogue => text.push_str(&format!("t={time} world {what}\n")),
            Trace::Json => {
                let value = serde_json::json!({"t": event.time, "event": "world", "text": what});
                text.push_str(&format!("{value}\n"));
            }
        }
    }
    *shown = world.events().len();
    text
}

/// `world: station seed 7, 61.2 s; robot at (20.00, 7.00, 90°), moved 42.3 m, 0 bumps`.
fn world_summary(world: &World, recording: &Recording) -> String {
    let pose = world.robot().pose;
    let travelled =
        recording.samples.windows(2).fold(0.0, |sum, w| sum + (w[1].robot.position - w[0].robot.position).norm());
    let bumps = world.events().iter().filter(|e| matches!(e.event, WorldEvent::Bumped)).count();
    format!(
        "world: {} seed {}, {:.1} s; robot at ({:.2}, {:.2}, {:.0}°), moved {:.1} m, {} bump{}",
        world.scenario().name,
        world.scenario().seed,
        world.time(),
        pose.position.x,
        pose.position.y,
        pose.heading.to_degrees(),
        travelled,
        bumps,
        if bumps == 1 { "" } else { "s" }
    )
}
