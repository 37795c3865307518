//! Every link and joint of a URDF, as the collision model needs them: each link's `<collision>`
//! elements and each joint's parent, child, motion and limits, the whole tree rather than the
//! chain to the tip.

use nalgebra::{Isometry3, Vector3};

use super::{bad_origin, joint_origin, mimic_of, pose_of, JointKind, Mimic};
use crate::error::{Error, Result};

/// The size used for a primitive's side, radius or length written as 0: parry's shapes need a
/// volume, and 1 nm is larger than nothing, so the shape is never smaller than the URDF's.
pub(crate) const ZERO_SIZE: f64 = 1e-9;

/// What a `<collision>` element holds, sizes in metres.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum UrdfGeometry {
    Box([f64; 3]),
    Cylinder { radius: f64, length: f64 },
    Sphere { radius: f64 },
    Capsule { radius: f64, length: f64 },
    Mesh { uri: String, scale: [f64; 3] },
}

/// One `<collision>` element: its geometry at its origin in the link frame.
#[derive(Clone, Debug)]
pub(crate) struct UrdfCollision {
    pub(crate) origin: Isometry3<f64>,
    pub(crate) geometry: UrdfGeometry,
}

/// A link of the URDF with its collision elements, in document order.
#[derive(Clone, Debug)]
pub(crate) struct UrdfLink {
    pub(crate) name: String,
    /// The joint whose child this link is (`None` for the root).
    pub(crate) parent_joint: Option<usize>,
    pub(crate) collisions: Vec<UrdfCollision>,
}

/// How a joint of the tree moves; planar, floating and spherical joints (which basepose cannot
/// put on a chain) are kept apart so that, off the chain, they can stay at their zero position.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum TreeJointKind {
    Chainable(JointKind),
    /// `planar`, `floating` or `spherical`.
    Multi(&'static str),
}

/// A joint of the URDF tree.
#[derive(Clone, Debug)]
pub(crate) struct UrdfJoint {
    pub(crate) name: String,
    pub(crate) parent: usize,
    pub(crate) child: usize,
    pub(crate) kind: TreeJointKind,
    pub(crate) origin: Isometry3<f64>,
    /// The axis as written (normalised where it can be; `None` when it is zero or not finite).
    pub(crate) axis: Option<Vector3<f64>>,
    pub(crate) axis_written: [f64; 3],
    /// Hard limits (`-inf`, `+inf` where the joint has none).
    pub(crate) lower: f64,
    pub(crate) upper: f64,
    pub(crate) mimic: Option<Mimic>,
}

impl UrdfJoint {
    /// Whether the joint moves (revolute, continuous, prismatic, or a multi-DoF joint).
    pub(crate) fn is_movable(&self) -> bool {
        self.kind != TreeJointKind::Chainable(JointKind::Fixed)
    }
}

/// The whole URDF tree: links in document order, joints in document order.
#[derive(Clone, Debug)]
pub(crate) struct UrdfLinks {
    pub(crate) links: Vec<UrdfLink>,
    pub(crate) joints: Vec<UrdfJoint>,
}

