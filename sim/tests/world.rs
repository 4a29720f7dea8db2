//! The world, stepped: robot motion and limits, people's behaviours and speech, touches,
//! the range scan, the depth grid, the occupancy grid and replay.

mod support;
use support::room;

use arbor_sim::geometry::{Point2, Pose, Vector2};
use arbor_sim::rng::hash_name;
use arbor_sim::scenario::{
    ArmSweep, Behaviour, Command, Facing, Interaction, LinkSpec, Obstacle, PersonSpec, Scenario, Shape, Speech,
    SpeechTrigger, TimedCommand, Touch, TouchKind, Wall,
};
use arbor_sim::sensors::grid::ARM_HEIGHT;
use arbor_sim::state::{BodyPart, Event};
use arbor_sim::World;

fn person(name: &str, at: (f64, f64), behaviour: Behaviour) -> PersonSpec {
    PersonSpec {
        name: name.into(),
        height: 1.7,
        radius: 0.3,
        face_seed: hash_name(name),
        start: Pose::new(at.0, at.1, 0.0),
        appear: 0.0,
        leave: None,
        speed: 1.2,
        behaviour,
        speech: vec![],
        touch: None,
        follows: None,
    }
}

fn stand() -> Behaviour {
    Behaviour::Stand { facing: Facing::Robot }
}

fn events(world: &World) -> Vec<String> {
    world.events().iter().map(|e| world.event_line(e)).collect()
}

#[test]
fn the_robot_accelerates_within_its_limits_and_drives_straight() {
    let mut world = World::new(room());
    world.apply(&Command::Drive { v: 0.5, w: 0.0 });
    world.run_for(3.0);
    let pose = world.robot().pose;
    // Accelerating at 1 m/s² to 0.5 m/s takes 0.5 s and 0.125 m; then 2.5 s at 0.5 m/s.
    let expected = 5.0 + 0.125 + 0.5 * 2.5;
    assert!((pose.position.x - expected).abs() < 0.02, "x = {}", pose.position.x);
    assert!((pose.position.y - 5.0).abs() < 1e-3);
    assert!(pose.heading.abs() < 1e-3);
    assert!((world.robot().speed - 0.5).abs() < 1e-9);
}

#[test]
fn the_robot_turns_on_the_spot_and_commands_are_clamped() {
    let mut world = World::new(room());
    world.apply(&Command::Drive { v: 0.0, w: 10.0 });
    world.run_for(1.0);
    // Clamped to 1.5 rad/s, reached after 0.5 s at 3 rad/s²: 0.375 + 0.75 rad.
    assert!((world.robot().pose.heading - 1.125).abs() < 0.02, "{}", world.robot().pose.heading);
    assert!((world.robot().pose.position - Point2::new(5.0, 5.0)).norm() < 0.01);
    world.apply(&Command::Stop);
    world.run_for(1.0);
    assert_eq!(world.robot().turn_rate, 0.0);
}

#[test]
fn walls_stop_the_robot_and_the_bump_is_an_event() {
    let mut world = World::new(room());
    world.apply(&Command::Drive { v: 1.0, w: 0.0 });
    world.run_for(20.0);
    let x = world.robot().pose.position.x;
    // The wall's inner face is at 19.9; the robot's radius is 0.3.
    assert!(x < 19.9 - 0.3 + 0.02 && x > 19.3, "x = {x}");
    assert_eq!(world.events().iter().filter(|e| e.event == Event::Bumped).count(), 1);
}

#[test]
fn people_appear_walk_their_waypoints_and_leave_on_time() {
    let mut scenario = room();
    let mut walker = person(
        "ana",
        (2.0, 2.0),
        Behaviour::Waypoints {
            points: vec![Point2::new(10.0, 2.0), Point2::new(10.0, 8.0)],
            repeat: false,
            pause: 0.0,
            leave_at_end: false,
        },
    );
    walker.appear = 1.0;
    walker.leave = Some(30.0);
    scenario.people.push(walker);
    let mut world = World::new(scenario);
    world.run_for(0.5);
    assert!(!world.people()[0].present());
    world.run_for(25.0);
    let ana = &world.people()[0];
    assert!((ana.position - Point2::new(10.0, 8.0)).norm() < 0.3, "{:?}", ana.position);
    world.run_for(5.0);
    assert!(!world.people()[0].present());
    assert_eq!(events(&world), ["t=1.00s  ana appears at (2.00, 2.00)", "t=30.00s  ana leaves"]);
}

#[test]
fn a_person_goes_to_a_place_and_walks_at_their_speed() {
    let mut scenario = room();
    let place = scenario.places[0].at;
    scenario.people.push(person("ben", (2.0, 8.0), Behaviour::GoTo { place: "cafe".into(), at: place }));
    let mut world = World::new(scenario);
    world.run_for(4.0);
    let speed = world.people()[0].velocity.norm();
    assert!(speed > 1.0 && speed < 1.2 * 1.3, "speed {speed}");
    world.run_for(16.0);
    assert!((world.people()[0].position - place).norm() < 0.3);
    assert!(world.people()[0].velocity.norm() < 0.1);
}

