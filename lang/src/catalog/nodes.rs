//! The built-in node kinds: composites, decorators and leaves (DESIGN §3).
//!
//! One `pub const` per kind; [`ALL`] lists them. They follow BehaviorTree.CPP 4.x, and where
//! it is ambiguous the table in DESIGN §3 decides. A node *finishes* when it returns SUCCESS
//! or FAILURE; a RUNNING node that its parent stops ticking is *halted* and returns to IDLE.
//! Times are simulated time, never the wall clock.
//!
//! `repeat` and `retry` yield between attempts like BehaviorTree.CPP 4.x: when the child
//! finished within this tick (it was IDLE before it), they return RUNNING and start the next
//! attempt on the next tick, so `repeat(3) { succeed }` takes three ticks and never spins.
//!
//! The special forms `check`, `do`, `if`, `while`, `switch` and `for` are grammar, not
//! catalog entries.

use super::{Always, NodeSpec, PortSpec, PortType, Range, Turns};

/// The built-in node kinds, one variant per spec of [`ALL`]. The runtime compiles each
/// variant to its own code; a new one is a spec here, a variant, and a function in
/// `runtime/src/nodes/`, and the compiler lists whatever else must learn it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Builtin {
    Sequence,
    ReactiveSequence,
    SequenceWithMemory,
    Fallback,
    ReactiveFallback,
    Parallel,
    ParallelAll,
    PipelineSequence,
    Recovery,
    RoundRobin,
    Invert,
    ForceSuccess,
    ForceFailure,
    Repeat,
    Retry,
    Timeout,
    Delay,
    Once,
    Cooldown,
    Rate,
    UntilFailure,
    Wait,
    Succeed,
    Fail,
    Running,
    Log,
}

/// Every built-in node kind.
pub const ALL: &[&NodeSpec] = &[
    &SEQUENCE,
    &REACTIVE_SEQUENCE,
    &SEQUENCE_WITH_MEMORY,
    &FALLBACK,
    &REACTIVE_FALLBACK,
    &PARALLEL,
    &PARALLEL_ALL,
    &PIPELINE_SEQUENCE,
    &RECOVERY,
    &ROUND_ROBIN,
    &INVERT,
    &FORCE_SUCCESS,
    &FORCE_FAILURE,
    &REPEAT,
    &RETRY,
    &TIMEOUT,
    &DELAY,
    &ONCE,
    &COOLDOWN,
    &RATE,
    &UNTIL_FAILURE,
    &WAIT,
    &SUCCEED,
    &FAIL,
    &RUNNING,
    &LOG,
];

// ---------------------------------------------------------------------------------------
// Composites
// ---------------------------------------------------------------------------------------

/// `sequence`: what it does is its `description`.
pub const SEQUENCE: NodeSpec = NodeSpec {
    peer: "Sequence",
    ends_on: &[Always::Failure, Always::Running],
    description: "Ticks its children in order until one fails.\n\
        - child SUCCESS: tick the next child in the same tick; after the last, SUCCESS\n\
        - child RUNNING: RUNNING; the next tick resumes at this child (earlier children are not ticked again)\n\
        - child FAILURE: halt the rest, FAILURE; the next tick starts from the first child",
    example: r#"sequence "greet" { turn_to(target: "entrance") say(text: "Hello!") }"#,
    ..NodeSpec::composite("sequence", Builtin::Sequence)
};

/// `reactive_sequence`: what it does is its `description`.
pub const REACTIVE_SEQUENCE: NodeSpec = NodeSpec {
    peer: "ReactiveSequence",
    ends_on: &[Always::Failure, Always::Running],
    description: "Ticks its children in order from the first on every tick: earlier children are guards that must keep holding while a later one runs.\n\
        - child SUCCESS: tick the next child; after the last, SUCCESS\n\
        - child RUNNING: halt any other running child, RUNNING; the next tick starts again from the first child\n\
        - child FAILURE: halt the running children (the action under a guard that turned false), FAILURE",
    example: r#"reactive_sequence { detect_face() approach(person: "Alice") }"#,
    ..NodeSpec::composite("reactive_sequence", Builtin::ReactiveSequence)
};

