//! `arbor sim WORLD.yaml`: runs a world with the robot idle or following the world's
//! scripted commands, prints what happened, and draws it.
//!
//! Prints one trace line per event (`t=3.20s  alice says "Hello"`) and a summary line last;
//! `--render` writes one picture of the whole run, `--frames` one picture per frame, and
//! `--ascii` prints the final top view. Exit codes: 0 the world ran, 2 it could not be
//! loaded, an argument is wrong or a picture cannot be written.

use std::fs;
use std::path::{Path, PathBuf};

use sim::render::{self, RenderOptions};
use sim::state::Event;
use sim::world::World;
use sim::{Recording, Scenario};

use super::Outcome;
use crate::error_report::error_report;
use crate::fs_loader::describe_io_error;
use crate::output::{eprint_str, print_str, shown};
use crate::picture::{self, PictureError};
use crate::report::Style;
use crate::world_file::WorldFileError;

/// The longest run `arbor sim` accepts, simulated seconds (a day).
pub const MAX_SECONDS: f64 = 86_400.0;

/// The most frames `--frames` writes in one run.
pub const MAX_FRAMES: usize = 10_000;

/// Seconds between recorded poses when frames do not ask for finer.
const SAMPLE_INTERVAL: f64 = 0.1;

/// Run a world and show what happens in it.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// The world file, or a mission folder with a `world.yaml`
    #[arg(value_name = "WORLD.yaml")]
    pub world: PathBuf,

    /// Simulated seconds to run
    #[arg(long, default_value_t = 30.0, value_parser = parse_seconds)]
    pub seconds: f64,

    /// Seed for the run, instead of the world's `seed`
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,

    /// Draw the whole run into this picture: a `.svg` or `.png` file
    #[arg(long, value_name = "out.svg|out.png")]
    pub render: Option<PathBuf>,

    /// Write one picture per frame into this folder (`frame_0000.svg`, …); the folder may
    /// hold nothing but earlier frames
    #[arg(long, value_name = "DIR")]
    pub frames: Option<PathBuf>,

    /// Frames per simulated second, for `--frames`
    #[arg(long, default_value_t = 1.0, value_parser = parse_fps)]
    pub fps: f64,

    /// Picture format of the frames
    #[arg(long, value_enum, default_value_t = Format::Svg)]
    pub frame_format: Format,

    /// Width of the pictures in pixels
    #[arg(long, default_value_t = 1400, value_parser = clap::value_parser!(u32).range(240..=8000))]
    pub width: u32,

    /// Print the top view at the end of the run in characters
    #[arg(long)]
    pub ascii: bool,

    /// Print no trace, only the summary line
    #[arg(long)]
    pub quiet: bool,
}

/// The picture formats, where `arbor sim`'s arguments name them.
pub use crate::picture::Format;

fn parse_seconds(text: &str) -> Result<f64, String> {
    let text = text.strip_suffix('s').unwrap_or(text);
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && (0.0..=MAX_SECONDS).contains(&s) => Ok(s),
        Ok(_) => Err(format!("the run must last from 0 to {MAX_SECONDS} seconds")),
        Err(_) => Err(format!("`{text}` is not a number of seconds")),
    }
}

fn parse_fps(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(fps) if fps.is_finite() && fps > 0.0 && fps <= 100.0 => Ok(fps),
        Ok(_) => Err("the frame rate must be above 0 and at most 100 per second".to_owned()),
        Err(_) => Err(format!("`{text}` is not a number")),
    }
}

pub fn run(args: &Args) -> Outcome {
    match simulate(args, Style::for_stderr()) {
        Ok(output) => {
            print_str(&output.stdout);
            if !output.notes.is_empty() {
                eprint_str(&output.notes);
            }
            Outcome::Clean
        }
        Err(report) => {
            eprint_str(&report);
            Outcome::Failed
        }
    }
}

/// What a run prints.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Printed {
    /// The trace, the top view and the summary line.
    pub stdout: String,
    /// What was written where (`wrote out.svg`), for stderr.
    pub notes: String,
}

/// Why `arbor sim` did not run, or did not write its pictures.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("cannot read `{}`: {}", shown(.path), describe_io_error(.source))]
    Unreadable { path: PathBuf, source: std::io::Error },
    #[error("no `world.yaml` in `{}`", shown(.0))]
    NoWorld(PathBuf),
    #[error("{0} frames is more than {MAX_FRAMES}")]
    TooManyFrames(usize),
    #[error(transparent)]
    World(#[from] WorldFileError),
    #[error("cannot use `{}` for frames: {}", shown(.path), describe_io_error(.source))]
    FramesUnusable { path: PathBuf, source: std::io::Error },
    #[error("`{}` is not a folder", shown(.0))]
    FramesNotAFolder(PathBuf),
    /// The frames folder holds other files (sorted; the first is named).
    #[error(
        "`{}` holds files that are not frames (`{}`{}); frames are written only into an empty folder or one of earlier frames",
        shown(.path),
        .strangers.first().map_or("", String::as_str),
        if .strangers.len() > 1 { format!(" and {} more", .strangers.len() - 1) } else { String::new() }
    )]
    FramesFolderNotEmpty { path: PathBuf, strangers: Vec<String> },
    #[error(transparent)]
    Picture(#[from] PictureError),
}

