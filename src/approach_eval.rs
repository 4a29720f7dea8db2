//! `arbor eval approach`: where `approach` stops, scored against each person's own comfort.
//!
//! Each episode puts one simulated person — drawn from the study's population with the
//! evaluation's seed, so never a participant the model trained on — standing 2.5–4 m from
//! the robot's start in the living room or the station (alternately), facing any way. The
//! robot knows them: the face database holds their face (as an enrolment would have
//! stored it) and their profile. The tree looks for them, tries to see their face (which
//! names them, and so gives the model their profile; from behind it cannot), and
//! approaches with the comfort distance by default. Where it stopped is read from the
//! world's last sample and scored with the person's hidden comfort (the simulator's
//! truth, `sim::human::comfort`, read only here): inside their own band (between their
//! 0.2 and 0.8 discomfort contours from the side the robot came from), too far, too close,
//! or in the intimate zone (nearer than 0.45 m, which also counts as too close).
//!
//! Four arms on the same episodes: the learned model with profiles, the learned model
//! with no face database (nothing known of anyone), and the fixed formula, each in two
//! stages (to the person's front at 2 m, a look at their face, then closer); and the
//! learned model with profiles in one stage from wherever the robot is.

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::Point2;
use runtime::run::RunOptions;
use runtime::Time;
use sim::human::comfort::Comfort;
use sim::human::face::face_identity;
use sim::map::StaticMap;
use sim::rng::{SimRng, Stream};
use skills::faces::db::FaceDb;
use skills::faces::UNKNOWN_BELOW;
use skills::proxemics::comfort::INTIMATE_EDGE;

use crate::mission::generated::{EpisodeError, Generated};
use crate::proxemics_data::{population, Participant};

const LIVING_ROOM: &str = include_str!("../examples/living_room/world.yaml");
const STATION: &str = include_str!("../examples/station/world.yaml");

/// The evaluation's tree: a social robot's approach in two stages. It comes to the
/// person's front at a social distance (2 m: Hall's social zone) so that they see it and
/// it sees their face, which names them when they are known and so gives the model their
/// profile; then it comes to the comfortable distance. The person is looked for again at
/// 2 m: going round them, the robot may have lost their track and found them anew.
/// `{comfort}` is the model.
const TREE: &str = r#"/// Comes to the person's front, tries to see their face, then comes closer.
tree main {
  sequence {
    wait_for_person(timeout: 5s, within: 6m) -> person
    approach(person: person, distance: 2m, from: "front")
    wait_for_person(timeout: 2s, within: 2.5m) -> near
    fallback {
      detect_face()
      succeed()
    }
    approach(person: near, comfort: "{comfort}", from: "front")
  }
}
"#;

/// The same in one stage, from wherever the robot is: it sees the face only when the
/// person happens to face it.
const DIRECT_TREE: &str = r#"/// Looks at the person, tries to see their face, and approaches from where it is.
tree main {
  sequence {
    wait_for_person(timeout: 5s, within: 6m) -> person
    turn_to(target: person)
    fallback {
      detect_face()
      succeed()
    }
    approach(person: person, comfort: "{comfort}")
  }
}
"#;

/// The person's name in the world and the face database.
const NAME: &str = "visitor";
/// How far from the robot's start the person stands, metres.
const DISTANCE: (f64, f64) = (2.5, 4.0);
/// The room a standing person needs from walls and furniture, metres.
const CLEARANCE: f64 = 0.8;
/// Simulated seconds an episode may take.
const TIME_LIMIT: f64 = 60.0;

/// Why the evaluation could not run.
#[derive(Debug, thiserror::Error)]
pub enum ApproachEvalError {
    #[error(transparent)]
    Episode(#[from] EpisodeError),
    #[error("cannot write the episode's face database: {0}")]
    Faces(String),
    #[error("the example world does not load: {0}")]
    World(String),
    #[error("no free spot for a person near the robot in {0}")]
    NoSpot(&'static str),
}

/// Where a stop fell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    InBand,
    TooFar,
    /// Nearer than the band, outside the intimate zone.
    TooClose,
    Intimate,
    /// The approach did not succeed.
    Failed,
}

/// One approach, scored.
#[derive(Debug, Clone, PartialEq)]
pub struct Scored {
    pub world: &'static str,
    /// What the model answered last, as the trace told it.
    pub told: String,
    pub stop: Stop,
    pub distance: f64,
    /// The band (near, far) from the side the robot ended on.
    pub band: (f64, f64),
    /// Whether the trace says the model knew something of the person.
    pub knew_profile: bool,
}

/// The arms: which comfort model, whether the face database knows the person, which tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arm {
    LearnedWithProfiles,
    LearnedUnknown,
    Formula,
    LearnedDirect,
}

impl Arm {
    pub const ALL: [Arm; 4] = [Arm::LearnedWithProfiles, Arm::LearnedUnknown, Arm::Formula, Arm::LearnedDirect];

