//! Reading the chain from a URDF's root link to a tip link, and the rest of the tree.
//!
//! The unique path root -> tip is the kinematic chain, checked strictly: every number finite,
//! axes normalisable, limits ordered, no floating or planar joint. Joints off it (the other arm,
//! the head, casters, grippers, mimic joints of the fingers) are read for the collision model
//! only, leniently, so that real robot descriptions load as published: there they stay at one
//! position, and a multi-DoF joint or an unusable axis matters only if it is asked to move.

use std::path::Path;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::error::{Error, Result};

mod links;
mod tree;

pub(crate) use links::{TreeJointKind, UrdfGeometry, UrdfJoint, UrdfLinks};
pub(crate) use tree::nearest_names;
use tree::{check_document, Tree};

/// The text of a URDF file, read as the loaders read it: a regular file of at most
/// 64 MiB, UTF-8.
///
/// # Errors
/// [`Error::Io`], [`Error::NotAFile`] or [`Error::FileTooLarge`].
pub fn read_urdf_text(path: &Path) -> Result<String> {
    crate::file::read_text(path, crate::file::MAX_XML_BYTES)
}

/// How a joint on the chain moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// A rotation about the axis, with limits.
    Revolute,
    /// A rotation about the axis without limits.
    Continuous,
    /// A translation along the axis, with limits.
    Prismatic,
    /// A rigid connection.
    Fixed,
}

impl JointKind {
    /// Whether the joint rotates (revolute or continuous).
    pub fn is_rotational(self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Continuous)
    }
}

/// A mimic joint follows another: `q = multiplier * q_master + offset`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mimic {
    /// The joint that is followed.
    pub master: String,
    /// Gain on the master's position.
    pub multiplier: f64,
    /// Offset added to it.
    pub offset: f64,
}

/// One joint on the path from the URDF root to the tip, as the URDF states it.
#[derive(Clone, Debug)]
pub struct ChainJoint {
    /// The joint's name.
    pub name: String,
    /// Its parent link.
    pub parent: String,
    /// Its child link.
    pub child: String,
    /// How it moves.
    pub kind: JointKind,
    /// The child frame relative to the parent frame at q = 0.
    pub origin: Isometry3<f64>,
    /// The unit axis in the joint frame (normalised from the URDF; `z` for fixed joints).
    pub axis: Vector3<f64>,
    /// Lower limit (`-inf` for continuous and fixed joints).
    pub lower: f64,
    /// Upper limit (`+inf` for continuous and fixed joints).
    pub upper: f64,
    /// Set when the joint follows another joint.
    pub mimic: Option<Mimic>,
    /// The `<origin xyz>` and `<origin rpy>` exactly as written, so that a URDF written back
    /// (`Robot::to_urdf`) reads the same numbers (a round trip through the rotation would lose
    /// digits near pitch = +-pi/2).
    pub origin_xyz_rpy: [[f64; 3]; 2],
    /// The `<limit effort>` as given (0 where absent).
    pub effort: f64,
    /// The `<limit velocity>` as given (0 where absent).
    pub velocity: f64,
}

/// A collision primitive of the base (a link rigidly attached to the URDF root), in the root frame.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseShape {
    /// The link it belongs to.
    pub link: String,
    /// Its pose in the root link's frame.
    pub pose: Isometry3<f64>,
    /// What it is.
    pub geometry: BaseGeometry,
}

/// The primitive collision shapes of URDF (meshes are not read).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BaseGeometry {
    /// A box with these full side lengths.
    Box([f64; 3]),
    /// A cylinder along its local z.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length along z.
        length: f64,
    },
    /// A capsule along its local z.
    Capsule {
        /// Radius.
        radius: f64,
        /// Length of the cylindrical part along z.
        length: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius.
        radius: f64,
    },
}