/// `sequence_with_memory`: what it does is its `description`.
pub const SEQUENCE_WITH_MEMORY: NodeSpec = NodeSpec {
    peer: "SequenceWithMemory",
    ends_on: &[Always::Failure, Always::Running],
    description: "Ticks its children in order, and a failure does not make it start over: done children stay done until the whole sequence succeeds or is halted.\n\
        - child SUCCESS: tick the next child; after the last, SUCCESS\n\
        - child RUNNING: RUNNING; the next tick resumes at this child\n\
        - child FAILURE: FAILURE; the next tick ticks the failed child again, not the ones before it",
    example: r#"sequence_with_memory { navigate(to: "platform 1") say(text: "This is platform 1.") }"#,
    ..NodeSpec::composite("sequence_with_memory", Builtin::SequenceWithMemory)
};

/// `fallback`: what it does is its `description`.
pub const FALLBACK: NodeSpec = NodeSpec {
    peer: "Fallback",
    ends_on: &[Always::Success, Always::Running],
    description: "Tries its children in order until one succeeds.\n\
        - child SUCCESS: halt the rest, SUCCESS; the next tick starts from the first child\n\
        - child RUNNING: RUNNING; the next tick resumes at this child (earlier children are not ticked again)\n\
        - child FAILURE: tick the next child in the same tick; after the last, FAILURE",
    example: r#"fallback { navigate(to: "cafe") say(text: "I cannot get to the cafe.") }"#,
    ..NodeSpec::composite("fallback", Builtin::Fallback)
};

/// `reactive_fallback`: what it does is its `description`.
pub const REACTIVE_FALLBACK: NodeSpec = NodeSpec {
    peer: "ReactiveFallback",
    ends_on: &[Always::Success, Always::Running],
    description: "Tries its children in order from the first on every tick: a higher-priority child that becomes ready takes over from a lower one that runs.\n\
        - child SUCCESS: halt the running children, SUCCESS\n\
        - child RUNNING: halt any other running child (a lower-priority one that was running), RUNNING; the next tick starts again from the first child\n\
        - child FAILURE: tick the next child; after the last, FAILURE",
    example: r#"reactive_fallback { detect_face() turn_to(target: "entrance") }"#,
    ..NodeSpec::composite("reactive_fallback", Builtin::ReactiveFallback)
};

/// `parallel`: what it does is its `description`.
pub const PARALLEL: NodeSpec = NodeSpec {
    peer: "Parallel",
    inputs: &[
        PortSpec::optional(
            "success",
            PortType::Int,
            "-1",
            "how many children must succeed for SUCCESS; negative counts from the end: -1 = all of them, -2 = all but one",
        ),
        PortSpec::optional(
            "failure",
            PortType::Int,
            "1",
            "how many children must fail for FAILURE; negative counts from the end: -1 = all of them",
        ),
    ],
    description: "Ticks all its children on every tick and counts their results; a child that finished is not ticked again until the parallel finishes.\n\
        - child SUCCESS: once `success` children have succeeded, halt the running ones, SUCCESS\n\
        - child RUNNING: ticked again next tick; RUNNING while neither threshold is reached\n\
        - child FAILURE: once `failure` children have failed, or `success` successes can no longer be reached, halt the running ones, FAILURE",
    example: r#"parallel(success: 1) { wait(2s) say(text: "Hello!") }"#,
    ..NodeSpec::composite("parallel", Builtin::Parallel)
};

/// `parallel_all`: what it does is its `description`.
pub const PARALLEL_ALL: NodeSpec = NodeSpec {
    peer: "ParallelAll",
    inputs: &[PortSpec::optional(
        "max_failures",
        PortType::Int,
        "1",
        "how many children may fail before the whole is a FAILURE, counted when all are done; negative counts from the end: -1 = all of them",
    )],
    description: "Ticks all its children on every tick until every one has finished, then answers by how many failed; a child that finished is not ticked again in this run.\n\
        - child SUCCESS or FAILURE: done for this run; when the last child finishes, FAILURE if at least `max_failures` failed, else SUCCESS\n\
        - child RUNNING: ticked again next tick; RUNNING while any child runs",
    example: r#"parallel_all { say(text: "Hello!") wait(1s) }"#,
    ..NodeSpec::composite("parallel_all", Builtin::ParallelAll)
};

