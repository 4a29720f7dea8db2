//! The semantic checks: a parsed `WorldFile` into a `Scenario`, every problem collected.
//!
//! Each check records a problem against a field path and carries on with a harmless
//! stand-in value, so one run reports everything wrong with the file. Defaults are
//! applied and degrees become radians here, and only here.

use super::error::suggest;
use super::file::{
    ArmFile, BehaviourFile, CameraFile, CommandFile, FacingFile, FollowFile, GridFile, ObstacleFile, PersonFile,
    PlaceFile, RobotFile, SayFile, ScanFile, Start, SweepFile, TouchKindFile, WallFile, Waypoint, WorldFile, Xy,
};
use super::locate::{Aim, FieldPath};
use crate::geometry::{closest_on_segment, Point2, Pose, Vector2};
use crate::human::mind::interaction_route;
use crate::rng::hash_name;
use crate::scenario::{
    ArmSpec, ArmSweep, Behaviour, CameraSpec, Command, Facing, Follow, GridSpec, Interaction, Obstacle, PersonSpec,
    Place, RobotSpec, ScanSpec, Scenario, Shape, Speech, SpeechTrigger, TimedCommand, Touch, TouchKind, Wall,
};
use std::collections::HashMap;
use std::path::Path;
use stdx::suggest::did_you_mean;

/// Largest map side, metres: beyond it a map is a typo, and the occupancy grid would not fit.
pub const MAX_MAP_SIDE: f64 = 10_000.0;
/// Highest physics rate, steps per second.
pub const MAX_PHYSICS_HZ: f64 = 10_000.0;
/// The fastest a person may be told to move, m/s: a run.
pub const MAX_PERSON_SPEED: f64 = 3.0;
/// Most rays a range scan may cast per reading.
pub const MAX_SCAN_RAYS: u32 = 10_000;
/// Most cells along a side of the egocentric grid.
pub const MAX_GRID_CELLS: u32 = 1_024;

/// Largest magnitude of any number: the physics works in `f32`, where much larger values
/// lose all precision (and past about 3.4e38 become infinite).
pub const MAX_MAGNITUDE: f64 = 1e9;

/// A problem found, not yet located in the text.
pub struct Problem {
    pub path: FieldPath,
    pub aim: Aim,
    pub message: String,
    pub hint: Option<String>,
}

/// How far a follower keeps from the robot by default, metres: the edge of Hall's
/// personal zone, where the meeting scenario stops too.
pub const FOLLOW_DISTANCE: f64 = 1.2;

/// The behaviour kinds other than the interaction scenarios.
const PLAIN_KINDS: [&str; 4] = ["waypoints", "go_to", "stand", "wander"];

/// Checks `file` and builds the scenario, or returns every problem found.
pub fn validate(file: WorldFile, path: &Path) -> Result<Scenario, Vec<Problem>> {
    let mut cx = Cx { problems: Vec::new(), arm_limits: (-90.0, 90.0) };
    let root = FieldPath::root();
    let scenario = cx.world(file, path, &root);
    if cx.problems.is_empty() {
        Ok(scenario)
    } else {
        Err(cx.problems)
    }
}

struct Cx {
    problems: Vec<Problem>,
    /// The arm's limits in degrees as written, for commands' messages (a round trip
    /// through radians would print 29.999999999999996°).
    arm_limits: (f64, f64),
}

/// What the walls and obstacles occupy, for "is this spot free".
struct Solids<'a> {
    size: Vector2<f64>,
    /// False when `size` itself is wrong: then "outside the map" would only repeat that.
    size_known: bool,
    walls: &'a [Wall],
    obstacles: &'a [Obstacle],
}

impl Cx {
    fn problem(&mut self, path: &FieldPath, message: impl Into<String>, hint: Option<String>) {
        self.problems.push(Problem { path: path.clone(), aim: Aim::Value, message: message.into(), hint });
    }

    fn key_problem(&mut self, path: &FieldPath, message: impl Into<String>, hint: Option<String>) {
        self.problems.push(Problem { path: path.clone(), aim: Aim::Key, message: message.into(), hint });
    }

    // ---- numbers -------------------------------------------------------------------

    /// `v` if it is finite and not absurdly large; otherwise a problem, and `fallback`.
    fn finite(&mut self, path: &FieldPath, v: f64, fallback: f64) -> f64 {
        if v.is_finite() && v.abs() > MAX_MAGNITUDE {
            let hint = Some(format!("numbers in a world file are at most {MAX_MAGNITUDE:e} in size"));
            self.problem(path, format!("`{}` is too large: {v:e}", field_name(path)), hint);
            fallback
        } else if v.is_nan() {
            self.problem(path, format!("`{}` is not a number (`.nan`)", field_name(path)), None);
            fallback
        } else if v.is_infinite() {
            self.problem(path, format!("`{}` is infinite", field_name(path)), Some("give a finite number".into()));
            fallback
        } else {
            v
        }
    }

    /// A number above zero, or the default when left out.
    fn positive(&mut self, path: &FieldPath, v: Option<f64>, default: f64) -> f64 {
        let Some(v) = v else { return default };
        let v = self.finite(path, v, default);
        if v <= 0.0 {
            self.problem(path, format!("`{}` must be greater than 0, found {v}", field_name(path)), None);
            return default;
        }
        v
    }

    /// A number of zero or more, or the default when left out.
    fn non_negative(&mut self, path: &FieldPath, v: Option<f64>, default: f64) -> f64 {
        let Some(v) = v else { return default };
        let v = self.finite(path, v, default);
        if v < 0.0 {
            self.problem(path, format!("`{}` must be 0 or more, found {v}", field_name(path)), None);
            return default;
        }
        v
    }

    /// Any finite number, or the default when left out.
    fn number(&mut self, path: &FieldPath, v: Option<f64>, default: f64) -> f64 {
        match v {
            Some(v) => self.finite(path, v, default),
            None => default,
        }
    }

    /// A rate given in degrees (per second, per second squared) as radians; the default is
    /// in radians, as the model holds it.
    fn positive_deg(&mut self, path: &FieldPath, v: Option<f64>, default_rad: f64) -> f64 {
        match v {
            Some(v) => self.positive(path, Some(v), default_rad.to_degrees()).to_radians(),
            None => default_rad,
        }
    }

