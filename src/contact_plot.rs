//! The ten predictors over time around a contact, as the original's Fig. 4:
//! `arbor eval contact --plot FILE` (PNG or SVG).
//!
//! One line per horizon, from t+1 (dark) to t+10 (light), the probability each gave at
//! every frame; the true contact shaded behind them, the self-supervised labels as ticks
//! along the bottom, and the 0.5 line where a prediction counts.

use plotters::coord::Shift;
use plotters::prelude::*;
use skills::contact::anticipation::HORIZON;

use crate::contact_data::FRAME_HZ;
use crate::contact_eval::{Trace, POSITIVE};
use crate::plot::{mix, series_legend, text_style, Plot, INK, LABEL, MUTED, RULE, TITLE};

const CONTACT: RGBColor = RGBColor(0xFF, 0xE0, 0xB2);
const LABELLED: RGBColor = RGBColor(0xD5, 0x5E, 0x00);
/// t+1's colour, and t+10's: the run pictures' blue, fading.
const NEAR: RGBColor = RGBColor(0x08, 0x30, 0x6B);
const FAR: RGBColor = RGBColor(0x9E, 0xCA, 0xE1);

/// Horizon `k`'s colour (0 = t+1).
fn colour(k: usize) -> RGBColor {
    mix(NEAR, FAR, k as f64 / (HORIZON - 1) as f64)
}

/// The predictors of one approach under a title.
pub struct PredictorsPlot<'a> {
    pub trace: &'a Trace,
    pub title: &'a str,
}

/// The runs of `true` in `flags`, as (first, last) indices.
fn runs(flags: &[bool]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, &flag) in flags.iter().chain([&false]).enumerate() {
        match (flag, start) {
            (true, None) => start = Some(i),
            (false, Some(first)) => {
                out.push((first, i - 1));
                start = None;
            }
            _ => {}
        }
    }
    out
}

impl Plot for PredictorsPlot<'_> {
    fn size(&self) -> (u32, u32) {
        (960, 460)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let trace = self.trace;
        let seconds_of = |frame: usize| frame as f64 / FRAME_HZ;
        let end = seconds_of(trace.probabilities.len().max(2) - 1);
        let mut chart = ChartBuilder::on(&root.margin(16, 16, 16, 24))
            .caption(self.title, text_style(TITLE, INK))
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..end, 0.0..1.0)?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .bold_line_style(RULE.mix(0.6))
            .axis_style(MUTED)
            .label_style(text_style(LABEL, MUTED))
            .x_desc("seconds")
            .y_desc("probability of contact")
            .axis_desc_style(text_style(LABEL, MUTED))
            .draw()?;
        // the contact behind everything
        chart.draw_series(runs(&trace.truth).into_iter().map(|(a, b)| {
            Rectangle::new([(seconds_of(a), 0.0), (seconds_of(b).max(seconds_of(a) + 0.02), 1.0)], CONTACT.filled())
        }))?;
        let half = f64::from(POSITIVE);
        chart.draw_series(DashedLineSeries::new([(0.0, half), (end, half)], 6, 4, MUTED.stroke_width(1)))?;
        // the labels: ticks along the bottom
        chart.draw_series(trace.labels.iter().enumerate().filter(|(_, labelled)| **labelled).map(|(t, _)| {
            PathElement::new(vec![(seconds_of(t), 0.0), (seconds_of(t), 0.04)], LABELLED.stroke_width(2))
        }))?;
        // the predictors, far first so the near ones lie on top
        for k in (0..HORIZON).rev() {
            let points = trace.probabilities.iter().enumerate().map(|(t, p)| (seconds_of(t), f64::from(p[k])));
            chart
                .draw_series(LineSeries::new(points, colour(k).stroke_width(2)))?
                .label(format!("t+{}", k + 1))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], colour(k).stroke_width(3)));
        }
        chart
            .draw_series(std::iter::once(Rectangle::new([(0.0, 0.0), (0.0, 0.0)], CONTACT.filled())))?
            .label("contact")
            .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 24, y + 6)], CONTACT.filled()));
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
            .label("label")
            .legend(|(x, y)| PathElement::new(vec![(x + 12, y - 7), (x + 12, y + 7)], LABELLED.stroke_width(2)));
        series_legend(&mut chart, SeriesLabelPosition::UpperLeft)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::{svg, tests::texts};

    #[test]
    fn each_predictor_is_a_line_with_its_label_and_the_contact_is_shaded() {
        let probabilities: Vec<[f32; HORIZON]> = (0..30).map(|t| [t as f32 / 30.0; HORIZON]).collect();
        let truth: Vec<bool> = (0..30).map(|t| (20..25).contains(&t)).collect();
        let trace = Trace { participant: 10, probabilities, labels: truth.clone(), truth };
        let svg = svg(&PredictorsPlot { trace: &trace, title: "a touch" }).expect("an svg");
        let texts = texts(&svg);
        for expected in ["a touch", "t+1", "t+10", "contact", "label", "seconds"] {
            assert!(texts.iter().any(|t| t == expected), "{expected} missing from {texts:?}");
        }
        let lines = svg.matches("<polyline").filter(|_| true).count();
        assert!(lines >= HORIZON, "{lines} lines");
        let RGBColor(r, g, b) = CONTACT;
        assert!(svg.contains(&format!("#{r:02X}{g:02X}{b:02X}")), "the contact is shaded");
        assert_ne!(colour(0), colour(HORIZON - 1));
        assert_eq!(runs(&[false, true, true, false, true]), vec![(1, 2), (4, 4)]);
    }
}
