//! The world: physics, the robot and the people, stepped together at a fixed rate.
//!
//! One `step` is one physics step (1/50 s by default). In each: people appear or leave,
//! decide, speak and walk; the robot's drive and arm move towards their commands; rapier
//! resolves contacts; and what happened becomes events. Nothing here reads the wall
//! clock or an unseeded generator, so a run is a function of the scenario and the seed.

use crate::chain::Push;
use crate::geometry::{Point2, Pose, Vector2};
use crate::human::face::face_identity;
use crate::human::mind::{interaction_route, Intent, Mind, RouteJitter, Senses};
use crate::human::route::Router;
use crate::human::walk::{desired_velocity, SocialForce, Walker};
use crate::map::{GridError, OccupancyGrid, StaticMap};
use crate::physics::{Physics, ARM_RADIUS, HAND_RADIUS};
use crate::record::{Recording, Sample};
use crate::rng::{SimRng, Stream};
use crate::robot::{Arm, ArmMode, Drive};
use crate::scenario::{Behaviour, Command, Scenario};
use crate::sensors::microphone::Utterance;
use crate::state::{Activity, BodyPart, Event, JointState, PersonState, RobotState, TimedEvent};
use std::cell::RefCell;
use std::collections::VecDeque;
use stdx::angle::wrap;

/// How long a person's arm is, shoulder to hand, as a share of their height.
const ARM_SHARE: f64 = 0.26;
/// The push a touching hand puts on the arm, newtons.
const TOUCH_FORCE: f64 = 12.0;
/// Steps without contact before a touch counts as released (0.2 s at 50 Hz).
const RELEASE_STEPS: u64 = 10;
/// How fast a body turns towards where it walks or looks, rad/s.
const BODY_TURN_RATE: f64 = 4.0;
/// How far the head turns from the body, radians.
const MAX_HEAD_TURN: f64 = 75.0 * std::f64::consts::PI / 180.0;
/// Stride length, metres (REFERENCE E.3: a step is about 0.6 m).
const STEP_LENGTH: f64 = 0.6;

/// The simulated world.
pub struct World {
    scenario: Scenario,
    dt: f64,
    step: u64,
    map: StaticMap,
    physics: Physics,
    model: SocialForce,
    robot: RobotState,
    drive: Drive,
    arm: Arm,
    people: Vec<PersonState>,
    minds: Vec<Mind>,
    /// Contacts as of the last step: (body, arm) per person, debounced.
    touching: Vec<(bool, bool)>,
    /// The last step each person's (body, arm) contact was sensed.
    last_contact: Vec<(u64, u64)>,
    bumped: bool,
    events: Vec<TimedEvent>,
    utterances: Vec<Utterance>,
    /// What the robot said since the people last listened.
    robot_lines: Vec<(f64, String)>,
    /// The next scripted command `record` applies.
    next_command: usize,
    /// Route planners for people, one per body radius, built when first needed.
    routers: RefCell<Vec<(f64, Router)>>,
    /// The arm's joint states of the last [`ARM_LOG`] steps, as a driver buffers them.
    arm_log: VecDeque<ArmLogEntry>,
}

/// Physics steps of joint states the world keeps: 5 s at 50 Hz.
const ARM_LOG: usize = 250;

/// One physics step of the arm: its joints after the step and the velocities commanded
/// during it. The sensors' reading is made when asked for (its noise is a function of the
/// seed and the step), so stepping a world whose arm nobody reads costs no noise draws.
#[derive(Clone, Debug, PartialEq)]
struct ArmLogEntry {
    time: f64,
    step: u64,
    joints: Vec<JointState>,
    commands: Vec<f64>,
}

