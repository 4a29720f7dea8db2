//! `arbor eval reshape`: the reshaping mission (examples/reshape) scored on generated
//! visits, beside a baseline and no robot at all.
//!
//! Each episode is the mission's living room with one reshapable visitor who comes in at
//! the door meaning to go to the coffee table or the bookshelf (in turn), at a speed and
//! a moment drawn from the evaluation's seed; the world's seed, drawn too, gives their
//! sensitivity. The same visitor meets three crews:
//! - **reshape**: the mission's own trees (`estimate_goal`, `detect_mood`,
//!   `reshape_intention`);
//! - **baseline**: each robot drives straight to its post beside the desired place and
//!   waits there, as a robot would that knows where the person should go but not how to
//!   bring them;
//! - **none**: the robots stand where they start, furniture the visitor walks round.
//!
//! Success is the visitor arriving at the desired place (the world's `arrives at` event:
//! the simulator's truth, read here only to score) within the episode.

use std::fmt::Write as _;

use runtime::run::RunOptions;
use runtime::Time;
use sim::rng::{SimRng, Stream};
use sim::state::{Event, Mood, ReshapeChange};

use crate::mission::generated::{EpisodeError, Generated};

const MISSION: &str = include_str!("../examples/reshape/mission.yaml");
const RESHAPER: &str = include_str!("../examples/reshape/reshaper.tree");
const STOOL: &str = include_str!("../examples/reshape/stool.tree");
const CHAIR: &str = include_str!("../examples/reshape/chair.tree");
const WORLD: &str = include_str!("../examples/reshape/world.yaml");

/// The place the mission brings visitors to, as its trees say.
pub const DESIRED: &str = "work table";
/// Where the visitors mean to go when they come in, in turn.
pub const FIRST_GOALS: [&str; 2] = ["coffee table", "bookshelf"];
/// How long an episode lasts, seconds.
pub const EPISODE_SECONDS: f64 = 120.0;

/// The baseline: each robot straight to its post by the desired place, then waiting.
const BASELINE_STOOL: &str = "tree main {\n  navigate(to: \"stool post\", tolerance: 0.3m)\n  wait(600s)\n}\n";
const BASELINE_CHAIR: &str = "tree main {\n  navigate(to: \"chair post\", tolerance: 0.3m)\n  wait(600s)\n}\n";
/// No robot acting: both stand still.
const STILL: &str = "tree main {\n  wait(600s)\n}\n";

/// The crews an episode's visitor meets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Crew {
    Reshape,
    Baseline,
    None,
}

impl Crew {
    pub const ALL: [Crew; 3] = [Crew::Reshape, Crew::Baseline, Crew::None];

    pub fn name(self) -> &'static str {
        match self {
            Crew::Reshape => "reshape",
            Crew::Baseline => "baseline",
            Crew::None => "none",
        }
    }

    /// The mission's files for this crew.
    fn files(self) -> Vec<(&'static str, &'static str)> {
        match self {
            Crew::Reshape => {
                vec![
                    ("mission.yaml", MISSION),
                    ("reshaper.tree", RESHAPER),
                    ("stool.tree", STOOL),
                    ("chair.tree", CHAIR),
                ]
            }
            Crew::Baseline => {
                vec![("mission.yaml", MISSION), ("stool.tree", BASELINE_STOOL), ("chair.tree", BASELINE_CHAIR)]
            }
            Crew::None => vec![("mission.yaml", MISSION), ("stool.tree", STILL), ("chair.tree", STILL)],
        }
    }
}

/// One visitor: where they meant to go, and how they walk in.
#[derive(Clone, Debug, PartialEq)]
pub struct Visitor {
    pub goal: &'static str,
    pub appear: f64,
    pub speed: f64,
    /// The world's seed for the episode: it draws the visitor's sensitivity.
    pub world_seed: u64,
}

