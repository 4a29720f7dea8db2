//! The camera tells the truth: who it sees, where their faces and joints land in the image,
//! and how sure it is, checked against geometry worked out here independently of the sensor.

use arbor_sim::geometry::{Point2, Pose, Vector2};
use arbor_sim::human::body::{self, KEYPOINTS};
use arbor_sim::human::face::{cosine, face_identity};
use arbor_sim::map::StaticMap;
use arbor_sim::scenario::{CameraSpec, Obstacle, RobotSpec, Scenario, Shape, Wall};
use arbor_sim::sensors::camera::{observe, CameraFrame, Detector, PersonView};
use arbor_sim::state::{Activity, PersonState};
use nalgebra::Point3;
use std::f64::consts::{FRAC_PI_2, PI};

const SEED: u64 = 7;

/// A standing person of 1.65 m (so that at 1 m the face is still inside the image of a
/// camera mounted at 1.2 m), looking along `heading`.
fn person(id: usize, x: f64, y: f64, heading: f64) -> PersonState {
    PersonState {
        id,
        name: format!("p{id}"),
        activity: Activity::Standing,
        position: Point2::new(x, y),
        velocity: Vector2::zeros(),
        body_heading: heading,
        face_heading: heading,
        height: 1.65,
        radius: 0.3,
        gait_phase: 0.0,
        reach: 0.0,
        interaction: None,
        identity: face_identity(1000 + id as u64),
    }
}

/// A person `d` metres straight ahead of a robot at the origin facing +x, looking back at it.
fn facing_robot(id: usize, d: f64) -> PersonState {
    person(id, d, 0.0, PI)
}

fn origin() -> Pose {
    Pose::new(0.0, 0.0, 0.0)
}

fn clear(_: Point3<f64>, _: Point3<f64>) -> bool {
    true
}

fn look(spec: &CameraSpec, robot: &Pose, people: &[PersonState], step: u64) -> CameraFrame {
    observe(spec, robot, people, &clear, SEED, step)
}

fn only(frame: &CameraFrame) -> &PersonView {
    assert_eq!(frame.people.len(), 1, "expected one person in view: {frame:?}");
    &frame.people[0]
}

fn noiseless() -> CameraSpec {
    CameraSpec { pixel_noise: 0.0, embedding_noise: 0.0, ..CameraSpec::default() }
}

/// The intrinsics of the default camera, worked out from the field of view.
fn fx() -> f64 {
    320.0 / (30f64.to_radians()).tan()
}

const CX: f64 = 320.0;
const CY: f64 = 240.0;
const MOUNT: f64 = 1.2;

/// Where the pinhole puts a point `lateral` metres to the left of the axis, `z` metres up,
/// `depth` metres ahead.
fn pixel(lateral: f64, z: f64, depth: f64) -> (f64, f64) {
    (CX - fx() * lateral / depth, CY + fx() * (MOUNT - z) / depth)
}

fn detected(k: &[f32; 3]) -> bool {
    *k != [0.0, 0.0, 0.0]
}

#[test]
fn a_person_behind_the_robot_is_not_seen() {
    let spec = CameraSpec::default();
    assert!(look(&spec, &origin(), &[facing_robot(0, 2.0)], 0).people.len() == 1);
    assert!(look(&spec, &origin(), &[person(0, -2.0, 0.0, 0.0)], 0).people.is_empty());
    // The same from a robot elsewhere, turned: behind is relative to its heading.
    let robot = Pose::new(4.0, 3.0, FRAC_PI_2);
    assert_eq!(look(&spec, &robot, &[person(0, 4.0, 5.0, -FRAC_PI_2)], 0).people.len(), 1);
    assert!(look(&spec, &robot, &[person(0, 4.0, 1.0, FRAC_PI_2)], 0).people.is_empty());
    // Beside is not in front either.
    assert!(look(&spec, &robot, &[person(0, 2.0, 3.0, 0.0)], 0).people.is_empty());
}

#[test]
fn only_people_inside_the_field_of_view_are_seen() {
    let spec = CameraSpec::default(); // 60°: ±30° about the axis
    let at = |deg: f64| {
        let b = deg.to_radians();
        person(0, 3.0 * b.cos(), 3.0 * b.sin(), b + PI)
    };
    for deg in [-25.0, 0.0, 25.0] {
        let frame = look(&spec, &origin(), &[at(deg)], 0);
        let view = only(&frame);
        assert!((view.bearing - f64::to_radians(deg)).abs() < 1e-9);
        assert!((view.distance - 3.0).abs() < 1e-9);
    }
    for deg in [-40.0, 35.0, 90.0] {
        assert!(look(&spec, &origin(), &[at(deg)], 0).people.is_empty(), "seen at {deg}°");
    }
    // The rule is the centre's bearing: at 33° the inner shoulder would still be inside the
    // image, but the person is out of view.
    assert!(look(&spec, &origin(), &[at(33.0)], 0).people.is_empty());
    // A wider lens sees further round.
    let wide = CameraSpec { fov: 90f64.to_radians(), ..CameraSpec::default() };
    assert_eq!(look(&wide, &origin(), &[at(40.0)], 0).people.len(), 1);
}