impl World {
    /// Builds the world at time 0 from a validated scenario (its `seed` is the run's seed).
    pub fn new(scenario: Scenario) -> World {
        let mut scenario = scenario;
        // The loader keeps the rate within 1..10,000 Hz; a scenario built in code gets the
        // usual 50 Hz rather than a division by zero.
        let hz = scenario.physics_hz;
        let dt = if hz.is_finite() && hz >= 1.0 { 1.0 / hz } else { 0.02 };
        let seed = scenario.seed;
        let robot_start = scenario.robot.start;
        let mut minds = Vec::new();
        let mut phases = vec![0.0; scenario.people.len()];
        for (id, person) in scenario.people.iter_mut().enumerate() {
            let mut route = Vec::new();
            if let Behaviour::Interaction { scenario: which, distance } = person.behaviour {
                let mut rng = SimRng::new(seed, Stream::Person, id as u64);
                let jitter = RouteJitter {
                    first: rng.range(-1.0, 1.0),
                    second: rng.range(-1.0, 1.0),
                    bearing: rng.range(-1.0, 1.0),
                };
                let (start, points) = interaction_route(which, distance, &robot_start, jitter);
                // people set off at any point of their stride, not all on the same foot
                phases[id] = rng.range(0.0, 1.0);
                person.start = start;
                route = points;
            }
            minds.push(Mind::new(person, id, seed, route));
        }
        let map = StaticMap::new(&scenario);
        let physics = Physics::new(&scenario, dt);
        let people = scenario
            .people
            .iter()
            .enumerate()
            .map(|(id, spec)| PersonState {
                id,
                name: spec.name.clone(),
                activity: Activity::Absent,
                position: spec.start.position,
                velocity: Vector2::zeros(),
                body_heading: spec.start.heading,
                face_heading: spec.start.heading,
                height: spec.height,
                radius: spec.radius,
                gait_phase: phases[id],
                reach: 0.0,
                interaction: match spec.behaviour {
                    Behaviour::Interaction { scenario, .. } => Some(scenario),
                    Behaviour::Stand { .. }
                    | Behaviour::Waypoints { .. }
                    | Behaviour::GoTo { .. }
                    | Behaviour::Wander { .. } => None,
                },
                identity: face_identity(spec.face_seed),
            })
            .collect::<Vec<_>>();
        let arm = Arm::new(&scenario.robot.arm, scenario.seed);
        let robot = robot_state(&scenario, scenario.robot.start, 0.0, 0.0, &arm);
        // the arm at the start, before any step: what a driver reports on connecting
        let arm_log = VecDeque::from([ArmLogEntry {
            time: 0.0,
            step: 0,
            joints: robot.arm.clone(),
            commands: arm.commands().to_vec(),
        }]);
        let touching = vec![(false, false); people.len()];
        let last_contact = vec![(0, 0); people.len()];
        World {
            dt,
            step: 0,
            map,
            physics,
            model: SocialForce::default(),
            robot,
            drive: Drive::new(),
            arm,
            people,
            minds,
            touching,
            last_contact,
            bumped: false,
            events: Vec::new(),
            utterances: Vec::new(),
            robot_lines: Vec::new(),
            next_command: 0,
            routers: RefCell::new(Vec::new()),
            arm_log,
            scenario,
        }
    }

    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Seconds since the start.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    /// Physics steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Seconds per physics step.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The simulated time of day, seconds after midnight (a run past midnight wraps).
    pub fn time_of_day(&self) -> f64 {
        (self.scenario.clock_start + self.time()).rem_euclid(86_400.0)
    }

    pub fn robot(&self) -> &RobotState {
        &self.robot
    }

    pub fn people(&self) -> &[PersonState] {
        &self.people
    }

    /// Every event so far, in order.
    pub fn events(&self) -> &[TimedEvent] {
        &self.events
    }

    /// The static map (walls and obstacles) for geometric queries.
    pub fn map(&self) -> &StaticMap {
        &self.map
    }

    /// The map rasterised for planners at `resolution` metres per cell.
    pub fn occupancy(&self, resolution: f64) -> Result<OccupancyGrid, GridError> {
        OccupancyGrid::new(&self.map, resolution)
    }