    pub fn name(self) -> &'static str {
        match self {
            Arm::LearnedWithProfiles => "learned, profiles in the face database",
            Arm::LearnedUnknown => "learned, nothing known (no face database)",
            Arm::Formula => "fixed formula",
            Arm::LearnedDirect => "learned, profiles, one stage from where the robot is",
        }
    }

    fn knows_faces(self) -> bool {
        matches!(self, Arm::LearnedWithProfiles | Arm::LearnedDirect)
    }

    fn tree(self) -> String {
        let (tree, comfort) = match self {
            Arm::LearnedWithProfiles | Arm::LearnedUnknown => (TREE, "learned"),
            Arm::Formula => (TREE, "formula"),
            Arm::LearnedDirect => (DIRECT_TREE, "learned"),
        };
        tree.replace("{comfort}", comfort)
    }
}

/// The scored approaches of each arm.
#[derive(Debug, Clone, PartialEq)]
pub struct ApproachReport {
    pub arms: Vec<(Arm, Vec<Scored>)>,
}

/// One episode's person and spot.
struct Episode {
    world: &'static str,
    text: &'static str,
    person: Participant,
    at: Point2<f64>,
    facing_degrees: f64,
    face_seed: u64,
}

/// An example world, read once for the spots of all its episodes.
struct Room {
    name: &'static str,
    text: &'static str,
    scenario: sim::Scenario,
    map: StaticMap,
}

impl Room {
    fn read(name: &'static str, text: &'static str) -> Result<Room, ApproachEvalError> {
        let scenario =
            sim::load::parse_world(text, Path::new(name)).map_err(|e| ApproachEvalError::World(e.to_string()))?;
        let map = StaticMap::new(&scenario);
        Ok(Room { name, text, scenario, map })
    }
}

fn spot(room: &Room, rng: &mut SimRng) -> Result<Point2<f64>, ApproachEvalError> {
    let (scenario, map) = (&room.scenario, &room.map);
    let start = scenario.robot.start;
    for _ in 0..1000 {
        let d = rng.range(DISTANCE.0, DISTANCE.1);
        let bearing = rng.range(0.0, std::f64::consts::TAU);
        let at = start.position + nalgebra::Vector2::new(d * bearing.cos(), d * bearing.sin());
        let inside = at.x > CLEARANCE
            && at.y > CLEARANCE
            && at.x < scenario.size.x - CLEARANCE
            && at.y < scenario.size.y - CLEARANCE;
        if inside && map.nearest(at).is_none_or(|n| n.distance > CLEARANCE) {
            return Ok(at);
        }
    }
    Err(ApproachEvalError::NoSpot(room.name))
}

fn episodes(count: usize, seed: u64) -> Result<Vec<Episode>, ApproachEvalError> {
    // the population's seed is the evaluation's own, far from the study's (1, 2, …)
    let people = population(seed.wrapping_add(7_000_000), count, None);
    let rooms = [Room::read("living_room", LIVING_ROOM)?, Room::read("station", STATION)?];
    people
        .into_iter()
        .enumerate()
        .map(|(i, person)| {
            let mut rng = SimRng::new(seed, Stream::Comfort, (9 << 32) + i as u64);
            let room = &rooms[i % 2];
            let at = spot(room, &mut rng)?;
            let facing_degrees = rng.range(-180.0, 180.0);
            Ok(Episode { world: room.name, text: room.text, person, at, facing_degrees, face_seed: 50_000 + i as u64 })
        })
        .collect()
}

/// Runs `count` episodes of `seed` for each arm.
pub fn evaluate(count: usize, seed: u64) -> Result<ApproachReport, ApproachEvalError> {
    let episodes = episodes(count, seed)?;
    let mut arms = Vec::new();
    for arm in Arm::ALL {
        let tree = arm.tree();
        let results = crate::parallel::in_order(episodes.len(), |i| run_episode(&episodes[i], &tree, arm, seed));
        arms.push((arm, results.into_iter().collect::<Result<Vec<_>, _>>()?));
    }
    Ok(ApproachReport { arms })
}

