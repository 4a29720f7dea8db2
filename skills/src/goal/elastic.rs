//! The elastic network that chooses where a contextual robot moves to reshape a person's
//! intention (Durbin & Willshaw's elastic net, as the reshaping-intention system uses it).
//!
//! Each intention's learned trajectories are the goal model's emissions: summed over the
//! intention's hidden states and headings they say where in the room people with that
//! intention walk (its [`Density`]). A route for an intention is a chain of nodes from the
//! person to the intention's place, pulled by that density (each node moves towards the
//! density-weighted mean of the cells near it, the neighbourhood shrinking as it anneals)
//! and held together by the chain's tension: the nodes projected from the learned
//! trajectories. The robot's next waypoint `w` minimises
//!
//! ```text
//! E(w) = a · Σⱼ gⱼ |w − dⱼ|²  +  b · |w − c₁|²  +  p · |w − c₀|²
//! ```
//!
//! where `dⱼ` are the desired intention's nodes with weights `gⱼ` (a Gaussian over the
//! nodes, peaking `lead` ahead of the person, summing to 1): the desired intention's pull,
//! the strongest; `c₁` is the current intention's next node and `c₀` the current one (the
//! person): what holds the waypoint near the current intention. The minimiser is the
//! weighted mean of the points. While the person is suspicious the weights roam
//! ([`ROAM`]: near the current intention, to gain their curiosity); once confident they
//! lead ([`LEAD`]: towards the desired intention).

use nalgebra::Point2;

/// Where people with one intention walk: a share per cell of the model's grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Density {
    pub columns: usize,
    pub rows: usize,
    /// The side of a cell, metres.
    pub cell: f64,
    /// Row-major, summing to 1.
    pub values: Vec<f64>,
}

impl Density {
    fn centre(&self, index: usize) -> Point2<f64> {
        let (row, column) = (index / self.columns, index % self.columns);
        Point2::new((column as f64 + 0.5) * self.cell, (row as f64 + 0.5) * self.cell)
    }
}

/// The energy's weights: the desired intention's pull, the current intention's next node
/// and the current one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    pub desired: f64,
    pub next: f64,
    pub current: f64,
    /// How far ahead of the person, along the desired route, its pull peaks, metres.
    pub lead: f64,
}

/// While the person is suspicious: stay by their current intention, a little towards the
/// desired one.
pub const ROAM: Weights = Weights { desired: 0.25, next: 1.0, current: 0.5, lead: 0.5 };
/// Once they are confident: lead along the desired route.
pub const LEAD: Weights = Weights { desired: 1.0, next: 0.15, current: 0.05, lead: 1.5 };

/// Nodes of a route.
pub const NODES: usize = 12;
/// Annealing rounds of a route.
const ROUNDS: usize = 40;
/// The neighbourhood the density pulls a node from, metres: from wide to narrow.
const REACH: (f64, f64) = (1.2, 0.35);
/// The share of the pull and of the tension applied each round.
const PULL: f64 = 0.2;
const TENSION: f64 = 0.45;

/// The route for an intention of `density` from `from` to `to`: [`NODES`] nodes, the first
/// and last fixed, the density pulling the others across the straight way.
pub fn route(density: &Density, from: Point2<f64>, to: Point2<f64>) -> Vec<Point2<f64>> {
    let mut nodes: Vec<Point2<f64>> =
        (0..NODES).map(|j| from + (to - from) * (j as f64 / (NODES - 1) as f64)).collect();
    let along = (to - from).try_normalize(1e-9).unwrap_or_else(nalgebra::Vector2::zeros);
    let cells: Vec<(Point2<f64>, f64)> =
        density.values.iter().enumerate().filter(|(_, v)| **v > 1e-4).map(|(i, v)| (density.centre(i), *v)).collect();
    for round in 0..ROUNDS {
        let reach = REACH.0 + (REACH.1 - REACH.0) * round as f64 / (ROUNDS - 1) as f64;
        let before = nodes.clone();
        for j in 1..NODES - 1 {
            let y = before[j];
            let (mut sum, mut weight) = (nalgebra::Vector2::zeros(), 0.0);
            for (centre, value) in &cells {
                let g = value * (-(centre - y).norm_squared() / (2.0 * reach * reach)).exp();
                sum += (centre - y) * g;
                weight += g;
            }
            let pull = if weight > 0.0 { sum / weight } else { nalgebra::Vector2::zeros() };
            // only across the way: a node keeps its progress from the person to the place,
            // so that a route from where the person stands does not run back to where the
            // learned walks began (the door) before it goes on
            let pull = pull - along * pull.dot(&along);
            let tension = (before[j - 1] - y) + (before[j + 1] - y);
            nodes[j] = y + pull * PULL + tension * TENSION;
        }
    }
    nodes
}