#[test]
fn people_steer_around_the_robot_instead_of_through_it() {
    let mut scenario = room();
    scenario.people.push(person(
        "cara",
        (1.0, 5.02),
        Behaviour::Waypoints { points: vec![Point2::new(9.0, 5.0)], repeat: false, pause: 0.0, leave_at_end: false },
    ));
    let mut world = World::new(scenario);
    let mut closest = f64::MAX;
    for _ in 0..600 {
        world.step();
        closest = closest.min((world.people()[0].position - world.robot().pose.position).norm());
    }
    assert!(closest > 0.6, "came within {closest} m of the robot's centre");
    let end = world.people()[0].position;
    assert!((end - Point2::new(9.0, 5.0)).norm() < 0.3, "ended at {end:?}");
}

#[test]
fn speech_follows_times_distances_and_the_robots_words() {
    let mut scenario = room();
    let mut talker = person("dora", (8.0, 5.0), stand());
    talker.speech = vec![
        Speech { text: "Good morning".into(), when: SpeechTrigger::At(1.0), repeat: false, then: None },
        Speech { text: "Is anyone there?".into(), when: SpeechTrigger::After(2.0), repeat: false, then: None },
        Speech {
            text: "Where are the toilets?".into(),
            when: SpeechTrigger::RobotSaid("hello".into()),
            repeat: false,
            then: None,
        },
    ];
    let mut far = person("eli", (18.0, 9.0), stand());
    far.speech =
        vec![Speech { text: "Hi robot".into(), when: SpeechTrigger::RobotWithin(2.0), repeat: false, then: None }];
    scenario.people = vec![talker, far];
    let mut world = World::new(scenario);
    world.run_for(5.0);
    world.apply(&Command::Say("Hello, how can I help?".into()));
    world.run_for(2.0);
    assert_eq!(
        events(&world)[2..],
        [
            "t=1.00s  dora says \"Good morning\"",
            "t=3.00s  dora says \"Is anyone there?\"",
            "t=5.00s  robot says \"Hello, how can I help?\"",
            "t=5.60s  dora says \"Where are the toilets?\"",
        ]
    );
    // Eli is 13 m away: out of earshot, and the robot is not within 2 m of him.
    let heard: Vec<&str> = world.heard_since(0).map(|u| u.text.as_str()).collect();
    assert_eq!(heard, ["Good morning", "Is anyone there?", "Where are the toilets?"]);
    let first = world.heard_since(0).next().expect("heard");
    assert_eq!(first.speaker, "dora");
    assert!((first.distance - 3.0).abs() < 0.05 && first.bearing.abs() < 0.05);
    assert_eq!(world.heard_since(first.step).count(), 2);
    // Eli answers the robot only within earshot: he did not hear "Hello" from 13 m.
    assert!(!world.events().iter().any(|e| matches!(&e.event, Event::Said { person: 1, .. })));
    // Drive up to Eli (at bearing atan2(4, 13) from the robot): he speaks once the robot
    // comes within 2 m, and not before.
    let bearing = (4.0f64).atan2(13.0);
    // Turn slowly, so that braking the turn (at 3 rad/s²) overshoots by under a degree.
    world.apply(&Command::Drive { v: 0.0, w: 0.3 });
    while sim_heading(&world) < bearing - 0.015 {
        world.step();
    }
    world.apply(&Command::Drive { v: 1.0, w: 0.0 });
    let mut spoke_at = None;
    for _ in 0..1000 {
        world.step();
        if world.events().iter().any(|e| matches!(&e.event, Event::Said { person: 1, .. })) {
            spoke_at = Some((world.people()[1].position - world.robot().pose.position).norm());
            break;
        }
    }
    let d = spoke_at.expect("eli spoke");
    assert!(d <= 2.0 && d > 1.9, "spoke at {d} m");
}

fn sim_heading(world: &World) -> f64 {
    world.robot().pose.heading
}

#[test]
fn a_touch_reaches_the_arm_and_the_joint_feels_it() {
    let mut scenario = room();
    let mut toucher = person("fay", (8.0, 3.0), stand());
    toucher.touch = Some(Touch { at: 1.0, kind: TouchKind::Touch, link: None });
    scenario.people.push(toucher);
    let mut world = World::new(scenario);
    let mut max_torque: f64 = 0.0;
    for _ in 0..(15 * 50) {
        world.step();
        if world.contacts().contains(&(0, BodyPart::Arm)) {
            max_torque = max_torque.max(world.robot().arm[0].torque.abs());
        }
    }
    let lines = events(&world);
    assert!(lines.iter().any(|l| l.ends_with("fay touches the robot's arm")), "{lines:?}");
    assert!(lines.iter().any(|l| l.ends_with("fay lets go of the robot's arm")), "{lines:?}");
    assert!(max_torque > 1.0, "the arm held against the push: {max_torque} N·m");
    // After the touch she walks back where she came from.
    assert!((world.people()[0].position - Point2::new(8.0, 3.0)).norm() < 0.5);
}

