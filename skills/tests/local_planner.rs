//! The dynamic-window local planner on small hand-made maps, mostly in closed loop: a
//! unicycle robot that obeys the dynamic window drives on the planner's commands.

mod support;

use arbor_skills::motion::costmap::{Costmap, CostmapConfig, PersonCost, StaticGrid, INSCRIBED};
use arbor_skills::motion::local::{LocalConfig, LocalError, LocalInput, LocalPerson, LocalPlanner, Velocity};
use arbor_skills::motion::planner::Planner;
use nalgebra::{Point2, Vector2};
use support::grids::{fill, room};

const PERIOD: f64 = 0.1;
/// Where the caller would call it arrived.
const TOLERANCE: f64 = 0.15;

fn p(x: f64, y: f64) -> Point2<f64> {
    Point2::new(x, y)
}

fn costmap(g: &StaticGrid) -> Costmap {
    Costmap::new(g, CostmapConfig::default()).expect("a valid grid")
}

/// The static cost under a point, which is what "touching a wall" means.
fn static_cost(map: &Costmap, q: Point2<f64>) -> u8 {
    let (col, row) = map.cell_of(q).expect("the robot stays on the map");
    map.static_cost(col, row)
}

/// A robot that obeys the window: its velocity becomes the command, clipped to what it
/// could reach in one period, held for the period.
#[derive(Debug, Clone, Copy)]
struct Robot {
    x: f64,
    y: f64,
    th: f64,
    v: f64,
    w: f64,
}

/// Where a closed-loop run goes, and who else is about.
#[derive(Debug, Clone, Copy)]
struct Trip<'a> {
    path: &'a [Point2<f64>],
    start: Robot,
    goal: Point2<f64>,
    /// Where people are at t = 0; they walk at constant velocity.
    people: &'a [LocalPerson],
}

/// What a closed-loop run saw.
#[derive(Debug)]
struct Run {
    arrived: bool,
    seconds: f64,
    /// The highest static cost under the robot at any integration point.
    max_cost: u8,
    /// The least gap between the robot's surface and a person's body surface.
    min_gap: f64,
    robot: Robot,
    /// The speed when it first came within `TOLERANCE` of the goal.
    arrival_speed: f64,
}

/// Drives from `start` along `path` to `goal` for at most `limit` seconds, with people
/// walking at constant velocity (stamped into the social layer each period). With `linger`,
/// it keeps driving that long after arriving, to see it settle.
fn drive(map: &mut Costmap, planner: &mut LocalPlanner, trip: Trip, limit: f64, linger: f64) -> Run {
    let Trip { path, start, goal, people } = trip;
    let config = *planner.config();
    let mut robot = start;
    let mut run =
        Run { arrived: false, seconds: 0.0, max_cost: 0, min_gap: f64::INFINITY, robot, arrival_speed: f64::NAN };
    let mut t = 0.0;
    let mut lingered = 0.0;
    while t < limit && lingered <= linger {
        let now: Vec<LocalPerson> =
            people.iter().map(|q| LocalPerson { position: q.position + q.velocity * t, ..*q }).collect();
        let social: Vec<PersonCost> = now
            .iter()
            .map(|q| PersonCost {
                x: q.position.x,
                y: q.position.y,
                heading: q.velocity.y.atan2(q.velocity.x),
                speed: q.velocity.norm(),
            })
            .collect();
        map.set_people(&social);
        let input = LocalInput {
            pose: (robot.x, robot.y, robot.th),
            velocity: (robot.v, robot.w),
            path,
            goal,
            costmap: map,
            people: &now,
            period: PERIOD,
        };
        let cmd = planner.step(&input).unwrap_or_else(|e| panic!("at t = {t:.1} s, {robot:?}: {e}"));
        assert_within_window(&config, (robot.v, robot.w), cmd);
        robot.v = cmd.v;
        robot.w = cmd.w;
        let n = 10;
        let h = PERIOD / n as f64;
        for i in 0..n {
            robot.x += robot.v * h * robot.th.cos();
            robot.y += robot.v * h * robot.th.sin();
            robot.th += robot.w * h;
            let q = p(robot.x, robot.y);
            run.max_cost = run.max_cost.max(static_cost(map, q));
            let ts = t + (i + 1) as f64 * h;
            for person in people {
                let there = person.position + person.velocity * ts;
                let gap = (q - there).norm() - config.robot_radius - person.radius;
                run.min_gap = run.min_gap.min(gap);
            }
        }
        t += PERIOD;
        if run.arrived {
            lingered += PERIOD;
        } else if (p(robot.x, robot.y) - goal).norm() < TOLERANCE {
            run.arrived = true;
            run.seconds = t;
            run.arrival_speed = robot.v;
        }
    }
    run.robot = robot;
    run
}

