//! The picture of a run, laid out once for both the SVG and the PNG writer.
//!
//! [`layout`] turns a scenario and a recording into a [`Picture`]: a list of plain drawing
//! items (rectangles, circles, polylines, text) in pixel coordinates, y pointing down. The
//! world's y axis points up, so [`Frame::px`] flips it. Labels go through a small greedy
//! placer that tries a few spots around each anchor and keeps the first that covers no
//! earlier label or body, so that a busy hall stays readable.

mod label;
mod legend;

use label::{Bounds, Label, Placer};
use legend::{legend, scale_bar};

use super::{font, RenderOptions};
use crate::geometry::{closest_on_segment, Point2, Pose, Vector2};
use crate::record::{Recording, Sample};
use crate::scenario::{Scenario, Shape};
use crate::state::{BodyPart, Event};
use stdx::suggest::plural;

/// A colour with alpha, 8 bits a channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rgba {
    pub r: u8,
    pub g: u8,
    pub b: u8,
    pub a: u8,
}

impl Rgba {
    /// An opaque colour from `0xRRGGBB`.
    pub const fn hex(rgb: u32) -> Rgba {
        Rgba { r: (rgb >> 16) as u8, g: (rgb >> 8) as u8, b: rgb as u8, a: 255 }
    }

    pub const fn alpha(self, a: u8) -> Rgba {
        Rgba { a, ..self }
    }
}

/// How a line ends; joins follow (round ends join round, the others mitre).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cap {
    Butt,
    Round,
    Square,
}

/// A stroke: colour, width in pixels, an optional dash (on, off) and the line ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pen {
    pub color: Rgba,
    pub width: f64,
    pub dash: Option<(f64, f64)>,
    pub cap: Cap,
}

impl Pen {
    pub fn new(color: Rgba, width: f64) -> Pen {
        Pen { color, width, dash: None, cap: Cap::Round }
    }

    /// The same pen drawing dashes `on` long with gaps `off` long.
    pub fn dashed(self, on: f64, off: f64) -> Pen {
        Pen { dash: Some((on, off)), ..self }
    }

    fn cap(self, cap: Cap) -> Pen {
        Pen { cap, ..self }
    }
}

/// Where a text's `x` lies along it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    Start,
    Middle,
    End,
}

/// One thing to draw, in pixels, y down.
#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    /// The start of a named layer (an SVG `<g class>`; the PNG writer ignores it).
    Group(&'static str),
    EndGroup,
    Rect {
        x: f64,
        y: f64,
        w: f64,
        h: f64,
        fill: Option<Rgba>,
        pen: Option<Pen>,
    },
    Circle {
        cx: f64,
        cy: f64,
        r: f64,
        fill: Option<Rgba>,
        pen: Option<Pen>,
    },
    /// A polyline, or a polygon when `closed`.
    Path {
        points: Vec<(f64, f64)>,
        closed: bool,
        fill: Option<Rgba>,
        pen: Option<Pen>,
    },
    /// One line of text; `y` is its baseline, `scale` its size (an em of ten pixels a unit).
    Text {
        x: f64,
        y: f64,
        text: String,
        scale: u32,
        color: Rgba,
        anchor: Anchor,
    },
}

/// A laid-out picture.
#[derive(Clone, Debug, PartialEq)]
pub struct Picture {
    pub width: u32,
    pub height: u32,
    pub background: Rgba,
    pub items: Vec<Item>,
}

const WHITE: Rgba = Rgba::hex(0xFFFFFF);
const FLOOR: Rgba = Rgba::hex(0xFAFAF6);
const INK: Rgba = Rgba::hex(0x263238);
const MUTED: Rgba = Rgba::hex(0x78909C);
const GRID_MINOR: Rgba = Rgba::hex(0xECEFF1);
const GRID_MAJOR: Rgba = Rgba::hex(0xCFD8DC);
const WALL: Rgba = Rgba::hex(0x37474F);
const OBSTACLE_FILL: Rgba = Rgba::hex(0xD7DCDF);
const OBSTACLE_EDGE: Rgba = Rgba::hex(0x78909C);
const PLACE: Rgba = Rgba::hex(0x2E7D32);
const ROBOT: Rgba = Rgba::hex(0x37474F);
const ROBOT_EDGE: Rgba = Rgba::hex(0x102027);
const ARM: Rgba = Rgba::hex(0x5D4037);
const TOUCH: Rgba = Rgba::hex(0xE41A1C);
const BUMP: Rgba = Rgba::hex(0x8B0000);

/// People's colours, by their index in the world file (then round again).
const PEOPLE: [Rgba; 10] = [
    Rgba::hex(0xE69F00),
    Rgba::hex(0x0072B2),
    Rgba::hex(0xCC79A7),
    Rgba::hex(0x56B4E9),
    Rgba::hex(0xD55E00),
    Rgba::hex(0x7F3C8D),
    Rgba::hex(0x6B8E23),
    Rgba::hex(0x8C564B),
    Rgba::hex(0x17BECF),
    Rgba::hex(0xB8860B),
];

fn person_color(i: usize) -> Rgba {
    PEOPLE[i % PEOPLE.len()]
}

/// Speech labels longer than this many characters are cut.
const MAX_LABEL_CHARS: usize = 36;

