//! What goes around the map: the scale bar and the legend.

use super::{
    bump_marker, format_metres, person_color, touch_marker, Anchor, Cap, Frame, Item, Pen, Rgba, Sizes, Tally, INK,
    OBSTACLE_EDGE, OBSTACLE_FILL, PLACE, ROBOT, ROBOT_EDGE, WALL, WHITE,
};
use crate::scenario::{Behaviour, Scenario, TouchKind};

/// A bar of a round length (1, 2, 5, 10… m) at the bottom left, labelled.
pub(super) fn scale_bar(out: &mut Vec<Item>, frame: &Frame, sizes: &Sizes, base: f64) {
    let limit = 160.0 * sizes.u.max(0.75);
    let metres =
        [100.0, 50.0, 20.0, 10.0, 5.0, 2.0, 1.0, 0.5].into_iter().find(|m| m * frame.k <= limit).unwrap_or(0.5);
    let len = metres * frame.k;
    let x = sizes.margin;
    let y = base - sizes.char_h(sizes.text) / 2.0;
    let tick = f64::from(3 * sizes.text);
    let pen = Pen::new(INK, 2.0 * sizes.u).cap(Cap::Square);
    out.push(Item::Group("scale"));
    out.push(Item::Path {
        points: vec![(x, y - tick), (x, y), (x + len, y), (x + len, y - tick)],
        closed: false,
        fill: None,
        pen: Some(pen),
    });
    out.push(Item::Text {
        x: x + len + f64::from(4 * sizes.text),
        y: base,
        text: format!("{} m", format_metres(metres)),
        scale: sizes.text,
        color: INK,
        anchor: Anchor::Start,
    });
    out.push(Item::EndGroup);
}

/// What the legend shows for an entry.
#[derive(Clone, Copy, Debug)]
enum Icon {
    Robot,
    Person(Rgba),
    Place,
    Obstacle,
    Wall,
    Speech,
    Touch,
    Bump,
}

/// The legend in rows under the map; returns the bottom of its last row.
pub(super) fn legend(
    out: &mut Vec<Item>,
    scenario: &Scenario,
    tally: &Tally,
    sizes: &Sizes,
    width: f64,
    top: f64,
) -> f64 {
    let mut entries = vec![(Icon::Robot, "robot (faded: start)".to_owned())];
    for (i, person) in scenario.people.iter().enumerate() {
        let mut text = person.name.clone();
        match &person.behaviour {
            Behaviour::Interaction { scenario, .. } => {
                text.push_str(": ");
                text.push_str(scenario.name());
            }
            Behaviour::Stand { .. }
            | Behaviour::Waypoints { .. }
            | Behaviour::GoTo { .. }
            | Behaviour::Wander { .. }
            | Behaviour::Reshapable { .. } => {}
        }
        if let Some(touch) = person.touch {
            text.push_str(match touch.kind {
                TouchKind::Touch => " (touches)",
                TouchKind::Feint => " (feints)",
            });
        }
        entries.push((Icon::Person(person_color(i)), text));
    }
    if !scenario.places.is_empty() {
        entries.push((Icon::Place, "place".to_owned()));
    }
    if !scenario.obstacles.is_empty() {
        entries.push((Icon::Obstacle, "obstacle".to_owned()));
    }
    if !scenario.walls.is_empty() {
        entries.push((Icon::Wall, "wall".to_owned()));
    }
    if tally.said + tally.robot_said > 0 {
        entries.push((Icon::Speech, "speech".to_owned()));
    }
    if tally.touches > 0 {
        entries.push((Icon::Touch, "touch".to_owned()));
    }
    if tally.bumps > 0 {
        entries.push((Icon::Bump, "bump".to_owned()));
    }

    let s = sizes.text;
    let u = sizes.u;
    let ch = sizes.char_h(s);
    let icon_w = 3.0 * ch;
    let row_h = ch * 2.2;
    let left = sizes.margin;
    let right = width - sizes.margin;
    let (mut x, mut y) = (left, top);
    out.push(Item::Group("legend"));
    for (icon, text) in entries {
        let item_w = icon_w + f64::from(3 * s) + sizes.text_w(&text, s);
        if x > left && x + item_w > right {
            x = left;
            y += row_h;
        }
        let mid = y + ch / 2.0;
        let (ix, iy) = (x + icon_w / 2.0, mid);
        match icon {
            Icon::Robot => {
                let r = ch * 0.7;
                out.push(Item::Circle { cx: ix, cy: iy, r, fill: Some(ROBOT), pen: Some(Pen::new(ROBOT_EDGE, u)) });
                out.push(Item::Path {
                    points: vec![(ix + r * 0.85, iy), (ix - r * 0.35, iy - r * 0.5), (ix - r * 0.35, iy + r * 0.5)],
                    closed: true,
                    fill: Some(WHITE),
                    pen: None,
                });
            }
            Icon::Person(color) => {
                out.push(Item::Path {
                    points: vec![(x, iy), (x + icon_w - ch * 0.6, iy)],
                    closed: false,
                    fill: None,
                    pen: Some(Pen::new(color, 2.0 * u)),
                });
                out.push(Item::Circle { cx: x + icon_w - ch * 0.6, cy: iy, r: ch * 0.5, fill: Some(color), pen: None });
            }
            Icon::Place => {
                out.push(Item::Circle {
                    cx: ix,
                    cy: iy,
                    r: ch * 0.7,
                    fill: Some(PLACE.alpha(22)),
                    pen: Some(Pen::new(PLACE, 1.5 * u).dashed(4.0 * u, 3.0 * u)),
                });
            }
            Icon::Obstacle => {
                out.push(Item::Rect {
                    x: x + icon_w * 0.2,
                    y,
                    w: icon_w * 0.6,
                    h: ch,
                    fill: Some(OBSTACLE_FILL),
                    pen: Some(Pen::new(OBSTACLE_EDGE, u).cap(Cap::Square)),
                });
            }
            Icon::Wall => {
                out.push(Item::Path {
                    points: vec![(x + icon_w * 0.1, iy), (x + icon_w * 0.9, iy)],
                    closed: false,
                    fill: None,
                    pen: Some(Pen::new(WALL, ch * 0.5).cap(Cap::Square)),
                });
            }
            Icon::Speech => {
                let m = ch * 0.6;
                out.push(Item::Path {
                    points: vec![(ix, iy - m), (ix + m, iy), (ix, iy + m), (ix - m, iy)],
                    closed: true,
                    fill: Some(INK),
                    pen: None,
                });
            }
            Icon::Touch => touch_marker(out, (ix, iy), ch * 0.45, u),
            Icon::Bump => bump_marker(out, (ix, iy), ch * 0.45),
        }
        out.push(Item::Text {
            x: x + icon_w + f64::from(2 * s),
            y: y + ch,
            text,
            scale: s,
            color: INK,
            anchor: Anchor::Start,
        });
        x += item_w + f64::from(8 * s);
    }
    out.push(Item::EndGroup);
    y + ch
}
