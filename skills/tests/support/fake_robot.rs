//! A deterministic kinematic robot for skill tests, without the simulator: a unicycle with
//! the drive's acceleration limits integrated at 50 Hz, a room drawn by hand as a
//! [`StaticGrid`], named places, and people whose motion is scripted as a function of time
//! (or, for a follower, of where the robot has been).
//!
//! It records every integration step and whether the robot's disc ever overlapped a wall
//! cell or a person's body, so tests can ask what happened after a run.

use std::sync::{Arc, Mutex};

use arbor_skills::motion::costmap::StaticGrid;
// the keypoints the body model has, in the indices the facing estimate reads
use arbor_skills::perception::facing::{L_EAR, L_EYE, L_HIP, L_SHOULDER, NECK, NOSE, R_EAR, R_EYE, R_HIP, R_SHOULDER};
use arbor_skills::robot::{
    CameraFrame, Detection, DriveLimits, Intrinsics, LaserScan, Place, Pose, Robot, SharedRobot, KEYPOINTS,
};
use nalgebra::{Point2, Vector2};

/// Integration steps per second.
pub const STEP_HZ: f64 = 50.0;
/// Seconds per integration step.
pub const DT: f64 = 1.0 / STEP_HZ;
/// Metres per cell of the hand-drawn rooms.
pub const RES: f64 = super::grids::RES;
/// A person's body radius, metres.
pub const PERSON_RADIUS: f64 = 0.25;
/// How far the robot perceives people (when nothing stands in between), metres.
pub const PERCEPTION_RANGE: f64 = 10.0;

/// The drive of the tests: 0.3 m radius, 1 m/s, 1.5 rad/s, 1 m/s², 3 rad/s².
pub fn limits() -> DriveLimits {
    DriveLimits {
        radius: 0.3,
        max_speed: 1.0,
        max_reverse: 0.5,
        max_turn_rate: 1.5,
        max_accel: 1.0,
        max_turn_accel: 3.0,
    }
}

pub fn p(x: f64, y: f64) -> Point2<f64> {
    Point2::new(x, y)
}

/// The tests measure turns with the skills' own wrapping.
pub use stdx::angle::wrap;

// ---------------------------------------------------------------------------------------
// Rooms
// ---------------------------------------------------------------------------------------

/// A room being drawn: an occupancy grid at [`RES`] with walls 0.1 m thick on its edges.
pub struct Room {
    grid: StaticGrid,
}

impl Room {
    /// A `w × h` m room, walled all round.
    pub fn new(w: f64, h: f64) -> Room {
        let room = Room { grid: super::grids::grid(w, h) };
        room.wall(0.0, 0.0, w, 0.1).wall(0.0, h - 0.1, w, h).wall(0.0, 0.0, 0.1, h).wall(w - 0.1, 0.0, w, h)
    }

    /// Fills every cell whose centre lies in `[x0, x1] × [y0, y1]` (metres).
    pub fn wall(mut self, x0: f64, y0: f64, x1: f64, y1: f64) -> Room {
        super::grids::fill(&mut self.grid, x0, y0, x1, y1);
        self
    }

    /// A closed box of 0.1 m walls round `[x0, x1] × [y0, y1]`.
    pub fn closed_box(self, x0: f64, y0: f64, x1: f64, y1: f64) -> Room {
        self.wall(x0, y0, x1, y0 + 0.1).wall(x0, y1 - 0.1, x1, y1).wall(x0, y0, x0 + 0.1, y1).wall(x1 - 0.1, y0, x1, y1)
    }

    pub fn grid(self) -> StaticGrid {
        self.grid
    }
}

/// The internal wall of [`two_rooms`]: x from 6.0 to 6.1 …
pub const WALL_X: (f64, f64) = (6.0, 6.1);
/// … with a gap for y from 3.2 to 4.8.
pub const GAP_Y: (f64, f64) = (3.2, 4.8);

