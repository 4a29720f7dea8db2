//! A window of tracked keypoints as the numbers a model reads.
//!
//! A window is the track's last [`WINDOW`] camera frames of COCO-18 keypoints, `(u, v,
//! confidence)` in pixels, oldest first. Each frame becomes [`FRAME_FEATURES`] numbers:
//! per keypoint its two coordinates and whether it was seen (1) or missed (0; its
//! coordinates are then 0 too, so a missed joint is masked rather than read as a point at
//! the image's corner). A window shorter than [`WINDOW`] — a track only a few frames old —
//! is padded at the front with frames in which nothing was seen, so that every window has
//! one shape and an early prediction reads the same way as a late one.
//!
//! [`Scaling::Shape`] is the normalisation: the coordinates are taken relative to the
//! window's body centre (the mean over its frames of the neck, else the middle of the
//! shoulders and hips it saw) and divided by the window's body size (the median torso
//! length, neck to mid-hip, in pixels). So a tall person near the robot and a short one
//! far away give the same numbers for the same walk, while what moves within the window —
//! drifting, growing as they come closer — stays in them. [`Scaling::Body`] (the default)
//! adds, per frame, where the body is in the image and how big it looks (its centre, its
//! torso length and the height of its lower foot, over the image width), which the shape
//! alone throws away and which tells a walk past the robot from a walk to its side. [`Scaling::Image`] keeps the pixels
//! (divided by the image width, for the optimiser's sake): the comparison's "without
//! normalisation". The last [`PLACE_FEATURES`] numbers of a frame are the place; they
//! are 0 but for [`Scaling::Body`].

use crate::robot::KEYPOINTS;

/// Frames a window holds: the original's sliding window.
pub const WINDOW: usize = 32;

/// Numbers per frame for the body's place in the image: its centre (x, y), its torso
/// length and the height of its lower foot.
pub const PLACE_FEATURES: usize = 4;

/// Numbers per frame: x, y and seen, for each of the 18 keypoints, then the place.
pub const FRAME_FEATURES: usize = KEYPOINTS * 3 + PLACE_FEATURES;

/// One frame's keypoints as the tracker keeps them.
pub type Keypoints = [[f32; 3]; KEYPOINTS];

const NECK: usize = 1;
const R_SHOULDER: usize = 2;
const L_SHOULDER: usize = 5;
const R_HIP: usize = 8;
const L_HIP: usize = 11;
const R_ANKLE: usize = 10;
const L_ANKLE: usize = 13;

/// The left–right pairs of COCO-18 (shoulder, elbow, wrist, hip, knee, ankle, eye, ear),
/// swapped when an image is mirrored.
const MIRROR_PAIRS: [(usize, usize); 8] = [(2, 5), (3, 6), (4, 7), (8, 11), (9, 12), (10, 13), (14, 15), (16, 17)];

/// How the coordinates are scaled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scaling {
    /// [`Scaling::Shape`], and the body's place and size in the image each frame.
    Body,
    /// Relative to the window's body centre, in units of its torso length.
    Shape,
    /// Pixels divided by the image width: no normalisation.
    Image,
}

/// A keypoint counts as seen when the pose network gave it a confidence and finite
/// coordinates.
fn seen(point: &[f32; 3]) -> bool {
    point[2] > 0.0 && point[0].is_finite() && point[1].is_finite() && point[2].is_finite()
}

