//! The timeline of a reshaping run (`arbor eval reshape --timeline FILE`): what each
//! robot's `estimate_goal` read of the visitor's intention over time, the visitor's mood as
//! the world had it, and when each robot read it, drawn from the run's trace.

use plotters::coord::Shift;
use plotters::prelude::*;

use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::plot::{legend_row, text_style, Mark, Plot, INK, LABEL, LEGEND_HEIGHT, MUTED, RULE, TITLE};

/// The intentions' colours (Okabe–Ito), in [`INTENTIONS`]' order.
const INTENTIONS: [(&str, RGBColor); 4] = [
    ("coffee table", RGBColor(0xE6, 0x9F, 0x00)),
    ("bookshelf", RGBColor(0x56, 0xB4, 0xE9)),
    ("work table", RGBColor(0x00, 0x9E, 0x73)),
    ("discovering", RGBColor(0x99, 0x99, 0x99)),
];
const SUSPICIOUS: RGBColor = RGBColor(0xEC, 0xEF, 0xF1);
const CURIOUS: RGBColor = RGBColor(0xF0, 0xE4, 0x42);
const CONFIDENT: RGBColor = RGBColor(0x00, 0x9E, 0x73);
/// The moods' fills, for the band and its legend; a mood not named here is suspicious.
const MOOD_FILLS: [(&str, RGBColor); 3] = [("suspicious", SUSPICIOUS), ("curious", CURIOUS), ("confident", CONFIDENT)];
/// Heights, pixels: a robot's panel, the mood band's.
const PANEL: u32 = 200;
const MOODS: u32 = 170;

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

    /// The mood changes from the start: suspicious until the first.
    fn mood_spans(&self) -> Vec<(f64, f64, RGBColor)> {
        let mut changes = vec![(0.0, "suspicious")];
        changes.extend(self.moods.iter().map(|(t, mood)| (*t, mood.as_str())));
        let end = self.end.max(1.0);
        changes
            .iter()
            .enumerate()
            .map(|(i, (t, mood))| {
                let until = changes.get(i + 1).map_or(end, |(next, _)| *next);
                let fill = MOOD_FILLS.iter().find(|(name, _)| name == mood).map_or(SUSPICIOUS, |(_, fill)| *fill);
                (*t, until, fill)
            })
            .collect()
    }

    /// The plot of the timeline under `title`.
    pub fn plot<'a>(&'a self, title: &'a str) -> TimelinePlot<'a> {
        TimelinePlot { timeline: self, title }
    }
}

/// A panel per robot of its estimate over time, and the band of the visitor's mood.
pub struct TimelinePlot<'a> {
    timeline: &'a Timeline,
    title: &'a str,
}

impl Plot for TimelinePlot<'_> {
    fn size(&self) -> (u32, u32) {
        (1200, 60 + PANEL * self.timeline.estimates.len() as u32 + MOODS + LEGEND_HEIGHT)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let timeline = self.timeline;
        let end = timeline.end.max(1.0);
        let root = root.margin(8, 8, 16, 24).titled(self.title, text_style(TITLE, INK))?;
        let robots = timeline.estimates.len() as u32;
        let (panels, rest) = root.split_vertically(PANEL * robots);
        let (moods, legend) = rest.split_vertically(MOODS);
        let panels = if robots == 0 { Vec::new() } else { panels.split_evenly((robots as usize, 1)) };
        for ((robot, points), area) in timeline.estimates.iter().zip(&panels) {
            let mut chart = ChartBuilder::on(area)
                .margin_top(14)
                .margin_bottom(6)
                .x_label_area_size(0)
                .y_label_area_size(150)
                .build_cartesian_2d(0.0..end, 0.0..1.0)?;
            chart
                .configure_mesh()
                .light_line_style(WHITE)
                .bold_line_style(RULE.mix(0.5))
                .axis_style(MUTED)
                .y_labels(3)
                .label_style(text_style(LABEL, MUTED))
                .y_desc(format!("{robot}: estimate"))
                .axis_desc_style(text_style(LABEL, INK))
                .draw()?;
            for (k, (_, colour)) in INTENTIONS.iter().enumerate() {
                // a step line: each reading holds until the next
                let mut line: Vec<(f64, f64)> = Vec::with_capacity(points.len() * 2);
                for (t, p) in points {
                    if let Some(&(_, last)) = line.last() {
                        line.push((*t, last));
                    }
                    line.push((*t, p[k]));
                }
                chart.draw_series(LineSeries::new(line, colour.stroke_width(3)))?;
            }
            for (t, _, mood) in timeline.reads.iter().filter(|(_, who, _)| who == robot) {
                let colour = if mood == "confident" { CONFIDENT } else { MUTED };
                chart.draw_series(DashedLineSeries::new([(*t, 0.0), (*t, 1.0)], 6, 4, colour.stroke_width(2)))?;
                chart.draw_series([Text::new(format!("reads {mood}"), (*t, 0.97), text_style(LABEL, colour))])?;
            }
        }
        // the world's truth of the visitor's mood, its news under it, and the time axis
        let mut chart = ChartBuilder::on(&moods)
            .margin_top(12)
            .x_label_area_size(44)
            .y_label_area_size(150)
            .build_cartesian_2d(0.0..end, 0.0..1.0)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .axis_style(MUTED)
            .y_labels(0)
            .label_style(text_style(LABEL, MUTED))
            .x_label_formatter(&|t| format!("{t:.0} s"))
            .y_desc("mood (world)")
            .axis_desc_style(text_style(LABEL, INK))
            .draw()?;
        chart.draw_series(
            timeline
                .mood_spans()
                .into_iter()
                .map(|(from, until, fill)| Rectangle::new([(from, 0.75), (until, 1.0)], fill.filled())),
        )?;
        for (i, (t, news)) in timeline.news.iter().enumerate() {
            // alternate rows, so that news close in time stay apart
            let row = 0.55 - 0.25 * (i % 2) as f64;
            chart.draw_series([Circle::new((*t, 0.7), 4, INK.filled())])?;
            let anchored = text_style(LABEL, INK).pos(Pos::new(HPos::Center, VPos::Top));
            chart.draw_series([Text::new(news.clone(), (*t, row), anchored)])?;
        }
        // the legend along the bottom, clear of the data: the intentions' lines, the moods' boxes
        let intentions = INTENTIONS.iter().map(|&(name, colour)| (name, colour, Mark::Line));
        let moods = MOOD_FILLS.map(|(name, colour)| (name, colour, Mark::Box));
        let entries: Vec<_> = intentions.chain(moods).collect();
        legend_row(&legend, 150, &entries)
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
        let svg = crate::plot::svg(&timeline.plot("a run")).expect("an svg");
        let texts = crate::plot::tests::texts(&svg);
        for expected in
            ["a run", "reads confident", "ada now heads for work table", "coffee table", "curious", "stool: estimate"]
        {
            assert!(texts.iter().any(|t| t == expected), "{expected} missing from {texts:?}");
        }
        let spans: Vec<(f64, f64)> = timeline.mood_spans().iter().map(|(a, b, _)| (*a, *b)).collect();
        assert_eq!(spans, vec![(0.0, 10.96), (10.96, 49.36)]);
    }
}
