//! The proxemics pictures of `arbor train proxemics --held-out --plots DIR`: one held-out
//! participant's discomfort curves at the study's three angles with each network's
//! prediction (`proxemics_cdfs.png`), and the comfort map around them, as the original's Fig. 7:
//! the chosen model's discomfort all round a person, with its 0.2 and 0.8 contours, the
//! robot's stopping band between them (`proxemics_comfort_map.png`).

use sim::render::{text_height, Anchor, Item, Pen, Picture, Rgba};
use skills::faces::profile::Profile;
use skills::proxemics::features::{grid_distance, POINTS, START, STEP};
use skills::proxemics::network::{crossing, Curve, ProxemicsError, ProxemicsNet};

use crate::proxemics_data::{approach_angle, ANGLES};

const INK: Rgba = Rgba::hex(0x263238);
const MUTED: Rgba = Rgba::hex(0x78909C);
const RULE: Rgba = Rgba::hex(0xCFD8DC);
const WHITE: Rgba = Rgba::hex(0xFFFFFF);
/// The target, and the networks' colours (Okabe–Ito).
const TARGET: Rgba = Rgba::hex(0x000000);
const MODELS: [Rgba; 3] = [Rgba::hex(0xE69F00), Rgba::hex(0x0072B2), Rgba::hex(0xD55E00)];
const TEXT: u32 = 2;

fn text(x: f64, y: f64, text: &str, color: Rgba, anchor: Anchor) -> Item {
    Item::Text { x, y, text: text.to_string(), scale: TEXT, color, anchor }
}

fn line(points: Vec<(f64, f64)>, color: Rgba, width: f64) -> Item {
    Item::Path { points, closed: false, fill: None, pen: Some(Pen::new(color, width)) }
}

/// Three panels, one per study angle: the smoothed curve and each model's.
pub fn cdfs_picture(
    curves: &[Curve],
    models: &[(&str, &ProxemicsNet)],
    participant: usize,
) -> Result<Picture, ProxemicsError> {
    let (width, height) = (1200.0, 440.0);
    let h = f64::from(text_height(TEXT));
    let mut items = vec![text(
        24.0,
        24.0 + h,
        &format!("held-out participant {participant}: discomfort against distance"),
        INK,
        Anchor::Start,
    )];
    let panel = (width - 48.0) / 3.0;
    for (k, degrees) in ANGLES.iter().enumerate() {
        let angle = approach_angle(*degrees);
        let Some(target) = curves.iter().find(|c| (c.angle - angle).abs() < 1e-9) else { continue };
        let (x0, x1) = (24.0 + panel * k as f64 + 56.0, 24.0 + panel * (k as f64 + 1.0) - 16.0);
        let (y0, y1) = (height - 90.0, 24.0 + 3.0 * h);
        let x = |d: f64| x0 + (x1 - x0) * (START - d) / (STEP * (POINTS - 1) as f64);
        let y = |p: f64| y0 + (y1 - y0) * p;
        items.push(Item::Rect { x: x0, y: y1, w: x1 - x0, h: y0 - y1, fill: None, pen: Some(Pen::new(RULE, 1.0)) });
        items.push(text((x0 + x1) / 2.0, y1 - 8.0, &format!("{degrees:.0} degrees"), INK, Anchor::Middle));
        for p in [0.0, 0.5, 1.0] {
            items.push(text(x0 - 8.0, y(p) + h / 2.0, &format!("{p:.1}"), MUTED, Anchor::End));
        }
        for d in [3.0, 2.0, 1.0] {
            items.push(text(x(d), y0 + 8.0 + h, &format!("{d:.0} m"), MUTED, Anchor::Middle));
        }
        let points = |values: &[f64]| -> Vec<(f64, f64)> {
            values.iter().enumerate().map(|(i, v)| (x(grid_distance(i)), y(*v))).collect()
        };
        items.push(line(points(&target.target), TARGET, 3.0));
        for ((_, net), colour) in models.iter().zip(MODELS) {
            let predicted = net.curves(&[(target.profile, angle)])?;
            if let Some(curve) = predicted.first() {
                items.push(line(points(curve), colour, 2.0));
            }
        }
    }
    // the legend along the bottom
    let ly = height - 24.0;
    let mut lx = 80.0;
    for (name, colour) in
        std::iter::once(("smoothed hand raises (target)", TARGET)).chain(models.iter().map(|(n, _)| *n).zip(MODELS))
    {
        items.push(line(vec![(lx, ly - h / 3.0), (lx + 28.0, ly - h / 3.0)], colour, 3.0));
        items.push(text(lx + 36.0, ly, name, INK, Anchor::Start));
        lx += 36.0 + 12.0 * name.len() as f64 + 40.0;
    }
    Ok(Picture { width: width as u32, height: height as u32, background: WHITE, items })
}

