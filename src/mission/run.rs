//! A prepared mission ticked: the tree at its rate, the world's physics stepped between
//! ticks, and the trace lines of both.

use std::sync::mpsc::Receiver;
use std::sync::{Arc, Mutex};

use runtime::run::{RunOptions, RunSummary};
use runtime::{EventKind, Status, TraceMode, Tree};
use sim::scenario::Command;
use sim::state::Event as WorldEvent;
use sim::{Recording, Scenario, World};
use skills::perception::Perception;

use super::{lock, Prepared, Robots};
use crate::robot::WorldRobot;

/// Seconds between the poses a mission's picture is drawn from.
const SAMPLE_INTERVAL: f64 = 0.1;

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

impl Prepared {
    /// Runs the mission, handing each trace line to `out` as it happens.
    pub fn run(self, options: &MissionOptions, out: impl FnMut(&str)) -> MissionEnd {
        self.run_with_input(options, None, out)
    }

    /// Runs the mission; with `typed`, in real time, each line received from it said by the
    /// person nearest the (first) robot (`arbor run --interactive`).
    pub fn run_with_input(
        self,
        options: &MissionOptions,
        typed: Option<Receiver<String>>,
        out: impl FnMut(&str),
    ) -> MissionEnd {
        // the scratch face database lasts as long as the run
        let Prepared { robots, world, scratch: _scratch, .. } = self;
        match robots {
            Robots::One { mut tree, perception } => run_one(&mut tree, &world, &perception, options, typed, out),
            Robots::Several { mut trees, crew } => run_several(&mut trees, &crew, &world, options, typed, out),
        }
    }
}

/// Keeps a run with typed input to the wall clock, and has the person nearest the first
/// robot say each line typed since the last tick.
struct Typist {
    typed: Option<Receiver<String>>,
    started: std::time::Instant,
}

impl Typist {
    fn new(typed: Option<Receiver<String>>) -> Typist {
        // only `--interactive` reads it, to keep to the wall clock so that a person typing
        // can answer in time; a run without typed input never looks at it
        #[allow(clippy::disallowed_methods, reason = "pacing a run to a person, not a result")]
        let started = std::time::Instant::now();
        Typist { typed, started }
    }

