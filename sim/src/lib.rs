//! The Arbor simulator: a deterministic world of places, walls and people for the robot
//! to act in.
//!
//! Its one job is physics and people, not trees: it never sees a `.tree` program or the
//! runtime. Every run is a pure function of the world file, the seed and the actions it
//! is given.
//!
//! What lands here, in issue 4: the world file (`world.yaml`: size, walls, named places,
//! the robot, people with their paths and what they say, the face database, the start
//! time), rapier2d physics at a fixed step, people walking with a social-force model, a
//! differential-drive robot, and the sensors — camera (face detections and body
//! keypoints), range scan and depth grid, contact, clock and microphone — plus rendering
//! runs to SVG or PNG.
