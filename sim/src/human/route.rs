//! Routes for people: where to walk so that a goal behind a table or round a corner is
//! reached instead of pushed against.
//!
//! The social-force walk heads straight for its goal and knows nothing of what lies beyond
//! the nearest wall. A `Router` holds a coarse grid of where a disc of one person's size
//! can stand, built once per world and radius; `route` answers with a few waypoints:
//!
//! 1. the straight segment, when it is clear for the disc (most routes in open rooms);
//! 2. otherwise A* on the grid: 8-connected, no corner cutting, the octile distance and
//!    landmark distances (ALT) as its heuristic;
//! 3. then line-of-sight shortcutting, so the route turns only where something is in the way.
//!
//! Segment tests are rigorous. Each cell stores the clearance of its centre, and as the
//! distance to the nearest surface changes by at most the distance moved, a cell with
//! enough spare clearance clears any segment through it without looking at the map again.
//! Near surfaces, each nearby surface's distance is convex, so the plane through its value
//! and slope at the cell centre lies below it: beside a flat wall that settles it exactly.
//! What is left (passing a corner closely) is swept against `StaticMap::nearest`, but only
//! for the straight check, for segments from `from` or to `to`, and in a last pass over
//! the few waypoints shortcutting leaves; between grid points it counts as blocked, and
//! the next grid point serves instead. A route keeps the body clear to within 1 cm
//! (`TOLERANCE`) only where an end is already that close to something; elsewhere fully.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::geometry::{closest_on_segment, Point2, Vector2};
use crate::map::StaticMap;

/// Grid cell size, metres: fine enough for a door 0.7 m wide to hold a row of centres a
/// 0.3 m person fits through, coarse enough that a 40 × 25 m world is 25,000 cells.
pub const CELL: f64 = 0.2;
/// Room a person keeps from walls and furniture where they can, metres: a cell is roomy
/// when a disc of `radius + MARGIN` at its centre is clear, and tight (passable at a
/// higher cost) when only the body itself fits.
pub const MARGIN: f64 = 0.1;
/// Shortcuts keep at least this much room where the grid route had it, metres: less than
/// `MARGIN`, as a straight line needs less room than the grid's zig-zags.
const PASS_MARGIN: f64 = 0.05;
/// Segment tests guarantee the clearance they are asked for less this, metres; it lets a
/// sweep along a wall at exactly the required distance advance instead of stalling.
const TOLERANCE: f64 = 0.01;
/// Stored clearances are lowered by this, metres, against f32 rounding.
const ROUNDING: f64 = 1e-4;
/// A step costs half its length times the sum of its two cells' factors: 1 for a roomy
/// cell, this for a tight one, so routes squeeze through doors and gaps only when going
/// round is much longer. Both ends count alike, so a step costs the same both ways, which
/// the landmark heuristic needs.
const TIGHT_FACTOR: u64 = 3;
/// Straight and diagonal steps between roomy cells, in thousandths of a cell: integers,
/// so the search and its tie-breaking are exact.
const STRAIGHT: u64 = 1000;
const DIAGONAL: u64 = 1414;
/// Shortcutting keeps looking this many grid points past the first one it cannot see, as
/// the grid's staircases hide a point that a slightly further one does not.
const LOOKAHEAD: usize = 6;
/// Exact clearance queries (`StaticMap::nearest`) one route may make; past it, segments
/// the grid cannot prove clear count as blocked (the route gets more corners).
const EXACT_BUDGET: u32 = 2000;
/// How far from a start or goal the grid cell it joins may be, metres.
const HOP_SEARCH: f64 = 1.0;
/// Grids larger than this many cells (200 × 200 m at `CELL`) are coarsened, so a huge
/// world cannot exhaust memory and costs stay well inside their integer types.
const MAX_CELLS: f64 = 1_048_576.0;
/// Landmarks for the heuristic, and the most landmark distances stored in all (16 MB).
const LANDMARKS: usize = 8;
const LANDMARK_ENTRIES: usize = 1 << 22;

/// The eight grid moves in a fixed order (the search's expansion order), each with half
/// its cost between roomy cells.
const MOVES: [(i64, i64, u64); 8] = [
    (1, 0, STRAIGHT / 2),
    (0, 1, STRAIGHT / 2),
    (-1, 0, STRAIGHT / 2),
    (0, -1, STRAIGHT / 2),
    (1, 1, DIAGONAL / 2),
    (-1, 1, DIAGONAL / 2),
    (-1, -1, DIAGONAL / 2),
    (1, -1, DIAGONAL / 2),
];

/// A coarse grid of where a person of a given radius can stand, built once per world and
/// radius.
#[derive(Clone, Debug)]
pub struct Router {
    /// Metres per cell (`CELL` unless the world is huge).
    cell: f64,
    width: usize,
    height: usize,
    /// The body radius, metres (never negative).
    body: f64,
    /// `body + MARGIN`.
    comfort: f64,
    /// The map's size; outside `[0, w] × [0, h]` is blocked.
    size: Vector2<f64>,
    /// Row-major (row 0 at y = 0): clearance of each cell centre, metres, rounded down.
    clearance: Vec<f32>,
    /// For each cell, `near[near_start[i]..near_start[i + 1]]` are the surfaces close
    /// enough to its centre to matter, as (distance, away.x, away.y) from
    /// `StaticMap::for_each_near`.
    near_start: Vec<u32>,
    near: Vec<[f32; 3]>,
    /// Row-major: bit k set when `MOVES[k]` is allowed from the cell (on the grid, onto a
    /// passable cell, not cutting an impassable corner), so the search's inner loop is a
    /// mask test and an index offset.
    moves: Vec<u8>,
    /// Row-major: each passable cell's cost factor (1 roomy, `TIGHT_FACTOR` tight).
    factors: Vec<u8>,
    /// Row-major: connected region of each passable cell (1, 2, …), 0 when impassable. A
    /// goal in another region is unreachable, known before any search.
    region: Vec<u32>,
    /// Landmarks per cell, and each cell's step-cost distance to each landmark
    /// (`landmark_cost[i * landmarks + k]`, `u32::MAX` where unreachable). By the triangle
    /// inequality |d(L, goal) − d(L, n)| never exceeds the cost from n to the goal, and
    /// unlike the octile distance it knows that the way into a room is through its door.
    landmarks: usize,
    landmark_cost: Vec<u32>,
}

