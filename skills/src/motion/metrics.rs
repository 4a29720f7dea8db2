//! Social-navigation metrics over recorded trajectories: one [`EpisodeMetrics`] per
//! episode, a [`Summary`] over many, and the text `arbor eval nav` prints.
//!
//! Pure computation: an [`Episode`] is a list of [`Sample`]s the caller recorded (robot pose
//! and speed, the people around it, the clearance to the nearest wall), so nothing here
//! knows the simulator. Each metric's doc names the benchmark whose definition it follows:
//! CrowdNav (`crowd_nav/utils/explorer.py`), SocNavBench (`metrics/metrics_sim_utils.py`),
//! SEAN (sean.interactive-machines.com/docs/metrics) and Francis et al., "Principles and
//! Guidelines for Evaluating Social Robot Navigation Algorithms" (arXiv 2306.16740).
//!
//! Conventions shared by every metric:
//!
//! - **Time weighting.** A sample stands for the interval up to the next sample:
//!   `dt_i = time_{i+1} − time_i`, and the last sample weighs nothing. An interval whose
//!   `dt` is negative or not finite weighs nothing either.
//! - **Distances.** A person's *distance* is centre to centre; the *gap* is the distance
//!   minus both radii, so a gap below zero is contact. Hall's zones (E.5 of the reference:
//!   intimate `< 0.45 m`, personal `< 1.2 m`) are measured from the person's centre to the
//!   robot's body, its *reach* (the distance minus the robot's radius): Hall measured
//!   between people, and a robot is in someone's intimate zone when its body is, not its
//!   centre. Measured centre to centre, a 0.3 m robot could not enter a 0.25 m person's
//!   intimate zone without touching them, and the zone would say nothing that contact
//!   does not.
//! - **Who counts.** Safety metrics (collisions, minimum distance, time to collision) count
//!   every person; comfort metrics (zone time, intrusions, danger frequency) skip people
//!   with `is_target`, whom the robot approaches on purpose.
//! - **Degenerate input** never panics: no samples, one sample, a zero optimal length and
//!   NaN all give a value. A non-finite position drops the path segments that touch it; a
//!   NaN distance, speed or clearance is never "inside", "stalled" or "in contact". A
//!   value that is undefined (a ratio over a zero optimal length, a mean over nothing) is
//!   `NaN`, and summaries skip `NaN`s.

use std::fmt::Write as _;

use nalgebra::{Point2, Vector2};
use stdx::angle::wrap;

/// Hall's intimate zone: closer than this, centre to centre (m).
pub const INTIMATE_DISTANCE: f64 = 0.45;
/// Hall's personal zone: closer than this, centre to centre (m); it contains the intimate zone.
pub const PERSONAL_DISTANCE: f64 = 1.2;
/// CrowdNav's `discomfort_dist`: a gap (between the circles) below this is "in danger" (m).
pub const DANGER_GAP: f64 = 0.2;
/// Below this speed the robot is stalled (m/s).
pub const STALLED_SPEED: f64 = 0.05;

/// A person as recorded at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PersonSample {
    /// Stable across samples: contact and zone-entry events, and the person's velocity, are
    /// tracked by it.
    pub id: usize,
    /// The person's centre (m).
    pub position: Point2<f64>,
    /// The radius of the person's footprint (m).
    pub radius: f64,
    /// The person the robot means to approach (to greet, to follow); left out of the comfort
    /// metrics.
    pub is_target: bool,
}

/// The robot and its surroundings at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Seconds; increasing from sample to sample.
    pub time: f64,
    /// The robot's centre (m).
    pub position: Point2<f64>,
    /// The robot's heading (rad).
    pub heading: f64,
    /// The robot's speed along its heading (m/s); negative when reversing.
    pub speed: f64,
    /// Every person in the world (or in range) at this instant.
    pub people: Vec<PersonSample>,
    /// From the robot's centre to the nearest wall or obstacle surface (m).
    pub wall_clearance: f64,
}

/// How an episode ended, as the runner saw it.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The robot reached the goal.
    Success,
    /// The run stopped at a contact.
    Collision,
    /// The time limit passed first.
    Timeout,
    /// The navigator gave up, for this reason.
    Failure(String),
}

