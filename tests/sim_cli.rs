//! `arbor sim`: every example world loads, runs and draws; the trace and the summary are
//! printed; pictures and frames are written where asked and nowhere else; a bad world is
//! refused with exit code 2 and its problems shown at their line.
//!
//! Most tests call the command through the library (`simulate`), which is what the binary
//! runs; a few run the binary for its exit codes and streams.

mod support;
use std::fs;
use std::path::{Path, PathBuf};
use support::temp_dir;

use arbor::commands::sim::{simulate, Args, Format};
use arbor::report::Style;

const EXAMPLES: [&str; 4] = ["station", "living_room", "corridor", "lab"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn args(world: impl Into<PathBuf>, seconds: f64) -> Args {
    Args {
        world: world.into(),
        seconds,
        seed: None,
        render: None,
        frames: None,
        fps: 1.0,
        frame_format: Format::Svg,
        width: 800,
        ascii: false,
        quiet: false,
    }
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .expect("read dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn every_example_world_loads_records_and_draws() {
    for example in EXAMPLES {
        let dir = root().join("examples").join(example);
        let printed = simulate(&args(&dir, 30.0), Style::PLAIN).unwrap_or_else(|e| panic!("{example}:\n{e}"));
        let last = printed.stdout.lines().last().unwrap_or_default();
        assert!(last.starts_with(&format!("{example}: 30.0 s (1500 steps)")), "{example}: {last}");
        assert!(printed.stdout.contains("appears at"), "{example}: nobody appears\n{}", printed.stdout);
        assert!(printed.stdout.contains(" says "), "{example}: nobody speaks\n{}", printed.stdout);
        // The README shows the committed picture: it must exist and be this world's.
        let picture = fs::read_to_string(dir.join("world.svg")).unwrap_or_else(|e| panic!("{example}/world.svg: {e}"));
        assert!(picture.contains(&format!("{example} — ")), "{example}/world.svg is not a picture of {example}");
        let readme = fs::read_to_string(dir.join("README.md")).unwrap_or_else(|e| panic!("{example}/README.md: {e}"));
        assert!(readme.contains(&format!("arbor sim examples/{example}")), "{example}/README.md has no command");
    }
}

/// The whole trace of the station's first 30 s is a snapshot: who appears, speaks and leaves,
/// and when, then the summary line.
#[test]
fn the_station_trace_tells_who_did_what() {
    let printed = simulate(&args(root().join("examples/station"), 30.0), Style::PLAIN).expect("runs");
    insta::assert_snapshot!("sim_station_30s", printed.stdout);
    // Lines come in time order.
    let times: Vec<f64> =
        printed.stdout.lines().filter_map(|l| l.strip_prefix("t=")?.split_once('s')?.0.parse().ok()).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]), "{times:?}");
}

#[test]
fn the_same_world_and_seed_print_the_same_and_the_seed_is_applied() {
    let world = root().join("examples/corridor/world.yaml");
    let a = simulate(&args(&world, 20.0), Style::PLAIN).expect("runs");
    let b = simulate(&args(&world, 20.0), Style::PLAIN).expect("runs");
    assert_eq!(a, b);
    let seeded = simulate(&Args { seed: Some(99), ..args(&world, 20.0) }, Style::PLAIN).expect("runs");
    assert!(seeded.stdout.lines().last().unwrap_or_default().contains("seed 99"), "{}", seeded.stdout);
    // A folder and its `world.yaml` are the same world.
    let folder = simulate(&args(root().join("examples/corridor"), 20.0), Style::PLAIN).expect("runs");
    assert_eq!(a, folder);
}

#[test]
fn quiet_prints_only_the_summary_and_ascii_adds_the_top_view() {
    let world = root().join("examples/lab");
    let quiet = simulate(&Args { quiet: true, ..args(&world, 5.0) }, Style::PLAIN).expect("runs");
    assert_eq!(quiet.stdout.lines().count(), 1, "{}", quiet.stdout);
    let view = simulate(&Args { quiet: true, ascii: true, ..args(&world, 5.0) }, Style::PLAIN).expect("runs");
    let lines: Vec<&str> = view.stdout.lines().collect();
    // the lab after 5 s: the framed map, its legend, the summary line
    insta::assert_snapshot!("sim_lab_ascii_5s", view.stdout);
    // The top view and its legend fit an 80-column terminal; the summary line follows.
    assert!(lines[..lines.len() - 1].iter().all(|l| l.chars().count() <= 80), "{}", view.stdout);
}

