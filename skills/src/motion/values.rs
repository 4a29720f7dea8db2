//! The values motion skills take and give: places and people as a tree writes them, and
//! the person record `wait_for_person` binds ([`PERSON_FIELDS`]).

use nalgebra::Point2;
use rhai::{Dynamic, Map};

use crate::perception::TrackedPerson;
use crate::robot::{Place, Pose};

use lang::catalog::{Field, PortType};

/// The fields of a person record ([`PortType::Person`]), as `wait_for_person` binds it and
/// as `face.person` holds it.
pub const PERSON_FIELDS: &[Field] = &[
    ("id", PortType::String, "set when the track is born (after 3 detections, 0.2 s at 10 Hz): \"track_3\"; ids are never reused, and a person lost for longer than the tracker keeps a track (1 s in view, 2.5 s hidden or out of every sensor's view) comes back with a new one"),
    ("name", PortType::String, "\"\" until detect_face, identify_face or enrol recognises the track's face; then the name the face database gives, kept while the track lives (a later unknown result does not erase it), lost with the track"),
    ("known", PortType::Bool, "false until then, true once `name` is set"),
    ("similarity", PortType::Float, "0 until then; the recognition's cosine similarity (the unknown threshold is 0.5)"),
    ("identified_at", PortType::Float, "() until then; when the face was recognised, seconds on the robot's clock"),
    ("distance", PortType::Distance, "every frame: from the robot, estimated"),
    ("bearing", PortType::Angle, "every frame: from the robot's heading, estimated; positive = to its left"),
    ("position", PortType::List, "every frame: `[x, y]` in the world frame, metres, estimated (a few centimetres off)"),
    ("heading", PortType::Angle, "every frame: the direction of walking above 0.3 m/s, else the body's facing from the camera's keypoints, else the last estimate"),
    ("velocity", PortType::List, "every frame: `[vx, vy]` m/s, estimated by the tracker's Kalman filter"),
];

/// Where to go, resolved against the map.
#[derive(Debug, Clone, PartialEq)]
pub struct Destination {
    pub at: Point2<f64>,
    pub heading: Option<f64>,
    /// How the trace names it: `"cafe"` or `[12.00, 3.50]`.
    pub label: String,
}

fn number(value: &Dynamic) -> Option<f64> {
    value.as_float().ok().or_else(|| value.as_int().ok().map(|i| i as f64)).filter(|x| x.is_finite())
}

/// A place as a tree writes it: a name, a point `[x, y]` or a pose `#{x, y, heading}`.
pub fn destination(value: &Dynamic, places: &[Place]) -> Result<Destination, String> {
    if value.is_string() {
        let name = value.to_string();
        return find_place(&name, places)
            .map(|place| Destination { at: place.at, heading: place.heading, label: format!("{name:?}") })
            .ok_or_else(|| unknown_place(&name, places));
    }
    if let Some(array) = value.read_lock::<rhai::Array>() {
        return match array.as_slice() {
            [x, y] => match (number(x), number(y)) {
                (Some(x), Some(y)) => Ok(point(x, y, None)),
                _ => Err("a point should be two numbers, `[x, y]` in metres".to_owned()),
            },
            _ => Err(format!("a point should be `[x, y]`, found a list of {}", array.len())),
        };
    }
    if let Some(map) = value.read_lock::<Map>() {
        let x = map.get("x").and_then(number);
        let y = map.get("y").and_then(number);
        let heading = match map.get("heading") {
            None => None,
            Some(h) => Some(
                number(h).ok_or_else(|| format!("a pose's `heading` should be an angle, found {}", h.type_name()))?,
            ),
        };
        return match (x, y) {
            (Some(x), Some(y)) => Ok(point(x, y, heading)),
            _ => Err("a pose should have numbers `x` and `y` (and may have `heading`)".to_owned()),
        };
    }
    Err(format!("a place should be a name, `[x, y]` or `#{{x, y, heading}}`, found {}", value.type_name()))
}

fn point(x: f64, y: f64, heading: Option<f64>) -> Destination {
    Destination { at: Point2::new(x, y), heading, label: format!("[{x:.2}, {y:.2}]") }
}

/// A place by name: exactly, else ignoring case.
pub fn find_place<'a>(name: &str, places: &'a [Place]) -> Option<&'a Place> {
    places.iter().find(|p| p.name == name).or_else(|| places.iter().find(|p| p.name.eq_ignore_ascii_case(name)))
}

fn unknown_place(name: &str, places: &[Place]) -> String {
    let names: Vec<&str> = places.iter().map(|p| p.name.as_str()).collect();
    match lang::diag::did_you_mean(name, names.iter().copied()) {
        Some(close) => format!("this world has no place named {name:?}; did you mean {close:?}?"),
        None if names.is_empty() => format!("this world has no place named {name:?}; it has no places at all"),
        None => format!("this world has no place named {name:?}; its places are {}", names.join(", ")),
    }
}

