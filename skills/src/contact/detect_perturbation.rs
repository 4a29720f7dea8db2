//! `detect_perturbation() -> perturbation`: whether something pushes the arm now, from the
//! dynamics model's surprise at the joints' sensed states (the shipped labeller, through
//! the run's [`ArmWatch`]).

use std::sync::Arc;

use rhai::Map;
use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::watch::ArmWatch;
use crate::motion::values::rounded;

use lang::catalog::{Field, NodeSpec, PortSpec, PortType, Range};

pub const DETECT_PERTURBATION: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional(
        "lasting",
        PortType::Duration,
        "0.1s",
        "how long the arm must depart from the prediction to count as pushed: a hand's push lasts, a start or stop of the arm's own is over within a few steps",
    )
    .within(Range::NonNegative)],
    output: Some(PortType::Record("perturbation")),
    output_fields: PERTURBATION_FIELDS,
    description: "Whether something pushes the arm now: the arm's dynamics model, trained on its own babbling by `arbor train contact`, predicts each joint state from the last and its command (20 passes with dropout: a mean and a spread), and a sensed state further off than the spread and the sensors' noise explain is a push.\n\
        - SUCCESS while the arm has been pushed for `lasting` or longer, with the push\n\
        - FAILURE when it moves as predicted (the reason gives the score), or the robot has no arm\n\
        - halted: nothing to stop",
    example: "detect_perturbation() -> perturbation\nlog(\"pushed on link {perturbation.link}\")",
    ..NodeSpec::skill("detect_perturbation")
};

pub const PERTURBATION_FIELDS: &[Field] = &[
    (
        "score",
        PortType::Float,
        "the latest step's surprise: the squared departure over the predicted spread, summed over the joints",
    ),
    ("link", PortType::Int, "the link pushed, 0 at the shoulder: the outermost joint that departed"),
    ("since", PortType::Duration, "how long the push has lasted"),
];

pub struct DetectPerturbation {
    watch: Arc<ArmWatch>,
    lasting: f64,
}

impl DetectPerturbation {
    pub fn new(watch: Arc<ArmWatch>) -> DetectPerturbation {
        DetectPerturbation { watch, lasting: 0.1 }
    }

    fn attempt(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        if let Err(why) = self.watch.update() {
            ctx.explain_failure(why);
            return Ok(Status::Failure);
        }
        let Some((latest, since)) = self.watch.perturbation() else {
            ctx.explain_failure("no joint states yet");
            return Ok(Status::Failure);
        };
        match since.filter(|since| latest.time - since + 1e-9 >= self.lasting) {
            Some(since) => {
                let mut record = Map::new();
                record.insert("score".into(), rounded(latest.score));
                record.insert("link".into(), (latest.link as i64).into());
                record.insert("since".into(), rounded((latest.time - since).max(0.0)));
                ctx.set_output(record.into());
                Ok(Status::Success)
            }
            None => {
                ctx.explain_failure(format!("the arm moves as predicted (score {:.1})", latest.score));
                Ok(Status::Failure)
            }
        }
    }
}

impl Skill for DetectPerturbation {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.lasting = inputs.float("lasting")?;
        self.attempt(ctx)
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.attempt(ctx)
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {}
}
