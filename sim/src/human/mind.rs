//! What a person decides to do each step: where to walk, where to look, what to say, and
//! when to reach for the robot's arm.
//!
//! A mind reads the world (its own state, the robot, the time) and returns an `Intent`;
//! the walk model turns intents into motion. Speech is decided here too, so that a
//! person's lines follow their own schedule and the robot's words.

use crate::geometry::{Point2, Pose, Vector2};
use crate::human::reshape::{Aim, Reshape, RobotSeen};
use crate::map::StaticMap;
use crate::rng::{SimRng, Stream};
use crate::scenario::{Behaviour, Facing, Follow, Interaction, PersonSpec, Place, Reshaping, SpeechTrigger, TouchKind};
use crate::state::{ReshapeChange, ReshapeTruth};
use stdx::angle::wrap;

/// How close counts as arrived at a walking goal, metres.
const ARRIVED: f64 = 0.25;
/// Held back within this distance of a goal (by a table, a wall, someone else heading
/// there), a person who has stopped moving counts as arrived, as people settle for
/// "close enough" instead of pushing forever, metres.
const CLOSE_ENOUGH: f64 = 0.8;
/// Below this speed a person has stopped, m/s.
const STOPPED: f64 = 0.05;
/// A route's corner counts as passed within this distance, metres.
const CORNER: f64 = 0.4;
/// How long a touch lasts before the hand comes back, seconds.
const TOUCH_HOLD: f64 = 1.5;
/// A touch or feint not reached in this time is given up, seconds.
const TOUCH_PATIENCE: f64 = 20.0;
/// How long a person takes to answer the robot, seconds.
const ANSWER_DELAY: f64 = 0.6;
/// People notice the robot within this distance (and look at it if it is in view), metres.
const NOTICE: f64 = 3.0;
/// A follower whom the robot comes nearer than this share of their distance steps back.
const FOLLOW_BACK_OFF: f64 = 0.75;
/// A follower plans a new way round walls once the point they head for has moved this
/// far from where the last plan went, metres.
const FOLLOW_REPLAN: f64 = 0.5;
/// A follower who has slowed below `FOLLOW_SLOW` stands once within their distance and
/// this much more, metres: the robot's push holds them off a little beyond the point they
/// walk to. Standing, they set off again only beyond it.
const FOLLOW_SETTLE: f64 = ARRIVED;
/// Below this speed a follower near their distance stops and stands, m/s.
const FOLLOW_SLOW: f64 = 0.15;
/// How strongly the robot pushes a follower away: they keep their distance themselves.
/// Weaker than for a passer-by (1) or someone meeting the robot (0.5), so that at 1.2 m
/// the push neither holds them off their spot nor walks a standing follower backwards.
const FOLLOW_ROBOT_WEIGHT: f64 = 0.2;

/// What a person wants this step.
#[derive(Clone, Debug, PartialEq)]
pub struct Intent {
    /// Where to walk; `None` to stand.
    pub goal: Option<Point2<f64>>,
    /// The goal is a corner of a route, walked through at full speed, not stopped at.
    pub through: bool,
    /// Where a standing body turns to.
    pub face_towards: Option<Point2<f64>>,
    /// A fixed heading for a standing body, when no point is given.
    pub face_heading: Option<f64>,
    /// What the eyes look at, if anything in particular.
    pub look_at: Option<Point2<f64>>,
    /// How far the right hand reaches out (0..1).
    pub reach: f64,
    /// How strongly the robot pushes this person away (0 when they mean to touch it, or
    /// walk as if it were not there).
    pub robot_weight: f64,
    /// The share of their own speed they walk at (1 but for curious people, who slow).
    pub speed_share: f64,
}

/// Plans a way from a point to a point for a body of a radius: the corners, goal last.
pub type RouteFn<'a> = dyn Fn(Point2<f64>, Point2<f64>, f64) -> Option<Vec<Point2<f64>>> + 'a;

