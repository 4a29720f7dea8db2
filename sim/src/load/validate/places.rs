//! The map's checks: its size, walls, obstacles and places, and whether what stands on it
//! stands free.

use super::{list, Cx, Solids, MAX_MAP_SIDE};
use crate::geometry::{closest_on_segment, Point2, Pose, Vector2};
use crate::human::mind::{interaction_route, RouteJitter, BEARING_JITTER, LATERAL_JITTER};
use crate::load::file::{ObstacleFile, PlaceFile, WallFile, Xy};
use crate::load::locate::FieldPath;
use crate::scenario::{Behaviour, Interaction, Obstacle, PersonSpec, Place, RobotSpec, Shape, Wall};
use stdx::suggest::did_you_mean;

impl Cx {
    pub(super) fn size(&mut self, path: &FieldPath, size: Xy) -> Vector2<f64> {
        let w = self.positive_at_most(&path.index(0), Some(size.0), 1.0, MAX_MAP_SIDE, "m");
        let h = self.positive_at_most(&path.index(1), Some(size.1), 1.0, MAX_MAP_SIDE, "m");
        Vector2::new(w, h)
    }

    pub(super) fn wall(&mut self, path: &FieldPath, wall: WallFile) -> Wall {
        let points: Vec<Point2<f64>> =
            wall.points.into_iter().enumerate().map(|(i, p)| self.point(&path.key("points").index(i), p)).collect();
        if points.len() < 2 {
            let found = if points.is_empty() { "none".to_string() } else { "one".to_string() };
            self.problem(
                &path.key("points"),
                format!("a wall needs at least two points, found {found}"),
                Some("two points make a segment; more make a polyline".into()),
            );
        }
        let thickness = self.positive(&path.key("thickness"), wall.thickness, 0.1);
        Wall { points, thickness, closed: wall.closed.unwrap_or(false) }
    }

    pub(super) fn obstacle(&mut self, path: &FieldPath, obstacle: ObstacleFile) -> Obstacle {
        if let Some(name) = &obstacle.name {
            self.name(&path.key("name"), name);
        }
        let shape = match (obstacle.rect, obstacle.circle) {
            (Some(b), None) => {
                let p = path.key("box");
                let center = self.point(&p.key("center"), b.center);
                let w = self.positive(&p.key("size").index(0), Some(b.size.0), 1.0);
                let h = self.positive(&p.key("size").index(1), Some(b.size.1), 1.0);
                let angle = self.angle(&p.key("angle"), b.angle, 0.0, None);
                Shape::Box { center, half_extents: Vector2::new(w / 2.0, h / 2.0), angle }
            }
            (None, Some(c)) => {
                let p = path.key("circle");
                let center = self.point(&p.key("center"), c.center);
                let radius = self.positive(&p.key("radius"), Some(c.radius), 0.5);
                Shape::Circle { center, radius }
            }
            (Some(_), Some(_)) => {
                self.key_problem(
                    &path.key("circle"),
                    "an obstacle has one shape, but this one has both `box` and `circle`",
                    None,
                );
                Shape::Circle { center: Point2::origin(), radius: 0.5 }
            }
            (None, None) => {
                self.problem(
                    path,
                    "an obstacle needs a shape",
                    Some("give `box: {center: [x, y], size: [w, h]}` or `circle: {center: [x, y], radius: r}`".into()),
                );
                Shape::Circle { center: Point2::origin(), radius: 0.5 }
            }
        };
        let height = self.positive(&path.key("height"), obstacle.height, crate::map::OBSTACLE_HEIGHT);
        Obstacle { name: obstacle.name, shape, height }
    }

    pub(super) fn place(&mut self, path: &FieldPath, place: PlaceFile, solids: &Solids) -> Place {
        self.name(&path.key("name"), &place.name);
        let at = self.point(&path.key("at"), place.at);
        let heading = place.heading.map(|h| self.angle(&path.key("heading"), Some(h), 0.0, None));
        let radius = self.positive(&path.key("radius"), place.radius, 0.5);
        let what = format!("place `{}`", place.name);
        self.free_spot(&path.key("at"), &what, at, 0.0, solids);
        Place { name: place.name, at, heading, radius }
    }

