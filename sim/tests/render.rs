//! The pictures of a run: the SVG names everything that happened, the same run gives the
//! same bytes, the PNG has the asked size and ink where the walls are, and the ASCII view
//! puts the robot and the people in the cells where they stand.
//!
//! The scenario and the recording are built by hand, so these tests say what the renderer
//! draws without depending on how the world moves people.

use std::sync::Arc;

use arbor_sim::geometry::{Point2, Pose, Vector2};
use arbor_sim::record::{Recording, Sample};
use arbor_sim::render::{ascii, layout, pixel_of, png, svg, Item, RenderOptions};
use arbor_sim::scenario::{
    Behaviour, Facing, Obstacle, PersonSpec, Place, RobotSpec, Scenario, Shape, Touch, TouchKind, Wall,
};
use arbor_sim::state::{Activity, BodyPart, Event, JointState, PersonState, RobotState, TimedEvent, FACE_DIM};

fn person(name: &str, at: (f64, f64)) -> PersonSpec {
    PersonSpec {
        name: name.to_owned(),
        height: 1.7,
        radius: 0.3,
        face_seed: 1,
        start: Pose::new(at.0, at.1, 0.0),
        appear: 0.0,
        leave: None,
        speed: 1.3,
        behaviour: Behaviour::Stand { facing: Facing::Robot },
        speech: Vec::new(),
        touch: None,
        follows: None,
    }
}

/// A 20 × 10 m hall: an outer wall, a wall across the middle with a gap, a counter and a
/// pillar, three places; the robot drives right, alice walks along the bottom and speaks,
/// bob appears late, touches the arm and leaves.
fn hall() -> Scenario {
    let mut bob = person("bob", (15.0, 8.0));
    bob.touch = Some(Touch { at: 6.0, kind: TouchKind::Touch, link: None });
    Scenario {
        name: "hall".to_owned(),
        size: Vector2::new(20.0, 10.0),
        seed: 7,
        clock_start: 0.0,
        physics_hz: 50.0,
        face_db: None,
        walls: vec![
            Wall {
                points: vec![
                    Point2::new(0.0, 0.0),
                    Point2::new(20.0, 0.0),
                    Point2::new(20.0, 10.0),
                    Point2::new(0.0, 10.0),
                ],
                thickness: 0.2,
                closed: true,
            },
            Wall { points: vec![Point2::new(10.0, 10.0), Point2::new(10.0, 6.0)], thickness: 0.3, closed: false },
        ],
        obstacles: vec![
            Obstacle {
                name: Some("counter".to_owned()),
                shape: Shape::Box { center: Point2::new(4.0, 8.0), half_extents: Vector2::new(1.5, 0.4), angle: 0.0 },
                height: 1.1,
            },
            Obstacle { name: None, shape: Shape::Circle { center: Point2::new(14.0, 3.0), radius: 0.4 }, height: 0.8 },
        ],
        places: vec![
            Place { name: "home".to_owned(), at: Point2::new(2.0, 2.0), heading: Some(0.0), radius: 0.5 },
            Place { name: "ticket office".to_owned(), at: Point2::new(4.0, 6.8), heading: None, radius: 0.6 },
            Place { name: "platform 1".to_owned(), at: Point2::new(18.0, 5.0), heading: Some(3.1), radius: 1.0 },
        ],
        robot: RobotSpec { start: Pose::new(2.0, 2.0, 0.0), ..RobotSpec::default() },
        people: vec![person("alice", (3.0, 1.0)), bob],
        other_robots: vec![],
        people_ignore_robot: false,
        reshaping: Default::default(),
        commands: Vec::new(),
    }
}