/// World to pixel: `k` pixels per metre, the map's top-left corner at `(x0, y0)`.
#[derive(Clone, Copy, Debug)]
struct Frame {
    x0: f64,
    y0: f64,
    k: f64,
    height_m: f64,
}

impl Frame {
    fn px(&self, p: Point2<f64>) -> (f64, f64) {
        (self.x0 + p.x * self.k, self.y0 + (self.height_m - p.y) * self.k)
    }

    /// A world direction as a pixel direction (y flipped).
    fn dir(v: Vector2<f64>) -> (f64, f64) {
        (v.x, -v.y)
    }
}

/// Sizes that scale with the picture's width.
#[derive(Clone, Copy, Debug)]
struct Sizes {
    /// Line widths, in pixels per unit.
    u: f64,
    /// Font pixel size of labels, of the title.
    text: u32,
    title: u32,
    margin: f64,
}

impl Sizes {
    /// How high capitals stand above the baseline.
    fn char_h(&self, scale: u32) -> f64 {
        f64::from(font::cap_height(scale))
    }

    /// How far descenders reach below it.
    fn char_depth(&self, scale: u32) -> f64 {
        f64::from(font::descent(scale))
    }

    fn text_w(&self, text: &str, scale: u32) -> f64 {
        f64::from(font::width(text, scale))
    }
}

/// Where things go: the sizes and the world-to-pixel frame, from the map and the width alone.
struct Measures {
    width: u32,
    w: f64,
    sizes: Sizes,
    size_x: f64,
    size_y: f64,
    title_base: f64,
    frame: Frame,
    map_top: f64,
    map_bottom: f64,
}

fn measure(scenario: &Scenario, options: &RenderOptions) -> Measures {
    let width = options.width_px.clamp(240, 8000);
    let w = f64::from(width);
    let text = ((w / 700.0).round() as u32).max(1);
    let sizes = Sizes { u: (w / 1400.0).max(0.4), text, title: text + 1, margin: f64::from(12 * text) };
    let size_x = positive(scenario.size.x);
    let size_y = positive(scenario.size.y);

    // The title above, the y-axis numbers to the left, the map as wide as fits.
    let title_base = sizes.margin + sizes.char_h(sizes.title);
    let map_top = title_base + f64::from(10 * text);
    let gutter = if options.show_grid {
        let digits = format_metres(size_y.max(size_x)).len().max(2);
        sizes.text_w(&"0".repeat(digits), text) + f64::from(5 * text)
    } else {
        0.0
    };
    let mut x0 = sizes.margin + gutter;
    let map_w = (w - x0 - sizes.margin).max(10.0);
    let mut k = map_w / size_x;
    if size_y * k > 1.6 * w {
        // A tall map would make a picture no screen shows whole: cap it and centre it.
        k = 1.6 * w / size_y;
        x0 += (map_w - size_x * k) / 2.0;
    }
    let frame = Frame { x0, y0: map_top, k, height_m: size_y };
    Measures { width, w, sizes, size_x, size_y, title_base, frame, map_top, map_bottom: map_top + size_y * k }
}

/// Where a world point lands in the picture, in pixels from the top-left corner.
pub fn pixel_of(scenario: &Scenario, options: &RenderOptions, point: Point2<f64>) -> (f64, f64) {
    measure(scenario, options).frame.px(point)
}

