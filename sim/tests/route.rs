//! Routes for people: straight where nothing is in the way, round boxes and wall ends,
//! through doors, nowhere when the goal is walled off.

mod support;
use support::room;

use arbor_sim::geometry::{Point2, Vector2};
use arbor_sim::human::route::Router;
use arbor_sim::map::{StaticMap, OBSTACLE_HEIGHT};
use arbor_sim::scenario::{Obstacle, Scenario, Shape, Wall};

/// A person's body radius, metres (the scenario default).
const RADIUS: f64 = 0.3;

fn with_box(mut scenario: Scenario, center: (f64, f64), half: (f64, f64)) -> Scenario {
    scenario.obstacles.push(Obstacle {
        name: Some("table".into()),
        shape: Shape::Box {
            center: Point2::new(center.0, center.1),
            half_extents: Vector2::new(half.0, half.1),
            angle: 0.0,
        },
        height: OBSTACLE_HEIGHT,
    });
    scenario
}

fn with_wall(mut scenario: Scenario, points: &[(f64, f64)], closed: bool) -> Scenario {
    scenario.walls.push(Wall {
        points: points.iter().map(|&(x, y)| Point2::new(x, y)).collect(),
        thickness: 0.2,
        closed,
    });
    scenario
}

fn p(x: f64, y: f64) -> Point2<f64> {
    Point2::new(x, y)
}

/// Routes `from` → `to` for a person of `RADIUS` in `scenario`.
fn plan(scenario: &Scenario, from: Point2<f64>, to: Point2<f64>) -> (StaticMap, Option<Vec<Point2<f64>>>) {
    let map = StaticMap::new(scenario);
    let route = Router::new(&map, RADIUS).route(&map, from, to);
    (map, route)
}

/// Every point of the polyline `from`, `route…`, sampled each centimetre, is clear for the disc.
fn assert_clear(map: &StaticMap, from: Point2<f64>, route: &[Point2<f64>]) {
    let mut a = from;
    for &b in route {
        let steps = ((b - a).norm() / 0.01).ceil().max(1.0) as usize;
        for i in 0..=steps {
            let q = a + (b - a) * (i as f64 / steps as f64);
            assert!(!map.blocked(q, RADIUS), "{q:?} on {a:?} → {b:?} is blocked; route {route:?}");
        }
        a = b;
    }
}

fn length(from: Point2<f64>, route: &[Point2<f64>]) -> f64 {
    let mut a = from;
    let mut total = 0.0;
    for &b in route {
        total += (b - a).norm();
        a = b;
    }
    total
}

/// Whether the polyline crosses the vertical line `x` somewhere with y in `lo..hi`.
fn crosses(from: Point2<f64>, route: &[Point2<f64>], x: f64, lo: f64, hi: f64) -> bool {
    let mut a = from;
    for &b in route {
        if (a.x - x) * (b.x - x) <= 0.0 && a.x != b.x {
            let y = a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x);
            if y > lo && y < hi {
                return true;
            }
        }
        a = b;
    }
    false
}

#[test]
fn a_clear_straight_line_is_one_waypoint() {
    let (_, route) = plan(&room(), p(3.0, 5.0), p(15.0, 5.0));
    assert_eq!(route, Some(vec![p(15.0, 5.0)]));
    // Diagonally, and close along a wall (0.45 m from its face, more than the body).
    let (_, route) = plan(&room(), p(2.0, 2.0), p(17.0, 8.0));
    assert_eq!(route, Some(vec![p(17.0, 8.0)]));
    let (_, route) = plan(&room(), p(2.0, 0.55), p(17.0, 0.55));
    assert_eq!(route, Some(vec![p(17.0, 0.55)]));
}

#[test]
fn a_goal_behind_a_box_is_reached_round_it() {
    let scenario = with_box(room(), (10.0, 5.0), (1.0, 2.0));
    let (from, to) = (p(6.0, 5.0), p(14.0, 5.0));
    let (map, route) = plan(&scenario, from, to);
    let route = route.expect("a route");
    assert_eq!(route.last(), Some(&to));
    assert!(route.len() >= 2 && route.len() <= 4, "few corners: {route:?}");
    assert_clear(&map, from, &route);
    // Past the box's top or bottom edge, body and all.
    assert!(route.iter().any(|q| (q.y - 5.0).abs() > 2.0 + RADIUS), "{route:?}");
}

