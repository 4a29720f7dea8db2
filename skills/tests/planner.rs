//! The costmap and the A* global planner on small hand-made maps.

mod support;

use arbor_skills::motion::costmap::{
    is_lethal, Costmap, CostmapConfig, CostmapError, PersonCost, StaticGrid, INSCRIBED, LETHAL,
};
use arbor_skills::motion::planner::{Path, PlanError, Planner, PlannerConfig};
use nalgebra::Point2;
use support::grids::{fill, grid, room, RES};

const ROBOT_RADIUS: f64 = 0.3;

fn costmap(g: &StaticGrid) -> Costmap {
    Costmap::new(g, CostmapConfig::default()).expect("a valid grid")
}

fn p(x: f64, y: f64) -> Point2<f64> {
    Point2::new(x, y)
}

/// Points along the path every quarter cell, ends included.
fn samples(path: &Path) -> Vec<Point2<f64>> {
    let mut out = Vec::new();
    for w in path.points.windows(2) {
        let n = ((w[1] - w[0]).norm() / (RES / 4.0)).ceil().max(1.0) as usize;
        for i in 0..n {
            out.push(w[0] + (w[1] - w[0]) * (i as f64 / n as f64));
        }
    }
    out.extend(path.points.last());
    out
}

fn assert_never_lethal(map: &Costmap, path: &Path) {
    for q in samples(path) {
        let c = map.cost_at(q).expect("the path stays on the map");
        assert!(!is_lethal(c), "the path enters a lethal cell at {q:?} (cost {c})");
    }
}

/// The least distance from any path sample to any occupied cell's square.
fn clearance(g: &StaticGrid, path: &Path) -> f64 {
    let mut best = f64::INFINITY;
    for q in samples(path) {
        let (qc, qr) = ((q.x / RES) as isize, (q.y / RES) as isize);
        let span = 30; // 1.5 m is plenty to find anything nearer than the robot radius
        for row in (qr - span).max(0)..=(qr + span).min(g.height as isize - 1) {
            for col in (qc - span).max(0)..=(qc + span).min(g.width as isize - 1) {
                if !g.cells[row as usize * g.width + col as usize] {
                    continue;
                }
                let (x0, y0) = (col as f64 * RES, row as f64 * RES);
                let dx = (x0 - q.x).max(0.0).max(q.x - (x0 + RES));
                let dy = (y0 - q.y).max(0.0).max(q.y - (y0 + RES));
                best = best.min((dx * dx + dy * dy).sqrt());
            }
        }
    }
    best
}

fn min_distance_to(path: &Path, who: Point2<f64>) -> f64 {
    samples(path).iter().map(|q| (q - who).norm()).fold(f64::INFINITY, f64::min)
}

#[test]
fn a_straight_path_in_free_space_is_as_long_as_the_straight_line() {
    let map = costmap(&grid(10.0, 8.0));
    let (a, b) = (p(1.0, 1.0), p(9.0, 6.3));
    let path = Planner::default().plan(&map, a, b).expect("a path");
    assert_eq!(path.points.first(), Some(&a));
    assert_eq!(path.points.last(), Some(&b));
    let straight = (b - a).norm();
    assert!(path.length() <= straight * 1.001, "length {} against {straight}", path.length());
    assert!(path.points.len() <= 3, "smoothing leaves {} points", path.points.len());
}

#[test]
fn the_path_goes_round_an_obstacle_and_never_enters_a_lethal_cell() {
    let mut g = room(10.0, 10.0);
    fill(&mut g, 4.0, 2.0, 6.0, 8.0);
    let map = costmap(&g);
    let (a, b) = (p(2.0, 5.0), p(8.0, 5.0));
    let path = Planner::default().plan(&map, a, b).expect("a path");
    assert_never_lethal(&map, &path);
    assert!(path.length() > 8.0, "it must go round the box, not {}", path.length());
    assert!(clearance(&g, &path) >= ROBOT_RADIUS);
}

#[test]
fn the_path_finds_the_door() {
    let mut g = room(10.0, 10.0);
    // A wall across the room with a 1 m door at x ∈ [7, 8].
    fill(&mut g, 0.0, 4.9, 7.0, 5.1);
    fill(&mut g, 8.0, 4.9, 10.0, 5.1);
    let map = costmap(&g);
    let path = Planner::default().plan(&map, p(2.0, 2.0), p(2.0, 8.0)).expect("a path through the door");
    assert_never_lethal(&map, &path);
    let crossing = samples(&path).into_iter().find(|q| (q.y - 5.0).abs() < RES).expect("the path crosses y = 5");
    assert!(crossing.x > 7.0 && crossing.x < 8.0, "crosses the wall at x = {}", crossing.x);
    assert!(clearance(&g, &path) >= ROBOT_RADIUS);
}