impl UrdfLinks {
    /// Reads the tree from a parsed URDF whose structure [`super::tree::Tree`] has checked (one
    /// root, every link below it, joints naming existing links).
    ///
    /// # Errors
    /// [`Error::NonFiniteUrdfValue`] for a joint origin or mimic number that is not finite,
    /// [`Error::InvalidCollisionShape`] for a collision size that is negative, not finite or
    /// above 1e6 m, or an origin that is not finite or farther than 1e6 m.
    pub(crate) fn read(robot: &urdf_rs::Robot) -> Result<Self> {
        let index: std::collections::HashMap<&str, usize> = robot
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let mut links: Vec<UrdfLink> = robot
            .links
            .iter()
            .map(|link| {
                let collisions = link
                    .collision
                    .iter()
                    .map(|c| collision_of(&link.name, c))
                    .collect::<Result<Vec<_>>>()?;
                Ok(UrdfLink {
                    name: link.name.clone(),
                    parent_joint: None,
                    collisions,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let mut joints = Vec::with_capacity(robot.joints.len());
        for (j, joint) in robot.joints.iter().enumerate() {
            // The tree check has made sure that both links exist.
            let (Some(&parent), Some(&child)) = (
                index.get(joint.parent.link.as_str()),
                index.get(joint.child.link.as_str()),
            ) else {
                continue;
            };
            links[child].parent_joint = Some(j);
            joints.push(tree_joint(joint, parent, child)?);
        }
        Ok(UrdfLinks { links, joints })
    }

    /// The index of the link named `name`.
    pub(crate) fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }
}

fn tree_joint(joint: &urdf_rs::Joint, parent: usize, child: usize) -> Result<UrdfJoint> {
    let kind = match joint.joint_type {
        urdf_rs::JointType::Revolute => TreeJointKind::Chainable(JointKind::Revolute),
        urdf_rs::JointType::Continuous => TreeJointKind::Chainable(JointKind::Continuous),
        urdf_rs::JointType::Prismatic => TreeJointKind::Chainable(JointKind::Prismatic),
        urdf_rs::JointType::Fixed => TreeJointKind::Chainable(JointKind::Fixed),
        urdf_rs::JointType::Floating => TreeJointKind::Multi("floating"),
        urdf_rs::JointType::Planar => TreeJointKind::Multi("planar"),
        urdf_rs::JointType::Spherical => TreeJointKind::Multi("spherical"),
    };
    let origin = joint_origin(joint)?;
    let written = *joint.axis.xyz;
    let axis = Vector3::from(written);
    let norm = axis.norm();
    let axis = (norm.is_finite() && norm >= 1e-12).then(|| axis / norm);
    let bounded = matches!(
        kind,
        TreeJointKind::Chainable(JointKind::Revolute | JointKind::Prismatic)
    );
    let (lower, upper) = if bounded {
        (joint.limit.lower, joint.limit.upper)
    } else {
        (f64::NEG_INFINITY, f64::INFINITY)
    };
    let mimic = match &joint.mimic {
        Some(m) if kind != TreeJointKind::Chainable(JointKind::Fixed) => Some(mimic_of(joint, m)?),
        _ => None,
    };
    Ok(UrdfJoint {
        name: joint.name.clone(),
        parent,
        child,
        kind,
        origin,
        axis,
        axis_written: written,
        lower,
        upper,
        mimic,
    })
}

fn collision_of(link: &str, collision: &urdf_rs::Collision) -> Result<UrdfCollision> {
    let invalid = |field: &'static str, value: f64| Error::InvalidCollisionShape {
        link: link.to_string(),
        field,
        value,
    };
    let size = |field: &'static str, value: f64| -> Result<f64> {
        if !(0.0..=crate::geometry::MAX_SHAPE_SIZE).contains(&value) {
            return Err(invalid(field, value));
        }
        Ok(if value == 0.0 { ZERO_SIZE } else { value })
    };
    let geometry = match &collision.geometry {
        urdf_rs::Geometry::Box { size: s } => UrdfGeometry::Box([
            size("box size", s[0])?,
            size("box size", s[1])?,
            size("box size", s[2])?,
        ]),
        urdf_rs::Geometry::Cylinder { radius, length } => UrdfGeometry::Cylinder {
            radius: size("cylinder radius", *radius)?,
            length: size("cylinder length", *length)?,
        },
        urdf_rs::Geometry::Sphere { radius } => UrdfGeometry::Sphere {
            radius: size("sphere radius", *radius)?,
        },
        urdf_rs::Geometry::Capsule { radius, length } => UrdfGeometry::Capsule {
            radius: size("capsule radius", *radius)?,
            length: if *length == 0.0 {
                0.0
            } else {
                size("capsule length", *length)?
            },
        },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let scale = scale.map_or([1.0; 3], |s| *s);
            if let Some(&bad) = scale.iter().find(|v| !v.is_finite()) {
                return Err(invalid("mesh scale", bad));
            }
            UrdfGeometry::Mesh {
                uri: filename.clone(),
                scale,
            }
        }
    };
    let origin = &collision.origin;
    if let Some(value) = bad_origin(origin) {
        return Err(invalid("origin", value));
    }
    Ok(UrdfCollision {
        origin: pose_of(origin),
        geometry,
    })
}