/// One recorded run from `start` to `goal`.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    pub start: Point2<f64>,
    pub goal: Point2<f64>,
    /// The length of the static shortest path from start to goal (m).
    pub optimal_length: f64,
    /// The radius of the robot's footprint (m).
    pub robot_radius: f64,
    /// In time order; the first is at the start.
    pub samples: Vec<Sample>,
    pub outcome: Outcome,
}

/// The metrics of one episode.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeMetrics {
    /// The outcome the runner reported, unchanged.
    pub outcome: Outcome,
    /// The outcome is [`Outcome::Success`] and the samples show no contact: reaching the goal
    /// "without collision", as CrowdNav and SocNavBench count success.
    pub success: bool,
    /// Distinct contact events: `person_collisions + wall_collisions`, or 1 when the outcome is
    /// [`Outcome::Collision`] but the samples caught no contact (the runner saw one between
    /// samples). CrowdNav `collision`, SocNavBench "Pedestrian/Obstacle Collision".
    pub collisions: usize,
    /// Robot–person contact events: for each person, the samples where the gap is below zero
    /// and was not (or the person was absent) at the sample before. SEAN "Robot on Person
    /// Collision" and "Person on Robot Collision" together; target people count.
    pub person_collisions: usize,
    /// Robot–wall contact events: samples where `wall_clearance < robot_radius` and not at the
    /// sample before. SEAN "Static Obstacle Collision".
    pub wall_collisions: usize,
    /// The outcome is [`Outcome::Timeout`] (CrowdNav `timeout`).
    pub timeout: bool,
    /// Seconds from the first sample to the last, for a successful episode with samples
    /// (CrowdNav `avg_nav_time`, SocNavBench `total_sim_time_taken`).
    pub time_to_goal: Option<f64>,
    /// `Σ ‖p_{i+1} − p_i‖` over the robot's samples (m): SocNavBench `path_length`, SEAN
    /// "Total Path Length".
    pub path_length: f64,
    /// `path_length / optimal_length`: SEAN "Path Efficiency" (travelled over shortest; 1 is
    /// ideal, higher is worse — the inverse of SocNavBench's `path_length_ratio`). Below 1
    /// when the robot stops within the goal tolerance short of the goal; `NaN` when the
    /// optimal length is not positive and finite.
    pub path_ratio: f64,
    /// Success weighted by path length, `success × optimal / max(path_length, optimal)`
    /// (Anderson et al.; Francis et al. Table 1): 0 for a failed episode, `NaN` when the
    /// optimal length is not positive and finite.
    pub spl: f64,
    /// The least centre-to-centre distance to any person over the episode (m), targets
    /// included; `INFINITY` when nobody was there. SocNavBench `closest_pedestrian_distance`.
    pub min_person_distance: f64,
    /// Seconds (time-weighted) with the robot's body closer than [`PERSONAL_DISTANCE`] to
    /// at least one non-target person's centre; includes the intimate time. SEAN "Personal Distance Violation",
    /// as time.
    pub personal_time: f64,
    /// Seconds (time-weighted) with the robot's body closer than [`INTIMATE_DISTANCE`] to
    /// at least one non-target person's centre. SEAN "Intimate Distance Violation", as time.
    pub intimate_time: f64,
    /// Entries of non-target people into the intimate zone: for each person, the samples
    /// where they are inside and were not (or were absent) at the sample before; a person
    /// inside at the first sample counts once. navmet's intimate intrusion count.
    pub intimate_intrusions: usize,
    /// The fraction of samples with a non-target person's gap below [`DANGER_GAP`], counted by
    /// samples, not time: CrowdNav "frequency of being in danger" (`discomfort_dist = 0.2`).
    pub danger_frequency: f64,
    /// The least time to collision over the episode (s), targets included; `None` when no
    /// person was ever on a collision course. At each sample and for each person, both keep
    /// their velocity (the robot's from `speed` and `heading`, the person's from the finite
    /// difference of their positions) and this is the time until the circles touch: 0 in
    /// contact, none when the distance is not shrinking or they would pass clear. Francis et
    /// al. "min time to collision"; exact where SocNavBench's `time_to_collision` divides the
    /// gap by the closing speed.
    pub min_ttc: Option<f64>,
    /// The mean of `|jerk|` (m/s³) of the *recorded* speed, along the heading: at each
    /// interior sample the second finite difference of speed over time,
    /// `(a_{i+½} − a_{i−½}) / ((t_{i+1} − t_{i−1}) / 2)` with `a_{i+½} = (v_{i+1} − v_i) / dt_i`
    /// (the third difference of position). It omits the jerk of turning (see
    /// `path_irregularity`) and grows with the sample rate for a step in speed; 0 with fewer
    /// than three samples. SocNavBench `robot_jerk`, arena "Jerk".
    pub mean_abs_jerk: f64,
    /// Unnecessary turning per metre (rad/m): the total rotation `Σ |wrap(h_{i+1} − h_i)|`,
    /// less the rotation needed to face the goal from the first heading, over the path
    /// length; 0 on a path of zero length. SEAN "Path Irregularity" (Guzzi et al.),
    /// SocNavBench `path_irregularity`.
    pub path_irregularity: f64,
    /// Seconds (time-weighted) with `|speed| <` [`STALLED_SPEED`]: SEAN "Time Not Moving",
    /// Francis et al. "stalled time".
    pub stalled_time: f64,
}

