//! Collision queries at a configuration: which checked pairs are within a margin, whether any
//! is, and (`nearest.rs`) the nearest pair; reusable working memory so that a solver's loop
//! allocates nothing.
//!
//! # How a query runs
//! 1. One pass over the chain gives every body's frame ([`Robot::body_frames_into`]); each shape's
//!    pose is its body's pose times a constant, and its box the box of its own frame's box
//!    turned with it (never smaller than the shape).
//! 2. Broad phase: a pair of links is looked at only when their boxes (the union of their
//!    shapes' boxes) are within the margin, and then only the pairs of shapes whose boxes are;
//!    an obstacle part only when it is within the margin of the box around the whole robot. Far
//!    pairs cost a box test and nothing else. A pair of links on consecutive bodies (one joint
//!    between them) skips the pairs of shapes whose distance bound for the joint's value, computed
//!    with the model ([`super::joint`]), is above the margin.
//! 3. Narrow phase: GJK (EPA when the shapes overlap) on the pairs left, with one pair of
//!    working sets kept in the query. For a pair one joint moves, GJK starts from the simplex it
//!    ended with at the centre of the joint's cell (the closest features there, so that about
//!    one more support point confirms the answer), else from the direction it ended with last
//!    time.
//!
//! Pairs of links on the same body were computed when the model was built and are only moved
//! into the world frame.

use parry3d_f64::math::{Pose, Vector};

use super::bounds::{pose_of_frame, Bounds, Obb};
use super::contact::{moved, Margins, PairContact, Partner};
use super::joint::OneJoint;
use super::model::CollisionModel;
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::geometry::narrow::{Narrow, Start};
use crate::geometry::Obstacle;
use crate::robot::{DofKind, Robot};

/// One part of an obstacle, posed for the query.
#[derive(Clone, Copy, Debug)]
pub(super) struct PartEntry {
    pub(super) obstacle: u32,
    pub(super) part: u32,
    pub(super) pose: Pose,
    pub(super) bounds: Bounds,
    pub(super) obb: Obb,
}

/// A collision query for one robot: the working memory of every query, reused from call to
/// call, so that after the first call with a scene none of them allocates (an overlap's EPA
/// included).
///
/// ```
/// use basepose::{Base, CollisionQuery, RobotBuilder, Scene};
/// use nalgebra::Isometry3;
///
/// let urdf = r#"<robot name="r">
///   <link name="base"><collision><geometry><box size="0.4 0.4 0.2"/></geometry></collision></link>
///   <link name="arm"><collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
///   <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.5"/>
///     <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
/// </robot>"#;
/// let robot = RobotBuilder::from_str(urdf, "arm").build()?;
/// let mut scene = Scene::new();
/// scene.add_box("wall", [0.1, 2.0, 2.0], Isometry3::translation(0.5, 0.0, 1.0))?;
///
/// let mut query = CollisionQuery::new(&robot)?;
/// let q = [0.0, 0.0, 0.0, 0.0]; // base x, y, theta, j
/// assert!(!query.in_collision(&q, scene.obstacles(), 0.0)?);
/// let near = query.collisions(&q, scene.obstacles(), 0.2)?;
/// assert_eq!(near.len(), 1); // the sphere is 0.1 m from the wall
/// assert!((near[0].contact.distance - 0.1).abs() < 1e-9);
/// let mut gradient = [0.0; 4];
/// let contact = near[0];
/// query.distance_gradient(&contact, &mut gradient)?;
/// assert!((gradient[0] + 1.0).abs() < 1e-9); // moving the base forward closes the gap
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Debug)]
pub struct CollisionQuery<'r> {
    pub(super) robot: &'r Robot,
    pub(super) model: &'r CollisionModel,
    pub(super) frames: Vec<Frame>,
    pub(super) body_poses: Vec<Pose>,
    pub(super) shape_poses: Vec<Pose>,
    pub(super) shape_bounds: Vec<Bounds>,
    pub(super) shape_obbs: Vec<Obb>,
    pub(super) link_bounds: Vec<Bounds>,
    pub(super) robot_bounds: Bounds,
    pub(super) parts: Vec<PartEntry>,
    pub(super) contacts: Vec<PairContact>,
    pub(super) candidates: Vec<(f64, u32, u32)>,
    /// For each pair of shapes of a moving pair of links, the direction GJK ended with last
    /// time (zero before the first): where it starts next time.
    pub(super) directions: Vec<Vector>,
    /// Where each moving pair's shape pairs start in `directions`.
    pub(super) slots: Vec<u32>,
    /// The last configuration queried.
    pub(super) q: Vec<f64>,
    pub(super) narrow: Narrow,
}