#[test]
fn a_walled_off_goal_has_no_path() {
    let mut g = room(10.0, 10.0);
    // A closed box round (7.5, 7.5).
    fill(&mut g, 6.0, 6.0, 9.0, 6.2);
    fill(&mut g, 6.0, 8.8, 9.0, 9.0);
    fill(&mut g, 6.0, 6.0, 6.2, 9.0);
    fill(&mut g, 8.8, 6.0, 9.0, 9.0);
    let map = costmap(&g);
    let mut planner = Planner::default();
    assert_eq!(planner.plan(&map, p(2.0, 2.0), p(7.5, 7.5)), Err(PlanError::NoPath));
    assert_eq!(PlanError::NoPath.to_string(), "no path connects the start to the goal");
    // The planner is still usable afterwards.
    assert!(planner.plan(&map, p(2.0, 2.0), p(3.0, 8.0)).is_ok());
}

#[test]
fn blocked_and_outside_ends_give_their_errors() {
    let mut g = room(10.0, 10.0);
    fill(&mut g, 4.0, 4.0, 6.0, 6.0);
    let map = costmap(&g);
    let mut planner = Planner::default();
    assert_eq!(planner.plan(&map, p(5.0, 5.0), p(8.0, 8.0)), Err(PlanError::StartBlocked));
    assert_eq!(planner.plan(&map, p(8.0, 8.0), p(5.0, 5.0)), Err(PlanError::GoalBlocked));
    // Within the robot radius of the box is as blocked as inside it.
    assert_eq!(planner.plan(&map, p(8.0, 8.0), p(6.2, 5.0)), Err(PlanError::GoalBlocked));
    assert_eq!(planner.plan(&map, p(-1.0, 5.0), p(8.0, 8.0)), Err(PlanError::OutsideMap));
    assert_eq!(planner.plan(&map, p(2.0, 2.0), p(8.0, 10.5)), Err(PlanError::OutsideMap));
    assert_eq!(planner.plan(&map, p(f64::NAN, 2.0), p(8.0, 8.0)), Err(PlanError::OutsideMap));
    for e in [PlanError::StartBlocked, PlanError::GoalBlocked, PlanError::NoPath, PlanError::OutsideMap] {
        let text = e.to_string();
        assert_eq!(text, text.to_lowercase());
    }
    // A goal in the inflated band beyond the robot radius is fine.
    let near = p(6.5, 5.0);
    let c = map.cost_at(near).expect("on the map");
    assert!(c > 0 && !is_lethal(c), "cost {c}");
    assert!(planner.plan(&map, p(8.0, 8.0), near).is_ok());
    // The nearest free cell to a blocked goal is just outside the inscribed band.
    let free = map.nearest_free(p(5.0, 6.1)).expect("somewhere is free");
    assert!(!is_lethal(map.cost_at(free).expect("on the map")));
    assert!((free.x - 5.0).abs() < RES && free.y > 6.3 && free.y < 6.5, "nearest free {free:?}");
    assert!(planner.plan(&map, p(8.0, 8.0), free).is_ok());
}

#[test]
fn inflation_keeps_the_path_away_from_walls() {
    let mut g = room(12.0, 6.0);
    // Pillars and a ledge the straight line would graze.
    fill(&mut g, 3.0, 2.6, 3.4, 3.0);
    fill(&mut g, 6.0, 0.0, 6.2, 2.7);
    fill(&mut g, 8.5, 3.2, 9.0, 6.0);
    let map = costmap(&g);
    let path = Planner::default().plan(&map, p(0.6, 3.0), p(11.4, 3.0)).expect("a path");
    assert_never_lethal(&map, &path);
    let gap = clearance(&g, &path);
    assert!(gap >= ROBOT_RADIUS, "clearance {gap}");
    // Costs beyond the inscribed band make it keep more than the bare minimum where it can.
    assert!(gap > ROBOT_RADIUS + 0.05, "clearance {gap}");
}