    /// Checks that a circle (a point when `radius` is 0) lies in the map and clear of solids.
    /// An interaction scenario is laid out around the robot; every point of it must be
    /// free for the person, with room for the lateral offsets and start bearings the
    /// simulator varies it by ([`LATERAL_JITTER`], [`BEARING_JITTER`]).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn layout_fits(
        &mut self,
        path: &FieldPath,
        name: &str,
        scenario: Interaction,
        distance: f64,
        radius: f64,
        robot: Pose,
        solids: &Solids,
    ) {
        if !solids.size_known {
            return;
        }
        // The lateral offsets are within the margin. The start's bearing fans out about the
        // robot: the whole route at the middle of the fan, then the first leg from starts
        // no more than 10 cm apart across it.
        let margin = radius + LATERAL_JITTER;
        let (start, route) = interaction_route(scenario, distance, &robot, RouteJitter::default());
        let first = route.first().copied().unwrap_or(start.position);
        let mut legs: Vec<Vec<Point2<f64>>> = vec![std::iter::once(start.position).chain(route).collect()];
        let reach = (start.position - robot.position).norm();
        let fan = ((2.0 * BEARING_JITTER * reach / 0.1).ceil() as usize).max(1);
        for k in 0..=fan {
            let bearing = -1.0 + 2.0 * k as f64 / fan as f64;
            let (start, _) =
                interaction_route(scenario, distance, &robot, RouteJitter { bearing, ..RouteJitter::default() });
            legs.push(vec![start.position, first]);
        }
        // Every 10 cm along the way, not only the corners: a layout must not cross a wall.
        let mut along = Vec::new();
        for corners in &legs {
            along.push(corners[0]);
            for pair in corners.windows(2) {
                let steps = ((pair[1] - pair[0]).norm() / 0.1).ceil().max(1.0) as usize;
                along.extend((1..=steps).map(|k| pair[0] + (pair[1] - pair[0]) * (k as f64 / steps as f64)));
            }
        }
        for at in along {
            let size = solids.size;
            let inside = at.x >= margin && at.y >= margin && at.x <= size.x - margin && at.y <= size.y - margin;
            let blocked = if inside { solids.blocking(at, margin) } else { Some("the map's edge".to_string()) };
            if let Some(what) = blocked {
                self.problem(
                    path,
                    format!(
                        "the `{}` layout of `{name}` needs ({:.1}, {:.1}) free, but it is too near {what}",
                        scenario.name(),
                        at.x,
                        at.y
                    ),
                    Some(format!(
                        "it is laid out {distance} m around the robot's start; lower `distance` or move the robot"
                    )),
                );
                return;
            }
        }
    }

    /// Nobody starts on top of the robot, or of someone who is there at the same time.
    /// People are bucketed by metre cells, so 40,000 people cost a few neighbours each.
    pub(super) fn no_overlaps(
        &mut self,
        root: &FieldPath,
        robot: &RobotSpec,
        other_robots: &[RobotSpec],
        people: &[PersonSpec],
    ) {
        // robots among themselves: each of `robots:` against those before it
        let robots: Vec<&RobotSpec> = std::iter::once(robot).chain(other_robots).collect();
        for (i, later) in robots.iter().enumerate().skip(1) {
            if let Some(earlier) = robots[..i]
                .iter()
                .find(|earlier| (earlier.start.position - later.start.position).norm() < earlier.radius + later.radius)
            {
                self.problem(
                    &root.key("robots").index(i).key("start"),
                    format!("the robot `{}` starts on top of the robot `{}`", later.name, earlier.name),
                    Some("give each robot of `robots:` its own `start`".into()),
                );
            }
        }
        let placed = |p: &PersonSpec| !matches!(p.behaviour, Behaviour::Interaction { .. });
        // Two people clash at their starts when they appear within a second of each other,
        // or when the first stands where the second appears while still there; someone who
        // walked off has made room (two visitors arriving through one door, say).
        let together = |a: &PersonSpec, b: &PersonSpec| {
            let (first, second) = if a.appear <= b.appear { (a, b) } else { (b, a) };
            let still_there = first.leave.is_none_or(|leave| leave > second.appear);
            still_there && (second.appear - first.appear < 1.0 || matches!(first.behaviour, Behaviour::Stand { .. }))
        };
        // Radii are at most a few metres; a cell of the largest diameter holds every overlap
        // within the 3 × 3 cells around a person.
        let cell = people.iter().map(|p| 2.0 * p.radius).fold(1.0, f64::max);
        let key = |p: Point2<f64>| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
        let mut buckets: std::collections::BTreeMap<(i64, i64), Vec<usize>> = std::collections::BTreeMap::new();
        for (i, person) in people.iter().enumerate() {
            if !placed(person) {
                continue;
            }
            let path = root.key("people").index(i).key("start");
            let under =
                robots.iter().find(|r| (person.start.position - r.start.position).norm() < person.radius + r.radius);
            if let Some(robot) = under {
                let gap = (person.start.position - robot.start.position).norm();
                // a world of one robot says "the robot", as it always has
                let which =
                    if robots.len() == 1 { "the robot".to_string() } else { format!("the robot `{}`", robot.name) };
                self.problem(
                    &path,
                    format!("`{}` starts on top of {which}", person.name),
                    Some(format!("their centres are {gap:.2} m apart; they need {} m", person.radius + robot.radius)),
                );
                continue;
            }
            let (cx, cy) = key(person.start.position);
            let mut other = None;
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for &j in buckets.get(&(cx + dx, cy + dy)).map_or(&[][..], Vec::as_slice) {
                        let o = &people[j];
                        let apart = (o.start.position - person.start.position).norm();
                        if together(o, person) && apart < o.radius + person.radius && other.is_none_or(|k| j < k) {
                            other = Some(j);
                        }
                    }
                }
            }
            if let Some(j) = other {
                self.problem(
                    &path,
                    format!("`{}` starts on top of `{}`", person.name, people[j].name),
                    Some("move one of them, or let one appear after the other leaves".into()),
                );
            }
            buckets.entry((cx, cy)).or_default().push(i);
        }
    }

    pub(super) fn free_spot(&mut self, path: &FieldPath, what: &str, at: Point2<f64>, radius: f64, solids: &Solids) {
        let size = solids.size;
        let inside = !solids.size_known
            || at.x - radius >= 0.0 && at.y - radius >= 0.0 && at.x + radius <= size.x && at.y + radius <= size.y;
        if !inside {
            let message = format!("{what} at ({}, {}) is outside the map", at.x, at.y);
            let hint = if radius > 0.0 {
                format!("the map spans [0, {}] × [0, {}], and a radius of {radius} m must fit in it", size.x, size.y)
            } else {
                format!("the map spans [0, {}] × [0, {}]", size.x, size.y)
            };
            self.problem(path, message, Some(hint));
            return;
        }
        if let Some(solid) = solids.blocking(at, radius) {
            let verb = if radius > 0.0 { "overlaps" } else { "is inside" };
            self.problem(path, format!("{what} at ({}, {}) {verb} {solid}", at.x, at.y), None);
        }
    }

    /// A place name, resolved; a problem with "did you mean" when there is no such place.
    pub(super) fn place_ref(&mut self, path: &FieldPath, name: &str, places: &[Place]) -> Option<Point2<f64>> {
        if let Some(place) = places.iter().find(|p| p.name == name) {
            return Some(place.at);
        }
        let mut names: Vec<&str> = places.iter().map(|p| p.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        let hint = match did_you_mean(name, names.iter().copied()) {
            Some(best) => format!("did you mean `{best}`?"),
            None if names.is_empty() => "this world has no places; add them under `places`".to_string(),
            None => format!("the places are {}", list(&names)),
        };
        self.problem(path, format!("unknown place `{name}`"), Some(hint));
        None
    }
}

