//! `run::run_many`: several trees (one per robot) ticked together, each until it
//! finishes, the world's `between` once per tick for all, and their summaries combined.

mod support;

use arbor_runtime::run::{combined, run_many, RunOptions};
use arbor_runtime::{CompileOptions, Status, Time};
use support::{build, halts, registry};

#[test]
fn each_tree_ticks_until_it_finishes_and_between_runs_once_a_tick() {
    let halts = halts();
    let registry = registry(&halts);
    let mut trees = vec![
        build("tree main { action(ticks: 1) }", &registry, &CompileOptions::default()),
        build("tree main { action(ticks: 3, result: \"failure\") }", &registry, &CompileOptions::default()),
    ];
    let mut ticked = vec![0, 0];
    let mut betweens = Vec::new();
    let summaries =
        run_many(&mut trees, &RunOptions::default(), |index, _, _| ticked[index] += 1, |next| betweens.push(next));
    // Expect:
    //   tick 1: first RUNNING, second RUNNING
    //   tick 2: first SUCCESS, second RUNNING
    //   tick 3: second RUNNING
    //   tick 4: second FAILURE
    assert_eq!(ticked, [2, 4]);
    assert_eq!(
        summaries.iter().map(|s| (s.status, s.ticks)).collect::<Vec<_>>(),
        [(Status::Success, 2), (Status::Failure, 4)]
    );
    assert_eq!(betweens, [Time::from_secs_f64(0.1), Time::from_secs_f64(0.2), Time::from_secs_f64(0.3)]);
    let all = combined(&summaries);
    assert_eq!((all.status, all.ticks, all.time), (Status::Failure, 4, Time::from_secs_f64(0.3)));
}

#[test]
fn a_limit_halts_every_tree_that_still_runs() {
    let halts = halts();
    let registry = registry(&halts);
    let mut trees = vec![
        build("tree main { action(ticks: 100, name: \"long\") }", &registry, &CompileOptions::default()),
        build("tree main { action(ticks: 0) }", &registry, &CompileOptions::default()),
    ];
    let options = RunOptions { max_ticks: Some(3), ..RunOptions::default() };
    let summaries = run_many(&mut trees, &options, |_, _, _| {}, |_| {});
    assert_eq!(summaries.iter().map(|s| s.status).collect::<Vec<_>>(), [Status::Running, Status::Success]);
    assert_eq!(*halts.lock().expect("the log"), ["long"]);
    assert_eq!(combined(&summaries).status, Status::Running);
}
