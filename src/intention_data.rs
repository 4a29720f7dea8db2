//! Labelled walks for `predict_intention`: corridor episodes of the nine interactions,
//! seen through the robot's camera and followed by its tracker.
//!
//! One episode is one person acting out one interaction in a hall, laid out from 8 to
//! 10 m in front of the robot as the original filmed it (leaving starts beside the robot),
//! with other people wandering about to hide them now and then. People differ in height,
//! build and walking speed, and the simulator varies each walk's lateral offsets, the
//! bearing it starts from and the foot it starts on. The robot stands still; at every
//! camera frame its tracker takes the frame, and the track that follows the actor gives
//! its keypoints — with the camera's noise, missed joints and occlusion — exactly as a
//! skill would read them.
//!
//! This module is on the evaluators' side of the seam: it reads the simulator's truth to
//! know which track is the actor and what they are doing, to label; the features are only
//! ever the track's keypoints. Person `p` acts out interaction `e mod 9` in episode `e`
//! (`p = e / 9`), and [`split_of`] puts each person — all their episodes — in training or
//! validation, so that no window of a validation walk is ever trained on. Test episodes
//! come from another seed: other people, other walks.

use std::path::Path;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use sim::geometry::Pose;
use sim::map::GridError;
use sim::rng::{hash_name, SimRng, Stream};
use sim::scenario::{Behaviour, Interaction, PersonSpec};
use sim::state::Activity;
use sim::{Scenario, World};
use skills::intention::features::{mirrored, window_features, Keypoints, Scaling, WINDOW};
use skills::intention::model::Windows;
use skills::intention::Intention;
use skills::perception::Perception;

use crate::robot::WorldRobot;

/// The hall the episodes are walked in: 26 × 22 m, the robot at (8, 11) facing east, so
/// that a walk laid out 10 m ahead, across or past the robot stays inside the walls (a
/// crossing's start at 10 m and 5° further round is 0.5 m from them: nearer than a world
/// file's layout check allows, which this hall, built in code, does not go through).
const HALL: &str = "\
name: intention hall
size: [26, 22]
seed: 1
walls:
  - points: [[0, 0], [26, 0], [26, 22], [0, 22]]
    closed: true
    thickness: 0.2
places:
  - {name: home, at: [8, 11], heading: 0}
robot:
  start: home
  arm: {start: 90}
  # OpenPose finds a whole body at 10 m; the default 5 m would miss the walks' first half
  camera: {range: 12}
";

/// How far ahead a walk is laid out, metres: the original's 8 to 10 m.
pub const DISTANCE: (f64, f64) = (8.0, 10.0);
/// The ranges people are drawn from: stature, body radius (build) and walking speed.
pub const HEIGHT: (f64, f64) = (1.55, 1.95);
pub const RADIUS: (f64, f64) = (0.22, 0.32);
pub const SPEED: (f64, f64) = (0.9, 1.6);
/// The longest episode, seconds: a crossing of 2 × 10 m at the slowest speed nearly fits.
const LONGEST: f64 = 20.0;
/// How long someone who stands is watched, seconds: about as many windows as a walk gives.
const LONGEST_STANDING: f64 = 8.0;
/// A walk is over once its actor has stood this long after walking, seconds.
const STOPPED: f64 = 1.5;
/// A track within this distance of the actor is theirs, metres.
const MATCH: f64 = 0.6;

/// How episodes are generated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DataOptions {
    pub episodes: usize,
    pub seed: u64,
    /// Camera frames per second: the tracker's rate.
    pub hz: f64,
    /// People wandering about besides the actor.
    pub crowd: usize,
    /// People outside the training ranges, one [`Shift`] each in turn:
    /// `arbor eval intention --shift`.
    pub shift: bool,
}

impl Default for DataOptions {
    fn default() -> DataOptions {
        DataOptions { episodes: 900, seed: 1, hz: 10.0, crowd: 2, shift: false }
    }
}