#[test]
fn people_beyond_range_are_not_seen() {
    let spec = CameraSpec::default(); // 5 m
    assert_eq!(look(&spec, &origin(), &[facing_robot(0, 4.5)], 0).people.len(), 1);
    assert!(look(&spec, &origin(), &[facing_robot(0, 5.5)], 0).people.is_empty());
    let long = CameraSpec { range: 8.0, ..CameraSpec::default() };
    assert_eq!(look(&long, &origin(), &[facing_robot(0, 5.5)], 0).people.len(), 1);
}

#[test]
fn walls_hide_people() {
    let spec = CameraSpec::default();
    let robot = Pose::new(1.0, 1.0, 0.0);
    let people = [person(0, 3.0, 1.0, PI), person(1, 4.0, 1.5, PI)];
    // A wall at x = 3.5 hides the second person only; the callback gets the optical centre
    // (1.2 m above the robot) → a point on the person.
    let wall = |from: Point3<f64>, to: Point3<f64>| {
        assert_eq!(from, Point3::new(1.0, 1.0, MOUNT));
        to.x < 3.5
    };
    let frame = observe(&spec, &robot, &people, &wall, SEED, 0);
    assert_eq!(frame.people.iter().map(|v| v.person).collect::<Vec<_>>(), vec![0]);
    let blind = |_: Point3<f64>, _: Point3<f64>| false;
    assert!(observe(&spec, &robot, &people, &blind, SEED, 0).people.is_empty());
}

/// A 10 × 6 m room (its edge is a wall) holding `obstacles` and `walls`, as the world builds
/// it, so that sight lines are tested by the map the world uses.
fn room(obstacles: Vec<Obstacle>, walls: Vec<Wall>) -> StaticMap {
    StaticMap::new(&Scenario {
        name: "room".into(),
        size: Vector2::new(10.0, 6.0),
        seed: SEED,
        clock_start: 9.0 * 3600.0,
        physics_hz: 50.0,
        face_db: None,
        walls,
        obstacles,
        places: vec![],
        robot: RobotSpec { start: in_the_room(), ..RobotSpec::default() },
        people: vec![],
        other_robots: vec![],
        people_ignore_robot: false,
        reshaping: Default::default(),
        commands: vec![],
    })
}

/// The robot in `room`: at (1, 3) facing +x along the room.
fn in_the_room() -> Pose {
    Pose::new(1.0, 3.0, 0.0)
}

/// A person 3 m ahead of the robot in `room`, looking back at it.
fn across_the_room() -> PersonState {
    person(0, 4.0, 3.0, PI)
}

/// A box obstacle `height` tall centred 2 m ahead of the robot (1 m in front of the person
/// across the room): 0.6 m deep, 1.2 m wide.
fn box_between(height: f64) -> Obstacle {
    Obstacle {
        name: None,
        shape: Shape::Box { center: Point2::new(3.0, 3.0), half_extents: Vector2::new(0.3, 0.6), angle: 0.0 },
        height,
    }
}

/// What the robot in `room` sees, with sight lines tested by `map` as the world tests them.
fn look_in(map: &StaticMap, people: &[PersonState], step: u64) -> CameraFrame {
    observe(&CameraSpec::default(), &in_the_room(), people, &|a, b| map.sight_clear(a, b), SEED, step)
}

const LEGS: [usize; 4] = [body::R_KNEE, body::L_KNEE, body::R_ANKLE, body::L_ANKLE];

