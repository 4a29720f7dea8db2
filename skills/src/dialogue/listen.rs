//! `listen(timeout, from) -> utterance` and `ask(question, timeout) -> answer`: what the
//! robot hears.
//!
//! The microphone is `Robot::heard_since`: words, a direction of arrival and a loudness.
//! The perception puts each line down to the track nearest its direction within earshot
//! as it is heard (`Perception::heard_since`), so `utterance.speaker` is that track's
//! person record, named only if its face has been recognised. `listen(from: visitor)`
//! keeps only the lines put down to that track (or, given a name, to the track of that
//! name). Every line is heard once: the skills of a run
//! share [`Ears`], which remembers the last line a `listen` or an `ask` took, so a line is
//! never the answer to two questions. A listener also takes a line said up to
//! [`BACKLOG`] before it started (a visitor often speaks as the robot turns to them, a tick
//! before the tree listens), as a speech recogniser's buffer would.

use std::sync::{Arc, Mutex};

use rhai::{Dynamic, Map};
use runtime::{Inputs, Skill, SkillContext, SkillError, Status, Time};

use crate::motion::kit::MotionKit;
use crate::motion::values::{person_record, PersonKey};
use crate::perception::{AttributedLine, TrackedPerson};
use crate::robot;
use stdx::speech::speaking_time;

use lang::catalog::{Field, NodeSpec, PortSpec, PortType};

/// Listens for someone to speak.
pub const LISTEN: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional("timeout", PortType::Duration, "10s", "how long to listen"),
        PortSpec::optional(
            "from",
            PortType::Person,
            r#""""#,
            "only listen to this person; \"\" = anyone within earshot",
        ),
    ],
    output: Some(PortType::Record("utterance")),
    output_fields: UTTERANCE_FIELDS,
    description: "Listens for someone to speak: a person within earshot in the simulator, or the user's typed line with `arbor run --interactive`.\n\
        - RUNNING until someone speaks\n\
        - SUCCESS with the utterance\n\
        - FAILURE after `timeout` of silence",
    example: "listen(timeout: 5s) -> utterance",
    ..NodeSpec::skill("listen")
};

/// Asks a question and waits for the answer.
pub const ASK: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("question", PortType::String, "what to ask"),
        PortSpec::optional("timeout", PortType::Duration, "10s", "how long to wait for an answer once asked"),
    ],
    output: Some(PortType::Record("utterance")),
    output_fields: UTTERANCE_FIELDS,
    description: "Asks a question, then listens for the answer of the person it talks to.\n\
        - RUNNING while asking and listening\n\
        - SUCCESS with the answer\n\
        - FAILURE after `timeout` without an answer",
    example: r#"ask(question: "What is your name?", timeout: 10s) -> answer"#,
    ..NodeSpec::skill("ask")
};

/// The fields of an utterance record, bound by `listen` and `ask`.
pub const UTTERANCE_FIELDS: &[Field] =
    &[("text", PortType::String, "what was said"), ("speaker", PortType::Person, "who said it")];

/// How long before listening started a line may have been said and still be heard, seconds.
pub const BACKLOG: f64 = 5.0;

/// What the dialogue skills of one run have heard already.
#[derive(Debug, Default)]
pub struct Ears {
    /// The time of the last line taken, seconds on the robot's clock.
    taken_until: Mutex<f64>,
}

impl Ears {
    pub fn new() -> Arc<Ears> {
        Arc::new(Ears { taken_until: Mutex::new(f64::NEG_INFINITY) })
    }

    /// The first line after `since` that nobody has taken, from someone `from` matches;
    /// taking it.
    fn take(&self, kit: &MotionKit, since: f64, from: &PersonKey) -> Option<AttributedLine> {
        let mut taken = self.taken_until.lock().unwrap_or_else(|p| p.into_inner());
        let after = since.max(*taken);
        let perception = kit.perception();
        let people = perception.people();
        let line = perception.heard_since(after).into_iter().find(|line| {
            from.0.is_empty()
                || (!line.speaker.is_empty()
                    && (line.speaker == from.0 || from.find(&people).is_some_and(|p| p.id == line.speaker)))
        })?;
        *taken = line.heard.time;
        Some(line)
    }
}

