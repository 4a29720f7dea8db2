//! Where a person is comfortable with the robot: a learned proxemics model (issue 20).
//!
//! A study (simulated in the root crate's `proxemics_data.rs`) records how a person raises
//! a hand as a robot approaches; `kde.rs` smooths each person's raises from each angle into
//! a discomfort curve over distance; `network.rs` learns the curves from the distance, the
//! angle and the person's profile (`faces::profile`); `features.rs` is what the networks
//! read. `motion::comfort_distance` answers with the distance where the learned discomfort
//! is half.

pub mod comfort;
pub mod features;
pub mod kde;
pub mod network;