/// Lays out the picture of `recording` over `scenario`.
pub fn layout(scenario: &Scenario, recording: &Recording, options: &RenderOptions) -> Picture {
    let Measures { width, w, sizes, size_x, size_y, title_base, frame, map_top, map_bottom } =
        measure(scenario, options);
    let text = sizes.text;
    let k = frame.k;

    // Only what happened up to `until`; a frame of an animation is the same picture, cut.
    let until = options.until.unwrap_or(f64::INFINITY);
    let samples: Vec<&Sample> = recording.samples.iter().filter(|s| s.time <= until + 1e-9).collect();
    let events: Vec<_> = recording.events.iter().filter(|e| e.time <= until + 1e-9).collect();

    let mut out = Vec::new();
    // Labels stay over the map, give or take a little: not over the title, the axis
    // numbers or off the picture.
    let border = f64::from(4 * text);
    let placer_area = Bounds {
        x: (frame.x0 - border).max(0.0),
        y: map_top - border,
        w: (size_x * k + 2.0 * border).min(w),
        h: map_bottom - map_top + 2.0 * border,
    };
    let mut placer = Placer::new(placer_area);

    out.push(Item::Group("map"));
    out.push(Item::Rect {
        x: frame.x0,
        y: map_top,
        w: size_x * k,
        h: size_y * k,
        fill: Some(FLOOR),
        pen: Some(Pen::new(MUTED, sizes.u).cap(Cap::Square)),
    });
    out.push(Item::EndGroup);
    let mut below = map_bottom + f64::from(4 * text);
    if options.show_grid {
        grid(&mut out, &frame, &sizes, size_x, size_y);
        below += sizes.char_h(text) + f64::from(4 * text);
    }

    let mut labels = Vec::new();
    places(&mut out, &mut labels, scenario, &frame, &sizes);
    obstacles(&mut out, &mut labels, &mut placer, scenario, &frame, &sizes);
    walls(&mut out, scenario, &frame, &sizes);
    paths(&mut out, &mut labels, &mut placer, scenario, &samples, &frame, &sizes);
    let tally = markers(&mut out, &mut labels, &mut placer, scenario, &samples, &events, &frame, &sizes);

    out.push(Item::Group("labels"));
    for label in labels {
        placer.place(&mut out, label, &sizes);
    }
    out.push(Item::EndGroup);

    // The title, then under the map the scale bar and the counts, then the legend.
    let (t0, t1) = match (samples.first(), samples.last()) {
        (Some(first), Some(last)) => (first.time, last.time),
        (Some(_), None) | (None, Some(_)) | (None, None) => (0.0, 0.0),
    };
    let title = options.title.clone().unwrap_or_else(|| {
        format!("{} — {}–{} s, seed {}", scenario.name, format_seconds(t0), format_seconds(t1), scenario.seed)
    });
    out.push(Item::Group("title"));
    out.push(Item::Text {
        x: sizes.margin,
        y: title_base,
        text: title,
        scale: sizes.title,
        color: INK,
        anchor: Anchor::Start,
    });
    out.push(Item::EndGroup);

    let row_base = below + sizes.char_h(text);
    scale_bar(&mut out, &frame, &sizes, row_base);
    let people_shown = scenario.people.len();
    let mut counts = format!(
        "{} {}, {} said, {} {}, {} {}",
        people_shown,
        plural(people_shown, "person", "people"),
        tally.said,
        tally.touches,
        plural(tally.touches, "touch", "touches"),
        tally.bumps,
        plural(tally.bumps, "bump", "bumps"),
    );
    if placer.left_out > 0 {
        // said, so that nobody looks for a label that is not there; a wider picture has room
        counts.push_str(&format!(", {} {} left out", placer.left_out, plural(placer.left_out, "label", "labels")));
    }
    out.push(Item::Text {
        x: w - sizes.margin,
        y: row_base,
        text: counts,
        scale: text,
        color: MUTED,
        anchor: Anchor::End,
    });

    let legend_top = row_base + f64::from(8 * text);
    let bottom = legend(&mut out, scenario, &tally, &sizes, w, legend_top);
    let height = (bottom + sizes.margin).ceil().clamp(1.0, 100_000.0) as u32;
    Picture { width, height, background: WHITE, items: out }
}

/// A size that is safe to divide by.
fn positive(v: f64) -> f64 {
    if v.is_finite() && v > 1e-3 {
        v
    } else {
        1.0
    }
}

/// `30`, `12.5`: seconds as a person writes them.
fn format_seconds(t: f64) -> String {
    if (t - t.round()).abs() < 0.05 {
        format!("{}", t.round() as i64)
    } else {
        format!("{t:.1}")
    }
}

fn format_metres(m: f64) -> String {
    if (m - m.round()).abs() < 1e-6 {
        format!("{}", m.round() as i64)
    } else {
        format!("{m:.1}")
    }
}

/// The metre grid, heavier every five metres, and numbers along the bottom and left edges.
fn grid(out: &mut Vec<Item>, frame: &Frame, sizes: &Sizes, size_x: f64, size_y: f64) {
    let k = frame.k;
    let minor =
        [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0].into_iter().find(|s| s * k >= 8.0).unwrap_or(1000.0);
    let major = minor * 5.0;
    let numbered = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0]
        .into_iter()
        .find(|s| s * k >= f64::from(40 * sizes.text))
        .unwrap_or(1000.0);
    let (left, top) = frame.px(Point2::new(0.0, size_y));
    let (right, bottom) = frame.px(Point2::new(size_x, 0.0));
    out.push(Item::Group("grid"));
    for heavy in [false, true] {
        let (step, color) = if heavy { (major, GRID_MAJOR) } else { (minor, GRID_MINOR) };
        let pen = Pen::new(color, sizes.u).cap(Cap::Butt);
        for i in 1..=((size_x / step + 1e-9).floor() as i64) {
            let x = i as f64 * step;
            if x >= size_x - 1e-9 || (!heavy && is_multiple(x, major)) {
                continue;
            }
            let (px, _) = frame.px(Point2::new(x, 0.0));
            out.push(Item::Path { points: vec![(px, top), (px, bottom)], closed: false, fill: None, pen: Some(pen) });
        }
        for i in 1..=((size_y / step + 1e-9).floor() as i64) {
            let y = i as f64 * step;
            if y >= size_y - 1e-9 || (!heavy && is_multiple(y, major)) {
                continue;
            }
            let (_, py) = frame.px(Point2::new(0.0, y));
            out.push(Item::Path { points: vec![(left, py), (right, py)], closed: false, fill: None, pen: Some(pen) });
        }
    }
    let s = sizes.text;
    for i in 0..=((size_x / numbered + 1e-9).floor() as i64) {
        let x = i as f64 * numbered;
        let (px, _) = frame.px(Point2::new(x, 0.0));
        out.push(Item::Text {
            x: px,
            y: bottom + f64::from(4 * s) + sizes.char_h(s),
            text: format_metres(x),
            scale: s,
            color: MUTED,
            anchor: Anchor::Middle,
        });
    }
    for i in 0..=((size_y / numbered + 1e-9).floor() as i64) {
        let y = i as f64 * numbered;
        let (_, py) = frame.px(Point2::new(0.0, y));
        out.push(Item::Text {
            x: left - f64::from(4 * s),
            y: py + sizes.char_h(s) / 2.0,
            text: format_metres(y),
            scale: s,
            color: MUTED,
            anchor: Anchor::End,
        });
    }
    out.push(Item::EndGroup);
}

