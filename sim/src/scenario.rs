//! The world as the simulator uses it: what a world file says, checked and in SI units.
//!
//! `load` turns YAML into a `Scenario`; `World::new` builds physics from one. Everything
//! here is plain data: metres, seconds, radians, with every default already applied, so
//! the rest of the simulator never re-validates or converts.

use crate::chain::{Chain, Link};
use crate::geometry::{Point2, Pose, Vector2};
use std::path::PathBuf;

/// A whole world file, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The world's name (the file stem when the file does not give one).
    pub name: String,
    /// Width (x) and height (y) in metres; the map spans `[0, w] × [0, h]`.
    pub size: Vector2<f64>,
    /// The seed; `arbor sim --seed` overrides it.
    pub seed: u64,
    /// Seconds after midnight when the run starts (`clock: "09:00"`).
    pub clock_start: f64,
    /// Physics steps per second (default 50).
    pub physics_hz: f64,
    /// The face database file, resolved against the world file's folder.
    pub face_db: Option<PathBuf>,
    pub walls: Vec<Wall>,
    pub obstacles: Vec<Obstacle>,
    pub places: Vec<Place>,
    /// The first robot (`robot:`, or the first of `robots:`): the one `World::robot`,
    /// scripted `commands`, people's facing, following and touching mean.
    pub robot: RobotSpec,
    /// The robots after the first, when the file lists several under `robots:` (empty
    /// for a world of one robot). Kept apart from `robot` so that a world of one robot is
    /// built exactly as it was before worlds could hold several.
    pub other_robots: Vec<RobotSpec>,
    pub people: Vec<PersonSpec>,
    /// People walk as if the robot were not there, as CrowdNav evaluates an "invisible
    /// robot" (default false): it does not push them in the social-force model, so they
    /// neither step aside for it nor stop for it, and walk into it. Looking at it, speech,
    /// following and touching still see it.
    pub people_ignore_robot: bool,
    /// Scripted robot commands for `arbor sim` (empty: the robot stays idle).
    pub commands: Vec<TimedCommand>,
    /// How robots reshape what `reshapable` people mean to do (`reshaping:`, every field
    /// defaulted); read only by the minds of people whose behaviour is `Reshapable`.
    pub reshaping: Reshaping,
}

impl Scenario {
    /// The place called `name`.
    pub fn place(&self, name: &str) -> Option<&Place> {
        self.places.iter().find(|p| p.name == name)
    }

    /// Every robot, the first first: robot `i` of the world is the `i`-th of these.
    pub fn robots(&self) -> impl Iterator<Item = &RobotSpec> + '_ {
        std::iter::once(&self.robot).chain(&self.other_robots)
    }

    /// Robot `i` (0 the first), if there is one.
    pub fn robot_at(&self, index: usize) -> Option<&RobotSpec> {
        match index {
            0 => Some(&self.robot),
            _ => self.other_robots.get(index - 1),
        }
    }

    /// How many robots the world holds (at least one).
    pub fn robot_count(&self) -> usize {
        1 + self.other_robots.len()
    }

    /// The index of the robot called `name`.
    pub fn robot_index(&self, name: &str) -> Option<usize> {
        self.robots().position(|r| r.name == name)
    }
}

/// A wall: a polyline of straight pieces with a thickness.
#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    /// At least two points; two points are a single segment.
    pub points: Vec<Point2<f64>>,
    /// Metres (default 0.1).
    pub thickness: f64,
    /// Joins the last point back to the first.
    pub closed: bool,
}

impl Wall {
    /// The straight pieces of the wall, as point pairs.
    pub fn segments(&self) -> impl Iterator<Item = (Point2<f64>, Point2<f64>)> + '_ {
        let n = self.points.len();
        let pieces = if self.closed && n > 2 { n } else { n.saturating_sub(1) };
        (0..pieces).map(move |i| (self.points[i], self.points[(i + 1) % n]))
    }
}