impl SimError {
    /// The report for stderr, a world's problems in `style`.
    pub fn render(&self, style: Style) -> String {
        let hint = match self {
            SimError::World(err) => return err.render(style),
            SimError::Picture(err) => return err.render(),
            SimError::NoWorld(_) => Some("give a world file, or a mission folder that holds `world.yaml`".to_owned()),
            SimError::TooManyFrames(_) => Some("lower `--fps` or `--seconds`".to_owned()),
            SimError::FramesNotAFolder(_) => Some("`--frames` takes a folder for the pictures".to_owned()),
            SimError::FramesFolderNotEmpty { path, .. } => {
                Some(format!("choose a new folder, like `--frames {}/frames`", shown(path)))
            }
            SimError::Unreadable { .. } | SimError::FramesUnusable { .. } => None,
        };
        error_report(self, hint.as_deref())
    }
}

/// Everything `arbor sim` does, returning what it prints, or the report for stderr (in
/// `style`) when something is wrong. Pictures are written as a side effect.
pub fn simulate(args: &Args, style: Style) -> Result<Printed, String> {
    simulate_world(args).map_err(|err| err.render(style))
}

fn simulate_world(args: &Args) -> Result<Printed, SimError> {
    let world_path = world_file(&args.world)?;
    let render_format = match &args.render {
        Some(path) => Some(Format::of(path)?),
        None => None,
    };
    let frame_count = if args.frames.is_some() { (args.seconds * args.fps + 1e-9).floor() as usize + 1 } else { 0 };
    if frame_count > MAX_FRAMES {
        return Err(SimError::TooManyFrames(frame_count));
    }
    // The world first: a file that does not load must leave no frames folder behind.
    let mut scenario = crate::world_file::load(&world_path)?;
    if let Some(path) = &args.render {
        // Refuse a picture that cannot be written before the run, not after it.
        picture::check_destination(path)?;
    }
    if let Some(dir) = &args.frames {
        prepare_frames_dir(dir)?;
    }
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    let interval = if args.frames.is_some() { SAMPLE_INTERVAL.min(1.0 / args.fps) } else { SAMPLE_INTERVAL };
    let mut world = World::new(scenario);
    let recording = world.record(args.seconds, interval);

    let mut out = String::new();
    if !args.quiet {
        for event in &recording.events {
            out.push_str(&world.event_line(event));
            out.push('\n');
        }
    }
    let options = RenderOptions { width_px: args.width, ..RenderOptions::default() };
    let mut notes = String::new();
    if let (Some(path), Some(format)) = (&args.render, render_format) {
        picture::write(path, world.scenario(), &recording, &options, format)?;
        notes.push_str(&format!("wrote {}\n", shown(path)));
    }
    if let Some(dir) = &args.frames {
        write_frames(dir, args, world.scenario(), &recording, &options, frame_count)?;
        let frames = if frame_count == 1 { "frame" } else { "frames" };
        notes.push_str(&format!("wrote {frame_count} {frames} to {}\n", shown(dir)));
    }
    if args.ascii {
        let robots: Vec<&sim::state::RobotState> = world.robots().collect();
        out.push_str(&render::ascii_robots(world.scenario(), &robots, world.people(), 80, 32));
    }
    out.push_str(&summary(world.scenario(), &world, &recording));
    out.push('\n');
    if args.quiet {
        notes.clear();
    }
    Ok(Printed { stdout: out, notes })
}

/// The world file a path names: the path itself, or `world.yaml` in a folder.
fn world_file(path: &Path) -> Result<PathBuf, SimError> {
    match fs::metadata(path) {
        Ok(meta) if meta.is_dir() => {
            let inner = path.join("world.yaml");
            if inner.is_file() {
                Ok(inner)
            } else {
                Err(SimError::NoWorld(path.to_owned()))
            }
        }
        Ok(_) => Ok(path.to_owned()),
        Err(source) => Err(SimError::Unreadable { path: path.to_owned(), source }),
    }
}

