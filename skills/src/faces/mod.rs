//! Face skills: who is in front of the robot, and the database of the people it knows.
//!
//! `detect_face` (`detect_face.rs`) binds the best face of the camera's frame,
//! `identify_face` (`identify_face.rs`) names a face again, and `enrol` (`enrol.rs`) adds
//! the face in front of the robot to the database (`db/`). What they share is here: the
//! "unknown" threshold and the comparison with the database.

pub mod db;
pub mod detect_face;
pub mod enrol;
pub mod identify_face;
pub mod profile;

use std::path::Path;

use runtime::SkillError;

use db::FaceDb;

/// A face whose best match in the database is less similar than this (cosine) is unknown.
///
/// Chosen on simulated camera frames (`tests/face_threshold.rs` in the root crate): an
/// impostor's cosine to a stored face is about N(0, 1/√128), so 0.5 is more than five
/// standard deviations above it; a person's own face within 3 m, turned up to 60 degrees
/// away, stays above about 0.68 (the most similar stranger measured: 0.43). `enrol` refuses
/// a face at least this similar to one known.
pub const UNKNOWN_BELOW: f32 = 0.5;

/// Who a face is, as the database says.
#[derive(Debug, Clone, PartialEq)]
pub struct Identity {
    /// The best match's name when its similarity is at least [`UNKNOWN_BELOW`], else "".
    pub name: String,
    /// Cosine similarity to the best match; 0 when nobody is known.
    pub similarity: f32,
}

impl Identity {
    pub fn known(&self) -> bool {
        !self.name.is_empty()
    }
}

/// Opens the robot's face database: `None` when the robot has none. A corrupt file is a
/// fault.
pub fn open_database(path: Option<&Path>) -> Result<Option<FaceDb>, SkillError> {
    match path {
        None => Ok(None),
        Some(path) => FaceDb::open(path).map(Some).map_err(|err| SkillError::new(err.to_string())),
    }
}

/// Identifies `embedding` against `db` (no database: nobody is known).
pub fn identify(db: Option<&FaceDb>, embedding: &[f32]) -> Identity {
    match db.and_then(|db| db.best_match(embedding)) {
        Some(best) if best.similarity >= UNKNOWN_BELOW => {
            Identity { name: best.name.to_owned(), similarity: best.similarity }
        }
        Some(best) => Identity { name: String::new(), similarity: best.similarity },
        None => Identity { name: String::new(), similarity: 0.0 },
    }
}

pub(crate) use crate::motion::values::rounded;
