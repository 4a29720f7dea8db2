//! The safe arm mission as its README shows it: the arm folds away ahead of a touch, or as
//! a push begins, and not for a feint; and the arm's skills fail with their reasons.

use std::path::Path;

use arbor::mission::{self, Mission, MissionOptions, Trace};
use arbor::report::Style;
use runtime::run::RunOptions;
use runtime::Status;

fn run(dir: &str) -> (Status, String) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let mission = Mission::find(&dir, None).expect("a mission").expect("with a world");
    let setup = mission::Setup { seed: None, faces: None, intents: None, mocks: None };
    let prepared = mission::prepare(&mission, &setup, Style::PLAIN).expect("loads");
    let options = MissionOptions { run: RunOptions::default(), seed: None, trace: Trace::Text };
    let mut trace = String::new();
    let end = prepared.run(&options, |lines| trace.push_str(lines));
    (end.summary.status, trace)
}

/// The times of the trace lines containing `needle`.
fn times(trace: &str, needle: &str) -> Vec<f64> {
    trace
        .lines()
        .filter(|l| l.contains(needle))
        .filter_map(|l| l.strip_prefix("t=")?.split('s').next()?.parse().ok())
        .collect()
}

#[test]
fn the_arm_folds_before_a_touch_or_as_it_begins_and_not_for_a_feint() {
    let (status, trace) = run("examples/safe_arm");
    assert_eq!(status, Status::Success, "the shift ends");
    let folds = times(&trace, "/keep_clear IDLE -> RUNNING");
    let touch = |who: &str| {
        let touched = times(&trace, &format!("world {who} touches the robot's arm"));
        touched.first().copied().unwrap_or_else(|| panic!("{who} touches the arm:\n{trace}"))
    };
    // ana's touch is foreseen: the arm folds at least half a second before her hand arrives
    let ana = touch("ana");
    assert!(folds.iter().any(|f| *f <= ana - 0.5), "the arm folded at {folds:?}, ana touched it at {ana}");
    // cleo's is not foreseen (see the README), but her push is felt within a quarter second
    let cleo = touch("cleo");
    assert!(
        folds.iter().any(|f| *f >= 20.0 && *f <= cleo + 0.25),
        "the arm folded at {folds:?}, cleo touched it at {cleo}"
    );
    // ben's feint leaves the arm at work
    assert!(trace.contains("world ben reaches for the arm and turns back"), "ben feints");
    assert!(!folds.iter().any(|f| (10.0..20.0).contains(f)), "the arm folded at {folds:?}, during ben's feint");
}

#[test]
fn an_arm_pose_outside_the_stops_fails_with_its_reason() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let world = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/safe_arm/world.yaml"))
        .expect("the world");
    let lab = world.split("\npeople:").next().expect("a lab");
    std::fs::write(dir.path().join("world.yaml"), lab).expect("writes");
    std::fs::write(
        dir.path().join("mission.tree"),
        "tree main {\n  fallback {\n    move_arm(to: [120deg])\n    sequence {\n      retract_arm()\n      anticipate_contact(horizon: 3s)\n    }\n  }\n}\n",
    )
    .expect("writes");
    let mission = Mission::find(dir.path(), None).expect("a mission").expect("with a world");
    let setup = mission::Setup { seed: None, faces: None, intents: None, mocks: None };
    let prepared = mission::prepare(&mission, &setup, Style::PLAIN).expect("loads");
    let options = MissionOptions { run: RunOptions::default(), seed: None, trace: Trace::Text };
    let mut trace = String::new();
    let end = prepared.run(&options, |lines| trace.push_str(lines));
    assert_eq!(end.summary.status, Status::Failure, "{trace}");
    assert!(trace.contains("joint 0's 120.0° is outside its stops, -90.0° to 90.0°"), "{trace}");
    assert!(trace.contains("retract_arm RUNNING -> SUCCESS"), "{trace}");
    assert!(trace.contains("the horizon 3 s is outside what the network sees: 0.1 s to 1 s"), "{trace}");
}