/// Which side of the split an episode is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Split {
    Train,
    Validation,
}

/// Person `person`'s side: one in five people, all their walks, is validation.
pub fn split_of(person: usize) -> Split {
    if person % 5 == 4 {
        Split::Validation
    } else {
        Split::Train
    }
}

/// One walk as the robot's tracker saw it.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    pub index: usize,
    pub person: usize,
    pub intention: Intention,
    /// How the person lies outside the training ranges, in a shifted study.
    pub shift: Option<Shift>,
    /// The actor's track's keypoints, one entry a camera frame that saw them, in runs of
    /// one track each (a new run when the tracker lost the actor and started a new track).
    pub runs: Vec<Run>,
}

/// Consecutive camera frames of one track.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    pub frames: Vec<Keypoints>,
    /// Whether the frame is part of the walk (the actor walking, or standing when standing
    /// is the interaction): windows end only at such frames.
    pub acting: Vec<bool>,
}

impl Episode {
    /// The windows: for each acting frame, the run's frames up to it (at most `window` of
    /// them), as `(run, end)`; `frames[end + 1 - n..=end]` with `n = min(window, end + 1)`.
    pub fn windows(&self) -> impl Iterator<Item = (&Run, usize)> {
        self.runs.iter().flat_map(|run| (0..run.frames.len()).filter(|&i| run.acting[i]).map(move |i| (run, i)))
    }
}

/// Why episodes cannot be generated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DataError {
    #[error("the frame rate must be from 1 to 100 per second, found {0}")]
    Rate(f64),
    #[error("at least one episode is needed")]
    NoEpisodes,
    #[error("the hall's map cannot be rasterised: {0}")]
    Map(GridError),
}

/// The interaction the simulator acts out for `intention`.
pub fn interaction(intention: Intention) -> Interaction {
    match intention {
        Intention::CrossingLeft => Interaction::CrossLeft,
        Intention::CrossingRight => Interaction::CrossRight,
        Intention::Meeting => Interaction::Meet,
        Intention::Leaving => Interaction::Leave,
        Intention::AvoidingLeft => Interaction::AvoidLeft,
        Intention::AvoidingRight => Interaction::AvoidRight,
        Intention::TowardsLeft => Interaction::TowardsLeft,
        Intention::TowardsRight => Interaction::TowardsRight,
        Intention::Standing => Interaction::Stand,
    }
}

/// The hall, with nobody in it.
pub fn hall() -> Scenario {
    match sim::load::parse_world(HALL, Path::new("intention_hall.yaml")) {
        Ok(scenario) => scenario,
        // the text is a constant, and `the_hall_loads` checks it
        Err(err) => unreachable!("the intention hall does not load: {err}"),
    }
}

/// Generates `options.episodes` episodes on every core, in episode order.
pub fn generate(options: &DataOptions, done: impl Fn(usize) + Sync) -> Result<Vec<Episode>, DataError> {
    if !(options.hz.is_finite() && (1.0..=100.0).contains(&options.hz)) {
        return Err(DataError::Rate(options.hz));
    }
    if options.episodes == 0 {
        return Err(DataError::NoEpisodes);
    }
    let base = hall();
    crate::parallel::in_order(options.episodes, |index| {
        let episode = run_episode(&base, options, index);
        done(index);
        episode
    })
    .into_iter()
    .collect()
}

/// How a shifted person lies outside what training saw: one way each, so that the drop
/// can be told apart by cause.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shift {
    /// Up to [`SHIFT_HEIGHT`] taller than the tallest trained on.
    Taller,
    /// Up to [`SHIFT_HEIGHT`] shorter than the shortest.
    Shorter,
    /// Up to [`SHIFT_SPEED`] faster than the fastest.
    Faster,
    /// Up to [`SHIFT_SPEED`] slower than the slowest.
    Slower,
    /// A usual person, seen by a camera with twice the pixel noise.
    Noisier,
}

