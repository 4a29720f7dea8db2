//! The picture of a run as SVG text.
//!
//! Coordinates are written with one decimal and colours as `#rrggbb` with a separate
//! opacity, so the file is stable byte for byte and diffs of two runs stay readable.
//! Layers are `<g class="…">` groups (`walls`, `places`, `people`, `robot`, `events`,
//! `labels`, `legend`), for people who open the file in an editor.

use std::fmt::Write as _;

use super::font;
use super::scene::{self, Anchor, Cap, Item, Pen, Picture, Rgba};
use super::RenderOptions;
use crate::record::Recording;
use crate::scenario::Scenario;

/// Draws `recording` over `scenario` as an SVG document.
pub fn svg(scenario: &Scenario, recording: &Recording, options: &RenderOptions) -> String {
    picture_svg(&scene::layout(scenario, recording, options))
}

/// Writes a laid-out picture as an SVG document.
pub fn picture_svg(picture: &Picture) -> String {
    let mut out = String::with_capacity(64 * 1024);
    let (w, h) = (picture.width, picture.height);
    let family = font::FAMILY;
    // `write!` into a String cannot fail; the results are ignored on purpose.
    let _ = writeln!(out, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{family}, Menlo, Consolas, monospace">"#
    );
    let _ = writeln!(out, r#"<rect width="{w}" height="{h}" fill="{}"/>"#, hex(picture.background));
    let mut depth = 0usize;
    for item in &picture.items {
        match item {
            Item::Group(name) => {
                let _ = writeln!(out, r#"<g class="{name}">"#);
                depth += 1;
            }
            Item::EndGroup => {
                if depth > 0 {
                    out.push_str("</g>\n");
                    depth -= 1;
                }
            }
            Item::Rect { x, y, w, h, fill, pen } => {
                let _ = writeln!(
                    out,
                    r#"<rect x="{}" y="{}" width="{}" height="{}"{}/>"#,
                    num(*x),
                    num(*y),
                    num(*w),
                    num(*h),
                    paint(*fill, *pen)
                );
            }
            Item::Circle { cx, cy, r, fill, pen } => {
                let _ = writeln!(
                    out,
                    r#"<circle cx="{}" cy="{}" r="{}"{}/>"#,
                    num(*cx),
                    num(*cy),
                    num(*r),
                    paint(*fill, *pen)
                );
            }
            Item::Path { points, closed, fill, pen } => {
                let tag = if *closed { "polygon" } else { "polyline" };
                let mut pts = String::with_capacity(points.len() * 12);
                for (i, (x, y)) in points.iter().enumerate() {
                    if i > 0 {
                        pts.push(' ');
                    }
                    let _ = write!(pts, "{},{}", num(*x), num(*y));
                }
                let _ = writeln!(out, r#"<{tag} points="{pts}"{}/>"#, paint(*fill, *pen));
            }
            Item::Text { x, y, text, scale, color, anchor } => {
                let anchor = match anchor {
                    Anchor::Start => "start",
                    Anchor::Middle => "middle",
                    Anchor::End => "end",
                };
                // The PNG's face at the PNG's size, so the layout's measurements hold here too.
                let _ = writeln!(
                    out,
                    r#"<text x="{}" y="{}" font-size="{}" text-anchor="{anchor}"{}>{}</text>"#,
                    num(*x),
                    num(*y),
                    font::EM * f64::from(*scale),
                    fill_attr("fill", *color),
                    escape(text)
                );
            }
        }
    }
    for _ in 0..depth {
        out.push_str("</g>\n");
    }
    out.push_str("</svg>\n");
    out
}

/// A number with one decimal, never `-0.0`, and `0` for what is not finite.
fn num(v: f64) -> String {
    if !v.is_finite() {
        return "0".to_owned();
    }
    let text = format!("{v:.1}");
    match text.as_str() {
        "-0.0" => "0.0".to_owned(),
        _ => text,
    }
}

fn hex(c: Rgba) -> String {
    format!("#{:02x}{:02x}{:02x}", c.r, c.g, c.b)
}

/// ` fill="#…"`, with `fill-opacity` when the colour is not opaque.
fn fill_attr(name: &str, c: Rgba) -> String {
    if c.a == 255 {
        format!(r#" {name}="{}""#, hex(c))
    } else {
        format!(r#" {name}="{}" {name}-opacity="{:.3}""#, hex(c), f64::from(c.a) / 255.0)
    }
}

fn paint(fill: Option<Rgba>, pen: Option<Pen>) -> String {
    let mut out = match fill {
        Some(c) => fill_attr("fill", c),
        None => r#" fill="none""#.to_owned(),
    };
    if let Some(pen) = pen {
        out.push_str(&fill_attr("stroke", pen.color));
        let _ = write!(out, r#" stroke-width="{}""#, num(pen.width));
        let (cap, join) = match pen.cap {
            Cap::Butt => ("butt", "miter"),
            Cap::Round => ("round", "round"),
            Cap::Square => ("square", "miter"),
        };
        let _ = write!(out, r#" stroke-linecap="{cap}" stroke-linejoin="{join}""#);
        if let Some((on, off)) = pen.dash {
            let _ = write!(out, r#" stroke-dasharray="{} {}""#, num(on), num(off));
        }
    }
    out
}

/// Text safe inside an XML element; control characters (not allowed in XML 1.0) become `?`.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if c.is_control() => out.push('?'),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_fixed() {
        assert_eq!(num(-0.01), "0.0");
        assert_eq!(num(1.26), "1.3");
        assert_eq!(num(f64::NAN), "0");
        assert_eq!(escape("a<b & \"c\"\u{1b}"), "a&lt;b &amp; &quot;c&quot;?");
    }
}
