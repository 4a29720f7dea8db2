//! People who follow the robot when it asks them to (`follows`): they wait, walk after it
//! at their distance, stand when it stops, go round walls after it, and leave off when it
//! says they have arrived; a request out of earshot does nothing; runs replay.

mod support;
use support::room;

use arbor_sim::geometry::{Point2, Pose};
use arbor_sim::rng::hash_name;
use arbor_sim::scenario::{Behaviour, Command, Facing, Follow, PersonSpec, Place, Scenario, Wall};
use arbor_sim::World;

fn person(name: &str, at: (f64, f64), follows: Option<Follow>) -> PersonSpec {
    PersonSpec {
        name: name.into(),
        height: 1.7,
        radius: 0.3,
        face_seed: hash_name(name),
        start: Pose::new(at.0, at.1, 0.0),
        appear: 0.0,
        leave: None,
        speed: 1.3,
        behaviour: Behaviour::Stand { facing: Facing::Robot },
        speech: vec![],
        touch: None,
        follows,
    }
}

fn guided(then: Behaviour) -> Follow {
    Follow { when_robot_says: "follow me".into(), distance: 1.2, until_robot_says: Some("here we are".into()), then }
}

/// The room with a place `toilets` at (16, 8.5), a visitor 1.5 m behind the robot who
/// follows it, and someone 12 m off who is out of earshot when the robot asks.
fn station() -> Scenario {
    let mut scenario = room();
    scenario.places.push(Place { name: "toilets".into(), at: Point2::new(16.0, 8.5), heading: None, radius: 0.5 });
    let then = Behaviour::GoTo { place: "toilets".into(), at: Point2::new(16.0, 8.5) };
    scenario.people =
        vec![person("vera", (3.5, 5.0), Some(guided(then))), person("walt", (16.5, 2.5), Some(guided(stand())))];
    scenario
}

fn stand() -> Behaviour {
    Behaviour::Stand { facing: Facing::Robot }
}

fn gap(world: &World, person: usize) -> f64 {
    (world.people()[person].position - world.robot().pose.position).norm()
}

/// Where the guide is in `guide`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// Before it drives: it asks at 3 s.
    Asking,
    /// Driving at 0.6 m/s.
    Driving,
    /// Stopped, 8 m on.
    Stopped,
    /// It has said they have arrived.
    Arrived,
}

/// What the guide does: asks, drives 8 m at 0.6 m/s, waits, says they have arrived;
/// `each` runs after every step.
fn guide(world: &mut World, mut each: impl FnMut(&World, Phase)) {
    fn run(world: &mut World, seconds: f64, phase: Phase, each: &mut impl FnMut(&World, Phase)) {
        for _ in 0..(seconds / world.dt()).round() as usize {
            world.step();
            each(world, phase);
        }
    }
    run(world, 3.0, Phase::Asking, &mut each);
    world.apply(&Command::Say("Please follow me".into()));
    run(world, 1.0, Phase::Asking, &mut each);
    let start = world.robot().pose.position.x;
    world.apply(&Command::Drive { v: 0.6, w: 0.0 });
    // Braking from 0.6 m/s at 1 m/s² takes 0.18 m.
    while world.robot().pose.position.x < start + 8.0 - 0.18 {
        world.step();
        let phase = if world.robot().speed >= 0.6 { Phase::Driving } else { Phase::Asking };
        each(world, phase);
    }
    world.apply(&Command::Stop);
    run(world, 1.0, Phase::Asking, &mut each);
    run(world, 9.0, Phase::Stopped, &mut each);
    world.apply(&Command::Say("Here we are: the toilets are on your left".into()));
    run(world, 15.0, Phase::Arrived, &mut each);
}