/// The arm of issue 19: three links from the shoulder.
fn three_links() -> Vec<LinkSpec> {
    [0.3, 0.25, 0.2].iter().map(|&length| LinkSpec { length, mass: 1.0, ..LinkSpec::default() }).collect()
}

#[test]
fn a_hand_on_one_link_of_three_pushes_the_arm_off_its_pose() {
    // the same world with and without a person reaching for the middle link: the pushed
    // arm leaves its pose, and its motors work against the push
    let run = |touch: bool| {
        let mut scenario = room();
        scenario.robot.arm.links = three_links();
        let mut toucher = person("fay", (8.0, 3.0), stand());
        if touch {
            toucher.touch = Some(Touch { at: 1.0, kind: TouchKind::Touch, link: Some(1) });
        }
        scenario.people.push(toucher);
        let mut world = World::new(scenario);
        let (mut moved, mut torque, mut touched): (f64, f64, bool) = (0.0, 0.0, false);
        for _ in 0..(15 * 50) {
            world.step();
            let arm = &world.robot().arm;
            assert_eq!((arm.len(), world.robot().arm_points.len()), (3, 4));
            if world.contacts().contains(&(0, BodyPart::Arm)) {
                if !touched {
                    // the reaching arm shows in the depth grid, at about shoulder height
                    let grid = world.local_grid();
                    let reach = (0.8 * 1.7) as f32;
                    assert!(grid.heights.iter().any(|h| (h - reach).abs() < 1e-3), "the reaching arm is seen");
                }
                touched = true;
                moved = moved.max(arm.iter().map(|j| j.angle.abs()).fold(0.0, f64::max));
                torque = torque.max(arm.iter().map(|j| j.torque.abs()).fold(0.0, f64::max));
            }
        }
        (touched, moved, torque, events(&world))
    };
    let (touched, moved, torque, lines) = run(true);
    assert!(touched && lines.iter().any(|l| l.ends_with("fay touches the robot's arm")), "{lines:?}");
    assert!(moved > 0.01, "the pushed arm left its pose: {moved} rad");
    assert!(torque > 0.5, "its motors pushed back: {torque} N·m");
    let (touched, ..) = run(false);
    assert!(!touched);
}

#[test]
fn a_feint_comes_close_and_turns_back_without_touching() {
    let mut scenario = room();
    let mut feinter = person("gus", (8.0, 3.0), stand());
    feinter.touch = Some(Touch { at: 1.0, kind: TouchKind::Feint, link: None });
    scenario.people.push(feinter);
    let mut world = World::new(scenario);
    let mut closest = f64::MAX;
    for _ in 0..(15 * 50) {
        world.step();
        closest = closest.min((world.people()[0].position - world.robot().arm_tip()).norm());
    }
    assert!(!events(&world).iter().any(|l| l.contains("touches")), "{:?}", events(&world));
    assert_eq!(events(&world).iter().filter(|l| l.ends_with("gus reaches for the arm and turns back")).count(), 1);
    assert!(closest < 1.5, "came within {closest} m of the arm");
    assert!((world.people()[0].position - Point2::new(8.0, 3.0)).norm() < 0.5);
}

#[test]
fn the_arm_follows_commands_and_sweeps() {
    let mut scenario = room();
    scenario.commands = vec![
        TimedCommand { at: 0.0, command: Command::ArmTo { angles: vec![0.5], pace: 1.0 } },
        TimedCommand { at: 2.0, command: Command::ArmSweep(ArmSweep { from: -0.4, to: 0.4, period: 2.0 }) },
    ];
    let mut world = World::new(scenario);
    world.record(2.0, 0.1);
    assert!((world.robot().arm[0].angle - 0.5).abs() < 0.01);
    let base = world.robot().arm_base();
    let tip = world.robot().arm_tip();
    assert!(((tip - base).norm() - 0.6).abs() < 1e-9);
    let mut angles = Vec::new();
    for _ in 0..200 {
        world.apply_due_commands();
        world.step();
        angles.push(world.robot().arm[0].angle);
    }
    let lo = angles.iter().copied().fold(f64::MAX, f64::min);
    let hi = angles.iter().copied().fold(f64::MIN, f64::max);
    assert!(lo < -0.3 && hi > 0.3, "{lo}..{hi}");
}

