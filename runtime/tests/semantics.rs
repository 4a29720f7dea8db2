//! Tick-by-tick semantics of every node kind, special form and decorator, against the
//! contract in `docs/LANGUAGE.md` ("Execution semantics").
//!
//! Each test writes down the whole trace it expects for every tick (the harness ticks at
//! 10 Hz: the first tick at t=0, then t=0.1, 0.2, …) and compares it line for line. Only
//! changes of a node's status are traced, so a node that answers the same as on its last
//! tick does not appear.

mod support;

use arbor_runtime::Clock;
use arbor_runtime::Status::{self, Failure, Running, Success};
use support::Harness;

/// Ticks once and asserts the root's status and the whole trace of that tick.
#[track_caller]
fn step(h: &mut Harness, status: Status, expected: &[&str]) {
    let (got, lines) = h.tick();
    let expected: Vec<String> = expected.iter().map(|l| (*l).to_owned()).collect();
    assert_eq!((got, lines), (status, expected), "the tick at t={}", h.clock.now());
}

/// Halts the whole tree and asserts the trace lines of the halt.
#[track_caller]
fn halt(h: &mut Harness, expected: &[&str]) {
    let lines = h.halt();
    let expected: Vec<String> = expected.iter().map(|l| (*l).to_owned()).collect();
    assert_eq!(lines, expected, "the halt");
}

fn global_int(h: &Harness, name: &str) -> Option<i64> {
    h.tree.global(name).and_then(|v| v.as_int().ok())
}

// ---------------------------------------------------------------------------------------
// sequence
// ---------------------------------------------------------------------------------------

#[test]
fn sequence_ticks_successful_children_in_one_tick() {
    let mut h = Harness::new(
        r#"
tree main {
  sequence {
    succeed
    log("a")
    action(ticks: 0)
  }
}"#,
    );
    step(
        &mut h,
        Success,
        &[
            "main/sequence/succeed IDLE -> SUCCESS",
            "log \"a\"",
            "main/sequence/log IDLE -> SUCCESS",
            "main/sequence/action IDLE -> SUCCESS",
            "main/sequence IDLE -> SUCCESS",
            "main IDLE -> SUCCESS",
        ],
    );
}