impl Router {
    /// Builds the grid for a person of `radius` metres (zero or negative: a point).
    pub fn new(map: &StaticMap, radius: f64) -> Router {
        let body = if radius > 0.0 { radius } else { 0.0 };
        let size = map.size();
        let valid = size.x.is_finite() && size.y.is_finite() && size.x > 0.0 && size.y > 0.0;
        let cell = if valid { CELL.max((size.x * size.y / MAX_CELLS).sqrt()) } else { CELL };
        let (width, height) = if valid {
            (((size.x / cell).ceil() as usize).max(1), ((size.y / cell).ceil() as usize).max(1))
        } else {
            (0, 0)
        };
        let n = width * height;
        let mut router = Router {
            cell,
            width,
            height,
            body,
            comfort: body + MARGIN,
            size,
            clearance: Vec::with_capacity(n),
            near_start: Vec::with_capacity(n + 1),
            near: Vec::new(),
            moves: vec![0; n],
            factors: vec![0; n],
            region: vec![0; n],
            landmarks: 0,
            landmark_cost: Vec::new(),
        };
        let half_diagonal = cell * std::f64::consts::FRAC_1_SQRT_2;
        // Segments never need more than `body + PASS_MARGIN`; a surface further than that
        // plus the half-diagonal from a centre cannot come too close to any point of its cell.
        let reach = body + PASS_MARGIN + half_diagonal + 1e-3;
        router.near_start.push(0);
        for row in 0..height {
            for col in 0..width {
                let centre = router.centre(col, row);
                let c = router.clearance_at(map, centre);
                router.clearance.push((c - ROUNDING) as f32);
                // Only cells a segment could cross keeping the body clear need the list.
                if c >= 0.0 && c + half_diagonal >= body && c < reach {
                    map.for_each_near(centre, reach, |distance, away| {
                        router.near.push([(distance - ROUNDING) as f32, away.x as f32, away.y as f32]);
                    });
                }
                router.near_start.push(router.near.len() as u32);
            }
        }
        for index in 0..n {
            if router.passable(index) {
                let mut mask = 0;
                for (k, &(dx, dy, _)) in MOVES.iter().enumerate() {
                    if router.allowed(index, dx, dy) {
                        mask |= 1 << k;
                    }
                }
                router.moves[index] = mask;
                let roomy = f64::from(router.clearance[index]) >= router.comfort;
                router.factors[index] = if roomy { 1 } else { TIGHT_FACTOR as u8 };
            }
        }
        router.label_regions();
        router.place_landmarks();
        router
    }

    /// A route from `from` to `to` as waypoints: excluding `from`, ending exactly at `to`,
    /// or at the nearest passable cell centre when `to` is blocked for the disc. `None` when
    /// no route exists or a coordinate is not finite. `map` must be the map the router was
    /// built from.
    pub fn route(&self, map: &StaticMap, from: Point2<f64>, to: Point2<f64>) -> Option<Vec<Point2<f64>>> {
        if !(from.x.is_finite() && from.y.is_finite() && to.x.is_finite() && to.y.is_finite()) {
            return None;
        }
        if self.clearance.is_empty() {
            return None;
        }
        let mut budget = EXACT_BUDGET;
        let from_clear = self.clearance_at(map, from);
        let to_clear = self.clearance_at(map, to);
        let from_free = from_clear >= self.body;
        let to_free = to_clear >= self.body;
        if from_free && to_free {
            let need = self.requirement(from_clear.min(to_clear), from_clear.min(to_clear));
            if self.segment_clear(map, from, to, need, &mut budget) {
                return Some(vec![to]);
            }
        }

        // Join the grid: the nearest passable cell the endpoint can walk to in a straight
        // line; an endpoint inside something takes the nearest passable cell outright.
        let start = if from_free {
            let join = |router: &Router, index: usize, centre: Point2<f64>, budget: &mut u32| {
                let need = router.requirement(from_clear.min(f64::from(router.clearance[index])), from_clear);
                router.segment_clear(map, from, centre, need, budget)
            };
            self.nearest_cell(from, HOP_SEARCH, join, &mut budget)?
        } else {
            self.nearest_cell(from, f64::INFINITY, |_, _, _, _| true, &mut budget)?
        };
        let start_region = self.region[start];
        let goal = if to_free {
            let join = |router: &Router, index: usize, centre: Point2<f64>, budget: &mut u32| {
                let need = router.requirement(to_clear.min(f64::from(router.clearance[index])), to_clear);
                router.region[index] == start_region && router.segment_clear(map, centre, to, need, budget)
            };
            self.nearest_cell(to, HOP_SEARCH, join, &mut budget)?
        } else {
            self.nearest_cell(to, f64::INFINITY, |_, _, _, _| true, &mut budget)?
        };
        if self.region[goal] != start_region {
            return None;
        }

        let cells = self.search(start, goal)?;
        let mut points = Vec::with_capacity(cells.len() + 2);
        points.push((from, from_clear));
        for &index in &cells {
            points.push((self.centre(index % self.width, index / self.width), f64::from(self.clearance[index])));
        }
        if to_free {
            points.push((to, to_clear));
        }
        Some(self.shortcut(map, &points, from_free, to_free, &mut budget))
    }

