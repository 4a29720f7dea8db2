//! The microphone array: what people said, where from and how loud. Who said it is the
//! world's truth, kept here for evaluators and traces; a robot hears only the words, the
//! direction of arrival and the loudness.

use crate::rng::{SimRng, Stream};
use stdx::angle::wrap;

/// Standard deviation of the direction of arrival, radians (4°, as a small circular array
/// estimates it in a quiet room).
pub const DOA_SIGMA: f64 = 4.0 * std::f64::consts::PI / 180.0;

/// Speech at 1 m, dB SPL: a conversational voice.
pub const VOICE_AT_1M: f64 = 60.0;

/// One heard line.
#[derive(Clone, Debug, PartialEq)]
pub struct Utterance {
    /// The physics step it was said on, and its time in seconds.
    pub step: u64,
    pub time: f64,
    /// The speaker's index and name: the truth.
    pub person: usize,
    pub speaker: String,
    pub text: String,
    /// Metres from the robot, and the bearing in the robot frame (radians, + = left): the
    /// truth.
    pub distance: f64,
    pub bearing: f64,
    /// The direction of arrival as the array estimates it, radians (+ = left).
    pub heard_bearing: f64,
    /// The sound pressure level at the microphone, dB SPL.
    pub loudness: f64,
}

/// What the array measures of a line said by `person` at `step`, `distance` metres away at
/// `bearing`: the direction of arrival and the loudness. Each person's voice is a little
/// louder or softer than [`VOICE_AT_1M`] (±3 dB), and speech falls 6 dB per doubling of the
/// distance (a point source in the open; nearer than 30 cm the array saturates).
pub fn measure(seed: u64, step: u64, person: usize, distance: f64, bearing: f64) -> (f64, f64) {
    let voice = VOICE_AT_1M + 3.0 * SimRng::new(seed, Stream::Microphone, person as u64).gaussian();
    let mut rng = SimRng::new(seed, Stream::Microphone, (step + 1).wrapping_mul(1_000_003).wrapping_add(person as u64));
    let heard_bearing = wrap(bearing + DOA_SIGMA * rng.gaussian());
    let loudness = voice - 20.0 * distance.max(0.3).log10() + 1.0 * rng.gaussian();
    (heard_bearing, loudness)
}
