//! A person's body in 3D: the 18 OpenPose COCO keypoints, sized by stature and build and
//! posed by a gait model.
//!
//! Proportions are fractions of stature (Drillis & Contini, REFERENCE.md E.2); the walk is
//! the simple sagittal generator of REFERENCE.md E.3 (hip a cosine, knee a stance bump and
//! a swing bell, the left leg half a cycle behind the right, arms in anti-phase). The camera
//! projects these points; a renderer draws them with [`LIMBS`].

use crate::state::{Activity, PersonState};
use nalgebra::{Point3, Vector3};
use std::f64::consts::TAU;

/// Number of keypoints in the OpenPose COCO-18 layout.
pub const KEYPOINTS: usize = 18;

pub const NOSE: usize = 0;
pub const NECK: usize = 1;
pub const R_SHOULDER: usize = 2;
pub const R_ELBOW: usize = 3;
pub const R_WRIST: usize = 4;
pub const L_SHOULDER: usize = 5;
pub const L_ELBOW: usize = 6;
pub const L_WRIST: usize = 7;
pub const R_HIP: usize = 8;
pub const R_KNEE: usize = 9;
pub const R_ANKLE: usize = 10;
pub const L_HIP: usize = 11;
pub const L_KNEE: usize = 12;
pub const L_ANKLE: usize = 13;
pub const R_EYE: usize = 14;
pub const L_EYE: usize = 15;
pub const R_EAR: usize = 16;
pub const L_EAR: usize = 17;

/// Keypoint names in OpenPose's COCO order (`POSE_COCO_BODY_PARTS`).
pub const COCO_NAMES: [&str; KEYPOINTS] = [
    "Nose",
    "Neck",
    "RShoulder",
    "RElbow",
    "RWrist",
    "LShoulder",
    "LElbow",
    "LWrist",
    "RHip",
    "RKnee",
    "RAnkle",
    "LHip",
    "LKnee",
    "LAnkle",
    "REye",
    "LEye",
    "REar",
    "LEar",
];

/// The 19 limbs of the COCO skeleton (`POSE_BODY_PART_PAIRS`). The last two join the
/// shoulders to the ears; a stick figure may leave them out.
pub const LIMBS: [(usize, usize); 19] = [
    (NECK, R_SHOULDER),
    (NECK, L_SHOULDER),
    (R_SHOULDER, R_ELBOW),
    (R_ELBOW, R_WRIST),
    (L_SHOULDER, L_ELBOW),
    (L_ELBOW, L_WRIST),
    (NECK, R_HIP),
    (R_HIP, R_KNEE),
    (R_KNEE, R_ANKLE),
    (NECK, L_HIP),
    (L_HIP, L_KNEE),
    (L_KNEE, L_ANKLE),
    (NECK, NOSE),
    (NOSE, R_EYE),
    (R_EYE, R_EAR),
    (NOSE, L_EYE),
    (L_EYE, L_EAR),
    (R_SHOULDER, R_EAR),
    (L_SHOULDER, L_EAR),
];

/// Which side of the body a keypoint is on, for self-occlusion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Centre,
    Left,
    Right,
}

/// The side of each keypoint, in COCO order.
pub const SIDES: [Side; KEYPOINTS] = [
    Side::Centre,
    Side::Centre,
    Side::Right,
    Side::Right,
    Side::Right,
    Side::Left,
    Side::Left,
    Side::Left,
    Side::Right,
    Side::Right,
    Side::Right,
    Side::Left,
    Side::Left,
    Side::Left,
    Side::Right,
    Side::Left,
    Side::Right,
    Side::Left,
];

/// Whether a keypoint belongs to the head (posed by `face_heading`, not `body_heading`).
pub fn is_head(index: usize) -> bool {
    matches!(index, NOSE | R_EYE | L_EYE | R_EAR | L_EAR)
}