/// The path of a URDF from its root link to a tip link.
#[derive(Clone, Debug)]
pub struct UrdfChain {
    /// The robot's name in the URDF.
    pub robot_name: String,
    /// The URDF's root link.
    pub root: String,
    /// The requested tip link.
    pub tip: String,
    /// The joints from the root to the tip, in order.
    pub joints: Vec<ChainJoint>,
    /// The collision primitives of the root link and of every link fixed to it: the base, from
    /// which [`crate::Robot::base_footprint`] is derived when the robot has no collision model.
    pub base_shapes: Vec<BaseShape>,
    /// The mesh URIs of the base's `<collision>` elements, which `base_shapes` leaves out: a
    /// footprint from the primitives alone would be too small when there are any.
    pub base_meshes: Vec<String>,
}

/// Which limits of the URDF bound the joints.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LimitSource {
    /// The `<limit lower upper>` of each joint.
    #[default]
    Hard,
    /// The `<safety_controller soft_lower_limit soft_upper_limit>` where a joint has one (within
    /// the hard limits), the hard limits elsewhere.
    Soft,
}

impl UrdfChain {
    /// Reads the chain from a URDF document held in a string.
    pub fn from_str(xml: &str, tip: &str, limits: LimitSource) -> Result<Self> {
        Self::from_text(xml, "<string>", tip, limits)
    }

    /// Reads the chain from a URDF file.
    pub fn from_file(path: impl AsRef<Path>, tip: &str, limits: LimitSource) -> Result<Self> {
        let path = path.as_ref();
        let xml = crate::file::read_text(path, crate::file::MAX_XML_BYTES)?;
        Self::from_text(&xml, &path.display().to_string(), tip, limits)
    }

    /// Reads the chain from URDF text; `origin` names where it came from in error messages (a
    /// file path, or `<string>`).
    pub fn from_text(xml: &str, origin: &str, tip: &str, limits: LimitSource) -> Result<Self> {
        Ok(read(xml, origin, tip, limits, false)?.0)
    }
}

/// The chain to `tip` and, with `links`, the whole tree (every link's collision elements, every
/// joint), from one parse of the URDF text.
pub(crate) fn read(
    xml: &str,
    origin: &str,
    tip: &str,
    limits: LimitSource,
    links: bool,
) -> Result<(UrdfChain, Option<UrdfLinks>)> {
    check_document(xml, origin)?;
    let robot = urdf_rs::read_from_string(xml).map_err(|e| Error::UrdfParse {
        origin: origin.to_string(),
        message: e.to_string(),
    })?;
    let tree = Tree::new(&robot)?;
    if !tree.has_link(tip) {
        return Err(Error::LinkNotFound {
            link: tip.to_string(),
            nearest: nearest_names(tip, robot.links.iter().map(|l| l.name.as_str()), 5),
        });
    }
    let joints = tree
        .path_to(tip)
        .into_iter()
        .map(|joint| chain_joint(joint, limits))
        .collect::<Result<Vec<_>>>()?;
    let (base_shapes, base_meshes) = base_shapes(&robot, tree.root)?;
    let chain = UrdfChain {
        robot_name: robot.name.clone(),
        root: tree.root.to_string(),
        tip: tip.to_string(),
        joints,
        base_shapes,
        base_meshes,
    };
    let links = links.then(|| UrdfLinks::read(&robot)).transpose()?;
    Ok((chain, links))
}