#[test]
fn a_table_hides_the_legs_but_not_the_head_and_shoulders() {
    let person = across_the_room();
    // In the empty room the whole person is in view.
    let frame = look_in(&room(vec![], vec![]), std::slice::from_ref(&person), 0);
    assert!(only(&frame).keypoints.iter().all(detected), "{frame:?}");

    // A 0.8 m table 1 m in front of them. From 1.2 m, the line to a point z high on them
    // passes the table's far edge (2.3 m out of 3) at 1.2 − 0.77·(1.2 − z): below 0.8 m
    // for anything under 0.68 m, so the knees (0.47 m) and ankles (0.06 m) are hidden and
    // the wrists (0.80 m), hips (0.87 m) and all above are not.
    let map = room(vec![box_between(0.8)], vec![]);
    for step in 0..10 {
        // Over several steps, so that the standing sway cannot decide the test.
        let frame = look_in(&map, std::slice::from_ref(&person), step);
        let view = only(&frame);
        for i in LEGS {
            assert!(!detected(&view.keypoints[i]), "{} seen through the table", body::COCO_NAMES[i]);
        }
        for i in (0..KEYPOINTS).filter(|i| !LEGS.contains(i)) {
            assert!(detected(&view.keypoints[i]), "{} hidden by the table at step {step}", body::COCO_NAMES[i]);
        }
        assert!(view.face.is_some(), "the face is well above the table");
        assert!((view.distance - 3.0).abs() < 1e-9);
    }
}

#[test]
fn a_cabinet_hides_the_whole_person() {
    // 2 m is above every sight line from 1.2 m to a 1.65 m person 1 m behind it.
    let map = room(vec![box_between(2.0)], vec![]);
    assert!(look_in(&map, &[across_the_room()], 0).people.is_empty());
    // Someone standing beside the cabinet is seen.
    let aside = person(1, 4.0, 4.5, PI);
    let frame = look_in(&map, &[across_the_room(), aside], 0);
    assert_eq!(frame.people.iter().map(|v| v.person).collect::<Vec<_>>(), vec![1]);
}

#[test]
fn a_thin_pillar_hides_only_the_points_behind_it() {
    // A 5 cm pillar halfway, on the line to the neck: its shadow at the person is 0.1 m
    // either side of the axis, which covers the nose, eyes and ears and the neck, but not
    // the shoulders (0.21 m out) or the hips (0.16 m).
    let pillar = Obstacle {
        name: Some("pillar".into()),
        shape: Shape::Circle { center: Point2::new(2.5, 3.0), radius: 0.05 },
        height: 2.5,
    };
    let map = room(vec![pillar], vec![]);
    let frame = look_in(&map, &[across_the_room()], 0);
    let view = only(&frame);
    let behind = [body::NOSE, body::NECK, body::R_EYE, body::L_EYE, body::R_EAR, body::L_EAR];
    for i in 0..KEYPOINTS {
        let hidden = behind.contains(&i);
        assert_eq!(detected(&view.keypoints[i]), !hidden, "{}: {:?}", body::COCO_NAMES[i], view.keypoints);
    }
    // The middle of the face is behind the pillar too, so no detector finds the face.
    assert!(view.face.is_none());
}

#[test]
fn a_wall_in_the_room_hides_the_person() {
    let wall = Wall { points: vec![Point2::new(2.5, 1.0), Point2::new(2.5, 5.0)], thickness: 0.1, closed: false };
    let map = room(vec![], vec![wall]);
    assert!(look_in(&map, &[across_the_room()], 0).people.is_empty());
}

#[test]
fn over_a_low_box_only_the_ankles_are_hidden() {
    // 0.4 m: the line to the knees (0.47 m) passes the far edge at 0.64 m, the line to the
    // ankles (0.06 m) at 0.33 m.
    let map = room(vec![box_between(0.4)], vec![]);
    let frame = look_in(&map, &[across_the_room()], 0);
    let k = only(&frame).keypoints;
    assert!(!detected(&k[body::L_ANKLE]) && !detected(&k[body::R_ANKLE]));
    assert!(detected(&k[body::L_KNEE]) && detected(&k[body::R_KNEE]));
}

#[test]
fn absent_people_are_not_seen() {
    let mut p = facing_robot(0, 2.0);
    p.activity = Activity::Absent;
    assert!(look(&CameraSpec::default(), &origin(), &[p], 0).people.is_empty());
}

#[test]
fn people_hide_people_behind_them() {
    let spec = CameraSpec::default();
    let front = facing_robot(0, 2.0);
    let behind = facing_robot(1, 4.0);
    let frame = look(&spec, &origin(), &[behind.clone(), front.clone()], 0);
    assert_eq!(frame.people.iter().map(|v| v.person).collect::<Vec<_>>(), vec![0]);
    // Step aside and both are seen, nearest first, whatever their order in the world.
    let aside = person(1, 4.0, 1.0, PI);
    let frame = look(&spec, &origin(), &[aside, front.clone()], 0);
    assert_eq!(frame.people.iter().map(|v| v.person).collect::<Vec<_>>(), vec![0, 1]);
    assert!(frame.people[0].distance < frame.people[1].distance);
    // Half behind: the far person's face is hidden while their outer shoulder is not.
    let half = person(1, 4.0, -0.5, PI);
    let frame = look(&spec, &origin(), &[half, front], 0);
    let far = &frame.people[1];
    assert_eq!(far.person, 1);
    assert!(far.face.is_none());
    assert!(detected(&far.keypoints[body::L_SHOULDER]), "outer shoulder: {:?}", far.keypoints);
    assert!(!detected(&far.keypoints[body::NECK]));
}

