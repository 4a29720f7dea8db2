//! Any bytes that load as a world are then run: built, stepped for a simulated second
//! with its scripted commands, every sensor read, the occupancy grid made and the run
//! drawn. None of it may panic or produce a number that is not finite. Worlds beyond a
//! modest size are skipped so each input stays fast.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(scenario) = sim::load::parse_world_bytes(data, Path::new("fuzz/world.yaml")) else { return };
    let small = scenario.people.len() <= 40
        && scenario.size.x <= 200.0
        && scenario.size.y <= 200.0
        && scenario.physics_hz <= 200.0
        && scenario.robot_count() <= 8
        && scenario.robots().all(|robot| robot.scan.rays <= 1_000 && robot.grid.cells <= 128);
    if !small {
        return;
    }
    let mut world = sim::World::new(scenario);
    let steps = (world.dt().recip().ceil() as usize).min(200);
    let recording = world.record(steps as f64 * world.dt(), 0.25);
    let r = world.robot();
    assert!(r.pose.position.x.is_finite() && r.pose.heading.is_finite() && r.arm.torque.is_finite(), "{r:?}");
    for p in world.people() {
        assert!(p.position.x.is_finite() && p.position.y.is_finite() && p.face_heading.is_finite(), "{p:?}");
    }
    // every robot's sensors, each meeting the others
    for robot in 0..world.robot_count() {
        let frame = world.camera_of(robot);
        for view in &frame.people {
            assert!(view.keypoints.iter().flatten().all(|x| x.is_finite()), "{view:?}");
        }
        let scan = world.scan_of(robot);
        assert!(scan.ranges.iter().all(|r| !r.is_nan()));
        let grid = world.local_grid_of(robot);
        assert!(grid.heights.iter().all(|h| h.is_finite()));
    }
    let _ = world.occupancy(0.5);
    for event in world.events() {
        let _ = world.event_line(event);
    }
    let options = sim::render::RenderOptions::default();
    let _ = sim::render::svg(world.scenario(), &recording, &options);
    let _ = sim::render::ascii(world.scenario(), world.robot(), world.people(), 60, 20);
});