    /// A positive number no larger than `max`.
    fn positive_at_most(&mut self, path: &FieldPath, v: Option<f64>, default: f64, max: f64, unit: &str) -> f64 {
        let v = self.positive(path, v, default);
        if v > max {
            self.problem(
                path,
                format!("`{}` is too large: {v} {unit}", field_name(path)),
                Some(format!("at most {max}")),
            );
            return default;
        }
        v
    }

    /// An angle in degrees as radians; `(lo, hi]` bounds it in degrees when given.
    fn angle(&mut self, path: &FieldPath, v: Option<f64>, default_deg: f64, bounds: Option<(f64, f64)>) -> f64 {
        let deg = self.number(path, v, default_deg);
        if let Some((lo, hi)) = bounds {
            if !(deg > lo && deg <= hi) {
                self.problem(
                    path,
                    format!("`{}` must be above {lo}° and at most {hi}°, found {deg}°", field_name(path)),
                    None,
                );
                return default_deg.to_radians();
            }
        }
        deg.to_radians()
    }

    fn point(&mut self, path: &FieldPath, xy: Xy) -> Point2<f64> {
        let x = self.finite(&path.index(0), xy.0, 0.0);
        let y = self.finite(&path.index(1), xy.1, 0.0);
        Point2::new(x, y)
    }

    fn name(&mut self, path: &FieldPath, name: &str) {
        if name.trim().is_empty() {
            self.problem(path, "a name cannot be empty", None);
        }
    }

