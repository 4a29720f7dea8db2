//! Contact with the arm (issue 19): the arm's learned dynamics, from which a push is told
//! apart by how far the sensed state departs from the predicted one (`dynamics.rs`); the
//! self-supervised labels that gives and how they compare with the truth (`labels.rs`);
//! and the network that sees a push coming in the depth grid (`anticipation.rs`).

pub mod anticipation;
pub mod dynamics;
pub mod labels;
