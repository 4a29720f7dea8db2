//! Walking: the social-force model of Helbing and Molnár (1995).
//!
//! A person accelerates towards their desired velocity with relaxation time τ, and is
//! pushed away from other people (an elliptical potential that stretches along the other
//! person's walking direction, so people keep more room in front of someone than behind)
//! and from walls (an exponential potential). Forces from people behind count for less
//! (field of view). Figures: REFERENCE.md E.4.

use crate::geometry::{Point2, Vector2};
use crate::map::StaticMap;

/// The model's parameters (Helbing & Molnár 1995, as in REFERENCE.md E.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SocialForce {
    /// Relaxation time τ, s.
    pub tau: f64,
    /// Person–person potential strength V0, m²/s², and range σ, m.
    pub person_strength: f64,
    pub person_range: f64,
    /// The time step used to stretch the person–person ellipse, s.
    pub ellipse_step: f64,
    /// Wall potential strength U0, m²/s², and range R, m.
    pub wall_strength: f64,
    pub wall_range: f64,
    /// Half the field of view φ, radians; forces from outside it are weighted by `behind_weight`.
    pub half_fov: f64,
    pub behind_weight: f64,
    /// Top speed as a multiple of the desired speed.
    pub max_speed_factor: f64,
    /// How much of a head-on push turns into a step aside (0 = the plain model).
    pub sidestep: f64,
}

impl Default for SocialForce {
    fn default() -> SocialForce {
        SocialForce {
            tau: 0.5,
            person_strength: 2.1,
            person_range: 0.3,
            ellipse_step: 0.4,
            wall_strength: 10.0,
            wall_range: 0.2,
            half_fov: 100f64.to_radians(),
            behind_weight: 0.5,
            max_speed_factor: 1.3,
            sidestep: 1.0,
        }
    }
}

/// Someone (or the robot) another person steers around.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Walker {
    pub position: Point2<f64>,
    pub velocity: Vector2<f64>,
    /// Body radius, metres: the potential acts on the gap between bodies, so a wide
    /// robot is kept as far off as two people would keep from each other.
    pub radius: f64,
    /// Scales the push this walker exerts (the robot is avoided a little less than a
    /// person, and not at all by someone reaching to touch it).
    pub weight: f64,
}

/// Beyond this centre distance another person's push is negligible (V0·e^(−b/σ) < 1e-3).
const PERSON_CUTOFF: f64 = 3.0;
/// Beyond this distance a wall's push is negligible.
const WALL_CUTOFF: f64 = 2.0;

impl SocialForce {
    /// The acceleration on a person at `me` who wants to move at `desired`.
    pub fn acceleration(&self, me: &Walker, desired: Vector2<f64>, others: &[Walker], map: &StaticMap) -> Vector2<f64> {
        let mut force = (desired - me.velocity) / self.tau;
        let heading = if desired.norm() > 1e-6 {
            desired.normalize()
        } else {
            me.velocity.try_normalize(1e-6).unwrap_or_default()
        };
        let cos_fov = self.half_fov.cos();
        for other in others {
            let r = me.position - other.position;
            if r.norm_squared() > PERSON_CUTOFF * PERSON_CUTOFF || r.norm_squared() < 1e-12 {
                continue;
            }
            // Measure from body surface to body surface, never less than a centimetre.
            let centres = r.norm();
            let gap = (centres - me.radius - other.radius).max(0.01);
            let push = self.person_push(r * (gap / centres), other.velocity) * other.weight;
            // Someone in front (within the field of view) matters fully; behind, less.
            let to_other = -r;
            let seen = heading.norm_squared() < 0.5 || heading.dot(&to_other) >= to_other.norm() * cos_fov;
            force += if seen { push } else { push * self.behind_weight };
            // A push straight against the walking direction can only stop a person, and two
            // people (or a person and a still robot) deadlock head-on. People step aside
            // instead: turn the opposing part of the push sideways, away from the other's
            // side of the path, to the right when they are dead ahead.
            let opposing = -push.dot(&heading);
            if seen && opposing > 0.0 {
                let side = heading.x * r.y - heading.y * r.x;
                let right = Vector2::new(heading.y, -heading.x);
                force += if side > 1e-3 { -right } else { right } * (opposing * self.sidestep);
            }
        }
        map.for_each_near(me.position, WALL_CUTOFF, |distance, away| {
            let magnitude = self.wall_strength / self.wall_range * (-distance.max(0.0) / self.wall_range).exp();
            force += away * magnitude;
        });
        force
    }

    /// −∇V for the elliptical potential of a person at offset `r` (from them to me)
    /// walking with `velocity`.
    fn person_push(&self, r: Vector2<f64>, velocity: Vector2<f64>) -> Vector2<f64> {
        let step = velocity * self.ellipse_step;
        let r2 = r - step;
        let (n1, n2) = (r.norm(), r2.norm());
        let s2 = step.norm_squared();
        let sum = n1 + n2;
        let b = 0.5 * (sum * sum - s2).max(1e-12).sqrt();
        if n1 < 1e-9 || n2 < 1e-9 || b < 1e-9 {
            return r.try_normalize(1e-9).unwrap_or_default() * self.person_strength / self.person_range;
        }
        let v = self.person_strength * (-b / self.person_range).exp();
        let db = (r / n1 + r2 / n2) * (sum / (4.0 * b));
        db * (v / self.person_range)
    }

