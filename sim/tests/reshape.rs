//! People whose intention robots can reshape (`kind: reshapable`): alone they go to their
//! goal and stay suspicious; a fast robot does not make them curious, a slow direct one
//! does and draws them; robots that approach, wait and lead make them confident and take
//! them to another place, while a robot that only drives there does not; runs replay, and
//! the loader's mistakes are located.

use arbor_sim::geometry::Point2;
use arbor_sim::load::parse_world;
use arbor_sim::scenario::Command;
use arbor_sim::state::{Event, Mood, ReshapeChange};
use arbor_sim::World;
use std::path::Path;
use stdx::angle::wrap;

/// A living room: ada comes in at the door heading for the coffee table; the stool stands
/// 5 m in front of the table, facing it; the chair waits off to the side, further on.
const LIVING_ROOM: &str = "
size: [12, 8]
walls:
  - {points: [[0, 0], [12, 0], [12, 8], [0, 8]], closed: true}
places:
  - {name: door, at: [1, 4]}
  - {name: coffee table, at: [5, 4], radius: 0.6}
  - {name: work table, at: [8, 7], radius: 0.6}
robots:
  - name: stool
    start: {at: [10, 4], heading: 180}
  - name: chair
    start: {at: [9, 1.5], heading: 150}
people:
  - name: ada
    start: door
    speed: 1.0
    behaviour: {kind: reshapable, goal: coffee table}
";

const STOOL: usize = 0;
const ADA: usize = 0;

fn living_room(extra: &str) -> World {
    let text = format!("{LIVING_ROOM}{extra}");
    World::new(parse_world(&text, Path::new("world.yaml")).expect("the living room loads"))
}

/// Drives robot `robot` towards `target` at `speed`, turning on the spot first; stops
/// within 0.1 m. Returns whether it is there.
fn steer(world: &mut World, robot: usize, target: Point2<f64>, speed: f64) -> bool {
    let pose = world.robot_at(robot).expect("the robot").pose;
    let to = target - pose.position;
    if to.norm() < 0.1 {
        world.apply_to(robot, &Command::Stop);
        return true;
    }
    let error = wrap(to.y.atan2(to.x) - pose.heading);
    let v = if error.abs() < 0.15 { speed.min(to.norm()) } else { 0.0 };
    world.apply_to(robot, &Command::Drive { v, w: (2.0 * error).clamp(-1.2, 1.2) });
    false
}

/// Steps the world until `seconds`, the robot doing what `drive` says each step.
fn run_until(world: &mut World, seconds: f64, mut drive: impl FnMut(&mut World)) {
    while world.time() < seconds - 1e-9 {
        drive(world);
        world.step();
    }
}

fn lines(world: &World) -> Vec<String> {
    world.events().iter().map(|e| world.event_line(e)).collect()
}

/// The reshaping events, as their lines say them without the time.
fn reshaping(world: &World) -> Vec<String> {
    world
        .events()
        .iter()
        .filter(|e| matches!(e.event, Event::Reshaped { .. }))
        .map(|e| world.event_line(e).split_once("  ").map_or(String::new(), |(_, what)| what.to_string()))
        .collect()
}

fn moods(world: &World) -> Vec<Mood> {
    world
        .events()
        .iter()
        .filter_map(|e| match &e.event {
            Event::Reshaped { change: ReshapeChange::Mood(mood), .. } => Some(*mood),
            Event::Reshaped { .. } | Event::Appeared { .. } | Event::Left { .. } | Event::Said { .. } => None,
            Event::RobotSaid { .. }
            | Event::Touched { .. }
            | Event::Released { .. }
            | Event::Feinted { .. }
            | Event::Bumped => None,
        })
        .collect()
}

fn ada_to_stool(world: &World) -> f64 {
    (world.people()[ADA].position - world.robot_at(STOOL).expect("stool").pose.position).norm()
}

