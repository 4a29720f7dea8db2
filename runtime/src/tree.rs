//! A compiled tree: the flat arena of nodes and everything they refer to, and the tick.
//!
//! Nodes live in one `Vec` and refer to each other by index; a node's children are a range
//! of [`Tree::kids`]. Per-node state (status, cursor, counters, a start time) is inline in
//! [`Node`], so ticking allocates nothing. What each kind does per tick is in `nodes/`.

use rhai::{Dynamic, Engine, Scope};

use crate::blackboard::{Blackboard, SlotRef};
use crate::clock::{Clock, Time};
use crate::expr::{EvalError, Script};
use crate::native;
use crate::skill::{Skill, SkillSpec};
use crate::status::Status;
use crate::trace::{self, Event, EventKind, NodeId, TraceMode};
use lang::catalog::PortSpec;

/// "None" for the `u32` indices in [`Op`].
pub(crate) const NONE: u32 = u32::MAX;

/// What a node is, with indices into the tree's side tables. `Copy`, so the tick can read
/// it and then borrow the tree mutably.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Op {
    Sequence,
    ReactiveSequence,
    SequenceWithMemory,
    Fallback,
    ReactiveFallback,
    /// Argument indices, or [`NONE`] for the default.
    Parallel {
        success: u32,
        failure: u32,
    },
    ParallelAll {
        max_failures: u32,
    },
    PipelineSequence,
    Recovery {
        retries: u32,
    },
    RoundRobin {
        wrap_around: u32,
    },
    Invert,
    ForceSuccess,
    ForceFailure,
    Repeat {
        times: u32,
    },
    Retry {
        attempts: u32,
    },
    Timeout {
        after: u32,
    },
    Delay {
        by: u32,
    },
    Once,
    Cooldown {
        period: u32,
    },
    Rate {
        hz: u32,
    },
    UntilFailure,
    Wait {
        duration: u32,
    },
    Succeed,
    Fail,
    Running,
    Log {
        text: u32,
    },
    Check {
        expr: u32,
    },
    Do {
        script: u32,
    },
    /// Children: the then-branch, and the else-branch when `has_else`.
    If {
        cond: u32,
        has_else: bool,
    },
    While {
        cond: u32,
        has_else: bool,
    },
    /// Children: one per arm; `arms` indexes [`Tree::switches`].
    Switch {
        subject: u32,
        arms: u32,
    },
    /// Child: the body; `state` indexes [`Tree::loops`].
    For {
        iter: u32,
        state: u32,
    },
    Skill {
        index: u32,
    },
    /// Child: the called tree's body; `frame` indexes [`Tree::frames`].
    Call {
        frame: u32,
    },
}

/// One node of the arena, with its state inline.
#[derive(Debug, Clone)]
pub(crate) struct Node {
    pub op: Op,
    pub status: Status,
    /// False for the implicit sequence of a block: it is not a step of its own in paths
    /// and traces.
    pub traced: bool,
    pub first: u32,
    pub len: u32,
    pub parent: u32,
    /// Which child is current, or which branch or element.
    pub cursor: u32,
    /// Kind-specific: a count of attempts, `once`'s stored result, whether a delay is over.
    pub count: i64,
    /// Kind-specific limit worked out when the node starts: attempts, thresholds, nanoseconds.
    pub limit: i64,
    /// When the node started, or its child last finished or started.
    pub since: Time,
}

/// Where a node came from, for paths and messages.
#[derive(Debug, Clone)]
pub(crate) struct Site {
    /// Its step in a path: a label, a node kind, a tree name.
    pub segment: String,
    /// `file:line:col`.
    pub location: String,
}

