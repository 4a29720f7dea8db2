//! A constant-velocity Kalman filter over `(x, y, vx, vy)`, one per tracked person.
//!
//! People are modelled as moving at constant velocity disturbed by white acceleration of
//! spectral density `q` (m²/s³): over `dt` the process noise per axis is
//! `q·[[dt³/3, dt²/2], [dt²/2, dt]]`, the continuous model discretised exactly, so the
//! filter behaves the same at any frame rate. Measurements are positions on the floor with
//! their own covariance (the camera's range and bearing noise, the laser fit's), so that a
//! track can take both sensors in turn.

use nalgebra::{Matrix2, Matrix2x4, Matrix4, Point2, Vector2, Vector4};

/// The measurement picks the position out of the state.
fn observation() -> Matrix2x4<f64> {
    Matrix2x4::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0)
}

/// The filter's state and covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantVelocity {
    /// `(x, y, vx, vy)`, metres and m/s.
    pub state: Vector4<f64>,
    pub covariance: Matrix4<f64>,
}

impl ConstantVelocity {
    /// A person first seen at `position` (with that measurement's covariance), velocity
    /// unknown: zero with variance `velocity_variance` per axis.
    pub fn new(position: Point2<f64>, position_covariance: &Matrix2<f64>, velocity_variance: f64) -> ConstantVelocity {
        let mut covariance = Matrix4::zeros();
        covariance.fixed_view_mut::<2, 2>(0, 0).copy_from(position_covariance);
        covariance[(2, 2)] = velocity_variance;
        covariance[(3, 3)] = velocity_variance;
        ConstantVelocity { state: Vector4::new(position.x, position.y, 0.0, 0.0), covariance }
    }

    /// The filter of a track whose state was written out as position, velocity and covariance.
    pub fn from_parts(position: Point2<f64>, velocity: Vector2<f64>, covariance: Matrix4<f64>) -> ConstantVelocity {
        ConstantVelocity { state: Vector4::new(position.x, position.y, velocity.x, velocity.y), covariance }
    }

    pub fn position(&self) -> Point2<f64> {
        Point2::new(self.state[0], self.state[1])
    }

    pub fn velocity(&self) -> Vector2<f64> {
        Vector2::new(self.state[2], self.state[3])
    }

    /// The position's 2 × 2 block of the covariance.
    pub fn position_covariance(&self) -> Matrix2<f64> {
        self.covariance.fixed_view::<2, 2>(0, 0).into_owned()
    }

    /// Moves the state `dt` seconds on at constant velocity, adding the white-acceleration
    /// noise of spectral density `acceleration_density`. A negative or non-finite `dt` does
    /// nothing: the filter never runs backwards.
    pub fn predict(&mut self, dt: f64, acceleration_density: f64) {
        if !(dt > 0.0 && dt.is_finite()) {
            return;
        }
        let mut transition = Matrix4::identity();
        transition[(0, 2)] = dt;
        transition[(1, 3)] = dt;
        let q = acceleration_density.max(0.0);
        let (position_term, cross_term, velocity_term) = (q * dt.powi(3) / 3.0, q * dt * dt / 2.0, q * dt);
        let mut process = Matrix4::zeros();
        for axis in 0..2 {
            process[(axis, axis)] = position_term;
            process[(axis, axis + 2)] = cross_term;
            process[(axis + 2, axis)] = cross_term;
            process[(axis + 2, axis + 2)] = velocity_term;
        }
        self.state = transition * self.state;
        self.covariance = transition * self.covariance * transition.transpose() + process;
        symmetrise(&mut self.covariance);
    }

    /// The measurement minus the predicted position.
    pub fn innovation(&self, measurement: &Point2<f64>) -> Vector2<f64> {
        measurement - self.position()
    }

    /// The innovation's covariance for a measurement of covariance `noise`.
    pub fn innovation_covariance(&self, noise: &Matrix2<f64>) -> Matrix2<f64> {
        self.position_covariance() + noise
    }

    /// The squared Mahalanobis distance of a measurement from the predicted position, for
    /// gating (χ² with 2 degrees of freedom). `None` when the innovation covariance is
    /// singular or anything is not finite.
    pub fn mahalanobis_squared(&self, measurement: &Point2<f64>, noise: &Matrix2<f64>) -> Option<f64> {
        let innovation = self.innovation(measurement);
        let inverse = self.innovation_covariance(noise).try_inverse()?;
        let distance = innovation.dot(&(inverse * innovation));
        (distance.is_finite() && distance >= 0.0).then_some(distance)
    }

