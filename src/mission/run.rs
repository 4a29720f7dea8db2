//! A prepared mission ticked: the tree at its rate, the world's physics stepped between
//! ticks, and the trace lines of both.

use std::collections::HashMap;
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
    /// What a newcomer wants to follow: what the robot and people say, the world's events,
    /// and each skill's outcome in one line (what it bound, or why it failed).
    Story,
}

impl Trace {
    /// Whether the tree records its statuses and bindings (the dialogue needs neither).
    pub fn tree_mode(self) -> TraceMode {
        match self {
            Trace::Dialogue => TraceMode::Off,
            Trace::Text | Trace::Json | Trace::Story => TraceMode::On,
        }
    }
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
    tree.set_trace(options.trace.tree_mode());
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
            let bound = skill_outcomes(tree, &events, trace);
            for event in &events {
                if let EventKind::Say(line) = &event.kind {
                    // people hear the robot and may answer
                    robot.world_mut().apply(&Command::Say(line.clone()));
                }
                if let Some(line) = tree_line(tree, event, &robot, trace, &bound) {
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
        tree.set_trace(options.trace.tree_mode());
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
            let bound = skill_outcomes(tree, &events, trace);
            for event in &events {
                if let EventKind::Say(line) = &event.kind {
                    // people hear the robot that spoke and may answer
                    robot.world_mut().apply_to(index, &Command::Say(line.clone()));
                }
                if let Some(line) = robot_tree_line(tree, event, robot.world(), index, Some(name), trace, &bound) {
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
fn tree_line(
    tree: &Tree,
    event: &runtime::Event,
    robot: &WorldRobot,
    trace: Trace,
    bound: &HashMap<runtime::NodeId, Outcome>,
) -> Option<String> {
    robot_tree_line(tree, event, robot.world(), 0, None, trace, bound)
}

/// What a skill node's tick bound (` -> intent = time (0.99)`) or why it failed (`: nobody
/// spoke`), and whether its status changed in the same tick (else the trace has no status
/// line for it: it ended as it did last time).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct Outcome {
    text: String,
    has_status: bool,
}

/// The outcomes of the skill nodes of `events`, for the story's one line per skill: a
/// binding or a reason comes just before the skill's status. Only the story reads them,
/// so for any other trace there are none to make (the evaluations run missions by the
/// thousand with the text trace).
pub(crate) fn skill_outcomes(
    tree: &Tree,
    events: &[runtime::Event],
    trace: Trace,
) -> HashMap<runtime::NodeId, Outcome> {
    let mut outcomes: HashMap<runtime::NodeId, Outcome> = HashMap::new();
    if trace != Trace::Story {
        return outcomes;
    }
    for event in events.iter().filter(|event| tree.skill_name(event.node).is_some()) {
        let outcome = outcomes.entry(event.node);
        match &event.kind {
            EventKind::Write { name, value } => outcome.or_default().text = format!(" -> {name} = {}", brief(value)),
            EventKind::Failed(why) => outcome.or_default().text = format!(": {why}"),
            EventKind::Status { .. } => outcome.or_default().has_status = true,
            EventKind::Log(_) | EventKind::Say(_) | EventKind::Fault(_) | EventKind::Mock(_) => {}
        }
    }
    outcomes
}

/// The longest value the story shows whole.
const BRIEF: usize = 60;

/// A skill's output as the story shows it: a record by what names it — an intent by its
/// label and confidence, an utterance by its text, a person or a face by name or track —
/// and anything else whole, or cut at [`BRIEF`] characters.
fn brief(value: &rhai::Dynamic) -> String {
    let field = |map: &rhai::Map, key: &str| map.get(key).filter(|v| !v.is_unit()).map(|v| v.to_string());
    if let Some(map) = value.read_lock::<rhai::Map>() {
        if let Some(label) = field(&map, "label") {
            return match field(&map, "confidence") {
                Some(confidence) => format!("{label} ({confidence})"),
                None => label,
            };
        }
        if let Some(text) = field(&map, "text") {
            return format!("{text:?}");
        }
        let who = field(&map, "name").filter(|n| !n.is_empty()).or_else(|| field(&map, "id"));
        if let Some(who) = who {
            return match map.get("distance").and_then(|d| d.as_float().ok()) {
                Some(distance) => format!("{who}, {distance:.1} m away"),
                None => who,
            };
        }
    }
    let whole = runtime::trace::show_value(value);
    match whole.char_indices().nth(BRIEF) {
        Some((cut, _)) => format!("{}…", &whole[..cut]),
        None => whole,
    }
}

/// A line of robot `index`'s tree; with a `name` (a world of several robots), the line
/// names it: `t=1.00s [stool] #2 main/navigate …`, `"robot": "stool"` in JSON, `stool:`
/// in the dialogue. `bound` is what the skills of this tick bound ([`skill_outcomes`]).
pub(crate) fn robot_tree_line(
    tree: &Tree,
    event: &runtime::Event,
    world: &World,
    index: usize,
    name: Option<&str>,
    trace: Trace,
    bound: &HashMap<runtime::NodeId, Outcome>,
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
        Trace::Story => story_line(tree, event, name, bound, finished.then_some(pose)),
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

/// A tree event in the story: what the robot said; a skill's end, in one line with what it
/// bound or why it failed (and, for a skill that only moved the robot, where it is now); a
/// skill halted; a fault. `say`'s own end is left out: what it said is its line.
pub(crate) fn story_line(
    tree: &Tree,
    event: &runtime::Event,
    name: Option<&str>,
    bound: &HashMap<runtime::NodeId, Outcome>,
    pose: Option<sim::geometry::Pose>,
) -> Option<String> {
    let robot = name.map_or(String::new(), |name| format!("[{name}] "));
    let time = event.time;
    match &event.kind {
        EventKind::Say(text) => Some(format!("t={time} {}: {text}", name.unwrap_or("robot"))),
        EventKind::Fault(why) => Some(format!("t={time} {robot}fault in {}: {why}", tree.path(event.node))),
        EventKind::Status { from, to } => {
            let skill = tree.skill_name(event.node).filter(|skill| *skill != "say")?;
            let what = match (from, to) {
                (_, Status::Success | Status::Failure) => {
                    // where the robot is, after a skill that only moved it
                    let at = match (bound.get(&event.node).filter(|o| !o.text.is_empty()), pose) {
                        (Some(outcome), _) => outcome.text.clone(),
                        (None, Some(p)) if *to == Status::Success => {
                            format!(" at ({:.2}, {:.2})", p.position.x, p.position.y)
                        }
                        (None, Some(_) | None) => String::new(),
                    };
                    format!("{to}{at}")
                }
                (Status::Running, Status::Idle) => "halted".to_owned(),
                (_, Status::Running | Status::Idle) => return None,
            };
            Some(format!("t={time} {robot}{skill} {what}"))
        }
        // a skill that ended as it did last time has no status line: its binding or its
        // reason is its outcome
        EventKind::Write { .. } | EventKind::Failed(_) => {
            let skill = tree.skill_name(event.node)?;
            let outcome = bound.get(&event.node).filter(|o| !o.has_status)?;
            let to = if matches!(event.kind, EventKind::Write { .. }) { Status::Success } else { Status::Failure };
            Some(format!("t={time} {robot}{skill} {to}{}", outcome.text))
        }
        EventKind::Log(_) | EventKind::Mock(_) => None,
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
        if let (Trace::Dialogue | Trace::Story, WorldEvent::Said { person, text: said }) = (trace, &event.event) {
            let name = world.people().get(*person).map_or("someone", |p| p.name.as_str());
            text.push_str(&format!("t={time} {name}: {said}\n"));
            continue;
        }
        if trace == Trace::Dialogue {
            continue;
        }
        let line = world.event_line(event);
        let what = line.split_once("  ").map_or(line.as_str(), |(_, what)| what);
        match trace {
            Trace::Text | Trace::Dialogue | Trace::Story => text.push_str(&format!("t={time} world {what}\n")),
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
