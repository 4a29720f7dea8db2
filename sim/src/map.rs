//! The static map in plain geometry: wall pieces, boxes and circles, with the distance,
//! line-of-sight and occupancy queries people, sensors and planners need.
//!
//! Rapier holds the same shapes for collisions; these queries are answered here because
//! they run for every person against every wall each step, and a closed-form distance is
//! cheaper than a shape query.

use crate::geometry::{closest_on_segment, Point2, Vector2};
use crate::scenario::{Scenario, Shape};
use nalgebra::Point3;

/// Height of walls, metres (for the depth grid).
pub const WALL_HEIGHT: f64 = 2.5;
/// Default height of obstacles, metres: furniture and counters.
pub const OBSTACLE_HEIGHT: f64 = 0.8;

#[derive(Clone, Copy, Debug)]
struct Piece {
    a: Point2<f64>,
    b: Point2<f64>,
    half_thickness: f64,
    height: f64,
}

#[derive(Clone, Copy, Debug)]
struct Circle {
    center: Point2<f64>,
    radius: f64,
    height: f64,
}

#[derive(Clone, Copy, Debug)]
struct Rect {
    center: Point2<f64>,
    half: Vector2<f64>,
    angle: f64,
    height: f64,
}

impl Rect {
    fn contains(&self, p: Point2<f64>) -> bool {
        let d = p - self.center;
        let (s, c) = self.angle.sin_cos();
        let local = Vector2::new(c * d.x + s * d.y, -s * d.x + c * d.y);
        local.x.abs() <= self.half.x && local.y.abs() <= self.half.y
    }
}

/// Walls and obstacles as straight pieces (boxes become their four sides) and circles.
#[derive(Clone, Debug)]
pub struct StaticMap {
    pieces: Vec<Piece>,
    circles: Vec<Circle>,
    /// Boxes kept whole for inside tests.
    boxes: Vec<Rect>,
    size: Vector2<f64>,
}

/// The nearest static surface to a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nearest {
    /// Metres from the point to the surface; negative inside.
    pub distance: f64,
    /// Unit vector from the surface towards the point.
    pub away: Vector2<f64>,
}

