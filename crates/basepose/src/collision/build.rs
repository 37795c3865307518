//! Building the collision model from the URDF tree: the positions of the joints off the chain,
//! where every link sits on the chain's bodies, the shapes (meshes read in parallel, as convex
//! hulls from the cache), and the pairs checked.

use std::collections::{HashMap, VecDeque};
use std::path::PathBuf;
use std::sync::Arc;

use nalgebra::{Isometry3, Rotation3, Unit, Vector3};
use rayon::prelude::*;

use super::model::{CollisionLink, CollisionModel, DisabledReason, LinkShape, TreeData};
use super::pairs::{disable, rigid_groups, tree_status};
use super::srdf::SrdfPair;
use crate::error::{Error, Num, Result};
use crate::frame::Frame;
use crate::geometry::narrow::Narrow;
use crate::geometry::{convex_hull, ConvexHull, Shape, UriResolver};
use crate::robot::{Placement, Robot};
use crate::urdf::{nearest_names, JointKind, TreeJointKind, UrdfGeometry, UrdfJoint, UrdfLinks};

/// What the model is built with besides the URDF.
#[derive(Debug)]
pub(crate) struct ModelInputs<'a> {
    pub(crate) resolver: &'a UriResolver,
    /// Hulls to take instead of reading their mesh files, by URI (and the hull's scale).
    pub(crate) hulls: &'a [(String, Arc<ConvexHull>)],
    pub(crate) joint_positions: &'a [(String, f64)],
    /// A MoveIt robot state's positions, applied before `joint_positions`: entries for joints
    /// on the chain, fixed, multi-DOF or mimic joints are passed over (such a state lists
    /// every joint).
    pub(crate) robot_state: &'a [(String, f64)],
    pub(crate) srdf: Option<&'a [SrdfPair]>,
}

