//! The timeline of a reshaping run (`arbor eval reshape --timeline FILE`): what each
//! robot's `estimate_goal` read of the visitor's intention over time, the visitor's mood as
//! the world had it, and when each robot read it, drawn from the run's trace.

use sim::render::{text_height, Anchor, Item, Pen, Picture, Rgba};

const INK: Rgba = Rgba::hex(0x263238);
const MUTED: Rgba = Rgba::hex(0x78909C);
const RULE: Rgba = Rgba::hex(0xCFD8DC);
const WHITE: Rgba = Rgba::hex(0xFFFFFF);
/// The intentions' colours (Okabe–Ito), in [`INTENTIONS`]' order.
const INTENTIONS: [(&str, Rgba); 4] = [
    ("coffee table", Rgba::hex(0xE69F00)),
    ("bookshelf", Rgba::hex(0x56B4E9)),
    ("work table", Rgba::hex(0x009E73)),
    ("discovering", Rgba::hex(0x999999)),
];
const SUSPICIOUS: Rgba = Rgba::hex(0xECEFF1);
const CURIOUS: Rgba = Rgba::hex(0xF0E442);
const CONFIDENT: Rgba = Rgba::hex(0x009E73);
const TEXT: u32 = 2;

/// One robot's readings: (time, probability per intention of [`INTENTIONS`]).
pub type Estimates = Vec<(f64, [f64; 4])>;

/// What the trace says, in time order.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Timeline {
    /// Each robot's name and readings.
    pub estimates: Vec<(String, Estimates)>,
    /// The world's mood changes: (time, mood).
    pub moods: Vec<(f64, String)>,
    /// The robots' own reads of a change: (time, robot, mood).
    pub reads: Vec<(f64, String, String)>,
    /// The world's other news of the visitor: (time, text), as `now heads for work table`.
    pub news: Vec<(f64, String)>,
    pub end: f64,
}

/// `t=12.30s …` → 12.3.
fn time_of(line: &str) -> Option<f64> {
    line.strip_prefix("t=")?.split_once("s ")?.0.parse().ok()
}

/// `… [stool] …` → `stool`.
fn robot_of(line: &str) -> Option<&str> {
    let start = line.find(" [")? + 2;
    let end = start + line[start..].find(']')?;
    Some(&line[start..end])
}

/// The probabilities of an `estimate_goal` record's line, in [`INTENTIONS`]' order.
fn probabilities(line: &str) -> Option<[f64; 4]> {
    let start = line.find("\"probabilities\": #{")? + "\"probabilities\": #{".len();
    let body = &line[start..start + line[start..].find('}')?];
    let mut out = [0.0; 4];
    for entry in body.split(", ") {
        let (name, value) = entry.split_once(": ")?;
        let index = INTENTIONS.iter().position(|(label, _)| format!("\"{label}\"") == name)?;
        out[index] = value.parse().ok()?;
    }
    Some(out)
}

impl Timeline {
    /// Reads a text trace of `arbor run`.
    pub fn read(trace: &str) -> Timeline {
        let mut timeline = Timeline::default();
        for line in trace.lines() {
            let Some(time) = time_of(line) else { continue };
            timeline.end = timeline.end.max(time);
            if line.contains("/estimate_goal goal = ") {
                if let (Some(robot), Some(p)) = (robot_of(line), probabilities(line)) {
                    match timeline.estimates.iter_mut().find(|(name, _)| name == robot) {
                        Some((_, points)) => points.push((time, p)),
                        None => timeline.estimates.push((robot.to_owned(), vec![(time, p)])),
                    }
                }
            } else if let Some((_, rest)) = line.split_once(" world ") {
                if let Some(mood) = rest.split(" becomes ").nth(1) {
                    timeline.moods.push((time, mood.to_owned()));
                } else if rest.contains(" now heads for ") || rest.contains(" arrives at ") {
                    timeline.news.push((time, rest.to_owned()));
                }
            } else if let Some(robot) = robot_of(line) {
                for mood in ["confident", "suspicious"] {
                    if line.contains(&format!(" is now {mood}: ")) {
                        timeline.reads.push((time, robot.to_owned(), mood.to_owned()));
                    }
                }
            }
        }
        timeline
    }

