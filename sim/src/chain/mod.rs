//! The dynamics of a planar arm of revolute joints: what torques do to it, and what it
//! takes to move it.
//!
//! The arm lies in the floor plane (seen from above, so gravity does no work on it), each
//! link a uniform rod from its joint to the next. Issue 19's arm of three joints needs
//! real dynamics rather than a kinematic joint: a hand that pushes a link must change how
//! the arm moves and what its motors sense, so that a model which predicts the arm's next
//! state from its commands can tell the push apart.
//!
//! An articulated model written here, not rapier's multibody joints: the arm's links touch
//! people only as sensors (the world decides who pushes with what force), the motors'
//! torques must be explicit to be sensed, and a few lines of Newton–Euler give the exact
//! equations of motion for a chain this short. [`Chain::inverse`] is the recursive
//! Newton–Euler algorithm (joint torques for given accelerations); the mass matrix and the
//! velocity terms come from it, and [`Chain::accelerations`] solves the forward dynamics
//! `M(q) q̈ = τ + τ_ext − b(q, q̇)`. Angles are relative: joint `i`'s angle is link `i`'s
//! turn from link `i − 1` (the first from the arm's mount), positive to the left.
//! [`servo`] drives the joints by velocity commands within the motors' limits, [`babble`]
//! makes the random commands an arm learns its dynamics from.

pub mod babble;
pub mod servo;

use nalgebra::{DMatrix, DVector, Point2, Vector2};

/// One link: a uniform rod from its joint to the next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// Metres, joint to joint.
    pub length: f64,
    /// Kilograms.
    pub mass: f64,
}

impl Link {
    /// The rod's moment of inertia about its centre, kg·m².
    fn inertia(&self) -> f64 {
        self.mass * self.length * self.length / 12.0
    }
}

/// A force on the arm: `force` newtons at `along` metres from link `link`'s joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Push {
    pub link: usize,
    pub along: f64,
    pub force: Vector2<f64>,
}

/// A chain of links from a fixed mount, in the mount's frame (x along the mount's heading).
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    pub links: Vec<Link>,
}

impl Chain {
    pub fn new(links: Vec<Link>) -> Chain {
        Chain { links }
    }

    pub fn joints(&self) -> usize {
        self.links.len()
    }

    /// Each link's absolute angle: the sum of the joint angles up to it.
    fn absolute(&self, q: &[f64]) -> Vec<f64> {
        q.iter()
            .scan(0.0, |sum, angle| {
                *sum += angle;
                Some(*sum)
            })
            .collect()
    }

    /// Where each joint is and where the tip is: `joints() + 1` points, the mount first.
    pub fn points(&self, q: &[f64]) -> Vec<Point2<f64>> {
        let mut at = Point2::origin();
        let mut out = vec![at];
        for (link, theta) in self.links.iter().zip(self.absolute(q)) {
            at += Vector2::new(theta.cos(), theta.sin()) * link.length;
            out.push(at);
        }
        out
    }

    /// The joint torques that give the arm accelerations `qdd` at angles `q` and velocities
    /// `qd` (the recursive Newton–Euler algorithm, with the mount still).
    pub fn inverse(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        let n = self.joints();
        let theta = self.absolute(q);
        let (mut omega, mut alpha) = (0.0, 0.0);
        // each joint's linear acceleration, then each centre of mass's
        let mut joint_accel = Vector2::zeros();
        let mut com_accel = Vec::with_capacity(n);
        let mut alphas = Vec::with_capacity(n);
        for i in 0..n {
            omega += qd[i];
            alpha += qdd[i];
            let along = Vector2::new(theta[i].cos(), theta[i].sin());
            let across = Vector2::new(-along.y, along.x);
            let accel_at = |r: f64| joint_accel + across * (alpha * r) - along * (omega * omega * r);
            com_accel.push(accel_at(self.links[i].length / 2.0));
            joint_accel = accel_at(self.links[i].length);
            alphas.push(alpha);
        }
        // back from the tip: the force and torque each joint passes on to its link
        let mut torques = vec![0.0; n];
        let (mut force_next, mut torque_next) = (Vector2::zeros(), 0.0);
        for i in (0..n).rev() {
            let link = &self.links[i];
            let along = Vector2::new(theta[i].cos(), theta[i].sin());
            let inertial = com_accel[i] * link.mass;
            let force = inertial + force_next;
            let torque = link.inertia() * alphas[i]
                + cross(along * (link.length / 2.0), inertial)
                + cross(along * link.length, force_next)
                + torque_next;
            torques[i] = torque;
            (force_next, torque_next) = (force, torque);
        }
        torques
    }