/// An argument's value, resolved at compile time as far as it can be.
#[derive(Debug, Clone)]
pub(crate) enum ArgSrc {
    Const(Dynamic),
    Name(SlotRef, String),
    /// `face.person`: a name, then fields.
    Field(SlotRef, String, Vec<String>),
    Expr(u32),
    Interp(Vec<Part>),
    List(Vec<ArgSrc>),
    Map(Vec<(String, ArgSrc)>),
    /// A computed argument of a port with a range: the source is `Tree::args[arg]`, and its
    /// value must be in `port`'s range when the node `node` evaluates it. Constants are
    /// never wrapped (the checker rejected those out of range), so they cost nothing here.
    Ranged {
        arg: u32,
        port: &'static PortSpec,
        node: &'static str,
    },
}

#[derive(Debug, Clone)]
pub(crate) enum Part {
    Text(String),
    Expr(u32),
}

/// A skill node: the instance, the sources of its inputs (defaults filled in), its binding.
pub(crate) struct SkillNode {
    pub spec: &'static SkillSpec,
    pub skill: Box<dyn Skill>,
    pub inputs: Vec<ArgSrc>,
    pub output: Option<(u32, String)>,
}

/// A tree call: its range of slots, and where each parameter's value comes from.
pub(crate) struct Frame {
    pub start: u32,
    pub len: u32,
    pub params: Vec<Param>,
}

/// One parameter of a tree call: its slot, and its argument (evaluated in the caller's
/// scope) or its default (evaluated in the callee's, after the parameters before it).
pub(crate) struct Param {
    pub slot: u32,
    pub src: ArgSrc,
    pub is_default: bool,
}

/// A switch's patterns in order: the value (`None` for `_`) and the arm it selects.
pub(crate) struct Switch {
    pub patterns: Vec<(Option<Dynamic>, u32)>,
}

/// A `for` loop's variable and, while it runs, the elements.
pub(crate) struct Loop {
    pub var: u32,
    pub var_name: String,
    pub items: Vec<Dynamic>,
}

/// The path of node `id` in an arena: the segments of its traced ancestors and itself,
/// from the root (also used while compiling, before the tree exists).
pub(crate) fn node_path(nodes: &[Node], sites: &[Site], id: u32) -> String {
    let mut steps = Vec::new();
    let mut at = id;
    while let Some(node) = nodes.get(at as usize) {
        if node.traced {
            if let Some(site) = sites.get(at as usize) {
                steps.push(site.segment.as_str());
            }
        }
        at = node.parent;
    }
    steps.reverse();
    steps.join("/")
}

/// A compiled program, ready to tick.
pub struct Tree {
    pub(crate) nodes: Vec<Node>,
    pub(crate) kids: Vec<u32>,
    pub(crate) sites: Vec<Site>,
    pub(crate) args: Vec<ArgSrc>,
    pub(crate) scripts: Vec<Script>,
    pub(crate) skills: Vec<SkillNode>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) switches: Vec<Switch>,
    pub(crate) loops: Vec<Loop>,
    pub(crate) root: u32,
    pub(crate) bb: Blackboard,
    pub(crate) engine: Engine,
    pub(crate) scope: Scope<'static>,
    pub(crate) now: Time,
    pub(crate) tracing: bool,
    pub(crate) events: Vec<Event>,
    pub(crate) faults: u32,
    /// Reused buffers, so a tick does not allocate.
    pub(crate) input_buf: Vec<Dynamic>,
    pub(crate) native_writes: Vec<native::Write>,
    pub(crate) skill_messages: Vec<EventKind>,
    pub(crate) output: Option<Dynamic>,
    /// For each parameter and binding slot: the tree call's node and the name (the REPL's
    /// `:bb`).
    pub(crate) slot_names: Vec<(u32, u32, String)>,
}

impl Tree {
    /// Ticks the root once at the clock's time.
    pub fn tick(&mut self, clock: &dyn Clock) -> Status {
        self.now = clock.now();
        self.tick_node(self.root)
    }

    /// Halts everything that runs, children before parents.
    pub fn halt(&mut self, clock: &dyn Clock) {
        self.now = clock.now();
        self.halt_node(self.root);
    }

    /// The root's last answer.
    pub fn status(&self) -> Status {
        self.nodes.get(self.root as usize).map_or(Status::Idle, |n| n.status)
    }

