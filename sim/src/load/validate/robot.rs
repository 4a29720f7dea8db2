//! The robot's checks: where it starts, its sensors and its arm.

use super::{field_name, out_of_limits, Cx, Solids, MAX_GRID_CELLS, MAX_SCAN_RAYS};
use crate::geometry::Pose;
use crate::load::file::{ArmFile, CameraFile, GridFile, LinkFile, RobotFile, ScanFile, Start, SweepFile};
use crate::load::locate::FieldPath;
use crate::scenario::{
    ArmMotion, ArmSpec, ArmSweep, CameraSpec, GridSpec, JointNoise, LinkSpec, Place, RobotSpec, ScanSpec,
};

impl Cx {
    pub(super) fn start(&mut self, path: &FieldPath, start: Start, places: &[Place]) -> Option<Pose> {
        match start {
            Start::Place(name) => {
                let at = self.place_ref(path, &name, places)?;
                let heading = places.iter().find(|p| p.name == name).and_then(|p| p.heading).unwrap_or(0.0);
                Some(Pose { position: at, heading })
            }
            Start::Pose(pose) => {
                let at = self.point(&path.key("at"), pose.at);
                let heading = self.angle(&path.key("heading"), pose.heading, 0.0, None);
                Some(Pose { position: at, heading })
            }
        }
    }

    pub(super) fn robot(&mut self, path: &FieldPath, robot: RobotFile, places: &[Place], solids: &Solids) -> RobotSpec {
        let d = RobotSpec::default();
        let radius = self.positive(&path.key("radius"), robot.radius, d.radius);
        let start = match robot.start {
            Some(start) => {
                let p = path.key("start");
                let pose = self.start(&p, start, places);
                if let Some(pose) = pose {
                    self.free_spot(&p, "the robot", pose.position, radius, solids);
                }
                pose.unwrap_or(Pose::new(solids.size.x / 2.0, solids.size.y / 2.0, 0.0))
            }
            None => {
                let pose = match places.iter().find(|p| p.name == "home") {
                    Some(home) => Pose { position: home.at, heading: home.heading.unwrap_or(0.0) },
                    None => Pose::new(solids.size.x / 2.0, solids.size.y / 2.0, 0.0),
                };
                let what = "the robot (starting at its default spot)";
                self.free_spot(path, what, pose.position, radius, solids);
                pose
            }
        };
        RobotSpec {
            name: d.name,
            start,
            radius,
            max_speed: self.positive(&path.key("max_speed"), robot.max_speed, d.max_speed),
            max_turn_rate: self.positive_deg(&path.key("max_turn_rate"), robot.max_turn_rate, d.max_turn_rate),
            max_accel: self.positive(&path.key("max_accel"), robot.max_accel, d.max_accel),
            max_turn_accel: self.positive_deg(&path.key("max_turn_accel"), robot.max_turn_accel, d.max_turn_accel),
            camera: self.camera(&path.key("camera"), robot.camera.unwrap_or_default()),
            scan: self.scan(&path.key("scan"), robot.scan.unwrap_or_default()),
            grid: self.grid(&path.key("grid"), robot.grid.unwrap_or_default()),
            arm: self.arm(&path.key("arm"), robot.arm.unwrap_or_default()),
            earshot: self.positive(&path.key("earshot"), robot.earshot, d.earshot),
        }
    }

    pub(super) fn camera(&mut self, path: &FieldPath, camera: CameraFile) -> CameraSpec {
        let d = CameraSpec::default();
        CameraSpec {
            // A pinhole camera sees less than a half-plane.
            fov: self.angle(&path.key("fov"), camera.fov, d.fov.to_degrees(), Some((0.0, 179.0))),
            range: self.positive(&path.key("range"), camera.range, d.range),
            height: self.positive(&path.key("height"), camera.height, d.height),
            tilt: self.angle(&path.key("tilt"), camera.tilt, d.tilt.to_degrees(), Some((-45.0, 45.0))),
            width_px: d.width_px,
            height_px: d.height_px,
            pixel_noise: self.non_negative(&path.key("pixel_noise"), camera.pixel_noise, d.pixel_noise),
            embedding_noise: self.non_negative(&path.key("embedding_noise"), camera.embedding_noise, d.embedding_noise),
            max_face_angle: self.angle(
                &path.key("max_face_angle"),
                camera.max_face_angle,
                d.max_face_angle.to_degrees(),
                Some((0.0, 180.0)),
            ),
        }
    }

    pub(super) fn scan(&mut self, path: &FieldPath, scan: ScanFile) -> ScanSpec {
        let d = ScanSpec::default();
        let rays = self.count(&path.key("rays"), scan.rays, d.rays, MAX_SCAN_RAYS);
        ScanSpec {
            rays,
            fov: self.angle(&path.key("fov"), scan.fov, d.fov.to_degrees(), Some((0.0, 360.0))),
            range: self.positive(&path.key("range"), scan.range, d.range),
            noise: self.non_negative(&path.key("noise"), scan.noise, d.noise),
        }
    }

    pub(super) fn grid(&mut self, path: &FieldPath, grid: GridFile) -> GridSpec {
        let d = GridSpec::default();
        GridSpec {
            cells: self.count(&path.key("cells"), grid.cells, d.cells, MAX_GRID_CELLS),
            resolution: self.positive(&path.key("resolution"), grid.resolution, d.resolution),
            noise: self.non_negative(&path.key("noise"), grid.noise, d.noise),
        }
    }