#[test]
fn sequence_resumes_at_the_running_child() {
    let mut h = Harness::new(
        r#"
tree main {
  sequence {
    do { global.n = (global.n ?? 0) + 1; }
    action(ticks: 2) -> started
    log("n = {global.n}, started {started}")
  }
}"#,
    );
    // t=0: the `do` runs once, the action starts
    step(
        &mut h,
        Running,
        &[
            "main/sequence/do global.n = 1",
            "main/sequence/do IDLE -> SUCCESS",
            "main/sequence/action IDLE -> RUNNING",
            "main/sequence IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    // t=0.1: only the action is ticked; the `do` is not run again
    step(&mut h, Running, &[]);
    // t=0.2: the action succeeds; the sequence goes on in the same tick
    step(
        &mut h,
        Success,
        &[
            "main/sequence/action started = 1",
            "main/sequence/action RUNNING -> SUCCESS",
            "log \"n = 1, started 1\"",
            "main/sequence/log IDLE -> SUCCESS",
            "main/sequence RUNNING -> SUCCESS",
            "main RUNNING -> SUCCESS",
        ],
    );
    assert_eq!(global_int(&h, "n"), Some(1));
}

#[test]
fn sequence_starts_again_at_the_first_child_after_a_failure() {
    let mut h = Harness::new(
        r#"
tree main {
  sequence {
    do { global.n = (global.n ?? 0) + 1; }
    log("run {global.n}")
    check global.ok ?? true
    action(ticks: 1)
  }
}"#,
    );
    h.set("ok", false);
    step(
        &mut h,
        Failure,
        &[
            "main/sequence/do global.n = 1",
            "main/sequence/do IDLE -> SUCCESS",
            "log \"run 1\"",
            "main/sequence/log IDLE -> SUCCESS",
            "main/sequence/check IDLE -> FAILURE",
            "main/sequence IDLE -> FAILURE",
            "main IDLE -> FAILURE",
        ],
    );
    // the next tick starts from the `do` again
    step(&mut h, Failure, &["main/sequence/do global.n = 2", "log \"run 2\""]);
    assert_eq!(global_int(&h, "n"), Some(2));
    h.set("ok", true);
    step(
        &mut h,
        Running,
        &[
            "main/sequence/do global.n = 3",
            "log \"run 3\"",
            "main/sequence/check FAILURE -> SUCCESS",
            "main/sequence/action IDLE -> RUNNING",
            "main/sequence FAILURE -> RUNNING",
            "main FAILURE -> RUNNING",
        ],
    );
    step(
        &mut h,
        Success,
        &["main/sequence/action RUNNING -> SUCCESS", "main/sequence RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"],
    );
    assert_eq!(global_int(&h, "n"), Some(3));
}

#[test]
fn sequence_does_not_re_tick_its_guard_under_a_running_action() {
    let mut h = Harness::new(
        r#"
tree main {
  sequence {
    check global.ok ?? true
    action(ticks: 2, name: "a")
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/sequence/check IDLE -> SUCCESS",
            "main/sequence/action IDLE -> RUNNING",
            "main/sequence IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    h.set("ok", false);
    // the guard is behind the cursor: the action keeps running and finishes
    step(&mut h, Running, &[]);
    step(
        &mut h,
        Success,
        &["main/sequence/action RUNNING -> SUCCESS", "main/sequence RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"],
    );
    assert!(h.halted().is_empty());
    // a new run ticks the guard again
    step(
        &mut h,
        Failure,
        &["main/sequence/check SUCCESS -> FAILURE", "main/sequence SUCCESS -> FAILURE", "main SUCCESS -> FAILURE"],
    );
}

// ---------------------------------------------------------------------------------------
// reactive_sequence
// ---------------------------------------------------------------------------------------

#[test]
fn reactive_sequence_re_ticks_earlier_children_every_tick() {
    let mut h = Harness::new(
        r#"
tree main {
  reactive_sequence {
    do { global.n = (global.n ?? 0) + 1; }
    log("guard {global.n}")
    action(ticks: 2)
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/do global.n = 1",
            "main/reactive_sequence/do IDLE -> SUCCESS",
            "log \"guard 1\"",
            "main/reactive_sequence/log IDLE -> SUCCESS",
            "main/reactive_sequence/action IDLE -> RUNNING",
            "main/reactive_sequence IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    step(&mut h, Running, &["main/reactive_sequence/do global.n = 2", "log \"guard 2\""]);
    step(
        &mut h,
        Success,
        &[
            "main/reactive_sequence/do global.n = 3",
            "log \"guard 3\"",
            "main/reactive_sequence/action RUNNING -> SUCCESS",
            "main/reactive_sequence RUNNING -> SUCCESS",
            "main RUNNING -> SUCCESS",
        ],
    );
    assert_eq!(global_int(&h, "n"), Some(3));
}

#[test]
fn reactive_sequence_halts_the_action_when_its_guard_turns_false() {
    let mut h = Harness::new(
        r#"
tree main {
  reactive_sequence {
    check global.ok ?? true
    action(ticks: 5, name: "a")
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/check IDLE -> SUCCESS",
            "main/reactive_sequence/action IDLE -> RUNNING",
            "main/reactive_sequence IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    step(&mut h, Running, &[]);
    h.set("ok", false);
    step(
        &mut h,
        Failure,
        &[
            "main/reactive_sequence/check SUCCESS -> FAILURE",
            "main/reactive_sequence/action RUNNING -> IDLE (halted)",
            "main/reactive_sequence RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
    assert_eq!(h.halted(), ["a"]);
    // nothing runs any more, so nothing more is halted
    step(&mut h, Failure, &[]);
    assert_eq!(h.halted(), ["a"]);
}

#[test]
fn reactive_sequence_halts_a_later_running_child_when_an_earlier_one_runs() {
    let mut h = Harness::new(
        r#"
tree main {
  reactive_sequence {
    action(ticks: 1, name: "a") "a"
    action(ticks: 3, name: "b") "b"
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &["main/reactive_sequence/a IDLE -> RUNNING", "main/reactive_sequence IDLE -> RUNNING", "main IDLE -> RUNNING"],
    );
    step(&mut h, Running, &["main/reactive_sequence/a RUNNING -> SUCCESS", "main/reactive_sequence/b IDLE -> RUNNING"]);
    // `a` is ticked from the start again, starts over and runs: `b` is halted
    step(
        &mut h,
        Running,
        &["main/reactive_sequence/a SUCCESS -> RUNNING", "main/reactive_sequence/b RUNNING -> IDLE (halted)"],
    );
    assert_eq!(h.halted(), ["b"]);
}

// ---------------------------------------------------------------------------------------
// sequence_with_memory
// ---------------------------------------------------------------------------------------

#[test]
fn sequence_with_memory_re_ticks_the_failed_child_not_the_earlier_ones() {
    let mut h = Harness::new(
        r#"
tree main {
  sequence_with_memory {
    do { global.n = (global.n ?? 0) + 1; }
    log("start {global.n}") "start"
    check global.ok ?? true
    log("done") "done"
  }
}"#,
    );
    h.set("ok", false);
    step(
        &mut h,
        Failure,
        &[
            "main/sequence_with_memory/do global.n = 1",
            "main/sequence_with_memory/do IDLE -> SUCCESS",
            "log \"start 1\"",
            "main/sequence_with_memory/start IDLE -> SUCCESS",
            "main/sequence_with_memory/check IDLE -> FAILURE",
            "main/sequence_with_memory IDLE -> FAILURE",
            "main IDLE -> FAILURE",
        ],
    );
    // only the check is ticked again: no `do`, no "start" log
    step(&mut h, Failure, &[]);
    assert_eq!(global_int(&h, "n"), Some(1));
    h.set("ok", true);
    step(
        &mut h,
        Success,
        &[
            "main/sequence_with_memory/check FAILURE -> SUCCESS",
            "log \"done\"",
            "main/sequence_with_memory/done IDLE -> SUCCESS",
            "main/sequence_with_memory FAILURE -> SUCCESS",
            "main FAILURE -> SUCCESS",
        ],
    );
    assert_eq!(global_int(&h, "n"), Some(1));
    // after a success it starts over from the first child
    step(&mut h, Success, &["main/sequence_with_memory/do global.n = 2", "log \"start 2\"", "log \"done\""]);
    assert_eq!(global_int(&h, "n"), Some(2));
}

#[test]
fn a_halted_sequence_with_memory_starts_again_at_its_first_child() {
    let mut h = Harness::new(
        r#"
tree main {
  reactive_sequence {
    check global.ok ?? true
    sequence_with_memory {
      log("first") "first"
      action(ticks: 5, name: "a")
    }
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/check IDLE -> SUCCESS",
            "log \"first\"",
            "main/reactive_sequence/sequence_with_memory/first IDLE -> SUCCESS",
            "main/reactive_sequence/sequence_with_memory/action IDLE -> RUNNING",
            "main/reactive_sequence/sequence_with_memory IDLE -> RUNNING",
            "main/reactive_sequence IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    h.set("ok", false);
    step(
        &mut h,
        Failure,
        &[
            "main/reactive_sequence/check SUCCESS -> FAILURE",
            "main/reactive_sequence/sequence_with_memory/action RUNNING -> IDLE (halted)",
            "main/reactive_sequence/sequence_with_memory RUNNING -> IDLE (halted)",
            "main/reactive_sequence RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
    assert_eq!(h.halted(), ["a"]);
    h.set("ok", true);
    // halting forgets its place: `first` runs again
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/check FAILURE -> SUCCESS",
            "log \"first\"",
            "main/reactive_sequence/sequence_with_memory/action IDLE -> RUNNING",
            "main/reactive_sequence/sequence_with_memory IDLE -> RUNNING",
            "main/reactive_sequence FAILURE -> RUNNING",
            "main FAILURE -> RUNNING",
        ],
    );
}

// ---------------------------------------------------------------------------------------
// fallback, reactive_fallback
// ---------------------------------------------------------------------------------------

#[test]
fn fallback_tries_the_next_child_and_resumes_at_the_running_one() {
    let mut h = Harness::new(
        r#"
tree main {
  fallback {
    sequence "first" {
      do { global.n = (global.n ?? 0) + 1; }
      fail
    }
    action(ticks: 1) "second"
    log("never")
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/fallback/first/do global.n = 1",
            "main/fallback/first/do IDLE -> SUCCESS",
            "main/fallback/first/fail IDLE -> FAILURE",
            "main/fallback/first IDLE -> FAILURE",
            "main/fallback/second IDLE -> RUNNING",
            "main/fallback IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    // resumes at `second`: `first` is not ticked again
    step(
        &mut h,
        Success,
        &["main/fallback/second RUNNING -> SUCCESS", "main/fallback RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"],
    );
    assert_eq!(global_int(&h, "n"), Some(1));
}

#[test]
fn fallback_fails_after_its_last_child_fails() {
    let mut h = Harness::new(
        r#"
tree main {
  fallback {
    fail
    check false
  }
}"#,
    );
    step(
        &mut h,
        Failure,
        &[
            "main/fallback/fail IDLE -> FAILURE",
            "main/fallback/check IDLE -> FAILURE",
            "main/fallback IDLE -> FAILURE",
            "main IDLE -> FAILURE",
        ],
    );
}

#[test]
fn reactive_fallback_halts_the_lower_child_when_a_higher_one_succeeds() {
    let mut h = Harness::new(
        r#"
tree main {
  reactive_fallback {
    check global.ok ?? false
    action(ticks: 5, name: "low")
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/reactive_fallback/check IDLE -> FAILURE",
            "main/reactive_fallback/action IDLE -> RUNNING",
            "main/reactive_fallback IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    step(&mut h, Running, &[]);
    h.set("ok", true);
    step(
        &mut h,
        Success,
        &[
            "main/reactive_fallback/check FAILURE -> SUCCESS",
            "main/reactive_fallback/action RUNNING -> IDLE (halted)",
            "main/reactive_fallback RUNNING -> SUCCESS",
            "main RUNNING -> SUCCESS",
        ],
    );
    assert_eq!(h.halted(), ["low"]);
}

#[test]
fn reactive_fallback_halts_the_lower_child_when_a_higher_one_starts_running() {
    let mut h = Harness::new(
        r#"
tree main {
  reactive_fallback {
    sequence "high" {
      check global.ok ?? false
      action(ticks: 5, name: "high")
    }
    action(ticks: 5, name: "low") "low"
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/reactive_fallback/high/check IDLE -> FAILURE",
            "main/reactive_fallback/high IDLE -> FAILURE",
            "main/reactive_fallback/low IDLE -> RUNNING",
            "main/reactive_fallback IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    h.set("ok", true);
    step(
        &mut h,
        Running,
        &[
            "main/reactive_fallback/high/check FAILURE -> SUCCESS",
            "main/reactive_fallback/high/action IDLE -> RUNNING",
            "main/reactive_fallback/high FAILURE -> RUNNING",
            "main/reactive_fallback/low RUNNING -> IDLE (halted)",
        ],
    );
    assert_eq!(h.halted(), ["low"]);
}

// ---------------------------------------------------------------------------------------
// parallel
// ---------------------------------------------------------------------------------------

#[test]
fn parallel_success_one_halts_the_others_when_one_succeeds() {
    let mut h = Harness::new(
        r#"
tree main {
  parallel(success: 1) {
    action(ticks: 1, name: "a") "a"
    action(ticks: 3, name: "b") "b"
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/parallel/a IDLE -> RUNNING",
            "main/parallel/b IDLE -> RUNNING",
            "main/parallel IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    step(
        &mut h,
        Success,
        &[
            "main/parallel/a RUNNING -> SUCCESS",
            "main/parallel/b RUNNING -> IDLE (halted)",
            "main/parallel RUNNING -> SUCCESS",
            "main RUNNING -> SUCCESS",
        ],
    );
    assert_eq!(h.halted(), ["b"]);
}

#[test]
fn parallel_failure_one_halts_the_others_when_one_fails() {
    // the defaults: success: -1 (all), failure: 1
    let mut h = Harness::new(
        r#"
tree main {
  parallel {
    action(ticks: 3, name: "a") "a"
    action(ticks: 1, result: "failure", name: "b") "b"
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/parallel/a IDLE -> RUNNING",
            "main/parallel/b IDLE -> RUNNING",
            "main/parallel IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    step(
        &mut h,
        Failure,
        &[
            "main/parallel/b RUNNING -> FAILURE",
            "main/parallel/a RUNNING -> IDLE (halted)",
            "main/parallel RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
    assert_eq!(h.halted(), ["a"]);
}

#[test]
fn parallel_success_all_waits_for_every_child_and_does_not_re_tick_finished_ones() {
    let mut h = Harness::new(
        r#"
tree main {
  parallel(success: -1) {
    action(ticks: 1) "a"
    action(ticks: 2) "b"
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/parallel/a IDLE -> RUNNING",
            "main/parallel/b IDLE -> RUNNING",
            "main/parallel IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    step(&mut h, Running, &["main/parallel/a RUNNING -> SUCCESS"]);
    // `a` is done and not ticked again (it would start over: `SUCCESS -> RUNNING`)
    step(
        &mut h,
        Success,
        &["main/parallel/b RUNNING -> SUCCESS", "main/parallel RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"],
    );
    // a new run of the parallel starts every child again
    step(
        &mut h,
        Running,
        &[
            "main/parallel/a IDLE -> RUNNING",
            "main/parallel/b IDLE -> RUNNING",
            "main/parallel SUCCESS -> RUNNING",
            "main SUCCESS -> RUNNING",
        ],
    );
    assert!(h.halted().is_empty());
}

#[test]
fn parallel_fails_at_its_failure_threshold() {
    let mut h = Harness::new(
        r#"
tree main {
  parallel(success: 1, failure: 2) {
    fail "f1"
    action(ticks: 1, result: "failure") "f2"
    action(ticks: 3, name: "r") "r"
  }
}"#,
    );
    // one failure of two: still RUNNING
    step(
        &mut h,
        Running,
        &[
            "main/parallel/f1 IDLE -> FAILURE",
            "main/parallel/f2 IDLE -> RUNNING",
            "main/parallel/r IDLE -> RUNNING",
            "main/parallel IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    step(
        &mut h,
        Failure,
        &[
            "main/parallel/f2 RUNNING -> FAILURE",
            "main/parallel/r RUNNING -> IDLE (halted)",
            "main/parallel RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
    assert_eq!(h.halted(), ["r"]);
}

#[test]
fn parallel_fails_when_its_success_threshold_is_out_of_reach() {
    // failure: 3 is never reached; after one failure, 3 successes out of 3 cannot be
    let mut h = Harness::new(
        r#"
tree main {
  parallel(success: 3, failure: 3) {
    action(ticks: 3, name: "a") "a"
    action(ticks: 1, result: "failure") "b"
    action(ticks: 3, name: "c") "c"
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/parallel/a IDLE -> RUNNING",
            "main/parallel/b IDLE -> RUNNING",
            "main/parallel/c IDLE -> RUNNING",
            "main/parallel IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    // decided as soon as `b` fails: `c` is not ticked, both running children are halted
    step(
        &mut h,
        Failure,
        &[
            "main/parallel/b RUNNING -> FAILURE",
            "main/parallel/a RUNNING -> IDLE (halted)",
            "main/parallel/c RUNNING -> IDLE (halted)",
            "main/parallel RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
    assert_eq!(h.halted(), ["a", "c"]);
}

// ---------------------------------------------------------------------------------------
// Halting the whole tree
// ---------------------------------------------------------------------------------------

#[test]
fn halting_the_root_halts_running_nodes_children_first() {
    let mut h = Harness::new(
        r#"
tree main {
  parallel {
    succeed "done"
    sequence "s" {
      log("in s")
      action(ticks: 5, name: "a")
    }
    action(ticks: 5, name: "b") "b"
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/parallel/done IDLE -> SUCCESS",
            "log \"in s\"",
            "main/parallel/s/log IDLE -> SUCCESS",
            "main/parallel/s/action IDLE -> RUNNING",
            "main/parallel/s IDLE -> RUNNING",
            "main/parallel/b IDLE -> RUNNING",
            "main/parallel IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    // `done` and `s/log` have finished: they are not halted
    halt(
        &mut h,
        &[
            "main/parallel/s/action RUNNING -> IDLE (halted)",
            "main/parallel/s RUNNING -> IDLE (halted)",
            "main/parallel/b RUNNING -> IDLE (halted)",
            "main/parallel RUNNING -> IDLE (halted)",
            "main RUNNING -> IDLE (halted)",
        ],
    );
    assert_eq!(h.halted(), ["a", "b"]);
    // nothing runs now: a second halt does nothing
    halt(&mut h, &[]);
    assert_eq!(h.halted(), ["a", "b"]);
}

#[test]
fn halting_a_finished_tree_does_nothing() {
    let mut h = Harness::new(
        r#"
tree main {
  action(ticks: 0, name: "a")
}"#,
    );
    step(&mut h, Success, &["main/action IDLE -> SUCCESS", "main IDLE -> SUCCESS"]);
    halt(&mut h, &[]);
    assert!(h.halted().is_empty());
}

// ---------------------------------------------------------------------------------------
// check, do
// ---------------------------------------------------------------------------------------

#[test]
fn check_is_success_when_true_and_failure_when_false() {
    let mut h = Harness::new(
        r#"
tree main {
  check global.ok ?? true
}"#,
    );
    step(&mut h, Success, &["main/check IDLE -> SUCCESS", "main IDLE -> SUCCESS"]);
    h.set("ok", false);
    step(&mut h, Failure, &["main/check SUCCESS -> FAILURE", "main SUCCESS -> FAILURE"]);
    h.set("ok", true);
    step(&mut h, Success, &["main/check FAILURE -> SUCCESS", "main FAILURE -> SUCCESS"]);
    // a value that is not a bool is a FAILURE, with the reason
    h.set("ok", 1_i64);
    step(
        &mut h,
        Failure,
        &[
            "main/check failed: the condition gave i64, not a bool (main.tree:3:3)",
            "main/check SUCCESS -> FAILURE",
            "main SUCCESS -> FAILURE",
        ],
    );
}

#[test]
fn check_of_a_name_bound_by_a_failed_skill_fails_and_says_why() {
    let mut h = Harness::new(
        r#"
tree main {
  force_success { action(ticks: 0, result: "failure") -> x }
  check x > 0
}"#,
    );
    step(
        &mut h,
        Failure,
        &[
            "main/force_success/action IDLE -> FAILURE",
            "main/force_success IDLE -> SUCCESS",
            "main/check failed: reads `x`, which is not set (the skill that binds it failed or has not run) (main.tree:4:3)",
            "main/check IDLE -> FAILURE",
            "main IDLE -> FAILURE",
        ],
    );
    assert_eq!(h.tree.faults(), 0, "an unset name is a FAILURE, not a fault");
}

#[test]
fn do_runs_its_script_traces_writes_of_names_and_fails_on_a_run_time_error() {
    // A write to a tree's own name is traced (`main/do count = 2`). A write to `global.*`
    // is not traced today, only its effect is seen; pinned as it is, though `trace.rs`
    // promises "every blackboard write" (an open question).
    let mut h = Harness::new(
        r#"
tree main(count: int = 1) {
  do { count = count + 1; }
  do { global.total = 20; }
  log("{count} {global.total}")
  do { global.zero = 0; global.bad = 1 / global.zero; }
}"#,
    );
    step(
        &mut h,
        Failure,
        &[
            "main/do count = 2",
            "main/do IDLE -> SUCCESS",
            "main/do global.total = 20",
            "main/do IDLE -> SUCCESS",
            "log \"2 20\"",
            "main/log IDLE -> SUCCESS",
            "main/do failed: division by zero: 1 / 0 (main.tree:6:3)",
            "main/do IDLE -> FAILURE",
            "main IDLE -> FAILURE",
        ],
    );
    assert_eq!(global_int(&h, "total"), Some(20));
    assert_eq!(global_int(&h, "zero"), Some(0));
    assert_eq!(h.tree.global("bad").map(|v| v.type_name()), None);
    assert_eq!(h.tree.faults(), 0, "a run-time error is a FAILURE, not a fault");
}

/// A `do` that rhai runs (not the native path) and that mentions several names must write
/// each one back to its own slot. `Script::run` reads them back through rhai's
/// `Scope::iter_raw`, which walks the scope from its end: indexing it from the front gave
/// the local the global map (`main/do count = #{"total": 10}`).
#[test]
fn do_reading_a_name_and_writing_a_global_keeps_the_name() {
    let mut h = Harness::new(
        r#"
tree main(count: int = 1) {
  do { global.total = count * 10; }
  log("{count} {global.total}")
}"#,
    );
    step(
        &mut h,
        Success,
        &[
            "main/do global.total = 10",
            "main/do IDLE -> SUCCESS",
            "log \"1 10\"",
            "main/log IDLE -> SUCCESS",
            "main IDLE -> SUCCESS",
        ],
    );

    let mut h = Harness::new(
        r#"
tree main(count: int = 1) {
  do { count = count + 1; global.total = count * 10; }
  log("{count} {global.total}")
}"#,
    );
    step(
        &mut h,
        Success,
        &[
            "main/do global.total = 20",
            "main/do count = 2",
            "main/do IDLE -> SUCCESS",
            "log \"2 20\"",
            "main/log IDLE -> SUCCESS",
            "main IDLE -> SUCCESS",
        ],
    );

    // the script's own `let`s come after the names in the scope
    let mut h = Harness::new(
        r#"
tree main(count: int = 1) {
  do { let t = count; count = t + 5; global.total = t; }
  log("{count} {global.total}")
}"#,
    );
    step(
        &mut h,
        Success,
        &[
            "main/do global.total = 1",
            "main/do count = 6",
            "main/do IDLE -> SUCCESS",
            "log \"6 1\"",
            "main/log IDLE -> SUCCESS",
            "main IDLE -> SUCCESS",
        ],
    );
}

// ---------------------------------------------------------------------------------------
// if, while, switch, for
// ---------------------------------------------------------------------------------------

#[test]
fn if_evaluates_its_condition_once_and_runs_the_branch_to_completion() {
    let mut h = Harness::new(
        r#"
tree main {
  if global.ok ?? true {
    action(ticks: 2, name: "a")
  } else {
    log("else")
  }
}"#,
    );
    step(&mut h, Running, &["main/if/action IDLE -> RUNNING", "main/if IDLE -> RUNNING", "main IDLE -> RUNNING"]);
    h.set("ok", false);
    // the condition is not evaluated again: the branch keeps running
    step(&mut h, Running, &[]);
    step(
        &mut h,
        Success,
        &["main/if/action RUNNING -> SUCCESS", "main/if RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"],
    );
    assert!(h.halted().is_empty());
    // a new run evaluates it again
    step(&mut h, Success, &["log \"else\"", "main/if/log IDLE -> SUCCESS"]);
}

#[test]
fn if_without_else_fails_when_its_condition_is_false() {
    let mut h = Harness::new(
        r#"
tree main {
  if global.ok ?? false {
    log("then")
  }
}"#,
    );
    step(&mut h, Failure, &["main/if IDLE -> FAILURE", "main IDLE -> FAILURE"]);
    h.set("ok", true);
    step(
        &mut h,
        Success,
        &["log \"then\"", "main/if/log IDLE -> SUCCESS", "main/if FAILURE -> SUCCESS", "main FAILURE -> SUCCESS"],
    );
}

#[test]
fn else_if_chains_pick_the_first_true_condition() {
    let mut h = Harness::new(
        r#"
tree main {
  if (global.n ?? 0) > 1 {
    log("big")
  } else if (global.n ?? 0) > 0 {
    log("small")
  } else {
    log("zero")
  }
}"#,
    );
    step(
        &mut h,
        Success,
        &[
            "log \"zero\"",
            "main/if/if/log IDLE -> SUCCESS",
            "main/if/if IDLE -> SUCCESS",
            "main/if IDLE -> SUCCESS",
            "main IDLE -> SUCCESS",
        ],
    );
    h.set("n", 1_i64);
    step(&mut h, Success, &["log \"small\"", "main/if/if/log IDLE -> SUCCESS"]);
    h.set("n", 2_i64);
    step(&mut h, Success, &["log \"big\"", "main/if/log IDLE -> SUCCESS"]);
}

#[test]
fn while_re_evaluates_every_tick_and_switching_branch_halts_the_other() {
    let mut h = Harness::new(
        r#"
tree main {
  while global.ok ?? true {
    action(ticks: 5, name: "body") "body"
  } else {
    action(ticks: 5, name: "other") "other"
  }
}"#,
    );
    step(&mut h, Running, &["main/while/body IDLE -> RUNNING", "main/while IDLE -> RUNNING", "main IDLE -> RUNNING"]);
    h.set("ok", false);
    step(&mut h, Running, &["main/while/body RUNNING -> IDLE (halted)", "main/while/other IDLE -> RUNNING"]);
    assert_eq!(h.halted(), ["body"]);
    step(&mut h, Running, &[]);
    h.set("ok", true);
    step(&mut h, Running, &["main/while/other RUNNING -> IDLE (halted)", "main/while/body IDLE -> RUNNING"]);
    assert_eq!(h.halted(), ["body", "other"]);
}

#[test]
fn while_without_else_halts_its_body_and_fails_when_the_condition_turns_false() {
    let mut h = Harness::new(
        r#"
tree main {
  while global.ok ?? true {
    action(ticks: 5, name: "body")
  }
}"#,
    );
    step(&mut h, Running, &["main/while/action IDLE -> RUNNING", "main/while IDLE -> RUNNING", "main IDLE -> RUNNING"]);
    h.set("ok", false);
    step(
        &mut h,
        Failure,
        &["main/while/action RUNNING -> IDLE (halted)", "main/while RUNNING -> FAILURE", "main RUNNING -> FAILURE"],
    );
    assert_eq!(h.halted(), ["body"]);
    step(&mut h, Failure, &[]);
}

#[test]
fn switch_runs_the_first_matching_arm_or_the_wildcard() {
    // the second `"b"` arm is unreachable (a checker warning): the first match wins
    let mut h = Harness::new(
        r#"
tree main {
  switch global.mode ?? "b" {
    "a" => log("A") "a"
    "b" | "c" => log("B or C") "bc"
    "b" => log("second b") "b"
    _ => log("other") "other"
  }
}"#,
    );
    step(
        &mut h,
        Success,
        &["log \"B or C\"", "main/switch/bc IDLE -> SUCCESS", "main/switch IDLE -> SUCCESS", "main IDLE -> SUCCESS"],
    );
    h.set("mode", "c");
    step(&mut h, Success, &["log \"B or C\""]);
    h.set("mode", "a");
    step(&mut h, Success, &["log \"A\"", "main/switch/a IDLE -> SUCCESS"]);
    h.set("mode", "z");
    step(&mut h, Success, &["log \"other\"", "main/switch/other IDLE -> SUCCESS"]);
}

#[test]
fn switch_evaluates_its_subject_once_and_fails_without_a_match() {
    let mut h = Harness::new(
        r#"
tree main {
  switch global.mode ?? 1 {
    1 => action(ticks: 2, name: "one") "one"
    2 => log("two") "two"
  }
}"#,
    );
    step(&mut h, Running, &["main/switch/one IDLE -> RUNNING", "main/switch IDLE -> RUNNING", "main IDLE -> RUNNING"]);
    h.set("mode", 2_i64);
    // the arm keeps running
    step(&mut h, Running, &[]);
    step(
        &mut h,
        Success,
        &["main/switch/one RUNNING -> SUCCESS", "main/switch RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"],
    );
    h.set("mode", 3_i64);
    step(&mut h, Failure, &["main/switch SUCCESS -> FAILURE", "main SUCCESS -> FAILURE"]);
    assert!(h.halted().is_empty());
}

#[test]
fn for_over_a_list_runs_the_body_once_per_element_in_one_tick() {
    let mut h = Harness::new(
        r#"
tree main {
  for x in [1, 2, 3] {
    log("x = {x}")
  }
}"#,
    );
    step(
        &mut h,
        Success,
        &[
            "main/for x = 1",
            "log \"x = 1\"",
            "main/for/log IDLE -> SUCCESS",
            "main/for x = 2",
            "log \"x = 2\"",
            "main/for x = 3",
            "log \"x = 3\"",
            "main/for IDLE -> SUCCESS",
            "main IDLE -> SUCCESS",
        ],
    );
}

#[test]
fn for_over_a_range_with_a_running_body() {
    let mut h = Harness::new(
        r#"
tree main {
  for i in 0..2 {
    action(ticks: 1) -> n
    log("{i}: {n}")
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &["main/for i = 0", "main/for/action IDLE -> RUNNING", "main/for IDLE -> RUNNING", "main IDLE -> RUNNING"],
    );
    // the next element starts in the same tick as the body finishes
    step(
        &mut h,
        Running,
        &[
            "main/for/action n = 1",
            "main/for/action RUNNING -> SUCCESS",
            "log \"0: 1\"",
            "main/for/log IDLE -> SUCCESS",
            "main/for i = 1",
            "main/for/action SUCCESS -> RUNNING",
        ],
    );
    step(
        &mut h,
        Success,
        &[
            "main/for/action n = 2",
            "main/for/action RUNNING -> SUCCESS",
            "log \"1: 2\"",
            "main/for RUNNING -> SUCCESS",
            "main RUNNING -> SUCCESS",
        ],
    );
}

#[test]
fn for_stops_at_the_first_failure() {
    let mut h = Harness::new(
        r#"
tree main {
  for x in [1, 2, 3] {
    check x < 2
    log("ok {x}")
  }
}"#,
    );
    step(
        &mut h,
        Failure,
        &[
            "main/for x = 1",
            "main/for/check IDLE -> SUCCESS",
            "log \"ok 1\"",
            "main/for/log IDLE -> SUCCESS",
            "main/for x = 2",
            "main/for/check SUCCESS -> FAILURE",
            "main/for IDLE -> FAILURE",
            "main IDLE -> FAILURE",
        ],
    );
}

#[test]
fn for_over_an_empty_list_succeeds_at_once() {
    let mut h = Harness::new(
        r#"
tree main {
  for x in [] {
    log("{x}")
  }
}"#,
    );
    step(&mut h, Success, &["main/for IDLE -> SUCCESS", "main IDLE -> SUCCESS"]);
}

#[test]
fn a_halted_for_starts_again_at_its_first_element() {
    let mut h = Harness::new(
        r#"
tree main {
  reactive_sequence {
    check global.ok ?? true
    for x in [1, 2] {
      action(ticks: 1, name: "a{x}")
    }
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/check IDLE -> SUCCESS",
            "main/reactive_sequence/for x = 1",
            "main/reactive_sequence/for/action IDLE -> RUNNING",
            "main/reactive_sequence/for IDLE -> RUNNING",
            "main/reactive_sequence IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/for/action RUNNING -> SUCCESS",
            "main/reactive_sequence/for x = 2",
            "main/reactive_sequence/for/action SUCCESS -> RUNNING",
        ],
    );
    h.set("ok", false);
    step(
        &mut h,
        Failure,
        &[
            "main/reactive_sequence/check SUCCESS -> FAILURE",
            "main/reactive_sequence/for/action RUNNING -> IDLE (halted)",
            "main/reactive_sequence/for RUNNING -> IDLE (halted)",
            "main/reactive_sequence RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
    assert_eq!(h.halted(), ["a2"]);
    h.set("ok", true);
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/check FAILURE -> SUCCESS",
            "main/reactive_sequence/for x = 1",
            "main/reactive_sequence/for/action IDLE -> RUNNING",
            "main/reactive_sequence/for IDLE -> RUNNING",
            "main/reactive_sequence FAILURE -> RUNNING",
            "main FAILURE -> RUNNING",
        ],
    );
}

// ---------------------------------------------------------------------------------------
// invert, force_success, force_failure
// ---------------------------------------------------------------------------------------

#[test]
fn invert_swaps_success_and_failure_and_keeps_running() {
    let mut h = Harness::new(
        r#"
tree main {
  invert { action(ticks: 1) }
}"#,
    );
    step(
        &mut h,
        Running,
        &["main/invert/action IDLE -> RUNNING", "main/invert IDLE -> RUNNING", "main IDLE -> RUNNING"],
    );
    step(
        &mut h,
        Failure,
        &["main/invert/action RUNNING -> SUCCESS", "main/invert RUNNING -> FAILURE", "main RUNNING -> FAILURE"],
    );

    let mut h = Harness::new("tree main { invert { fail } }");
    step(&mut h, Success, &["main/invert/fail IDLE -> FAILURE", "main/invert IDLE -> SUCCESS", "main IDLE -> SUCCESS"]);
}

#[test]
fn force_success_and_force_failure() {
    let mut h = Harness::new("tree main { force_success { fail } }");
    step(
        &mut h,
        Success,
        &["main/force_success/fail IDLE -> FAILURE", "main/force_success IDLE -> SUCCESS", "main IDLE -> SUCCESS"],
    );

    let mut h = Harness::new("tree main { force_success { action(ticks: 1, result: \"failure\") } }");
    step(
        &mut h,
        Running,
        &["main/force_success/action IDLE -> RUNNING", "main/force_success IDLE -> RUNNING", "main IDLE -> RUNNING"],
    );
    step(
        &mut h,
        Success,
        &[
            "main/force_success/action RUNNING -> FAILURE",
            "main/force_success RUNNING -> SUCCESS",
            "main RUNNING -> SUCCESS",
        ],
    );

    let mut h = Harness::new("tree main { force_failure { succeed } }");
    step(
        &mut h,
        Failure,
        &["main/force_failure/succeed IDLE -> SUCCESS", "main/force_failure IDLE -> FAILURE", "main IDLE -> FAILURE"],
    );

    let mut h = Harness::new("tree main { force_failure { action(ticks: 1) } }");
    step(
        &mut h,
        Running,
        &["main/force_failure/action IDLE -> RUNNING", "main/force_failure IDLE -> RUNNING", "main IDLE -> RUNNING"],
    );
    step(
        &mut h,
        Failure,
        &[
            "main/force_failure/action RUNNING -> SUCCESS",
            "main/force_failure RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
}

// ---------------------------------------------------------------------------------------
// repeat, retry
// ---------------------------------------------------------------------------------------

#[test]
fn repeat_over_an_instant_child_takes_one_tick_per_run() {
    let mut h = Harness::new("tree main { repeat(3) { succeed } }");
    step(
        &mut h,
        Running,
        &["main/repeat/succeed IDLE -> SUCCESS", "main/repeat IDLE -> RUNNING", "main IDLE -> RUNNING"],
    );
    // the child answers SUCCESS again: not a change, not traced
    step(&mut h, Running, &[]);
    step(&mut h, Success, &["main/repeat RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"]);

    let mut h = Harness::new(r#"tree main { repeat(3) { log("again") } }"#);
    step(
        &mut h,
        Running,
        &["log \"again\"", "main/repeat/log IDLE -> SUCCESS", "main/repeat IDLE -> RUNNING", "main IDLE -> RUNNING"],
    );
    step(&mut h, Running, &["log \"again\""]);
    step(&mut h, Success, &["log \"again\"", "main/repeat RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"]);
}

#[test]
fn repeat_starts_a_child_that_was_running_again_in_the_same_tick() {
    let mut h = Harness::new(
        r#"
tree main {
  repeat(2) { action(ticks: 1) -> _n }
}"#,
    );
    step(
        &mut h,
        Running,
        &["main/repeat/action IDLE -> RUNNING", "main/repeat IDLE -> RUNNING", "main IDLE -> RUNNING"],
    );
    step(
        &mut h,
        Running,
        &[
            "main/repeat/action _n = 1",
            "main/repeat/action RUNNING -> SUCCESS",
            "main/repeat/action SUCCESS -> RUNNING",
        ],
    );
    step(
        &mut h,
        Success,
        &[
            "main/repeat/action _n = 2",
            "main/repeat/action RUNNING -> SUCCESS",
            "main/repeat RUNNING -> SUCCESS",
            "main RUNNING -> SUCCESS",
        ],
    );
}

#[test]
fn repeat_fails_when_its_child_fails_and_counts_again_from_zero() {
    let mut h = Harness::new(
        r#"
tree main {
  repeat(3) {
    sequence {
      check global.ok ?? true
      log("pass")
    }
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/repeat/sequence/check IDLE -> SUCCESS",
            "log \"pass\"",
            "main/repeat/sequence/log IDLE -> SUCCESS",
            "main/repeat/sequence IDLE -> SUCCESS",
            "main/repeat IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    step(&mut h, Running, &["log \"pass\""]);
    h.set("ok", false);
    step(
        &mut h,
        Failure,
        &[
            "main/repeat/sequence/check SUCCESS -> FAILURE",
            "main/repeat/sequence SUCCESS -> FAILURE",
            "main/repeat RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
    h.set("ok", true);
    // three more successes are needed, not one
    step(
        &mut h,
        Running,
        &[
            "main/repeat/sequence/check FAILURE -> SUCCESS",
            "log \"pass\"",
            "main/repeat/sequence FAILURE -> SUCCESS",
            "main/repeat FAILURE -> RUNNING",
            "main FAILURE -> RUNNING",
        ],
    );
    step(&mut h, Running, &["log \"pass\""]);
    step(&mut h, Success, &["log \"pass\"", "main/repeat RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"]);
}

#[test]
fn retry_succeeds_on_a_later_attempt() {
    let mut h = Harness::new(
        r#"
tree main {
  retry(3) {
    sequence {
      do { global.n = (global.n ?? 0) + 1; }
      log("attempt {global.n}")
      check global.n >= 3
    }
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/retry/sequence/do global.n = 1",
            "main/retry/sequence/do IDLE -> SUCCESS",
            "log \"attempt 1\"",
            "main/retry/sequence/log IDLE -> SUCCESS",
            "main/retry/sequence/check IDLE -> FAILURE",
            "main/retry/sequence IDLE -> FAILURE",
            "main/retry IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    step(&mut h, Running, &["main/retry/sequence/do global.n = 2", "log \"attempt 2\""]);
    step(
        &mut h,
        Success,
        &[
            "main/retry/sequence/do global.n = 3",
            "log \"attempt 3\"",
            "main/retry/sequence/check FAILURE -> SUCCESS",
            "main/retry/sequence FAILURE -> SUCCESS",
            "main/retry RUNNING -> SUCCESS",
            "main RUNNING -> SUCCESS",
        ],
    );
    assert_eq!(global_int(&h, "n"), Some(3));
}

#[test]
fn retry_gives_up_after_its_attempts() {
    let mut h = Harness::new("tree main { retry(2) { fail } }");
    step(&mut h, Running, &["main/retry/fail IDLE -> FAILURE", "main/retry IDLE -> RUNNING", "main IDLE -> RUNNING"]);
    step(&mut h, Failure, &["main/retry RUNNING -> FAILURE", "main RUNNING -> FAILURE"]);

    // a child that was running when it failed is started again in the same tick
    let mut h = Harness::new(r#"tree main { retry(2) { action(ticks: 1, result: "failure") } }"#);
    step(&mut h, Running, &["main/retry/action IDLE -> RUNNING", "main/retry IDLE -> RUNNING", "main IDLE -> RUNNING"]);
    step(&mut h, Running, &["main/retry/action RUNNING -> FAILURE", "main/retry/action FAILURE -> RUNNING"]);
    step(
        &mut h,
        Failure,
        &["main/retry/action RUNNING -> FAILURE", "main/retry RUNNING -> FAILURE", "main RUNNING -> FAILURE"],
    );
}

// ---------------------------------------------------------------------------------------
// timeout, delay
// ---------------------------------------------------------------------------------------

#[test]
fn timeout_halts_its_child_and_fails_once_its_time_has_passed() {
    let mut h = Harness::new("tree main { timeout(300ms) { running } }");
    // t=0
    step(
        &mut h,
        Running,
        &["main/timeout/running IDLE -> RUNNING", "main/timeout IDLE -> RUNNING", "main IDLE -> RUNNING"],
    );
    // t=0.1, t=0.2
    step(&mut h, Running, &[]);
    step(&mut h, Running, &[]);
    // t=0.3: 300 ms have passed since the timeout started
    step(
        &mut h,
        Failure,
        &[
            "main/timeout/running RUNNING -> IDLE (halted)",
            "main/timeout RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
    // t=0.4: a new activation counts from its own start, so it fails at t=0.7
    step(
        &mut h,
        Running,
        &["main/timeout/running IDLE -> RUNNING", "main/timeout FAILURE -> RUNNING", "main FAILURE -> RUNNING"],
    );
    step(&mut h, Running, &[]);
    step(&mut h, Running, &[]);
    step(
        &mut h,
        Failure,
        &[
            "main/timeout/running RUNNING -> IDLE (halted)",
            "main/timeout RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
}

#[test]
fn timeout_passes_on_a_result_in_time() {
    let mut h = Harness::new("tree main { timeout(300ms) { action(ticks: 2, name: \"a\") } }");
    step(
        &mut h,
        Running,
        &["main/timeout/action IDLE -> RUNNING", "main/timeout IDLE -> RUNNING", "main IDLE -> RUNNING"],
    );
    step(&mut h, Running, &[]);
    step(
        &mut h,
        Success,
        &["main/timeout/action RUNNING -> SUCCESS", "main/timeout RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"],
    );
    assert!(h.halted().is_empty());

    let mut h = Harness::new("tree main { timeout(300ms) { action(ticks: 1, result: \"failure\") } }");
    step(
        &mut h,
        Running,
        &["main/timeout/action IDLE -> RUNNING", "main/timeout IDLE -> RUNNING", "main IDLE -> RUNNING"],
    );
    step(
        &mut h,
        Failure,
        &["main/timeout/action RUNNING -> FAILURE", "main/timeout RUNNING -> FAILURE", "main RUNNING -> FAILURE"],
    );
}

#[test]
fn delay_ticks_its_child_only_once_its_time_has_passed() {
    let mut h = Harness::new(r#"tree main { delay(200ms) { log("go") } }"#);
    // t=0, t=0.1: RUNNING, the child untouched
    step(&mut h, Running, &["main/delay IDLE -> RUNNING", "main IDLE -> RUNNING"]);
    step(&mut h, Running, &[]);
    // t=0.2
    step(
        &mut h,
        Success,
        &["log \"go\"", "main/delay/log IDLE -> SUCCESS", "main/delay RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"],
    );
    // each activation waits again: t=0.3 starts, t=0.5 ticks the child
    step(&mut h, Running, &["main/delay SUCCESS -> RUNNING", "main SUCCESS -> RUNNING"]);
    step(&mut h, Running, &[]);
    step(&mut h, Success, &["log \"go\"", "main/delay RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"]);
}

#[test]
fn halting_a_delay_cancels_its_wait() {
    let mut h = Harness::new(
        r#"
tree main {
  reactive_sequence {
    check global.ok ?? true
    delay(200ms) { log("go") }
  }
}"#,
    );
    // t=0
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/check IDLE -> SUCCESS",
            "main/reactive_sequence/delay IDLE -> RUNNING",
            "main/reactive_sequence IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    h.set("ok", false);
    // t=0.1: halted while waiting
    step(
        &mut h,
        Failure,
        &[
            "main/reactive_sequence/check SUCCESS -> FAILURE",
            "main/reactive_sequence/delay RUNNING -> IDLE (halted)",
            "main/reactive_sequence RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
    h.set("ok", true);
    // t=0.2: it waits again, from now: the child is ticked at t=0.4, not t=0.2
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/check FAILURE -> SUCCESS",
            "main/reactive_sequence/delay IDLE -> RUNNING",
            "main/reactive_sequence FAILURE -> RUNNING",
            "main FAILURE -> RUNNING",
        ],
    );
    step(&mut h, Running, &[]);
    step(
        &mut h,
        Success,
        &[
            "log \"go\"",
            "main/reactive_sequence/delay/log IDLE -> SUCCESS",
            "main/reactive_sequence/delay RUNNING -> SUCCESS",
            "main/reactive_sequence RUNNING -> SUCCESS",
            "main RUNNING -> SUCCESS",
        ],
    );
}

#[test]
fn a_halted_repeat_counts_again_from_zero() {
    let mut h = Harness::new(
        r#"
tree main {
  reactive_sequence {
    check global.ok ?? true
    repeat(3) { log("r") }
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/check IDLE -> SUCCESS",
            "log \"r\"",
            "main/reactive_sequence/repeat/log IDLE -> SUCCESS",
            "main/reactive_sequence/repeat IDLE -> RUNNING",
            "main/reactive_sequence IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    h.set("ok", false);
    // the repeat runs, its child has finished: only the repeat is halted
    step(
        &mut h,
        Failure,
        &[
            "main/reactive_sequence/check SUCCESS -> FAILURE",
            "main/reactive_sequence/repeat RUNNING -> IDLE (halted)",
            "main/reactive_sequence RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
    h.set("ok", true);
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/check FAILURE -> SUCCESS",
            "log \"r\"",
            "main/reactive_sequence/repeat IDLE -> RUNNING",
            "main/reactive_sequence FAILURE -> RUNNING",
            "main FAILURE -> RUNNING",
        ],
    );
    step(&mut h, Running, &["log \"r\""]);
    step(
        &mut h,
        Success,
        &[
            "log \"r\"",
            "main/reactive_sequence/repeat RUNNING -> SUCCESS",
            "main/reactive_sequence RUNNING -> SUCCESS",
            "main RUNNING -> SUCCESS",
        ],
    );
}

// ---------------------------------------------------------------------------------------
// once, cooldown, rate, until_failure
// ---------------------------------------------------------------------------------------

#[test]
fn once_returns_its_stored_result_without_ticking_the_child() {
    let mut h = Harness::new(
        r#"
tree main {
  once { log("hello") }
  log("after")
}"#,
    );
    step(
        &mut h,
        Success,
        &[
            "log \"hello\"",
            "main/once/log IDLE -> SUCCESS",
            "main/once IDLE -> SUCCESS",
            "log \"after\"",
            "main/log IDLE -> SUCCESS",
            "main IDLE -> SUCCESS",
        ],
    );
    step(&mut h, Success, &["log \"after\""]);
    step(&mut h, Success, &["log \"after\""]);

    let mut h = Harness::new(
        r#"
tree main {
  once {
    sequence {
      log("try")
      fail
    }
  }
}"#,
    );
    step(
        &mut h,
        Failure,
        &[
            "log \"try\"",
            "main/once/sequence/log IDLE -> SUCCESS",
            "main/once/sequence/fail IDLE -> FAILURE",
            "main/once/sequence IDLE -> FAILURE",
            "main/once IDLE -> FAILURE",
            "main IDLE -> FAILURE",
        ],
    );
    step(&mut h, Failure, &[]);
}

#[test]
fn once_halted_before_it_finishes_starts_over() {
    let mut h = Harness::new(
        r#"
tree main {
  reactive_sequence {
    check global.ok ?? true
    once { action(ticks: 2, name: "a") -> _n }
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/check IDLE -> SUCCESS",
            "main/reactive_sequence/once/action IDLE -> RUNNING",
            "main/reactive_sequence/once IDLE -> RUNNING",
            "main/reactive_sequence IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    h.set("ok", false);
    step(
        &mut h,
        Failure,
        &[
            "main/reactive_sequence/check SUCCESS -> FAILURE",
            "main/reactive_sequence/once/action RUNNING -> IDLE (halted)",
            "main/reactive_sequence/once RUNNING -> IDLE (halted)",
            "main/reactive_sequence RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
    h.set("ok", true);
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/check FAILURE -> SUCCESS",
            "main/reactive_sequence/once/action IDLE -> RUNNING",
            "main/reactive_sequence/once IDLE -> RUNNING",
            "main/reactive_sequence FAILURE -> RUNNING",
            "main FAILURE -> RUNNING",
        ],
    );
    step(&mut h, Running, &[]);
    // the action's second start: `_n = 2`
    step(
        &mut h,
        Success,
        &[
            "main/reactive_sequence/once/action _n = 2",
            "main/reactive_sequence/once/action RUNNING -> SUCCESS",
            "main/reactive_sequence/once RUNNING -> SUCCESS",
            "main/reactive_sequence RUNNING -> SUCCESS",
            "main RUNNING -> SUCCESS",
        ],
    );
    step(&mut h, Success, &[]);
    assert_eq!(h.halted(), ["a"]);
}

#[test]
fn cooldown_fails_without_ticking_its_child_for_its_period() {
    let mut h = Harness::new(
        r#"
tree main {
  fallback {
    cooldown(300ms) { log("fire") }
    log("cooling")
  }
}"#,
    );
    // t=0: the child runs
    step(
        &mut h,
        Success,
        &[
            "log \"fire\"",
            "main/fallback/cooldown/log IDLE -> SUCCESS",
            "main/fallback/cooldown IDLE -> SUCCESS",
            "main/fallback IDLE -> SUCCESS",
            "main IDLE -> SUCCESS",
        ],
    );
    // t=0.1, t=0.2: cooling down
    step(
        &mut h,
        Success,
        &["main/fallback/cooldown SUCCESS -> FAILURE", "log \"cooling\"", "main/fallback/log IDLE -> SUCCESS"],
    );
    step(&mut h, Success, &["log \"cooling\""]);
    // t=0.3: 300 ms after the child finished
    step(&mut h, Success, &["log \"fire\"", "main/fallback/cooldown FAILURE -> SUCCESS"]);
    step(&mut h, Success, &["main/fallback/cooldown SUCCESS -> FAILURE", "log \"cooling\""]);
}

#[test]
fn cooldown_counts_from_when_its_child_finished_and_after_a_failure_too() {
    let mut h = Harness::new(
        r#"
tree main {
  cooldown(200ms) { action(ticks: 1, result: "failure") }
}"#,
    );
    // t=0 starts, t=0.1 fails: cooling down until t=0.3
    step(
        &mut h,
        Running,
        &["main/cooldown/action IDLE -> RUNNING", "main/cooldown IDLE -> RUNNING", "main IDLE -> RUNNING"],
    );
    step(
        &mut h,
        Failure,
        &["main/cooldown/action RUNNING -> FAILURE", "main/cooldown RUNNING -> FAILURE", "main RUNNING -> FAILURE"],
    );
    step(&mut h, Failure, &[]);
    step(
        &mut h,
        Running,
        &["main/cooldown/action FAILURE -> RUNNING", "main/cooldown FAILURE -> RUNNING", "main FAILURE -> RUNNING"],
    );
}

#[test]
fn rate_starts_its_child_at_most_once_per_period() {
    // 5 Hz: a period of 0.2 s, every other tick at 10 Hz
    let mut h = Harness::new(r#"tree main { rate(5.0) { log("tick") } }"#);
    step(
        &mut h,
        Success,
        &["log \"tick\"", "main/rate/log IDLE -> SUCCESS", "main/rate IDLE -> SUCCESS", "main IDLE -> SUCCESS"],
    );
    step(&mut h, Running, &["main/rate SUCCESS -> RUNNING", "main SUCCESS -> RUNNING"]);
    step(&mut h, Success, &["log \"tick\"", "main/rate RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"]);
    step(&mut h, Running, &["main/rate SUCCESS -> RUNNING", "main SUCCESS -> RUNNING"]);
    step(&mut h, Success, &["log \"tick\"", "main/rate RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"]);
}

#[test]
fn rate_ticks_a_running_child_every_tick() {
    // 5 Hz; the child runs t=0..0.2, and starts again at t=0.3 (0.3 s after its last start)
    let mut h = Harness::new("tree main { rate(5.0) { action(ticks: 2) } }");
    step(&mut h, Running, &["main/rate/action IDLE -> RUNNING", "main/rate IDLE -> RUNNING", "main IDLE -> RUNNING"]);
    step(&mut h, Running, &[]);
    step(
        &mut h,
        Success,
        &["main/rate/action RUNNING -> SUCCESS", "main/rate RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"],
    );
    step(
        &mut h,
        Running,
        &["main/rate/action SUCCESS -> RUNNING", "main/rate SUCCESS -> RUNNING", "main SUCCESS -> RUNNING"],
    );
}

#[test]
fn until_failure_runs_its_child_again_until_it_fails() {
    let mut h = Harness::new(
        r#"
tree main {
  until_failure {
    sequence {
      do { global.n = (global.n ?? 0) + 1; }
      log("run {global.n}")
      check global.n < 3
    }
  }
}"#,
    );
    step(
        &mut h,
        Running,
        &[
            "main/until_failure/sequence/do global.n = 1",
            "main/until_failure/sequence/do IDLE -> SUCCESS",
            "log \"run 1\"",
            "main/until_failure/sequence/log IDLE -> SUCCESS",
            "main/until_failure/sequence/check IDLE -> SUCCESS",
            "main/until_failure/sequence IDLE -> SUCCESS",
            "main/until_failure IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    step(&mut h, Running, &["main/until_failure/sequence/do global.n = 2", "log \"run 2\""]);
    step(
        &mut h,
        Failure,
        &[
            "main/until_failure/sequence/do global.n = 3",
            "log \"run 3\"",
            "main/until_failure/sequence/check SUCCESS -> FAILURE",
            "main/until_failure/sequence SUCCESS -> FAILURE",
            "main/until_failure RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
}

// ---------------------------------------------------------------------------------------
// Leaves
// ---------------------------------------------------------------------------------------

#[test]
fn wait_succeeds_once_its_duration_has_passed() {
    let mut h = Harness::new("tree main { wait(300ms) }");
    step(&mut h, Running, &["main/wait IDLE -> RUNNING", "main IDLE -> RUNNING"]);
    step(&mut h, Running, &[]);
    step(&mut h, Running, &[]);
    step(&mut h, Success, &["main/wait RUNNING -> SUCCESS", "main RUNNING -> SUCCESS"]);
}

#[test]
fn halting_a_wait_resets_it() {
    let mut h = Harness::new(
        r#"
tree main {
  reactive_sequence {
    check global.ok ?? true
    wait(300ms)
  }
}"#,
    );
    // t=0
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/check IDLE -> SUCCESS",
            "main/reactive_sequence/wait IDLE -> RUNNING",
            "main/reactive_sequence IDLE -> RUNNING",
            "main IDLE -> RUNNING",
        ],
    );
    h.set("ok", false);
    // t=0.1
    step(
        &mut h,
        Failure,
        &[
            "main/reactive_sequence/check SUCCESS -> FAILURE",
            "main/reactive_sequence/wait RUNNING -> IDLE (halted)",
            "main/reactive_sequence RUNNING -> FAILURE",
            "main RUNNING -> FAILURE",
        ],
    );
    h.set("ok", true);
    // t=0.2: the wait starts over, so it ends at t=0.5, not t=0.3
    step(
        &mut h,
        Running,
        &[
            "main/reactive_sequence/check FAILURE -> SUCCESS",
            "main/reactive_sequence/wait IDLE -> RUNNING",
            "main/reactive_sequence FAILURE -> RUNNING",
            "main FAILURE -> RUNNING",
        ],
    );
    step(&mut h, Running, &[]);
    step(&mut h, Running, &[]);
    step(
        &mut h,
        Success,
        &[
            "main/reactive_sequence/wait RUNNING -> SUCCESS",
            "main/reactive_sequence RUNNING -> SUCCESS",
            "main RUNNING -> SUCCESS",
        ],
    );
}

#[test]
fn log_interpolates_names_expressions_and_globals() {
    let mut h = Harness::new(
        r#"
tree main(name: string = "Ada") {
  log("hello {name}, {1 + 2}, {global.n ?? 0}")
}"#,
    );
    step(&mut h, Success, &["log \"hello Ada, 3, 0\"", "main/log IDLE -> SUCCESS", "main IDLE -> SUCCESS"]);
    h.set("n", 7_i64);
    step(&mut h, Success, &["log \"hello Ada, 3, 7\""]);
}

#[test]
fn a_skill_error_is_a_fault_and_a_failure() {
    let mut h = Harness::new(
        r#"
tree main {
  sequence {
    broken()
    log("never")
  }
}"#,
    );
    step(
        &mut h,
        Failure,
        &[
            "fault: main/sequence/broken at main.tree:4:5: the gripper is not connected",
            "main/sequence/broken IDLE -> FAILURE",
            "main/sequence IDLE -> FAILURE",
            "main IDLE -> FAILURE",
        ],
    );
    assert_eq!(h.tree.faults(), 1);
}

// ---------------------------------------------------------------------------------------
// Scopes
// ---------------------------------------------------------------------------------------

#[test]
fn each_subtree_call_has_its_own_names() {
    let mut h = Harness::new(
        r#"
tree main {
  action(ticks: 0) -> n
  probe(run: true, seen: n)
  probe(run: true, seen: (n + 10))
  force_success { probe(run: false, seen: n) }
  greet()
}
tree probe(run: bool, seen: int) {
  if run {
    action(ticks: 0) -> n
  } else {
    succeed
  }
  log("seen {seen}, n {n}")
}
tree greet(name: string = "Ada") {
  shout(text: "hello {name}")
}
tree shout(text: string) {
  log("{text}!")
}"#,
    );
    step(
        &mut h,
        Success,
        &[
            "main/action n = 1",
            "main/action IDLE -> SUCCESS",
            // the first call binds its own `n`
            "main/probe/if/action n = 1",
            "main/probe/if/action IDLE -> SUCCESS",
            "main/probe/if IDLE -> SUCCESS",
            "log \"seen 1, n 1\"",
            "main/probe/log IDLE -> SUCCESS",
            "main/probe IDLE -> SUCCESS",
            // the second call: an expression of the caller's name as the argument
            "main/probe/if/action n = 1",
            "main/probe/if/action IDLE -> SUCCESS",
            "main/probe/if IDLE -> SUCCESS",
            "log \"seen 11, n 1\"",
            "main/probe/log IDLE -> SUCCESS",
            "main/probe IDLE -> SUCCESS",
            // the third call binds nothing, and sees neither the caller's `n` nor the
            // other calls'
            "main/force_success/probe/if/succeed IDLE -> SUCCESS",
            "main/force_success/probe/if IDLE -> SUCCESS",
            "main/force_success/probe/log failed: reads `n`, which is not set (the skill that binds it failed or has not run) (main.tree:15:3)",
            "main/force_success/probe/log IDLE -> FAILURE",
            "main/force_success/probe IDLE -> FAILURE",
            "main/force_success IDLE -> SUCCESS",
            // nested calls; the default of `name`
            "log \"hello Ada!\"",
            "main/greet/shout/log IDLE -> SUCCESS",
            "main/greet/shout IDLE -> SUCCESS",
            "main/greet IDLE -> SUCCESS",
            "main IDLE -> SUCCESS",
        ],
    );
}

#[test]
fn a_subtree_call_clears_its_names_each_time_it_starts() {
    let mut h = Harness::new(
        r#"
tree main {
  probe(run: (global.run ?? true))
}
tree probe(run: bool) {
  if run {
    action(ticks: 0) -> n
  } else {
    succeed
  }
  log("n {n}")
}"#,
    );
    step(
        &mut h,
        Success,
        &[
            "main/probe/if/action n = 1",
            "main/probe/if/action IDLE -> SUCCESS",
            "main/probe/if IDLE -> SUCCESS",
            "log \"n 1\"",
            "main/probe/log IDLE -> SUCCESS",
            "main/probe IDLE -> SUCCESS",
            "main IDLE -> SUCCESS",
        ],
    );
    h.set("run", false);
    // the second run of the same call does not see the `n` of the first
    step(
        &mut h,
        Failure,
        &[
            "main/probe/if/succeed IDLE -> SUCCESS",
            "main/probe/log failed: reads `n`, which is not set (the skill that binds it failed or has not run) (main.tree:11:3)",
            "main/probe/log SUCCESS -> FAILURE",
            "main/probe SUCCESS -> FAILURE",
            "main SUCCESS -> FAILURE",
        ],
    );
}
