//! Labels that keep out of each other's way.
//!
//! Each label is a line of text in a box near an anchor point (a marker, a place, the
//! start of a path). The placer tries spots around the anchor in a fixed order — right
//! and above first, then the other corners, then further out — and keeps the first that
//! covers no earlier label, marker or body; failing that, the one that covers least. A
//! label pushed away from its anchor gets a thin leader line. The order is fixed, so the
//! same run places every label in the same spot.

use super::{Anchor, Cap, Item, Pen, Rgba, Sizes, WHITE};

/// An axis-aligned box in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Bounds {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) w: f64,
    pub(super) h: f64,
}

impl Bounds {
    pub(super) fn overlap(&self, other: &Bounds) -> f64 {
        let dx = (self.x + self.w).min(other.x + other.w) - self.x.max(other.x);
        let dy = (self.y + self.h).min(other.y + other.h) - self.y.max(other.y);
        if dx > 0.0 && dy > 0.0 {
            dx * dy
        } else {
            0.0
        }
    }

    pub(super) fn around(cx: f64, cy: f64, r: f64) -> Bounds {
        Bounds { x: cx - r, y: cy - r, w: 2.0 * r, h: 2.0 * r }
    }
}

/// A label waiting for a place: text in a box, near an anchor point.
pub(super) struct Label {
    pub(super) text: String,
    pub(super) color: Rgba,
    /// The box's outline; `None` draws the text on a plain white halo.
    pub(super) border: Option<Rgba>,
    pub(super) anchor: (f64, f64),
    /// How far from the anchor the box keeps (the marker's radius and a little).
    pub(super) gap: f64,
}

/// Puts labels where they cover nothing placed before, trying spots around the anchor.
pub(super) struct Placer {
    pub(super) taken: Vec<Bounds>,
    /// Labels stay inside this box (the map and a thin border).
    pub(super) area: Bounds,
}

impl Placer {
    pub(super) fn place(&mut self, out: &mut Vec<Item>, label: Label, sizes: &Sizes) {
        let s = sizes.text;
        let pad = f64::from(2 * s);
        let w = sizes.text_w(&label.text, s) + 2.0 * pad;
        let h = sizes.char_h(s) + 2.0 * pad;
        let (ax, ay) = label.anchor;
        let g = label.gap;
        let mut spots = vec![
            (ax + g, ay - g - h),
            (ax + g, ay + g),
            (ax - g - w, ay - g - h),
            (ax - g - w, ay + g),
            (ax - w / 2.0, ay - g - h),
            (ax - w / 2.0, ay + g),
            (ax + g, ay - h / 2.0),
            (ax - g - w, ay - h / 2.0),
        ];
        let near = spots.len();
        for level in 1..=8 {
            let step = f64::from(level) * (h + pad);
            spots.push((ax + g, ay - g - h - step));
            spots.push((ax + g, ay + g + step));
            spots.push((ax - g - w, ay - g - h - step));
            spots.push((ax - g - w, ay + g + step));
        }
        let mut best: Option<(f64, usize, Bounds)> = None;
        for (i, &(x, y)) in spots.iter().enumerate() {
            let b = Bounds { x, y, w, h };
            if b.x < self.area.x
                || b.y < self.area.y
                || b.x + w > self.area.x + self.area.w
                || b.y + h > self.area.y + self.area.h
            {
                continue;
            }
            let cover: f64 = self.taken.iter().map(|t| t.overlap(&b)).sum();
            if best.is_none_or(|(c, _, _)| cover < c) {
                best = Some((cover, i, b));
            }
            if cover <= 0.0 {
                break;
            }
        }
        let (index, b) = match best {
            Some((_, index, b)) => (index, b),
            // Nothing fits inside the area (a tiny picture): keep the first spot anyway.
            None => (0, Bounds { x: spots[0].0, y: spots[0].1, w, h }),
        };
        if index >= near {
            // Pushed away from its anchor: a thin leader line says whose label it is.
            let cx = ax.clamp(b.x, b.x + b.w);
            let cy = ay.clamp(b.y, b.y + b.h);
            let color = label.border.unwrap_or(label.color);
            out.push(Item::Path {
                points: vec![(ax, ay), (cx, cy)],
                closed: false,
                fill: None,
                pen: Some(Pen::new(color.alpha(160), sizes.u)),
            });
        }
        out.push(Item::Rect {
            x: b.x,
            y: b.y,
            w: b.w,
            h: b.h,
            fill: Some(WHITE.alpha(if label.border.is_some() { 235 } else { 190 })),
            pen: label.border.map(|c| Pen::new(c, sizes.u).cap(Cap::Square)),
        });
        out.push(Item::Text {
            x: b.x + pad,
            y: b.y + pad + sizes.char_h(s),
            text: label.text,
            scale: s,
            color: label.color,
            anchor: Anchor::Start,
        });
        self.taken.push(b);
    }
}