impl StaticMap {
    pub fn new(scenario: &Scenario) -> StaticMap {
        let mut pieces = Vec::new();
        for wall in &scenario.walls {
            for (a, b) in wall.segments() {
                pieces.push(Piece { a, b, half_thickness: wall.thickness / 2.0, height: WALL_HEIGHT });
            }
        }
        // The map's edge is a wall too: nothing leaves the map, and sensors see the edge.
        let (w, h) = (scenario.size.x, scenario.size.y);
        let corners = [Point2::new(0.0, 0.0), Point2::new(w, 0.0), Point2::new(w, h), Point2::new(0.0, h)];
        for i in 0..4 {
            pieces.push(Piece { a: corners[i], b: corners[(i + 1) % 4], half_thickness: 0.0, height: WALL_HEIGHT });
        }
        let mut circles = Vec::new();
        let mut boxes = Vec::new();
        for obstacle in &scenario.obstacles {
            match obstacle.shape {
                Shape::Box { center, half_extents, angle } => {
                    let (s, c) = angle.sin_cos();
                    let corner = |x: f64, y: f64| {
                        let l = Vector2::new(x * half_extents.x, y * half_extents.y);
                        center + Vector2::new(c * l.x - s * l.y, s * l.x + c * l.y)
                    };
                    let corners = [corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)];
                    for i in 0..4 {
                        pieces.push(Piece {
                            a: corners[i],
                            b: corners[(i + 1) % 4],
                            half_thickness: 0.0,
                            height: obstacle.height,
                        });
                    }
                    boxes.push(Rect { center, half: half_extents, angle, height: obstacle.height });
                }
                Shape::Circle { center, radius } => circles.push(Circle { center, radius, height: obstacle.height }),
            }
        }
        StaticMap { pieces, circles, boxes, size: scenario.size }
    }

    /// The map's width and height, metres.
    pub fn size(&self) -> Vector2<f64> {
        self.size
    }

    fn inside_box(&self, p: Point2<f64>) -> bool {
        self.boxes.iter().any(|b| b.contains(p))
    }

    /// The nearest wall or obstacle surface, if there is any static thing at all.
    pub fn nearest(&self, p: Point2<f64>) -> Option<Nearest> {
        let mut best: Option<Nearest> = None;
        let mut consider = |distance: f64, away: Vector2<f64>| {
            if best.is_none_or(|b| distance < b.distance) {
                best = Some(Nearest { distance, away });
            }
        };
        for piece in &self.pieces {
            let q = closest_on_segment(p, piece.a, piece.b);
            let d = p - q;
            let n = d.norm();
            let away = if n > 1e-9 { d / n } else { perpendicular(piece.b - piece.a) };
            consider(n - piece.half_thickness, away);
        }
        for circle in &self.circles {
            let d = p - circle.center;
            let n = d.norm();
            let away = if n > 1e-9 { d / n } else { Vector2::new(1.0, 0.0) };
            consider(n - circle.radius, away);
        }
        if let Some(b) = best.as_mut() {
            if self.inside_box(p) {
                b.distance = -b.distance.abs();
                b.away = -b.away;
            }
        }
        best
    }

    /// Calls `f(distance, away)` for every wall piece and obstacle side within `within`
    /// metres of `p`: corners need both walls, not only the nearest.
    pub fn for_each_near(&self, p: Point2<f64>, within: f64, mut f: impl FnMut(f64, Vector2<f64>)) {
        for piece in &self.pieces {
            let q = closest_on_segment(p, piece.a, piece.b);
            let d = p - q;
            let n = d.norm();
            let distance = n - piece.half_thickness;
            if distance < within {
                let away = if n > 1e-9 { d / n } else { perpendicular(piece.b - piece.a) };
                f(distance, away);
            }
        }
        for circle in &self.circles {
            let d = p - circle.center;
            let n = d.norm();
            let distance = n - circle.radius;
            if distance < within {
                f(distance, if n > 1e-9 { d / n } else { Vector2::new(1.0, 0.0) });
            }
        }
    }

    /// Whether a disc of `radius` at `p` overlaps a wall or obstacle, or leaves the map.
    pub fn blocked(&self, p: Point2<f64>, radius: f64) -> bool {
        if p.x < radius || p.y < radius || p.x > self.size.x - radius || p.y > self.size.y - radius {
            return true;
        }
        self.nearest(p).is_some_and(|n| n.distance < radius)
    }

    /// Whether a disc of `radius` can slide from `a` to `b` without overlapping a wall or
    /// obstacle, tested every 5 cm: the cheap check before planning a way round.
    pub fn segment_clear(&self, a: Point2<f64>, b: Point2<f64>, radius: f64) -> bool {
        let length = (b - a).norm();
        if !length.is_finite() {
            return false;
        }
        let samples = ((length / 0.05).ceil() as usize).clamp(1, 100_000);
        (0..=samples).all(|k| {
            let p = a + (b - a) * (k as f64 / samples as f64);
            self.nearest(p).is_none_or(|n| n.distance >= radius)
        })
    }

    /// Whether nothing static blocks the straight line between two points in space (x, y on
    /// the floor, z up): a sight line passes over what is lower than it where it crosses.
    pub fn sight_clear(&self, a: Point3<f64>, b: Point3<f64>) -> bool {
        let (a2, b2) = (Point2::new(a.x, a.y), Point2::new(b.x, b.y));
        let ab = b2 - a2;
        let height_at = |t: f64| a.z + t * (b.z - a.z);
        for piece in &self.pieces {
            if let Some(t) = crossing(a2, ab, piece.a, piece.b - piece.a) {
                if height_at(t) < piece.height {
                    return false;
                }
            }
        }
        for circle in &self.circles {
            let len2 = ab.norm_squared();
            let t = if len2 > 1e-12 { ((circle.center - a2).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
            if (a2 + ab * t - circle.center).norm() < circle.radius && height_at(t) < circle.height {
                return false;
            }
        }
        true
    }

    /// The height of what stands at `p` (0 for the floor).
    pub fn height_at(&self, p: Point2<f64>) -> f64 {
        let mut height: f64 = 0.0;
        for rect in &self.boxes {
            if rect.contains(p) {
                height = height.max(rect.height);
            }
        }
        for circle in &self.circles {
            if (p - circle.center).norm() <= circle.radius {
                height = height.max(circle.height);
            }
        }
        for piece in &self.pieces {
            if piece.half_thickness > 0.0 {
                let q = closest_on_segment(p, piece.a, piece.b);
                if (p - q).norm() <= piece.half_thickness {
                    height = height.max(piece.height);
                }
            }
        }
        height
    }
}

fn perpendicular(v: Vector2<f64>) -> Vector2<f64> {
    let n = Vector2::new(-v.y, v.x);
    let len = n.norm();
    if len > 1e-12 {
        n / len
    } else {
        Vector2::new(1.0, 0.0)
    }
}

fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Where, as `t`, segment `p + t·r` crosses segment `q + u·s` (both parameters in 0..1).
fn crossing(p: Point2<f64>, r: Vector2<f64>, q: Point2<f64>, s: Vector2<f64>) -> Option<f64> {
    let denom = cross(r, s);
    if denom.abs() < 1e-12 {
        return None;
    }
    let qp = q - p;
    let t = cross(qp, s) / denom;
    let u = cross(qp, r) / denom;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then_some(t)
}

/// A grid of the static map for planners: a cell is occupied when a wall or obstacle
/// covers its centre or comes within half a cell of it.
#[derive(Clone, Debug, PartialEq)]
pub struct OccupancyGrid {
    /// Metres per cell.
    pub resolution: f64,
    pub width: usize,
    pub height: usize,
    /// Row-major from the map's origin (row 0 is y = 0): true = occupied.
    pub cells: Vec<bool>,
}

/// The most cells an occupancy grid may have (50 million: 50 MB).
pub const MAX_GRID_CELLS: usize = 50_000_000;

/// Why an occupancy grid cannot be made.
#[derive(Clone, Debug, PartialEq)]
pub enum GridError {
    /// The resolution is not a positive number.
    BadResolution(f64),
    /// The map at this resolution needs more than `MAX_GRID_CELLS` cells.
    TooManyCells { width: usize, height: usize },
}

impl std::fmt::Display for GridError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GridError::BadResolution(r) => write!(f, "an occupancy grid needs a positive resolution, not {r}"),
            GridError::TooManyCells { width, height } => write!(
                f,
                "an occupancy grid of {width} × {height} cells is too large (at most {MAX_GRID_CELLS}); use a coarser resolution"
            ),
        }
    }
}

