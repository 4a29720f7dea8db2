//! The arm watch: what `detect_perturbation` and `anticipate_contact` share in a run.
//!
//! Each time a skill asks, it catches up with the robot: every joint state the arm's
//! driver buffered since the last time goes through the labeller (the dynamics model's
//! surprise at each step), and when a frame's time has come (the network's
//! [`FRAME_HZ`]) the depth grid and the arm's latest state and action go through the
//! anticipation network, whose memory carries on from frame to frame. It reads only the
//! robot's own sensors, through `Robot`.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

use super::anticipation::{grid_cells, AnticipationModel, Memory, GRID, HORIZON, STATE_ACTION};
use super::labels::{Labeller, Step};
use crate::robot::{self, ArmCommand, ArmSensing, SharedRobot};

/// Depth frames a second the network was trained at.
pub const FRAME_HZ: f64 = 10.0;
/// How much of the surprise's past is kept, seconds.
const KEPT: f64 = 5.0;

/// One step's surprise, and the joint that departed most from the prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surprise {
    pub time: f64,
    pub score: f64,
    pub pushed: bool,
    /// The outermost joint whose own departure passes its share of the threshold: a push
    /// on a link shows in its joint and every joint before it.
    pub link: usize,
}

struct State {
    last: Option<ArmSensing>,
    surprises: VecDeque<Surprise>,
    memory: Option<Memory>,
    next_frame: f64,
    risk: Option<(f64, [f32; HORIZON])>,
    seed: u64,
    /// Arm commands given through the watch so far.
    commands: u64,
}

/// The watch over one robot's arm.
pub struct ArmWatch {
    robot: SharedRobot,
    labeller: Result<Arc<Labeller>, String>,
    network: Result<Arc<AnticipationModel>, String>,
    state: Mutex<State>,
}

impl ArmWatch {
    /// A watch with the shipped models.
    pub fn new(robot: SharedRobot) -> Arc<ArmWatch> {
        ArmWatch::with_models(robot, super::shipped_labeller(), super::shipped_anticipation())
    }

    pub fn with_models(
        robot: SharedRobot,
        labeller: Result<Arc<Labeller>, String>,
        network: Result<Arc<AnticipationModel>, String>,
    ) -> Arc<ArmWatch> {
        Arc::new(ArmWatch {
            robot,
            labeller,
            network,
            state: Mutex::new(State {
                last: None,
                surprises: VecDeque::new(),
                memory: None,
                next_frame: 0.0,
                risk: None,
                seed: 1,
                commands: 0,
            }),
        })
    }

    pub fn robot(&self) -> &SharedRobot {
        &self.robot
    }

    /// Tells the arm what to do; the command's number, for [`ArmWatch::hold_unless_newer`].
    pub fn command(&self, command: ArmCommand) -> u64 {
        let mut state = self.state.lock().unwrap_or_else(|p| p.into_inner());
        state.commands += 1;
        robot::lock(&self.robot).command_arm(command);
        state.commands
    }

    /// Holds the arm where it is, unless a command newer than `number` was given since:
    /// a skill halted after another took the arm over leaves the newer command alone.
    pub fn hold_unless_newer(&self, number: u64) {
        let state = self.state.lock().unwrap_or_else(|p| p.into_inner());
        if state.commands == number {
            robot::lock(&self.robot).command_arm(ArmCommand::Hold);
        }
    }

    /// Catches up with the robot: labels the buffered joint states, and runs the network
    /// on a frame when one is due. Fails for a robot without an arm or a damaged model.
    pub fn update(&self) -> Result<(), String> {
        let labeller = self.labeller.as_ref().map_err(String::clone)?;
        let network = self.network.as_ref().map_err(String::clone)?;
        let mut state = self.state.lock().unwrap_or_else(|p| p.into_inner());
        let (readings, grid, now) = {
            let robot = robot::lock(&self.robot);
            let since = state.last.as_ref().map_or(f64::NEG_INFINITY, |last| last.time);
            let readings = robot.arm_since(since);
            if readings.is_empty() && state.last.is_none() {
                return Err("the robot has no arm".into());
            }
            let now = robot.time();
            let grid = if now + 1e-9 >= state.next_frame { robot.depth_grid() } else { None };
            (readings, grid, now)
        };
        self.label(&mut state, labeller, readings)?;
        if let (Some(grid), Some(last)) = (grid, state.last.clone()) {
            if grid.cells != GRID {
                return Err(format!("the depth grid has {} cells a side; the network reads {GRID}", grid.cells));
            }
            if last.angles.len() * 4 != STATE_ACTION {
                return Err(format!(
                    "the network was trained on an arm of {} joints; this one has {}",
                    STATE_ACTION / 4,
                    last.angles.len()
                ));
            }
            let cells = grid_cells(&grid.heights);
            let state_action = state_action(&last);
            if state.memory.is_none() {
                state.memory = Some(network.memory().map_err(|e| e.to_string())?);
            }
            if let Some(memory) = state.memory.as_mut() {
                let p = network.step(memory, &cells, &state_action).map_err(|e| e.to_string())?;
                state.risk = Some((now, p));
            }
            // the next frame a period on, or now if the tree fell behind
            state.next_frame = (state.next_frame + 1.0 / FRAME_HZ).max(now + 1.0 / FRAME_HZ * 0.5);
        }
        Ok(())
    }

