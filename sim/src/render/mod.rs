//! Pictures of a run: an SVG or PNG map of what happened, and an ASCII top view for terminals.
//!
//! The SVG and the PNG are the same picture. [`scene`] lays it out once — map, grid, walls,
//! places, paths, speech and contact events, legend — as a list of drawing items in pixel
//! coordinates; [`svg`] writes those items as SVG elements and [`png`] rasterises them with
//! tiny-skia, its labels in the embedded face of [`font`] rasterised by ab_glyph, since
//! tiny-skia has no text. So a fix to the layout shows in both formats at once.
//!
//! Everything is a pure function of its inputs: items come out in the order of the world
//! file and the recording, numbers are written with a fixed number of decimals, so the same
//! run gives byte-identical files.

mod ascii;
mod font;
mod png;
mod scene;
mod svg;

pub use ascii::{ascii, ascii_robots};
pub use png::{decode_png, picture_png, png, rgb_png, DecodedPng, PngError};
pub use scene::{layout, pixel_of, Anchor, Cap, Item, Pen, Picture, Rgba};
pub use svg::{picture_svg, svg};

pub use font::{BYTES as FONT_BYTES, FAMILY as FONT_FAMILY};

/// How a picture is drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Width of the whole picture in pixels (clamped to 240..=8000); the height follows the
    /// map's aspect ratio and the legend.
    pub width_px: u32,
    /// Draw the metre grid and its axis numbers.
    pub show_grid: bool,
    /// The heading line; by default `name — 0–30 s, seed 7`.
    pub title: Option<String>,
    /// Draw only what happened up to this many seconds (for the frames of an animation).
    pub until: Option<f64>,
}

impl Default for RenderOptions {
    fn default() -> RenderOptions {
        RenderOptions { width_px: 1400, show_grid: true, title: None, until: None }
    }
}
