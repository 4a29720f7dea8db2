//! Pictures of a run: an SVG or PNG map of what happened, and an ASCII top view for terminals.
//!
//! The SVG and the PNG are the same picture. [`scene`] lays it out once — map, grid, walls,
//! places, paths, speech and contact events, legend — as a list of drawing items in pixel
//! coordinates; [`svg`] writes those items as SVG elements and [`png`] rasterises them with
//! tiny-skia, with the small bitmap font of [`font`] for the labels, since tiny-skia has no
//! text. So a fix to the layout shows in both formats at once.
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
pub use png::{picture_png, png, PngError};
pub use scene::{pixel_of, Anchor, Cap, Item, Pen, Picture, Rgba};
pub use svg::{picture_svg, svg};

/// How wide `text` is drawn at `scale`, pixels: the bitmap font's measure, which the SVG
/// keeps too, so that other pictures (charts) can lay text out.
pub fn text_width(text: &str, scale: u32) -> u32 {
    font::width(text) * scale
}

/// How high a line of text is drawn at `scale`, pixels.
pub fn text_height(scale: u32) -> u32 {
    font::HEIGHT * scale
}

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