    /// The mass matrix `M(q)`: column `j` is the torque for a unit acceleration of joint
    /// `j` alone, the arm at rest.
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let n = self.joints();
        let still = vec![0.0; n];
        let mut m = DMatrix::zeros(n, n);
        for j in 0..n {
            let mut unit = vec![0.0; n];
            unit[j] = 1.0;
            let column = self.inverse(q, &still, &unit);
            for i in 0..n {
                m[(i, j)] = column[i];
            }
        }
        m
    }

    /// The joint torques `pushes` put on the arm at angles `q`: each force's moment about
    /// every joint up to and including its link's.
    pub fn push_torques(&self, q: &[f64], pushes: &[Push]) -> Vec<f64> {
        let points = self.points(q);
        let theta = self.absolute(q);
        let mut torques = vec![0.0; self.joints()];
        for push in pushes.iter().filter(|p| p.link < self.joints()) {
            let along = Vector2::new(theta[push.link].cos(), theta[push.link].sin());
            let at = points[push.link] + along * push.along;
            for (j, torque) in torques.iter_mut().enumerate().take(push.link + 1) {
                *torque += cross(at - points[j], push.force);
            }
        }
        torques
    }

    /// The accelerations the joint torques `tau` and the `pushes` give the arm at angles `q`
    /// and velocities `qd`, or `None` when the mass matrix cannot be solved (links of no
    /// mass).
    pub fn accelerations(&self, q: &[f64], qd: &[f64], tau: &[f64], pushes: &[Push]) -> Option<Vec<f64>> {
        let n = self.joints();
        let bias = self.inverse(q, qd, &vec![0.0; n]);
        let external = self.push_torques(q, pushes);
        let rhs = DVector::from_iterator(n, (0..n).map(|i| tau[i] + external[i] - bias[i]));
        let solved = self.mass_matrix(q).cholesky()?.solve(&rhs);
        Some(solved.iter().copied().collect())
    }

    /// The kinetic energy at angles `q` and velocities `qd`, joules.
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        let v = DVector::from_column_slice(qd);
        0.5 * (v.transpose() * self.mass_matrix(q) * &v)[(0, 0)]
    }
}

