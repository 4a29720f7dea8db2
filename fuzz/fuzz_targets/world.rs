//! Any bytes as a world file: `sim::load::parse_world_bytes` must return, `Ok` or `Err`,
//! never panic or hang. On `Err`, every diagnostic must be well-formed and point inside
//! the text; on `Ok`, the scenario must hold only finite numbers.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz/world.yaml");
    match sim::load::parse_world_bytes(data, path) {
        Ok(world) => {
            let numbers = [world.size.x, world.size.y, world.clock_start, world.physics_hz, world.robot.radius];
            assert!(numbers.iter().all(|n| n.is_finite() && *n >= 0.0), "{numbers:?}");
            for person in &world.people {
                assert!(person.start.position.x.is_finite() && person.start.heading.is_finite());
            }
        }
        Err(err) => {
            assert!(!err.diagnostics.is_empty());
            // The loader refuses line breaks other than `\n`, so these count the lines.
            let lines = data.iter().filter(|&&b| b == b'\n').count() + 2;
            for d in &err.diagnostics {
                assert!(!d.message.is_empty(), "{d:?}");
                assert!(!d.message.ends_with('.'), "{d:?}");
                assert!(d.line <= lines, "{d:?} is past the end ({lines} lines)");
                assert!(d.line > 0 || d.column == 0, "{d:?}");
            }
            let _ = err.to_string();
        }
    }
});