    /// A whole number from 1 to `max`.
    pub(super) fn count(&mut self, path: &FieldPath, v: Option<u32>, default: u32, max: u32) -> u32 {
        match v {
            None => default,
            Some(0) => {
                self.problem(path, format!("`{}` must be at least 1, found 0", field_name(path)), None);
                default
            }
            Some(n) if n > max => {
                self.problem(path, format!("`{}` is too large: {n}", field_name(path)), Some(format!("at most {max}")));
                default
            }
            Some(n) => n,
        }
    }

    pub(super) fn arm(&mut self, path: &FieldPath, arm: ArmFile) -> ArmSpec {
        let d = ArmSpec::default();
        let mount = match arm.mount {
            Some(m) => self.point(&path.key("mount"), m).coords,
            None => d.mount,
        };
        let inline = arm.inline_link();
        let links: Vec<(LinkSpec, (f64, f64))> = match (arm.links, inline) {
            (Some(links), inline) => {
                if inline.is_some() {
                    self.problem(
                        path,
                        "the arm gives `links` and also a link's fields of its own",
                        Some("with `links`, give `length`, `min`, `max` and the rest in each link".into()),
                    );
                }
                if links.is_empty() {
                    self.problem(&path.key("links"), "an arm needs at least one link", None);
                }
                links.into_iter().enumerate().map(|(i, link)| self.link(&path.key("links").index(i), link)).collect()
            }
            (None, Some(link)) => vec![self.link(path, link)],
            (None, None) => vec![(LinkSpec::default(), (-90.0, 90.0))],
        };
        // the first joint's stops in degrees, as written, for the sweep and the commands
        let (min, max) = links.first().map_or((-90.0, 90.0), |(_, degrees)| *degrees);
        self.arm_limits = (min, max);
        let links: Vec<LinkSpec> = links.into_iter().map(|(link, _)| link).collect();
        let links = if links.is_empty() { d.links } else { links };
        let sweep = arm.sweep.map(|s| self.sweep(&path.key("sweep"), s, min, max));
        let motion = match (sweep, arm.babble) {
            (Some(_), Some(true)) => {
                self.problem(
                    &path.key("babble"),
                    "the arm cannot both sweep and babble",
                    Some("drop `sweep` or `babble`".into()),
                );
                sweep.map(ArmMotion::Sweep)
            }
            (Some(sweep), _) => Some(ArmMotion::Sweep(sweep)),
            (None, Some(true)) => Some(ArmMotion::Babble),
            (None, Some(false) | None) => None,
        };
        let noise = arm.noise.map_or(d.noise, |n| {
            let p = path.key("noise");
            JointNoise {
                angle: self.non_negative(&p.key("angle"), n.angle, d.noise.angle.to_degrees()).to_radians(),
                velocity: self.non_negative(&p.key("velocity"), n.velocity, d.noise.velocity.to_degrees()).to_radians(),
                torque: self.non_negative(&p.key("torque"), n.torque, d.noise.torque),
            }
        });
        ArmSpec { mount, links, motion, noise }
    }

    /// One joint and its link (degrees in, radians out), with its stops in degrees.
    fn link(&mut self, path: &FieldPath, link: LinkFile) -> (LinkSpec, (f64, f64)) {
        let d = LinkSpec::default();
        let mut min = self.number(&path.key("min"), link.min, -90.0);
        let mut max = self.number(&path.key("max"), link.max, 90.0);
        if min > max {
            self.problem(
                &path.key("min"),
                format!("the arm's `min` ({min}°) is above its `max` ({max}°)"),
                Some("swap them, or widen the range".into()),
            );
            (min, max) = (-90.0, 90.0);
        }
        let start = self.number(&path.key("start"), link.start, 0.0_f64.clamp(min, max));
        if !(min..=max).contains(&start) {
            self.problem(&path.key("start"), out_of_limits("the arm's `start`", start, min, max), None);
        }
        let spec = LinkSpec {
            length: self.positive(&path.key("length"), link.length, d.length),
            mass: self.positive(&path.key("mass"), link.mass, d.mass),
            min_angle: min.to_radians(),
            max_angle: max.to_radians(),
            max_velocity: self.positive_deg(&path.key("max_velocity"), link.max_velocity, d.max_velocity),
            max_accel: self.positive_deg(&path.key("max_accel"), link.max_accel, d.max_accel),
            max_torque: self.positive(&path.key("max_torque"), link.max_torque, d.max_torque),
            start_angle: start.clamp(min, max).to_radians(),
        };
        (spec, (min, max))
    }

    /// A sweep within the arm's limits (degrees in, radians out).
    pub(super) fn sweep(&mut self, path: &FieldPath, sweep: SweepFile, min: f64, max: f64) -> ArmSweep {
        let from = self.number(&path.key("from"), Some(sweep.from), 0.0);
        let to = self.number(&path.key("to"), Some(sweep.to), 0.0);
        for (key, v) in [("from", from), ("to", to)] {
            if !(min..=max).contains(&v) {
                self.problem(&path.key(key), out_of_limits(&format!("the sweep's `{key}`"), v, min, max), None);
            }
        }
        let period = self.positive(&path.key("period"), Some(sweep.period), 4.0);
        ArmSweep { from: from.clamp(min, max).to_radians(), to: to.clamp(min, max).to_radians(), period }
    }
}