impl std::error::Error for GridError {}

impl OccupancyGrid {
    /// Rasterises the map at `resolution` metres per cell (cells outside the map are
    /// occupied). A cell is occupied when a wall or obstacle comes within half its diagonal
    /// of its centre, so no diagonal gap between two occupied cells lets a path through.
    pub fn new(map: &StaticMap, resolution: f64) -> Result<OccupancyGrid, GridError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(GridError::BadResolution(resolution));
        }
        let side = |length: f64| ((length / resolution).ceil().max(1.0)).min(usize::MAX as f64) as usize;
        let (width, height) = (side(map.size.x), side(map.size.y));
        let count = width.checked_mul(height).filter(|&n| n <= MAX_GRID_CELLS);
        let Some(count) = count else { return Err(GridError::TooManyCells { width, height }) };
        let reach = resolution * std::f64::consts::FRAC_1_SQRT_2;
        let mut cells = vec![false; count];
        for row in 0..height {
            for col in 0..width {
                let centre = Point2::new((col as f64 + 0.5) * resolution, (row as f64 + 0.5) * resolution);
                let outside = centre.x > map.size.x || centre.y > map.size.y;
                cells[row * width + col] = outside || map.nearest(centre).is_some_and(|n| n.distance <= reach);
            }
        }
        Ok(OccupancyGrid { resolution, width, height, cells })
    }

    /// Whether the cell holding world point `p` is occupied (outside the map counts).
    pub fn occupied_at(&self, p: Point2<f64>) -> bool {
        if p.x < 0.0 || p.y < 0.0 {
            return true;
        }
        let col = (p.x / self.resolution) as usize;
        let row = (p.y / self.resolution) as usize;
        if col >= self.width || row >= self.height {
            return true;
        }
        self.cells[row * self.width + col]
    }
}
