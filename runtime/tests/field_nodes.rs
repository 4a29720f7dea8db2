//! The field's node kinds that Arbor took from BehaviorTree.CPP 4 and Nav2, tick by tick:
//! Nav2's `pipeline_sequence`, `recovery` and `round_robin`, as
//! `nav2_behavior_tree/plugins/control/` of Nav2 (rolling, August 2026) defines them, with
//! the one deviation `docs/LANGUAGE.md` states, and BehaviorTree.CPP 4.10's `ParallelAll`.
//! Each test says, tick by tick, which child runs (counted by `do` steps on the
//! blackboard), what the node answers and what is halted.

mod support;

use arbor_runtime::Status::{self, Failure, Running, Success};
use support::Harness;

fn ticks(h: &mut Harness, expected: &[Status]) {
    for (i, want) in expected.iter().enumerate() {
        let (got, _) = h.tick();
        assert_eq!(got, *want, "tick {} of {expected:?}", i + 1);
    }
}

fn global_int(h: &Harness, name: &str) -> Option<i64> {
    h.tree.global(name).and_then(|v| v.as_int().ok())
}

fn global_text(h: &Harness, name: &str) -> String {
    h.tree.global(name).map(|v| v.to_string()).unwrap_or_default()
}

// ---------------------------------------------------------------------------------------
// pipeline_sequence
// ---------------------------------------------------------------------------------------

#[test]
fn pipeline_sequence_redoes_earlier_steps_while_a_later_one_runs() {
    let mut h = Harness::new(
        r#"
tree main {
  pipeline_sequence {
    sequence "plan" {
      do { global.plans = (global.plans ?? 0) + 1; }
      action(ticks: 1, name: "plan")
    }
    action(ticks: 2, name: "follow")
    check global.arrived ?? false
  }
}"#,
    );
    // 1: plan runs, nothing later reached: RUNNING
    // 2: plan succeeds, follow starts and runs
    // 3: plan starts again and runs, the pipeline goes past it: follow still runs
    // 4: plan succeeds, follow succeeds, the check fails: FAILURE
    ticks(&mut h, &[Running, Running, Running, Failure]);
    assert_eq!(global_int(&h, "plans"), Some(2));
    assert!(h.halted().is_empty(), "{:?}", h.halted());
    // after a failure it starts from the first child, as a new run
    ticks(&mut h, &[Running]);
    assert_eq!(global_int(&h, "plans"), Some(3));
}

#[test]
fn pipeline_sequence_halts_an_earlier_step_still_running_when_the_last_succeeds() {
    let mut h = Harness::new(
        r#"
tree main {
  pipeline_sequence {
    action(ticks: 1, name: "plan")
    action(ticks: 1, name: "follow")
    succeed
  }
}"#,
    );
    // 3: plan starts again and runs; follow succeeds, then the last child: SUCCESS halts plan
    ticks(&mut h, &[Running, Running, Success]);
    assert_eq!(h.halted(), ["plan"]);
}

// ---------------------------------------------------------------------------------------
// recovery
// ---------------------------------------------------------------------------------------

const RECOVERY: &str = r#"
tree main {
  recovery(2) {
    sequence "action" {
      do { global.tries = (global.tries ?? 0) + 1; }
      check global.clear ?? false
    }
    sequence "recover" {
      do { global.recoveries = (global.recoveries ?? 0) + 1; }
      action(ticks: 1, name: "recover")
    }
  }
}"#;

#[test]
fn recovery_alternates_the_action_and_its_recovery_up_to_the_retries() {
    let mut h = Harness::new(RECOVERY);
    // 1: the action fails, the first recovery starts in the same tick and runs
    // 2: it succeeds; the action fails again; the second recovery starts and runs
    // 3: it succeeds; the action fails a third time: no recovery is left, FAILURE
    ticks(&mut h, &[Running, Running, Failure]);
    assert_eq!((global_int(&h, "tries"), global_int(&h, "recoveries")), (Some(3), Some(2)));
    // a new run counts its recoveries from zero
    ticks(&mut h, &[Running]);
    assert_eq!((global_int(&h, "tries"), global_int(&h, "recoveries")), (Some(4), Some(3)));
    h.set("clear", true);
    // the recovery succeeds, the action succeeds in the same tick
    ticks(&mut h, &[Success]);
    assert_eq!((global_int(&h, "tries"), global_int(&h, "recoveries")), (Some(5), Some(3)));
}

#[test]
fn recovery_fails_when_its_recovery_fails_and_succeeds_with_its_action() {
    let mut h = Harness::new(
        r#"
tree main {
  recovery {
    sequence "action" {
      do { global.tries = (global.tries ?? 0) + 1; }
      check global.clear ?? false
    }
    check global.can_recover ?? false
  }
}"#,
    );
    ticks(&mut h, &[Failure]);
    assert_eq!(global_int(&h, "tries"), Some(1), "the recovery failed: the action is not tried again");
    h.set("can_recover", true);
    // one retry by default: action, recovery, action, then FAILURE, all in one tick
    ticks(&mut h, &[Failure]);
    assert_eq!(global_int(&h, "tries"), Some(3));
    h.set("clear", true);
    ticks(&mut h, &[Success]);
    assert_eq!(global_int(&h, "tries"), Some(4));
}

#[test]
fn recovery_with_no_retries_is_its_action() {
    let mut h = Harness::new(
        r#"
tree main {
  recovery(retries: 0) {
    fail
    do { global.recovered = true; }
  }
}"#,
    );
    ticks(&mut h, &[Failure]);
    assert!(h.tree.global("recovered").is_none(), "no recovery ran");
}