/// The collision primitives of the root and of the links fixed to it (through fixed joints
/// only), posed in the root frame, and the URIs of their meshes.
fn base_shapes(robot: &urdf_rs::Robot, root: &str) -> Result<(Vec<BaseShape>, Vec<String>)> {
    let mut rigid: Vec<(&str, Isometry3<f64>)> = vec![(root, Isometry3::identity())];
    let mut next = 0;
    while next < rigid.len() {
        let (parent, pose) = rigid[next];
        for joint in robot.joints.iter().filter(|j| j.parent.link == parent) {
            if matches!(joint.joint_type, urdf_rs::JointType::Fixed) {
                rigid.push((joint.child.link.as_str(), pose * joint_origin(joint)?));
            }
        }
        next += 1;
    }
    let mut shapes = Vec::new();
    let mut meshes = Vec::new();
    for (name, pose) in rigid {
        let Some(link) = robot.links.iter().find(|l| l.name == name) else {
            continue;
        };
        for collision in &link.collision {
            let geometry = match &collision.geometry {
                urdf_rs::Geometry::Box { size } => BaseGeometry::Box(**size),
                urdf_rs::Geometry::Cylinder { radius, length } => BaseGeometry::Cylinder {
                    radius: *radius,
                    length: *length,
                },
                urdf_rs::Geometry::Capsule { radius, length } => BaseGeometry::Capsule {
                    radius: *radius,
                    length: *length,
                },
                urdf_rs::Geometry::Sphere { radius } => BaseGeometry::Sphere { radius: *radius },
                urdf_rs::Geometry::Mesh { filename, .. } => {
                    meshes.push(filename.clone());
                    continue;
                }
            };
            check_collision_shape(name, &geometry, &collision.origin)?;
            let origin = pose_of(&collision.origin);
            shapes.push(BaseShape {
                link: name.to_string(),
                pose: pose * origin,
                geometry,
            });
        }
    }
    Ok((shapes, meshes))
}

/// Sizes finite and >= 0, the origin finite: a NaN here would otherwise surface only as a
/// footprint point that names neither the link nor the field.
fn check_collision_shape(link: &str, geometry: &BaseGeometry, origin: &urdf_rs::Pose) -> Result<()> {
    let sizes: Vec<(&'static str, f64)> = match geometry {
        BaseGeometry::Box(size) => size.iter().map(|&v| ("box size", v)).collect(),
        BaseGeometry::Cylinder { radius, length } => {
            vec![("cylinder radius", *radius), ("cylinder length", *length)]
        }
        BaseGeometry::Capsule { radius, length } => {
            vec![("capsule radius", *radius), ("capsule length", *length)]
        }
        BaseGeometry::Sphere { radius } => vec![("sphere radius", *radius)],
    };
    let invalid = |field: &'static str, value: f64| Error::InvalidCollisionShape {
        link: link.to_string(),
        field,
        value,
    };
    let max = crate::geometry::MAX_SHAPE_SIZE;
    if let Some(&(field, value)) = sizes.iter().find(|(_, v)| !(0.0..=max).contains(v)) {
        return Err(invalid(field, value));
    }
    match bad_origin(origin) {
        Some(value) => Err(invalid("origin", value)),
        None => Ok(()),
    }
}

/// The first number of a collision origin that is not finite, or (of its translation) farther
/// than [`MAX_COORDINATE`](crate::MAX_COORDINATE) from the link's frame: beyond it the
/// distances the queries compute have lost their precision.
pub(crate) fn bad_origin(origin: &urdf_rs::Pose) -> Option<f64> {
    let far = |v: &f64| v.abs() > crate::geometry::MAX_COORDINATE;
    let bad = origin.xyz.iter().find(|v| !v.is_finite() || far(v));
    bad.or_else(|| origin.rpy.iter().find(|v| !v.is_finite()))
        .copied()
}

