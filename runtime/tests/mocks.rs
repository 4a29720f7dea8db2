//! Interpreter semantics written with test doubles: leaves are mock rules (declared for
//! the test, as a rules file declares foreign leaves), and each test asserts the call log
//! — every tick and halt of a mocked node, in order — tick by tick.

use std::sync::Arc;

use arbor_runtime::mock::{Matcher, MockRule, Mocks, Then};
use arbor_runtime::run::FixedClock;
use arbor_runtime::Status::{Failure, Running, Success};
use arbor_runtime::{compile_source, CompileOptions, EventKind, Registry, Status, Time, TraceMode, Tree};

fn skill(name: &str) -> MockRule {
    MockRule::new(Matcher::Skill(name.to_owned()))
}

/// Compiles `source` with the rules; the tree and the doubles.
fn build(source: &str, rules: Vec<MockRule>) -> (Tree, Arc<Mocks>) {
    let mut registry = Registry::new();
    let mocks = Arc::new(Mocks::new(rules));
    registry.set_mocks(Arc::clone(&mocks));
    let mut tree = compile_source("test.tree", source, &registry, &CompileOptions::default())
        .unwrap_or_else(|diags| panic!("{diags:?}"));
    tree.set_trace(TraceMode::On);
    (tree, mocks)
}

/// Ticks at 10 Hz; for each tick, the root's status and the mock calls, as `tick a ->
/// RUNNING` and `halt a` (the node's last path step).
fn calls(tree: &mut Tree, ticks: usize) -> Vec<(Status, Vec<String>)> {
    (0..ticks)
        .map(|i| {
            let status = tree.tick(&FixedClock(Time::from_secs_f64(i as f64 * 0.1)));
            let events = tree.take_events();
            (status, mock_lines(tree, &events))
        })
        .collect()
}

fn mock_lines(tree: &Tree, events: &[arbor_runtime::Event]) -> Vec<String> {
    events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::Mock(_)))
        .map(|e| {
            let line = tree.format_event(e);
            let call = line.split_once(" mock ").map_or(line.as_str(), |(_, call)| call).to_owned();
            // `tick main/reactive_sequence/act -> RUNNING` → `tick act -> RUNNING`
            let (verb, rest) = call.split_once(' ').unwrap_or((&call, ""));
            let rest = match rest.split_once(" -> ") {
                Some((path, status)) => format!("{} -> {status}", last_step(path)),
                None => last_step(rest).to_owned(),
            };
            format!("{verb} {rest}")
        })
        .collect()
}

fn last_step(path: &str) -> &str {
    let path = path.split('(').next().unwrap_or(path);
    path.rsplit('/').next().unwrap_or(path)
}

fn tick(status: Status, calls: &[&str]) -> (Status, Vec<String>) {
    (status, calls.iter().map(|c| (*c).to_owned()).collect())
}

#[test]
fn a_reactive_sequence_ticks_its_condition_every_tick_and_halts_the_action_when_it_fails() {
    let (mut tree, _) = build(
        "tree main { reactive_sequence { door_open()  walk_through() } }",
        vec![skill("door_open").statuses(&[Success, Success, Failure]), skill("walk_through").statuses(&[Running])],
    );
    assert_eq!(
        calls(&mut tree, 3),
        [
            tick(Running, &["tick door_open -> SUCCESS", "tick walk_through -> RUNNING"]),
            tick(Running, &["tick door_open -> SUCCESS", "tick walk_through -> RUNNING"]),
            tick(Failure, &["tick door_open -> FAILURE", "halt walk_through"]),
        ]
    );
}

#[test]
fn a_sequence_goes_on_from_its_running_child_without_ticking_the_ones_before() {
    let (mut tree, _) = build(
        "tree main { sequence { a()  b()  c() } }",
        vec![skill("a"), skill("b").statuses(&[Running, Running, Success]), skill("c")],
    );
    assert_eq!(
        calls(&mut tree, 3),
        [
            tick(Running, &["tick a -> SUCCESS", "tick b -> RUNNING"]),
            tick(Running, &["tick b -> RUNNING"]),
            tick(Success, &["tick b -> SUCCESS", "tick c -> SUCCESS"]),
        ]
    );
}

#[test]
fn a_fallback_tries_the_next_child_only_when_one_fails() {
    let (mut tree, _) = build(
        "tree main { fallback { plan_a()  plan_b()  plan_c() } }",
        vec![skill("plan_a").statuses(&[Failure]), skill("plan_b").statuses(&[Success]), skill("plan_c")],
    );
    assert_eq!(calls(&mut tree, 1), [tick(Success, &["tick plan_a -> FAILURE", "tick plan_b -> SUCCESS"])]);
}