#[test]
fn a_face_turned_away_is_not_detected_but_the_body_is() {
    let spec = CameraSpec::default();
    let mut p = facing_robot(0, 2.0);
    assert!(only(&look(&spec, &origin(), &[p.clone()], 0)).face.is_some());
    p.face_heading = PI + FRAC_PI_2; // looking to the robot's right
    let frame = look(&spec, &origin(), &[p.clone()], 0);
    let view = only(&frame);
    assert!(view.face.is_none());
    // The head turned, not the body: the nose now points to the image's right, about
    // 0.1 m (scaled by stature) beside the neck at 2 m.
    let nose_offset = f64::from(view.keypoints[body::NOSE][0] - view.keypoints[body::NECK][0]);
    let expected = fx() * 0.11 * 1.65 / 1.759 / 2.0;
    assert!((nose_offset - expected).abs() < 8.0, "nose {nose_offset} px beside the neck, expected {expected}");
    for i in [body::NECK, body::R_SHOULDER, body::L_SHOULDER, body::R_HIP, body::L_HIP, body::NOSE] {
        assert!(detected(&view.keypoints[i]), "{} missing", body::COCO_NAMES[i]);
    }
    // The head is in profile: the near ear and eye are seen, the far ones are not. The
    // person looks towards -y, so the right side of their head is towards the camera.
    assert!(detected(&view.keypoints[body::R_EAR]) && detected(&view.keypoints[body::R_EYE]));
    assert!(!detected(&view.keypoints[body::L_EAR]) && !detected(&view.keypoints[body::L_EYE]));
    // The limit is the spec's: 50° is still a face, 70° is not.
    for (deg, seen) in [(50.0, true), (70.0, false)] {
        p.face_heading = PI + f64::to_radians(deg);
        assert_eq!(only(&look(&spec, &origin(), &[p.clone()], 0)).face.is_some(), seen, "{deg}°");
    }
    // From behind, neither the nose nor the eyes show; the ears do.
    let back = person(0, 2.0, 0.0, 0.0);
    let frame = look(&spec, &origin(), &[back], 0);
    let view = only(&frame);
    assert!(view.face.is_none());
    assert!(!detected(&view.keypoints[body::NOSE]));
    assert!(!detected(&view.keypoints[body::L_EYE]) && !detected(&view.keypoints[body::R_EYE]));
    assert!(detected(&view.keypoints[body::L_EAR]) && detected(&view.keypoints[body::R_EAR]));
}

/// Mean face confidence over a few steps, so that the small jitter cannot decide a test.
fn mean_face_confidence(spec: &CameraSpec, p: &PersonState) -> f64 {
    let steps = 20;
    let sum: f64 = (0..steps)
        .map(|step| {
            let frame = look(spec, &origin(), std::slice::from_ref(p), step);
            f64::from(only(&frame).face.as_ref().map_or(0.0, |f| f.confidence))
        })
        .sum();
    sum / steps as f64
}

#[test]
fn face_confidence_falls_with_distance_and_angle() {
    let spec = CameraSpec::default();
    let near = mean_face_confidence(&spec, &facing_robot(0, 1.0));
    let far = mean_face_confidence(&spec, &facing_robot(0, 4.0));
    assert!(near > far + 0.1, "1 m {near}, 4 m {far}");
    let mut turned = facing_robot(0, 2.0);
    let face_on = mean_face_confidence(&spec, &turned);
    turned.face_heading = PI + f64::to_radians(45.0);
    let at_45 = mean_face_confidence(&spec, &turned);
    assert!(face_on > at_45 + 0.1, "face on {face_on}, 45° {at_45}");
    // Every step, not only on average.
    for step in 0..20 {
        let c = |d| only(&look(&spec, &origin(), &[facing_robot(0, d)], step)).face.as_ref().map(|f| f.confidence);
        assert!(c(1.0) > c(4.0), "step {step}");
    }
}

