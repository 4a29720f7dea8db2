//! Helpers for the skills' tests: hand-drawn grids, a fake robot to drive, and visible skips
//! when a model is missing.

#![allow(dead_code, reason = "each test file uses a different part of the helpers")]

pub mod fake_robot;
pub mod grids;
pub mod models;