fn run_episode(episode: &Episode, tree: &str, arm: Arm, seed: u64) -> Result<Scored, ApproachEvalError> {
    let mission = Generated::new(tree, episode.text, 1)?;
    let faces = tempfile::tempdir().map_err(|e| ApproachEvalError::Faces(e.to_string()))?;
    let db_path = faces.path().join("faces.yaml");
    if arm.knows_faces() {
        let mut db = FaceDb::open(&db_path).map_err(|e| ApproachEvalError::Faces(e.to_string()))?;
        let face = face_identity(episode.face_seed);
        db.enrol_with_profile(NAME, &[face.as_slice()], "09:00", episode.person.profile(), UNKNOWN_BELOW)
            .map_err(|e| ApproachEvalError::Faces(e.to_string()))?;
    }
    let mut people = String::new();
    let _ = writeln!(
        people,
        "  - {{name: {NAME}, face_seed: {}, start: {{at: [{:.3}, {:.3}], heading: {:.1}}}, behaviour: {{kind: stand, facing: {:.1}}}}}",
        episode.face_seed, episode.at.x, episode.at.y, episode.facing_degrees, episode.facing_degrees
    );
    let run = RunOptions { until: Some(Time::from_secs_f64(TIME_LIMIT)), ..RunOptions::default() };
    let faces_path = arm.knows_faces().then_some(db_path.as_path());
    let (trace, end) = mission.run_to_end(&people, seed, run, faces_path)?;
    let knew_profile = trace.contains("learned proxemics model") && trace.contains(", knowing ");
    let told = trace
        .lines()
        .rev()
        .filter(|l| l.contains(" m for "))
        .find_map(|l| l.split_once(" log \"").map(|(_, said)| said.trim_end_matches('"').replace("\\\"", "")))
        .unwrap_or_default();
    let succeeded = trace.lines().any(|l| l.contains(" main RUNNING -> SUCCESS"));
    let last = end.recording.samples.last();
    let (robot, person) = match last.map(|s| (s.robot, s.people.first().copied().flatten())) {
        Some((robot, Some(person))) => (robot, person),
        _ => {
            return Ok(Scored {
                world: episode.world,
                told,
                stop: Stop::Failed,
                distance: f64::NAN,
                band: (0.0, 0.0),
                knew_profile,
            })
        }
    };
    let away = robot.position - person.position;
    let distance = away.norm();
    let angle = stdx::angle::wrap(away.y.atan2(away.x) - person.heading);
    let comfort: &Comfort = &episode.person.comfort;
    let band = (comfort.contour(0.8, angle), comfort.contour(0.2, angle));
    let stop = if !succeeded {
        Stop::Failed
    } else if distance < INTIMATE_EDGE {
        Stop::Intimate
    } else if distance < band.0 {
        Stop::TooClose
    } else if distance > band.1 {
        Stop::TooFar
    } else {
        Stop::InBand
    };
    Ok(Scored { world: episode.world, told, stop, distance, band, knew_profile })
}

/// Shares of one arm's approaches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shares {
    pub approaches: usize,
    pub in_band: f64,
    pub too_far: f64,
    /// Nearer than the band, the intimate zone included.
    pub too_close: f64,
    pub intimate: usize,
    pub failed: usize,
    pub knew_profile: usize,
}

pub fn shares(scored: &[Scored]) -> Shares {
    let n = scored.len().max(1) as f64;
    let count = |stop: Stop| scored.iter().filter(|s| s.stop == stop).count();
    Shares {
        approaches: scored.len(),
        in_band: count(Stop::InBand) as f64 / n,
        too_far: count(Stop::TooFar) as f64 / n,
        too_close: (count(Stop::TooClose) + count(Stop::Intimate)) as f64 / n,
        intimate: count(Stop::Intimate),
        failed: count(Stop::Failed),
        knew_profile: scored.iter().filter(|s| s.knew_profile).count(),
    }
}

/// One line per approach: the arm, the world, where it stopped against the band, and what
/// the model said.
pub fn render_each(report: &ApproachReport) -> String {
    let mut out = String::new();
    for (arm, scored) in &report.arms {
        for (i, s) in scored.iter().enumerate() {
            let _ = writeln!(
                out,
                "{} #{i} {}: {:?} at {:.2} m, band {:.2}–{:.2} m; {}",
                arm.name(),
                s.world,
                s.stop,
                s.distance,
                s.band.0,
                s.band.1,
                s.told
            );
        }
    }
    out
}

/// The report as `arbor eval approach` prints it; the last line is the learned model's with
/// profiles.
pub fn render(report: &ApproachReport) -> String {
    let mut out = String::from(
        "| comfort distance | approaches | in band | too far | too close | intimate | failed | profile used |\n|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for (arm, scored) in &report.arms {
        let s = shares(scored);
        let _ = writeln!(
            out,
            "| {} | {} | {:.3} | {:.3} | {:.3} | {} | {} | {} |",
            arm.name(),
            s.approaches,
            s.in_band,
            s.too_far,
            s.too_close,
            s.intimate,
            s.failed,
            s.knew_profile
        );
    }
    for world in ["living_room", "station"] {
        let _ = write!(out, "{world}:");
        for (arm, scored) in &report.arms {
            let here: Vec<Scored> = scored.iter().filter(|s| s.world == world).cloned().collect();
            let _ =
                write!(out, " {} in band {:.3};", arm.name().split(',').next().unwrap_or(""), shares(&here).in_band);
        }
        out.push('\n');
    }
    if let Some((_, scored)) = report.arms.iter().find(|(a, _)| *a == Arm::LearnedWithProfiles) {
        let s = shares(scored);
        let _ = writeln!(
            out,
            "in_band: {:.3} too_close: {:.3} intimate: {} ({} approaches)",
            s.in_band, s.too_close, s.intimate, s.approaches
        );
    }
    out
}