    /// Everything people said, in order, with where the robot was (the microphone filters
    /// it by earshot).
    pub fn utterances(&self) -> &[Utterance] {
        &self.utterances
    }

    /// The present person nearest the robot, if anyone is there.
    pub fn nearest_person(&self) -> Option<usize> {
        let robot = self.robot.pose.position;
        (0..self.people.len()).filter(|&id| self.people[id].present()).min_by(|&a, &b| {
            let d = |id: usize| (self.people[id].position - robot).norm();
            d(a).total_cmp(&d(b))
        })
    }

    /// Has `person` say `text` now, as if their script said it (a user typing for them,
    /// `arbor run --interactive`); their own script is not triggered by it. `false` when
    /// they are not present.
    pub fn say_as(&mut self, person: usize, text: &str) -> bool {
        if !self.people.get(person).is_some_and(|p| p.present()) {
            return false;
        }
        let offset = self.people[person].position - self.robot.pose.position;
        let bearing = wrap(offset.y.atan2(offset.x) - self.robot.pose.heading);
        let (heard_bearing, loudness) =
            crate::sensors::microphone::measure(self.scenario.seed, self.step, person, offset.norm(), bearing);
        self.utterances.push(Utterance {
            step: self.step,
            time: self.time(),
            person,
            speaker: self.people[person].name.clone(),
            text: text.to_string(),
            distance: offset.norm(),
            bearing,
            heard_bearing,
            loudness,
        });
        self.push(Event::Said { person, text: text.to_string() });
        true
    }

    /// What the robot's microphone picked up after step `since` (exclusive): utterances of
    /// people within earshot when they spoke.
    pub fn heard_since(&self, since: u64) -> impl Iterator<Item = &Utterance> {
        let earshot = self.scenario.robot.earshot;
        self.utterances.iter().filter(move |u| u.step > since && u.distance <= earshot)
    }

    /// Whether `person` is walking after the robot now (asked to by `follows`); false for
    /// anyone else, and for a number that is nobody.
    pub fn following(&self, person: usize) -> bool {
        self.minds.get(person).is_some_and(|m| m.following()) && self.people.get(person).is_some_and(|p| p.present())
    }

    /// Who touches which part of the robot now.
    pub fn contacts(&self) -> Vec<(usize, BodyPart)> {
        let mut out = Vec::new();
        for (person, &(body, arm)) in self.touching.iter().enumerate() {
            if body {
                out.push((person, BodyPart::Body));
            }
            if arm {
                out.push((person, BodyPart::Arm));
            }
        }
        out
    }

    /// Carries out a robot command.
    pub fn apply(&mut self, command: &Command) {
        let now = self.time();
        match command {
            Command::Drive { v, w } => self.drive.command(&self.scenario.robot, *v, *w),
            Command::Stop => self.drive.command(&self.scenario.robot, 0.0, 0.0),
            // A command that is not a number (or a sweep of no duration) holds the arm
            // where it is rather than poisoning the joint.
            Command::ArmTo { angles, pace }
                if angles.iter().all(|a| a.is_finite()) && pace.is_finite() && *pace > 0.0 =>
            {
                self.arm.go_to(angles, pace.min(1.0))
            }
            Command::ArmVelocity(rates) if rates.iter().all(|r| r.is_finite()) => self.arm.turn_at(rates),
            Command::ArmSweep(sweep)
                if sweep.from.is_finite() && sweep.to.is_finite() && sweep.period.is_finite() && sweep.period > 0.0 =>
            {
                self.arm.mode = ArmMode::Sweep { sweep: *sweep, since: now, hold: self.arm.angles().to_vec() }
            }
            Command::ArmBabble => self.arm.mode = ArmMode::Babble,
            Command::ArmTo { .. } | Command::ArmVelocity(_) | Command::ArmSweep(_) => self.arm.hold(),
            Command::Say(text) => {
                self.robot_lines.push((now, text.clone()));
                self.push(Event::RobotSaid { text: text.clone() });
            }
        }
    }

