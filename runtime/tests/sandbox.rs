//! Runaway scripts stop with a located fault: endless loops, huge strings and arrays,
//! deep recursion. Each must end well within a second; the watchdog here only guards
//! against a hang.

#![allow(clippy::disallowed_methods, reason = "the watchdog measures wall-clock time")]

mod support;

use std::time::{Duration, Instant};

use arbor_runtime::Status;
use support::Harness;

/// Ticks `source` once; returns the root's status and its trace lines.
fn tick_once(source: &str) -> (Status, Vec<String>, u32) {
    let start = Instant::now();
    let mut h = Harness::new(source);
    let (status, lines) = h.tick();
    assert!(start.elapsed() < Duration::from_secs(5), "took {:?}", start.elapsed());
    (status, lines, h.tree.faults())
}

#[test]
fn an_endless_condition_is_a_fault_at_its_node() {
    let (status, lines, faults) = tick_once("tree main {\n  check { loop {} }\n}\n");
    assert_eq!(status, Status::Failure);
    assert_eq!(faults, 1);
    assert_eq!(
        lines,
        [
            "fault: main/check at main.tree:2:3: the script ran too long (more operations than the sandbox allows)",
            "main/check IDLE -> FAILURE",
            "main IDLE -> FAILURE",
        ]
    );
}

#[test]
fn an_endless_script_is_a_fault_at_its_node() {
    let (status, lines, faults) =
        tick_once("tree main {\n  sequence {\n    do { let n = 0; while true { n += 1; } }\n  }\n}\n");
    assert_eq!((status, faults), (Status::Failure, 1));
    assert_eq!(
        lines[0],
        "fault: main/sequence/do at main.tree:3:5: the script ran too long (more operations than the sandbox allows)"
    );
}

#[test]
fn a_gigabyte_string_is_refused() {
    let (status, lines, faults) = tick_once("tree main {\n  do { let s = \"ab\"; loop { s += s; } }\n}\n");
    assert_eq!((status, faults), (Status::Failure, 1));
    assert_eq!(lines[0], "fault: main/do at main.tree:2:3: the script built a value too large: length of string");
}

#[test]
fn an_endless_array_is_refused() {
    let (status, lines, faults) = tick_once("tree main {\n  do { let a = []; loop { a.push(1); } }\n}\n");
    assert_eq!((status, faults), (Status::Failure, 1));
    assert_eq!(lines[0], "fault: main/do at main.tree:2:3: the script built a value too large: size of array/blob");
}

#[test]
fn deep_recursion_is_refused() {
    let (status, lines, faults) =
        tick_once("tree main {\n  do {\n    fn deeper(n) { deeper(n + 1) }\n    deeper(0);\n  }\n}\n");
    assert_eq!((status, faults), (Status::Failure, 1));
    assert_eq!(lines[0], "fault: main/do at main.tree:2:3: the script called functions too deeply (stack limit)");
}

#[test]
fn a_run_time_error_is_a_failure_not_a_fault() {
    let (status, lines, faults) = tick_once("tree main {\n  check 1 / (global.zero ?? 0) > 0\n}\n");
    assert_eq!((status, faults), (Status::Failure, 0));
    assert_eq!(lines[0], "main/check failed: division by zero: 1 / 0 (main.tree:2:3)");
}

#[test]
fn a_fault_does_not_stop_the_run() {
    // the faulting branch fails; the fallback goes on to its next child
    let (status, lines, faults) =
        tick_once("tree main {\n  fallback {\n    do { loop {} }\n    log(\"recovered\")\n  }\n}\n");
    assert_eq!((status, faults), (Status::Success, 1));
    assert!(lines.contains(&"log \"recovered\"".to_owned()), "{lines:#?}");
}

/// Trees calling trees in a chain are inlined one level each: past `MAX_DEPTH` the
/// program is refused when it compiles, instead of overflowing the stack while ticking.
/// Deep enough to matter, shallow enough for a test thread's 2 MiB stack in a debug build
/// (`arbor run` ticks on the main thread, in release, where 1,000 levels are far from the
/// limit: 6,000 were measured to be fine).
const CHAIN: usize = 300;

#[test]
fn a_long_chain_of_tree_calls_is_refused_not_a_stack_overflow() {
    let chain = |n: usize| {
        let mut text = String::from("tree main { t0() }\n");
        for i in 0..n - 1 {
            text.push_str(&format!("tree t{i} {{ t{} () }}\n", i + 1).replace(" ()", "()"));
        }
        text.push_str(&format!("tree t{} {{ succeed }}\n", n - 1));
        text
    };
    let registry = support::registry(&support::halts());
    // a chain of 300: compiles and runs
    let mut tree = support::build(&chain(CHAIN), &registry, &arbor_runtime::CompileOptions::default());
    assert_eq!(tree.tick(&arbor_runtime::SimClock::at_rate(10.0)), Status::Success);
    // far deeper: one error at the call that goes too deep
    let Err(diags) = arbor_runtime::compile_source("main.tree", &chain(20_000), &registry, &Default::default()) else {
        panic!("a chain of 20,000 calls compiled");
    };
    let codes: Vec<&str> = diags.iter().map(|d| d.code).collect();
    assert_eq!(codes, ["too-deep"]);
    assert_eq!(diags[0].message, "the program nests 20001 levels deep once its tree calls are inlined; at most 1000");
}

/// A skill whose output does not have the type its spec declares is a fault, and the name
/// stays unset.
#[test]
fn an_output_of_the_wrong_type_is_a_fault() {
    let (status, lines, faults) = tick_once("tree main {\n  liar() -> text\n  log(\"{text}\")\n}\n");
    assert_eq!((status, faults), (Status::Failure, 1));
    assert_eq!(
        lines[0],
        "fault: main/liar at main.tree:2:3: skill `liar` output i64 for `text`, where its spec says string"
    );
}
