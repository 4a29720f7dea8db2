//! The people tracker: camera detections and laser clusters fused into tracks with stable
//! ids, a constant-velocity Kalman filter per track.
//!
//! Each [`Tracker::update`]:
//!
//! 1. predicts every track to the frame's time;
//! 2. turns camera detections (range and bearing) and laser candidates (arcs of bodies)
//!    into world positions with covariances, and pairs each detection with the laser
//!    candidate of the same body (within [`TrackerConfig::fusion_distance`]), so that one
//!    person is one measurement however many sensors see them;
//! 3. assigns measurements to tracks by Kuhn–Munkres at the least total cost, each pair
//!    gated by the Mahalanobis distance (χ², 2 degrees of freedom, with a floor under the
//!    covariance for manoeuvres the model does not foresee) and by plain distance;
//! 4. updates each assigned track with its camera position, then its laser position (fitted
//!    again with the track's radius), first widening its covariance when the measurement
//!    is far outside what the filter expected;
//! 5. starts a tentative track from each measurement left over, unless a track is already
//!    there; confirms tentative tracks with enough hits soon after birth;
//! 6. removes tracks unseen for too long (longer when something hides them or no sensor
//!    looks their way), too uncertain, or on top of another track.
//!
//! Everything is in the world frame. Nothing depends on wall time or hash order: the same
//! frames give the same tracks.

use std::collections::VecDeque;

use nalgebra::{Matrix2, Matrix4, Point2, Vector2};
use pathfinding::kuhn_munkres::{kuhn_munkres, Weights};

use crate::motion::costmap::StaticGrid;
use crate::perception::facing::{body_facing_with, BodyModel};
use crate::perception::kalman::ConstantVelocity;
use crate::perception::laser::{rotate_covariance, LaserCandidate, LaserConfig, LaserDetector};
use crate::robot::{CameraFrame, Detection, LaserScan, Pose, KEYPOINTS};
use stdx::angle::wrap;

/// How many camera frames of keypoints a track keeps.
pub const KEYPOINT_HISTORY: usize = 32;

/// The tracker's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackerConfig {
    /// Spectral density of the white acceleration that disturbs a person's constant
    /// velocity, m²/s³. More follows turns sooner but makes velocities noisier: in the
    /// synthetic tests a standing person's speed peaks at 0.14 m/s with 0.25 against 0.25
    /// m/s with 1.5, and more walkers crossing behind others are lost. Sharp turns and stops
    /// are left to `gate_floor` and the manoeuvre widening rather than to a larger value.
    pub acceleration_density: f64,
    /// A new track's velocity standard deviation per axis, m/s: anything up to a brisk walk.
    pub initial_velocity_std: f64,
    /// Measurement–track pairs farther apart than this χ² (2 degrees of freedom) are not
    /// considered: 9.21 keeps 99 % of true pairs.
    pub gate_chi_square: f64,
    /// Nor those farther apart than this on the floor, metres, however uncertain the track.
    pub gate_distance: f64,
    /// Gating adds this standard deviation to every measurement's, metres: a person who
    /// turns or stops is soon farther from the constant-velocity prediction than a
    /// confident track's covariance allows, and losing them there would start a new id.
    pub gate_floor: f64,
    /// A measurement this far (χ², without the floor) from its track's prediction widens
    /// the track's covariance by the ratio, at most `manoeuvre_max_inflation` times.
    pub manoeuvre_chi_square: f64,
    pub manoeuvre_max_inflation: f64,
    /// A camera detection and a laser candidate this close are the same body, metres.
    pub fusion_distance: f64,
    /// Tentative tracks pay this much more than confirmed ones for a measurement (in χ²
    /// units), so that a fresh false track does not take a known person's measurement.
    pub tentative_cost: f64,
    /// A measurement no track takes starts a track only this far from every track, metres:
    /// closer, it is the same body seen twice (two bodies' centres are ≥ 0.4 m apart).
    pub birth_clearance: f64,
    /// Two tracks closer than this are one person tracked twice; the weaker goes, metres.
    pub duplicate_distance: f64,
    /// A tentative track is confirmed with this many hits within `confirm_window` seconds
    /// of its birth, and removed if it has not made it by then.
    pub confirm_hits: u32,
    pub confirm_window: f64,
    /// Seconds unseen after which a track is removed: tentative, confirmed in plain view,
    /// and confirmed where no sensor could see it (occluded or outside every field of view).
    pub tentative_max_unseen: f64,
    pub confirmed_max_unseen: f64,
    pub occluded_max_unseen: f64,
    /// A track whose position's standard deviation (its covariance's larger axis) grows past
    /// this is lost, metres.
    pub max_position_std: f64,
    /// Camera range noise: standard deviation `base + per_square · r²` metres at range `r`
    /// (depth images lose precision with the square of range), and bearing noise, radians.
    pub camera_range_noise_base: f64,
    pub camera_range_noise_per_square: f64,
    pub camera_bearing_noise: f64,
    /// Detections farther than this are not believed, metres.
    pub camera_max_range: f64,
    /// Above this speed the heading follows the velocity, m/s; below it the body's facing
    /// from the camera (a slow walker's velocity is mostly noise).
    pub heading_speed: f64,
    /// How far each update turns the heading towards the velocity's direction, 0 to 1.
    pub heading_smoothing: f64,
    /// How far each camera facing turns a slow track's heading (times the facing's
    /// confidence), and the least confidence that counts.
    pub facing_smoothing: f64,
    pub min_facing_confidence: f64,
    /// Body radius before the laser measures it, metres, and how much each measured radius
    /// moves the running estimate once it has a few samples.
    pub default_radius: f64,
    pub radius_smoothing: f64,
    /// A laser candidate's centre is fitted again with the track's radius once the track has
    /// this many radius samples.
    pub radius_samples_for_refit: u32,
    /// A ray this much nearer than a track's near side hides it, metres.
    pub occlusion_margin: f64,
    pub laser: LaserConfig,
    pub body: BodyModel,
}

impl Default for TrackerConfig {
    fn default() -> TrackerConfig {
        TrackerConfig {
            acceleration_density: 0.25,
            initial_velocity_std: 1.0,
            gate_chi_square: 9.21,
            gate_distance: 1.0,
            gate_floor: 0.15,
            manoeuvre_chi_square: 9.21,
            manoeuvre_max_inflation: 25.0,
            fusion_distance: 0.4,
            tentative_cost: 2.0,
            birth_clearance: 0.5,
            duplicate_distance: 0.3,
            confirm_hits: 3,
            confirm_window: 1.0,
            tentative_max_unseen: 0.4,
            confirmed_max_unseen: 1.0,
            occluded_max_unseen: 2.5,
            max_position_std: 2.0,
            camera_range_noise_base: 0.01,
            camera_range_noise_per_square: 0.004,
            camera_bearing_noise: 0.01,
            camera_max_range: 12.0,
            heading_speed: 0.3,
            heading_smoothing: 0.3,
            facing_smoothing: 0.3,
            min_facing_confidence: 0.3,
            default_radius: 0.25,
            radius_smoothing: 0.1,
            radius_samples_for_refit: 3,
            occlusion_margin: 0.15,
            laser: LaserConfig::default(),
            body: BodyModel::default(),
        }
    }
}