/// `pipeline_sequence`: what it does is its `description`.
pub const PIPELINE_SEQUENCE: NodeSpec = NodeSpec {
    peer: "PipelineSequence",
    ends_on: &[Always::Failure, Always::Running],
    description: "Ticks its children in order on every tick, from the first, and goes past a child that still runs once a later child has been reached: each earlier step keeps being redone while the later ones run (Nav2's way to replan while following a path).\n\
        - child SUCCESS: tick the next child; after the last, halt the running children, SUCCESS\n\
        - child RUNNING: if no later child has been reached yet, RUNNING (the next tick starts again from the first child); otherwise tick the next child\n\
        - child FAILURE: halt the running children, FAILURE",
    example: r#"pipeline_sequence { wait(1s) say(text: "Still following.") }"#,
    ..NodeSpec::composite("pipeline_sequence", Builtin::PipelineSequence)
};

/// `recovery`: what it does is its `description`.
pub const RECOVERY: NodeSpec = NodeSpec {
    peer: "RecoveryNode",
    inputs: &[PortSpec::optional(
        "retries",
        PortType::Int,
        "1",
        "how many times the second child may run to make the first succeed",
    )
    .within(Range::NonNegative)],
    positional: Some("retries"),
    children: super::Children::Exactly(2),
    ends_on: &[Always::Success, Always::Running],
    description: "Runs its first child, and when that fails runs the second — a recovery — and then the first again, up to `retries` recoveries (Nav2's RecoveryNode).\n\
        - first child SUCCESS: halt the second, SUCCESS, and the recoveries are counted from zero again\n\
        - first child RUNNING or second child RUNNING: RUNNING\n\
        - first child FAILURE: after `retries` recoveries, FAILURE; otherwise tick the second child in the same tick\n\
        - second child SUCCESS: count a recovery and tick the first child again in the same tick\n\
        - second child FAILURE: FAILURE",
    example: r#"recovery(2) { navigate(to: "cafe") say(text: "Excuse me, please.") }"#,
    ..NodeSpec::composite("recovery", Builtin::Recovery)
};

/// `round_robin`: what it does is its `description`.
pub const ROUND_ROBIN: NodeSpec = NodeSpec {
    peer: "RoundRobin",
    inputs: &[PortSpec::optional(
        "wrap_around",
        PortType::Bool,
        "false",
        "after the last child fails, go on with the first in the same run",
    )],
    ends_on: &[Always::Running],
    description: "Tries its children in turn, and the next run starts at the child after the one that last succeeded (Nav2's RoundRobin: each recovery in turn).\n\
        - child SUCCESS: halt the running children, SUCCESS; the next run starts at the next child (at the first, after the last)\n\
        - child RUNNING: RUNNING; the next tick resumes at this child\n\
        - child FAILURE: tick the next child in the same tick; FAILURE once every child has failed in this run, or, without `wrap_around`, after the last child fails; the next run starts at the first child",
    example: r#"round_robin { say(text: "Excuse me.") wait(2s) }"#,
    ..NodeSpec::composite("round_robin", Builtin::RoundRobin)
};

// ---------------------------------------------------------------------------------------
// Decorators
// ---------------------------------------------------------------------------------------

/// `invert`: what it does is its `description`.
pub const INVERT: NodeSpec = NodeSpec {
    peer: "Inverter",
    turns: Some(Turns { success: Always::Failure, failure: Always::Success }),
    description: "Swaps its child's SUCCESS and FAILURE.\n\
        - child SUCCESS: FAILURE\n\
        - child RUNNING: RUNNING\n\
        - child FAILURE: SUCCESS",
    example: "invert { detect_face() }",
    ..NodeSpec::decorator("invert", Builtin::Invert)
};

/// `force_success`: what it does is its `description`.
pub const FORCE_SUCCESS: NodeSpec = NodeSpec {
    peer: "ForceSuccess",
    turns: Some(Turns { success: Always::Success, failure: Always::Success }),
    description: "Succeeds whenever its child finishes: for optional steps.\n\
        - child SUCCESS: SUCCESS\n\
        - child RUNNING: RUNNING\n\
        - child FAILURE: SUCCESS",
    example: r#"force_success { say(text: "Welcome to the station!") }"#,
    ..NodeSpec::decorator("force_success", Builtin::ForceSuccess)
};

