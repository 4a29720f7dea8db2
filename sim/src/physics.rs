//! The rapier2d side of the world, behind one façade: bodies, colliders and one `step`.
//!
//! - walls and obstacles are fixed colliders;
//! - each robot is a dynamic body whose wheel velocities are set every step, so walls and
//!   other robots stop it and people can shove it, as they would a real base;
//! - people are kinematic bodies moved by the social-force walk; each has a small hand
//!   collider that touches but never pushes;
//! - each of the arm's links is a sensor capsule on its own kinematic body, placed from
//!   the joint angles.
//!
//! Rapier works in f32 and glam; the rest of the simulator in f64 and nalgebra. The
//! conversions live here and nowhere else.

use crate::geometry::{Point2, Pose, Vector2};
use crate::scenario::{Scenario, Shape};
use rapier2d::math::{Pose2, Vec2};
use rapier2d::prelude::{
    ActiveCollisionTypes, ColliderBuilder, ColliderHandle, Group, InteractionGroups, InteractionTestMode, PhysicsWorld,
    QueryFilter, Ray, RigidBodyBuilder, RigidBodyHandle,
};

/// Collision groups: what may touch what.
const STATIC: Group = Group::GROUP_1;
const ROBOT: Group = Group::GROUP_2;
const PERSON: Group = Group::GROUP_3;
const HAND: Group = Group::GROUP_4;
const ARM: Group = Group::GROUP_5;

/// The robot's mass, kg: heavy enough that a brush does not spin it, light enough that a
/// person walking into it moves it.
const ROBOT_MASS: f32 = 40.0;
/// Radius of a hand, metres.
pub const HAND_RADIUS: f64 = 0.05;
/// Radius of the arm's links, metres.
pub const ARM_RADIUS: f64 = 0.04;

fn groups(member: Group, filter: Group) -> InteractionGroups {
    InteractionGroups::new(member, filter, InteractionTestMode::And)
}

fn vec2(v: Vector2<f64>) -> Vec2 {
    Vec2::new(v.x as f32, v.y as f32)
}

fn point(p: Point2<f64>) -> Vec2 {
    Vec2::new(p.x as f32, p.y as f32)
}

/// One robot's body and its arm's links.
struct RobotBodies {
    body: RigidBodyHandle,
    collider: ColliderHandle,
    /// One body and capsule per link, from the shoulder out.
    arm: Vec<(RigidBodyHandle, ColliderHandle)>,
}

struct PersonBodies {
    body: RigidBodyHandle,
    collider: ColliderHandle,
    hand_body: RigidBodyHandle,
    hand: ColliderHandle,
}

/// The physics of one world.
pub struct Physics {
    world: PhysicsWorld,
    /// The robots in the scenario's order, the first first.
    robots: Vec<RobotBodies>,
    people: Vec<PersonBodies>,
    statics: Vec<ColliderHandle>,
}

