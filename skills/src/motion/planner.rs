//! The global planner: A* over a [`Costmap`], then a line-of-sight shortcut.
//!
//! The search is 8-connected over cell centres. A step into a cell costs its length (1 or
//! √2 cells) times `1 + weight × cost / 252`, so the octile distance stays an admissible
//! and consistent heuristic. A diagonal step is allowed only when both cells it squeezes
//! between are non-lethal, so no step clips an obstacle's corner. Lethal means
//! [`is_lethal`]: the obstacle itself or the inscribed band around it.
//!
//! Every buffer the search needs belongs to the [`Planner`] and is reused across plans;
//! a "generation" stamp marks which entries belong to the current plan, so nothing is
//! cleared per plan and nothing is allocated per node. The open list is a bucket queue on
//! the exact (integer) f; ties go to the most recently opened node, so a plan depends only
//! on its inputs.
//!
//! The smoother walks the grid path and replaces runs of it by straight segments when every
//! cell a segment crosses (exactly, not sampled) is no costlier than the dearest cell of
//! the run it replaces (or than [`PlannerConfig::smoothing_cost`]): a shortcut never takes
//! the robot closer to a wall or a person than the grid path already did.

use std::fmt;

use nalgebra::Point2;

use super::costmap::{is_lethal, Costmap, MAX_NON_LETHAL};

/// How the planner weighs cost against distance and smooths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerConfig {
    /// A step into a cell of cost `c` costs `length × (1 + cost_weight × c / 252)`.
    pub cost_weight: f64,
    /// Whether to shortcut the grid path.
    pub smoothing: bool,
    /// A shortcut may always cross cells up to this cost, even where the grid path was
    /// cheaper: low costs are the faint tail of inflation, not clearance worth keeping.
    pub smoothing_cost: u8,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        PlannerConfig { cost_weight: 2.0, smoothing: true, smoothing_cost: 16 }
    }
}

/// Why no path was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanError {
    /// The start is in a lethal cell (an obstacle or too near one).
    StartBlocked,
    /// The goal is in a lethal cell; [`Costmap::nearest_free`] offers a substitute.
    GoalBlocked,
    /// Nothing connects the start to the goal.
    NoPath,
    /// The start or the goal is outside the map (or not a finite point).
    OutsideMap,
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PlanError::StartBlocked => "the start is inside an obstacle or too close to one",
            PlanError::GoalBlocked => "the goal is inside an obstacle or too close to one",
            PlanError::NoPath => "no path connects the start to the goal",
            PlanError::OutsideMap => "the start or the goal is outside the map",
        })
    }
}

impl std::error::Error for PlanError {}

/// A planned path: from the exact start to the exact goal, metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// Waypoints; the first is the start and the last the goal.
    pub points: Vec<Point2<f64>>,
    /// Cells in the grid path before smoothing.
    pub grid_cells: usize,
    /// Nodes the search expanded (a measure of its work).
    pub expanded: usize,
}

impl Path {
    /// The path's length, metres.
    pub fn length(&self) -> f64 {
        self.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
    }
}

/// Costs are integers in 1/1024 of a cell so that f values order exactly (no rounding
/// can make f decrease along a path) and compare fast.
const UNIT: u64 = 1024;
/// √2 × `UNIT`, rounded down so that the heuristic's diagonal term never exceeds a step.
const DIAGONAL: u64 = 1448;

/// The eight steps as (dx, dy). Orthogonal first, in a fixed order, so that expansion order
/// (and with it tie-breaking) never varies; diagonal `k` squeezes between the orthogonal
/// steps `BESIDE[k - 4]`.
const STEPS: [(isize, isize); 8] = [(1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1)];
const BESIDE: [(usize, usize); 4] = [(0, 1), (2, 1), (2, 3), (0, 3)];

const NO_PARENT: u32 = u32::MAX;

/// A* with its scratch buffers; keep one and call [`Planner::plan`] repeatedly.
#[derive(Debug, Clone)]
pub struct Planner {
    config: PlannerConfig,
    /// Best cost so far from the start, in `UNIT`s (valid where `stamp` says so).
    g: Vec<u64>,
    parent: Vec<u32>,
    /// `2 × generation` once a cell is opened this plan, `+ 1` once closed.
    stamp: Vec<u32>,
    generation: u32,
    open: BucketQueue,
    grid_path: Vec<u32>,
}