fn assert_within_window(c: &LocalConfig, (v0, w0): (f64, f64), cmd: Velocity) {
    let eps = 1e-9;
    assert!((cmd.v - v0).abs() <= c.max_accel * PERIOD + eps, "Δv from {v0} to {}", cmd.v);
    assert!((cmd.w - w0).abs() <= c.max_turn_accel * PERIOD + eps, "Δω from {w0} to {}", cmd.w);
    assert!(cmd.v <= c.max_speed + eps && cmd.v >= -c.max_reverse - eps, "v = {}", cmd.v);
    assert!(cmd.w.abs() <= c.max_turn_rate + eps, "ω = {}", cmd.w);
}

fn at_rest(x: f64, y: f64, th: f64) -> Robot {
    Robot { x, y, th, v: 0.0, w: 0.0 }
}

/// A corridor 2 m wide along y = 1.5, from x = 0 to 12.
fn corridor() -> StaticGrid {
    let mut g = room(12.0, 3.0);
    fill(&mut g, 0.0, 0.0, 12.0, 0.5);
    fill(&mut g, 0.0, 2.5, 12.0, 3.0);
    g
}

#[test]
fn it_follows_a_straight_corridor_to_the_goal() {
    let mut map = costmap(&corridor());
    let mut planner = LocalPlanner::default();
    let goal = p(11.0, 1.5);
    let path = [p(1.0, 1.5), goal];
    let run = drive(
        &mut map,
        &mut planner,
        Trip { path: &path, start: at_rest(1.0, 1.5, 0.0), goal, people: &[] },
        30.0,
        0.0,
    );
    assert!(run.arrived, "{run:?}");
    assert!(run.max_cost < INSCRIBED, "touched cost {}", run.max_cost);
    // 10 m at up to 1 m/s, with a second or so to speed up and slow down.
    assert!(run.seconds < 13.0, "took {} s", run.seconds);
    assert!((run.robot.y - 1.5).abs() < 0.1, "drifted to y = {}", run.robot.y);
}

#[test]
fn it_follows_an_l_shaped_path_round_a_corner() {
    // A 1.6 m corridor east along the bottom, then north up the east side.
    let mut g = room(10.0, 10.0);
    fill(&mut g, 0.0, 1.8, 7.6, 10.0);
    let mut map = costmap(&g);
    let (start, goal) = (p(1.0, 1.0), p(8.4, 9.0));
    let path = Planner::default().plan(&map, start, goal).expect("a route round the corner");
    assert!(path.points.len() >= 3, "the path turns: {:?}", path.points);
    let mut planner = LocalPlanner::default();
    let run = drive(
        &mut map,
        &mut planner,
        Trip { path: &path.points, start: at_rest(1.0, 1.0, 0.0), goal, people: &[] },
        40.0,
        0.0,
    );
    assert!(run.arrived, "{run:?}");
    assert!(run.max_cost < INSCRIBED, "touched cost {}", run.max_cost);
}