/// The collision model of `robot` (whose chain was read from `urdf`); `None` when no link has
/// collision geometry.
///
/// # Errors
/// [`Error::JointNotFound`] and [`Error::InvalidJointPosition`] for a bad `joint_positions`
/// entry, [`Error::OffChainMimic`] for a joint off the chain that mimics one that cannot be
/// followed (or a cycle of mimics), [`Error::InvalidAxis`] for a joint moved about an axis that
/// cannot be normalised, [`Error::LinkMesh`] for a mesh that cannot be found or read, and [`Error::GeometryQuery`]
/// when the distance of a constant pair cannot be computed.
pub(crate) fn build_model(
    robot: &Robot,
    urdf: UrdfLinks,
    inputs: &ModelInputs,
) -> Result<Option<CollisionModel>> {
    let chain: HashMap<&str, usize> = robot
        .chain_joints()
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.as_str(), i))
        .collect();
    let values = joint_values(robot, &urdf, &chain, inputs.robot_state, inputs.joint_positions)?;
    let order = topological_order(&urdf);
    let placed = placements(robot, &urdf, &order, &values)?;
    let group = rigid_groups(&urdf);
    let mut hulls = read_meshes(&urdf, inputs.resolver, inputs.hulls)?.into_iter();

    let on_chain: std::collections::HashSet<&str> = robot
        .chain_links()
        .iter()
        .map(|(name, _)| name.as_str())
        .collect();
    let mut links = Vec::new();
    let mut shapes = Vec::new();
    let mut collision_link = vec![None; urdf.links.len()];
    let mut urdf_of = Vec::new();
    for (index, link) in urdf.links.iter().enumerate() {
        if link.collisions.is_empty() {
            continue;
        }
        let placement = placed[index];
        let first = shapes.len();
        for collision in &link.collisions {
            let (shape, uri) = match &collision.geometry {
                UrdfGeometry::Mesh { uri, .. } => {
                    // `read_meshes` visits the meshes in this order.
                    let hull = hulls.next().ok_or_else(|| {
                        mesh_error(
                            &link.name,
                            uri,
                            Error::invalid("meshes read", 0.0, "must be one per mesh"),
                        )
                    })?;
                    (Shape::convex_mesh(hull), Some(uri.clone()))
                }
                geometry => (
                    primitive(geometry).map_err(|e| link_shape_error(&link.name, e))?,
                    None,
                ),
            };
            shapes.push(link_shape(links.len(), shape, collision.origin, uri, &placement));
        }
        collision_link[index] = Some(links.len());
        urdf_of.push(index);
        links.push(CollisionLink {
            name: link.name.clone(),
            placement,
            shapes: first..shapes.len(),
            on_chain: on_chain.contains(link.name.as_str()),
        });
    }
    if links.is_empty() {
        return Ok(None);
    }
    let given: Vec<&str> = inputs
        .robot_state
        .iter()
        .chain(inputs.joint_positions)
        .map(|(name, _)| name.as_str())
        .collect();
    let closed_gripper = super::gripper::closed_gripper_joints(robot, &urdf, &values, &given);
    let tree = TreeData {
        urdf,
        collision_link,
        group,
        values,
        order,
    };
    let mut status = tree_status(&tree, &urdf_of);
    let n = links.len();
    let mut ignored = Vec::new();
    for pair in inputs.srdf.unwrap_or_default() {
        let a = tree.urdf.link_index(&pair.a);
        let b = tree.urdf.link_index(&pair.b);
        let (Some(a), Some(b)) = (a, b) else {
            ignored.push([pair.a.clone(), pair.b.clone()]);
            continue;
        };
        if let (Some(a), Some(b)) = (tree.collision_link[a], tree.collision_link[b]) {
            if a != b {
                disable(&mut status, n, a, b, DisabledReason::Srdf);
            }
        }
    }
    let mut model = CollisionModel {
        links,
        shapes,
        status,
        moving: Vec::new(),
        constant: Vec::new(),
        one_joint: Vec::new(),
        one_joint_of: Vec::new(),
        ignored_srdf: ignored,
        overlapping: Vec::new(),
        closed_gripper,
        tree: Arc::new(tree),
        bodies: robot.body_count(),
    };
    let mut narrow = Narrow::default();
    model.split_pairs(robot, &mut narrow)?;
    let given = || inputs.robot_state.iter().chain(inputs.joint_positions);
    if given().next().is_some() && !model.overlapping.is_empty() {
        let defaults = joint_values(robot, &model.tree.urdf, &chain, &[], &[])?;
        let at_defaults = placements(robot, &model.tree.urdf, &model.tree.order, &defaults)?;
        for &(a, b, depth) in &model.overlapping {
            if !overlap_at(&model, &urdf_of, &at_defaults, [a, b], &mut narrow)? {
                return Err(Error::OffChainOverlap {
                    a: model.links[a as usize].name.clone(),
                    b: model.links[b as usize].name.clone(),
                    depth,
                    joints: given()
                        .map(|(name, _)| name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            }
        }
    }
    Ok(Some(model))
}

/// Whether the shapes of links `a` and `b` (on one body) overlap with the links placed as
/// `placements` (indexed by URDF link; `urdf_of` maps the model's links to it).
fn overlap_at(
    model: &CollisionModel,
    urdf_of: &[usize],
    placements: &[Placement],
    [a, b]: [u32; 2],
    narrow: &mut Narrow,
) -> Result<bool> {
    let in_body = |k: usize| {
        let shape = &model.shapes[k];
        let offset = placements[urdf_of[shape.link]].offset.to_isometry();
        shape.shape.parry_pose(&(offset * shape.origin))
    };
    for i in model.links[a as usize].shapes.clone() {
        for j in model.links[b as usize].shapes.clone() {
            let (pose_i, pose_j) = (in_body(i), in_body(j));
            let mut toward = parry3d_f64::math::Vector::ZERO;
            let start = crate::geometry::narrow::Start::along(&mut toward);
            let contact = narrow.contact(
                &model.shapes[i].shape,
                &pose_i,
                &model.shapes[j].shape,
                &pose_j,
                0.0,
                start,
            )?;
            if contact.is_some_and(|c| c.distance < 0.0) {
                return Ok(true);
            }
        }
    }
    Ok(false)
}

impl CollisionModel {
    /// What building the model found questionable: pairs disabled because they overlap on one
    /// body, and SRDF pairs naming links the URDF lacks.
    pub(crate) fn warnings(&self) -> Vec<String> {
        let mut warnings = Vec::new();
        if !self.overlapping.is_empty() {
            let mut deepest = self.overlapping.clone();
            deepest.sort_by(|x, y| y.2.total_cmp(&x.2));
            let shown: Vec<String> = deepest
                .iter()
                .take(4)
                .map(|&(a, b, depth)| {
                    let name = |k: u32| self.links[k as usize].name.as_str();
                    format!("{} - {} by {:.1} mm", name(a), name(b), depth * 1e3)
                })
                .collect();
            let more = match deepest.len().saturating_sub(4) {
                0 => String::new(),
                n => format!(" and {n} more"),
            };
            warnings.push(format!(
                "{} pair(s) of links overlap at the model's joint positions on one body whatever the chain does, and are not checked ({}{more}); an SRDF that disables them silences this",
                deepest.len(),
                shown.join(", ")
            ));
        }
        if !self.closed_gripper.is_empty() {
            warnings.push(super::gripper::closed_gripper_warning(&self.closed_gripper));
        }
        if !self.ignored_srdf.is_empty() {
            let mut missing: Vec<&str> = self
                .ignored_srdf
                .iter()
                .flatten()
                .map(String::as_str)
                .filter(|name| self.tree.urdf.link_index(name).is_none())
                .collect();
            missing.sort_unstable();
            missing.dedup();
            let shown = missing.len().min(4);
            let more = match missing.len() - shown {
                0 => String::new(),
                n => format!(" and {n} more"),
            };
            warnings.push(format!(
                "the SRDF disables {} pair(s) naming {} link(s) the URDF does not have ({}{more}), which are ignored as MoveIt ignores them",
                self.ignored_srdf.len(),
                missing.len(),
                missing[..shown].join(", ")
            ));
        }
        warnings
    }
}

fn link_shape(
    link: usize,
    shape: Shape,
    origin: Isometry3<f64>,
    uri: Option<String>,
    placement: &Placement,
) -> LinkShape {
    let in_link = placement.offset.to_isometry() * origin;
    let in_body = shape.parry_pose(&in_link);
    let local = shape.parry_shape().compute_local_aabb();
    LinkShape {
        link,
        local_center: local.center(),
        local_half: local.half_extents(),
        shape,
        origin,
        uri,
        in_body,
    }
}

fn primitive(geometry: &UrdfGeometry) -> Result<Shape> {
    match *geometry {
        UrdfGeometry::Box(size) => Shape::cuboid(size),
        UrdfGeometry::Cylinder { radius, length } => Shape::cylinder(radius, length),
        UrdfGeometry::Sphere { radius } => Shape::sphere(radius),
        UrdfGeometry::Capsule { radius, length } => Shape::capsule(radius, length),
        UrdfGeometry::Mesh { .. } => Err(Error::invalid("mesh", f64::NAN, "is not a primitive")),
    }
}

fn link_shape_error(link: &str, error: Error) -> Error {
    match error {
        Error::InvalidValue { value, .. } => Error::InvalidCollisionShape {
            link: link.to_string(),
            field: "size",
            value,
        },
        other => other,
    }
}

/// The convex hull of every mesh of the tree, link by link and element by element in URDF
/// order: resolved in order, then read and hulled in parallel (the hull cache shares repeated
/// files).
fn read_meshes(
    urdf: &UrdfLinks,
    resolver: &UriResolver,
    given: &[(String, Arc<ConvexHull>)],
) -> Result<Vec<Arc<ConvexHull>>> {
    enum Job<'u> {
        Given(Arc<ConvexHull>),
        Read(&'u str, &'u str, PathBuf, [f64; 3]),
    }
    let mut jobs: Vec<Job> = Vec::new();
    for link in &urdf.links {
        for collision in &link.collisions {
            if let UrdfGeometry::Mesh { uri, scale } = &collision.geometry {
                let known = given.iter().find(|(u, hull)| u == uri && hull.scale() == *scale);
                if let Some((_, hull)) = known {
                    jobs.push(Job::Given(Arc::clone(hull)));
                    continue;
                }
                let path = resolver
                    .resolve(uri)
                    .map_err(|e| mesh_error(&link.name, uri, e))?;
                jobs.push(Job::Read(&link.name, uri, path, *scale));
            }
        }
    }
    let read = |job: Job| match job {
        Job::Given(hull) => Ok(hull),
        Job::Read(link, uri, path, scale) => convex_hull(&path, scale).map_err(|e| mesh_error(link, uri, e)),
    };
    // A robot without meshes does not start rayon's threads.
    if jobs.len() < 2 {
        return jobs.into_iter().map(read).collect();
    }
    jobs.into_par_iter().map(read).collect()
}

fn mesh_error(link: &str, uri: &str, error: Error) -> Error {
    Error::LinkMesh {
        link: link.to_string(),
        uri: uri.to_string(),
        source: Box::new(error),
    }
}

/// The URDF links, every parent before its children (breadth first from the root).
pub(crate) fn topological_order(urdf: &UrdfLinks) -> Vec<usize> {
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); urdf.links.len()];
    for joint in &urdf.joints {
        children[joint.parent].push(joint.child);
    }
    let Some(root) = urdf.links.iter().position(|l| l.parent_joint.is_none()) else {
        return Vec::new();
    };
    let mut order = Vec::with_capacity(urdf.links.len());
    let mut queue = VecDeque::from([root]);
    while let Some(link) = queue.pop_front() {
        order.push(link);
        queue.extend(children[link].iter().copied());
    }
    order
}

