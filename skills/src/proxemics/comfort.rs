//! The shipped proxemics model answering "how close may the robot come to this person
//! from this side": the distance where the predicted discomfort reaches the middle of the
//! comfort band (0.5, between the 0.2 and 0.8 contours).

use std::collections::HashMap;
use std::f64::consts::FRAC_PI_2;
use std::sync::{Arc, Mutex, OnceLock};

use super::features;
use super::network::{crossing, ProxemicsError, ProxemicsNet};
use crate::faces::profile::Profile;

/// The weights `arbor train proxemics` writes.
const SHIPPED: &[u8] = include_bytes!("../../models/proxemics.safetensors");

/// The discomfort a comfortable stop aims at: the middle of the 0.2–0.8 band.
pub const BAND_MIDDLE: f64 = 0.5;
/// Hall's intimate zone ends here (m, ../shared/REFERENCE.md E.5).
pub const INTIMATE_EDGE: f64 = 0.45;
/// The nearest distance the model answers: the intimate zone's edge plus the 0.15 m a
/// stop may end short of its goal. Closer answers are raised to it, and say so.
pub const NEAREST: f64 = INTIMATE_EDGE + 0.15;
/// The folded angles, 0° to 90°, at which a person's distances are computed once.
const ANGLES: usize = 19;

/// A stop distance and how it was reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopDistance {
    pub distance: f64,
    /// Whether the model's answer was nearer than [`NEAREST`] and raised to it.
    pub raised: bool,
}

/// The learned model with each person's distances remembered.
pub struct ComfortModel {
    net: ProxemicsNet,
    /// The middle distance every 5° from 0° to 90°, per profile and side.
    tables: Mutex<HashMap<(Profile, bool), [f64; ANGLES]>>,
}

impl ComfortModel {
    pub fn from_bytes(bytes: &[u8]) -> Result<ComfortModel, ProxemicsError> {
        Ok(ComfortModel { net: ProxemicsNet::load_bytes(bytes)?, tables: Mutex::new(HashMap::new()) })
    }

    /// Which network answers, for traces: "LSTM".
    pub fn core_name(&self) -> &'static str {
        self.net.core_kind.name()
    }

    /// Where the robot should stop for `profile` approached from `angle` (radians,
    /// relative to where the person faces, positive from their left).
    pub fn stop_distance(&self, profile: &Profile, angle: f64) -> Result<StopDistance, ProxemicsError> {
        let (folded, from_left) = features::fold(angle);
        let table = self.table(profile, from_left)?;
        let at = folded / FRAC_PI_2 * (ANGLES - 1) as f64;
        let i = (at.floor() as usize).min(ANGLES - 2);
        let share = at - i as f64;
        let distance = table[i] + (table[i + 1] - table[i]) * share;
        Ok(if distance < NEAREST {
            StopDistance { distance: NEAREST, raised: true }
        } else {
            StopDistance { distance, raised: false }
        })
    }

    fn table(&self, profile: &Profile, from_left: bool) -> Result<[f64; ANGLES], ProxemicsError> {
        let key = (*profile, from_left);
        if let Some(table) = self.tables.lock().unwrap_or_else(|p| p.into_inner()).get(&key) {
            return Ok(*table);
        }
        let sign = if from_left { 1.0 } else { -1.0 };
        let queries: Vec<(Profile, f64)> =
            (0..ANGLES).map(|k| (*profile, sign * (k as f64 / (ANGLES - 1) as f64 * FRAC_PI_2).max(1e-9))).collect();
        let curves = self.net.curves(&queries)?;
        let mut table = [0.0; ANGLES];
        for (slot, curve) in table.iter_mut().zip(&curves) {
            // never uncomfortable on the grid: as near as the grid goes
            *slot = crossing(curve, BAND_MIDDLE).unwrap_or(features::grid_distance(features::POINTS - 1));
        }
        self.tables.lock().unwrap_or_else(|p| p.into_inner()).insert(key, table);
        Ok(table)
    }
}

/// The model shipped in `skills/models/proxemics.safetensors`, read once.
pub fn shipped() -> Result<Arc<ComfortModel>, String> {
    static MODEL: OnceLock<Result<Arc<ComfortModel>, String>> = OnceLock::new();
    MODEL
        .get_or_init(|| {
            ComfortModel::from_bytes(SHIPPED)
                .map(Arc::new)
                .map_err(|e| format!("the shipped proxemics model does not load: {e}"))
        })
        .clone()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::faces::profile::Hand;

    #[test]
    fn the_shipped_model_answers_between_the_intimate_zone_and_the_social_zone() {
        let model = shipped().unwrap();
        let nobody = Profile::default();
        for degrees in [0.0, 30.0, 90.0, 150.0, -45.0] {
            let d = model.stop_distance(&nobody, f64::to_radians(degrees)).unwrap().distance;
            assert!((NEAREST..=2.5).contains(&d), "{degrees}°: {d}");
        }
        // the left side is the right side with the writing hand swapped
        let right = Profile { writing_hand: Some(Hand::Right), ..Profile::default() };
        let left = Profile { writing_hand: Some(Hand::Left), ..Profile::default() };
        let a = model.stop_distance(&right, 0.6).unwrap();
        let b = model.stop_distance(&left, -0.6).unwrap();
        assert!((a.distance - b.distance).abs() < 1e-9);
    }
}
