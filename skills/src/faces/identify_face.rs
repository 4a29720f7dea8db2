//! `identify_face(face) -> identity`: names a detected face again, from the camera's
//! current frame.
//!
//! A face record holds no embedding (FACE_FIELDS), so the face is found again in the
//! current frame by its person's track and compared with the face database. A face that
//! is recognised names its track.

use std::sync::Arc;

use rhai::Map;
use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::{identify, open_database, rounded};
use crate::motion::kit::MotionKit;
use crate::motion::values::PersonKey;
use crate::robot;

use lang::catalog::{Field, NodeSpec, PortSpec, PortType};

/// Identifies a detected face against the face database.
pub const IDENTIFY_FACE: NodeSpec = NodeSpec {
    inputs: &[PortSpec::required("face", PortType::Record("face"), "a face from detect_face")],
    output: Some(PortType::Record("identity")),
    output_fields: IDENTITY_FIELDS,
    description: "Identifies a face by the cosine similarity of its embedding to those in the face database, with an 'unknown' threshold calibrated on simulated data.\n\
        - SUCCESS in the same tick, binding the identity (known or not)\n\
        - FAILURE when the face is no longer in view",
    example: "sequence { detect_face() -> face  identify_face(face: face) -> identity }",
    ..NodeSpec::skill("identify_face")
};

/// The fields of an identity record, bound by `identify_face(…) -> identity`.
pub const IDENTITY_FIELDS: &[Field] = &[
    ("known", PortType::Bool, "true when the best match is above the unknown threshold"),
    ("name", PortType::String, "the best match's name, or \"\" when unknown"),
    ("similarity", PortType::Float, "cosine similarity to the best match, -1 to 1"),
];

pub struct IdentifyFace {
    kit: Arc<MotionKit>,
}

impl IdentifyFace {
    pub fn new(kit: Arc<MotionKit>) -> IdentifyFace {
        IdentifyFace { kit }
    }
}

impl Skill for IdentifyFace {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let value = inputs.get("face").ok_or_else(|| SkillError::new("`identify_face` has no input `face`"))?;
        let key = PersonKey::from_value(value).map_err(SkillError::new)?;
        let (faces, people) = (self.kit.faces(), self.kit.people());
        let (now, database) = {
            let robot = robot::lock(self.kit.robot());
            (robot.time(), robot.face_database())
        };
        // a name given as text is looked up among the people tracked
        let id = key.find(&people).map_or_else(|| key.0.clone(), |p| p.id.clone());
        let Some(face) = faces.iter().find(|f| !f.track.is_empty() && f.track == id) else {
            ctx.explain_failure(format!("the face of {} is no longer in view", key.label()));
            return Ok(Status::Failure);
        };
        let db = open_database(database.as_deref())?;
        let identity = identify(db.as_ref(), &face.embedding);
        if identity.known() {
            self.kit.perception().recognise(&face.track, &identity.name, f64::from(identity.similarity), now);
        }
        let mut map = Map::new();
        map.insert("known".into(), identity.known().into());
        map.insert("name".into(), identity.name.clone().into());
        map.insert("similarity".into(), rounded(f64::from(identity.similarity)));
        ctx.set_output(map.into());
        Ok(Status::Success)
    }

    fn on_running(&mut self, _ctx: &mut SkillContext) -> Result<Status, SkillError> {
        Err(SkillError::new("identify_face answers in the tick it starts; it was ticked again"))
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {}
}
