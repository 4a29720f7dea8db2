//! Helpers for the skills' tests that drive trees: a fake robot to drive.

#![allow(dead_code, reason = "each test file uses a different part of the helpers")]

pub mod fake_robot;
