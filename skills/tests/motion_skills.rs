//! The motion skills through real trees: each test compiles a `.tree` source against the
//! registry, runs it at 10 Hz with `run_with`, and advances a deterministic fake robot
//! (`support/fake_robot.rs`) between ticks; then it asks the robot what happened.

mod support;

use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::{Arc, Mutex, MutexGuard};

use runtime::run::{run_with, RunOptions};
use runtime::{CompileOptions, Event, EventKind, Registry, Status, Time, TraceMode, Tree};
use support::fake_robot::{limits, p, place, wrap, FakeRobot, Room, Sample, Script, GAP_Y, WALL_X};

use arbor_skills::robot::{Pose, Robot};

/// What a run left behind.
struct Outcome {
    status: Status,
    /// The trace, one formatted line per event.
    lines: Vec<String>,
    /// Blackboard writes: `-> name` bindings.
    writes: Vec<(String, rhai::Dynamic)>,
    robot: Arc<Mutex<FakeRobot>>,
}

impl Outcome {
    fn robot(&self) -> MutexGuard<'_, FakeRobot> {
        self.robot.lock().expect("the robot's lock")
    }

    fn trace(&self) -> String {
        self.lines.join("\n")
    }

    /// The `failed:` lines.
    fn failures(&self) -> Vec<&str> {
        self.lines.iter().filter(|l| l.contains(" failed: ")).map(String::as_str).collect()
    }
}

/// Runs `source` for at most `seconds` of simulated time at 10 Hz on `robot`.
fn run_tree(robot: FakeRobot, source: &str, seconds: f64) -> Outcome {
    run_watching(robot, source, seconds, |_, _, _| {})
}

/// [`run`], calling `watch` after every tick with its events and the robot as the tick
/// left it (before it moves on to the next tick).
fn run_watching(
    robot: FakeRobot,
    source: &str,
    seconds: f64,
    mut watch: impl FnMut(&Tree, &[Event], &mut FakeRobot),
) -> Outcome {
    let (concrete, shared) = robot.shared();
    let mut registry = Registry::new();
    arbor_skills::register_all(&mut registry);
    arbor_skills::register_robot(&mut registry, shared);
    let mut tree = match runtime::compile_source("main.tree", source, &registry, &CompileOptions::default()) {
        Ok(tree) => tree,
        Err(diags) => panic!("{source}\n{diags:#?}"),
    };
    tree.set_trace(TraceMode::On);
    let options = RunOptions { max_ticks: None, until: Some(Time::from_secs_f64(seconds)), hz: 10.0 };
    let mut lines = Vec::new();
    let mut writes = Vec::new();
    let watched = Arc::clone(&concrete);
    let driven = Arc::clone(&concrete);
    let summary = run_with(
        &mut tree,
        &options,
        |tree, events| {
            for event in &events {
                lines.push(tree.format_event(event));
                if let EventKind::Write { name, value } = &event.kind {
                    writes.push((name.clone(), value.clone()));
                }
            }
            watch(tree, &events, &mut watched.lock().expect("the robot's lock"));
        },
        |next| driven.lock().expect("the robot's lock").advance_to(next.as_secs_f64()),
    );
    Outcome { status: summary.status, lines, writes, robot: concrete }
}

fn home() -> Pose {
    Pose::new(2.0, 4.0, 0.0)
}

/// Whether `event` is `to` at a node whose path ends in a call of `skill`.
fn status_at(tree: &Tree, event: &Event, skill: &str, to: Status) -> bool {
    let at_skill = tree.path(event.node).rsplit('/').next().is_some_and(|last| last.starts_with(skill));
    matches!(&event.kind, EventKind::Status { to: t, .. } if *t == to) && at_skill
}

/// Whether `event` halts a running `skill` (`RUNNING -> IDLE`).
fn halts(tree: &Tree, event: &Event, skill: &str) -> bool {
    let halted = matches!(&event.kind, EventKind::Status { from: Status::Running, to: Status::Idle });
    halted && tree.path(event.node).rsplit('/').next().is_some_and(|last| last.starts_with(skill))
}

// ---------------------------------------------------------------------------------------
// 1–3. navigate
// ---------------------------------------------------------------------------------------

