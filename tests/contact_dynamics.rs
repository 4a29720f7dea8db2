//! The deep dynamics model on the simulator's three-joint arm (issue 19, in progress): it
//! learns the arm from motor babbling with nobody near, and its surprise at the sensed
//! state labels pushes it was never shown — checked against when the pushes truly were.

use sim::chain::babble::Babble;
use sim::chain::servo::{Joints, Limits, Servo};
use sim::chain::{Chain, Link, Push};
use sim::geometry::Vector2;
use sim::rng::{SimRng, Stream};
use skills::contact::dynamics::{self, DynamicsSettings, Transitions};

/// One step as the arm sensed and drove it: the state before, the command, and whether a
/// hand pushed during the step.
struct Step {
    sensed: Vec<f32>,
    command: Vec<f32>,
    pushed: bool,
}

const DT: f64 = 0.02;
const STEPS: usize = 250;
/// The sensors' noise: angles, velocities, torques (standard deviations).
const NOISE: [f64; 3] = [0.002, 0.02, 0.05];

fn arm() -> (Chain, Limits) {
    let chain = Chain::new(vec![
        Link { length: 0.3, mass: 1.5 },
        Link { length: 0.2, mass: 1.0 },
        Link { length: 0.1, mass: 0.5 },
    ]);
    let limits = Limits { angles: vec![(-1.6, 1.6); 3], velocity: vec![1.5; 3], torque: vec![10.0, 6.0, 3.0] };
    (chain, limits)
}

/// One episode of babbling from a pose drawn at random: the sensed state before each step, the command, and whether a
/// hand pushed during the step. `pushes` gives (first step, steps, link, newtons across).
fn episode(seed: u64, index: u64, pushes: &[(usize, usize, usize, f64)]) -> Vec<Step> {
    let (chain, limits) = arm();
    let servo = Servo::default();
    let mut babble = Babble::new(3, seed, index);
    let mut noise = SimRng::new(seed, Stream::Setup, 1000 + index);
    // babbling from anywhere in the joints' range, so that the data cover where a push
    // may leave the arm: babbling alone drifts only a few tenths of a radian an episode
    let start: Vec<f64> = limits.angles.iter().map(|(low, high)| noise.range(low * 0.8, high * 0.8)).collect();
    let mut joints = Joints::at(&start);
    let sense = |joints: &Joints, noise: &mut SimRng| -> Vec<f32> {
        let mut out = Vec::with_capacity(9);
        for (values, sd) in [(&joints.angles, NOISE[0]), (&joints.velocities, NOISE[1]), (&joints.torques, NOISE[2])] {
            out.extend(values.iter().map(|v| (v + noise.normal(0.0, sd)) as f32));
        }
        out
    };
    let mut out = Vec::with_capacity(STEPS + 1);
    let mut sensed = sense(&joints, &mut noise);
    for step in 0..STEPS {
        let commands = babble.next(&limits.velocity, &joints.angles, &limits.angles);
        let active: Vec<Push> = pushes
            .iter()
            .filter(|(first, steps, _, _)| (*first..first + steps).contains(&step))
            .map(|&(_, _, link, newtons)| {
                // across the link, at its middle
                let theta: f64 = joints.angles[..=link].iter().sum();
                Push {
                    link,
                    along: chain.links[link].length / 2.0,
                    force: Vector2::new(-theta.sin(), theta.cos()) * newtons,
                }
            })
            .collect();
        joints = servo.step(&chain, &limits, &joints, &commands, &active, DT);
        out.push(Step {
            sensed: sensed.clone(),
            command: commands.iter().map(|c| *c as f32).collect(),
            pushed: !active.is_empty(),
        });
        sensed = sense(&joints, &mut noise);
    }
    out.push(Step { sensed, command: vec![0.0; 3], pushed: false });
    out
}

fn transitions(episodes: &[Vec<Step>]) -> Transitions {
    let mut data = Transitions::new(9, 3);
    for steps in episodes {
        for pair in steps.windows(2) {
            data.push(&pair[0].sensed, &pair[0].command, &pair[1].sensed).expect("sizes");
        }
    }
    data
}

#[test]
fn the_dynamics_models_surprise_finds_the_pushes_it_never_saw() {
    let train_set: Vec<_> = (0..24).map(|e| episode(1, e, &[])).collect();
    let validation: Vec<_> = (100..106).map(|e| episode(1, e, &[])).collect();
    let settings =
        DynamicsSettings { hidden: 64, epochs: 25, batch: 128, learning_rate: 2e-3, ..DynamicsSettings::default() };
    let (model, errors) =
        dynamics::train(&transitions(&train_set), &transitions(&validation), &settings).expect("trains");
    let best = errors.iter().copied().fold(f64::MAX, f64::min);
    // standardised: the mean change scores 1; the sensors' noise alone keeps it well above 0
    assert!(best < 0.6, "the model did not learn the arm: {errors:?}");

    // the sensors' own variance, which the passes cannot know
    let floor: Vec<f32> = NOISE.iter().flat_map(|sd| std::iter::repeat_n((sd * sd * 2.0) as f32, 3)).collect();
    let surprises = |steps: &[Step], seed: u64| -> Vec<(f64, bool)> {
        let rows: Vec<Vec<f32>> =
            steps[..steps.len() - 1].iter().map(|s| s.sensed.iter().chain(&s.command).copied().collect()).collect();
        let refs: Vec<&[f32]> = rows.iter().map(Vec::as_slice).collect();
        let predictions = model.predict(&refs, 20, seed).expect("runs");
        predictions
            .iter()
            .zip(steps.windows(2))
            .map(|(p, pair)| (p.surprise(&pair[1].sensed, &floor), pair[0].pushed))
            .collect()
    };
    // the threshold: the 99th percentile of the surprise on validation babbling
    let mut quiet: Vec<f64> = validation.iter().flat_map(|steps| surprises(steps, 5)).map(|(s, _)| s).collect();
    quiet.sort_by(f64::total_cmp);
    let threshold = quiet[quiet.len() * 99 / 100];

    // held-out episodes in which a hand pushes a link for 0.3 s now and then
    let (mut caught, mut pushes, mut false_alarms, mut quiet_steps) = (0, 0, 0, 0);
    for e in 0..8u64 {
        let plan: Vec<(usize, usize, usize, f64)> =
            (0..3).map(|k| (40 + 70 * k, 15, ((e as usize) + k) % 3, if k % 2 == 0 { 12.0 } else { -12.0 })).collect();
        let steps = episode(2, e, &plan);
        let scored = surprises(&steps, 7);
        for &(first, length, _, _) in &plan {
            pushes += 1;
            // labelled within the push or the step after it
            if scored[first..first + length + 1].iter().any(|(s, _)| *s > threshold) {
                caught += 1;
            }
        }
        for (step, (s, pushed)) in scored.iter().enumerate() {
            let near_a_push = plan.iter().any(|&(first, length, _, _)| (first..first + length + 10).contains(&step));
            if !pushed && !near_a_push {
                quiet_steps += 1;
                false_alarms += usize::from(*s > threshold);
            }
        }
    }
    let recall = caught as f64 / pushes as f64;
    let false_rate = false_alarms as f64 / quiet_steps as f64;
    assert!(recall >= 0.9, "caught {caught} of {pushes} pushes (threshold {threshold:.1})");
    assert!(false_rate <= 0.03, "{false_alarms} alarms in {quiet_steps} quiet steps");
}
