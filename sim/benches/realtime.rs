//! How much faster than real time the world runs: the station world with 1, 10, 50 and
//! 200 people, stepped for 10 simulated seconds at 50 Hz on one core.
//!
//! Throughput is in simulated seconds per wall second, so criterion's "elem/s" figure is
//! the real-time factor. The station's scripted visitors are kept (up to the count) and
//! wanderers fill the rest, spread over free floor.

use arbor_sim::geometry::{Point2, Pose};
use arbor_sim::map::StaticMap;
use arbor_sim::rng::hash_name;
use arbor_sim::scenario::{Behaviour, PersonSpec, Scenario};
use arbor_sim::World;
use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use std::path::Path;

const SIMULATED_SECONDS: f64 = 10.0;

fn station() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/station/world.yaml");
    match arbor_sim::load::load_world(&path) {
        Ok(scenario) => scenario,
        Err(error) => panic!("the station world does not load: {error}"),
    }
}

/// The station with exactly `count` people.
fn crowded(count: usize) -> Scenario {
    let mut scenario = station();
    scenario.people.truncate(count);
    let map = StaticMap::new(&scenario);
    let mut spots = Vec::new();
    let (w, h) = (scenario.size.x, scenario.size.y);
    let mut y = 1.0;
    while y < h - 1.0 {
        let mut x = 1.0;
        while x < w - 1.0 {
            let p = Point2::new(x, y);
            if !map.blocked(p, 0.5) && (p - scenario.robot.start.position).norm() > 2.0 {
                spots.push(p);
            }
            x += 1.3;
        }
        y += 1.3;
    }
    let mut i = 0;
    while scenario.people.len() < count && i < spots.len() {
        // Spread the wanderers over the hall rather than filling it row by row.
        let at = spots[(i * 7919) % spots.len()];
        let name = format!("wanderer{i}");
        scenario.people.push(PersonSpec {
            face_seed: hash_name(&name),
            name,
            height: 1.7,
            radius: 0.3,
            start: Pose { position: at, heading: 0.0 },
            appear: 0.0,
            leave: None,
            speed: 1.2,
            behaviour: Behaviour::Wander { area: None, pause: 1.0 },
            speech: vec![],
            touch: None,
            follows: None,
        });
        i += 1;
    }
    assert_eq!(scenario.people.len(), count, "room for {count} people");
    scenario
}

fn realtime(c: &mut Criterion) {
    let mut group = c.benchmark_group("realtime");
    group.sample_size(10);
    group.throughput(Throughput::Elements(SIMULATED_SECONDS as u64));
    for count in [1, 10, 50, 200] {
        let scenario = crowded(count);
        group.bench_function(format!("station_{count}_people"), |b| {
            b.iter_batched(
                || {
                    // Start from a world that has been running, so everyone is present.
                    let mut world = World::new(scenario.clone());
                    world.run_for(2.0);
                    world
                },
                |mut world| {
                    world.run_for(SIMULATED_SECONDS);
                    world
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, realtime);
criterion_main!(benches);
