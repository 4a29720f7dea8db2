//! The robot's camera: a pinhole looking along the robot's heading that reports, for each
//! person it can see, a face detection with an identity embedding and 18 COCO keypoints in
//! pixels, as a face detector, a face-recognition network and OpenPose would.
//!
//! Everything is a pure function of the world as it is, the seed and the step: the noise of
//! person `id` at `step` comes from its own stream, so the same call always returns the same
//! frame, and reading the camera (or not) never changes the world.
//!
//! Sight is tested in space, point by point: each keypoint and the middle of the face needs
//! its own clear straight line from the optical centre, so a table hides legs but not the
//! head and shoulders above it, and a thin pillar hides only the points in its shadow.
//! Walls and obstacles are the world's to answer (`observe`'s `line_of_sight`); other
//! people, upright cylinders, are tested here.
//!
//! Camera frame: X right, Y down, Z forward (the optical axis); the optical centre is at
//! `CameraSpec::height` above the floor at the robot's position. A point projects to
//! `u = fx·X/Z + cx`, `v = fy·Y/Z + cy` with `fx = fy = (width/2)/tan(fov/2)`.

use crate::geometry::{Point2, Pose, Vector2};
use crate::human::body::{self, Side, KEYPOINTS};
use crate::rng::{SimRng, Stream};
use crate::scenario::CameraSpec;
use crate::state::{PersonState, FACE_DIM};
use nalgebra::{Point3, Vector3};
use stdx::angle::wrap;

/// What the camera sees in one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraFrame {
    /// The people in view, nearest first.
    pub people: Vec<PersonView>,
}

/// One person in view.
#[derive(Clone, Debug, PartialEq)]
pub struct PersonView {
    /// The person's `PersonState::id`: the camera knows who is who only as a track.
    pub person: usize,
    /// Robot frame: metres to the person's centre, and radians, + = to the robot's left.
    /// The truth, for evaluators and pictures.
    pub distance: f64,
    pub bearing: f64,
    /// The same as the robot measures them: range from the depth image and bearing from
    /// the pinhole, with noise ([`range_sigma`], [`BEARING_SIGMA`]).
    pub measured_range: f64,
    pub measured_bearing: f64,
    /// The face, when one of the detectors finds it.
    pub face: Option<FaceDetection>,
    /// `(u, v, confidence)` in pixels, COCO order; undetected points are `[0, 0, 0]` as
    /// OpenPose writes them.
    pub keypoints: [[f32; 3]; KEYPOINTS],
}

/// A detected face.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceDetection {
    /// `x, y, w, h` in pixels: the projected head, top of head to chin, clipped to the image.
    pub bbox: [f32; 4],
    pub confidence: f32,
    pub detector: Detector,
    /// The identity as a recognition network would see it: 128-d, unit length.
    pub embedding: Vec<f32>,
}

/// Which face detector found the face: a short-range model (faces within 2 m) or a
/// full-range one (up to 5 m), as in MediaPipe's face detection.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detector {
    ShortRange,
    FullRange,
}

/// An undetected keypoint, as OpenPose writes it.
pub const UNDETECTED: [f32; 3] = [0.0, 0.0, 0.0];

/// Faces within this distance, metres, go to the short-range detector.
pub const SHORT_RANGE: f64 = 2.0;
/// Faces beyond this distance, metres, are found by neither detector.
pub const FULL_RANGE: f64 = 5.0;

/// Standard deviation of the measured bearing of a person's centre, radians (about 0.6°):
/// the body's box centre wanders with the arms' swing and the gait.
pub const BEARING_SIGMA: f64 = 0.01;

/// Standard deviation of the measured range to a person at `distance` metres: a depth
/// camera's error grows with the square of the distance (about 1.4 cm at 1 m, 11 cm at 5 m).
pub fn range_sigma(distance: f64) -> f64 {
    0.01 + 0.004 * distance * distance
}

/// Points nearer the optical centre than this, along the axis, are not projected: they are
/// behind the camera or closer than any lens focuses.
const MIN_DEPTH: f64 = 0.05;

