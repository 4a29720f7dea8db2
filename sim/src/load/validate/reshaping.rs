//! The `reshaping:` block: the parameters of the model of `reshapable` people, each with
//! its default (`scenario::Reshaping::default`), degrees turned to radians.

use super::{field_name, Cx};
use crate::load::file::ReshapingFile;
use crate::load::locate::FieldPath;
use crate::scenario::Reshaping;

/// The widest individual spread taken: at 1, one person in forty is more than seven times
/// as sensitive as the median; beyond it the model's rates mean little.
const MAX_INDIVIDUAL_SPREAD: f64 = 1.0;

impl Cx {
    pub(super) fn reshaping(&mut self, path: &FieldPath, file: ReshapingFile) -> Reshaping {
        let d = Reshaping::default();
        let key = |name: &'static str| path.key(name);
        let approach_speed = self.positive(&key("approach_speed"), file.approach_speed, d.approach_speed);
        let mut startle_speed = self.positive(&key("startle_speed"), file.startle_speed, d.startle_speed);
        if startle_speed <= approach_speed {
            let at = if file.startle_speed.is_some() { key("startle_speed") } else { key("approach_speed") };
            self.problem(
                &at,
                format!(
                    "a robot that startles (faster than {startle_speed} m/s) must be faster than one that \
                     approaches (at most {approach_speed} m/s)"
                ),
                Some("`startle_speed` must be greater than `approach_speed`".into()),
            );
            startle_speed = approach_speed * 2.0;
        }
        let share = self.positive(&key("curious_speed_share"), file.curious_speed_share, d.curious_speed_share);
        let curious_speed_share = if share > 1.0 {
            self.problem(
                &key("curious_speed_share"),
                format!("`curious_speed_share` is a share of their speed, at most 1, found {share}"),
                Some("curious people slow down: 0.5 walks at half their speed".into()),
            );
            d.curious_speed_share
        } else {
            share
        };
        let spread = self.non_negative(&key("individual_spread"), file.individual_spread, d.individual_spread);
        let individual_spread = if spread > MAX_INDIVIDUAL_SPREAD {
            self.problem(
                &key("individual_spread"),
                format!("`{}` is too large: {spread}", field_name(&key("individual_spread"))),
                Some(format!("at most {MAX_INDIVIDUAL_SPREAD}; 0.3 is the default")),
            );
            d.individual_spread
        } else {
            spread
        };
        Reshaping {
            approach_speed,
            approach_angle: self.angle(
                &key("approach_angle"),
                file.approach_angle,
                d.approach_angle.to_degrees().round(),
                Some((0.0, 180.0)),
            ),
            notice_distance: self.positive(&key("notice_distance"), file.notice_distance, d.notice_distance),
            view_angle: self.angle(
                &key("view_angle"),
                file.view_angle,
                d.view_angle.to_degrees().round(),
                Some((0.0, 180.0)),
            ),
            curiosity_rate: self.positive(&key("curiosity_rate"), file.curiosity_rate, d.curiosity_rate),
            curiosity_decay: self.non_negative(&key("curiosity_decay"), file.curiosity_decay, d.curiosity_decay),
            startle_speed,
            startle_rate: self.non_negative(&key("startle_rate"), file.startle_rate, d.startle_rate),
            curious_distance: self.positive(&key("curious_distance"), file.curious_distance, d.curious_distance),
            curious_speed_share,
            intimate_distance: self.positive(&key("intimate_distance"), file.intimate_distance, d.intimate_distance),
            trust_time: self.positive(&key("trust_time"), file.trust_time, d.trust_time),
            follow_distance: self.positive(&key("follow_distance"), file.follow_distance, d.follow_distance),
            settle_time: self.positive(&key("settle_time"), file.settle_time, d.settle_time),
            forget_time: self.positive(&key("forget_time"), file.forget_time, d.forget_time),
            individual_spread,
        }
    }
}
