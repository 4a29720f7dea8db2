//! Running the active tree: starting it, ticking it to a limit, halting it, and
//! `:reset`.

use std::collections::HashMap;
use std::sync::atomic::Ordering;

use runtime::run::{FixedClock, DEFAULT_MAX_TICKS};
use runtime::{EventKind, Status, Time, Tree};
use sim::scenario::Command;

use super::inspect::root_variables;
use super::{Active, Origin, Session, INPUT_TREE};
use crate::mission::{self, Trace};
use crate::report::Style;

impl Session {
    /// Makes `tree` the active tree, halting the one before and keeping its names.
    fn activate(&mut self, tree: Tree, origin: Origin, out: &mut dyn FnMut(&str)) -> String {
        let mut text = String::new();
        if self.active.as_ref().is_some_and(|a| a.tree.status() == Status::Running) {
            text.push_str(&self.halt(out));
        }
        self.keep_names();
        self.active = Some(Active { tree, origin });
        text
    }

    /// Copies the root call's names of the active tree into the session's.
    fn keep_names(&mut self) {
        if let Some(active) = &self.active {
            for (name, value) in root_variables(&active.tree) {
                self.vars.insert(name, value);
            }
        }
    }

    pub(super) fn run_tree(&mut self, name: &str, out: &mut dyn FnMut(&str)) -> String {
        let trees = self.tree_names();
        if !trees.iter().any(|t| t == name) {
            let hint = match lang::diag::did_you_mean(name, trees.iter().map(String::as_str)) {
                Some(near) => format!("did you mean `{near}`?"),
                None if trees.is_empty() => {
                    "no trees are loaded: `:load FILE.tree`, or type `tree name { … }`".to_owned()
                }
                None => format!("the trees are {}", trees.join(", ")),
            };
            return format!("error: no tree `{name}`\n  = hint: {hint}\n");
        }
        let (project, entry) = self.project(None);
        match self.compile(&project, entry, name) {
            Ok(tree) => {
                let mut text = self.activate(tree, Origin::Tree(name.to_owned()), out);
                text.push_str(&self.advance(Limit::Finished, out));
                text
            }
            Err(report) => report,
        }
    }

    /// Nodes typed at the prompt: checked, made the active tree, and ticked once.
    pub(super) fn start_typed(&mut self, text: &str, out: &mut dyn FnMut(&str)) -> String {
        let (project, entry) = self.project(Some(text));
        match self.compile(&project, entry, INPUT_TREE) {
            Ok(tree) => {
                self.inputs += 1;
                self.last_typed = Some(text.trim().to_owned());
                let origin = Origin::Typed { text: text.to_owned(), number: self.inputs };
                let mut reply = self.activate(tree, origin, out);
                reply.push_str(&self.advance(Limit::Ticks(1), out));
                reply
            }
            Err(report) => report,
        }
    }