#[test]
fn navigate_goes_through_the_gap_and_arrives_facing_the_place() {
    let run = run_tree(FakeRobot::in_two_rooms(home()), r#"tree main { navigate(to: "kitchen") }"#, 60.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let robot = run.robot();
    let pose = robot.pose();
    let off = (pose.position() - p(9.5, 2.5)).norm();
    assert!(off <= 0.25, "ended {off:.3} m from the kitchen at {pose:?}\n{}", run.trace());
    let facing = wrap(FRAC_PI_2 - pose.heading).abs();
    assert!(facing <= 0.1, "ended {facing:.3} rad off the kitchen's heading\n{}", run.trace());
    assert_eq!(robot.wall_contact(), None, "{}", run.trace());
    let through_gap = robot
        .history()
        .iter()
        .any(|s| (WALL_X.0..=WALL_X.1).contains(&s.pose.x) && (GAP_Y.0 + 0.3..=GAP_Y.1 - 0.3).contains(&s.pose.y));
    assert!(through_gap, "never crossed the wall through its gap");
    assert_eq!(robot.velocity(), (0.0, 0.0), "arrived moving");
}

#[test]
fn navigate_to_an_unknown_place_names_the_places() {
    let typo = run_tree(FakeRobot::in_two_rooms(home()), r#"tree main { navigate(to: "kitchn") }"#, 5.0);
    assert_eq!(typo.status, Status::Failure, "{}", typo.trace());
    let failures = typo.failures();
    assert!(
        failures.iter().any(|l| l.contains(r#"no place named "kitchn"; did you mean "kitchen"?"#)),
        "{}",
        typo.trace()
    );
    // Nothing is close to "nowhere": the reason lists the places instead.
    let nowhere = run_tree(FakeRobot::in_two_rooms(home()), r#"tree main { navigate(to: "nowhere") }"#, 5.0);
    assert_eq!(nowhere.status, Status::Failure, "{}", nowhere.trace());
    assert!(
        nowhere.failures().iter().any(|l| l.contains(r#"no place named "nowhere""#) && l.contains("kitchen")),
        "{}",
        nowhere.trace()
    );
    assert_eq!(typo.robot().history().len(), 0, "failed at the first tick, before the robot moved");
}

#[test]
fn navigate_into_a_wall_or_a_closed_box_fails_with_a_reason() {
    let wall = run_tree(FakeRobot::in_two_rooms(home()), "tree main { navigate(to: [6.05, 1.0]) }", 10.0);
    assert_eq!(wall.status, Status::Failure, "{}", wall.trace());
    assert!(
        wall.failures().iter().any(|l| l.contains("cannot reach [6.05, 1.00]") && l.contains("inside an obstacle")),
        "{}",
        wall.trace()
    );
    let boxed = run_tree(FakeRobot::in_two_rooms(home()), r#"tree main { navigate(to: "boxed") }"#, 10.0);
    assert_eq!(boxed.status, Status::Failure, "{}", boxed.trace());
    assert!(
        boxed.failures().iter().any(|l| l.contains(r#"cannot reach "boxed""#) && l.contains("no path")),
        "{}",
        boxed.trace()
    );
    for run in [&wall, &boxed] {
        let robot = run.robot();
        assert!(robot.history().iter().all(|s| s.commanded == (0.0, 0.0)), "drove towards what it cannot reach");
    }
}

/// What the watch saw at the tick where a skill was halted.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Halt {
    time: f64,
    commanded: (f64, f64),
    v: f64,
    w: f64,
}

/// Checks that after `halt` the robot brakes at once (the next integration step is slower)
/// and stands still within `speed / accel` plus one control period, and nothing drives it
/// again.
fn assert_brakes(robot: &FakeRobot, halt: Halt, trace: &str) {
    let l = limits();
    assert_eq!(halt.commanded, (0.0, 0.0), "still commanded to move right after the halting tick\n{trace}");
    let after: Vec<_> = robot.history().iter().filter(|s| s.time > halt.time + 1e-9).collect();
    let first = after.first().expect("the run went on after the halt");
    if halt.v.abs() > 0.0 {
        assert!(first.v.abs() < halt.v.abs(), "speed {} -> {} at the next step", halt.v, first.v);
    }
    if halt.w.abs() > 0.0 {
        assert!(first.w.abs() < halt.w.abs(), "turn rate {} -> {} at the next step", halt.w, first.w);
    }
    let within = (halt.v.abs() / l.max_accel).max(halt.w.abs() / l.max_turn_accel) + 0.1;
    let still = after.iter().find(|s| s.v == 0.0 && s.w == 0.0).expect("the robot came to a standstill");
    assert!(
        still.time <= halt.time + within + 1e-9,
        "still only at {:.2} s, halted at {:.2} s at {:.2} m/s, {:.2} rad/s",
        still.time,
        halt.time,
        halt.v,
        halt.w
    );
    assert!(after.iter().all(|s| s.commanded == (0.0, 0.0)), "something drove the robot again after the halt\n{trace}");
}

#[test]
fn halting_navigate_stops_the_robot_within_one_control_step() {
    let source = r#"
tree main {
  fallback {
    timeout(2s) { navigate(to: "window") }
    wait(3s)
  }
}
"#;
    let mut halt = None;
    let run = run_watching(FakeRobot::in_two_rooms(home()), source, 10.0, |tree, events, robot| {
        if events.iter().any(|e| halts(tree, e, "navigate")) {
            let (v, w) = robot.velocity();
            halt = Some(Halt { time: robot.time(), commanded: robot.commanded(), v, w });
        }
    });
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let halt = halt.expect("the timeout halted navigate");
    assert!((halt.time - 2.0).abs() < 1e-9, "halted at {}", halt.time);
    assert!(halt.v > 0.5, "the robot was hardly moving when halted ({} m/s)", halt.v);
    assert_brakes(&run.robot(), halt, &run.trace());
}

// ---------------------------------------------------------------------------------------
// 4–5. turn_to, stop
// ---------------------------------------------------------------------------------------

#[test]
fn turn_to_a_place_or_a_heading_ends_facing_it() {
    let start = Pose::new(2.0, 4.0, FRAC_PI_2);
    let place = run_tree(FakeRobot::in_two_rooms(start), r#"tree main { turn_to(target: "kitchen") }"#, 10.0);
    assert_eq!(place.status, Status::Success, "{}", place.trace());
    let pose = place.robot().pose();
    let bearing = (2.5 - pose.y).atan2(9.5 - pose.x);
    assert!(wrap(bearing - pose.heading).abs() <= 5f64.to_radians() + 0.02, "{pose:?}\n{}", place.trace());
    assert!((pose.position() - start.position()).norm() < 1e-9, "turned on the spot");

    let heading =
        run_tree(FakeRobot::in_two_rooms(Pose::new(2.0, 4.0, -1.0)), "tree main { turn_to(target: 1.57) }", 10.0);
    assert_eq!(heading.status, Status::Success, "{}", heading.trace());
    let robot = heading.robot();
    assert!(wrap(1.57 - robot.pose().heading).abs() <= 5f64.to_radians() + 0.02, "{:?}", robot.pose());
    assert_eq!(robot.velocity(), (0.0, 0.0));
}

#[test]
fn halting_turn_to_stops_the_turn() {
    let source = r#"
tree main {
  fallback {
    timeout(800ms) { turn_to(target: 3.0) }
    wait(2s)
  }
}
"#;
    let mut halt = None;
    let run = run_watching(FakeRobot::in_two_rooms(home()), source, 5.0, |tree, events, robot| {
        if events.iter().any(|e| halts(tree, e, "turn_to")) {
            let (v, w) = robot.velocity();
            halt = Some(Halt { time: robot.time(), commanded: robot.commanded(), v, w });
        }
    });
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let halt = halt.expect("the timeout halted turn_to");
    assert!(halt.w > 1.0, "hardly turning when halted ({} rad/s)", halt.w);
    let robot = run.robot();
    assert_brakes(&robot, halt, &run.trace());
    let heading = robot.pose().heading;
    assert!(wrap(3.0 - heading).abs() > 0.5, "reached the target anyway ({heading})");
}

#[test]
fn stop_succeeds_only_once_the_robot_stands_still() {
    let mut ticks = Vec::new();
    let mut stopped_at = None;
    let moving = FakeRobot::in_two_rooms(home()).moving(1.0, 0.5);
    let run = run_watching(moving, "tree main { stop() }", 5.0, |tree, events, robot| {
        let (v, w) = robot.velocity();
        ticks.push((robot.time(), v, w));
        if events.iter().any(|e| status_at(tree, e, "stop", Status::Success)) {
            stopped_at = Some(robot.time());
        }
    });
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let stopped_at = stopped_at.expect("stop succeeded");
    // 1 m/s at 1 m/s² takes a second to brake.
    assert!((stopped_at - 1.0).abs() < 1e-9, "stop succeeded at {stopped_at} s\n{}", run.trace());
    for &(t, v, w) in &ticks {
        if t < stopped_at {
            assert!(v.abs() >= 0.02 || w.abs() >= 0.05, "still at {t} s but stop went on running");
        } else {
            assert!(v.abs() < 0.02 && w.abs() < 0.05, "succeeded at {t} s moving at ({v}, {w})");
        }
    }

    let standing = run_tree(FakeRobot::in_two_rooms(home()), "tree main { stop() }", 5.0);
    assert_eq!(standing.status, Status::Success);
    assert_eq!(standing.robot().history().len(), 0, "a robot standing still stops at once");
}

// ---------------------------------------------------------------------------------------
// 6–7. approach, follow
// ---------------------------------------------------------------------------------------

/// A tree that binds the person in view as a mission does (`-> ada`: she is the only one)
/// and then does `call` with her: the robot knows people by their tracks, not by the names
/// the world gives them.
fn bind_then(call: &str) -> String {
    format!("tree main {{\n  wait_for_person(timeout: 2s, within: 20m) -> ada\n  {call}\n}}\n")
}

/// The distance from the robot to `name`, whether the robot is in front of them (within
/// `front_angle` of where they face), and how far the robot's heading is off facing them.
fn relative(robot: &FakeRobot, name: &str) -> (f64, f64, f64) {
    let person = robot.person(name).expect("the person");
    let pose = robot.pose();
    let away = pose.position() - person.position;
    let from_their_front = wrap(away.y.atan2(away.x) - person.heading).abs();
    let facing_error = wrap((-away.y).atan2(-away.x) - pose.heading).abs();
    (away.norm(), from_their_front, facing_error)
}

/// The robot knows which way a standing person faces only from the pose network's
/// keypoints (a walker's heading comes from her velocity): the fake camera's keypoints must
/// tell the tracker, or the approaches below could not tell her front from her back.
#[test]
fn the_fake_cameras_keypoints_tell_the_tracker_which_way_a_standing_person_faces() {
    use arbor_skills::perception::Perception;

    let at = p(4.5, 4.5);
    let line_of_sight = (at.y - home().y).atan2(at.x - home().x);
    // α is her facing from the line of sight: 0 shows her back, π her face
    for degrees in [0.0, 45.0, 90.0, 135.0, 180.0, -135.0, -90.0, -45.0, 10.0, 170.0] {
        let alpha = f64::to_radians(degrees);
        let facing = wrap(line_of_sight + alpha);
        let mut robot = FakeRobot::in_two_rooms(home()).with_person("ada", Script::Stand { at, heading: facing });
        let perception = Perception::new();
        for tick in 0..10 {
            robot.advance_to(f64::from(tick) * 0.1);
            perception.update(&robot);
        }
        let people = perception.people();
        assert_eq!(people.len(), 1, "{people:?}");
        let error = wrap(people[0].heading - facing).abs();
        // Seen from behind within ~17° of straight on, both ears show and the face does not:
        // which way she is turned is unknowable, and the estimate is the straight back view.
        let tolerance = if alpha.cos() > 0.0 && alpha.sin().abs() < 0.3 { alpha.abs() + 0.01 } else { 0.05 };
        assert!(error <= tolerance, "facing α = {degrees}°: estimated {error:.3} rad off");
    }

    // Beside or behind the robot, outside the pinhole's 60°, she is detected but shows no
    // keypoints.
    let beside = FakeRobot::in_two_rooms(home()).with_person("ada", Script::Stand { at: p(2.0, 6.0), heading: 0.0 });
    let frame = beside.camera();
    assert_eq!(frame.detections.len(), 1);
    assert!(frame.detections[0].keypoints.iter().all(|k| k[2] == 0.0), "{:?}", frame.detections[0]);
}

#[test]
fn approach_from_the_front_stops_at_the_personal_zone_edge_facing_her() {
    let robot = FakeRobot::in_two_rooms(home()).with_person("ada", Script::Stand { at: p(4.5, 4.0), heading: PI });
    let run = run_tree(robot, &bind_then("approach(person: ada)"), 30.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let robot = run.robot();
    let (distance, angle, facing) = relative(&robot, "ada");
    assert!((distance - 1.2).abs() <= 0.15, "stopped {distance:.3} m from her\n{}", run.trace());
    assert!(angle < 0.3, "stopped {angle:.2} rad off her front");
    assert!(facing < 0.15, "stopped {facing:.3} rad off facing her");
    assert_eq!(robot.person_contact(), None);
    assert_eq!(robot.wall_contact(), None);
}

#[test]
fn approach_from_behind_comes_nearer() {
    let robot = FakeRobot::in_two_rooms(home()).with_person("ada", Script::Stand { at: p(4.5, 4.0), heading: 0.0 });
    let run = run_tree(robot, &bind_then("approach(person: ada)"), 30.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let robot = run.robot();
    let (distance, angle, facing) = relative(&robot, "ada");
    assert!((0.8 - 0.15..=1.0 + 0.15).contains(&distance), "stopped {distance:.3} m behind her\n{}", run.trace());
    assert!(angle > PI - 0.3, "stopped {angle:.2} rad from her front: not behind her");
    assert!(facing < 0.15, "stopped {facing:.3} rad off facing her");
    assert_eq!(robot.person_contact(), None);
}

#[test]
fn approach_from_the_front_comes_round_a_person_facing_away_and_the_formula_is_still_there() {
    let robot = FakeRobot::in_two_rooms(home()).with_person("ada", Script::Stand { at: p(4.5, 4.0), heading: 0.0 });
    let run = run_tree(robot, &bind_then(r#"approach(person: ada, comfort: "formula", from: "front")"#), 40.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let (distance, angle, facing) = relative(&run.robot(), "ada");
    assert!(angle < std::f64::consts::FRAC_PI_4 + 0.35, "stopped {angle:.2} rad from her front\n{}", run.trace());
    // the formula's distance for where it stopped, within the stop's tolerance
    let wanted = arbor_skills::motion::comfort_distance::comfortable_distance(angle);
    assert!((distance - wanted).abs() <= 0.12, "stopped {distance:.3} m from her, wanted {wanted:.3}\n{}", run.trace());
    assert!(facing < 0.15, "stopped {facing:.3} rad off facing her");
    assert!(run.trace().contains("from the fixed formula"), "{}", run.trace());
    assert_eq!(run.robot().person_contact(), None);
}

#[test]
fn approach_to_a_given_distance() {
    let robot = FakeRobot::in_two_rooms(home()).with_person("ada", Script::Stand { at: p(5.0, 4.0), heading: PI });
    let run = run_tree(robot, &bind_then("approach(person: ada, distance: 2m)"), 30.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let (distance, _, facing) = relative(&run.robot(), "ada");
    assert!((distance - 2.0).abs() <= 0.15, "stopped {distance:.3} m from her\n{}", run.trace());
    assert!(facing < 0.15, "stopped {facing:.3} rad off facing her");
}

#[test]
fn approach_fails_when_the_person_is_not_in_view() {
    // Behind the internal wall: the line from home to her crosses it below the gap. After a
    // second of looking (a person in view is tracked from the third frame) there is still
    // nobody to approach.
    let hidden = FakeRobot::in_two_rooms(home()).with_person("ada", Script::Stand { at: p(9.0, 1.5), heading: PI });
    let run = run_tree(hidden, r#"tree main { wait(1s)  approach(person: "") }"#, 5.0);
    assert_eq!(run.status, Status::Failure, "{}", run.trace());
    assert!(run.failures().iter().any(|l| l.contains("the nearest person is not in view")), "{}", run.trace());
    assert!(run.robot().history().iter().all(|s| s.commanded == (0.0, 0.0)));

    // Nobody of that name at all: ada stands in plain view, but nobody has told the robot
    // her name, let alone a "zoe".
    let robot = FakeRobot::in_two_rooms(home()).with_person("ada", Script::Stand { at: p(4.0, 4.0), heading: PI });
    let nobody = run_tree(robot, r#"tree main { wait(1s)  approach(person: "zoe") }"#, 5.0);
    assert_eq!(nobody.status, Status::Failure, "{}", nobody.trace());
    assert!(nobody.failures().iter().any(|l| l.contains(r#""zoe" is not in view"#)), "{}", nobody.trace());
}

/// A 14 × 6 m room; ada walks east along y = 3 from x = 3 at 0.5 m/s; the robot starts
/// 2.2 m behind her and follows at 1.5 m for 15 s.
fn follow_walker() -> Outcome {
    let room = Room::new(14.0, 6.0).grid();
    let walker = Script::Walk { from: p(3.0, 3.0), to: p(12.5, 3.0), speed: 0.5, start: 0.0 };
    let robot = FakeRobot::new(room, vec![place("home", 0.8, 3.0, Some(0.0))], Pose::new(0.8, 3.0, 0.0))
        .with_person("ada", walker);
    run_tree(robot, &bind_then("timeout(15s) { follow(person: ada, distance: 1.5m) }"), 20.0)
}

/// The `id` of the person record bound to `name`.
fn bound_id(run: &Outcome, name: &str) -> String {
    let (_, value) = run.writes.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no `{name}` bound"));
    let record = value.read_lock::<rhai::Map>().expect("a person record");
    record.get("id").expect("an id").to_string()
}

fn gap_to_first_person(s: &Sample) -> f64 {
    (s.people[0] - s.pose.position()).norm()
}

#[test]
fn follow_keeps_behind_a_walker() {
    let run = follow_walker();
    // follow never succeeds: the timeout ends it
    assert_eq!(run.status, Status::Failure, "{}", run.trace());
    assert!(!run.failures().iter().any(|l| l.contains("follow")), "{}", run.trace());
    let robot = run.robot();
    let history = robot.history();
    let caught_up = history.iter().position(|s| gap_to_first_person(s) <= 2.0).expect("the robot caught up with her");
    assert!(history[caught_up].time < 5.0, "caught up only at {} s", history[caught_up].time);
    for s in &history[caught_up..] {
        let d = gap_to_first_person(s);
        assert!((1.0..=3.0).contains(&d), "{d:.2} m from her at {:.2} s\n{}", s.time, run.trace());
        assert!(s.pose.x < s.people[0].x, "not behind her at {:.2} s", s.time);
    }
    let moved = history.last().expect("samples").pose.x - 0.8;
    assert!(moved > 5.0, "followed only {moved:.2} m");
    assert_eq!(robot.person_contact(), None);
    assert_eq!(robot.wall_contact(), None);
}

#[test]
fn follow_keeps_pace_with_a_steady_walker_without_recovering() {
    let run = follow_walker();
    let recoveries: Vec<&String> = run.lines.iter().filter(|l| l.contains("recovery")).collect();
    assert!(recoveries.is_empty(), "{recoveries:#?}\n{}", run.trace());
    let robot = run.robot();
    let history = robot.history();
    let caught_up = history.iter().position(|s| gap_to_first_person(s) <= 2.0).expect("the robot caught up with her");
    let widest = history[caught_up..].iter().map(gap_to_first_person).fold(0.0, f64::max);
    assert!(widest <= 2.5, "fell {widest:.2} m behind her");
}

// ---------------------------------------------------------------------------------------
// 8–10. wait_for_person, guide, passing people
// ---------------------------------------------------------------------------------------

#[test]
fn wait_for_person_binds_whoever_comes_near() {
    let walker = Script::Walk { from: p(5.5, 4.0), to: p(3.2, 4.0), speed: 0.5, start: 0.0 };
    let robot = FakeRobot::in_two_rooms(home()).with_person("bob", walker);
    let mut came_at = None;
    let run = run_watching(robot, "tree main { wait_for_person(within: 2m) -> p }", 20.0, |tree, events, robot| {
        if events.iter().any(|e| status_at(tree, e, "wait_for_person", Status::Success)) {
            came_at = Some(robot.time());
        }
    });
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    // bob is 3.5 m away and walks at 0.5 m/s: within 2 m after 3 s (just 2 m then: by the
    // tracker's estimate he may be within it only at the next tick)
    let came_at = came_at.expect("wait_for_person succeeded");
    assert!((came_at - 3.0).abs() <= 0.1 + 1e-9, "bound at {came_at} s");
    let (name, value) = run.writes.first().expect("a binding");
    assert_eq!(name, "p");
    let record = value.read_lock::<rhai::Map>().expect("a person record").clone();
    let field = |key: &str| record.get(key).cloned().unwrap_or_else(|| panic!("no `{key}` in {record:?}"));
    // the tracker's first track; no face skill has recognised him, so he has no name
    assert_eq!(field("id").to_string(), "track_1");
    assert_eq!(field("name").to_string(), "");
    assert!(!field("known").as_bool().expect("known is a bool"));
    let distance = field("distance").as_float().expect("distance is a number");
    assert!((1.9..=2.0).contains(&distance), "distance {distance}");
    let bearing = field("bearing").as_float().expect("bearing is a number");
    assert!(bearing.abs() < 0.01, "bearing {bearing}");
    let position = field("position").into_array().expect("position is a list");
    assert_eq!(position.len(), 2);
    assert!(record.contains_key("heading"), "{record:?}");
}

#[test]
fn wait_for_person_fails_after_the_timeout_when_nobody_comes() {
    let robot = FakeRobot::in_two_rooms(home()).with_person("bob", Script::Stand { at: p(5.0, 6.5), heading: 0.0 });
    let mut failed_at = None;
    let source = "tree main { wait_for_person(timeout: 3s, within: 2m) -> p }";
    let run = run_watching(robot, source, 20.0, |tree, events, robot| {
        if events.iter().any(|e| status_at(tree, e, "wait_for_person", Status::Failure)) {
            failed_at = Some(robot.time());
        }
    });
    assert_eq!(run.status, Status::Failure, "{}", run.trace());
    assert_eq!(failed_at, Some(3.0), "{}", run.trace());
    assert!(run.failures().iter().any(|l| l.contains("nobody came within 2.0 m")), "{}", run.trace());
    assert!(run.writes.is_empty(), "bound someone: {:?}", run.writes);
}

#[test]
fn guide_waits_for_a_late_follower_and_arrives_with_her() {
    let follower = Script::FollowRobot { from: p(1.2, 4.8), heading: 0.0, start: 5.0, speed: 1.0, gap: 1.0 };
    let robot = FakeRobot::in_two_rooms(home()).with_person("ada", follower);
    let run = run_tree(robot, &bind_then(r#"guide(to: "kitchen", who: ada)"#), 90.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    // the trace names her by the track the binding holds: no face skill has named her
    let id = bound_id(&run, "ada");
    let waiting = format!(r#"log "waiting for \"{id}\"""#);
    let waited = run.lines.iter().find(|l| l.contains(&waiting)).expect("a waiting line");
    assert!(waited.starts_with("t=") && !waited.starts_with("t=0.00s"), "{waited}");
    let robot = run.robot();
    let at = robot.pose().position();
    assert!((at - p(9.5, 2.5)).norm() <= 0.5, "ended at {at:?}\n{}", run.trace());
    let ada = robot.person("ada").expect("ada").position;
    assert!((ada - at).norm() <= 2.0, "ada is {:.2} m behind", (ada - at).norm());
    assert!(ada.x > WALL_X.1, "ada is still in the other room: {ada:?}");
    // The robot did not run off while she stood: it was never more than a little over
    // max_gap ahead of her.
    let farthest = robot.history().iter().map(|s| (s.people[0] - s.pose.position()).norm()).fold(0.0, f64::max);
    assert!(farthest < 3.0, "ran {farthest:.2} m ahead of her");
    assert_eq!(robot.wall_contact(), None);
    assert_eq!(robot.person_contact(), None);
}

#[test]
fn navigate_passes_a_person_standing_in_a_corridor_outside_her_intimate_zone() {
    let corridor = Room::new(10.0, 3.0).grid();
    let places = vec![place("home", 1.0, 1.5, Some(0.0)), place("end", 9.0, 1.5, Some(0.0))];

    let robot = FakeRobot::new(corridor, places, Pose::new(1.0, 1.5, 0.0))
        .with_person("ada", Script::Stand { at: p(5.0, 1.5), heading: PI });
    let run = run_tree(robot, r#"tree main { navigate(to: "end") }"#, 60.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let robot = run.robot();
    let closest = robot.closest_to("ada").expect("ada");
    assert!(closest >= 0.45, "came within {closest:.3} m of her centre\n{}", run.trace());
    assert_eq!(robot.person_contact(), None, "{}", run.trace());
    assert_eq!(robot.wall_contact(), None, "{}", run.trace());
    assert!((robot.pose().position() - p(9.0, 1.5)).norm() <= 0.25);
}

// ---------------------------------------------------------------------------------------
// Replanning and recovery
// ---------------------------------------------------------------------------------------

#[test]
fn the_navigator_replans_when_someone_steps_onto_the_path() {
    use arbor_skills::motion::kit::build_costmap;
    use arbor_skills::motion::navigator::{Goal, NavConfig, NavStatus, Navigator};
    use arbor_skills::robot::Robot as _;

    // An open 10 × 6 m room; ada walks into the middle of the robot's straight line once it
    // is driving and stays there. The periodic replan is off, so only the blocked path can
    // make the navigator plan again.
    let room = Room::new(10.0, 6.0).grid();
    let places = vec![place("home", 1.0, 3.0, Some(0.0))];
    let walk = Script::Walk { from: p(6.0, 5.5), to: p(6.0, 3.0), speed: 1.2, start: 1.0 };
    let mut robot = FakeRobot::new(room.clone(), places, Pose::new(1.0, 3.0, 0.0)).with_person("ada", walk);
    let costmap = build_costmap(&room, &robot.limits()).expect("a costmap");
    let config = NavConfig { replan_period: 1000.0, ..NavConfig::default() };
    let goal = Goal { at: p(9.0, 3.0), heading: None, tolerance: 0.25 };
    let mut navigator = Navigator::new(&costmap, robot.limits(), config, goal);
    let perception = arbor_skills::perception::Perception::new();
    let mut log = Vec::new();
    let mut status = NavStatus::Running;
    for tick in 0..400 {
        robot.advance_to(f64::from(tick) * 0.1);
        perception.update(&robot);
        status = navigator.step(&mut robot, &perception.people(), 0.1);
        log.extend(navigator.take_log());
        if status != NavStatus::Running {
            break;
        }
    }
    assert_eq!(status, NavStatus::Arrived, "{log:#?}");
    assert!(log.iter().any(|l| l == "replanned: a person stands on the path"), "{log:#?}");
    assert!(robot.closest_to("ada").expect("ada") >= 0.45, "{log:#?}");
    assert_eq!(robot.person_contact(), None);
    assert_eq!(robot.wall_contact(), None);
}

#[test]
fn navigate_recovers_in_turn_then_fails_with_the_reason_when_a_person_blocks_the_only_way() {
    // A corridor too narrow to pass ada without entering her intimate zone: the robot
    // waits, rotates, backs up, waits … and gives up after six recoveries.
    let corridor = Room::new(12.0, 1.6).grid();
    let places = vec![place("home", 1.0, 0.8, Some(0.0)), place("end", 11.0, 0.8, None)];
    let robot = FakeRobot::new(corridor, places, Pose::new(1.0, 0.8, 0.0))
        .with_person("ada", Script::Stand { at: p(6.0, 0.8), heading: PI });
    let run = run_tree(robot, r#"tree main { navigate(to: "end") }"#, 200.0);
    assert_eq!(run.status, Status::Failure, "{}", run.trace());
    let recoveries: Vec<&String> = run.lines.iter().filter(|l| l.contains("log \"recovery")).collect();
    assert_eq!(recoveries.len(), 6, "{}", run.trace());
    for (line, kind) in recoveries.iter().zip(["rotate", "back up", "wait", "rotate", "back up", "wait"]) {
        assert!(line.contains(&format!(": {kind} (")), "{line}");
    }
    let failure = run.failures().join("\n");
    assert!(failure.contains("cannot reach \"end\": stuck:") && failure.contains("after 6 recoveries"), "{failure}");
    // she never moves, so her blocking the path is one reason to replan, not one per tick
    let replans = run.lines.iter().filter(|l| l.contains("replanned: a person stands on the path")).count();
    assert!(replans <= 1, "{replans} replans for the same blocker\n{}", run.trace());
    let robot = run.robot();
    assert!(robot.closest_to("ada").expect("ada") >= 0.45, "{}", run.trace());
    assert_eq!(robot.person_contact(), None);
    assert_eq!(robot.wall_contact(), None);
    assert_eq!(robot.velocity(), (0.0, 0.0), "the robot stands after giving up");
}

#[test]
fn a_robot_that_starts_too_close_to_a_wall_backs_out_and_drives_on() {
    // 0.35 m from the wall's surface, facing it: inside the inflation, where the local
    // planner admits no rollout, so the navigator first heads for the nearest free cell.
    let room = Room::new(10.0, 6.0).grid();
    let places = vec![place("home", 0.45, 3.0, None), place("end", 5.0, 3.0, None)];
    let robot = FakeRobot::new(room, places, Pose::new(0.45, 3.0, PI));
    let run = run_tree(robot, r#"tree main { navigate(to: "end") }"#, 30.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    assert!(!run.lines.iter().any(|l| l.contains("recovery")), "{}", run.trace());
    assert!(run.robot().time() < 12.0, "took {} s\n{}", run.robot().time(), run.trace());
    assert_eq!(run.robot().wall_contact(), None);
}
