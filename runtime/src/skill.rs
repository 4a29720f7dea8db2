//! Skills: leaves with a lifecycle, implemented natively.
//!
//! A skill is a state machine the tree drives: [`Skill::on_start`] when its node is ticked
//! from IDLE, [`Skill::on_running`] on later ticks while it answers RUNNING, and
//! [`Skill::on_halted`] when its parent stops ticking it while it runs. A tick never
//! blocks: a long action answers RUNNING. "Not found" is `Ok(Status::Failure)`; `Err` is
//! a fault, which fails the node and is reported with the node's place.

use rhai::Dynamic;

use crate::clock::Time;
use crate::status::Status;
use crate::trace::EventKind;

/// A skill's declaration: name, typed inputs with defaults, the type it outputs. The
/// checker, the docs and the REPL read the same value.
pub type SkillSpec = lang::catalog::NodeSpec;

/// What went wrong inside a skill: a fault, not a result.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SkillError(pub String);

impl SkillError {
    pub fn new(message: impl Into<String>) -> SkillError {
        SkillError(message.into())
    }
}

impl std::fmt::Display for SkillError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The input values of one start, in the order of the spec's inputs, defaults filled in.
pub struct Inputs<'a> {
    pub(crate) spec: &'a SkillSpec,
    pub(crate) values: &'a [Dynamic],
}

impl Inputs<'_> {
    pub fn get(&self, name: &str) -> Option<&Dynamic> {
        let index = self.spec.inputs.iter().position(|port| port.name == name)?;
        self.values.get(index)
    }

    fn need(&self, name: &str) -> Result<&Dynamic, SkillError> {
        self.get(name).ok_or_else(|| SkillError::new(format!("`{}` has no input `{name}`", self.spec.name)))
    }

    pub fn string(&self, name: &str) -> Result<String, SkillError> {
        Ok(self.need(name)?.to_string())
    }

    pub fn float(&self, name: &str) -> Result<f64, SkillError> {
        let value = self.need(name)?;
        crate::tree::number(value)
            .ok_or_else(|| SkillError::new(format!("input `{name}` should be a number, found {}", value.type_name())))
    }

    pub fn int(&self, name: &str) -> Result<i64, SkillError> {
        let value = self.need(name)?;
        value.as_int().map_err(|found| SkillError::new(format!("input `{name}` should be an int, found {found}")))
    }
}

/// What a skill may touch while it is ticked: the time, its output, the trace.
pub struct SkillContext<'a> {
    pub(crate) now: Time,
    pub(crate) output: &'a mut Option<Dynamic>,
    /// `say`, `log` and failure lines, written to the trace at the skill's node after it
    /// answers.
    pub(crate) messages: &'a mut Vec<EventKind>,
}

impl SkillContext<'_> {
    pub fn now(&self) -> Time {
        self.now
    }

    /// The value `-> name` binds when the skill succeeds.
    pub fn set_output(&mut self, value: Dynamic) {
        *self.output = Some(value);
    }

    /// Something the robot says: a `say` line in the trace.
    pub fn say(&mut self, text: impl Into<String>) {
        self.messages.push(EventKind::Say(text.into()));
    }

    /// A progress line in the trace (`replanned: a person blocks the path`), shown like a
    /// `log` node's text.
    pub fn log(&mut self, text: impl Into<String>) {
        self.messages.push(EventKind::Log(text.into()));
    }

    /// Why the skill is about to answer FAILURE: a `failed:` line at its node, so a user
    /// reads the reason next to the status change.
    pub fn explain_failure(&mut self, why: impl Into<String>) {
        self.messages.push(EventKind::Failed(why.into()));
    }
}

/// A native leaf. One instance per node of the compiled tree, so it may keep state.
pub trait Skill {
    /// The node is ticked from IDLE.
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError>;

    /// The node is ticked again while it answers RUNNING.
    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError>;

    /// The node's parent stopped ticking it while it was RUNNING: stop what it does.
    fn on_halted(&mut self, ctx: &mut SkillContext);
}
