//! The trace: every status change, blackboard write, `log`/`say` line and fault, as data.
//!
//! While ticking, the tree only pushes small [`Event`] values (and only when tracing is on,
//! except `say` lines and faults, which a run always reports). Formatting happens outside
//! the tick, in [`Tree::format_event`](crate::Tree::format_event) and
//! [`Tree::event_json`](crate::Tree::event_json), so a trace costs nothing when it is off.

use rhai::Dynamic;

use crate::clock::Time;
use crate::status::Status;

/// An index into a compiled tree's nodes; stable for the life of the tree, and shown as
/// `#12` in traces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

impl NodeId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One thing that happened at a node.
#[derive(Debug, Clone)]
pub struct Event {
    pub time: Time,
    pub node: NodeId,
    pub kind: EventKind,
}

#[derive(Debug, Clone)]
pub enum EventKind {
    /// The node answered differently from last time, or was halted (`RUNNING -> IDLE`).
    Status { from: Status, to: Status },
    /// A blackboard name got a value: a `-> name` binding or a write in a `do` script.
    Write { name: String, value: Dynamic },
    /// A `log` node's text.
    Log(String),
    /// What the robot said.
    Say(String),
    /// Why a node failed when the reason is not in its result: a name not set, a script
    /// error.
    Failed(String),
    /// A skill error or a script that hit a limit: the node failed, and the run's exit
    /// code says something went wrong.
    Fault(String),
    /// A mocked node was ticked or halted (recorded every time, changed status or not).
    Mock(MockCall),
}

/// What happened to a mocked node.
#[derive(Debug, Clone, PartialEq)]
pub enum MockCall {
    /// Ticked, and answered this; on a fresh start, with the inputs it was given
    /// (`text: "hi"`), empty otherwise.
    Tick(crate::status::Status, String),
    /// Ticked, and answered with the rule's skill error.
    Fault(String),
    /// Halted while RUNNING.
    Halt,
}

/// How a run prints its trace.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TraceMode {
    /// Nothing is recorded but `say` lines and faults.
    Off,
    /// Everything is recorded.
    On,
}

/// Quotes a string the way the trace shows it: JSON string syntax, so it is unambiguous.
pub(crate) fn quote(text: &str) -> String {
    serde_json::to_string(text).unwrap_or_else(|_| format!("{text:?}"))
}

/// A value as the trace shows it: rhai's own notation, with strings quoted.
pub fn show_value(value: &Dynamic) -> String {
    if value.is_string() {
        quote(&value.to_string())
    } else {
        format!("{value:?}").replace(" (shared)", "")
    }
}

/// A value as JSON; rhai values that JSON cannot hold are written as strings.
pub(crate) fn json_value(value: &Dynamic) -> serde_json::Value {
    use serde_json::Value as J;
    if let Ok(b) = value.as_bool() {
        J::Bool(b)
    } else if let Ok(i) = value.as_int() {
        J::from(i)
    } else if let Ok(f) = value.as_float() {
        serde_json::Number::from_f64(f).map_or(J::Null, J::Number)
    } else if value.is_string() {
        J::String(value.to_string())
    } else if value.is_unit() {
        J::Null
    } else if value.is_array() {
        let array = value.read_lock::<rhai::Array>().map(|a| a.iter().map(json_value).collect()).unwrap_or_default();
        J::Array(array)
    } else if value.is_map() {
        let map = value
            .read_lock::<rhai::Map>()
            .map(|m| m.iter().map(|(k, v)| (k.to_string(), json_value(v))).collect())
            .unwrap_or_default();
        J::Object(map)
    } else {
        J::String(value.to_string())
    }
}
