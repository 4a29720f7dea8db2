//! Which way a body faces, from one detection's keypoints.
//!
//! The camera sees the shoulders (and hips) side by side: back-projected to the person's
//! depth, their separation across the line of sight is the body's width times the cosine of
//! the angle α between the facing and the line of sight (robot → person). Which shoulder is
//! on the image's left says front or back: seen from behind, the left shoulder is on the
//! camera's left too, so the signed separation gives cos α with its sign. What the
//! shoulders cannot tell is whether the person is turned to the camera's left or right (the
//! sign of sin α); the head can: the nose sits ahead of the head's centre, so it shifts
//! towards the side the person faces, and when the face is hidden only the ear on the side
//! turned towards the camera stays in view (the left ear when sin α > 0).
//!
//! The expected width is scaled by the figure's size (its neck-to-hip length in metres), so
//! a child turned a little is not mistaken for an adult turned a lot.
//!
//! Keypoints are COCO-18, as [`crate::robot::Detection`] carries them.

use crate::robot::{Detection, Intrinsics, Pose};
use stdx::angle::wrap;

pub const NOSE: usize = 0;
pub const NECK: usize = 1;
pub const R_SHOULDER: usize = 2;
pub const L_SHOULDER: usize = 5;
pub const R_HIP: usize = 8;
pub const L_HIP: usize = 11;
pub const R_EYE: usize = 14;
pub const L_EYE: usize = 15;
pub const R_EAR: usize = 16;
pub const L_EAR: usize = 17;

/// A body's proportions as the estimate assumes them.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyModel {
    /// Shoulder and hip widths as fractions of the neck-to-hip length (0.9 and 0.66 for
    /// adults: 0.259, 0.191 and 0.288 of stature).
    pub shoulders_per_torso: f64,
    pub hips_per_torso: f64,
    /// The widths assumed when the torso's length cannot be measured, metres.
    pub shoulder_width: f64,
    pub hip_width: f64,
    /// Neck-to-hip lengths outside this range are mismeasured, metres.
    pub torso_range: (f64, f64),
    /// How far the nose and the eyes are ahead of the head's vertical axis, metres.
    pub nose_forward: f64,
    pub eyes_forward: f64,
    /// Keypoints below this confidence are treated as not found.
    pub min_confidence: f32,
}

impl Default for BodyModel {
    fn default() -> BodyModel {
        BodyModel {
            shoulders_per_torso: 0.9,
            hips_per_torso: 0.66,
            shoulder_width: 0.42,
            hip_width: 0.31,
            torso_range: (0.25, 0.75),
            nose_forward: 0.1,
            eyes_forward: 0.08,
            min_confidence: 0.05,
        }
    }
}

/// The body's facing in the world frame (radians) and a confidence in (0, 1], from one
/// detection seen from `robot` through `intrinsics`. `None` when neither the shoulders nor
/// the hips are both found, or the detection's range or bearing is unusable.
pub fn body_facing(detection: &Detection, intrinsics: &Intrinsics, robot: &Pose) -> Option<(f64, f64)> {
    body_facing_with(detection, intrinsics, robot, &BodyModel::default())
}