/// What the world tells a mind each step.
pub struct Senses<'a> {
    pub time: f64,
    pub me: Pose,
    /// My velocity, m/s.
    pub velocity: Vector2<f64>,
    pub robot: Pose,
    /// The robot's arm: its shoulder, each joint, its tip.
    pub arm: &'a [Point2<f64>],
    /// Whether this person's hand or body touches the arm now.
    pub touching_arm: bool,
    /// The robot's lines said since the last step, with their times.
    pub robot_lines: &'a [(f64, String)],
    pub map: &'a StaticMap,
    pub radius: f64,
    /// A route round walls and obstacles for someone of my radius, when one exists.
    pub route: &'a RouteFn<'a>,
    /// Walk as if the robot were not there (`Scenario::people_ignore_robot`): its push
    /// counts for nothing on the person's own walks. Touching and following, which are
    /// about the robot, still keep the distances they need.
    pub ignores_robot: bool,
    /// Every robot, the first first, as a `reshapable` person sees them.
    pub robots: &'a [RobotSeen],
    /// The world's places, where robots may lead a `reshapable` person.
    pub places: &'a [Place],
    /// The reshaping model's parameters.
    pub reshaping: &'a Reshaping,
}

impl Senses<'_> {
    /// Whether I am at `goal`: on it, or near it and no longer getting nearer.
    fn arrived(&self, goal: Point2<f64>) -> bool {
        let distance = (goal - self.me.position).norm();
        distance < ARRIVED || (distance < CLOSE_ENOUGH && self.velocity.norm() < STOPPED && self.time > 0.5)
    }
}

#[derive(Clone, Debug, PartialEq)]
enum TouchPhase {
    Waiting,
    Approaching { since: f64, home: Point2<f64> },
    Touching { until: f64, home: Point2<f64> },
    Withdrawing { home: Point2<f64> },
    Done,
}

/// Where a person with `follows` is in it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FollowPhase {
    /// Doing their behaviour until the robot asks them to follow.
    Waiting,
    /// Walking after the robot.
    Following,
    /// Told they have arrived: doing `then`. Also where a line's `then` leaves a follower:
    /// following is over, and `until_robot_says` no longer matters.
    Done,
}

#[derive(Clone, Debug, Default, PartialEq)]
struct LineState {
    /// When it was last said.
    said_at: Option<f64>,
    /// For `RobotWithin`: whether the robot was inside last step.
    inside: bool,
    /// For `RobotSaid`: an answer waiting to be spoken at this time.
    pending: Option<f64>,
    /// For `After`: the previous line's time this one already answered.
    answered: Option<f64>,
}

/// A person's working memory.
#[derive(Clone, Debug)]
pub struct Mind {
    route: Vec<Point2<f64>>,
    next: usize,
    pause_until: f64,
    /// For the interaction scenarios: stand facing the robot at the end.
    end_facing_robot: bool,
    wander_goal: Option<Point2<f64>>,
    wander_count: u64,
    rng_seed: u64,
    person: usize,
    lines: Vec<LineState>,
    touch: TouchPhase,
    /// Until when the person is speaking (they look at the robot meanwhile).
    speaking_until: f64,
    /// Set when a feint turns back; the world reports it once.
    feinted: bool,
    /// The route being walked to `route_goal`, next corner first.
    route_ahead: Vec<Point2<f64>>,
    route_goal: Option<Point2<f64>>,
    /// For a person with `follows`: where they are in it.
    follow: Option<FollowPhase>,
    /// The line whose `then` they do now, when the last change of plan was a line's.
    line_then: Option<usize>,
    /// Set at the end of a `leave_at_end` walk; the world takes them out of it.
    departing: bool,
    /// For a `reshapable` person: their mood and intention.
    reshape: Option<Reshape>,
}