/// 12 × 8 m: two rooms joined by a 1.6 m gap in the wall at x = 6, and a closed-off
/// 2 × 2 m box in the north-east corner (x 9–11, y 5.5–7.5) that nobody can get into.
pub fn two_rooms() -> StaticGrid {
    Room::new(12.0, 8.0)
        .wall(WALL_X.0, 0.0, WALL_X.1, GAP_Y.0)
        .wall(WALL_X.0, GAP_Y.1, WALL_X.1, 8.0)
        .closed_box(9.0, 5.5, 11.0, 7.5)
        .grid()
}

pub fn place(name: &str, x: f64, y: f64, heading: Option<f64>) -> Place {
    Place { name: name.to_owned(), at: p(x, y), heading, radius: 0.5 }
}

/// The places of [`two_rooms`]: `home` (2, 4) facing east in the west room; `kitchen`
/// (9.5, 2.5) facing north and `window` (10.5, 4) facing east in the east room; `boxed`
/// (10, 6.5) inside the closed box.
pub fn two_rooms_places() -> Vec<Place> {
    vec![
        place("home", 2.0, 4.0, Some(0.0)),
        place("kitchen", 9.5, 2.5, Some(std::f64::consts::FRAC_PI_2)),
        place("window", 10.5, 4.0, Some(0.0)),
        place("boxed", 10.0, 6.5, None),
    ]
}

// ---------------------------------------------------------------------------------------
// People
// ---------------------------------------------------------------------------------------

/// How a scripted person moves.
#[derive(Debug, Clone, PartialEq)]
pub enum Script {
    /// Stands at `at`, facing `heading`.
    Stand { at: Point2<f64>, heading: f64 },
    /// Stands at `from` facing `to` until `start` (seconds), walks to `to` at `speed`, and
    /// stands there.
    Walk { from: Point2<f64>, to: Point2<f64>, speed: f64, start: f64 },
    /// Stands at `from` facing `heading` until `start`, then walks after the robot at
    /// `speed` along the robot's own track (so never through a wall), stopping whenever
    /// within `gap` of it.
    FollowRobot { from: Point2<f64>, heading: f64, start: f64, speed: f64, gap: f64 },
}

/// A scripted person and their state.
#[derive(Debug, Clone)]
pub struct Person {
    pub name: String,
    pub script: Script,
    pub position: Point2<f64>,
    pub velocity: Vector2<f64>,
    pub heading: f64,
    /// The index into the robot's track a follower walks to next.
    next_track: Option<usize>,
}

impl Person {
    fn new(name: &str, script: Script) -> Person {
        let (position, heading) = match &script {
            Script::Stand { at, heading } => (*at, *heading),
            Script::Walk { from, to, .. } => (*from, (to.y - from.y).atan2(to.x - from.x)),
            Script::FollowRobot { from, heading, .. } => (*from, *heading),
        };
        Person { name: name.to_owned(), script, position, velocity: Vector2::zeros(), heading, next_track: None }
    }

    /// Moves to time `t`, one step of `DT` after the last.
    fn step(&mut self, t: f64, robot: Point2<f64>, track: &[Point2<f64>]) {
        let before = self.position;
        match self.script.clone() {
            Script::Stand { .. } => {}
            Script::Walk { from, to, speed, start } => {
                let length = (to - from).norm();
                let walked = ((t - start) * speed).clamp(0.0, length);
                if length > 0.0 {
                    self.position = from + (to - from) * (walked / length);
                }
            }
            Script::FollowRobot { start, speed, gap, .. } => {
                if t > start && (robot - self.position).norm() > gap {
                    let index = *self.next_track.get_or_insert_with(|| nearest(track, self.position));
                    let mut budget = speed * DT;
                    let mut index = index;
                    while budget > 0.0 && index < track.len() {
                        let offset = track[index] - self.position;
                        if offset.norm() <= budget {
                            self.position = track[index];
                            budget -= offset.norm();
                            index += 1;
                        } else {
                            self.position += offset * (budget / offset.norm());
                            budget = 0.0;
                        }
                    }
                    self.next_track = Some(index.min(track.len().saturating_sub(1)));
                }
            }
        }
        self.velocity = (self.position - before) / DT;
        if self.velocity.norm() > 1e-6 {
            self.heading = self.velocity.y.atan2(self.velocity.x);
        }
    }
}