impl Solids<'_> {
    /// What a circle at `at` overlaps (a point when `radius` is 0), in words.
    fn blocking(&self, at: Point2<f64>, radius: f64) -> Option<String> {
        let hits = |gap: f64| gap < radius || gap <= 0.0;
        for (i, wall) in self.walls.iter().enumerate() {
            for (a, b) in wall.segments() {
                let gap = (at - closest_on_segment(at, a, b)).norm() - wall.thickness / 2.0;
                if hits(gap) {
                    return Some(format!("the wall `walls[{i}]`"));
                }
            }
        }
        for (i, obstacle) in self.obstacles.iter().enumerate() {
            let gap = match obstacle.shape {
                Shape::Circle { center, radius } => (at - center).norm() - radius,
                Shape::Box { center, half_extents, angle } => {
                    let local = Pose { position: center, heading: angle }.to_local(at);
                    let outside = Vector2::new(
                        (local.x.abs() - half_extents.x).max(0.0),
                        (local.y.abs() - half_extents.y).max(0.0),
                    );
                    outside.norm()
                }
            };
            if hits(gap) {
                return Some(match &obstacle.name {
                    Some(name) => format!("the obstacle `{name}`"),
                    None => format!("the obstacle `obstacles[{i}]`"),
                });
            }
        }
        None
    }
}
