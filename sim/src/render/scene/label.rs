//! Labels that keep out of each other's way.
//!
//! Each label is a line of text in a box near an anchor point (a marker, a place, the
//! start of a path). The placer tries spots around the anchor in a fixed order — right
//! and above first, then the other corners, then stacked further up and down — and keeps
//! the first that covers no earlier label, marker or body; failing that, the free spot
//! nearest the anchor anywhere over the map; failing that, the spot that covers no label
//! and the fewest markers. A label that would cover another label is left out and counted
//! (the picture says how many, and a wider picture has room): labels never cover each
//! other. A label pushed away from its anchor gets a thin leader line. The order is fixed,
//! so the same run places every label in the same spot.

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
    /// Markers and bodies, which a label had better not cover.
    pub(super) taken: Vec<Bounds>,
    /// Labels placed so far, which a label never covers.
    placed: Vec<Bounds>,
    /// Labels stay inside this box (the map and a thin border).
    area: Bounds,
    /// How many labels found no spot clear of the others.
    pub(super) left_out: usize,
}

impl Placer {
    pub(super) fn new(area: Bounds) -> Placer {
        Placer { taken: Vec::new(), placed: Vec::new(), area, left_out: 0 }
    }

    fn inside(&self, b: &Bounds) -> bool {
        b.x >= self.area.x
            && b.y >= self.area.y
            && b.x + b.w <= self.area.x + self.area.w
            && b.y + b.h <= self.area.y + self.area.h
    }

    /// How much of `b` covers markers and labels placed before, and whether it covers a label.
    fn cover(&self, b: &Bounds) -> (f64, bool) {
        let labels: f64 = self.placed.iter().map(|t| t.overlap(b)).sum();
        let markers: f64 = self.taken.iter().map(|t| t.overlap(b)).sum();
        (labels + markers, labels > 0.0)
    }

    /// The free spot nearest the anchor on a grid over the whole area, if any.
    fn nearest_free(&self, anchor: (f64, f64), w: f64, h: f64) -> Option<Bounds> {
        let (ax, ay) = anchor;
        let (dx, dy) = ((w / 4.0).max(1.0), (h / 2.0).max(1.0));
        let columns = ((self.area.w - w) / dx).floor().max(-1.0) as i64 + 1;
        let rows = ((self.area.h - h) / dy).floor().max(-1.0) as i64 + 1;
        let mut best: Option<(f64, Bounds)> = None;
        for row in 0..rows {
            for column in 0..columns {
                let b = Bounds { x: self.area.x + column as f64 * dx, y: self.area.y + row as f64 * dy, w, h };
                // distance from the anchor to the box's nearest point
                let nx = ax.clamp(b.x, b.x + w) - ax;
                let ny = ay.clamp(b.y, b.y + h) - ay;
                let distance = nx.hypot(ny);
                if best.is_some_and(|(d, _)| d <= distance) || self.cover(&b).0 > 0.0 {
                    continue;
                }
                best = Some((distance, b));
            }
        }
        best.map(|(_, b)| b)
    }

    pub(super) fn place(&mut self, out: &mut Vec<Item>, label: Label, sizes: &Sizes) {
        let s = sizes.text;
        let pad = f64::from(2 * s);
        let w = sizes.text_w(&label.text, s) + 2.0 * pad;
        // room above the capitals, and below for the descenders and a little more
        let h = pad + sizes.char_h(s) + sizes.char_depth(s) + f64::from(s);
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
        let candidates = spots.iter().enumerate().map(|(i, &(x, y))| (i, Bounds { x, y, w, h }));
        let candidates: Vec<(usize, Bounds)> = candidates.filter(|(_, b)| self.inside(b)).collect();
        let free = candidates.iter().find(|(_, b)| self.cover(b).0 <= 0.0).copied();
        let chosen = free.or_else(|| self.nearest_free(label.anchor, w, h).map(|b| (near, b))).or_else(|| {
            // Nothing is free: the spot that covers no label and the least of the markers.
            let mut clear: Vec<(f64, usize, Bounds)> = candidates
                .iter()
                .filter_map(|&(i, b)| {
                    let (cover, on_a_label) = self.cover(&b);
                    (!on_a_label).then_some((cover, i, b))
                })
                .collect();
            clear.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            clear.first().map(|&(_, i, b)| (i, b))
        });
        let Some((index, b)) = chosen else {
            self.left_out += 1;
            return;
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
        self.placed.push(b);
    }
}