impl<'r> CollisionQuery<'r> {
    /// A query for `robot`.
    ///
    /// # Errors
    /// [`Error::NoCollisionModel`] when the robot has none.
    pub fn new(robot: &'r Robot) -> Result<Self> {
        let model = robot.collision_model().ok_or_else(|| Error::NoCollisionModel {
            robot: robot.name().to_string(),
        })?;
        let shapes = model.shapes.len();
        let links = model.links.len();
        let mut slots = Vec::with_capacity(model.moving.len() + 1);
        let mut next = 0u32;
        for &[a, b] in &model.moving {
            slots.push(next);
            next += (model.links[a as usize].shapes.len() * model.links[b as usize].shapes.len()) as u32;
        }
        slots.push(next);
        Ok(CollisionQuery {
            robot,
            model,
            frames: vec![Frame::identity(); robot.body_count()],
            body_poses: vec![Pose::IDENTITY; robot.body_count()],
            shape_poses: vec![Pose::IDENTITY; shapes],
            shape_bounds: vec![Bounds::EMPTY; shapes],
            shape_obbs: vec![Obb::EMPTY; shapes],
            link_bounds: vec![Bounds::EMPTY; links],
            robot_bounds: Bounds::EMPTY,
            parts: Vec::new(),
            contacts: Vec::with_capacity(model.moving.len() + model.constant.len()),
            candidates: Vec::with_capacity(model.moving.len()),
            directions: vec![Vector::ZERO; slots.last().copied().unwrap_or(0) as usize],
            slots,
            q: vec![0.0; robot.dof()],
            narrow: Narrow::default(),
        })
    }

