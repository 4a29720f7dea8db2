//! `comfort_distance(person, angle) -> distance`: how close the robot may come to a person.
//!
//! Hall's personal-zone edge (1.2 m, ../shared/REFERENCE.md E.5) is where a stranger
//! should stop in front of someone. People tolerate a robot closer at their side and
//! closer still behind them (their personal space is egg-shaped, longer in front), so the
//! distance shrinks with the approach angle, to 0.8 m from behind — still well outside
//! the intimate zone (0.45 m). A learned, per-person model comes with issue 9.

use std::sync::Arc;

use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::kit::MotionKit;
use super::values::PersonKey;

use lang::catalog::{NodeSpec, PortSpec, PortType};

/// Estimates the distance at which a person is comfortable with the robot.
pub const COMFORT_DISTANCE: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional("person", PortType::Person, r#""""#, "whose comfort; \"\" = the nearest person in view"),
        PortSpec::optional(
            "angle",
            PortType::Angle,
            "0deg",
            "the approach direction relative to where the person faces; 0deg = from the front",
        ),
    ],
    output: Some(PortType::Distance),
    description: "Estimates how close the robot may come to a person: Hall's personal-zone edge (1.2 m) from the front, less from the side, 0.8 m from behind (a learned, per-person distance is planned, not built).\n\
        - SUCCESS in the same tick, binding the distance\n\
        - FAILURE when the person is not in view",
    example: r#"comfort_distance(person: "Alice", angle: 30deg) -> comfort"#,
    ..NodeSpec::skill("comfort_distance")
};

/// Hall's personal-zone edge: the distance to stop at in front of a person.
pub const PERSONAL_ZONE_EDGE: f64 = 1.2;
/// The distance from directly behind.
const BEHIND: f64 = 0.8;

/// The comfortable distance when approaching from `angle` relative to where the person
/// faces (0 = from the front, ±π = from behind).
pub fn comfortable_distance(angle: f64) -> f64 {
    let front = (1.0 + angle.cos()) / 2.0; // 1 in front, ½ at the side, 0 behind
    BEHIND + (PERSONAL_ZONE_EDGE - BEHIND) * front.sqrt()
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
        let seen = self.kit.people();
        if key.find(&seen).is_none() {
            ctx.explain_failure(format!("{} is not in view", key.label()));
            return Ok(Status::Failure);
        }
        ctx.set_output(comfortable_distance(angle).into());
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