    /// Applies the scenario's scripted commands that are due by now.
    pub fn apply_due_commands(&mut self) {
        let now = self.time() + self.dt * 0.5;
        while let Some(timed) = self.scenario.commands.get(self.next_command) {
            if timed.at > now {
                break;
            }
            let command = timed.command.clone();
            self.next_command += 1;
            self.apply(&command);
        }
    }

    fn push(&mut self, event: Event) {
        self.events.push(TimedEvent { step: self.step, time: self.time(), event });
    }

    /// Advances the world by one physics step.
    pub fn step(&mut self) {
        let now = self.time();
        self.update_presence(now);
        let intents = self.decide(now);
        self.walk(&intents);
        self.drive.update(&self.scenario.robot, self.dt);
        self.physics.drive(&self.robot.pose, self.drive.speed, self.drive.turn_rate);
        let pushes = self.arm_pushes();
        self.arm.update(now + self.dt, self.dt, &pushes);
        self.physics.step();
        self.step += 1;
        let pose = self.physics.robot_pose().unwrap_or(self.robot.pose);
        let pose = Pose { heading: wrap(pose.heading), ..pose };
        self.robot = robot_state(&self.scenario, pose, self.drive.speed, self.drive.turn_rate, &self.arm);
        self.physics.place_arm(&self.robot.arm_points);
        self.detect_contacts();
        self.speak();
        if self.arm_log.len() == ARM_LOG {
            self.arm_log.pop_front();
        }
        let entry = ArmLogEntry {
            time: self.time(),
            step: self.step,
            joints: self.robot.arm.clone(),
            commands: self.arm.commands().to_vec(),
        };
        self.arm_log.push_back(entry);
    }

    /// Steps until `seconds` have passed.
    pub fn run_for(&mut self, seconds: f64) {
        let end = self.step + (seconds / self.dt).round().max(0.0) as u64;
        while self.step < end {
            self.step();
        }
    }

    /// Runs `seconds` with the scenario's scripted commands, sampling poses every
    /// `interval` seconds for pictures.
    pub fn record(&mut self, seconds: f64, interval: f64) -> Recording {
        let every = ((interval / self.dt).round() as u64).max(1);
        let end = self.step + (seconds / self.dt).round().max(0.0) as u64;
        let first_event = self.events.len();
        let mut samples = vec![self.sample()];
        while self.step < end {
            self.apply_due_commands();
            self.step();
            if self.step.is_multiple_of(every) || self.step == end {
                samples.push(self.sample());
            }
        }
        Recording { interval: every as f64 * self.dt, samples, events: self.events[first_event..].to_vec() }
    }

    /// The world now, as a recording keeps it.
    pub fn sample(&self) -> Sample {
        Sample {
            time: self.time(),
            robot: self.robot.pose,
            arm: self.robot.arm_points.clone(),
            people: self
                .people
                .iter()
                .map(|p| p.present().then_some(Pose { position: p.position, heading: p.body_heading }))
                .collect(),
        }
    }

    /// Brings in the people due by now, as the next step would (and it then does nothing
    /// more for them): a controller that looks before the first step sees who is there.
    pub fn admit_people(&mut self) {
        self.update_presence(self.time());
    }