impl Mind {
    /// A mind for `spec`; `route` holds the scenario's world points when it has any.
    pub fn new(spec: &PersonSpec, person: usize, seed: u64, route: Vec<Point2<f64>>) -> Mind {
        let end_facing_robot = matches!(
            spec.behaviour,
            Behaviour::Interaction {
                scenario: Interaction::Meet | Interaction::Stand | Interaction::TowardsLeft | Interaction::TowardsRight,
                ..
            }
        );
        Mind {
            route,
            next: 0,
            pause_until: 0.0,
            end_facing_robot,
            wander_goal: None,
            wander_count: 0,
            rng_seed: seed,
            person,
            lines: vec![LineState::default(); spec.speech.len()],
            touch: if spec.touch.is_some() { TouchPhase::Waiting } else { TouchPhase::Done },
            speaking_until: 0.0,
            feinted: false,
            route_ahead: Vec::new(),
            route_goal: None,
            follow: spec.follows.as_ref().map(|_| FollowPhase::Waiting),
            line_then: None,
            departing: false,
            reshape: match &spec.behaviour {
                Behaviour::Reshapable { goal, at } => Some(Reshape::new(goal, *at, seed, person)),
                Behaviour::Stand { .. }
                | Behaviour::Waypoints { .. }
                | Behaviour::GoTo { .. }
                | Behaviour::Wander { .. }
                | Behaviour::Interaction { .. } => None,
            },
        }
    }

    /// A `reshapable` person's mood, curiosity and goal: the simulator's truth, for
    /// evaluators. `None` for anyone else.
    pub fn reshaping(&self) -> Option<ReshapeTruth> {
        self.reshape.as_ref().map(Reshape::truth)
    }

    /// What changed in a `reshapable` person's mood or intention since the last call.
    pub fn take_reshape_news(&mut self) -> Vec<ReshapeChange> {
        self.reshape.as_mut().map(Reshape::take_news).unwrap_or_default()
    }

    /// Whether this person is walking after the robot now.
    pub fn following(&self) -> bool {
        self.follow == Some(FollowPhase::Following)
    }

    /// Whether this person has walked to the end of a `leave_at_end` walk, and so leaves.
    pub fn departing(&self) -> bool {
        self.departing
    }

    /// Forgets what the behaviour so far was doing, for the next one to start afresh.
    fn start_afresh(&mut self) {
        self.next = 0;
        self.pause_until = 0.0;
        self.wander_goal = None;
        self.route_ahead.clear();
        self.route_goal = None;
    }

    /// Decides this step's intent.
    pub fn decide(&mut self, spec: &PersonSpec, senses: &Senses<'_>) -> Intent {
        let mut intent = Intent {
            goal: None,
            through: false,
            face_towards: None,
            face_heading: None,
            look_at: None,
            reach: 0.0,
            robot_weight: if senses.ignores_robot { 0.0 } else { 1.0 },
            speed_share: 1.0,
        };
        if !self.touch_intent(spec, senses, &mut intent) {
            // The latest change of plan holds: following, a line's `then`, or the `then`
            // after following; before any, the person's own behaviour.
            let line_then = self.line_then.and_then(|i| spec.speech.get(i)).and_then(|line| line.then.as_ref());
            match (&spec.follows, self.follow, line_then) {
                (Some(follow), Some(FollowPhase::Following), _) => self.follow_intent(follow, senses, &mut intent),
                (_, _, Some(then)) => self.later_intent(then, senses, &mut intent),
                (Some(follow), Some(FollowPhase::Done), None) => self.later_intent(&follow.then, senses, &mut intent),
                (Some(_), Some(FollowPhase::Waiting) | None, None) | (None, _, None) => {
                    self.behaviour_intent(&spec.behaviour, senses, &mut intent);
                }
            }
        }
        if intent.look_at.is_none() {
            let to_robot = senses.robot.position - senses.me.position;
            let in_view = wrap(to_robot.y.atan2(to_robot.x) - senses.me.heading).abs() < 100f64.to_radians();
            if senses.time < self.speaking_until || (to_robot.norm() < NOTICE && in_view) {
                intent.look_at = Some(senses.robot.position);
            }
        }
        intent
    }