/// `force_failure`: what it does is its `description`.
pub const FORCE_FAILURE: NodeSpec = NodeSpec {
    peer: "ForceFailure",
    turns: Some(Turns { success: Always::Failure, failure: Always::Failure }),
    description: "Fails whenever its child finishes: to run a step and still try the next child of a fallback.\n\
        - child SUCCESS: FAILURE\n\
        - child RUNNING: RUNNING\n\
        - child FAILURE: FAILURE",
    example: r#"force_failure { log("tried the lift") }"#,
    ..NodeSpec::decorator("force_failure", Builtin::ForceFailure)
};

/// `repeat`: what it does is its `description`.
pub const REPEAT: NodeSpec = NodeSpec {
    peer: "Repeat",
    inputs: &[PortSpec::optional(
        "times",
        PortType::Int,
        "-1",
        "how many successes to run; -1 (or leaving it out) = forever",
    )
    .within(Range::Count)],
    positional: Some("times"),
    description: "Runs its child again each time it succeeds, `times` times in all, or forever when `times` is -1 or left out.\n\
        - child SUCCESS: count it; after `times` successes, SUCCESS; otherwise start the child again: on the next tick (returning RUNNING) if it finished within this tick, so `repeat(3) { succeed }` takes three ticks\n\
        - child RUNNING: RUNNING\n\
        - child FAILURE: FAILURE; the count starts over on the next activation",
    example: r#"repeat(3) { say(text: "Hello!") }"#,
    ..NodeSpec::decorator("repeat", Builtin::Repeat)
};

/// `retry`: what it does is its `description`.
pub const RETRY: NodeSpec = NodeSpec {
    peer: "RetryUntilSuccessful",
    inputs: &[PortSpec::required(
        "attempts",
        PortType::Int,
        "how many tries in all before giving up; -1 = until it succeeds",
    )
    .within(Range::Count)],
    positional: Some("attempts"),
    description: "Runs its child again when it fails, up to `attempts` tries in all.\n\
        - child SUCCESS: SUCCESS\n\
        - child RUNNING: RUNNING\n\
        - child FAILURE: count it; after `attempts` failures, FAILURE; otherwise start the child again: on the next tick (returning RUNNING) if it finished within this tick",
    example: r#"retry(3) { navigate(to: "kiosk") }"#,
    ..NodeSpec::decorator("retry", Builtin::Retry)
};

/// `timeout`: what it does is its `description`.
pub const TIMEOUT: NodeSpec = NodeSpec {
    peer: "Timeout",
    inputs: &[PortSpec::required(
        "after",
        PortType::Duration,
        "how long the child may run, from the decorator's first tick",
    )],
    positional: Some("after"),
    description: "Gives its child a time limit, counted from the decorator's first tick.\n\
        - child SUCCESS: SUCCESS\n\
        - child RUNNING: RUNNING; once `after` has passed, halt the child, FAILURE\n\
        - child FAILURE: FAILURE",
    example: r#"timeout(5s) { navigate(to: "cafe") }"#,
    ..NodeSpec::decorator("timeout", Builtin::Timeout)
};

/// `delay`: what it does is its `description`.
pub const DELAY: NodeSpec = NodeSpec {
    peer: "Delay",
    inputs: &[PortSpec::required(
        "by",
        PortType::Duration,
        "how long to wait before the child's first tick",
    )],
    positional: Some("by"),
    description: "Waits `by` before starting its child: RUNNING without ticking the child until then; each activation waits again, and halting it cancels the wait.\n\
        - child SUCCESS: SUCCESS\n\
        - child RUNNING: RUNNING\n\
        - child FAILURE: FAILURE",
    example: r#"delay(500ms) { say(text: "Welcome!") }"#,
    ..NodeSpec::decorator("delay", Builtin::Delay)
};

/// `once`: what it does is its `description`.
pub const ONCE: NodeSpec = NodeSpec {
    peer: "RunOnce",
    description: "Runs its child to completion once; afterwards it returns that result without ticking the child again, for the rest of the run.\n\
        - child SUCCESS: SUCCESS, and SUCCESS on every later tick\n\
        - child RUNNING: RUNNING (halting it before it finishes lets the next activation start over)\n\
        - child FAILURE: FAILURE, and FAILURE on every later tick",
    example: r#"once { say(text: "Good morning!") }"#,
    ..NodeSpec::decorator("once", Builtin::Once)
};

