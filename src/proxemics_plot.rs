//! The proxemics plots of `arbor train proxemics --held-out --plots DIR`: one held-out
//! participant's discomfort curves at the study's three angles with each network's
//! prediction (`proxemics_cdfs.png`), and the comfort map around them, as the original's Fig. 7:
//! the chosen model's discomfort all round a person, with its 0.2 and 0.8 contours, the
//! robot's stopping band between them (`proxemics_comfort_map.png`).

use plotters::coord::Shift;
use plotters::prelude::*;
use skills::faces::profile::Profile;
use skills::proxemics::features::{grid_distance, START, STEP};
use skills::proxemics::network::{crossing, Curve, ProxemicsError, ProxemicsNet};

use crate::plot::{legend_row, series_legend, text_style, Mark, Plot, INK, LABEL, LEGEND_HEIGHT, MUTED, RULE, TITLE};
use crate::proxemics_data::{approach_angle, ANGLES};

/// The target, and the networks' colours (Okabe–Ito).
const TARGET: RGBColor = BLACK;
const MODELS: [RGBColor; 3] = [RGBColor(0xE6, 0x9F, 0x00), RGBColor(0x00, 0x72, 0xB2), RGBColor(0xD5, 0x5E, 0x00)];
const PERSON: RGBColor = RGBColor(0xE6, 0x9F, 0x00);

/// An axis label in metres, one decimal, without a minus on zero.
fn metres(m: f64) -> String {
    // adding zero turns −0 into 0
    format!("{:.1} m", m + 0.0)
}

/// A curve on the grid as (distance, discomfort) points.
fn points(values: &[f64]) -> Vec<(f64, f64)> {
    values.iter().enumerate().map(|(i, v)| (grid_distance(i), *v)).collect()
}

/// One panel: an angle, the smoothed target and each model's prediction.
struct Panel {
    degrees: f64,
    target: Vec<f64>,
    predictions: Vec<Vec<f64>>,
}

/// Three panels, one per study angle: the smoothed curve and each model's.
pub struct CdfsPlot {
    participant: usize,
    model_names: Vec<String>,
    panels: Vec<Panel>,
}

impl CdfsPlot {
    /// The curves of `participant`, and what each of `models` predicts for them.
    pub fn new(curves: &[Curve], models: &[(&str, &ProxemicsNet)], participant: usize) -> Result<Self, ProxemicsError> {
        let mut panels = Vec::new();
        for degrees in ANGLES {
            let angle = approach_angle(degrees);
            let Some(target) = curves.iter().find(|c| (c.angle - angle).abs() < 1e-9) else { continue };
            let mut predictions = Vec::new();
            for (_, net) in models {
                predictions.extend(net.curves(&[(target.profile, angle)])?.into_iter().next());
            }
            panels.push(Panel { degrees, target: target.target.clone(), predictions });
        }
        let model_names = models.iter().map(|(name, _)| (*name).to_owned()).collect();
        Ok(CdfsPlot { participant, model_names, panels })
    }
}

impl Plot for CdfsPlot {
    fn size(&self) -> (u32, u32) {
        (1260, 480 + LEGEND_HEIGHT)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let title = format!("held-out participant {}: discomfort against distance", self.participant);
        let root = root.margin(12, 12, 12, 12).titled(&title, text_style(TITLE, INK))?;
        let (panels, legend) = root.split_vertically(root.dim_in_pixel().1.saturating_sub(LEGEND_HEIGHT));
        let panels = panels.split_evenly((1, self.panels.len().max(1)));
        for (k, (panel, area)) in self.panels.iter().zip(&panels).enumerate() {
            let mut chart = ChartBuilder::on(area)
                .caption(format!("{:.0} degrees", panel.degrees), text_style(LABEL, INK))
                .margin(8)
                .x_label_area_size(44)
                .y_label_area_size(if k == 0 { 64 } else { 40 })
                .build_cartesian_2d(0.0..START, 0.0..1.0)?;
            let mut mesh = chart.configure_mesh();
            mesh.light_line_style(WHITE)
                .bold_line_style(RULE.mix(0.6))
                .axis_style(MUTED)
                .x_labels(4)
                .y_labels(3)
                .label_style(text_style(LABEL, MUTED))
                .x_label_formatter(&|d| format!("{d:.0} m"))
                .y_label_formatter(&|p| format!("{p:.1}"))
                .axis_desc_style(text_style(LABEL, MUTED))
                .x_desc("distance");
            if k == 0 {
                mesh.y_desc("discomfort");
            }
            mesh.draw()?;
            chart.draw_series(LineSeries::new(points(&panel.target), TARGET.stroke_width(3)))?;
            for (prediction, colour) in panel.predictions.iter().zip(MODELS) {
                chart.draw_series(LineSeries::new(points(prediction), colour.stroke_width(2)))?;
            }
        }
        let models = self.model_names.iter().zip(MODELS).map(|(name, colour)| (name.as_str(), colour, Mark::Line));
        let entries: Vec<_> =
            std::iter::once(("smoothed hand raises (target)", TARGET, Mark::Line)).chain(models).collect();
        legend_row(&legend, 80, &entries)
    }
}