/// [`body_facing`] with a body model of one's own.
pub fn body_facing_with(
    detection: &Detection,
    intrinsics: &Intrinsics,
    robot: &Pose,
    model: &BodyModel,
) -> Option<(f64, f64)> {
    let (range, bearing) = (detection.range, detection.bearing);
    let usable = range.is_finite()
        && range > 0.1
        && bearing.is_finite()
        && bearing.abs() < 1.5
        && robot.heading.is_finite()
        && intrinsics.fx.is_finite()
        && intrinsics.fx > 0.0
        && intrinsics.fy.is_finite()
        && intrinsics.fy > 0.0
        && intrinsics.cx.is_finite()
        && intrinsics.cy.is_finite();
    if !usable {
        return None;
    }
    let view = View { detection, intrinsics, range, bearing, min_confidence: model.min_confidence };

    // The figure's size: neck (or the shoulders' middle) down to the hips' middle, in metres
    // at the person's depth along the optical axis.
    let depth = range * bearing.cos();
    let neck_v = view.vertical(NECK).or_else(|| view.middle_v(R_SHOULDER, L_SHOULDER));
    let hip_v = view.middle_v(R_HIP, L_HIP);
    let torso = match (neck_v, hip_v) {
        (Some(neck), Some(hip)) => Some((hip - neck) * depth / intrinsics.fy),
        _ => None,
    }
    .filter(|t| (model.torso_range.0..=model.torso_range.1).contains(t));
    let (shoulder_width, hip_width) = match torso {
        Some(t) => (model.shoulders_per_torso * t, model.hips_per_torso * t),
        None => (model.shoulder_width, model.hip_width),
    };

    // cos α from each pair, weighted by how much signal the pair carries (its width squared)
    // and how sure the detector was of both points.
    let mut weighted_cos = 0.0;
    let mut weights = 0.0;
    let mut pair_confidence: f64 = 0.0;
    for (right, left, width) in [(R_SHOULDER, L_SHOULDER, shoulder_width), (R_HIP, L_HIP, hip_width)] {
        let (Some(r), Some(l)) = (view.lateral(right), view.lateral(left)) else {
            continue;
        };
        let confidence = view.confidence(right).min(view.confidence(left));
        let weight = width * width * confidence;
        weighted_cos += weight * ((l - r) / width).clamp(-1.0, 1.0);
        weights += weight;
        pair_confidence = pair_confidence.max(confidence);
    }
    if weights <= 0.0 {
        return None;
    }
    let cos = (weighted_cos / weights).clamp(-1.0, 1.0);

    // sin α: from the face's offset ahead of the body's middle when the face is seen, else
    // its sign from which ear alone is in view.
    let body_middle = view
        .middle_lateral(R_SHOULDER, L_SHOULDER)
        .or_else(|| view.lateral(NECK))
        .or_else(|| view.middle_lateral(R_HIP, L_HIP));
    let face = view
        .lateral(NOSE)
        .map(|nose| (nose, model.nose_forward))
        .or_else(|| view.middle_lateral(R_EYE, L_EYE).map(|eyes| (eyes, model.eyes_forward)));
    // Only the ear on the side turned towards the camera is in view when the head is turned
    // far enough: the left one when the person faces the camera's left.
    let ear_side = match (view.found(R_EAR), view.found(L_EAR)) {
        (false, true) => Some(1.0),
        (true, false) => Some(-1.0),
        (true, true) | (false, false) => None,
    };
    let magnitude = (1.0 - cos * cos).max(0.0).sqrt();
    let (alpha, side_known) = match (face, body_middle, ear_side) {
        (Some((face, forward)), Some(middle), _) => {
            // Both cues are noisy by about the same pixels, so each counts with its lever
            // squared: the shoulders' width (two points) against the face's offset ahead
            // (one point against a middle of two).
            let cos_weight = shoulder_width * shoulder_width / 2.0;
            let sin_weight = forward * forward / 1.5;
            let alpha = nearest_on_circle(weighted_cos / weights, (face - middle) / forward, cos_weight, sin_weight);
            // A lone ear is the surer of the two side cues: a few pixels of noise move the
            // nose across the middle, never an ear out of sight.
            let alpha = match ear_side {
                Some(side) if side * alpha.sin() < 0.0 => -alpha,
                Some(_) | None => alpha,
            };
            (alpha, true)
        }
        (_, _, Some(side)) => ((side * magnitude).atan2(cos), true),
        (_, _, None) => (0f64.atan2(cos), false),
    };
    // Without the side, only a near front or back view is well placed (within the angle
    // whose sine the cues miss, ~17°).
    let side_factor = match (side_known, cos.abs() > 0.9) {
        (true, _) => 1.0,
        (false, true) => 0.8,
        (false, false) => 0.3,
    };
    let size_factor = if torso.is_some() { 1.0 } else { 0.7 };
    let line_of_sight = robot.heading + bearing;
    let confidence = (pair_confidence * side_factor * size_factor).clamp(0.01, 1.0);
    Some((wrap(line_of_sight + alpha), confidence))
}

/// The angle α whose `(cos α, sin α)` is nearest `(cos, sin)` with the two axes weighted:
/// minimises `wc·(cos α − cos)² + ws·(sin α − sin)²`, from the best of a coarse sweep by
/// Newton's steps on the derivative.
fn nearest_on_circle(cos: f64, sin: f64, wc: f64, ws: f64) -> f64 {
    let cost = |a: f64| wc * (a.cos() - cos).powi(2) + ws * (a.sin() - sin).powi(2);
    let sweep = (0..24).map(|k| -std::f64::consts::PI + k as f64 * std::f64::consts::TAU / 24.0);
    let mut best = sweep.fold((0.0, f64::INFINITY), |best, a| if cost(a) < best.1 { (a, cost(a)) } else { best });
    let mut alpha = best.0;
    for _ in 0..5 {
        let (s, c) = alpha.sin_cos();
        let slope = (ws - wc) * s * c + wc * cos * s - ws * sin * c;
        let curvature = (ws - wc) * (c * c - s * s) + wc * cos * c + ws * sin * s;
        if curvature.is_nan() || curvature <= 0.0 {
            break;
        }
        // A step never longer than the sweep's spacing keeps Newton in the basin it started in.
        alpha -= (slope / curvature).clamp(-0.27, 0.27);
    }
    if cost(alpha) < best.1 {
        best = (alpha, cost(alpha));
    }
    best.0
}

