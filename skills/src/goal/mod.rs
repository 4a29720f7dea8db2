//! Where a person in a room is going (issue 21): `hmm.rs`, a discrete hidden Markov
//! model; `observation.rs`, what it observes of a person's track (their grid cell and
//! heading sector as one symbol); `model.rs`, the intentions' blocks of phases trained and
//! joined into one model, read and written as safetensors; `estimate_goal.rs`, the skill.

pub mod estimate_goal;
pub mod hmm;
pub mod model;
pub mod observation;

pub use estimate_goal::shipped;
