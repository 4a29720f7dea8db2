//! Where a person in a room is going (issue 21): `hmm.rs`, the hidden Markov model that
//! `estimate_goal` will use, with the intentions as hidden states; `observation.rs`, what
//! it observes of a person's track (their grid cell and heading sector as one symbol).

pub mod hmm;
pub mod observation;