/// `cooldown`: what it does is its `description`.
pub const COOLDOWN: NodeSpec = NodeSpec {
    inputs: &[PortSpec::required(
        "period",
        PortType::Duration,
        "how long after the child finishes it may not start again",
    )],
    positional: Some("period"),
    description: "Keeps its child from starting again within `period` after it finished: while cooling down it returns FAILURE without ticking the child.\n\
        - child SUCCESS: SUCCESS; then FAILURE, child untouched, until `period` has passed\n\
        - child RUNNING: RUNNING\n\
        - child FAILURE: FAILURE; then FAILURE, child untouched, until `period` has passed",
    example: r#"cooldown(30s) { say(text: "Please mind the gap.") }"#,
    ..NodeSpec::decorator("cooldown", Builtin::Cooldown)
};

/// `rate`: what it does is its `description`.
pub const RATE: NodeSpec = NodeSpec {
    peer: "RateController",
    inputs: &[PortSpec::required(
        "hz",
        PortType::Float,
        "how many times a second the child may start",
    )
    .within(Range::Positive)],
    positional: Some("hz"),
    description: "Throttles its child: a finished child is started again only when 1/hz has passed since it last started; until then the node returns RUNNING without ticking it.\n\
        - child SUCCESS: SUCCESS\n\
        - child RUNNING: RUNNING; a running child is ticked on every tick\n\
        - child FAILURE: FAILURE",
    example: "rate(2.0) { detect_face() }",
    ..NodeSpec::decorator("rate", Builtin::Rate)
};

/// `until_failure`: what it does is its `description`.
pub const UNTIL_FAILURE: NodeSpec = NodeSpec {
    peer: "KeepRunningUntilFailure",
    description: "Runs its child again and again until it fails.\n\
        - child SUCCESS: RUNNING; the child starts again on the next tick\n\
        - child RUNNING: RUNNING\n\
        - child FAILURE: FAILURE",
    example: "until_failure { detect_face() }",
    ..NodeSpec::decorator("until_failure", Builtin::UntilFailure)
};

// ---------------------------------------------------------------------------------------
// Leaves
// ---------------------------------------------------------------------------------------

/// `wait`: what it does is its `description`.
pub const WAIT: NodeSpec = NodeSpec {
    inputs: &[PortSpec::required("duration", PortType::Duration, "how long to wait")],
    positional: Some("duration"),
    description: "Waits: RUNNING until `duration` of simulated time has passed since it started, then SUCCESS. Halting it resets the wait.",
    example: "wait(2s)",
    ..NodeSpec::leaf("wait", Builtin::Wait)
};

/// `succeed`: what it does is its `description`.
pub const SUCCEED: NodeSpec = NodeSpec {
    peer: "AlwaysSuccess",
    always: Some(Always::Success),
    description: "Returns SUCCESS at once, every time.",
    example: r#"fallback { navigate(to: "cafe") succeed }"#,
    ..NodeSpec::leaf("succeed", Builtin::Succeed)
};

/// `fail`: what it does is its `description`.
pub const FAIL: NodeSpec = NodeSpec {
    peer: "AlwaysFailure",
    always: Some(Always::Failure),
    description: "Returns FAILURE at once, every time.",
    example: r#"sequence { say(text: "I cannot help with that.") fail }"#,
    ..NodeSpec::leaf("fail", Builtin::Fail)
};

/// `running`: what it does is its `description`.
pub const RUNNING: NodeSpec = NodeSpec {
    always: Some(Always::Running),
    description: "Returns RUNNING every time: it never finishes on its own, only when its parent halts it.",
    example: "timeout(2s) { running }",
    ..NodeSpec::leaf("running", Builtin::Running)
};

/// `log`: what it does is its `description`.
pub const LOG: NodeSpec = NodeSpec {
    inputs: &[PortSpec::required("text", PortType::String, "what to write; `{expr}` interpolation is allowed")],
    positional: Some("text"),
    description: "Writes `text` to the trace as a `log` line, then returns SUCCESS in the same tick.",
    example: r#"log("arrived at the cafe")"#,
    ..NodeSpec::leaf("log", Builtin::Log)
};