#[test]
fn alone_they_walk_to_their_goal_arrive_and_stay_suspicious() {
    let mut world = living_room("");
    world.run_for(15.0);
    assert_eq!(reshaping(&world), ["ada arrives at coffee table"]);
    let truth = world.reshaping(ADA).expect("ada is reshapable");
    assert_eq!(truth.mood, Mood::Suspicious);
    assert_eq!(truth.curiosity, 0.0);
    assert_eq!(truth.goal, "coffee table");
    let arrived = truth.arrived_at.expect("she arrived");
    assert!(arrived > 3.0 && arrived < 6.0, "4 m at 1 m/s, arrived at {arrived}");
    assert!((world.people()[ADA].position - Point2::new(5.0, 4.0)).norm() < 0.8);
    // the truth is only about reshapable people
    assert_eq!(world.reshaping(7), None);
}

#[test]
fn a_fast_robot_straight_at_them_does_not_make_them_curious() {
    let mut world = living_room("");
    run_until(&mut world, 6.0, |_| {});
    // 1 m/s, faster than `startle_speed`, straight at her; it stops 1.5 m short
    run_until(&mut world, 16.0, |w| {
        steer(w, STOOL, Point2::new(6.5, 4.0), 1.0);
    });
    assert!(moods(&world).is_empty(), "{:?}", lines(&world));
    let truth = world.reshaping(ADA).expect("ada");
    assert_eq!(truth.mood, Mood::Suspicious);
    // only its last moments, braking, were slow
    assert!(truth.curiosity < 0.5, "curiosity {}", truth.curiosity);
    assert_eq!(truth.goal, "coffee table");
}

#[test]
fn a_slow_direct_approach_makes_them_curious_and_turns_them_towards_the_robot() {
    let mut world = living_room("");
    run_until(&mut world, 6.0, |_| {});
    let mut became_curious = None;
    // the nearest she came to the stool while curious, and whether she faced it then; how
    // far she stepped towards it from where she became curious
    let mut nearest = (f64::INFINITY, false);
    let mut stepped_out: f64 = 0.0;
    run_until(&mut world, 30.0, |w| {
        steer(w, STOOL, Point2::new(6.5, 4.0), 0.3);
        if w.reshaping(ADA).is_some_and(|t| t.mood == Mood::Curious) {
            let apart = ada_to_stool(w);
            let ada_x = w.people()[ADA].position.x;
            let (_, _, from_x) = *became_curious.get_or_insert((w.time(), apart, ada_x));
            let ada = &w.people()[ADA];
            let to_stool = w.robot_at(STOOL).expect("stool").pose.position - ada.position;
            let facing = wrap(to_stool.y.atan2(to_stool.x) - ada.body_heading).abs() < 0.3;
            if apart < nearest.0 {
                nearest = (apart, facing);
            }
            stepped_out = stepped_out.max(ada.position.x - from_x);
        }
    });
    assert_eq!(moods(&world).first(), Some(&Mood::Curious), "{:?}", lines(&world));
    let (when, apart, _) = became_curious.expect("she became curious");
    // she walks up to the stool: from where she stood to its `follow_distance` of 0.9 m
    assert!(apart > 1.5, "the stool was {apart} m off when she became curious at {when}");
    // (standing, she settles a little beyond it, as a follower does)
    assert!(nearest.0 < 1.3, "she came no nearer than {} m to the stool", nearest.0);
    assert!(stepped_out > 0.4, "she stepped {stepped_out} m towards it");
    assert!(nearest.1, "she faces it");
}

/// The stool comes slowly up to ada at the coffee table, waits beside her, then turns and
/// leads her slowly to the work table, stopping just past it.
fn approach_wait_and_lead(world: &mut World) {
    run_until(world, 6.0, |_| {});
    run_until(world, 24.0, |w| {
        steer(w, STOOL, Point2::new(6.5, 4.0), 0.3);
    });
    let mut leg = 0;
    let legs = [Point2::new(7.5, 5.5), Point2::new(8.6, 7.0)];
    run_until(world, 70.0, |w| {
        if leg < legs.len() && steer(w, STOOL, legs[leg], 0.3) {
            leg += 1;
        }
    });
}

