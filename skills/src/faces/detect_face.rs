//! `detect_face(min_confidence, max_distance) -> face`: the best face in the camera's
//! current frame, identified against the face database. A face that is recognised names
//! its track: from then on the person record of that track carries the name.

use std::sync::Arc;

use rhai::{Dynamic, Map};
use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::{identify, open_database, rounded, Identity};
use crate::motion::kit::MotionKit;
use crate::motion::values::person_record;
use crate::perception::{Perception, SeenFace, TrackedPerson};
use crate::robot::{self, Pose};

use lang::catalog::{Field, NodeSpec, PortSpec, PortType, Range};

/// Detects the most prominent face in the camera and identifies it.
pub const DETECT_FACE: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional(
            "min_confidence",
            PortType::Float,
            "0.5",
            "detections below this confidence are ignored",
        )
        .within(Range::Fraction),
        PortSpec::optional(
            "max_distance",
            PortType::Distance,
            "5.0m",
            "faces farther away are ignored (the short-range detector reaches 2 m, the full-range one 5 m)",
        ),
    ],
    output: Some(PortType::Record("face")),
    output_fields: FACE_FIELDS,
    description: "Looks for faces in the current camera frame and binds the most confident one (the nearest on a tie), identified against the face database.\n\
        - SUCCESS in the same tick when a face is in view, binding it\n\
        - FAILURE when none is (a face turned more than about 60 degrees away is not seen)",
    example: "detect_face() -> face",
    ..NodeSpec::skill("detect_face")
};

/// The fields of a face record, bound by `detect_face() -> face`.
pub const FACE_FIELDS: &[Field] = &[
    ("present", PortType::Bool, "true when a face was detected (always true on SUCCESS)"),
    ("known", PortType::Bool, "true when the face matches someone in the face database"),
    ("name", PortType::String, "the matched name, or \"\" when the face is unknown"),
    ("confidence", PortType::Float, "detection confidence, 0 to 1; falls with distance and angle"),
    ("distance", PortType::Distance, "distance from the camera to the face"),
    ("bearing", PortType::Angle, "direction from the robot's heading; positive = to its left"),
    ("person", PortType::Person, "the person the face belongs to"),
];

pub struct DetectFace {
    kit: Arc<MotionKit>,
}

impl DetectFace {
    pub fn new(kit: Arc<MotionKit>) -> DetectFace {
        DetectFace { kit }
    }
}

/// The most confident of `faces` with at least `min_confidence` and at most `max_distance`
/// away; the nearest of equally confident ones.
pub fn best_face(faces: &[SeenFace], min_confidence: f64, max_distance: f64) -> Option<&SeenFace> {
    faces
        .iter()
        .filter(|f| f.confidence >= min_confidence && f.distance <= max_distance)
        .min_by(|a, b| b.confidence.total_cmp(&a.confidence).then(a.distance.total_cmp(&b.distance)))
}

/// Names the face's track when `identity` knows the face, and returns the person record of
/// that track. A face no track holds (the tracker has not confirmed the body yet) gets a
/// record made from the face: where it is, facing the robot, with no id.
pub fn recognise_person(
    face: &SeenFace,
    identity: &Identity,
    perception: &Perception,
    pose: &Pose,
    now: f64,
) -> Dynamic {
    if identity.known() {
        perception.recognise(&face.track, &identity.name, f64::from(identity.similarity), now);
    }
    let person =
        perception.person(&face.track).unwrap_or_else(|| TrackedPerson::sensed_at(pose, face.distance, face.bearing));
    person_record(&person, pose)
}

/// The face record of FACE_FIELDS.
pub fn face_record(face: &SeenFace, identity: &Identity, person: Dynamic) -> Dynamic {
    let mut map = Map::new();
    map.insert("present".into(), true.into());
    map.insert("known".into(), identity.known().into());
    map.insert("name".into(), identity.name.clone().into());
    map.insert("confidence".into(), rounded(face.confidence));
    map.insert("distance".into(), rounded(face.distance));
    map.insert("bearing".into(), rounded(face.bearing));
    map.insert("person".into(), person);
    map.into()
}

impl Skill for DetectFace {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let min_confidence = inputs.float("min_confidence")?;
        let max_distance = inputs.float("max_distance")?;
        if !min_confidence.is_finite() {
            return Err(SkillError::new(format!("`min_confidence` should be a number, found {min_confidence}")));
        }
        if max_distance.is_nan() || max_distance <= 0.0 {
            return Err(SkillError::new(format!("`max_distance` should be a distance above 0, found {max_distance}")));
        }
        let faces = self.kit.faces();
        let (pose, now, database) = {
            let robot = robot::lock(self.kit.robot());
            (robot.pose(), robot.time(), robot.face_database())
        };
        let Some(face) = best_face(&faces, min_confidence, max_distance) else {
            ctx.explain_failure(if faces.is_empty() {
                "no face in view".to_owned()
            } else {
                format!("no face within {max_distance:.1} m with confidence {min_confidence:.2} or more")
            });
            return Ok(Status::Failure);
        };
        let db = open_database(database.as_deref())?;
        let identity = identify(db.as_ref(), &face.embedding);
        let person = recognise_person(face, &identity, self.kit.perception(), &pose, now);
        ctx.set_output(face_record(face, &identity, person));
        Ok(Status::Success)
    }

    fn on_running(&mut self, _ctx: &mut SkillContext) -> Result<Status, SkillError> {
        Err(SkillError::new("detect_face answers in the tick it starts; it was ticked again"))
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {}
}
