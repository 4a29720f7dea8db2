//! Dialogue skills: what the robot says and hears.

pub mod say;