#[test]
fn the_costmap_has_nav2_bands() {
    let mut g = grid(6.0, 6.0);
    fill(&mut g, 3.0, 0.0, 3.05, 6.0); // one column of cells, x ∈ [3.0, 3.05)
    let map = costmap(&g);
    let at = |x: f64| map.cost_at(p(x, 3.0)).expect("on the map");
    assert_eq!(at(3.02), LETHAL);
    assert_eq!(at(3.2), INSCRIBED);
    let (near, mid, far) = (at(3.5), at(3.75), at(3.95));
    assert!(near < INSCRIBED && near > mid && mid > far && far > 0, "{near} {mid} {far}");
    assert_eq!(at(4.2), 0);
}

#[test]
fn social_costs_bend_the_path_away_from_a_persons_front() {
    let g = room(12.0, 8.0);
    let mut map = costmap(&g);
    let mut planner = Planner::default();
    let (a, b) = (p(1.0, 4.0), p(11.0, 4.0));
    let person = p(6.0, 5.0);
    let bare = planner.plan(&map, a, b).expect("a path");
    // Facing the path (−y).
    map.set_people(&[PersonCost { x: person.x, y: person.y, heading: -std::f64::consts::FRAC_PI_2, speed: 0.0 }]);
    let facing = planner.plan(&map, a, b).expect("a path");
    map.set_people(&[PersonCost { x: person.x, y: person.y, heading: std::f64::consts::FRAC_PI_2, speed: 0.0 }]);
    let away = planner.plan(&map, a, b).expect("a path");
    let (d_bare, d_facing, d_away) =
        (min_distance_to(&bare, person), min_distance_to(&facing, person), min_distance_to(&away, person));
    assert!(d_facing > d_bare + 0.3, "facing {d_facing} against no people {d_bare}");
    assert!(d_facing > d_away, "facing {d_facing} against facing away {d_away}");
    assert!(d_facing > 1.2, "the path stays out of the personal zone in front: {d_facing}");
    // The person's cost is larger in front than behind, and more so when walking.
    map.set_people(&[PersonCost { x: 6.0, y: 4.0, heading: 0.0, speed: 0.0 }]);
    let (front, back) = (map.cost_at(p(7.0, 4.0)), map.cost_at(p(5.0, 4.0)));
    assert!(front > back, "front {front:?} behind {back:?}");
    map.set_people(&[PersonCost { x: 6.0, y: 4.0, heading: 0.0, speed: 1.4 }]);
    let walking = map.cost_at(p(8.0, 4.0));
    map.set_people(&[PersonCost { x: 6.0, y: 4.0, heading: 0.0, speed: 0.0 }]);
    assert!(walking > map.cost_at(p(8.0, 4.0)));
    // The intimate zone is dearer than the personal zone, which is dearer than outside it.
    let (intimate, personal) = (map.cost_at(p(6.0, 4.3)), map.cost_at(p(6.0, 4.9)));
    assert!(intimate > personal && personal > map.cost_at(p(6.0, 5.6)), "{intimate:?} {personal:?}");
}

#[test]
fn moving_people_leave_no_trace() {
    let mut g = room(10.0, 10.0);
    fill(&mut g, 4.0, 4.0, 5.0, 5.0);
    let mut map = costmap(&g);
    let before = map.costs().to_vec();
    map.set_people(&[
        PersonCost { x: 3.0, y: 3.0, heading: 0.3, speed: 1.2 },
        PersonCost { x: 3.5, y: 3.2, heading: 2.0, speed: 0.5 },
        PersonCost { x: 9.8, y: 0.1, heading: -1.0, speed: 1.0 },
    ]);
    assert_ne!(map.costs(), &before[..]);
    // Obstacles stay lethal and social costs never are.
    for (&now, &was) in map.costs().iter().zip(&before) {
        assert!(now >= was);
        assert_eq!(is_lethal(now), is_lethal(was));
    }
    map.set_people(&[PersonCost { x: 7.0, y: 7.0, heading: 0.0, speed: 0.0 }]);
    assert_eq!(map.cost_at(p(3.0, 3.0)), Some(before[60 * 200 + 60]));
    map.set_people(&[]);
    assert_eq!(map.costs(), &before[..]);
}