    /// The body radius the router plans for, metres.
    pub fn radius(&self) -> f64 {
        self.body
    }

    /// The clearance a segment must keep, given the least clearance of the points it
    /// replaces and of its ends off the grid (`from`, `to`; infinite for none):
    /// `PASS_MARGIN` of room where the grid route had that much, and enough that the
    /// tests' `TOLERANCE` never takes it below the body, unless an end is itself that close.
    fn requirement(&self, least: f64, ends: f64) -> f64 {
        (self.body + PASS_MARGIN).min(least).max((self.body + TOLERANCE).min(ends))
    }

    /// Metres from `p` to the nearest wall, obstacle or map edge (negative inside).
    fn clearance_at(&self, map: &StaticMap, p: Point2<f64>) -> f64 {
        let edge = p.x.min(p.y).min(self.size.x - p.x).min(self.size.y - p.y);
        match map.nearest(p) {
            Some(nearest) => edge.min(nearest.distance),
            None => edge,
        }
    }

    fn centre(&self, col: usize, row: usize) -> Point2<f64> {
        Point2::new((col as f64 + 0.5) * self.cell, (row as f64 + 0.5) * self.cell)
    }

    fn passable(&self, index: usize) -> bool {
        f64::from(self.clearance[index]) >= self.body
    }

    fn factor(&self, index: usize) -> u64 {
        u64::from(self.factors[index])
    }

    /// Whether the move (`dx`, `dy`) from `index` stays on the grid, ends on a passable
    /// cell and, diagonally, does not cut the corner of an impassable one.
    fn allowed(&self, index: usize, dx: i64, dy: i64) -> bool {
        let (col, row) = ((index % self.width) as i64, (index / self.width) as i64);
        let (to_col, to_row) = (col + dx, row + dy);
        if to_col < 0 || to_row < 0 || to_col >= self.width as i64 || to_row >= self.height as i64 {
            return false;
        }
        let at = |c: i64, r: i64| r as usize * self.width + c as usize;
        self.passable(at(to_col, to_row)) && self.passable(at(to_col, row)) && self.passable(at(col, to_row))
    }

    /// The index offsets of `MOVES` on this grid.
    fn offsets(&self) -> [isize; 8] {
        let w = self.width as isize;
        MOVES.map(|(dx, dy, _)| dy as isize * w + dx as isize)
    }

