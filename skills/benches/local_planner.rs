//! One local-planner step on the station-sized map (40 × 25 m at 5 cm), mid-hall, moving,
//! with a global path and 10 people nearby. Issue 5's goal is a step in under 1 ms.

use std::hint::black_box;

use arbor_skills::motion::costmap::{Costmap, CostmapConfig, PersonCost};
use arbor_skills::motion::local::{LocalInput, LocalPerson, LocalPlanner};
use arbor_skills::motion::planner::Planner;
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Point2, Vector2};

#[path = "../tests/support/grids.rs"]
#[allow(dead_code, reason = "the benches use the station only")]
mod grids;

use grids::station;

fn bench(c: &mut Criterion) {
    let mut map = Costmap::new(&station(), CostmapConfig::default()).expect("the station grid is valid");
    // Across the hall, between pillars and tables, to the east door.
    let (start, goal) = (Point2::new(11.5, 10.0), Point2::new(31.0, 2.5));
    let path = Planner::default().plan(&map, start, goal).expect("the hall has a route");
    // The robot is a few metres along the path, at cruising speed.
    let (a, b) = (path.points[0], path.points[1]);
    let dir = (b - a).normalize();
    let robot = a + dir * 3.0_f64.min((b - a).norm() * 0.5);
    let heading = dir.y.atan2(dir.x);
    // Ten people within 1–4 m, some standing, some walking.
    let people: Vec<LocalPerson> = (0..10)
        .map(|i| {
            let f = i as f64;
            let angle = f * 0.63;
            let range = 1.0 + 0.3 * f;
            let speed = if i % 3 == 0 { 0.0 } else { 0.4 + 0.1 * f };
            LocalPerson {
                position: robot + Vector2::new(angle.cos(), angle.sin()) * range,
                velocity: Vector2::new((angle + 2.0).cos(), (angle + 2.0).sin()) * speed,
                radius: 0.25,
            }
        })
        .collect();
    let social: Vec<PersonCost> = people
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
        pose: (robot.x, robot.y, heading),
        velocity: (0.8, 0.1),
        path: &path.points,
        goal,
        costmap: &map,
        people: &people,
        period: 0.1,
    };
    let mut planner = LocalPlanner::default();
    let first = planner.step(&input).expect("the hall has room");
    let config = planner.config();
    eprintln!(
        "local step: {} path points, command {first:?}, best rollout {} poses; {} × {} targets, {:.1} s at {:.2} s",
        path.points.len(),
        planner.last_trajectory().len(),
        config.speed_samples,
        config.turn_samples,
        config.sim_time,
        config.sim_step
    );
    c.bench_function("local step on the station with 10 people", |b| b.iter(|| planner.step(black_box(&input))));
    let alone = LocalInput { people: &[], ..input };
    c.bench_function("local step on the station, nobody near", |b| b.iter(|| planner.step(black_box(&alone))));
}

criterion_group!(benches, bench);
criterion_main!(benches);