/// The camera's physics step rate as seen by the standing sway: `observe` gets a step, not a
/// time, and sways people as if steps were 1/50 s apart. The sway is ±1.5 cm, so a world
/// stepped at another rate only sways faster or slower.
const SWAY_STEPS_PER_SECOND: f64 = 50.0;

/// The pinhole model of a [`CameraSpec`], placed at the robot's pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pinhole {
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    pub width: f64,
    pub height: f64,
    /// The optical centre's height above the floor, metres.
    pub mount: f64,
    /// Sine and cosine of the upward pitch.
    pub tilt_sin: f64,
    pub tilt_cos: f64,
    pub pose: Pose,
}

impl Pinhole {
    pub fn new(spec: &CameraSpec, pose: &Pose) -> Pinhole {
        let width = f64::from(spec.width_px);
        let height = f64::from(spec.height_px);
        let f = 0.5 * width / (0.5 * spec.fov).tan();
        let (tilt_sin, tilt_cos) = spec.tilt.sin_cos();
        Pinhole {
            fx: f,
            fy: f,
            cx: 0.5 * width,
            cy: 0.5 * height,
            width,
            height,
            mount: spec.height,
            tilt_sin,
            tilt_cos,
            pose: *pose,
        }
    }

    /// A world point (x, y on the floor, z up) in camera coordinates (X right, Y down, Z forward).
    pub fn camera_frame(&self, p: &Point3<f64>) -> Vector3<f64> {
        let local = self.pose.to_local(Point2::new(p.x, p.y));
        // Level camera: X right, Y down, Z forward; then pitch up about X.
        let (y, z) = (self.mount - p.z, local.x);
        Vector3::new(-local.y, y * self.tilt_cos + z * self.tilt_sin, z * self.tilt_cos - y * self.tilt_sin)
    }

    /// The pixel a world point projects to with its depth, or `None` behind the camera.
    pub fn project(&self, p: &Point3<f64>) -> Option<(f64, f64, f64)> {
        let c = self.camera_frame(p);
        (c.z > MIN_DEPTH).then(|| (self.fx * c.x / c.z + self.cx, self.fy * c.y / c.z + self.cy, c.z))
    }

    /// The optical centre in the world: above the robot's position at the mount height.
    pub fn centre(&self) -> Point3<f64> {
        Point3::new(self.pose.position.x, self.pose.position.y, self.mount)
    }

    pub fn in_image(&self, u: f64, v: f64) -> bool {
        (0.0..self.width).contains(&u) && (0.0..self.height).contains(&v)
    }
}

/// What the camera sees of `people` from `robot`, at `step` of the run seeded with `seed`.
///
/// A person is looked at when present, in front of the camera within the field of view and
/// the range. Each keypoint is then detected only if `line_of_sight(optical centre, point)`
/// is true (walls and obstacles in space, x, y on the floor and z up; the world answers),
/// and the face only if the line to the middle of the face is; other people hide the
/// keypoints and faces behind them too. A person with no keypoint and no face left is not
/// reported.
///
/// `line_of_sight` is called at most once per keypoint and once per face (19 times a
/// person), and only for points that would otherwise be detected.
pub fn observe(
    spec: &CameraSpec,
    robot: &Pose,
    people: &[PersonState],
    line_of_sight: &dyn Fn(Point3<f64>, Point3<f64>) -> bool,
    seed: u64,
    step: u64,
) -> CameraFrame {
    let camera = Pinhole::new(spec, robot);
    let time = step as f64 / SWAY_STEPS_PER_SECOND;
    let present: Vec<&PersonState> = people.iter().filter(|p| p.present()).collect();
    let blockers = Blockers { centre: camera.centre(), people: &present, world: line_of_sight };
    let mut seen = Vec::new();
    for &person in &present {
        let local = robot.to_local(person.position);
        let distance = local.norm();
        let bearing = local.y.atan2(local.x);
        if local.x <= 0.0 || bearing.abs() > 0.5 * spec.fov || distance > spec.range {
            continue;
        }
        let mut rng = SimRng::new(seed, Stream::Camera, step.wrapping_mul(1_000_003).wrapping_add(person.id as u64));
        let points = body::keypoints_3d_at(person, time);
        let keypoints = keypoints(spec, &camera, person, &points, distance, &blockers, &mut rng);
        let face = face(spec, &camera, person, &points, distance, &blockers, &mut rng);
        if face.is_none() && keypoints.iter().all(|k| *k == UNDETECTED) {
            continue;
        }
        // a stream of its own, so that the depth noise never shifts the keypoints' or the
        // face's draws
        let mut depth = SimRng::new(seed, Stream::Depth, step.wrapping_mul(1_000_003).wrapping_add(person.id as u64));
        let measured_range = (distance + range_sigma(distance) * depth.gaussian()).max(0.0);
        let measured_bearing = wrap(bearing + BEARING_SIGMA * depth.gaussian());
        seen.push(PersonView {
            person: person.id,
            distance,
            bearing,
            measured_range,
            measured_bearing,
            face,
            keypoints,
        });
    }
    seen.sort_by(|a, b| a.distance.total_cmp(&b.distance).then(a.person.cmp(&b.person)));
    CameraFrame { people: seen }
}