    /// The picture: a panel per robot of its estimate over time, and the mood band.
    pub fn picture(&self, title: &str) -> Picture {
        let (width, left, right) = (1200.0, 180.0, 24.0);
        let h = f64::from(text_height(TEXT));
        let panel = 150.0;
        let end = self.end.max(1.0);
        let x = |t: f64| left + (width - left - right) * t / end;
        let text = |x: f64, y: f64, s: &str, color: Rgba, anchor: Anchor| Item::Text {
            x,
            y,
            text: s.to_owned(),
            scale: TEXT,
            color,
            anchor,
        };
        let mut items = vec![text(24.0, 24.0 + h, title, INK, Anchor::Start)];
        let mut y0 = 24.0 + 3.0 * h;
        for (robot, points) in &self.estimates {
            let (top, bottom) = (y0, y0 + panel);
            let y = |p: f64| bottom - (bottom - top) * p;
            items.push(Item::Rect {
                x: left,
                y: top,
                w: width - left - right,
                h: panel,
                fill: None,
                pen: Some(Pen::new(RULE, 1.0)),
            });
            items.push(text(left - 12.0, (top + bottom) / 2.0, robot, INK, Anchor::End));
            items.push(text(left - 12.0, (top + bottom) / 2.0 + 1.6 * h, "estimate", MUTED, Anchor::End));
            for p in [0.0, 1.0] {
                items.push(text(left - 4.0, y(p) + h / 2.0, &format!("{p:.0}"), MUTED, Anchor::End));
            }
            for (k, (_, color)) in INTENTIONS.iter().enumerate() {
                // a step line: each reading holds until the next
                let mut line = Vec::with_capacity(points.len() * 2);
                for (i, (t, p)) in points.iter().enumerate() {
                    if i > 0 {
                        line.push((x(*t), line.last().map_or(y(p[k]), |last: &(f64, f64)| last.1)));
                    }
                    line.push((x(*t), y(p[k])));
                }
                items.push(Item::Path { points: line, closed: false, fill: None, pen: Some(Pen::new(*color, 2.5)) });
            }
            for (t, who, mood) in &self.reads {
                if who == robot {
                    let color = if mood == "confident" { CONFIDENT } else { MUTED };
                    items.push(Item::Path {
                        points: vec![(x(*t), top), (x(*t), bottom)],
                        closed: false,
                        fill: None,
                        pen: Some(Pen::new(color, 1.5).dashed(6.0, 4.0)),
                    });
                    items.push(text(x(*t) + 4.0, top + h + 4.0, &format!("reads {mood}"), color, Anchor::Start));
                }
            }
            y0 = bottom + 24.0;
        }
        // the world's truth of the visitor's mood
        let band = 28.0;
        items.push(text(left - 12.0, y0 + band / 2.0 + h / 2.0, "mood (world)", INK, Anchor::End));
        let mut changes = vec![(0.0, "suspicious".to_owned())];
        changes.extend(self.moods.iter().cloned());
        for (i, (t, mood)) in changes.iter().enumerate() {
            let until = changes.get(i + 1).map_or(end, |(next, _)| *next);
            let fill = match mood.as_str() {
                "curious" => CURIOUS,
                "confident" => CONFIDENT,
                _ => SUSPICIOUS,
            };
            items.push(Item::Rect {
                x: x(*t),
                y: y0,
                w: (x(until) - x(*t)).max(1.0),
                h: band,
                fill: Some(fill),
                pen: None,
            });
        }
        y0 += band + 12.0;
        for (i, (t, news)) in self.news.iter().enumerate() {
            items.push(Item::Circle { cx: x(*t), cy: y0 + 6.0, r: 4.0, fill: Some(INK), pen: None });
            let row = y0 + 20.0 + h + (i % 2) as f64 * (h + 8.0);
            items.push(text(x(*t), row, news, INK, Anchor::Middle));
        }
        y0 += 2.0 * (h + 8.0) + 28.0;
        // the time axis
        let step = if end > 60.0 { 10.0 } else { 5.0 };
        let mut t = 0.0;
        while t <= end + 1e-9 {
            items.push(text(x(t), y0, &format!("{t:.0} s"), MUTED, Anchor::Middle));
            t += step;
        }
        y0 += 2.0 * h;
        // the legend: the intentions, then the moods below
        for (row, entries) in
            [INTENTIONS.to_vec(), vec![("suspicious", SUSPICIOUS), ("curious", CURIOUS), ("confident", CONFIDENT)]]
                .iter()
                .enumerate()
        {
            let mut lx = left;
            let ly = y0 + row as f64 * (h + 12.0);
            for (label, color) in entries {
                items.push(Item::Rect {
                    x: lx,
                    y: ly - h,
                    w: 18.0,
                    h,
                    fill: Some(*color),
                    pen: Some(Pen::new(RULE, 1.0)),
                });
                items.push(text(lx + 24.0, ly, label, INK, Anchor::Start));
                lx += 24.0 + 12.0 * (label.len() as f64 + 3.0);
            }
        }
        y0 += h + 12.0;
        Picture { width: width as u32, height: (y0 + 24.0) as u32, background: WHITE, items }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRACE: &str = "t=1.00s world ada appears at (3.60, 5.30)\n\
        t=2.10s [stool] #6 main/reshape/retry/sequence/estimate_goal goal = #{\"label\": \"coffee table\", \"path\": [\"coffee table\"], \"points\": 5, \"probabilities\": #{\"bookshelf\": 0.25, \"coffee table\": 0.75, \"discovering\": 0.0, \"work table\": 0.0}, \"probability\": 0.75}\n\
        t=10.96s world ada becomes curious\n\
        t=27.70s [stool] #7 log \"\\\"track_2\\\" is now confident: 0.29 m from the robot, moved 0.62 m at 7° from it\"\n\
        t=49.36s world ada now heads for work table\n";

    #[test]
    fn a_trace_gives_each_robots_estimates_the_moods_and_the_news() {
        let timeline = Timeline::read(TRACE);
        assert_eq!(timeline.estimates, vec![("stool".to_owned(), vec![(2.1, [0.75, 0.25, 0.0, 0.0])])]);
        assert_eq!(timeline.moods, vec![(10.96, "curious".to_owned())]);
        assert_eq!(timeline.reads, vec![(27.7, "stool".to_owned(), "confident".to_owned())]);
        assert_eq!(timeline.news, vec![(49.36, "ada now heads for work table".to_owned())]);
        assert_eq!(timeline.end, 49.36);
        let picture = timeline.picture("a run");
        assert!(picture.items.iter().any(|i| matches!(i, Item::Text { text, .. } if text == "reads confident")));
    }
}