impl Shift {
    pub const ALL: [Shift; 5] = [Shift::Taller, Shift::Shorter, Shift::Faster, Shift::Slower, Shift::Noisier];

    /// Person `person`'s shift: the kinds in turn, moved on by one every five people, so
    /// that the first ten people (a 90-walk study) have each kind twice and the validation
    /// people (every fifth) have every kind too.
    pub fn of(person: usize) -> Shift {
        Shift::ALL[(person + person / 5) % Shift::ALL.len()]
    }

    pub fn name(self) -> &'static str {
        match self {
            Shift::Taller => "taller",
            Shift::Shorter => "shorter",
            Shift::Faster => "faster",
            Shift::Slower => "slower",
            Shift::Noisier => "noisier camera",
        }
    }
}

/// How far outside the training ranges shifted people are drawn: metres of height, m/s.
const SHIFT_HEIGHT: f64 = 0.15;
const SHIFT_SPEED: f64 = 0.3;

/// A person of the study: drawn once per person, the same in each of their walks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Walker {
    pub height: f64,
    pub radius: f64,
    pub speed: f64,
}

impl Walker {
    /// Person `person` of the seed's study; under `shift`, outside the training ranges in
    /// the way of [`Shift::of`] (a [`Shift::Noisier`] person is a usual one).
    pub fn draw(seed: u64, person: usize, shift: bool) -> Walker {
        let mut rng = SimRng::new(seed, Stream::Setup, person as u64);
        let mut walker = Walker {
            height: rng.range(HEIGHT.0, HEIGHT.1),
            radius: rng.range(RADIUS.0, RADIUS.1),
            speed: rng.range(SPEED.0, SPEED.1),
        };
        if shift {
            let beyond = rng.range(0.0, 1.0);
            match Shift::of(person) {
                Shift::Taller => walker.height = HEIGHT.1 + SHIFT_HEIGHT * beyond,
                Shift::Shorter => walker.height = HEIGHT.0 - SHIFT_HEIGHT * beyond,
                Shift::Faster => walker.speed = SPEED.1 + SHIFT_SPEED * beyond,
                Shift::Slower => walker.speed = SPEED.0 - SHIFT_SPEED * beyond,
                Shift::Noisier => {}
            }
        }
        walker
    }
}

