//! The picture of a run as a PNG, drawn with tiny-skia.
//!
//! Shapes and text are anti-aliased; text is the embedded face of [`super::font`], each
//! line's start and baseline snapped to whole pixels so that it stays crisp.

use std::fmt;

use ab_glyph::{Font, ScaleFont};
use tiny_skia::{
    Color, ColorU8, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, PixmapPaint, PremultipliedColorU8, Rect,
    Stroke, StrokeDash, Transform,
};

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

/// Encodes an opaque picture given as rows of RGB bytes (a plotting library's buffer).
pub fn rgb_png(width: u32, height: u32, rgb: &[u8]) -> Result<Vec<u8>, PngError> {
    let mut pixmap = Pixmap::new(width, height).ok_or(PngError::Size { width, height })?;
    if rgb.len() != pixmap.pixels().len() * 3 {
        return Err(PngError::Encode(format!("{} bytes are not {width} × {height} RGB pixels", rgb.len())));
    }
    for (pixel, from) in pixmap.pixels_mut().iter_mut().zip(rgb.chunks_exact(3)) {
        *pixel = ColorU8::from_rgba(from[0], from[1], from[2], 255).premultiply();
    }
    pixmap.encode_png().map_err(|err| PngError::Encode(err.to_string()))
}

/// A decoded PNG: its size and its pixels as RGBA rows, not premultiplied.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DecodedPng {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

/// Reads PNG bytes back, for tests and tools that look at what was drawn.
pub fn decode_png(bytes: &[u8]) -> Result<DecodedPng, PngError> {
    let pixmap = Pixmap::decode_png(bytes).map_err(|err| PngError::Encode(err.to_string()))?;
    let rgba = pixmap
        .pixels()
        .iter()
        .flat_map(|p| {
            let c = p.demultiply();
            [c.red(), c.green(), c.blue(), c.alpha()]
        })
        .collect();
    Ok(DecodedPng { width: pixmap.width(), height: pixmap.height(), rgba })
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

/// Text in the embedded face, baseline at `y`, anti-aliased: the glyphs' coverage is
/// painted into a pixmap as big as the text, which is then drawn over the picture.
fn draw_text(pixmap: &mut Pixmap, x: f64, y: f64, text: &str, scale: u32, c: Rgba, anchor: Anchor) {
    let face = font::face().as_scaled(font::px_scale(scale));
    let w = f64::from(font::width(text, scale));
    let left = match anchor {
        Anchor::Start => x,
        Anchor::Middle => x - w / 2.0,
        Anchor::End => x - w,
    };
    // Whole pixels for the pen's start and the baseline, so the same text looks the same
    // wherever it stands.
    let (left, baseline) = (left.round() as f32, y.round() as f32);
    let ascent = face.ascent().ceil();
    let depth = (-face.descent()).ceil() + 1.0;
    let (Some(tw), Some(th)) = (u32_of(w.ceil() + 4.0), u32_of(f64::from(ascent + depth))) else { return };
    let Some(mut canvas) = Pixmap::new(tw, th) else { return };
    let origin_x = 2.0;
    let mut pen_x = origin_x;
    let alpha = f32::from(c.a) / 255.0;
    for ch in text.chars() {
        let id = face.glyph_id(ch);
        let glyph = id.with_scale_and_position(face.scale(), ab_glyph::point(pen_x, ascent));
        pen_x += face.h_advance(id);
        let Some(outlined) = font::face().outline_glyph(glyph) else { continue };
        let bounds = outlined.px_bounds();
        let pixels = canvas.pixels_mut();
        outlined.draw(|gx, gy, coverage| {
            let px = bounds.min.x as i64 + i64::from(gx);
            let py = bounds.min.y as i64 + i64::from(gy);
            if px < 0 || py < 0 || px >= i64::from(tw) || py >= i64::from(th) {
                return;
            }
            let index = (py as usize) * tw as usize + px as usize;
            let a = (coverage.clamp(0.0, 1.0) * alpha).max(f32::from(pixels[index].alpha()) / 255.0);
            let premultiply = |v: u8| (f32::from(v) * a).round() as u8;
            let a8 = (a * 255.0).round() as u8;
            if let Some(colour) = PremultipliedColorU8::from_rgba(
                premultiply(c.r).min(a8),
                premultiply(c.g).min(a8),
                premultiply(c.b).min(a8),
                a8,
            ) {
                pixels[index] = colour;
            }
        });
    }
    let at_x = (left - origin_x) as i32;
    let at_y = (baseline - ascent) as i32;
    pixmap.draw_pixmap(at_x, at_y, canvas.as_ref(), &PixmapPaint::default(), Transform::identity(), None);
}

/// A size in whole pixels, or `None` when it is not a usable one.
fn u32_of(v: f64) -> Option<u32> {
    (1.0..1e5).contains(&v).then_some(v as u32)
}