impl Default for Planner {
    fn default() -> Self {
        Planner::new(PlannerConfig::default())
    }
}

impl Planner {
    pub fn new(config: PlannerConfig) -> Planner {
        Planner {
            config,
            g: Vec::new(),
            parent: Vec::new(),
            stamp: Vec::new(),
            generation: 0,
            open: BucketQueue::default(),
            grid_path: Vec::new(),
        }
    }

    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// The cheapest path from `start` to `goal` over `costmap`, smoothed if configured.
    /// A goal in an inflated but non-lethal cell is fine.
    pub fn plan(&mut self, costmap: &Costmap, start: Point2<f64>, goal: Point2<f64>) -> Result<Path, PlanError> {
        let (Some(s), Some(t)) = (costmap.cell_of(start), costmap.cell_of(goal)) else {
            return Err(PlanError::OutsideMap);
        };
        let width = costmap.width();
        let costs = costmap.costs();
        let (s, t) = (s.1 * width + s.0, t.1 * width + t.0);
        if is_lethal(costs[s]) {
            return Err(PlanError::StartBlocked);
        }
        if is_lethal(costs[t]) {
            return Err(PlanError::GoalBlocked);
        }
        let expanded = self.search(costmap, s, t)?;
        let mut points = Vec::with_capacity(self.grid_path.len() + 1);
        points.push(start);
        if self.grid_path.len() > 2 {
            for &idx in &self.grid_path[1..self.grid_path.len() - 1] {
                let idx = idx as usize;
                points.push(costmap.centre(idx % width, idx / width));
            }
        }
        points.push(goal);
        if self.config.smoothing {
            points = self.smooth(costmap, &points);
        }
        Ok(Path { points, grid_cells: self.grid_path.len(), expanded })
    }

    /// Readies the buffers for a grid of `n` cells and starts a new generation.
    fn prepare(&mut self, n: usize) {
        if self.g.len() != n {
            self.g = vec![0; n];
            self.parent = vec![NO_PARENT; n];
            self.stamp = vec![0; n];
            self.generation = 0;
        }
        if self.generation >= u32::MAX / 2 - 1 {
            // Stamps would wrap into values of old plans.
            self.stamp.fill(0);
            self.generation = 0;
        }
        self.generation += 1;
        self.grid_path.clear();
    }