    fn label(&self, state: &mut State, labeller: &Labeller, readings: Vec<ArmSensing>) -> Result<(), String> {
        let mut chain: Vec<ArmSensing> = state.last.take().into_iter().chain(readings).collect();
        if chain.len() >= 2 {
            let rows: Vec<(Vec<f32>, Vec<f32>, Vec<f32>)> = chain
                .windows(2)
                .map(|pair| (joint_state(&pair[0]), commands(&pair[1]), joint_state(&pair[1])))
                .collect();
            let steps: Vec<Step<'_>> = rows.iter().map(|(state, action, next)| Step { state, action, next }).collect();
            state.seed = state.seed.wrapping_add(1);
            let predictions =
                super::labels::predictions(&labeller.model, &steps, state.seed).map_err(|e| e.to_string())?;
            for ((p, step), pair) in predictions.iter().zip(&steps).zip(chain.windows(2)) {
                let score = p.surprise(step.next, &labeller.floor);
                let joints = pair[1].angles.len();
                // each joint's own share: its angle, velocity and torque
                let share = |j: usize| -> f64 {
                    [j, joints + j, 2 * joints + j]
                        .iter()
                        .filter_map(|&c| {
                            Some((step.next.get(c)?, p.mean.get(c)?, p.variance.get(c)?, labeller.floor.get(c)?))
                        })
                        .map(|(s, m, v, f)| f64::from((s - m).powi(2)) / f64::from(v + f).max(1e-12))
                        .sum()
                };
                let part = labeller.threshold / 3.0;
                let link = (0..joints).rev().find(|&j| share(j) > part).unwrap_or(0);
                state.surprises.push_back(Surprise {
                    time: pair[1].time,
                    score,
                    pushed: score > labeller.threshold,
                    link,
                });
            }
        }
        state.last = chain.pop();
        let newest = state.surprises.back().map_or(0.0, |s| s.time);
        while state.surprises.front().is_some_and(|s| s.time < newest - KEPT) {
            state.surprises.pop_front();
        }
        Ok(())
    }

    /// The latest step's surprise, and since when the arm has been pushed without a break
    /// (the first of the latest run of pushed steps).
    pub fn perturbation(&self) -> Option<(Surprise, Option<f64>)> {
        let state = self.state.lock().unwrap_or_else(|p| p.into_inner());
        let latest = *state.surprises.back()?;
        let since = if latest.pushed {
            state.surprises.iter().rev().take_while(|s| s.pushed).last().map(|s| s.time)
        } else {
            None
        };
        Some((latest, since))
    }

    /// The network's latest frame: when, and the chance of a push 1 … 10 frames on.
    pub fn risk(&self) -> Option<(f64, [f32; HORIZON])> {
        self.state.lock().unwrap_or_else(|p| p.into_inner()).risk
    }

    /// The arm as last sensed.
    pub fn arm(&self) -> Option<ArmSensing> {
        self.state.lock().unwrap_or_else(|p| p.into_inner()).last.clone()
    }
}

/// The dynamics model's state: angles, velocities, torques.
fn joint_state(arm: &ArmSensing) -> Vec<f32> {
    arm.angles.iter().chain(&arm.velocities).chain(&arm.torques).map(|v| *v as f32).collect()
}

fn commands(arm: &ArmSensing) -> Vec<f32> {
    arm.commands.iter().map(|v| *v as f32).collect()
}

/// The network's state and action: the joint state and the commands.
fn state_action(arm: &ArmSensing) -> Vec<f32> {
    joint_state(arm).into_iter().chain(commands(arm)).collect()
}