    /// Touching or feinting at the arm takes over from the behaviour while it lasts.
    fn touch_intent(&mut self, spec: &PersonSpec, senses: &Senses<'_>, intent: &mut Intent) -> bool {
        let Some(touch) = spec.touch else { return false };
        let now = senses.time;
        let me = senses.me.position;
        let target = touch_target(senses.arm, touch.link);
        let away = (me - target).try_normalize(1e-6).unwrap_or_else(|| Vector2::new(1.0, 0.0));
        loop {
            match self.touch.clone() {
                TouchPhase::Waiting if now >= touch.at => {
                    self.touch = TouchPhase::Approaching { since: now, home: me };
                }
                TouchPhase::Waiting | TouchPhase::Done => return false,
                TouchPhase::Approaching { since, home } => {
                    if now - since > TOUCH_PATIENCE {
                        self.touch = TouchPhase::Withdrawing { home };
                        continue;
                    }
                    let (standoff, full_reach) = match touch.kind {
                        TouchKind::Touch => (senses.radius + 0.3, 1.0),
                        TouchKind::Feint => (senses.radius + 0.85, 0.45),
                    };
                    let stand = target + away * standoff;
                    let left = (stand - me).norm();
                    intent.goal = Some(stand);
                    intent.look_at = Some(target);
                    intent.face_towards = Some(target);
                    intent.reach = full_reach * (1.0 - (left / 0.8).min(1.0));
                    // The arm is the goal, not the body: steer round the robot on the way,
                    // and let it be near once at the arm.
                    intent.robot_weight = 0.1 + 0.5 * left.min(1.0);
                    match touch.kind {
                        TouchKind::Touch if senses.touching_arm => {
                            self.touch = TouchPhase::Touching { until: now + TOUCH_HOLD, home };
                        }
                        TouchKind::Feint if left < 0.15 => {
                            self.touch = TouchPhase::Withdrawing { home };
                            self.feinted = true;
                        }
                        TouchKind::Touch | TouchKind::Feint => {}
                    }
                    return true;
                }
                TouchPhase::Touching { until, home } => {
                    if now >= until {
                        self.touch = TouchPhase::Withdrawing { home };
                        continue;
                    }
                    // Keep the hand on a moving arm: follow the stand-off point.
                    let stand = target + away * (senses.radius + 0.3);
                    if (stand - me).norm() > 0.05 {
                        intent.goal = Some(stand);
                    }
                    intent.face_towards = Some(target);
                    intent.look_at = Some(target);
                    intent.reach = 1.0;
                    intent.robot_weight = 0.1;
                    return true;
                }
                TouchPhase::Withdrawing { home } => {
                    if senses.arrived(home) {
                        self.touch = TouchPhase::Done;
                        return false;
                    }
                    self.walk_to(home, senses, intent);
                    intent.robot_weight = 0.3;
                    return true;
                }
            }
        }
    }

    /// A behaviour taken up during the run. The interaction scenarios are laid out around
    /// the robot's start: taken up later, one of them is no plan, and the person stands
    /// facing the robot.
    fn later_intent(&mut self, behaviour: &Behaviour, senses: &Senses<'_>, intent: &mut Intent) {
        match behaviour {
            Behaviour::Interaction { .. } => face(&Facing::Robot, senses, intent),
            Behaviour::Stand { .. }
            | Behaviour::Waypoints { .. }
            | Behaviour::GoTo { .. }
            | Behaviour::Wander { .. }
            | Behaviour::Reshapable { .. } => {
                self.behaviour_intent(behaviour, senses, intent);
            }
        }
    }

