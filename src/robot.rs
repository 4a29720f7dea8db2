//! The simulator as a `skills::Robot`: the one seam between `sim` and `skills`.
//!
//! Skills see the world only through this adapter. It passes drive commands to the
//! simulated robot, hands out the static map rasterised once, and gives the sensors'
//! readings as a robot's drivers would: camera detections without identities and with the
//! depth's and the pinhole's noise, the laser's sweep, and what the microphone heard with
//! its direction of arrival and loudness, the arm's joints as their encoders and torque
//! sensors read them, and the depth grid. Names, person indices and true velocities stay
//! in the world, for evaluators.
//!
//! A world of one robot is a `WorldRobot`, which owns it. In a world of several, the
//! robots share it: a `WorldRobot` behind a mutex holds the world, and each robot's
//! skills drive a [`RobotView`] of it, which reads that robot's sensors and commands
//! that robot only. Both read through [`Senses`], so the first robot reads the same
//! either way.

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

    /// One view per robot of the world behind `shared`, the first first: what each
    /// robot's skills drive when several share the world.
    pub fn views(shared: &Arc<Mutex<WorldRobot>>) -> Vec<RobotView> {
        let this = lock_world(shared);
        let team = Arc::new(skills::robot::TeamChannel::default());
        (0..this.world.robot_count())
            .map(|index| RobotView {
                world: Arc::clone(shared),
                index,
                places: this.places.clone(),
                map: Arc::clone(&this.map),
                commanded: (0.0, 0.0),
                team: Arc::clone(&team),
            })
            .collect()
    }

    fn senses(&self) -> Senses<'_> {
        Senses { world: &self.world, index: 0 }
    }
}

/// Robot `index` of a world that several robots share, as its skills see it. Every call
/// locks the world for as long as it takes; stepping the world locks it too, so a view
/// must not be read while its caller holds the world.
pub struct RobotView {
    world: Arc<Mutex<WorldRobot>>,
    index: usize,
    places: Vec<Place>,
    map: Arc<StaticGrid>,
    commanded: (f64, f64),
    /// Shared by every view of the world: the team's network.
    team: Arc<skills::robot::TeamChannel>,
}

impl RobotView {
    /// Which robot of the world this is (0 the first).
    pub fn index(&self) -> usize {
        self.index
    }

    /// Shares this view between the skills of one robot's tree.
    pub fn shared(self) -> (Arc<Mutex<RobotView>>, SharedRobot) {
        let concrete = Arc::new(Mutex::new(self));
        let shared: SharedRobot = concrete.clone();
        (concrete, shared)
    }

    fn read<T>(&self, what: impl FnOnce(&Senses<'_>) -> T) -> T {
        let world = lock_world(&self.world);
        what(&Senses { world: &world.world, index: self.index })
    }
}

/// The world's lock; a skill that panicked while holding it leaves a world still worth
/// reading.
fn lock_world(world: &Mutex<WorldRobot>) -> std::sync::MutexGuard<'_, WorldRobot> {
    world.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// What robot `index` of `world` senses, as its drivers would give it.
struct Senses<'a> {
    world: &'a World,
    index: usize,
}