fn nearest(track: &[Point2<f64>], at: Point2<f64>) -> usize {
    track
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - at).norm_squared().total_cmp(&(b.1 - at).norm_squared()))
        .map_or(0, |(i, _)| i)
}

// ---------------------------------------------------------------------------------------
// The robot
// ---------------------------------------------------------------------------------------

/// One integration step, as recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Seconds, at the end of the step.
    pub time: f64,
    pub pose: Pose,
    /// Forward speed and turn rate at the end of the step.
    pub v: f64,
    pub w: f64,
    /// The command in force during the step.
    pub commanded: (f64, f64),
    /// Where each person was, in the order they were added.
    pub people: Vec<Point2<f64>>,
}

/// A contact: when, and where the robot was.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    pub time: f64,
    pub pose: Pose,
    /// A wall cell's centre, or the person's name.
    pub with: String,
}

/// A kinematic unicycle robot in a hand-drawn room with scripted people.
pub struct FakeRobot {
    steps: u64,
    pose: Pose,
    v: f64,
    w: f64,
    commanded: (f64, f64),
    limits: DriveLimits,
    grid: Arc<StaticGrid>,
    places: Vec<Place>,
    people: Vec<Person>,
    /// Where the robot has been, a point every 5 cm travelled (for followers).
    track: Vec<Point2<f64>>,
    history: Vec<Sample>,
    wall_contact: Option<Contact>,
    person_contact: Option<Contact>,
    /// The least centre-to-centre distance to each person, metres.
    closest: Vec<f64>,
}

impl FakeRobot {
    pub fn new(grid: StaticGrid, places: Vec<Place>, start: Pose) -> FakeRobot {
        FakeRobot {
            steps: 0,
            pose: start,
            v: 0.0,
            w: 0.0,
            commanded: (0.0, 0.0),
            limits: limits(),
            grid: Arc::new(grid),
            places,
            people: Vec::new(),
            track: vec![start.position()],
            history: Vec::new(),
            wall_contact: None,
            person_contact: None,
            closest: Vec::new(),
        }
    }

    /// The two rooms of [`two_rooms`] with their places, the robot at `start`.
    pub fn in_two_rooms(start: Pose) -> FakeRobot {
        FakeRobot::new(two_rooms(), two_rooms_places(), start)
    }

    pub fn with_person(mut self, name: &str, script: Script) -> FakeRobot {
        let person = Person::new(name, script);
        self.closest.push((person.position - self.pose.position()).norm());
        self.people.push(person);
        self
    }

    /// Already moving: at `v` m/s and `w` rad/s, and commanded to go on so.
    pub fn moving(mut self, v: f64, w: f64) -> FakeRobot {
        (self.v, self.w, self.commanded) = (v, w, (v, w));
        self
    }

    /// Shares the robot with the skills; the caller keeps the concrete handle.
    pub fn shared(self) -> (Arc<Mutex<FakeRobot>>, SharedRobot) {
        let concrete = Arc::new(Mutex::new(self));
        let shared: SharedRobot = concrete.clone();
        (concrete, shared)
    }

    /// Integrates at 50 Hz up to time `t` (seconds); a time already passed does nothing.
    pub fn advance_to(&mut self, t: f64) {
        let target = (t * STEP_HZ).round() as u64;
        while self.steps < target {
            self.step();
        }
    }