#[test]
fn it_slows_down_near_the_goal_and_stops_there() {
    let mut map = costmap(&corridor());
    let mut planner = LocalPlanner::default();
    let goal = p(8.0, 1.5);
    let path = [p(1.0, 1.5), goal];
    let run = drive(
        &mut map,
        &mut planner,
        Trip { path: &path, start: at_rest(1.0, 1.5, 0.0), goal, people: &[] },
        30.0,
        3.0,
    );
    assert!(run.arrived, "{run:?}");
    // At full speed it would cross the tolerance at 1 m/s; it arrives slowing.
    assert!(run.arrival_speed < 0.5, "arrived at {} m/s", run.arrival_speed);
    // Three seconds later it is (nearly) stopped, still within the tolerance.
    let end = p(run.robot.x, run.robot.y);
    assert!((end - goal).norm() < TOLERANCE, "settled at {end:?}");
    assert!(run.robot.v.abs() < 0.05, "still moving at {} m/s", run.robot.v);
}

#[test]
fn it_turns_on_the_spot_when_the_path_is_behind() {
    let mut map = costmap(&room(8.0, 6.0));
    let mut planner = LocalPlanner::default();
    let goal = p(1.5, 3.0);
    let path = [p(5.0, 3.0), goal];
    let config = *planner.config();
    // Facing +x at rest while the path goes to -x.
    let first = planner
        .step(&LocalInput {
            pose: (5.0, 3.0, 0.0),
            velocity: (0.0, 0.0),
            path: &path,
            goal,
            costmap: &map,
            people: &[],
            period: PERIOD,
        })
        .expect("free space");
    assert_eq!(first.v, 0.0, "{first:?}");
    assert!(first.w.abs() > 0.0, "{first:?}");
    // In closed loop it turns round before it drives off, then gets there.
    let mut robot = at_rest(5.0, 3.0, 0.0);
    for _ in 0..40 {
        let cmd = planner
            .step(&LocalInput {
                pose: (robot.x, robot.y, robot.th),
                velocity: (robot.v, robot.w),
                path: &path,
                goal,
                costmap: &map,
                people: &[],
                period: PERIOD,
            })
            .expect("free space");
        assert_within_window(&config, (robot.v, robot.w), cmd);
        (robot.v, robot.w) = (cmd.v, cmd.w);
        robot.x += robot.v * PERIOD * robot.th.cos();
        robot.y += robot.v * PERIOD * robot.th.sin();
        robot.th += robot.w * PERIOD;
        let facing_away = robot.th.cos() > 0.0;
        if facing_away {
            let moved = (p(robot.x, robot.y) - p(5.0, 3.0)).norm();
            assert!(moved < 0.15, "drove {moved} m while still facing away ({robot:?})");
        }
    }
    assert!(robot.th.cos() < -0.9, "still not facing the path: {robot:?}");
    let run = drive(&mut map, &mut planner, Trip { path: &path, start: robot, goal, people: &[] }, 20.0, 0.0);
    assert!(run.arrived, "{run:?}");
}

#[test]
fn it_keeps_its_distance_from_a_person_standing_on_the_path() {
    // A hall 5 m wide; the path runs straight through someone standing in the middle.
    let mut map = costmap(&room(12.0, 5.0));
    let mut planner = LocalPlanner::default();
    let goal = p(11.0, 2.5);
    let path = [p(1.0, 2.5), goal];
    let person = LocalPerson { position: p(6.0, 2.5), velocity: Vector2::zeros(), radius: 0.25 };
    let clearance = planner.config().people_clearance;
    let run = drive(
        &mut map,
        &mut planner,
        Trip { path: &path, start: at_rest(1.0, 2.5, 0.0), goal, people: &[person] },
        40.0,
        0.0,
    );
    assert!(run.arrived, "{run:?}");
    assert!(run.max_cost < INSCRIBED, "touched cost {}", run.max_cost);
    assert!(run.min_gap >= clearance - 0.05, "came within {} m of the person", run.min_gap);
}