#[test]
fn render_writes_svg_and_png_and_leaves_no_temporary_files() {
    let dir = temp_dir("render");
    let world = root().join("examples/living_room");
    let svg = dir.join("out.svg");
    let png = dir.join("out.PNG");
    let printed = simulate(&Args { render: Some(svg.clone()), ..args(&world, 10.0) }, Style::PLAIN).expect("runs");
    assert!(printed.notes.contains("wrote "), "{printed:?}");
    simulate(&Args { render: Some(png.clone()), ..args(&world, 10.0) }, Style::PLAIN).expect("runs");
    let text = fs::read_to_string(&svg).expect("svg written");
    assert!(text.contains("living_room — 0–10 s, seed 3"), "{text}");
    assert!(text.contains("mia"));
    let bytes = fs::read(&png).expect("png written");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // Width 800 in the PNG header (bytes 16..20, big-endian).
    assert_eq!(u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]), 800);
    assert_eq!(names_in(&dir), ["out.PNG", "out.svg"]);
    // Overwriting keeps one file.
    simulate(&Args { render: Some(svg.clone()), ..args(&world, 2.0) }, Style::PLAIN).expect("runs");
    assert!(fs::read_to_string(&svg).expect("svg").contains("0–2 s"));
    assert_eq!(names_in(&dir), ["out.PNG", "out.svg"]);
}

#[test]
fn an_unknown_picture_format_or_folder_is_refused_before_running() {
    let dir = temp_dir("format");
    let world = root().join("examples/lab");
    let err = simulate(&Args { render: Some(dir.join("out.gif")), ..args(&world, 1.0) }, Style::PLAIN)
        .expect_err("gif refused");
    assert_eq!(
        err,
        format!(
            "error: cannot tell the picture format of `{}`\n  = hint: name it `….svg` or `….png`\n",
            dir.join("out.gif").display()
        )
    );
    let err = simulate(&args(dir.to_path_buf(), 1.0), Style::PLAIN).expect_err("a folder without world.yaml");
    assert!(err.starts_with("error: no `world.yaml` in "), "{err}");
    let err = simulate(&args(dir.join("nope.yaml"), 1.0), Style::PLAIN).expect_err("missing");
    assert!(err.ends_with("no such file or folder\n"), "{err}");
}

#[test]
fn frames_are_numbered_per_second_and_stale_ones_removed() {
    let dir = temp_dir("frames");
    let frames = dir.join("frames");
    let world = root().join("examples/lab");
    let printed = simulate(&Args { frames: Some(frames.clone()), ..args(&world, 4.0) }, Style::PLAIN).expect("runs");
    assert!(printed.notes.contains("wrote 5 frames to"), "{printed:?}");
    assert_eq!(
        names_in(&frames),
        ["frame_0000.svg", "frame_0001.svg", "frame_0002.svg", "frame_0003.svg", "frame_0004.svg"]
    );
    let first = fs::read_to_string(frames.join("frame_0000.svg")).expect("frame");
    let last = fs::read_to_string(frames.join("frame_0004.svg")).expect("frame");
    assert!(first.contains("lab — 0–0 s"), "{first}");
    assert!(last.contains("lab — 0–4 s"), "{last}");
    assert!(!first.contains("Let me try the arm") && last.contains("Let me try the arm"));

    // A shorter run at 2 fps into the same folder: its frames, and none of the old extra ones.
    let png = Args { frames: Some(frames.clone()), fps: 2.0, frame_format: Format::Png, ..args(&world, 1.0) };
    simulate(&png, Style::PLAIN).expect("runs");
    assert_eq!(names_in(&frames), ["frame_0000.png", "frame_0001.png", "frame_0002.png"]);
}

#[test]
fn frames_never_go_into_a_folder_of_other_files() {
    let dir = temp_dir("foreign");
    fs::write(dir.join("notes.txt"), "mine").expect("write");
    let world = root().join("examples/lab");
    let err =
        simulate(&Args { frames: Some(dir.to_path_buf()), ..args(&world, 2.0) }, Style::PLAIN).expect_err("refused");
    assert!(
        err.starts_with(&format!("error: `{}` holds files that are not frames (`notes.txt`)", dir.display())),
        "{err}"
    );
    assert_eq!(names_in(&dir), ["notes.txt"]);
    assert_eq!(fs::read_to_string(dir.join("notes.txt")).expect("kept"), "mine");
}