#[test]
fn a_halted_recovery_halts_the_child_that_runs() {
    let mut h = Harness::new(
        r#"
tree main {
  reactive_sequence {
    check global.keep_on ?? true
    recovery {
      fail
      action(ticks: 5, name: "recover")
    }
  }
}"#,
    );
    ticks(&mut h, &[Running]);
    h.set("keep_on", false);
    ticks(&mut h, &[Failure]);
    assert_eq!(h.halted(), ["recover"]);
}

// ---------------------------------------------------------------------------------------
// round_robin
// ---------------------------------------------------------------------------------------

fn round_robin(wrap_around: bool) -> Harness {
    Harness::new(&format!(
        r#"
tree main {{
  round_robin(wrap_around: {wrap_around}) {{
    sequence "one" {{
      do {{ global.order = (global.order ?? "") + "1"; }}
      check global.one ?? false
    }}
    sequence "two" {{
      do {{ global.order = (global.order ?? "") + "2"; }}
      check global.two ?? false
    }}
    sequence "three" {{
      do {{ global.order = (global.order ?? "") + "3"; }}
      check global.three ?? false
    }}
  }}
}}"#
    ))
}

#[test]
fn round_robin_starts_each_run_after_the_child_that_last_succeeded() {
    let mut h = round_robin(false);
    h.set("two", true);
    // 1: one fails, two succeeds; 2: the run starts at three, which fails: without
    // wrap-around that is the end, FAILURE; 3: a failed run starts over at one
    ticks(&mut h, &[Success, Failure, Success]);
    assert_eq!(global_text(&h, "order"), "12312");
    h.set("three", true);
    // 4: the run starts at three, which succeeds; 5: after the last, the next run starts
    // at one, and two succeeds
    ticks(&mut h, &[Success, Success]);
    assert_eq!(global_text(&h, "order"), "12312312");
}

#[test]
fn round_robin_with_wrap_around_tries_every_child_once_a_run() {
    let mut h = round_robin(true);
    h.set("two", true);
    ticks(&mut h, &[Success]);
    // from three, round to one and two, which succeeds
    ticks(&mut h, &[Success]);
    assert_eq!(global_text(&h, "order"), "12312");
    h.set("two", false);
    // from three: three, one, two all fail: FAILURE, and the next run starts at one
    ticks(&mut h, &[Failure, Failure]);
    assert_eq!(global_text(&h, "order"), "12312312123");
}

#[test]
fn round_robin_resumes_a_running_child_and_the_last_child_succeeding_is_a_success() {
    let mut h = Harness::new(
        r#"
tree main {
  round_robin {
    fail
    action(ticks: 1, name: "last")
  }
}"#,
    );
    // Nav2 answers FAILURE when the last child succeeds without wrap-around; Arbor does
    // not (docs/LANGUAGE.md, "Choices where BehaviorTree.CPP is silent or differs")
    ticks(&mut h, &[Running, Success]);
    // the next run starts at the first child again
    ticks(&mut h, &[Running, Success]);
    assert!(h.halted().is_empty());
}

// ---------------------------------------------------------------------------------------
// parallel_all (BehaviorTree.CPP's ParallelAll)
// ---------------------------------------------------------------------------------------

fn parallel_all(max_failures: i64) -> Harness {
    Harness::new(&format!(
        r#"
tree main {{
  parallel_all(max_failures: {max_failures}) {{
    action(ticks: 2, name: "long")
    sequence "checked" {{
      do {{ global.checks = (global.checks ?? 0) + 1; }}
      check global.ok ?? false
    }}
    succeed
  }}
}}"#
    ))
}

#[test]
fn parallel_all_waits_for_every_child_and_counts_the_failures() {
    let mut h = parallel_all(1);
    // the check fails at once and is not ticked again in this run; the action runs two ticks
    ticks(&mut h, &[Running, Running, Failure]);
    assert_eq!(global_int(&h, "checks"), Some(1));
    h.set("ok", true);
    // a new run ticks every child again
    ticks(&mut h, &[Running, Running, Success]);
    assert_eq!(global_int(&h, "checks"), Some(2));
}

#[test]
fn parallel_all_thresholds_count_as_behaviortree_cpp_counts_them() {
    // one failure of three: a threshold of 2, or -1 (all of them), lets it succeed
    for max_failures in [2, -1] {
        let mut h = parallel_all(max_failures);
        ticks(&mut h, &[Running, Running, Success]);
    }
    // -3 is "one": all three children, less two
    let mut h = parallel_all(-3);
    ticks(&mut h, &[Running, Running, Failure]);
    // a threshold above the children could never be reached: an error of the node
    let mut h = parallel_all(4);
    let (status, lines) = h.tick();
    assert_eq!(status, Failure);
    assert!(lines.iter().any(|l| l.contains("more than its 3 children")), "{lines:#?}");
    assert_eq!(global_int(&h, "checks"), None, "no child was ticked");
}

#[test]
fn a_halted_parallel_all_halts_its_running_children_and_starts_afresh() {
    let mut h = Harness::new(
        r#"
tree main {
  reactive_sequence {
    check global.keep_on ?? true
    parallel_all {
      action(ticks: 5, name: "long")
      do { global.runs = (global.runs ?? 0) + 1; }
    }
  }
}"#,
    );
    ticks(&mut h, &[Running, Running]);
    assert_eq!(global_int(&h, "runs"), Some(1), "a finished child is not ticked again");
    h.set("keep_on", false);
    ticks(&mut h, &[Failure]);
    assert_eq!(h.halted(), ["long"]);
    h.set("keep_on", true);
    ticks(&mut h, &[Running]);
    assert_eq!(global_int(&h, "runs"), Some(2));
}