    /// A* from cell `s` to cell `t`; leaves the cell path in `grid_path` and returns the
    /// number of expansions.
    fn search(&mut self, costmap: &Costmap, s: usize, t: usize) -> Result<usize, PlanError> {
        let (width, height) = (costmap.width(), costmap.height());
        let costs = costmap.costs();
        self.prepare(costs.len());
        let open_mark = 2 * self.generation;
        let closed_mark = open_mark + 1;
        // The cost of stepping into a cell, by its cost: orthogonal and diagonal.
        let mut step_cost = [(0u64, 0u64); 256];
        let weight = self.config.cost_weight.max(0.0);
        for (c, step) in step_cost.iter_mut().enumerate() {
            let factor = 1.0 + weight * c as f64 / f64::from(MAX_NON_LETHAL);
            let orthogonal = (UNIT as f64 * factor).round() as u64;
            let diagonal = (UNIT as f64 * std::f64::consts::SQRT_2 * factor).round() as u64;
            *step = (orthogonal.max(UNIT), diagonal.max(DIAGONAL));
        }
        let (tx, ty) = (t % width, t / width);
        // Octile distance; consistent because no step costs less than its change.
        let heuristic = |x: usize, y: usize| -> u64 {
            let (dx, dy) = (x.abs_diff(tx) as u64, y.abs_diff(ty) as u64);
            let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
            hi * UNIT + lo * (DIAGONAL - UNIT)
        };
        // Offsets of the eight neighbours in the flat array.
        let w = width as isize;
        let offsets: [isize; 8] = STEPS.map(|(dx, dy)| dy * w + dx);
        self.g[s] = 0;
        self.parent[s] = NO_PARENT;
        self.stamp[s] = open_mark;
        // No step raises f by more than its own cost plus the heuristic's largest change.
        let (_, dearest) = step_cost[MAX_NON_LETHAL as usize];
        let h0 = heuristic(s % width, s / width);
        self.open.reset(dearest + DIAGONAL, h0);
        self.open.push(h0, s as u32);
        let mut expanded = 0;
        while let Some(node) = self.open.pop() {
            let node = node as usize;
            if self.stamp[node] == closed_mark {
                continue; // a stale entry: the node was reached more cheaply before
            }
            self.stamp[node] = closed_mark;
            expanded += 1;
            if node == t {
                let mut at = t as u32;
                while at != NO_PARENT {
                    self.grid_path.push(at);
                    at = self.parent[at as usize];
                }
                self.grid_path.reverse();
                return Ok(expanded);
            }
            let (x, y) = (node % width, node / width);
            // Which steps stay on the grid: all of them away from the border.
            let inside = [x + 1 < width, y + 1 < height, x > 0, y > 0];
            let mut open_step = [false; 8];
            for k in 0..4 {
                open_step[k] = inside[k] && !is_lethal(costs[node.wrapping_add_signed(offsets[k])]);
            }
            for (k, &(a, b)) in BESIDE.iter().enumerate() {
                // No corner cutting: both cells beside a diagonal step must be passable.
                open_step[k + 4] = open_step[a] && open_step[b];
            }
            let g_node = self.g[node];
            for k in 0..8 {
                if !open_step[k] {
                    continue;
                }
                let next = node.wrapping_add_signed(offsets[k]);
                let c = costs[next];
                if is_lethal(c) || self.stamp[next] == closed_mark {
                    continue;
                }
                let (orthogonal, diagonal) = step_cost[c as usize];
                let g_next = g_node + if k < 4 { orthogonal } else { diagonal };
                if self.stamp[next] == open_mark && self.g[next] <= g_next {
                    continue;
                }
                self.g[next] = g_next;
                self.parent[next] = node as u32;
                self.stamp[next] = open_mark;
                let (nx, ny) = (x.wrapping_add_signed(STEPS[k].0), y.wrapping_add_signed(STEPS[k].1));
                self.open.push(g_next + heuristic(nx, ny), next as u32);
            }
        }
        Err(PlanError::NoPath)
    }

    /// Greedy line-of-sight shortcut; see the module docs.
    fn smooth(&self, costmap: &Costmap, points: &[Point2<f64>]) -> Vec<Point2<f64>> {
        let n = points.len();
        if n <= 2 {
            return points.to_vec();
        }
        let costs = costmap.costs();
        // `points[i]` lies in cell `grid_path[i]` (the ends are the exact start and goal,
        // which lie in the first and last cells).
        let cell_cost = |i: usize| costs[self.grid_path[i] as usize];
        let mut out = vec![points[0]];
        let mut anchor = 0;
        let mut reached = 1;
        let mut run_max = cell_cost(0).max(cell_cost(1));
        while reached < n - 1 {
            let candidate = reached + 1;
            let allowed = run_max.max(cell_cost(candidate)).max(self.config.smoothing_cost);
            if segment_within(costmap, points[anchor], points[candidate], allowed) {
                reached = candidate;
                run_max = run_max.max(cell_cost(candidate));
            } else {
                out.push(points[reached]);
                anchor = reached;
                reached = anchor + 1;
                run_max = cell_cost(anchor).max(cell_cost(reached));
            }
        }
        out.push(points[n - 1]);
        // Along a 45° run every segment passes exactly through cell corners, whose side
        // cells may be dearer than the run, so such runs survive as strings of collinear
        // points; dropping those changes nothing of the path itself.
        let mut kept: Vec<Point2<f64>> = Vec::with_capacity(out.len());
        for q in out {
            if let [.., before, last] = kept[..] {
                let (u, v) = (last - before, q - last);
                let collinear = (u.x * v.y - u.y * v.x).abs() <= 1e-9 * u.norm() * v.norm() && u.dot(&v) > 0.0;
                if collinear {
                    kept.pop();
                }
            }
            kept.push(q);
        }
        kept
    }
}

/// The open list: a bucket queue on the exact integer f.
///
/// A binary heap spent three quarters of a station plan in `pop`. This works because f
/// never decreases (integer costs and a consistent heuristic) and no open node's f exceeds
/// the least open f by more than `span`, so a ring of `span + 1` buckets, each a stack of
/// cells, holds the whole open list in order. Within a bucket the latest cell comes out
/// first, which on a plateau of equal f favours the node furthest along, like a tie-break
/// on larger g, and is as deterministic as any fixed rule. The buckets keep their
/// capacity across plans.
#[derive(Debug, Clone, Default)]
struct BucketQueue {
    buckets: Vec<Vec<u32>>,
    /// `buckets.len() - 1`; the length is a power of two.
    mask: u64,
    /// The f of the bucket being drained: no entry has a smaller f.
    current: u64,
    len: usize,
}