/// Keypoint confidence at `distance` metres for a point in full view: about 0.91 at 1 m,
/// 0.82 at 3 m, 0.67 at 5 m, as a pose network loses detail on small figures.
pub fn keypoint_confidence(distance: f64) -> f64 {
    0.92 * (-(distance / 9.0).powi(2)).exp()
}

/// Face confidence at `distance` metres, face on: 0.95 at 1 m, 0.83 at 3 m, 0.62 at 5 m.
pub fn face_confidence_at(distance: f64) -> f64 {
    0.97 * (-0.0175 * distance * distance).exp()
}

/// The factor for a face turned `angle` radians from the camera: 1 face on, falling with the
/// cosine to 0.5 at `max_angle`, the detector's limit.
pub fn face_angle_factor(angle: f64, max_angle: f64) -> f64 {
    let floor = max_angle.cos();
    if floor >= 1.0 {
        return 1.0;
    }
    0.5 + 0.5 * ((angle.cos() - floor) / (1.0 - floor)).clamp(0.0, 1.0)
}

/// Standard deviation of each embedding component at `distance` metres with the face turned
/// `angle` from the camera. `embedding_noise` is the expected length of the whole noise
/// vector at 1 m face on; it grows with the square of the distance (the face's area in
/// pixels falls with it) and with 1/cos of the angle.
pub fn embedding_sigma(embedding_noise: f64, distance: f64, angle: f64) -> f64 {
    let d = distance.max(0.5);
    embedding_noise * d * d / angle.cos().max(0.2) / (FACE_DIM as f64).sqrt()
}

/// Standard deviation of keypoint pixel noise: `pixel_noise` at 1 m, growing linearly.
pub fn pixel_sigma(pixel_noise: f64, distance: f64) -> f64 {
    pixel_noise * (0.5 + 0.5 * distance)
}

/// The 18 keypoints in pixels. Three draws per keypoint, made whether or not it is seen, so
/// that one point's visibility never shifts another's noise.
fn keypoints(
    spec: &CameraSpec,
    camera: &Pinhole,
    person: &PersonState,
    points: &[Point3<f64>; KEYPOINTS],
    distance: f64,
    blockers: &Blockers,
    rng: &mut SimRng,
) -> [[f32; 3]; KEYPOINTS] {
    let to_camera = unit_or_zero(camera.pose.position - person.position);
    let body_left = Vector2::new(-person.body_heading.sin(), person.body_heading.cos());
    let base_sigma = pixel_sigma(spec.pixel_noise, distance);
    let base_conf = keypoint_confidence(distance);
    let mut out = [UNDETECTED; KEYPOINTS];
    for (i, (point, slot)) in points.iter().zip(out.iter_mut()).enumerate() {
        let (nu, nv, nc) = (rng.gaussian(), rng.gaussian(), rng.gaussian());
        let Some(view) = self_view(i, person, body_left, to_camera) else {
            continue;
        };
        let Some((u, v, _)) = camera.project(point) else {
            continue;
        };
        if !camera.in_image(u, v) || blockers.hide(camera, person.id, point) {
            continue;
        }
        // Points on the far side are partly behind the body: noisier and less sure.
        let sigma = base_sigma * (1.5 - 0.5 * view);
        let u = (u + sigma * nu).clamp(0.0, camera.width - 1.0);
        let v = (v + sigma * nv).clamp(0.0, camera.height - 1.0);
        // Never exactly 0, so that a zero confidence always means "not detected".
        let c = (base_conf * view + 0.02 * nc).clamp(0.01, 1.0);
        *slot = [u as f32, v as f32, c as f32];
    }
    out
}