/// One detection as seen through the pinhole.
struct View<'a> {
    detection: &'a Detection,
    intrinsics: &'a Intrinsics,
    range: f64,
    bearing: f64,
    min_confidence: f32,
}

impl View<'_> {
    fn found(&self, index: usize) -> bool {
        self.detection
            .keypoints
            .get(index)
            .is_some_and(|[u, v, c]| *c >= self.min_confidence && u.is_finite() && v.is_finite())
    }

    fn confidence(&self, index: usize) -> f64 {
        self.detection.keypoints.get(index).map_or(0.0, |k| f64::from(k[2]).clamp(0.0, 1.0))
    }

    /// The keypoint's offset across the line of sight at the person's range, metres,
    /// positive to the camera's left: its ray's bearing from the person's, at that range.
    fn lateral(&self, index: usize) -> Option<f64> {
        if !self.found(index) {
            return None;
        }
        let u = f64::from(self.detection.keypoints[index][0]);
        let ray = ((self.intrinsics.cx - u) / self.intrinsics.fx).atan();
        Some(self.range * (ray - self.bearing).tan())
    }

    fn vertical(&self, index: usize) -> Option<f64> {
        self.found(index).then(|| f64::from(self.detection.keypoints[index][1]))
    }

    fn middle_lateral(&self, a: usize, b: usize) -> Option<f64> {
        Some(0.5 * (self.lateral(a)? + self.lateral(b)?))
    }

    fn middle_v(&self, a: usize, b: usize) -> Option<f64> {
        Some(0.5 * (self.vertical(a)? + self.vertical(b)?))
    }
}

/// Synthetic detections for tests: a simple body seen through a level pinhole.
#[cfg(test)]
pub(crate) mod synthetic {
    use nalgebra::{Point2, Point3, Vector2};

    use super::*;
    use crate::perception::kalman::tests::Noise;
    use crate::robot::KEYPOINTS;

    /// A keypoint in the world with the outward normal it is seen along and the least
    /// cosine between that normal and the direction to the camera that still shows it.
    type BodyPoint = (Point3<f64>, Vector2<f64>, f64);

    /// The camera's height above the floor, metres.
    pub(crate) const CAMERA_HEIGHT: f64 = 1.2;

