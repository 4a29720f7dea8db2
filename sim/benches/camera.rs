//! One camera frame with five people in view (two walking, two standing, one reaching out),
//! at 1.5 to 4.5 m, faces towards the robot, plus the same with one person hidden behind
//! another. Run with `cargo bench -p arbor-sim --bench camera`.

use std::f64::consts::PI;
use std::hint::black_box;

use arbor_sim::geometry::{Point2, Pose, Vector2};
use arbor_sim::human::face::face_identity;
use arbor_sim::scenario::CameraSpec;
use arbor_sim::sensors::camera::observe;
use arbor_sim::state::{Activity, PersonState};
use criterion::{criterion_group, criterion_main, Criterion};

/// A person `distance` metres away at `bearing` degrees, facing the robot at the origin.
fn person(id: usize, bearing: f64, distance: f64, activity: Activity) -> PersonState {
    let (y, x) = bearing.to_radians().sin_cos();
    let (x, y) = (x * distance, y * distance);
    let heading = (-y).atan2(-x);
    let walking = activity == Activity::Walking;
    PersonState {
        id,
        name: format!("p{id}"),
        activity,
        position: Point2::new(x, y),
        velocity: if walking { Vector2::new(heading.cos(), heading.sin()) * 1.2 } else { Vector2::zeros() },
        body_heading: heading,
        face_heading: heading + 0.2,
        height: 1.6 + 0.05 * id as f64,
        radius: 0.3,
        gait_phase: 0.13 * id as f64,
        reach: if activity == Activity::Touching { 0.7 } else { 0.0 },
        interaction: None,
        identity: face_identity(id as u64),
    }
}

fn bench(c: &mut Criterion) {
    let spec = CameraSpec::default();
    let robot = Pose::new(0.0, 0.0, 0.0);
    let clear = |_: Point2<f64>, _: Point2<f64>| true;
    let five = vec![
        // Spread so that nobody stands in another's shadow.
        person(0, 0.0, 1.5, Activity::Touching),
        person(1, -24.0, 2.7, Activity::Walking),
        person(2, 18.0, 3.2, Activity::Standing),
        person(3, -14.0, 4.0, Activity::Walking),
        person(4, 26.0, 4.6, Activity::Standing),
    ];
    let frame = observe(&spec, &robot, &five, &clear, 1, 0);
    let faces = frame.people.iter().filter(|v| v.face.is_some()).count();
    println!("five people: {} in view, {faces} faces", frame.people.len());
    assert_eq!((frame.people.len(), faces), (5, 5), "the bench should see everyone: {frame:?}");
    let mut hidden = five.clone();
    // Straight behind the nearest person.
    hidden[3].position = Point2::new(3.5, 0.0);
    (hidden[3].body_heading, hidden[3].face_heading) = (PI, PI);

    let mut group = c.benchmark_group("camera");
    let mut step = 0u64;
    group.bench_function("observe_5_people", |b| {
        b.iter(|| {
            step += 1;
            observe(&spec, &robot, black_box(&five), &clear, 1, step)
        })
    });
    group.bench_function("observe_5_people_one_hidden", |b| {
        b.iter(|| {
            step += 1;
            observe(&spec, &robot, black_box(&hidden), &clear, 1, step)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
