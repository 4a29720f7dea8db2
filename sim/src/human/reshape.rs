//! People whose intention robots can reshape: the mood model of a `reshapable` person.
//!
//! A person enters meaning to go to a place. Robots that come towards them slowly, in
//! view, make them curious; a curious person who comes close to a robot (or stays curious
//! a while) becomes confident; a confident person goes where the robots lead, and adopts
//! as their goal the place where the robots settle. The state machine:
//!
//! ```text
//!              curiosity ≥ 1                       within intimate_distance of a robot,
//! suspicious ───────────────▶ curious ───────────▶ or curious for trust_time ──▶ confident
//!     ▲   ▲                      │                                                  │
//!     │   └──────────────────────┘ curiosity < 0.5                                  │
//!     └─────────────────────────────────────────────────────────────────────────────┘
//!                  no robot moving within notice_distance for forget_time
//! ```
//!
//! Curiosity rises while a robot moves towards them no faster than `approach_speed`,
//! within `approach_angle` of straight at them, inside `notice_distance` and in their
//! field of view; it falls while a robot faster than `startle_speed` is in view that near,
//! and decays otherwise. The numbers are `scenario::Reshaping`'s, and what each rests on
//! is in docs/WORLD.md. This file holds the state and the rules; `mind.rs` turns the mood
//! into walking.

use crate::geometry::{Point2, Pose, Vector2};
use crate::rng::{SimRng, Stream};
use crate::scenario::{Place, Reshaping};
use crate::state::{Mood, ReshapeChange, ReshapeTruth};
use stdx::angle::wrap;

/// Below this speed a robot stands still, m/s: drive noise is not a movement anyone sees.
pub const ROBOT_MOVING: f64 = 0.05;
/// Curiosity at which a suspicious person becomes curious.
pub const CURIOUS_AT: f64 = 1.0;
/// A curious person whose curiosity falls below this is suspicious again: half the
/// threshold, so that one still moment does not flip them back and forth.
pub const CURIOSITY_LOST: f64 = 0.5;
/// Curiosity saturates here, so that a long approach does not store up minutes of it.
pub const CURIOSITY_CEILING: f64 = 2.0;
/// Robots that settle within a place's radius and this much more settle "at" it, metres:
/// a robot parks beside a table, not on it.
pub const PLACE_REACH: f64 = 1.0;
/// Someone further than their goal's radius and this from it has left it, metres.
pub const LEFT_PLACE: f64 = 1.0;
/// The longest gap between two updates taken as time spent watching the robots, seconds
/// (a physics step is 0.02 s at 50 Hz; even 1 Hz is within it).
const MAX_STEP: f64 = 1.0;

/// A robot as a person sees it: where it is, how it moves, how big it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotSeen {
    pub position: Point2<f64>,
    /// m/s, world frame (backwards when the robot reverses).
    pub velocity: Vector2<f64>,
    pub radius: f64,
}

/// What one step of the rules saw of one robot.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Seen {
    approaching: bool,
    startling: bool,
}

/// A `reshapable` person's mood and intention.
#[derive(Clone, Debug)]
pub struct Reshape {
    mood: Mood,
    curiosity: f64,
    /// A standard normal draw from the person's own stream: their sensitivity is
    /// `exp(individual_spread · z)`, a lognormal factor on `curiosity_rate` with median 1.
    sensitivity_z: f64,
    /// The place they mean to go to, its point and radius.
    goal: String,
    goal_at: Point2<f64>,
    goal_radius: f64,
    goal_heading: Option<f64>,
    /// When they became curious.
    curious_since: f64,
    /// When a robot last moved within `notice_distance` (for forgetting, when confident).
    last_near_move: f64,
    /// When each robot last moved (−∞: not yet), in the world's order.
    last_moved: Vec<f64>,
    /// The leader's `last_moved` of the last stop they judged, so each stop is judged once.
    judged_stop: Option<f64>,
    /// When they arrived at `goal`, while they are there.
    arrived_at: Option<f64>,
    /// The time of the last update, for the step's length.
    last_time: Option<f64>,
    /// What changed since the world last asked, in order.
    news: Vec<ReshapeChange>,
}