/// Computes every metric of one episode.
pub fn episode_metrics(episode: &Episode) -> EpisodeMetrics {
    let samples = &episode.samples;
    let weights: Vec<f64> = (0..samples.len())
        .map(|i| samples.get(i + 1).map_or(0.0, |next| interval(samples[i].time, next.time)))
        .collect();

    let path_length: f64 = samples
        .windows(2)
        .map(|pair| (pair[1].position - pair[0].position).norm())
        .filter(|step| step.is_finite())
        .sum();

    let mut person_collisions = 0;
    let mut wall_collisions = 0;
    let mut intimate_intrusions = 0;
    let mut min_person_distance = f64::INFINITY;
    let (mut personal_time, mut intimate_time, mut stalled_time) = (0.0, 0.0, 0.0);
    let mut danger_samples = 0;
    let mut min_ttc: Option<f64> = None;
    let mut in_contact: Vec<usize> = Vec::new();
    let mut inside_intimate: Vec<usize> = Vec::new();
    let mut wall_contact = false;

    for (i, sample) in samples.iter().enumerate() {
        let weight = weights[i];
        let robot_velocity = heading_vector(sample.heading) * sample.speed;
        let mut contact_now = Vec::new();
        let mut intimate_now = Vec::new();
        let (mut personal, mut intimate, mut danger) = (false, false, false);

        for person in &sample.people {
            let offset = person.position - sample.position;
            let distance = offset.norm();
            let reach = episode.robot_radius + person.radius;
            let gap = distance - reach;
            min_person_distance = min_person_distance.min(distance);
            if gap < 0.0 {
                if !in_contact.contains(&person.id) {
                    person_collisions += 1;
                }
                contact_now.push(person.id);
            }
            let velocity = person_velocity(samples, i, person.id);
            if let Some(ttc) = time_to_contact(offset, velocity - robot_velocity, reach) {
                min_ttc = Some(min_ttc.map_or(ttc, |m| m.min(ttc)));
            }
            if person.is_target {
                continue;
            }
            let reach_to_centre = distance - episode.robot_radius;
            personal |= reach_to_centre < PERSONAL_DISTANCE;
            danger |= gap < DANGER_GAP;
            if reach_to_centre < INTIMATE_DISTANCE {
                intimate = true;
                if !inside_intimate.contains(&person.id) && !intimate_now.contains(&person.id) {
                    intimate_intrusions += 1;
                }
                intimate_now.push(person.id);
            }
        }
        in_contact = contact_now;
        inside_intimate = intimate_now;

        let wall_now = sample.wall_clearance < episode.robot_radius;
        if wall_now && !wall_contact {
            wall_collisions += 1;
        }
        wall_contact = wall_now;

        if personal {
            personal_time += weight;
        }
        if intimate {
            intimate_time += weight;
        }
        if danger {
            danger_samples += 1;
        }
        if sample.speed.abs() < STALLED_SPEED {
            stalled_time += weight;
        }
    }

    let contacts = person_collisions + wall_collisions;
    let collisions = match episode.outcome {
        Outcome::Collision if contacts == 0 => 1,
        Outcome::Success | Outcome::Collision | Outcome::Timeout | Outcome::Failure(_) => contacts,
    };
    let success = episode.outcome == Outcome::Success && collisions == 0;
    let time_to_goal = match (samples.first(), samples.last()) {
        (Some(first), Some(last)) if success => Some(last.time - first.time),
        (Some(_) | None, Some(_) | None) => None,
    };
    let optimal = episode.optimal_length;
    let optimal_defined = optimal.is_finite() && optimal > 0.0;
    let path_ratio = if optimal_defined { path_length / optimal } else { f64::NAN };
    let spl = match (optimal_defined, success) {
        (false, _) => f64::NAN,
        (true, false) => 0.0,
        (true, true) => optimal / path_length.max(optimal),
    };
    let danger_frequency = if samples.is_empty() { 0.0 } else { danger_samples as f64 / samples.len() as f64 };

    EpisodeMetrics {
        outcome: episode.outcome.clone(),
        success,
        collisions,
        person_collisions,
        wall_collisions,
        timeout: episode.outcome == Outcome::Timeout,
        time_to_goal,
        path_length,
        path_ratio,
        spl,
        min_person_distance,
        personal_time,
        intimate_time,
        intimate_intrusions,
        danger_frequency,
        min_ttc,
        mean_abs_jerk: mean_abs_jerk(samples),
        path_irregularity: path_irregularity(episode, path_length),
        stalled_time,
    }
}