/// Where a person ends up and where they passed, in the robot's frame.
fn act_out(scenario_kind: Interaction, seconds: f64) -> (Vec<Vector2<f64>>, f64) {
    let mut scenario = room();
    scenario.size = Vector2::new(30.0, 20.0);
    scenario.walls.clear();
    scenario.robot.start = Pose::new(10.0, 10.0, 0.0);
    scenario.people.push(person("hal", (0.0, 0.0), Behaviour::Interaction { scenario: scenario_kind, distance: 5.0 }));
    let mut world = World::new(scenario);
    let robot = world.robot().pose;
    let mut path = Vec::new();
    for _ in 0..(seconds * 50.0) as usize {
        world.step();
        path.push(robot.to_local(world.people()[0].position));
    }
    let p = &world.people()[0];
    let to_robot = (robot.position.y - p.position.y).atan2(robot.position.x - p.position.x);
    let facing_error = stdx::angle::wrap(p.face_heading - to_robot).abs();
    assert_eq!(p.interaction, Some(scenario_kind));
    (path, facing_error)
}

#[test]
fn the_nine_interaction_scenarios_play_out_around_the_robot() {
    let (path, _) = act_out(Interaction::CrossLeft, 12.0);
    assert!(path[0].y < -4.0 && path.last().unwrap().y > 4.0, "right to left");
    assert!(path.iter().all(|p| p.x > 2.0), "in front of the robot");
    let (path, _) = act_out(Interaction::CrossRight, 12.0);
    assert!(path[0].y > 4.0 && path.last().unwrap().y < -4.0, "left to right");
    let (path, facing) = act_out(Interaction::Meet, 10.0);
    let end = path.last().unwrap();
    // At Hall's personal-zone edge (1.2 m), within the arrival tolerance of 0.25 m.
    assert!(end.norm() < 1.5 && end.x > 1.0, "stops in front: {end:?}");
    assert!(facing < 0.2, "looks at the robot");
    let (path, _) = act_out(Interaction::Leave, 8.0);
    assert!(path.last().unwrap().x > path[0].x + 4.0, "walks away");
    let (path, _) = act_out(Interaction::AvoidLeft, 12.0);
    let beside = path.iter().min_by(|a, b| a.x.abs().total_cmp(&b.x.abs())).unwrap();
    assert!(beside.y > 0.7, "passes on the robot's left: {beside:?}");
    assert!(path.last().unwrap().x < -1.0);
    let (path, _) = act_out(Interaction::AvoidRight, 12.0);
    let beside = path.iter().min_by(|a, b| a.x.abs().total_cmp(&b.x.abs())).unwrap();
    assert!(beside.y < -0.7, "passes on the robot's right: {beside:?}");
    let (path, facing) = act_out(Interaction::TowardsLeft, 10.0);
    let end = path.last().unwrap();
    assert!(end.y > 0.6 && end.x.abs() < 0.8, "ends at the robot's left side: {end:?}");
    assert!(facing < 0.3, "{facing} at {end:?}");
    let (path, _) = act_out(Interaction::TowardsRight, 10.0);
    let end = path.last().unwrap();
    assert!(end.y < -0.6 && end.x.abs() < 0.8, "ends at the robot's right side: {end:?}");
    let (path, facing) = act_out(Interaction::Stand, 5.0);
    assert!((path[0] - *path.last().unwrap()).norm() < 0.1, "stays put");
    assert!(facing < 0.2);
}

#[test]
fn people_acting_out_one_scenario_start_from_other_bearings_on_other_feet() {
    let mut scenario = room();
    scenario.size = Vector2::new(30.0, 20.0);
    scenario.walls.clear();
    scenario.robot.start = Pose::new(10.0, 10.0, 0.0);
    for name in ["hal", "ida", "jo", "kim"] {
        scenario.people.push(person(
            name,
            (0.0, 0.0),
            Behaviour::Interaction { scenario: Interaction::Meet, distance: 8.0 },
        ));
    }
    let world = World::new(scenario);
    let robot = world.robot().pose;
    let bearings: Vec<f64> = world
        .people()
        .iter()
        .map(|p| {
            let local = robot.to_local(p.position);
            local.y.atan2(local.x)
        })
        .collect();
    let phases: Vec<f64> = world.people().iter().map(|p| p.gait_phase).collect();
    for i in 0..bearings.len() {
        // within the 5° and the 0.3 m of lateral offset at 8 m the simulator varies by
        assert!(bearings[i].abs() < 5f64.to_radians() + (0.3f64 / 8.0).atan() + 1e-9, "{bearings:?}");
        assert!((0.0..1.0).contains(&phases[i]), "{phases:?}");
        for j in 0..i {
            assert!((bearings[i] - bearings[j]).abs() > 1e-6, "{bearings:?}");
            assert!((phases[i] - phases[j]).abs() > 1e-6, "{phases:?}");
        }
    }
}