impl BucketQueue {
    /// Empties the queue and sizes the ring for f values from `least` to at most `span`
    /// above the least open f.
    fn reset(&mut self, span: u64, least: u64) {
        let needed = (span + 1).next_power_of_two() as usize;
        if self.buckets.len() < needed {
            self.buckets.resize_with(needed, Vec::new);
        }
        if self.len > 0 {
            for bucket in &mut self.buckets {
                bucket.clear();
            }
        }
        self.mask = self.buckets.len() as u64 - 1;
        self.current = least;
        self.len = 0;
    }

    fn push(&mut self, f: u64, cell: u32) {
        debug_assert!(
            f >= self.current && f - self.current <= self.mask,
            "f {f} out of the ring at {} + {}",
            self.current,
            self.mask
        );
        self.buckets[(f & self.mask) as usize].push(cell);
        self.len += 1;
    }

    fn pop(&mut self) -> Option<u32> {
        if self.len == 0 {
            return None;
        }
        loop {
            if let Some(cell) = self.buckets[(self.current & self.mask) as usize].pop() {
                self.len -= 1;
                return Some(cell);
            }
            self.current += 1;
        }
    }
}

/// Whether every cell the segment `a`–`b` passes through (including both cells beside a
/// corner it passes exactly through) is non-lethal and costs at most `allowed`.
pub fn segment_within(costmap: &Costmap, a: Point2<f64>, b: Point2<f64>, allowed: u8) -> bool {
    let ok = |col: isize, row: isize| {
        col >= 0 && row >= 0 && {
            let c = costmap.cost(col as usize, row as usize);
            !is_lethal(c) && c <= allowed
        }
    };
    let r = costmap.resolution();
    let (ax, ay, bx, by) = (a.x / r, a.y / r, b.x / r, b.y / r);
    let (mut col, mut row) = (ax.floor() as isize, ay.floor() as isize);
    let (end_col, end_row) = (bx.floor() as isize, by.floor() as isize);
    if !ok(col, row) {
        return false;
    }
    let (dx, dy) = (bx - ax, by - ay);
    // Per axis: the step, and the parameter t ∈ [0, 1] along the segment at which the
    // first and each further cell boundary is crossed.
    let axis = |cell: isize, start: f64, d: f64| -> (isize, f64, f64) {
        let step = if d > 0.0 { 1 } else { -1 };
        let (delta, first) = if d > 0.0 {
            (1.0 / d, ((cell + 1) as f64 - start) / d)
        } else if d < 0.0 {
            (-1.0 / d, (cell as f64 - start) / d)
        } else {
            (f64::INFINITY, f64::INFINITY)
        };
        (step, delta, first)
    };
    let (step_x, t_delta_x, mut t_max_x) = axis(col, ax, dx);
    let (step_y, t_delta_y, mut t_max_y) = axis(row, ay, dy);
    // Counting the crossings left makes the walk end exactly in b's cell whatever rounding
    // does to the t values.
    let mut left_x = (end_col - col).abs();
    let mut left_y = (end_row - row).abs();
    while left_x > 0 || left_y > 0 {
        let tie = left_x > 0 && left_y > 0 && (t_max_x - t_max_y).abs() < 1e-9;
        if tie {
            // Through a corner: the robot's disc spans both side cells, so both must pass.
            if !ok(col + step_x, row) || !ok(col, row + step_y) {
                return false;
            }
            col += step_x;
            row += step_y;
            t_max_x += t_delta_x;
            t_max_y += t_delta_y;
            left_x -= 1;
            left_y -= 1;
        } else if left_y == 0 || (left_x > 0 && t_max_x < t_max_y) {
            col += step_x;
            t_max_x += t_delta_x;
            left_x -= 1;
        } else {
            row += step_y;
            t_max_y += t_delta_y;
            left_y -= 1;
        }
        if !ok(col, row) {
            return false;
        }
    }
    true
}
