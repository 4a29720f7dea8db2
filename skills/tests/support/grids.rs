//! Hand-drawn occupancy grids for the planners' tests and benches: empty grids, walled
//! rooms, and a station-sized hall (40 × 25 m at 5 cm). The benches include this file by
//! path, so it uses nothing but the crate.

use arbor_skills::motion::costmap::StaticGrid;

/// Metres per cell.
pub const RES: f64 = 0.05;

/// An empty grid of `w × h` metres.
pub fn grid(w: f64, h: f64) -> StaticGrid {
    let (width, height) = ((w / RES).round() as usize, (h / RES).round() as usize);
    StaticGrid { width, height, resolution: RES, cells: vec![false; width * height] }
}

/// Marks every cell whose centre lies in the rectangle `[x0, x1] × [y0, y1]` (metres).
pub fn fill(g: &mut StaticGrid, x0: f64, y0: f64, x1: f64, y1: f64) {
    let c0 = (x0 / RES).floor().max(0.0) as usize;
    let r0 = (y0 / RES).floor().max(0.0) as usize;
    let c1 = ((x1 / RES).ceil().max(0.0) as usize).min(g.width);
    let r1 = ((y1 / RES).ceil().max(0.0) as usize).min(g.height);
    for row in r0..r1 {
        for col in c0..c1 {
            let (x, y) = ((col as f64 + 0.5) * RES, (row as f64 + 0.5) * RES);
            if x >= x0 && x <= x1 && y >= y0 && y <= y1 {
                g.cells[row * g.width + col] = true;
            }
        }
    }
}

/// A room with a one-cell wall all round.
pub fn room(w: f64, h: f64) -> StaticGrid {
    let mut g = grid(w, h);
    fill(&mut g, 0.0, 0.0, w, RES);
    fill(&mut g, 0.0, h - RES, w, h);
    fill(&mut g, 0.0, 0.0, RES, h);
    fill(&mut g, w - RES, 0.0, w, h);
    g
}

/// Width and height of [`station`], metres.
pub const STATION: (f64, f64) = (40.0, 25.0);

/// A station: outer walls; a west block of rooms (toilets, an office) behind walls with
/// doors; a hall with pillars and rows of tables; an east wall with one door to the
/// platforms.
pub fn station() -> StaticGrid {
    let (w, h) = STATION;
    let mut g = grid(w, h);
    let t = 0.2; // wall thickness
    fill(&mut g, 0.0, 0.0, w, t);
    fill(&mut g, 0.0, h - t, w, h);
    fill(&mut g, 0.0, 0.0, t, h);
    fill(&mut g, w - t, 0.0, w, h);
    // West block: a wall at x = 10 with two 1.2 m doors, split by a wall at y = 12.5 with one.
    fill(&mut g, 10.0, 0.0, 10.0 + t, 4.0);
    fill(&mut g, 10.0, 5.2, 10.0 + t, 19.0);
    fill(&mut g, 10.0, 20.2, 10.0 + t, h);
    fill(&mut g, 0.0, 12.5, 4.0, 12.5 + t);
    fill(&mut g, 5.2, 12.5, 10.0, 12.5 + t);
    // East wall at x = 30 with one door near the bottom, so a trip to the north-east has to
    // come down to it and back up.
    fill(&mut g, 30.0, 3.2, 30.0 + t, h);
    // Pillars every 5 m in the hall.
    for i in 0..3 {
        for j in 0..4 {
            let (x, y) = (14.0 + 5.0 * i as f64, 3.5 + 5.5 * j as f64);
            fill(&mut g, x, y, x + 0.5, y + 0.5);
        }
    }
    // Rows of tables.
    for i in 0..4 {
        for j in 0..3 {
            let (x, y) = (16.0 + 3.0 * i as f64, 6.0 + 6.0 * j as f64);
            fill(&mut g, x, y, x + 1.2, y + 0.8);
        }
    }
    // Benches on the platform side.
    for j in 0..4 {
        let y = 5.0 + 5.0 * j as f64;
        fill(&mut g, 34.0, y, 36.0, y + 0.5);
    }
    g
}