/// The comfort map: a top view 5 m across with the person at the middle facing up.
pub struct ComfortMapPlot {
    /// One curve every 5°, all round, counter-clockwise from ahead.
    curves: Vec<Vec<f64>>,
}

/// Degrees between the map's curves.
const MAP_STEP_DEGREES: f64 = 5.0;
/// The map's width, metres.
const MAP_METRES: f64 = 5.0;

impl ComfortMapPlot {
    /// What `net` predicts all round a person of `profile`.
    pub fn new(net: &ProxemicsNet, profile: &Profile) -> Result<Self, ProxemicsError> {
        let count = (360.0 / MAP_STEP_DEGREES) as usize;
        let queries: Vec<(Profile, f64)> =
            (0..count).map(|i| (*profile, (i as f64 * MAP_STEP_DEGREES).to_radians())).collect();
        Ok(ComfortMapPlot { curves: net.curves(&queries)? })
    }

    fn angle(&self, k: usize) -> f64 {
        (k as f64 * MAP_STEP_DEGREES).to_radians()
    }

    /// Discomfort at `(x, y)` metres from the person, x right, y ahead.
    fn discomfort(&self, x: f64, y: f64) -> f64 {
        // relative to where the person faces (ahead = +y), positive to their left (−x)
        let angle = (-x).atan2(y).rem_euclid(std::f64::consts::TAU);
        let k = ((angle / MAP_STEP_DEGREES.to_radians()).round() as usize) % self.curves.len().max(1);
        let Some(curve) = self.curves.get(k) else { return 0.0 };
        let index = ((START - x.hypot(y)) / STEP).round();
        if index < 0.0 {
            0.0
        } else {
            curve.get(index as usize).or(curve.last()).copied().unwrap_or(1.0)
        }
    }
}

impl Plot for ComfortMapPlot {
    fn size(&self) -> (u32, u32) {
        // the plotting area square: 820 less the margins and the y labels' 90 across, less
        // the margins, the title and the x labels' 50 down
        (820, 820)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let half = MAP_METRES / 2.0;
        let mut chart = ChartBuilder::on(&root.margin(16, 16, 16, 32))
            .caption("comfort map of a held-out participant, facing up", text_style(TITLE, INK))
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d(-half..half, -half..half)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .axis_style(MUTED)
            .x_labels(6)
            .y_labels(6)
            .label_style(text_style(LABEL, MUTED))
            .x_label_formatter(&|m| metres(*m))
            .y_label_formatter(&|m| metres(*m))
            .x_desc("to the person's right")
            .y_desc("ahead of the person")
            .axis_desc_style(text_style(LABEL, MUTED))
            .draw()?;
        let cells = 80;
        let cell = MAP_METRES / f64::from(cells);
        chart.draw_series((0..cells).flat_map(|i| (0..cells).map(move |j| (i, j))).map(|(i, j)| {
            let (x, y) = (-half + f64::from(i) * cell, -half + f64::from(j) * cell);
            let value = self.discomfort(x + cell / 2.0, y + cell / 2.0);
            let shade = (255.0 - 200.0 * value).round().clamp(0.0, 255.0) as u8;
            Rectangle::new([(x, y), (x + cell, y + cell)], RGBColor(255, shade, shade).filled())
        }))?;
        for (level, colour, name) in
            [(0.2, MODELS[1], "0.2"), (0.5, INK, "0.5: comfort_distance"), (0.8, MODELS[2], "0.8")]
        {
            let mut ring: Vec<(f64, f64)> = (0..self.curves.len())
                .filter_map(|k| {
                    let d = crossing(&self.curves[k], level)?;
                    let a = self.angle(k);
                    Some((-d * a.sin(), d * a.cos()))
                })
                .collect();
            ring.extend(ring.first().copied());
            chart
                .draw_series(LineSeries::new(ring, colour.stroke_width(2)))?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3)));
        }
        // the person, facing up
        let (across, _) = chart.plotting_area().get_pixel_range();
        let pixels_per_metre = f64::from(across.end - across.start) / MAP_METRES;
        chart.draw_series([Circle::new((0.0, 0.0), 0.2 * pixels_per_metre, PERSON.filled())])?;
        chart.draw_series([PathElement::new(vec![(0.0, 0.0), (0.0, 0.35)], INK.stroke_width(2))])?;
        series_legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_map_reads_the_curve_of_the_nearest_angle_at_the_distance() {
        // discomfort rising with nearness ahead, none behind
        let rising: Vec<f64> = (0..136).map(|i| i as f64 / 135.0).collect();
        let mut curves = vec![vec![0.0; 136]; 72];
        curves[0] = rising;
        let map = ComfortMapPlot { curves };
        assert_eq!(map.discomfort(0.0, 3.5), 0.0, "farther than the grid");
        assert!((map.discomfort(0.0, 1.5) - 75.0 / 135.0).abs() < 1e-9);
        assert_eq!(map.discomfort(0.0, -1.5), 0.0, "behind");
        assert_eq!(map.size(), (820, 820));
    }
}
