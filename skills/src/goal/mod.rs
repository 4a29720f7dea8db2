//! Where a person in a room is going (issue 21): `hmm.rs`, a discrete hidden Markov
//! model; `observation.rs`, what it observes of a person's track (their grid cell and
//! heading sector as one symbol); `model.rs`, the intentions' blocks of phases trained and
//! joined into one model, read and written as safetensors; `estimate_goal.rs`, the skill
//! reading it; `detect_mood.rs`, the body-mood rule; `elastic.rs`, the elastic network over
//! the learned trajectories that `reshape_intention.rs` moves a robot by.

pub mod detect_mood;
pub mod elastic;
pub mod estimate_goal;
pub mod hmm;
pub mod model;
pub mod observation;
pub mod reshape_intention;

pub use estimate_goal::shipped;
