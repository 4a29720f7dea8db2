//! The proxemics study of issue 20, simulated: 27 participants with the original study's
//! demographics, each with a hidden comfort (`sim::human::comfort`), approached by a robot
//! from 0°, 45° and 90° four times each; they raise a hand as their discomfort grows and a
//! full raise stops the robot. What is recorded — the robot's distance and the hand's
//! height at 10 Hz — is all the learning sees; the hidden comfort is read only to score.
//!
//! How a participant raises their hand: they feel the discomfort of where the robot was a
//! reaction time ago; they hesitate, raising the hand only once the felt discomfort is a
//! step above it, then to the felt level with a little motor noise; the recording adds
//! measurement noise; from one approach to the next their middle distance drifts a little.

use sim::human::comfort::{Comfort, Traits};
use sim::rng::{SimRng, Stream};
use skills::faces::profile::{Gender, Hand, Profile};
use skills::proxemics::features::{grid_distance, POINTS, START, STEP};
use skills::proxemics::kde::DiscomfortCdf;
use skills::proxemics::network::{Curve, Trial};

/// The study's participants.
pub const PARTICIPANTS: usize = 27;
/// Of them, women (the original: 13 female, 14 male).
pub const WOMEN: usize = 13;
/// Participants held out for the test, and for validation.
pub const HELD_OUT: usize = 3;
pub const VALIDATION: usize = 1;
/// The age's mean and standard deviation (the original: 30.5 ± 10.7 years), and the
/// youngest and oldest drawn.
const AGE: (f64, f64) = (30.5, 10.7);
const AGE_RANGE: (f64, f64) = (18.0, 70.0);
/// How many participants have each level of robot experience, 1 to 5, as shares: most
/// have little.
const EXPERIENCE: [f64; 5] = [0.40, 0.30, 0.15, 0.10, 0.05];
const LEFT_HANDED: f64 = 0.10;
const PET_OWNERS: f64 = 0.40;
/// The angles the study approaches from, degrees, from the participant's right.
pub const ANGLES: [f64; 3] = [0.0, 45.0, 90.0];
/// Angles never recorded for training, for the held-out participants only: interpolation.
pub const UNSEEN_ANGLES: [f64; 4] = [15.0, 30.0, 60.0, 75.0];
/// Approaches from each angle.
pub const REPETITIONS: usize = 4;
/// The robot's speed, m/s; samples come at 10 Hz, one grid step apart.
pub const SPEED: f64 = 0.2;
/// A participant's reaction time, s: simple visual reaction times.
const REACTION: (f64, f64) = (0.15, 0.35);
/// The reaction time the smoothing assumes: the middle of the range, known before any
/// data (the recording is shifted back by `SPEED ×` this).
pub const ASSUMED_REACTION: f64 = 0.25;
/// How far above the hand the felt discomfort must be before the hand rises.
const HESITATION: (f64, f64) = (0.04, 0.15);
/// The hand's motor noise and the recording's noise, in hand heights (0 to 1).
const MOTOR_NOISE: f64 = 0.02;
const RECORDING_NOISE: f64 = 0.01;
/// A hand this high is a full raise: the robot stops.
const FULL_RAISE: f64 = 0.95;
/// The standard deviation of a participant's middle distance from one approach to the next.
const DRIFT: f64 = 0.03;

/// One simulated participant.
#[derive(Debug, Clone, PartialEq)]
pub struct Participant {
    pub id: usize,
    pub traits: Traits,
    /// The simulator's truth: only scoring reads it.
    pub comfort: Comfort,
    reaction: f64,
    hesitation: f64,
}

impl Participant {
    /// What the participant filled in: their profile as the robot would know it.
    pub fn profile(&self) -> Profile {
        let t = &self.traits;
        Profile {
            gender: Some(if t.female { Gender::Female } else { Gender::Male }),
            age: Some(t.age.round() as u32),
            robot_experience: Some(t.robot_experience),
            writing_hand: Some(if t.left_handed { Hand::Left } else { Hand::Right }),
            has_pets: Some(t.has_pets),
        }
    }
}