fn is_multiple(x: f64, step: f64) -> bool {
    let r = (x / step).round();
    (x - r * step).abs() < 1e-6
}

/// Places: a dashed circle of their radius, a dot, the heading as an arrow; labels later.
fn places(out: &mut Vec<Item>, labels: &mut Vec<Label>, scenario: &Scenario, frame: &Frame, sizes: &Sizes) {
    out.push(Item::Group("places"));
    for place in &scenario.places {
        let (cx, cy) = frame.px(place.at);
        let r = (place.radius * frame.k).max(3.0 * sizes.u);
        out.push(Item::Circle {
            cx,
            cy,
            r,
            fill: Some(PLACE.alpha(22)),
            pen: Some(Pen::new(PLACE, 1.5 * sizes.u).dashed(5.0 * sizes.u, 4.0 * sizes.u)),
        });
        out.push(Item::Circle { cx, cy, r: 2.5 * sizes.u, fill: Some(PLACE), pen: None });
        if let Some(heading) = place.heading {
            let len = (0.8 * frame.k).max(r + 6.0 * sizes.u);
            let (dx, dy) = Frame::dir(Vector2::new(heading.cos(), heading.sin()));
            arrow(out, (cx, cy), (cx + dx * len, cy + dy * len), PLACE, 1.5 * sizes.u, 5.0 * sizes.u);
        }
        labels.push(Label { text: place.name.clone(), color: PLACE, border: None, anchor: (cx, cy), gap: r * 0.7 });
    }
    out.push(Item::EndGroup);
}

