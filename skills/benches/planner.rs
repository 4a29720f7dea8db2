//! The global planner on a station-sized map: 40 × 25 m at 5 cm (800 × 500 cells).
//! Issue 5's goal is a plan in under 20 ms.

use std::hint::black_box;

use arbor_skills::motion::costmap::{Costmap, CostmapConfig, PersonCost, StaticGrid};
use arbor_skills::motion::planner::Planner;
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Point2;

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

/// A station: outer walls; a west block of rooms (toilets, an office) behind walls with
/// doors; a hall with pillars and rows of tables; an east wall with one door to the
/// platforms.
fn station() -> StaticGrid {
    let (width, height) = ((W / RES) as usize, (H / RES) as usize);
    let mut g = StaticGrid { width, height, resolution: RES, cells: vec![false; width * height] };
    let t = 0.2; // wall thickness
    fill(&mut g, 0.0, 0.0, W, t);
    fill(&mut g, 0.0, H - t, W, H);
    fill(&mut g, 0.0, 0.0, t, H);
    fill(&mut g, W - t, 0.0, W, H);
    // West block: a wall at x = 10 with two 1.2 m doors, split by a wall at y = 12.5 with one.
    fill(&mut g, 10.0, 0.0, 10.0 + t, 4.0);
    fill(&mut g, 10.0, 5.2, 10.0 + t, 19.0);
    fill(&mut g, 10.0, 20.2, 10.0 + t, H);
    fill(&mut g, 0.0, 12.5, 4.0, 12.5 + t);
    fill(&mut g, 5.2, 12.5, 10.0, 12.5 + t);
    // East wall at x = 30 with one door near the bottom, so a trip to the north-east has to
    // come down to it and back up.
    fill(&mut g, 30.0, 3.2, 30.0 + t, H);
    // Pillars every 5 m in the hall.
    for i in 0..3 {
        for j in 0..4 {
            let (x, y) = (14.0 + 5.0 * i as f64, 3.5 + 5.5 * j as f64);
            fill(&mut g, x, y, x + 0.5, y + 0.5);
        }
    }
    // Rows of tables.
    for i in 0..4 {
        for j in 0..3 {
            let (x, y) = (16.0 + 3.0 * i as f64, 6.0 + 6.0 * j as f64);
            fill(&mut g, x, y, x + 1.2, y + 0.8);
        }
    }
    // Benches on the platform side.
    for j in 0..4 {
        let y = 5.0 + 5.0 * j as f64;
        fill(&mut g, 34.0, y, 36.0, y + 0.5);
    }
    g
}

fn people() -> Vec<PersonCost> {
    (0..10)
        .map(|i| {
            let f = i as f64;
            PersonCost { x: 12.0 + 1.7 * f, y: 3.0 + (f * 2.3) % 19.0, heading: f * 0.9, speed: 0.3 + 0.12 * f }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let grid = station();
    let mut map = Costmap::new(&grid, CostmapConfig::default()).expect("the station grid is valid");
    let mut planner = Planner::default();
    // From the toilets in the north-west to the platforms in the north-east: through the
    // west doors, across the hall and down to the east door and back up.
    let (start, goal) = (Point2::new(2.0, 22.0), Point2::new(38.0, 22.0));
    let path = planner.plan(&map, start, goal).expect("the station has a route");
    eprintln!(
        "station plan: {:.1} m ({:.1} m straight), {} grid cells, {} waypoints, {} expansions",
        path.length(),
        (goal - start).norm(),
        path.grid_cells,
        path.points.len(),
        path.expanded
    );
    c.bench_function("plan across the station (800 × 500 cells)", |b| {
        b.iter(|| planner.plan(black_box(&map), black_box(start), black_box(goal)))
    });
    let crowd = people();
    map.set_people(&crowd);
    c.bench_function("plan across the station with 10 people", |b| {
        b.iter(|| planner.plan(black_box(&map), black_box(start), black_box(goal)))
    });
    c.bench_function("set 10 people", |b| b.iter(|| map.set_people(black_box(&crowd))));
    let mut group = c.benchmark_group("build");
    group.sample_size(10);
    group.bench_function("costmap of the station", |b| {
        b.iter(|| Costmap::new(black_box(&grid), CostmapConfig::default()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
