//! Motion: how the robot gets from here to there (issue 5).
//!
//! Today the global-planning half, as pure code over its own grid type so that skills never
//! depend on the simulator (a seam converts `sim::map::OccupancyGrid` into a
//! [`costmap::StaticGrid`]):
//!
//! - [`costmap`]: a per-cell `u8` cost (Nav2's scale: 254 lethal, 253 inscribed, decaying
//!   below) built once from the static grid with inflation around obstacles, plus a social
//!   layer of Hall-zone costs around people that is cheap to update as they move.
//! - [`planner`]: A* over the costmap (8-connected, octile heuristic, no corner cutting),
//!   then a line-of-sight shortcut that keeps the clearance the grid path had.
//!
//! Replanning, the local planner and recovery come later in issue 5.

pub mod approach;
pub mod comfort_distance;
pub mod costmap;
pub mod go_home;
pub mod guide;
pub mod kit;
pub mod local;
pub mod metrics;
pub mod navigate;
pub mod navigator;
pub mod planner;
pub mod stop;
pub mod turn_to;
pub mod values;
pub mod wait_for_person;