/// One person's keypoints in one camera frame.
#[derive(Debug, Clone, PartialEq)]
pub struct KeypointFrame {
    pub time: f64,
    pub keypoints: [[f32; 3]; KEYPOINTS],
}

/// A person as the tracker follows them.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Unique for the tracker's life, from 1; `label` writes it `track_3`.
    pub id: u64,
    /// Whether enough hits made it a person (only confirmed tracks are reported to skills).
    pub confirmed: bool,
    /// World frame, metres and m/s.
    pub position: Point2<f64>,
    pub velocity: Vector2<f64>,
    /// The state's covariance, over (x, y, vx, vy).
    pub covariance: Matrix4<f64>,
    /// The direction the body faces, world frame, radians.
    pub heading: f64,
    /// Body radius, metres.
    pub radius: f64,
    /// When it was born and last updated by a detection, seconds.
    pub born: f64,
    pub last_seen: f64,
    /// Detections that updated it.
    pub hits: u32,
    /// Its keypoints in the last camera frames that saw it, oldest first.
    pub keypoints: VecDeque<KeypointFrame>,
}

impl Track {
    pub fn label(&self) -> String {
        format!("track_{}", self.id)
    }

    fn filter(&self) -> ConstantVelocity {
        ConstantVelocity::from_parts(self.position, self.velocity, self.covariance)
    }

    fn store(&mut self, filter: &ConstantVelocity) {
        self.position = filter.position();
        self.velocity = filter.velocity();
        self.covariance = filter.covariance;
    }
}

/// What the tracker keeps about a track beside what it reports.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Book {
    /// Laser radius measurements folded into `Track::radius`.
    radius_samples: u32,
    /// Whether a measurement updated it in this update.
    updated: bool,
}

/// One person as this frame's sensors give them: a camera detection, a laser candidate,
/// or both.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Measurement {
    /// Both sensors' positions combined, for association and for starting a track.
    position: Point2<f64>,
    covariance: Matrix2<f64>,
    camera: Option<usize>,
    laser: Option<usize>,
}

/// A camera detection as a world position.
#[derive(Debug, Clone, Copy, PartialEq)]
struct CameraPosition {
    position: Point2<f64>,
    covariance: Matrix2<f64>,
}

/// The people tracker.
#[derive(Debug, Clone)]
pub struct Tracker {
    config: TrackerConfig,
    tracks: Vec<Track>,
    books: Vec<Book>,
    assignment: Vec<Option<u64>>,
    next_id: u64,
    /// The last update's time, and the times of the last camera frame and sweep used: a
    /// frame no newer than the last one used is the same frame again and is not counted
    /// twice.
    last_time: Option<f64>,
    last_camera_time: Option<f64>,
    last_scan_time: Option<f64>,
    detector: LaserDetector,
    // Buffers kept from one update to the next.
    cameras: Vec<Option<CameraPosition>>,
    candidates: Vec<LaserCandidate>,
    measurements: Vec<Measurement>,
    pairing: Vec<Option<usize>>,
    laser_paired: Vec<bool>,
    keep: Vec<bool>,
    table: WeightTable,
}

impl Tracker {
    pub fn new(config: TrackerConfig) -> Tracker {
        let detector = LaserDetector::new(config.laser.clone());
        Tracker {
            config,
            tracks: Vec::new(),
            books: Vec::new(),
            assignment: Vec::new(),
            next_id: 1,
            last_time: None,
            last_camera_time: None,
            last_scan_time: None,
            detector,
            cameras: Vec::new(),
            candidates: Vec::new(),
            measurements: Vec::new(),
            pairing: Vec::new(),
            laser_paired: Vec::new(),
            keep: Vec::new(),
            table: WeightTable::default(),
        }
    }

    pub fn config(&self) -> &TrackerConfig {
        &self.config
    }

    /// One frame: the camera's detections and the laser's sweep seen from `pose` at `time`,
    /// the static map telling walls from people.
    ///
    /// A frame whose time is not finite or not after the last update's is skipped whole
    /// (the tracks stay as they were and no detection is assigned), as is one from a pose
    /// that is not finite. A camera frame or sweep no newer than the last one used is
    /// skipped alone; so are detections with an unusable range or bearing.
    pub fn update(&mut self, time: f64, pose: &Pose, camera: &CameraFrame, scan: &LaserScan, map: &StaticGrid) {
        self.assignment.clear();
        self.assignment.resize(camera.detections.len(), None);
        let pose_usable = pose.x.is_finite() && pose.y.is_finite() && pose.heading.is_finite();
        let newer = self.last_time.is_none_or(|last| time > last);
        if !(time.is_finite() && newer && pose_usable) {
            return;
        }
        let dt = self.last_time.map_or(0.0, |last| time - last);
        self.last_time = Some(time);

        for track in &mut self.tracks {
            let mut filter = track.filter();
            filter.predict(dt, self.config.acceleration_density);
            track.store(&filter);
        }
        for book in &mut self.books {
            book.updated = false;
        }

        let camera_fresh = camera.time.is_finite() && self.last_camera_time.is_none_or(|last| camera.time > last);
        let scan_fresh = scan.time.is_finite() && self.last_scan_time.is_none_or(|last| scan.time > last);
        if camera_fresh {
            self.last_camera_time = Some(camera.time);
        }
        if scan_fresh {
            self.last_scan_time = Some(scan.time);
        }
        self.measure(pose, camera, camera_fresh, scan, scan_fresh, map);
        self.associate();
        self.apply(time, pose, camera, scan);
        self.give_birth(time, pose, camera);
        self.prune(time, pose, camera, scan);
    }

    /// Every live track, tentative and confirmed, by id.
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// For each camera detection of the last update, the id of the track it updated.
    pub fn assignment(&self) -> &[Option<u64>] {
        &self.assignment
    }