    fn update_presence(&mut self, now: f64) {
        for id in 0..self.people.len() {
            let spec = &self.scenario.people[id];
            // Someone leaves at their `leave` time, or at the end of a `leave_at_end` walk,
            // and does not come back.
            let should =
                now + 1e-9 >= spec.appear && spec.leave.is_none_or(|leave| now < leave) && !self.minds[id].departing();
            let is = self.people[id].present();
            if should && !is {
                let start = spec.start;
                let person = &mut self.people[id];
                person.activity = Activity::Standing;
                person.position = start.position;
                person.body_heading = start.heading;
                person.face_heading = start.heading;
                person.velocity = Vector2::zeros();
                self.physics.set_present(id, true);
                self.physics.place_person(id, start.position, start.position);
                self.push(Event::Appeared { person: id });
            } else if !should && is {
                self.people[id].activity = Activity::Absent;
                self.physics.set_present(id, false);
                let (body, arm) = std::mem::take(&mut self.touching[id]);
                if body {
                    self.push(Event::Released { person: id, part: BodyPart::Body });
                }
                if arm {
                    self.push(Event::Released { person: id, part: BodyPart::Arm });
                }
                self.push(Event::Left { person: id });
            }
        }
    }

    fn decide(&mut self, now: f64) -> Vec<Option<Intent>> {
        let mut intents = Vec::with_capacity(self.people.len());
        let (map, routers) = (&self.map, &self.routers);
        // Routers are built the first time someone of that radius needs a way round.
        let route = |from: Point2<f64>, to: Point2<f64>, radius: f64| {
            if map.segment_clear(from, to, radius) {
                return Some(vec![to]);
            }
            let mut routers = routers.borrow_mut();
            let index = match routers.iter().position(|(r, _)| *r == radius) {
                Some(i) => i,
                None => {
                    routers.push((radius, Router::new(map, radius)));
                    routers.len() - 1
                }
            };
            routers[index].1.route(map, from, to)
        };
        for id in 0..self.people.len() {
            if !self.people[id].present() {
                intents.push(None);
                continue;
            }
            let person = &self.people[id];
            let senses = Senses {
                time: now,
                me: Pose { position: person.position, heading: person.body_heading },
                velocity: person.velocity,
                robot: self.robot.pose,
                arm: &self.robot.arm_points,
                touching_arm: self.touching[id].1,
                robot_lines: &self.robot_lines,
                map: &self.map,
                radius: person.radius,
                route: &route,
                ignores_robot: self.scenario.people_ignore_robot,
            };
            intents.push(Some(self.minds[id].decide(&self.scenario.people[id], &senses)));
        }
        intents
    }

    /// Moves every present person one step by the social-force model.
    fn walk(&mut self, intents: &[Option<Intent>]) {
        let robot = Walker {
            position: self.robot.pose.position,
            velocity: self.robot.pose.forward() * self.drive.speed,
            radius: self.robot.radius,
            weight: 1.0,
        };
        let walkers: Vec<Walker> = self
            .people
            .iter()
            .map(|p| Walker {
                position: p.position,
                velocity: p.velocity,
                radius: p.radius,
                weight: if p.present() { 1.0 } else { 0.0 },
            })
            .collect();
        let mut others: Vec<Walker> = Vec::with_capacity(walkers.len() + 1);
        for (id, intent) in intents.iter().enumerate() {
            let Some(intent) = intent else { continue };
            let spec = &self.scenario.people[id];
            others.clear();
            others.extend(walkers.iter().enumerate().filter(|&(j, w)| j != id && w.weight > 0.0).map(|(_, w)| *w));
            others.push(Walker { weight: intent.robot_weight, ..robot });
            let me = walkers[id];
            let desired = match intent.goal {
                // A route's corner: keep walking speed through it.
                Some(g) if intent.through => (g - me.position).try_normalize(1e-9).unwrap_or_default() * spec.speed,
                Some(g) => desired_velocity(me.position, g, spec.speed),
                None => Vector2::zeros(),
            };
            let acceleration = self.model.acceleration(&me, desired, &others, &self.map);
            let (mut position, mut velocity) = self.model.integrate(&me, acceleration, spec.speed, self.dt);
            if intent.goal.is_none() {
                // Standing still: strong pushes (a crowd, a wall) move a person; the faint
                // pull of far potentials does not make them creep.
                velocity *= 0.8;
                if velocity.norm() < 0.02 {
                    velocity = Vector2::zeros();
                }
                position = me.position + velocity * self.dt;
            }
            // Never through a wall: push the body back out along the surface normal.
            if let Some(nearest) = self.map.nearest(position) {
                if nearest.distance < spec.radius {
                    position += nearest.away * (spec.radius - nearest.distance);
                }
            }
            let size = self.map.size();
            position.x = position.x.clamp(spec.radius, (size.x - spec.radius).max(spec.radius));
            position.y = position.y.clamp(spec.radius, (size.y - spec.radius).max(spec.radius));
            let person = &mut self.people[id];
            person.velocity = (position - me.position) / self.dt;
            person.position = position;
            let speed = person.velocity.norm();
            let body_target = if speed > 0.15 {
                Some(person.velocity.y.atan2(person.velocity.x))
            } else {
                intent.face_towards.map(|t| (t.y - position.y).atan2(t.x - position.x)).or(intent.face_heading)
            };
            if let Some(target) = body_target {
                person.body_heading = turn_towards(person.body_heading, target, BODY_TURN_RATE * self.dt);
            }
            let look = intent.look_at.map_or(person.body_heading, |t| (t.y - position.y).atan2(t.x - position.x));
            let head = wrap(look - person.body_heading).clamp(-MAX_HEAD_TURN, MAX_HEAD_TURN);
            person.face_heading =
                turn_towards(person.face_heading, wrap(person.body_heading + head), 2.0 * BODY_TURN_RATE * self.dt);
            person.reach = intent.reach;
            if speed > 0.15 {
                person.activity = Activity::Walking;
                person.gait_phase = (person.gait_phase + speed / (2.0 * STEP_LENGTH) * self.dt).fract();
            } else if person.activity != Activity::Touching {
                person.activity = Activity::Standing;
            }
            let hand = hand_position(person);
            self.physics.move_person(id, position, hand);
        }
    }