/// Landmark heights and segment lengths as fractions of stature (REFERENCE.md E.2).
pub mod proportion {
    pub const TOP: f64 = 1.0;
    pub const EYE: f64 = 0.936;
    /// Not in the figure; an estimate between eye and chin.
    pub const NOSE: f64 = 0.91;
    pub const CHIN: f64 = 0.870;
    pub const SHOULDER: f64 = 0.818;
    pub const HIP: f64 = 0.530;
    pub const ANKLE: f64 = 0.039;
    pub const UPPER_ARM: f64 = 0.186;
    pub const FOREARM: f64 = 0.146;
    pub const THIGH: f64 = 0.245;
    pub const SHANK: f64 = 0.246;
    pub const SHOULDER_WIDTH: f64 = 0.259;
    pub const HIP_WIDTH: f64 = 0.191;
}

/// Head landmarks in metres for a person of [`REFERENCE_STATURE`]; scaled with stature.
/// Forward offsets are from the neck's vertical axis, along the face direction.
pub mod head {
    /// Ears ±0.075 m to the side (REFERENCE.md E.2), about on the neck's axis.
    pub const EAR_LATERAL: f64 = 0.075;
    pub const EAR_FORWARD: f64 = 0.01;
    /// Eyes ±0.032 m to the side, in front of the ears.
    pub const EYE_LATERAL: f64 = 0.032;
    pub const EYE_FORWARD: f64 = 0.085;
    /// The nose tip, furthest forward.
    pub const NOSE_FORWARD: f64 = 0.11;
    /// Head breadth, ear to ear: the width of a face box.
    pub const BREADTH: f64 = 0.15;
}

/// The body radius (the default person's, metres) at which shoulders and hips have the
/// proportions above; a person's widths scale with their radius over this.
pub const REFERENCE_RADIUS: f64 = 0.3;

/// The stature the absolute head measures were taken at (Huston's 50th-percentile male).
pub const REFERENCE_STATURE: f64 = 1.759;

/// Joint angles of one leg, radians, in the sagittal plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegAngles {
    /// Thigh from the vertical; + = flexed (thigh forward).
    pub hip: f64,
    /// Shank from the thigh's line; + = flexed (shank back).
    pub knee: f64,
}

/// The leg at `phase` of its own cycle (0 = heel contact, stance to 0.6, swing to 1).
///
/// Hip: 5° + 20°·cos(2πφ), 25° flexed at heel contact, 15° extended at mid-cycle. Knee: 5°
/// through stance, a loading-response bump to about 17° at φ ≈ 0.15, and a swing bell to
/// 65° at φ ≈ 0.73, rising slowly from toe-off (≈ 40° at 0.6) and falling fast so the knee
/// is straight again at the next contact.
pub fn leg_angles(phase: f64) -> LegAngles {
    let phase = phase.rem_euclid(1.0);
    let hip = 5f64 + 20.0 * (TAU * phase).cos();
    let loading = 12.0 * bell(cycle_offset(phase, 0.15), 0.06, 0.06);
    let swing = 60.0 * bell(cycle_offset(phase, 0.73), 0.12, 0.08);
    LegAngles { hip: hip.to_radians(), knee: (5.0 + loading + swing).to_radians() }
}

/// The shoulder's swing at `phase` of the same-side leg: ±17.5°, forward when that leg is
/// back (anti-phase), radians, + = arm forward.
pub fn arm_swing(phase: f64) -> f64 {
    (-17.5 * (TAU * phase).cos()).to_radians()
}

/// `phase − centre` wrapped into `[-0.5, 0.5)`: the signed distance round the cycle.
fn cycle_offset(phase: f64, centre: f64) -> f64 {
    (phase - centre + 0.5).rem_euclid(1.0) - 0.5
}

/// A gaussian bump of height 1 with different widths before and after its centre.
fn bell(offset: f64, before: f64, after: f64) -> f64 {
    let width = if offset < 0.0 { before } else { after };
    (-0.5 * (offset / width).powi(2)).exp()
}

/// How much of a full stride a walk at `speed` m/s shows: slow walkers swing less.
fn stride_scale(speed: f64) -> f64 {
    0.4 + 0.6 * (speed / 1.3).clamp(0.0, 1.0)
}