/// `count` people of the study's population, drawn from `seed`; `women` of them women
/// when given, else each a woman with probability ½.
pub fn population(seed: u64, count: usize, women: Option<usize>) -> Vec<Participant> {
    let mut setup = SimRng::new(seed, Stream::Comfort, u64::MAX);
    let mut female: Vec<bool> = match women {
        Some(w) => (0..count).map(|i| i < w).collect(),
        None => (0..count).map(|_| setup.uniform() < 0.5).collect(),
    };
    for i in (1..female.len()).rev() {
        let j = (setup.uniform() * (i + 1) as f64) as usize;
        female.swap(i, j.min(i));
    }
    female
        .into_iter()
        .enumerate()
        .map(|(id, female)| {
            let mut rng = SimRng::new(seed, Stream::Comfort, id as u64);
            let age = loop {
                let a = rng.normal(AGE.0, AGE.1);
                if (AGE_RANGE.0..=AGE_RANGE.1).contains(&a) {
                    break a;
                }
            };
            let u = rng.uniform();
            let mut cumulative = 0.0;
            let robot_experience = EXPERIENCE
                .iter()
                .position(|share| {
                    cumulative += share;
                    u < cumulative
                })
                .map_or(5, |i| i as u8 + 1);
            let traits = Traits {
                female,
                age,
                robot_experience,
                left_handed: rng.uniform() < LEFT_HANDED,
                has_pets: rng.uniform() < PET_OWNERS,
            };
            let comfort = Comfort::draw(&traits, &mut rng);
            Participant {
                id,
                traits,
                comfort,
                reaction: rng.range(REACTION.0, REACTION.1),
                hesitation: rng.range(HESITATION.0, HESITATION.1),
            }
        })
        .collect()
}

/// One approach as recorded: the robot's distance and the hand's height at each sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    pub participant: usize,
    /// Degrees from the participant's right.
    pub angle_degrees: f64,
    pub distances: Vec<f64>,
    pub hand: Vec<f64>,
}

/// The approach angle in the robot's convention (radians, positive from the person's left).
pub fn approach_angle(degrees: f64) -> f64 {
    -degrees.to_radians()
}

/// Approaches `participant` once from `degrees`; `rng` draws the hesitation and noise.
pub fn record(participant: &Participant, degrees: f64, rng: &mut SimRng) -> Recording {
    let angle = approach_angle(degrees);
    let mut comfort = participant.comfort;
    comfort.front += rng.normal(0.0, DRIFT);
    let lag = participant.reaction * SPEED;
    let (mut distances, mut hand_heights) = (Vec::new(), Vec::new());
    let mut hand: f64 = 0.0;
    for i in 0..POINTS {
        let distance = grid_distance(i);
        let felt = comfort.discomfort(distance + lag, angle);
        if felt - hand > participant.hesitation || felt >= FULL_RAISE {
            hand = hand.max(felt + rng.normal(0.0, MOTOR_NOISE)).clamp(0.0, 1.0);
        }
        if hand >= FULL_RAISE {
            hand = 1.0;
        }
        distances.push(distance);
        hand_heights.push((hand + rng.normal(0.0, RECORDING_NOISE)).clamp(0.0, 1.0));
        if hand >= 1.0 {
            break;
        }
    }
    Recording { participant: participant.id, angle_degrees: degrees, distances, hand: hand_heights }
}

/// The rises of a recording: each increase of its running maximum, at the distance where
/// the participant felt it (shifted back by the assumed reaction), weighted by how much.
fn rises(recording: &Recording) -> Vec<(f64, f64)> {
    let shift = ASSUMED_REACTION * SPEED;
    let mut highest = 0.0;
    let mut out = Vec::new();
    for (d, h) in recording.distances.iter().zip(&recording.hand) {
        if *h > highest {
            out.push((d + shift, h - highest));
            highest = *h;
        }
    }
    out
}

/// One participant's approaches from one angle, smoothed.
#[derive(Debug, Clone)]
pub struct Smoothed {
    pub participant: usize,
    pub angle_degrees: f64,
    pub cdf: DiscomfortCdf,
    pub recordings: Vec<Recording>,
}

/// The whole study: participants, recordings smoothed per participant and angle, and the
/// split by participant.
#[derive(Debug, Clone)]
pub struct Study {
    pub participants: Vec<Participant>,
    pub smoothed: Vec<Smoothed>,
    pub train: Vec<usize>,
    pub validation: Vec<usize>,
    pub held_out: Vec<usize>,
}

/// Records `participant` from each of `angles`, `REPETITIONS` times, and smooths them.
fn study_of(participant: &Participant, angles: &[f64], seed: u64) -> Vec<Smoothed> {
    angles
        .iter()
        .enumerate()
        .filter_map(|(a, degrees)| {
            let recordings: Vec<Recording> = (0..REPETITIONS)
                .map(|r| {
                    let index = ((participant.id * 16 + a) * 16 + r) as u64 + 1;
                    record(participant, *degrees, &mut SimRng::new(seed, Stream::Comfort, index << 8))
                })
                .collect();
            let all: Vec<(f64, f64)> = recordings.iter().flat_map(rises).collect();
            let cdf = DiscomfortCdf::fit(&all)?;
            Some(Smoothed { participant: participant.id, angle_degrees: *degrees, cdf, recordings })
        })
        .collect()
}

