//! The egocentric depth grid: a square of cells ahead of the robot, each holding the height
//! of what stands there (0 for free floor).
//!
//! The robot sits at the middle of the grid's back edge, looking along its rows: row 0 is
//! nearest, column 0 is on the robot's right. Occupancy is `height > 0`; the heights tell
//! a table from a wall from a person, which a contact-anticipation model can use.

use crate::geometry::{closest_on_segment, Point2, Pose, Vector2};
use crate::map::StaticMap;
use crate::rng::{SimRng, Stream};
use crate::scenario::GridSpec;
use crate::state::PersonState;

fn distance_to_segment(p: Point2<f64>, a: Point2<f64>, b: Point2<f64>) -> f64 {
    (p - closest_on_segment(p, a, b)).norm()
}

/// One grid, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct LocalGrid {
    pub cells: usize,
    pub resolution: f64,
    /// Metres of height per cell.
    pub heights: Vec<f32>,
}

impl LocalGrid {
    /// The height at row (ahead) and column (from the right).
    pub fn at(&self, row: usize, col: usize) -> f32 {
        self.heights.get(row * self.cells + col).copied().unwrap_or(0.0)
    }

    /// The robot-frame point (x ahead, y left) at a cell's centre.
    pub fn cell_center(&self, row: usize, col: usize) -> Vector2<f64> {
        let half = self.cells as f64 * self.resolution / 2.0;
        Vector2::new((row as f64 + 0.5) * self.resolution, half - (col as f64 + 0.5) * self.resolution)
    }
}

/// How high a reaching arm is seen, as a share of the person's height (about the
/// shoulder's: REFERENCE's body proportions put it at 0.82).
const REACH_HEIGHT: f64 = 0.8;
/// How high the robot's own arm is, metres: it lies in one plane, above the base.
pub const ARM_HEIGHT: f64 = 0.9;
/// Half the width a reaching arm or the robot's arm shows, metres.
const LIMB_HALF_WIDTH: f64 = 0.04;

/// Another robot as the sensors of one robot meet it: a disc standing `height` tall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotBlock {
    pub centre: Point2<f64>,
    pub radius: f64,
    pub height: f64,
}

/// Samples the grid ahead of `pose`. People count as tall as they are, and an arm they
/// reach out with shows from their body to their hand at shoulder height; the robot's own
/// arm (`arm`: its shoulder, joints and tip) shows at `ARM_HEIGHT`, as a depth camera on
/// the robot sees it; other robots (`robots`) stand as tall as they are. Anything outside
/// the map reads as wall.
#[allow(clippy::too_many_arguments, reason = "the world's parts a grid sees, each once")]
pub fn local_grid(
    map: &StaticMap,
    people: &[PersonState],
    hands: &[Point2<f64>],
    arm: &[Point2<f64>],
    robots: &[RobotBlock],
    spec: &GridSpec,
    pose: &Pose,
    seed: u64,
    step: u64,
) -> LocalGrid {
    let mut rng = SimRng::new(seed, Stream::Grid, step);
    let cells = spec.cells.max(1) as usize;
    let mut grid = LocalGrid { cells, resolution: spec.resolution, heights: vec![0.0; cells * cells] };
    let size = map.size();
    let reach = cells as f64 * spec.resolution * 1.5;
    let near: Vec<(&PersonState, Point2<f64>)> = people
        .iter()
        .zip(hands)
        .filter(|(p, _)| p.present() && (p.position - pose.position).norm() < reach + p.radius + 1.0)
        .map(|(p, hand)| (p, *hand))
        .collect();
    for row in 0..cells {
        for col in 0..cells {
            let world = pose.to_world(grid.cell_center(row, col));
            let mut height = if world.x < 0.0 || world.y < 0.0 || world.x > size.x || world.y > size.y {
                crate::map::WALL_HEIGHT
            } else {
                map.height_at(world)
            };
            for (person, hand) in &near {
                if (person.position - world).norm() <= person.radius {
                    height = height.max(person.height);
                } else if person.reach > 0.05 && distance_to_segment(world, person.position, *hand) <= LIMB_HALF_WIDTH {
                    height = height.max(person.height * REACH_HEIGHT);
                }
            }
            for robot in robots {
                if (robot.centre - world).norm() <= robot.radius {
                    height = height.max(robot.height);
                }
            }
            if arm.windows(2).any(|ends| distance_to_segment(world, ends[0], ends[1]) <= LIMB_HALF_WIDTH) {
                height = height.max(ARM_HEIGHT);
            }
            // Noise only where something stands: a depth camera does not see bumps in the floor.
            if height > 0.0 && spec.noise > 0.0 {
                height = (height + rng.normal(0.0, spec.noise)).max(0.01);
            }
            grid.heights[row * cells + col] = height as f32;
        }
    }
    grid
}