    /// One explicit step: the new velocity (capped at the top speed) and position.
    pub fn integrate(
        &self,
        me: &Walker,
        acceleration: Vector2<f64>,
        desired_speed: f64,
        dt: f64,
    ) -> (Point2<f64>, Vector2<f64>) {
        let mut velocity = me.velocity + acceleration * dt;
        let top = desired_speed.max(0.1) * self.max_speed_factor;
        let speed = velocity.norm();
        if speed > top {
            velocity *= top / speed;
        }
        (me.position + velocity * dt, velocity)
    }
}

/// The velocity a person wants: towards the goal at their speed, slowing over the last
/// metre so they stop on it instead of circling it.
pub fn desired_velocity(position: Point2<f64>, goal: Point2<f64>, speed: f64) -> Vector2<f64> {
    let d = goal - position;
    let distance = d.norm();
    if distance < 1e-6 {
        return Vector2::zeros();
    }
    d / distance * speed * distance.min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{RobotSpec, Scenario, Wall};

    fn empty_map(walls: Vec<Wall>) -> StaticMap {
        StaticMap::new(&Scenario {
            name: "t".into(),
            size: Vector2::new(20.0, 20.0),
            seed: 0,
            clock_start: 0.0,
            physics_hz: 50.0,
            face_db: None,
            walls,
            obstacles: vec![],
            places: vec![],
            robot: RobotSpec::default(),
            people: vec![],
            other_robots: vec![],
            people_ignore_robot: false,
            reshaping: Default::default(),
            commands: vec![],
        })
    }

    #[test]
    fn relaxes_to_desired_velocity() {
        let model = SocialForce::default();
        let map = empty_map(vec![]);
        let mut me = Walker { position: Point2::new(5.0, 5.0), velocity: Vector2::zeros(), radius: 0.3, weight: 1.0 };
        for _ in 0..200 {
            let a = model.acceleration(&me, Vector2::new(1.34, 0.0), &[], &map);
            let (p, v) = model.integrate(&me, a, 1.34, 0.02);
            me.position = p;
            me.velocity = v;
        }
        assert!((me.velocity.x - 1.34).abs() < 1e-3, "{:?}", me.velocity);
        assert!(me.velocity.y.abs() < 1e-9);
    }

    #[test]
    fn pushes_away_from_people_more_in_front_than_behind() {
        let model = SocialForce::default();
        let map = empty_map(vec![]);
        let me = Walker { position: Point2::new(5.0, 5.0), velocity: Vector2::new(1.0, 0.0), radius: 0.3, weight: 1.0 };
        let ahead = Walker { position: Point2::new(6.0, 5.0), velocity: Vector2::zeros(), radius: 0.3, weight: 1.0 };
        let behind = Walker { position: Point2::new(4.0, 5.0), velocity: Vector2::zeros(), radius: 0.3, weight: 1.0 };
        let desired = Vector2::new(1.0, 0.0);
        let free = model.acceleration(&me, desired, &[], &map);
        let a_ahead = model.acceleration(&me, desired, &[ahead], &map) - free;
        let a_behind = model.acceleration(&me, desired, &[behind], &map) - free;
        assert!(a_ahead.x < 0.0, "pushed back by someone ahead: {a_ahead:?}");
        assert!(a_behind.x > 0.0, "pushed on by someone behind: {a_behind:?}");
        assert!(a_ahead.norm() > a_behind.norm() * 1.5);
    }

    #[test]
    fn walls_push_out_and_fade_with_distance() {
        let model = SocialForce::default();
        let wall = Wall { points: vec![Point2::new(0.0, 4.0), Point2::new(20.0, 4.0)], thickness: 0.0, closed: false };
        let map = empty_map(vec![wall]);
        let at = |y: f64| {
            let me = Walker { position: Point2::new(5.0, y), velocity: Vector2::zeros(), radius: 0.3, weight: 1.0 };
            model.acceleration(&me, Vector2::zeros(), &[], &map)
        };
        assert!(at(4.3).y > 0.0);
        assert!(at(3.7).y < 0.0);
        assert!(at(4.3).y > at(4.8).y * 5.0);
        assert!(at(7.0).y == 0.0);
    }

    #[test]
    fn two_people_walking_at_each_other_pass_without_touching() {
        let model = SocialForce::default();
        let map = empty_map(vec![]);
        let mut a = Walker { position: Point2::new(2.0, 10.0), velocity: Vector2::zeros(), radius: 0.3, weight: 1.0 };
        let mut b = Walker { position: Point2::new(18.0, 10.05), velocity: Vector2::zeros(), radius: 0.3, weight: 1.0 };
        let mut closest = f64::MAX;
        for _ in 0..1000 {
            let da = desired_velocity(a.position, Point2::new(18.0, 10.0), 1.3);
            let db = desired_velocity(b.position, Point2::new(2.0, 10.0), 1.3);
            let fa = model.acceleration(&a, da, &[b], &map);
            let fb = model.acceleration(&b, db, &[a], &map);
            let (pa, va) = model.integrate(&a, fa, 1.3, 0.02);
            let (pb, vb) = model.integrate(&b, fb, 1.3, 0.02);
            a = Walker { position: pa, velocity: va, radius: 0.3, weight: 1.0 };
            b = Walker { position: pb, velocity: vb, radius: 0.3, weight: 1.0 };
            closest = closest.min((a.position - b.position).norm());
        }
        assert!(closest > 0.6, "two 0.3 m people came within {closest} m");
        assert!((a.position - Point2::new(18.0, 10.0)).norm() < 0.3);
    }
}