impl Physics {
    /// Builds bodies for the map, the robot and every person (people start disabled until
    /// they appear).
    pub fn new(scenario: &Scenario, dt: f64) -> Physics {
        let mut world = PhysicsWorld::new();
        world.gravity = Vec2::ZERO;
        world.integration_parameters.dt = dt as f32;

        let ground = world.insert_body(RigidBodyBuilder::fixed());
        let mut statics = Vec::new();
        let static_groups = groups(STATIC, ROBOT | PERSON);
        for wall in &scenario.walls {
            for (a, b) in wall.segments() {
                let half = (b - a) / 2.0;
                let len = half.norm();
                if len <= f64::EPSILON {
                    continue;
                }
                let mid = a + half;
                let angle = half.y.atan2(half.x);
                let collider = ColliderBuilder::cuboid(len as f32, (wall.thickness / 2.0) as f32)
                    .position(Pose2::new(point(mid), angle as f32))
                    .collision_groups(static_groups);
                statics.push(world.colliders.insert_with_parent(collider, ground, &mut world.bodies));
            }
        }
        // The map's edge is a wall just outside it, so nothing drives off the map.
        let (w, h) = (scenario.size.x as f32, scenario.size.y as f32);
        let rim = 0.5;
        for (center, half) in [
            (Vec2::new(w / 2.0, -rim), Vec2::new(w / 2.0 + 2.0 * rim, rim)),
            (Vec2::new(w / 2.0, h + rim), Vec2::new(w / 2.0 + 2.0 * rim, rim)),
            (Vec2::new(-rim, h / 2.0), Vec2::new(rim, h / 2.0 + 2.0 * rim)),
            (Vec2::new(w + rim, h / 2.0), Vec2::new(rim, h / 2.0 + 2.0 * rim)),
        ] {
            let collider = ColliderBuilder::cuboid(half.x, half.y).translation(center).collision_groups(static_groups);
            statics.push(world.colliders.insert_with_parent(collider, ground, &mut world.bodies));
        }
        for obstacle in &scenario.obstacles {
            let collider = match obstacle.shape {
                Shape::Box { center, half_extents, angle } => {
                    ColliderBuilder::cuboid(half_extents.x as f32, half_extents.y as f32)
                        .position(Pose2::new(point(center), angle as f32))
                }
                Shape::Circle { center, radius } => ColliderBuilder::ball(radius as f32).translation(point(center)),
            };
            let collider = collider.collision_groups(static_groups);
            statics.push(world.colliders.insert_with_parent(collider, ground, &mut world.bodies));
        }

        let first_robot = insert_robot(&mut world, &scenario.robot);

        let mut people = Vec::new();
        for person in &scenario.people {
            let (body, collider) = world.insert(
                RigidBodyBuilder::kinematic_position_based()
                    .pose(Pose2::new(point(person.start.position), person.start.heading as f32))
                    .enabled(false),
                ColliderBuilder::ball(person.radius as f32)
                    .collision_groups(groups(PERSON, STATIC | ROBOT | ARM))
                    .solver_groups(groups(PERSON, ROBOT)),
            );
            let (hand_body, hand) = world.insert(
                RigidBodyBuilder::kinematic_position_based().translation(point(person.start.position)).enabled(false),
                ColliderBuilder::ball(HAND_RADIUS as f32)
                    .sensor(true)
                    .active_collision_types(ActiveCollisionTypes::all())
                    .collision_groups(groups(HAND, ROBOT | ARM)),
            );
            people.push(PersonBodies { body, collider, hand_body, hand });
        }
        // The other robots come after everything a world of one robot holds, so that such a
        // world's bodies, and so its simulation, are exactly what they were.
        let mut robots = vec![first_robot];
        for spec in &scenario.other_robots {
            robots.push(insert_robot(&mut world, spec));
        }

        Physics { world, robots, people, statics }
    }

    fn robot(&self, robot: usize) -> Option<&RobotBodies> {
        self.robots.get(robot)
    }

    /// Sets robot `robot`'s wheel velocities for the coming step.
    pub fn drive(&mut self, robot: usize, pose: &Pose, speed: f64, turn_rate: f64) {
        let Some(handle) = self.robot(robot).map(|r| r.body) else { return };
        if let Some(body) = self.world.bodies.get_mut(handle) {
            body.set_linvel(vec2(pose.forward() * speed), true);
            body.set_angvel(turn_rate as f32, true);
        }
    }

    /// Places robot `robot`'s arm's links between `points` (the shoulder, each joint, the
    /// tip) for the coming step.
    pub fn place_arm(&mut self, robot: usize, points: &[Point2<f64>]) {
        let Some(links) = self.robots.get(robot).map(|r| r.arm.clone()) else { return };
        for (&(handle, _), ends) in links.iter().zip(points.windows(2)) {
            let mid = nalgebra::center(&ends[0], &ends[1]);
            let d = ends[1] - ends[0];
            if let Some(body) = self.world.bodies.get_mut(handle) {
                body.set_next_kinematic_position(Pose2::new(point(mid), d.y.atan2(d.x) as f32));
            }
        }
    }

    /// Shows or hides a person (before they appear and after they leave).
    pub fn set_present(&mut self, person: usize, present: bool) {
        if let Some(p) = self.people.get(person) {
            for handle in [p.body, p.hand_body] {
                if let Some(body) = self.world.bodies.get_mut(handle) {
                    body.set_enabled(present);
                }
            }
        }
    }

    /// Teleports a person (when they appear).
    pub fn place_person(&mut self, person: usize, position: Point2<f64>, hand: Point2<f64>) {
        if let Some(p) = self.people.get(person) {
            if let Some(body) = self.world.bodies.get_mut(p.body) {
                body.set_translation(point(position), true);
            }
            if let Some(body) = self.world.bodies.get_mut(p.hand_body) {
                body.set_translation(point(hand), true);
            }
        }
    }