    fn behaviour_intent(&mut self, behaviour: &Behaviour, senses: &Senses<'_>, intent: &mut Intent) {
        let now = senses.time;
        match behaviour {
            Behaviour::Stand { facing } => face(facing, senses, intent),
            Behaviour::GoTo { at, .. } => {
                if !senses.arrived(*at) {
                    self.walk_to(*at, senses, intent);
                } else {
                    intent.face_towards = Some(senses.robot.position);
                }
            }
            Behaviour::Reshapable { at, .. } => match self.reshape.take() {
                Some(mut reshape) => {
                    self.reshapable_intent(&mut reshape, senses, intent);
                    self.reshape = Some(reshape);
                }
                // Taken up later than the start (only in code: the loader refuses it), it
                // has no mood to start from: they go to the goal and stand.
                None if !senses.arrived(*at) => self.walk_to(*at, senses, intent),
                None => {}
            },
            Behaviour::Waypoints { points, repeat, pause, leave_at_end } => {
                if now < self.pause_until {
                    return;
                }
                if self.next >= points.len() {
                    if *repeat && !points.is_empty() {
                        self.next = 0;
                    } else {
                        // At the end, after its pause: out through the door, or stay.
                        self.departing |= *leave_at_end;
                        return;
                    }
                }
                let goal = points[self.next];
                if senses.arrived(goal) {
                    self.next += 1;
                    self.pause_until = now + pause;
                } else {
                    self.walk_to(goal, senses, intent);
                }
            }
            Behaviour::Wander { area, pause } => {
                if now < self.pause_until {
                    return;
                }
                let goal = match self.wander_goal {
                    Some(goal) if !senses.arrived(goal) => goal,
                    Some(_) => {
                        self.wander_goal = None;
                        self.pause_until = now + pause;
                        return;
                    }
                    None => {
                        let goal = self.pick_wander_goal(*area, senses);
                        self.wander_goal = Some(goal);
                        goal
                    }
                };
                self.walk_to(goal, senses, intent);
            }
            Behaviour::Interaction { .. } => {
                while self.next < self.route.len() && senses.arrived(self.route[self.next]) {
                    self.next += 1;
                }
                if let Some(goal) = self.route.get(self.next) {
                    intent.goal = Some(*goal);
                    if self.end_facing_robot {
                        // Coming up to the robot on purpose: look at it, square up to it
                        // once slow, and let it come closer than a passer-by would.
                        intent.look_at = Some(senses.robot.position);
                        intent.face_towards = Some(senses.robot.position);
                        if !senses.ignores_robot {
                            intent.robot_weight = 0.5;
                        }
                    }
                } else if self.end_facing_robot {
                    intent.face_towards = Some(senses.robot.position);
                    intent.look_at = Some(senses.robot.position);
                }
            }
        }
    }

    /// A `reshapable` person's step: the rules move their mood (`human::reshape`), and the
    /// mood says where they walk: to their goal (slowly when curious), or towards a robot,
    /// stopping `follow_distance` from it.
    fn reshapable_intent(&mut self, reshape: &mut Reshape, senses: &Senses<'_>, intent: &mut Intent) {
        let p = senses.reshaping;
        let aim = reshape.update(p, senses.time, &senses.me, senses.radius, senses.robots, senses.places);
        let me = senses.me.position;
        reshape.note_position(senses.time, me, senses.arrived(reshape.goal_at()));
        match aim {
            Aim::Goal { speed_share } => {
                intent.speed_share = speed_share;
                let goal = reshape.goal_at();
                if senses.arrived(goal) {
                    intent.face_heading = reshape.goal_heading();
                } else {
                    self.walk_to(goal, senses, intent);
                }
            }
            Aim::Robot { index, speed_share } => {
                let Some(robot) = senses.robots.get(index).map(|r| r.position) else { return };
                intent.speed_share = speed_share;
                intent.look_at = Some(robot);
                intent.face_towards = Some(robot);
                // They mean to come near it: its push is faint, as for a follower.
                if !senses.ignores_robot {
                    intent.robot_weight = FOLLOW_ROBOT_WEIGHT;
                }
                let offset = me - robot;
                let apart = offset.norm();
                let near = apart <= p.follow_distance
                    || (apart <= p.follow_distance + FOLLOW_SETTLE && senses.velocity.norm() < FOLLOW_SLOW);
                let Some(away) = offset.try_normalize(1e-6) else { return };
                if near {
                    self.route_goal = None;
                    return;
                }
                let goal = robot + away * p.follow_distance;
                if senses.map.segment_clear(me, goal, senses.radius) {
                    self.route_goal = None;
                    intent.goal = Some(goal);
                } else {
                    self.walk_after(goal, senses, intent);
                }
            }
        }
    }

