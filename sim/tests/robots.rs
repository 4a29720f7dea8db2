//! Worlds of several robots (`robots:`): the loader's names and refusals, each robot's
//! sensors meeting the others, people keeping clear of every robot, events that name the
//! robot, and a first robot that draws exactly what it drew alone.

mod support;
use support::room;

use arbor_sim::geometry::{Point2, Pose};
use arbor_sim::load::parse_world;
use arbor_sim::rng::hash_name;
use arbor_sim::scenario::{Behaviour, Command, PersonSpec, RobotSpec, Scenario};
use arbor_sim::state::Event;
use arbor_sim::World;
use std::path::Path;

fn diagnostics(text: &str) -> Vec<(String, String, Option<String>)> {
    match parse_world(text, Path::new("world.yaml")) {
        Ok(_) => Vec::new(),
        Err(err) => err.diagnostics.into_iter().map(|d| (d.path, d.message, d.hint)).collect(),
    }
}

#[test]
fn a_world_of_robot_names_its_one_robot_robot() {
    let world = parse_world("size: [10, 10]", Path::new("world.yaml")).expect("loads");
    assert_eq!(world.robot.name, "robot");
    assert!(world.other_robots.is_empty());
    assert_eq!(world.robot_count(), 1);
}

#[test]
fn robots_load_in_order_with_their_own_fields() {
    let text = "size: [12, 8]\nrobots:\n  - name: stool\n    start: {at: [2, 4]}\n  - name: chair\n    start: {at: [10, 4], heading: 180}\n    max_speed: 0.5\n";
    let world = parse_world(text, Path::new("world.yaml")).expect("loads");
    let names: Vec<&str> = world.robots().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["stool", "chair"]);
    assert_eq!(world.robot.start, Pose::new(2.0, 4.0, 0.0));
    assert_eq!(world.other_robots[0].max_speed, 0.5);
    assert!((world.other_robots[0].start.heading - std::f64::consts::PI).abs() < 1e-12);
    assert_eq!(world.robot_index("chair"), Some(1));
}

#[test]
fn both_robot_and_robots_is_a_located_error() {
    let text = "size: [10, 10]\nrobot:\n  start: {at: [2, 2]}\nrobots:\n  - name: stool\n    start: {at: [5, 5]}\n";
    assert_eq!(
        diagnostics(text),
        [(
            "robots".to_string(),
            "a world gives either `robot` or `robots`, not both".to_string(),
            Some("move the `robot:` fields into an entry of `robots:` with a `name`".to_string())
        )]
    );
}

#[test]
fn duplicate_and_empty_robot_names_are_reported_together() {
    let text = "size: [10, 10]\nrobots:\n  - name: stool\n    start: {at: [2, 2]}\n  - name: stool\n    start: {at: [5, 5]}\n  - name: \"\"\n    start: {at: [8, 8]}\n";
    assert_eq!(
        diagnostics(text),
        [
            (
                "robots[1].name".to_string(),
                "two robots are called `stool`".to_string(),
                Some("the first is `robots[0]`".to_string())
            ),
            ("robots[2].name".to_string(), "a name cannot be empty".to_string(), None),
        ]
    );
}

#[test]
fn robots_on_top_of_each_other_are_refused() {
    let text = "size: [10, 10]\nrobots:\n  - name: stool\n  - name: chair\n";
    let found = diagnostics(text);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].1, "the robot `chair` starts on top of the robot `stool`");
}

#[test]
fn an_unknown_field_of_a_robot_is_named_with_a_suggestion() {
    let text = "size: [10, 10]\nrobots:\n  - name: stool\n    max_sped: 2\n";
    let found = diagnostics(text);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].1, "unknown field `max_sped`");
    assert_eq!(found[0].2.as_deref(), Some("did you mean `max_speed`?"));
}

/// The room with a second robot `chair` at `at`, facing -x (the first robot, at (5, 5)
/// facing +x, when it stands ahead of it).
fn with_chair(scenario: Scenario, at: Point2<f64>) -> Scenario {
    with_chair_facing(scenario, at, std::f64::consts::PI)
}

fn with_chair_facing(mut scenario: Scenario, at: Point2<f64>, heading: f64) -> Scenario {
    scenario.other_robots.push(RobotSpec {
        name: "chair".into(),
        start: Pose { position: at, heading },
        ..RobotSpec::default()
    });
    scenario
}

/// The range of the scan's ray straight ahead.
fn ahead(scan: &arbor_sim::sensors::scan::Scan) -> f32 {
    let middle = scan.ranges.len() / 2;
    assert!(scan.angle(middle).abs() < 1e-9, "the middle ray looks ahead");
    scan.ranges[middle]
}