/// The weight of the interval from `from` to `to`: its length, or 0 when that is negative or
/// not finite.
fn interval(from: f64, to: f64) -> f64 {
    let dt = to - from;
    if dt.is_finite() && dt > 0.0 {
        dt
    } else {
        0.0
    }
}

fn heading_vector(heading: f64) -> Vector2<f64> {
    Vector2::new(heading.cos(), heading.sin())
}

/// A person's velocity at sample `i`: the backward difference of their positions, else the
/// forward one, else (seen once, or times not increasing) zero.
fn person_velocity(samples: &[Sample], i: usize, id: usize) -> Vector2<f64> {
    let position =
        |j: usize| samples.get(j).and_then(|s| s.people.iter().find(|p| p.id == id).map(|p| (s.time, p.position)));
    let difference = |from: Option<(f64, Point2<f64>)>, to: Option<(f64, Point2<f64>)>| {
        let ((t0, p0), (t1, p1)) = (from?, to?);
        let dt = interval(t0, t1);
        let velocity = (p1 - p0) / dt;
        (dt > 0.0 && velocity.iter().all(|v| v.is_finite())).then_some(velocity)
    };
    let here = position(i);
    let backward = i.checked_sub(1).and_then(|j| difference(position(j), here));
    backward.or_else(|| difference(here, position(i + 1))).unwrap_or_else(Vector2::zeros)
}

/// The time until two circles touch when one, `offset` away, moves at `velocity` relative to
/// the other and their radii sum to `reach`: 0 when they overlap, `None` when the distance is
/// not shrinking or they pass clear.
fn time_to_contact(offset: Vector2<f64>, velocity: Vector2<f64>, reach: f64) -> Option<f64> {
    // |offset + velocity t| = reach: a t² + 2 b t + c = 0.
    let (a, b, c) = (velocity.norm_squared(), offset.dot(&velocity), offset.norm_squared() - reach * reach);
    if c < 0.0 {
        return Some(0.0);
    }
    let discriminant = b * b - a * c;
    if !(b < 0.0 && a > 0.0 && discriminant >= 0.0) {
        return None;
    }
    let t = (-b - discriminant.sqrt()) / a;
    t.is_finite().then_some(t.max(0.0))
}

