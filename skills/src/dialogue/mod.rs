//! Dialogue skills: what the robot says and hears.

pub mod intent_data;
pub mod listen;
pub mod say;