#[test]
fn a_visitor_waits_follows_at_their_distance_stops_and_goes_on_when_told() {
    let mut world = World::new(station());
    let robot_start = world.robot().pose.position;
    let vera_start = world.people()[0].position;
    let walt_start = world.people()[1].position;
    world.run_for(3.0);
    // Asked nothing yet: they stand where they are.
    assert!((world.people()[0].position - vera_start).norm() < 1e-9);
    assert!(!world.following(0) && !world.following(1));

    let mut closest_stopped = f64::MAX;
    let mut farthest_driving = 0.0f64;
    let mut followed = false;
    let mut walt_moved = 0.0f64;
    let mut bodies_touched = false;
    let mut world = World::new(station());
    guide(&mut world, |w, phase| {
        match phase {
            Phase::Driving => farthest_driving = farthest_driving.max(gap(w, 0)),
            Phase::Stopped => closest_stopped = closest_stopped.min(gap(w, 0)),
            Phase::Asking | Phase::Arrived => {}
        }
        followed |= w.following(0);
        assert_eq!(w.following(0), phase != Phase::Arrived && w.steps() > 150, "at {:.2} s", w.time());
        walt_moved = walt_moved.max((w.people()[1].position - walt_start).norm());
        bodies_touched |= !w.contacts().is_empty();
    });
    assert!(followed);
    let robot_end = world.robot().pose.position;
    assert!((robot_end.x - robot_start.x - 8.0).abs() < 0.05, "the robot drove to {robot_end:?}");
    assert!(farthest_driving < 2.5, "fell {farthest_driving:.2} m behind at 0.6 m/s");
    assert!(closest_stopped > 0.8 * 1.2, "came within {closest_stopped:.2} m of the stopped robot");
    assert!(!bodies_touched, "someone touched the robot");
    // Told they have arrived: no longer following, and off to the toilets.
    assert!(!world.following(0));
    let vera = world.people()[0].position;
    assert!((vera - Point2::new(16.0, 8.5)).norm() < 0.8, "vera ended at {vera:?}");
    // Walt was 12 m off when the robot asked, so he never followed, though the robot came
    // within earshot of him before it said they had arrived.
    assert!(walt_moved < 0.05, "walt moved {walt_moved:.2} m");
    assert!(!world.following(1));
}

#[test]
fn once_the_robot_stops_the_follower_settles_at_their_distance_facing_it() {
    let mut world = World::new(station());
    world.run_for(1.0);
    world.apply(&Command::Say("FOLLOW ME, please".into()));
    world.apply(&Command::Drive { v: 0.6, w: 0.0 });
    world.run_for(6.0);
    world.apply(&Command::Stop);
    world.run_for(8.0);
    assert!(world.following(0));
    let d = gap(&world, 0);
    assert!((0.95..1.6).contains(&d), "settled {d:.2} m from the robot");
    let vera = &world.people()[0];
    assert!(vera.velocity.norm() < 0.05, "still moving at {:?}", vera.velocity);
    let to_robot = world.robot().pose.position - vera.position;
    let facing = (to_robot.y.atan2(to_robot.x) - vera.body_heading).rem_euclid(std::f64::consts::TAU);
    assert!(facing.min(std::f64::consts::TAU - facing) < 0.2, "not facing the robot: {facing}");
}

/// Drives at 0.6 m/s until `done`, then stops turning and driving; `each` after every step.
fn drive_until(world: &mut World, v: f64, w: f64, done: impl Fn(&Pose) -> bool, each: &mut impl FnMut(&World)) {
    world.apply(&Command::Drive { v, w });
    while !done(&world.robot().pose) {
        world.step();
        each(world);
    }
    world.apply(&Command::Stop);
}

