//! The session's world: opened from its file, stepped with the clock, spoken into with
//! `:say`, and shown (`:world`, `:people`, `:tracks`).

use std::path::Path;

use runtime::Time;

use super::{Session, WorldState};
use crate::mission::{self, MissionError, OpenWorld, Setup, Trace};

impl Session {
    /// Loads `file` into a fresh world, replacing the one there was.
    pub(super) fn open_world(&mut self, file: &Path) -> Result<String, MissionError> {
        let setup = Setup { seed: self.seed, faces: None, intents: self.intents, mocks: None };
        let OpenWorld { world, registry, scratch, perception, .. } = mission::open_world(file, &setup)?;
        let line = {
            let robot = mission::lock(&world);
            let scenario = robot.world().scenario();
            let present = robot.world().people().iter().filter(|p| p.present()).count();
            format!(
                "world: {} (seed {}), {} places, {} people ({} here now)\n",
                scenario.name,
                scenario.seed,
                scenario.places.len(),
                scenario.people.len(),
                present
            )
        };
        self.registry = registry;
        self.world = Some(WorldState {
            file: file.to_owned(),
            world,
            robot: 0,
            view: None,
            perception,
            shown_events: 0,
            _scratch: scratch,
        });
        self.now = Time::ZERO;
        Ok(line)
    }

    /// In a world of several robots, the name of the one typed nodes drive; `None` in a
    /// world of one, or without a world.
    pub(super) fn robot_label(&self) -> Option<String> {
        let world = self.world.as_ref()?;
        let robot = mission::lock(&world.world);
        (robot.world().robot_count() > 1).then(|| robot.world().robot_name(world.robot).to_owned())
    }

    /// Whether the world holds several robots.
    pub(super) fn several_robots(&self) -> bool {
        self.world.as_ref().is_some_and(|w| mission::lock(&w.world).world().robot_count() > 1)
    }

    /// `:robot` (the robots, and which one typed nodes drive) and `:robot NAME` (drive
    /// that one: its own skills and tracker; the active tree is halted and put away, as it
    /// drove the robot before; the others stand idle).
    pub(super) fn choose_robot(&mut self, name: &str, out: &mut dyn FnMut(&str)) -> String {
        let Some(world) = &self.world else { return no_world() };
        let names: Vec<String> =
            mission::lock(&world.world).world().scenario().robots().map(|r| r.name.clone()).collect();
        let chosen = world.robot;
        if name.is_empty() {
            let listed: Vec<String> = names
                .iter()
                .enumerate()
                .map(|(i, n)| if i == chosen { format!("{n} (typed nodes drive it)") } else { n.clone() })
                .collect();
            return format!(
                "robots: {}
",
                listed.join(", ")
            );
        }
        let Some(index) = names.iter().position(|n| n == name) else {
            let hint = match stdx::suggest::did_you_mean(name, names.iter().map(String::as_str)) {
                Some(near) => format!("did you mean `{near}`?"),
                None => format!("the world's robots are {}", names.join(", ")),
            };
            return format!(
                "error: the world has no robot `{name}`
  = hint: {hint}
"
            );
        };
        if index == chosen {
            return format!(
                "typed nodes already drive `{name}`
"
            );
        }
        let mut text = String::new();
        if self.active.as_ref().is_some_and(|a| a.tree.status() == runtime::Status::Running) {
            text.push_str(&self.halt(out));
        }
        self.active = None;
        let Some(world) = &mut self.world else { return no_world() };
        let Some(view) = crate::robot::WorldRobot::views(&world.world).into_iter().nth(index) else {
            return format!(
                "error: the world has no robot `{name}`
"
            );
        };
        let (view, shared) = view.shared();
        let setup = Setup { seed: self.seed, faces: None, intents: self.intents, mocks: None };
        let (registry, _, perception) = mission::skills_over(shared, &setup);
        self.registry = registry;
        world.perception = perception;
        world.view = Some(view);
        world.robot = index;
        text.push_str(&format!("typed nodes now drive `{name}`; the other robots stand idle\n"));
        text
    }

    /// Moves the session's clock one tick on, and the world with it; shows what happened
    /// in the world meanwhile.
    pub(super) fn step_world(&mut self, out: &mut dyn FnMut(&str)) {
        let next = Time::from_secs_f64(self.now.as_secs_f64() + 1.0 / self.hz);
        self.now = next;
        let Some(world) = &mut self.world else { return };
        let mut robot = mission::lock(&world.world);
        let inner = robot.world_mut();
        let until = next.as_secs_f64() - inner.dt() * 0.5;
        while inner.time() < until {
            inner.step();
        }
        drop(robot);
        // the tracker sees every tick's frame, whether or not a skill looks; a robot's view
        // locks the world itself
        match &world.view {
            Some(view) => world.perception.update(&*view.lock().unwrap_or_else(|poisoned| poisoned.into_inner())),
            None => world.perception.update(&*mission::lock(&world.world)),
        }
        self.show_world_events(out);
    }