    /// Walks after the robot: towards the point `distance` from it on the person's side,
    /// which trails behind it as it drives off; stands facing it once that near, and steps
    /// back when it comes much nearer. With a wall in between, the way round heads for the
    /// point `distance` behind the robot (or the robot itself, when that point is blocked).
    fn follow_intent(&mut self, follow: &Follow, senses: &Senses<'_>, intent: &mut Intent) {
        let me = senses.me.position;
        let robot = senses.robot.position;
        intent.look_at = Some(robot);
        intent.face_towards = Some(robot);
        intent.robot_weight = FOLLOW_ROBOT_WEIGHT;
        let offset = me - robot;
        let apart = offset.norm();
        let behind = robot - senses.robot.forward() * follow.distance;
        let in_sight = senses.map.segment_clear(me, robot, 0.0);
        let near = apart <= follow.distance
            || (apart <= follow.distance + FOLLOW_SETTLE && senses.velocity.norm() < FOLLOW_SLOW);
        if in_sight && near && apart >= follow.distance * FOLLOW_BACK_OFF {
            self.route_goal = None;
            return;
        }
        let goal = match offset.try_normalize(1e-6) {
            Some(away) if in_sight => robot + away * follow.distance,
            Some(_) | None if !senses.map.blocked(behind, senses.radius) => behind,
            Some(_) | None => robot,
        };
        let stepping_back = in_sight && apart < follow.distance;
        if senses.map.segment_clear(me, goal, senses.radius) {
            self.route_goal = None;
            intent.goal = Some(goal);
        } else if !stepping_back {
            self.walk_after(goal, senses, intent);
        } else {
            // No room to step back into: stay put and let the robot keep its distance.
            self.route_goal = None;
        }
    }

    /// Heads for a goal that moves (the robot's trail) along a route round walls: planned
    /// again only once the goal has moved `FOLLOW_REPLAN` from the planned one, the last
    /// corner always the goal as it is now.
    fn walk_after(&mut self, goal: Point2<f64>, senses: &Senses<'_>, intent: &mut Intent) {
        let me = senses.me.position;
        if self.route_goal.is_none_or(|planned| (planned - goal).norm() > FOLLOW_REPLAN) {
            self.route_ahead = (senses.route)(me, goal, senses.radius).unwrap_or_else(|| vec![goal]);
            self.route_goal = Some(goal);
        }
        if let Some(last) = self.route_ahead.last_mut() {
            *last = goal;
        }
        while self.route_ahead.len() > 1 && (self.route_ahead[0] - me).norm() < CORNER {
            self.route_ahead.remove(0);
        }
        intent.goal = Some(self.route_ahead.first().copied().unwrap_or(goal));
        intent.through = self.route_ahead.len() > 1;
    }

    /// Hears the robot's lines since the last step (when near enough to hear it at all):
    /// `when_robot_says` sets a person with `follows` after the robot, `until_robot_says`
    /// sends them on to `then`. Each happens once.
    pub fn listen(&mut self, spec: &PersonSpec, hears_robot: bool, robot_lines: &[(f64, String)]) {
        let (Some(follow), Some(mut phase)) = (&spec.follows, self.follow) else { return };
        if !hears_robot || robot_lines.is_empty() {
            return;
        }
        let start = follow.when_robot_says.to_lowercase();
        let stop = follow.until_robot_says.as_deref().map(str::to_lowercase);
        for (_, line) in robot_lines {
            let line = line.to_lowercase();
            phase = match phase {
                FollowPhase::Waiting if line.contains(&start) => FollowPhase::Following,
                FollowPhase::Following if stop.as_ref().is_some_and(|stop| line.contains(stop)) => FollowPhase::Done,
                FollowPhase::Waiting | FollowPhase::Following | FollowPhase::Done => phase,
            };
        }
        if self.follow != Some(phase) {
            self.follow = Some(phase);
            // Following, or what comes after it, is the latest plan now.
            self.line_then = None;
            self.start_afresh();
        }
    }

