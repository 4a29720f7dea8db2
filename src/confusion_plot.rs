//! A confusion matrix as a plot: `arbor eval intention --plot FILE` (PNG or SVG).
//!
//! Rows are the true classes, columns the answers, numbered to keep the columns narrow; a
//! cell's shade is its share of the row (so the diagonal reads as recall) and it shows its
//! count. The last column is each class's recall, the last row its precision.

use plotters::coord::ranged1d::SegmentValue;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use skills::confusion::Confusion;

use crate::plot::{mix, text_style, text_width, Plot, INK, LABEL, MUTED, RULE, TITLE};

/// The shade of a whole row: the colour-blind-safe blue of the run pictures' people.
const FULL: RGBColor = RGBColor(0x00, 0x72, 0xB2);

/// Sizes, pixels.
const CELL: u32 = 64;
const MARGIN: u32 = 24;

/// The matrix of a confusion under a title.
pub struct ConfusionPlot<'a> {
    pub confusion: &'a Confusion,
    pub title: &'a str,
}

impl ConfusionPlot<'_> {
    fn classes(&self) -> usize {
        self.confusion.labels.len()
    }

    fn row_names(&self) -> Vec<String> {
        self.confusion.labels.iter().enumerate().map(|(i, label)| format!("{} {label}", i + 1)).collect()
    }

    /// Room for the row names, pixels: the longest name's width and a little.
    fn names_width(&self) -> u32 {
        let style = text_style(LABEL, INK);
        let names = self.row_names().into_iter().chain(["precision".to_owned()]);
        let widest = names.map(|name| text_width(&style, &name)).max().unwrap_or(0);
        u32::try_from(widest).unwrap_or(0) + 40
    }
}

/// White for none of the row, [`FULL`] for all of it.
fn shade(share: f64) -> RGBColor {
    mix(WHITE, FULL, share)
}

/// A rate with two decimals, or a dash when nothing was counted.
fn rate(value: Option<f64>) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{v:.2}"))
}

impl Plot for ConfusionPlot<'_> {
    fn size(&self) -> (u32, u32) {
        let side = CELL * (self.classes() as u32 + 1);
        (MARGIN + self.names_width() + side + MARGIN, MARGIN + 90 + side + 40 + MARGIN)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let n = self.classes();
        let names = self.row_names();
        // One segment per class and one for the rates: segments 0..=n across and down. Rows go
        // down from the top and the precision row is the last, so y counts from the bottom:
        // row r is segment n - r.
        let edge = |i: usize| if i > n { SegmentValue::Last } else { SegmentValue::Exact(i as i32) };
        let cell = |x: usize, y: usize| [(edge(x), edge(y)), (edge(x + 1), edge(y + 1))];
        let centre = |x: usize, y: usize| (SegmentValue::CenterOf(x as i32), SegmentValue::CenterOf(y as i32));
        let segment = |value: &SegmentValue<i32>| match value {
            SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => usize::try_from(*i).ok(),
            SegmentValue::Last => None,
        };
        let column_name = |x: &SegmentValue<i32>| match segment(x) {
            Some(i) if i < n => (i + 1).to_string(),
            Some(_) => "recall".to_owned(),
            None => String::new(),
        };
        let row_name = |y: &SegmentValue<i32>| match segment(y) {
            Some(0) => "precision".to_owned(),
            Some(i) => names.get(n.saturating_sub(i)).cloned().unwrap_or_default(),
            None => String::new(),
        };
        let last = n as i32;
        let mut chart = ChartBuilder::on(&root.margin(MARGIN, MARGIN, MARGIN, MARGIN))
            .caption(self.title, text_style(TITLE, INK))
            .set_label_area_size(LabelAreaPosition::Top, 50)
            .set_label_area_size(LabelAreaPosition::Left, self.names_width())
            .build_cartesian_2d((0..last).into_segmented(), (0..last).into_segmented())?;
        chart
            .configure_mesh()
            .disable_mesh()
            .axis_style(RULE)
            .x_labels(n + 1)
            .y_labels(n + 1)
            .x_label_formatter(&column_name)
            .y_label_formatter(&row_name)
            .label_style(text_style(LABEL, INK))
            .x_desc("answer")
            .y_desc("truth")
            .axis_desc_style(text_style(LABEL, MUTED))
            .draw()?;
        let centred = |s: f64, color| text_style(s, color).pos(Pos::new(HPos::Center, VPos::Center));
        let mut cells = Vec::new();
        let mut counts = Vec::new();
        for (row, row_counts) in self.confusion.counts.iter().enumerate() {
            let y = n - row;
            let seen: usize = row_counts.iter().sum();
            for (x, &count) in row_counts.iter().enumerate() {
                let share = if seen == 0 { 0.0 } else { count as f64 / seen as f64 };
                cells.push(Rectangle::new(cell(x, y), shade(share).filled()));
                cells.push(Rectangle::new(cell(x, y), RULE.stroke_width(1)));
                if count > 0 {
                    let ink = if share > 0.5 { WHITE } else { INK };
                    counts.push(Text::new(count.to_string(), centre(x, y), centred(LABEL, ink)));
                }
            }
            let (precision, recall) = self.confusion.precision_recall(row);
            counts.push(Text::new(rate(recall), centre(n, y), centred(LABEL, INK)));
            counts.push(Text::new(rate(precision), centre(row, 0), centred(LABEL, INK)));
        }
        chart.draw_series(cells)?;
        chart.draw_series(counts)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::{svg, tests::texts};

    #[test]
    fn every_count_name_and_rate_is_written_and_shades_follow_the_row_share() {
        let mut confusion = Confusion::new(vec!["left", "right"]);
        for _ in 0..3 {
            confusion.add(0, 0);
        }
        confusion.add(0, 1);
        confusion.add(1, 1);
        let svg = svg(&ConfusionPlot { confusion: &confusion, title: "two classes" }).expect("an svg");
        let texts = texts(&svg);
        for expected in [
            "two classes",
            "1 left",
            "2 right",
            "precision",
            "recall",
            "answer",
            "truth",
            "3",
            "1",
            "0.75",
            "1.00",
            "0.50",
        ] {
            assert!(texts.iter().any(|t| t == expected), "{expected} missing from {texts:?}");
        }
        // the four cells' shades: 3/4 and 1/4 of the first row, none and all of the second
        for share in [0.75, 0.25, 0.0, 1.0] {
            let RGBColor(r, g, b) = shade(share);
            assert!(svg.contains(&format!("#{r:02X}{g:02X}{b:02X}")), "no cell of share {share}");
        }
        assert_eq!(shade(0.0), WHITE);
        assert_eq!(shade(1.0), FULL);
    }
}