    /// Reports the second and later uses of each name in `names` (paths given alongside).
    fn unique<'n>(&mut self, what: &str, names: impl IntoIterator<Item = (&'n str, FieldPath)>) {
        let mut first: HashMap<&str, FieldPath> = HashMap::new();
        for (name, path) in names {
            match first.get(name) {
                Some(earlier) => {
                    let hint = Some(format!("the first is `{}`", parent_of(earlier)));
                    self.problem(&path, format!("two {what} are called `{name}`"), hint);
                }
                None => {
                    first.insert(name, path);
                }
            }
        }
    }

    // ---- the world -----------------------------------------------------------------

    fn world(&mut self, file: WorldFile, path: &Path, root: &FieldPath) -> Scenario {
        let name = match file.name {
            Some(name) => {
                self.name(&root.key("name"), &name);
                name
            }
            None => default_name(path),
        };
        let before = self.problems.len();
        let size = self.size(&root.key("size"), file.size);
        let size_known = self.problems.len() == before;
        let clock_start = match &file.clock {
            Some(text) => self.clock(&root.key("clock"), text),
            None => 9.0 * 3600.0,
        };
        let mut physics_hz =
            self.positive_at_most(&root.key("physics_hz"), file.physics_hz, 50.0, MAX_PHYSICS_HZ, "Hz");
        if physics_hz < 1.0 {
            self.problem(
                &root.key("physics_hz"),
                format!("`physics_hz` is too small: {physics_hz} Hz"),
                Some("at least 1; 50 is usual".into()),
            );
            physics_hz = 50.0;
        }
        let face_db = match file.faces {
            Some(faces) if faces.trim().is_empty() => {
                self.problem(
                    &root.key("faces"),
                    "`faces` is empty",
                    Some("give a path to a face database file".into()),
                );
                None
            }
            Some(faces) => Some(path.parent().unwrap_or(Path::new("")).join(faces)),
            None => None,
        };

        let walls: Vec<Wall> = file
            .walls
            .unwrap_or_default()
            .into_iter()
            .enumerate()
            .map(|(i, w)| self.wall(&root.key("walls").index(i), w))
            .collect();
        let obstacles: Vec<Obstacle> = file
            .obstacles
            .unwrap_or_default()
            .into_iter()
            .enumerate()
            .map(|(i, o)| self.obstacle(&root.key("obstacles").index(i), o))
            .collect();
        self.unique(
            "obstacles",
            obstacles
                .iter()
                .enumerate()
                .filter_map(|(i, o)| Some((o.name.as_deref()?, root.key("obstacles").index(i).key("name")))),
        );
        let solids = Solids { size, size_known, walls: &walls, obstacles: &obstacles };

        let places: Vec<Place> = file
            .places
            .unwrap_or_default()
            .into_iter()
            .enumerate()
            .map(|(i, p)| self.place(&root.key("places").index(i), p, &solids))
            .collect();
        self.unique(
            "places",
            places.iter().enumerate().map(|(i, p)| (p.name.as_str(), root.key("places").index(i).key("name"))),
        );

        let robot = self.robot(&root.key("robot"), file.robot.unwrap_or_default(), &places, &solids);

        let mut people = Vec::new();
        for (i, person) in file.people.unwrap_or_default().into_iter().enumerate() {
            let person = self.person(&root.key("people").index(i), person, &places, &solids, &robot);
            people.push(person);
        }
        self.unique(
            "people",
            people.iter().enumerate().map(|(i, p)| (p.name.as_str(), root.key("people").index(i).key("name"))),
        );

        let mut commands: Vec<TimedCommand> = file
            .commands
            .unwrap_or_default()
            .into_iter()
            .enumerate()
            .filter_map(|(i, c)| self.command(&root.key("commands").index(i), c))
            .collect();
        // The file may list commands in any order; they run in time order, ties as written.
        commands.sort_by(|a, b| a.at.total_cmp(&b.at));
        // Overlaps between bodies are checked once everything else is right: a world with
        // other mistakes would only repeat them (everyone at a defaulted spot, say).
        if self.problems.is_empty() {
            self.no_overlaps(root, &robot, &people);
        }

        Scenario {
            name,
            size,
            seed: file.seed.unwrap_or(0),
            clock_start,
            physics_hz,
            face_db,
            walls,
            obstacles,
            places,
            robot,
            people,
            people_ignore_robot: file.people_ignore_robot.unwrap_or(false),
            commands,
        }
    }

    fn size(&mut self, path: &FieldPath, size: Xy) -> Vector2<f64> {
        let w = self.positive_at_most(&path.index(0), Some(size.0), 1.0, MAX_MAP_SIDE, "m");
        let h = self.positive_at_most(&path.index(1), Some(size.1), 1.0, MAX_MAP_SIDE, "m");
        Vector2::new(w, h)
    }

    /// `"09:00"` or `"09:00:30"` as seconds after midnight.
    fn clock(&mut self, path: &FieldPath, text: &str) -> f64 {
        match parse_clock(text) {
            Some(seconds) => seconds,
            None => {
                let hint = Some("write a time of day, like \"09:00\" or \"17:45:30\"".to_string());
                self.problem(path, format!("`{text}` is not a time of day"), hint);
                9.0 * 3600.0
            }
        }
    }

    fn wall(&mut self, path: &FieldPath, wall: WallFile) -> Wall {
        let points: Vec<Point2<f64>> =
            wall.points.into_iter().enumerate().map(|(i, p)| self.point(&path.key("points").index(i), p)).collect();
        if points.len() < 2 {
            let found = if points.is_empty() { "none".to_string() } else { "one".to_string() };
            self.problem(
                &path.key("points"),
                format!("a wall needs at least two points, found {found}"),
                Some("two points make a segment; more make a polyline".into()),
            );
        }
        let thickness = self.positive(&path.key("thickness"), wall.thickness, 0.1);
        Wall { points, thickness, closed: wall.closed.unwrap_or(false) }
    }

    fn obstacle(&mut self, path: &FieldPath, obstacle: ObstacleFile) -> Obstacle {
        if let Some(name) = &obstacle.name {
            self.name(&path.key("name"), name);
        }
        let shape = match (obstacle.rect, obstacle.circle) {
            (Some(b), None) => {
                let p = path.key("box");
                let center = self.point(&p.key("center"), b.center);
                let w = self.positive(&p.key("size").index(0), Some(b.size.0), 1.0);
                let h = self.positive(&p.key("size").index(1), Some(b.size.1), 1.0);
                let angle = self.angle(&p.key("angle"), b.angle, 0.0, None);
                Shape::Box { center, half_extents: Vector2::new(w / 2.0, h / 2.0), angle }
            }
            (None, Some(c)) => {
                let p = path.key("circle");
                let center = self.point(&p.key("center"), c.center);
                let radius = self.positive(&p.key("radius"), Some(c.radius), 0.5);
                Shape::Circle { center, radius }
            }
            (Some(_), Some(_)) => {
                self.key_problem(
                    &path.key("circle"),
                    "an obstacle has one shape, but this one has both `box` and `circle`",
                    None,
                );
                Shape::Circle { center: Point2::origin(), radius: 0.5 }
            }
            (None, None) => {
                self.problem(
                    path,
                    "an obstacle needs a shape",
                    Some("give `box: {center: [x, y], size: [w, h]}` or `circle: {center: [x, y], radius: r}`".into()),
                );
                Shape::Circle { center: Point2::origin(), radius: 0.5 }
            }
        };
        let height = self.positive(&path.key("height"), obstacle.height, crate::map::OBSTACLE_HEIGHT);
        Obstacle { name: obstacle.name, shape, height }
    }

    fn place(&mut self, path: &FieldPath, place: PlaceFile, solids: &Solids) -> Place {
        self.name(&path.key("name"), &place.name);
        let at = self.point(&path.key("at"), place.at);
        let heading = place.heading.map(|h| self.angle(&path.key("heading"), Some(h), 0.0, None));
        let radius = self.positive(&path.key("radius"), place.radius, 0.5);
        let what = format!("place `{}`", place.name);
        self.free_spot(&path.key("at"), &what, at, 0.0, solids);
        Place { name: place.name, at, heading, radius }
    }

    /// Checks that a circle (a point when `radius` is 0) lies in the map and clear of solids.
    /// An interaction scenario is laid out around the robot; every point of it must be
    /// free for the person, with room for the ±0.3 m the simulator varies it by.
    #[allow(clippy::too_many_arguments)]
    fn layout_fits(
        &mut self,
        path: &FieldPath,
        name: &str,
        scenario: Interaction,
        distance: f64,
        radius: f64,
        robot: Pose,
        solids: &Solids,
    ) {
        if !solids.size_known {
            return;
        }
        let (start, route) = interaction_route(scenario, distance, &robot, (0.0, 0.0));
        let margin = radius + 0.3;
        let corners: Vec<Point2<f64>> = std::iter::once(start.position).chain(route).collect();
        // Every 10 cm along the way, not only the corners: a layout must not cross a wall.
        let mut along = vec![corners[0]];
        for pair in corners.windows(2) {
            let steps = ((pair[1] - pair[0]).norm() / 0.1).ceil().max(1.0) as usize;
            along.extend((1..=steps).map(|k| pair[0] + (pair[1] - pair[0]) * (k as f64 / steps as f64)));
        }
        for at in along {
            let size = solids.size;
            let inside = at.x >= margin && at.y >= margin && at.x <= size.x - margin && at.y <= size.y - margin;
            let blocked = if inside { solids.blocking(at, margin) } else { Some("the map's edge".to_string()) };
            if let Some(what) = blocked {
                self.problem(
                    path,
                    format!(
                        "the `{}` layout of `{name}` needs ({:.1}, {:.1}) free, but it is too near {what}",
                        scenario.name(),
                        at.x,
                        at.y
                    ),
                    Some(format!(
                        "it is laid out {distance} m around the robot's start; lower `distance` or move the robot"
                    )),
                );
                return;
            }
        }
    }

    /// Nobody starts on top of the robot, or of someone who is there at the same time.
    /// People are bucketed by metre cells, so 40,000 people cost a few neighbours each.
    fn no_overlaps(&mut self, root: &FieldPath, robot: &RobotSpec, people: &[PersonSpec]) {
        let placed = |p: &PersonSpec| !matches!(p.behaviour, Behaviour::Interaction { .. });
        // Two people clash at their starts when they appear within a second of each other,
        // or when the first stands where the second appears while still there; someone who
        // walked off has made room (two visitors arriving through one door, say).
        let together = |a: &PersonSpec, b: &PersonSpec| {
            let (first, second) = if a.appear <= b.appear { (a, b) } else { (b, a) };
            let still_there = first.leave.is_none_or(|leave| leave > second.appear);
            still_there && (second.appear - first.appear < 1.0 || matches!(first.behaviour, Behaviour::Stand { .. }))
        };
        // Radii are at most a few metres; a cell of the largest diameter holds every overlap
        // within the 3 × 3 cells around a person.
        let cell = people.iter().map(|p| 2.0 * p.radius).fold(1.0, f64::max);
        let key = |p: Point2<f64>| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
        let mut buckets: std::collections::BTreeMap<(i64, i64), Vec<usize>> = std::collections::BTreeMap::new();
        for (i, person) in people.iter().enumerate() {
            if !placed(person) {
                continue;
            }
            let path = root.key("people").index(i).key("start");
            let gap = (person.start.position - robot.start.position).norm();
            if gap < person.radius + robot.radius {
                self.problem(
                    &path,
                    format!("`{}` starts on top of the robot", person.name),
                    Some(format!("their centres are {gap:.2} m apart; they need {} m", person.radius + robot.radius)),
                );
                continue;
            }
            let (cx, cy) = key(person.start.position);
            let mut other = None;
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for &j in buckets.get(&(cx + dx, cy + dy)).map_or(&[][..], Vec::as_slice) {
                        let o = &people[j];
                        let apart = (o.start.position - person.start.position).norm();
                        if together(o, person) && apart < o.radius + person.radius && other.is_none_or(|k| j < k) {
                            other = Some(j);
                        }
                    }
                }
            }
            if let Some(j) = other {
                self.problem(
                    &path,
                    format!("`{}` starts on top of `{}`", person.name, people[j].name),
                    Some("move one of them, or let one appear after the other leaves".into()),
                );
            }
            buckets.entry((cx, cy)).or_default().push(i);
        }
    }

    fn free_spot(&mut self, path: &FieldPath, what: &str, at: Point2<f64>, radius: f64, solids: &Solids) {
        let size = solids.size;
        let inside = !solids.size_known
            || at.x - radius >= 0.0 && at.y - radius >= 0.0 && at.x + radius <= size.x && at.y + radius <= size.y;
        if !inside {
            let message = format!("{what} at ({}, {}) is outside the map", at.x, at.y);
            let hint = if radius > 0.0 {
                format!("the map spans [0, {}] × [0, {}], and a radius of {radius} m must fit in it", size.x, size.y)
            } else {
                format!("the map spans [0, {}] × [0, {}]", size.x, size.y)
            };
            self.problem(path, message, Some(hint));
            return;
        }
        if let Some(solid) = solids.blocking(at, radius) {
            let verb = if radius > 0.0 { "overlaps" } else { "is inside" };
            self.problem(path, format!("{what} at ({}, {}) {verb} {solid}", at.x, at.y), None);
        }
    }

    /// A place name, resolved; a problem with "did you mean" when there is no such place.
    fn place_ref(&mut self, path: &FieldPath, name: &str, places: &[Place]) -> Option<Point2<f64>> {
        if let Some(place) = places.iter().find(|p| p.name == name) {
            return Some(place.at);
        }
        let mut names: Vec<&str> = places.iter().map(|p| p.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        let hint = match did_you_mean(name, names.iter().copied()) {
            Some(best) => format!("did you mean `{best}`?"),
            None if names.is_empty() => "this world has no places; add them under `places`".to_string(),
            None => format!("the places are {}", list(&names)),
        };
        self.problem(path, format!("unknown place `{name}`"), Some(hint));
        None
    }

    fn start(&mut self, path: &FieldPath, start: Start, places: &[Place]) -> Option<Pose> {
        match start {
            Start::Place(name) => {
                let at = self.place_ref(path, &name, places)?;
                let heading = places.iter().find(|p| p.name == name).and_then(|p| p.heading).unwrap_or(0.0);
                Some(Pose { position: at, heading })
            }
            Start::Pose(pose) => {
                let at = self.point(&path.key("at"), pose.at);
                let heading = self.angle(&path.key("heading"), pose.heading, 0.0, None);
                Some(Pose { position: at, heading })
            }
        }
    }

    // ---- the robot -----------------------------------------------------------------

    fn robot(&mut self, path: &FieldPath, robot: RobotFile, places: &[Place], solids: &Solids) -> RobotSpec {
        let d = RobotSpec::default();
        let radius = self.positive(&path.key("radius"), robot.radius, d.radius);
        let start = match robot.start {
            Some(start) => {
                let p = path.key("start");
                let pose = self.start(&p, start, places);
                if let Some(pose) = pose {
                    self.free_spot(&p, "the robot", pose.position, radius, solids);
                }
                pose.unwrap_or(Pose::new(solids.size.x / 2.0, solids.size.y / 2.0, 0.0))
            }
            None => {
                let pose = match places.iter().find(|p| p.name == "home") {
                    Some(home) => Pose { position: home.at, heading: home.heading.unwrap_or(0.0) },
                    None => Pose::new(solids.size.x / 2.0, solids.size.y / 2.0, 0.0),
                };
                let what = "the robot (starting at its default spot)";
                self.free_spot(path, what, pose.position, radius, solids);
                pose
            }
        };
        RobotSpec {
            start,
            radius,
            max_speed: self.positive(&path.key("max_speed"), robot.max_speed, d.max_speed),
            max_turn_rate: self.positive_deg(&path.key("max_turn_rate"), robot.max_turn_rate, d.max_turn_rate),
            max_accel: self.positive(&path.key("max_accel"), robot.max_accel, d.max_accel),
            max_turn_accel: self.positive_deg(&path.key("max_turn_accel"), robot.max_turn_accel, d.max_turn_accel),
            camera: self.camera(&path.key("camera"), robot.camera.unwrap_or_default()),
            scan: self.scan(&path.key("scan"), robot.scan.unwrap_or_default()),
            grid: self.grid(&path.key("grid"), robot.grid.unwrap_or_default()),
            arm: self.arm(&path.key("arm"), robot.arm.unwrap_or_default()),
            earshot: self.positive(&path.key("earshot"), robot.earshot, d.earshot),
        }
    }

    fn camera(&mut self, path: &FieldPath, camera: CameraFile) -> CameraSpec {
        let d = CameraSpec::default();
        CameraSpec {
            // A pinhole camera sees less than a half-plane.
            fov: self.angle(&path.key("fov"), camera.fov, d.fov.to_degrees(), Some((0.0, 179.0))),
            range: self.positive(&path.key("range"), camera.range, d.range),
            height: self.positive(&path.key("height"), camera.height, d.height),
            tilt: self.angle(&path.key("tilt"), camera.tilt, d.tilt.to_degrees(), Some((-45.0, 45.0))),
            width_px: d.width_px,
            height_px: d.height_px,
            pixel_noise: self.non_negative(&path.key("pixel_noise"), camera.pixel_noise, d.pixel_noise),
            embedding_noise: self.non_negative(&path.key("embedding_noise"), camera.embedding_noise, d.embedding_noise),
            max_face_angle: self.angle(
                &path.key("max_face_angle"),
                camera.max_face_angle,
                d.max_face_angle.to_degrees(),
                Some((0.0, 180.0)),
            ),
        }
    }

    fn scan(&mut self, path: &FieldPath, scan: ScanFile) -> ScanSpec {
        let d = ScanSpec::default();
        let rays = self.count(&path.key("rays"), scan.rays, d.rays, MAX_SCAN_RAYS);
        ScanSpec {
            rays,
            fov: self.angle(&path.key("fov"), scan.fov, d.fov.to_degrees(), Some((0.0, 360.0))),
            range: self.positive(&path.key("range"), scan.range, d.range),
            noise: self.non_negative(&path.key("noise"), scan.noise, d.noise),
        }
    }

    fn grid(&mut self, path: &FieldPath, grid: GridFile) -> GridSpec {
        let d = GridSpec::default();
        GridSpec {
            cells: self.count(&path.key("cells"), grid.cells, d.cells, MAX_GRID_CELLS),
            resolution: self.positive(&path.key("resolution"), grid.resolution, d.resolution),
            noise: self.non_negative(&path.key("noise"), grid.noise, d.noise),
        }
    }

    /// A whole number from 1 to `max`.
    fn count(&mut self, path: &FieldPath, v: Option<u32>, default: u32, max: u32) -> u32 {
        match v {
            None => default,
            Some(0) => {
                self.problem(path, format!("`{}` must be at least 1, found 0", field_name(path)), None);
                default
            }
            Some(n) if n > max => {
                self.problem(path, format!("`{}` is too large: {n}", field_name(path)), Some(format!("at most {max}")));
                default
            }
            Some(n) => n,
        }
    }

    fn arm(&mut self, path: &FieldPath, arm: ArmFile) -> ArmSpec {
        let d = ArmSpec::default();
        let mount = match arm.mount {
            Some(m) => self.point(&path.key("mount"), m).coords,
            None => d.mount,
        };
        let mut min = self.number(&path.key("min"), arm.min, -90.0);
        let mut max = self.number(&path.key("max"), arm.max, 90.0);
        if min > max {
            self.problem(
                &path.key("min"),
                format!("the arm's `min` ({min}°) is above its `max` ({max}°)"),
                Some("swap them, or widen the range".into()),
            );
            (min, max) = (-90.0, 90.0);
        }
        self.arm_limits = (min, max);
        let start = self.number(&path.key("start"), arm.start, 0.0_f64.clamp(min, max));
        if !(min..=max).contains(&start) {
            self.problem(&path.key("start"), out_of_limits("the arm's `start`", start, min, max), None);
        }
        let motion = arm.sweep.map(|s| self.sweep(&path.key("sweep"), s, min, max));
        ArmSpec {
            mount,
            length: self.positive(&path.key("length"), arm.length, d.length),
            min_angle: min.to_radians(),
            max_angle: max.to_radians(),
            max_velocity: self.positive_deg(&path.key("max_velocity"), arm.max_velocity, d.max_velocity),
            max_accel: self.positive_deg(&path.key("max_accel"), arm.max_accel, d.max_accel),
            start_angle: start.clamp(min, max).to_radians(),
            mass: self.positive(&path.key("mass"), arm.mass, d.mass),
            motion,
        }
    }

    /// A sweep within the arm's limits (degrees in, radians out).
    fn sweep(&mut self, path: &FieldPath, sweep: SweepFile, min: f64, max: f64) -> ArmSweep {
        let from = self.number(&path.key("from"), Some(sweep.from), 0.0);
        let to = self.number(&path.key("to"), Some(sweep.to), 0.0);
        for (key, v) in [("from", from), ("to", to)] {
            if !(min..=max).contains(&v) {
                self.problem(&path.key(key), out_of_limits(&format!("the sweep's `{key}`"), v, min, max), None);
            }
        }
        let period = self.positive(&path.key("period"), Some(sweep.period), 4.0);
        ArmSweep { from: from.clamp(min, max).to_radians(), to: to.clamp(min, max).to_radians(), period }
    }

    // ---- people --------------------------------------------------------------------

    fn person(
        &mut self,
        path: &FieldPath,
        person: PersonFile,
        places: &[Place],
        solids: &Solids,
        robot: &RobotSpec,
    ) -> PersonSpec {
        let robot_start = robot.start;
        self.name(&path.key("name"), &person.name);
        let radius = self.positive(&path.key("radius"), person.radius, 0.3);
        let behaviour = match person.behaviour {
            Some(b) => self.behaviour(&path.key("behaviour"), b, places, solids),
            None => Behaviour::Stand { facing: Facing::Robot },
        };
        let laid_out_by_sim = matches!(behaviour, Behaviour::Interaction { .. });
        if let Behaviour::Interaction { scenario, distance } = behaviour {
            self.layout_fits(&path.key("behaviour"), &person.name, scenario, distance, radius, robot_start, solids);
        }
        let start = match person.start {
            Some(start) => {
                let p = path.key("start");
                let pose = self.start(&p, start, places);
                if let Some(pose) = pose {
                    if !laid_out_by_sim {
                        let what = format!("`{}`", person.name);
                        self.free_spot(&p, &what, pose.position, radius, solids);
                    }
                }
                pose.unwrap_or(robot_start)
            }
            None if laid_out_by_sim => robot_start,
            None => {
                self.problem(
                    path,
                    format!("`{}` has no `start`", person.name),
                    Some("give a place name or `{at: [x, y], heading: degrees}`".into()),
                );
                robot_start
            }
        };
        let appear = self.non_negative(&path.key("appear"), person.appear, 0.0);
        let leave = match person.leave {
            Some(leave) => {
                let leave = self.non_negative(&path.key("leave"), Some(leave), appear);
                if leave <= appear {
                    self.problem(
                        &path.key("leave"),
                        format!("`{}` leaves at {leave} s, not after appearing at {appear} s", person.name),
                        None,
                    );
                }
                Some(leave)
            }
            None => None,
        };
        let height = self.positive(&path.key("height"), person.height, 1.7);
        // People walk at up to 2 m/s and run at up to 3; faster would pass through walls
        // between two physics steps.
        let speed = self.positive_at_most(&path.key("speed"), person.speed, 1.34, MAX_PERSON_SPEED, "m/s");
        let mut speech = Vec::with_capacity(person.says.as_ref().map_or(0, Vec::len));
        for (i, say) in person.says.unwrap_or_default().into_iter().enumerate() {
            if let Some(line) = self.say(&path.key("says").index(i), say, i == 0, places, solids) {
                speech.push(line);
            }
        }
        let touch = person.touch.map(|t| Touch {
            at: self.non_negative(&path.key("touch").key("at"), Some(t.at), 0.0),
            kind: match t.kind {
                Some(TouchKindFile::Touch) | None => TouchKind::Touch,
                Some(TouchKindFile::Feint) => TouchKind::Feint,
            },
        });
        let follows =
            person.follows.map(|f| self.follow(&path.key("follows"), f, radius, robot.radius, places, solids));
        PersonSpec {
            face_seed: person.face_seed.unwrap_or_else(|| hash_name(&person.name)),
            name: person.name,
            height,
            radius,
            start,
            appear,
            leave,
            speed,
            behaviour,
            speech,
            touch,
            follows,
        }
    }

    fn follow(
        &mut self,
        path: &FieldPath,
        f: FollowFile,
        radius: f64,
        robot_radius: f64,
        places: &[Place],
        solids: &Solids,
    ) -> Follow {
        for (key, words) in
            [("when_robot_says", Some(&f.when_robot_says)), ("until_robot_says", f.until_robot_says.as_ref())]
        {
            if words.is_some_and(|w| w.trim().is_empty()) {
                self.problem(&path.key(key), format!("`{key}` is empty"), Some("give words the robot says".into()));
            }
        }
        // Wide bodies keep the usual 0.6 m gap between them by default.
        let bodies = radius + robot_radius;
        let default = FOLLOW_DISTANCE.max(bodies + FOLLOW_DISTANCE - 0.6);
        let mut distance = self.positive(&path.key("distance"), f.distance, default);
        if distance <= bodies {
            self.problem(
                &path.key("distance"),
                format!("a follower {distance} m from the robot's centre would walk into it"),
                Some(format!("the robot's radius and theirs add up to {bodies} m; keep more than that, 1.2 is usual")),
            );
            distance = default;
        }
        let then = match f.then {
            Some(b) => self.later_behaviour(&path.key("then"), b, "following", places, solids),
            None => Behaviour::Stand { facing: Facing::Robot },
        };
        Follow { when_robot_says: f.when_robot_says, distance, until_robot_says: f.until_robot_says, then }
    }

    /// A behaviour taken up during the run (`follows.then`, a line's `then`): any but the
    /// interaction scenarios, which are laid out around the robot's start. `after` names
    /// what it comes after, for the message.
    fn later_behaviour(
        &mut self,
        path: &FieldPath,
        b: BehaviourFile,
        after: &str,
        places: &[Place],
        solids: &Solids,
    ) -> Behaviour {
        let behaviour = self.behaviour(path, b, places, solids);
        if let Behaviour::Interaction { scenario, .. } = behaviour {
            self.problem(
                &path.key("kind"),
                format!("`{}` cannot come after {after}", scenario.name()),
                Some(
                    "the interaction scenarios are laid out around the robot's start; use `go_to`, \
                     `waypoints`, `wander` or `stand` here"
                        .into(),
                ),
            );
        }
        behaviour
    }

    fn behaviour(&mut self, path: &FieldPath, b: BehaviourFile, places: &[Place], solids: &Solids) -> Behaviour {
        let kind = b.kind.as_str();
        let interaction = Interaction::from_name(kind);
        let allowed: &[&str] = match (kind, interaction) {
            ("waypoints", _) => &["points", "repeat", "pause", "leave_at_end"],
            ("go_to", _) => &["place"],
            ("stand", _) => &["facing"],
            ("wander", _) => &["area", "pause"],
            (_, Some(_)) => &["distance"],
            (_, None) => {
                let mut kinds: Vec<&str> = PLAIN_KINDS.to_vec();
                kinds.extend(Interaction::ALL.iter().map(|i| i.name()));
                self.problem(&path.key("kind"), format!("unknown behaviour `{kind}`"), suggest(kind, &kinds));
                return Behaviour::Stand { facing: Facing::Robot };
            }
        };
        let given = [
            ("points", b.points.is_some()),
            ("repeat", b.repeat.is_some()),
            ("pause", b.pause.is_some()),
            ("leave_at_end", b.leave_at_end.is_some()),
            ("place", b.place.is_some()),
            ("facing", b.facing.is_some()),
            ("area", b.area.is_some()),
            ("distance", b.distance.is_some()),
        ];
        for (field, present) in given {
            if present && !allowed.contains(&field) {
                self.key_problem(
                    &path.key(field),
                    format!("`{field}` does not belong to a `{kind}` behaviour"),
                    Some(format!("a `{kind}` behaviour takes {}", list(allowed))),
                );
            }
        }
        if let Some(scenario) = interaction {
            let distance = self.positive(&path.key("distance"), b.distance, 4.0);
            return Behaviour::Interaction { scenario, distance };
        }
        match kind {
            "waypoints" => {
                let p = path.key("points");
                let mut points = Vec::new();
                match b.points {
                    Some(items) if !items.is_empty() => {
                        for (i, item) in items.into_iter().enumerate() {
                            if let Some(at) = self.waypoint(&p.index(i), item, places, solids) {
                                points.push(at);
                            }
                        }
                    }
                    Some(_) => self.problem(&p, "`points` is empty", Some("give at least one point".into())),
                    None => self.problem(
                        path,
                        "a `waypoints` behaviour needs `points`",
                        Some("like `points: [[5, 5], cafe]`: points or place names".into()),
                    ),
                }
                let pause = self.non_negative(&path.key("pause"), b.pause, 0.0);
                let repeat = b.repeat.unwrap_or(false);
                let mut leave_at_end = b.leave_at_end.unwrap_or(false);
                if repeat && leave_at_end {
                    self.key_problem(
                        &path.key("leave_at_end"),
                        "a walk with `repeat: true` has no end to leave at",
                        Some("drop `repeat`, or `leave_at_end`".into()),
                    );
                    leave_at_end = false;
                }
                Behaviour::Waypoints { points, repeat, pause, leave_at_end }
            }
            "go_to" => match b.place {
                Some(name) => {
                    let at = self.place_ref(&path.key("place"), &name, places).unwrap_or(Point2::origin());
                    Behaviour::GoTo { place: name, at }
                }
                None => {
                    self.problem(path, "a `go_to` behaviour needs `place`", None);
                    Behaviour::Stand { facing: Facing::Robot }
                }
            },
            "stand" => {
                let facing = match b.facing {
                    None | Some(FacingFile::Robot) => Facing::Robot,
                    Some(FacingFile::Heading(h)) => {
                        Facing::Heading(self.angle(&path.key("facing"), Some(h), 0.0, None))
                    }
                    Some(FacingFile::Place(name)) => {
                        let at = self.place_ref(&path.key("facing"), &name, places).unwrap_or(Point2::origin());
                        Facing::Place { name, at }
                    }
                };
                Behaviour::Stand { facing }
            }
            // Only "wander" is left: the other kinds returned above.
            _ => {
                let area = b.area.map(|(a, c)| {
                    let p = path.key("area");
                    let a = self.point(&p.index(0), a);
                    let c = self.point(&p.index(1), c);
                    let lo = Point2::new(a.x.min(c.x), a.y.min(c.y));
                    let hi = Point2::new(a.x.max(c.x), a.y.max(c.y));
                    if lo.x == hi.x || lo.y == hi.y {
                        self.problem(&p, "the `area` has no extent", Some("give two opposite corners".into()));
                    }
                    for (i, corner) in [a, c].into_iter().enumerate() {
                        let outside = solids.size_known
                            && (corner.x < 0.0
                                || corner.y < 0.0
                                || corner.x > solids.size.x
                                || corner.y > solids.size.y);
                        if outside {
                            self.problem(
                                &p.index(i),
                                format!("the corner ({}, {}) is outside the map", corner.x, corner.y),
                                Some(format!("the map spans [0, {}] × [0, {}]", solids.size.x, solids.size.y)),
                            );
                        }
                    }
                    (lo, hi)
                });
                let pause = self.non_negative(&path.key("pause"), b.pause, 2.0);
                Behaviour::Wander { area, pause }
            }
        }
    }

    fn waypoint(&mut self, path: &FieldPath, item: Waypoint, places: &[Place], solids: &Solids) -> Option<Point2<f64>> {
        match item {
            Waypoint::Place(name) => self.place_ref(path, &name, places),
            Waypoint::Point(xy) => {
                let at = self.point(path, xy);
                self.free_spot(path, "the waypoint", at, 0.0, solids);
                Some(at)
            }
        }
    }

    fn say(
        &mut self,
        path: &FieldPath,
        say: SayFile,
        first: bool,
        places: &[Place],
        solids: &Solids,
    ) -> Option<Speech> {
        if say.text.trim().is_empty() {
            self.problem(&path.key("text"), "the line is empty", None);
        }
        let then = say.then.map(|b| self.later_behaviour(&path.key("then"), b, "a line", places, solids));
        let mut triggers: Vec<(&'static str, SpeechTrigger)> = Vec::new();
        if let Some(at) = say.at {
            triggers.push(("at", SpeechTrigger::At(self.non_negative(&path.key("at"), Some(at), 0.0))));
        }
        if let Some(d) = say.when_robot_within {
            let d = self.positive(&path.key("when_robot_within"), Some(d), 1.0);
            triggers.push(("when_robot_within", SpeechTrigger::RobotWithin(d)));
        }
        if let Some(words) = say.when_robot_says {
            if words.trim().is_empty() {
                self.problem(&path.key("when_robot_says"), "`when_robot_says` is empty", None);
            }
            triggers.push(("when_robot_says", SpeechTrigger::RobotSaid(words)));
        }
        if let Some(after) = say.after {
            if first {
                self.key_problem(
                    &path.key("after"),
                    "the first line has no earlier line to come `after`",
                    Some("use `at` for the first line".into()),
                );
            }
            triggers.push(("after", SpeechTrigger::After(self.non_negative(&path.key("after"), Some(after), 0.0))));
        }
        match triggers.as_slice() {
            [] => {
                self.problem(
                    path,
                    "a line needs a trigger",
                    Some("give one of `at`, `when_robot_within`, `when_robot_says`, `after`".into()),
                );
                None
            }
            [_] => triggers.pop().map(|(_, when)| Speech {
                text: say.text,
                when,
                repeat: say.repeat.unwrap_or(false),
                then,
            }),
            [(first_name, _), (second, _), ..] => {
                self.key_problem(
                    &path.key(second),
                    format!("a line has one trigger, but this one has `{first_name}` and `{second}`"),
                    None,
                );
                None
            }
        }
    }

    // ---- commands ------------------------------------------------------------------

    fn command(&mut self, path: &FieldPath, c: CommandFile) -> Option<TimedCommand> {
        let at = self.non_negative(&path.key("at"), Some(c.at), 0.0);
        let mut actions: Vec<(&'static str, Command)> = Vec::new();
        if let Some(drive) = c.drive {
            let p = path.key("drive");
            let v = self.number(&p.key("speed"), Some(drive.speed), 0.0);
            let w = self.number(&p.key("turn"), drive.turn, 0.0).to_radians();
            actions.push(("drive", Command::Drive { v, w }));
        }
        if let Some(stop) = c.stop {
            if !stop {
                self.problem(&path.key("stop"), "`stop: false` does nothing", Some("write `stop: true`".into()));
            }
            actions.push(("stop", Command::Stop));
        }
        let (min, max) = self.arm_limits;
        if let Some(angle) = c.arm_to {
            let angle = self.number(&path.key("arm_to"), Some(angle), 0.0);
            if !(min..=max).contains(&angle) {
                self.problem(&path.key("arm_to"), out_of_limits("`arm_to`", angle, min, max), None);
            }
            actions.push(("arm_to", Command::ArmTo(angle.clamp(min, max).to_radians())));
        }
        if let Some(rate) = c.arm_velocity {
            let rate = self.number(&path.key("arm_velocity"), Some(rate), 0.0);
            actions.push(("arm_velocity", Command::ArmVelocity(rate.to_radians())));
        }
        if let Some(sweep) = c.arm_sweep {
            let sweep = self.sweep(&path.key("arm_sweep"), sweep, min, max);
            actions.push(("arm_sweep", Command::ArmSweep(sweep)));
        }
        if let Some(text) = c.say {
            if text.trim().is_empty() {
                self.problem(&path.key("say"), "the line is empty", None);
            }
            actions.push(("say", Command::Say(text)));
        }
        match actions.as_slice() {
            [] => {
                self.problem(
                    path,
                    "a command needs an action",
                    Some("give one of `drive`, `stop`, `arm_to`, `arm_velocity`, `arm_sweep`, `say`".into()),
                );
                None
            }
            [_] => actions.pop().map(|(_, command)| TimedCommand { at, command }),
            [(first, _), (second, _), ..] => {
                self.key_problem(
                    &path.key(second),
                    format!("a command has one action, but this one has `{first}` and `{second}`"),
                    Some("write each action as its own command, with its own `at`".into()),
                );
                None
            }
        }
    }
}

impl Solids<'_> {
    /// What a circle at `at` overlaps (a point when `radius` is 0), in words.
    fn blocking(&self, at: Point2<f64>, radius: f64) -> Option<String> {
        let hits = |gap: f64| gap < radius || gap <= 0.0;
        for (i, wall) in self.walls.iter().enumerate() {
            for (a, b) in wall.segments() {
                let gap = (at - closest_on_segment(at, a, b)).norm() - wall.thickness / 2.0;
                if hits(gap) {
                    return Some(format!("the wall `walls[{i}]`"));
                }
            }
        }
        for (i, obstacle) in self.obstacles.iter().enumerate() {
            let gap = match obstacle.shape {
                Shape::Circle { center, radius } => (at - center).norm() - radius,
                Shape::Box { center, half_extents, angle } => {
                    let local = Pose { position: center, heading: angle }.to_local(at);
                    let outside = Vector2::new(
                        (local.x.abs() - half_extents.x).max(0.0),
                        (local.y.abs() - half_extents.y).max(0.0),
                    );
                    outside.norm()
                }
            };
            if hits(gap) {
                return Some(match &obstacle.name {
                    Some(name) => format!("the obstacle `{name}`"),
                    None => format!("the obstacle `obstacles[{i}]`"),
                });
            }
        }
        None
    }
}

fn out_of_limits(what: &str, v: f64, min: f64, max: f64) -> String {
    format!("{what} ({v}°) is outside the arm's limits, {min}° to {max}°")
}

/// The last field name of a path, for messages (`people[2].radius` → `radius`).
fn field_name(path: &FieldPath) -> String {
    use super::locate::Seg;
    let mut segs = path.0.iter().rev();
    match segs.next() {
        Some(Seg::Key(k)) => (*k).to_string(),
        Some(Seg::Index(i)) => match segs.next() {
            Some(Seg::Key(k)) => format!("{k}[{i}]"),
            Some(Seg::Index(_)) | None => format!("[{i}]"),
        },
        None => "the world".to_string(),
    }
}

/// The path of the item a `name` field belongs to.
fn parent_of(path: &FieldPath) -> FieldPath {
    let mut segs = path.0.clone();
    segs.pop();
    FieldPath(segs)
}

/// "`a`", "`a` and `b`", "`a`, `b` and `c`".
fn list(names: &[&str]) -> String {
    match names.split_last() {
        None => String::new(),
        Some((last, [])) => format!("`{last}`"),
        Some((last, rest)) => {
            let head: Vec<String> = rest.iter().map(|n| format!("`{n}`")).collect();
            format!("{} and `{last}`", head.join(", "))
        }
    }
}

/// The world's name when the file gives none: the folder's name for `world.yaml`, else
/// the file's stem.
fn default_name(path: &Path) -> String {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("world");
    if stem == "world" {
        let folder = path.parent().and_then(|p| p.file_name()).and_then(|s| s.to_str());
        if let Some(folder) = folder {
            return folder.to_string();
        }
    }
    stem.to_string()
}

/// `"HH:MM"` or `"HH:MM:SS"` (24-hour) as seconds after midnight.
pub fn parse_clock(text: &str) -> Option<f64> {
    let parts: Vec<&str> = text.trim().split(':').collect();
    let number = |s: &str, max: u32| -> Option<u32> {
        let ok = (1..=2).contains(&s.len()) && s.bytes().all(|b| b.is_ascii_digit());
        s.parse::<u32>().ok().filter(|&n| ok && n <= max)
    };
    let (h, m, s) = match parts.as_slice() {
        [h, m] => (number(h, 23)?, number(m, 59)?, 0),
        [h, m, s] => (number(h, 23)?, number(m, 59)?, number(s, 59)?),
        _ => return None,
    };
    Some(f64::from(h * 3600 + m * 60 + s))
}

/// Whether a kind name is one of ours, for tests of the kind list.
#[cfg(test)]
pub fn is_kind(name: &str) -> bool {
    PLAIN_KINDS.contains(&name) || Interaction::from_name(name).is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clocks() {
        assert_eq!(parse_clock("09:00"), Some(32_400.0));
        assert_eq!(parse_clock("9:05:30"), Some(32_730.0));
        assert_eq!(parse_clock("23:59:59"), Some(86_399.0));
        for bad in ["24:00", "9", "09:60", "+9:00", "09:00:00:00", "", "ab:cd", "९:00"] {
            assert_eq!(parse_clock(bad), None, "{bad}");
        }
    }

    #[test]
    fn kinds() {
        assert!(is_kind("wander") && is_kind("crossing_left") && !is_kind("walk"));
    }

    #[test]
    fn names_from_paths() {
        assert_eq!(default_name(Path::new("examples/station/world.yaml")), "station");
        assert_eq!(default_name(Path::new("worlds/hall.yaml")), "hall");
        assert_eq!(default_name(Path::new("world.yaml")), "world");
    }
}