fn run_episode(base: &Scenario, options: &DataOptions, index: usize) -> Result<Episode, DataError> {
    let person = index / Intention::ALL.len();
    let intention = Intention::ALL[index % Intention::ALL.len()];
    let walker = Walker::draw(options.seed, person, options.shift);
    let mut rng = SimRng::new(options.seed, Stream::Setup, (1 << 32) + index as u64);
    let mut scenario = base.clone();
    scenario.seed = options.seed.wrapping_mul(1_000_003).wrapping_add(index as u64);
    let shift = options.shift.then(|| Shift::of(person));
    if shift == Some(Shift::Noisier) {
        scenario.robot.camera.pixel_noise *= 2.0;
    }
    let name = format!("person_{person}");
    scenario.people = vec![PersonSpec {
        face_seed: hash_name(&name),
        name,
        height: walker.height,
        radius: walker.radius,
        // the simulator lays the walk out from the robot's start
        start: Pose::new(0.0, 0.0, 0.0),
        appear: 0.0,
        leave: None,
        speed: walker.speed,
        behaviour: Behaviour::Interaction {
            scenario: interaction(intention),
            distance: rng.range(DISTANCE.0, DISTANCE.1),
        },
        speech: Vec::new(),
        touch: None,
        follows: None,
    }];
    for extra in 0..options.crowd {
        let name = format!("passer_{index}_{extra}");
        let at = loop {
            let at = Pose::new(rng.range(2.0, 24.0), rng.range(2.0, 20.0), rng.range(-3.1, 3.1));
            // not on the robot, nor on the actor's first steps
            if (at.position - scenario.robot.start.position).norm() > 2.5 {
                break at;
            }
        };
        scenario.people.push(PersonSpec {
            face_seed: hash_name(&name),
            name,
            height: rng.range(HEIGHT.0, HEIGHT.1),
            radius: 0.25,
            start: at,
            appear: 0.0,
            leave: None,
            speed: rng.range(SPEED.0, SPEED.1),
            behaviour: Behaviour::Wander { area: None, pause: rng.range(0.5, 3.0) },
            speech: Vec::new(),
            touch: None,
            follows: None,
        });
    }
    let mut world = World::new(scenario);
    world.admit_people();
    let mut robot = WorldRobot::new(world).map_err(DataError::Map)?;
    let perception = Perception::new();
    let period = 1.0 / options.hz;
    let mut runs: Vec<Run> = Vec::new();
    let mut current: Option<(u64, f64)> = None; // the actor's track and its last frame's time
    let mut walked = false;
    let mut standing_since: Option<f64> = None;
    let seconds = if intention == Intention::Standing { LONGEST_STANDING } else { LONGEST };
    let frames = (seconds * options.hz).round() as u64;
    for frame in 0..frames {
        let until = (frame + 1) as f64 * period - robot.world().dt() * 0.5;
        while robot.world().time() < until {
            robot.world_mut().step();
        }
        perception.update(&robot);
        let now = robot.world().time();
        let actor = &robot.world().people()[0];
        if actor.activity == Activity::Absent {
            break;
        }
        let walking = actor.activity == Activity::Walking;
        walked |= walking;
        if walking {
            standing_since = None;
        } else if walked && standing_since.is_none() {
            standing_since = Some(now);
        }
        if intention != Intention::Standing && standing_since.is_some_and(|since| now - since > STOPPED) {
            break;
        }
        let acting = if intention == Intention::Standing { !walking } else { walking };
        let tracks = perception.tracks();
        let theirs = tracks
            .iter()
            .filter(|t| t.confirmed && (t.position - actor.position).norm() <= MATCH)
            .min_by(|a, b| (a.position - actor.position).norm().total_cmp(&(b.position - actor.position).norm()));
        let Some(track) = theirs else { continue };
        let Some(latest) = track.keypoints.back() else { continue };
        match current {
            Some((id, time)) if id == track.id => {
                if latest.time <= time {
                    continue; // no new camera frame of them
                }
            }
            Some(_) | None => runs.push(Run { frames: Vec::new(), acting: Vec::new() }),
        }
        current = Some((track.id, latest.time));
        if let Some(run) = runs.last_mut() {
            run.frames.push(latest.keypoints);
            run.acting.push(acting);
        }
    }
    Ok(Episode { index, person, intention, shift, runs })
}

/// What the hall's camera image is wide, pixels: [`Scaling::Image`] divides by it.
pub fn image_width() -> f32 {
    hall().robot.camera.width_px as f32
}

/// Which views of each window [`windows`] gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Views {
    /// Every window as the skill reads it: up to [`WINDOW`] frames (a young track's fewer).
    Whole,
    /// Only the windows that saw at least `k` frames, cut to their last `k`: the
    /// early-prediction curve's views.
    Last(usize),
    /// Each window whole and once more cut shorter and played back faster or slower:
    /// `n` frames at a rate drawn from [`RATES`], `n` drawn from [`SHORTEST`] to as many as
    /// the run holds at that rate (at most [`WINDOW`]; no second view when that is only
    /// [`SHORTEST`]), seeded by the episode's index alone, so every study draws the same. Training for early prediction, so that a
    /// short window is not only ever the start of a walk, and for walkers quicker or
    /// slower than any in the study.
    WholeAndVaried,
}

/// How much faster or slower [`Views::WholeAndVaried`] plays a view back: its rate is
/// drawn evenly in log between these (chosen on the shifted validation people: 0.7–1.4
/// lost 1.3 points there, this 0.6).
pub const RATES: (f64, f64) = (0.5, 1.6);