fn arbor(args: &[&str], dir: &Path) -> (Option<i32>, String, String) {
    support::arbor_in(dir, args)
}

#[test]
fn the_binary_exits_0_on_a_world_and_2_on_a_broken_one() {
    let (code, stdout, stderr) = arbor(&["sim", "examples/station", "--seconds", "3"], &root());
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.starts_with("t=0.00s  anna appears at (2.00, 12.50)\n"), "{stdout}");
    assert!(stdout.ends_with("robot moved 0.0 m\n"), "{stdout}");
    assert!(stdout.lines().last().unwrap_or_default().starts_with("station: 3.0 s (150 steps), seed 7; "), "{stdout}");

    let dir = temp_dir("broken");
    fs::write(dir.join("world.yaml"), "size: [10, 6]\npeople:\n  - name: ann\n    hieght: 1.7\n    start: cafee\n")
        .expect("write");
    let (code, stdout, stderr) = arbor(&["sim", "world.yaml"], &dir);
    assert_eq!(code, Some(2), "{stderr}");
    assert_eq!(stdout, "");
    // every problem at its line, with the source shown, and that nothing was run
    insta::assert_snapshot!("sim_broken_world_stderr", stderr);
    assert_eq!(names_in(&dir), ["world.yaml"]);

    let (code, _, stderr) = arbor(&["sim", "examples/station", "--seconds", "-3"], &root());
    assert_eq!(code, Some(2), "{stderr}");
}

/// The pictures the READMEs show are what their commands draw today, byte for byte. This
/// pins the whole simulation — people, physics, rendering — across builds: when a change
/// moves anyone, this fails until the pictures are redrawn with the READMEs' commands.
#[test]
fn the_committed_pictures_are_what_the_readme_commands_draw() {
    for example in EXAMPLES {
        let dir = root().join("examples").join(example);
        let readme = fs::read_to_string(dir.join("README.md")).expect("readme");
        let picture = format!("examples/{example}/world.svg");
        let command = readme
            .lines()
            .find_map(|l| l.trim().strip_prefix("arbor sim ").filter(|rest| rest.contains(&picture)))
            .unwrap_or_else(|| panic!("{example}/README.md has no `arbor sim … --render {picture}` line"));
        let out = temp_dir(example);
        let fresh = out.join("world.svg");
        let fresh_text = fresh.to_string_lossy().into_owned();
        let mut args = vec!["sim"];
        args.extend(command.split_whitespace().map(|w| if w == picture { fresh_text.as_str() } else { w }));
        args.push("--quiet");
        let (code, _, stderr) = arbor(&args, &root());
        assert_eq!(code, Some(0), "{example}: {stderr}");
        let committed = fs::read(root().join(&picture)).expect("committed picture");
        let drawn = fs::read(&fresh).expect("fresh picture");
        assert!(committed == drawn, "{picture} is stale: redraw it with `cargo run --release -- sim {command}`");
    }
}

#[test]
fn a_picture_that_cannot_be_written_is_refused_before_running() {
    let dir = temp_dir("unwritable");
    let world = root().join("examples/lab");
    let into_missing = dir.join("no/such/folder/run.svg");
    let err =
        simulate(&Args { render: Some(into_missing.clone()), ..args(&world, 5.0) }, Style::PLAIN).expect_err("refused");
    assert_eq!(
        err,
        format!(
            "error: cannot write `{}`: there is no folder `{}`\n",
            into_missing.display(),
            dir.join("no/such/folder").display()
        )
    );
    let folder = dir.join("a-folder.svg");
    fs::create_dir_all(&folder).expect("mkdir");
    let err = simulate(&Args { render: Some(folder.clone()), ..args(&world, 5.0) }, Style::PLAIN).expect_err("refused");
    assert_eq!(err, format!("error: cannot write `{}`: it is a folder\n", folder.display()));
    // A world that does not load leaves no frames folder behind.
    let broken = dir.join("broken.yaml");
    fs::write(&broken, "size: [10, 10]\nhieght: 3\n").expect("write");
    let frames = dir.join("frames");
    let result = simulate(&Args { frames: Some(frames.clone()), ..args(&broken, 5.0) }, Style::PLAIN);
    assert!(result.is_err());
    assert!(!frames.exists(), "no frames folder for a broken world");
}