#[test]
fn the_detector_depends_on_distance() {
    let spec = CameraSpec { range: 8.0, ..CameraSpec::default() };
    let detector = |d: f64| {
        let frame = look(&spec, &origin(), &[facing_robot(0, d)], 0);
        only(&frame).face.as_ref().map(|f| f.detector)
    };
    assert_eq!(detector(1.5), Some(Detector::ShortRange));
    assert_eq!(detector(1.99), Some(Detector::ShortRange));
    assert_eq!(detector(2.01), Some(Detector::FullRange));
    assert_eq!(detector(3.5), Some(Detector::FullRange));
    assert_eq!(detector(5.5), None);
    // At 5.5 m the body is still seen; only the face is too small to find.
    let frame = look(&spec, &origin(), &[facing_robot(0, 5.5)], 0);
    assert!(detected(&only(&frame).keypoints[body::NECK]));
    // And a camera whose range ends at 3 m finds no face at 3.5 m because it sees no one.
    let short = CameraSpec { range: 3.0, ..CameraSpec::default() };
    assert!(look(&short, &origin(), &[facing_robot(0, 3.5)], 0).people.is_empty());
}

fn embedding_at(spec: &CameraSpec, p: &PersonState, step: u64) -> Vec<f32> {
    let frame = look(spec, &origin(), std::slice::from_ref(p), step);
    let view = only(&frame);
    let face = view.face.as_ref();
    assert!(face.is_some(), "no face for {} at step {step}", p.name);
    face.map(|f| f.embedding.clone()).unwrap_or_default()
}

#[test]
fn embeddings_identify_their_person() {
    let spec = CameraSpec::default();
    let p = facing_robot(3, 1.0);
    let others: Vec<_> = (0..30).filter(|&i| i != 3).map(|i| face_identity(1000 + i)).collect();
    for step in 0..20 {
        let e = embedding_at(&spec, &p, step);
        assert_eq!(e.len(), 128);
        let norm = e.iter().map(|x| f64::from(*x).powi(2)).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-5);
        let own = cosine(&e, &p.identity[..]);
        assert!(own > 0.9, "cosine with own identity {own}");
        let best_other = others.iter().map(|o| cosine(&e, &o[..])).fold(f32::MIN, f32::max);
        assert!(own > best_other + 0.5, "own {own}, other {best_other}");
        // Noisy, though: not the identity itself.
        assert!(own < 1.0 - 1e-6);
    }
}

fn mean_cosine(spec: &CameraSpec, p: &PersonState) -> f64 {
    let steps = 40;
    (0..steps).map(|s| f64::from(cosine(&embedding_at(spec, p, s), &p.identity[..]))).sum::<f64>() / steps as f64
}

#[test]
fn embedding_noise_grows_with_distance_and_angle() {
    let spec = CameraSpec::default();
    let at_1 = mean_cosine(&spec, &facing_robot(0, 1.0));
    let at_4 = mean_cosine(&spec, &facing_robot(0, 4.0));
    assert!(at_4 < at_1 - 0.05, "1 m {at_1}, 4 m {at_4}");
    let mut turned = facing_robot(0, 2.0);
    let face_on = mean_cosine(&spec, &turned);
    turned.face_heading = PI + f64::to_radians(50.0);
    let at_50 = mean_cosine(&spec, &turned);
    assert!(at_50 < face_on, "face on {face_on}, 50° {at_50}");
    // Even at 4 m the face is nearer its own identity than a stranger's.
    assert!(at_4 > 0.5);
    // With no noise configured the embedding is the identity.
    let e = embedding_at(&noiseless(), &facing_robot(0, 4.0), 0);
    assert!(cosine(&e, &facing_robot(0, 4.0).identity[..]) > 0.999_999);
}

