//! A prepared mission ticked: the tree at its rate, the world's physics stepped between
//! ticks, and the trace lines of both.

use std::sync::mpsc::Receiver;
use std::sync::Arc;

use runtime::run::{RunOptions, RunSummary};
use runtime::{EventKind, Status, TraceMode, Tree};
use sim::scenario::Command;
use sim::state::Event as WorldEvent;
use sim::{Recording, Scenario, World};

use super::{lock, Prepared};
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
