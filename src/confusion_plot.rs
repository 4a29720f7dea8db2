//! A confusion matrix as a picture: `arbor eval intention --plot FILE` (PNG or SVG).
//!
//! Rows are the true classes, columns the answers, numbered to keep the columns narrow; a
//! cell's shade is its share of the row (so the diagonal reads as recall) and it shows its
//! count. The last column is each class's recall, the last row its precision. Laid out with
//! the simulator's picture items, so that the PNG and the SVG are one picture and the text
//! is the same font as the run pictures'.

use sim::render::{text_height, text_width, Anchor, Item, Pen, Picture, Rgba};
use skills::confusion::Confusion;

const INK: Rgba = Rgba::hex(0x263238);
const MUTED: Rgba = Rgba::hex(0x78909C);
const RULE: Rgba = Rgba::hex(0xCFD8DC);
const WHITE: Rgba = Rgba::hex(0xFFFFFF);
/// The shade of a whole row: the colour-blind-safe blue of the run pictures' people.
const FULL: Rgba = Rgba::hex(0x0072B2);

/// Text scale (font pixels to picture pixels) and sizes, pixels.
const TEXT: u32 = 2;
const CELL: f64 = 64.0;
const MARGIN: f64 = 24.0;
const GAP: f64 = 10.0;

/// The matrix of `confusion` under `title`.
pub fn confusion_picture(confusion: &Confusion, title: &str) -> Picture {
    let n = confusion.labels.len();
    let line = f64::from(text_height(TEXT));
    let row_names: Vec<String> =
        confusion.labels.iter().enumerate().map(|(i, label)| format!("{} {label}", i + 1)).collect();
    let names_width = row_names.iter().map(|name| text_width(name, TEXT)).max().unwrap_or(0);
    let left = MARGIN + f64::from(names_width) + GAP;
    let top = MARGIN + 3.0 * line + 4.0 * GAP;
    // the matrix, then a column of recall and a row of precision
    let width = left + CELL * (n + 1) as f64 + GAP + MARGIN;
    let height = top + CELL * (n + 1) as f64 + GAP + line + MARGIN;
    let mut items = vec![
        text(MARGIN, MARGIN + line, title, INK, Anchor::Start),
        text(left + CELL * n as f64 / 2.0, MARGIN + 2.0 * line + 2.0 * GAP, "answer", MUTED, Anchor::Middle),
        text(MARGIN, top - GAP, "truth", MUTED, Anchor::Start),
        text(left + CELL * (n as f64 + 0.5), top - GAP, "recall", MUTED, Anchor::Middle),
    ];
    for (column, _) in confusion.labels.iter().enumerate() {
        let x = left + CELL * (column as f64 + 0.5);
        items.push(text(x, top - GAP, &(column + 1).to_string(), MUTED, Anchor::Middle));
    }
    let middle = |cell: f64| cell + (CELL + line) / 2.0;
    for (row, counts) in confusion.counts.iter().enumerate() {
        let y = top + CELL * row as f64;
        items.push(text(left - GAP, middle(y), &row_names[row], INK, Anchor::End));
        let seen: usize = counts.iter().sum();
        for (column, &count) in counts.iter().enumerate() {
            let x = left + CELL * column as f64;
            let share = if seen == 0 { 0.0 } else { count as f64 / seen as f64 };
            items.push(Item::Rect { x, y, w: CELL, h: CELL, fill: Some(shade(share)), pen: Some(Pen::new(RULE, 1.0)) });
            if count > 0 {
                let ink = if share > 0.5 { WHITE } else { INK };
                items.push(text(x + CELL / 2.0, middle(y), &count.to_string(), ink, Anchor::Middle));
            }
        }
        let (precision, recall) = confusion.precision_recall(row);
        let x = left + CELL * n as f64 + GAP;
        items.push(text(x + CELL / 2.0, middle(y), &rate(recall), INK, Anchor::Middle));
        let y = top + CELL * n as f64 + GAP;
        items.push(text(left + CELL * (row as f64 + 0.5), middle(y), &rate(precision), INK, Anchor::Middle));
    }
    items.push(text(left - GAP, middle(top + CELL * n as f64 + GAP), "precision", MUTED, Anchor::End));
    Picture { width: width.ceil() as u32, height: height.ceil() as u32, background: WHITE, items }
}

fn text(x: f64, y: f64, text: &str, color: Rgba, anchor: Anchor) -> Item {
    Item::Text { x, y, text: text.to_string(), scale: TEXT, color, anchor }
}

/// White for none of the row, [`FULL`] for all of it.
fn shade(share: f64) -> Rgba {
    let mix = |from: u8, to: u8| (f64::from(from) + (f64::from(to) - f64::from(from)) * share).round() as u8;
    Rgba { r: mix(WHITE.r, FULL.r), g: mix(WHITE.g, FULL.g), b: mix(WHITE.b, FULL.b), a: 255 }
}

/// A rate with two decimals, or a dash when nothing was counted.
fn rate(value: Option<f64>) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{v:.2}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_count_and_rate_is_written_and_shades_follow_the_row_share() {
        let mut confusion = Confusion::new(vec!["left", "right"]);
        for _ in 0..3 {
            confusion.add(0, 0);
        }
        confusion.add(0, 1);
        confusion.add(1, 1);
        let picture = confusion_picture(&confusion, "two classes");
        let texts: Vec<&str> = picture
            .items
            .iter()
            .filter_map(|item| if let Item::Text { text, .. } = item { Some(text.as_str()) } else { None })
            .collect();
        for expected in ["two classes", "1 left", "2 right", "3", "1", "0.75", "1.00", "0.50"] {
            assert!(texts.contains(&expected), "{expected} missing from {texts:?}");
        }
        let fills: Vec<Rgba> = picture
            .items
            .iter()
            .filter_map(|item| if let Item::Rect { fill: Some(fill), .. } = item { Some(*fill) } else { None })
            .collect();
        // row by row: 3/4, 1/4, then 0, 1
        assert_eq!(fills, vec![shade(0.75), shade(0.25), shade(0.0), shade(1.0)]);
        assert_eq!(shade(0.0), WHITE);
        assert_eq!(shade(1.0), FULL);
    }
}