#[test]
fn keypoints_project_where_the_geometry_says() {
    let spec = noiseless();
    let h = 1.65;
    let frame = look(&spec, &origin(), &[facing_robot(0, 3.0)], 0);
    let k = only(&frame).keypoints;
    let (u, v) = (|i: usize| f64::from(k[i][0]), |i: usize| f64::from(k[i][1]));

    // The neck: on the axis, at 0.818 H. Standing sway moves it by at most 1.2 cm sideways
    // (2.3 px at 3 m) and by under a pixel in v.
    let (neck_u, neck_v) = pixel(0.0, 0.818 * h, 3.0);
    assert!((neck_u - CX).abs() < 1e-9);
    assert!((u(body::NECK) - neck_u).abs() < 3.0, "neck u {} vs {neck_u}", u(body::NECK));
    assert!((v(body::NECK) - neck_v).abs() < 0.5, "neck v {} vs {neck_v}", v(body::NECK));
    // The nose is above the neck and nearer the camera.
    let nose_depth = 3.0 - 0.11 * h / 1.759;
    let (_, nose_v) = pixel(0.0, 0.91 * h, nose_depth);
    assert!(v(body::NOSE) < v(body::NECK));
    assert!((v(body::NOSE) - nose_v).abs() < 0.5, "nose v {} vs {nose_v}", v(body::NOSE));
    // Facing the camera, the person's left shoulder is on the image's right.
    let half_shoulders = 0.259 * h / 2.0;
    let (ls_u, ls_v) = pixel(-half_shoulders, 0.818 * h, 3.0);
    assert!(u(body::L_SHOULDER) > CX && u(body::R_SHOULDER) < CX);
    assert!((u(body::L_SHOULDER) - ls_u).abs() < 3.0, "left shoulder u {} vs {ls_u}", u(body::L_SHOULDER));
    assert!((v(body::L_SHOULDER) - ls_v).abs() < 0.5);
    // The ankles at 0.039 H, near the bottom of the image; hips at 0.530 H.
    let (_, ankle_v) = pixel(0.0, 0.039 * h, 3.0);
    assert!(ankle_v > 0.85 * 480.0 && ankle_v < 480.0);
    for i in [body::L_ANKLE, body::R_ANKLE] {
        assert!((v(i) - ankle_v).abs() < 0.5, "{} v {} vs {ankle_v}", body::COCO_NAMES[i], v(i));
    }
    let (_, hip_v) = pixel(0.0, 0.530 * h, 3.0);
    assert!((v(body::R_HIP) - hip_v).abs() < 0.5);
    // Everything of a person standing 3 m away is in the frame, with a confidence.
    assert!(k.iter().all(|p| p[2] > 0.0 && p[2] <= 1.0), "{k:?}");

    // The face box is the head, top (H) to chin (0.87 H), centred on the axis.
    let face = only(&frame).face.clone();
    assert!(face.is_some());
    let bbox = face.map(|f| f.bbox).unwrap_or_default();
    let (_, top) = pixel(0.0, h, 3.0);
    let (_, chin) = pixel(0.0, 0.87 * h, 3.0);
    assert!((f64::from(bbox[1]) - top).abs() < 1.0 && (f64::from(bbox[1] + bbox[3]) - chin).abs() < 1.0);
    assert!((f64::from(bbox[0] + bbox[2] / 2.0) - CX).abs() < 3.0);
    let nose = (u(body::NOSE), v(body::NOSE));
    assert!(nose.0 > f64::from(bbox[0]) && nose.0 < f64::from(bbox[0] + bbox[2]));
    assert!(nose.1 > f64::from(bbox[1]) && nose.1 < f64::from(bbox[1] + bbox[3]));
}

#[test]
fn an_offset_person_appears_offset_by_fx_over_z() {
    let spec = noiseless();
    let straight = look(&spec, &origin(), &[facing_robot(0, 3.0)], 0);
    let aside = look(&spec, &origin(), &[person(0, 3.0, 1.0, PI)], 0);
    let du = f64::from(only(&straight).keypoints[body::NECK][0] - only(&aside).keypoints[body::NECK][0]);
    // 1 m to the left at Z = 3 m: fx/3 pixels to the left (the sway is the same in both).
    assert!((du - fx() / 3.0).abs() < 0.5, "shift {du}, expected {}", fx() / 3.0);
    // Nearer means bigger: the shoulders are twice as far apart in pixels at half the depth.
    let width = |d: f64| {
        let frame = look(&spec, &origin(), &[facing_robot(0, d)], 0);
        let k = only(&frame).keypoints;
        f64::from(k[body::L_SHOULDER][0] - k[body::R_SHOULDER][0])
    };
    let expected = fx() * 0.259 * 1.65 / 2.0;
    assert!((width(2.0) - expected).abs() < 1.0, "{} vs {expected}", width(2.0));
    assert!((width(4.0) * 2.0 - width(2.0)).abs() < 2.0);
}