#[test]
fn a_goal_round_a_wall_end_is_reached_past_the_end() {
    // A partition from the floor to y = 7; the goal is straight across it.
    let scenario = with_wall(room(), &[(10.0, 0.0), (10.0, 7.0)], false);
    let (from, to) = (p(7.0, 3.0), p(13.0, 3.0));
    let (map, route) = plan(&scenario, from, to);
    let route = route.expect("a route");
    assert_eq!(route.last(), Some(&to));
    assert_clear(&map, from, &route);
    assert!(crosses(from, &route, 10.0, 7.1 + RADIUS, 10.0), "{route:?}");
    assert!(route.len() <= 4, "few corners: {route:?}");
}

#[test]
fn a_goal_in_the_next_room_is_reached_through_the_door() {
    // A wall across the room with a door 1 m wide between its faces (y 6.1..7.1).
    let scenario =
        with_wall(with_wall(room(), &[(10.0, 0.0), (10.0, 6.0)], false), &[(10.0, 7.2), (10.0, 10.0)], false);
    let (from, to) = (p(5.0, 2.0), p(15.0, 2.0));
    let (map, route) = plan(&scenario, from, to);
    let route = route.expect("a route");
    assert_eq!(route.last(), Some(&to));
    assert_clear(&map, from, &route);
    assert!(crosses(from, &route, 10.0, 6.0, 7.2), "through the door: {route:?}");
    // Straight to the door and straight on: no detours.
    assert!(route.len() <= 4, "few corners: {route:?}");
}

#[test]
fn a_narrow_door_still_lets_a_person_through() {
    // 0.7 m between the wall faces: wider than the body (0.6 m), narrower than the body
    // with its comfortable margin (0.8 m).
    let scenario =
        with_wall(with_wall(room(), &[(10.0, 0.0), (10.0, 6.0)], false), &[(10.0, 6.9), (10.0, 10.0)], false);
    let (from, to) = (p(5.0, 2.0), p(15.0, 2.0));
    let (map, route) = plan(&scenario, from, to);
    let route = route.expect("a route");
    assert_eq!(route.last(), Some(&to));
    assert!(crosses(from, &route, 10.0, 6.0, 6.9), "through the door: {route:?}");
    assert_clear(&map, from, &route);
}

#[test]
fn a_walled_off_goal_has_no_route() {
    // A closed 3 × 3 m enclosure round the goal.
    let scenario = with_wall(room(), &[(13.5, 3.5), (16.5, 3.5), (16.5, 6.5), (13.5, 6.5)], true);
    let (_, route) = plan(&scenario, p(5.0, 5.0), p(15.0, 5.0));
    assert_eq!(route, None);
    // And out of it the same.
    let (_, route) = plan(&scenario, p(15.0, 5.0), p(5.0, 5.0));
    assert_eq!(route, None);
    // A door too narrow for the body (0.3 m between the faces) is no way through either.
    let scenario =
        with_wall(with_wall(room(), &[(10.0, 0.0), (10.0, 6.0)], false), &[(10.0, 6.5), (10.0, 10.0)], false);
    let (_, route) = plan(&scenario, p(5.0, 2.0), p(15.0, 2.0));
    assert_eq!(route, None);
}

#[test]
fn a_goal_inside_an_obstacle_ends_at_the_nearest_free_spot() {
    // A 3 × 1.6 m table; its long sides are nearest the centre, 0.8 m away.
    let scenario = with_box(room(), (10.0, 5.0), (1.5, 0.8));
    let (from, to) = (p(4.0, 5.0), p(10.0, 5.0));
    let (map, route) = plan(&scenario, from, to);
    let route = route.expect("a route");
    let end = *route.last().expect("a waypoint");
    assert!(!map.blocked(end, RADIUS), "{end:?}");
    // The nearest a disc can stand is 0.8 + 0.3 m from the centre; the grid may hold it a
    // margin and a cell further off.
    let off = (end - to).norm();
    assert!((0.8 + RADIUS..=0.8 + RADIUS + 0.35).contains(&off), "{end:?} is {off} m off");
    assert!((end.x - 10.0).abs() < 0.3, "{end:?}");
    assert_clear(&map, from, &route);
}

