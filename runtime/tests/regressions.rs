//! Bugs a review found in the interpreter (issue 3), one test each; the comment on each
//! test says what broke.

mod support;

use arbor_runtime::{Status, TraceMode};
use support::Harness;

/// `log` skipped evaluating its text with tracing off, so a run's result depended on
/// whether it was traced.
#[test]
fn log_fails_the_same_with_tracing_off() {
    for mode in [TraceMode::On, TraceMode::Off] {
        let mut h = Harness::new("tree main {\n  log(\"{(1/0)}\")\n  log(\"after\")\n}\n");
        h.tree.set_trace(mode);
        assert_eq!(h.tick().0, Status::Failure, "{mode:?}");
    }
}

/// A script assigning a name whose skill failed: the native path wrote it, rhai refused
/// it as "not set". Both now assign it.
#[test]
fn assigning_an_unset_name_works_on_both_paths() {
    for script in ["n = 5;", "n = 5; let z = 0;"] {
        let source = format!(
            "tree main {{\n  fallback {{\n    action(ticks: 0, result: \"failure\") -> n\n    succeed\n  }}\n  do {{ {script} }}\n  log(\"n={{n}}\")\n}}\n"
        );
        let mut h = Harness::new(&source);
        let (status, lines) = h.tick();
        assert_eq!(status, Status::Success, "{script}: {lines:#?}");
        assert!(lines.contains(&"log \"n=5\"".to_owned()), "{script}: {lines:#?}");
    }
}

/// A default that reads an earlier parameter was compiled in the caller's scope.
#[test]
fn a_default_may_read_the_parameters_before_it() {
    let mut h = Harness::new("tree main { sub() }\ntree sub(a: int = 1, s: string = \"a={a}\") { log(\"{s}\") }\n");
    let (status, lines) = h.tick();
    assert_eq!(status, Status::Success);
    assert!(lines.contains(&"log \"a=1\"".to_owned()), "{lines:#?}");
    let mut h = Harness::new("tree main(a: int = 2, s: string = \"a={a}\") { log(\"{s}\") }\n");
    let (status, lines) = h.tick();
    assert_eq!(status, Status::Success);
    assert!(lines.contains(&"log \"a=2\"".to_owned()), "{lines:#?}");
}

/// The root was marked initialised before its parameters were set, so after a failed
/// default its body ran with the parameters unset.
#[test]
fn a_failed_root_parameter_is_tried_again() {
    let mut h = Harness::new("tree main(s: string = \"v={(1/0)}\") { log(\"{s}\") }\n");
    for _ in 0..3 {
        let (status, lines) = h.tick();
        assert_eq!(status, Status::Failure);
        assert_eq!(lines.iter().filter(|l| l.contains("failed: division by zero")).count(), 1, "{lines:#?}");
    }
}

/// The native path traced every store, rhai only final values that changed.
#[test]
fn both_paths_trace_the_same_writes() {
    let mut h = Harness::new(
        "tree main(x: int = 0) {\n  do { x = 0; }\n  do { x = 0; let z = 0; }\n  do { x = 1; x = 2; }\n  do { x = 3; x = 4; let z = 0; }\n}\n",
    );
    let (_, lines) = h.tick();
    let writes: Vec<&String> = lines.iter().filter(|l| l.contains(" x = ")).collect();
    assert_eq!(writes, ["main/do x = 2", "main/do x = 4"]);
}

/// `parallel` took every negative threshold as "all"; as in BehaviorTree.CPP, -2 is "all
/// but one".
#[test]
fn a_negative_parallel_threshold_counts_from_the_end() {
    let mut h = Harness::new("tree main { parallel(success: -2) { succeed  succeed  running } }\n");
    assert_eq!(h.tick().0, Status::Success);
}

/// With tracing off, scripts on either path leave nothing in the trace.
#[test]
fn untraced_scripts_record_no_writes() {
    let mut h = Harness::new("tree main(x: int = 0) {\n  do { x = 1; }\n  do { x = 2; let z = 0; global.n = 3; }\n}\n");
    h.tree.set_trace(TraceMode::Off);
    let (status, lines) = h.tick();
    assert_eq!((status, lines), (Status::Success, Vec::<String>::new()));
}