/// The still pose: no standing sway. See [`keypoints_3d_at`].
pub fn keypoints_3d(person: &PersonState) -> [Point3<f64>; KEYPOINTS] {
    pose(person, None)
}

/// The keypoints at `time` seconds: as [`keypoints_3d`], plus the slow postural sway of a
/// standing (or touching) person, an inverted pendulum about the ankles of ±1.5 cm sideways
/// and ±1 cm fore and aft at the top of the head. Walking people do not sway; their gait
/// phase animates them.
pub fn keypoints_3d_at(person: &PersonState, time: f64) -> [Point3<f64>; KEYPOINTS] {
    pose(person, Some(time))
}

/// World frame, x and y on the floor, z up; the body faces `body_heading`, the head
/// `face_heading`.
fn pose(person: &PersonState, sway_time: Option<f64>) -> [Point3<f64>; KEYPOINTS] {
    use proportion as p;
    let h = person.height;
    let scale = h / REFERENCE_STATURE;
    let forward = Vector3::new(person.body_heading.cos(), person.body_heading.sin(), 0.0);
    let left = Vector3::new(-forward.y, forward.x, 0.0);
    let face_forward = Vector3::new(person.face_heading.cos(), person.face_heading.sin(), 0.0);
    let face_left = Vector3::new(-face_forward.y, face_forward.x, 0.0);
    let up = Vector3::z();

    let (stride, swaying) = match person.activity {
        Activity::Walking => (stride_scale(person.velocity.norm()), false),
        Activity::Standing | Activity::Touching => (0.0, true),
        Activity::Absent => (0.0, false),
    };
    let scaled = |a: LegAngles| LegAngles { hip: a.hip * stride, knee: a.knee * stride };
    let right_leg = scaled(leg_angles(person.gait_phase));
    let left_leg = scaled(leg_angles(person.gait_phase + 0.5));

    // The stance foot stays on the floor: a bent leg is shorter, so the pelvis drops by
    // what the longer leg lacks of full length. This gives the walk its vertical bob.
    let thigh = p::THIGH * h;
    let shank = p::SHANK * h;
    let leg_drop = |a: LegAngles| thigh * a.hip.cos() + shank * (a.hip - a.knee).cos();
    let drop = (thigh + shank) - leg_drop(right_leg).max(leg_drop(left_leg));

    let sway = match (swaying, sway_time) {
        (true, Some(t)) => standing_sway(person.id, t),
        (true, None) | (false, _) => (0.0, 0.0),
    };
    let ankle_z = p::ANKLE * h;
    let base = Point3::new(person.position.x, person.position.y, 0.0);
    // Place a point given along the body axes; the sway leans it in proportion to its height
    // above the ankles.
    let at = |offset: Vector3<f64>, z: f64| -> Point3<f64> {
        let lean = ((z - ankle_z) / (h - ankle_z)).max(0.0);
        base + offset + forward * (sway.0 * lean) + left * (sway.1 * lean) + up * z
    };

    let shoulder_z = p::SHOULDER * h - drop;
    let hip_z = p::HIP * h - drop;
    // build: a broader body is broader at the shoulders and hips, not taller
    let build = person.radius / REFERENCE_RADIUS;
    let half_shoulders = 0.5 * p::SHOULDER_WIDTH * h * build;
    let half_hips = 0.5 * p::HIP_WIDTH * h * build;

    let mut k = [Point3::origin(); KEYPOINTS];
    k[NECK] = at(Vector3::zeros(), shoulder_z);

    // Head: rotated about the neck's vertical axis by the face heading.
    let head = |fwd: f64, lat: f64| face_forward * (fwd * scale) + face_left * (lat * scale);
    let eye_z = p::EYE * h - drop;
    k[NOSE] = at(head(head::NOSE_FORWARD, 0.0), p::NOSE * h - drop);
    k[R_EYE] = at(head(head::EYE_FORWARD, -head::EYE_LATERAL), eye_z);
    k[L_EYE] = at(head(head::EYE_FORWARD, head::EYE_LATERAL), eye_z);
    k[R_EAR] = at(head(head::EAR_FORWARD, -head::EAR_LATERAL), eye_z);
    k[L_EAR] = at(head(head::EAR_FORWARD, head::EAR_LATERAL), eye_z);

    // Arms hang from the shoulders and swing against the same-side leg; the elbow bends a
    // little more as the arm swings forward. The right arm reaches forward by `reach`.
    let reach = person.reach.clamp(0.0, 1.0);
    let arm = |side: f64, phase: f64, reach: f64| -> [Point3<f64>; 3] {
        let swing = stride * arm_swing(phase);
        let elbow_bend = (8f64.to_radians() + stride * 12f64.to_radians()) + 0.6 * swing.max(0.0);
        let shoulder_angle = swing + (std::f64::consts::FRAC_PI_2 - swing) * reach;
        let elbow_angle = elbow_bend * (1.0 - reach);
        let lateral = left * (side * half_shoulders);
        let upper = p::UPPER_ARM * h;
        let fore = p::FOREARM * h;
        let elbow_fwd = upper * shoulder_angle.sin();
        let elbow_z = shoulder_z - upper * shoulder_angle.cos();
        let wrist_angle = shoulder_angle + elbow_angle;
        let wrist_fwd = elbow_fwd + fore * wrist_angle.sin();
        let wrist_z = elbow_z - fore * wrist_angle.cos();
        [
            at(lateral, shoulder_z),
            at(lateral + forward * elbow_fwd, elbow_z),
            at(lateral + forward * wrist_fwd, wrist_z),
        ]
    };
    let [rs, re, rw] = arm(-1.0, person.gait_phase, reach);
    let [ls, le, lw] = arm(1.0, person.gait_phase + 0.5, 0.0);
    (k[R_SHOULDER], k[R_ELBOW], k[R_WRIST]) = (rs, re, rw);
    (k[L_SHOULDER], k[L_ELBOW], k[L_WRIST]) = (ls, le, lw);

    let leg = |side: f64, a: LegAngles| -> [Point3<f64>; 3] {
        let lateral = left * (side * half_hips);
        let knee_fwd = thigh * a.hip.sin();
        let knee_z = hip_z - thigh * a.hip.cos();
        let shank_angle = a.hip - a.knee;
        let ankle_fwd = knee_fwd + shank * shank_angle.sin();
        let ankle_z = knee_z - shank * shank_angle.cos();
        [at(lateral, hip_z), at(lateral + forward * knee_fwd, knee_z), at(lateral + forward * ankle_fwd, ankle_z)]
    };
    let [rh, rk, ra] = leg(-1.0, right_leg);
    let [lh, lk, la] = leg(1.0, left_leg);
    (k[R_HIP], k[R_KNEE], k[R_ANKLE]) = (rh, rk, ra);
    (k[L_HIP], k[L_KNEE], k[L_ANKLE]) = (lh, lk, la);
    k
}