    fn step(&mut self) {
        let (cv, cw) = self.commanded;
        self.v = toward(self.v, cv, self.limits.max_accel * DT);
        self.w = toward(self.w, cw, self.limits.max_turn_accel * DT);
        let mid = self.pose.heading + self.w * DT / 2.0;
        self.pose.x += self.v * mid.cos() * DT;
        self.pose.y += self.v * mid.sin() * DT;
        self.pose.heading = wrap(self.pose.heading + self.w * DT);
        self.steps += 1;
        let time = self.time();
        let here = self.pose.position();
        if self.track.last().is_none_or(|last| (last - here).norm() >= 0.05) {
            self.track.push(here);
        }
        for (i, person) in self.people.iter_mut().enumerate() {
            person.step(time, here, &self.track);
            let distance = (person.position - here).norm();
            self.closest[i] = self.closest[i].min(distance);
            if distance < self.limits.radius + PERSON_RADIUS && self.person_contact.is_none() {
                self.person_contact = Some(Contact { time, pose: self.pose, with: person.name.clone() });
            }
        }
        if self.wall_contact.is_none() {
            if let Some(cell) = self.wall_touched() {
                self.wall_contact =
                    Some(Contact { time, pose: self.pose, with: format!("[{:.3}, {:.3}]", cell.x, cell.y) });
            }
        }
        self.history.push(Sample {
            time,
            pose: self.pose,
            v: self.v,
            w: self.w,
            commanded: self.commanded,
            people: self.people.iter().map(|p| p.position).collect(),
        });
    }

    /// The centre of a wall cell the robot's disc overlaps (the map's edge counts as wall).
    fn wall_touched(&self) -> Option<Point2<f64>> {
        let r = self.limits.radius;
        let g = &self.grid;
        let (x, y) = (self.pose.x, self.pose.y);
        let extent = (g.width as f64 * RES, g.height as f64 * RES);
        if x - r < 0.0 || y - r < 0.0 || x + r > extent.0 || y + r > extent.1 {
            return Some(p(x, y));
        }
        let cols = ((x - r) / RES).floor() as usize..=(((x + r) / RES).floor() as usize).min(g.width - 1);
        let rows = ((y - r) / RES).floor() as usize..=(((y + r) / RES).floor() as usize).min(g.height - 1);
        for row in rows {
            for col in cols.clone() {
                if !g.cells[row * g.width + col] {
                    continue;
                }
                let (cx0, cy0) = (col as f64 * RES, row as f64 * RES);
                let dx = (cx0 - x).max(0.0).max(x - (cx0 + RES));
                let dy = (cy0 - y).max(0.0).max(y - (cy0 + RES));
                if dx * dx + dy * dy < r * r {
                    return Some(p(cx0 + RES / 2.0, cy0 + RES / 2.0));
                }
            }
        }
        None
    }

    /// Whether the straight line from `a` to `b` crosses no wall cell.
    fn sight_clear(&self, a: Point2<f64>, b: Point2<f64>) -> bool {
        let n = ((b - a).norm() / (RES / 2.0)).ceil().max(1.0) as usize;
        (0..=n).all(|i| self.free(a + (b - a) * (i as f64 / n as f64)))
    }

    /// Whether `q` is in the map and not in a wall cell.
    fn free(&self, q: Point2<f64>) -> bool {
        let (col, row) = ((q.x / RES).floor(), (q.y / RES).floor());
        if col < 0.0 || row < 0.0 {
            return false;
        }
        let (col, row) = (col as usize, row as usize);
        col < self.grid.width && row < self.grid.height && !self.grid.cells[row * self.grid.width + col]
    }

    /// Every integration step so far.
    pub fn history(&self) -> &[Sample] {
        &self.history
    }

    /// The first time the robot's disc overlapped a wall cell.
    pub fn wall_contact(&self) -> Option<&Contact> {
        self.wall_contact.as_ref()
    }

    /// The first time the robot's disc overlapped a person's body.
    pub fn person_contact(&self) -> Option<&Contact> {
        self.person_contact.as_ref()
    }

    /// The least centre-to-centre distance to the person called `name` so far.
    pub fn closest_to(&self, name: &str) -> Option<f64> {
        self.people.iter().position(|p| p.name == name).map(|i| self.closest[i])
    }

    /// The person called `name` now.
    pub fn person(&self, name: &str) -> Option<&Person> {
        self.people.iter().find(|p| p.name == name)
    }
}

