//! The world: physics, the robot and the people, stepped together at a fixed rate.
//!
//! One `step` is one physics step (1/50 s by default). In each: people appear or leave,
//! decide, speak and walk; each robot's drive and arm move towards their commands; rapier
//! resolves contacts; and what happened becomes events.
//!
//! A world holds one robot or several. The first is "the robot" of everything written
//! before worlds held several: `robot()`, the scripted commands, whom people face, follow
//! and touch. Every robot pushes people and is seen by the others' sensors; people hear
//! whichever robot speaks within its earshot. Nothing here reads the wall
//! clock or an unseeded generator, so a run is a function of the scenario and the seed.

use crate::chain::Push;
use crate::geometry::{Point2, Pose, Vector2};
use crate::human::face::face_identity;
use crate::human::mind::{interaction_route, Intent, Mind, RouteJitter, Senses};
use crate::human::reshape::RobotSeen;
use crate::human::route::Router;
use crate::human::walk::{desired_velocity, SocialForce, Walker};
use crate::map::{GridError, OccupancyGrid, StaticMap};
use crate::physics::{Physics, ARM_RADIUS, HAND_RADIUS};
use crate::record::{Recording, RobotSample, Sample};
use crate::rng::{SimRng, Stream};
use crate::robot::{Arm, ArmMode, Drive};
use crate::scenario::{Behaviour, Command, Scenario};
use crate::sensors::microphone::Utterance;
use crate::state::{
    Activity, BodyPart, Event, JointState, PersonState, ReshapeChange, ReshapeTruth, RobotState, TimedEvent,
};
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
    /// The robots in the scenario's order, the first first; never empty.
    robots: Vec<RobotBody>,
    people: Vec<PersonState>,
    minds: Vec<Mind>,
    events: Vec<TimedEvent>,
    /// What the robots said since the people last listened, with when.
    robot_lines: Vec<(f64, String)>,
    /// Which robot said each of `robot_lines`.
    robot_line_speakers: Vec<usize>,
    /// The next scripted command `record` applies.
    next_command: usize,
    /// Route planners for people, one per body radius, built when first needed.
    routers: RefCell<Vec<(f64, Router)>>,
}

