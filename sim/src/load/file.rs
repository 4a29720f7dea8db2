//! The world file as written: serde structs that mirror the YAML, units as the file has them.
//!
//! Every field the file may leave out is an `Option`, so that `validate` applies the
//! defaults in one place and can tell "left out" from "given"; lists are `Option`s too,
//! so that `people:` with nothing after it means no people rather than an error. Shapes that may take one of
//! two forms (`start: cafe` or `start: {at: [1, 2]}`) have a small visitor of their own
//! instead of `#[serde(untagged)]`, whose errors do not say what went wrong or where.
//! Behaviours and commands are flat structs with every field any kind may use; `validate`
//! checks which belong to the kind, so each mistake gets its own located message.

use serde::de::{self, value::MapAccessDeserializer, IgnoredAny, Visitor};
use serde::{Deserialize, Deserializer};
use std::fmt;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldFile {
    pub name: Option<String>,
    pub size: Xy,
    pub seed: Option<u64>,
    pub clock: Option<String>,
    pub physics_hz: Option<f64>,
    pub faces: Option<String>,
    pub walls: Option<Vec<WallFile>>,
    pub obstacles: Option<Vec<ObstacleFile>>,
    pub places: Option<Vec<PlaceFile>>,
    pub robot: Option<RobotFile>,
    /// Several robots, each named; not with `robot`.
    pub robots: Option<Vec<NamedRobotFile>>,
    pub people: Option<Vec<PersonFile>>,
    pub people_ignore_robot: Option<bool>,
    pub commands: Option<Vec<CommandFile>>,
    pub reshaping: Option<ReshapingFile>,
}

