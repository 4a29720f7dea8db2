//! A computed argument outside its port's range is a located fault when the node starts,
//! never clamped or read as something else: `retry(global.n)` with n = 0 does not give up
//! at once, `wait(global.d)` with d = -1 does not end at once, a negative `repeat` does not
//! run forever. (Literals out of range never get here: `arbor check` rejects them.)

mod support;

use arbor_runtime::Status;
use support::Harness;

/// Ticks `source` once with the globals `set`; returns the root's status, the trace lines
/// of the tick and the number of faults.
fn tick_once(source: &str, set: &[(&str, rhai::Dynamic)]) -> (Status, Vec<String>, u32) {
    let mut h = Harness::new(source);
    for (name, value) in set {
        h.set(name, value.clone());
    }
    let (status, lines) = h.tick();
    (status, lines, h.tree.faults())
}

fn int(n: i64) -> rhai::Dynamic {
    rhai::Dynamic::from_int(n)
}

fn float(x: f64) -> rhai::Dynamic {
    rhai::Dynamic::from_float(x)
}

#[test]
fn retry_with_a_computed_zero_is_a_fault_at_its_node() {
    let (status, lines, faults) = tick_once("tree main {\n  retry(global.n) { fail }\n}\n", &[("n", int(0))]);
    assert_eq!((status, faults), (Status::Failure, 1));
    assert_eq!(
        lines,
        [
            "fault: main/retry at main.tree:2:3: argument `attempts` of `retry` is 0, out of range: `attempts` takes 1 or more, or -1 (no limit)",
            "main/retry IDLE -> FAILURE",
            "main IDLE -> FAILURE",
        ]
    );
}

#[test]
fn a_negative_repeat_other_than_minus_one_is_a_fault_not_forever() {
    let (status, lines, faults) =
        tick_once("tree main {\n  repeat((global.n * 3)) { succeed }\n}\n", &[("n", int(-1))]);
    assert_eq!((status, faults), (Status::Failure, 1));
    assert_eq!(
        lines[0],
        "fault: main/repeat at main.tree:2:3: argument `times` of `repeat` is -3, out of range: `times` takes 1 or more, or -1 (no limit)"
    );
}

#[test]
fn a_negative_duration_is_a_fault_not_an_instant() {
    let (status, lines, faults) = tick_once("tree main {\n  wait(global.d)\n}\n", &[("d", float(-1.0))]);
    assert_eq!((status, faults), (Status::Failure, 1));
    assert_eq!(
        lines[0],
        "fault: main/wait at main.tree:2:3: argument `duration` of `wait` is -1s, out of range: `duration` takes 0 or more"
    );
    for source in [
        "tree main {\n  timeout(global.d) { running }\n}\n",
        "tree main {\n  delay(global.d) { succeed }\n}\n",
        "tree main {\n  cooldown(global.d) { succeed }\n}\n",
    ] {
        let (status, lines, faults) = tick_once(source, &[("d", float(-0.5))]);
        assert_eq!((status, faults), (Status::Failure, 1), "{source}");
        assert!(
            lines[0].ends_with("is -0.5s, out of range: `after` takes 0 or more")
                || lines[0].ends_with("is -0.5s, out of range: `by` takes 0 or more")
                || lines[0].ends_with("is -0.5s, out of range: `period` takes 0 or more"),
            "{lines:?}"
        );
    }
}

#[test]
fn a_rate_of_zero_is_a_fault() {
    let (status, lines, faults) = tick_once("tree main {\n  rate(global.hz) { succeed }\n}\n", &[("hz", float(0.0))]);
    assert_eq!((status, faults), (Status::Failure, 1));
    assert_eq!(
        lines[0],
        "fault: main/rate at main.tree:2:3: argument `hz` of `rate` is 0, out of range: `hz` takes more than 0"
    );
}

#[test]
fn a_tree_argument_reaches_the_port_and_is_checked_there() {
    let source = "tree main {\n  twice(n: 0)\n}\ntree twice(n: int) {\n  retry(n) { fail }\n}\n";
    let (status, lines, faults) = tick_once(source, &[]);
    assert_eq!((status, faults), (Status::Failure, 1));
    assert_eq!(
        lines[0],
        "fault: main/twice/retry at main.tree:5:3: argument `attempts` of `retry` is 0, out of range: `attempts` takes 1 or more, or -1 (no limit)"
    );
}

#[test]
fn a_skill_input_out_of_range_is_a_fault_before_the_skill_starts() {
    let (status, lines, faults) = tick_once("tree main {\n  action(ticks: global.n)\n}\n", &[("n", int(-2))]);
    assert_eq!((status, faults), (Status::Failure, 1));
    assert_eq!(
        lines[0],
        "fault: main/action at main.tree:2:3: argument `ticks` of `action` is -2, out of range: `ticks` takes 0 or more"
    );
}

#[test]
fn computed_values_in_range_run_as_written() {
    // retry(2) over a failing child: two tries, one tick each
    let mut h = Harness::new("tree main {\n  retry(global.n) { fail }\n}\n");
    h.set("n", int(2));
    assert_eq!(h.tick().0, Status::Running);
    assert_eq!(h.tick().0, Status::Failure);
    assert_eq!(h.tree.faults(), 0);
    // repeat(-1) runs forever
    let mut h = Harness::new("tree main {\n  repeat(global.n) { succeed }\n}\n");
    h.set("n", int(-1));
    for _ in 0..5 {
        assert_eq!(h.tick().0, Status::Running);
    }
    // wait(0s) ends at once; a computed action count of 0 too
    let (status, _, faults) =
        tick_once("tree main {\n  wait(global.d)\n  action(ticks: global.n)\n}\n", &[("d", float(0.0)), ("n", int(0))]);
    assert_eq!((status, faults), (Status::Success, 0));
}