#[test]
fn the_scan_sees_walls_and_people_at_their_distances() {
    let mut scenario = room();
    scenario.robot.scan.noise = 0.0;
    scenario.people.push(person("ivy", (5.0, 7.0), stand()));
    let world = {
        let mut w = World::new(scenario);
        w.step();
        w
    };
    let scan = world.scan();
    assert_eq!(scan.ranges.len(), 181);
    let ray = |bearing: f64| {
        let i = ((bearing - scan.angle_min) / scan.angle_increment).round() as usize;
        scan.ranges[i]
    };
    // Ahead: the wall's inner face at x = 19.9, 14.9 m away — beyond the 8 m range.
    assert_eq!(ray(0.0), f32::INFINITY);
    // Right (−90°): the wall's face at y = 0.1, 4.9 m away.
    assert!((ray(-std::f64::consts::FRAC_PI_2) - 4.9).abs() < 0.01);
    // Left (+90°): Ivy's body, 2 m away minus her radius.
    assert!((ray(std::f64::consts::FRAC_PI_2) - 1.7).abs() < 0.01);
    let (d, bearing) = scan.closest().expect("a return");
    assert!((d - 1.7).abs() < 0.01 && (bearing - std::f64::consts::FRAC_PI_2).abs() < 0.05);
}

#[test]
fn scan_noise_is_seeded_by_step() {
    let mut world = World::new(room());
    world.step();
    let a = world.scan();
    assert_eq!(a, world.scan(), "same step, same reading");
    world.step();
    assert_ne!(a.ranges, world.scan().ranges, "the next step draws new noise");
}

#[test]
fn the_depth_grid_shows_what_stands_ahead() {
    let mut scenario = room();
    scenario.obstacles.push(Obstacle {
        name: Some("table".into()),
        shape: Shape::Box { center: Point2::new(6.5, 5.0), half_extents: Vector2::new(0.2, 0.2), angle: 0.0 },
        height: 0.75,
    });
    scenario.people.push(person("jo", (7.0, 4.0), stand()));
    let mut world = World::new(scenario);
    world.step();
    let grid = world.local_grid();
    assert_eq!(grid.cells, 64);
    // The table spans 1.3–1.7 m ahead, straight on: rows 26–33, the middle columns.
    assert_eq!(grid.at(29, 32), 0.75, "the table's own height");
    assert_eq!(grid.at(10, 32), 0.0, "free floor before it");
    // Jo stands 2 m ahead and 1 m to the right: row 40, column 52.
    assert!((grid.at(40, 52) - 1.7).abs() < 1e-6);
    assert_eq!(grid.at(40, 12), 0.0, "nothing on the left");
    // The robot's own arm points straight on from 0.2 m to the right: columns 35–36.
    assert_eq!(f64::from(grid.at(8, 35)), f64::from(ARM_HEIGHT as f32), "the arm, as a camera on the robot sees it");
}

#[test]
fn the_occupancy_grid_marks_walls_and_obstacles() {
    let mut scenario = room();
    scenario.obstacles.push(Obstacle {
        name: None,
        shape: Shape::Circle { center: Point2::new(10.0, 5.0), radius: 0.5 },
        height: 0.8,
    });
    let world = World::new(scenario);
    let grid = world.occupancy(0.1).expect("a small grid");
    assert_eq!((grid.width, grid.height), (200, 100));
    assert!(grid.occupied_at(Point2::new(0.05, 5.0)), "the west wall");
    assert!(grid.occupied_at(Point2::new(10.0, 5.0)), "the pillar");
    assert!(!grid.occupied_at(Point2::new(10.0, 6.0)), "free beside it");
    assert!(!grid.occupied_at(Point2::new(5.0, 5.0)));
    assert!(grid.occupied_at(Point2::new(25.0, 5.0)), "outside the map");
    assert_eq!(world.occupancy(0.0), Err(arbor_sim::map::GridError::BadResolution(0.0)));
    assert_eq!(world.occupancy(1e-4), Err(arbor_sim::map::GridError::TooManyCells { width: 200_000, height: 100_000 }));
}

fn busy_world(seed: u64) -> Scenario {
    let mut scenario = room();
    scenario.seed = seed;
    for (i, name) in ["kim", "lou", "max", "ned"].iter().enumerate() {
        let mut p = person(name, (2.0 + 3.0 * i as f64, 2.0), Behaviour::Wander { area: None, pause: 0.5 });
        p.speech = vec![Speech {
            text: format!("{name} here"),
            when: SpeechTrigger::RobotWithin(2.5),
            repeat: true,
            then: None,
        }];
        scenario.people.push(p);
    }
    scenario.commands = vec![TimedCommand { at: 0.5, command: Command::Drive { v: 0.4, w: 0.2 } }];
    scenario
}