/// A solid obstacle: furniture, a pillar, a ticket machine.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Optional; named obstacles are labelled in pictures.
    pub name: Option<String>,
    pub shape: Shape,
    /// How tall it stands, metres (default 0.8: a table or a counter). The camera sees
    /// over what is lower than its line of sight; the depth grid reports it.
    pub height: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A rectangle centred at `center`, `half_extents` along its own axes, turned by `angle`.
    Box {
        center: Point2<f64>,
        half_extents: Vector2<f64>,
        angle: f64,
    },
    Circle {
        center: Point2<f64>,
        radius: f64,
    },
}

/// A named place: a goal for the robot and for people (`navigate(to: "cafe")`).
#[derive(Clone, Debug, PartialEq)]
pub struct Place {
    pub name: String,
    pub at: Point2<f64>,
    /// The heading to arrive with, radians, when the place has one.
    pub heading: Option<f64>,
    /// How close counts as there, metres (default 0.5).
    pub radius: f64,
}

/// The robot: a differential drive with a camera, a range scanner, a depth grid and an arm.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotSpec {
    /// Its name: `robot` for the one robot of `robot:`, given for each of `robots:`. Traces
    /// and pictures name a robot only in worlds of several.
    pub name: String,
    /// Where it starts (default: the place `home` if there is one, else the map centre).
    pub start: Pose,
    /// Body radius, metres (default 0.3).
    pub radius: f64,
    /// Forward speed limit, m/s (default 1.0); reverse is limited to half of it.
    pub max_speed: f64,
    /// Turn rate limit, rad/s (default 1.5).
    pub max_turn_rate: f64,
    /// Linear acceleration limit, m/s² (default 1.0).
    pub max_accel: f64,
    /// Angular acceleration limit, rad/s² (default 3.0).
    pub max_turn_accel: f64,
    pub camera: CameraSpec,
    pub scan: ScanSpec,
    pub grid: GridSpec,
    pub arm: ArmSpec,
    /// How far the robot hears people, metres (default 5).
    pub earshot: f64,
}

/// A 640×480 pinhole camera looking along the robot's heading.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraSpec {
    /// Horizontal field of view, radians (default 60°).
    pub fov: f64,
    /// Farthest person the camera reports, metres (default 5).
    pub range: f64,
    /// Height of the optical centre above the floor, metres (default 1.2).
    pub height: f64,
    /// Pitch of the optical axis, radians, positive looking up (default 0: level). A robot
    /// that talks to standing people at arm's length looks up 10° or so to keep their faces
    /// in the picture.
    pub tilt: f64,
    /// Image size in pixels (default 640 × 480).
    pub width_px: u32,
    pub height_px: u32,
    /// Standard deviation of keypoint pixel noise at 1 m (default 1.5 px); grows with distance.
    pub pixel_noise: f64,
    /// Identity-embedding noise at 1 m, face on (default 0.05); grows with distance and angle.
    pub embedding_noise: f64,
    /// Faces turned further than this from the camera are not detected (default 60°).
    pub max_face_angle: f64,
}

/// A planar range scanner on the robot.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanSpec {
    /// Number of rays (default 181).
    pub rays: u32,
    /// Angular span, radians, centred on the heading (default 270°).
    pub fov: f64,
    /// Maximum range, metres (default 8).
    pub range: f64,
    /// Standard deviation of range noise, metres (default 0.01).
    pub noise: f64,
}

/// The egocentric occupancy/depth grid in front of the robot.
#[derive(Clone, Debug, PartialEq)]
pub struct GridSpec {
    /// Cells along each side (default 64).
    pub cells: u32,
    /// Metres per cell (default 0.05: a 3.2 m square ahead of the robot).
    pub resolution: f64,
    /// Standard deviation of the height read in occupied cells, metres (default 0: exact),
    /// as a depth camera's noise; free floor always reads 0.
    pub noise: f64,
}

