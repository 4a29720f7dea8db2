//! Helpers for the runtime's tests: compile a `.tree` source with test skills, tick it,
//! and read the trace as text lines.

#![allow(dead_code, reason = "each test file uses a different part of the helpers")]

use std::sync::{Arc, Mutex};

use arbor_runtime::{
    compile_source, CompileOptions, Inputs, Registry, SimClock, Skill, SkillContext, SkillError, SkillSpec, Status,
    TraceMode, Tree,
};
use lang::catalog::{NodeSpec, PortSpec, PortType, Range};

/// `action(ticks: int = 1)`: RUNNING for `ticks` ticks after it starts, then SUCCESS;
/// `action(ticks: 0)` succeeds at once. Its halts are counted in [`halts`].
pub const ACTION: SkillSpec = NodeSpec {
    inputs: &[
        PortSpec::optional("ticks", PortType::Int, "1", "how many ticks it runs before it succeeds")
            .within(Range::NonNegative),
        PortSpec::optional("result", PortType::String, "\"success\"", "what it answers at the end"),
        PortSpec::optional("name", PortType::String, "\"\"", "a name for the log of halts"),
    ],
    output: Some(PortType::Int),
    description: "A test action that runs for a number of ticks.",
    example: "action(ticks: 3)",
    ..NodeSpec::skill("action")
};

/// `broken()`: a skill that always faults.
pub const BROKEN: SkillSpec = NodeSpec {
    description: "A test skill whose every start is an error.",
    example: "broken()",
    ..NodeSpec::skill("broken")
};

/// `liar() -> text`: declares a string output and outputs an int.
pub const LIAR: SkillSpec = NodeSpec {
    output: Some(PortType::String),
    description: "A test skill that breaks its own spec.",
    example: "liar() -> text",
    ..NodeSpec::skill("liar")
};

struct Liar;

impl Skill for Liar {
    fn on_start(&mut self, _: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        ctx.set_output(rhai::Dynamic::from_int(42));
        Ok(Status::Success)
    }
    fn on_running(&mut self, _: &mut SkillContext) -> Result<Status, SkillError> {
        Ok(Status::Running)
    }
    fn on_halted(&mut self, _: &mut SkillContext) {}
}

/// Names of the `action`s halted, in order.
pub fn halts() -> Arc<Mutex<Vec<String>>> {
    Arc::new(Mutex::new(Vec::new()))
}

struct Action {
    left: i64,
    result: Status,
    name: String,
    started: i64,
    halts: Arc<Mutex<Vec<String>>>,
}

impl Skill for Action {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.left = inputs.int("ticks")?;
        self.result = match inputs.string("result")?.as_str() {
            "failure" => Status::Failure,
            _ => Status::Success,
        };
        self.name = inputs.string("name")?;
        self.started += 1;
        self.step(ctx)
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.step(ctx)
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {
        if let Ok(mut halts) = self.halts.lock() {
            halts.push(self.name.clone());
        }
    }
}

impl Action {
    fn step(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        if self.left <= 0 {
            ctx.set_output(rhai::Dynamic::from_int(self.started));
            return Ok(self.result);
        }
        self.left -= 1;
        Ok(Status::Running)
    }
}

struct Broken;

impl Skill for Broken {
    fn on_start(&mut self, _: &Inputs, _: &mut SkillContext) -> Result<Status, SkillError> {
        Err(SkillError::new("the gripper is not connected"))
    }
    fn on_running(&mut self, _: &mut SkillContext) -> Result<Status, SkillError> {
        Ok(Status::Running)
    }
    fn on_halted(&mut self, _: &mut SkillContext) {}
}

pub fn registry(halts: &Arc<Mutex<Vec<String>>>) -> Registry {
    let mut registry = Registry::new();
    let log = Arc::clone(halts);
    registry.register(
        &ACTION,
        Box::new(move || {
            Box::new(Action {
                left: 0,
                result: Status::Success,
                name: String::new(),
                started: 0,
                halts: Arc::clone(&log),
            })
        }),
    );
    registry.register(&BROKEN, Box::new(|| Box::new(Broken)));
    registry.register(&LIAR, Box::new(|| Box::new(Liar)));
    registry
}

/// Checks and compiles `source` as `main.tree`; panics with the errors if it does not
/// check clean.
pub fn build(source: &str, registry: &Registry, options: &CompileOptions) -> Tree {
    match compile_source("main.tree", source, registry, options) {
        Ok(tree) => tree,
        Err(diags) => panic!("{source}\n{diags:#?}"),
    }
}

/// A tree under test, ticked at 10 Hz.
pub struct Harness {
    pub tree: Tree,
    pub clock: SimClock,
    pub halts: Arc<Mutex<Vec<String>>>,
    ticks: u32,
}

impl Harness {
    pub fn new(source: &str) -> Harness {
        let halts = halts();
        let registry = registry(&halts);
        let mut tree = build(source, &registry, &CompileOptions::default());
        tree.set_trace(TraceMode::On);
        Harness { tree, clock: SimClock::at_rate(10.0), halts, ticks: 0 }
    }

    /// Ticks once; returns the root's status and the trace lines of this tick, without
    /// the `t=… #n` head.
    pub fn tick(&mut self) -> (Status, Vec<String>) {
        if self.ticks > 0 {
            self.clock.advance();
        }
        self.ticks += 1;
        let status = self.tree.tick(&self.clock);
        (status, self.lines())
    }

    /// Halts the whole tree; returns the trace lines.
    pub fn halt(&mut self) -> Vec<String> {
        self.tree.halt(&self.clock);
        self.lines()
    }

    fn lines(&mut self) -> Vec<String> {
        let events = self.tree.take_events();
        events.iter().map(|e| strip_head(&self.tree.format_event(e))).collect()
    }

    pub fn set(&mut self, name: &str, value: impl Into<rhai::Dynamic>) {
        self.tree.set_global(name, value.into());
    }

    pub fn halted(&self) -> Vec<String> {
        self.halts.lock().map(|h| h.clone()).unwrap_or_default()
    }
}

/// `t=0.10s #3 main/x RUNNING -> SUCCESS` → `main/x RUNNING -> SUCCESS`
pub fn strip_head(line: &str) -> String {
    let mut parts = line.splitn(3, ' ');
    let (_, _, rest) = (parts.next(), parts.next(), parts.next());
    rest.unwrap_or("").to_owned()
}
