//! The costmap: one `u8` cost per grid cell, on Nav2's scale.
//!
//! Two layers are kept apart so that people can move without redoing the expensive part:
//!
//! - the **static layer**, computed once in [`Costmap::new`]: obstacle cells are [`LETHAL`],
//!   cells where the robot's disc could touch an obstacle are [`INSCRIBED`], and beyond that
//!   the cost decays exponentially out to the inflation radius;
//! - the **social layer**, rewritten by [`Costmap::set_people`]: Hall-zone costs around each
//!   person, stretched in front of them and more so the faster they walk. Only the windows
//!   around the previous and the new people are touched.
//!
//! The combined cost of a cell is the larger of the two, except that social costs never
//! exceed [`MAX_NON_LETHAL`]: people move, so a person standing on the only route must make
//! it expensive, not impossible (the local planner deals with the body itself).
//!
//! Coordinates are metres with the origin at the corner of cell (0, 0); cell `(col, row)`
//! covers `[col·r, (col+1)·r) × [row·r, (row+1)·r)` and its centre is at `(col + ½)·r`,
//! matching `sim::map::OccupancyGrid` (row-major, row 0 at y = 0).

use std::fmt;

use nalgebra::Point2;

/// An obstacle cell.
pub const LETHAL: u8 = 254;
/// A free cell where the robot's disc, centred anywhere in the cell, could touch an obstacle.
pub const INSCRIBED: u8 = 253;
/// The highest cost a cell the robot may enter can have.
pub const MAX_NON_LETHAL: u8 = 252;

/// Whether a cost forbids the robot's centre from being in the cell.
pub fn is_lethal(cost: u8) -> bool {
    cost >= INSCRIBED
}

/// A static occupancy grid: row-major, `true` for an occupied cell, origin at (0, 0).
#[derive(Debug, Clone, PartialEq)]
pub struct StaticGrid {
    pub width: usize,
    pub height: usize,
    /// Metres per cell side.
    pub resolution: f64,
    /// `width × height` cells, row 0 first (at y = 0).
    pub cells: Vec<bool>,
}

/// Inflation around static obstacles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InflationConfig {
    /// The robot's radius, metres: closer than this to an obstacle is [`INSCRIBED`].
    pub robot_radius: f64,
    /// Beyond this distance from obstacles the static cost is zero, metres.
    pub inflation_radius: f64,
    /// How fast the cost decays beyond the robot radius, per metre (Nav2's
    /// `cost_scaling_factor`).
    pub cost_scaling_factor: f64,
}

impl Default for InflationConfig {
    fn default() -> Self {
        // The simulator's robot is 0.3 m in radius; a metre of inflation keeps it off walls
        // in a hall without closing 0.9 m doors.
        InflationConfig { robot_radius: 0.3, inflation_radius: 1.0, cost_scaling_factor: 5.0 }
    }
}

/// Social costs around people (Hall's zones, ../shared/REFERENCE.md E.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SocialConfig {
    /// Hall's intimate zone, metres from the person's centre.
    pub intimate_radius: f64,
    /// Hall's personal zone, metres from the person's centre.
    pub personal_radius: f64,
    /// The least cost anywhere in the intimate zone.
    pub intimate_cost: u8,
    /// The least cost anywhere in the personal zone.
    pub personal_cost: u8,
    /// The Gaussian's height at the person's centre.
    pub peak_cost: u8,
    /// The Gaussian's spread in front of a standing person, metres.
    pub sigma_front: f64,
    /// How much the front spread grows per m/s of walking speed, seconds.
    pub sigma_front_per_speed: f64,
    /// The spread behind the person, metres.
    pub sigma_back: f64,
    /// The spread to either side, metres.
    pub sigma_side: f64,
}

impl Default for SocialConfig {
    fn default() -> Self {
        SocialConfig {
            intimate_radius: 0.45,
            personal_radius: 1.2,
            intimate_cost: MAX_NON_LETHAL,
            personal_cost: 96,
            peak_cost: MAX_NON_LETHAL,
            // In front, the Gaussian is still ~100 at the personal-zone edge (more when walking,
            // where the person will be in a second); behind and to the sides it has mostly faded.
            sigma_front: 1.2,
            sigma_front_per_speed: 0.6,
            sigma_back: 0.5,
            sigma_side: 0.6,
        }
    }
}

/// Everything that shapes a costmap.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CostmapConfig {
    pub inflation: InflationConfig,
    pub social: SocialConfig,
}

/// A person as the social layer sees them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PersonCost {
    /// Position, metres.
    pub x: f64,
    pub y: f64,
    /// The way the person faces (or walks), radians from +x.
    pub heading: f64,
    /// Walking speed, m/s (≥ 0).
    pub speed: f64,
}