/// A chosen waypoint and what it cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    pub at: Point2<f64>,
    pub energy: f64,
}

/// How far along `route` each node is, metres.
fn arc_lengths(route: &[Point2<f64>]) -> Vec<f64> {
    let mut out = vec![0.0];
    for pair in route.windows(2) {
        let last = out.last().copied().unwrap_or(0.0);
        out.push(last + (pair[1] - pair[0]).norm());
    }
    out
}

/// The energy's points and their weights: the desired route's nodes, then the current
/// route's next node and current one.
fn weighted_points(desired: &[Point2<f64>], current: &[Point2<f64>], weights: &Weights) -> Vec<(Point2<f64>, f64)> {
    let along = arc_lengths(desired);
    let spacing = (along.last().copied().unwrap_or(0.0) / (desired.len().max(2) - 1) as f64).max(1e-6);
    let gauss: Vec<f64> = along.iter().map(|s| (-((s - weights.lead) / spacing).powi(2) / 2.0).exp()).collect();
    let total: f64 = gauss.iter().sum::<f64>().max(1e-12);
    let mut points: Vec<(Point2<f64>, f64)> =
        desired.iter().zip(&gauss).map(|(node, g)| (*node, weights.desired * g / total)).collect();
    let c0 = current.first().copied().unwrap_or(Point2::origin());
    let c1 = current.get(1).copied().unwrap_or(c0);
    points.push((c1, weights.next));
    points.push((c0, weights.current));
    points
}

/// E(w) for a person on `current` (their current intention's route, from them) whom the
/// robot would bring onto `desired` (from them too).
pub fn energy_at(desired: &[Point2<f64>], current: &[Point2<f64>], weights: &Weights, w: Point2<f64>) -> f64 {
    weighted_points(desired, current, weights).iter().map(|(p, g)| g * (w - p).norm_squared()).sum()
}

/// The waypoint minimising the energy: the weighted mean of its points.
pub fn waypoint(desired: &[Point2<f64>], current: &[Point2<f64>], weights: &Weights) -> Waypoint {
    let points = weighted_points(desired, current, weights);
    let mass: f64 = points.iter().map(|(_, w)| w).sum::<f64>().max(1e-12);
    let at = Point2::from(points.iter().map(|(p, w)| p.coords * *w).sum::<nalgebra::Vector2<f64>>() / mass);
    Waypoint { at, energy: energy_at(desired, current, weights, at) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 6 × 4 room of 1 m cells whose density is all in the top row.
    fn top_row() -> Density {
        let mut values = vec![0.0; 24];
        for v in &mut values[18..24] {
            *v = 1.0 / 6.0;
        }
        Density { columns: 6, rows: 4, cell: 1.0, values }
    }

    #[test]
    fn a_route_bends_towards_where_people_walked_and_keeps_its_ends() {
        let nodes = route(&top_row(), Point2::new(0.5, 0.5), Point2::new(5.5, 0.5));
        assert_eq!(nodes[0], Point2::new(0.5, 0.5));
        assert_eq!(nodes[NODES - 1], Point2::new(5.5, 0.5));
        let middle = nodes[NODES / 2];
        assert!(middle.y > 1.5, "the middle of the route is drawn up to the walked row: {middle:?}");
        // and the chain stays a chain: it never folds back, and no link is far longer
        // than the straight route's (5 m in 11) even where the walked row is 3 m off it
        for pair in nodes.windows(2) {
            assert!(pair[1].x > pair[0].x && (pair[1] - pair[0]).norm() < 1.6, "{nodes:?}");
        }
    }

    #[test]
    fn leading_pulls_the_waypoint_along_the_desired_route_and_roaming_keeps_it_by_the_person() {
        let person = Point2::new(0.0, 0.0);
        let desired: Vec<_> = (0..NODES).map(|j| Point2::new(j as f64 * 0.5, 0.0)).collect();
        let current: Vec<_> = (0..NODES).map(|j| Point2::new(0.0, j as f64 * 0.5)).collect();
        let lead = waypoint(&desired, &current, &LEAD);
        let roam = waypoint(&desired, &current, &ROAM);
        assert!(lead.at.x > 1.0 && lead.at.y < 0.3, "{lead:?}");
        assert!((roam.at - person).norm() < (lead.at - person).norm(), "{roam:?} {lead:?}");
        assert!(roam.at.y > roam.at.x * 0.5, "roaming stays towards the current route: {roam:?}");
        // it is the minimiser: any step off it costs energy
        for (dx, dy) in [(0.1, 0.0), (-0.1, 0.0), (0.0, 0.1), (0.0, -0.1)] {
            let off = Point2::new(lead.at.x + dx, lead.at.y + dy);
            assert!(energy_at(&desired, &current, &LEAD, off) > lead.energy);
        }
    }
}
