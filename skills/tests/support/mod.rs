//! Helpers for the skills' tests: hand-drawn grids, and a fake robot to drive.

#![allow(dead_code, reason = "each test file uses a different part of the helpers")]

pub mod fake_robot;
pub mod grids;