    /// A person standing at `centre` facing `facing` (world), seen from `robot`: shoulders
    /// ±0.2 m at 1.45 m, hips ±0.15 m at 1.0 m, the head's centre at 1.6 m above the neck
    /// with the nose 0.1 m ahead, eyes ±0.035 m and 0.08 m ahead, ears ±0.08 m beside it.
    /// Head points hide as the simulator's do: each is seen along its outward normal.
    /// `pixel_sigma` adds pixel noise. `None` outside the field of view.
    pub(crate) fn detection(
        robot: &Pose,
        intrinsics: &Intrinsics,
        centre: Point2<f64>,
        facing: f64,
        pixel_sigma: f64,
        noise: &mut Noise,
    ) -> Option<Detection> {
        let forward = Vector2::new(facing.cos(), facing.sin());
        let left = Vector2::new(-forward.y, forward.x);
        let to_camera = (robot.position() - centre).try_normalize(1e-9)?;
        let at = |ahead: f64, beside: f64, z: f64| {
            let p = centre + forward * ahead + left * beside;
            Point3::new(p.x, p.y, z)
        };
        let mut points: [Option<BodyPoint>; KEYPOINTS] = [None; KEYPOINTS];
        let head = |normal_turn: f64, limit: f64| {
            let angle = facing + normal_turn;
            (Vector2::new(angle.cos(), angle.sin()), limit)
        };
        let torso = (forward, -2.0);
        for (index, point, (normal, limit)) in [
            (NOSE, at(0.1, 0.0, 1.6), head(0.0, -0.2)),
            (NECK, at(0.0, 0.0, 1.45), torso),
            (R_SHOULDER, at(0.0, -0.2, 1.45), torso),
            (L_SHOULDER, at(0.0, 0.2, 1.45), torso),
            (R_HIP, at(0.0, -0.15, 1.0), torso),
            (L_HIP, at(0.0, 0.15, 1.0), torso),
            (R_EYE, at(0.08, -0.035, 1.62), head(-35f64.to_radians(), 0.1)),
            (L_EYE, at(0.08, 0.035, 1.62), head(35f64.to_radians(), 0.1)),
            (R_EAR, at(0.0, -0.08, 1.6), head(-std::f64::consts::FRAC_PI_2, -0.3)),
            (L_EAR, at(0.0, 0.08, 1.6), head(std::f64::consts::FRAC_PI_2, -0.3)),
        ] {
            points[index] = Some((point, normal, limit));
        }
        let local = |p: Point2<f64>| {
            let d = p - robot.position();
            let (s, c) = robot.heading.sin_cos();
            Vector2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
        };
        let centre_local = local(centre);
        let bearing = centre_local.y.atan2(centre_local.x);
        if centre_local.x <= 0.0 || bearing.abs() > 0.5 * intrinsics.fov {
            return None;
        }
        let mut keypoints = [[0.0f32; 3]; KEYPOINTS];
        for (slot, point) in keypoints.iter_mut().zip(points.iter()) {
            let (nu, nv) = (noise.gaussian(), noise.gaussian());
            let Some((p, normal, limit)) = point else {
                continue;
            };
            if normal.dot(&to_camera) <= *limit {
                continue;
            }
            let l = local(Point2::new(p.x, p.y));
            // Camera frame: X right, Y down, Z forward.
            let (x, y, z) = (-l.y, CAMERA_HEIGHT - p.z, l.x);
            if z < 0.05 {
                continue;
            }
            let u = intrinsics.fx * x / z + intrinsics.cx + pixel_sigma * nu;
            let v = intrinsics.fy * y / z + intrinsics.cy + pixel_sigma * nv;
            *slot = [u as f32, v as f32, 0.9];
        }
        Some(Detection { range: centre_local.norm(), bearing, confidence: 0.9, keypoints, face: None })
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Point2;

    use super::synthetic::detection;
    use super::*;
    use crate::perception::kalman::tests::Noise;

    fn angle_error(a: f64, b: f64) -> f64 {
        wrap(a - b).abs()
    }

    /// Places around the robot (at the origin, looking along +x) where the camera sees a
    /// person whole.
    fn places() -> [Point2<f64>; 4] {
        [Point2::new(3.0, 0.0), Point2::new(2.0, 0.8), Point2::new(4.5, -1.5), Point2::new(1.5, -0.5)]
    }

    #[test]
    fn exact_keypoints_give_the_facing_all_round() {
        let robot = Pose::new(0.0, 0.0, 0.0);
        let intrinsics = Intrinsics::default();
        let mut noise = Noise::new(1);
        for centre in places() {
            for step in 0..24 {
                let facing = wrap(step as f64 * 15f64.to_radians());
                let seen = detection(&robot, &intrinsics, centre, facing, 0.0, &mut noise).unwrap();
                let (estimate, confidence) = body_facing(&seen, &intrinsics, &robot).unwrap();
                let error = angle_error(estimate, facing);
                // Seen from behind within ~17° of straight on, both ears show and the face does
                // not: the side is unknowable and the estimate is the straight back view.
                let line_of_sight = centre.y.atan2(centre.x);
                let alpha = wrap(facing - line_of_sight);
                let tolerance =
                    if alpha.cos() > 0.0 && alpha.sin().abs() < 0.3 { alpha.abs() + 0.01 } else { 8f64.to_radians() };
                assert!(
                    error < tolerance,
                    "at {centre:?} facing {:.0}°: {:.0}° ({confidence:.2})",
                    facing.to_degrees(),
                    estimate.to_degrees()
                );
            }
        }
    }

    #[test]
    fn robot_pose_turns_the_estimate_into_the_world_frame() {
        let robot = Pose::new(2.0, -1.0, 1.2);
        let intrinsics = Intrinsics::default();
        let mut noise = Noise::new(2);
        let centre = Point2::new(2.0 + 3.0 * 1.3f64.cos(), -1.0 + 3.0 * 1.3f64.sin());
        for facing in [0.3, 2.2, 2.5, -2.0] {
            let seen = detection(&robot, &intrinsics, centre, facing, 0.0, &mut noise).unwrap();
            let (estimate, _) = body_facing(&seen, &intrinsics, &robot).unwrap();
            assert!(angle_error(estimate, facing) < 8f64.to_radians(), "{facing}: {estimate}");
        }
    }

    #[test]
    fn noisy_keypoints_give_the_facing_within_degrees() {
        let robot = Pose::new(0.0, 0.0, 0.0);
        let intrinsics = Intrinsics::default();
        let mut noise = Noise::new(3);
        let mut errors = Vec::new();
        let mut front_back_confusions = 0;
        for centre in places() {
            let distance = centre.coords.norm();
            // The simulator's pixel noise: 1.5 px at 1 m, growing with distance.
            let sigma = 1.5 * (0.5 + 0.5 * distance);
            for step in 0..72 {
                let facing = wrap(step as f64 * 5f64.to_radians());
                let seen = detection(&robot, &intrinsics, centre, facing, sigma, &mut noise).unwrap();
                let (estimate, _) = body_facing(&seen, &intrinsics, &robot).unwrap();
                errors.push(angle_error(estimate, facing).to_degrees());
                let line_of_sight = centre.y.atan2(centre.x);
                let truth_cos = (facing - line_of_sight).cos();
                let estimate_cos = (estimate - line_of_sight).cos();
                if truth_cos.abs() > 0.5 && truth_cos * estimate_cos < 0.0 {
                    front_back_confusions += 1;
                }
            }
        }
        errors.sort_by(f64::total_cmp);
        let median = errors[errors.len() / 2];
        let p90 = errors[errors.len() * 9 / 10];
        let worst = errors[errors.len() - 1];
        assert!(
            median < 5.0 && p90 < 20.0 && worst < 45.0,
            "median {median:.1}°, 90th percentile {p90:.1}°, worst {worst:.1}°"
        );
        assert_eq!(front_back_confusions, 0);
    }

    #[test]
    fn a_child_turned_a_little_is_not_read_as_turned_a_lot() {
        // Scaling the body by 0.7 shrinks the shoulders and the torso alike.
        let robot = Pose::new(0.0, 0.0, 0.0);
        let intrinsics = Intrinsics::default();
        let mut noise = Noise::new(4);
        let centre = Point2::new(2.0, 0.0);
        let facing = std::f64::consts::PI - 0.3;
        let mut seen = detection(&robot, &intrinsics, centre, facing, 0.0, &mut noise).unwrap();
        // Shrink the figure about the image point of its neck's base.
        let (u0, v0) = (seen.keypoints[NECK][0], seen.keypoints[NECK][1]);
        for k in seen.keypoints.iter_mut().filter(|k| k[2] > 0.0) {
            k[0] = u0 + 0.7 * (k[0] - u0);
            k[1] = v0 + 0.7 * (k[1] - v0);
        }
        let (estimate, _) = body_facing(&seen, &intrinsics, &robot).unwrap();
        assert!(angle_error(estimate, facing) < 8f64.to_radians(), "{}", estimate.to_degrees());
    }

    #[test]
    fn missing_shoulders_and_hips_give_nothing() {
        let robot = Pose::new(0.0, 0.0, 0.0);
        let intrinsics = Intrinsics::default();
        let mut noise = Noise::new(5);
        let mut seen = detection(&robot, &intrinsics, Point2::new(3.0, 0.0), 0.5, 0.0, &mut noise).unwrap();
        for index in [R_SHOULDER, R_HIP] {
            seen.keypoints[index] = [0.0, 0.0, 0.0];
        }
        assert_eq!(body_facing(&seen, &intrinsics, &robot), None);
        let mut bad = seen.clone();
        bad.range = f64::NAN;
        assert_eq!(body_facing(&bad, &intrinsics, &robot), None);
        let mut bad = seen.clone();
        bad.keypoints[L_SHOULDER] = [f32::NAN, 3.0, 0.9];
        assert_eq!(body_facing(&bad, &intrinsics, &robot), None);
        let broken = Intrinsics { fx: 0.0, ..Intrinsics::default() };
        assert_eq!(body_facing(&seen, &broken, &robot), None);
    }

    #[test]
    fn without_the_face_or_ears_a_side_view_is_unsure() {
        let robot = Pose::new(0.0, 0.0, 0.0);
        let intrinsics = Intrinsics::default();
        let mut noise = Noise::new(6);
        let mut seen = detection(&robot, &intrinsics, Point2::new(3.0, 0.0), 1.4, 0.0, &mut noise).unwrap();
        let (_, sure) = body_facing(&seen, &intrinsics, &robot).unwrap();
        for index in [NOSE, R_EYE, L_EYE, R_EAR, L_EAR] {
            seen.keypoints[index] = [0.0, 0.0, 0.0];
        }
        let (_, unsure) = body_facing(&seen, &intrinsics, &robot).unwrap();
        assert!(unsure < 0.5 * sure, "{unsure} vs {sure}");
    }
}
