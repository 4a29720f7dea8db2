//! One camera frame with five people in view (two walking, two standing, one reaching out),
//! at 1.5 to 4.5 m, faces towards the robot, plus the same with one person hidden behind
//! another, both with nothing static in the way; and the five again in a walled room with
//! a table, each keypoint's and face's sight line tested against the map as the world does.
//! Run with `cargo bench -p arbor-sim --bench camera`.

use std::f64::consts::PI;
use std::hint::black_box;

use arbor_sim::geometry::{Point2, Pose, Vector2};
use arbor_sim::human::face::face_identity;
use arbor_sim::map::StaticMap;
use arbor_sim::scenario::{CameraSpec, Obstacle, RobotSpec, Scenario, Shape, Wall};
use arbor_sim::sensors::camera::observe;
use arbor_sim::state::{Activity, PersonState};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Point3;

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

/// A 14 × 12 m room with the robot at (6, 6) facing +x, so that the people below, placed
/// round the origin, stand in it once moved by (6, 6): four walls of two pieces each, with
/// doorways, and a 0.8 m table ahead that hides the legs of the person walking at -24°.
/// Eight wall pieces, the map's four edges and the table's four sides: a sight line is
/// tested against sixteen pieces.
fn room() -> (StaticMap, Pose) {
    let at = |x: f64, y: f64| Point2::new(x + 6.0, y + 6.0);
    let wall = |a: Point2<f64>, b: Point2<f64>| Wall { points: vec![a, b], thickness: 0.1, closed: false };
    let scenario = Scenario {
        name: "bench".into(),
        size: Vector2::new(14.0, 12.0),
        seed: 1,
        clock_start: 0.0,
        physics_hz: 50.0,
        face_db: None,
        walls: vec![
            wall(at(-5.0, -5.0), at(-0.5, -5.0)),
            wall(at(0.5, -5.0), at(6.0, -5.0)),
            wall(at(6.0, -5.0), at(6.0, -0.5)),
            wall(at(6.0, 0.5), at(6.0, 5.0)),
            wall(at(6.0, 5.0), at(0.5, 5.0)),
            wall(at(-0.5, 5.0), at(-5.0, 5.0)),
            wall(at(-5.0, 5.0), at(-5.0, 0.5)),
            wall(at(-5.0, -0.5), at(-5.0, -5.0)),
        ],
        obstacles: vec![Obstacle {
            name: Some("table".into()),
            shape: Shape::Box { center: at(0.8, -0.6), half_extents: Vector2::new(0.2, 0.3), angle: 0.0 },
            height: 0.8,
        }],
        places: vec![],
        robot: RobotSpec { start: Pose::new(6.0, 6.0, 0.0), ..RobotSpec::default() },
        people: vec![],
        other_robots: vec![],
        people_ignore_robot: false,
        reshaping: Default::default(),
        commands: vec![],
    };
    (StaticMap::new(&scenario), Pose::new(6.0, 6.0, 0.0))
}

fn bench(c: &mut Criterion) {
    let spec = CameraSpec::default();
    let robot = Pose::new(0.0, 0.0, 0.0);
    let clear = |_: Point3<f64>, _: Point3<f64>| true;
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

    // The same five in the room: everyone moved by the room's offset.
    let (map, in_room) = room();
    let sight = |a: Point3<f64>, b: Point3<f64>| map.sight_clear(a, b);
    let mut roomed = five.clone();
    for p in &mut roomed {
        p.position += Vector2::new(6.0, 6.0);
    }
    let frame = observe(&spec, &in_room, &roomed, &sight, 1, 0);
    let faces = frame.people.iter().filter(|v| v.face.is_some()).count();
    let points: usize = frame.people.iter().map(|v| v.keypoints.iter().filter(|k| k[2] > 0.0).count()).sum();
    println!("five people in a room: {} in view, {faces} faces, {points} keypoints", frame.people.len());
    assert_eq!((frame.people.len(), faces), (5, 5), "the room should hide no one: {frame:?}");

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
    group.bench_function("observe_5_people_in_a_room", |b| {
        b.iter(|| {
            step += 1;
            observe(&spec, &in_room, black_box(&roomed), &sight, 1, step)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