    /// Ticks the active tree until `limit`, printing what happens as it happens. The text
    /// is the summary line.
    pub(super) fn advance(&mut self, limit: Limit, out: &mut dyn FnMut(&str)) -> String {
        // time passes for a finished or halted tree without starting it again (a tick would)
        let stopped = self.active.as_ref().is_some_and(|a| a.tree.status() != Status::Running);
        if stopped && matches!(limit, Limit::For(_)) {
            let status = self.active.as_ref().map_or(Status::Idle, |a| a.tree.status());
            let Limit::For(seconds) = limit else { return String::new() };
            let until = self.now.as_secs_f64() + seconds;
            while self.now.as_secs_f64() + 1e-9 < until && !self.interrupted() {
                self.step_world(out);
            }
            let interrupted = if self.interrupted() { "interrupted: " } else { "" };
            let state = match status {
                Status::Idle => "is not running".to_owned(),
                Status::Running | Status::Success | Status::Failure => format!("has finished ({status})"),
            };
            return format!("{interrupted}the active tree {state}; the world ran to t={}\n", self.now);
        }
        let Some(mut active) = self.active.take() else {
            return match limit {
                Limit::For(seconds) if self.world.is_some() => {
                    // no tree: the world goes on by itself
                    let until = self.now.as_secs_f64() + seconds;
                    while self.now.as_secs_f64() + 1e-9 < until && !self.interrupted() {
                        self.step_world(out);
                    }
                    let stopped = if self.interrupted() { "interrupted: " } else { "" };
                    format!("{stopped}no active tree; the world ran to t={}\n", self.now)
                }
                Limit::For(_) | Limit::Ticks(_) | Limit::Finished => {
                    "no active tree: type a node, or `:run TREE`\n".to_owned()
                }
            };
        };
        let start = self.now;
        let mut ticks = 0u64;
        let mut status = active.tree.status();
        let mut halted = false;
        loop {
            let done = match limit {
                Limit::Ticks(n) => ticks >= n,
                Limit::For(seconds) => self.now.as_secs_f64() - start.as_secs_f64() >= seconds - 1e-9,
                Limit::Finished => ticks > 0 && status.is_finished() || ticks >= DEFAULT_MAX_TICKS,
            };
            if done {
                break;
            }
            if self.interrupted() {
                halted = true;
                break;
            }
            // what happened in the world since (a `:say`) comes before the tick that hears it
            self.show_world_events(out);
            status = active.tree.tick(&FixedClock(self.now));
            ticks += 1;
            let events = active.tree.take_events();
            self.show_events(&active.tree, &events, out);
            self.step_world(out);
            // a finished root would start again on the next tick: let the user ask for that
            if status.is_finished() {
                break;
            }
        }
        let name = active.name();
        self.active = Some(active);
        let mut text = String::new();
        if halted {
            text.push_str("interrupted\n");
            text.push_str(&self.halt(out));
        }
        let status = self.active.as_ref().map_or(Status::Idle, |a| a.tree.status());
        let next = match status {
            Status::Running => "; `:step`, `:tick N`, `:until 5s` or `:run` go on",
            Status::Success | Status::Failure | Status::Idle => "",
        };
        text.push_str(&format!("{name}: {status} after {ticks} tick{}, t={}{next}\n", s(ticks), self.now));
        text
    }

    fn interrupted(&self) -> bool {
        self.interrupt.load(Ordering::SeqCst)
    }

    /// Shows the tree's events and lets people hear what the robot said.
    fn show_events(&mut self, tree: &Tree, events: &[runtime::Event], out: &mut dyn FnMut(&str)) {
        let mut text = String::new();
        for event in events {
            let line = match &self.world {
                Some(world) => {
                    let mut robot = mission::lock(&world.world);
                    if let EventKind::Say(said) = &event.kind {
                        robot.world_mut().apply_to(world.robot, &Command::Say(said.clone()));
                    }
                    // with several robots, the line names the one driven
                    let several = robot.world().robot_count() > 1;
                    let name = several.then(|| robot.world().robot_name(world.robot).to_owned());
                    mission::robot_tree_line(
                        tree,
                        event,
                        robot.world(),
                        world.robot,
                        name.as_deref(),
                        Trace::Text,
                        &HashMap::new(),
                    )
                }
                None => Some(tree.format_event(event)),
            };
            if let Some(line) = line {
                text.push_str(&line);
                text.push('\n');
                self.trace.push(line);
            }
        }
        if !text.is_empty() {
            out(&text);
        }
    }

    pub(super) fn halt(&mut self, out: &mut dyn FnMut(&str)) -> String {
        let Some(mut active) = self.active.take() else { return "no active tree\n".to_owned() };
        let text = if active.tree.status() == Status::Running {
            active.tree.halt(&FixedClock(self.now));
            let events = active.tree.take_events();
            self.show_events(&active.tree, &events, out);
            format!("halted {}\n", active.name())
        } else {
            format!("{} is not running ({})\n", active.name(), active.tree.status())
        };
        self.active = Some(active);
        text
    }

    pub(super) fn reset(&mut self) -> String {
        let mut ignored = |_: &str| {};
        if self.active.as_ref().is_some_and(|a| a.tree.status() == Status::Running) {
            self.halt(&mut ignored);
        }
        self.active = None;
        self.vars.clear();
        self.trace.clear();
        self.now = Time::ZERO;
        match self.world.as_ref().map(|w| w.file.clone()) {
            Some(file) => {
                self.world = None;
                match self.open_world(&file) {
                    Ok(line) => format!("reset: {line}"),
                    // the session answers in plain text, a world's problems included
                    Err(err) => err.render(Style::PLAIN),
                }
            }
            None => "reset: no active tree, no names, the clock at 0\n".to_owned(),
        }
    }
}

/// How far a command advances the active tree.
#[derive(Debug, Clone, Copy)]
pub(super) enum Limit {
    Ticks(u64),
    /// Seconds of simulated time.
    For(f64),
    /// Until the root finishes (at most `DEFAULT_MAX_TICKS`).
    Finished,
}

fn s(n: u64) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}