    /// The robot queried.
    pub fn robot(&self) -> &'r Robot {
        self.robot
    }

    /// Its collision model.
    pub fn model(&self) -> &'r CollisionModel {
        self.model
    }

    /// The body frames of the last configuration queried (see [`Robot::body_frames_into`]).
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// The world pose of every shape at the last configuration queried, as parry poses of
    /// parry shapes ([`crate::Shape::parry_shape`]).
    pub fn shape_poses(&self) -> &[Pose] {
        &self.shape_poses
    }

    /// Poses every body and shape at `q` (checked) and their boxes; the queries call it.
    ///
    /// The base position and every prismatic joint must be within
    /// [`MAX_TARGET_DISTANCE`](crate::MAX_TARGET_DISTANCE) (as a solve's start must): farther
    /// out, the differences of link positions that the distances are made of have lost their
    /// precision.
    ///
    /// # Errors
    /// The errors of [`Robot::check_configuration`]; [`Error::InvalidValue`] for a translation
    /// beyond that bound.
    pub fn update(&mut self, q: &[f64]) -> Result<()> {
        self.robot.check_configuration(q)?;
        let limit = crate::check::MAX_TARGET_DISTANCE;
        let far = self.robot.dofs().iter().zip(q).position(|(dof, v)| {
            matches!(dof.kind, DofKind::BaseX | DofKind::BaseY | DofKind::Prismatic) && v.abs() > limit
        });
        if let Some(index) = far {
            return Err(Error::InvalidValue {
                what: format!("q[{index}] ({})", self.robot.dofs()[index].name),
                value: q[index],
                requirement: format!("must be within +-{limit:.0e} m for a collision query"),
            });
        }
        self.robot.body_frames_into(q, &mut self.frames);
        for (pose, frame) in self.body_poses.iter_mut().zip(&self.frames) {
            *pose = pose_of_frame(frame);
        }
        self.robot_bounds = Bounds::EMPTY;
        for (l, link) in self.model.links.iter().enumerate() {
            let body = self.body_poses[link.placement.body];
            let mut bounds = Bounds::EMPTY;
            for s in link.shapes.clone() {
                let shape = &self.model.shapes[s];
                let pose = body * shape.in_body;
                self.shape_poses[s] = pose;
                let (obb, aabb) = Obb::posed(&pose, shape.local_center, shape.local_half);
                self.shape_obbs[s] = obb;
                self.shape_bounds[s] = aabb;
                bounds.merge(&self.shape_bounds[s]);
            }
            self.link_bounds[l] = bounds;
            self.robot_bounds.merge(&bounds);
        }
        self.q.copy_from_slice(q);
        Ok(())
    }

    /// Every checked pair (of links, and of a link and one of `obstacles`, a [`Scene::obstacles`](crate::Scene::obstacles) or none) whose signed
    /// distance at `q` is at most `margin` (touching counts at 0), one entry per pair with its
    /// minimum over their shapes: pairs of links first (pairs whose distance changes with `q`
    /// in URDF order, then the constant ones nearest first), then links and obstacles by
    /// obstacle.
    ///
    /// # Errors
    /// [`Error::InvalidValue`] for a margin that is negative or not finite, the errors of
    /// [`Robot::check_configuration`], and [`Error::GeometryQuery`] when a query fails.
    pub fn collisions(&mut self, q: &[f64], obstacles: &[Obstacle], margin: f64) -> Result<&[PairContact]> {
        self.collisions_within(q, obstacles, Margins::same(margin))
    }

    /// [`CollisionQuery::collisions`] with one margin for the robot's own pairs (or none: they
    /// are skipped) and another for the pairs of a link and an obstacle.
    ///
    /// # Errors
    /// As [`CollisionQuery::collisions`].
    pub fn collisions_within(
        &mut self,
        q: &[f64],
        obstacles: &[Obstacle],
        margins: Margins,
    ) -> Result<&[PairContact]> {
        margins.check()?;
        self.update(q)?;
        self.contacts.clear();
        let model = self.model;
        if let Some(margin) = margins.self_pairs {
            for (k, &[a, b]) in model.moving.iter().enumerate() {
                let (a, b) = (a as usize, b as usize);
                if self.link_bounds[a].farther(&self.link_bounds[b], margin) {
                    continue;
                }
                if let Some(found) = self.link_pair(k, margin)? {
                    self.contacts.push(found);
                }
            }
            let constant = if margins.constant_pairs {
                model.constant.as_slice()
            } else {
                &[]
            };
            for pair in constant.iter().take_while(|c| c.contact.distance <= margin) {
                let frame = &self.frames[pair.body as usize];
                self.contacts.push(PairContact {
                    a: pair.a as usize,
                    b: Partner::Link(pair.b as usize),
                    shape_a: pair.shape_a as usize,
                    shape_b: pair.shape_b as usize,
                    contact: moved(&pair.contact, frame),
                });
            }
        }
        if !obstacles.is_empty() {
            let margin = margins.obstacles;
            self.prepare_obstacles(obstacles, margin);
            let mut start = 0;
            while start < self.parts.len() {
                let obstacle = self.parts[start].obstacle;
                let end = start
                    + self.parts[start..]
                        .iter()
                        .take_while(|p| p.obstacle == obstacle)
                        .count();
                for link in 0..model.links.len() {
                    if let Some(found) = self.obstacle_pair(obstacles, link, start..end, margin)? {
                        self.contacts.push(found);
                    }
                }
                start = end;
            }
        }
        Ok(&self.contacts)
    }

    /// Whether some checked pair is at most `margin` apart at `q` (touching counts at 0): the
    /// same pairs as [`CollisionQuery::collisions`], stopping at the first, with GJK asked only
    /// whether (not how far).
    ///
    /// # Errors
    /// As [`CollisionQuery::collisions`].
    pub fn in_collision(&mut self, q: &[f64], obstacles: &[Obstacle], margin: f64) -> Result<bool> {
        self.in_collision_within(q, obstacles, Margins::same(margin))
    }

    /// [`CollisionQuery::in_collision`] with the margins of [`CollisionQuery::collisions_within`].
    ///
    /// # Errors
    /// As [`CollisionQuery::collisions`].
    pub fn in_collision_within(
        &mut self,
        q: &[f64],
        obstacles: &[Obstacle],
        margins: Margins,
    ) -> Result<bool> {
        margins.check()?;
        self.update(q)?;
        let model = self.model;
        if let Some(margin) = margins.self_pairs {
            if margins.constant_pairs
                && model
                    .constant
                    .first()
                    .is_some_and(|c| c.contact.distance <= margin)
            {
                return Ok(true);
            }
            for (k, &[a, b]) in model.moving.iter().enumerate() {
                let (a, b) = (a as usize, b as usize);
                if self.link_bounds[a].farther(&self.link_bounds[b], margin) {
                    continue;
                }
                let first = self.slots[k] as usize;
                let mut slot = first;
                let cell = self.joint_cell(k);
                for i in model.links[a].shapes.clone() {
                    for j in model.links[b].shapes.clone() {
                        if lower(cell, slot - first) <= margin
                            && !self.shape_bounds[i].farther(&self.shape_bounds[j], margin)
                            && !self.shape_obbs[i].apart(&self.shape_obbs[j], margin)
                            && self.shapes_within(cell, [slot - first, slot], i, j, margin)?
                        {
                            return Ok(true);
                        }
                        slot += 1;
                    }
                }
            }
        }
        if !obstacles.is_empty() {
            let margin = margins.obstacles;
            self.prepare_obstacles(obstacles, margin);
            for p in 0..self.parts.len() {
                let part = &self.parts[p];
                let (shape, _) = part_shape(obstacles, part);
                for (l, link) in model.links.iter().enumerate() {
                    if self.link_bounds[l].farther(&part.bounds, margin) {
                        continue;
                    }
                    for i in link.shapes.clone() {
                        if self.shape_bounds[i].farther(&part.bounds, margin)
                            || self.shape_obbs[i].apart(&part.obb, margin)
                        {
                            continue;
                        }
                        let s = &model.shapes[i].shape;
                        let mut toward = part.obb.center - self.shape_obbs[i].center;
                        let within = self.narrow.within(
                            s,
                            &self.shape_poses[i],
                            shape,
                            &part.pose,
                            margin,
                            &mut toward,
                        )?;
                        if within {
                            return Ok(true);
                        }
                    }
                }
            }
        }
        Ok(false)
    }

    /// The nearest pair of shapes of the moving pair of links `k` within `limit`.
    pub(super) fn link_pair(&mut self, k: usize, limit: f64) -> Result<Option<PairContact>> {
        let model = self.model;
        let [a, b] = model.moving[k].map(|l| l as usize);
        let mut best: Option<PairContact> = None;
        let first = self.slots[k] as usize;
        let mut slot = first;
        let cell = self.joint_cell(k);
        for i in model.links[a].shapes.clone() {
            for j in model.links[b].shapes.clone() {
                slot += 1;
                let bound = best.map_or(limit, |c| c.contact.distance.min(limit));
                let reach = bound.max(0.0);
                // Farther than `reach`, so than `bound`: GJK would find nothing within it.
                let pair = slot - 1 - first;
                if lower(cell, pair) > reach
                    || self.shape_bounds[i].farther(&self.shape_bounds[j], reach)
                    || self.shape_obbs[i].apart(&self.shape_obbs[j], reach)
                {
                    continue;
                }
                let (s, t) = (&model.shapes[i].shape, &model.shapes[j].shape);
                let mut toward = self.start_direction(cell, pair, slot - 1, i, j);
                let warm = cell.map(|(bounds, cell)| bounds.simplex(pair, cell));
                let contact = self.narrow.contact(
                    s,
                    &self.shape_poses[i],
                    t,
                    &self.shape_poses[j],
                    bound,
                    Start {
                        toward: &mut toward,
                        simplex: warm,
                    },
                )?;
                self.directions[slot - 1] = toward;
                if let Some(contact) = contact {
                    if best.map_or(true, |c| contact.distance < c.contact.distance) {
                        best = Some(PairContact {
                            a,
                            b: Partner::Link(b),
                            shape_a: i,
                            shape_b: j,
                            contact,
                        });
                    }
                }
            }
        }
        Ok(best)
    }

    /// The nearest pair of a shape of `link` and one of the parts `parts` (of one obstacle)
    /// within `limit`.
    pub(super) fn obstacle_pair(
        &mut self,
        obstacles: &[Obstacle],
        link: usize,
        parts: std::ops::Range<usize>,
        limit: f64,
    ) -> Result<Option<PairContact>> {
        let model = self.model;
        let mut best: Option<PairContact> = None;
        for p in parts {
            let part = &self.parts[p];
            if self.link_bounds[link].farther(&part.bounds, limit.max(0.0)) {
                continue;
            }
            let (shape, _) = part_shape(obstacles, part);
            for i in model.links[link].shapes.clone() {
                let bound = best.map_or(limit, |c| c.contact.distance.min(limit));
                let reach = bound.max(0.0);
                if self.shape_bounds[i].farther(&part.bounds, reach)
                    || self.shape_obbs[i].apart(&part.obb, reach)
                {
                    continue;
                }
                let s = &model.shapes[i].shape;
                let mut toward = part.obb.center - self.shape_obbs[i].center;
                let contact = self.narrow.contact(
                    s,
                    &self.shape_poses[i],
                    shape,
                    &part.pose,
                    bound,
                    Start::along(&mut toward),
                )?;
                if let Some(contact) = contact {
                    if best.map_or(true, |c| contact.distance < c.contact.distance) {
                        best = Some(PairContact {
                            a: link,
                            b: Partner::Obstacle(part.obstacle as usize),
                            shape_a: i,
                            shape_b: part.part as usize,
                            contact,
                        });
                    }
                }
            }
        }
        Ok(best)
    }

    /// Whether shapes `i` and `j` (direction slot `slot`, the `pair`-th of their pair of links,
    /// whose joint cell is `cell`) are within `margin`.
    fn shapes_within(
        &mut self,
        cell: JointCell<'r>,
        [pair, slot]: [usize; 2],
        i: usize,
        j: usize,
        margin: f64,
    ) -> Result<bool> {
        let (s, t) = (&self.model.shapes[i].shape, &self.model.shapes[j].shape);
        let mut toward = self.start_direction(cell, pair, slot, i, j);
        let within = self.narrow.within(
            s,
            &self.shape_poses[i],
            t,
            &self.shape_poses[j],
            margin,
            &mut toward,
        );
        self.directions[slot] = toward;
        within
    }

    /// The one-joint bounds of the moving pair of links `k` and the cell of the joint's value at
    /// the last configuration, when one joint moves the pair ([`super::joint`]) and its value is
    /// within the joint's range.
    #[inline]
    fn joint_cell(&self, k: usize) -> JointCell<'r> {
        let model = self.model;
        let t = model.one_joint_of[k];
        if t == u32::MAX {
            return None;
        }
        let bounds = &model.one_joint[t as usize];
        bounds.cell(&self.q).map(|cell| (bounds, cell))
    }

    /// Where GJK starts on shapes `i` and `j` (direction slot `slot`, the `pair`-th of their
    /// pair of links, whose joint cell is `cell`): where it ended at the centre of the joint's
    /// cell for a pair one joint moves, else where it ended last time, or along the line between
    /// their boxes' centres the first time.
    fn start_direction(&self, cell: JointCell<'r>, pair: usize, slot: usize, i: usize, j: usize) -> Vector {
        if let Some((bounds, cell)) = cell {
            return self.body_poses[bounds.body()].rotation * bounds.direction(pair, cell);
        }
        match self.directions[slot] {
            Vector::ZERO => self.shape_obbs[j].center - self.shape_obbs[i].center,
            direction => direction,
        }
    }

    /// Poses the obstacles' parts that lie within `margin` of the robot's box (all of them for an
    /// infinite margin), in obstacle order.
    pub(super) fn prepare_obstacles(&mut self, obstacles: &[Obstacle], margin: f64) {
        self.parts.clear();
        for (o, obstacle) in obstacles.iter().enumerate() {
            for (p, part) in obstacle.parts().iter().enumerate() {
                let bounds = Bounds::from_aabb(&part.aabb());
                if margin.is_finite() && self.robot_bounds.farther(&bounds, margin) {
                    continue;
                }
                let pose = part.shape().parry_pose(part.pose());
                let local = part.shape().parry_shape().compute_local_aabb();
                let (obb, _) = Obb::posed(&pose, local.center(), local.half_extents());
                self.parts.push(PartEntry {
                    obstacle: o as u32,
                    part: p as u32,
                    pose,
                    bounds,
                    obb,
                });
            }
        }
    }
}

/// A moving pair of links' one-joint bounds and the cell of the joint's value, if any.
type JointCell<'r> = Option<(&'r OneJoint, usize)>;

/// The lower bound of the `pair`-th pair of shapes in `cell`, `-inf` without one.
#[inline]
fn lower(cell: JointCell<'_>, pair: usize) -> f64 {
    cell.map_or(f64::NEG_INFINITY, |(bounds, cell)| bounds.lower(pair, cell))
}

fn part_shape<'s>(obstacles: &'s [Obstacle], part: &PartEntry) -> (&'s crate::geometry::Shape, usize) {
    let obstacle = &obstacles[part.obstacle as usize];
    (obstacle.parts()[part.part as usize].shape(), part.part as usize)
}
