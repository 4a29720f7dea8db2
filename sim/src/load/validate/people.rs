//! The people's checks: each person, how they move, follow and speak.

use super::{list, Cx, Solids, FOLLOW_DISTANCE, MAX_PERSON_SPEED, PLAIN_KINDS};
use crate::geometry::Point2;
use crate::human::mind::SHORTEST_LAYOUT;
use crate::load::error::suggest;
use crate::load::file::{BehaviourFile, FacingFile, FollowFile, PersonFile, SayFile, TouchKindFile, Waypoint};
use crate::load::locate::FieldPath;
use crate::rng::hash_name;
use crate::scenario::{
    Behaviour, Facing, Follow, Interaction, PersonSpec, Place, RobotSpec, Speech, SpeechTrigger, Touch, TouchKind,
};

impl Cx {
    pub(super) fn person(
        &mut self,
        path: &FieldPath,
        person: PersonFile,
        places: &[Place],
        solids: &Solids,
        robot: &RobotSpec,
    ) -> PersonSpec {
        let robot_start = robot.start;
        self.name(&path.key("name"), &person.name);
        let radius = self.positive(&path.key("radius"), person.radius, crate::human::body::REFERENCE_RADIUS);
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
        let touch = person.touch.map(|t| {
            let links = robot.arm.links.len();
            let link = t.link.and_then(|link| match usize::try_from(link) {
                Ok(link) if link < links => Some(link),
                Ok(_) | Err(_) => {
                    self.problem(
                        &path.key("touch").key("link"),
                        format!("the arm has no link {link}"),
                        Some(format!("links count from 0 at the shoulder: give 0 to {}", links - 1)),
                    );
                    None
                }
            });
            Touch {
                at: self.non_negative(&path.key("touch").key("at"), Some(t.at), 0.0),
                kind: match t.kind {
                    Some(TouchKindFile::Touch) | None => TouchKind::Touch,
                    Some(TouchKindFile::Feint) => TouchKind::Feint,
                },
                link,
            }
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

    pub(super) fn follow(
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
    pub(super) fn later_behaviour(
        &mut self,
        path: &FieldPath,
        b: BehaviourFile,
        after: &str,
        places: &[Place],
        solids: &Solids,
    ) -> Behaviour {
        let behaviour = self.behaviour(path, b, places, solids);
        if let Behaviour::Reshapable { .. } = behaviour {
            self.problem(
                &path.key("kind"),
                format!("`reshapable` cannot come after {after}"),
                Some(
                    "a reshapable person's mood starts with their walk in; give it as their `behaviour`, \
                     or use `go_to` here"
                        .into(),
                ),
            );
            return Behaviour::Stand { facing: Facing::Robot };
        }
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

    pub(super) fn behaviour(
        &mut self,
        path: &FieldPath,
        b: BehaviourFile,
        places: &[Place],
        solids: &Solids,
    ) -> Behaviour {
        let kind = b.kind.as_str();
        let interaction = Interaction::from_name(kind);
        let allowed: &[&str] = match (kind, interaction) {
            ("waypoints", _) => &["points", "repeat", "pause", "leave_at_end"],
            ("go_to", _) => &["place"],
            ("stand", _) => &["facing"],
            ("wander", _) => &["area", "pause"],
            ("reshapable", _) => &["goal"],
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
            ("goal", b.goal.is_some()),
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
            let mut distance = self.positive(&path.key("distance"), b.distance, 4.0);
            if distance < SHORTEST_LAYOUT {
                self.problem(
                    &path.key("distance"),
                    format!(
                        "a `{kind}` scenario needs at least {SHORTEST_LAYOUT} m to be laid out in, found {distance}"
                    ),
                    Some("it is how far ahead of the robot the walk is laid out".to_string()),
                );
                distance = SHORTEST_LAYOUT;
            }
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
            "reshapable" => match b.goal {
                Some(name) => {
                    let at = self.place_ref(&path.key("goal"), &name, places).unwrap_or(Point2::origin());
                    Behaviour::Reshapable { goal: name, at }
                }
                None => {
                    self.problem(
                        path,
                        "a `reshapable` behaviour needs `goal`",
                        Some("the place they mean to go to, like `goal: coffee_table`".into()),
                    );
                    Behaviour::Stand { facing: Facing::Robot }
                }
            },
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

    pub(super) fn waypoint(
        &mut self,
        path: &FieldPath,
        item: Waypoint,
        places: &[Place],
        solids: &Solids,
    ) -> Option<Point2<f64>> {
        match item {
            Waypoint::Place(name) => self.place_ref(path, &name, places),
            Waypoint::Point(xy) => {
                let at = self.point(path, xy);
                self.free_spot(path, "the waypoint", at, 0.0, solids);
                Some(at)
            }
        }
    }

    pub(super) fn say(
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
}