#[test]
fn each_robots_laser_sees_the_other() {
    // the first robot at (5, 5) facing +x, the chair 3 m ahead; both 0.3 m in radius;
    // rapier's ray queries see bodies once a step has placed them
    let mut world = World::new(with_chair(room(), Point2::new(8.0, 5.0)));
    world.step();
    let first = ahead(&world.scan_of(0));
    let second = ahead(&world.scan_of(1));
    assert!((first - 2.7).abs() < 0.05, "the first robot sees the chair at {first} m");
    assert!((second - 2.7).abs() < 0.05, "the chair sees the first robot at {second} m");
    // alone, the first robot sees nothing within its 8 m ahead (the wall is 14.9 m away)
    let mut alone = World::new(room());
    alone.step();
    assert!(ahead(&alone.scan()).is_infinite());
}

#[test]
fn each_robots_depth_grid_holds_the_other() {
    let world = World::new(with_chair(room(), Point2::new(6.2, 5.0)));
    let grid = world.local_grid_of(0);
    let tall = grid.heights.iter().filter(|h| **h > 1.0).count();
    let alone = World::new(room()).local_grid();
    assert_eq!(alone.heights.iter().filter(|h| **h > 1.0).count(), 0, "an empty room has nothing tall ahead");
    assert!(tall > 20, "only {tall} cells show the chair");
}

#[test]
fn a_second_robot_far_away_changes_nothing_the_first_senses() {
    // the chair 13 m behind the first robot: beyond its scan's 8 m and out of its camera
    let mut alone = World::new(room());
    let mut pair = World::new(with_chair(room(), Point2::new(18.0, 8.5)));
    for world in [&mut alone, &mut pair] {
        world.apply(&Command::Drive { v: -0.2, w: 0.1 });
        world.run_for(2.0);
    }
    assert_eq!(alone.robot(), pair.robot());
    assert_eq!(alone.scan(), pair.scan());
    assert_eq!(alone.joint_reading(), pair.joint_reading());
    assert_eq!(alone.local_grid(), pair.local_grid());
    // and the chair draws noise of its own
    assert_ne!(pair.joint_reading_of(1), pair.joint_reading_of(0));
}

/// Cara walks from (1, 5.02) to (9, 5) in a room whose first robot stands aside at
/// (5, 8), and the chair stands on her line at (5, 5), its arm pointing on along it.
fn crossing_the_chair(ignore: bool) -> Scenario {
    let mut scenario = room();
    scenario.robot.start = Pose::new(5.0, 8.0, 0.0);
    scenario.people_ignore_robot = ignore;
    scenario.people.push(PersonSpec {
        name: "cara".into(),
        height: 1.7,
        radius: 0.3,
        face_seed: hash_name("cara"),
        start: Pose::new(1.0, 5.02, 0.0),
        appear: 0.0,
        leave: None,
        speed: 1.2,
        behaviour: Behaviour::Waypoints {
            points: vec![Point2::new(9.0, 5.0)],
            repeat: false,
            pause: 0.0,
            leave_at_end: false,
        },
        speech: vec![],
        touch: None,
        follows: None,
    });
    with_chair_facing(scenario, Point2::new(5.0, 5.0), 0.0)
}

/// The closest cara came to the chair, and the events about the chair.
fn walk_past_the_chair(scenario: Scenario) -> (f64, Vec<String>) {
    let mut world = World::new(scenario);
    let mut closest = f64::MAX;
    for _ in 0..600 {
        world.step();
        let chair = world.robot_at(1).expect("the chair").pose.position;
        closest = closest.min((world.people()[0].position - chair).norm());
    }
    let lines = world.events().iter().filter(|e| e.robot == 1).map(|e| world.event_line(e)).collect();
    (closest, lines)
}

#[test]
fn people_keep_clear_of_a_second_robot() {
    let (closest, lines) = walk_past_the_chair(crossing_the_chair(false));
    assert!(closest > 0.6, "came within {closest} m of the chair's centre");
    assert!(lines.is_empty(), "{lines:?}");
}

#[test]
fn people_who_ignore_robots_walk_into_the_second_and_the_event_names_it() {
    let (closest, lines) = walk_past_the_chair(crossing_the_chair(true));
    assert!(closest < 0.6, "kept {closest} m from the chair");
    assert!(lines.iter().any(|l| l.ends_with("cara touches robot chair's body")), "{lines:?}");
}

