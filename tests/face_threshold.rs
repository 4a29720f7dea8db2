//! The "unknown" threshold of the face skills (`skills::faces::UNKNOWN_BELOW`), measured on
//! the simulator's camera: 20 people enrolled as `enrol` does (5 frames at 1 m, face on),
//! 20 strangers, and many frames of each at distances from 0.8 to 5 m, standing across the
//! field of view and turned up to 60 degrees away. It prints the false-accept and
//! false-reject rates and holds them below their bounds.

use std::f64::consts::PI;

use nalgebra::Point3;
use sim::geometry::{Point2, Pose, Vector2};
use sim::human::face::face_identity;
use sim::scenario::CameraSpec;
use sim::sensors::camera::observe;
use sim::state::{Activity, PersonState};
use skills::faces::db::FaceDb;
use skills::faces::UNKNOWN_BELOW;

const SEED: u64 = 11;
const ENROLLED: usize = 20;
const STRANGERS: usize = 20;

/// Person `id` at `distance` and `bearing` from a robot at the origin facing +x, their face
/// turned `turn` radians away from the robot.
fn person(id: usize, distance: f64, bearing: f64, turn: f64) -> PersonState {
    let position = Point2::new(distance * bearing.cos(), distance * bearing.sin());
    let heading = bearing + PI + turn;
    PersonState {
        id,
        name: format!("p{id}"),
        activity: Activity::Standing,
        position,
        velocity: Vector2::zeros(),
        body_heading: heading,
        face_heading: heading,
        height: 1.7,
        radius: 0.25,
        gait_phase: 0.0,
        reach: 0.0,
        interaction: None,
        identity: face_identity(5000 + id as u64),
    }
}

fn clear(_: Point3<f64>, _: Point3<f64>) -> bool {
    true
}

/// The embeddings of the face of `who` in `frames` camera frames from `step` on.
fn frames(spec: &CameraSpec, who: &PersonState, step: u64, frames: u64) -> Vec<Vec<f32>> {
    (step..step + frames)
        .filter_map(|s| {
            let frame = observe(spec, &Pose::new(0.0, 0.0, 0.0), std::slice::from_ref(who), &clear, SEED, s);
            frame.people.into_iter().next().and_then(|v| v.face).map(|f| f.embedding)
        })
        .collect()
}

#[derive(Default)]
struct Rates {
    trials: u32,
    errors: u32,
}

impl Rates {
    fn add(&mut self, error: bool) {
        self.trials += 1;
        self.errors += u32::from(error);
    }

    fn rate(&self) -> f64 {
        f64::from(self.errors) / f64::from(self.trials.max(1))
    }
}

#[test]
fn the_unknown_threshold_accepts_few_strangers_and_rejects_few_known_faces() {
    let spec = CameraSpec::default();
    let dir = std::env::temp_dir().join(format!("arbor-face-threshold-{}", std::process::id()));
    let mut db = FaceDb::open(dir.join("faces.yaml")).expect("no file is an empty database");
    for id in 0..ENROLLED {
        let captured = frames(&spec, &person(id, 1.0, 0.0, 0.0), 0, 5);
        assert_eq!(captured.len(), 5, "person {id} was not seen at 1 m");
        db.insert(&format!("p{id}"), &captured, "").expect("a new face");
    }
    let (mut far, mut frr_near, mut frr_far, mut wrong) =
        (Rates::default(), Rates::default(), Rates::default(), Rates::default());
    let distances = [0.8, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0];
    let bearings = [-0.4, -0.2, 0.0, 0.2, 0.4];
    let turns = [-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0];
    let (mut stranger_max, mut own_min_near) = (f32::MIN, f32::MAX);
    let mut step = 1000;
    for id in 0..ENROLLED + STRANGERS {
        for &d in &distances {
            for &b in &bearings {
                for &t in &turns {
                    step += 10;
                    for embedding in frames(&spec, &person(id, d, b, t), step, 3) {
                        let best = db.best_match(&embedding).expect("a known database");
                        let accepted = best.similarity >= UNKNOWN_BELOW;
                        if id >= ENROLLED {
                            stranger_max = stranger_max.max(best.similarity);
                            far.add(accepted);
                        } else {
                            let right = accepted && best.name == format!("p{id}");
                            if d <= 3.0 {
                                own_min_near = own_min_near.min(best.similarity);
                                frr_near.add(!right)
                            } else {
                                frr_far.add(!right)
                            }
                            wrong.add(accepted && !right);
                        }
                    }
                }
            }
        }
    }
    println!("threshold {UNKNOWN_BELOW}");
    println!("most similar stranger {stranger_max:.3}; least similar own face within 3 m {own_min_near:.3}");
    println!("false accepts (strangers, 0.8-5 m): {:.4}% of {}", 100.0 * far.rate(), far.trials);
    println!("false rejects within 3 m: {:.4}% of {}", 100.0 * frr_near.rate(), frr_near.trials);
    println!("false rejects 3-5 m: {:.4}% of {}", 100.0 * frr_far.rate(), frr_far.trials);
    println!("known faces taken for someone else: {:.4}% of {}", 100.0 * wrong.rate(), wrong.trials);
    assert!(far.trials > 1000 && frr_near.trials > 1000, "too few faces seen");
    assert!(far.rate() <= 0.01, "false-accept rate {:.4}", far.rate());
    assert!(frr_near.rate() <= 0.05, "false-reject rate within 3 m {:.4}", frr_near.rate());
    assert!(wrong.rate() <= 0.001, "misidentification rate {:.4}", wrong.rate());
}