/// The arm: a planar chain of revolute joints from `mount`, one link per joint, the first
/// joint at the mount (issue 19's arm has three; the default has one).
#[derive(Clone, Debug, PartialEq)]
pub struct ArmSpec {
    /// The shoulder in the robot frame (x forward, y left), metres (default (0.1, -0.2)).
    pub mount: Vector2<f64>,
    /// From the shoulder out; never empty.
    pub links: Vec<LinkSpec>,
    /// What the arm does from the start when no command says otherwise (default: hold).
    pub motion: Option<ArmMotion>,
    /// The joints' sensors' noise.
    pub noise: JointNoise,
}

/// Standard deviations of the joints' sensors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointNoise {
    /// Radians (default 0.002: a 12-bit encoder's step and its play).
    pub angle: f64,
    /// Rad/s (default 0.02: a velocity differenced from such an encoder and filtered).
    pub velocity: f64,
    /// N·m (default 0.05: a strain-gauge torque sensor's noise).
    pub torque: f64,
}

impl Default for JointNoise {
    fn default() -> JointNoise {
        JointNoise { angle: 0.002, velocity: 0.02, torque: 0.05 }
    }
}

impl ArmSpec {
    /// The links' dynamics.
    pub fn chain(&self) -> Chain {
        Chain::new(self.links.iter().map(|l| Link { length: l.length, mass: l.mass }).collect())
    }

    pub fn start_angles(&self) -> Vec<f64> {
        self.links.iter().map(|l| l.start_angle).collect()
    }

    /// The shoulder, each joint and the tip in the world, for the robot at `pose` and the
    /// joints at `angles`.
    pub fn points(&self, pose: &Pose, angles: &[f64]) -> Vec<Point2<f64>> {
        self.chain().points(angles).iter().map(|p| pose.to_world(self.mount + p.coords)).collect()
    }
}

/// One joint and the link it turns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkSpec {
    /// Metres, joint to joint (default 0.6).
    pub length: f64,
    /// Kilograms, a uniform rod (default 2).
    pub mass: f64,
    /// The joint's stops, radians, relative to the link before (the first: to the robot's
    /// heading), positive to the left (default −90°..90°).
    pub min_angle: f64,
    pub max_angle: f64,
    /// Rad/s the joint's servo allows (default 1.5).
    pub max_velocity: f64,
    /// Rad/s² a position move plans its braking with (default 6).
    pub max_accel: f64,
    /// N·m the joint's motor gives either way (default 12: holds a hand's push at the tip).
    pub max_torque: f64,
    /// Starting angle, radians (default 0).
    pub start_angle: f64,
}

/// What an arm does by itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ArmMotion {
    /// The first joint sweeps back and forth; the others hold their start.
    Sweep(ArmSweep),
    /// Motor babbling (`chain::babble`): random velocity commands to every joint, seeded by
    /// the world's seed.
    Babble,
}

/// A back-and-forth arm motion between two angles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmSweep {
    pub from: f64,
    pub to: f64,
    /// Seconds for one full there-and-back cycle.
    pub period: f64,
}

/// A person in the world.
#[derive(Clone, Debug, PartialEq)]
pub struct PersonSpec {
    pub name: String,
    /// Stature, metres (default 1.7).
    pub height: f64,
    /// Body radius, metres (default 0.3).
    pub radius: f64,
    /// Seeds the person's 128-d face identity (default: a hash of the name), so the same
    /// person has the same face in every world and every run.
    pub face_seed: u64,
    /// Where they appear, and the body heading they start with.
    pub start: Pose,
    /// Seconds after the start when they appear (default 0) and leave (default never).
    pub appear: f64,
    pub leave: Option<f64>,
    /// Preferred walking speed, m/s (default 1.34, the social-force mean).
    pub speed: f64,
    pub behaviour: Behaviour,
    /// What they say and when, in file order.
    pub speech: Vec<Speech>,
    /// Reaching for the robot's arm, if they do.
    pub touch: Option<Touch>,
    /// Walking after the robot when it asks them to, if they do.
    pub follows: Option<Follow>,
}

