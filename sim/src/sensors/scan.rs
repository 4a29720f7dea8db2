//! The planar range scanner: rays from the robot's centre over its field of view.
//!
//! Rays are cast through rapier against walls, obstacles, people and other robots (the
//! robot's own body, arms and hands are not seen). A ray with no return within range reads `+inf`, as ROS's
//! REP 117 asks, so "nothing there" is never confused with "something at max range".

use crate::geometry::{Pose, Vector2};
use crate::physics::Physics;
use crate::rng::{SimRng, Stream};
use crate::scenario::ScanSpec;

/// One sweep of the scanner.
#[derive(Clone, Debug, PartialEq)]
pub struct Scan {
    /// Bearing of the first ray in the robot frame, radians (+ = left), and between rays.
    pub angle_min: f64,
    pub angle_increment: f64,
    /// Metres per ray, `f32::INFINITY` for no return.
    pub ranges: Vec<f32>,
    pub range_max: f64,
}

impl Scan {
    /// The bearing of ray `i`.
    pub fn angle(&self, i: usize) -> f64 {
        self.angle_min + self.angle_increment * i as f64
    }

    /// The closest return and its bearing, if any ray returned.
    pub fn closest(&self) -> Option<(f64, f64)> {
        self.ranges
            .iter()
            .enumerate()
            .filter(|(_, r)| r.is_finite())
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map(|(i, r)| (f64::from(*r), self.angle(i)))
    }
}

/// Sweeps robot `robot`'s scanner from `pose` with noise drawn for `(seed, step)`.
pub fn scan(physics: &Physics, robot: usize, spec: &ScanSpec, pose: &Pose, seed: u64, step: u64) -> Scan {
    let rays = spec.rays.max(1) as usize;
    // A full circle would cast its first and last ray the same way: space those by fov/rays.
    let full_circle = spec.fov >= std::f64::consts::TAU - 1e-9;
    let gaps = if full_circle { rays } else { rays.saturating_sub(1) };
    let increment = if gaps > 0 { spec.fov / gaps as f64 } else { 0.0 };
    let angle_min = if rays > 1 { -spec.fov / 2.0 } else { 0.0 };
    let mut rng = SimRng::new(seed, Stream::Scan, step);
    let ranges = (0..rays)
        .map(|i| {
            let bearing = angle_min + increment * i as f64;
            let heading = pose.heading + bearing;
            let direction = Vector2::new(heading.cos(), heading.sin());
            let noise = rng.gaussian() * spec.noise;
            match physics.cast_ray(robot, pose.position, direction, spec.range) {
                Some(d) => ((d + noise).clamp(0.0, spec.range)) as f32,
                None => f32::INFINITY,
            }
        })
        .collect();
    Scan { angle_min, angle_increment: increment, ranges, range_max: spec.range }
}