/// `reshaping:`: the parameters of the model of `reshapable` people, each optional.
/// Speeds in m/s, distances in metres, times in seconds, angles in degrees, rates per
/// second.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReshapingFile {
    pub approach_speed: Option<f64>,
    pub approach_angle: Option<f64>,
    pub notice_distance: Option<f64>,
    pub view_angle: Option<f64>,
    pub curiosity_rate: Option<f64>,
    pub curiosity_decay: Option<f64>,
    pub startle_speed: Option<f64>,
    pub startle_rate: Option<f64>,
    pub curious_distance: Option<f64>,
    pub curious_speed_share: Option<f64>,
    pub intimate_distance: Option<f64>,
    pub trust_time: Option<f64>,
    pub follow_distance: Option<f64>,
    pub settle_time: Option<f64>,
    pub forget_time: Option<f64>,
    pub individual_spread: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallFile {
    pub points: Vec<Xy>,
    pub closed: Option<bool>,
    pub thickness: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleFile {
    pub name: Option<String>,
    /// Metres.
    pub height: Option<f64>,
    #[serde(rename = "box")]
    pub rect: Option<BoxFile>,
    pub circle: Option<CircleFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxFile {
    pub center: Xy,
    pub size: Xy,
    /// Degrees.
    pub angle: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleFile {
    pub center: Xy,
    pub radius: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaceFile {
    pub name: String,
    pub at: Xy,
    /// Degrees.
    pub heading: Option<f64>,
    pub radius: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    pub start: Option<Start>,
    pub radius: Option<f64>,
    pub max_speed: Option<f64>,
    /// Degrees per second, and per second squared.
    pub max_turn_rate: Option<f64>,
    pub max_accel: Option<f64>,
    pub max_turn_accel: Option<f64>,
    pub earshot: Option<f64>,
    pub camera: Option<CameraFile>,
    pub scan: Option<ScanFile>,
    pub grid: Option<GridFile>,
    pub arm: Option<ArmFile>,
}

/// One robot of `robots:`: a name and every field of `robot:`. The fields are written out
/// rather than `#[serde(flatten)]`ed, because serde refuses unknown fields only without
/// flattening, and a misspelt field must be an error with its place.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NamedRobotFile {
    pub name: String,
    pub start: Option<Start>,
    pub radius: Option<f64>,
    pub max_speed: Option<f64>,
    pub max_turn_rate: Option<f64>,
    pub max_accel: Option<f64>,
    pub max_turn_accel: Option<f64>,
    pub earshot: Option<f64>,
    pub camera: Option<CameraFile>,
    pub scan: Option<ScanFile>,
    pub grid: Option<GridFile>,
    pub arm: Option<ArmFile>,
}

impl NamedRobotFile {
    /// Its name, and the rest as `robot:` would give it.
    pub fn split(self) -> (String, RobotFile) {
        let NamedRobotFile {
            name,
            start,
            radius,
            max_speed,
            max_turn_rate,
            max_accel,
            max_turn_accel,
            earshot,
            camera,
            scan,
            grid,
            arm,
        } = self;
        let robot = RobotFile {
            start,
            radius,
            max_speed,
            max_turn_rate,
            max_accel,
            max_turn_accel,
            earshot,
            camera,
            scan,
            grid,
            arm,
        };
        (name, robot)
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraFile {
    /// Degrees.
    pub fov: Option<f64>,
    pub range: Option<f64>,
    pub height: Option<f64>,
    /// Degrees, up positive.
    pub tilt: Option<f64>,
    pub pixel_noise: Option<f64>,
    pub embedding_noise: Option<f64>,
    /// Degrees.
    pub max_face_angle: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScanFile {
    pub rays: Option<u32>,
    /// Degrees.
    pub fov: Option<f64>,
    pub range: Option<f64>,
    pub noise: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridFile {
    pub cells: Option<u32>,
    pub resolution: Option<f64>,
    /// Metres.
    pub noise: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmFile {
    pub mount: Option<Xy>,
    /// A one-link arm's link, given inline, or every link in `links`.
    pub length: Option<f64>,
    /// Degrees, degrees per second, degrees per second squared.
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub max_velocity: Option<f64>,
    pub max_accel: Option<f64>,
    /// Newton-metres.
    pub max_torque: Option<f64>,
    pub start: Option<f64>,
    pub mass: Option<f64>,
    pub links: Option<Vec<LinkFile>>,
    pub sweep: Option<SweepFile>,
    pub babble: Option<bool>,
    pub noise: Option<JointNoiseFile>,
}

/// The joints' sensors' noise: degrees, degrees per second, newton-metres.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointNoiseFile {
    pub angle: Option<f64>,
    pub velocity: Option<f64>,
    pub torque: Option<f64>,
}

/// One joint and its link.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkFile {
    pub length: Option<f64>,
    /// Degrees, degrees per second, degrees per second squared.
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub max_velocity: Option<f64>,
    pub max_accel: Option<f64>,
    /// Newton-metres.
    pub max_torque: Option<f64>,
    pub start: Option<f64>,
    pub mass: Option<f64>,
}

impl ArmFile {
    /// The link given inline, for a one-link arm; `None` when no field of it is.
    pub fn inline_link(&self) -> Option<LinkFile> {
        let link = LinkFile {
            length: self.length,
            min: self.min,
            max: self.max,
            max_velocity: self.max_velocity,
            max_accel: self.max_accel,
            max_torque: self.max_torque,
            start: self.start,
            mass: self.mass,
        };
        let LinkFile { length, min, max, max_velocity, max_accel, max_torque, start, mass } = &link;
        [length, min, max, max_velocity, max_accel, max_torque, start, mass].iter().any(|f| f.is_some()).then_some(link)
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Degrees.
    pub from: f64,
    pub to: f64,
    pub period: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PersonFile {
    pub name: String,
    pub height: Option<f64>,
    pub radius: Option<f64>,
    pub face_seed: Option<u64>,
    pub start: Option<Start>,
    pub appear: Option<f64>,
    pub leave: Option<f64>,
    pub speed: Option<f64>,
    pub behaviour: Option<BehaviourFile>,
    pub says: Option<Vec<SayFile>>,
    pub touch: Option<TouchFile>,
    pub follows: Option<FollowFile>,
}

/// `follows: {when_robot_says: "follow me", distance: 1.2, until_robot_says: "here we are", then: {…}}`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FollowFile {
    pub when_robot_says: String,
    /// Metres.
    pub distance: Option<f64>,
    pub until_robot_says: Option<String>,
    pub then: Option<BehaviourFile>,
}

/// Every field of every behaviour kind; `validate` checks which belong to `kind`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BehaviourFile {
    pub kind: String,
    pub points: Option<Vec<Waypoint>>,
    pub repeat: Option<bool>,
    pub pause: Option<f64>,
    pub leave_at_end: Option<bool>,
    pub place: Option<String>,
    pub facing: Option<FacingFile>,
    pub area: Option<(Xy, Xy)>,
    pub distance: Option<f64>,
    /// The place a `reshapable` person means to go to.
    pub goal: Option<String>,
}

/// One line of speech; exactly one of the four triggers, and what to do next (`then`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SayFile {
    pub text: String,
    pub at: Option<f64>,
    pub when_robot_within: Option<f64>,
    pub when_robot_says: Option<String>,
    pub after: Option<f64>,
    pub repeat: Option<bool>,
    pub then: Option<BehaviourFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TouchFile {
    pub at: f64,
    pub kind: Option<TouchKindFile>,
    /// The link aimed at, 0 = the first from the shoulder.
    pub link: Option<i64>,
}

#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TouchKindFile {
    Touch,
    Feint,
}

/// One scripted command; exactly one action besides `at`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandFile {
    pub at: f64,
    pub drive: Option<DriveFile>,
    pub stop: Option<bool>,
    /// Degrees.
    pub arm_to: Option<f64>,
    /// Degrees per second.
    pub arm_velocity: Option<f64>,
    pub arm_sweep: Option<SweepFile>,
    pub arm_babble: Option<bool>,
    pub say: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveFile {
    pub speed: f64,
    /// Degrees per second, to the left.
    pub turn: Option<f64>,
}

/// `{at: [x, y], heading: degrees}`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseFile {
    pub at: Xy,
    pub heading: Option<f64>,
}

/// A point or a size, `[x, y]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Xy(pub f64, pub f64);

/// Where someone starts: a place's name, or a pose.
#[derive(Debug)]
pub enum Start {
    Place(String),
    Pose(PoseFile),
}

/// A waypoint: a place's name, or `[x, y]`.
#[derive(Debug)]
pub enum Waypoint {
    Place(String),
    Point(Xy),
}

/// Where a standing person looks: `robot`, a heading in degrees, or a place's name.
#[derive(Debug)]
pub enum FacingFile {
    Robot,
    Heading(f64),
    Place(String),
}

impl<'de> Deserialize<'de> for Xy {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Xy, D::Error> {
        d.deserialize_seq(XyVisitor)
    }
}

struct XyVisitor;

impl<'de> Visitor<'de> for XyVisitor {
    type Value = Xy;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a pair of numbers `[x, y]`")
    }

    fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<Xy, A::Error> {
        let x: Option<f64> = seq.next_element()?;
        let y: Option<f64> = seq.next_element()?;
        match (x, y) {
            (Some(x), Some(y)) => match seq.next_element::<IgnoredAny>()? {
                None => Ok(Xy(x, y)),
                Some(_) => Err(de::Error::custom("expected a pair of numbers `[x, y]`, found more than two")),
            },
            (Some(_), None) => Err(de::Error::custom("expected a pair of numbers `[x, y]`, found one number")),
            (None, _) => Err(de::Error::custom("expected a pair of numbers `[x, y]`, found an empty list")),
        }
    }
}

impl<'de> Deserialize<'de> for Start {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Start, D::Error> {
        d.deserialize_any(StartVisitor)
    }
}

struct StartVisitor;

impl<'de> Visitor<'de> for StartVisitor {
    type Value = Start;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a place name or `{at: [x, y], heading: degrees}`")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Start, E> {
        Ok(Start::Place(v.to_string()))
    }

    fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<Start, A::Error> {
        PoseFile::deserialize(MapAccessDeserializer::new(map)).map(Start::Pose)
    }
}

impl<'de> Deserialize<'de> for Waypoint {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Waypoint, D::Error> {
        d.deserialize_any(WaypointVisitor)
    }
}

struct WaypointVisitor;

impl<'de> Visitor<'de> for WaypointVisitor {
    type Value = Waypoint;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a place name or a point `[x, y]`")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Waypoint, E> {
        Ok(Waypoint::Place(v.to_string()))
    }

    fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<Waypoint, A::Error> {
        XyVisitor.visit_seq(seq).map(Waypoint::Point)
    }
}

impl<'de> Deserialize<'de> for FacingFile {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<FacingFile, D::Error> {
        d.deserialize_any(FacingVisitor)
    }
}

struct FacingVisitor;

impl<'de> Visitor<'de> for FacingVisitor {
    type Value = FacingFile;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("`robot`, a heading in degrees or a place name")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<FacingFile, E> {
        Ok(if v == "robot" { FacingFile::Robot } else { FacingFile::Place(v.to_string()) })
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<FacingFile, E> {
        Ok(FacingFile::Heading(v))
    }

    // Whole numbers arrive as integers; any heading worth writing fits an f64 exactly.
    #[allow(clippy::cast_precision_loss)]
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<FacingFile, E> {
        Ok(FacingFile::Heading(v as f64))
    }

    #[allow(clippy::cast_precision_loss)]
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<FacingFile, E> {
        Ok(FacingFile::Heading(v as f64))
    }
}