#[test]
fn robots_that_approach_wait_and_lead_take_a_confident_person_to_another_place() {
    let mut world = living_room("");
    approach_wait_and_lead(&mut world);
    let said = reshaping(&world);
    let expected = [
        "ada arrives at coffee table",
        "ada becomes curious",
        "ada becomes confident",
        "ada now heads for work table",
        "ada arrives at work table",
    ];
    assert_eq!(&said[..expected.len().min(said.len())], expected, "{:?}", lines(&world));
    let truth = world.reshaping(ADA).expect("ada");
    assert_eq!(truth.goal, "work table");
    assert!(truth.arrived_at.is_some());
    assert!((world.people()[ADA].position - Point2::new(8.0, 7.0)).norm() < 0.9);
}

#[test]
fn a_robot_that_only_drives_to_the_other_place_leads_nobody() {
    let mut world = living_room("");
    run_until(&mut world, 6.0, |_| {});
    // from in front of her, slowly, but never towards her: up and along to the work table
    let legs = [Point2::new(10.0, 7.0), Point2::new(8.6, 7.0)];
    let mut leg = 0;
    run_until(&mut world, 50.0, |w| {
        if leg < legs.len() && steer(w, STOOL, legs[leg], 0.3) {
            leg += 1;
        }
    });
    assert_eq!(leg, legs.len(), "the stool reached the work table");
    assert_eq!(reshaping(&world), ["ada arrives at coffee table"], "{:?}", lines(&world));
    assert_eq!(world.reshaping(ADA).expect("ada").goal, "coffee table");
}

#[test]
fn the_chair_counts_as_a_robot_too() {
    let mut world = living_room("");
    run_until(&mut world, 6.0, |_| {});
    // the chair comes slowly and straight at her from in front, to her right
    run_until(&mut world, 30.0, |w| {
        steer(w, 1, Point2::new(6.5, 3.2), 0.3);
    });
    assert_eq!(moods(&world).first(), Some(&Mood::Curious), "{:?}", lines(&world));
}

#[test]
fn the_same_seed_replays_and_another_seed_draws_another_sensitivity() {
    let run = |seed: u64| {
        let mut world = living_room(&format!("seed: {seed}\n"));
        approach_wait_and_lead(&mut world);
        (lines(&world), world.state_line(), world.reshaping(ADA))
    };
    let first = run(3);
    assert_eq!(first, run(3));
    // each person's sensitivity is their own draw: another seed, another curiosity path
    let curiosity = |seed: u64| {
        let mut world = living_room(&format!("seed: {seed}\n"));
        run_until(&mut world, 6.0, |_| {});
        run_until(&mut world, 15.0, |w| {
            steer(w, STOOL, Point2::new(6.8, 4.0), 0.3);
        });
        world.reshaping(ADA).expect("ada").curiosity
    };
    assert_ne!(curiosity(3), curiosity(4));
}

#[test]
fn without_spread_everyone_is_alike_and_the_parameters_are_read() {
    let curiosity = |extra: &str| {
        let mut world = living_room(extra);
        run_until(&mut world, 6.0, |_| {});
        run_until(&mut world, 15.0, |w| {
            steer(w, STOOL, Point2::new(6.8, 4.0), 0.3);
        });
        world.reshaping(ADA).expect("ada").curiosity
    };
    let a = curiosity("seed: 3\nreshaping: {individual_spread: 0}\n");
    let b = curiosity("seed: 4\nreshaping: {individual_spread: 0}\n");
    assert_eq!(a, b);
    assert!(a > 0.0);
    // a robot this slow is too fast for someone who wants 0.2 m/s at most
    assert_eq!(curiosity("reshaping: {approach_speed: 0.2}\n"), 0.0);
}