/// A joint's motion at `value` as a transform of its child frame (after its origin).
pub(crate) fn joint_motion(joint: &UrdfJoint, value: f64) -> Result<Frame> {
    let TreeJointKind::Chainable(kind) = joint.kind else {
        return Ok(Frame::identity());
    };
    if kind == JointKind::Fixed || value == 0.0 {
        return Ok(Frame::identity());
    }
    let axis = joint.axis.ok_or_else(|| Error::InvalidAxis {
        joint: joint.name.clone(),
        axis: joint.axis_written,
    })?;
    Ok(if kind.is_rotational() {
        Frame {
            rotation: Rotation3::from_axis_angle(&Unit::new_unchecked(axis), value).into_inner(),
            translation: Vector3::zeros(),
        }
    } else {
        Frame {
            rotation: nalgebra::Matrix3::identity(),
            translation: axis * value,
        }
    })
}

/// Where every URDF link sits: chain links as the chain has them, the others on the body of
/// the chain link they descend from, through their joints at `values`.
fn placements(robot: &Robot, urdf: &UrdfLinks, order: &[usize], values: &[f64]) -> Result<Vec<Placement>> {
    let chain: HashMap<&str, Placement> = robot
        .chain_links()
        .iter()
        .map(|(name, placement)| (name.as_str(), *placement))
        .collect();
    let mut placements = vec![
        Placement {
            body: 0,
            offset: Frame::identity()
        };
        urdf.links.len()
    ];
    for &link in order {
        if let Some(p) = chain.get(urdf.links[link].name.as_str()) {
            placements[link] = *p;
            continue;
        }
        let Some(j) = urdf.links[link].parent_joint else {
            continue;
        };
        let joint = &urdf.joints[j];
        let parent = placements[joint.parent];
        let motion = joint_motion(joint, values[j])?;
        placements[link] = Placement {
            body: parent.body,
            offset: parent
                .offset
                .compose(&Frame::from_isometry(&joint.origin))
                .compose(&motion),
        };
    }
    Ok(placements)
}