/// The mean `|jerk|` of the recorded speed (see [`EpisodeMetrics::mean_abs_jerk`]); triples
/// with a zero or undefined interval, or a non-finite speed, are skipped.
fn mean_abs_jerk(samples: &[Sample]) -> f64 {
    let jerks: Vec<f64> = samples
        .windows(3)
        .filter_map(|w| {
            let (dt0, dt1) = (interval(w[0].time, w[1].time), interval(w[1].time, w[2].time));
            if dt0 == 0.0 || dt1 == 0.0 {
                return None;
            }
            let (a0, a1) = ((w[1].speed - w[0].speed) / dt0, (w[2].speed - w[1].speed) / dt1);
            let jerk = (a1 - a0) / ((dt0 + dt1) / 2.0);
            jerk.is_finite().then_some(jerk.abs())
        })
        .collect();
    mean(&jerks).unwrap_or(0.0)
}

/// Unnecessary turning per metre (see [`EpisodeMetrics::path_irregularity`]).
fn path_irregularity(episode: &Episode, path_length: f64) -> f64 {
    let Some(first) = episode.samples.first() else { return 0.0 };
    if path_length <= 0.0 || !path_length.is_finite() {
        return 0.0;
    }
    let turning: f64 = episode
        .samples
        .windows(2)
        .map(|pair| wrap(pair[1].heading - pair[0].heading).abs())
        .filter(|turn| turn.is_finite())
        .sum();
    let to_goal = episode.goal - first.position;
    let needed = if to_goal.norm() > 0.0 { wrap(to_goal.y.atan2(to_goal.x) - first.heading).abs() } else { 0.0 };
    let needed = if needed.is_finite() { needed } else { 0.0 };
    (turning - needed).max(0.0) / path_length
}

/// The mean of the finite values, or `None` when there are none.
fn mean(values: &[f64]) -> Option<f64> {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    (!finite.is_empty()).then(|| finite.iter().sum::<f64>() / finite.len() as f64)
}

/// The metrics of many episodes, aggregated. A mean over nothing is `NaN`.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub episodes: usize,
    /// The fraction of episodes with `success` (CrowdNav `success / k`); `NaN` for none.
    pub success_rate: f64,
    /// Episodes with at least one contact event (CrowdNav's collision count).
    pub collisions: usize,
    /// Episodes that ended at the time limit.
    pub timeouts: usize,
    /// Episodes the navigator gave up on ([`Outcome::Failure`]).
    pub failures: usize,
    /// The mean `time_to_goal` of successful episodes (s).
    pub mean_time_to_goal: f64,
    /// The mean `path_ratio` of successful episodes.
    pub mean_path_ratio: f64,
    /// The largest `path_ratio` of a successful episode.
    pub max_path_ratio: f64,
    /// The mean `spl` over all episodes (failures count 0).
    pub spl: f64,
    /// The least `min_person_distance` of any episode (m); `INFINITY` when nobody was there.
    pub min_person_distance: f64,
    /// The mean `personal_time` per episode (s).
    pub mean_personal_time: f64,
    /// The mean `intimate_time` per episode (s).
    pub mean_intimate_time: f64,
    /// The total of `intimate_intrusions`.
    pub intimate_intrusions: usize,
    /// The mean `danger_frequency` per episode.
    pub danger_frequency: f64,
    /// The least `min_ttc` of any episode (s), `None` when no person was on a collision course.
    pub min_ttc: Option<f64>,
    /// The mean `mean_abs_jerk` per episode (m/s³).
    pub mean_abs_jerk: f64,
    /// The mean `path_irregularity` per episode (rad/m).
    pub path_irregularity: f64,
    /// The mean `stalled_time` per episode (s).
    pub mean_stalled_time: f64,
}

