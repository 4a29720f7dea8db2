//! The simulator as a `skills::Robot`: the one seam between `sim` and `skills`.
//!
//! Skills see the world only through this adapter. It passes drive commands to the
//! simulated robot, hands out the static map rasterised once, and perceives people the way
//! a robot with a 360° laser and a people tracker would: those in range and in sight.

use std::sync::{Arc, Mutex};

use nalgebra::Point3;
use sim::map::GridError;
use sim::scenario::Command;
use sim::World;
use skills::motion::costmap::StaticGrid;
use skills::robot::{DriveLimits, Heard, Place, Pose, Robot, SeenFace, SharedRobot, TrackedPerson};

/// Metres per cell of the map planners see (Nav2's default resolution).
pub const MAP_RESOLUTION: f64 = 0.05;

/// The height of the sight line between the robot's sensors and a person's torso, metres.
/// A person behind a counter is still seen; one behind a wall is not.
const SIGHT_HEIGHT: f64 = 1.0;

/// A simulated world that skills drive.
pub struct WorldRobot {
    world: World,
    places: Vec<Place>,
    map: Arc<StaticGrid>,
    commanded: (f64, f64),
    /// How far the robot perceives people, metres: its laser's range.
    perception_range: f64,
}

impl WorldRobot {
    /// Wraps `world`, rasterising its map at [`MAP_RESOLUTION`].
    pub fn new(world: World) -> Result<WorldRobot, GridError> {
        let grid = world.occupancy(MAP_RESOLUTION)?;
        let map = Arc::new(StaticGrid {
            width: grid.width,
            height: grid.height,
            resolution: grid.resolution,
            cells: grid.cells,
        });
        let places = world
            .scenario()
            .places
            .iter()
            .map(|p| Place { name: p.name.clone(), at: p.at, heading: p.heading, radius: p.radius })
            .collect();
        let perception_range = world.scenario().robot.scan.range;
        Ok(WorldRobot { world, places, map, commanded: (0.0, 0.0), perception_range })
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// Shares this robot between the skills of a run; the caller keeps the other handle to
    /// step the world.
    pub fn shared(self) -> (Arc<Mutex<WorldRobot>>, SharedRobot) {
        let concrete = Arc::new(Mutex::new(self));
        let shared: SharedRobot = concrete.clone();
        (concrete, shared)
    }
}

impl Robot for WorldRobot {
    fn time(&self) -> f64 {
        self.world.time()
    }

    fn pose(&self) -> Pose {
        let pose = self.world.robot().pose;
        Pose::new(pose.position.x, pose.position.y, pose.heading)
    }

    fn velocity(&self) -> (f64, f64) {
        let robot = self.world.robot();
        (robot.speed, robot.turn_rate)
    }

    fn commanded(&self) -> (f64, f64) {
        self.commanded
    }

    fn limits(&self) -> DriveLimits {
        let spec = &self.world.scenario().robot;
        DriveLimits {
            radius: spec.radius,
            max_speed: spec.max_speed,
            // the simulated drive reverses at half its forward limit (docs/WORLD.md)
            max_reverse: spec.max_speed * 0.5,
            max_turn_rate: spec.max_turn_rate,
            max_accel: spec.max_accel,
            max_turn_accel: spec.max_turn_accel,
        }
    }

    fn drive(&mut self, v: f64, w: f64) {
        let (v, w) = if v.is_finite() && w.is_finite() { (v, w) } else { (0.0, 0.0) };
        let limits = self.limits();
        self.commanded =
            (v.clamp(-limits.max_reverse, limits.max_speed), w.clamp(-limits.max_turn_rate, limits.max_turn_rate));
        self.world.apply(&Command::Drive { v, w });
    }

    fn stop(&mut self) {
        self.commanded = (0.0, 0.0);
        self.world.apply(&Command::Stop);
    }

    fn places(&self) -> &[Place] {
        &self.places
    }

    fn static_map(&self) -> Arc<StaticGrid> {
        Arc::clone(&self.map)
    }

    fn people(&self) -> Vec<TrackedPerson> {
        let me = self.world.robot().pose.position;
        let eye = Point3::new(me.x, me.y, SIGHT_HEIGHT);
        let mut seen: Vec<(f64, TrackedPerson)> = self
            .world
            .people()
            .iter()
            .filter(|p| p.present())
            .filter_map(|p| {
                let distance = (p.position - me).norm();
                let torso = Point3::new(p.position.x, p.position.y, SIGHT_HEIGHT);
                (distance <= self.perception_range && self.world.map().sight_clear(eye, torso)).then(|| {
                    let person = TrackedPerson {
                        id: format!("person_{}", p.id),
                        name: p.name.clone(),
                        position: p.position,
                        velocity: p.velocity,
                        heading: p.body_heading,
                        radius: p.radius,
                    };
                    (distance, person)
                })
            })
            .collect();
        seen.sort_by(|a, b| a.0.total_cmp(&b.0));
        seen.into_iter().map(|(_, person)| person).collect()
    }

    fn faces(&self) -> Vec<SeenFace> {
        self.world
            .camera()
            .people
            .into_iter()
            .filter_map(|view| {
                let face = view.face?;
                Some(SeenFace {
                    person_id: format!("person_{}", view.person),
                    confidence: f64::from(face.confidence),
                    distance: view.distance,
                    bearing: view.bearing,
                    embedding: face.embedding,
                    bbox: face.bbox,
                })
            })
            .collect()
    }

    fn heard_since(&self, since: f64) -> Vec<Heard> {
        // the microphone counts physics steps; a line said at `since` itself was heard then
        let step = (since / self.world.dt()).round().max(0.0) as u64;
        self.world
            .heard_since(step)
            .map(|u| Heard {
                time: u.time,
                speaker_id: format!("person_{}", u.person),
                speaker_name: u.speaker.clone(),
                text: u.text.clone(),
                distance: u.distance,
                bearing: u.bearing,
            })
            .collect()
    }

    fn time_of_day(&self) -> f64 {
        self.world.time_of_day()
    }

    fn face_database(&self) -> Option<std::path::PathBuf> {
        self.world.scenario().face_db.clone()
    }
}