/// How well the person's own body lets the camera see keypoint `index`: `None` when it is
/// hidden (the far eye and ear of a turned head, the face from behind), else a factor in
/// (0, 1] for its confidence.
fn self_view(index: usize, person: &PersonState, body_left: Vector2<f64>, to_camera: Vector2<f64>) -> Option<f64> {
    if body::is_head(index) {
        let face = person.face_heading;
        // Each head point is seen along its outward normal: the nose straight ahead, the
        // eyes 35° outwards, the ears to the side.
        let (normal_angle, limit) = match index {
            body::NOSE => (face, -0.2),
            body::R_EYE => (face - 35f64.to_radians(), 0.1),
            body::L_EYE => (face + 35f64.to_radians(), 0.1),
            body::R_EAR => (face - std::f64::consts::FRAC_PI_2, -0.3),
            body::L_EAR => (face + std::f64::consts::FRAC_PI_2, -0.3),
            _ => (face, -1.0),
        };
        let facing = Vector2::new(normal_angle.cos(), normal_angle.sin()).dot(&to_camera);
        return (facing > limit).then(|| 0.6 + 0.4 * facing.clamp(0.0, 1.0));
    }
    let side = match body::SIDES[index] {
        Side::Centre => return Some(1.0),
        Side::Left => body_left,
        Side::Right => -body_left,
    };
    // Seen from the other side, a limb is behind the torso: confidence falls to 0.4 in a
    // pure side view.
    let facing = side.dot(&to_camera);
    Some(if facing >= -0.3 { 1.0 } else { 1.0 - 0.6 * (-facing - 0.3) / 0.7 })
}