/// Aggregates the metrics of many episodes.
pub fn summarise(metrics: &[EpisodeMetrics]) -> Summary {
    let episodes = metrics.len();
    let count = |keep: &dyn Fn(&EpisodeMetrics) -> bool| metrics.iter().filter(|m| keep(m)).count();
    let each = |value: &dyn Fn(&EpisodeMetrics) -> f64| metrics.iter().map(value).collect::<Vec<f64>>();
    let of_successes =
        |value: &dyn Fn(&EpisodeMetrics) -> f64| metrics.iter().filter(|m| m.success).map(value).collect::<Vec<f64>>();
    let mean_of = |values: Vec<f64>| mean(&values).unwrap_or(f64::NAN);

    let successes = count(&|m| m.success);
    let path_ratios = of_successes(&|m| m.path_ratio);
    let max_path_ratio = path_ratios.iter().copied().filter(|r| r.is_finite()).reduce(f64::max).unwrap_or(f64::NAN);
    Summary {
        episodes,
        success_rate: if episodes == 0 { f64::NAN } else { successes as f64 / episodes as f64 },
        collisions: count(&|m| m.collisions > 0),
        timeouts: count(&|m| m.timeout),
        failures: count(&|m| matches!(m.outcome, Outcome::Failure(_))),
        mean_time_to_goal: mean_of(metrics.iter().filter_map(|m| m.time_to_goal).collect()),
        mean_path_ratio: mean_of(path_ratios),
        max_path_ratio,
        spl: mean_of(each(&|m| m.spl)),
        min_person_distance: metrics.iter().map(|m| m.min_person_distance).fold(f64::INFINITY, f64::min),
        mean_personal_time: mean_of(each(&|m| m.personal_time)),
        mean_intimate_time: mean_of(each(&|m| m.intimate_time)),
        intimate_intrusions: metrics.iter().map(|m| m.intimate_intrusions).sum(),
        danger_frequency: mean_of(each(&|m| m.danger_frequency)),
        min_ttc: metrics.iter().filter_map(|m| m.min_ttc).reduce(f64::min),
        mean_abs_jerk: mean_of(each(&|m| m.mean_abs_jerk)),
        path_irregularity: mean_of(each(&|m| m.path_irregularity)),
        mean_stalled_time: mean_of(each(&|m| m.stalled_time)),
    }
}

/// `value` with `decimals` decimals, or `n/a` when it is not finite.
fn number(value: f64, decimals: usize) -> String {
    if value.is_finite() {
        format!("{value:.decimals$}")
    } else if value == f64::INFINITY {
        "inf".to_owned()
    } else {
        "n/a".to_owned()
    }
}

impl Summary {
    /// One line for the end of `arbor eval nav`:
    /// `success: 0.99 collisions: 0 timeouts: 0 path_ratio: 1.08 intimate_intrusions: 0 (100 episodes)`
    /// (`n/a` for a rate or mean over nothing, `(1 episode)` for one).
    pub fn line(&self) -> String {
        format!(
            "success: {} collisions: {} timeouts: {} path_ratio: {} intimate_intrusions: {} ({} episode{})",
            number(self.success_rate, 2),
            self.collisions,
            self.timeouts,
            number(self.mean_path_ratio, 2),
            self.intimate_intrusions,
            self.episodes,
            if self.episodes == 1 { "" } else { "s" },
        )
    }