    fn before_step(&self, world: &mut World, next_tick: runtime::Time) {
        let Some(typed) = &self.typed else { return };
        // keep to the wall clock, so that a person can answer in time
        let ahead = next_tick.as_secs_f64() - self.started.elapsed().as_secs_f64();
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
}

/// Steps `world` up to the tick at `next_tick`, sampling it for the picture.
fn step_until(world: &mut World, next_tick: runtime::Time, recording: &mut Recording, next_sample: &mut f64) {
    let until = next_tick.as_secs_f64() - world.dt() * 0.5;
    // The world's scripted `commands` are for `arbor sim`; here the trees drive.
    while world.time() < until {
        world.step();
        if world.time() + 1e-9 >= *next_sample {
            recording.samples.push(world.sample());
            *next_sample += SAMPLE_INTERVAL;
        }
    }
}

/// The end of a run: the last sample, the world's events, the trace's tail.
fn finish(
    world: &Mutex<WorldRobot>,
    mut recording: Recording,
    shown_events: &mut usize,
    trace: Trace,
    summary: RunSummary,
    out: &mut impl FnMut(&str),
) -> MissionEnd {
    let robot = lock(world);
    let world = robot.world();
    recording.samples.push(world.sample());
    recording.events = world.events().to_vec();
    let tail = world_lines(world, shown_events, trace);
    if !tail.is_empty() {
        out(&tail);
    }
    MissionEnd { summary, world_line: world_summary(world, &recording), scenario: world.scenario().clone(), recording }
}

/// One robot's tree on its world.
fn run_one(
    tree: &mut Tree,
    world: &Arc<Mutex<WorldRobot>>,
    perception: &Arc<Perception>,
    options: &MissionOptions,
    typed: Option<Receiver<String>>,
    mut out: impl FnMut(&str),
) -> MissionEnd {
    let typist = Typist::new(typed);
    tree.set_trace(if options.trace == Trace::Dialogue { TraceMode::Off } else { TraceMode::On });
    let mut recording = Recording { interval: SAMPLE_INTERVAL, samples: Vec::new(), events: Vec::new() };
    recording.samples.push(lock(world).world().sample());
    let mut next_sample = SAMPLE_INTERVAL;
    let mut shown_events = 0;
    let trace = options.trace;
    let summary = runtime::run::run_with(
        tree,
        &options.run,
        |tree, events| {
            let mut robot = lock(world);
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
            let mut robot = lock(world);
            typist.before_step(robot.world_mut(), next_tick);
            step_until(robot.world_mut(), next_tick, &mut recording, &mut next_sample);
            // the tracker sees every tick's frame, whether or not a skill looks
            perception.update(&*robot);
        },
    );
    finish(world, recording, &mut shown_events, trace, summary, &mut out)
}

/// Each robot's tree on the world they share: all tick at the same times, the world is
/// stepped once between ticks, and every robot's tracker sees its own frame.
fn run_several(
    trees: &mut [Tree],
    crew: &[super::crew::Member],
    world: &Arc<Mutex<WorldRobot>>,
    options: &MissionOptions,
    typed: Option<Receiver<String>>,
    mut out: impl FnMut(&str),
) -> MissionEnd {
    let typist = Typist::new(typed);
    for tree in trees.iter_mut() {
        tree.set_trace(if options.trace == Trace::Dialogue { TraceMode::Off } else { TraceMode::On });
    }
    let mut recording = Recording { interval: SAMPLE_INTERVAL, samples: Vec::new(), events: Vec::new() };
    recording.samples.push(lock(world).world().sample());
    let mut next_sample = SAMPLE_INTERVAL;
    let mut shown_events = 0;
    let trace = options.trace;
    let summaries = runtime::run::run_many(
        trees,
        &options.run,
        |index, tree, events| {
            let mut robot = lock(world);
            // what happened in the world since the last tick came before this tick
            let mut text = world_lines(robot.world(), &mut shown_events, trace);
            let name = crew.get(index).map_or("robot", |m| m.name.as_str());
            for event in &events {
                if let EventKind::Say(line) = &event.kind {
                    // people hear the robot that spoke and may answer
                    robot.world_mut().apply_to(index, &Command::Say(line.clone()));
                }
                if let Some(line) = robot_tree_line(tree, event, robot.world(), index, Some(name), trace) {
                    text.push_str(&line);
                    text.push('\n');
                }
            }
            if !text.is_empty() {
                out(&text);
            }
        },
        |next_tick| {
            {
                let mut robot = lock(world);
                typist.before_step(robot.world_mut(), next_tick);
                step_until(robot.world_mut(), next_tick, &mut recording, &mut next_sample);
            }
            // each view locks the world itself, so the world is not held here
            for member in crew {
                let view = member.view.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
                member.perception.update(&*view);
            }
        },
    );
    let summary = runtime::run::combined(&summaries);
    finish(world, recording, &mut shown_events, trace, summary, &mut out)
}

/// A tree event as a trace line; a skill's completion carries the robot's pose.
fn tree_line(tree: &Tree, event: &runtime::Event, robot: &WorldRobot, trace: Trace) -> Option<String> {
    robot_tree_line(tree, event, robot.world(), 0, None, trace)
}

/// A line of robot `index`'s tree; with a `name` (a world of several robots), the line
/// names it: `t=1.00s [stool] #2 main/navigate …`, `"robot": "stool"` in JSON, `stool:`
/// in the dialogue.
pub(crate) fn robot_tree_line(
    tree: &Tree,
    event: &runtime::Event,
    world: &World,
    index: usize,
    name: Option<&str>,
    trace: Trace,
) -> Option<String> {
    let finished = matches!(event.kind, EventKind::Status { to: Status::Success | Status::Failure, .. })
        && tree.skill_name(event.node).is_some();
    let pose = world.robot_at(index).unwrap_or(world.robot()).pose;
    let named = |line: String| match (name, line.split_once(' ')) {
        (Some(name), Some((time, rest))) => format!("{time} [{name}] {rest}"),
        (Some(name), None) => format!("[{name}] {line}"),
        (None, _) => line,
    };
    match trace {
        Trace::Text => {
            let mut line = named(tree.format_event(event));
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
            if let Some(object) = value.as_object_mut() {
                if finished {
                    object.insert("pose".into(), serde_json::json!([pose.position.x, pose.position.y, pose.heading]));
                }
                if let Some(name) = name {
                    object.insert("robot".into(), serde_json::json!(name));
                }
            }
            Some(value.to_string())
        }
        Trace::Dialogue => match &event.kind {
            EventKind::Say(text) => Some(format!("t={} {}: {text}", event.time, name.unwrap_or("robot"))),
            EventKind::Fault(_) => Some(named(tree.format_event(event))),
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

/// `world: station seed 7, 61.2 s; robot at (20.00, 7.00, 90°), moved 42.3 m, 0 bumps`;
/// with several robots, each by name: `stool at (…), moved 3.0 m; chair at (…), …`.
fn world_summary(world: &World, recording: &Recording) -> String {
    let several = world.robot_count() > 1;
    let robots: Vec<String> = (0..world.robot_count())
        .map(|index| {
            let pose = world.robot_at(index).unwrap_or(world.robot()).pose;
            let position = |s: &sim::Sample| match index {
                0 => Some(s.robot.position),
                _ => s.other_robots.get(index - 1).map(|r| r.pose.position),
            };
            let travelled = recording.samples.windows(2).fold(0.0, |sum, w| match (position(&w[0]), position(&w[1])) {
                (Some(a), Some(b)) => sum + (b - a).norm(),
                (Some(_), None) | (None, Some(_)) | (None, None) => sum,
            });
            format!(
                "{} at ({:.2}, {:.2}, {:.0}°), moved {:.1} m",
                if several { world.robot_name(index) } else { "robot" },
                pose.position.x,
                pose.position.y,
                pose.heading.to_degrees(),
                travelled,
            )
        })
        .collect();
    let bumps = world.events().iter().filter(|e| matches!(e.event, WorldEvent::Bumped)).count();
    format!(
        "world: {} seed {}, {:.1} s; {}, {} bump{}",
        world.scenario().name,
        world.scenario().seed,
        world.time(),
        robots.join("; "),
        bumps,
        if bumps == 1 { "" } else { "s" }
    )
}