/// Postural sway, metres at the top of the head: (forward, left). Two slow sines at unrelated
/// frequencies, offset per person by the golden angle so that a crowd does not sway in step.
fn standing_sway(id: usize, time: f64) -> (f64, f64) {
    let offset = id as f64 * 2.399_963;
    let forward = 0.010 * (TAU * 0.31 * time + 1.7 * offset).sin();
    let left = 0.015 * (TAU * 0.23 * time + offset).sin();
    (forward, left)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Point2, Vector2};
    use crate::human::face::face_identity;

    fn person(activity: Activity, phase: f64) -> PersonState {
        PersonState {
            id: 0,
            name: "ada".into(),
            activity,
            position: Point2::new(2.0, 1.0),
            velocity: if activity == Activity::Walking { Vector2::new(1.3, 0.0) } else { Vector2::zeros() },
            body_heading: 0.0,
            face_heading: 0.0,
            height: 1.75,
            radius: 0.3,
            gait_phase: phase,
            reach: 0.0,
            interaction: None,
            identity: face_identity(1),
        }
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn limbs_and_names_agree_with_coco() {
        assert_eq!(COCO_NAMES[NECK], "Neck");
        assert_eq!(COCO_NAMES[L_EAR], "LEar");
        assert!(LIMBS.iter().all(|&(a, b)| a < KEYPOINTS && b < KEYPOINTS && a != b));
        // Every keypoint is on some limb, so a stick figure draws them all.
        assert!((0..KEYPOINTS).all(|i| LIMBS.iter().any(|&(a, b)| a == i || b == i)));
        for (i, name) in COCO_NAMES.iter().enumerate() {
            let expected = match name.as_bytes()[0] {
                b'L' => Side::Left,
                b'R' => Side::Right,
                _ => Side::Centre,
            };
            assert_eq!(SIDES[i], expected, "{name}");
        }
    }

    #[test]
    fn standing_heights_follow_the_proportions() {
        let k = keypoints_3d(&person(Activity::Standing, 0.0));
        let h = 1.75;
        assert!(close(k[NECK].z, 0.818 * h, 1e-9));
        assert!(close(k[R_HIP].z, 0.530 * h, 1e-9));
        assert!(close(k[R_KNEE].z, 0.285 * h, 1e-9));
        assert!(close(k[L_ANKLE].z, 0.039 * h, 1e-9));
        assert!(close(k[R_EYE].z, 0.936 * h, 1e-9));
        assert!(close(k[NOSE].z, 0.91 * h, 1e-9));
        // The relaxed elbow bends a little, so the wrist sits near, not at, 0.485 H.
        assert!(close(k[R_WRIST].z, 0.485 * h, 0.01));
        assert!(close(k[L_ELBOW].z, 0.630 * h, 0.01));
        // Widths.
        assert!(close((k[L_SHOULDER] - k[R_SHOULDER]).norm(), 0.259 * h, 1e-9));
        assert!(close((k[L_HIP] - k[R_HIP]).norm(), 0.191 * h, 1e-9));
        // Facing +x: the left side is +y, the nose is in front.
        assert!(k[L_SHOULDER].y > k[R_SHOULDER].y);
        assert!(k[NOSE].x > k[NECK].x && k[NOSE].x > k[L_EAR].x);
        assert!(close(k[NECK].x, 2.0, 1e-9) && close(k[NECK].y, 1.0, 1e-9));
    }

    #[test]
    fn a_broader_body_has_wider_shoulders_and_hips_at_the_same_heights() {
        let width = |k: &[Point3<f64>; KEYPOINTS], a: usize, b: usize| (k[a] - k[b]).norm();
        let usual = person(Activity::Standing, 0.0);
        let broad = PersonState { radius: 0.36, ..usual.clone() };
        let (u, b) = (keypoints_3d(&usual), keypoints_3d(&broad));
        let shoulders = width(&u, R_SHOULDER, L_SHOULDER);
        assert!(close(shoulders, proportion::SHOULDER_WIDTH * 1.75, 1e-9), "the default radius: the proportions");
        assert!(close(width(&b, R_SHOULDER, L_SHOULDER), shoulders * 1.2, 1e-9));
        assert!(close(width(&b, R_HIP, L_HIP), width(&u, R_HIP, L_HIP) * 1.2, 1e-9));
        for k in 0..KEYPOINTS {
            assert!(close(u[k].z, b[k].z, 1e-12), "keypoint {k} moved up or down");
        }
    }

    #[test]
    fn the_head_turns_with_the_face_not_the_body() {
        let mut p = person(Activity::Standing, 0.0);
        p.face_heading = std::f64::consts::FRAC_PI_2;
        let k = keypoints_3d(&p);
        // Looking +y: the nose is +y of the neck, the left ear at -x; the shoulders still span y.
        assert!(k[NOSE].y - k[NECK].y > 0.1);
        assert!(close(k[NOSE].x, k[NECK].x, 1e-9));
        assert!(k[L_EAR].x < k[R_EAR].x);
        assert!(close(k[L_SHOULDER].x, k[R_SHOULDER].x, 1e-9));
    }

    #[test]
    fn gait_angles_match_the_reference() {
        let deg = |r: f64| r.to_degrees();
        assert!(close(deg(leg_angles(0.0).hip), 25.0, 1e-9));
        assert!(close(deg(leg_angles(0.5).hip), -15.0, 1e-9));
        // Knee: nearly straight at contact, ≈ 40° at toe-off, peak 60–70° in mid-swing.
        assert!(deg(leg_angles(0.0).knee) < 8.0);
        assert!(close(deg(leg_angles(0.6).knee), 40.0, 5.0));
        let (peak_phase, peak) = (0..1000)
            .map(|i| f64::from(i) / 1000.0)
            .map(|ph| (ph, deg(leg_angles(ph).knee)))
            .fold((0.0, f64::MIN), |best, x| if x.1 > best.1 { x } else { best });
        assert!((60.0..=70.0).contains(&peak), "peak {peak}");
        assert!(close(peak_phase, 0.73, 0.02), "at {peak_phase}");
        // Loading response: 15–20° early in stance.
        assert!((15.0..=20.0).contains(&deg(leg_angles(0.15).knee)));
        // Arms in anti-phase with the same-side leg.
        assert!(arm_swing(0.0) < 0.0 && arm_swing(0.5) > 0.0);
    }

    #[test]
    fn walking_swaps_the_ankles_and_keeps_a_foot_down() {
        let forward_of = |phase: f64| {
            let k = keypoints_3d(&person(Activity::Walking, phase));
            (k[R_ANKLE].x - 2.0, k[L_ANKLE].x - 2.0, k[R_ANKLE].z.min(k[L_ANKLE].z))
        };
        let (r0, l0, low0) = forward_of(0.0);
        let (r5, l5, low5) = forward_of(0.5);
        assert!(r0 > 0.1 && l0 < -0.05, "right forward at contact: {r0} {l0}");
        assert!(l5 > 0.1 && r5 < -0.05, "left forward half a cycle on: {r5} {l5}");
        for phase in (0..20).map(|i| f64::from(i) / 20.0) {
            let low = forward_of(phase).2;
            assert!(close(low, 0.039 * 1.75, 1e-9), "lowest ankle at {phase}: {low}");
        }
        assert!(close(low0, low5, 1e-9));
        // The pelvis bobs: lower at contact (legs apart) than in mid-stance.
        let hip = |phase| keypoints_3d(&person(Activity::Walking, phase))[R_HIP].z;
        assert!(hip(0.0) < hip(0.3));
        // Arms swing against the legs: the right wrist is behind when the right foot is forward.
        let k = keypoints_3d(&person(Activity::Walking, 0.0));
        assert!(k[R_WRIST].x < k[R_SHOULDER].x && k[L_WRIST].x > k[L_SHOULDER].x);
    }

    #[test]
    fn reach_stretches_the_right_arm_forward() {
        let mut p = person(Activity::Touching, 0.0);
        p.reach = 1.0;
        let k = keypoints_3d(&p);
        let arm = (0.186 + 0.146) * 1.75;
        assert!(close(k[R_WRIST].x - k[R_SHOULDER].x, arm, 1e-9));
        assert!(close(k[R_WRIST].z, k[R_SHOULDER].z, 1e-9));
        // The left arm still hangs.
        assert!(k[L_WRIST].z < k[L_SHOULDER].z - 0.5);
    }

    #[test]
    fn standing_sway_is_small_and_moves() {
        let p = person(Activity::Standing, 0.0);
        let still = keypoints_3d(&p);
        let mut moved = false;
        for t in (0..100).map(|i| f64::from(i) * 0.1) {
            let k = keypoints_3d_at(&p, t);
            let shift = (k[NOSE] - still[NOSE]).norm();
            assert!(shift <= 0.02, "sway {shift} at {t}");
            // Feet stay put.
            assert!((k[L_ANKLE] - still[L_ANKLE]).norm() < 1e-9);
            moved |= shift > 0.005;
        }
        assert!(moved);
        // A walking person does not sway.
        let w = person(Activity::Walking, 0.3);
        assert_eq!(keypoints_3d(&w), keypoints_3d_at(&w, 3.7));
    }
}
