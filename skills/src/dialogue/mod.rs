//! Dialogue skills: what the robot says and hears.

pub mod classify_intent;
pub mod data_hygiene;
pub mod intent;
pub mod intent_data;
pub mod listen;
pub mod say;
