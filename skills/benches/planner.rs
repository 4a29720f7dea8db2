//! The global planner on a station-sized map: 40 × 25 m at 5 cm (800 × 500 cells).
//! Issue 5's goal is a plan in under 20 ms.

use std::hint::black_box;

use arbor_skills::motion::costmap::{Costmap, CostmapConfig, PersonCost};
use arbor_skills::motion::planner::Planner;
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Point2;

#[path = "../tests/support/grids.rs"]
#[allow(dead_code, reason = "the benches use the station only")]
mod grids;

use grids::station;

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