    /// Moves a person and their hand for the coming step.
    pub fn move_person(&mut self, person: usize, position: Point2<f64>, hand: Point2<f64>) {
        if let Some(p) = self.people.get(person) {
            if let Some(body) = self.world.bodies.get_mut(p.body) {
                body.set_next_kinematic_translation(point(position));
            }
            if let Some(body) = self.world.bodies.get_mut(p.hand_body) {
                body.set_next_kinematic_translation(point(hand));
            }
        }
    }

    /// Advances physics by one step.
    pub fn step(&mut self) {
        self.world.step();
    }

    /// Robot `robot`'s pose after the last step.
    pub fn robot_pose(&self, robot: usize) -> Option<Pose> {
        let body = self.world.bodies.get(self.robot(robot)?.body)?;
        let t = body.translation();
        Some(Pose::new(f64::from(t.x), f64::from(t.y), f64::from(body.rotation().angle())))
    }

    /// Whether robot `robot`'s body touches a wall, an obstacle or another robot now.
    pub fn robot_touches_static(&self, robot: usize) -> bool {
        let Some(me) = self.robot(robot) else { return false };
        let others = self.robots.iter().enumerate().filter(|&(i, _)| i != robot).map(|(_, r)| r.collider);
        self.statics.iter().copied().chain(others).any(|s| {
            self.world.narrow_phase.contact_pair(me.collider, s).is_some_and(|pair| pair.has_any_active_contact())
        })
    }

    /// Whether a person's body touches robot `robot`'s body now.
    pub fn person_touches_robot(&self, robot: usize, person: usize) -> bool {
        let (Some(p), Some(me)) = (self.people.get(person), self.robot(robot)) else { return false };
        self.world.narrow_phase.contact_pair(me.collider, p.collider).is_some_and(|pair| pair.has_any_active_contact())
            || self.world.narrow_phase.intersection_pair(me.collider, p.hand) == Some(true)
    }

    /// Whether a person's hand or body touches robot `robot`'s arm now.
    pub fn person_touches_arm(&self, robot: usize, person: usize) -> bool {
        let (Some(p), Some(me)) = (self.people.get(person), self.robot(robot)) else { return false };
        me.arm.iter().any(|&(_, link)| {
            self.world.narrow_phase.intersection_pair(link, p.hand) == Some(true)
                || self.world.narrow_phase.intersection_pair(link, p.collider) == Some(true)
        })
    }

    /// The distance to the first wall, obstacle, person or other robot along a ray from
    /// robot `robot`, up to `max`; the robot itself, arms and hands are not seen.
    pub fn cast_ray(&self, robot: usize, origin: Point2<f64>, direction: Vector2<f64>, max: f64) -> Option<f64> {
        let ray = Ray::new(point(origin), vec2(direction));
        let mut filter = QueryFilter::default().exclude_sensors().groups(groups(ROBOT, STATIC | PERSON | ROBOT));
        if let Some(me) = self.robot(robot) {
            filter = filter.exclude_rigid_body(me.body);
        }
        self.world.cast_ray(&ray, max as f32, true, filter).map(|(_, toi)| f64::from(toi))
    }
}

/// Inserts a robot's body and its arm's links. Robots collide with each other as with
/// walls; with one robot no such pair exists, so the groups change nothing for it.
fn insert_robot(world: &mut PhysicsWorld, spec: &crate::scenario::RobotSpec) -> RobotBodies {
    let area = std::f64::consts::PI * spec.radius * spec.radius;
    let (body, collider) = world.insert(
        RigidBodyBuilder::dynamic()
            .pose(Pose2::new(point(spec.start.position), spec.start.heading as f32))
            .can_sleep(false),
        ColliderBuilder::ball(spec.radius as f32)
            .density(ROBOT_MASS / area as f32)
            .friction(0.0)
            .collision_groups(groups(ROBOT, STATIC | PERSON | HAND | ROBOT))
            .solver_groups(groups(ROBOT, STATIC | PERSON | ROBOT)),
    );
    let arm = spec
        .arm
        .links
        .iter()
        .map(|link| {
            world.insert(
                RigidBodyBuilder::kinematic_position_based(),
                ColliderBuilder::capsule_x((link.length / 2.0) as f32, ARM_RADIUS as f32)
                    .sensor(true)
                    .active_collision_types(ActiveCollisionTypes::all())
                    .collision_groups(groups(ARM, PERSON | HAND)),
            )
        })
        .collect();
    RobotBodies { body, collider, arm }
}