    /// The pushes of the hands on the arm now: each touching hand presses on the nearest
    /// point of the nearest link with `TOUCH_FORCE`, across the link and away from the
    /// person's side of it, in the arm's mount frame.
    fn arm_pushes(&self) -> Vec<Push> {
        let points = &self.robot.arm_points;
        let heading = self.robot.pose.heading;
        let mut out = Vec::new();
        for (id, &(_, arm)) in self.touching.iter().enumerate() {
            if !arm {
                continue;
            }
            let hand = hand_position(&self.people[id]);
            let nearest = points
                .windows(2)
                .enumerate()
                .map(|(link, ends)| {
                    let d = ends[1] - ends[0];
                    let along = if d.norm_squared() > 1e-12 {
                        ((hand - ends[0]).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    let at = ends[0] + d * along;
                    (link, along * d.norm(), (hand - at).norm(), d)
                })
                .min_by(|a, b| a.2.total_cmp(&b.2));
            let Some((link, along, _, d)) = nearest else { continue };
            let Some(dir) = d.try_normalize(1e-9) else { continue };
            let across = Vector2::new(-dir.y, dir.x);
            let side = (hand - points[link]).dot(&across);
            // into the mount frame, where the chain's dynamics are written
            let force = crate::geometry::rotate(across * (-side.signum() * TOUCH_FORCE), -heading);
            out.push(Push { link, along, force });
        }
        out
    }

    fn detect_contacts(&mut self) {
        let bumped = self.physics.robot_touches_static();
        if bumped && !self.bumped {
            self.push(Event::Bumped);
        }
        self.bumped = bumped;
        for id in 0..self.people.len() {
            if !self.people[id].present() {
                continue;
            }
            let sensed = (self.physics.person_touches_robot(id), self.physics.person_touches_arm(id));
            let last = &mut self.last_contact[id];
            if sensed.0 {
                last.0 = self.step;
            }
            if sensed.1 {
                last.1 = self.step;
            }
            // A contact ends only after it has been gone for a moment, as a contact sensor
            // debounces: a hand on a moving arm loses and regains touch for a step or two.
            let held = |sensed: bool, was: bool, last: u64| sensed || (was && self.step - last < RELEASE_STEPS);
            let before = self.touching[id];
            let now = (held(sensed.0, before.0, last.0), held(sensed.1, before.1, last.1));
            for (was, is, part) in [(before.0, now.0, BodyPart::Body), (before.1, now.1, BodyPart::Arm)] {
                if is && !was {
                    self.push(Event::Touched { person: id, part });
                } else if was && !is {
                    self.push(Event::Released { person: id, part });
                }
            }
            self.touching[id] = now;
            if now.1 {
                self.people[id].activity = Activity::Touching;
            } else if self.people[id].activity == Activity::Touching {
                self.people[id].activity = Activity::Standing;
            }
        }
    }

    fn speak(&mut self) {
        let now = self.time();
        let lines = std::mem::take(&mut self.robot_lines);
        for id in 0..self.people.len() {
            if !self.people[id].present() {
                continue;
            }
            let offset = self.people[id].position - self.robot.pose.position;
            let distance = offset.norm();
            // People hear the robot as far as the robot hears them.
            let hears = distance <= self.scenario.robot.earshot;
            let said = self.minds[id].speak(&self.scenario.people[id], now, distance, hears, &lines);
            self.minds[id].listen(&self.scenario.people[id], hears, &lines);
            if self.minds[id].take_feint() {
                self.push(Event::Feinted { person: id });
            }
            for text in said {
                let bearing = wrap(offset.y.atan2(offset.x) - self.robot.pose.heading);
                let (heard_bearing, loudness) =
                    crate::sensors::microphone::measure(self.scenario.seed, self.step, id, distance, bearing);
                self.utterances.push(Utterance {
                    step: self.step,
                    time: now,
                    person: id,
                    speaker: self.people[id].name.clone(),
                    text: text.clone(),
                    distance,
                    bearing,
                    heard_bearing,
                    loudness,
                });
                self.push(Event::Said { person: id, text });
            }
        }
    }

    /// One stable line for an event, e.g. `t=3.20s  alice says "Hello"`.
    pub fn event_line(&self, event: &TimedEvent) -> String {
        let name = |id: usize| self.people.get(id).map_or("someone", |p| p.name.as_str());
        let what = match &event.event {
            Event::Appeared { person } => {
                let p = self.scenario.people.get(*person).map(|s| s.start.position).unwrap_or_else(Point2::origin);
                format!("{} appears at ({:.2}, {:.2})", name(*person), p.x, p.y)
            }
            Event::Left { person } => format!("{} leaves", name(*person)),
            Event::Said { person, text } => format!("{} says {:?}", name(*person), text),
            Event::RobotSaid { text } => format!("robot says {text:?}"),
            Event::Touched { person, part } => format!("{} touches the robot's {}", name(*person), part_name(*part)),
            Event::Released { person, part } => {
                format!("{} lets go of the robot's {}", name(*person), part_name(*part))
            }
            Event::Feinted { person } => format!("{} reaches for the arm and turns back", name(*person)),
            Event::Bumped => "robot bumps into a wall or obstacle".to_string(),
        };
        format!("t={:.2}s  {what}", event.time)
    }

    /// A line with the robot's and every present person's pose, for traces that must
    /// replay byte for byte.
    pub fn state_line(&self) -> String {
        let r = &self.robot;
        let mut line = format!(
            "t={:.2}s  robot ({:.4}, {:.4}, {:.2}°) v={:.3} arm={}",
            self.time(),
            r.pose.position.x,
            r.pose.position.y,
            r.pose.heading.to_degrees(),
            r.speed,
            r.arm.iter().map(|j| format!("{:.2}°", j.angle.to_degrees())).collect::<Vec<_>>().join(",")
        );
        for p in self.people.iter().filter(|p| p.present()) {
            line.push_str(&format!(
                "  {} ({:.4}, {:.4}, {:.1}°)",
                p.name,
                p.position.x,
                p.position.y,
                p.body_heading.to_degrees()
            ));
        }
        line
    }
}

fn part_name(part: BodyPart) -> &'static str {
    match part {
        BodyPart::Body => "body",
        BodyPart::Arm => "arm",
    }
}

/// Where a person's right hand is: at their side, or reaching forward by `reach`.
pub fn hand_position(person: &PersonState) -> Point2<f64> {
    let forward = Vector2::new(person.body_heading.cos(), person.body_heading.sin());
    let right = Vector2::new(forward.y, -forward.x);
    // an arm's length from shoulder to fingertips is about 0.26 of the stature (0.45 m at 1.75 m)
    let out = person.radius * 0.5 + person.reach * (ARM_SHARE * person.height + HAND_RADIUS + ARM_RADIUS);
    person.position + forward * out + right * (person.radius * 0.6 * (1.0 - person.reach))
}

fn turn_towards(current: f64, target: f64, max_step: f64) -> f64 {
    wrap(current + wrap(target - current).clamp(-max_step, max_step))
}

fn robot_state(scenario: &Scenario, pose: Pose, speed: f64, turn_rate: f64, arm: &Arm) -> RobotState {
    let spec = &scenario.robot;
    RobotState {
        pose,
        speed,
        turn_rate,
        radius: spec.radius,
        arm: arm.joints(),
        arm_points: spec.arm.points(&pose, arm.angles()),
    }
}

/// The robot's sensors, read from the world as it is now. Each reading's noise depends
/// only on the seed and the step, so reading a sensor never changes the world.
impl World {
    /// The range scan.
    pub fn scan(&self) -> crate::sensors::scan::Scan {
        crate::sensors::scan::scan(
            &self.physics,
            &self.scenario.robot.scan,
            &self.robot.pose,
            self.scenario.seed,
            self.step,
        )
    }