/// Why a costmap could not be built.
#[derive(Debug, Clone, PartialEq)]
pub enum CostmapError {
    /// `cells.len()` is not `width × height`.
    CellCount { expected: usize, found: usize },
    /// The resolution is not a positive number.
    BadResolution(f64),
    /// The grid has no cells, or more than a `u32` can index.
    BadSize { width: usize, height: usize },
    /// The robot radius is negative, or the inflation radius is below it, or not finite.
    BadInflation(InflationConfig),
}

impl fmt::Display for CostmapError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CostmapError::CellCount { expected, found } => {
                write!(f, "the grid has {found} cells but its size needs {expected}")
            }
            CostmapError::BadResolution(r) => write!(f, "a costmap needs a positive resolution, not {r}"),
            CostmapError::BadSize { width, height } => {
                write!(f, "a costmap of {width} × {height} cells is empty or too large")
            }
            CostmapError::BadInflation(c) => write!(
                f,
                "inflation needs 0 ≤ robot radius ≤ inflation radius and a finite scaling factor, not {} / {} / {}",
                c.robot_radius, c.inflation_radius, c.cost_scaling_factor
            ),
        }
    }
}

impl std::error::Error for CostmapError {}

/// A rectangle of cells, inclusive bounds.
#[derive(Debug, Clone, Copy)]
struct Window {
    col0: usize,
    row0: usize,
    col1: usize,
    row1: usize,
}

/// Static and social costs over a grid; see the module docs.
#[derive(Debug, Clone)]
pub struct Costmap {
    width: usize,
    height: usize,
    resolution: f64,
    config: CostmapConfig,
    static_cost: Vec<u8>,
    social: Vec<u8>,
    cost: Vec<u8>,
    /// The windows the social layer wrote last time, to clear on the next update.
    dirty: Vec<Window>,
}

impl Costmap {
    /// Builds the static layer; there are no people until [`Costmap::set_people`].
    pub fn new(grid: &StaticGrid, config: CostmapConfig) -> Result<Costmap, CostmapError> {
        let (width, height) = (grid.width, grid.height);
        let expected = width.checked_mul(height);
        if expected.is_none_or(|n| n == 0 || n > u32::MAX as usize) {
            return Err(CostmapError::BadSize { width, height });
        }
        let expected = width * height;
        if grid.cells.len() != expected {
            return Err(CostmapError::CellCount { expected, found: grid.cells.len() });
        }
        if !(grid.resolution.is_finite() && grid.resolution > 0.0) {
            return Err(CostmapError::BadResolution(grid.resolution));
        }
        let inf = config.inflation;
        let inflation_ok = inf.robot_radius >= 0.0
            && inf.inflation_radius >= inf.robot_radius
            && inf.inflation_radius.is_finite()
            && inf.cost_scaling_factor.is_finite();
        if !inflation_ok {
            return Err(CostmapError::BadInflation(inf));
        }
        let static_cost = inflate(grid, &inf);
        Ok(Costmap {
            width,
            height,
            resolution: grid.resolution,
            config,
            social: vec![0; expected],
            cost: static_cost.clone(),
            static_cost,
            dirty: Vec::new(),
        })
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    /// Metres per cell side.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    pub fn config(&self) -> &CostmapConfig {
        &self.config
    }

    /// The combined costs, row-major.
    pub fn costs(&self) -> &[u8] {
        &self.cost
    }

    /// The combined cost of a cell (`LETHAL` outside the grid).
    pub fn cost(&self, col: usize, row: usize) -> u8 {
        if col < self.width && row < self.height {
            self.cost[row * self.width + col]
        } else {
            LETHAL
        }
    }

    /// The static cost of a cell, without people (`LETHAL` outside the grid).
    pub fn static_cost(&self, col: usize, row: usize) -> u8 {
        if col < self.width && row < self.height {
            self.static_cost[row * self.width + col]
        } else {
            LETHAL
        }
    }

    /// The combined cost at a point, or `None` outside the grid.
    pub fn cost_at(&self, p: Point2<f64>) -> Option<u8> {
        self.cell_of(p).map(|(col, row)| self.cost[row * self.width + col])
    }

    /// The cell holding a point, or `None` outside the grid (or not finite).
    pub fn cell_of(&self, p: Point2<f64>) -> Option<(usize, usize)> {
        let (cx, cy) = (p.x / self.resolution, p.y / self.resolution);
        // The negated comparison also rejects NaN.
        if !(cx >= 0.0 && cy >= 0.0 && cx < self.width as f64 && cy < self.height as f64) {
            return None;
        }
        Some((cx as usize, cy as usize))
    }