#[test]
fn the_camera_looks_along_the_robots_heading() {
    // A robot at (2, -1) facing +y sees a person at (2, 2) exactly as a robot at the origin
    // facing +x sees one at (3, 0).
    let spec = noiseless();
    let turned = Pose::new(2.0, -1.0, FRAC_PI_2);
    let a = look(&spec, &turned, &[person(0, 2.0, 2.0, -FRAC_PI_2)], 0);
    let b = look(&spec, &origin(), &[facing_robot(0, 3.0)], 0);
    let (a, b) = (only(&a), only(&b));
    assert!((a.distance - 3.0).abs() < 1e-9 && a.bearing.abs() < 1e-9);
    for i in 0..KEYPOINTS {
        for c in 0..2 {
            assert!((a.keypoints[i][c] - b.keypoints[i][c]).abs() < 1e-3, "{} {c}", body::COCO_NAMES[i]);
        }
    }
    // A person to the robot's left has a positive bearing and appears left of centre.
    let left = look(&spec, &turned, &[person(0, 1.0, 2.0, -FRAC_PI_2)], 0);
    let left = only(&left);
    assert!(left.bearing > 0.0 && f64::from(left.keypoints[body::NECK][0]) < CX);
}

#[test]
fn a_higher_camera_sees_people_lower_in_the_image() {
    let low = noiseless();
    let high = CameraSpec { height: 1.5, ..noiseless() };
    let v = |spec: &CameraSpec| {
        f64::from(only(&look(spec, &origin(), &[facing_robot(0, 3.0)], 0)).keypoints[body::NECK][1])
    };
    assert!((v(&high) - v(&low) - fx() * 0.3 / 3.0).abs() < 0.5);
}

#[test]
fn points_outside_the_image_are_zero() {
    let spec = CameraSpec::default();
    // At 1 m the image spans heights 1.2 ± 0.43 m: the ankles and knees are below it.
    let frame = look(&spec, &origin(), &[facing_robot(0, 1.0)], 0);
    let k = only(&frame).keypoints;
    for i in [body::L_ANKLE, body::R_ANKLE, body::L_KNEE, body::R_KNEE] {
        assert_eq!(k[i], [0.0, 0.0, 0.0], "{}", body::COCO_NAMES[i]);
    }
    assert!(detected(&k[body::NECK]));
    // Near the edge of the field of view, the outer shoulder leaves the image first.
    let b = 29f64.to_radians();
    let edge = person(0, 2.0 * b.cos(), 2.0 * b.sin(), b + PI);
    let frame = look(&spec, &origin(), &[edge], 0);
    let k = only(&frame).keypoints;
    // Facing the camera from its left, the person's right shoulder is the outer one.
    assert_eq!(k[body::R_SHOULDER], [0.0, 0.0, 0.0]);
    assert!(detected(&k[body::L_SHOULDER]));
    for p in k.iter().filter(|p| detected(p)) {
        assert!((0.0..640.0).contains(&p[0]) && (0.0..480.0).contains(&p[1]));
    }
}

fn spread_of_neck_u(spec: &CameraSpec, d: f64) -> f64 {
    let us: Vec<f64> = (0..60)
        .map(|s| f64::from(only(&look(spec, &origin(), &[facing_robot(0, d)], s)).keypoints[body::NECK][0]))
        .collect();
    let mean = us.iter().sum::<f64>() / us.len() as f64;
    (us.iter().map(|u| (u - mean).powi(2)).sum::<f64>() / us.len() as f64).sqrt()
}

#[test]
fn pixel_noise_and_confidence_follow_distance() {
    let spec = CameraSpec { pixel_noise: 3.0, ..CameraSpec::default() };
    let near = spread_of_neck_u(&spec, 1.5);
    let far = spread_of_neck_u(&spec, 4.5);
    assert!(far > near * 1.5, "spread at 1.5 m {near}, at 4.5 m {far}");
    let conf = |d: f64| {
        (0..20)
            .map(|s| f64::from(only(&look(&spec, &origin(), &[facing_robot(0, d)], s)).keypoints[body::NECK][2]))
            .sum::<f64>()
            / 20.0
    };
    assert!(conf(1.5) > conf(4.5) + 0.05);
}

#[test]
fn frames_replay_exactly_and_steps_differ() {
    let spec = CameraSpec::default();
    let people = [facing_robot(0, 1.5), person(1, 3.0, 1.0, PI), person(2, 4.0, -1.0, 2.5)];
    let a = look(&spec, &origin(), &people, 12);
    let b = look(&spec, &origin(), &people, 12);
    assert_eq!(a, b);
    assert_eq!(a.people.len(), 3);
    let c = look(&spec, &origin(), &people, 13);
    assert_ne!(a, c);
    for (x, y) in a.people.iter().zip(c.people.iter()) {
        assert_eq!(x.person, y.person);
        assert_ne!(x.keypoints, y.keypoints, "person {} has the same noise on two steps", x.person);
    }
    let other_seed = observe(&spec, &origin(), &people, &clear, SEED + 1, 12);
    assert_ne!(a, other_seed);
    // One person's noise does not depend on who else is in the world.
    let alone = look(&spec, &origin(), &people[1..2], 12);
    assert_eq!(alone.people[0], a.people[1]);
}