    pub fn set_trace(&mut self, mode: TraceMode) {
        self.tracing = mode == TraceMode::On;
    }

    /// Sets the time of day the clock starts at, in seconds after midnight.
    pub fn set_start_of_day(&mut self, seconds: f64) {
        self.bb.set_start_of_day(seconds);
    }

    /// Events since the last call.
    pub fn take_events(&mut self) -> Vec<Event> {
        std::mem::take(&mut self.events)
    }

    /// Faults so far: skill errors, scripts stopped by a limit, computed arguments out of range.
    pub fn faults(&self) -> u32 {
        self.faults
    }

    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Bytes of the arena per node: the node with its inline state, and its entry in the
    /// child lists. Side tables (expressions, skills, paths) are not counted.
    pub fn arena_bytes_per_node() -> usize {
        std::mem::size_of::<Node>() + std::mem::size_of::<u32>()
    }

    /// How many expressions and scripts take the native path, out of all of them.
    pub fn native_expressions(&self) -> (usize, usize) {
        (self.scripts.iter().filter(|s| s.is_native()).count(), self.scripts.len())
    }

    /// Sets `global.name`, as a script would; for tests, the REPL and the simulator.
    pub fn set_global(&mut self, name: &str, value: Dynamic) {
        self.bb.set_global(name, value);
    }

    /// All of `global`, for the REPL.
    pub fn global_map(&self) -> rhai::Map {
        self.bb.global()
    }

    /// The value of `global.name`.
    pub fn global(&self, name: &str) -> Option<Dynamic> {
        self.bb.global().get(name).cloned()
    }

    /// The names bound now in each tree call, for the REPL: `(the call's path, name,
    /// value)`, calls in tree order, names in the order the tree writes them. Unset names
    /// are left out.
    pub fn variables(&self) -> Vec<(String, String, Dynamic)> {
        self.slot_names
            .iter()
            .filter_map(|(slot, call, name)| {
                let value = self.bb.local(*slot)?.clone();
                Some((self.path(NodeId(*call)), name.clone(), value))
            })
            .collect()
    }

    /// The status of every node, for tests and the REPL: `(id, path, status)`.
    pub fn statuses(&self) -> Vec<(NodeId, String, Status)> {
        (0..self.nodes.len() as u32)
            .filter(|&i| self.nodes[i as usize].traced)
            .map(|i| (NodeId(i), self.path(NodeId(i)), self.nodes[i as usize].status))
            .collect()
    }

    /// `main/serve/detect_face`: the node's steps from the root.
    pub fn path(&self, id: NodeId) -> String {
        node_path(&self.nodes, &self.sites, id.0)
    }

