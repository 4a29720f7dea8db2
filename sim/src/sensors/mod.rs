//! What the robot perceives.

pub mod camera;
pub mod grid;
pub mod joints;
pub mod microphone;
pub mod scan;
