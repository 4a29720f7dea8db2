//! The picture of a run as a PNG, drawn with tiny-skia.
//!
//! Shapes are anti-aliased; text is the bitmap font of [`super::font`], each font pixel a
//! square snapped to whole device pixels and drawn without anti-aliasing, so labels stay
//! crisp instead of smearing at small sizes.

use std::fmt;

use tiny_skia::{Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Rect, Stroke, StrokeDash, Transform};

use super::font;
use super::scene::{self, Anchor, Cap, Item, Pen, Picture, Rgba};
use super::RenderOptions;
use crate::record::Recording;
use crate::scenario::Scenario;

/// Why a PNG could not be made.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PngError {
    /// tiny-skia refused a canvas this large.
    Size { width: u32, height: u32 },
    /// The encoder failed.
    Encode(String),
}

impl fmt::Display for PngError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PngError::Size { width, height } => write!(f, "cannot make a {width} × {height} picture"),
            PngError::Encode(why) => write!(f, "cannot encode the PNG: {why}"),
        }
    }
}

impl std::error::Error for PngError {}

/// Draws `recording` over `scenario` as PNG bytes: the same picture as [`super::svg`].
pub fn png(scenario: &Scenario, recording: &Recording, options: &RenderOptions) -> Result<Vec<u8>, PngError> {
    picture_png(&scene::layout(scenario, recording, options))
}

/// Rasterises a laid-out picture as PNG bytes.
pub fn picture_png(picture: &Picture) -> Result<Vec<u8>, PngError> {
    let (width, height) = (picture.width, picture.height);
    let mut pixmap = Pixmap::new(width, height).ok_or(PngError::Size { width, height })?;
    pixmap.fill(color(picture.background));
    for item in &picture.items {
        draw(&mut pixmap, item);
    }
    pixmap.encode_png().map_err(|err| PngError::Encode(err.to_string()))
}

fn color(c: Rgba) -> Color {
    Color::from_rgba8(c.r, c.g, c.b, c.a)
}

fn paint(c: Rgba, anti_alias: bool) -> Paint<'static> {
    let mut paint = Paint::default();
    paint.set_color(color(c));
    paint.anti_alias = anti_alias;
    paint
}

fn stroke(pen: &Pen) -> Stroke {
    let (line_cap, line_join) = match pen.cap {
        Cap::Butt => (LineCap::Butt, LineJoin::Miter),
        Cap::Round => (LineCap::Round, LineJoin::Round),
        Cap::Square => (LineCap::Square, LineJoin::Miter),
    };
    let dash = pen.dash.and_then(|(on, off)| StrokeDash::new(vec![on as f32, off as f32], 0.0));
    Stroke { width: pen.width.max(0.0) as f32, line_cap, line_join, dash, ..Stroke::default() }
}

fn draw(pixmap: &mut Pixmap, item: &Item) {
    match item {
        Item::Group(_) | Item::EndGroup => {}
        Item::Rect { x, y, w, h, fill, pen } => {
            if let Some(rect) = Rect::from_xywh(*x as f32, *y as f32, *w as f32, *h as f32) {
                let path = PathBuilder::from_rect(rect);
                fill_and_stroke(pixmap, &path, *fill, pen.as_ref());
            }
        }
        Item::Circle { cx, cy, r, fill, pen } => {
            if let Some(path) = PathBuilder::from_circle(*cx as f32, *cy as f32, *r as f32) {
                fill_and_stroke(pixmap, &path, *fill, pen.as_ref());
            }
        }
        Item::Path { points, closed, fill, pen } => {
            let mut builder = PathBuilder::new();
            for (i, (x, y)) in points.iter().enumerate() {
                if i == 0 {
                    builder.move_to(*x as f32, *y as f32);
                } else {
                    builder.line_to(*x as f32, *y as f32);
                }
            }
            if *closed {
                builder.close();
            }
            if let Some(path) = builder.finish() {
                fill_and_stroke(pixmap, &path, if *closed { *fill } else { None }, pen.as_ref());
            }
        }
        Item::Text { x, y, text, scale, color, anchor } => draw_text(pixmap, *x, *y, text, *scale, *color, *anchor),
    }
}

fn fill_and_stroke(pixmap: &mut Pixmap, path: &tiny_skia::Path, fill: Option<Rgba>, pen: Option<&Pen>) {
    if let Some(c) = fill {
        pixmap.fill_path(path, &paint(c, true), FillRule::Winding, Transform::identity(), None);
    }
    if let Some(pen) = pen {
        pixmap.stroke_path(path, &paint(pen.color, true), &stroke(pen), Transform::identity(), None);
    }
}

/// Text in the bitmap font, baseline at `y`: each set font pixel a `scale`-sized square.
fn draw_text(pixmap: &mut Pixmap, x: f64, y: f64, text: &str, scale: u32, c: Rgba, anchor: Anchor) {
    let s = scale.max(1) as f32;
    let w = f64::from(font::width(text) * scale.max(1));
    let left = match anchor {
        Anchor::Start => x,
        Anchor::Middle => x - w / 2.0,
        Anchor::End => x - w,
    };
    let left = left.round() as f32;
    let top = (y.round() as f32) - font::HEIGHT as f32 * s;
    let paint = paint(c, false);
    for (i, ch) in text.chars().enumerate() {
        let gx = left + (i as u32 * font::ADVANCE) as f32 * s;
        for (row, bits) in font::glyph(ch).iter().enumerate() {
            // One rectangle per run of set pixels in the row: fewer calls than per pixel.
            let mut col = 0u32;
            while col < 5 {
                if bits & (0b10000 >> col) == 0 {
                    col += 1;
                    continue;
                }
                let start = col;
                while col < 5 && bits & (0b10000 >> col) != 0 {
                    col += 1;
                }
                let rx = gx + start as f32 * s;
                let ry = top + row as f32 * s;
                if let Some(rect) = Rect::from_xywh(rx, ry, (col - start) as f32 * s, s) {
                    pixmap.fill_rect(rect, &paint, Transform::identity(), None);
                }
            }
        }
    }
}
