mod support;
use arbor_runtime::Status;
use support::Harness;

#[test]
fn a_sequence_runs_an_action_to_success() {
    let mut h = Harness::new("tree main { sequence { succeed action(ticks: 1) } }");
    let (s, lines) = h.tick();
    println!("{lines:#?}");
    assert_eq!(s, Status::Running);
    let (s, lines) = h.tick();
    println!("{lines:#?}");
    assert_eq!(s, Status::Success);
}