    /// Heads for `goal` along a route round walls and obstacles: planned when the goal
    /// changes, each corner passed at full speed, the last one walked up to.
    fn walk_to(&mut self, goal: Point2<f64>, senses: &Senses<'_>, intent: &mut Intent) {
        let me = senses.me.position;
        if self.route_goal != Some(goal) {
            self.route_ahead = (senses.route)(me, goal, senses.radius).unwrap_or_else(|| vec![goal]);
            self.route_goal = Some(goal);
        }
        while self.route_ahead.len() > 1 && (self.route_ahead[0] - me).norm() < CORNER {
            self.route_ahead.remove(0);
        }
        let next = self.route_ahead.first().copied().unwrap_or(goal);
        intent.goal = Some(next);
        intent.through = self.route_ahead.len() > 1;
    }

    /// A random free point in the area, from the person's own stream.
    fn pick_wander_goal(&mut self, area: Option<(Point2<f64>, Point2<f64>)>, senses: &Senses<'_>) -> Point2<f64> {
        let size = senses.map.size();
        let (lo, hi) = area.unwrap_or((Point2::origin(), Point2::new(size.x, size.y)));
        let mut rng = SimRng::new(self.rng_seed, Stream::Person, (self.person as u64) << 32 | self.wander_count);
        self.wander_count += 1;
        for _ in 0..64 {
            let p = Point2::new(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y));
            if !senses.map.blocked(p, senses.radius + 0.2) {
                return p;
            }
        }
        senses.me.position
    }

    /// Whether a feint turned back since the last call.
    pub fn take_feint(&mut self) -> bool {
        std::mem::take(&mut self.feinted)
    }

    /// The lines this person says this step, in file order. `hears_robot` says whether
    /// the robot is near enough for this person to hear what it says. A line with a
    /// `then` makes that their plan from the next step, afresh, and ends any following;
    /// of two such lines in one step, the later in the file holds.
    pub fn speak(
        &mut self,
        spec: &PersonSpec,
        time: f64,
        robot_distance: f64,
        hears_robot: bool,
        robot_lines: &[(f64, String)],
    ) -> Vec<String> {
        let mut said = Vec::new();
        let mut taken_up = None;
        for (i, line) in spec.speech.iter().enumerate() {
            let previous = i.checked_sub(1).and_then(|p| self.lines[p].said_at);
            let state = &mut self.lines[i];
            let may = line.repeat || state.said_at.is_none();
            let fire = match &line.when {
                SpeechTrigger::At(t) => state.said_at.is_none() && time >= *t,
                SpeechTrigger::RobotWithin(d) => {
                    let inside = robot_distance <= *d;
                    let entered = inside && !state.inside;
                    state.inside = inside;
                    entered && may
                }
                SpeechTrigger::RobotSaid(pattern) => {
                    let pattern = pattern.to_lowercase();
                    if may && state.pending.is_none() && hears_robot {
                        if let Some((at, _)) = robot_lines.iter().find(|(_, l)| l.to_lowercase().contains(&pattern)) {
                            state.pending = Some(at + ANSWER_DELAY);
                        }
                    }
                    match state.pending {
                        Some(at) if time >= at => {
                            state.pending = None;
                            true
                        }
                        Some(_) | None => false,
                    }
                }
                SpeechTrigger::After(delay) => match previous {
                    Some(prev) if time >= prev + delay && state.answered != Some(prev) && may => {
                        state.answered = Some(prev);
                        true
                    }
                    Some(_) | None => false,
                },
            };
            if fire {
                state.said_at = Some(time);
                self.speaking_until = self.speaking_until.max(time) + stdx::speech::speaking_time(&line.text);
                said.push(line.text.clone());
                if line.then.is_some() {
                    taken_up = Some(i);
                }
            }
        }
        if taken_up.is_some() {
            self.line_then = taken_up;
            if self.follow == Some(FollowPhase::Following) {
                self.follow = Some(FollowPhase::Done);
            }
            self.start_afresh();
        }
        said
    }
}

fn face(facing: &Facing, senses: &Senses<'_>, intent: &mut Intent) {
    match facing {
        Facing::Robot => {
            intent.face_towards = Some(senses.robot.position);
            intent.look_at = Some(senses.robot.position);
        }
        Facing::Heading(h) => intent.face_heading = Some(*h),
        Facing::Place { at, .. } => intent.face_towards = Some(*at),
    }
}