/// `from` moved towards `to` by at most `by`.
fn toward(from: f64, to: f64, by: f64) -> f64 {
    if (to - from).abs() <= by {
        to
    } else {
        from + by.copysign(to - from)
    }
}

// ---------------------------------------------------------------------------------------
// The body the camera's pose network sees
// ---------------------------------------------------------------------------------------

/// The camera's height above the floor, metres.
pub const CAMERA_HEIGHT: f64 = 1.2;

/// The COCO-18 keypoints of a person standing at `centre` facing `facing` (world frame),
/// seen from `robot` through `pinhole` (level, at [`CAMERA_HEIGHT`], looking along the
/// robot's heading), without noise, each at confidence 0.9; a keypoint not found is
/// `[0, 0, 0]`.
///
/// The body is the one `arbor_skills::perception::facing` assumes: neck and shoulders
/// (±0.2 m) at 1.45 m, hips ±0.15 m at 1.0 m, the head's centre at 1.6 m with the nose
/// 0.1 m ahead of it, eyes ±0.035 m beside and 0.08 m ahead at 1.62 m, ears ±0.08 m
/// beside. Each point is seen along its outward normal, as far round as a body shows it:
/// the torso's points always, the nose while the face is less than ~100° from the camera,
/// each eye while it is less than ~85° from it (so neither from behind), each ear unless
/// it is turned more than ~107° away (both from behind, only the near one in profile). A
/// point behind the camera or outside the image is not found. Arms and legs are left out:
/// the facing needs none of them.
pub fn keypoints(robot: &Pose, pinhole: &Intrinsics, centre: Point2<f64>, facing: f64) -> [[f32; 3]; KEYPOINTS] {
    let mut keypoints = [[0.0f32; 3]; KEYPOINTS];
    let Some(to_camera) = (robot.position() - centre).try_normalize(1e-9) else {
        return keypoints;
    };
    let forward = Vector2::new(facing.cos(), facing.sin());
    let left = Vector2::new(-forward.y, forward.x);
    // (index, ahead, beside (+ = their left), height, the normal's turn from the facing,
    // the least cosine between the normal and the direction to the camera that shows it)
    let torso = (0.0, -2.0);
    let body = [
        (NOSE, 0.1, 0.0, 1.6, (0.0, -0.2)),
        (NECK, 0.0, 0.0, 1.45, torso),
        (R_SHOULDER, 0.0, -0.2, 1.45, torso),
        (L_SHOULDER, 0.0, 0.2, 1.45, torso),
        (R_HIP, 0.0, -0.15, 1.0, torso),
        (L_HIP, 0.0, 0.15, 1.0, torso),
        (R_EYE, 0.08, -0.035, 1.62, (-35f64.to_radians(), 0.1)),
        (L_EYE, 0.08, 0.035, 1.62, (35f64.to_radians(), 0.1)),
        (R_EAR, 0.0, -0.08, 1.6, (-std::f64::consts::FRAC_PI_2, -0.3)),
        (L_EAR, 0.0, 0.08, 1.6, (std::f64::consts::FRAC_PI_2, -0.3)),
    ];
    let (sin, cos) = robot.heading.sin_cos();
    for (index, ahead, beside, height, (turn, limit)) in body {
        let normal = Vector2::new((facing + turn).cos(), (facing + turn).sin());
        if normal.dot(&to_camera) <= limit {
            continue;
        }
        let point = centre + forward * ahead + left * beside;
        let d = point - robot.position();
        // the robot's frame (x ahead, y left), then the camera's: X right, Y down, Z ahead
        let (x, y) = (cos * d.x + sin * d.y, -sin * d.x + cos * d.y);
        let (cx, cy, cz) = (-y, CAMERA_HEIGHT - height, x);
        if cz < 0.05 {
            continue;
        }
        let u = pinhole.fx * cx / cz + pinhole.cx;
        let v = pinhole.fy * cy / cz + pinhole.cy;
        if (0.0..=pinhole.width).contains(&u) && (0.0..=pinhole.height).contains(&v) {
            keypoints[index] = [u as f32, v as f32, 0.9];
        }
    }
    keypoints
}