/// The comfort map: a top view 5 m across with the person at the middle facing up.
pub fn comfort_map_picture(net: &ProxemicsNet, profile: &Profile) -> Result<Picture, ProxemicsError> {
    let size = 800.0;
    let h = f64::from(text_height(TEXT));
    let top = 24.0 + 3.0 * h;
    let metres = 5.0;
    let scale = 592.0 / metres;
    let (cx, cy) = (size / 2.0, top + metres * scale / 2.0);
    // one curve every 5°, all round
    let angles: Vec<f64> = (0..72).map(|i| f64::from(i) * 5f64.to_radians()).collect();
    let queries: Vec<(Profile, f64)> = angles.iter().map(|a| (*profile, *a)).collect();
    let curves = net.curves(&queries)?;
    let mut items = vec![text(24.0, 24.0 + h, "comfort map of a held-out participant, facing up", INK, Anchor::Start)];
    let cells = 80;
    let cell = metres * scale / f64::from(cells);
    for i in 0..cells {
        for j in 0..cells {
            // the cell's middle in metres, x right, y ahead of the person
            let mx = (f64::from(i) + 0.5) * cell / scale - metres / 2.0;
            let my = metres / 2.0 - (f64::from(j) + 0.5) * cell / scale;
            let distance = mx.hypot(my);
            // relative to where the person faces (ahead = +y), positive to their left (−x)
            let angle = (-mx).atan2(my).rem_euclid(std::f64::consts::TAU);
            let k = ((angle / 5f64.to_radians()).round() as usize) % angles.len();
            let index = ((START - distance) / STEP).round();
            let value = if index < 0.0 {
                0.0
            } else {
                curves[k].get(index as usize).or(curves[k].last()).copied().unwrap_or(1.0)
            };
            let shade = (255.0 - 200.0 * value).round().clamp(0.0, 255.0) as u8;
            let fill = Rgba { r: 255, g: shade, b: shade, a: 255 };
            items.push(Item::Rect {
                x: cx - metres * scale / 2.0 + f64::from(i) * cell,
                y: top + f64::from(j) * cell,
                w: cell + 0.5,
                h: cell + 0.5,
                fill: Some(fill),
                pen: None,
            });
        }
    }
    for (level, colour) in [(0.2, MODELS[1]), (0.5, INK), (0.8, MODELS[2])] {
        let points: Vec<(f64, f64)> = angles
            .iter()
            .zip(&curves)
            .filter_map(|(a, curve)| {
                let d = crossing(curve, level)?;
                Some((cx - d * a.sin() * scale, cy - d * a.cos() * scale))
            })
            .collect();
        items.push(Item::Path { points, closed: true, fill: None, pen: Some(Pen::new(colour, 2.0)) });
    }
    // the person, facing up
    items.push(Item::Circle { cx, cy, r: 0.2 * scale, fill: Some(Rgba::hex(0xE69F00)), pen: Some(Pen::new(INK, 1.0)) });
    items.push(line(vec![(cx, cy), (cx, cy - 0.35 * scale)], INK, 2.0));
    let ly = top + metres * scale + 16.0 + h;
    let legend = [("0.2", MODELS[1]), ("0.5: comfort_distance", INK), ("0.8", MODELS[2])];
    let mut lx = 24.0;
    for (name, colour) in legend {
        items.push(line(vec![(lx, ly - h / 3.0), (lx + 24.0, ly - h / 3.0)], colour, 3.0));
        items.push(text(lx + 30.0, ly, name, INK, Anchor::Start));
        lx += 30.0 + 12.0 * name.len() as f64 + 24.0;
    }
    items.push(text(size - 24.0, ly + h + 10.0, "5 m across; red = uncomfortable", MUTED, Anchor::End));
    Ok(Picture { width: size as u32, height: (ly + 2.0 * h + 20.0) as u32, background: WHITE, items })
}
