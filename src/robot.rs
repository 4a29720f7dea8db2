//! The simulator as a `skills::Robot`: the one seam between `sim` and `skills`.
//!
//! Skills see the world only through this adapter. It passes drive commands to the
//! simulated robot, hands out the static map rasterised once, and gives the sensors'
//! readings as a robot's drivers would: camera detections without identities and with the
//! depth's and the pinhole's noise, the laser's sweep, and what the microphone heard with
//! its direction of arrival and loudness, the arm's joints as their encoders and torque
//! sensors read them, and the depth grid. Names, person indices and true velocities stay
//! in the world, for evaluators.

use std::sync::{Arc, Mutex};

use sim::map::GridError;
use sim::scenario::Command;
use sim::World;
use skills::motion::costmap::StaticGrid;
use skills::robot::{
    ArmCommand, ArmSensing, CameraFrame, DepthGrid, Detection, DriveLimits, FaceObservation, Heard, Intrinsics,
    JointLimits, LaserScan, Place, Pose, Robot, SharedRobot,
};

/// Metres per cell of the map planners see (Nav2's default resolution).
pub const MAP_RESOLUTION: f64 = 0.05;

/// A simulated world that skills drive.
pub struct WorldRobot {
    world: World,
    places: Vec<Place>,
    map: Arc<StaticGrid>,
    commanded: (f64, f64),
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
        Ok(WorldRobot { world, places, map, commanded: (0.0, 0.0) })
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

impl WorldRobot {
    fn arm_sensing(&self, time: f64, reading: sim::sensors::joints::JointReading, commands: Vec<f64>) -> ArmSensing {
        let links = &self.world.scenario().robot.arm.links;
        ArmSensing {
            time,
            angles: reading.angles,
            velocities: reading.velocities,
            torques: reading.torques,
            commands,
            joints: links
                .iter()
                .map(|l| JointLimits {
                    min: l.min_angle,
                    max: l.max_angle,
                    max_velocity: l.max_velocity,
                    length: l.length,
                })
                .collect(),
        }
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

    fn camera(&self) -> CameraFrame {
        let spec = &self.world.scenario().robot.camera;
        let pinhole = sim::sensors::camera::Pinhole::new(spec, &self.world.robot().pose);
        let intrinsics = Intrinsics {
            fx: pinhole.fx,
            fy: pinhole.fy,
            cx: pinhole.cx,
            cy: pinhole.cy,
            width: pinhole.width,
            height: pinhole.height,
            fov: spec.fov,
            range: spec.range,
        };
        // what a pose network, a face detector and the depth image give: no person index,
        // no name, the measured (noisy) range and bearing rather than the true ones
        let detections = self
            .world
            .camera()
            .people
            .into_iter()
            .map(|view| {
                let found: Vec<f32> = view.keypoints.iter().map(|k| k[2]).filter(|c| *c > 0.0).collect();
                let confidence = if found.is_empty() {
                    view.face.as_ref().map_or(0.0, |f| f64::from(f.confidence))
                } else {
                    f64::from(found.iter().sum::<f32>()) / found.len() as f64
                };
                Detection {
                    range: view.measured_range,
                    bearing: view.measured_bearing,
                    confidence,
                    keypoints: view.keypoints,
                    face: view.face.map(|face| FaceObservation {
                        bbox: face.bbox,
                        confidence: f64::from(face.confidence),
                        embedding: face.embedding,
                    }),
                }
            })
            .collect();
        CameraFrame { time: self.world.time(), intrinsics, detections }
    }

    fn scan(&self) -> LaserScan {
        let scan = self.world.scan();
        LaserScan {
            time: self.world.time(),
            angle_min: scan.angle_min,
            angle_increment: scan.angle_increment,
            ranges: scan.ranges,
            range_max: scan.range_max,
        }
    }

    fn earshot(&self) -> f64 {
        self.world.scenario().robot.earshot
    }

    fn heard_since(&self, since: f64) -> Vec<Heard> {
        // the microphone counts physics steps; a line said at `since` itself was heard then
        let step = (since / self.world.dt()).round().max(0.0) as u64;
        self.world
            .heard_since(step)
            .map(|u| Heard { time: u.time, text: u.text.clone(), bearing: u.heard_bearing, loudness: u.loudness })
            .collect()
    }

    fn time_of_day(&self) -> f64 {
        self.world.time_of_day()
    }

    fn arm(&self) -> Option<ArmSensing> {
        let reading = self.world.joint_reading();
        Some(self.arm_sensing(self.world.time(), reading, self.world.arm_commands().to_vec()))
    }

    fn arm_since(&self, since: f64) -> Vec<ArmSensing> {
        self.world
            .arm_log()
            .filter(|(time, _, _)| *time > since + 1e-9)
            .map(|(time, reading, commands)| self.arm_sensing(time, reading, commands.to_vec()))
            .collect()
    }

    fn command_arm(&mut self, command: ArmCommand) {
        let command = match command {
            ArmCommand::Velocities(rates) => Command::ArmVelocity(rates),
            ArmCommand::Angles { angles, pace } => Command::ArmTo { angles, pace },
            // no angles given: every joint holds where it is
            ArmCommand::Hold => Command::ArmTo { angles: Vec::new(), pace: 1.0 },
        };
        self.world.apply(&command);
    }

    fn depth_grid(&self) -> Option<DepthGrid> {
        let grid = self.world.local_grid();
        Some(DepthGrid {
            time: self.world.time(),
            cells: grid.cells,
            resolution: grid.resolution,
            heights: grid.heights,
        })
    }

    fn face_database(&self) -> Option<std::path::PathBuf> {
        self.world.scenario().face_db.clone()
    }
}