/// The window's features, `WINDOW × FRAME_FEATURES` numbers, frame by frame. `frames` are
/// oldest first; only the last [`WINDOW`] count. `image_width` is used by
/// [`Scaling::Image`] only.
pub fn window_features(frames: &[Keypoints], scaling: Scaling, image_width: f32) -> Vec<f32> {
    let frames = &frames[frames.len().saturating_sub(WINDOW)..];
    let mut out = vec![0.0f32; WINDOW * FRAME_FEATURES];
    let (centre, size) = match scaling {
        Scaling::Body | Scaling::Shape => match body_frame(frames) {
            Some(frame) => frame,
            // nothing of a body was seen: every frame reads as missed
            None => return out,
        },
        Scaling::Image => ([0.0, 0.0], image_width.max(1.0)),
    };
    let width = image_width.max(1.0);
    let pad = WINDOW - frames.len();
    for (t, keypoints) in frames.iter().enumerate() {
        let row = &mut out[(pad + t) * FRAME_FEATURES..(pad + t + 1) * FRAME_FEATURES];
        for (k, point) in keypoints.iter().enumerate() {
            if seen(point) {
                row[k * 3] = (point[0] - centre[0]) / size;
                row[k * 3 + 1] = (point[1] - centre[1]) / size;
                row[k * 3 + 2] = 1.0;
            }
        }
        if scaling == Scaling::Body {
            let (centre, torso) = frame_body(keypoints);
            if let Some(c) = centre {
                // about the image's centre line, so that a mirror image negates it
                row[KEYPOINTS * 3] = c[0] / width - 0.5;
                row[KEYPOINTS * 3 + 1] = c[1] / width;
            }
            row[KEYPOINTS * 3 + 2] = torso.unwrap_or(0.0) / width;
            // Where the feet meet the floor says how far away the person is whatever their
            // height (the camera is fixed on the robot, above a flat floor); size alone
            // cannot tell a tall person far off from a short one near.
            let feet = [R_ANKLE, L_ANKLE].into_iter().filter(|&k| seen(&keypoints[k])).map(|k| keypoints[k][1]);
            row[KEYPOINTS * 3 + 3] = feet.fold(0.0, f32::max) / width;
        }
    }
    out
}

/// One frame's body centre (the neck, else mid-shoulders, else mid-hips) and torso length
/// (neck to mid-hip), in pixels, where seen.
fn frame_body(keypoints: &Keypoints) -> (Option<[f32; 2]>, Option<f32>) {
    let middle = |a: usize, b: usize| match (seen(&keypoints[a]), seen(&keypoints[b])) {
        (true, true) => Some([(keypoints[a][0] + keypoints[b][0]) / 2.0, (keypoints[a][1] + keypoints[b][1]) / 2.0]),
        (true, false) => Some([keypoints[a][0], keypoints[a][1]]),
        (false, true) => Some([keypoints[b][0], keypoints[b][1]]),
        (false, false) => None,
    };
    let neck = if seen(&keypoints[NECK]) {
        Some([keypoints[NECK][0], keypoints[NECK][1]])
    } else {
        middle(R_SHOULDER, L_SHOULDER)
    };
    let hip = middle(R_HIP, L_HIP);
    let torso = match (neck, hip) {
        (Some(n), Some(h)) => Some(((n[0] - h[0]).powi(2) + (n[1] - h[1]).powi(2)).sqrt()),
        (Some(_), None) | (None, Some(_)) | (None, None) => None,
    };
    (neck.or(hip), torso)
}

/// The window's body centre and size in pixels, or `None` when no frame shows a torso.
fn body_frame(frames: &[Keypoints]) -> Option<([f32; 2], f32)> {
    let mut centres = Vec::with_capacity(frames.len());
    let mut torsos = Vec::with_capacity(frames.len());
    for keypoints in frames {
        let (centre, torso) = frame_body(keypoints);
        centres.extend(centre);
        torsos.extend(torso);
    }
    if centres.is_empty() {
        return None;
    }
    let count = centres.len() as f32;
    let centre = [centres.iter().map(|c| c[0]).sum::<f32>() / count, centres.iter().map(|c| c[1]).sum::<f32>() / count];
    torsos.retain(|t| *t > 0.5);
    if torsos.is_empty() {
        return None;
    }
    torsos.sort_by(f32::total_cmp);
    Some((centre, torsos[torsos.len() / 2]))
}