fn walker(phase: f64) -> PersonState {
    // Crossing 3 m ahead from the robot's right to its left (towards +y), seen from the side.
    PersonState {
        activity: Activity::Walking,
        velocity: Vector2::new(0.0, 1.3),
        gait_phase: phase,
        ..person(0, 3.0, 0.0, FRAC_PI_2)
    }
}

#[test]
fn a_walking_person_moves_their_legs() {
    let spec = noiseless();
    let at = |phase: f64| only(&look(&spec, &origin(), &[walker(phase)], 0)).keypoints;
    let u = |k: &[[f32; 3]; KEYPOINTS], i: usize| f64::from(k[i][0]);
    let (k0, k5) = (at(0.0), at(0.5));
    // Walking towards +y is walking towards the image's left (smaller u). At heel contact
    // (phase 0) the right foot is ahead; half a cycle later the left one is.
    assert!(u(&k0, body::R_ANKLE) < u(&k0, body::L_ANKLE) - 20.0, "{k0:?}");
    assert!(u(&k5, body::L_ANKLE) < u(&k5, body::R_ANKLE) - 20.0, "{k5:?}");
    // The step is about 0.6 m: half the distance between the feet either side of the hip.
    let stride_px = u(&k0, body::L_ANKLE) - u(&k0, body::R_ANKLE);
    assert!((stride_px / fx() * 3.0 - 0.64).abs() < 0.1, "step {} m", stride_px / fx() * 3.0);
    // The picture changes all through the cycle.
    let phases: Vec<_> = (0..8).map(|i| at(f64::from(i) / 8.0)).collect();
    for pair in phases.windows(2) {
        assert_ne!(pair[0][body::R_KNEE], pair[1][body::R_KNEE]);
        assert_ne!(pair[0][body::L_WRIST], pair[1][body::L_WRIST]);
    }
    // Seen from their left, the far (right) side is less certain, and the far ear is hidden.
    assert!(k0[body::R_SHOULDER][2] < k0[body::L_SHOULDER][2]);
    assert!(detected(&k0[body::L_EAR]) && !detected(&k0[body::R_EAR]));
    // A profile is no face for the detector.
    assert!(only(&look(&spec, &origin(), &[walker(0.0)], 0)).face.is_none());
}

#[test]
fn reaching_out_moves_the_wrist_towards_the_camera() {
    let spec = noiseless();
    let mut p = facing_robot(0, 2.0);
    p.activity = Activity::Touching;
    let hanging = only(&look(&spec, &origin(), &[p.clone()], 0)).keypoints[body::R_WRIST];
    p.reach = 1.0;
    let reaching = only(&look(&spec, &origin(), &[p], 0)).keypoints[body::R_WRIST];
    // Stretched out at shoulder height towards the camera at 1.2 m: the wrist rises in the
    // image to about the shoulder's row and spreads outwards as it comes closer.
    assert!(reaching[1] < hanging[1] - 50.0, "{reaching:?} vs {hanging:?}");
    let depth = 2.0 - (0.186 + 0.146) * 1.65;
    let (_, v) = pixel(0.0, 0.818 * 1.65, depth);
    assert!((f64::from(reaching[1]) - v).abs() < 1.0, "{} vs {v}", reaching[1]);
}

#[test]
fn a_tilted_camera_looks_up_by_its_tilt() {
    // A point straight ahead, raised by tan(10°) per metre above the camera, is on the axis
    // of a camera pitched up 10°: it lands on the image centre row.
    let tilt = 10f64.to_radians();
    let spec = CameraSpec { tilt, ..CameraSpec::default() };
    let robot = Pose::new(0.0, 0.0, 0.0);
    let camera = arbor_sim::sensors::camera::Pinhole::new(&spec, &robot);
    let ahead = Point3::new(3.0, 0.0, spec.height + 3.0 * tilt.tan());
    let (u, v, _) = camera.project(&ahead).expect("in front");
    assert!((u - 320.0).abs() < 1e-9 && (v - 240.0).abs() < 1e-9, "({u}, {v})");
    // A point at the camera's height now sits below the centre, by fy·tan(10°).
    let level = Point3::new(3.0, 0.0, spec.height);
    let (_, v, _) = camera.project(&level).expect("in front");
    let fy = 320.0 / 30f64.to_radians().tan();
    assert!((v - (240.0 + fy * tilt.tan())).abs() < 1e-9, "{v}");
}