/// How far away a voice of `loudness` dB SPL is, metres, for a conversational voice: the
/// inverse of the 6 dB per doubling fall-off.
fn distance_by_loudness(loudness: f64) -> f64 {
    let metres = 10f64.powf((crate::robot::VOICE_AT_1M - loudness) / 20.0);
    if metres.is_finite() {
        metres.max(0.3)
    } else {
        1.0
    }
}

/// The utterance record: `{text, speaker}`, the speaker as a person record.
fn utterance(line: &AttributedLine, kit: &MotionKit) -> Dynamic {
    let pose = robot::lock(kit.robot()).pose();
    let speaker = match kit.perception().person(&line.speaker) {
        Some(person) => person,
        // heard but not tracked: where the array heard them from, as far as the voice says
        None => TrackedPerson::sensed_at(&pose, distance_by_loudness(line.heard.loudness), line.heard.bearing),
    };
    let mut map = Map::new();
    map.insert("text".into(), line.heard.text.clone().into());
    map.insert("speaker".into(), person_record(&speaker, &pose));
    map.into()
}

/// Listening: from when, until when, to whom.
struct Listening {
    kit: Arc<MotionKit>,
    ears: Arc<Ears>,
    since: f64,
    until: Time,
    from: PersonKey,
}

impl Listening {
    fn step(&self, ctx: &mut SkillContext) -> Status {
        if let Some(line) = self.ears.take(&self.kit, self.since, &self.from) {
            ctx.set_output(utterance(&line, &self.kit));
            return Status::Success;
        }
        if ctx.now() >= self.until {
            let who = if self.from.0.is_empty() { "nobody".to_owned() } else { self.from.label() };
            ctx.explain_failure(format!("{who} spoke"));
            return Status::Failure;
        }
        Status::Running
    }
}

fn after(now: Time, seconds: f64) -> Time {
    Time(now.0.saturating_add(Time::from_secs_f64(seconds.max(0.0)).0))
}

pub struct Listen {
    kit: Arc<MotionKit>,
    ears: Arc<Ears>,
    listening: Option<Listening>,
}

impl Listen {
    pub fn new(kit: Arc<MotionKit>, ears: Arc<Ears>) -> Listen {
        Listen { kit, ears, listening: None }
    }
}

impl Skill for Listen {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let timeout = inputs.float("timeout")?;
        let from = PersonKey::from_value(&inputs.get("from").cloned().unwrap_or_default()).map_err(SkillError::new)?;
        let now = robot::lock(self.kit.robot()).time();
        let listening = Listening {
            kit: Arc::clone(&self.kit),
            ears: Arc::clone(&self.ears),
            since: now - BACKLOG,
            until: after(ctx.now(), timeout),
            from,
        };
        let status = listening.step(ctx);
        self.listening = Some(listening);
        Ok(status)
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        match &self.listening {
            Some(listening) => Ok(listening.step(ctx)),
            None => Err(SkillError::new("listen was ticked before it started")),
        }
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {
        self.listening = None;
    }
}

pub struct Ask {
    kit: Arc<MotionKit>,
    ears: Arc<Ears>,
    listening: Option<Listening>,
}

impl Ask {
    pub fn new(kit: Arc<MotionKit>, ears: Arc<Ears>) -> Ask {
        Ask { kit, ears, listening: None }
    }
}

impl Skill for Ask {
    /// Says the question, then listens: the answer may start while the robot is still
    /// speaking, and the timeout counts from when it has finished.
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let question = inputs.string("question")?;
        let timeout = inputs.float("timeout")?;
        let now = robot::lock(self.kit.robot()).time();
        let listening = Listening {
            kit: Arc::clone(&self.kit),
            ears: Arc::clone(&self.ears),
            // what was said before the question is not its answer
            since: now,
            until: after(ctx.now(), speaking_time(&question) + timeout),
            from: PersonKey(String::new()),
        };
        ctx.say(question);
        self.listening = Some(listening);
        Ok(Status::Running)
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        match &self.listening {
            Some(listening) => Ok(listening.step(ctx)),
            None => Err(SkillError::new("ask was ticked before it started")),
        }
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {
        self.listening = None;
    }
}