    /// What the camera sees now: faces, identity embeddings and body keypoints of the
    /// people in view (walls and obstacles hide people; so do other people).
    pub fn camera(&self) -> crate::sensors::camera::CameraFrame {
        let map = &self.map;
        crate::sensors::camera::observe(
            &self.scenario.robot.camera,
            &self.robot.pose,
            &self.people,
            &|a, b| map.sight_clear(a, b),
            self.scenario.seed,
            self.step,
        )
    }

    /// The arm's joints as their sensors read them now.
    pub fn joint_reading(&self) -> crate::sensors::joints::JointReading {
        crate::sensors::joints::read(&self.robot.arm, &self.scenario.robot.arm.noise, self.scenario.seed, self.step)
    }

    /// The arm's joint states of the last 5 s as its sensors read them, one a physics step
    /// (the start first), oldest first: each one's time, reading and the velocities
    /// commanded during its step.
    pub fn arm_log(&self) -> impl Iterator<Item = (f64, crate::sensors::joints::JointReading, &[f64])> {
        let noise = &self.scenario.robot.arm.noise;
        self.arm_log.iter().map(move |entry| {
            let reading = crate::sensors::joints::read(&entry.joints, noise, self.scenario.seed, entry.step);
            (entry.time, reading, entry.commands.as_slice())
        })
    }

    /// The velocities the arm's servos were last told, rad/s, one per joint: what the
    /// robot itself commanded, known without a sensor.
    pub fn arm_commands(&self) -> &[f64] {
        self.arm.commands()
    }

    /// The depth grid ahead of the robot.
    pub fn local_grid(&self) -> crate::sensors::grid::LocalGrid {
        let hands: Vec<Point2<f64>> = self.people.iter().map(hand_position).collect();
        crate::sensors::grid::local_grid(
            &self.map,
            &self.people,
            &hands,
            &self.robot.arm_points,
            &self.scenario.robot.grid,
            &self.robot.pose,
            self.scenario.seed,
            self.step,
        )
    }
}