impl Visitor {
    /// Episode `episode` of seed `seed`.
    pub fn draw(seed: u64, episode: usize) -> Visitor {
        let mut rng = SimRng::new(seed, Stream::Setup, (21 << 32) + episode as u64);
        Visitor {
            goal: FIRST_GOALS[episode % FIRST_GOALS.len()],
            appear: rng.range(0.5, 3.0),
            speed: rng.range(0.8, 1.1),
            world_seed: seed.wrapping_mul(1000).wrapping_add(episode as u64),
        }
    }

    fn people(&self) -> String {
        format!(
            "  - {{name: ada, start: door, appear: {:.2}, speed: {:.3}, behaviour: {{kind: reshapable, goal: {}}}}}\n",
            self.appear, self.speed, self.goal
        )
    }
}

/// What happened to one visitor with one crew, by the world's truth.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outcome {
    /// When they arrived at the desired place.
    pub arrived: Option<f64>,
    pub curious: Option<f64>,
    pub confident: Option<f64>,
    /// When a robot first read them as confident (`detect_mood` in the trace).
    pub read_confident: Option<f64>,
    /// Bumps of a robot into anything.
    pub bumps: usize,
}

/// Why the episodes did not run.
pub type ReshapeEvalError = EpisodeError;

/// Every episode: the visitor and what came of them with each crew, in [`Crew::ALL`]'s
/// order.
#[derive(Debug, Clone, PartialEq)]
pub struct ReshapeReport {
    pub episodes: Vec<(Visitor, [Outcome; 3])>,
}

/// Runs `episodes` visitors of seed `seed`, each with every crew.
pub fn evaluate(episodes: usize, seed: u64) -> Result<ReshapeReport, ReshapeEvalError> {
    let missions: Vec<Generated> =
        Crew::ALL.iter().map(|crew| Generated::with_files(&crew.files(), WORLD, episodes)).collect::<Result<_, _>>()?;
    let visitors: Vec<Visitor> = (0..episodes).map(|e| Visitor::draw(seed, e)).collect();
    let jobs = episodes * Crew::ALL.len();
    let results = crate::parallel::in_order(jobs, |job| {
        let (episode, crew) = (job / Crew::ALL.len(), job % Crew::ALL.len());
        run_episode(&missions[crew], &visitors[episode], job)
    });
    let mut outcomes = results.into_iter();
    let mut report = ReshapeReport { episodes: Vec::with_capacity(episodes) };
    for visitor in visitors {
        let mut three: [Outcome; 3] = Default::default();
        for slot in &mut three {
            *slot = outcomes.next().ok_or(EpisodeError::NoEpisodes)??;
        }
        report.episodes.push((visitor, three));
    }
    Ok(report)
}

/// One visitor with one crew.
pub fn run_episode(mission: &Generated, visitor: &Visitor, slot: usize) -> Result<Outcome, EpisodeError> {
    let run = RunOptions { until: Some(Time::from_secs_f64(EPISODE_SECONDS)), ..RunOptions::default() };
    let (trace, end) = mission.run_in_slot(slot, &visitor.people(), Some(visitor.world_seed), run)?;
    Ok(outcome(&trace, &end.recording.events))
}

/// The example as it ships — its own visitor and seed — run to its end: its trace and how
/// it ended, for the pictures of `arbor eval reshape --plot`.
pub fn example_run() -> Result<(String, crate::mission::MissionEnd), EpisodeError> {
    let mission = Generated::with_files(&Crew::Reshape.files(), WORLD, 1)?;
    let people = WORLD.split("\npeople:\n").nth(1).ok_or(EpisodeError::NoPeople)?;
    mission.run_in_slot(0, people, None, RunOptions::default())
}