#[test]
fn a_follower_goes_round_a_wall_after_the_robot() {
    // A wall from the left side of the room to x = 12 at y = 5. The robot drives east above
    // it, turns down past its end and back west below it, out of the visitor's sight: she
    // must go round the wall's end after it.
    let mut scenario = room();
    scenario.walls.push(Wall {
        points: vec![Point2::new(0.0, 5.0), Point2::new(12.0, 5.0)],
        thickness: 0.2,
        closed: false,
    });
    scenario.robot.start = Pose::new(4.0, 7.5, 0.0);
    scenario.people = vec![person("vera", (2.5, 7.5), Some(Follow { until_robot_says: None, ..guided(stand()) }))];
    let mut world = World::new(scenario);
    world.apply(&Command::Say("Follow me".into()));
    let mut farthest = 0.0f64;
    let mut each = |w: &World| {
        farthest = farthest.max(gap(w, 0));
        assert!(w.contacts().is_empty(), "a touch at {:.2} s", w.time());
    };
    let right_turn = -std::f64::consts::FRAC_PI_2;
    drive_until(&mut world, 0.6, 0.0, |p| p.position.x >= 14.5, &mut each);
    drive_until(&mut world, 0.0, -0.5, |p| p.heading <= right_turn + 0.02, &mut each);
    drive_until(&mut world, 0.6, 0.0, |p| p.position.y <= 2.5, &mut each);
    drive_until(&mut world, 0.0, -0.5, |p| p.heading > 0.0 || p.heading <= -std::f64::consts::PI + 0.02, &mut each);
    drive_until(&mut world, 0.6, 0.0, |p| p.position.x <= 8.0, &mut each);
    for _ in 0..500 {
        world.step();
        each(&world);
    }
    let vera = world.people()[0].position;
    assert!(vera.y < 5.0 && vera.x > 8.0, "vera did not come round the wall: {vera:?}");
    let d = gap(&world, 0);
    assert!((0.95..1.6).contains(&d), "vera is {d:.2} m from the robot");
    assert!(farthest < 4.0, "vera fell {farthest:.2} m behind");
}

#[test]
fn asked_from_behind_a_wall_a_follower_walks_round_it() {
    // The robot is below a wall (y = 5, from the left side to x = 12) and the visitor above
    // it, 4 m off: within earshot, out of reach. She must go round the wall's end.
    let mut scenario = room();
    scenario.walls.push(Wall {
        points: vec![Point2::new(0.0, 5.0), Point2::new(12.0, 5.0)],
        thickness: 0.2,
        closed: false,
    });
    scenario.robot.start = Pose::new(6.0, 3.0, 0.0);
    scenario.people = vec![person("vera", (6.0, 7.0), Some(Follow { until_robot_says: None, ..guided(stand()) }))];
    let mut world = World::new(scenario);
    world.apply(&Command::Say("Follow me".into()));
    let mut each = |w: &World| {
        let p = w.people()[0].position;
        assert!(p.x > 12.1 + 0.3 || (p.y - 5.0).abs() >= 0.1 + 0.3 - 0.01, "vera is in the wall at {p:?}");
    };
    drive_until(&mut world, 0.6, 0.0, |p| p.position.x >= 16.0, &mut each);
    for _ in 0..1500 {
        world.step();
        each(&world);
    }
    assert!(world.following(0));
    let vera = world.people()[0].position;
    assert!(vera.x > 12.0, "vera did not come round the wall: {vera:?}");
    let d = gap(&world, 0);
    assert!((0.95..1.6).contains(&d), "vera is {d:.2} m from the robot, at {vera:?}");
}

#[test]
fn a_follower_who_also_talks_keeps_talking() {
    use arbor_sim::scenario::{Speech, SpeechTrigger};
    let mut scenario = station();
    scenario.people[0].speech = vec![Speech {
        text: "Thank you!".into(),
        when: SpeechTrigger::RobotSaid("follow me".into()),
        repeat: false,
        then: None,
    }];
    let mut world = World::new(scenario);
    world.apply(&Command::Say("Please follow me".into()));
    world.apply(&Command::Drive { v: 0.6, w: 0.0 });
    world.run_for(3.0);
    let lines: Vec<String> = world.events().iter().map(|e| world.event_line(e)).collect();
    assert!(lines.contains(&"t=0.60s  vera says \"Thank you!\"".to_string()), "{lines:#?}");
    assert!(world.following(0));
    assert!(world.people()[0].position.x > 4.0, "vera did not set off: {:?}", world.people()[0].position);
}