impl Robot for FakeRobot {
    fn time(&self) -> f64 {
        self.steps as f64 / STEP_HZ
    }

    fn pose(&self) -> Pose {
        self.pose
    }

    fn velocity(&self) -> (f64, f64) {
        (self.v, self.w)
    }

    fn commanded(&self) -> (f64, f64) {
        self.commanded
    }

    fn limits(&self) -> DriveLimits {
        self.limits
    }

    fn drive(&mut self, v: f64, w: f64) {
        let l = self.limits;
        self.commanded = if v.is_finite() && w.is_finite() {
            (v.clamp(-l.max_reverse, l.max_speed), w.clamp(-l.max_turn_rate, l.max_turn_rate))
        } else {
            (0.0, 0.0)
        };
    }

    fn places(&self) -> &[Place] {
        &self.places
    }

    fn static_map(&self) -> Arc<StaticGrid> {
        Arc::clone(&self.grid)
    }

    /// A camera all round the robot, without noise: every person within
    /// [`PERCEPTION_RANGE`] in sight is detected, where they are, with no face. Its pose
    /// network sees through the 640 × 480, 60° pinhole looking along the robot's heading
    /// ([`Intrinsics::default`]): a person there has the keypoints of [`keypoints`]; one
    /// the pinhole does not show has none.
    fn camera(&self) -> CameraFrame {
        let me = self.pose.position();
        let pinhole = Intrinsics::default();
        let mut detections: Vec<Detection> = self
            .people
            .iter()
            .filter(|person| (person.position - me).norm() <= PERCEPTION_RANGE && self.sight_clear(me, person.position))
            .map(|person| {
                let offset = person.position - me;
                Detection {
                    range: offset.norm(),
                    bearing: wrap(offset.y.atan2(offset.x) - self.pose.heading),
                    // the mean over the keypoints found, each found at 0.9
                    confidence: 0.9,
                    keypoints: keypoints(&self.pose, &pinhole, person.position, person.heading),
                    face: None,
                }
            })
            .collect();
        detections.sort_by(|a, b| a.range.total_cmp(&b.range));
        let intrinsics = Intrinsics { fov: std::f64::consts::TAU, range: PERCEPTION_RANGE, ..pinhole };
        CameraFrame { time: self.time(), intrinsics, detections }
    }

    /// A laser all round the robot, one ray a degree, without noise: walls and people.
    fn scan(&self) -> LaserScan {
        let me = self.pose.position();
        let increment = std::f64::consts::TAU / 360.0;
        let ranges = (0..360)
            .map(|i| {
                let direction = self.pose.heading + increment * i as f64;
                let d = Vector2::new(direction.cos(), direction.sin());
                let person = self
                    .people
                    .iter()
                    .filter_map(|person| {
                        // the ray's entry into the body's circle
                        let f = me - person.position;
                        let b = f.dot(&d);
                        let disc = b * b - (f.norm_squared() - PERSON_RADIUS * PERSON_RADIUS);
                        let t = -b - disc.max(0.0).sqrt();
                        (disc >= 0.0 && t > 0.0).then_some(t)
                    })
                    .fold(f64::INFINITY, f64::min);
                // the first wall cell along the ray, marched in steps of half a cell (once: a ray
                // that clips a cell's corner for less than a step passes it)
                let steps = (PERCEPTION_RANGE.min(person) / (RES / 2.0)).ceil() as usize;
                let wall = if self.free(me) {
                    (1..=steps).map(|k| k as f64 * RES / 2.0).find(|&t| !self.free(me + d * t)).unwrap_or(f64::INFINITY)
                } else {
                    RES / 2.0
                };
                let hit = person.min(wall);
                if hit <= PERCEPTION_RANGE {
                    hit as f32
                } else {
                    f32::INFINITY
                }
            })
            .collect();
        LaserScan { time: self.time(), angle_min: 0.0, angle_increment: increment, ranges, range_max: PERCEPTION_RANGE }
    }
}
