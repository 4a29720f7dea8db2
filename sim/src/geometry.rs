//! Plane geometry shared by the world, the people and the sensors (nalgebra, f64, metres).
//!
//! World frame: x to the right, y up, angles counter-clockwise from +x in radians.
//! Robot frame: x forward, y to the robot's left.

pub use nalgebra::{Point2, Vector2};

/// `v` turned counter-clockwise by `angle` radians.
pub fn rotate(v: Vector2<f64>, angle: f64) -> Vector2<f64> {
    let (s, c) = angle.sin_cos();
    Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// A position and a heading in the world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub position: Point2<f64>,
    /// Radians, counter-clockwise from +x.
    pub heading: f64,
}

impl Pose {
    pub fn new(x: f64, y: f64, heading: f64) -> Pose {
        Pose { position: Point2::new(x, y), heading }
    }

    /// The unit vector the pose faces.
    pub fn forward(&self) -> Vector2<f64> {
        Vector2::new(self.heading.cos(), self.heading.sin())
    }

    /// A point given in this pose's frame (x forward, y left), in the world frame.
    pub fn to_world(&self, local: Vector2<f64>) -> Point2<f64> {
        self.position + rotate(local, self.heading)
    }

    /// A world point in this pose's frame (x forward, y left).
    pub fn to_local(&self, world: Point2<f64>) -> Vector2<f64> {
        let d = world - self.position;
        let (s, c) = self.heading.sin_cos();
        Vector2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
    }
}

/// Kept for `src/repl/session.rs`, which names it here; the one wrapping is
/// `stdx::angle::wrap`.
pub use stdx::angle::wrap as wrap_angle;

/// The closest point to `p` on the segment `a`–`b`.
pub fn closest_on_segment(p: Point2<f64>, a: Point2<f64>, b: Point2<f64>) -> Point2<f64> {
    let ab = b - a;
    let len2 = ab.norm_squared();
    if len2 <= f64::EPSILON {
        return a;
    }
    let t = ((p - a).dot(&ab) / len2).clamp(0.0, 1.0);
    a + ab * t
}

/// The distance along a ray (`origin`, unit `dir`) to the segment `a`–`b`, if it hits.
pub fn ray_segment(origin: Point2<f64>, dir: Vector2<f64>, a: Point2<f64>, b: Point2<f64>) -> Option<f64> {
    let e = b - a;
    let denom = dir.x * e.y - dir.y * e.x;
    if denom.abs() < 1e-12 {
        return None;
    }
    let w = a - origin;
    let t = (w.x * e.y - w.y * e.x) / denom;
    let u = (w.x * dir.y - w.y * dir.x) / denom;
    (t >= 0.0 && (0.0..=1.0).contains(&u)).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_round_trip() {
        let pose = Pose::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
        let ahead = pose.to_world(Vector2::new(1.0, 0.0));
        assert!((ahead - Point2::new(1.0, 3.0)).norm() < 1e-12);
        let left = pose.to_world(Vector2::new(0.0, 1.0));
        assert!((left - Point2::new(0.0, 2.0)).norm() < 1e-12);
        assert!((pose.to_local(left) - Vector2::new(0.0, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn rays_hit_segments() {
        let hit = ray_segment(Point2::origin(), Vector2::new(1.0, 0.0), Point2::new(2.0, -1.0), Point2::new(2.0, 1.0));
        assert_eq!(hit, Some(2.0));
        let miss =
            ray_segment(Point2::origin(), Vector2::new(-1.0, 0.0), Point2::new(2.0, -1.0), Point2::new(2.0, 1.0));
        assert_eq!(miss, None);
    }
}
