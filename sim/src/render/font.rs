//! The pictures' typeface: DejaVu Sans Mono, embedded (its licence is beside the file in
//! `sim/fonts/`), measured and rasterised with ab_glyph.
//!
//! A text's size is given as a `scale`: its em is [`EM`] × `scale` pixels, which is the
//! `font-size` the SVG writer asks for, naming the same family, so a label takes the same
//! room in the PNG and the SVG. The face is monospaced, so a text's width is its characters
//! counted times one advance; characters the face lacks are drawn as its replacement box.

use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};

/// The font file's bytes, for other drawers (the plots) to register the same face.
pub const BYTES: &[u8] = include_bytes!("../../fonts/DejaVuSansMono.ttf");

/// The family the SVG names and the plots register the face under.
pub const FAMILY: &str = "DejaVu Sans Mono";

/// Pixels of em per unit of scale.
pub const EM: f64 = 10.0;

/// The face, parsed once.
pub fn face() -> &'static FontRef<'static> {
    static FACE: OnceLock<FontRef<'static>> = OnceLock::new();
    // The bytes are compiled in and parsed by a test: a failure here is a broken build.
    FACE.get_or_init(|| FontRef::try_from_slice(BYTES).expect("the embedded font parses"))
}

/// Units of the face per em.
fn units_per_em() -> f32 {
    face().units_per_em().unwrap_or(2048.0)
}

/// ab_glyph's pixel scale (the height from descent to ascent) for a text at `scale`.
pub fn px_scale(scale: u32) -> PxScale {
    let em = (EM * f64::from(scale.max(1))) as f32;
    PxScale::from(em * face().height_unscaled() / units_per_em())
}

/// The face's measures in ems, read once: a layout asks for them for every label.
struct Measures {
    /// One advance (the face is monospaced).
    advance: f64,
    /// How high capitals stand above the baseline.
    cap: f64,
}

fn measures() -> &'static Measures {
    static MEASURES: OnceLock<Measures> = OnceLock::new();
    MEASURES.get_or_init(|| {
        let face = face();
        let advance = face.h_advance_unscaled(face.glyph_id('0'));
        // 'H' stands on the baseline, so its outline's height is the capitals' height.
        let cap = face
            .outline(face.glyph_id('H'))
            .map_or(0.73 * units_per_em(), |outline| (outline.bounds.max.y - outline.bounds.min.y).abs());
        Measures { advance: f64::from(advance / units_per_em()), cap: f64::from(cap / units_per_em()) }
    })
}

/// How wide `text` is at `scale`, pixels (whole, rounded up).
pub fn width(text: &str, scale: u32) -> u32 {
    let n = text.chars().count() as f64;
    (n * measures().advance * EM * f64::from(scale.max(1))).ceil() as u32
}

/// How high capitals and digits stand above the baseline at `scale`, pixels (whole, rounded):
/// the height a line of labels is laid out by.
pub fn cap_height(scale: u32) -> u32 {
    (measures().cap * EM * f64::from(scale.max(1))).round() as u32
}

/// How far descenders (g, p, y) reach below the baseline at `scale`, pixels, rounded up.
pub fn descent(scale: u32) -> u32 {
    let scaled = face().as_scaled(px_scale(scale));
    (-scaled.descent()).max(0.0).ceil() as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_face_parses_and_is_monospaced() {
        let face = FontRef::try_from_slice(BYTES).expect("the font parses");
        let advance = |c| face.h_advance_unscaled(face.glyph_id(c));
        assert_eq!(advance('i'), advance('W'));
        assert_eq!(advance('é'), advance('0'));
        assert_ne!(face.glyph_id('é'), face.glyph_id('\u{FFFF}'), "accented letters have glyphs");
    }

    #[test]
    fn measures_grow_with_the_text_and_the_scale() {
        // DejaVu Sans Mono advances 0.602 em and its capitals stand 0.729 em.
        assert_eq!(width("", 1), 0);
        assert_eq!(width("abc", 1), 19);
        assert_eq!(width("abcdefghij", 2), 121);
        assert_eq!(width("Zürich ×2", 1), width("Zurich x2", 1));
        assert_eq!(cap_height(1), 7);
        assert_eq!(cap_height(2), 15);
        assert!(descent(2) >= 4 && descent(2) <= 5, "descent {}", descent(2));
    }
}