/// Obstacles as filled shapes. A named one carries its name in the middle when the name
/// fits across it; a name wider than its obstacle (a tall shelf) is placed beside it.
fn obstacles(
    out: &mut Vec<Item>,
    labels: &mut Vec<Label>,
    placer: &mut Placer,
    scenario: &Scenario,
    frame: &Frame,
    sizes: &Sizes,
) {
    out.push(Item::Group("obstacles"));
    let pen = Pen::new(OBSTACLE_EDGE, sizes.u).cap(Cap::Square);
    let mut names = Vec::new();
    for obstacle in &scenario.obstacles {
        let (center, across) = match obstacle.shape {
            Shape::Box { center, half_extents, angle } => {
                let pose = Pose { position: center, heading: angle };
                let corners = [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
                    .map(|(sx, sy)| frame.px(pose.to_world(Vector2::new(sx * half_extents.x, sy * half_extents.y))));
                out.push(Item::Path {
                    points: corners.to_vec(),
                    closed: true,
                    fill: Some(OBSTACLE_FILL),
                    pen: Some(pen),
                });
                // The narrower of the box's horizontal extent on screen and its own width.
                let xs = corners.map(|c| c.0);
                let wide = xs.iter().copied().fold(f64::MIN, f64::max) - xs.iter().copied().fold(f64::MAX, f64::min);
                (center, wide)
            }
            Shape::Circle { center, radius } => {
                let (cx, cy) = frame.px(center);
                out.push(Item::Circle { cx, cy, r: radius * frame.k, fill: Some(OBSTACLE_FILL), pen: Some(pen) });
                (center, 2.0 * radius * frame.k)
            }
        };
        if let Some(name) = &obstacle.name {
            names.push((name.clone(), frame.px(center), across));
        }
    }
    out.push(Item::EndGroup);
    out.push(Item::Group("obstacle-names"));
    let s = sizes.text;
    for (name, (cx, cy), across) in names {
        let tw = sizes.text_w(&name, s);
        let th = sizes.char_h(s);
        if tw + f64::from(2 * s) > across {
            labels.push(Label { text: name, color: INK.alpha(190), border: None, anchor: (cx, cy), gap: across / 2.0 });
            continue;
        }
        out.push(Item::Text {
            x: cx,
            y: cy + th / 2.0,
            text: name,
            scale: s,
            color: INK.alpha(190),
            anchor: Anchor::Middle,
        });
        placer.taken.push(Bounds { x: cx - tw / 2.0, y: cy - th / 2.0, w: tw, h: th });
    }
    out.push(Item::EndGroup);
}

/// Walls as strokes of their thickness (never thinner than a pixel and a half).
fn walls(out: &mut Vec<Item>, scenario: &Scenario, frame: &Frame, sizes: &Sizes) {
    out.push(Item::Group("walls"));
    for wall in &scenario.walls {
        let points: Vec<_> = wall.points.iter().map(|p| frame.px(*p)).collect();
        let width = (wall.thickness * frame.k).max(1.5 * sizes.u);
        out.push(Item::Path {
            points,
            closed: wall.closed && wall.points.len() > 2,
            fill: None,
            pen: Some(Pen::new(WALL, width).cap(Cap::Square)),
        });
    }
    out.push(Item::EndGroup);
}

/// The robot's path with its start and end pose; each person's path in their colour, arrows
/// along it, their name where they appear and a body where they are at the end.
fn paths(
    out: &mut Vec<Item>,
    labels: &mut Vec<Label>,
    placer: &mut Placer,
    scenario: &Scenario,
    samples: &[&Sample],
    frame: &Frame,
    sizes: &Sizes,
) {
    let u = sizes.u;
    let arrow_every = (4.0 * frame.k).max(90.0 * u);
    let arrow_size = 9.0 * u.max(0.6);

    out.push(Item::Group("people"));
    for (i, person) in scenario.people.iter().enumerate() {
        let color = person_color(i);
        let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut open = false;
        for sample in samples {
            match sample.people.get(i).copied().flatten() {
                Some(pose) => {
                    let p = frame.px(pose.position);
                    match (open, runs.last_mut()) {
                        (true, Some(run)) => push_thinned(run, p),
                        (true, None) | (false, Some(_)) | (false, None) => runs.push(vec![p]),
                    }
                    open = true;
                }
                None => open = false,
            }
        }
        let radius = (person.radius * frame.k).max(3.0 * u);
        for run in &runs {
            if run.len() > 1 {
                out.push(Item::Path {
                    points: run.clone(),
                    closed: false,
                    fill: None,
                    pen: Some(Pen::new(color.alpha(220), 2.0 * u)),
                });
                arrows_along(out, run, arrow_every, arrow_size, color);
            }
        }
        let Some(first) = runs.first().and_then(|run| run.first()).copied() else { continue };
        out.push(Item::Circle {
            cx: first.0,
            cy: first.1,
            r: 3.0 * u,
            fill: Some(WHITE),
            pen: Some(Pen::new(color, 1.5 * u)),
        });
        labels.push(Label { text: person.name.clone(), color, border: Some(color), anchor: first, gap: 4.0 * u });

        let last_pose = samples.last().and_then(|s| s.people.get(i).copied().flatten());
        match last_pose {
            Some(pose) => {
                let (cx, cy) = frame.px(pose.position);
                body(out, (cx, cy), radius, pose.heading, color, u);
                placer.taken.push(Bounds::around(cx, cy, radius * 1.6));
            }
            None => {
                // They left: a hollow circle with a cross where they were last seen.
                if let Some(&(lx, ly)) = runs.last().and_then(|run| run.last()) {
                    let pen = Pen::new(color, 1.5 * u);
                    out.push(Item::Circle { cx: lx, cy: ly, r: radius * 0.7, fill: Some(WHITE), pen: Some(pen) });
                    let d = radius * 0.45;
                    out.push(Item::Path {
                        points: vec![(lx - d, ly - d), (lx + d, ly + d)],
                        closed: false,
                        fill: None,
                        pen: Some(pen),
                    });
                    out.push(Item::Path {
                        points: vec![(lx - d, ly + d), (lx + d, ly - d)],
                        closed: false,
                        fill: None,
                        pen: Some(pen),
                    });
                }
            }
        }
    }
    out.push(Item::EndGroup);

    // every robot alike, each its own group; named when there are several
    let several = scenario.robot_count() > 1;
    for (index, spec) in scenario.robots().enumerate() {
        out.push(Item::Group("robot"));
        let radius = (spec.radius * frame.k).max(4.0 * u);
        let track: Vec<(Pose, &[Point2<f64>])> = samples.iter().filter_map(|s| robot_in(s, index)).collect();
        let (start, end) = match (track.first(), track.last()) {
            (Some(first), Some(last)) => ((first.0, first.1.to_vec()), (last.0, last.1.to_vec())),
            (Some(_), None) | (None, Some(_)) | (None, None) => {
                let pose = spec.start;
                let arm = &spec.arm;
                let points = arm.points(&pose, &arm.start_angles());
                ((pose, points.clone()), (pose, points))
            }
        };
        let mut path: Vec<(f64, f64)> = Vec::new();
        for (pose, _) in &track {
            push_thinned(&mut path, frame.px(pose.position));
        }
        // Where the arm's tip went: a faint trail, an arc for a sweeping arm.
        let mut trail: Vec<(f64, f64)> = Vec::new();
        for (_, arm) in &track {
            if let Some(tip) = arm.last() {
                push_thinned(&mut trail, frame.px(*tip));
            }
        }
        if trail.len() > 2 {
            out.push(Item::Path {
                points: trail,
                closed: false,
                fill: None,
                pen: Some(Pen::new(ARM.alpha(120), 2.0 * u).dashed(3.0 * u, 3.0 * u)),
            });
        }
        let moved = (end.0.position - start.0.position).norm() > 0.05 || path.len() > 2;
        if path.len() > 1 && moved {
            out.push(Item::Path {
                points: path.clone(),
                closed: false,
                fill: None,
                pen: Some(Pen::new(ROBOT.alpha(200), 2.5 * u).dashed(7.0 * u, 4.0 * u)),
            });
            arrows_along(out, &path, arrow_every, arrow_size, ROBOT);
            robot_body(out, frame, start.0, &start.1, radius, 90, u);
        }
        robot_body(out, frame, end.0, &end.1, radius, 255, u);
        let (sx, sy) = frame.px(start.0.position);
        let (ex, ey) = frame.px(end.0.position);
        placer.taken.push(Bounds::around(ex, ey, radius * 1.2));
        placer.taken.push(Bounds::around(sx, sy, radius * 1.2));
        let text = if several { spec.name.clone() } else { "robot".to_owned() };
        labels.push(Label { text, color: ROBOT, border: Some(ROBOT), anchor: (sx, sy), gap: radius });
        out.push(Item::EndGroup);
    }
}

/// Adds `p` unless it is within half a pixel of the last point: long runs sampled at 10 Hz
/// standing still would otherwise fill the SVG with repeats.
fn push_thinned(run: &mut Vec<(f64, f64)>, p: (f64, f64)) {
    match run.last() {
        Some(&(x, y)) if (x - p.0).hypot(y - p.1) < 0.5 => {}
        Some(_) | None => run.push(p),
    }
}

/// Arrowheads along a polyline every `every` pixels of its length, pointing the way it goes.
fn arrows_along(out: &mut Vec<Item>, run: &[(f64, f64)], every: f64, size: f64, color: Rgba) {
    let mut next = every * 0.5;
    let mut walked = 0.0;
    for pair in run.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        if len <= 1e-9 {
            continue;
        }
        while walked + len >= next {
            let t = (next - walked) / len;
            let at = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            arrowhead(out, at, ((b.0 - a.0) / len, (b.1 - a.1) / len), size, color);
            next += every;
        }
        walked += len;
    }
}