impl Senses<'_> {
    fn pose(&self) -> Pose {
        let pose = self.state().pose;
        Pose::new(pose.position.x, pose.position.y, pose.heading)
    }

    fn state(&self) -> &sim::state::RobotState {
        self.world.robot_at(self.index).unwrap_or(self.world.robot())
    }

    fn spec(&self) -> &sim::scenario::RobotSpec {
        self.world.scenario().robot_at(self.index).unwrap_or(&self.world.scenario().robot)
    }

    fn velocity(&self) -> (f64, f64) {
        let robot = self.state();
        (robot.speed, robot.turn_rate)
    }

    fn limits(&self) -> DriveLimits {
        let spec = self.spec();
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

    fn camera(&self) -> CameraFrame {
        let spec = &self.spec().camera;
        let pinhole = sim::sensors::camera::Pinhole::new(spec, &self.state().pose);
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
            .camera_of(self.index)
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
        let scan = self.world.scan_of(self.index);
        LaserScan {
            time: self.world.time(),
            angle_min: scan.angle_min,
            angle_increment: scan.angle_increment,
            ranges: scan.ranges,
            range_max: scan.range_max,
        }
    }

    fn heard_since(&self, since: f64) -> Vec<Heard> {
        // the microphone counts physics steps; a line said at `since` itself was heard then
        let step = (since / self.world.dt()).round().max(0.0) as u64;
        self.world
            .heard_since_by(self.index, step)
            .map(|u| Heard { time: u.time, text: u.text.clone(), bearing: u.heard_bearing, loudness: u.loudness })
            .collect()
    }

    fn arm_sensing(&self, time: f64, reading: sim::sensors::joints::JointReading, commands: Vec<f64>) -> ArmSensing {
        let links = &self.spec().arm.links;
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

    fn arm(&self) -> ArmSensing {
        let reading = self.world.joint_reading_of(self.index);
        self.arm_sensing(self.world.time(), reading, self.world.arm_commands_of(self.index).to_vec())
    }

    fn arm_since(&self, since: f64) -> Vec<ArmSensing> {
        self.world
            .arm_log_of(self.index)
            .filter(|(time, _, _)| *time > since + 1e-9)
            .map(|(time, reading, commands)| self.arm_sensing(time, reading, commands.to_vec()))
            .collect()
    }

    fn depth_grid(&self) -> DepthGrid {
        let grid = self.world.local_grid_of(self.index);
        DepthGrid { time: self.world.time(), cells: grid.cells, resolution: grid.resolution, heights: grid.heights }
    }
}

/// A drive command within `limits`: what the robot reports as commanded, and what the
/// world is told (which applies the limits itself).
fn drive_command(limits: &DriveLimits, v: f64, w: f64) -> ((f64, f64), Command) {
    let (v, w) = if v.is_finite() && w.is_finite() { (v, w) } else { (0.0, 0.0) };
    let commanded =
        (v.clamp(-limits.max_reverse, limits.max_speed), w.clamp(-limits.max_turn_rate, limits.max_turn_rate));
    (commanded, Command::Drive { v, w })
}

fn arm_command(command: ArmCommand) -> Command {
    match command {
        ArmCommand::Velocities(rates) => Command::ArmVelocity(rates),
        ArmCommand::Angles { angles, pace } => Command::ArmTo { angles, pace },
        // no angles given: every joint holds where it is
        ArmCommand::Hold => Command::ArmTo { angles: Vec::new(), pace: 1.0 },
    }
}

impl Robot for WorldRobot {
    fn time(&self) -> f64 {
        self.world.time()
    }

    fn pose(&self) -> Pose {
        self.senses().pose()
    }

    fn velocity(&self) -> (f64, f64) {
        self.senses().velocity()
    }

    fn commanded(&self) -> (f64, f64) {
        self.commanded
    }

    fn limits(&self) -> DriveLimits {
        self.senses().limits()
    }

    fn drive(&mut self, v: f64, w: f64) {
        let (commanded, command) = drive_command(&self.limits(), v, w);
        self.commanded = commanded;
        self.world.apply(&command);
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
        self.senses().camera()
    }

    fn scan(&self) -> LaserScan {
        self.senses().scan()
    }

    fn earshot(&self) -> f64 {
        self.senses().spec().earshot
    }

    fn heard_since(&self, since: f64) -> Vec<Heard> {
        self.senses().heard_since(since)
    }

    fn time_of_day(&self) -> f64 {
        self.world.time_of_day()
    }

    fn arm(&self) -> Option<ArmSensing> {
        Some(self.senses().arm())
    }

    fn arm_since(&self, since: f64) -> Vec<ArmSensing> {
        self.senses().arm_since(since)
    }

    fn command_arm(&mut self, command: ArmCommand) {
        self.world.apply(&arm_command(command));
    }

    fn depth_grid(&self) -> Option<DepthGrid> {
        Some(self.senses().depth_grid())
    }

    fn face_database(&self) -> Option<std::path::PathBuf> {
        self.world.scenario().face_db.clone()
    }
}

impl Robot for RobotView {
    fn time(&self) -> f64 {
        self.read(|s| s.world.time())
    }

    fn pose(&self) -> Pose {
        self.read(|s| s.pose())
    }

    fn velocity(&self) -> (f64, f64) {
        self.read(|s| s.velocity())
    }

    fn commanded(&self) -> (f64, f64) {
        self.commanded
    }

    fn limits(&self) -> DriveLimits {
        self.read(|s| s.limits())
    }

    fn drive(&mut self, v: f64, w: f64) {
        let (commanded, command) = drive_command(&self.limits(), v, w);
        self.commanded = commanded;
        lock_world(&self.world).world.apply_to(self.index, &command);
    }

    fn stop(&mut self) {
        self.commanded = (0.0, 0.0);
        lock_world(&self.world).world.apply_to(self.index, &Command::Stop);
    }

    fn team(&self) -> Option<Arc<skills::robot::TeamChannel>> {
        Some(Arc::clone(&self.team))
    }

    fn teammates(&self) -> Vec<skills::robot::Teammate> {
        // each robot's own localisation, shared over the team's network: exact here, as
        // the simulated robots know their poses
        self.read(|s| {
            s.world
                .robots()
                .enumerate()
                .filter(|(i, _)| *i != s.index)
                .map(|(_, r)| skills::robot::Teammate {
                    position: nalgebra::Point2::new(r.pose.position.x, r.pose.position.y),
                    radius: r.radius,
                })
                .collect()
        })
    }

    fn places(&self) -> &[Place] {
        &self.places
    }

    fn static_map(&self) -> Arc<StaticGrid> {
        Arc::clone(&self.map)
    }

    fn camera(&self) -> CameraFrame {
        self.read(|s| s.camera())
    }

    fn scan(&self) -> LaserScan {
        self.read(|s| s.scan())
    }

    fn earshot(&self) -> f64 {
        self.read(|s| s.spec().earshot)
    }

    fn heard_since(&self, since: f64) -> Vec<Heard> {
        self.read(|s| s.heard_since(since))
    }

    fn time_of_day(&self) -> f64 {
        self.read(|s| s.world.time_of_day())
    }

    fn arm(&self) -> Option<ArmSensing> {
        Some(self.read(|s| s.arm()))
    }

    fn arm_since(&self, since: f64) -> Vec<ArmSensing> {
        self.read(|s| s.arm_since(since))
    }

    fn command_arm(&mut self, command: ArmCommand) {
        lock_world(&self.world).world.apply_to(self.index, &arm_command(command));
    }

    fn depth_grid(&self) -> Option<DepthGrid> {
        Some(self.read(|s| s.depth_grid()))
    }

    fn face_database(&self) -> Option<std::path::PathBuf> {
        self.read(|s| s.world.scenario().face_db.clone())
    }
}
