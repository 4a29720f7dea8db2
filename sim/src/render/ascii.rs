//! A top view of the world in plain characters, for terminals (the REPL, `arbor sim --ascii`).
//!
//! A terminal cell is about twice as tall as it is wide, so a cell covers `w` metres across
//! and `2w` metres down: circles stay round. North (world +y) is up. What is drawn in a cell,
//! strongest first: the robot as an arrow along its heading (`>` `^` `<` `v`), its arm tip
//! `*`, people as `1`–`9` then `A`–`Z` (their place in the world file), places by the first
//! letter of their name, obstacles `%`, walls `#`. A legend under the map says who is who.

use crate::geometry::{Point2, Pose, Vector2};
use crate::scenario::{Scenario, Shape};
use crate::state::{Activity, PersonState, RobotState};

/// The map framed in `+-|`, fitting in `cols` × `rows` characters, then legend lines no
/// wider than `cols` (at least 40).
pub fn ascii(scenario: &Scenario, robot: &RobotState, people: &[PersonState], cols: usize, rows: usize) -> String {
    ascii_robots(scenario, &[robot], people, cols, rows)
}

/// [`ascii`] with every robot of the world (the first first), each drawn alike; with
/// several, the legend names each.
pub fn ascii_robots(
    scenario: &Scenario,
    robots: &[&RobotState],
    people: &[PersonState],
    cols: usize,
    rows: usize,
) -> String {
    let size_x = if scenario.size.x.is_finite() && scenario.size.x > 0.0 { scenario.size.x } else { 1.0 };
    let size_y = if scenario.size.y.is_finite() && scenario.size.y > 0.0 { scenario.size.y } else { 1.0 };
    let inner_cols = cols.saturating_sub(2).max(1);
    let inner_rows = rows.saturating_sub(2).max(1);
    let cell_w = (size_x / inner_cols as f64).max(size_y / (2.0 * inner_rows as f64));
    let cell_h = 2.0 * cell_w;
    let grid = Grid {
        cols: ((size_x / cell_w - 1e-9).ceil() as usize).clamp(1, inner_cols),
        rows: ((size_y / cell_h - 1e-9).ceil() as usize).clamp(1, inner_rows),
        cell_w,
        cell_h,
        size_y,
    };
    let mut cells = vec![vec![' '; grid.cols]; grid.rows];

    // Weakest first, so that stronger marks overwrite.
    let step = cell_w.min(cell_h) / 3.0;
    for wall in &scenario.walls {
        for (a, b) in wall.segments() {
            let along = b - a;
            let len = along.norm();
            let normal = if len > 1e-12 { Vector2::new(-along.y, along.x) / len } else { Vector2::zeros() };
            let n = (len / step).ceil().max(1.0) as usize;
            let across = (wall.thickness / step).ceil().max(1.0) as usize;
            for i in 0..=n {
                let on = a + along * (i as f64 / n as f64);
                for j in 0..=across {
                    let offset = (j as f64 / across as f64 - 0.5) * wall.thickness.min(cell_w);
                    grid.mark(&mut cells, on + normal * offset, '#');
                }
            }
        }
    }
    for obstacle in &scenario.obstacles {
        let center = match obstacle.shape {
            Shape::Box { center, .. } | Shape::Circle { center, .. } => center,
        };
        for (r, row) in cells.iter_mut().enumerate() {
            for (c, cell) in row.iter_mut().enumerate() {
                if grid.touches(c, r, &obstacle.shape) {
                    *cell = '%';
                }
            }
        }
        // A small obstacle still shows, even when it covers no cell's centre.
        grid.mark(&mut cells, center, '%');
    }
    let letters = place_letters(scenario);
    for (place, letter) in scenario.places.iter().zip(&letters) {
        grid.mark(&mut cells, place.at, *letter);
    }
    for person in people.iter().filter(|p| p.present()) {
        grid.mark(&mut cells, person.position, person_char(person.id));
    }
    for robot in robots {
        if grid.cell(robot.arm_tip()) != grid.cell(robot.pose.position) {
            grid.mark(&mut cells, robot.arm_tip(), '*');
        }
        grid.mark(&mut cells, robot.pose.position, heading_char(robot.pose));
    }

    let mut out = String::with_capacity((grid.cols + 3) * (grid.rows + 6));
    let rule = format!("+{}+\n", "-".repeat(grid.cols));
    out.push_str(&rule);
    for row in &cells {
        out.push('|');
        out.extend(row.iter());
        out.push_str("|\n");
    }
    out.push_str(&rule);

    let width = cols.max(40);
    let mut first: Vec<String> = robots
        .iter()
        .enumerate()
        .map(|(index, robot)| {
            let deg = stdx::angle::wrap(robot.pose.heading).to_degrees().round() as i64;
            let name = match scenario.robot_at(index) {
                Some(spec) if robots.len() > 1 => spec.name.as_str(),
                Some(_) | None => "robot",
            };
            format!(
                "{} {name} at ({:.1}, {:.1}) heading {deg} deg",
                heading_char(robot.pose),
                robot.pose.position.x,
                robot.pose.position.y
            )
        })
        .collect();
    first.extend(["* arm tip".to_owned(), format!("1 col = {:.2} m", cell_w)]);
    if !scenario.walls.is_empty() {
        first.push("# wall".to_owned());
    }
    if !scenario.obstacles.is_empty() {
        first.push("% obstacle".to_owned());
    }
    wrap(&mut out, &first, width);
    let who: Vec<String> = people
        .iter()
        .map(|p| {
            let doing = match p.activity {
                Activity::Absent => "not here",
                Activity::Standing => "standing",
                Activity::Walking => "walking",
                Activity::Touching => "touching",
            };
            format!("{} {} ({doing})", person_char(p.id), p.name)
        })
        .collect();
    wrap(&mut out, &who, width);
    let places: Vec<String> =
        scenario.places.iter().zip(&letters).map(|(p, letter)| format!("{letter} {}", p.name)).collect();
    wrap(&mut out, &places, width);
    out
}