    /// Fills `cameras`, `candidates` and `measurements` from this frame's sensors.
    fn measure(
        &mut self,
        pose: &Pose,
        camera: &CameraFrame,
        camera_fresh: bool,
        scan: &LaserScan,
        scan_fresh: bool,
        map: &StaticGrid,
    ) {
        let config = &self.config;
        self.cameras.clear();
        self.cameras.extend(camera.detections.iter().map(|d| {
            let usable = camera_fresh
                && d.range.is_finite()
                && d.range > 0.05
                && d.range <= config.camera_max_range
                && d.bearing.is_finite()
                && d.bearing.abs() <= std::f64::consts::PI;
            usable.then(|| camera_position(config, pose, d))
        }));
        self.candidates.clear();
        if scan_fresh {
            self.detector.detect(pose, scan, map, &mut self.candidates);
        }

        // Pair detections with candidates of the same body, nearest pairs first overall.
        let (cameras, candidates) = (&self.cameras, &self.candidates);
        let fusion = config.fusion_distance;
        let pair_weight = |i: usize, j: usize| {
            let camera = cameras[i]?;
            let distance = (camera.position - candidates[j].position).norm();
            (distance <= fusion).then(|| weight_from_cost(distance * 10.0))
        };
        solve_assignment(&mut self.table, cameras.len(), candidates.len(), pair_weight, &mut self.pairing);
        self.laser_paired.clear();
        self.laser_paired.resize(candidates.len(), false);
        self.measurements.clear();
        for (i, camera) in cameras.iter().enumerate() {
            let Some(camera) = camera else {
                continue;
            };
            let laser = self.pairing.get(i).copied().flatten();
            let (position, covariance) = match laser {
                Some(j) => {
                    self.laser_paired[j] = true;
                    fuse(camera.position, &camera.covariance, candidates[j].position, &candidates[j].covariance)
                        .unwrap_or((candidates[j].position, candidates[j].covariance))
                }
                None => (camera.position, camera.covariance),
            };
            self.measurements.push(Measurement { position, covariance, camera: Some(i), laser });
        }
        for (j, candidate) in candidates.iter().enumerate() {
            if !self.laser_paired[j] {
                self.measurements.push(Measurement {
                    position: candidate.position,
                    covariance: candidate.covariance,
                    camera: None,
                    laser: Some(j),
                });
            }
        }
    }

    /// Assigns measurements to tracks; `pairing[t]` is track `t`'s measurement.
    fn associate(&mut self) {
        let config = &self.config;
        let (tracks, measurements) = (&self.tracks, &self.measurements);
        let cost = |t: usize, m: usize| {
            let track = &tracks[t];
            let measurement = &measurements[m];
            if (measurement.position - track.position).norm() > config.gate_distance {
                return None;
            }
            let filter = track.filter();
            let covariance = measurement.covariance + Matrix2::identity() * (config.gate_floor * config.gate_floor);
            let distance = filter.mahalanobis_squared(&measurement.position, &covariance)?;
            if distance > config.gate_chi_square {
                return None;
            }
            // The negative log-likelihood up to a constant: an uncertain track explains any
            // nearby measurement at a small distance, so it pays for its spread.
            let spread = filter.innovation_covariance(&covariance).determinant().max(1e-12).ln();
            let penalty = if track.confirmed { 0.0 } else { config.tentative_cost };
            Some(weight_from_cost(distance + spread + penalty))
        };
        solve_assignment(&mut self.table, tracks.len(), measurements.len(), cost, &mut self.pairing);
    }

    /// Updates the assigned tracks with their measurements.
    fn apply(&mut self, time: f64, pose: &Pose, camera: &CameraFrame, scan: &LaserScan) {
        let config = &self.config;
        for (t, track) in self.tracks.iter_mut().enumerate() {
            let Some(m) = self.pairing.get(t).copied().flatten() else {
                continue;
            };
            let measurement = self.measurements[m];
            let book = &mut self.books[t];
            let mut filter = track.filter();
            // A measurement far outside what the filter expected (yet within the gate) is a
            // manoeuvre the constant-velocity model did not foresee: widen the covariance by
            // how far outside, so that the update follows the person instead of averaging
            // the turn away.
            if let Some(surprise) = filter.mahalanobis_squared(&measurement.position, &measurement.covariance) {
                if surprise > config.manoeuvre_chi_square {
                    filter.covariance *= (surprise / config.manoeuvre_chi_square).min(config.manoeuvre_max_inflation);
                }
            }
            let mut updated = false;
            let mut facing = None;
            if let Some(i) = measurement.camera {
                if let Some(position) = self.cameras[i] {
                    updated |= filter.update(&position.position, &position.covariance);
                }
                let detection = &camera.detections[i];
                push_keypoints(&mut track.keypoints, time, detection);
                facing = body_facing_with(detection, &camera.intrinsics, pose, &config.body);
                self.assignment[i] = Some(track.id);
            }
            if let Some(j) = measurement.laser {
                let candidate = &self.candidates[j];
                let refitted = (book.radius_samples >= config.radius_samples_for_refit)
                    .then(|| self.detector.refit(pose, scan, candidate, track.radius))
                    .flatten();
                let fit = refitted.as_ref().unwrap_or(candidate);
                updated |= filter.update(&fit.position, &fit.covariance);
                if candidate.radius_measured {
                    book.radius_samples = book.radius_samples.saturating_add(1);
                    let gain = (1.0 / f64::from(book.radius_samples)).max(config.radius_smoothing);
                    track.radius += gain * (candidate.radius - track.radius);
                }
            }
            if !updated {
                continue;
            }
            track.store(&filter);
            track.hits = track.hits.saturating_add(1);
            track.last_seen = time;
            book.updated = true;
            if !track.confirmed && track.hits >= config.confirm_hits && time - track.born <= config.confirm_window {
                track.confirmed = true;
            }
            steer_heading(config, track, facing);
        }
        // Coasting tracks keep turning towards their (predicted) velocity.
        for (track, book) in self.tracks.iter_mut().zip(&self.books) {
            if !book.updated {
                steer_heading(config, track, None);
            }
        }
    }

    /// Starts tentative tracks from the measurements no track took.
    fn give_birth(&mut self, time: f64, pose: &Pose, camera: &CameraFrame) {
        let config = &self.config;
        let mut taken = std::mem::take(&mut self.laser_paired);
        // Reused as "measurement taken" flags.
        taken.clear();
        taken.resize(self.measurements.len(), false);
        for m in self.pairing.iter().flatten() {
            if let Some(flag) = taken.get_mut(*m) {
                *flag = true;
            }
        }
        for (m, measurement) in self.measurements.iter().enumerate() {
            if taken[m] {
                continue;
            }
            let crowded =
                self.tracks.iter().any(|t| (t.position - measurement.position).norm() < config.birth_clearance);
            if crowded || !(measurement.position.x.is_finite() && measurement.position.y.is_finite()) {
                continue;
            }
            let velocity_variance = config.initial_velocity_std * config.initial_velocity_std;
            let filter = ConstantVelocity::new(measurement.position, &measurement.covariance, velocity_variance);
            let mut keypoints = VecDeque::with_capacity(KEYPOINT_HISTORY);
            // Until the person walks or the camera tells, assume they face the robot that sees them.
            let to_robot = pose.position() - measurement.position;
            let mut heading = to_robot.y.atan2(to_robot.x);
            if let Some(i) = measurement.camera {
                let detection = &camera.detections[i];
                push_keypoints(&mut keypoints, time, detection);
                if let Some((facing, confidence)) = body_facing_with(detection, &camera.intrinsics, pose, &config.body)
                {
                    if confidence >= config.min_facing_confidence {
                        heading = facing;
                    }
                }
                self.assignment[i] = Some(self.next_id);
            }
            let (radius, radius_samples) = match measurement.laser.map(|j| &self.candidates[j]) {
                Some(candidate) if candidate.radius_measured => (candidate.radius, 1),
                Some(_) | None => (config.default_radius, 0),
            };
            let mut track = Track {
                id: self.next_id,
                confirmed: config.confirm_hits <= 1,
                position: measurement.position,
                velocity: Vector2::zeros(),
                covariance: Matrix4::zeros(),
                heading,
                radius,
                born: time,
                last_seen: time,
                hits: 1,
                keypoints,
            };
            track.store(&filter);
            self.next_id += 1;
            self.tracks.push(track);
            self.books.push(Book { radius_samples, updated: true });
        }
        self.laser_paired = taken;
    }