fn hall_run() -> Recording {
    let mut samples = Vec::new();
    for i in 0..=100 {
        let t = f64::from(i) * 0.1;
        let robot = Pose::new(2.0 + 0.5 * t, 2.0, 0.0);
        let arm = vec![robot.to_world(Vector2::new(0.1, -0.2)), robot.to_world(Vector2::new(0.7, -0.2))];
        let alice = Some(Pose::new(3.0 + t, 1.0, 0.0));
        let bob = (4.0..8.0).contains(&t).then(|| Pose::new(15.0 - (t - 4.0), 8.0 - (t - 4.0), -2.4));
        samples.push(Sample { time: t, robot, arm, people: vec![alice, bob], other_robots: vec![] });
    }
    let event = |step: u64, event: Event| TimedEvent { step, time: step as f64 / 50.0, event, robot: 0 };
    Recording {
        interval: 0.1,
        samples,
        events: vec![
            event(0, Event::Appeared { person: 0 }),
            event(100, Event::Said { person: 0, text: "Where is platform 1?".to_owned() }),
            event(150, Event::RobotSaid { text: "Follow me, please".to_owned() }),
            event(200, Event::Appeared { person: 1 }),
            event(300, Event::Touched { person: 1, part: BodyPart::Arm }),
            event(320, Event::Released { person: 1, part: BodyPart::Arm }),
            event(350, Event::Said { person: 1, text: "Sorry <& bye>".to_owned() }),
            event(400, Event::Left { person: 1 }),
            event(450, Event::Bumped),
        ],
    }
}