#[test]
fn it_gets_out_of_the_way_of_a_person_walking_at_it() {
    // A hall 4 m wide; someone walks down the middle at 1 m/s towards the robot, not
    // swerving, along the robot's own path.
    let mut map = costmap(&room(14.0, 4.0));
    let mut planner = LocalPlanner::default();
    let goal = p(13.0, 2.0);
    let path = [p(1.0, 2.0), goal];
    let walker = LocalPerson { position: p(10.0, 2.0), velocity: Vector2::new(-1.0, 0.0), radius: 0.25 };
    let run = drive(
        &mut map,
        &mut planner,
        Trip { path: &path, start: at_rest(1.0, 2.0, 0.0), goal, people: &[walker] },
        40.0,
        0.0,
    );
    assert!(run.arrived, "{run:?}");
    assert!(run.max_cost < INSCRIBED, "touched cost {}", run.max_cost);
    // Never inside the intimate zone (0.45 m from the walker's centre is 0.2 m from their
    // surface), let alone touching.
    assert!(run.min_gap >= 0.2 - 0.02, "came within {} m of the walker", run.min_gap);
}

#[test]
fn boxed_in_it_has_no_admissible_velocity() {
    let mut g = room(6.0, 6.0);
    fill(&mut g, 2.0, 2.0, 4.0, 4.0);
    let map = costmap(&g);
    let mut planner = LocalPlanner::default();
    let goal = p(5.0, 5.0);
    let path = [p(1.0, 3.0), goal];
    let base = LocalInput {
        pose: (1.0, 3.0, 0.0),
        velocity: (0.0, 0.0),
        path: &path,
        goal,
        costmap: &map,
        people: &[],
        period: PERIOD,
    };
    assert!(planner.step(&base).is_ok());
    assert!(!planner.last_trajectory().is_empty());
    // Inside the robot radius of the block: nothing is admissible, not even standing still.
    let inside = LocalInput { pose: (1.8, 3.0, 0.0), ..base };
    assert_eq!(planner.step(&inside), Err(LocalError::NoAdmissibleVelocity));
    assert!(planner.last_trajectory().is_empty());
    // Rushing at the block at full speed 0.27 m short of the inscribed band: it cannot
    // brake in time (0.45 m) nor turn away, and the planner says so rather than pretend.
    let rushing = LocalInput { pose: (1.4, 3.0, 0.0), velocity: (1.0, 0.0), ..base };
    assert_eq!(planner.step(&rushing), Err(LocalError::NoAdmissibleVelocity));
    // Off the map, or not a number.
    let outside = LocalInput { pose: (-1.0, 3.0, 0.0), ..base };
    assert_eq!(planner.step(&outside), Err(LocalError::NoAdmissibleVelocity));
    let nan = LocalInput { pose: (f64::NAN, 3.0, 0.0), ..base };
    assert_eq!(planner.step(&nan), Err(LocalError::NoAdmissibleVelocity));
    let text = LocalError::NoAdmissibleVelocity.to_string();
    assert!(text.len() > 20 && text == text.to_lowercase(), "{text}");
}