/// A filled triangle with its tip at `tip`, pointing along the unit `dir`.
fn arrowhead(out: &mut Vec<Item>, tip: (f64, f64), dir: (f64, f64), size: f64, color: Rgba) {
    let (dx, dy) = dir;
    let back = (tip.0 - dx * size, tip.1 - dy * size);
    let half = size * 0.5;
    out.push(Item::Path {
        points: vec![tip, (back.0 - dy * half, back.1 + dx * half), (back.0 + dy * half, back.1 - dx * half)],
        closed: true,
        fill: Some(color),
        pen: None,
    });
}

/// A line from `from` to `to` with an arrowhead at `to`.
fn arrow(out: &mut Vec<Item>, from: (f64, f64), to: (f64, f64), color: Rgba, width: f64, head: f64) {
    let len = (to.0 - from.0).hypot(to.1 - from.1);
    if len <= 1e-9 {
        return;
    }
    let dir = ((to.0 - from.0) / len, (to.1 - from.1) / len);
    let shaft_end = (to.0 - dir.0 * head * 0.8, to.1 - dir.1 * head * 0.8);
    out.push(Item::Path {
        points: vec![from, shaft_end],
        closed: false,
        fill: None,
        pen: Some(Pen::new(color, width)),
    });
    arrowhead(out, to, dir, head, color);
}

/// A person's body: a disc in their colour with a nose showing where they face.
fn body(out: &mut Vec<Item>, (cx, cy): (f64, f64), r: f64, heading: f64, color: Rgba, u: f64) {
    let (dx, dy) = Frame::dir(Vector2::new(heading.cos(), heading.sin()));
    arrowhead(out, (cx + dx * r * 1.6, cy + dy * r * 1.6), (dx, dy), r * 0.9, color);
    out.push(Item::Circle { cx, cy, r, fill: Some(color), pen: Some(Pen::new(WHITE, 1.5 * u)) });
}

/// The robot: its round body with a white wedge along its heading, and the arm's links
/// from the shoulder (`arm`: the shoulder, each joint, the tip) on top. `alpha` fades the
/// start pose.
fn robot_body(out: &mut Vec<Item>, frame: &Frame, pose: Pose, arm: &[Point2<f64>], r: f64, alpha: u8, u: f64) {
    let (cx, cy) = frame.px(pose.position);
    out.push(Item::Circle {
        cx,
        cy,
        r,
        fill: Some(ROBOT.alpha(alpha)),
        pen: Some(Pen::new(ROBOT_EDGE.alpha(alpha), 1.5 * u)),
    });
    let (dx, dy) = Frame::dir(pose.forward());
    let (nx, ny) = (-dy, dx);
    out.push(Item::Path {
        points: vec![
            (cx + dx * r * 0.85, cy + dy * r * 0.85),
            (cx - dx * r * 0.35 + nx * r * 0.5, cy - dy * r * 0.35 + ny * r * 0.5),
            (cx - dx * r * 0.35 - nx * r * 0.5, cy - dy * r * 0.35 - ny * r * 0.5),
        ],
        closed: true,
        fill: Some(WHITE.alpha(alpha)),
        pen: None,
    });
    let points: Vec<(f64, f64)> = arm.iter().map(|p| frame.px(*p)).collect();
    let (Some(&b), Some(&t)) = (points.first(), points.last()) else { return };
    let arm_w = (0.07 * frame.k).max(2.5 * u);
    out.push(Item::Path {
        points: points.clone(),
        closed: false,
        fill: None,
        pen: Some(Pen::new(ARM.alpha(alpha), arm_w)),
    });
    out.push(Item::Circle {
        cx: b.0,
        cy: b.1,
        r: arm_w * 0.8,
        fill: Some(ARM.alpha(alpha)),
        pen: Some(Pen::new(WHITE.alpha(alpha), u)),
    });
    // the elbows, smaller than the shoulder
    for &(x, y) in &points[1..points.len() - 1] {
        out.push(Item::Circle {
            cx: x,
            cy: y,
            r: arm_w * 0.6,
            fill: Some(ARM.alpha(alpha)),
            pen: Some(Pen::new(WHITE.alpha(alpha), u)),
        });
    }
    out.push(Item::Circle { cx: t.0, cy: t.1, r: arm_w * 0.7, fill: Some(ARM.alpha(alpha)), pen: None });
}