#[test]
fn guiding_replays_exactly() {
    let trace = || {
        let mut world = World::new(station());
        let mut lines = Vec::new();
        guide(&mut world, |w, _| {
            if w.steps().is_multiple_of(10) {
                lines.push(w.state_line());
            }
        });
        lines.extend(world.events().iter().map(|e| world.event_line(e)));
        lines.join("\n")
    };
    let first = trace();
    assert!(first.contains("vera ("));
    assert_eq!(first, trace());
}

/// A line whose `then` sends the speaker off.
fn line_then(text: &str, when: arbor_sim::scenario::SpeechTrigger, then: Behaviour) -> arbor_sim::scenario::Speech {
    arbor_sim::scenario::Speech { text: text.into(), when, repeat: false, then: Some(then) }
}

#[test]
fn a_line_with_then_ends_following_and_the_stop_phrase_no_longer_counts() {
    use arbor_sim::scenario::SpeechTrigger;
    // Vera follows; on "goodbye" she says so and goes to the toilets. Had she still been
    // following when the robot says "here we are", she would stand (her `follows.then`).
    let mut scenario = station();
    let toilets = Point2::new(16.0, 8.5);
    let to_toilets = Behaviour::GoTo { place: "toilets".into(), at: toilets };
    scenario.people[0].follows = Some(guided(stand()));
    scenario.people[0].speech = vec![line_then("Bye!", SpeechTrigger::RobotSaid("goodbye".into()), to_toilets)];
    let mut world = World::new(scenario);
    world.apply(&Command::Say("Please follow me".into()));
    world.apply(&Command::Drive { v: 0.6, w: 0.0 });
    world.run_for(4.0);
    world.apply(&Command::Stop);
    world.run_for(2.0);
    assert!(world.following(0));
    world.apply(&Command::Say("Goodbye for now".into()));
    world.run_for(0.5);
    assert!(world.following(0), "she answers after 0.6 s, and only then goes");
    world.run_for(0.2);
    assert!(!world.following(0));
    world.run_for(2.0);
    world.apply(&Command::Say("Here we are".into()));
    world.run_for(15.0);
    assert!(!world.following(0));
    let vera = world.people()[0].position;
    assert!((vera - toilets).norm() < 0.8, "vera ended at {vera:?}");
    let lines: Vec<String> = world.events().iter().map(|e| world.event_line(e)).collect();
    assert!(lines.contains(&"t=6.60s  vera says \"Bye!\"".to_string()), "{lines:#?}");
}

#[test]
fn asked_to_follow_after_a_lines_then_a_visitor_follows() {
    use arbor_sim::scenario::SpeechTrigger;
    // At 1 s Vera sets off for the cafe; at 3 s the robot asks her to follow, which is the
    // later plan, and she follows it instead.
    let mut scenario = station();
    let cafe = Behaviour::GoTo { place: "cafe".into(), at: Point2::new(15.0, 5.0) };
    scenario.people[0].follows = Some(Follow { until_robot_says: None, ..guided(stand()) });
    scenario.people[0].speech = vec![line_then("Off to the cafe", SpeechTrigger::At(1.0), cafe)];
    scenario.people[0].start = Pose::new(5.0, 2.0, 0.0);
    let mut world = World::new(scenario);
    world.run_for(3.0);
    let walked = world.people()[0].position;
    assert!(walked.x > 6.0, "vera did not set off for the cafe: {walked:?}");
    world.apply(&Command::Say("Please follow me".into()));
    world.run_for(0.1);
    assert!(world.following(0));
    world.run_for(8.0);
    let d = gap(&world, 0);
    assert!((0.95..1.6).contains(&d), "vera is {d:.2} m from the robot, at {:?}", world.people()[0].position);
}