/// One robot of the world: its body's state, drive and arm, its contacts and what it heard.
struct RobotBody {
    state: RobotState,
    drive: Drive,
    arm: Arm,
    /// The seed of this robot's own noise (`rng::robot_seed`).
    seed: u64,
    /// Contacts as of the last step: (body, arm) per person, debounced.
    touching: Vec<(bool, bool)>,
    /// The last step each person's (body, arm) contact was sensed.
    last_contact: Vec<(u64, u64)>,
    bumped: bool,
    /// What its microphone picked up: everything people said, with where this robot was.
    utterances: Vec<Utterance>,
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
                    | Behaviour::Wander { .. }
                    | Behaviour::Reshapable { .. } => None,
                },
                identity: face_identity(spec.face_seed),
            })
            .collect::<Vec<_>>();
        let robots = scenario
            .robots()
            .enumerate()
            .map(|(index, spec)| {
                let seed = crate::rng::robot_seed(scenario.seed, index);
                let arm = Arm::new(&spec.arm, seed);
                let state = robot_state(spec, spec.start, 0.0, 0.0, &arm);
                // the arm at the start, before any step: what a driver reports on connecting
                let arm_log = VecDeque::from([ArmLogEntry {
                    time: 0.0,
                    step: 0,
                    joints: state.arm.clone(),
                    commands: arm.commands().to_vec(),
                }]);
                RobotBody {
                    state,
                    drive: Drive::new(),
                    arm,
                    seed,
                    touching: vec![(false, false); people.len()],
                    last_contact: vec![(0, 0); people.len()],
                    bumped: false,
                    utterances: Vec::new(),
                    arm_log,
                }
            })
            .collect();
        World {
            dt,
            step: 0,
            map,
            physics,
            model: SocialForce::default(),
            robots,
            people,
            minds,
            events: Vec::new(),
            robot_lines: Vec::new(),
            robot_line_speakers: Vec::new(),
            next_command: 0,
            routers: RefCell::new(Vec::new()),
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

    /// The first robot (the only one of a world with `robot:`).
    pub fn robot(&self) -> &RobotState {
        &self.robots[0].state
    }

    /// How many robots the world holds (at least one).
    pub fn robot_count(&self) -> usize {
        self.robots.len()
    }

    /// Robot `index` (0 the first), if there is one.
    pub fn robot_at(&self, index: usize) -> Option<&RobotState> {
        self.robots.get(index).map(|r| &r.state)
    }

    /// Every robot, the first first.
    pub fn robots(&self) -> impl Iterator<Item = &RobotState> + '_ {
        self.robots.iter().map(|r| &r.state)
    }

    /// Robot `index`'s name, as its world file gives it (`robot` for a world of one).
    pub fn robot_name(&self, index: usize) -> &str {
        self.scenario.robot_at(index).map_or("robot", |r| r.name.as_str())
    }

    /// Robot `index`, or the first for an index that names no robot: the readers below
    /// take an index from code that got it from `robot_count`, and a wrong one must not
    /// bring a run down.
    fn body(&self, index: usize) -> &RobotBody {
        self.robots.get(index).unwrap_or(&self.robots[0])
    }

    fn spec(&self, index: usize) -> &crate::scenario::RobotSpec {
        self.scenario.robot_at(index).unwrap_or(&self.scenario.robot)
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

    /// Everything people said, in order, with where the first robot was (the microphone
    /// filters it by earshot).
    pub fn utterances(&self) -> &[Utterance] {
        &self.robots[0].utterances
    }

    /// The present person nearest the first robot, if anyone is there.
    pub fn nearest_person(&self) -> Option<usize> {
        self.nearest_person_to(0)
    }

    /// The present person nearest robot `robot`, if anyone is there.
    pub fn nearest_person_to(&self, robot: usize) -> Option<usize> {
        let robot = self.body(robot).state.pose.position;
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
        self.record_utterance(person, text.to_string());
        self.push(Event::Said { person, text: text.to_string() });
        true
    }

    /// Puts what `person` says now into every robot's microphone, each with its own
    /// distance, direction and noise.
    fn record_utterance(&mut self, person: usize, text: String) {
        let (step, time) = (self.step, self.time());
        let at = self.people[person].position;
        let speaker = self.people[person].name.clone();
        for robot in &mut self.robots {
            let offset = at - robot.state.pose.position;
            let distance = offset.norm();
            let bearing = wrap(offset.y.atan2(offset.x) - robot.state.pose.heading);
            let (heard_bearing, loudness) =
                crate::sensors::microphone::measure(robot.seed, step, person, distance, bearing);
            robot.utterances.push(Utterance {
                step,
                time,
                person,
                speaker: speaker.clone(),
                text: text.clone(),
                distance,
                bearing,
                heard_bearing,
                loudness,
            });
        }
    }

    /// What the first robot's microphone picked up after step `since` (exclusive):
    /// utterances of people within earshot when they spoke.
    pub fn heard_since(&self, since: u64) -> impl Iterator<Item = &Utterance> {
        self.heard_since_by(0, since)
    }

    /// [`World::heard_since`] for robot `robot`, by its own earshot.
    pub fn heard_since_by(&self, robot: usize, since: u64) -> impl Iterator<Item = &Utterance> {
        let earshot = self.spec(robot).earshot;
        self.body(robot).utterances.iter().filter(move |u| u.step > since && u.distance <= earshot)
    }

    /// Whether `person` is walking after the robot now (asked to by `follows`); false for
    /// anyone else, and for a number that is nobody.
    pub fn following(&self, person: usize) -> bool {
        self.minds.get(person).is_some_and(|m| m.following()) && self.people.get(person).is_some_and(|p| p.present())
    }

    /// A `reshapable` person's mood, curiosity, goal and arrival: the simulator's truth,
    /// for evaluators and tests scoring what the robots did. Skills never see it (they read
    /// people through `trait Robot`'s sensors). `None` for anyone else, and for a number
    /// that is nobody.
    pub fn reshaping(&self, person: usize) -> Option<ReshapeTruth> {
        self.minds.get(person).and_then(Mind::reshaping)
    }

    /// Who touches which part of the first robot now.
    pub fn contacts(&self) -> Vec<(usize, BodyPart)> {
        self.contacts_of(0)
    }

    /// Who touches which part of robot `robot` now.
    pub fn contacts_of(&self, robot: usize) -> Vec<(usize, BodyPart)> {
        let mut out = Vec::new();
        for (person, &(body, arm)) in self.body(robot).touching.iter().enumerate() {
            if body {
                out.push((person, BodyPart::Body));
            }
            if arm {
                out.push((person, BodyPart::Arm));
            }
        }
        out
    }

    /// Carries out a command of the first robot.
    pub fn apply(&mut self, command: &Command) {
        self.apply_to(0, command);
    }

    /// Carries out a command of robot `robot`; nothing for an index that names no robot.
    pub fn apply_to(&mut self, robot: usize, command: &Command) {
        let now = self.time();
        let (Some(spec), Some(body)) = (self.scenario.robot_at(robot), self.robots.get_mut(robot)) else { return };
        let arm = &mut body.arm;
        match command {
            Command::Drive { v, w } => body.drive.command(spec, *v, *w),
            Command::Stop => body.drive.command(spec, 0.0, 0.0),
            // A command that is not a number (or a sweep of no duration) holds the arm
            // where it is rather than poisoning the joint.
            Command::ArmTo { angles, pace }
                if angles.iter().all(|a| a.is_finite()) && pace.is_finite() && *pace > 0.0 =>
            {
                arm.go_to(angles, pace.min(1.0))
            }
            Command::ArmVelocity(rates) if rates.iter().all(|r| r.is_finite()) => arm.turn_at(rates),
            Command::ArmSweep(sweep)
                if sweep.from.is_finite() && sweep.to.is_finite() && sweep.period.is_finite() && sweep.period > 0.0 =>
            {
                arm.mode = ArmMode::Sweep { sweep: *sweep, since: now, hold: arm.angles().to_vec() }
            }
            Command::ArmBabble => arm.mode = ArmMode::Babble,
            Command::ArmTo { .. } | Command::ArmVelocity(_) | Command::ArmSweep(_) => arm.hold(),
            Command::Say(text) => {
                self.robot_lines.push((now, text.clone()));
                self.robot_line_speakers.push(robot);
                self.push_about(robot, Event::RobotSaid { text: text.clone() });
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
        self.push_about(0, event);
    }

    /// Records an event about robot `robot` (see `TimedEvent::robot`).
    fn push_about(&mut self, robot: usize, event: Event) {
        self.events.push(TimedEvent { step: self.step, time: self.time(), event, robot });
    }

    /// Advances the world by one physics step.
    pub fn step(&mut self) {
        let now = self.time();
        self.update_presence(now);
        let intents = self.decide(now);
        self.walk(&intents);
        // the hands' pushes as the arms were after the last step, before any arm moves
        let pushes: Vec<Vec<Push>> = (0..self.robots.len()).map(|index| self.arm_pushes(index)).collect();
        for ((index, spec), pushes) in self.scenario.robots().enumerate().zip(pushes) {
            let robot = &mut self.robots[index];
            robot.drive.update(spec, self.dt);
            self.physics.drive(index, &robot.state.pose, robot.drive.speed, robot.drive.turn_rate);
            robot.arm.update(now + self.dt, self.dt, &pushes);
        }
        self.physics.step();
        self.step += 1;
        let (time, step) = (self.time(), self.step);
        for (index, spec) in self.scenario.robots().enumerate() {
            let robot = &mut self.robots[index];
            let pose = self.physics.robot_pose(index).unwrap_or(robot.state.pose);
            let pose = Pose { heading: wrap(pose.heading), ..pose };
            robot.state = robot_state(spec, pose, robot.drive.speed, robot.drive.turn_rate, &robot.arm);
            self.physics.place_arm(index, &robot.state.arm_points);
        }
        self.detect_contacts();
        self.speak();
        for robot in &mut self.robots {
            if robot.arm_log.len() == ARM_LOG {
                robot.arm_log.pop_front();
            }
            let entry =
                ArmLogEntry { time, step, joints: robot.state.arm.clone(), commands: robot.arm.commands().to_vec() };
            robot.arm_log.push_back(entry);
        }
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
            robot: self.robot().pose,
            arm: self.robot().arm_points.clone(),
            other_robots: self.robots[1..]
                .iter()
                .map(|r| RobotSample { pose: r.state.pose, arm: r.state.arm_points.clone() })
                .collect(),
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
                for robot in 0..self.robots.len() {
                    let (body, arm) = std::mem::take(&mut self.robots[robot].touching[id]);
                    if body {
                        self.push_about(robot, Event::Released { person: id, part: BodyPart::Body });
                    }
                    if arm {
                        self.push_about(robot, Event::Released { person: id, part: BodyPart::Arm });
                    }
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
        let robots: Vec<RobotSeen> = self
            .robots
            .iter()
            .map(|r| RobotSeen {
                position: r.state.pose.position,
                velocity: r.state.pose.forward() * r.state.speed,
                radius: r.state.radius,
            })
            .collect();
        let mut news = Vec::new();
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
                robot: self.robots[0].state.pose,
                arm: &self.robots[0].state.arm_points,
                touching_arm: self.robots[0].touching[id].1,
                robot_lines: &self.robot_lines,
                map: &self.map,
                radius: person.radius,
                route: &route,
                ignores_robot: self.scenario.people_ignore_robot,
                robots: &robots,
                places: &self.scenario.places,
                reshaping: &self.scenario.reshaping,
            };
            intents.push(Some(self.minds[id].decide(&self.scenario.people[id], &senses)));
            news.extend(self.minds[id].take_reshape_news().into_iter().map(|change| (id, change)));
        }
        for (person, change) in news {
            self.push(Event::Reshaped { person, change });
        }
        intents
    }

    /// Moves every present person one step by the social-force model.
    fn walk(&mut self, intents: &[Option<Intent>]) {
        // every robot pushes people as the first does
        let robots: Vec<Walker> = self
            .robots
            .iter()
            .map(|r| Walker {
                position: r.state.pose.position,
                velocity: r.state.pose.forward() * r.drive.speed,
                radius: r.state.radius,
                weight: 1.0,
            })
            .collect();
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
        let mut others: Vec<Walker> = Vec::with_capacity(walkers.len() + robots.len());
        for (id, intent) in intents.iter().enumerate() {
            let Some(intent) = intent else { continue };
            let spec = &self.scenario.people[id];
            others.clear();
            others.extend(walkers.iter().enumerate().filter(|&(j, w)| j != id && w.weight > 0.0).map(|(_, w)| *w));
            others.extend(robots.iter().map(|robot| Walker { weight: intent.robot_weight, ..*robot }));
            let me = walkers[id];
            // (a share of 1 leaves the speed exactly as it was)
            let speed = spec.speed * intent.speed_share;
            let desired = match intent.goal {
                // A route's corner: keep walking speed through it.
                Some(g) if intent.through => (g - me.position).try_normalize(1e-9).unwrap_or_default() * speed,
                Some(g) => desired_velocity(me.position, g, speed),
                None => Vector2::zeros(),
            };
            let acceleration = self.model.acceleration(&me, desired, &others, &self.map);
            let (mut position, mut velocity) = self.model.integrate(&me, acceleration, speed, self.dt);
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

    /// The pushes of the hands on robot `robot`'s arm now: each touching hand presses on
    /// the nearest point of the nearest link with `TOUCH_FORCE`, across the link and away
    /// from the person's side of it, in the arm's mount frame.
    fn arm_pushes(&self, robot: usize) -> Vec<Push> {
        let robot = &self.robots[robot];
        let points = &robot.state.arm_points;
        let heading = robot.state.pose.heading;
        let mut out = Vec::new();
        for (id, &(_, arm)) in robot.touching.iter().enumerate() {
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
        for robot in 0..self.robots.len() {
            self.detect_contacts_of(robot);
        }
        // a person touches as long as they touch any robot's arm
        for id in 0..self.people.len() {
            if !self.people[id].present() {
                continue;
            }
            if self.robots.iter().any(|r| r.touching[id].1) {
                self.people[id].activity = Activity::Touching;
            } else if self.people[id].activity == Activity::Touching {
                self.people[id].activity = Activity::Standing;
            }
        }
    }

    fn detect_contacts_of(&mut self, robot: usize) {
        let bumped = self.physics.robot_touches_static(robot);
        if bumped && !self.robots[robot].bumped {
            self.push_about(robot, Event::Bumped);
        }
        self.robots[robot].bumped = bumped;
        let step = self.step;
        for id in 0..self.people.len() {
            if !self.people[id].present() {
                continue;
            }
            let sensed = (self.physics.person_touches_robot(robot, id), self.physics.person_touches_arm(robot, id));
            let body = &mut self.robots[robot];
            let last = &mut body.last_contact[id];
            if sensed.0 {
                last.0 = self.step;
            }
            if sensed.1 {
                last.1 = self.step;
            }
            // A contact ends only after it has been gone for a moment, as a contact sensor
            // debounces: a hand on a moving arm loses and regains touch for a step or two.
            let held = |sensed: bool, was: bool, last: u64| sensed || (was && step - last < RELEASE_STEPS);
            let last = *last;
            let before = body.touching[id];
            let now = (held(sensed.0, before.0, last.0), held(sensed.1, before.1, last.1));
            body.touching[id] = now;
            for (was, is, part) in [(before.0, now.0, BodyPart::Body), (before.1, now.1, BodyPart::Arm)] {
                if is && !was {
                    self.push_about(robot, Event::Touched { person: id, part });
                } else if was && !is {
                    self.push_about(robot, Event::Released { person: id, part });
                }
            }
        }
    }

    fn speak(&mut self) {
        let now = self.time();
        let lines = std::mem::take(&mut self.robot_lines);
        let speakers = std::mem::take(&mut self.robot_line_speakers);
        let mut heard = Vec::new();
        for id in 0..self.people.len() {
            if !self.people[id].present() {
                continue;
            }
            let at = self.people[id].position;
            // People hear a robot as far as it hears them; `when_robot_within` is about the
            // nearest robot.
            let within: Vec<bool> = self
                .robots
                .iter()
                .zip(self.scenario.robots())
                .map(|(robot, spec)| (at - robot.state.pose.position).norm() <= spec.earshot)
                .collect();
            let distance =
                self.robots.iter().map(|r| (at - r.state.pose.position).norm()).fold(f64::INFINITY, f64::min);
            let hears = within.iter().any(|&w| w);
            heard.clear();
            heard.extend(lines.iter().zip(&speakers).filter(|(_, &robot)| within[robot]).map(|(line, _)| line.clone()));
            let said = self.minds[id].speak(&self.scenario.people[id], now, distance, hears, &heard);
            self.minds[id].listen(&self.scenario.people[id], hears, &heard);
            if self.minds[id].take_feint() {
                self.push(Event::Feinted { person: id });
            }
            for text in said {
                self.record_utterance(id, text.clone());
                self.push(Event::Said { person: id, text });
            }
        }
    }

    /// One stable line for an event, e.g. `t=3.20s  alice says "Hello"`. In a world of
    /// several robots, a robot's event names it: `robot stool says "Hello"`.
    pub fn event_line(&self, event: &TimedEvent) -> String {
        let name = |id: usize| self.people.get(id).map_or("someone", |p| p.name.as_str());
        let several = self.robots.len() > 1;
        let robot = if several { format!("robot {}", self.robot_name(event.robot)) } else { "robot".to_string() };
        let robots =
            if several { format!("robot {}'s", self.robot_name(event.robot)) } else { "the robot's".to_string() };
        let what = match &event.event {
            Event::Appeared { person } => {
                let p = self.scenario.people.get(*person).map(|s| s.start.position).unwrap_or_else(Point2::origin);
                format!("{} appears at ({:.2}, {:.2})", name(*person), p.x, p.y)
            }
            Event::Left { person } => format!("{} leaves", name(*person)),
            Event::Said { person, text } => format!("{} says {:?}", name(*person), text),
            Event::RobotSaid { text } => format!("{robot} says {text:?}"),
            Event::Touched { person, part } => format!("{} touches {robots} {}", name(*person), part_name(*part)),
            Event::Released { person, part } => {
                format!("{} lets go of {robots} {}", name(*person), part_name(*part))
            }
            Event::Feinted { person } => format!("{} reaches for the arm and turns back", name(*person)),
            Event::Bumped if several => format!("{robot} bumps into a wall, an obstacle or a robot"),
            Event::Bumped => "robot bumps into a wall or obstacle".to_string(),
            Event::Reshaped { person, change } => match change {
                ReshapeChange::Mood(mood) => format!("{} becomes {}", name(*person), mood.name()),
                ReshapeChange::HeadsFor(place) => format!("{} now heads for {place}", name(*person)),
                ReshapeChange::Arrives(place) => format!("{} arrives at {place}", name(*person)),
            },
        };
        format!("t={:.2}s  {what}", event.time)
    }

    /// A line with each robot's and every present person's pose, for traces that must
    /// replay byte for byte. With several robots, each is named.
    pub fn state_line(&self) -> String {
        let mut line = format!("t={:.2}s", self.time());
        for (index, body) in self.robots.iter().enumerate() {
            let r = &body.state;
            let name = if self.robots.len() > 1 { self.robot_name(index) } else { "robot" };
            line.push_str(&format!(
                "  {name} ({:.4}, {:.4}, {:.2}°) v={:.3} arm={}",
                r.pose.position.x,
                r.pose.position.y,
                r.pose.heading.to_degrees(),
                r.speed,
                r.arm.iter().map(|j| format!("{:.2}°", j.angle.to_degrees())).collect::<Vec<_>>().join(",")
            ));
        }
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

fn robot_state(spec: &crate::scenario::RobotSpec, pose: Pose, speed: f64, turn_rate: f64, arm: &Arm) -> RobotState {
    RobotState {
        pose,
        speed,
        turn_rate,
        radius: spec.radius,
        arm: arm.joints(),
        arm_points: spec.arm.points(&pose, arm.angles()),
    }
}

/// The robots' sensors, read from the world as it is now. Each reading's noise depends
/// only on the seed, the robot and the step, so reading a sensor never changes the world.
/// The plain readers are the first robot's; the `_of` readers take a robot's index (one
/// that names no robot reads the first). Each robot's sensors meet the other robots as
/// obstacles.
impl World {
    /// The first robot's range scan.
    pub fn scan(&self) -> crate::sensors::scan::Scan {
        self.scan_of(0)
    }

    /// Robot `robot`'s range scan: walls, obstacles, people and the other robots.
    pub fn scan_of(&self, robot: usize) -> crate::sensors::scan::Scan {
        let robot = robot.min(self.robots.len() - 1);
        let body = self.body(robot);
        crate::sensors::scan::scan(&self.physics, robot, &self.spec(robot).scan, &body.state.pose, body.seed, self.step)
    }

    /// What the first robot's camera sees now: faces, identity embeddings and body
    /// keypoints of the people in view (walls and obstacles hide people; so do other
    /// people and other robots).
    pub fn camera(&self) -> crate::sensors::camera::CameraFrame {
        self.camera_of(0)
    }

    /// [`World::camera`] for robot `robot`. Another robot hides what is behind it below
    /// its own camera's height: a robot stands as tall as its camera.
    pub fn camera_of(&self, robot: usize) -> crate::sensors::camera::CameraFrame {
        let map = &self.map;
        let blocks = self.other_robots_than(robot);
        let body = self.body(robot);
        crate::sensors::camera::observe(
            &self.spec(robot).camera,
            &body.state.pose,
            &self.people,
            &|a, b| map.sight_clear(a, b) && blocks.iter().all(|block| !blocks_sight(block, a, b)),
            body.seed,
            self.step,
        )
    }

    /// The robots other than `robot`, as its sensors meet them.
    fn other_robots_than(&self, robot: usize) -> Vec<crate::sensors::grid::RobotBlock> {
        self.robots
            .iter()
            .zip(self.scenario.robots())
            .enumerate()
            .filter(|&(i, _)| i != robot)
            .map(|(_, (body, spec))| crate::sensors::grid::RobotBlock {
                centre: body.state.pose.position,
                radius: body.state.radius,
                height: spec.camera.height,
            })
            .collect()
    }

    /// The first robot's arm's joints as their sensors read them now.
    pub fn joint_reading(&self) -> crate::sensors::joints::JointReading {
        self.joint_reading_of(0)
    }

    /// [`World::joint_reading`] for robot `robot`.
    pub fn joint_reading_of(&self, robot: usize) -> crate::sensors::joints::JointReading {
        let body = self.body(robot);
        crate::sensors::joints::read(&body.state.arm, &self.spec(robot).arm.noise, body.seed, self.step)
    }

    /// The first robot's arm's joint states of the last 5 s as its sensors read them, one
    /// a physics step (the start first), oldest first: each one's time, reading and the
    /// velocities commanded during its step.
    pub fn arm_log(&self) -> impl Iterator<Item = (f64, crate::sensors::joints::JointReading, &[f64])> {
        self.arm_log_of(0)
    }

    /// [`World::arm_log`] for robot `robot`.
    pub fn arm_log_of(
        &self,
        robot: usize,
    ) -> impl Iterator<Item = (f64, crate::sensors::joints::JointReading, &[f64])> {
        let noise = &self.spec(robot).arm.noise;
        let body = self.body(robot);
        body.arm_log.iter().map(move |entry| {
            let reading = crate::sensors::joints::read(&entry.joints, noise, body.seed, entry.step);
            (entry.time, reading, entry.commands.as_slice())
        })
    }

    /// The velocities the first robot's arm's servos were last told, rad/s, one per joint:
    /// what the robot itself commanded, known without a sensor.
    pub fn arm_commands(&self) -> &[f64] {
        self.arm_commands_of(0)
    }

    /// [`World::arm_commands`] for robot `robot`.
    pub fn arm_commands_of(&self, robot: usize) -> &[f64] {
        self.body(robot).arm.commands()
    }

    /// The depth grid ahead of the first robot.
    pub fn local_grid(&self) -> crate::sensors::grid::LocalGrid {
        self.local_grid_of(0)
    }

    /// The depth grid ahead of robot `robot`, the other robots in it.
    pub fn local_grid_of(&self, robot: usize) -> crate::sensors::grid::LocalGrid {
        let hands: Vec<Point2<f64>> = self.people.iter().map(hand_position).collect();
        let blocks = self.other_robots_than(robot);
        let body = self.body(robot);
        crate::sensors::grid::local_grid(
            &self.map,
            &self.people,
            &hands,
            &body.state.arm_points,
            &blocks,
            &self.spec(robot).grid,
            &body.state.pose,
            body.seed,
            self.step,
        )
    }
}

/// Whether a robot standing at `block` hides `b` from `a` (points in space, z up): the sight
/// line passes within its radius at a height below its top.
fn blocks_sight(block: &crate::sensors::grid::RobotBlock, a: nalgebra::Point3<f64>, b: nalgebra::Point3<f64>) -> bool {
    let (a2, b2) = (Point2::new(a.x, a.y), Point2::new(b.x, b.y));
    let ab = b2 - a2;
    let length = ab.norm_squared();
    let t = if length > 1e-12 { ((block.centre - a2).dot(&ab) / length).clamp(0.0, 1.0) } else { 0.0 };
    let nearest = a2 + ab * t;
    (nearest - block.centre).norm() < block.radius && a.z + t * (b.z - a.z) < block.height
}
