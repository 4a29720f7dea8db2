//! Determinism: every example world, run twice with the same seed, gives byte-identical
//! traces — events, poses, and every sensor reading (camera, scan, depth grid, microphone).

use arbor_sim::World;
use std::fmt::Write;
use std::path::Path;

const EXAMPLES: [&str; 4] = ["station", "living_room", "corridor", "lab"];

fn trace(example: &str, seed: u64, seconds: u32) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples").join(example).join("world.yaml");
    let mut scenario = match arbor_sim::load::load_world(&path) {
        Ok(scenario) => scenario,
        Err(error) => panic!("{example} does not load:\n{error}"),
    };
    scenario.seed = seed;
    let mut world = World::new(scenario);
    let per_second = (1.0 / world.dt()).round() as u32;
    let mut out = String::new();
    let mut heard = 0;
    for _ in 0..seconds {
        let before = world.events().len();
        for _ in 0..per_second {
            world.apply_due_commands();
            world.step();
        }
        for event in &world.events()[before..] {
            let _ = writeln!(out, "{}", world.event_line(event));
        }
        let _ = writeln!(out, "{}", world.state_line());
        let _ = writeln!(out, "camera {:?}", world.camera());
        let _ = writeln!(out, "scan {:?}", world.scan().ranges);
        let _ = writeln!(out, "grid {:?}", world.local_grid().heights.iter().sum::<f32>());
        let _ = writeln!(out, "arm {:?}", world.robot().arm);
        for u in world.heard_since(heard) {
            let _ = writeln!(out, "heard {u:?}");
        }
        heard = world.steps();
    }
    out
}

#[test]
fn every_example_world_replays_byte_for_byte() {
    for example in EXAMPLES {
        let a = trace(example, 11, 20);
        let b = trace(example, 11, 20);
        assert!(a == b, "{example} did not replay");
        assert!(a.lines().count() > 100, "{example}: a trace with something in it");
    }
}

#[test]
fn another_seed_gives_other_sensor_noise() {
    let a = trace("station", 11, 5);
    let b = trace("station", 12, 5);
    assert_ne!(a, b);
}
