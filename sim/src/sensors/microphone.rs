//! The microphone: what people said, who said it and from where.

/// One heard line.
#[derive(Clone, Debug, PartialEq)]
pub struct Utterance {
    /// The physics step it was said on, and its time in seconds.
    pub step: u64,
    pub time: f64,
    /// The speaker's index and name.
    pub person: usize,
    pub speaker: String,
    pub text: String,
    /// Metres from the robot, and the bearing in the robot frame (radians, + = left).
    pub distance: f64,
    pub bearing: f64,
}