    /// A Markdown table of every summary metric: its value, unit and definition.
    pub fn table(&self) -> String {
        let count = |n: usize| n.to_string();
        let rows: [(&str, String, &str, &str); 18] = [
            ("episodes", count(self.episodes), "", "episodes run"),
            (
                "success",
                number(self.success_rate, 3),
                "fraction",
                "reached the goal without contact (CrowdNav, SocNavBench)",
            ),
            (
                "collisions",
                count(self.collisions),
                "episodes",
                "episodes with a robot–person or robot–wall contact (CrowdNav, SEAN)",
            ),
            ("timeouts", count(self.timeouts), "episodes", "episodes that hit the time limit (CrowdNav)"),
            ("failures", count(self.failures), "episodes", "episodes the navigator gave up on"),
            (
                "time_to_goal",
                number(self.mean_time_to_goal, 2),
                "s",
                "mean time of successful episodes (CrowdNav, SocNavBench)",
            ),
            (
                "path_ratio",
                number(self.mean_path_ratio, 3),
                "ratio",
                "mean path length / shortest path length of successful episodes (SEAN)",
            ),
            ("max_path_ratio", number(self.max_path_ratio, 3), "ratio", "largest path ratio of a successful episode"),
            ("spl", number(self.spl, 3), "ratio", "success × shortest / max(path, shortest), mean (Francis et al.)"),
            (
                "min_person_distance",
                number(self.min_person_distance, 3),
                "m",
                "least centre-to-centre distance to anyone, targets included (SocNavBench)",
            ),
            (
                "personal_time",
                number(self.mean_personal_time, 2),
                "s",
                "mean time with the robot's body within 1.2 m of a non-target person (Hall, SEAN)",
            ),
            (
                "intimate_time",
                number(self.mean_intimate_time, 2),
                "s",
                "mean time with the robot's body within 0.45 m of a non-target person (Hall, SEAN)",
            ),
            (
                "intimate_intrusions",
                count(self.intimate_intrusions),
                "entries",
                "times the robot's body entered a non-target person's 0.45 m zone (SEAN, navmet)",
            ),
            (
                "danger_frequency",
                number(self.danger_frequency, 3),
                "fraction",
                "mean fraction of steps with a gap below 0.2 m (CrowdNav)",
            ),
            (
                "min_ttc",
                self.min_ttc.map_or_else(|| "none".to_owned(), |t| number(t, 2)),
                "s",
                "least constant-velocity time to collision (Francis et al., SocNavBench)",
            ),
            (
                "jerk",
                number(self.mean_abs_jerk, 3),
                "m/s³",
                "mean absolute second difference of speed over time (SocNavBench)",
            ),
            (
                "path_irregularity",
                number(self.path_irregularity, 3),
                "rad/m",
                "mean unnecessary turning per metre (SEAN, SocNavBench)",
            ),
            ("stalled_time", number(self.mean_stalled_time, 2), "s", "mean time below 0.05 m/s (SEAN, Francis et al.)"),
        ];
        let mut table = String::from("| metric | value | unit | definition |\n| --- | ---: | --- | --- |\n");
        for (name, value, unit, definition) in rows {
            let _ = writeln!(table, "| {name} | {value} | {unit} | {definition} |");
        }
        table
    }
}

/// The header of the per-episode table; [`episode_row`] lines up under it.
pub fn episode_header() -> String {
    format!(
        "{:>4} {:<9} {:>7} {:>7} {:>6} {:>5} {:>4} {:>6} {:>6} {:>6} {:>4} {:>6} {:>6} {:>7} {:>6} {:>6}",
        "#",
        "result",
        "time_s",
        "path_m",
        "ratio",
        "spl",
        "coll",
        "min_d",
        "pers_s",
        "intm_s",
        "intr",
        "danger",
        "ttc_s",
        "jerk",
        "irreg",
        "stop_s"
    )
}

/// One episode's line of the per-episode table: `result` is `success`, `contact` (the runner
/// reported success but the samples show contact), `collision`, `timeout` or `failure`; a
/// failure's reason follows the last column. `-` marks a value that is undefined.
pub fn episode_row(index: usize, m: &EpisodeMetrics) -> String {
    let cell =
        |value: f64, decimals: usize| if value.is_finite() { format!("{value:.decimals$}") } else { "-".to_owned() };
    let (result, reason) = match &m.outcome {
        Outcome::Success if m.success => ("success", String::new()),
        Outcome::Success => ("contact", String::new()),
        Outcome::Collision => ("collision", String::new()),
        Outcome::Timeout => ("timeout", String::new()),
        Outcome::Failure(why) => ("failure", format!(" {why}")),
    };
    format!(
        "{:>4} {:<9} {:>7} {:>7} {:>6} {:>5} {:>4} {:>6} {:>6} {:>6} {:>4} {:>6} {:>6} {:>7} {:>6} {:>6}{}",
        index,
        result,
        m.time_to_goal.map_or_else(|| "-".to_owned(), |t| cell(t, 2)),
        cell(m.path_length, 2),
        cell(m.path_ratio, 3),
        cell(m.spl, 2),
        m.collisions,
        cell(m.min_person_distance, 2),
        cell(m.personal_time, 2),
        cell(m.intimate_time, 2),
        m.intimate_intrusions,
        cell(m.danger_frequency, 3),
        m.min_ttc.map_or_else(|| "-".to_owned(), |t| cell(t, 2)),
        cell(m.mean_abs_jerk, 3),
        cell(m.path_irregularity, 3),
        cell(m.stalled_time, 2),
        reason,
    )
}