#[test]
fn a_world_without_reshapable_people_ignores_the_reshaping_block() {
    let text = "size: [12, 8]\nplaces:\n  - {name: table, at: [5, 4]}\npeople:\n  - name: bo\n    start: {at: [1, 4]}\n    behaviour: {kind: go_to, place: table}\n";
    let run = |extra: &str| {
        let scenario = parse_world(&format!("{text}{extra}"), Path::new("world.yaml")).expect("loads");
        let mut world = World::new(scenario);
        world.apply(&Command::Drive { v: 0.3, w: 0.0 });
        let mut states = Vec::new();
        for _ in 0..400 {
            world.step();
            states.push(world.state_line());
        }
        (states, lines(&world), world.reshaping(0))
    };
    let plain = run("");
    assert_eq!(plain, run("reshaping: {approach_speed: 0.5, curiosity_rate: 2, individual_spread: 0.9}\n"));
    assert_eq!(plain.2, None);
}

fn diagnostics(text: &str) -> Vec<(usize, usize, String, String, Option<String>)> {
    match parse_world(text, Path::new("world.yaml")) {
        Ok(_) => Vec::new(),
        Err(err) => err.diagnostics.into_iter().map(|d| (d.line, d.column, d.path, d.message, d.hint)).collect(),
    }
}

#[test]
fn an_unknown_goal_place_is_located() {
    let text = LIVING_ROOM.replace("goal: coffee table", "goal: cofee table");
    assert_eq!(
        diagnostics(&text),
        [(
            18,
            41,
            "people[0].behaviour.goal".to_string(),
            "unknown place `cofee table`".to_string(),
            Some("did you mean `coffee table`?".to_string())
        )]
    );
}

#[test]
fn bad_parameters_are_located_and_never_clamped() {
    let text =
        format!("{LIVING_ROOM}reshaping:\n  approach_speed: -0.3\n  approach_angle: 200\n  curious_speed_share: 1.5\n");
    let found = diagnostics(&text);
    let found: Vec<(usize, &str, &str)> = found.iter().map(|d| (d.0, d.2.as_str(), d.3.as_str())).collect();
    assert_eq!(
        found,
        [
            (20, "reshaping.approach_speed", "`approach_speed` must be greater than 0, found -0.3"),
            (21, "reshaping.approach_angle", "`approach_angle` must be above 0° and at most 180°, found 200°"),
            (
                22,
                "reshaping.curious_speed_share",
                "`curious_speed_share` is a share of their speed, at most 1, found 1.5"
            ),
        ]
    );
    let slower = format!("{LIVING_ROOM}reshaping: {{approach_speed: 0.5, startle_speed: 0.4}}\n");
    let found = diagnostics(&slower);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].2, "reshaping.startle_speed");
    let misspelt = diagnostics(&format!("{LIVING_ROOM}reshaping: {{aproach_speed: 0.5}}\n"));
    assert_eq!(misspelt.len(), 1, "{misspelt:?}");
    assert_eq!(misspelt[0].3, "unknown field `aproach_speed`");
    assert_eq!(misspelt[0].4.as_deref(), Some("did you mean `approach_speed`?"));
}

#[test]
fn reshapable_is_not_a_later_behaviour_and_needs_a_goal() {
    let then = LIVING_ROOM.replace(
        "behaviour: {kind: reshapable, goal: coffee table}",
        "says: [{at: 1, text: hi, then: {kind: reshapable, goal: door}}]",
    );
    let found = diagnostics(&then);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].3, "`reshapable` cannot come after a line");
    let bare = LIVING_ROOM.replace("{kind: reshapable, goal: coffee table}", "{kind: reshapable, place: door}");
    let found: Vec<String> = diagnostics(&bare).into_iter().map(|d| d.3).collect();
    assert_eq!(found, ["a `reshapable` behaviour needs `goal`", "`place` does not belong to a `reshapable` behaviour"]);
}
