//! The ten predictors over time around a contact, as the original's Fig. 4:
//! `arbor eval contact --plot FILE` (PNG or SVG).
//!
//! One line per horizon, from t+1 (dark) to t+10 (light), the probability each gave at
//! every frame; the true contact shaded behind them, the self-supervised labels as ticks
//! under the axis, and the 0.5 line where a prediction counts. Drawn with the simulator's
//! picture items, so the PNG and SVG are one picture in the run pictures' font.

use sim::render::{text_height, Anchor, Item, Pen, Picture, Rgba};
use skills::contact::anticipation::HORIZON;

use crate::contact_data::FRAME_HZ;
use crate::contact_eval::{Trace, POSITIVE};

const INK: Rgba = Rgba::hex(0x263238);
const MUTED: Rgba = Rgba::hex(0x78909C);
const RULE: Rgba = Rgba::hex(0xCFD8DC);
const WHITE: Rgba = Rgba::hex(0xFFFFFF);
const CONTACT: Rgba = Rgba::hex(0xFFE0B2);
const LABEL: Rgba = Rgba::hex(0xD55E00);
/// t+1's colour, and t+10's: the run pictures' blue, fading.
const NEAR: Rgba = Rgba::hex(0x08306B);
const FAR: Rgba = Rgba::hex(0x9ECAE1);

const TEXT: u32 = 2;
const WIDTH: f64 = 900.0;
const HEIGHT: f64 = 420.0;
const MARGIN: f64 = 24.0;
const LEFT: f64 = 80.0;
const BOTTOM: f64 = 80.0;

/// The picture of `trace` under `title`.
pub fn predictors_picture(trace: &Trace, title: &str) -> Picture {
    let line = f64::from(text_height(TEXT));
    let top = MARGIN + 2.0 * line;
    let (x0, x1) = (LEFT, WIDTH - MARGIN - 150.0);
    let (y0, y1) = (HEIGHT - BOTTOM, top);
    let frames = trace.probabilities.len().max(2);
    let x = |t: f64| x0 + (x1 - x0) * t / (frames - 1) as f64;
    let y = |p: f64| y0 + (y1 - y0) * p;
    let mut items = vec![text(MARGIN, MARGIN + line, title, INK, Anchor::Start)];
    // the contact behind everything
    let mut t = 0;
    while t < trace.truth.len() {
        if trace.truth[t] {
            let start = t;
            while t < trace.truth.len() && trace.truth[t] {
                t += 1;
            }
            let (a, b) = (x(start as f64), x((t.min(frames) - 1) as f64));
            items.push(Item::Rect { x: a, y: y1, w: (b - a).max(1.0), h: y0 - y1, fill: Some(CONTACT), pen: None });
        }
        t += 1;
    }
    // axes, the 0.5 line, seconds along the bottom
    items.push(Item::Rect { x: x0, y: y1, w: x1 - x0, h: y0 - y1, fill: None, pen: Some(Pen::new(RULE, 1.0)) });
    let half = y(f64::from(POSITIVE));
    items.push(Item::Path {
        points: vec![(x0, half), (x1, half)],
        closed: false,
        fill: None,
        pen: Some(Pen::new(MUTED, 1.0).dashed(6.0, 4.0)),
    });
    for p in [0.0, 0.5, 1.0] {
        items.push(text(x0 - 10.0, y(p) + line / 2.0, &format!("{p:.1}"), MUTED, Anchor::End));
    }
    let seconds = (frames - 1) as f64 / FRAME_HZ;
    let mut s = 0.0;
    while s <= seconds + 1e-9 {
        let at = x(s * FRAME_HZ);
        items.push(Item::Path {
            points: vec![(at, y0), (at, y0 + 5.0)],
            closed: false,
            fill: None,
            pen: Some(Pen::new(MUTED, 1.0)),
        });
        items.push(text(at, y0 + 8.0 + line, &format!("{s:.0}"), MUTED, Anchor::Middle));
        s += 1.0;
    }
    items.push(text((x0 + x1) / 2.0, y0 + 16.0 + 2.0 * line, "seconds", MUTED, Anchor::Middle));
    // the labels: ticks under the axis
    for (t, labelled) in trace.labels.iter().enumerate() {
        if *labelled {
            let at = x(t as f64);
            items.push(Item::Path {
                points: vec![(at, y0 + 1.0), (at, y0 + 12.0)],
                closed: false,
                fill: None,
                pen: Some(Pen::new(LABEL, 2.0)),
            });
        }
    }
    // the predictors, far first so the near ones lie on top
    for k in (0..HORIZON).rev() {
        let points: Vec<(f64, f64)> =
            trace.probabilities.iter().enumerate().map(|(t, p)| (x(t as f64), y(f64::from(p[k])))).collect();
        items.push(Item::Path { points, closed: false, fill: None, pen: Some(Pen::new(colour(k), 2.0)) });
    }
    // the legend
    let lx = x1 + 20.0;
    for k in 0..HORIZON {
        let ly = top + line + k as f64 * (line + 6.0);
        items.push(Item::Path {
            points: vec![(lx, ly - line / 3.0), (lx + 24.0, ly - line / 3.0)],
            closed: false,
            fill: None,
            pen: Some(Pen::new(colour(k), 3.0)),
        });
        items.push(text(lx + 32.0, ly, &format!("t+{}", k + 1), INK, Anchor::Start));
    }
    let ly = top + line + HORIZON as f64 * (line + 6.0) + 10.0;
    items.push(Item::Rect { x: lx, y: ly - line, w: 24.0, h: line, fill: Some(CONTACT), pen: None });
    items.push(text(lx + 32.0, ly, "contact", INK, Anchor::Start));
    items.push(Item::Path {
        points: vec![(lx + 12.0, ly + 8.0), (lx + 12.0, ly + 8.0 + line)],
        closed: false,
        fill: None,
        pen: Some(Pen::new(LABEL, 2.0)),
    });
    items.push(text(lx + 32.0, ly + 8.0 + line, "label", INK, Anchor::Start));
    Picture { width: WIDTH as u32, height: HEIGHT as u32, background: WHITE, items }
}

/// Horizon `k`'s colour (0 = t+1).
fn colour(k: usize) -> Rgba {
    let f = k as f64 / (HORIZON - 1) as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * f).round() as u8;
    Rgba { r: mix(NEAR.r, FAR.r), g: mix(NEAR.g, FAR.g), b: mix(NEAR.b, FAR.b), a: 255 }
}

fn text(x: f64, y: f64, text: &str, color: Rgba, anchor: Anchor) -> Item {
    Item::Text { x, y, text: text.to_string(), scale: TEXT, color, anchor }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_predictor_is_a_line_and_the_contact_is_shaded() {
        let probabilities: Vec<[f32; HORIZON]> = (0..30).map(|t| [t as f32 / 30.0; HORIZON]).collect();
        let truth: Vec<bool> = (0..30).map(|t| (20..25).contains(&t)).collect();
        let trace = Trace { participant: 10, probabilities, labels: truth.clone(), truth };
        let picture = predictors_picture(&trace, "a touch");
        let lines =
            picture.items.iter().filter(|i| matches!(i, Item::Path { points, .. } if points.len() == 30)).count();
        assert_eq!(lines, HORIZON);
        assert!(picture.items.iter().any(|i| matches!(i, Item::Rect { fill: Some(f), .. } if *f == CONTACT)));
        assert_ne!(colour(0), colour(HORIZON - 1));
    }
}
