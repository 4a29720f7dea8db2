//! Reading a passer-by's intention from their body: the nine interactions of the intention
//! research, the features a window of tracked keypoints becomes, and (later) the model
//! behind `predict_intention`.
//!
//! Everything here works on what the tracker gives a skill — a track's last camera frames
//! of COCO-18 keypoints in pixels, with missed joints as `[0, 0, 0]` — never on the
//! simulator's truth. Which interaction a person acts out is known only to the data
//! generator and the evaluators in the root crate, which label and score with it.

pub mod features;
pub mod model;
pub mod predict_intention;

/// What a person walking near the robot is about to do, as the robot sees it: "left" and
/// "right" are the robot's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Intention {
    /// Walks across in front of the robot, from its right to its left.
    CrossingLeft,
    /// Walks across in front of the robot, from its left to its right.
    CrossingRight,
    /// Walks up to the robot to interact.
    Meeting,
    /// Walks away from the robot.
    Leaving,
    /// Comes towards the robot and passes it on its left.
    AvoidingLeft,
    /// Comes towards the robot and passes it on its right.
    AvoidingRight,
    /// Comes towards a point beside the robot's left side.
    TowardsLeft,
    /// Comes towards a point beside the robot's right side.
    TowardsRight,
    /// Stands in front of the robot.
    Standing,
}

impl Intention {
    /// Every intention, in the model's class order.
    pub const ALL: [Intention; 9] = [
        Intention::CrossingLeft,
        Intention::CrossingRight,
        Intention::Meeting,
        Intention::Leaving,
        Intention::AvoidingLeft,
        Intention::AvoidingRight,
        Intention::TowardsLeft,
        Intention::TowardsRight,
        Intention::Standing,
    ];

    /// The label a tree sees, `intention.label`.
    pub fn label(self) -> &'static str {
        match self {
            Intention::CrossingLeft => "crossing_left",
            Intention::CrossingRight => "crossing_right",
            Intention::Meeting => "meeting",
            Intention::Leaving => "leaving",
            Intention::AvoidingLeft => "avoiding_left",
            Intention::AvoidingRight => "avoiding_right",
            Intention::TowardsLeft => "towards_left",
            Intention::TowardsRight => "towards_right",
            Intention::Standing => "standing",
        }
    }

    pub fn from_label(label: &str) -> Option<Intention> {
        Intention::ALL.into_iter().find(|i| i.label() == label)
    }

    /// The class index, the position in [`Intention::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// What the same walk is when the camera image is mirrored left to right: the left and
    /// right of each pair swap, the others stay. The training data is doubled with it.
    pub fn mirrored(self) -> Intention {
        match self {
            Intention::CrossingLeft => Intention::CrossingRight,
            Intention::CrossingRight => Intention::CrossingLeft,
            Intention::AvoidingLeft => Intention::AvoidingRight,
            Intention::AvoidingRight => Intention::AvoidingLeft,
            Intention::TowardsLeft => Intention::TowardsRight,
            Intention::TowardsRight => Intention::TowardsLeft,
            Intention::Meeting | Intention::Leaving | Intention::Standing => self,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Intention;

    #[test]
    fn labels_round_trip_in_class_order() {
        for (index, intention) in Intention::ALL.into_iter().enumerate() {
            assert_eq!(intention.index(), index);
            assert_eq!(Intention::from_label(intention.label()), Some(intention));
        }
        assert_eq!(Intention::from_label("crossing"), None);
    }

    #[test]
    fn mirroring_swaps_sides_and_twice_is_nothing() {
        assert_eq!(Intention::CrossingLeft.mirrored(), Intention::CrossingRight);
        assert_eq!(Intention::TowardsRight.mirrored(), Intention::TowardsLeft);
        assert_eq!(Intention::Meeting.mirrored(), Intention::Meeting);
        for intention in Intention::ALL {
            assert_eq!(intention.mirrored().mirrored(), intention);
        }
    }
}