#[test]
fn it_brakes_when_braking_is_all_that_is_safe() {
    // A dead end 1.2 m wide: the robot runs at 1 m/s towards its end wall, which is 1.1 m
    // away (0.73 m to the inscribed band). Every constant velocity the window allows runs
    // into it within the horizon and turning does not fit, but braking stops in 0.5 m.
    let mut g = room(8.0, 4.0);
    fill(&mut g, 0.0, 0.0, 8.0, 1.4);
    fill(&mut g, 0.0, 2.6, 8.0, 4.0);
    fill(&mut g, 6.0, 0.0, 8.0, 4.0);
    let mut map = costmap(&g);
    let mut planner = LocalPlanner::default();
    let goal = p(7.0, 2.0); // beyond the wall, so the critics want to push on
    let path = [p(4.9, 2.0), goal];
    let robot = Robot { x: 4.9, y: 2.0, th: 0.0, v: 1.0, w: 0.0 };
    let cmd = planner
        .step(&LocalInput {
            pose: (robot.x, robot.y, robot.th),
            velocity: (robot.v, robot.w),
            path: &path,
            goal,
            costmap: &map,
            people: &[],
            period: PERIOD,
        })
        .expect("braking is safe");
    assert!((cmd.v - 0.9).abs() < 1e-9, "{cmd:?}");
    let run = drive(&mut map, &mut planner, Trip { path: &path, start: robot, goal, people: &[] }, 3.0, 0.0);
    assert!(!run.arrived);
    assert!(run.max_cost < INSCRIBED, "touched cost {}", run.max_cost);
    // It may creep up to the band, as slowly as it needs to be able to stop.
    assert!(run.robot.v.abs() < 0.05, "{:?}", run.robot);
    assert!(run.robot.x < 6.0 - 0.3, "{:?}", run.robot);
}

#[test]
fn every_command_is_inside_the_dynamic_window() {
    let map = costmap(&room(8.0, 8.0));
    let config = LocalConfig::default();
    let mut planner = LocalPlanner::new(config);
    let goal = p(7.0, 7.0);
    let path = [p(4.0, 4.0), p(4.0, 7.0), goal];
    // A spread of current velocities, including ones beyond the limits.
    for (i, v) in [-0.3, 0.0, 0.05, 0.4, 1.0, 1.3].into_iter().enumerate() {
        for w in [-2.0, -1.5, -0.2, 0.0, 0.7, 1.5, 1.9] {
            let input = LocalInput {
                pose: (4.0, 4.0, i as f64),
                velocity: (v, w),
                path: &path,
                goal,
                costmap: &map,
                people: &[],
                period: PERIOD,
            };
            let cmd = planner.step(&input).expect("free space");
            let eps = 1e-9;
            assert!((cmd.v - v).abs() <= config.max_accel * PERIOD + eps, "from {v}: {cmd:?}");
            assert!((cmd.w - w).abs() <= config.max_turn_accel * PERIOD + eps, "from {w}: {cmd:?}");
            if (-config.max_reverse..=config.max_speed).contains(&v) {
                assert!(cmd.v >= -config.max_reverse - eps && cmd.v <= config.max_speed + eps, "{cmd:?}");
            }
            if w.abs() <= config.max_turn_rate {
                assert!(cmd.w.abs() <= config.max_turn_rate + eps, "{cmd:?}");
            }
        }
    }
}

#[test]
fn steps_are_deterministic_and_the_trajectory_starts_at_the_robot() {
    let mut map = costmap(&room(10.0, 6.0));
    let people = [
        LocalPerson { position: p(5.0, 3.2), velocity: Vector2::new(-0.5, 0.1), radius: 0.25 },
        LocalPerson { position: p(7.0, 2.0), velocity: Vector2::zeros(), radius: 0.3 },
    ];
    map.set_people(&[PersonCost { x: 5.0, y: 3.2, heading: 3.0, speed: 0.5 }]);
    let goal = p(9.0, 3.0);
    let path = [p(1.0, 3.0), p(5.0, 3.0), goal];
    let input = LocalInput {
        pose: (1.0, 3.0, 0.1),
        velocity: (0.5, 0.1),
        path: &path,
        goal,
        costmap: &map,
        people: &people,
        period: PERIOD,
    };
    let mut a = LocalPlanner::default();
    let mut b = LocalPlanner::default();
    let first = a.step(&input).expect("free space");
    let trajectory = a.last_trajectory().to_vec();
    assert_eq!(b.step(&input), Ok(first));
    assert_eq!(b.last_trajectory(), &trajectory[..]);
    assert_eq!(a.step(&input), Ok(first));
    assert_eq!(a.last_trajectory(), &trajectory[..]);
    let c = a.config();
    let steps = (c.sim_time / c.sim_step).ceil() as usize;
    assert_eq!(trajectory.len(), steps + 1);
    assert_eq!(trajectory[0], p(1.0, 3.0));
    // It moves forward along the path.
    let end = trajectory[steps];
    assert!(end.x > 1.5 && (end.y - 3.0).abs() < 0.5, "{end:?}");
}