    /// Removes the tracks that are lost, never made it, or duplicate another.
    fn prune(&mut self, time: f64, pose: &Pose, camera: &CameraFrame, scan: &LaserScan) {
        let config = &self.config;
        let keep = &mut self.keep;
        keep.clear();
        for (track, book) in self.tracks.iter().zip(&self.books) {
            let unseen = time - track.last_seen;
            let finite = track.position.x.is_finite()
                && track.position.y.is_finite()
                && track.velocity.x.is_finite()
                && track.velocity.y.is_finite();
            let alive = if !finite || position_std(&track.covariance) > config.max_position_std {
                false
            } else if track.confirmed {
                let limit = if !book.updated && hidden(config, track, pose, camera, scan) {
                    config.occluded_max_unseen
                } else {
                    config.confirmed_max_unseen
                };
                unseen <= limit
            } else {
                unseen <= config.tentative_max_unseen && time - track.born <= config.confirm_window
            };
            keep.push(alive);
        }
        // One person tracked twice: keep the track updated now, then the confirmed one, then
        // the one with more hits, then the older.
        for a in 0..self.tracks.len() {
            for b in a + 1..self.tracks.len() {
                if !(keep[a] && keep[b]) {
                    continue;
                }
                if (self.tracks[a].position - self.tracks[b].position).norm() >= config.duplicate_distance {
                    continue;
                }
                let strength = |i: usize| (self.books[i].updated, self.tracks[i].confirmed, self.tracks[i].hits);
                // Ties go to the older track, `a` (tracks are kept in id order).
                if strength(b) > strength(a) {
                    keep[a] = false;
                } else {
                    keep[b] = false;
                }
            }
        }
        let mut index = 0;
        self.tracks.retain(|_| {
            index += 1;
            keep[index - 1]
        });
        let mut index = 0;
        self.books.retain(|_| {
            index += 1;
            keep[index - 1]
        });
    }
}

/// A detection's world position and covariance: range noise along the line of sight,
/// bearing noise across it.
fn camera_position(config: &TrackerConfig, pose: &Pose, detection: &Detection) -> CameraPosition {
    let direction = pose.heading + detection.bearing;
    let along = Vector2::new(direction.cos(), direction.sin());
    let range = detection.range;
    let position = pose.position() + along * range;
    let range_std = config.camera_range_noise_base + config.camera_range_noise_per_square * range * range;
    let across_std = (range * config.camera_bearing_noise).max(0.005);
    CameraPosition { position, covariance: rotate_covariance(along, range_std, across_std) }
}

/// Two independent estimates of one position combined by their information.
fn fuse(
    a: Point2<f64>,
    a_covariance: &Matrix2<f64>,
    b: Point2<f64>,
    b_covariance: &Matrix2<f64>,
) -> Option<(Point2<f64>, Matrix2<f64>)> {
    let a_information = a_covariance.try_inverse()?;
    let b_information = b_covariance.try_inverse()?;
    let covariance = (a_information + b_information).try_inverse()?;
    let position = covariance * (a_information * a.coords + b_information * b.coords);
    (position.iter().all(|v| v.is_finite())).then(|| (Point2::from(position), covariance))
}

fn push_keypoints(history: &mut VecDeque<KeypointFrame>, time: f64, detection: &Detection) {
    while history.len() >= KEYPOINT_HISTORY {
        history.pop_front();
    }
    history.push_back(KeypointFrame { time, keypoints: detection.keypoints });
}

/// Turns a track's heading towards its velocity when it walks, else towards the body's
/// facing the camera gives, else leaves it.
fn steer_heading(config: &TrackerConfig, track: &mut Track, facing: Option<(f64, f64)>) {
    let speed = track.velocity.norm();
    let (target, gain) = if speed > config.heading_speed {
        (track.velocity.y.atan2(track.velocity.x), config.heading_smoothing)
    } else {
        match facing {
            Some((facing, confidence)) if confidence >= config.min_facing_confidence && facing.is_finite() => {
                (facing, config.facing_smoothing * confidence)
            }
            Some(_) | None => return,
        }
    };
    let turned = wrap(track.heading + gain.clamp(0.0, 1.0) * wrap(target - track.heading));
    if turned.is_finite() {
        track.heading = turned;
    }
}

/// The position's standard deviation along its covariance's larger axis.
fn position_std(covariance: &Matrix4<f64>) -> f64 {
    let (a, b, d) = (covariance[(0, 0)], covariance[(0, 1)], covariance[(1, 1)]);
    let mean = 0.5 * (a + d);
    let spread = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let largest = mean + spread;
    if largest.is_finite() {
        largest.max(0.0).sqrt()
    } else {
        f64::INFINITY
    }
}

/// Whether no sensor could have seen the track now: a laser ray towards it returns well
/// short of its near side (someone or something in front), or it is outside both the
/// laser's sweep and the camera's view.
fn hidden(config: &TrackerConfig, track: &Track, pose: &Pose, camera: &CameraFrame, scan: &LaserScan) -> bool {
    let offset = track.position - pose.position();
    let distance = offset.norm();
    let bearing = wrap(offset.y.atan2(offset.x) - pose.heading);
    if !(distance.is_finite() && bearing.is_finite()) {
        return true;
    }
    let mut laser_covers = false;
    let rays = scan.ranges.len();
    let increment = scan.angle_increment;
    if rays > 0 && increment.is_finite() && increment != 0.0 && scan.angle_min.is_finite() {
        let index = ((bearing - scan.angle_min) / increment).round();
        let in_sweep = index >= 0.0 && index <= (rays - 1) as f64;
        let in_range = scan.range_max.is_nan() || scan.range_max <= 0.0 || distance <= scan.range_max;
        if in_sweep && in_range {
            laser_covers = true;
            let index = index as usize;
            let near_side = distance - track.radius - config.occlusion_margin;
            let blocked = (index.saturating_sub(1)..=(index + 1).min(rays - 1)).any(|i| {
                let range = f64::from(scan.ranges[i]);
                range.is_finite() && range >= config.laser.min_range && range < near_side
            });
            if blocked {
                return true;
            }
        }
    }
    let intrinsics = &camera.intrinsics;
    let camera_covers = bearing.abs() <= 0.5 * intrinsics.fov && distance <= intrinsics.range;
    !(laser_covers || camera_covers)
}

/// Kuhn–Munkres maximises total weight; costs become weights below a ceiling no pair
/// reaches, so that more pairs always beat fewer and, among as many, the cheaper win.
fn weight_from_cost(cost: f64) -> i64 {
    const CEILING: f64 = 1_000_000.0;
    // Costs are χ² distances plus log-determinants, a few tens at most; millis resolve them.
    let scaled = ((cost + 100.0) * 1000.0).clamp(0.0, CEILING - 1.0);
    (CEILING - scaled).round() as i64
}