pub(crate) fn pose_of(origin: &urdf_rs::Pose) -> Isometry3<f64> {
    let (xyz, rpy) = (*origin.xyz, *origin.rpy);
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

fn chain_joint(joint: &urdf_rs::Joint, limits: LimitSource) -> Result<ChainJoint> {
    let kind = match joint.joint_type {
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        urdf_rs::JointType::Floating | urdf_rs::JointType::Planar | urdf_rs::JointType::Spherical => {
            return Err(Error::UnsupportedJoint {
                joint: joint.name.clone(),
                kind: format!("{:?}", joint.joint_type).to_lowercase(),
            })
        }
    };
    let origin = joint_origin(joint)?;
    let axis = if kind == JointKind::Fixed {
        Vector3::z()
    } else {
        unit_axis(joint)?
    };
    let (lower, upper) = joint_limits(joint, kind, limits)?;
    let mimic = match &joint.mimic {
        Some(m) if kind != JointKind::Fixed => Some(mimic_of(joint, m)?),
        _ => None,
    };
    Ok(ChainJoint {
        name: joint.name.clone(),
        parent: joint.parent.link.clone(),
        child: joint.child.link.clone(),
        kind,
        origin,
        axis,
        lower,
        upper,
        mimic,
        origin_xyz_rpy: [*joint.origin.xyz, *joint.origin.rpy],
        effort: joint.limit.effort,
        velocity: joint.limit.velocity,
    })
}

pub(crate) fn joint_origin(joint: &urdf_rs::Joint) -> Result<Isometry3<f64>> {
    ensure_finite_field(&joint.name, "origin xyz", &*joint.origin.xyz)?;
    ensure_finite_field(&joint.name, "origin rpy", &*joint.origin.rpy)?;
    Ok(pose_of(&joint.origin))
}

fn unit_axis(joint: &urdf_rs::Joint) -> Result<Vector3<f64>> {
    let xyz = *joint.axis.xyz;
    let axis = Vector3::from(xyz);
    let norm = axis.norm();
    if !norm.is_finite() || norm < 1e-12 {
        return Err(Error::InvalidAxis {
            joint: joint.name.clone(),
            axis: xyz,
        });
    }
    Ok(axis / norm)
}

fn joint_limits(joint: &urdf_rs::Joint, kind: JointKind, source: LimitSource) -> Result<(f64, f64)> {
    if !matches!(kind, JointKind::Revolute | JointKind::Prismatic) {
        return Ok((f64::NEG_INFINITY, f64::INFINITY));
    }
    let (lower, upper) = (joint.limit.lower, joint.limit.upper);
    check_ordered(&joint.name, "hard", lower, upper)?;
    match (&joint.safety_controller, source) {
        (Some(sc), LimitSource::Soft) if has_soft_limits(sc) => {
            check_ordered(&joint.name, "soft", sc.soft_lower_limit, sc.soft_upper_limit)?;
            let (soft_lower, soft_upper) = (lower.max(sc.soft_lower_limit), upper.min(sc.soft_upper_limit));
            check_ordered(&joint.name, "soft", soft_lower, soft_upper)?;
            Ok((soft_lower, soft_upper))
        }
        _ => Ok((lower, upper)),
    }
}

/// A `<safety_controller>` that gives only `k_velocity` (as most of PR2's do) has both soft limits
/// at their default of 0; a joint locked at exactly 0 by soft limits is not meant, so that case
/// reads as "no soft limits".
fn has_soft_limits(sc: &urdf_rs::SafetyController) -> bool {
    sc.soft_lower_limit != 0.0 || sc.soft_upper_limit != 0.0
}

fn check_ordered(joint: &str, which: &'static str, lower: f64, upper: f64) -> Result<()> {
    let disordered = lower.is_nan() || upper.is_nan() || lower > upper;
    if disordered {
        return Err(Error::InvalidLimits {
            joint: joint.to_string(),
            which,
            lower,
            upper,
        });
    }
    Ok(())
}

pub(crate) fn mimic_of(joint: &urdf_rs::Joint, mimic: &urdf_rs::Mimic) -> Result<Mimic> {
    let multiplier = mimic.multiplier.unwrap_or(1.0);
    let offset = mimic.offset.unwrap_or(0.0);
    ensure_finite_field(&joint.name, "mimic multiplier", &[multiplier])?;
    ensure_finite_field(&joint.name, "mimic offset", &[offset])?;
    Ok(Mimic {
        master: mimic.joint.clone(),
        multiplier,
        offset,
    })
}

fn ensure_finite_field(joint: &str, field: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(Error::NonFiniteUrdfValue {
            joint: joint.to_string(),
            field,
            value,
        }),
        None => Ok(()),
    }
}