#[test]
fn people_hear_whichever_robot_speaks_within_its_earshot() {
    let mut scenario = with_chair(room(), Point2::new(15.0, 5.0));
    scenario.robot.earshot = 2.0;
    let mut dora = PersonSpec {
        name: "dora".into(),
        height: 1.7,
        radius: 0.3,
        face_seed: hash_name("dora"),
        start: Pose::new(14.0, 5.0, 0.0),
        appear: 0.0,
        leave: None,
        speed: 1.2,
        behaviour: Behaviour::Stand { facing: arbor_sim::scenario::Facing::Robot },
        speech: vec![],
        touch: None,
        follows: None,
    };
    dora.speech.push(arbor_sim::scenario::Speech {
        when: arbor_sim::scenario::SpeechTrigger::RobotSaid("hello".into()),
        text: "Hi chair".into(),
        repeat: false,
        then: None,
    });
    scenario.people.push(dora);
    let answers = |speaker: usize| {
        let mut world = World::new(scenario.clone());
        world.step();
        world.apply_to(speaker, &Command::Say("Hello there".into()));
        world.run_for(2.0);
        world.events().iter().filter(|e| matches!(e.event, Event::Said { .. })).count()
    };
    // the first robot, 9 m away with a 2 m earshot, is not heard; the chair, 1 m away, is
    assert_eq!(answers(0), 0);
    assert_eq!(answers(1), 1);
}

#[test]
fn a_robots_words_name_it_in_a_world_of_several() {
    let mut world = World::new(with_chair(room(), Point2::new(15.0, 5.0)));
    world.apply_to(1, &Command::Say("Hello".into()));
    world.apply(&Command::Say("Hi".into()));
    let lines: Vec<String> = world.events().iter().map(|e| world.event_line(e)).collect();
    assert_eq!(lines, ["t=0.00s  robot chair says \"Hello\"", "t=0.00s  robot robot says \"Hi\""]);
    let mut alone = World::new(room());
    alone.apply(&Command::Say("Hi".into()));
    assert_eq!(alone.event_line(&alone.events()[0]), "t=0.00s  robot says \"Hi\"");
}

#[test]
fn robots_collide_and_the_bump_names_the_robot() {
    // the chair drives at the first robot, 2 m ahead of it, and is stopped by it
    let mut world = World::new(with_chair(room(), Point2::new(7.0, 5.0)));
    world.apply_to(1, &Command::Drive { v: 1.0, w: 0.0 });
    world.run_for(4.0);
    let chair = world.robot_at(1).expect("the chair").pose.position;
    let first = world.robot().pose.position;
    assert!((chair - first).norm() > 0.55, "the chair drove into the first robot: {chair:?}, {first:?}");
    let bumps: Vec<String> =
        world.events().iter().filter(|e| e.event == Event::Bumped).map(|e| world.event_line(e)).collect();
    assert!(bumps.iter().any(|l| l.ends_with("robot chair bumps into a wall, an obstacle or a robot")), "{bumps:?}");
}

/// A person standing 4 m ahead of the first robot, facing it.
fn ahead_of_the_first(scenario: Scenario) -> Scenario {
    let mut scenario = scenario;
    scenario.people.push(PersonSpec {
        name: "eve".into(),
        height: 1.7,
        radius: 0.3,
        face_seed: hash_name("eve"),
        start: Pose::new(9.0, 5.0, std::f64::consts::PI),
        appear: 0.0,
        leave: None,
        speed: 1.2,
        behaviour: Behaviour::Stand { facing: arbor_sim::scenario::Facing::Robot },
        speech: vec![],
        touch: None,
        follows: None,
    });
    scenario
}

/// How many of the person's keypoints the first robot's camera finds.
fn keypoints_seen(scenario: Scenario) -> usize {
    let mut world = World::new(scenario);
    world.step();
    let frame = world.camera_of(0);
    frame.people.iter().map(|p| p.keypoints.iter().filter(|k| k[2] > 0.0).count()).sum()
}

#[test]
fn another_robot_hides_what_is_behind_it_below_its_height() {
    let open = keypoints_seen(ahead_of_the_first(room()));
    let behind_the_chair = keypoints_seen(ahead_of_the_first(with_chair(room(), Point2::new(6.5, 5.0))));
    assert!(open >= 12, "only {open} keypoints in the open");
    // the chair, 1.2 m tall like its camera, hides her legs and hips but not her head
    assert!(behind_the_chair < open, "{behind_the_chair} of {open} keypoints behind the chair");
    assert!(behind_the_chair > 0, "the chair hides all of her");
}
