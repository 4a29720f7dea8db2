//! `anticipate_contact(horizon) -> risk`: the chance that a hand pushes the arm in each of
//! the next frames, from the depth grid and the arm's state (the shipped network of
//! `anticipation.rs`, through the run's [`ArmWatch`]).

use std::sync::Arc;

use rhai::{Array, Dynamic, Map};
use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::anticipation::HORIZON;
use super::watch::{ArmWatch, FRAME_HZ};
use crate::motion::values::rounded;

use lang::catalog::{Field, NodeSpec, PortSpec, PortType, Range};

/// A prediction counts from this probability, as the network was trained and measured.
pub const THRESHOLD: f64 = 0.5;

pub const ANTICIPATE_CONTACT: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional("horizon", PortType::Duration, "1s", "how far ahead to look: 0.1 s to 1 s").within(Range::NonNegative),
        PortSpec::optional("threshold", PortType::Float, "0.5", "the chance from which a step counts as a contact")
            .within(Range::Fraction),
    ],
    output: Some(PortType::Record("risk")),
    output_fields: RISK_FIELDS,
    description: "The chance that someone touches the arm in each of the next frames (10 a second), from the depth grid ahead of the robot and the arm's joints, with a network trained by `arbor train contact` on self-supervised labels. Tick it every tick: its memory follows the scene frame by frame.\n\
        - SUCCESS each tick with the risk (`max`, and `when` the first step past `threshold`)\n\
        - FAILURE when the robot has no arm or depth grid, or `horizon` is beyond what the network sees (1 s)\n\
        - halted: nothing to stop",
    example: "anticipate_contact(horizon: 1s) -> risk\ncheck risk.max < 0.5",
    ..NodeSpec::skill("anticipate_contact")
};

pub const RISK_FIELDS: &[Field] = &[
    ("p", PortType::List, "the chance of a touch 1, 2, … frames (0.1 s each) ahead, up to the horizon"),
    ("max", PortType::Float, "the largest of them, 0 to 1"),
    ("when", PortType::Duration, "how soon the first chance past the threshold is, or -1 when none is"),
];

pub struct AnticipateContact {
    watch: Arc<ArmWatch>,
    frames: usize,
    threshold: f64,
}

impl AnticipateContact {
    pub fn new(watch: Arc<ArmWatch>) -> AnticipateContact {
        AnticipateContact { watch, frames: HORIZON, threshold: THRESHOLD }
    }

    fn attempt(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        if let Err(why) = self.watch.update() {
            ctx.explain_failure(why);
            return Ok(Status::Failure);
        }
        // before the first frame, nothing is foreseen
        let p = self.watch.risk().map_or([0.0; HORIZON], |(_, p)| p);
        let seen = &p[..self.frames];
        let max = seen.iter().copied().fold(0.0f32, f32::max);
        let when =
            seen.iter().position(|q| f64::from(*q) >= self.threshold).map_or(-1.0, |k| (k + 1) as f64 / FRAME_HZ);
        let mut record = Map::new();
        record.insert("p".into(), seen.iter().map(|q| rounded(f64::from(*q))).collect::<Array>().into());
        record.insert("max".into(), rounded(f64::from(max)));
        record.insert("when".into(), Dynamic::from_float(when));
        ctx.set_output(record.into());
        Ok(Status::Success)
    }
}

impl Skill for AnticipateContact {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let horizon = inputs.float("horizon")?;
        let frames = (horizon * FRAME_HZ).round();
        if !(1.0..=HORIZON as f64).contains(&frames) {
            ctx.explain_failure(format!(
                "the horizon {horizon} s is outside what the network sees: 0.1 s to {:.0} s",
                HORIZON as f64 / FRAME_HZ
            ));
            return Ok(Status::Failure);
        }
        self.frames = frames as usize;
        self.threshold = inputs.float("threshold")?;
        self.attempt(ctx)
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.attempt(ctx)
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {}
}