    /// The world's events not shown yet.
    pub(super) fn show_world_events(&mut self, out: &mut dyn FnMut(&str)) {
        let Some(world) = &mut self.world else { return };
        let robot = mission::lock(&world.world);
        let text = mission::world_lines(robot.world(), &mut world.shown_events, Trace::Text);
        drop(robot);
        if !text.is_empty() {
            self.trace.extend(text.lines().map(str::to_owned));
            out(&text);
        }
    }

    pub(super) fn say(&mut self, text: &str) -> String {
        if text.is_empty() {
            return "error: `:say` needs words: `:say Hello robot`\n".to_owned();
        }
        let Some(world) = &self.world else { return no_world() };
        let chosen = world.robot;
        let mut robot = mission::lock(&world.world);
        let inner = robot.world_mut();
        // the robot typed nodes drive is the one that listens
        let me = inner.robot_at(chosen).unwrap_or(inner.robot()).pose.position;
        match inner.nearest_person_to(chosen) {
            Some(person) => {
                let (name, distance) =
                    inner.people().get(person).map(|p| (p.name.clone(), (p.position - me).norm())).unwrap_or_default();
                let earshot = inner.scenario().robot_at(chosen).unwrap_or(&inner.scenario().robot).earshot;
                if !inner.say_as(person, text) {
                    return format!("error: {name} cannot speak now\n");
                }
                if distance > earshot {
                    format!(
                        "{name} says {text:?}, {distance:.1} m from the robot: beyond its earshot of {earshot:.1} m, so it will not hear\n"
                    )
                } else {
                    format!("{name} says {text:?}\n")
                }
            }
            None => "error: nobody is in the world to say it\n  = hint: `:people` shows who is there\n".to_owned(),
        }
    }

    pub(super) fn show_world(&self) -> String {
        let Some(world) = &self.world else { return no_world() };
        let robot = mission::lock(&world.world);
        let inner = robot.world();
        let mut text = format!("t={}\n", self.now);
        let robots: Vec<&sim::state::RobotState> = inner.robots().collect();
        text.push_str(&sim::render::ascii_robots(inner.scenario(), &robots, inner.people(), 72, 24));
        if !text.ends_with('\n') {
            text.push('\n');
        }
        text
    }

    /// What the robot perceives of people: the tracker's confirmed tracks, as skills see
    /// them (`:people` shows the world's truth).
    pub(super) fn show_tracks(&self) -> String {
        let Some(world) = &self.world else { return no_world() };
        let people = world.perception.people();
        if people.is_empty() {
            return "the robot tracks nobody now\n".to_owned();
        }
        let me = {
            let robot = mission::lock(&world.world);
            robot.world().robot_at(world.robot).unwrap_or(robot.world().robot()).pose.position
        };
        people
            .iter()
            .map(|p| {
                let name = if p.name.is_empty() {
                    "(unknown)".to_owned()
                } else {
                    format!("{} ({:.2})", p.name, p.similarity)
                };
                format!(
                    "{:<9} {:<16} at ({:.1}, {:.1}), {:.1} m away, {:.1} m/s, facing {:.0}°\n",
                    p.id,
                    name,
                    p.position.x,
                    p.position.y,
                    (p.position - me).norm(),
                    p.velocity.norm(),
                    p.heading.to_degrees()
                )
            })
            .collect()
    }

    pub(super) fn show_people(&self) -> String {
        let Some(world) = &self.world else { return no_world() };
        let robot = mission::lock(&world.world);
        let inner = robot.world();
        let me = inner.robot_at(world.robot).unwrap_or(inner.robot()).pose;
        let mut text = String::new();
        for person in inner.people() {
            if !person.present() {
                continue;
            }
            let offset = person.position - me.position;
            let bearing = sim::geometry::wrap_angle(offset.y.atan2(offset.x) - me.heading).to_degrees();
            let doing = match person.activity {
                sim::state::Activity::Standing => "standing",
                sim::state::Activity::Walking => "walking",
                sim::state::Activity::Touching => "touching the robot's arm",
                sim::state::Activity::Absent => "away",
            };
            text.push_str(&format!(
                "{:<10} at ({:.1}, {:.1}), {:.1} m away, bearing {:+.0}°, {doing}\n",
                person.name,
                person.position.x,
                person.position.y,
                offset.norm(),
                bearing
            ));
        }
        if text.is_empty() {
            text.push_str("nobody is in the world now\n");
        }
        text
    }
}

fn no_world() -> String {
    "error: there is no world\n  = hint: open the REPL on a mission folder or a world file: `arbor repl examples/station_master`\n"
        .to_owned()
}