/// The shortest window [`Views::WholeAndVaried`] cuts to, frames.
pub const SHORTEST: usize = 4;

/// The windows of `episodes` on `side` (all of them for `None`), every `stride`-th of each
/// run, as features, in the views asked for; with `mirror`, each again as its mirror image
/// under the mirrored label.
pub fn windows<'a>(
    episodes: impl IntoIterator<Item = &'a Episode>,
    side: Option<Split>,
    scaling: Scaling,
    stride: usize,
    views: Views,
    mirror: bool,
) -> Windows {
    let width = image_width();
    let mut out = Windows::default();
    let mut push = |frames: &[Keypoints], intention: Intention| {
        let features = window_features(frames, scaling, width);
        out.push(&features, intention);
        if mirror {
            out.push(&mirrored(&features), intention.mirrored());
        }
    };
    for episode in episodes.into_iter().filter(|e| side.is_none_or(|side| split_of(e.person) == side)) {
        let mut rng = Pcg64Mcg::seed_from_u64(episode.index as u64);
        for (run, end) in episode.windows().filter(|(_, end)| end % stride.max(1) == 0) {
            let seen = (end + 1).min(WINDOW);
            let n = match views {
                Views::Whole | Views::WholeAndVaried => seen,
                Views::Last(k) if end + 1 >= k => k,
                Views::Last(_) => continue,
            };
            push(&run.frames[end + 1 - n..=end], episode.intention);
            if views == Views::WholeAndVaried && seen > SHORTEST {
                let rate = (rng.random_range(RATES.0.ln()..RATES.1.ln())).exp();
                // as many frames as the run holds at that rate, and at most a window
                let most = ((end as f64 / rate).floor() as usize + 1).min(WINDOW);
                if most > SHORTEST {
                    let shorter = rng.random_range(SHORTEST..=most);
                    push(&played_at(&run.frames[..=end], shorter, rate), episode.intention);
                }
            }
        }
    }
    out
}