#[test]
fn the_svg_names_every_place_person_and_line() {
    let picture = svg(&hall(), &hall_run(), &RenderOptions::default());
    for text in [
        ">home<",
        ">ticket office<",
        ">platform 1<",
        ">counter<",
        ">alice<",
        ">bob<",
        ">robot<",
        "alice: Where is platform 1?",
        "robot: Follow me, please",
        "bob: Sorry &lt;&amp; bye&gt;",
        "bob touches arm",
        ">bump<",
        "hall — 0–10 s, seed 7",
    ] {
        assert!(picture.contains(text), "the picture lacks {text:?}");
    }
    for layer in ["walls", "obstacles", "places", "people", "robot", "events", "labels", "legend", "grid"] {
        assert!(picture.contains(&format!(r#"<g class="{layer}">"#)), "no layer {layer}");
    }
    assert!(picture.starts_with("<?xml"));
    assert!(picture.trim_end().ends_with("</svg>"));
}

#[test]
fn the_same_run_draws_the_same_bytes() {
    let options = RenderOptions::default();
    assert_eq!(svg(&hall(), &hall_run(), &options), svg(&hall(), &hall_run(), &options));
    assert_eq!(png(&hall(), &hall_run(), &options), png(&hall(), &hall_run(), &options));
}

#[test]
fn until_cuts_the_picture_at_that_time() {
    let options = RenderOptions { until: Some(2.5), ..RenderOptions::default() };
    let picture = svg(&hall(), &hall_run(), &options);
    assert!(picture.contains("alice: Where is platform 1?"));
    assert!(!picture.contains("Follow me"), "robot speech at 3 s drawn in a frame at 2.5 s");
    assert!(!picture.contains("Sorry"), "bob speaks at 7 s");
    assert!(picture.contains("hall — 0–2.5 s, seed 7"));
}

#[test]
fn a_title_and_no_grid_are_honoured() {
    let options = RenderOptions { title: Some("my title".to_owned()), show_grid: false, ..RenderOptions::default() };
    let picture = svg(&hall(), &hall_run(), &options);
    assert!(picture.contains(">my title<"));
    assert!(!picture.contains(r#"<g class="grid">"#));
}

#[test]
fn the_png_has_its_size_and_ink_on_the_walls() {
    let scenario = hall();
    let options = RenderOptions { width_px: 900, ..RenderOptions::default() };
    let bytes = png(&scenario, &hall_run(), &options).expect("a png");
    let pixmap = tiny_skia::Pixmap::decode_png(&bytes).expect("it decodes");
    assert_eq!(pixmap.width(), 900);
    assert!(pixmap.height() > 900 / 2, "a 2:1 map with a title and legend");
    let dark = |x: f64, y: f64| {
        let px = pixmap.pixel(x.round() as u32, y.round() as u32).expect("inside the picture");
        u32::from(px.red()) + u32::from(px.green()) + u32::from(px.blue()) < 3 * 120
    };
    // On the inner wall at two points, and on the outer wall's bottom edge.
    for p in [Point2::new(10.0, 9.0), Point2::new(10.0, 7.0), Point2::new(18.5, 0.0)] {
        let (x, y) = pixel_of(&scenario, &options, p);
        assert!(dark(x, y), "no wall ink at {p:?} = pixel ({x:.0}, {y:.0})");
    }
    // The floor in the open far from anything stays light.
    let (x, y) = pixel_of(&scenario, &options, Point2::new(7.5, 4.5));
    assert!(!dark(x, y), "ink on the open floor at ({x:.0}, {y:.0})");
    // The title is drawn in the bitmap font: some dark pixels in the band above the map.
    let (_, map_top) = pixel_of(&scenario, &options, Point2::new(0.0, 10.0));
    let title_ink = (0..(map_top as u32)).any(|y| (0..300).any(|x| dark(f64::from(x), f64::from(y))));
    assert!(title_ink, "no title text in the PNG");
}

#[test]
fn an_empty_recording_still_draws_the_map() {
    let picture = svg(&hall(), &Recording::default(), &RenderOptions::default());
    assert!(picture.contains(">home<"));
    assert!(picture.contains(r#"<g class="robot">"#));
    let bytes = png(&hall(), &Recording::default(), &RenderOptions { width_px: 300, ..RenderOptions::default() });
    assert!(bytes.is_ok());
}

fn robot_state(pose: Pose) -> RobotState {
    RobotState {
        pose,
        speed: 0.0,
        turn_rate: 0.0,
        radius: 0.3,
        arm: vec![JointState::default()],
        arm_points: vec![pose.to_world(Vector2::new(0.1, -0.2)), pose.to_world(Vector2::new(0.7, -0.2))],
    }
}

fn person_state(id: usize, name: &str, at: (f64, f64), activity: Activity) -> PersonState {
    PersonState {
        id,
        name: name.to_owned(),
        activity,
        position: Point2::new(at.0, at.1),
        velocity: Vector2::zeros(),
        body_heading: 0.0,
        face_heading: 0.0,
        height: 1.7,
        radius: 0.3,
        gait_phase: 0.0,
        reach: 0.0,
        interaction: None,
        identity: Arc::new([0.0; FACE_DIM]),
    }
}

/// The map rows of an ASCII view, without the frame.
fn map_rows(view: &str) -> Vec<Vec<char>> {
    view.lines()
        .skip(1)
        .take_while(|line| line.starts_with('|'))
        .map(|line| line.chars().skip(1).take(line.chars().count() - 2).collect())
        .collect()
}

#[test]
fn the_ascii_view_puts_robot_and_people_where_they_are() {
    let scenario = hall();
    // 40 columns over 20 m: half a metre a column, a metre a row.
    let people = [
        person_state(0, "alice", (5.25, 3.5), Activity::Walking),
        person_state(1, "bob", (15.25, 8.5), Activity::Absent),
    ];
    let view = ascii(&scenario, &robot_state(Pose::new(12.25, 4.5, std::f64::consts::FRAC_PI_2)), &people, 42, 12);
    let rows = map_rows(&view);
    assert_eq!(rows.len(), 10, "{view}");
    assert!(rows.iter().all(|r| r.len() == 40), "{view}");
    // Row 0 is the top (y from 10 down to 9); the robot at y 4.5 is in row 5, column 24.
    assert_eq!(rows[5][24], '^', "{view}");
    assert_eq!(rows[6][10], '1', "{view}");
    assert!(!rows.iter().flatten().any(|c| *c == '2'), "bob is not here: {view}");
    // The wall across the middle at x = 10 (column 20) from the top down to y = 6.
    assert_eq!(rows[1][20], '#', "{view}");
    assert_eq!((rows[1][8], rows[2][8], rows[1][5], rows[1][10]), ('%', '%', '%', '%'), "the counter, {view}");
    assert_eq!(rows[3][8], 't', "the ticket office, {view}");
    assert_eq!(rows[8][4], 'h', "home, {view}");
    // the whole view: the framed map, then its legend (the robot, each person and what they
    // are doing, each place's letter)
    insta::assert_snapshot!("ascii_hall", view);

    let facing = |heading: f64| {
        let view = ascii(&scenario, &robot_state(Pose::new(12.25, 4.5, heading)), &[], 42, 12);
        map_rows(&view)[5][24]
    };
    assert_eq!([facing(0.0), facing(3.1), facing(-1.6)], ['>', '<', 'v']);
}

#[test]
fn the_ascii_view_keeps_cells_twice_as_tall() {
    // A square map in a wide terminal: as many rows as half the columns.
    let mut scenario = hall();
    scenario.size = Vector2::new(10.0, 10.0);
    scenario.walls.clear();
    let view = ascii(&scenario, &robot_state(Pose::new(5.0, 5.0, 0.0)), &[], 200, 22);
    let rows = map_rows(&view);
    assert_eq!((rows.len(), rows[0].len()), (20, 40), "{view}");
}

/// A crowd: eight people within three metres of each other near two places, each saying
/// something, so that their names and words compete for the same spots.
fn crowd() -> (Scenario, Recording) {
    let mut scenario = hall();
    let names = [
        "ana", "ben", "cleo", "dev", "eli", "fay", "gus", "hal", "ida", "jon", "kim", "lou", "max", "ned", "ola", "pia",
    ];
    scenario.people = names
        .iter()
        .enumerate()
        .map(|(i, name)| person(name, (12.0 + (i % 4) as f64 * 0.8, 3.0 + (i / 4) as f64 * 0.9)))
        .collect();
    scenario.places.push(Place {
        name: "meeting point".to_owned(),
        at: Point2::new(13.0, 4.5),
        heading: None,
        radius: 0.5,
    });
    let mut samples = Vec::new();
    for i in 0..=50 {
        let t = f64::from(i) * 0.1;
        let people = scenario
            .people
            .iter()
            .map(|p| Some(Pose::new(p.start.position.x + 0.05 * t, p.start.position.y, 0.0)))
            .collect();
        samples.push(Sample { time: t, robot: Pose::new(11.0, 4.4, 0.0), arm: vec![], people, other_robots: vec![] });
    }
    let mut events = Vec::new();
    for (i, _) in names.iter().enumerate() {
        let step = 10 + 20 * i as u64;
        let said = Event::Said { person: i, text: format!("Which way to platform {}, please?", i + 1) };
        events.push(TimedEvent { step, time: step as f64 / 50.0, event: said, robot: 0 });
    }
    events.push(TimedEvent {
        step: 200,
        time: 4.0,
        event: Event::RobotSaid { text: "This way, everyone".to_owned() },
        robot: 0,
    });
    (scenario, Recording { interval: 0.1, samples, events })
}

/// The label boxes of a picture: the rectangles of its `labels` layer.
fn label_boxes(picture: &arbor_sim::render::Picture) -> Vec<(f64, f64, f64, f64)> {
    let mut inside = false;
    let mut boxes = Vec::new();
    for item in &picture.items {
        match item {
            Item::Group(name) => inside = *name == "labels",
            Item::EndGroup => inside = false,
            Item::Rect { x, y, w, h, .. } if inside => boxes.push((*x, *y, *w, *h)),
            Item::Rect { .. } | Item::Circle { .. } | Item::Path { .. } | Item::Text { .. } => {}
        }
    }
    boxes
}

#[test]
fn labels_never_cover_each_other_even_in_a_crowd() {
    let (scenario, recording) = crowd();
    for width_px in [240, 700, 1400] {
        // 16 names, 16 sentences, the robot's line and its name, four places; and the
        // counter's name when it no longer fits inside the counter
        let labels = if width_px == 240 { 39 } else { 38 };
        let picture = layout(&scenario, &recording, &RenderOptions { width_px, ..RenderOptions::default() });
        let boxes = label_boxes(&picture);
        let counts = picture
            .items
            .iter()
            .find_map(|item| match item {
                Item::Text { text, .. } => text.starts_with("16 people").then(|| text.clone()),
                Item::Group(_) | Item::EndGroup | Item::Rect { .. } | Item::Circle { .. } | Item::Path { .. } => None,
            })
            .expect("the counts line");
        if boxes.len() < labels {
            let missing = labels - boxes.len();
            assert!(
                counts.ends_with(&format!(", {missing} labels left out")),
                "{counts:?} at width {width_px}, {} boxes",
                boxes.len()
            );
        } else {
            assert!(!counts.contains("left out"), "{counts:?}");
        }
        if width_px == 240 {
            assert!(boxes.len() < labels, "a picture this small has no room for all");
        } else {
            assert_eq!(boxes.len(), labels, "all {labels} labels have room at width {width_px}");
        }
        for (i, a) in boxes.iter().enumerate() {
            for b in &boxes[i + 1..] {
                let dx = (a.0 + a.2).min(b.0 + b.2) - a.0.max(b.0);
                let dy = (a.1 + a.3).min(b.1 + b.3) - a.1.max(b.1);
                assert!(dx <= 0.0 || dy <= 0.0, "at width {width_px}, label {a:?} covers {b:?}");
            }
        }
    }
}