/// A dense weight matrix kept between solves; a weight of 0 marks a pair not allowed.
#[derive(Debug, Clone, Default)]
struct WeightTable {
    rows: usize,
    columns: usize,
    values: Vec<i64>,
}

impl Weights<i64> for WeightTable {
    fn rows(&self) -> usize {
        self.rows
    }

    fn columns(&self) -> usize {
        self.columns
    }

    fn at(&self, row: usize, col: usize) -> i64 {
        self.values[row * self.columns + col]
    }

    fn neg(&self) -> WeightTable {
        WeightTable { rows: self.rows, columns: self.columns, values: self.values.iter().map(|v| -v).collect() }
    }
}

/// Assigns rows to columns at the greatest total weight, pairs that `weight` refuses
/// (`None`) never paired: `out[row]` is the row's column. The smaller side is laid out as
/// the matrix's rows, as Kuhn–Munkres needs.
fn solve_assignment(
    table: &mut WeightTable,
    rows: usize,
    columns: usize,
    weight: impl Fn(usize, usize) -> Option<i64>,
    out: &mut Vec<Option<usize>>,
) {
    out.clear();
    out.resize(rows, None);
    if rows == 0 || columns == 0 {
        return;
    }
    let transposed = rows > columns;
    let (table_rows, table_columns) = if transposed { (columns, rows) } else { (rows, columns) };
    table.rows = table_rows;
    table.columns = table_columns;
    table.values.clear();
    let mut any = false;
    for r in 0..table_rows {
        for c in 0..table_columns {
            let (row, column) = if transposed { (c, r) } else { (r, c) };
            let w = weight(row, column).unwrap_or(0).max(0);
            any |= w > 0;
            table.values.push(w);
        }
    }
    if !any {
        return;
    }
    let (_, matched) = kuhn_munkres(&*table);
    for (r, &c) in matched.iter().enumerate() {
        if table.at(r, c) <= 0 {
            continue;
        }
        let (row, column) = if transposed { (c, r) } else { (r, c) };
        out[row] = Some(column);
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Point2, Vector2};

    use super::*;
    use crate::perception::facing::synthetic::detection;
    use crate::perception::kalman::tests::Noise;
    use crate::perception::laser::synthetic::{empty_map, ray_circle, scan};
    use crate::robot::Intrinsics;

    /// A person of the synthetic world: walks from `start` at `velocity` between `from` and
    /// `until` seconds (absent otherwise), facing `facing` when standing.
    #[derive(Debug, Clone)]
    struct Walker {
        start: Point2<f64>,
        velocity: Vector2<f64>,
        radius: f64,
        facing: f64,
        from: f64,
        until: f64,
        /// Legs of a route: (time, new velocity) from then on.
        turns: Vec<(f64, Vector2<f64>)>,
    }

    impl Walker {
        fn standing(at: Point2<f64>, facing: f64) -> Walker {
            Walker {
                start: at,
                velocity: Vector2::zeros(),
                radius: 0.25,
                facing,
                from: 0.0,
                until: f64::INFINITY,
                turns: Vec::new(),
            }
        }

        fn walking(start: Point2<f64>, velocity: Vector2<f64>) -> Walker {
            Walker { velocity, ..Walker::standing(start, velocity.y.atan2(velocity.x)) }
        }

        fn present(&self, time: f64) -> bool {
            time >= self.from && time < self.until
        }

        fn position(&self, time: f64) -> Point2<f64> {
            let mut position = self.start;
            let mut velocity = self.velocity;
            let mut since = 0.0;
            for (at, next) in &self.turns {
                if time <= *at {
                    break;
                }
                position += velocity * (at - since);
                since = *at;
                velocity = *next;
            }
            position + velocity * (time - since)
        }

        fn velocity(&self, time: f64) -> Vector2<f64> {
            self.turns.iter().rev().find(|(at, _)| time > *at).map_or(self.velocity, |(_, v)| *v)
        }

        fn facing(&self, time: f64) -> f64 {
            let v = self.velocity(time);
            if v.norm() > 0.1 {
                v.y.atan2(v.x)
            } else {
                self.facing
            }
        }
    }

    /// The synthetic world: people as cylinders, a robot, the camera and the scanner with
    /// the simulator's noise.
    struct World {
        robot: Pose,
        people: Vec<Walker>,
        map: StaticGrid,
        noise: Noise,
        camera: bool,
        laser: bool,
    }

    impl World {
        fn new(robot: Pose, people: Vec<Walker>) -> World {
            World { robot, people, map: empty_map(20.0, 20.0), noise: Noise::new(11), camera: true, laser: true }
        }

        fn sense(&mut self, time: f64) -> (CameraFrame, LaserScan) {
            let bodies: Vec<(Point2<f64>, f64)> =
                self.people.iter().filter(|p| p.present(time)).map(|p| (p.position(time), p.radius)).collect();
            let intrinsics = Intrinsics::default();
            let mut detections = Vec::new();
            for walker in self.people.iter().filter(|p| p.present(time)) {
                let centre = walker.position(time);
                let offset = centre - self.robot.position();
                let distance = offset.norm();
                let toward = offset / distance;
                // Hidden when another body crosses the line to this one's centre in front.
                let blocked = bodies.iter().filter(|(c, _)| (c - centre).norm() > 1e-9).any(|(c, r)| {
                    ray_circle(self.robot.position(), toward, *c, *r).is_some_and(|t| t < distance - walker.radius)
                });
                let sigma = 1.5 * (0.5 + 0.5 * distance);
                let seen = detection(&self.robot, &intrinsics, centre, walker.facing(time), sigma, &mut self.noise);
                let (range_noise, bearing_noise) = (self.noise.gaussian(), self.noise.gaussian());
                let Some(mut seen) = seen else {
                    continue;
                };
                if !self.camera || blocked || distance > intrinsics.range {
                    continue;
                }
                seen.range += range_noise * (0.01 + 0.004 * distance * distance);
                seen.bearing += bearing_noise * 0.005;
                detections.push(seen);
            }
            detections.sort_by(|a, b| a.range.total_cmp(&b.range));
            let camera = CameraFrame { time, intrinsics, detections };
            let scan = if self.laser {
                scan(time, &self.robot, &bodies, &self.map, 0.01, &mut self.noise)
            } else {
                LaserScan::empty(time)
            };
            (camera, scan)
        }

        /// Runs the tracker at 10 Hz from `from` to `until`, calling `check` after each update.
        fn run(&mut self, tracker: &mut Tracker, from: f64, until: f64, mut check: impl FnMut(f64, &Tracker, &World)) {
            let steps = ((until - from) * 10.0).round() as usize;
            for step in 0..=steps {
                let time = from + step as f64 * 0.1;
                let (camera, scan) = self.sense(time);
                tracker.update(time, &self.robot.clone(), &camera, &scan, &self.map.clone());
                check(time, tracker, self);
            }
        }
    }

    fn confirmed(tracker: &Tracker) -> Vec<&Track> {
        tracker.tracks().iter().filter(|t| t.confirmed).collect()
    }

    /// The confirmed track nearest `at`, if one is within `within` metres.
    fn nearest(tracker: &Tracker, at: Point2<f64>, within: f64) -> Option<&Track> {
        confirmed(tracker)
            .into_iter()
            .filter(|t| (t.position - at).norm() < within)
            .min_by(|a, b| (a.position - at).norm().total_cmp(&(b.position - at).norm()))
    }

    #[test]
    fn people_passing_each_other_keep_their_ids() {
        let robot = Pose::new(1.0, 10.0, 0.0);
        let people = vec![
            Walker::walking(Point2::new(7.5, 10.5), Vector2::new(-1.2, 0.0)),
            Walker::walking(Point2::new(2.5, 9.5), Vector2::new(1.2, 0.0)),
        ];
        let mut world = World::new(robot, people);
        let mut tracker = Tracker::new(TrackerConfig::default());
        let mut ids: Option<(u64, u64)> = None;
        world.run(&mut tracker, 0.0, 4.5, |time, tracker, world| {
            if time < 0.5 {
                return;
            }
            let a = nearest(tracker, world.people[0].position(time), 0.4).map(|t| t.id);
            let b = nearest(tracker, world.people[1].position(time), 0.4).map(|t| t.id);
            let (Some(a), Some(b)) = (a, b) else {
                panic!("at {time:.1} s a person is not tracked: {:?}", tracker.tracks());
            };
            assert_ne!(a, b);
            let first = *ids.get_or_insert((a, b));
            assert_eq!((a, b), first, "ids switched at {time:.1} s");
            assert_eq!(confirmed(tracker).len(), 2, "at {time:.1} s: {:?}", tracker.tracks());
        });
    }

    #[test]
    fn person_crossing_behind_another_keeps_their_id() {
        // The one standing 1.5 m ahead hides the walker 5 m ahead for about a second (their
        // shadow is 1.2 m wide there).
        let robot = Pose::new(1.0, 10.0, 0.0);
        let people = vec![
            Walker::standing(Point2::new(2.5, 10.0), std::f64::consts::PI),
            Walker::walking(Point2::new(6.0, 7.6), Vector2::new(0.0, 1.2)),
        ];
        let mut world = World::new(robot, people);
        let mut tracker = Tracker::new(TrackerConfig::default());
        let mut walker_id = None;
        let mut hidden_frames = 0;
        world.run(&mut tracker, 0.0, 4.5, |time, tracker, world| {
            let position = world.people[1].position(time);
            if (position.y - 10.0).abs() < 0.6 {
                hidden_frames += 1;
            }
            if time < 0.5 || (position.y - 10.0).abs() < 1.2 {
                return;
            }
            let id = nearest(tracker, position, 0.4).map(|t| t.id);
            let Some(id) = id else {
                panic!("at {time:.1} s the walker is not tracked: {:?}", tracker.tracks());
            };
            assert_eq!(id, *walker_id.get_or_insert(id), "the walker's id changed at {time:.1} s");
            assert!(nearest(tracker, world.people[0].position(time), 0.3).is_some());
        });
        assert!(hidden_frames >= 9, "hidden for {hidden_frames} frames");
        assert!(tracker.tracks().iter().all(|t| t.id <= 2), "{:?}", tracker.tracks());
    }

    #[test]
    fn person_standing_still_keeps_one_id() {
        let robot = Pose::new(1.0, 10.0, 0.0);
        let facing = std::f64::consts::PI - 0.5;
        let mut world = World::new(robot, vec![Walker::standing(Point2::new(3.5, 10.5), facing)]);
        let mut tracker = Tracker::new(TrackerConfig::default());
        world.run(&mut tracker, 0.0, 10.0, |time, tracker, world| {
            assert_eq!(tracker.tracks().len(), 1, "at {time:.1} s: {:?}", tracker.tracks());
            let track = &tracker.tracks()[0];
            assert_eq!(track.id, 1);
            assert!((track.position - world.people[0].position(time)).norm() < 0.1);
            if time > 2.0 {
                assert!(track.velocity.norm() < 0.2, "at {time:.1} s: {:?}", track.velocity);
                assert!(wrap(track.heading - facing).abs() < 0.35, "heading {:.2} at {time:.1} s", track.heading);
            }
        });
        let track = &tracker.tracks()[0];
        assert!(track.confirmed);
        assert_eq!(track.keypoints.len(), KEYPOINT_HISTORY);
        assert!((track.radius - 0.25).abs() < 0.03, "radius {}", track.radius);
        assert_eq!(tracker.assignment(), &[Some(1)]);
    }

    #[test]
    fn track_is_confirmed_after_three_frames_not_one() {
        let robot = Pose::new(1.0, 10.0, 0.0);
        let mut world = World::new(robot, vec![Walker::standing(Point2::new(3.0, 10.0), std::f64::consts::PI)]);
        let mut tracker = Tracker::new(TrackerConfig::default());
        let mut states = Vec::new();
        world.run(&mut tracker, 0.0, 0.3, |_, tracker, _| {
            states.push(tracker.tracks().iter().map(|t| t.confirmed).collect::<Vec<_>>())
        });
        assert_eq!(states, vec![vec![false], vec![false], vec![true], vec![true]]);
    }

    #[test]
    fn track_dies_after_unseen_longer_than_the_limit() {
        let robot = Pose::new(1.0, 10.0, 0.0);
        let mut person = Walker::standing(Point2::new(3.0, 10.0), std::f64::consts::PI);
        person.until = 2.0;
        let mut world = World::new(robot, vec![person]);
        let mut tracker = Tracker::new(TrackerConfig::default());
        let limit = tracker.config().confirmed_max_unseen;
        world.run(&mut tracker, 0.0, 4.0, |time, tracker, _| {
            let unseen = time - 1.95;
            let alive = !tracker.tracks().is_empty();
            if unseen < limit - 0.05 {
                assert!(alive, "gone at {time:.1} s");
            } else if unseen > limit + 0.1 {
                assert!(!alive, "still there at {time:.1} s: {:?}", tracker.tracks());
            }
        });
    }

    #[test]
    fn hidden_track_lives_longer() {
        // Someone steps in front of a standing person and stays: the hidden track is kept
        // for the occluded limit, not the plain-view one.
        let robot = Pose::new(1.0, 10.0, 0.0);
        let mut blocker = Walker::standing(Point2::new(2.0, 10.0), std::f64::consts::PI);
        blocker.from = 1.0;
        let mut world =
            World::new(robot, vec![Walker::standing(Point2::new(4.0, 10.0), std::f64::consts::PI), blocker]);
        let mut tracker = Tracker::new(TrackerConfig::default());
        let config = tracker.config().clone();
        world.run(&mut tracker, 0.0, 5.0, |time, tracker, world| {
            let far = nearest(tracker, world.people[0].position(time), 0.5).is_some();
            let unseen = time - 0.95;
            if time < 0.5 {
                return;
            }
            if unseen < config.occluded_max_unseen - 0.05 {
                assert!(far, "hidden person dropped at {time:.1} s");
            } else if unseen > config.occluded_max_unseen + 0.1 {
                assert!(!far, "hidden person kept at {time:.1} s");
            }
        });
    }

    #[test]
    fn one_frame_laser_blob_is_never_confirmed() {
        let robot = Pose::new(1.0, 10.0, 0.0);
        let mut blob = Walker::standing(Point2::new(4.0, 9.0), 0.0);
        blob.from = 1.0;
        blob.until = 1.05;
        let mut world = World::new(robot, vec![blob]);
        world.camera = false;
        let mut tracker = Tracker::new(TrackerConfig::default());
        let mut born = false;
        world.run(&mut tracker, 0.0, 3.0, |time, tracker, _| {
            born |= !tracker.tracks().is_empty();
            assert!(confirmed(tracker).is_empty(), "confirmed at {time:.1} s");
            if time > 1.5 {
                assert!(tracker.tracks().is_empty(), "still there at {time:.1} s");
            }
        });
        assert!(born, "the blob never made a tentative track");
    }

    #[test]
    fn walking_velocity_is_within_a_tenth_after_two_seconds() {
        let robot = Pose::new(1.0, 10.0, 0.0);
        let velocity = Vector2::new(0.3, 1.2 * 0.9682);
        let velocity = velocity * (1.2 / velocity.norm());
        let mut world = World::new(robot, vec![Walker::walking(Point2::new(4.0, 8.5), velocity)]);
        let mut tracker = Tracker::new(TrackerConfig::default());
        world.run(&mut tracker, 0.0, 3.0, |time, tracker, world| {
            if time < 2.0 {
                return;
            }
            let track = nearest(tracker, world.people[0].position(time), 0.3).unwrap();
            let error = (track.velocity - velocity).norm();
            assert!(error < 0.1, "at {time:.1} s velocity {:?} is {error:.3} m/s off", track.velocity);
            assert!(wrap(track.heading - velocity.y.atan2(velocity.x)).abs() < 0.15);
        });
    }

    #[test]
    fn laser_alone_tracks_someone_behind_the_robot() {
        let robot = Pose::new(10.0, 10.0, 0.0);
        // Behind and to the left, outside the camera's view, walking across.
        let mut world = World::new(robot, vec![Walker::walking(Point2::new(8.5, 12.0), Vector2::new(0.0, 0.8))]);
        let mut tracker = Tracker::new(TrackerConfig::default());
        world.run(&mut tracker, 0.0, 4.0, |time, tracker, world| {
            assert!(tracker.assignment().is_empty());
            if time < 0.5 {
                return;
            }
            let track = nearest(tracker, world.people[0].position(time), 0.2);
            let Some(track) = track else {
                panic!("at {time:.1} s: {:?}", tracker.tracks());
            };
            assert_eq!(track.id, 1);
        });
    }

    #[test]
    fn camera_alone_tracks_and_assigns() {
        let robot = Pose::new(1.0, 10.0, 0.0);
        let people = vec![Walker::standing(Point2::new(3.0, 10.6), 3.0), Walker::standing(Point2::new(4.0, 9.4), 2.5)];
        let mut world = World::new(robot, people);
        world.laser = false;
        let mut tracker = Tracker::new(TrackerConfig::default());
        world.run(&mut tracker, 0.0, 3.0, |time, tracker, world| {
            assert_eq!(tracker.assignment().len(), 2);
            if time < 0.5 {
                return;
            }
            let ids: Vec<u64> =
                world.people.iter().map(|p| nearest(tracker, p.position(time), 0.3).unwrap().id).collect();
            assert_eq!(ids, vec![1, 2]);
            // Detections come nearest first: the one at 2 m, then the one at 3 m.
            assert_eq!(tracker.assignment(), &[Some(1), Some(2)]);
        });
    }

    #[test]
    fn camera_and_laser_of_one_person_make_one_track() {
        let robot = Pose::new(1.0, 10.0, 0.0);
        for distance in [1.0, 2.5, 4.5] {
            let mut world =
                World::new(robot, vec![Walker::standing(Point2::new(1.0 + distance, 10.2), std::f64::consts::PI)]);
            let mut tracker = Tracker::new(TrackerConfig::default());
            world.run(&mut tracker, 0.0, 2.0, |time, tracker, _| {
                assert_eq!(tracker.tracks().len(), 1, "at {distance} m, {time:.1} s: {:?}", tracker.tracks());
                assert_eq!(tracker.assignment(), &[Some(1)]);
            });
        }
    }

    #[test]
    fn same_frames_give_the_same_tracks() {
        let robot = Pose::new(1.0, 10.0, 0.0);
        let people = vec![
            Walker::walking(Point2::new(7.5, 10.5), Vector2::new(-1.0, 0.1)),
            Walker::walking(Point2::new(2.5, 9.5), Vector2::new(1.0, 0.0)),
            Walker::standing(Point2::new(4.0, 12.0), 0.0),
        ];
        let run = || {
            let mut world = World::new(robot, people.clone());
            let mut tracker = Tracker::new(TrackerConfig::default());
            world.run(&mut tracker, 0.0, 3.0, |_, _, _| {});
            tracker.tracks().to_vec()
        };
        assert_eq!(run(), run());
    }

    #[test]
    fn bad_input_is_skipped_without_panicking() {
        let robot = Pose::new(1.0, 10.0, 0.0);
        let mut world = World::new(robot, vec![Walker::standing(Point2::new(3.0, 10.0), std::f64::consts::PI)]);
        let mut tracker = Tracker::new(TrackerConfig::default());
        world.run(&mut tracker, 0.0, 1.0, |_, _, _| {});
        let before = tracker.tracks().to_vec();
        let (camera, scan) = world.sense(1.1);
        let map = world.map.clone();
        // Time going backwards, standing still, or not a number: nothing changes.
        tracker.update(0.5, &robot, &camera, &scan, &map);
        tracker.update(1.0, &robot, &camera, &scan, &map);
        tracker.update(f64::NAN, &robot, &camera, &scan, &map);
        tracker.update(1.1, &Pose::new(f64::NAN, 0.0, 0.0), &camera, &scan, &map);
        assert_eq!(tracker.tracks(), &before[..]);
        assert_eq!(tracker.assignment(), &[None]);
        // Broken detections and sweeps are skipped, the rest still used.
        let mut broken = camera.clone();
        let mut nan = broken.detections[0].clone();
        nan.range = f64::NAN;
        let mut infinite = broken.detections[0].clone();
        infinite.bearing = f64::INFINITY;
        broken.detections.extend([nan, infinite]);
        let mut bad_scan = scan.clone();
        bad_scan.ranges.iter_mut().step_by(3).for_each(|r| *r = f32::NAN);
        tracker.update(1.1, &robot, &broken, &bad_scan, &map);
        assert_eq!(tracker.assignment(), &[Some(1), None, None]);
        let (mut camera, scan) = world.sense(1.15);
        camera.detections[0].keypoints = [[f32::NAN, f32::INFINITY, 1.0]; KEYPOINTS];
        tracker.update(1.15, &robot, &camera, &scan, &map);
        assert_eq!(tracker.assignment(), &[Some(1)]);
        // Empty frames, an empty map, a huge gap.
        let no_map = StaticGrid { width: 0, height: 0, resolution: 0.0, cells: Vec::new() };
        tracker.update(1.2, &robot, &CameraFrame::empty(1.2), &LaserScan::empty(1.2), &no_map);
        tracker.update(1e9, &robot, &CameraFrame::empty(1e9), &LaserScan::empty(1e9), &map);
        assert!(tracker.tracks().is_empty());
        tracker.update(f64::INFINITY, &robot, &camera, &scan, &map);
        let ids_before = tracker.tracks().len();
        let (camera, scan) = world.sense(2.0);
        tracker.update(
            1e9 + 1.0,
            &robot,
            &CameraFrame { time: 1e9 + 1.0, ..camera },
            &LaserScan { time: 1e9 + 1.0, ..scan },
            &map,
        );
        assert_eq!(tracker.tracks().len(), ids_before + 1);
        assert!(tracker.tracks().iter().all(|t| t.id >= 2), "ids are never reused");
    }

    #[test]
    fn repeated_sensor_frames_are_used_once() {
        let robot = Pose::new(1.0, 10.0, 0.0);
        let mut world = World::new(robot, vec![Walker::standing(Point2::new(3.0, 10.0), std::f64::consts::PI)]);
        let mut tracker = Tracker::new(TrackerConfig::default());
        let (camera, scan) = world.sense(0.0);
        let map = world.map.clone();
        tracker.update(0.0, &robot, &camera, &scan, &map);
        tracker.update(0.05, &robot, &camera, &scan, &map);
        assert_eq!(tracker.tracks()[0].hits, 1);
        assert_eq!(tracker.assignment(), &[None]);
    }

    #[test]
    fn assignment_solver_pairs_the_cheapest_and_refuses_the_gated() {
        let mut table = WeightTable::default();
        let mut out = Vec::new();
        // 3 rows, 2 columns: transposed inside.
        let costs = [[Some(1.0), Some(5.0)], [Some(2.0), None], [None, None]];
        solve_assignment(&mut table, 3, 2, |r, c| costs[r][c].map(weight_from_cost), &mut out);
        assert_eq!(out, vec![Some(1), Some(0), None]);
        solve_assignment(&mut table, 2, 3, |_, _| None, &mut out);
        assert_eq!(out, vec![None, None]);
        solve_assignment(&mut table, 0, 3, |_, _| Some(1), &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn ids_hold_through_turns_and_stops() {
        // Turns and stops from one frame to the next, harsher than any walker: the gate's
        // floor and the manoeuvre widening must keep the track on the person.
        let routes = [
            (Vector2::new(1.2, 0.0), vec![(1.5, Vector2::new(0.0, 1.2)), (3.0, Vector2::zeros())]),
            (Vector2::new(1.2, 0.0), vec![(1.5, Vector2::new(-1.2, 0.0)), (3.0, Vector2::new(0.0, 1.2))]),
            (Vector2::zeros(), vec![(1.0, Vector2::new(1.3, 0.0)), (2.0, Vector2::new(0.0, 1.4))]),
            (Vector2::new(1.2, 0.0), vec![(1.5, Vector2::new(0.8, 0.8)), (2.5, Vector2::new(-0.8, 0.8))]),
        ];
        for (route, (velocity, turns)) in routes.into_iter().enumerate() {
            let robot = Pose::new(1.0, 10.0, 0.0);
            let mut walker = Walker::walking(Point2::new(3.0, 8.0), velocity);
            walker.turns = turns;
            let mut world = World::new(robot, vec![walker]);
            let mut tracker = Tracker::new(TrackerConfig::default());
            world.run(&mut tracker, 0.0, 4.5, |time, tracker, world| {
                if time < 0.5 {
                    return;
                }
                let position = world.people[0].position(time);
                let track = nearest(tracker, position, 0.2);
                assert_eq!(track.map(|t| t.id), Some(1), "route {route} at {time:.1} s: {:?}", tracker.tracks());
                assert_eq!(tracker.tracks().len(), 1, "route {route} at {time:.1} s: {:?}", tracker.tracks());
            });
        }
    }

    #[test]
    fn garbage_never_panics() {
        let mut noise = Noise::new(99);
        let mut pick = |choices: &[f64]| {
            let draw = noise.gaussian();
            let index = ((draw.abs() * 1000.0) as usize) % choices.len();
            (choices[index], draw)
        };
        let odd = [0.0, -1.0, 1e-300, 1e300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 3.0, 0.5, -0.0];
        let map = empty_map(10.0, 10.0);
        let mut tracker = Tracker::new(TrackerConfig::default());
        let mut time = 0.0;
        let mut updated = 0;
        for _ in 0..300 {
            // The clock mostly advances, sometimes stands still or leaps; a frame's own time
            // is sometimes not a number or from the past.
            time += pick(&[0.1, 0.0, 0.1, 1e-12, 0.1, 30.0, 0.1]).0;
            let frame_time = pick(&[time, time, time, f64::NAN, time - 0.5]).0;
            let x = 5.0 + pick(&[0.0, 0.0, 0.0, f64::NAN, 1e300]).0;
            let pose = Pose::new(x, 5.0, pick(&odd).0);
            let detections = (0..(pick(&[0.0, 1.0, 3.0]).0 as usize))
                .map(|_| Detection {
                    range: pick(&odd).0.abs(),
                    bearing: pick(&odd).0,
                    confidence: pick(&odd).0,
                    keypoints: [[pick(&odd).0 as f32 * 100.0, pick(&odd).0 as f32, pick(&odd).0 as f32]; KEYPOINTS],
                    face: None,
                })
                .collect();
            let camera = CameraFrame {
                time: pick(&[frame_time, frame_time, f64::NAN, 0.0]).0,
                intrinsics: Intrinsics::default(),
                detections,
            };
            let ranges = (0..(pick(&[0.0, 5.0, 181.0]).0 as usize)).map(|_| pick(&odd).0 as f32).collect();
            let scan = LaserScan {
                time: pick(&[frame_time, f64::NAN]).0,
                angle_min: pick(&odd).0,
                angle_increment: pick(&[0.026, 0.0, -0.026, f64::NAN, 1e300]).0,
                ranges,
                range_max: pick(&odd).0,
            };
            let before = tracker.tracks().to_vec();
            tracker.update(frame_time, &pose, &camera, &scan, &map);
            updated += usize::from(tracker.tracks() != &before[..]);
            assert_eq!(tracker.assignment().len(), camera.detections.len());
            assert!(tracker.tracks().windows(2).all(|w| w[0].id < w[1].id));
        }
        assert!(updated > 10, "only {updated} updates changed anything");
    }
}