/// The last `n` frames of `frames` played back at `rate` (2: twice as fast), oldest first:
/// frame `i` is taken `(n − 1 − i) × rate` frames before the last, a joint between two
/// frames interpolated where both saw it, else taken from the nearer one if it did.
fn played_at(frames: &[Keypoints], n: usize, rate: f64) -> Vec<Keypoints> {
    let last = frames.len() - 1;
    (0..n)
        .filter_map(|i| {
            let at = last as f64 - (n - 1 - i) as f64 * rate;
            if at < 0.0 {
                return None;
            }
            let lo = at.floor() as usize;
            let hi = (lo + 1).min(last);
            let w = (at - lo as f64) as f32;
            let mut out = frames[lo];
            for (k, point) in out.iter_mut().enumerate() {
                let (a, b) = (frames[lo][k], frames[hi][k]);
                *point = match (a[2] > 0.0, b[2] > 0.0) {
                    (true, true) => [a[0] + (b[0] - a[0]) * w, a[1] + (b[1] - a[1]) * w, a[2] + (b[2] - a[2]) * w],
                    (true, false) | (false, true) | (false, false) if w > 0.5 => b,
                    (true, false) | (false, true) | (false, false) => a,
                };
            }
            Some(out)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hall_loads() {
        let hall = hall();
        assert!(hall.people.is_empty());
    }

    #[test]
    fn one_person_in_five_is_validation() {
        let validation = (0..100).filter(|&p| split_of(p) == Split::Validation).count();
        assert_eq!(validation, 20);
    }

    #[test]
    fn each_walk_is_tracked_and_generating_again_gives_the_same_frames() {
        let options = DataOptions { episodes: 9, crowd: 1, ..DataOptions::default() };
        let episodes = generate(&options, |_| {}).expect("generates");
        for episode in &episodes {
            let windows = episode.windows().count();
            // at 10 Hz every walk is in view for well over a second
            assert!(windows >= 15, "{:?}: {windows} windows", episode.intention);
            for (run, end) in episode.windows() {
                let seen = run.frames[end].iter().filter(|k| k[2] > 0.0).count();
                assert!(seen > 0, "{:?}: an acting frame with nothing seen", episode.intention);
            }
        }
        assert_eq!(episodes, generate(&options, |_| {}).expect("generates"));
    }

    #[test]
    fn shifted_people_are_outside_the_training_ranges_one_way_each() {
        for person in 0..50 {
            let usual = Walker::draw(3, person, false);
            assert!((HEIGHT.0..=HEIGHT.1).contains(&usual.height) && (SPEED.0..=SPEED.1).contains(&usual.speed));
            let shifted = Walker::draw(3, person, true);
            let height_inside = (HEIGHT.0..=HEIGHT.1).contains(&shifted.height);
            let speed_inside = (SPEED.0..=SPEED.1).contains(&shifted.speed);
            let expected = match Shift::of(person) {
                Shift::Taller | Shift::Shorter => (false, true),
                Shift::Faster | Shift::Slower => (true, false),
                Shift::Noisier => (true, true),
            };
            assert_eq!((height_inside, speed_inside), expected, "{:?}: {shifted:?}", Shift::of(person));
        }
    }

    #[test]
    fn ten_people_and_the_validation_people_meet_every_shift() {
        for people in [(0..10).collect::<Vec<_>>(), (0..25).filter(|&p| split_of(p) == Split::Validation).collect()] {
            for kind in Shift::ALL {
                assert!(people.iter().any(|&p| Shift::of(p) == kind), "{kind:?} missing from {people:?}");
            }
        }
    }

    #[test]
    fn varied_views_come_beside_the_whole_ones_and_are_seeded() {
        let options = DataOptions { episodes: 9, crowd: 0, ..DataOptions::default() };
        let episodes = generate(&options, |_| {}).expect("generates");
        let whole = windows(&episodes, None, Scaling::Body, 3, Views::Whole, false);
        let both = windows(&episodes, None, Scaling::Body, 3, Views::WholeAndVaried, false);
        assert!(both.len() > whole.len() && both.len() <= 2 * whole.len(), "{} of {}", both.len(), whole.len());
        assert_eq!(both, windows(&episodes, None, Scaling::Body, 3, Views::WholeAndVaried, false));
    }

    #[test]
    fn played_back_twice_as_fast_a_view_takes_every_other_frame_and_half_way_between() {
        let frame = |t: f32, seen: bool| -> Keypoints {
            let mut k = [[0.0; 3]; 18];
            k[0] = [t, 2.0 * t, 0.9];
            k[1] = if seen { [t, t, 0.8] } else { [0.0; 3] };
            k
        };
        let frames: Vec<Keypoints> = (0..10).map(|t| frame(t as f32, t % 3 != 1)).collect();
        let fast = played_at(&frames, 4, 2.0);
        let firsts: Vec<f32> = fast.iter().map(|k| k[0][0]).collect();
        assert_eq!(firsts, vec![3.0, 5.0, 7.0, 9.0]);
        // at half speed: between frames, joints seen on both sides interpolated
        let slow = played_at(&frames, 3, 0.5);
        assert_eq!(slow.iter().map(|k| k[0][0]).collect::<Vec<_>>(), vec![8.0, 8.5, 9.0]);
        assert_eq!(slow[1][0], [8.5, 17.0, 0.9]);
        // frame 7 missed joint 1: between 7 and 8 it comes from the nearer frame's
        let between = played_at(&frames[..9], 3, 0.4);
        assert_eq!(between.iter().map(|k| k[1]).collect::<Vec<_>>(), vec![[0.0; 3], [8.0, 8.0, 0.8], [8.0, 8.0, 0.8]]);
        // a view longer than the run at its rate starts with the run
        assert_eq!(played_at(&frames, 8, 2.0).len(), 5);
    }
}