/// Following the robot: from the moment it says `when_robot_says` within earshot, the
/// person walks after it, keeping `distance`, until it says `until_robot_says`; then they
/// do `then`. Before the first phrase they do their `behaviour`. It happens once.
#[derive(Clone, Debug, PartialEq)]
pub struct Follow {
    /// Start following when the robot says something containing this (case-insensitive).
    pub when_robot_says: String,
    /// Metres between centres to keep from the robot (default 1.2, the edge of Hall's
    /// personal zone; for wider bodies, their two radii and 0.6 m between them).
    pub distance: f64,
    /// Stop following when the robot says something containing this (case-insensitive);
    /// `None`: follow for the rest of the run.
    pub until_robot_says: Option<String>,
    /// What they do once they stop following (default: stand facing the robot). The
    /// loader refuses an interaction scenario here, as its layout belongs to the robot's
    /// start; given one in code, the person stands facing the robot.
    pub then: Behaviour,
}

/// What a person does with their time.
#[derive(Clone, Debug, PartialEq)]
pub enum Behaviour {
    /// Stay put, facing `facing` (default: towards the robot).
    Stand { facing: Facing },
    /// Walk through the points in order, pausing `pause` at each; with `repeat`, start
    /// over after the last; with `leave_at_end` (never with `repeat`), leave the world
    /// there, after its pause, as at a `leave` time.
    Waypoints { points: Vec<Point2<f64>>, repeat: bool, pause: f64, leave_at_end: bool },
    /// Walk to a named place (already resolved to its point), then stand there.
    GoTo { place: String, at: Point2<f64> },
    /// Walk to random free points within `area` (default: the whole map), pausing between.
    Wander { area: Option<(Point2<f64>, Point2<f64>)>, pause: f64 },
    /// One of the nine interaction scenarios, laid out relative to the robot's start pose.
    Interaction { scenario: Interaction, distance: f64 },
    /// Heads for the place `goal` (resolved to `at`) and stands there, unless robots make
    /// them curious and then lead them elsewhere (`human::reshape`, by the world's
    /// `Reshaping`).
    Reshapable { goal: String, at: Point2<f64> },
}

/// The parameters of the reshaping model (`human::reshape`): how robots make a
/// `reshapable` person curious, then confident, then lead them to another place. SI units
/// and radians; the defaults are the world file's, documented with their sources in
/// docs/WORLD.md ("Reshaping").
#[derive(Clone, Debug, PartialEq)]
pub struct Reshaping {
    /// A robot at most this fast (and moving), heading for the person, raises their
    /// curiosity, m/s (default 0.35).
    pub approach_speed: f64,
    /// How far the robot's direction of travel may be from the direction to the person for
    /// it to count as coming towards them, radians (default 30°).
    pub approach_angle: f64,
    /// Robots further than this are not noticed at all, metres between centres (default 3).
    pub notice_distance: f64,
    /// A robot is noticed only this far either side of where the person faces, radians
    /// (default 100°: the human field of view).
    pub view_angle: f64,
    /// Curiosity gained per second of slow approach, before the person's own sensitivity
    /// (default 0.4: a 2.5 s approach makes the median person curious).
    pub curiosity_rate: f64,
    /// Curiosity lost per second without a slow approach (default 0.1).
    pub curiosity_decay: f64,
    /// A robot faster than this within `notice_distance` startles: m/s (default 0.8).
    pub startle_speed: f64,
    /// Curiosity lost per second while startled (default 0.5).
    pub startle_rate: f64,
    /// Curious people are drawn to a robot within this distance, metres between centres
    /// (default 2).
    pub curious_distance: f64,
    /// The share of their own speed curious people walk at (default 0.5).
    pub curious_speed_share: f64,
    /// Curious people who come this close to a robot become confident, metres between the
    /// bodies' edges (default 0.45: the edge of Hall's intimate zone).
    pub intimate_distance: f64,
    /// Curious people become confident after this long curious, seconds (default 4).
    pub trust_time: f64,
    /// How far people drawn to a robot stop from it, metres between centres (default 0.9).
    pub follow_distance: f64,
    /// How long the robots must stand still near a place for a confident person to adopt
    /// it as their goal, seconds (default 3); also how long a robot that has stopped still
    /// draws curious and confident people.
    pub settle_time: f64,
    /// A confident person with no robot moving within `notice_distance` for this long is
    /// suspicious again, seconds (default 10).
    pub forget_time: f64,
    /// The standard deviation of the log of each person's sensitivity, a factor on
    /// `curiosity_rate` drawn once per person (default 0.3; 0: everyone alike).
    pub individual_spread: f64,
}