fn trace_of(scenario: Scenario) -> String {
    let mut world = World::new(scenario);
    let mut out = String::new();
    for _ in 0..30 {
        world.apply_due_commands();
        let before = world.events().len();
        for _ in 0..50 {
            world.apply_due_commands();
            world.step();
        }
        for event in &world.events()[before..] {
            out.push_str(&world.event_line(event));
            out.push('\n');
        }
        out.push_str(&world.state_line());
        out.push('\n');
    }
    out
}

#[test]
fn the_same_world_and_seed_replay_byte_for_byte() {
    let a = trace_of(busy_world(7));
    let b = trace_of(busy_world(7));
    assert_eq!(a, b);
    let c = trace_of(busy_world(8));
    assert_ne!(a, c, "another seed sends the wanderers elsewhere");
}

#[test]
fn the_camera_sees_people_in_front_and_not_through_walls() {
    let mut scenario = room();
    scenario.walls.push(Wall {
        points: vec![Point2::new(7.0, 6.5), Point2::new(7.0, 9.0)],
        thickness: 0.1,
        closed: false,
    });
    scenario.people = vec![
        person("kay", (8.0, 5.0), stand()), // 3 m ahead, facing the robot
        person("lee", (2.0, 5.0), stand()), // behind the robot
        person("mia", (9.0, 7.5), stand()), // ahead-left, behind the short wall
    ];
    let mut world = World::new(scenario);
    world.run_for(1.0);
    let frame = world.camera();
    let seen: Vec<usize> = frame.people.iter().map(|v| v.person).collect();
    assert_eq!(seen, [0], "only kay is in view");
    let kay = &frame.people[0];
    assert!((kay.distance - 3.0).abs() < 0.05);
    assert!(kay.face.is_some(), "she faces the robot");
    assert_eq!(world.camera(), frame, "reading twice changes nothing");
}

#[test]
fn the_clock_starts_at_the_worlds_time_and_runs_with_the_steps() {
    let mut world = World::new(room());
    assert_eq!(world.time_of_day(), 9.0 * 3600.0);
    world.run_for(90.0);
    assert_eq!(world.steps(), 4500);
    assert!((world.time_of_day() - (9.0 * 3600.0 + 90.0)).abs() < 1e-9);
}

#[test]
fn the_map_edge_stops_the_robot_where_there_is_no_wall() {
    let mut scenario = room();
    scenario.walls.clear();
    let mut world = World::new(scenario);
    world.apply(&Command::Drive { v: 1.0, w: 0.0 });
    world.run_for(25.0);
    let x = world.robot().pose.position.x;
    assert!(x > 19.6 && x < 20.0 - 0.3 + 0.02, "x = {x}");
    assert_eq!(world.events().iter().filter(|e| e.event == Event::Bumped).count(), 1);
    let (d, _) = world.scan().closest().expect("the edge is seen");
    assert!((d - (20.0 - x)).abs() < 0.05, "{d}");
}

#[test]
fn the_microphone_gives_the_speakers_bearing_left_positive() {
    let mut scenario = room();
    let mut left = person("nia", (5.0, 7.0), stand());
    left.speech = vec![Speech { text: "left".into(), when: SpeechTrigger::At(0.5), repeat: false, then: None }];
    let mut right = person("oz", (5.0, 3.0), stand());
    right.speech = vec![Speech { text: "right".into(), when: SpeechTrigger::At(0.5), repeat: false, then: None }];
    scenario.people = vec![left, right];
    let mut world = World::new(scenario);
    world.run_for(1.0);
    let heard: Vec<(String, f64)> = world.heard_since(0).map(|u| (u.text.clone(), u.bearing)).collect();
    assert_eq!(heard.len(), 2);
    assert!((heard[0].1 - std::f64::consts::FRAC_PI_2).abs() < 0.01, "{heard:?}");
    assert!((heard[1].1 + std::f64::consts::FRAC_PI_2).abs() < 0.01, "{heard:?}");
}

#[test]
fn a_person_who_leaves_mid_touch_lets_go_first() {
    let mut scenario = room();
    let mut toucher = person("pia", (8.0, 3.0), stand());
    toucher.touch = Some(Touch { at: 0.5, kind: TouchKind::Touch, link: None });
    scenario.people.push(toucher);
    let mut world = World::new(scenario.clone());
    let mut touched_at = None;
    for _ in 0..1000 {
        world.step();
        if world.contacts().contains(&(0, BodyPart::Arm)) {
            touched_at = Some(world.time());
            break;
        }
    }
    let at = touched_at.expect("a touch");
    scenario.people[0].leave = Some(at + 0.5);
    let mut world = World::new(scenario);
    world.run_for(at + 1.0);
    let lines = events(&world);
    let n = lines.len();
    assert!(lines[n - 2].ends_with("pia lets go of the robot's arm"), "{lines:?}");
    assert!(lines[n - 1].ends_with("pia leaves"), "{lines:?}");
}

