//! The semantic checks: a parsed `WorldFile` into a `Scenario`, every problem collected.
//!
//! Each check records a problem against a field path and carries on with a harmless
//! stand-in value, so one run reports everything wrong with the file. Defaults are
//! applied and degrees become radians here, and only here.

mod commands;
mod people;
mod places;
mod reshaping;
mod robot;

use super::file::{WorldFile, Xy};
use super::locate::{Aim, FieldPath};
use crate::geometry::{Point2, Vector2};
use crate::scenario::{Obstacle, Place, RobotSpec, Scenario, TimedCommand, Wall};
use std::collections::HashMap;
use std::path::Path;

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
const PLAIN_KINDS: [&str; 5] = ["waypoints", "go_to", "stand", "wander", "reshapable"];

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

        let mut robots = match (file.robot, file.robots) {
            (robot, None) => {
                vec![self.robot(&root.key("robot"), robot.unwrap_or_default(), &places, &solids)]
            }
            (one, Some(many)) => {
                if one.is_some() {
                    self.problem(
                        &root.key("robots"),
                        "a world gives either `robot` or `robots`, not both",
                        Some("move the `robot:` fields into an entry of `robots:` with a `name`".into()),
                    );
                }
                if many.is_empty() {
                    self.problem(
                        &root.key("robots"),
                        "`robots` lists no robot",
                        Some("give at least one, each with a `name`; or leave `robots` out for one robot".into()),
                    );
                }
                let named: Vec<RobotSpec> = many
                    .into_iter()
                    .enumerate()
                    .map(|(i, named)| {
                        let path = root.key("robots").index(i);
                        let (name, robot) = named.split();
                        self.name(&path.key("name"), &name);
                        RobotSpec { name, ..self.robot(&path, robot, &places, &solids) }
                    })
                    .collect();
                self.unique(
                    "robots",
                    named.iter().enumerate().map(|(i, r)| (r.name.as_str(), root.key("robots").index(i).key("name"))),
                );
                named
            }
        };
        let other_robots = if robots.len() > 1 { robots.split_off(1) } else { Vec::new() };
        let robot = robots.pop().unwrap_or_default();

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
        let reshaping = self.reshaping(&root.key("reshaping"), file.reshaping.unwrap_or_default());
        // The file may list commands in any order; they run in time order, ties as written.
        commands.sort_by(|a, b| a.at.total_cmp(&b.at));
        // Overlaps between bodies are checked once everything else is right: a world with
        // other mistakes would only repeat them (everyone at a defaulted spot, say).
        if self.problems.is_empty() {
            self.no_overlaps(root, &robot, &other_robots, &people);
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
            other_robots,
            people,
            people_ignore_robot: file.people_ignore_robot.unwrap_or(false),
            commands,
            reshaping,
        }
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
    PLAIN_KINDS.contains(&name) || crate::scenario::Interaction::from_name(name).is_some()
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