/// What a reshapable person heads for this step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Aim {
    /// Their goal place (walk there, then stand), at this share of their speed.
    Goal { speed_share: f64 },
    /// Towards the robot with this index, stopping `follow_distance` from it.
    Robot { index: usize, speed_share: f64 },
}

impl Reshape {
    /// A suspicious person heading for `goal` at `at`; `seed` and `person` pick their own
    /// draw, from a stream no one else draws from.
    pub fn new(goal: &str, at: Point2<f64>, seed: u64, person: usize) -> Reshape {
        let sensitivity_z = SimRng::new(seed, Stream::Reshaping, person as u64).gaussian();
        Reshape {
            mood: Mood::Suspicious,
            curiosity: 0.0,
            sensitivity_z,
            goal: goal.to_string(),
            goal_at: at,
            goal_radius: 0.5,
            goal_heading: None,
            curious_since: 0.0,
            last_near_move: f64::NEG_INFINITY,
            last_moved: Vec::new(),
            judged_stop: None,
            arrived_at: None,
            last_time: None,
            news: Vec::new(),
        }
    }

    /// Where their goal is.
    pub fn goal_at(&self) -> Point2<f64> {
        self.goal_at
    }

    /// The heading to stand with at the goal, if the place gives one.
    pub fn goal_heading(&self) -> Option<f64> {
        self.goal_heading
    }

    /// Their state as the truth evaluators read.
    pub fn truth(&self) -> ReshapeTruth {
        ReshapeTruth {
            mood: self.mood,
            curiosity: self.curiosity,
            goal: self.goal.clone(),
            arrived_at: self.arrived_at,
        }
    }

    /// What changed since the last call, in order.
    pub fn take_news(&mut self) -> Vec<ReshapeChange> {
        std::mem::take(&mut self.news)
    }

    fn set_mood(&mut self, mood: Mood) {
        if self.mood != mood {
            self.mood = mood;
            self.news.push(ReshapeChange::Mood(mood));
        }
    }

    /// One step of the rules at `now` for a person at `me` of body radius `radius`: what
    /// the robots do to their curiosity and mood, and where the robots lead a confident
    /// person. Returns what to head for.
    pub fn update(
        &mut self,
        p: &Reshaping,
        now: f64,
        me: &Pose,
        radius: f64,
        robots: &[RobotSeen],
        places: &[Place],
    ) -> Aim {
        if self.last_time.is_none() {
            // the goal's radius and heading, once: the scenario gives only the point
            if let Some(place) = places.iter().find(|place| place.name == self.goal) {
                (self.goal_radius, self.goal_heading) = (place.radius, place.heading);
            }
        }
        // A gap (they were touching the arm, or following a robot that asked them) was
        // not spent watching the robots: it counts for nothing, rather than as one long step.
        let dt = match self.last_time {
            Some(last) if now - last <= MAX_STEP => (now - last).max(0.0),
            Some(_) | None => 0.0,
        };
        self.last_time = Some(now);
        self.last_moved.resize(robots.len(), f64::NEG_INFINITY);
        let mut seen = Seen::default();
        for (robot, last_moved) in robots.iter().zip(&mut self.last_moved) {
            let speed = robot.velocity.norm();
            let offset = robot.position - me.position;
            let distance = offset.norm();
            if speed > ROBOT_MOVING {
                *last_moved = now;
                if distance <= p.notice_distance {
                    self.last_near_move = now;
                }
            }
            let in_view = distance < 1e-9 || wrap(offset.y.atan2(offset.x) - me.heading).abs() <= p.view_angle;
            if distance > p.notice_distance || !in_view || speed <= ROBOT_MOVING {
                continue;
            }
            // Coming towards them: its travel within `approach_angle` of the line to them.
            let towards = -offset;
            let cos = robot.velocity.dot(&towards) / (speed * distance.max(1e-9));
            if speed > p.startle_speed {
                seen.startling = true;
            } else if speed <= p.approach_speed && cos >= p.approach_angle.cos() {
                seen.approaching = true;
            }
        }
        let sensitivity = (p.individual_spread * self.sensitivity_z).exp();
        self.curiosity += dt
            * if seen.startling {
                -p.startle_rate
            } else if seen.approaching {
                p.curiosity_rate * sensitivity
            } else {
                -p.curiosity_decay
            };
        self.curiosity = self.curiosity.clamp(0.0, CURIOSITY_CEILING);

        match self.mood {
            Mood::Suspicious if self.curiosity >= CURIOUS_AT => {
                self.curious_since = now;
                self.set_mood(Mood::Curious);
            }
            Mood::Curious if self.curiosity < CURIOSITY_LOST => self.set_mood(Mood::Suspicious),
            Mood::Curious => {
                let close =
                    robots.iter().any(|r| (r.position - me.position).norm() - r.radius - radius <= p.intimate_distance);
                if close || now - self.curious_since >= p.trust_time {
                    // a robot near them now counts as having just moved: forgetting starts here
                    self.last_near_move = now;
                    self.set_mood(Mood::Confident);
                }
            }
            Mood::Confident if now - self.last_near_move >= p.forget_time => {
                self.curiosity = 0.0;
                self.set_mood(Mood::Suspicious);
            }
            Mood::Suspicious | Mood::Confident => {}
        }

        match self.mood {
            Mood::Suspicious => Aim::Goal { speed_share: 1.0 },
            Mood::Curious => {
                // the nearest robot near them that moves, or stopped only a moment ago
                let drawn = (0..robots.len())
                    .filter(|&i| now - self.last_moved[i] <= p.settle_time)
                    .map(|i| (i, (robots[i].position - me.position).norm()))
                    .filter(|&(_, d)| d <= p.curious_distance)
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                match drawn {
                    Some((index, _)) => Aim::Robot { index, speed_share: p.curious_speed_share },
                    None => Aim::Goal { speed_share: p.curious_speed_share },
                }
            }
            Mood::Confident => self.led(p, now, me, robots, places),
        }
    }