    /// Takes a position measurement of covariance `noise`. Returns false, leaving the filter
    /// as it was, when the update would not be finite (a singular innovation covariance, a
    /// NaN measurement).
    pub fn update(&mut self, measurement: &Point2<f64>, noise: &Matrix2<f64>) -> bool {
        let h = observation();
        let Some(inverse) = self.innovation_covariance(noise).try_inverse() else {
            return false;
        };
        let gain = self.covariance * h.transpose() * inverse;
        let state = self.state + gain * self.innovation(measurement);
        // Joseph's form keeps the covariance symmetric and positive definite even when the
        // gain is slightly off from rounding.
        let keep = Matrix4::identity() - gain * h;
        let mut covariance = keep * self.covariance * keep.transpose() + gain * noise * gain.transpose();
        symmetrise(&mut covariance);
        if !(state.iter().all(|v| v.is_finite()) && covariance.iter().all(|v| v.is_finite())) {
            return false;
        }
        self.state = state;
        self.covariance = covariance;
        true
    }
}

fn symmetrise(matrix: &mut Matrix4<f64>) {
    *matrix = (*matrix + matrix.transpose()) * 0.5;
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Seeded normal noise (`rand_pcg`), so that the tests replay exactly.
    pub(crate) struct Noise(rand_pcg::Pcg64Mcg);

    impl Noise {
        pub(crate) fn new(seed: u64) -> Noise {
            Noise(rand::SeedableRng::seed_from_u64(seed))
        }

        pub(crate) fn gaussian(&mut self) -> f64 {
            rand_distr::Distribution::sample(&rand_distr::StandardNormal, &mut self.0)
        }
    }

    #[test]
    fn walking_person_velocity_is_estimated_within_centimetres_per_second() {
        // A second at 20 Hz of 1 cm noise, as the laser's arc fits give close by, for a
        // steady walker (little process noise). The error is the root mean square over 20
        // runs, so that one unlucky draw cannot decide.
        let (dt, sigma) = (0.05, 0.01);
        let noise_covariance = Matrix2::identity() * sigma * sigma;
        let velocity = Vector2::new(1.2, -0.4);
        let start = Point2::new(1.0, 2.0);
        let (mut velocity_error, mut position_error) = (0.0, 0.0);
        let runs = 20;
        for seed in 0..runs {
            let mut noise = Noise::new(seed);
            let mut filter = ConstantVelocity::new(start, &noise_covariance, 1.0);
            for step in 1..=20 {
                filter.predict(dt, 0.02);
                let truth = start + velocity * (step as f64 * dt);
                let measured = truth + Vector2::new(noise.gaussian(), noise.gaussian()) * sigma;
                assert!(filter.update(&measured, &noise_covariance));
            }
            velocity_error += (filter.velocity() - velocity).norm_squared();
            position_error += (filter.position() - (start + velocity)).norm_squared();
        }
        let velocity_rms = (velocity_error / runs as f64).sqrt();
        let position_rms = (position_error / runs as f64).sqrt();
        assert!(velocity_rms < 0.05, "velocity off by {velocity_rms:.3} m/s");
        assert!(position_rms < 0.02, "position off by {position_rms:.3} m");
    }

    #[test]
    fn covariance_grows_while_coasting() {
        let noise_covariance = Matrix2::identity() * 0.01;
        let mut filter = ConstantVelocity::new(Point2::new(0.0, 0.0), &noise_covariance, 0.25);
        let mut previous = filter.position_covariance().trace();
        for _ in 0..10 {
            filter.predict(0.1, 1.5);
            let now = filter.position_covariance().trace();
            assert!(now > previous);
            previous = now;
        }
        // An update shrinks it again.
        assert!(filter.update(&Point2::new(0.0, 0.0), &noise_covariance));
        assert!(filter.position_covariance().trace() < previous);
    }

    #[test]
    fn mahalanobis_distance_follows_the_covariance() {
        let noise_covariance = Matrix2::new(0.04, 0.0, 0.0, 0.01);
        let filter = ConstantVelocity::new(Point2::new(0.0, 0.0), &Matrix2::zeros(), 1.0);
        // 0.2 m along x is one standard deviation, along y two.
        let along_x = filter.mahalanobis_squared(&Point2::new(0.2, 0.0), &noise_covariance).unwrap();
        let along_y = filter.mahalanobis_squared(&Point2::new(0.0, 0.2), &noise_covariance).unwrap();
        assert!((along_x - 1.0).abs() < 1e-9);
        assert!((along_y - 4.0).abs() < 1e-9);
        assert_eq!(filter.innovation(&Point2::new(0.2, 0.1)), Vector2::new(0.2, 0.1));
    }

    #[test]
    fn bad_inputs_leave_the_filter_alone() {
        let noise_covariance = Matrix2::identity() * 0.01;
        let mut filter = ConstantVelocity::new(Point2::new(1.0, 1.0), &noise_covariance, 1.0);
        let before = filter;
        filter.predict(-0.1, 1.5);
        filter.predict(f64::NAN, 1.5);
        assert_eq!(filter, before);
        assert!(!filter.update(&Point2::new(f64::NAN, 0.0), &noise_covariance));
        assert!(!filter.update(&Point2::new(0.0, 0.0), &Matrix2::new(-0.01, 0.0, 0.0, -0.01)));
        assert_eq!(filter, before);
        assert_eq!(filter.mahalanobis_squared(&Point2::new(f64::INFINITY, 0.0), &noise_covariance), None);
    }
}