#[test]
fn arm_commands_that_are_not_numbers_hold_the_arm() {
    let mut world = World::new(room());
    world.apply(&Command::ArmTo { angles: vec![0.5], pace: 1.0 });
    world.run_for(2.0);
    for bad in [
        Command::ArmTo { angles: vec![f64::NAN], pace: 1.0 },
        Command::ArmVelocity(vec![f64::INFINITY]),
        Command::ArmSweep(ArmSweep { from: f64::NAN, to: 0.3, period: 0.0 }),
    ] {
        world.apply(&bad);
        world.run_for(0.5);
        let arm = world.robot().arm[0];
        assert!((arm.angle - 0.5).abs() < 1e-3 && arm.torque.is_finite(), "{bad:?}: {arm:?}");
    }
}

#[test]
fn a_full_circle_scan_casts_each_bearing_once() {
    let mut scenario = room();
    scenario.robot.scan.fov = std::f64::consts::TAU;
    scenario.robot.scan.rays = 360;
    let world = World::new(scenario);
    let scan = world.scan();
    assert_eq!(scan.ranges.len(), 360);
    let last = scan.angle(359);
    assert!((last - scan.angle_min - std::f64::consts::TAU * 359.0 / 360.0).abs() < 1e-9);
}

#[test]
fn scripted_commands_run_in_time_order_whatever_the_file_order() {
    let text = "size: [20, 10]\nrobot: {start: {at: [5, 5]}}\ncommands:\n  - {at: 3, say: third}\n  - {at: 1, say: first}\n  - {at: 2, say: second}\n";
    let scenario = arbor_sim::load::parse_world(text, std::path::Path::new("order.yaml")).expect("loads");
    let mut world = World::new(scenario);
    world.record(4.0, 1.0);
    assert_eq!(
        events(&world),
        ["t=1.00s  robot says \"first\"", "t=2.00s  robot says \"second\"", "t=3.00s  robot says \"third\""]
    );
}

#[test]
fn the_clock_wraps_at_midnight() {
    let mut scenario = room();
    scenario.clock_start = 86_400.0 - 10.0;
    let mut world = World::new(scenario);
    world.run_for(15.0);
    assert!((world.time_of_day() - 5.0).abs() < 1e-9);
}

#[test]
fn people_walk_round_an_obstacle_to_a_goal_behind_it() {
    let mut scenario = room();
    scenario.obstacles.push(Obstacle {
        name: Some("crates".into()),
        shape: Shape::Box { center: Point2::new(10.0, 5.0), half_extents: Vector2::new(0.5, 2.0), angle: 0.0 },
        height: 1.5,
    });
    let goal = Point2::new(12.0, 5.0);
    scenario.people.push(person("quin", (8.0, 5.0), Behaviour::GoTo { place: "behind".into(), at: goal }));
    let mut world = World::new(scenario);
    let mut widest: f64 = 0.0;
    for _ in 0..(20 * 50) {
        world.step();
        widest = widest.max((world.people()[0].position.y - 5.0).abs());
    }
    let end = world.people()[0].position;
    assert!((end - goal).norm() < 0.3, "ended at {end:?}");
    assert!(widest > 2.0 + 0.3, "went round the 4 m box, {widest} m off its axis");
}

#[test]
fn depth_grid_noise_touches_only_what_stands_and_replays() {
    let mut scenario = room();
    scenario.robot.grid.noise = 0.05;
    scenario.people.push(person("ro", (7.0, 5.0), stand()));
    let mut world = World::new(scenario);
    world.step();
    let a = world.local_grid();
    assert_eq!(a, world.local_grid(), "same step, same reading");
    assert_eq!(a.at(10, 32), 0.0, "free floor stays 0");
    let person = a.at(40, 32);
    assert!(person != 1.7 && (person - 1.7).abs() < 0.3, "{person}");
    world.step();
    assert_ne!(a.heights, world.local_grid().heights, "the next step draws new noise");
}

/// The room with a door at (1, 8.5) and a visitor who walks up to the robot (`meeting`),
/// greets it, and answers its goodbye by walking out through the door, round by (8, 8.5).
fn farewell() -> Scenario {
    let mut scenario = room();
    let mut visitor = person("gil", (0.0, 0.0), Behaviour::Interaction { scenario: Interaction::Meet, distance: 5.0 });
    let out = Behaviour::Waypoints {
        points: vec![Point2::new(8.0, 8.5), Point2::new(1.0, 8.5)],
        repeat: false,
        pause: 0.0,
        leave_at_end: true,
    };
    visitor.speech = vec![
        Speech { text: "Hello!".into(), when: SpeechTrigger::RobotWithin(2.5), repeat: false, then: None },
        Speech {
            text: "Bye!".into(),
            when: SpeechTrigger::RobotSaid("goodbye".into()),
            repeat: false,
            then: Some(out),
        },
    ];
    scenario.people.push(visitor);
    scenario
}

