//! The learned skills' plots, drawn with plotters: a [`Plot`] draws itself on any plotters
//! backend, and [`write`] makes it an SVG or a PNG by the file's name.
//!
//! Both formats use the run pictures' embedded face (registered with plotters' ab_glyph
//! renderer, so no system font is looked up), and the PNG is plotters' RGB buffer encoded by
//! the simulator's PNG writer, so the same plot gives the same bytes on every machine.

use std::path::Path;
use std::sync::Once;

use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, RGBColor, TextStyle};
use sim::render::{self, FONT_BYTES, FONT_FAMILY};

use crate::picture::{Format, PictureError};

/// Ink for titles and labels, muted ink for axes' notes, the rule of frames: the run
/// pictures' colours.
pub const INK: RGBColor = RGBColor(0x26, 0x32, 0x38);
pub const MUTED: RGBColor = RGBColor(0x78, 0x90, 0x9C);
pub const RULE: RGBColor = RGBColor(0xCF, 0xD8, 0xDC);

/// A plot's usual text sizes, pixels of em.
pub const TITLE: f64 = 22.0;
pub const LABEL: f64 = 17.0;

/// A figure plotters can draw.
pub trait Plot {
    /// Width and height, pixels.
    fn size(&self) -> (u32, u32);

    /// Draws the figure on `root`, which is white and [`Plot::size`] big.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>;
}

/// The face, registered with plotters once.
fn register_face() {
    static REGISTERED: Once = Once::new();
    REGISTERED.call_once(|| {
        // The bytes are compiled in and parsed by sim's tests; a failure would show as
        // missing text, never as a crash.
        let _ = plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES);
    });
}

/// Text in the embedded face, `size` pixels of em, in `color`.
pub fn text_style(size: f64, color: RGBColor) -> TextStyle<'static> {
    register_face();
    TextStyle { font: (FONT_FAMILY, size).into_font(), color: color.to_backend_color(), pos: Pos::default() }
}

/// How wide `text` is in `style`, pixels.
pub fn text_width(style: &TextStyle<'_>, text: &str) -> i32 {
    style.font.box_size(text).map_or(0, |(w, _)| w as i32)
}

/// The plot as an SVG document.
pub fn svg(plot: &impl Plot) -> Result<String, PictureError> {
    register_face();
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, plot.size()).into_drawing_area();
        paint(plot, &root)?;
    }
    Ok(out)
}

/// The plot as PNG bytes.
pub fn png(plot: &impl Plot) -> Result<Vec<u8>, PictureError> {
    register_face();
    let (width, height) = plot.size();
    let mut rgb = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        paint(plot, &root)?;
    }
    render::rgb_png(width, height, &rgb).map_err(PictureError::Encode)
}

fn paint<DB: DrawingBackend>(plot: &impl Plot, root: &DrawingArea<DB, Shift>) -> Result<(), PictureError> {
    let drawn = root.fill(&WHITE).and_then(|()| plot.draw(root)).and_then(|()| root.present());
    drawn.map_err(|err| PictureError::Draw(err.to_string()))
}

/// Draws `plot` in `format` and writes it over `path`, atomically.
pub fn write(path: &Path, plot: &impl Plot, format: Format) -> Result<(), PictureError> {
    let bytes = match format {
        Format::Svg => svg(plot)?.into_bytes(),
        Format::Png => png(plot)?,
    };
    crate::picture::save(path, &bytes)
}

/// How a legend entry is marked: a stretch of line, or a filled box.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    Line,
    Box,
}

/// Draws the series' labels of `chart` in a framed box at `position`, over the data.
pub fn series_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(RULE)
        .label_font(text_style(LABEL, INK))
        .draw()
}

/// Height of a [`legend_row`], pixels.
pub const LEGEND_HEIGHT: u32 = 40;

/// A legend as one row across `area` from `left` pixels in: each entry's mark and name, in
/// order, so that it covers none of the data.
pub fn legend_row<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    left: i32,
    entries: &[(&str, RGBColor, Mark)],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = text_style(LABEL, INK).pos(Pos::new(HPos::Left, VPos::Center));
    let y = (LEGEND_HEIGHT / 2) as i32;
    let mut x = left;
    for &(name, colour, mark) in entries {
        match mark {
            Mark::Line => area.draw(&PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3)))?,
            Mark::Box => {
                area.draw(&Rectangle::new([(x + 2, y - 8), (x + 22, y + 8)], colour.filled()))?;
                area.draw(&Rectangle::new([(x + 2, y - 8), (x + 22, y + 8)], RULE.stroke_width(1)))?;
            }
        }
        area.draw(&Text::new(name, (x + 30, y), style.clone()))?;
        x += 30 + text_width(&style, name) + 28;
    }
    Ok(())
}

/// Colour `share` of the way from `from` to `to`.
pub fn mix(from: RGBColor, to: RGBColor, share: f64) -> RGBColor {
    let channel = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * share.clamp(0.0, 1.0)).round() as u8;
    RGBColor(channel(from.0, to.0), channel(from.1, to.1), channel(from.2, to.2))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The texts of an SVG plot, in order.
    pub(crate) fn texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|rest| {
                let body = &rest[rest.find('>')? + 1..];
                let text = &body[..body.find("</text>")?];
                Some(text.trim().replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&"))
            })
            .collect()
    }

    struct Square;

    impl Plot for Square {
        fn size(&self) -> (u32, u32) {
            (120, 80)
        }

        fn draw<DB: DrawingBackend>(
            &self,
            root: &DrawingArea<DB, Shift>,
        ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
            root.draw(&Rectangle::new([(10, 10), (50, 50)], INK.filled()))?;
            root.draw(&Text::new("hello", (60, 30), text_style(LABEL, INK)))
        }
    }

    #[test]
    fn a_plot_is_the_same_in_svg_and_png_and_the_png_has_ink_where_it_drew() {
        let svg = svg(&Square).expect("an svg");
        assert_eq!(texts(&svg), vec!["hello"]);
        assert!(svg.contains(FONT_FAMILY), "the SVG names the embedded face");
        let bytes = png(&Square).expect("a png");
        assert_eq!(png(&Square).expect("a png"), bytes, "the same bytes every time");
        let decoded = render::decode_png(&bytes).expect("it decodes");
        assert_eq!((decoded.width, decoded.height), (120, 80));
        let at = |x: usize, y: usize| &decoded.rgba[(y * 120 + x) * 4..(y * 120 + x) * 4 + 3];
        assert_eq!(at(30, 30), &[INK.0, INK.1, INK.2], "the square");
        assert_eq!(at(5, 70), &[255, 255, 255], "white elsewhere");
        let text_ink =
            (60..118).flat_map(|x| (15..45).map(move |y| (x, y))).filter(|&(x, y)| at(x, y)[0] < 128).count();
        assert!(text_ink > 30, "the text is drawn ({text_ink} dark pixels)");
    }
}