impl Default for Reshaping {
    fn default() -> Reshaping {
        Reshaping {
            approach_speed: 0.35,
            approach_angle: 30f64.to_radians(),
            notice_distance: 3.0,
            view_angle: 100f64.to_radians(),
            curiosity_rate: 0.4,
            curiosity_decay: 0.1,
            startle_speed: 0.8,
            startle_rate: 0.5,
            curious_distance: 2.0,
            curious_speed_share: 0.5,
            intimate_distance: 0.45,
            trust_time: 4.0,
            follow_distance: 0.9,
            settle_time: 3.0,
            forget_time: 10.0,
            individual_spread: 0.3,
        }
    }
}

/// Where a standing person looks.
#[derive(Clone, Debug, PartialEq)]
pub enum Facing {
    Robot,
    /// A fixed world heading, radians.
    Heading(f64),
    Place {
        name: String,
        at: Point2<f64>,
    },
}

/// The nine interaction scenarios of the intention research, as seen from the robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Interaction {
    /// Walks across in front of the robot, from its right to its left.
    CrossLeft,
    /// Walks across in front of the robot, from its left to its right.
    CrossRight,
    /// Walks up to the robot and stops in front of it to interact.
    Meet,
    /// Starts in front of the robot and walks away from it.
    Leave,
    /// Comes towards the robot and passes it on the robot's left.
    AvoidLeft,
    /// Comes towards the robot and passes it on the robot's right.
    AvoidRight,
    /// Comes towards a point beside the robot's left side.
    TowardsLeft,
    /// Comes towards a point beside the robot's right side.
    TowardsRight,
    /// Stands in front of the robot.
    Stand,
}

impl Interaction {
    /// Every scenario, in the research's order (the class index of `predict_intention`).
    pub const ALL: [Interaction; 9] = [
        Interaction::CrossLeft,
        Interaction::CrossRight,
        Interaction::Meet,
        Interaction::Leave,
        Interaction::AvoidLeft,
        Interaction::AvoidRight,
        Interaction::TowardsLeft,
        Interaction::TowardsRight,
        Interaction::Stand,
    ];

    /// The name used in world files and traces.
    pub fn name(self) -> &'static str {
        match self {
            Interaction::CrossLeft => "crossing_left",
            Interaction::CrossRight => "crossing_right",
            Interaction::Meet => "meeting",
            Interaction::Leave => "leaving",
            Interaction::AvoidLeft => "avoiding_left",
            Interaction::AvoidRight => "avoiding_right",
            Interaction::TowardsLeft => "towards_left",
            Interaction::TowardsRight => "towards_right",
            Interaction::Stand => "standing",
        }
    }

    pub fn from_name(name: &str) -> Option<Interaction> {
        Interaction::ALL.into_iter().find(|i| i.name() == name)
    }
}