/// A lower-case letter for each place, different from the other places' where the name
/// allows: the first word's initial, else another word's, else any letter of the name
/// (`platform 1` p, `platform 2` l); `?` when none is left. Never a digit: digits are people.
fn place_letters(scenario: &Scenario) -> Vec<char> {
    let mut used: Vec<char> = Vec::new();
    let mut out = Vec::new();
    for place in &scenario.places {
        let name = place.name.to_lowercase();
        let initials = name.split(|c: char| !c.is_alphanumeric()).filter_map(|w| w.chars().next());
        let candidates: Vec<char> = initials.chain(name.chars()).filter(|c| c.is_ascii_lowercase()).collect();
        let letter = candidates
            .iter()
            .copied()
            .find(|c| !used.contains(c))
            .or_else(|| candidates.first().copied())
            .unwrap_or('?');
        used.push(letter);
        out.push(letter);
    }
    out
}

/// `1`–`9` for the first nine people, then `A`–`Z`, then `@`.
fn person_char(id: usize) -> char {
    match id {
        0..=8 => char::from(b'1' + id as u8),
        9..=34 => char::from(b'A' + (id - 9) as u8),
        _ => '@',
    }
}

/// The arrow closest to the pose's heading.
fn heading_char(pose: Pose) -> char {
    let deg = stdx::angle::wrap(pose.heading).to_degrees();
    if (-45.0..45.0).contains(&deg) {
        '>'
    } else if (45.0..135.0).contains(&deg) {
        '^'
    } else if (-135.0..-45.0).contains(&deg) {
        'v'
    } else {
        '<'
    }
}

fn inside(shape: &Shape, p: Point2<f64>) -> bool {
    match *shape {
        Shape::Box { center, half_extents, angle } => {
            let local = Pose { position: center, heading: angle }.to_local(p);
            local.x.abs() <= half_extents.x && local.y.abs() <= half_extents.y
        }
        Shape::Circle { center, radius } => (p - center).norm() <= radius,
    }
}

/// Cells of `cell_w` × `cell_h` metres; row 0 at the top of the map.
struct Grid {
    cols: usize,
    rows: usize,
    cell_w: f64,
    cell_h: f64,
    size_y: f64,
}

impl Grid {
    /// The cell a point falls in, points off the map clamped to its edge.
    fn cell(&self, p: Point2<f64>) -> (usize, usize) {
        let c = (p.x / self.cell_w).floor();
        let r = ((self.size_y - p.y) / self.cell_h).floor();
        let clamp = |v: f64, n: usize| if v.is_finite() { v.clamp(0.0, (n - 1) as f64) as usize } else { 0 };
        (clamp(c, self.cols), clamp(r, self.rows))
    }

    fn center(&self, c: usize, r: usize) -> Point2<f64> {
        Point2::new((c as f64 + 0.5) * self.cell_w, self.size_y - (r as f64 + 0.5) * self.cell_h)
    }

    /// Whether any of nine points spread over the cell lies inside `shape`: a counter
    /// thinner than a row still shows as a bar, without fattening it by a whole cell.
    fn touches(&self, c: usize, r: usize, shape: &Shape) -> bool {
        let center = self.center(c, r);
        [-1.0, 0.0, 1.0].iter().any(|&i| {
            [-1.0, 0.0, 1.0]
                .iter()
                .any(|&j| inside(shape, center + Vector2::new(i * self.cell_w / 3.0, j * self.cell_h / 3.0)))
        })
    }

    fn mark(&self, cells: &mut [Vec<char>], p: Point2<f64>, ch: char) {
        let (c, r) = self.cell(p);
        if let Some(cell) = cells.get_mut(r).and_then(|row| row.get_mut(c)) {
            *cell = ch;
        }
    }
}

/// `parts` joined by three blanks, broken into lines no wider than `width` characters.
fn wrap(out: &mut String, parts: &[String], width: usize) {
    let mut line = String::new();
    for part in parts {
        let extra = if line.is_empty() { 0 } else { 3 };
        if !line.is_empty() && line.chars().count() + extra + part.chars().count() > width {
            out.push_str(&line);
            out.push('\n');
            line.clear();
        }
        if !line.is_empty() {
            line.push_str("   ");
        }
        line.push_str(part);
    }
    if !line.is_empty() {
        out.push_str(&line);
        out.push('\n');
    }
}