    /// The centre of a cell, metres.
    pub fn centre(&self, col: usize, row: usize) -> Point2<f64> {
        Point2::new((col as f64 + 0.5) * self.resolution, (row as f64 + 0.5) * self.resolution)
    }

    /// The centre of the non-lethal cell nearest to `p` (Euclidean, between cell centres;
    /// ties go to the lower row, then column), or `None` if every cell is lethal or `p` is
    /// outside the grid. It does not ask whether the cell is reachable from anywhere.
    pub fn nearest_free(&self, p: Point2<f64>) -> Option<Point2<f64>> {
        let (col, row) = self.cell_of(p)?;
        let (col, row) = (col as isize, row as isize);
        let mut best: Option<(isize, usize)> = None; // (squared distance in cells, index)
        let max_ring = self.width.max(self.height) as isize;
        for ring in 0..=max_ring {
            // Every cell of this ring is at least `ring` cells away, so once the best is
            // closer than that, no later ring can beat it.
            if let Some((d2, _)) = best {
                if d2 < ring * ring {
                    break;
                }
            }
            for r in (row - ring)..=(row + ring) {
                if r < 0 || r >= self.height as isize {
                    continue;
                }
                let on_edge_row = r == row - ring || r == row + ring;
                let step = if on_edge_row || ring == 0 { 1 } else { 2 * ring };
                let mut c = col - ring;
                while c <= col + ring {
                    if c >= 0 && c < self.width as isize {
                        let idx = r as usize * self.width + c as usize;
                        if !is_lethal(self.cost[idx]) {
                            let d2 = (r - row) * (r - row) + (c - col) * (c - col);
                            if best.is_none_or(|(bd, bi)| (d2, idx) < (bd, bi)) {
                                best = Some((d2, idx));
                            }
                        }
                    }
                    c += step.max(1);
                }
            }
        }
        best.map(|(_, idx)| self.centre(idx % self.width, idx / self.width))
    }

    /// Replaces the people in the social layer. Only cells near the previous and the new
    /// people are touched, so this is cheap however large the map.
    pub fn set_people(&mut self, people: &[PersonCost]) {
        for w in std::mem::take(&mut self.dirty) {
            for row in w.row0..=w.row1 {
                let span = row * self.width + w.col0..=row * self.width + w.col1;
                self.social[span.clone()].fill(0);
                self.cost[span.clone()].copy_from_slice(&self.static_cost[span]);
            }
        }
        for person in people {
            if let Some(w) = self.stamp_person(person) {
                self.dirty.push(w);
            }
        }
        // Combine after all stamps so that overlapping people are all seen.
        for w in &self.dirty {
            for row in w.row0..=w.row1 {
                for idx in row * self.width + w.col0..=row * self.width + w.col1 {
                    let s = self.static_cost[idx];
                    self.cost[idx] = if is_lethal(s) { s } else { s.max(self.social[idx]) };
                }
            }
        }
    }

