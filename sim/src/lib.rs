//! The Arbor simulator: a deterministic world of places, walls and people for the robot
//! to act in.
//!
//! Its one job is physics and people, not trees: it never sees a `.tree` program or the
//! runtime. Every run is a pure function of the world file, the seed and the commands it
//! is given.
//!
//! - [`load`] reads a world file into a [`Scenario`] (SI units, defaults applied);
//! - [`World`] builds rapier2d physics from it and steps people and robot at a fixed rate;
//! - [`sensors`] turn the world into what the robot perceives;
//! - [`render`] draws a [`Recording`] of a run as SVG, PNG or ASCII.

pub mod chain;
pub mod geometry;
pub mod human;
pub mod load;
pub mod map;
pub mod physics;
pub mod record;
pub mod render;
pub mod rng;
pub mod robot;
pub mod scenario;
pub mod sensors;
pub mod state;
pub mod world;

pub use record::{Recording, RobotSample, Sample};
pub use scenario::Scenario;
pub use world::World;