/// The features of the same window seen in a mirrored image: x negated (about the body
/// centre, or the image's left edge for [`Scaling::Image`], where it stays a valid
/// training example for left–right symmetry), and each left keypoint swapped with its
/// right twin. With [`super::Intention::mirrored`] it doubles the training data.
pub fn mirrored(features: &[f32]) -> Vec<f32> {
    let mut out = features.to_vec();
    for row in out.chunks_exact_mut(FRAME_FEATURES) {
        for k in 0..KEYPOINTS {
            row[k * 3] = -row[k * 3];
        }
        row[KEYPOINTS * 3] = -row[KEYPOINTS * 3];
        for (a, b) in MIRROR_PAIRS {
            for c in 0..3 {
                row.swap(a * 3 + c, b * 3 + c);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A standing body, torso `torso` pixels long, its neck at (`u`, `v`).
    fn body(u: f32, v: f32, torso: f32) -> Keypoints {
        let mut k = [[0.0f32; 3]; KEYPOINTS];
        k[NECK] = [u, v, 0.9];
        k[R_SHOULDER] = [u - 0.4 * torso, v, 0.9];
        k[L_SHOULDER] = [u + 0.4 * torso, v, 0.9];
        k[R_HIP] = [u - 0.2 * torso, v + torso, 0.9];
        k[L_HIP] = [u + 0.2 * torso, v + torso, 0.9];
        k[0] = [u, v - 0.3 * torso, 0.8];
        k
    }

    fn frame(features: &[f32], t: usize) -> &[f32] {
        &features[t * FRAME_FEATURES..(t + 1) * FRAME_FEATURES]
    }

    #[test]
    fn the_same_walk_near_or_far_gives_the_same_numbers() {
        // near: big and low in the image; far: a third the size, elsewhere
        let near: Vec<Keypoints> = (0..WINDOW).map(|t| body(300.0 + 3.0 * t as f32, 200.0, 90.0)).collect();
        let far: Vec<Keypoints> = (0..WINDOW).map(|t| body(100.0 + 1.0 * t as f32, 240.0, 30.0)).collect();
        let a = window_features(&near, Scaling::Shape, 640.0);
        let b = window_features(&far, Scaling::Shape, 640.0);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-4, "{x} vs {y}");
        }
        // with the place, the same shape near or far: only the place differs
        let (place_a, place_b) =
            (window_features(&near, Scaling::Body, 640.0), window_features(&far, Scaling::Body, 640.0));
        let place = KEYPOINTS * 3;
        for t in 0..WINDOW {
            assert_eq!(frame(&place_a, t)[..place], frame(&a, t)[..place]);
            assert!((frame(&place_a, t)[place + 2] - 90.0 / 640.0).abs() < 1e-6, "the torso over the width");
            assert!((frame(&place_b, t)[place + 2] - 30.0 / 640.0).abs() < 1e-6);
            assert!((frame(&place_a, t)[place] - ((300.0 + 3.0 * t as f32) / 640.0 - 0.5)).abs() < 1e-6);
        }
        assert!(frame(&a, 0)[place..].iter().all(|x| *x == 0.0), "no place without Scaling::Body");
        // the drift across the image is kept: the first and last necks differ
        assert!(frame(&a, WINDOW - 1)[NECK * 3] - frame(&a, 0)[NECK * 3] > 0.9);
        // without normalisation they differ
        let raw_a = window_features(&near, Scaling::Image, 640.0);
        let raw_b = window_features(&far, Scaling::Image, 640.0);
        assert!(raw_a.iter().zip(&raw_b).any(|(x, y)| (x - y).abs() > 0.1));
        assert!((frame(&raw_a, 0)[NECK * 3] - 300.0 / 640.0).abs() < 1e-6);
    }

    #[test]
    fn missed_joints_are_masked_and_short_windows_padded_in_front() {
        let mut frames: Vec<Keypoints> = (0..5).map(|t| body(320.0, 240.0 + t as f32, 60.0)).collect();
        frames[2][R_HIP] = [0.0, 0.0, 0.0];
        frames[3][L_HIP] = [f32::NAN, 3.0, 0.9];
        let features = window_features(&frames, Scaling::Body, 640.0);
        assert_eq!(features.len(), WINDOW * FRAME_FEATURES);
        let pad = WINDOW - 5;
        assert!(features[..pad * FRAME_FEATURES].iter().all(|x| *x == 0.0), "padding is nothing seen");
        let third = frame(&features, pad + 2);
        assert_eq!(&third[R_HIP * 3..R_HIP * 3 + 3], &[0.0, 0.0, 0.0]);
        assert_eq!(third[L_HIP * 3 + 2], 1.0);
        let fourth = frame(&features, pad + 3);
        assert_eq!(&fourth[L_HIP * 3..L_HIP * 3 + 3], &[0.0, 0.0, 0.0], "a NaN joint is missed");
        // joints never seen (knees, ankles …) stay masked
        assert_eq!(third[12 * 3 + 2], 0.0);
    }

    #[test]
    fn a_window_without_a_torso_reads_as_nothing_seen() {
        let mut only_a_wrist = [[0.0f32; 3]; KEYPOINTS];
        only_a_wrist[4] = [100.0, 100.0, 0.7];
        let features = window_features(&[only_a_wrist; 6], Scaling::Body, 640.0);
        assert!(features.iter().all(|x| *x == 0.0));
        assert!(window_features(&[], Scaling::Body, 640.0).iter().all(|x| *x == 0.0));
    }

    #[test]
    fn only_the_last_window_counts() {
        let frames: Vec<Keypoints> = (0..40).map(|t| body(200.0 + t as f32, 240.0, 60.0)).collect();
        assert_eq!(window_features(&frames, Scaling::Body, 640.0), window_features(&frames[8..], Scaling::Body, 640.0));
    }

    #[test]
    fn the_lower_seen_foot_gives_the_floor_height_and_mirroring_keeps_it() {
        let mut frames: Vec<Keypoints> = (0..WINDOW).map(|_| body(320.0, 200.0, 60.0)).collect();
        frames[WINDOW - 1][R_ANKLE] = [315.0, 400.0, 0.9];
        frames[WINDOW - 1][L_ANKLE] = [325.0, 384.0, 0.9];
        frames[WINDOW - 2][L_ANKLE] = [325.0, 390.0, 0.9];
        let features = window_features(&frames, Scaling::Body, 640.0);
        let foot = |f: &[f32], t: usize| frame(f, t)[KEYPOINTS * 3 + 3];
        assert_eq!(foot(&features, WINDOW - 1), 400.0 / 640.0, "the lower of the two");
        assert_eq!(foot(&features, WINDOW - 2), 390.0 / 640.0, "the one seen");
        assert_eq!(foot(&features, 0), 0.0, "no foot seen");
        assert_eq!(foot(&mirrored(&features), WINDOW - 1), foot(&features, WINDOW - 1), "a height, not mirrored");
    }

    #[test]
    fn mirroring_swaps_sides_negates_x_and_twice_is_nothing() {
        let frames: Vec<Keypoints> = (0..WINDOW).map(|t| body(200.0 + 2.0 * t as f32, 240.0, 60.0)).collect();
        let features = window_features(&frames, Scaling::Body, 640.0);
        let mirror = mirrored(&features);
        let (a, m) = (frame(&features, 3), frame(&mirror, 3));
        assert_eq!(m[KEYPOINTS * 3], -a[KEYPOINTS * 3], "the place is mirrored too");
        assert_eq!(m[KEYPOINTS * 3 + 2], a[KEYPOINTS * 3 + 2]);
        assert_eq!(m[L_SHOULDER * 3], -a[R_SHOULDER * 3]);
        assert_eq!(m[L_SHOULDER * 3 + 1], a[R_SHOULDER * 3 + 1]);
        assert_eq!(m[NECK * 3], -a[NECK * 3]);
        assert_eq!(mirrored(&mirror), features);
    }
}
