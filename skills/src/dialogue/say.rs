//! `say(text, blocking)`: the robot speaks.
//!
//! Without a simulator there is no speaker to wait for, so speaking takes the time a
//! person needs to say the words: 150 words a minute (0.4 s a word), at least 0.4 s.

use runtime::{Inputs, Skill, SkillContext, SkillError, Status, Time};

use lang::catalog::{NodeSpec, PortSpec, PortType};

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

/// Seconds per spoken word.
const SECONDS_PER_WORD: f64 = 0.4;

#[derive(Debug, Default)]
pub struct Say {
    done_at: Time,
}

impl Say {
    pub fn new() -> Say {
        Say::default()
    }
}

/// How long `text` takes to say.
pub fn speaking_time(text: &str) -> f64 {
    text.split_whitespace().count().max(1) as f64 * SECONDS_PER_WORD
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speaking_takes_longer_for_more_words() {
        assert!((speaking_time("Hello!") - 0.4).abs() < 1e-9);
        assert!((speaking_time("The toilets are this way.") - 2.0).abs() < 1e-9);
        assert!((speaking_time("") - 0.4).abs() < 1e-9);
    }
}
