//! `say(text, blocking)`: the robot speaks.
//!
//! Without a simulator there is no speaker to wait for, so speaking takes the time a
//! person needs to say the words (`stdx::speech::speaking_time`).

use runtime::{Inputs, Skill, SkillContext, SkillError, Status, Time};

use lang::catalog::{NodeSpec, PortSpec, PortType};
use stdx::speech::speaking_time;

/// Says something.
pub const SAY: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("text", PortType::String, "what to say; `{expr}` interpolation is allowed"),
        PortSpec::optional(
            "blocking",
            PortType::Bool,
            "true",
            "wait until the sentence has been spoken; false = SUCCESS at once",
        ),
    ],
    description: "Says `text`: to the trace as a `say` line, and to stdout as `robot: …`.\n\
        - RUNNING while speaking (when `blocking`)\n\
        - SUCCESS once said\n\
        - halted: stops speaking",
    example: r#"say(text: "Hello! How can I help?")"#,
    ..NodeSpec::skill("say")
};

#[derive(Debug, Default)]
pub struct Say {
    done_at: Time,
}

impl Say {
    pub fn new() -> Say {
        Say::default()
    }
}

impl Skill for Say {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let text = inputs.string("text")?;
        let blocking = inputs.get("blocking").and_then(|b| b.as_bool().ok()).unwrap_or(true);
        self.done_at = Time(ctx.now().0.saturating_add(Time::from_secs_f64(speaking_time(&text)).0));
        ctx.say(text);
        if blocking {
            Ok(Status::Running)
        } else {
            Ok(Status::Success)
        }
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        Ok(if ctx.now() >= self.done_at { Status::Success } else { Status::Running })
    }

    /// Stops speaking: nothing more to do without a speaker.
    fn on_halted(&mut self, _ctx: &mut SkillContext) {}
}