/// How one person's walk departs from the scenario's layout, each part from −1 to 1.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RouteJitter {
    /// The lateral offset of the first point, in units of [`LATERAL_JITTER`].
    pub first: f64,
    /// The lateral offset of the second point, the same way.
    pub second: f64,
    /// The start point's bearing from the robot, turned about it by up to [`BEARING_JITTER`].
    pub bearing: f64,
}

/// The shortest distance a scenario is laid out at, metres: nearer, its points would
/// crowd the robot (meeting stops at 1.2 m). The loader refuses less.
pub const SHORTEST_LAYOUT: f64 = 1.5;

/// How far a walk's lateral offsets vary between people, metres.
pub const LATERAL_JITTER: f64 = 0.3;
/// How far a walk's start bearing varies between people, radians (5°): people set off
/// from a little further round, not all from one spot.
pub const BEARING_JITTER: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// Lays out an interaction scenario in the robot's frame (x forward, y left), `distance`
/// metres out, then turns it into world points. Returns the start pose and the route.
/// `jitter` varies the lateral offsets and the start's bearing a little between people.
pub fn interaction_route(
    scenario: Interaction,
    distance: f64,
    robot: &Pose,
    jitter: RouteJitter,
) -> (Pose, Vec<Point2<f64>>) {
    // the loader refuses less; a scenario built in code gets the shortest layout
    let d = distance.max(SHORTEST_LAYOUT);
    let (j1, j2) = (jitter.first * LATERAL_JITTER, jitter.second * LATERAL_JITTER);
    let mut local: Vec<(f64, f64)> = match scenario {
        Interaction::CrossLeft => vec![(d * 0.6 + j1, -d), (d * 0.6 + j2, d)],
        Interaction::CrossRight => vec![(d * 0.6 + j1, d), (d * 0.6 + j2, -d)],
        // Meeting ends, and leaving starts, at the edge of Hall's personal zone (1.2 m):
        // where people stand to talk, and clear of a forward arm.
        Interaction::Meet => vec![(d, j1), (1.2, 0.0)],
        Interaction::Leave => vec![(1.2, j1), (d + 2.0, j2)],
        Interaction::AvoidLeft => vec![(d, j1), (1.6, 0.8), (0.0, 1.1), (-d * 0.5, 1.1 + j2.abs())],
        Interaction::AvoidRight => vec![(d, j1), (1.6, -0.8), (0.0, -1.1), (-d * 0.5, -1.1 - j2.abs())],
        Interaction::TowardsLeft => vec![(d, 0.5 + j1), (0.2, 1.0)],
        Interaction::TowardsRight => vec![(d, -0.5 + j1), (0.2, -1.0)],
        Interaction::Stand => vec![(d * 0.6 + j1, j2)],
    };
    let (sin, cos) = (jitter.bearing * BEARING_JITTER).sin_cos();
    let (x, y) = local[0];
    local[0] = (x * cos - y * sin, x * sin + y * cos);
    let points: Vec<Point2<f64>> = local.iter().map(|&(x, y)| robot.to_world(Vector2::new(x, y))).collect();
    let start = points[0];
    let heading = match points.get(1) {
        Some(next) => (next.y - start.y).atan2(next.x - start.x),
        None => (robot.position.y - start.y).atan2(robot.position.x - start.x),
    };
    (Pose { position: start, heading }, points[1..].to_vec())
}

/// Where a hand reaches on the arm (`points`: the shoulder, each joint, the tip): the
/// middle of link `link`, or with no link named, three quarters of the way out from the
/// shoulder to the tip (the outer half, where a hand meets an arm held out).
fn touch_target(points: &[Point2<f64>], link: Option<usize>) -> Point2<f64> {
    let (Some(base), Some(tip)) = (points.first(), points.last()) else { return Point2::origin() };
    match link {
        Some(link) if link + 1 < points.len() => nalgebra::center(&points[link], &points[link + 1]),
        Some(_) | None => base + (tip - base) * 0.75,
    }
}
