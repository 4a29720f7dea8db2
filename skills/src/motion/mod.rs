//! Motion: how the robot gets from here to there, as Nav2 does it, over the skills' own
//! types (a seam in the root crate converts `sim::map::OccupancyGrid` into a
//! [`costmap::StaticGrid`], so skills never depend on the simulator).
//!
//! - [`costmap`]: a per-cell `u8` cost (Nav2's scale: 254 lethal, 253 inscribed, decaying
//!   below) built once from the static grid with inflation around obstacles, plus a social
//!   layer of Hall-zone costs around people that is cheap to update as they move.
//! - [`planner`]: A* over the costmap (8-connected, octile heuristic, no corner cutting),
//!   then a line-of-sight shortcut that keeps the clearance the grid path had.
//! - [`local`]: the dynamic-window local planner that turns the path into (v, ω).
//! - [`navigator`]: replanning, the local planner, the progress checker and recoveries,
//!   arrival — what the drive skills share.
//! - one file per skill, and [`metrics`] for `arbor eval nav`.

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