/// Runs `farewell`: 8 s of meeting, the robot's goodbye, then until the visitor is gone
/// (at most 30 s). Returns the world, a state line every 10 steps, and the visitor's last
/// position before they left.
fn say_farewell() -> (World, Vec<String>, Point2<f64>) {
    let mut world = World::new(farewell());
    let mut states = Vec::new();
    world.run_for(8.0);
    world.apply(&Command::Say("Goodbye, and have a nice day".into()));
    let mut last = world.people()[0].position;
    for _ in 0..1500 {
        world.step();
        if world.steps().is_multiple_of(10) {
            states.push(world.state_line());
        }
        if !world.people()[0].present() {
            break;
        }
        last = world.people()[0].position;
    }
    (world, states, last)
}

#[test]
fn a_visitor_answers_the_robots_goodbye_by_walking_out_and_leaving() {
    let mut world = World::new(farewell());
    world.run_for(8.0);
    // Met and greeted: standing 1.2 m ahead of the robot, as `meeting` ends.
    let met = world.people()[0].position;
    assert!((met - Point2::new(6.2, 5.0)).norm() < 0.3, "gil stands at {met:?}");
    assert!(world.people()[0].velocity.norm() < 0.05);

    let (mut world, _, last) = say_farewell();
    let lines = events(&world);
    assert_eq!(lines.len(), 5, "{lines:#?}");
    // `meeting` starts 5 m ahead, its side offset varied by the seed.
    assert!(lines[0].starts_with("t=0.00s  gil appears at (10.00, "), "{lines:?}");
    assert!(lines[1].ends_with("gil says \"Hello!\""), "{lines:?}");
    assert_eq!(lines[2..4], ["t=8.00s  robot says \"Goodbye, and have a nice day\"", "t=8.60s  gil says \"Bye!\""]);
    assert!(lines[4].ends_with("gil leaves"), "{lines:?}");
    // Out by the door, having gone round by (8, 8.5) rather than straight at it.
    assert!((last - Point2::new(1.0, 8.5)).norm() < 0.8, "gil left from {last:?}");
    assert!(!world.people()[0].present());
    assert_eq!(world.sample().people, [None]);
    // Gone for good.
    world.run_for(10.0);
    assert!(!world.people()[0].present());
    assert_eq!(events(&world).len(), 5);
}

#[test]
fn a_visitor_who_is_told_goodbye_replays_exactly() {
    let (first, first_states, _) = say_farewell();
    let (second, second_states, _) = say_farewell();
    assert!(first_states.iter().any(|l| l.contains("gil (")));
    assert_eq!(first_states, second_states);
    assert_eq!(events(&first), events(&second));
}

#[test]
fn a_walk_with_leave_at_end_leaves_at_its_last_point_after_the_pause() {
    let mut scenario = room();
    let walk = |y: f64, leave_at_end: bool| Behaviour::Waypoints {
        points: vec![Point2::new(6.0, y), Point2::new(10.0, y)],
        repeat: false,
        pause: 1.0,
        leave_at_end,
    };
    scenario.people = vec![person("hana", (2.0, 2.0), walk(2.0, true)), person("ivo", (2.0, 8.0), walk(8.0, false))];
    let mut world = World::new(scenario);
    world.admit_people();
    let mut arrived = None;
    let mut last = world.people()[0].position;
    while world.people()[0].present() && world.time() < 30.0 {
        world.step();
        if world.people()[0].present() {
            last = world.people()[0].position;
            if arrived.is_none() && (last - Point2::new(10.0, 2.0)).norm() < 0.25 {
                arrived = Some(world.time());
            }
        }
    }
    let arrived = arrived.expect("hana reached (10, 2)");
    let left = world.events().iter().find(|e| e.event == Event::Left { person: 0 }).map(|e| e.time);
    let left = left.expect("hana left");
    // One step to see she is there, her 1 s pause, one step to see it is over.
    assert!((left - arrived - 1.0).abs() < 0.1, "arrived at {arrived:.2} s, left at {left:.2} s");
    assert!((last - Point2::new(10.0, 2.0)).norm() < 0.3, "hana left from {last:?}");
    let lines = events(&world);
    assert_eq!(lines.len(), 3, "{lines:?}");
    assert!(lines[2].ends_with("hana leaves"), "{lines:?}");
    assert!(!world.people()[0].present());
    // Without `leave_at_end`, Ivo stays where his walk ended.
    world.run_for(5.0);
    assert!(world.people()[1].present());
    assert!((world.people()[1].position - Point2::new(10.0, 8.0)).norm() < 0.3);
    assert_eq!(events(&world).len(), 3);
}