#[test]
fn a_retried_leaf_goes_on_along_its_list_unless_the_rule_restarts_it() {
    let source = "tree main { retry(3) { grasp() } }";
    let (mut tree, _) = build(source, vec![skill("grasp").statuses(&[Failure, Failure, Success])]);
    let log: Vec<String> = calls(&mut tree, 3).into_iter().flat_map(|(_, c)| c).collect();
    assert_eq!(log, ["tick grasp -> FAILURE", "tick grasp -> FAILURE", "tick grasp -> SUCCESS"]);
    assert_eq!(tree.status(), Success);
    // with `restart`, each try starts the list again: three failures, and the retry gives up
    let (mut tree, _) = build(source, vec![skill("grasp").statuses(&[Failure, Success]).restart(true)]);
    let ticks = calls(&mut tree, 3);
    assert!(ticks.iter().flat_map(|(_, c)| c).all(|c| c == "tick grasp -> FAILURE"), "{ticks:?}");
    assert_eq!(tree.status(), Failure);
}

#[test]
fn after_its_list_a_leaf_keeps_the_last_status_or_cycles() {
    let source = "tree main { repeat(6) { force_success { blink() } } }";
    let log = |then: Then| -> Vec<String> {
        let (mut tree, _) = build(source, vec![skill("blink").statuses(&[Success, Failure]).then(then)]);
        calls(&mut tree, 6).into_iter().flat_map(|(_, c)| c).map(|c| c.replace("tick blink -> ", "")).collect()
    };
    assert_eq!(log(Then::Cycle), ["SUCCESS", "FAILURE", "SUCCESS", "FAILURE", "SUCCESS", "FAILURE"]);
    assert_eq!(log(Then::Last), ["SUCCESS", "FAILURE", "FAILURE", "FAILURE", "FAILURE", "FAILURE"]);
}

#[test]
fn a_timeout_halts_its_running_child_and_the_halt_is_recorded() {
    let (mut tree, _) = build(
        "tree main { fallback { timeout(250ms) { reach() }  give_up() } }",
        vec![skill("reach").statuses(&[Running]), skill("give_up")],
    );
    let ticks = calls(&mut tree, 4);
    assert_eq!(ticks[2], tick(Running, &["tick reach -> RUNNING"]));
    assert_eq!(ticks[3], tick(Success, &["halt reach", "tick give_up -> SUCCESS"]));
}

#[test]
fn path_rules_tell_two_calls_of_one_skill_apart_and_the_first_matching_rule_wins() {
    let (mut tree, mocks) = build(
        "tree main { sequence \"left\" { probe() }  sequence \"right\" { probe() } }",
        vec![
            MockRule::new(Matcher::Path("main/left/*".to_owned())).statuses(&[Failure]),
            skill("probe"),
            MockRule::new(Matcher::Path("main/nowhere/*".to_owned())),
        ],
    );
    // only `skill("probe")` declares `probe`; the `left` node takes the path rule, listed first
    assert_eq!(calls(&mut tree, 1), [tick(Failure, &["tick probe -> FAILURE"])]);
    let unmatched: Vec<String> = mocks.unmatched().iter().map(|r| r.describe()).collect();
    assert_eq!(unmatched, ["path `main/nowhere/*`"]);
}

#[test]
fn a_fault_rule_is_a_skill_error_and_a_written_output_is_bound() {
    let (mut tree, _) = build(
        "tree main { fallback { open_gripper()  scan() -> code }  log(text: \"code {code.value}\") }",
        vec![
            skill("open_gripper").fault("the gripper is jammed"),
            skill("scan").writes(vec![("value".to_owned(), serde_json::json!("4006"))]),
        ],
    );
    assert_eq!(tree.tick(&FixedClock(Time::ZERO)), Success);
    let lines: Vec<String> = tree.take_events().iter().map(|e| tree.format_event(e)).collect();
    assert!(
        lines.iter().any(|l| l.contains("mock tick main/fallback/open_gripper -> fault \"the gripper is jammed\"")),
        "{lines:#?}"
    );
    assert!(lines.iter().any(|l| l.contains("fault: main/fallback/open_gripper")), "{lines:#?}");
    assert!(lines.iter().any(|l| l.ends_with("log \"code 4006\"")), "{lines:#?}");
    assert_eq!(tree.faults(), 1);
}

#[test]
fn a_tree_rule_replaces_a_subtree_call_whole_and_its_body_never_runs() {
    let source = "tree main { sequence { greet()  tour(stops: 3)  wave() } }\n\
                  tree tour(stops) { sequence { walk()  explain() } }";
    let (mut tree, mocks) = build(
        source,
        vec![
            MockRule::new(Matcher::Tree("tour".to_owned())).statuses(&[Running, Success]),
            skill("greet"),
            skill("wave"),
            // the tour's leaves would answer if its body ran; it does not
            skill("walk").statuses(&[Failure]),
            skill("explain"),
        ],
    );
    assert_eq!(
        calls(&mut tree, 2),
        [
            tick(Running, &["tick greet -> SUCCESS", "tick tour -> RUNNING"]),
            tick(Success, &["tick tour -> SUCCESS", "tick wave -> SUCCESS"]),
        ]
    );
    let unmatched: Vec<String> = mocks.unmatched().iter().map(|r| r.describe()).collect();
    assert_eq!(unmatched, ["skill `walk`", "skill `explain`"]);
}