impl Study {
    /// The study of `seed`.
    pub fn generate(seed: u64) -> Study {
        let participants = population(seed, PARTICIPANTS, Some(WOMEN));
        let smoothed = participants.iter().flat_map(|p| study_of(p, &ANGLES, seed)).collect();
        let mut order: Vec<usize> = (0..PARTICIPANTS).collect();
        let mut rng = SimRng::new(seed, Stream::Comfort, u64::MAX - 1);
        for i in (1..order.len()).rev() {
            let j = ((rng.uniform() * (i + 1) as f64) as usize).min(i);
            order.swap(i, j);
        }
        let held_out = order[..HELD_OUT].to_vec();
        let validation = order[HELD_OUT..HELD_OUT + VALIDATION].to_vec();
        let train = order[HELD_OUT + VALIDATION..].to_vec();
        Study { participants, smoothed, train, validation, held_out }
    }

    /// How many samples were recorded.
    pub fn samples(&self) -> usize {
        self.smoothed.iter().flat_map(|s| &s.recordings).map(|r| r.distances.len()).sum()
    }

    /// The recordings of `who` as training approaches: each sample's target is the
    /// smoothed curve of its participant and angle.
    pub fn trials(&self, who: &[usize]) -> Vec<Trial> {
        self.smoothed
            .iter()
            .filter(|s| who.contains(&s.participant))
            .flat_map(|s| {
                let profile = self.participants[s.participant].profile();
                s.recordings.iter().map(move |r| Trial {
                    profile,
                    angle: approach_angle(r.angle_degrees),
                    distances: r.distances.clone(),
                    targets: r.distances.iter().map(|d| s.cdf.at(*d)).collect(),
                })
            })
            .collect()
    }

    /// The smoothed curves of `who` on the whole grid.
    pub fn curves(&self, who: &[usize]) -> Vec<Curve> {
        curves_of(&self.smoothed, &self.participants, who)
    }

    /// The held-out participants approached from the angles the study never recorded.
    pub fn unseen_angle_curves(&self, seed: u64) -> Vec<Curve> {
        let smoothed: Vec<Smoothed> = self
            .held_out
            .iter()
            .flat_map(|&i| study_of(&self.participants[i], &UNSEEN_ANGLES, seed ^ 0x5EED))
            .collect();
        curves_of(&smoothed, &self.participants, &self.held_out)
    }
}

fn curves_of(smoothed: &[Smoothed], participants: &[Participant], who: &[usize]) -> Vec<Curve> {
    smoothed
        .iter()
        .filter(|s| who.contains(&s.participant))
        .map(|s| Curve {
            profile: participants[s.participant].profile(),
            angle: approach_angle(s.angle_degrees),
            target: (0..POINTS).map(|i| s.cdf.at(grid_distance(i))).collect(),
        })
        .collect()
}

/// The grid's distances, for plots.
pub fn grid() -> Vec<f64> {
    (0..POINTS).map(grid_distance).collect()
}

/// The span of the grid, for axes.
pub const GRID_SPAN: (f64, f64) = (START - STEP * (POINTS as f64 - 1.0), START);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_study_has_the_originals_shape_and_its_curves_follow_the_hidden_comfort() {
        let study = Study::generate(1);
        assert_eq!(study.participants.len(), 27);
        assert_eq!(study.participants.iter().filter(|p| p.traits.female).count(), 13);
        let mean_age = study.participants.iter().map(|p| p.traits.age).sum::<f64>() / 27.0;
        assert!((20.0..40.0).contains(&mean_age), "{mean_age}");
        let samples = study.samples();
        assert!((28_000..42_000).contains(&samples), "{samples} samples");
        let mut split: Vec<usize> = [&study.train[..], &study.validation, &study.held_out].concat();
        split.sort();
        assert_eq!(split, (0..27).collect::<Vec<_>>());
        // the smoothed middle is near the hidden one: within the rise of discomfort
        for s in &study.smoothed {
            let p = &study.participants[s.participant];
            let truth = p.comfort.middle(approach_angle(s.angle_degrees));
            let curve: Vec<f64> = (0..POINTS).map(|i| s.cdf.at(grid_distance(i))).collect();
            let middle = skills::proxemics::network::crossing(&curve, 0.5).expect("crosses");
            assert!(
                (middle - truth).abs() < 0.12,
                "participant {} at {}°: {middle:.2} against {truth:.2}",
                p.id,
                s.angle_degrees
            );
        }
    }
}
