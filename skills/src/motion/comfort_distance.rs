//! `comfort_distance(person, angle, model) -> distance`: how close the robot may come to a
//! person.
//!
//! By default the learned proxemics model answers (`crate::proxemics`, issue 20): the
//! distance at which the discomfort it predicts for this person, from this side, is half
//! way through their comfort band. What it knows of the person comes from their profile
//! in the face database once a face skill has named them; unknown attributes (a stranger
//! has none) are answered as the model learned to answer them. `model: "formula"` gives
//! the fixed formula instead: Hall's personal-zone edge (1.2 m, ../shared/REFERENCE.md
//! E.5) in front, shrinking with the angle to 0.8 m behind. The trace says which answered.

use std::sync::Arc;

use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::kit::MotionKit;
use super::values::PersonKey;
use crate::faces::open_database;
use crate::faces::profile::Profile;
use crate::perception::TrackedPerson;
use crate::proxemics::comfort::{self, NEAREST};
use crate::robot;

use lang::catalog::{NodeSpec, PortSpec, PortType};

/// Estimates the distance at which a person is comfortable with the robot.
pub const COMFORT_DISTANCE: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional("person", PortType::Person, r#""""#, "whose comfort; \"\" = the nearest person in view"),
        PortSpec::optional(
            "angle",
            PortType::Angle,
            "0deg",
            "the approach direction relative to where the person faces; 0deg = from the front, positive from their left",
        ),
        PortSpec::optional(
            "model",
            PortType::String,
            r#""learned""#,
            "\"learned\" = the proxemics model with the person's profile; \"formula\" = Hall's 1.2 m shrinking to 0.8 m behind",
        ),
    ],
    output: Some(PortType::Distance),
    description: "Estimates how close the robot may come to a person: where the learned proxemics model, given the person's profile from the face database (unknown attributes allowed), predicts half of their discomfort; never nearer than 0.6 m. The trace says which model answered and what it knew.\n\
        - SUCCESS in the same tick, binding the distance\n\
        - FAILURE when the person is not in view",
    example: r#"comfort_distance(person: "Alice", angle: 30deg) -> comfort"#,
    ..NodeSpec::skill("comfort_distance")
};

/// Hall's personal-zone edge: the formula's distance in front of a person.
pub const PERSONAL_ZONE_EDGE: f64 = 1.2;
/// The formula's distance from directly behind.
const BEHIND: f64 = 0.8;

/// The fixed formula: the comfortable distance when approaching from `angle` relative to
/// where the person faces (0 = from the front, ±π = from behind), whoever they are.
pub fn comfortable_distance(angle: f64) -> f64 {
    let front = (1.0 + angle.cos()) / 2.0; // 1 in front, ½ at the side, 0 behind
    BEHIND + (PERSONAL_ZONE_EDGE - BEHIND) * front.sqrt()
}

/// Which model answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ComfortModelChoice {
    Learned,
    Formula,
}

impl ComfortModelChoice {
    pub fn parse(text: &str) -> Result<ComfortModelChoice, SkillError> {
        match text {
            "learned" => Ok(ComfortModelChoice::Learned),
            "formula" => Ok(ComfortModelChoice::Formula),
            other => Err(SkillError::new(format!("the comfort model is \"learned\" or \"formula\", not \"{other}\""))),
        }
    }
}

/// What the robot knows of `person`: their profile in the face database once they are
/// named, else nothing.
pub fn known_profile(kit: &MotionKit, person: &TrackedPerson) -> Result<Profile, SkillError> {
    if person.name.is_empty() {
        return Ok(Profile::default());
    }
    let path = robot::lock(kit.robot()).face_database();
    let db = open_database(path.as_deref())?;
    Ok(db.and_then(|db| db.get(&person.name).map(|e| *e.profile())).unwrap_or_default())
}

/// A comfortable distance for `profile` from `angle`, and the trace's words for it.
pub fn comfort_for(
    choice: ComfortModelChoice,
    profile: &Profile,
    angle: f64,
    who: &str,
) -> Result<(f64, String), SkillError> {
    match choice {
        ComfortModelChoice::Formula => {
            let d = comfortable_distance(angle);
            Ok((d, format!("{d:.2} m for {who} from the fixed formula ({:.0}° from their front)", angle.to_degrees())))
        }
        ComfortModelChoice::Learned => {
            let model = comfort::shipped().map_err(SkillError::new)?;
            let stop = model.stop_distance(profile, angle).map_err(|e| SkillError::new(e.to_string()))?;
            let known: Vec<&str> = profile.values().iter().filter(|(_, v)| v != "unknown").map(|(k, _)| *k).collect();
            let knew = if known.is_empty() {
                "nothing known of them".to_string()
            } else {
                format!("knowing {}", known.join(", "))
            };
            let raised = if stop.raised {
                format!("; raised to {NEAREST:.2} m, outside the intimate zone")
            } else {
                String::new()
            };
            Ok((
                stop.distance,
                format!(
                    "{:.2} m for {who} from the learned proxemics model ({}, {knew}; {:.0}° from their front){raised}",
                    stop.distance,
                    model.core_name(),
                    angle.to_degrees()
                ),
            ))
        }
    }
}

pub struct ComfortDistance {
    kit: Arc<MotionKit>,
}

impl ComfortDistance {
    pub fn new(kit: Arc<MotionKit>) -> ComfortDistance {
        ComfortDistance { kit }
    }
}

impl Skill for ComfortDistance {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let key = PersonKey::from_value(&inputs.get("person").cloned().unwrap_or_default()).map_err(SkillError::new)?;
        let angle = inputs.float("angle")?;
        let choice = ComfortModelChoice::parse(&inputs.string("model")?)?;
        let seen = self.kit.people();
        let Some(person) = key.find(&seen) else {
            ctx.explain_failure(format!("{} is not in view", key.label()));
            return Ok(Status::Failure);
        };
        let profile = known_profile(&self.kit, person)?;
        let (distance, said) = comfort_for(choice, &profile, angle, &key.label())?;
        ctx.log(said);
        ctx.set_output(distance.into());
        Ok(Status::Success)
    }

    fn on_running(&mut self, _ctx: &mut SkillContext) -> Result<Status, SkillError> {
        Ok(Status::Success)
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_front_is_the_personal_zone_edge_and_behind_is_closer() {
        assert!((comfortable_distance(0.0) - 1.2).abs() < 1e-9);
        let side = comfortable_distance(std::f64::consts::FRAC_PI_2);
        assert!(side > 0.9 && side < 1.2, "{side}");
        assert!((comfortable_distance(std::f64::consts::PI) - 0.8).abs() < 1e-9);
        assert_eq!(comfortable_distance(0.5), comfortable_distance(-0.5));
    }
}