#[test]
fn it_keeps_its_distance_wherever_people_stand_or_walk() {
    // Standing a little to either side of the path, or on it.
    for dy in [-0.4, -0.1, 0.05, 0.3, 0.6] {
        let mut map = costmap(&room(12.0, 5.0));
        let mut planner = LocalPlanner::default();
        let goal = p(11.0, 2.5);
        let path = [p(1.0, 2.5), goal];
        let person = LocalPerson { position: p(6.0, 2.5 + dy), velocity: Vector2::zeros(), radius: 0.25 };
        let clearance = planner.config().people_clearance;
        let run = drive(
            &mut map,
            &mut planner,
            Trip { path: &path, start: at_rest(1.0, 2.5, 0.0), goal, people: &[person] },
            40.0,
            0.0,
        );
        assert!(run.arrived, "standing {dy} off the path: {run:?}");
        assert!(run.min_gap >= clearance - 0.05, "standing {dy} off the path: {run:?}");
    }
    // Walking at the robot, off its line or on it, slower or faster.
    for (dy, speed) in [(0.2, 1.0), (-0.3, 1.3), (0.0, 0.6), (0.5, 1.0)] {
        let mut map = costmap(&room(14.0, 4.0));
        let mut planner = LocalPlanner::default();
        let goal = p(13.0, 2.0);
        let path = [p(1.0, 2.0), goal];
        let walker = LocalPerson { position: p(10.0, 2.0 + dy), velocity: Vector2::new(-speed, 0.0), radius: 0.25 };
        let run = drive(
            &mut map,
            &mut planner,
            Trip { path: &path, start: at_rest(1.0, 2.0, 0.0), goal, people: &[walker] },
            40.0,
            0.0,
        );
        assert!(run.arrived, "walking {dy} off the line at {speed} m/s: {run:?}");
        assert!(run.max_cost < INSCRIBED, "walking {dy} off the line at {speed} m/s: {run:?}");
        assert!(run.min_gap >= 0.2 - 0.02, "walking {dy} off the line at {speed} m/s: {run:?}");
    }
}

#[test]
fn odd_configs_and_inputs_do_not_panic() {
    let map = costmap(&room(6.0, 6.0));
    let goal = p(5.0, 5.0);
    let path = [p(1.0, 1.0), goal];
    let input = LocalInput {
        pose: (1.0, 1.0, 0.0),
        velocity: (0.0, 0.0),
        path: &path,
        goal,
        costmap: &map,
        people: &[],
        period: PERIOD,
    };
    let odd = [
        LocalConfig { max_turn_rate: f64::NAN, ..LocalConfig::default() },
        LocalConfig { max_speed: f64::INFINITY, max_reverse: -1.0, ..LocalConfig::default() },
        LocalConfig { sim_step: 0.0, sim_time: f64::NAN, speed_samples: 0, turn_samples: 0, ..LocalConfig::default() },
    ];
    for config in odd {
        let mut planner = LocalPlanner::new(config);
        let _ = planner.step(&input);
        let _ = planner.step(&LocalInput { velocity: (f64::NAN, f64::INFINITY), period: f64::NAN, ..input });
        let _ = planner.step(&LocalInput { path: &[], people: &[], ..input });
    }
    // An empty path means straight to the goal.
    let mut planner = LocalPlanner::default();
    let cmd = planner.step(&LocalInput { path: &[], pose: (1.0, 1.0, std::f64::consts::FRAC_PI_4), ..input });
    assert!(cmd.is_ok_and(|c| c.v > 0.0), "{cmd:?}");
}