/// One line a person says.
#[derive(Clone, Debug, PartialEq)]
pub struct Speech {
    pub text: String,
    pub when: SpeechTrigger,
    /// Say it every time the trigger fires again (default: once).
    pub repeat: bool,
    /// What they do from the moment they say it, if it changes anything (default: none).
    /// It replaces whatever they were doing, following included, and starts afresh each
    /// time the line is said. The loader refuses an interaction scenario here, as with
    /// `Follow::then`; given one in code, the person stands facing the robot.
    pub then: Option<Behaviour>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SpeechTrigger {
    /// At this many seconds after the start (or after they appear, if later).
    At(f64),
    /// When the robot comes within this many metres.
    RobotWithin(f64),
    /// When the robot says something containing this text (case-insensitive).
    RobotSaid(String),
    /// This many seconds after the person's previous line (a dialogue).
    After(f64),
}

/// Reaching for the robot's arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Touch {
    /// Seconds after the start when they set off towards the arm.
    pub at: f64,
    /// Touch the arm, or approach and turn back just before it.
    pub kind: TouchKind,
    /// The link aimed at, from the shoulder out (0 = the first); `None`: the arm's outer
    /// half.
    pub link: Option<usize>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TouchKind {
    Touch,
    Feint,
}

/// A scripted robot command for `arbor sim`, applied from `at` seconds on.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedCommand {
    pub at: f64,
    pub command: Command,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Drive at `v` m/s forward and `w` rad/s to the left (within the limits).
    Drive { v: f64, w: f64 },
    /// Stop driving.
    Stop,
    /// Move the arm's first joints to these angles, radians, at `pace` (0 to 1) of each
    /// joint's top speed; any joints beyond hold where they are.
    ArmTo { angles: Vec<f64>, pace: f64 },
    /// Turn the arm's first joints at these rates, rad/s; any joints beyond hold still.
    ArmVelocity(Vec<f64>),
    /// Sweep the arm's first joint back and forth; the others hold where they are.
    ArmSweep(ArmSweep),
    /// Babble: random velocity commands to every joint (`chain::babble`).
    ArmBabble,
    /// Say a line (people may answer: `SpeechTrigger::RobotSaid`).
    Say(String),
}

/// The name of the one robot of a world that gives `robot:`.
pub const DEFAULT_ROBOT_NAME: &str = "robot";

impl Default for RobotSpec {
    fn default() -> RobotSpec {
        RobotSpec {
            name: DEFAULT_ROBOT_NAME.to_string(),
            start: Pose::new(0.0, 0.0, 0.0),
            radius: 0.3,
            max_speed: 1.0,
            max_turn_rate: 1.5,
            max_accel: 1.0,
            max_turn_accel: 3.0,
            camera: CameraSpec::default(),
            scan: ScanSpec::default(),
            grid: GridSpec::default(),
            arm: ArmSpec::default(),
            earshot: 5.0,
        }
    }
}

impl Default for CameraSpec {
    fn default() -> CameraSpec {
        CameraSpec {
            fov: 60f64.to_radians(),
            range: 5.0,
            height: 1.2,
            tilt: 0.0,
            width_px: 640,
            height_px: 480,
            pixel_noise: 1.5,
            embedding_noise: 0.05,
            max_face_angle: 60f64.to_radians(),
        }
    }
}

impl Default for ScanSpec {
    fn default() -> ScanSpec {
        ScanSpec { rays: 181, fov: 270f64.to_radians(), range: 8.0, noise: 0.01 }
    }
}

impl Default for GridSpec {
    fn default() -> GridSpec {
        GridSpec { cells: 64, resolution: 0.05, noise: 0.0 }
    }
}

impl Default for ArmSpec {
    fn default() -> ArmSpec {
        ArmSpec {
            mount: Vector2::new(0.1, -0.2),
            links: vec![LinkSpec::default()],
            motion: None,
            noise: JointNoise::default(),
        }
    }
}

impl Default for LinkSpec {
    fn default() -> LinkSpec {
        LinkSpec {
            length: 0.6,
            mass: 2.0,
            min_angle: -90f64.to_radians(),
            max_angle: 90f64.to_radians(),
            max_velocity: 1.5,
            max_accel: 6.0,
            max_torque: 12.0,
            start_angle: 0.0,
        }
    }
}
