//! Contact with the arm (issue 19, in progress): the arm's learned dynamics, from which a
//! push is told apart by how far the sensed state departs from the predicted one.

pub mod dynamics;