/// `frame_0000.svg`: `frame_`, at least four digits, the extension.
fn is_frame_name(name: &str) -> bool {
    let Some(rest) = name.strip_prefix("frame_") else { return false };
    let Some((digits, ext)) = rest.split_once('.') else { return false };
    digits.len() >= 4 && digits.bytes().all(|b| b.is_ascii_digit()) && (ext == "svg" || ext == "png")
}

/// Makes the frames folder, or checks that the one there holds only frames, so that a
/// mistyped `--frames .` cannot scatter pictures among someone's files.
fn prepare_frames_dir(dir: &Path) -> Result<(), SimError> {
    let cannot = |source: std::io::Error| SimError::FramesUnusable { path: dir.to_owned(), source };
    match fs::metadata(dir) {
        Ok(meta) if !meta.is_dir() => return Err(SimError::FramesNotAFolder(dir.to_owned())),
        Ok(_) => {}
        Err(err) if err.kind() == std::io::ErrorKind::NotFound => {
            fs::create_dir_all(dir).map_err(cannot)?;
            return Ok(());
        }
        Err(err) => return Err(cannot(err)),
    }
    let mut strangers = Vec::new();
    for entry in fs::read_dir(dir).map_err(cannot)? {
        let entry = entry.map_err(cannot)?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_file = entry.file_type().map(|t| t.is_file()).unwrap_or(false);
        if !(is_file && is_frame_name(&name)) {
            strangers.push(name);
        }
    }
    strangers.sort();
    if strangers.is_empty() {
        Ok(())
    } else {
        Err(SimError::FramesFolderNotEmpty { path: dir.to_owned(), strangers })
    }
}

/// Writes frame `i` at `i / fps` seconds, then removes frames of an earlier, longer run.
fn write_frames(
    dir: &Path,
    args: &Args,
    scenario: &Scenario,
    recording: &Recording,
    options: &RenderOptions,
    count: usize,
) -> Result<(), SimError> {
    let ext = args.frame_format.extension();
    let mut written = Vec::with_capacity(count);
    let bar = crate::output::progress(count, "frames");
    for i in 0..count {
        let t = i as f64 / args.fps;
        let frame = RenderOptions { until: Some(t), ..options.clone() };
        let name = format!("frame_{i:04}.{ext}");
        picture::write(&dir.join(&name), scenario, recording, &frame, args.frame_format)?;
        written.push(name);
        bar.inc(1);
    }
    bar.finish_and_clear();
    if let Ok(entries) = fs::read_dir(dir) {
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if is_frame_name(&name) && !written.contains(&name) {
                let _ = fs::remove_file(entry.path());
            }
        }
    }
    Ok(())
}

/// `station: 30.0 s (1500 steps), seed 7; 5 people; 6 lines said, robot said 1, 1 touch, 0 bumps`.
fn summary(scenario: &Scenario, world: &World, recording: &Recording) -> String {
    let (mut said, mut robot_said, mut touches, mut bumps, mut appeared) = (0, 0, 0, 0, 0);
    for event in &recording.events {
        match event.event {
            Event::Said { .. } => said += 1,
            Event::RobotSaid { .. } => robot_said += 1,
            Event::Touched { .. } => touches += 1,
            Event::Bumped => bumps += 1,
            Event::Appeared { .. } => appeared += 1,
            Event::Left { .. } | Event::Released { .. } | Event::Feinted { .. } | Event::Reshaped { .. } => {}
        }
    }
    let plural = |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
    // A fold from +0.0: summing no distances must not print "-0.0 m".
    let travelled =
        recording.samples.windows(2).fold(0.0, |sum, w| sum + (w[1].robot.position - w[0].robot.position).norm());
    format!(
        "{}: {:.1} s ({} steps), seed {}; {} appeared; {} said, robot said {}, {}, {}; robot moved {:.1} m",
        scenario.name,
        world.time(),
        world.steps(),
        scenario.seed,
        plural(appeared, "person", "people"),
        plural(said, "line", "lines"),
        robot_said,
        plural(touches, "touch", "touches"),
        plural(bumps, "bump", "bumps"),
        travelled,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_names() {
        assert!(is_frame_name("frame_0000.svg"));
        assert!(is_frame_name("frame_12345.png"));
        assert!(!is_frame_name("frame_01.svg"));
        assert!(!is_frame_name("frame_0000.svg.bak"));
        assert!(!is_frame_name("notes.txt"));
    }

    #[test]
    fn durations() {
        assert_eq!(parse_seconds("30"), Ok(30.0));
        assert_eq!(parse_seconds("2.5s"), Ok(2.5));
        assert!(parse_seconds("-1").is_err());
        assert!(parse_seconds("nan").is_err());
        assert!(parse_fps("0").is_err());
    }
}
