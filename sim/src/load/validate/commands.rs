//! The checks of the scripted commands to the robot.

use super::{out_of_limits, Cx};
use crate::load::file::CommandFile;
use crate::load::locate::FieldPath;
use crate::scenario::{Command, TimedCommand};

impl Cx {
    pub(super) fn command(&mut self, path: &FieldPath, c: CommandFile) -> Option<TimedCommand> {
        let at = self.non_negative(&path.key("at"), Some(c.at), 0.0);
        let mut actions: Vec<(&'static str, Command)> = Vec::new();
        if let Some(drive) = c.drive {
            let p = path.key("drive");
            let v = self.number(&p.key("speed"), Some(drive.speed), 0.0);
            let w = self.number(&p.key("turn"), drive.turn, 0.0).to_radians();
            actions.push(("drive", Command::Drive { v, w }));
        }
        if let Some(stop) = c.stop {
            if !stop {
                self.problem(&path.key("stop"), "`stop: false` does nothing", Some("write `stop: true`".into()));
            }
            actions.push(("stop", Command::Stop));
        }
        let (min, max) = self.arm_limits;
        if let Some(angle) = c.arm_to {
            let angle = self.number(&path.key("arm_to"), Some(angle), 0.0);
            if !(min..=max).contains(&angle) {
                self.problem(&path.key("arm_to"), out_of_limits("`arm_to`", angle, min, max), None);
            }
            actions.push(("arm_to", Command::ArmTo { angles: vec![angle.clamp(min, max).to_radians()], pace: 1.0 }));
        }
        if let Some(rate) = c.arm_velocity {
            let rate = self.number(&path.key("arm_velocity"), Some(rate), 0.0);
            actions.push(("arm_velocity", Command::ArmVelocity(vec![rate.to_radians()])));
        }
        if let Some(sweep) = c.arm_sweep {
            let sweep = self.sweep(&path.key("arm_sweep"), sweep, min, max);
            actions.push(("arm_sweep", Command::ArmSweep(sweep)));
        }
        if let Some(babble) = c.arm_babble {
            if !babble {
                self.problem(
                    &path.key("arm_babble"),
                    "`arm_babble: false` does nothing",
                    Some("write `arm_babble: true`, or `arm_to` to hold the arm".into()),
                );
            }
            actions.push(("arm_babble", Command::ArmBabble));
        }
        if let Some(text) = c.say {
            if text.trim().is_empty() {
                self.problem(&path.key("say"), "the line is empty", None);
            }
            actions.push(("say", Command::Say(text)));
        }
        match actions.as_slice() {
            [] => {
                self.problem(
                    path,
                    "a command needs an action",
                    Some(
                        "give one of `drive`, `stop`, `arm_to`, `arm_velocity`, `arm_sweep`, `arm_babble`, `say`"
                            .into(),
                    ),
                );
                None
            }
            [_] => actions.pop().map(|(_, command)| TimedCommand { at, command }),
            [(first, _), (second, _), ..] => {
                self.key_problem(
                    &path.key(second),
                    format!("a command has one action, but this one has `{first}` and `{second}`"),
                    Some("write each action as its own command, with its own `at`".into()),
                );
                None
            }
        }
    }
}