    /// The allowed moves from `index`: (next cell, step cost).
    fn neighbours(&self, index: usize, offsets: &[isize; 8]) -> impl Iterator<Item = (usize, u64)> + '_ {
        let mask = self.moves[index];
        let here = self.factor(index);
        let offsets = *offsets;
        (0..8).filter(move |k| mask & (1 << k) != 0).map(move |k| {
            let next = index.wrapping_add_signed(offsets[k]);
            (next, MOVES[k].2 * (here + self.factor(next)))
        })
    }

    /// Flood-fills the passable cells into regions with the search's own moves.
    fn label_regions(&mut self) {
        let offsets = self.offsets();
        let mut next_label = 0u32;
        let mut stack = Vec::new();
        for seed in 0..self.region.len() {
            if self.region[seed] != 0 || !self.passable(seed) {
                continue;
            }
            next_label += 1;
            self.region[seed] = next_label;
            stack.push(seed);
            while let Some(index) = stack.pop() {
                let mask = self.moves[index];
                for (k, offset) in offsets.iter().enumerate() {
                    let next = index.wrapping_add_signed(*offset);
                    if mask & (1 << k) != 0 && self.region[next] == 0 {
                        self.region[next] = next_label;
                        stack.push(next);
                    }
                }
            }
        }
    }

    /// Step-cost distances from `source` to every cell (`u64::MAX` where unreachable).
    fn flood(&self, source: usize) -> Vec<u64> {
        let offsets = self.offsets();
        let mut cost = vec![u64::MAX; self.moves.len()];
        let mut open = BinaryHeap::new();
        cost[source] = 0;
        open.push(Reverse((0u64, source)));
        while let Some(Reverse((g, index))) = open.pop() {
            if g > cost[index] {
                continue;
            }
            for (next, step) in self.neighbours(index, &offsets) {
                if g + step < cost[next] {
                    cost[next] = g + step;
                    open.push(Reverse((g + step, next)));
                }
            }
        }
        cost
    }

    /// Spreads the landmarks over the largest region, each the cell furthest (by step
    /// cost) from those before it: far-flung landmarks sit behind rooms' doors and
    /// furniture, where they inform the heuristic most.
    fn place_landmarks(&mut self) {
        let n = self.moves.len();
        let count = LANDMARKS.min(LANDMARK_ENTRIES / n.max(1));
        let mut sizes: Vec<usize> = Vec::new();
        for &r in &self.region {
            if r > 0 {
                let r = r as usize;
                if sizes.len() < r {
                    sizes.resize(r, 0);
                }
                sizes[r - 1] += 1;
            }
        }
        // The largest region, the first of equals.
        let mut largest = None;
        for (i, &size) in sizes.iter().enumerate() {
            if largest.is_none_or(|(_, best)| size > best) {
                largest = Some((i, size));
            }
        }
        let Some((largest, _)) = largest else { return };
        let label = largest as u32 + 1;
        let furthest = |distance: &[u64]| {
            let mut best: Option<(u64, usize)> = None;
            for (i, &d) in distance.iter().enumerate() {
                if d != u64::MAX && best.is_none_or(|(bd, _)| d > bd) {
                    best = Some((d, i));
                }
            }
            best
        };
        let Some(seed) = self.region.iter().position(|&r| r == label) else { return };
        let Some((_, mut next)) = furthest(&self.flood(seed)) else { return };
        let mut costs = Vec::new();
        let mut nearest_landmark = vec![u64::MAX; n];
        for _ in 0..count {
            let distance = self.flood(next);
            for (near, &d) in nearest_landmark.iter_mut().zip(&distance) {
                *near = (*near).min(d);
            }
            costs.push(distance);
            match furthest(&nearest_landmark) {
                Some((d, i)) if d > 0 => next = i,
                Some(_) | None => break,
            }
        }
        self.landmarks = costs.len();
        self.landmark_cost = vec![u32::MAX; n * self.landmarks];
        for (k, distance) in costs.iter().enumerate() {
            for (i, &d) in distance.iter().enumerate() {
                // Too far for u32 (never at sensible sizes): left unknown, which only
                // weakens the heuristic.
                if d < u64::from(u32::MAX) {
                    self.landmark_cost[i * self.landmarks + k] = d as u32;
                }
            }
        }
    }

    /// The octile distance over (`dx`, `dy`) cells in step-cost units: the exact cost
    /// between roomy cells of an empty grid, and never more than any route's.
    fn octile(dx: usize, dy: usize) -> u64 {
        let (lo, hi) = if dx < dy { (dx as u64, dy as u64) } else { (dy as u64, dx as u64) };
        STRAIGHT * (hi - lo) + DIAGONAL * lo
    }

    /// A* from `start` to `goal` (same region), as cell indices from start to goal. Both
    /// heuristics are consistent, so is their maximum, and the first pop of a cell is final.
    fn search(&self, start: usize, goal: usize) -> Option<Vec<usize>> {
        let n = self.moves.len();
        let offsets = self.offsets();
        let k = self.landmarks;
        let (goal_col, goal_row) = (goal % self.width, goal / self.width);
        let goal_marks = &self.landmark_cost[goal * k..goal * k + k];
        let heuristic = |index: usize, col: usize, row: usize| {
            let octile = Router::octile(col.abs_diff(goal_col), row.abs_diff(goal_row));
            let marks = &self.landmark_cost[index * k..index * k + k];
            marks.iter().zip(goal_marks).fold(octile, |h, (&a, &b)| {
                if a == u32::MAX || b == u32::MAX {
                    h
                } else {
                    h.max(u64::from(a.abs_diff(b)))
                }
            })
        };
        // One u128 per open entry, ordered as (f, h, index): ties in f go to the smaller h
        // (the cell nearer the goal, so a front of equal cost does not fan out), then to
        // the smaller index. A fixed order, so routes replay. h stays below 2³² (landmark
        // costs are u32, and the octile distance across `MAX_CELLS` cells is ~10⁹).
        let key = |f: u64, h: u64, index: usize| (u128::from(f) << 64) | (u128::from(h) << 32) | index as u128;
        let mut cost = vec![u64::MAX; n];
        let mut parent = vec![u32::MAX; n];
        let mut open = BinaryHeap::new();
        cost[start] = 0;
        let h_start = heuristic(start, start % self.width, start / self.width);
        open.push(Reverse(key(h_start, h_start, start)));
        while let Some(Reverse(entry)) = open.pop() {
            let index = (entry as u32) as usize;
            let h = u64::from((entry >> 32) as u32);
            let g = (entry >> 64) as u64 - h;
            if g > cost[index] {
                continue;
            }
            if index == goal {
                let mut cells = vec![goal];
                let mut at = goal;
                while at != start {
                    at = parent[at] as usize;
                    cells.push(at);
                }
                cells.reverse();
                return Some(cells);
            }
            let (col, row) = (index % self.width, index / self.width);
            let (mask, here) = (self.moves[index], self.factor(index));
            for (bit, (&offset, &(dx, dy, half))) in offsets.iter().zip(&MOVES).enumerate() {
                if mask & (1 << bit) == 0 {
                    continue;
                }
                let next = index.wrapping_add_signed(offset);
                let g_next = g + half * (here + self.factor(next));
                if g_next < cost[next] {
                    cost[next] = g_next;
                    parent[next] = index as u32;
                    // The move is allowed, so the neighbour's column and row are on the grid.
                    let h_next =
                        heuristic(next, col.wrapping_add_signed(dx as isize), row.wrapping_add_signed(dy as isize));
                    open.push(Reverse(key(g_next + h_next, h_next, next)));
                }
            }
        }
        None
    }

    /// Line-of-sight shortcutting of the grid route `points` (each with its clearance):
    /// each waypoint is the furthest later point visible from the one before. The first
    /// point is `from`; when `first_free` is false it is inside something and its hop to
    /// the grid is kept as it is. The last is `to` when `last_exact`, else a cell centre.
    fn shortcut(
        &self,
        map: &StaticMap,
        points: &[(Point2<f64>, f64)],
        first_free: bool,
        last_exact: bool,
        budget: &mut u32,
    ) -> Vec<Point2<f64>> {
        // The clearance of point `i` if it is `from` or `to`, which are off the grid.
        let last = points.len() - 1;
        let end = |i: usize| if i == 0 || (last_exact && i == last) { points[i].1 } else { f64::INFINITY };
        // Indices into `points` of the route so far, from 0.
        let mut kept = vec![0];
        let mut anchor = 0;
        while anchor + 1 < points.len() {
            let mut best = anchor + 1;
            if anchor > 0 || first_free {
                let mut least = points[anchor].1.min(points[anchor + 1].1);
                let mut misses = 0;
                for (j, &(point, clearance)) in points.iter().enumerate().skip(anchor + 2) {
                    least = least.min(clearance);
                    // Between grid points (no end off the grid) a corner the grid cannot
                    // clear is left for the second pass: sweeping every candidate would
                    // cost far more.
                    let ends = end(anchor).min(end(j));
                    let mut none = 0;
                    let budget = if ends.is_finite() { &mut *budget } else { &mut none };
                    if self.segment_clear(map, points[anchor].0, point, self.requirement(least, ends), budget) {
                        best = j;
                        misses = 0;
                    } else {
                        misses += 1;
                        if misses > LOOKAHEAD {
                            break;
                        }
                    }
                }
            }
            kept.push(best);
            anchor = best;
        }
        // Second pass, over the few waypoints left: drop each one its neighbours see each
        // other past, sweeping what the grid could not settle (a door jamb passed closely).
        let mut i = 1;
        while i + 1 < kept.len() {
            let (before, after) = (kept[i - 1], kept[i + 1]);
            let skippable = before > 0 || first_free;
            let least = points[before..=after].iter().fold(f64::INFINITY, |least, p| least.min(p.1));
            let need = self.requirement(least, end(before).min(end(after)));
            if skippable && self.segment_clear(map, points[before].0, points[after].0, need, budget) {
                kept.remove(i);
            } else {
                i += 1;
            }
        }
        kept[1..].iter().map(|&i| points[i].0).collect()
    }

    /// The nearest passable cell to `p` within `within` metres that `accept` takes, closest
    /// centre first (ties to the smaller index). Searches square rings of cells outwards,
    /// stopping once a ring cannot hold anything nearer.
    fn nearest_cell(
        &self,
        p: Point2<f64>,
        within: f64,
        mut accept: impl FnMut(&Router, usize, Point2<f64>, &mut u32) -> bool,
        budget: &mut u32,
    ) -> Option<usize> {
        let col = ((p.x / self.cell).floor().max(0.0) as usize).min(self.width - 1);
        let row = ((p.y / self.cell).floor().max(0.0) as usize).min(self.height - 1);
        // A point off the grid searches from the nearest cell on it; every ring-k cell is
        // then at least (k - ½) cells minus that offset away.
        let on_grid = Point2::new(
            p.x.clamp(col as f64 * self.cell, (col + 1) as f64 * self.cell),
            p.y.clamp(row as f64 * self.cell, (row + 1) as f64 * self.cell),
        );
        let offset = (p - on_grid).norm();
        let mut best: Option<(f64, usize)> = None;
        let rings = self.width.max(self.height);
        for k in 0..=rings {
            let nearest_possible = (k as f64 - 0.5) * self.cell - offset;
            if nearest_possible > within || best.is_some_and(|(d, _)| nearest_possible > d) {
                break;
            }
            let (lo_col, hi_col) = (col as i64 - k as i64, col as i64 + k as i64);
            let (lo_row, hi_row) = (row as i64 - k as i64, row as i64 + k as i64);
            let mut consider = |c: i64, r: i64, best: &mut Option<(f64, usize)>| {
                if c < 0 || r < 0 || c >= self.width as i64 || r >= self.height as i64 {
                    return;
                }
                let index = r as usize * self.width + c as usize;
                if !self.passable(index) {
                    return;
                }
                let centre = self.centre(c as usize, r as usize);
                let d = (centre - p).norm();
                let better = best.is_none_or(|(bd, bi)| d < bd || (d == bd && index < bi));
                if d <= within && better && accept(self, index, centre, budget) {
                    *best = Some((d, index));
                }
            };
            if k == 0 {
                consider(col as i64, row as i64, &mut best);
                continue;
            }
            for c in lo_col.max(0)..=hi_col.min(self.width as i64 - 1) {
                consider(c, lo_row, &mut best);
                consider(c, hi_row, &mut best);
            }
            for r in (lo_row + 1).max(0)..=(hi_row - 1).min(self.height as i64 - 1) {
                consider(lo_col, r, &mut best);
                consider(hi_col, r, &mut best);
            }
        }
        best.map(|(_, index)| index)
    }

    /// Whether a disc keeping `need` metres of clearance (less `TOLERANCE`) can slide from
    /// `a` to `b`. A first walk uses the grid alone; only when it is unsure (and no piece
    /// is sure to be blocked) does a second walk sweep the unsure pieces, within `budget`.
    fn segment_clear(&self, map: &StaticMap, a: Point2<f64>, b: Point2<f64>, need: f64, budget: &mut u32) -> bool {
        match self.walk(map, a, b, need, None) {
            Verdict::Clear => true,
            Verdict::Blocked => false,
            Verdict::Unsure => *budget > 0 && self.walk(map, a, b, need, Some(budget)) == Verdict::Clear,
        }
    }

    /// Walks the cells the segment `a`–`b` crosses (Amanatides–Woo) and judges the piece in
    /// each; with `sweep`, unsure pieces are swept against the map.
    fn walk(&self, map: &StaticMap, a: Point2<f64>, b: Point2<f64>, need: f64, mut sweep: Option<&mut u32>) -> Verdict {
        let s = self.cell;
        let d = b - a;
        let mut col = (a.x / s).floor() as i64;
        let mut row = (a.y / s).floor() as i64;
        let end_col = (b.x / s).floor() as i64;
        let end_row = (b.y / s).floor() as i64;
        // Parameter t runs 0..1 along the segment; t_next_* is where it crosses the next
        // cell boundary on each axis, t_step_* how far apart those crossings are.
        let axis = |from: f64, delta: f64, cell: i64| -> (i64, f64, f64) {
            if delta > 0.0 {
                (1, ((cell + 1) as f64 * s - from) / delta, s / delta)
            } else if delta < 0.0 {
                (-1, (cell as f64 * s - from) / delta, -s / delta)
            } else {
                (0, f64::INFINITY, f64::INFINITY)
            }
        };
        let (step_col, mut t_next_col, t_step_col) = axis(a.x, d.x, col);
        let (step_row, mut t_next_row, t_step_row) = axis(a.y, d.y, row);
        // Rounding may add a crossing or two; a walk that never reaches t = 1 fails safe.
        let crossings = end_col.abs_diff(col) + end_row.abs_diff(row) + 4;
        let mut unsure = false;
        let mut t_in = 0.0;
        for _ in 0..crossings {
            let t_out = t_next_col.min(t_next_row).min(1.0);
            let (p, q) = (a + d * t_in, a + d * t_out);
            match self.judge(col, row, p, q, need) {
                Verdict::Clear => {}
                Verdict::Blocked => return Verdict::Blocked,
                Verdict::Unsure => match sweep.as_deref_mut() {
                    Some(budget) => {
                        if !self.sweep(map, p, q, need, budget) {
                            return Verdict::Blocked;
                        }
                    }
                    None => unsure = true,
                },
            }
            if t_out >= 1.0 {
                return if unsure { Verdict::Unsure } else { Verdict::Clear };
            }
            // Through a corner exactly, step diagonally: the two side cells only touch the
            // segment at that corner, which the diagonal cell's piece already includes.
            let (cross_col, cross_row) = (t_next_col <= t_out, t_next_row <= t_out);
            if cross_col {
                col += step_col;
                t_next_col += t_step_col;
            }
            if cross_row {
                row += step_row;
                t_next_row += t_step_row;
            }
            t_in = t_out;
        }
        Verdict::Blocked
    }

    /// Whether the piece `p`–`q` of a segment, lying in cell (`col`, `row`), keeps `need`,
    /// by what the grid knows.
    fn judge(&self, col: i64, row: i64, p: Point2<f64>, q: Point2<f64>, need: f64) -> Verdict {
        if col < 0 || row < 0 || col >= self.width as i64 || row >= self.height as i64 {
            return Verdict::Blocked;
        }
        let (col, row) = (col as usize, row as usize);
        let index = row * self.width + col;
        let clearance = f64::from(self.clearance[index]);
        let least = need - TOLERANCE;
        // Clearance changes by at most the distance moved: a centre with more slack than any
        // point of its cell is far from it needs no further look.
        let slack = clearance - need;
        if slack >= self.cell * std::f64::consts::FRAC_1_SQRT_2 {
            return Verdict::Clear;
        }
        let centre = self.centre(col, row);
        // The furthest point of a straight piece from the centre is one of its ends, and
        // if even its nearest point is short of room, the piece is blocked.
        let far = (p - centre).norm_squared().max((q - centre).norm_squared());
        if slack >= 0.0 && slack * slack >= far {
            return Verdict::Clear;
        }
        let closest = (closest_on_segment(centre, p, q) - centre).norm();
        if clearance + ROUNDING + closest < least {
            return Verdict::Blocked;
        }
        // Planes under each nearby surface's distance (and the map's edges, which are
        // planes): linear along the piece, so its ends decide. Not for a centre inside
        // something, where a side's unsigned distance would point the wrong way.
        if clearance >= 0.0 {
            let edge = |x: Point2<f64>| x.x.min(x.y).min(self.size.x - x.x).min(self.size.y - x.y);
            let (dp, dq) = (p - centre, q - centre);
            let near = &self.near[self.near_start[index] as usize..self.near_start[index + 1] as usize];
            let planes = near.iter().all(|&[d, ax, ay]| {
                let (d, ax, ay) = (f64::from(d), f64::from(ax), f64::from(ay));
                d + ax * dp.x + ay * dp.y >= least && d + ax * dq.x + ay * dq.y >= least
            });
            if planes && edge(p) >= least && edge(q) >= least {
                return Verdict::Clear;
            }
        }
        Verdict::Unsure
    }

    /// Sphere tracing from `p` to `q` against the map: at each sample the clearance bounds
    /// how far the disc may move before it could come within `need - TOLERANCE`.
    fn sweep(&self, map: &StaticMap, p: Point2<f64>, q: Point2<f64>, need: f64, budget: &mut u32) -> bool {
        let length = (q - p).norm();
        let direction = if length > 0.0 { (q - p) / length } else { Vector2::zeros() };
        let mut along = 0.0;
        loop {
            if *budget == 0 {
                return false;
            }
            *budget -= 1;
            let clearance = self.clearance_at(map, p + direction * along);
            // A NaN clearance fails too.
            if clearance.is_nan() || clearance < need - TOLERANCE / 2.0 {
                return false;
            }
            // At least TOLERANCE / 2 per sample, so a sweep along a wall at exactly the
            // required distance still finishes.
            along += clearance - (need - TOLERANCE);
            if along >= length {
                return true;
            }
        }
    }
}