    /// A confident person's aim: after the robot that moved last (within `notice_distance`)
    /// while it leads; once it has stood still for `settle_time`, the place it stopped at
    /// (if it stopped at one) becomes their goal.
    fn led(&mut self, p: &Reshaping, now: f64, me: &Pose, robots: &[RobotSeen], places: &[Place]) -> Aim {
        let leader = (0..robots.len())
            .filter(|&i| self.last_moved[i].is_finite())
            .filter(|&i| (robots[i].position - me.position).norm() <= p.notice_distance)
            .max_by(|&a, &b| self.last_moved[a].total_cmp(&self.last_moved[b]));
        let Some(leader) = leader else { return Aim::Goal { speed_share: 1.0 } };
        let moved = self.last_moved[leader];
        if now - moved < p.settle_time {
            return Aim::Robot { index: leader, speed_share: 1.0 };
        }
        if self.judged_stop != Some(moved) {
            self.judged_stop = Some(moved);
            let at = robots[leader].position;
            let stop = places
                .iter()
                .map(|place| (place, (place.at - at).norm()))
                .filter(|(place, d)| *d <= place.radius + PLACE_REACH)
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((place, _)) = stop {
                if place.name != self.goal {
                    self.goal = place.name.clone();
                    (self.goal_at, self.goal_radius, self.goal_heading) = (place.at, place.radius, place.heading);
                    self.arrived_at = None;
                    self.news.push(ReshapeChange::HeadsFor(place.name.clone()));
                }
            }
        }
        Aim::Goal { speed_share: 1.0 }
    }

    /// Notes whether they are at their goal now (`arrived`: as the walk judges arrival):
    /// the first step there is an arrival; going further than the place's radius and
    /// `LEFT_PLACE` from it is leaving it.
    pub fn note_position(&mut self, now: f64, me: Point2<f64>, arrived: bool) {
        match self.arrived_at {
            None if arrived => {
                self.arrived_at = Some(now);
                self.news.push(ReshapeChange::Arrives(self.goal.clone()));
            }
            Some(_) if (me - self.goal_at).norm() > self.goal_radius + LEFT_PLACE => self.arrived_at = None,
            None | Some(_) => {}
        }
    }
}
