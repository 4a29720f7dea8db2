//! Where a person in a room is going (issue 21): `hmm.rs`, the hidden Markov model that
//! `estimate_goal` will use, with the intentions as hidden states and the person's track
//! as observations.

pub mod hmm;