/// The z component of the cross product of two plane vectors.
fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn three() -> Chain {
        Chain::new(vec![
            Link { length: 0.3, mass: 1.5 },
            Link { length: 0.25, mass: 1.0 },
            Link { length: 0.15, mass: 0.5 },
        ])
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn one_link_is_a_rod_turning_about_its_end() {
        let rod = Chain::new(vec![Link { length: 0.6, mass: 2.0 }]);
        let m = rod.mass_matrix(&[0.4]);
        assert!(close(m[(0, 0)], 2.0 * 0.36 / 3.0, 1e-12), "{m}");
        // spinning at a steady rate takes no torque
        assert!(close(rod.inverse(&[0.4], &[3.0], &[0.0])[0], 0.0, 1e-12));
    }

    #[test]
    fn two_links_have_the_textbook_mass_matrix() {
        let (l1, l2, m1, m2) = (0.4, 0.3, 2.0, 1.0);
        let arm = Chain::new(vec![Link { length: l1, mass: m1 }, Link { length: l2, mass: m2 }]);
        let q2: f64 = 0.7;
        let m = arm.mass_matrix(&[0.2, q2]);
        // uniform rods: I = m l² / 12 about the centre, centres at half length
        let (i1, i2, c1, c2) = (m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0, l1 / 2.0, l2 / 2.0);
        let m11 = i1 + i2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * q2.cos());
        let m12 = i2 + m2 * (c2 * c2 + l1 * c2 * q2.cos());
        let m22 = i2 + m2 * c2 * c2;
        assert!(close(m[(0, 0)], m11, 1e-12) && close(m[(0, 1)], m12, 1e-12), "{m}");
        assert!(close(m[(1, 0)], m12, 1e-12) && close(m[(1, 1)], m22, 1e-12), "{m}");
        // the velocity terms: h = −m2 l1 c2 sin q2
        let h = -m2 * l1 * c2 * q2.sin();
        let (qd1, qd2) = (1.3, -0.6);
        let bias = arm.inverse(&[0.2, q2], &[qd1, qd2], &[0.0, 0.0]);
        assert!(close(bias[0], h * qd2 * qd2 + 2.0 * h * qd1 * qd2, 1e-12), "{bias:?}");
        assert!(close(bias[1], -h * qd1 * qd1, 1e-12), "{bias:?}");
    }

    #[test]
    fn forward_dynamics_undo_the_inverse() {
        let arm = three();
        let (q, qd, qdd) = ([0.3, -0.8, 1.1], [0.5, 1.2, -2.0], [4.0, -3.0, 7.5]);
        let tau = arm.inverse(&q, &qd, &qdd);
        let back = arm.accelerations(&q, &qd, &tau, &[]).expect("solvable");
        for (a, b) in back.iter().zip(qdd) {
            assert!(close(*a, b, 1e-9), "{back:?}");
        }
    }

    #[test]
    fn a_free_arm_keeps_its_energy() {
        let arm = three();
        let (mut q, mut qd) = (vec![0.2, 0.9, -0.4], vec![2.0, -1.0, 3.0]);
        let start = arm.kinetic_energy(&q, &qd);
        let dt = 1e-4;
        for _ in 0..5000 {
            // midpoint: accurate enough that the drift is the model's, not the stepping's
            let a = arm.accelerations(&q, &qd, &[0.0; 3], &[]).expect("solvable");
            let qm: Vec<f64> = (0..3).map(|i| q[i] + qd[i] * dt / 2.0).collect();
            let qdm: Vec<f64> = (0..3).map(|i| qd[i] + a[i] * dt / 2.0).collect();
            let am = arm.accelerations(&qm, &qdm, &[0.0; 3], &[]).expect("solvable");
            for i in 0..3 {
                q[i] += qdm[i] * dt;
                qd[i] += am[i] * dt;
            }
        }
        let end = arm.kinetic_energy(&q, &qd);
        assert!(close(end, start, start * 1e-6), "{start} J became {end} J");
    }

    #[test]
    fn a_push_turns_every_joint_up_to_its_link() {
        let arm = three();
        let straight = [0.0; 3];
        // 10 N to the left at the middle of the second link, the arm straight ahead
        let push = Push { link: 1, along: 0.125, force: Vector2::new(0.0, 10.0) };
        let torques = arm.push_torques(&straight, &[push]);
        assert!(close(torques[0], 10.0 * (0.3 + 0.125), 1e-12), "{torques:?}");
        assert!(close(torques[1], 10.0 * 0.125, 1e-12), "{torques:?}");
        assert_eq!(torques[2], 0.0);
        // and the arm at rest starts to turn that way
        let a = arm.accelerations(&straight, &[0.0; 3], &[0.0; 3], &[push]).expect("solvable");
        assert!(a[0] > 0.0, "{a:?}");
    }

    #[test]
    fn the_tip_is_where_the_links_reach() {
        let arm = three();
        let points = arm.points(&[std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2, 0.0]);
        assert_eq!(points.len(), 4);
        assert!(close(points[3].x, 0.4, 1e-12) && close(points[3].y, 0.3, 1e-12), "{points:?}");
    }

    #[test]
    fn massless_links_cannot_be_solved() {
        let arm = Chain::new(vec![Link { length: 0.3, mass: 0.0 }]);
        assert_eq!(arm.accelerations(&[0.0], &[0.0], &[1.0], &[]), None);
    }
}