#[test]
fn the_route_round_a_box_is_close_to_the_shortest() {
    // A 2 × 2 m box between start and goal. The shortest path for a disc of radius r runs
    // tangent to the box's rounded corners (circles of r round (9, 6) and (11, 6)) and
    // along its top: two tangents of √(10 − r²), two arcs of r·α and the 2 m top, where α
    // is the tangent's angle above the horizontal.
    let scenario = with_box(room(), (10.0, 5.0), (1.0, 1.0));
    let (from, to) = (p(6.0, 5.0), p(14.0, 5.0));
    let (map, route) = plan(&scenario, from, to);
    let route = route.expect("a route");
    assert_clear(&map, from, &route);
    let r = RADIUS;
    let alpha = (1.0f64 / 3.0).atan() + (r / 10f64.sqrt()).asin();
    let shortest = 2.0 * (10.0 - r * r).sqrt() + 2.0 * r * alpha + 2.0;
    let got = length(from, &route);
    assert!(got >= shortest - 1e-9, "{got} shorter than the shortest {shortest}");
    assert!(got <= 1.1 * shortest, "{got} vs shortest {shortest}: {route:?}");
}

#[test]
fn a_start_pressed_into_a_wall_still_gets_out() {
    // The crowd pushed the person 5 cm into the table's side.
    let scenario = with_box(room(), (10.0, 5.0), (1.0, 2.0));
    let from = p(8.75, 5.0);
    let to = p(14.0, 5.0);
    let (map, route) = plan(&scenario, from, to);
    assert!(map.blocked(from, RADIUS));
    let route = route.expect("a route");
    assert_eq!(route.last(), Some(&to));
    // From the first waypoint on, the route is clear.
    assert_clear(&map, route[0], &route[1..]);
}

#[test]
fn routes_are_deterministic() {
    let scenario = with_wall(with_box(room(), (7.0, 5.0), (1.0, 1.5)), &[(12.0, 0.0), (12.0, 6.0)], false);
    let map = StaticMap::new(&scenario);
    let a = Router::new(&map, RADIUS);
    let b = Router::new(&StaticMap::new(&scenario), RADIUS);
    for (from, to) in [(p(3.0, 5.0), p(16.0, 2.0)), (p(16.0, 2.0), p(3.0, 5.0)), (p(7.0, 1.0), p(7.0, 9.0))] {
        let first = a.route(&map, from, to).expect("a route");
        assert_eq!(a.route(&map, from, to).as_ref(), Some(&first));
        assert_eq!(b.route(&map, from, to).as_ref(), Some(&first));
        assert_clear(&map, from, &first);
    }
}

#[test]
fn random_routes_in_a_cluttered_room_are_clear_and_arrive() {
    // Tables at angles, pillars and a partition with a door.
    let mut scenario = with_wall(room(), &[(12.0, 0.0), (12.0, 4.0)], false);
    scenario = with_wall(scenario, &[(12.0, 5.2), (12.0, 10.0)], false);
    for (i, &(x, y)) in [(3.0, 3.0), (6.0, 6.5), (8.5, 2.5), (15.0, 7.0), (17.0, 3.0)].iter().enumerate() {
        scenario.obstacles.push(Obstacle {
            name: None,
            shape: Shape::Box { center: p(x, y), half_extents: Vector2::new(0.9, 0.45), angle: 0.4 * i as f64 },
            height: OBSTACLE_HEIGHT,
        });
    }
    for &(x, y) in &[(5.0, 8.5), (10.0, 5.0), (14.5, 2.0)] {
        scenario.obstacles.push(Obstacle {
            name: None,
            shape: Shape::Circle { center: p(x, y), radius: 0.3 },
            height: OBSTACLE_HEIGHT,
        });
    }
    let map = StaticMap::new(&scenario);
    let router = Router::new(&map, RADIUS);
    // A fixed linear congruential sequence: the same points every run.
    let mut state = 7u64;
    let mut next = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut routed = 0;
    while routed < 40 {
        let (from, to) = (p(next() * 20.0, next() * 10.0), p(next() * 20.0, next() * 10.0));
        // Ends with a little room of their own (an end already touching something may
        // come as close again, by the tests' tolerance).
        if map.blocked(from, RADIUS + 0.02) || map.blocked(to, RADIUS + 0.02) {
            continue;
        }
        let route = router.route(&map, from, to).expect("one connected room");
        assert_eq!(route.last(), Some(&to));
        assert_clear(&map, from, &route);
        routed += 1;
    }
}