    /// Writes one person's costs into the social layer (max with what is there) and returns
    /// the window written, or `None` if it misses the grid or the person is not finite.
    fn stamp_person(&mut self, person: &PersonCost) -> Option<Window> {
        let sc = self.config.social;
        if !(person.x.is_finite() && person.y.is_finite() && person.heading.is_finite() && person.speed.is_finite()) {
            return None;
        }
        let speed = person.speed.max(0.0);
        let sigma_front = (sc.sigma_front + sc.sigma_front_per_speed * speed).max(1e-3);
        let sigma_back = sc.sigma_back.max(1e-3);
        let sigma_side = sc.sigma_side.max(1e-3);
        // Beyond this many sigmas the Gaussian is below one cost unit.
        let reach = (2.0 * f64::from(sc.peak_cost.max(1)).ln()).sqrt();
        let zone = sc.personal_radius.max(sc.intimate_radius).max(0.0);
        let front = (sigma_front * reach).max(zone);
        let back = (sigma_back * reach).max(zone);
        let side = (sigma_side * reach).max(zone);
        let (sin, cos) = person.heading.sin_cos();
        // The bounding box of the person-frame rectangle [-back, front] × [-side, side].
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for (a, s) in [(front, side), (front, -side), (-back, side), (-back, -side)] {
            let (x, y) = (person.x + a * cos - s * sin, person.y + a * sin + s * cos);
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        let r = self.resolution;
        let clamp_col = |x: f64| (x / r).floor().clamp(0.0, (self.width - 1) as f64) as usize;
        let clamp_row = |y: f64| (y / r).floor().clamp(0.0, (self.height - 1) as f64) as usize;
        if x1 < 0.0 || y1 < 0.0 || x0 >= self.width as f64 * r || y0 >= self.height as f64 * r {
            return None;
        }
        let w = Window { col0: clamp_col(x0), col1: clamp_col(x1), row0: clamp_row(y0), row1: clamp_row(y1) };
        let peak = f64::from(sc.peak_cost.min(MAX_NON_LETHAL));
        let fade = peak.max(1.0).ln();
        let (intimate2, personal2) = (sc.intimate_radius.powi(2), sc.personal_radius.powi(2));
        let (k_front, k_back, k_side) = (0.5 / sigma_front.powi(2), 0.5 / sigma_back.powi(2), 0.5 / sigma_side.powi(2));
        for row in w.row0..=w.row1 {
            let dy = (row as f64 + 0.5) * r - person.y;
            for col in w.col0..=w.col1 {
                let dx = (col as f64 + 0.5) * r - person.x;
                let along = dx * cos + dy * sin;
                let across = -dx * sin + dy * cos;
                let k_along = if along >= 0.0 { k_front } else { k_back };
                let exponent = along * along * k_along + across * across * k_side;
                // Most of the window is where the Gaussian has faded below one unit; skip the exp.
                let gauss = if exponent < fade { peak * (-exponent).exp() } else { 0.0 };
                let d2 = dx * dx + dy * dy;
                let floor = if d2 < intimate2 {
                    sc.intimate_cost
                } else if d2 < personal2 {
                    sc.personal_cost
                } else {
                    0
                };
                let c = (gauss as u8).max(floor).min(MAX_NON_LETHAL);
                let idx = row * self.width + col;
                self.social[idx] = self.social[idx].max(c);
            }
        }
        Some(w)
    }
}

/// The static layer: obstacles, the inscribed band and the decaying inflation.
fn inflate(grid: &StaticGrid, inf: &InflationConfig) -> Vec<u8> {
    let (width, height, res) = (grid.width, grid.height, grid.resolution);
    let mut cost = vec![0u8; width * height];
    // Distances are from a cell's centre to the nearest point of an obstacle cell's square.
    // A point anywhere in the cell is at most half a diagonal from the centre, so widening
    // the inscribed band by that much makes "the cell is not lethal" mean "the robot's disc,
    // centred anywhere in this cell, does not touch an obstacle" — the property the planner
    // and the smoother rely on.
    let inscribed = inf.robot_radius + res * std::f64::consts::FRAC_1_SQRT_2;
    let reach = inf.inflation_radius.max(inscribed);
    let span = (reach / res).ceil() as isize + 1;
    let mut kernel: Vec<(isize, isize, u8)> = Vec::new();
    for dy in -span..=span {
        for dx in -span..=span {
            let gx = (dx.abs() as f64 - 0.5).max(0.0);
            let gy = (dy.abs() as f64 - 0.5).max(0.0);
            let d = (gx * gx + gy * gy).sqrt() * res;
            let c = if d < inscribed {
                INSCRIBED
            } else if d <= inf.inflation_radius {
                let decayed = f64::from(MAX_NON_LETHAL) * (-inf.cost_scaling_factor * (d - inscribed)).exp();
                decayed.clamp(0.0, f64::from(MAX_NON_LETHAL)) as u8
            } else {
                0
            };
            if c > 0 {
                kernel.push((dx, dy, c));
            }
        }
    }
    let occupied = |col: isize, row: isize| {
        col >= 0 && row >= 0 && (col as usize) < width && (row as usize) < height && {
            grid.cells[row as usize * width + col as usize]
        }
    };
    for row in 0..height {
        for col in 0..width {
            if !grid.cells[row * width + col] {
                continue;
            }
            let (c, r) = (col as isize, row as isize);
            // The nearest obstacle cell to any free cell has a free 4-neighbour (stepping from
            // a buried cell towards the free one gets strictly closer), so only the boundary
            // needs stamping.
            let boundary = !(occupied(c - 1, r) && occupied(c + 1, r) && occupied(c, r - 1) && occupied(c, r + 1));
            if !boundary {
                continue;
            }
            for &(dx, dy, k) in &kernel {
                let (x, y) = (c + dx, r + dy);
                if x >= 0 && y >= 0 && (x as usize) < width && (y as usize) < height {
                    let idx = y as usize * width + x as usize;
                    if cost[idx] < k {
                        cost[idx] = k;
                    }
                }
            }
        }
    }
    for (c, &occ) in cost.iter_mut().zip(&grid.cells) {
        if occ {
            *c = LETHAL;
        }
    }
    cost
}