/// What a segment test concludes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Verdict {
    Clear,
    Blocked,
    /// The grid cannot tell; a sweep against the map can.
    Unsure,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Pose;
    use crate::scenario::{Obstacle, RobotSpec, Scenario, Shape, Wall};

    fn scenario(width: f64, height: f64, walls: Vec<Wall>, obstacles: Vec<Obstacle>) -> Scenario {
        Scenario {
            name: "route".into(),
            size: Vector2::new(width, height),
            seed: 1,
            clock_start: 0.0,
            physics_hz: 50.0,
            face_db: None,
            walls,
            obstacles,
            places: vec![],
            robot: RobotSpec { start: Pose::new(1.0, 1.0, 0.0), ..RobotSpec::default() },
            people: vec![],
            other_robots: vec![],
            people_ignore_robot: false,
            reshaping: Default::default(),
            commands: vec![],
        }
    }

    fn wall(points: &[(f64, f64)]) -> Wall {
        Wall { points: points.iter().map(|&(x, y)| Point2::new(x, y)).collect(), thickness: 0.2, closed: false }
    }

    fn open(width: f64, height: f64) -> StaticMap {
        StaticMap::new(&scenario(width, height, vec![], vec![]))
    }

    #[test]
    fn the_grid_covers_the_map_and_marks_the_edges_impassable() {
        let map = open(10.0, 5.0);
        let router = Router::new(&map, 0.3);
        assert_eq!((router.width, router.height), (50, 25));
        // Edge cells: the disc would leave the map.
        assert!(!router.passable(0));
        assert!(router.passable(12 * 50 + 25));
        // One region: the open floor.
        assert!(router.region.iter().all(|&r| r <= 1));
    }

    #[test]
    fn octile_costs_are_exact_on_an_empty_grid() {
        assert_eq!(Router::octile(10, 3), 7 * STRAIGHT + 3 * DIAGONAL);
        assert_eq!(Router::octile(3, 10), Router::octile(10, 3));
        assert_eq!(Router::octile(0, 0), 0);
        // A step between roomy cells costs what the octile distance says.
        assert!(MOVES
            .iter()
            .all(|&(dx, dy, half)| Router::octile(dx.unsigned_abs() as usize, dy.unsigned_abs() as usize) == 2 * half));
    }

    #[test]
    fn segments_are_cleared_by_the_grid_alone_in_open_space() {
        let map = open(10.0, 10.0);
        let router = Router::new(&map, 0.3);
        let mut budget = EXACT_BUDGET;
        assert!(router.segment_clear(&map, Point2::new(2.0, 2.0), Point2::new(8.0, 7.0), 0.35, &mut budget));
        assert_eq!(budget, EXACT_BUDGET);
        // Exactly along cell boundaries and through cell corners.
        assert!(router.segment_clear(&map, Point2::new(2.0, 2.0), Point2::new(8.0, 8.0), 0.35, &mut budget));
        assert!(router.segment_clear(&map, Point2::new(2.0, 4.0), Point2::new(8.0, 4.0), 0.35, &mut budget));
        // Off the map.
        assert!(!router.segment_clear(&map, Point2::new(2.0, 2.0), Point2::new(12.0, 2.0), 0.35, &mut budget));
    }

    #[test]
    fn segments_through_walls_are_blocked_and_beside_them_clear() {
        let map = StaticMap::new(&scenario(10.0, 10.0, vec![wall(&[(5.0, 0.0), (5.0, 6.0)])], vec![]));
        let router = Router::new(&map, 0.3);
        let mut budget = EXACT_BUDGET;
        assert!(!router.segment_clear(&map, Point2::new(2.0, 3.0), Point2::new(8.0, 3.0), 0.35, &mut budget));
        assert!(router.segment_clear(&map, Point2::new(2.0, 8.0), Point2::new(8.0, 8.0), 0.35, &mut budget));
        // Grazing the wall's end: clear by 0.4 m (0.3 from the end, less half the thickness,
        // is 0.2 m and too close; at y = 6.5 the gap is 0.4 m).
        assert!(router.segment_clear(&map, Point2::new(2.0, 6.5), Point2::new(8.0, 6.5), 0.35, &mut budget));
        assert!(!router.segment_clear(&map, Point2::new(2.0, 6.2), Point2::new(8.0, 6.2), 0.35, &mut budget));
    }

    #[test]
    fn planes_clear_flat_walls_and_sweeps_clear_corners() {
        let map = StaticMap::new(&scenario(10.0, 10.0, vec![wall(&[(0.0, 5.0), (5.0, 5.0)])], vec![]));
        let router = Router::new(&map, 0.3);
        // Along the wall 0.45 m from its face: the planes settle it, with no sweep at all.
        let (a, b) = (Point2::new(0.5, 5.55), Point2::new(4.5, 5.55));
        let mut none = 0;
        assert!(router.segment_clear(&map, a, b, 0.34, &mut none));
        assert!(!router.segment_clear(&map, a, b, 0.47, &mut none));
        // Past a pillar with 0.35 m to spare, through cells whose centres are nearer to it:
        // the planes are too weak round its curve and the sweep settles it, to within the
        // tolerance.
        let pillar =
            Obstacle { name: None, shape: Shape::Circle { center: Point2::new(5.0, 5.0), radius: 0.2 }, height: 0.8 };
        let map = StaticMap::new(&scenario(10.0, 10.0, vec![], vec![pillar]));
        let router = Router::new(&map, 0.3);
        let (a, b) = (Point2::new(5.55, 2.0), Point2::new(5.55, 8.0));
        let mut budget = EXACT_BUDGET;
        assert!(router.segment_clear(&map, a, b, 0.35, &mut budget));
        assert!(budget < EXACT_BUDGET);
        assert!(!router.segment_clear(&map, a, b, 0.37, &mut budget));
        // Out of budget, an unproven corner counts as blocked.
        assert!(!router.segment_clear(&map, a, b, 0.35, &mut none));
    }

    #[test]
    fn the_search_finds_the_cheapest_route_and_the_landmarks_never_overestimate() {
        // Two rooms joined by a door, and a table.
        let walls = vec![wall(&[(5.0, 0.0), (5.0, 4.0)]), wall(&[(5.0, 5.2), (5.0, 8.0)])];
        let table = Obstacle {
            name: None,
            shape: Shape::Box { center: Point2::new(2.5, 4.0), half_extents: Vector2::new(1.0, 0.5), angle: 0.3 },
            height: 0.8,
        };
        let map = StaticMap::new(&scenario(10.0, 8.0, walls, vec![table]));
        let router = Router::new(&map, 0.3);
        assert_eq!(router.landmarks, LANDMARKS);
        let cell = |x: f64, y: f64| (y / CELL) as usize * router.width + (x / CELL) as usize;
        for (from, to) in [((1.0, 1.0), (9.0, 1.0)), ((2.5, 6.5), (2.5, 1.5)), ((8.0, 7.0), (1.0, 4.0))] {
            let (start, goal) = (cell(from.0, from.1), cell(to.0, to.1));
            let cells = router.search(start, goal).expect("a route");
            let offsets = router.offsets();
            let cost: u64 = cells
                .windows(2)
                .map(|w| router.neighbours(w[0], &offsets).find(|&(next, _)| next == w[1]).expect("a move").1)
                .sum();
            let truth = router.flood(goal);
            assert_eq!(cost, truth[start], "{from:?} → {to:?}");
            // Each landmark term is a lower bound everywhere.
            for index in (0..truth.len()).filter(|&i| truth[i] != u64::MAX) {
                for k in 0..router.landmarks {
                    let (a, b) = (
                        router.landmark_cost[index * router.landmarks + k],
                        router.landmark_cost[goal * router.landmarks + k],
                    );
                    assert!(u64::from(a.abs_diff(b)) <= truth[index]);
                }
            }
        }
    }

    #[test]
    fn the_nearest_cell_search_finds_the_closest_centre_even_from_off_the_map() {
        let router = Router::new(&open(10.0, 10.0), 0.3);
        let mut budget = EXACT_BUDGET;
        let any = |_: &Router, _: usize, _: Point2<f64>, _: &mut u32| true;
        let inside = router.nearest_cell(Point2::new(5.01, 5.01), f64::INFINITY, any, &mut budget);
        assert_eq!(inside, Some(25 * router.width + 25));
        // Far off the map: the nearest passable cell is the corner one.
        let corner = router.nearest_cell(Point2::new(-30.0, -30.0), f64::INFINITY, any, &mut budget);
        let index = corner.expect("a cell");
        let first = (0..router.clearance.len()).find(|&i| router.passable(i)).expect("passable");
        assert_eq!(index, first);
        // Nothing within reach.
        assert_eq!(router.nearest_cell(Point2::new(-30.0, -30.0), 1.0, any, &mut budget), None);
    }

    #[test]
    fn odd_inputs_do_not_panic() {
        for (w, h) in [(1.0, 1.0), (0.1, 0.1), (0.0, 5.0), (f64::NAN, 3.0), (f64::INFINITY, 2.0), (-4.0, 4.0)] {
            let map = open(w, h);
            for radius in [0.3, 0.0, -1.0, f64::NAN, f64::INFINITY, 100.0] {
                let router = Router::new(&map, radius);
                for (from, to) in [
                    ((0.5, 0.5), (0.6, 0.4)),
                    ((-3.0, 0.5), (9.0, 9.0)),
                    ((0.5, 0.5), (0.5, 0.5)),
                    ((f64::NAN, 0.5), (0.5, 0.5)),
                    ((0.5, 0.5), (0.5, f64::INFINITY)),
                ] {
                    let route = router.route(&map, Point2::new(from.0, from.1), Point2::new(to.0, to.1));
                    if !(from.0.is_finite() && to.1.is_finite()) {
                        assert_eq!(route, None);
                    }
                }
            }
        }
    }

    #[test]
    fn a_one_metre_room_has_a_single_place_to_stand() {
        let map = open(1.0, 1.0);
        let router = Router::new(&map, 0.29);
        // Only the nine middle cells hold a 0.29 m disc, and they are tight, not roomy.
        assert_eq!(router.clearance.iter().enumerate().filter(|&(i, _)| router.passable(i)).count(), 9);
        let route = router.route(&map, Point2::new(0.45, 0.5), Point2::new(0.55, 0.5));
        assert_eq!(route, Some(vec![Point2::new(0.55, 0.5)]));
        // A goal in the corner ends at the nearest place a person fits.
        let route = router.route(&map, Point2::new(0.5, 0.5), Point2::new(0.05, 0.05)).expect("a route");
        let end = *route.last().expect("a waypoint");
        assert!(!map.blocked(end, 0.29), "{end:?}");
        assert!((0..router.clearance.len()).all(|i| router.factor(i) != 1 || i == 2 * 5 + 2));
    }
}