/// What the world's events and the trace say of a run.
fn outcome(trace: &str, events: &[sim::state::TimedEvent]) -> Outcome {
    let mut out = Outcome::default();
    for event in events {
        match &event.event {
            Event::Reshaped { change: ReshapeChange::Arrives(place), .. } if place == DESIRED => {
                out.arrived.get_or_insert(event.time);
            }
            Event::Reshaped { change: ReshapeChange::Mood(Mood::Curious), .. } => {
                out.curious.get_or_insert(event.time);
            }
            Event::Reshaped { change: ReshapeChange::Mood(Mood::Confident), .. } => {
                out.confident.get_or_insert(event.time);
            }
            Event::Bumped => out.bumps += 1,
            Event::Appeared { .. }
            | Event::Left { .. }
            | Event::Said { .. }
            | Event::RobotSaid { .. }
            | Event::Touched { .. }
            | Event::Released { .. }
            | Event::Feinted { .. }
            | Event::Reshaped { .. } => {}
        }
    }
    out.read_confident = trace
        .lines()
        .find(|line| line.contains(" is now confident: "))
        .and_then(|line| line.strip_prefix("t=")?.split("s ").next()?.parse().ok());
    out
}

impl ReshapeReport {
    fn of(&self, crew: Crew) -> impl Iterator<Item = &Outcome> {
        let index = Crew::ALL.iter().position(|c| *c == crew).unwrap_or(0);
        self.episodes.iter().map(move |(_, outcomes)| &outcomes[index])
    }

    /// The share of episodes in which the visitor reached the desired place with `crew`.
    pub fn success(&self, crew: Crew) -> f64 {
        let n = self.episodes.len().max(1) as f64;
        self.of(crew).filter(|o| o.arrived.is_some()).count() as f64 / n
    }

    /// The report, ending with `success: 0.xx baseline: 0.xx none: 0.xx (N episodes)`.
    pub fn render(&self) -> String {
        let mut out = String::from("crew       reached  median time  curious  confident  read confident  bumps\n");
        for crew in Crew::ALL {
            let outcomes: Vec<&Outcome> = self.of(crew).collect();
            let count = |f: fn(&Outcome) -> Option<f64>| outcomes.iter().filter(|o| f(o).is_some()).count();
            let times: Vec<f64> = outcomes.iter().filter_map(|o| o.arrived).collect();
            let bumps: usize = outcomes.iter().map(|o| o.bumps).sum();
            let _ = writeln!(
                out,
                "{:<9}  {:>7}  {:>11}  {:>7}  {:>9}  {:>14}  {:>5}",
                crew.name(),
                format!("{}/{}", times.len(), outcomes.len()),
                median(&times).map_or("-".to_owned(), |t| format!("{t:.1} s")),
                count(|o| o.curious),
                count(|o| o.confident),
                count(|o| o.read_confident),
                bumps
            );
        }
        out.push_str("\nby the visitor's first goal, reached with each crew:\n");
        for goal in FIRST_GOALS {
            let mut line = format!("  {goal:<13}");
            for (index, crew) in Crew::ALL.iter().enumerate() {
                let of_goal: Vec<&Outcome> =
                    self.episodes.iter().filter(|(v, _)| v.goal == goal).map(|(_, o)| &o[index]).collect();
                let reached = of_goal.iter().filter(|o| o.arrived.is_some()).count();
                let _ = write!(line, "  {} {reached}/{}", crew.name(), of_goal.len());
            }
            out.push_str(&line);
            out.push('\n');
        }
        let _ = writeln!(
            out,
            "\nsuccess: {:.2} baseline: {:.2} none: {:.2} ({} episodes)",
            self.success(Crew::Reshape),
            self.success(Crew::Baseline),
            self.success(Crew::None),
            self.episodes.len()
        );
        out
    }
}

fn median(values: &[f64]) -> Option<f64> {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(sorted[n / 2]),
        _ => Some(0.5 * (sorted[n / 2 - 1] + sorted[n / 2])),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn visitors_take_turns_at_first_goals_and_differ() {
        let (a, b) = (Visitor::draw(7, 0), Visitor::draw(7, 1));
        assert_eq!((a.goal, b.goal), ("coffee table", "bookshelf"));
        assert_ne!(a.world_seed, b.world_seed);
        assert_eq!(Visitor::draw(7, 0), a, "drawn again alike");
    }

    #[test]
    fn the_median_of_an_even_count_is_between_the_middle_two() {
        assert_eq!(median(&[]), None);
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
    }
}
