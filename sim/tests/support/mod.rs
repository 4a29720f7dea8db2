//! What the world, route and render tests share: a plain room to build on.

use arbor_sim::geometry::{Point2, Pose, Vector2};
use arbor_sim::scenario::{Place, RobotSpec, Scenario, Wall};

/// A 20 × 10 m room with walls all round (0.2 m thick), a place `cafe` at (15, 5), and
/// the robot at (5, 5) facing +x; the clock starts at 09:00.
pub fn room() -> Scenario {
    Scenario {
        name: "room".into(),
        size: Vector2::new(20.0, 10.0),
        seed: 1,
        clock_start: 9.0 * 3600.0,
        physics_hz: 50.0,
        face_db: None,
        walls: vec![Wall {
            points: vec![
                Point2::new(0.0, 0.0),
                Point2::new(20.0, 0.0),
                Point2::new(20.0, 10.0),
                Point2::new(0.0, 10.0),
            ],
            thickness: 0.2,
            closed: true,
        }],
        obstacles: vec![],
        places: vec![Place { name: "cafe".into(), at: Point2::new(15.0, 5.0), heading: None, radius: 0.5 }],
        robot: RobotSpec { start: Pose::new(5.0, 5.0, 0.0), ..RobotSpec::default() },
        people: vec![],
        other_robots: vec![],
        people_ignore_robot: false,
        reshaping: Default::default(),
        commands: vec![],
    }
}
