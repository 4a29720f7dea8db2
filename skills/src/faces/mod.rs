//! Face skills: who is in front of the robot, and the database of the people it knows.

pub mod db;