/// Whom a skill means: a person record (by its `id`), or a name or id as text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PersonKey(pub String);

impl PersonKey {
    /// The person that `skill`'s required `person` input names.
    pub fn from_input(inputs: &runtime::Inputs, skill: &str) -> Result<PersonKey, runtime::SkillError> {
        let value =
            inputs.get("person").ok_or_else(|| runtime::SkillError::new(format!("`{skill}` has no input `person`")))?;
        PersonKey::from_value(value).map_err(runtime::SkillError::new)
    }

    pub fn from_value(value: &Dynamic) -> Result<PersonKey, String> {
        if value.is_string() {
            return Ok(PersonKey(value.to_string()));
        }
        if let Some(map) = value.read_lock::<Map>() {
            // a face record holds its person
            let record = map.get("person").and_then(|p| p.read_lock::<Map>().map(|m| m.clone()));
            let record = record.as_ref().unwrap_or(&map);
            if let Some(id) = record.get("id").filter(|id| id.is_string()) {
                return Ok(PersonKey(id.to_string()));
            }
            return Err("the person record has no `id`".to_owned());
        }
        Err(format!("a person should be a person record or a name, found {}", value.type_name()))
    }

    /// Whether `person` is the one meant: the same tracking id, or the same name ignoring
    /// case. `""` is the nearest person.
    pub fn matches(&self, person: &TrackedPerson) -> bool {
        person.id == self.0 || (!person.name.is_empty() && person.name.eq_ignore_ascii_case(&self.0))
    }

    /// The person meant, among those perceived (nearest first).
    pub fn find<'a>(&self, people: &'a [TrackedPerson]) -> Option<&'a TrackedPerson> {
        if self.0.is_empty() {
            return people.first();
        }
        people.iter().find(|p| self.matches(p))
    }

    /// How the trace names them.
    pub fn label(&self) -> String {
        if self.0.is_empty() {
            "the nearest person".to_owned()
        } else {
            format!("{:?}", self.0)
        }
    }
}

/// `x` to three decimals — the millimetre, the milliradian, a thousandth of a
/// probability: records are read by people in traces, and no sensor or model here is more
/// precise than that.
pub(crate) fn rounded(x: f64) -> Dynamic {
    ((x * 1000.0).round() / 1000.0).into()
}

/// The person record of PERSON_FIELDS, seen from `robot`.
pub fn person_record(person: &TrackedPerson, robot: &Pose) -> Dynamic {
    let offset = person.position - robot.position();
    let mut map = Map::new();
    map.insert("id".into(), person.id.clone().into());
    // a name only once a face skill has recognised the track's face
    map.insert("name".into(), person.name.clone().into());
    map.insert("known".into(), (!person.name.is_empty()).into());
    map.insert("similarity".into(), rounded(person.similarity));
    map.insert("identified_at".into(), person.identified_at.map_or(Dynamic::UNIT, rounded));
    map.insert("distance".into(), rounded(offset.norm()));
    map.insert("bearing".into(), rounded(stdx::angle::wrap(offset.y.atan2(offset.x) - robot.heading)));
    let position: rhai::Array = vec![rounded(person.position.x), rounded(person.position.y)];
    map.insert("position".into(), position.into());
    map.insert("heading".into(), rounded(person.heading));
    let velocity: rhai::Array = vec![rounded(person.velocity.x), rounded(person.velocity.y)];
    map.insert("velocity".into(), velocity.into());
    map.into()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn places() -> Vec<Place> {
        vec![Place { name: "cafe".into(), at: Point2::new(3.0, 4.0), heading: Some(1.0), radius: 0.5 }]
    }

    #[test]
    fn a_place_is_a_name_a_point_or_a_pose() {
        let cafe = destination(&Dynamic::from("Cafe"), &places()).unwrap();
        assert_eq!((cafe.at, cafe.heading), (Point2::new(3.0, 4.0), Some(1.0)));
        let array: rhai::Array = vec![Dynamic::from(1_i64), Dynamic::from(2.5)];
        assert_eq!(destination(&array.into(), &places()).unwrap().at, Point2::new(1.0, 2.5));
        let mut pose = Map::new();
        pose.insert("x".into(), 1.0.into());
        pose.insert("y".into(), 2.0.into());
        pose.insert("heading".into(), 0.5.into());
        assert_eq!(destination(&pose.into(), &places()).unwrap().heading, Some(0.5));
    }

    #[test]
    fn an_unknown_place_suggests_the_nearest_name() {
        let err = destination(&Dynamic::from("caffe"), &places()).unwrap_err();
        assert!(err.contains("did you mean \"cafe\""), "{err}");
        let bad: rhai::Array = vec![Dynamic::from(1_i64)];
        assert!(destination(&bad.into(), &places()).is_err());
        assert!(destination(&Dynamic::from(true), &places()).is_err());
    }
}