/// The position of every URDF joint: chain joints at 0 clamped into their limits (they move with
/// `q`; this is where the sampled collision matrix starts), the others at `given` or 0 clamped
/// into their limits, mimic joints following their masters.
fn joint_values(
    robot: &Robot,
    urdf: &UrdfLinks,
    chain: &HashMap<&str, usize>,
    robot_state: &[(String, f64)],
    given: &[(String, f64)],
) -> Result<Vec<f64>> {
    let index: HashMap<&str, usize> = urdf
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.as_str(), i))
        .collect();
    let mut values: Vec<f64> = urdf.joints.iter().map(default_value).collect();
    let entries = robot_state
        .iter()
        .map(|e| (e, true))
        .chain(given.iter().map(|e| (e, false)));
    for ((name, value), from_state) in entries {
        let Some(&j) = index.get(name.as_str()) else {
            return Err(Error::JointNotFound {
                joint: name.clone(),
                nearest: nearest_names(name, urdf.joints.iter().map(|j| j.name.as_str()), 5),
            });
        };
        let joint = &urdf.joints[j];
        let bad = |message: String| Error::InvalidJointPosition {
            joint: name.clone(),
            value: *value,
            message,
        };
        let passed_over = chain.contains_key(name.as_str())
            || joint.mimic.is_some()
            || matches!(
                joint.kind,
                TreeJointKind::Multi(_) | TreeJointKind::Chainable(JointKind::Fixed)
            );
        if from_state && passed_over {
            continue;
        }
        if chain.contains_key(name.as_str()) {
            return Err(bad(format!(
                "it is on the chain from {:?} to {:?}, so its position is part of q",
                robot.root_link(),
                robot.tip_link()
            )));
        }
        match joint.kind {
            TreeJointKind::Multi(kind) => {
                return Err(bad(format!(
                    "it is a {kind} joint, which basepose keeps at its origin"
                )))
            }
            TreeJointKind::Chainable(JointKind::Fixed) => return Err(bad("it is a fixed joint".to_string())),
            _ => {}
        }
        if let Some(mimic) = &joint.mimic {
            return Err(bad(format!(
                "it mimics {:?}: set that joint instead",
                mimic.master
            )));
        }
        if !value.is_finite() {
            return Err(bad("it must be finite".to_string()));
        }
        if !(joint.lower <= *value && *value <= joint.upper) {
            return Err(bad(format!(
                "it is outside the joint's limits [{}, {}]",
                Num(joint.lower),
                Num(joint.upper)
            )));
        }
        values[j] = *value;
    }
    // Mimic joints follow their masters (a chain of mimics is followed to its end: at most one
    // pass per joint; values still changing after that go round a cycle of mimics).
    let mut changed = None;
    for _ in 0..=urdf.joints.len() {
        changed = None;
        for (j, joint) in urdf.joints.iter().enumerate() {
            let Some(mimic) = &joint.mimic else { continue };
            if chain.contains_key(joint.name.as_str()) {
                continue;
            }
            let bad = |message: String| Error::OffChainMimic {
                joint: joint.name.clone(),
                master: mimic.master.clone(),
                message,
            };
            let Some(&master) = index.get(mimic.master.as_str()) else {
                return Err(bad("the URDF has no joint of that name".to_string()));
            };
            if chain.contains_key(mimic.master.as_str()) {
                return Err(bad("the master is on the chain, so the links of the mimic joint would move with q, which basepose does not model for links off the chain".to_string()));
            }
            let value = mimic.multiplier * values[master] + mimic.offset;
            if !value.is_finite() {
                return Err(bad(format!(
                    "its position (the master's {} times {} plus {}) is {value}",
                    Num(values[master]),
                    Num(mimic.multiplier),
                    Num(mimic.offset)
                )));
            }
            if value != values[j] {
                values[j] = value;
                changed = Some(j);
            }
        }
        if changed.is_none() {
            break;
        }
    }
    if let Some(j) = changed {
        let joint = &urdf.joints[j];
        return Err(Error::OffChainMimic {
            joint: joint.name.clone(),
            master: joint.mimic.as_ref().map(|m| m.master.clone()).unwrap_or_default(),
            message: "the mimic joints form a cycle whose positions never agree".to_string(),
        });
    }
    Ok(values)
}

/// 0 clamped into the joint's limits (0 where they are not ordered: the chain reader reports
/// that for chain joints, and an off-chain joint at 0 needs no limits).
fn default_value(joint: &UrdfJoint) -> f64 {
    if joint.lower <= joint.upper {
        0.0f64.clamp(joint.lower, joint.upper)
    } else {
        0.0
    }
}
