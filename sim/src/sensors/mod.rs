//! What the robot perceives.

pub mod camera;