/// What the markers counted, for the legend and the summary under the map.
#[derive(Clone, Copy, Debug, Default)]
struct Tally {
    said: usize,
    robot_said: usize,
    touches: usize,
    bumps: usize,
}

/// One marker with its label: consecutive repeats near one spot are folded into one.
struct Mark {
    /// Who (a person, or `None` for a robot), what, its text, and which robot.
    key: (Option<usize>, MarkKind, String, usize),
    at: Point2<f64>,
    count: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum MarkKind {
    Speech,
    Touch,
    Feint,
    Bump,
}

/// Speech, touch and bump markers where they happened, with their labels queued.
#[allow(clippy::too_many_arguments, reason = "the layout's state, passed down rather than bundled for one call")]
fn markers(
    out: &mut Vec<Item>,
    labels: &mut Vec<Label>,
    placer: &mut Placer,
    scenario: &Scenario,
    samples: &[&Sample],
    events: &[&crate::state::TimedEvent],
    frame: &Frame,
    sizes: &Sizes,
) -> Tally {
    let mut tally = Tally::default();
    let several = scenario.robot_count() > 1;
    let mut marks: Vec<Mark> = Vec::new();
    let mut add = |key: (Option<usize>, MarkKind, String, usize), at: Point2<f64>, fold: f64| {
        if let Some(mark) = marks.iter_mut().rev().find(|m| m.key == key && (m.at - at).norm() < fold) {
            mark.count += 1;
        } else {
            marks.push(Mark { key, at, count: 1 });
        }
    };
    for event in events {
        match &event.event {
            Event::Said { person, text } => {
                tally.said += 1;
                if let Some(pose) = person_at(samples, event.time, *person) {
                    add((Some(*person), MarkKind::Speech, text.clone(), 0), pose.position, 1.5);
                }
            }
            Event::RobotSaid { text } => {
                tally.robot_said += 1;
                if let Some((pose, _)) = robot_at(samples, event.time, event.robot) {
                    add((None, MarkKind::Speech, text.clone(), event.robot), pose.position, 1.5);
                }
            }
            Event::Touched { person, part } => {
                tally.touches += 1;
                let (Some(who), Some((robot, tip))) =
                    (person_at(samples, event.time, *person), robot_at(samples, event.time, event.robot))
                else {
                    continue;
                };
                let at = match part {
                    BodyPart::Arm => tip
                        .windows(2)
                        .map(|ends| closest_on_segment(who.position, ends[0], ends[1]))
                        .min_by(|a, b| (a - who.position).norm().total_cmp(&(b - who.position).norm()))
                        .unwrap_or(robot.position),
                    BodyPart::Body => {
                        let d = who.position - robot.position;
                        let n = d.norm();
                        if n > 1e-9 {
                            let radius = scenario.robot_at(event.robot).map_or(0.0, |r| r.radius);
                            robot.position + d * (radius / n)
                        } else {
                            robot.position
                        }
                    }
                };
                let part = match part {
                    BodyPart::Arm => "arm",
                    BodyPart::Body => "body",
                };
                let part = match scenario.robot_at(event.robot) {
                    Some(robot) if several => format!("{}'s {part}", robot.name),
                    Some(_) | None => part.to_owned(),
                };
                add((Some(*person), MarkKind::Touch, part, event.robot), at, 1.0);
            }
            Event::Feinted { person } => {
                if let Some(who) = person_at(samples, event.time, *person) {
                    add((Some(*person), MarkKind::Feint, String::new(), 0), who.position, 1.0);
                }
            }
            Event::Bumped => {
                tally.bumps += 1;
                if let Some((pose, _)) = robot_at(samples, event.time, event.robot) {
                    add((None, MarkKind::Bump, String::new(), event.robot), pose.position, 0.5);
                }
            }
            Event::Appeared { .. } | Event::Left { .. } | Event::Released { .. } | Event::Reshaped { .. } => {}
        }
    }

    out.push(Item::Group("events"));
    let m = 3.5 * f64::from(sizes.text);
    let u = sizes.u;
    for mark in &marks {
        let (x, y) = frame.px(mark.at);
        let (who, kind, what, robot) = &mark.key;
        let name = match who {
            Some(i) => scenario.people.get(*i).map_or("someone", |p| p.name.as_str()),
            None if several => scenario.robot_at(*robot).map_or("robot", |r| r.name.as_str()),
            None => "robot",
        };
        let color = who.map_or(ROBOT, person_color);
        let times = if mark.count > 1 { format!(" (×{})", mark.count) } else { String::new() };
        let text = match kind {
            MarkKind::Speech => {
                // A diamond: the speaker's colour, outlined white so it shows on their path.
                out.push(Item::Path {
                    points: vec![(x, y - m), (x + m, y), (x, y + m), (x - m, y)],
                    closed: true,
                    fill: Some(color),
                    pen: Some(Pen::new(WHITE, 1.2 * u)),
                });
                format!("{name}: {}{times}", shorten(what))
            }
            MarkKind::Touch => {
                touch_marker(out, (x, y), m, u);
                format!("{name} touches {what}{times}")
            }
            MarkKind::Feint => {
                out.push(Item::Circle {
                    cx: x,
                    cy: y,
                    r: m,
                    fill: Some(WHITE.alpha(200)),
                    pen: Some(Pen::new(TOUCH, u)),
                });
                format!("{name} feints{times}")
            }
            MarkKind::Bump => {
                bump_marker(out, (x, y), m);
                if several {
                    format!("{name} bumps{times}")
                } else {
                    format!("bump{times}")
                }
            }
        };
        let (text_color, border) = match kind {
            MarkKind::Speech => (INK, color),
            MarkKind::Touch | MarkKind::Feint => (TOUCH, TOUCH),
            MarkKind::Bump => (BUMP, BUMP),
        };
        labels.push(Label { text, color: text_color, border: Some(border), anchor: (x, y), gap: m * 1.2 });
        placer.taken.push(Bounds::around(x, y, m * 1.3));
    }
    out.push(Item::EndGroup);
    tally
}

/// A red ring with a cross inside: where a hand met the robot.
fn touch_marker(out: &mut Vec<Item>, (x, y): (f64, f64), m: f64, u: f64) {
    let pen = Pen::new(TOUCH, 2.0 * u);
    out.push(Item::Circle { cx: x, cy: y, r: m * 1.3, fill: Some(WHITE.alpha(200)), pen: Some(pen) });
    let d = m * 0.75;
    out.push(Item::Path { points: vec![(x - d, y - d), (x + d, y + d)], closed: false, fill: None, pen: Some(pen) });
    out.push(Item::Path { points: vec![(x - d, y + d), (x + d, y - d)], closed: false, fill: None, pen: Some(pen) });
}

/// An eight-pointed burst: where the robot ran into something.
fn bump_marker(out: &mut Vec<Item>, (x, y): (f64, f64), m: f64) {
    let points = (0..16)
        .map(|i| {
            let a = f64::from(i) * std::f64::consts::PI / 8.0;
            let r = if i % 2 == 0 { m * 1.5 } else { m * 0.6 };
            (x + r * a.cos(), y + r * a.sin())
        })
        .collect();
    out.push(Item::Path { points, closed: true, fill: Some(BUMP), pen: None });
}

/// A label's text cut to [`MAX_LABEL_CHARS`], on a character boundary.
fn shorten(text: &str) -> String {
    if text.chars().count() <= MAX_LABEL_CHARS {
        text.to_owned()
    } else {
        let cut: String = text.chars().take(MAX_LABEL_CHARS - 3).collect();
        format!("{}...", cut.trim_end())
    }
}

/// The sample pair around `t`: the last at or before it, and the one after.
fn around(samples: &[&Sample], t: f64) -> Option<(usize, Option<usize>)> {
    if samples.is_empty() {
        return None;
    }
    let after = samples.partition_point(|s| s.time <= t + 1e-9);
    if after == 0 {
        return Some((0, None));
    }
    Some((after - 1, (after < samples.len()).then_some(after)))
}

fn lerp_pose(a: Pose, b: Pose, f: f64) -> Pose {
    Pose { position: a.position + (b.position - a.position) * f, heading: a.heading }
}

fn fraction(a: &Sample, b: &Sample, t: f64) -> f64 {
    if b.time > a.time {
        ((t - a.time) / (b.time - a.time)).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// Where person `i` stood at time `t`, between samples.
fn person_at(samples: &[&Sample], t: f64, i: usize) -> Option<Pose> {
    let (a, b) = around(samples, t)?;
    let pa = samples[a].people.get(i).copied().flatten();
    let pb = b.and_then(|b| samples[b].people.get(i).copied().flatten());
    match (pa, pb, b) {
        (Some(pa), Some(pb), Some(b)) => Some(lerp_pose(pa, pb, fraction(samples[a], samples[b], t))),
        (Some(pa), _, _) => Some(pa),
        (None, pb, _) => pb,
    }
}

/// Robot `index`'s pose and arm in one sample (0 the first robot).
fn robot_in(sample: &Sample, index: usize) -> Option<(Pose, &[Point2<f64>])> {
    match index {
        0 => Some((sample.robot, sample.arm.as_slice())),
        _ => sample.other_robots.get(index - 1).map(|r| (r.pose, r.arm.as_slice())),
    }
}

/// Where robot `index` and its arm (shoulder, joints, tip) were at time `t`, between
/// samples.
fn robot_at(samples: &[&Sample], t: f64, index: usize) -> Option<(Pose, Vec<Point2<f64>>)> {
    let (a, b) = around(samples, t)?;
    let (pa, arm_a) = robot_in(samples[a], index)?;
    match b.and_then(|b| Some((b, robot_in(samples[b], index)?))) {
        Some((b, (pb, arm_b))) => {
            let f = fraction(samples[a], samples[b], t);
            let arm = arm_a.iter().zip(arm_b).map(|(pa, pb)| pa + (pb - pa) * f).collect();
            Some((lerp_pose(pa, pb, f), arm))
        }
        None => Some((pa, arm_a.to_vec())),
    }
}