#[test]
fn the_path_is_within_15_percent_of_the_geometric_optimum_round_a_wall() {
    let mut g = room(10.0, 10.0);
    fill(&mut g, 5.0, 0.0, 5.05, 6.0); // a wall from the bottom to y = 6
    let map = costmap(&g);
    let (a, b) = (p(2.0, 2.0), p(8.0, 2.0));
    let path = Planner::default().plan(&map, a, b).expect("a path");
    assert_never_lethal(&map, &path);
    // Round the wall's tip at the robot radius: a lower bound on any collision-free path.
    let tip = p(5.025, 6.0 + ROBOT_RADIUS);
    let optimum = (tip - a).norm() + (b - tip).norm();
    assert!(path.length() <= 1.15 * optimum, "length {} against optimum {optimum}", path.length());
    // And in open space with the goal off to the side, barely longer than straight.
    let path = Planner::default().plan(&map, p(1.0, 8.0), p(9.0, 7.0)).expect("a path");
    assert!(path.length() <= 1.15 * (p(9.0, 7.0) - p(1.0, 8.0)).norm());
}

/// A deterministic scatter of pillars.
fn pillars(seed: u64) -> StaticGrid {
    let mut g = room(15.0, 10.0);
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 33) as f64 / (1u64 << 31) as f64
    };
    for _ in 0..25 {
        let (x, y, s) = (1.5 + next() * 12.0, 1.0 + next() * 8.0, 0.2 + next() * 0.6);
        fill(&mut g, x, y, x + s, y + s);
    }
    g
}

#[test]
fn paths_among_pillars_keep_the_robot_clear() {
    let mut planner = Planner::default();
    for seed in 1..6 {
        let g = pillars(seed);
        let map = costmap(&g);
        let (a, b) = (p(0.6, 0.6), p(14.4, 9.4));
        match planner.plan(&map, a, b) {
            Ok(path) => {
                assert_never_lethal(&map, &path);
                assert!(clearance(&g, &path) >= ROBOT_RADIUS, "seed {seed}");
            }
            Err(e @ (PlanError::NoPath | PlanError::StartBlocked | PlanError::GoalBlocked | PlanError::OutsideMap)) => {
                panic!("seed {seed}: {e}")
            }
        }
    }
}

#[test]
fn plans_are_deterministic_and_buffers_are_reused() {
    let g = pillars(7);
    let mut map = costmap(&g);
    map.set_people(&[PersonCost { x: 7.0, y: 5.0, heading: 1.0, speed: 1.0 }]);
    let (a, b) = (p(0.6, 0.6), p(14.4, 9.4));
    let mut planner = Planner::default();
    let first = planner.plan(&map, a, b).expect("a path");
    // Other plans in between, on this map and a different-sized one.
    let _ = planner.plan(&map, p(14.0, 1.0), p(1.0, 9.0));
    let _ = planner.plan(&costmap(&room(5.0, 5.0)), p(1.0, 1.0), p(4.0, 4.0));
    assert_eq!(planner.plan(&map, a, b).as_ref(), Ok(&first));
    assert_eq!(Planner::default().plan(&map, a, b), Ok(first));
}

#[test]
fn smoothing_shortens_the_grid_path() {
    let g = pillars(3);
    let map = costmap(&g);
    let (a, b) = (p(0.6, 9.4), p(14.4, 0.6));
    let raw = Planner::new(PlannerConfig { smoothing: false, ..PlannerConfig::default() }).plan(&map, a, b);
    let smooth = Planner::default().plan(&map, a, b);
    let (raw, smooth) = (raw.expect("a path"), smooth.expect("a path"));
    assert_never_lethal(&map, &raw);
    assert!(smooth.length() <= raw.length() + 1e-9);
    assert!(smooth.points.len() < raw.points.len() / 4, "{} of {}", smooth.points.len(), raw.points.len());
}

#[test]
fn bad_grids_are_refused() {
    let g = StaticGrid { width: 4, height: 4, resolution: 0.05, cells: vec![false; 15] };
    assert_eq!(
        Costmap::new(&g, CostmapConfig::default()).err(),
        Some(CostmapError::CellCount { expected: 16, found: 15 })
    );
    let g = StaticGrid { width: 4, height: 4, resolution: 0.0, cells: vec![false; 16] };
    assert!(matches!(Costmap::new(&g, CostmapConfig::default()), Err(CostmapError::BadResolution(_))));
    let g = StaticGrid { width: 0, height: 4, resolution: 0.05, cells: vec![] };
    assert!(matches!(Costmap::new(&g, CostmapConfig::default()), Err(CostmapError::BadSize { .. })));
}