    /// The skill a node calls, if it is a skill leaf.
    pub fn skill_name(&self, id: NodeId) -> Option<&'static str> {
        let Op::Skill { index } = self.nodes.get(id.index())?.op else { return None };
        self.skills.get(index as usize).map(|s| s.spec.name)
    }

    /// `file:line:col` of the node's source.
    pub fn location(&self, id: NodeId) -> &str {
        self.sites.get(id.index()).map_or("", |s| s.location.as_str())
    }

    /// One event as a trace line: `t=1.20s #12 main/greet/say RUNNING -> SUCCESS`.
    pub fn format_event(&self, event: &Event) -> String {
        let head = format!("t={} #{}", event.time, event.node.0);
        match &event.kind {
            EventKind::Status { from, to } => {
                let halted = if *from == Status::Running && *to == Status::Idle { " (halted)" } else { "" };
                format!("{head} {} {from} -> {to}{halted}", self.path(event.node))
            }
            EventKind::Write { name, value } => {
                format!("{head} {} {name} = {}", self.path(event.node), trace::show_value(value))
            }
            EventKind::Log(text) => format!("{head} log {}", trace::quote(text)),
            EventKind::Say(text) => format!("{head} say {}", trace::quote(text)),
            EventKind::Failed(why) => {
                format!("{head} {} failed: {why} ({})", self.path(event.node), self.location(event.node))
            }
            EventKind::Fault(why) => {
                format!("{head} fault: {} at {}: {why}", self.path(event.node), self.location(event.node))
            }
            EventKind::Mock(call) => match call {
                trace::MockCall::Tick(status, inputs) if inputs.is_empty() => {
                    format!("{head} mock tick {} -> {status}", self.path(event.node))
                }
                trace::MockCall::Tick(status, inputs) => {
                    format!("{head} mock tick {}({inputs}) -> {status}", self.path(event.node))
                }
                trace::MockCall::Fault(why) => {
                    format!("{head} mock tick {} -> fault {}", self.path(event.node), trace::quote(why))
                }
                trace::MockCall::Halt => format!("{head} mock halt {}", self.path(event.node)),
            },
        }
    }

    /// One event as a JSON object, for `--trace json`.
    pub fn event_json(&self, event: &Event) -> serde_json::Value {
        let mut object = serde_json::json!({
            "t": event.time.as_secs_f64(),
            "node": event.node.0,
            "path": self.path(event.node),
        });
        let extra = match &event.kind {
            EventKind::Status { from, to } => {
                serde_json::json!({"event": "status", "from": from.name(), "to": to.name()})
            }
            EventKind::Write { name, value } => {
                serde_json::json!({"event": "write", "name": name, "value": trace::json_value(value)})
            }
            EventKind::Log(text) => serde_json::json!({"event": "log", "text": text}),
            EventKind::Say(text) => serde_json::json!({"event": "say", "text": text}),
            EventKind::Failed(why) => {
                serde_json::json!({"event": "failed", "reason": why, "location": self.location(event.node)})
            }
            EventKind::Fault(why) => {
                serde_json::json!({"event": "fault", "reason": why, "location": self.location(event.node)})
            }
            EventKind::Mock(call) => match call {
                trace::MockCall::Tick(status, inputs) => {
                    serde_json::json!({"event": "mock", "call": "tick", "status": status.name(), "inputs": inputs})
                }
                trace::MockCall::Fault(why) => serde_json::json!({"event": "mock", "call": "tick", "fault": why}),
                trace::MockCall::Halt => serde_json::json!({"event": "mock", "call": "halt"}),
            },
        };
        if let (Some(object), serde_json::Value::Object(extra)) = (object.as_object_mut(), extra) {
            object.extend(extra);
        }
        object
    }

    // -----------------------------------------------------------------------------------
    // The tick
    // -----------------------------------------------------------------------------------

    /// Ticks one node and records its status.
    pub(crate) fn tick_node(&mut self, id: u32) -> Status {
        let Some(node) = self.nodes.get(id as usize) else { return Status::Failure };
        let before = node.status;
        let fresh = before != Status::Running;
        let status = match node.op {
            Op::Sequence => self.sequence(id, fresh),
            Op::ReactiveSequence => self.reactive_sequence(id),
            Op::SequenceWithMemory => self.sequence_with_memory(id),
            Op::Fallback => self.fallback(id, fresh),
            Op::ReactiveFallback => self.reactive_fallback(id),
            Op::Parallel { success, failure } => self.parallel(id, fresh, success, failure),
            Op::ParallelAll { max_failures } => self.parallel_all(id, fresh, max_failures),
            Op::PipelineSequence => self.pipeline_sequence(id),
            Op::Recovery { retries } => self.recovery(id, fresh, retries),
            Op::RoundRobin { wrap_around } => self.round_robin(id, fresh, wrap_around),
            Op::Invert => self.invert(id),
            Op::ForceSuccess => self.force(id, Status::Success),
            Op::ForceFailure => self.force(id, Status::Failure),
            Op::Repeat { times } => self.repeat(id, fresh, times),
            Op::Retry { attempts } => self.retry(id, fresh, attempts),
            Op::Timeout { after } => self.timeout(id, fresh, after),
            Op::Delay { by } => self.delay(id, fresh, by),
            Op::Once => self.once(id),
            Op::Cooldown { period } => self.cooldown(id, period),
            Op::Rate { hz } => self.rate(id, hz),
            Op::UntilFailure => self.until_failure(id),
            Op::Wait { duration } => self.wait(id, fresh, duration),
            Op::Succeed => Status::Success,
            Op::Fail => Status::Failure,
            Op::Running => Status::Running,
            Op::Log { text } => self.log(id, text),
            Op::Check { expr } => self.check(id, expr),
            Op::Do { script } => self.run_script(id, script),
            Op::If { cond, has_else } => self.if_node(id, fresh, cond, has_else),
            Op::While { cond, has_else } => self.while_node(id, cond, has_else),
            Op::Switch { subject, arms } => self.switch(id, fresh, subject, arms),
            Op::For { iter, state } => self.for_node(id, fresh, iter, state),
            Op::Skill { index } => self.skill(id, fresh, index),
            Op::Call { frame } => self.call(id, fresh, frame),
        };
        self.record(id, before, status);
        status
    }

    #[inline]
    fn record(&mut self, id: u32, before: Status, status: Status) {
        if let Some(node) = self.nodes.get_mut(id as usize) {
            node.status = status;
            if self.tracing && before != status && node.traced {
                self.events.push(Event {
                    time: self.now,
                    node: NodeId(id),
                    kind: EventKind::Status { from: before, to: status },
                });
            }
        }
    }

    /// The `i`-th child of `id`.
    #[inline]
    pub(crate) fn kid(&self, id: u32, i: u32) -> u32 {
        let node = &self.nodes[id as usize];
        self.kids[(node.first + i) as usize]
    }

    #[inline]
    pub(crate) fn status_of(&self, id: u32) -> Status {
        self.nodes[id as usize].status
    }

    #[inline]
    pub(crate) fn node_mut(&mut self, id: u32) -> &mut Node {
        &mut self.nodes[id as usize]
    }

    /// Halts a node if it is RUNNING: its running children first, then itself.
    pub(crate) fn halt_node(&mut self, id: u32) {
        if self.status_of(id) != Status::Running {
            return;
        }
        let len = self.nodes[id as usize].len;
        for i in 0..len {
            let kid = self.kid(id, i);
            self.halt_node(kid);
        }
        if let Op::Skill { index } = self.nodes[id as usize].op {
            self.halt_skill(id, index);
        }
        // What a kind must forget when halted, it re-initialises when it starts again;
        // `count` is kept, because `once`, `cooldown` and `rate` remember across runs.
        self.node_mut(id).cursor = 0;
        self.record(id, Status::Running, Status::Idle);
    }

    /// Halts every running child of `id` but the `except`-th.
    pub(crate) fn halt_kids_except(&mut self, id: u32, except: Option<u32>) {
        let len = self.nodes[id as usize].len;
        for i in 0..len {
            if Some(i) != except {
                let kid = self.kid(id, i);
                self.halt_node(kid);
            }
        }
    }

    /// Halts every running child of `id` from the `from`-th on.
    pub(crate) fn halt_kids_from(&mut self, id: u32, from: u32) {
        let len = self.nodes[id as usize].len;
        for i in from..len {
            let kid = self.kid(id, i);
            self.halt_node(kid);
        }
    }

    // -----------------------------------------------------------------------------------
    // Evaluation
    // -----------------------------------------------------------------------------------

    pub(crate) fn eval_script(&mut self, index: u32) -> Result<Dynamic, EvalError> {
        let Some(script) = self.scripts.get(index as usize) else {
            return Err(EvalError::Runtime("no such expression".to_owned()));
        };
        script.eval(&self.engine, &mut self.scope, &mut self.bb, self.now)
    }

    /// Evaluates a condition; a value that is not a bool is a run-time error.
    pub(crate) fn eval_condition(&mut self, index: u32) -> Result<bool, EvalError> {
        let Some(script) = self.scripts.get(index as usize) else {
            return Err(EvalError::Runtime("no such expression".to_owned()));
        };
        match script.eval_bool(&self.engine, &mut self.scope, &mut self.bb, self.now)? {
            Ok(b) => Ok(b),
            Err(value) => Err(EvalError::Runtime(format!("the condition gave {}, not a bool", value.type_name()))),
        }
    }

    /// Runs a `do` script; with tracing on, its writes go to the trace.
    pub(crate) fn exec_script(&mut self, id: u32, index: u32) -> Result<(), EvalError> {
        let Some(script) = self.scripts.get(index as usize) else {
            return Err(EvalError::Runtime("no such script".to_owned()));
        };
        let (now, events) = (self.now, &mut self.events);
        // `run` calls back only when tracing
        script.run(
            &self.engine,
            &mut self.scope,
            &mut self.bb,
            now,
            &mut self.native_writes,
            self.tracing,
            |name, value| {
                events.push(Event {
                    time: now,
                    node: NodeId(id),
                    kind: EventKind::Write { name: name.to_owned(), value: value.clone() },
                });
            },
        )
    }

    /// The value of an argument.
    pub(crate) fn eval_arg(&mut self, index: u32) -> Result<Dynamic, EvalError> {
        let Some(arg) = self.args.get(index as usize) else {
            return Err(EvalError::Runtime("no such argument".to_owned()));
        };
        match arg {
            ArgSrc::Const(value) => Ok(value.clone()),
            ArgSrc::Name(slot, name) => self.bb.get(*slot, self.now).ok_or_else(|| EvalError::Unset(name.clone())),
            ArgSrc::Expr(script) => {
                let script = *script;
                self.eval_script(script)
            }
            &ArgSrc::Ranged { arg, port, node } => {
                let value = self.eval_arg(arg)?;
                in_range(value, port, node)
            }
            ArgSrc::Field(..) | ArgSrc::Interp(_) | ArgSrc::List(_) | ArgSrc::Map(_) => {
                // composite sources build a new value anyway; cloning the source is noise
                let src = arg.clone();
                self.eval_src(&src)
            }
        }
    }

    pub(crate) fn eval_src(&mut self, src: &ArgSrc) -> Result<Dynamic, EvalError> {
        match src {
            ArgSrc::Const(value) => Ok(value.clone()),
            ArgSrc::Name(slot, name) => self.bb.get(*slot, self.now).ok_or_else(|| EvalError::Unset(name.clone())),
            ArgSrc::Field(slot, name, fields) => {
                let mut value = self.bb.get(*slot, self.now).ok_or_else(|| EvalError::Unset(name.clone()))?;
                let mut path = name.clone();
                for field in fields {
                    path.push('.');
                    path.push_str(field);
                    let next = value.read_lock::<rhai::Map>().and_then(|map| map.get(field.as_str()).cloned());
                    value = next.ok_or_else(|| EvalError::Runtime(format!("`{path}` does not exist")))?;
                }
                Ok(value)
            }
            ArgSrc::Expr(script) => self.eval_script(*script),
            &ArgSrc::Ranged { arg, port, node } => {
                let value = self.eval_arg(arg)?;
                in_range(value, port, node)
            }
            ArgSrc::Interp(parts) => {
                let mut text = String::new();
                for part in parts {
                    match part {
                        Part::Text(t) => text.push_str(t),
                        Part::Expr(script) => text.push_str(&self.eval_script(*script)?.to_string()),
                    }
                }
                Ok(Dynamic::from(text))
            }
            ArgSrc::List(items) => {
                let mut list = rhai::Array::with_capacity(items.len());
                for item in items {
                    list.push(self.eval_src(item)?);
                }
                Ok(Dynamic::from_array(list))
            }
            ArgSrc::Map(entries) => {
                let mut map = rhai::Map::new();
                for (key, value) in entries {
                    map.insert(key.as_str().into(), self.eval_src(value)?);
                }
                Ok(Dynamic::from_map(map))
            }
        }
    }

    /// Reports why a node could not evaluate what it needs, and answers FAILURE.
    /// A sandbox limit and an argument out of range are faults; the rest are failures, with
    /// a line when tracing.
    pub(crate) fn failed(&mut self, id: u32, err: EvalError) -> Status {
        let why = match err {
            EvalError::Unset(name) => {
                format!("reads `{name}`, which is not set (the skill that binds it failed or has not run)")
            }
            EvalError::Runtime(message) => message,
            EvalError::Limit(message) | EvalError::OutOfRange(message) => return self.fault(id, message),
        };
        if self.tracing {
            self.event(id, EventKind::Failed(why));
        }
        Status::Failure
    }

    /// Records a fault at a node: a skill error, a sandbox limit, or a computed argument
    /// out of its port's range.
    pub(crate) fn fault(&mut self, id: u32, message: String) -> Status {
        self.faults += 1;
        self.events.push(Event { time: self.now, node: NodeId(id), kind: EventKind::Fault(message) });
        Status::Failure
    }

    pub(crate) fn event(&mut self, id: u32, kind: EventKind) {
        self.events.push(Event { time: self.now, node: NodeId(id), kind });
    }

    /// A duration argument in nanoseconds (seconds as a float or an int).
    pub(crate) fn duration_arg(&mut self, index: u32) -> Result<i64, EvalError> {
        let value = self.eval_arg(index)?;
        let seconds = number(&value).ok_or_else(|| {
            EvalError::Runtime(format!("a duration should be a number of seconds, found {}", value.type_name()))
        })?;
        Ok(i64::try_from(crate::clock::nanos_of(seconds)).unwrap_or(i64::MAX))
    }

    /// Starts a node's timer: `limit` the duration argument in nanoseconds, `since` now.
    pub(crate) fn start_timer(&mut self, id: u32, duration: u32) -> Result<(), EvalError> {
        let limit = self.duration_arg(duration)?;
        let now = self.now;
        let node = self.node_mut(id);
        node.limit = limit;
        node.since = now;
        Ok(())
    }

    /// An integer argument, or `default` when it is absent.
    pub(crate) fn int_arg(&mut self, index: u32, default: i64) -> Result<i64, EvalError> {
        if index == NONE {
            return Ok(default);
        }
        let value = self.eval_arg(index)?;
        value.as_int().map_err(|found| EvalError::Runtime(format!("expected an int, found {found}")))
    }

    /// A boolean argument, or `default` when it is absent.
    pub(crate) fn bool_arg(&mut self, index: u32, default: bool) -> Result<bool, EvalError> {
        if index == NONE {
            return Ok(default);
        }
        let value = self.eval_arg(index)?;
        value.as_bool().map_err(|found| EvalError::Runtime(format!("expected a bool, found {found}")))
    }

    pub(crate) fn elapsed(&self, id: u32) -> i64 {
        i64::try_from(self.now.since(self.nodes[id as usize].since)).unwrap_or(i64::MAX)
    }

    /// Sets a local slot, with a trace line.
    pub(crate) fn bind(&mut self, id: u32, slot: u32, name: &str, value: Dynamic) {
        if self.tracing {
            self.event(id, EventKind::Write { name: name.to_owned(), value: value.clone() });
        }
        self.bb.set_local(slot, value);
    }
}

/// `value` when it is in `port`'s range; a number outside it is an [`EvalError::OutOfRange`]
/// in the checker's words. What is not a number is left to the node, which says what it wanted.
fn in_range(value: Dynamic, port: &PortSpec, node: &str) -> Result<Dynamic, EvalError> {
    match number(&value).and_then(|x| port.out_of_range(node, x, &port.show(x))) {
        Some(out) => Err(EvalError::OutOfRange(format!("{}: {}", out.message, out.hint))),
        None => Ok(value),
    }
}

/// A number as f64: floats and ints.
pub(crate) fn number(value: &Dynamic) -> Option<f64> {
    value.as_float().ok().or_else(|| value.as_int().ok().map(|i| i as f64))
}