/// The face detection, if any. Draws: four for the box, one for the confidence, then 128
/// for the embedding (last, so whether a face is found never shifts the keypoints' noise).
fn face(
    spec: &CameraSpec,
    camera: &Pinhole,
    person: &PersonState,
    points: &[Point3<f64>; KEYPOINTS],
    distance: f64,
    blockers: &Blockers,
    rng: &mut SimRng,
) -> Option<FaceDetection> {
    let detector = if distance <= SHORT_RANGE {
        Detector::ShortRange
    } else if distance <= FULL_RANGE && distance <= spec.range {
        Detector::FullRange
    } else {
        return None;
    };
    let toward_camera = camera.pose.position - person.position;
    let angle = wrap(person.face_heading - toward_camera.y.atan2(toward_camera.x)).abs();
    if angle > spec.max_face_angle {
        return None;
    }
    let h = person.height;
    let mid = Point3::from((points[body::R_EAR].coords + points[body::L_EAR].coords) * 0.5);
    // The walk lowers the head with the pelvis; measure heights from where the ears are.
    let drop = body::proportion::EYE * h - mid.z;
    let at = |fraction: f64| Point3::new(mid.x, mid.y, fraction * h - drop);
    // A detector needs the middle of the face, eyes to chin; the box spans the whole head
    // and may leave the image (a tall person close to a low camera loses the forehead).
    let centre = at(0.5 * (body::proportion::EYE + body::proportion::CHIN));
    // One point decides, for people and for walls and obstacles alike: a pillar across the
    // nose hides the face although its edges show, a table edge under the chin does not.
    let (u, v, depth) = camera.project(&centre)?;
    if !camera.in_image(u, v) || blockers.hide(camera, person.id, &centre) {
        return None;
    }
    let (_, v_top, _) = camera.project(&at(body::proportion::TOP))?;
    let (_, v_chin, _) = camera.project(&at(body::proportion::CHIN))?;
    let half_width = 0.5 * camera.fx * body::head::BREADTH * (h / body::REFERENCE_STATURE) / depth;
    // Box edges wobble by a pixel or so, as a detector's do.
    let wobble = 0.5 * pixel_sigma(spec.pixel_noise, distance);
    let (left, right) = (u - half_width + wobble * rng.gaussian(), u + half_width + wobble * rng.gaussian());
    let (top, bottom) = (v_top + wobble * rng.gaussian(), v_chin + wobble * rng.gaussian());
    let x0 = left.clamp(0.0, camera.width);
    let x1 = right.clamp(0.0, camera.width);
    let y0 = top.clamp(0.0, camera.height);
    let y1 = bottom.clamp(0.0, camera.height);
    let full = (right - left) * (bottom - top);
    let inside = if full > 0.0 { ((x1 - x0) * (y1 - y0) / full).clamp(0.0, 1.0) } else { 0.0 };
    let confidence = face_confidence_at(distance)
        * face_angle_factor(angle, spec.max_face_angle)
        // A face cut by the image edge is less certain.
        * (0.5 + 0.5 * inside);
    let confidence = (confidence + 0.01 * rng.gaussian()).clamp(0.01, 1.0);

    let sigma = embedding_sigma(spec.embedding_noise, distance, angle);
    let mut noisy = [0f64; FACE_DIM];
    for (n, &x) in noisy.iter_mut().zip(person.identity.iter()) {
        *n = f64::from(x) + sigma * rng.gaussian();
    }
    let norm = noisy.iter().map(|x| x * x).sum::<f64>().sqrt();
    let embedding =
        if norm > 0.0 { noisy.iter().map(|x| (x / norm) as f32).collect() } else { person.identity.to_vec() };
    Some(FaceDetection {
        bbox: [x0 as f32, y0 as f32, (x1 - x0).max(0.0) as f32, (y1 - y0).max(0.0) as f32],
        confidence: confidence as f32,
        detector,
        embedding,
    })
}

/// What can stand between the camera and a point: the people present and the world's walls
/// and obstacles.
struct Blockers<'a> {
    /// The optical centre, where every sight line starts.
    centre: Point3<f64>,
    people: &'a [&'a PersonState],
    world: &'a dyn Fn(Point3<f64>, Point3<f64>) -> bool,
}

impl Blockers<'_> {
    /// Whether `point` of person `own` is hidden. People first: their test is a few
    /// multiplications each, while the world's may walk every wall piece.
    fn hide(&self, camera: &Pinhole, own: usize, point: &Point3<f64>) -> bool {
        hidden_by_others(camera, own, point, self.people) || !(self.world)(self.centre, *point)
    }
}

/// Whether another person's body (not `own`), an upright cylinder of their radius and
/// height, stands between the camera and `point`.
fn hidden_by_others(camera: &Pinhole, own: usize, point: &Point3<f64>, occluders: &[&PersonState]) -> bool {
    let from = camera.pose.position;
    let along = Point2::new(point.x, point.y) - from;
    let a = along.norm_squared();
    if a <= f64::EPSILON {
        return false;
    }
    occluders.iter().filter(|other| other.id != own).any(|other| {
        let f = from - other.position;
        let c = f.norm_squared() - other.radius * other.radius;
        if c <= 0.0 {
            // The camera inside someone's circle: physics keeps bodies apart, so this is a
            // person brushing the lens; do not let them black out the frame.
            return false;
        }
        let b = 2.0 * f.dot(&along);
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return false;
        }
        let t = (-b - disc.sqrt()) / (2.0 * a);
        if !(0.0..1.0).contains(&t) {
            return false;
        }
        // Height of the sight line where it enters the other's cylinder.
        let z = camera.mount + t * (point.z - camera.mount);
        (0.0..=other.height).contains(&z)
    })
}

fn unit_or_zero(v: Vector2<f64>) -> Vector2<f64> {
    let n = v.norm();
    if n > 0.0 {
        v / n
    } else {
        Vector2::zeros()
    }
}
