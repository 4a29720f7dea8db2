//! One local-planner step on the station-sized map (40 × 25 m at 5 cm), mid-hall, moving,
//! with a global path and 10 people nearby. Issue 5's goal is a step in under 1 ms.

use std::hint::black_box;

use arbor_skills::motion::costmap::{Costmap, CostmapConfig, PersonCost, StaticGrid};
use arbor_skills::motion::local::{LocalInput, LocalPerson, LocalPlanner};
use arbor_skills::motion::planner::Planner;
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Point2, Vector2};

const RES: f64 = 0.05;
const W: f64 = 40.0;
const H: f64 = 25.0;

/// Marks every cell whose centre lies in `[x0, x1] × [y0, y1]`.
fn fill(g: &mut StaticGrid, x0: f64, y0: f64, x1: f64, y1: f64) {
    let c0 = (x0 / RES).floor().max(0.0) as usize;
    let r0 = (y0 / RES).floor().max(0.0) as usize;
    let c1 = ((x1 / RES).ceil() as usize).min(g.width);
    let r1 = ((y1 / RES).ceil() as usize).min(g.height);
    for row in r0..r1 {
        for col in c0..c1 {
            let (x, y) = ((col as f64 + 0.5) * RES, (row as f64 + 0.5) * RES);
            if x >= x0 && x <= x1 && y >= y0 && y <= y1 {
                g.cells[row * g.width + col] = true;
            }
        }
    }
}

/// The station of `benches/planner.rs`: walls, a west block of rooms, a hall with pillars
/// and tables, an east wall with one door.
fn station() -> StaticGrid {
    let (width, height) = ((W / RES) as usize, (H / RES) as usize);
    let mut g = StaticGrid { width, height, resolution: RES, cells: vec![false; width * height] };
    let t = 0.2;
    fill(&mut g, 0.0, 0.0, W, t);
    fill(&mut g, 0.0, H - t, W, H);
    fill(&mut g, 0.0, 0.0, t, H);
    fill(&mut g, W - t, 0.0, W, H);
    fill(&mut g, 10.0, 0.0, 10.0 + t, 4.0);
    fill(&mut g, 10.0, 5.2, 10.0 + t, 19.0);
    fill(&mut g, 10.0, 20.2, 10.0 + t, H);
    fill(&mut g, 0.0, 12.5, 4.0, 12.5 + t);
    fill(&mut g, 5.2, 12.5, 10.0, 12.5 + t);
    fill(&mut g, 30.0, 3.2, 30.0 + t, H);
    for i in 0..3 {
        for j in 0..4 {
            let (x, y) = (14.0 + 5.0 * i as f64, 3.5 + 5.5 * j as f64);
            fill(&mut g, x, y, x + 0.5, y + 0.5);
        }
    }
    for i in 0..4 {
        for j in 0..3 {
            let (x, y) = (16.0 + 3.0 * i as f64, 6.0 + 6.0 * j as f64);
            fill(&mut g, x, y, x + 1.2, y + 0.8);
        }
    }
    for j in 0..4 {
        let y = 5.0 + 5.0 * j as f64;
        fill(&mut g, 34.0, y, 36.0, y + 0.5);
    }
    g
}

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
