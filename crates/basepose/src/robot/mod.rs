//! The whole-body kinematic chain: a planar base in front of a URDF chain.
//!
//! # Conventions
//! - The world (map) frame follows ROS REP 103: x forward, y left, z up.
//! - With [`Base::Planar`] the first three DoFs are `base_x`, `base_y` and `base_theta`: the URDF
//!   root link sits at `Translation(x, y, 0) * RotZ(theta)` on the ground plane.
//! - The Jacobian is the 6 x n geometric Jacobian of the tip point in the world frame, rows
//!   `[vx vy vz wx wy wz]`.
//!
//! # How the chain is evaluated
//! Each movable joint is compiled into a constant transform followed by a motion about (or along)
//! the local z axis: the joint's origin is multiplied by a constant rotation that turns z onto the
//! joint's axis, and that rotation's inverse is folded into the next constant transform. A
//! rotation about z mixes only two columns of the rotation matrix, so one pass over the chain gives
//! the tip pose and, at almost no extra cost, the Jacobian.

mod footprint;

use std::path::Path;
use std::sync::Arc;

use nalgebra::DVector;
use rand::Rng;

use crate::check::finite;
use crate::collision::CollisionModel;
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::kinematics::{push_segment, tip_height_bounds, Segment};
use crate::urdf::{BaseShape, ChainJoint, JointKind, UrdfChain};

/// What the URDF root link is attached to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Base {
    /// A holonomic base: three virtual DoFs `base_x`, `base_y`, `base_theta` in front of the chain.
    #[default]
    Planar,
    /// The URDF root is the world frame: the arm chain alone.
    Fixed,
}

impl crate::names::Named for Base {
    const WHAT: &'static str = "base";
    const VALUES: &'static [Self] = &[Base::Planar, Base::Fixed];

    fn name(self) -> &'static str {
        match self {
            Base::Planar => "planar",
            Base::Fixed => "fixed",
        }
    }
}

/// The names of the three virtual base DoFs, in order.
pub const BASE_JOINT_NAMES: [&str; 3] = ["base_x", "base_y", "base_theta"];

/// How a degree of freedom of a [`Robot`] moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DofKind {
    /// The base's translation along the world x axis.
    BaseX,
    /// The base's translation along the world y axis.
    BaseY,
    /// The base's rotation about the world z axis.
    BaseTheta,
    /// A URDF revolute joint (bounded).
    Revolute,
    /// A URDF continuous joint (unbounded).
    Continuous,
    /// A URDF prismatic joint (bounded).
    Prismatic,
}

impl DofKind {
    /// Whether this DoF is one of the three virtual base DoFs.
    pub fn is_base(self) -> bool {
        matches!(self, DofKind::BaseX | DofKind::BaseY | DofKind::BaseTheta)
    }
}

/// One degree of freedom of a [`Robot`].
#[derive(Clone, Debug, PartialEq)]
pub struct Dof {
    /// The joint's name (`base_x`, `base_y`, `base_theta` for the base).
    pub name: String,
    /// How it moves.
    pub kind: DofKind,
    /// Lower limit; `-inf` where unbounded.
    pub lower: f64,
    /// Upper limit; `+inf` where unbounded.
    pub upper: f64,
}

impl Dof {
    /// Whether both limits are finite.
    pub fn is_bounded(&self) -> bool {
        self.lower.is_finite() && self.upper.is_finite()
    }
}

/// The box in which [`Robot::random_configuration`] draws the base position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseBox {
    /// `[min, max]` of the base x, in metres.
    pub x: [f64; 2],
    /// `[min, max]` of the base y, in metres.
    pub y: [f64; 2],
}

impl Default for BaseBox {
    /// The square of 1 m around the origin.
    fn default() -> Self {
        BaseBox {
            x: [-1.0, 1.0],
            y: [-1.0, 1.0],
        }
    }
}

/// Where a link of the chain sits: on a *body* of the chain, at a constant offset from it.
///
/// Body 0 is the base frame (the URDF root link's frame, at the planar base pose or at the world
/// origin for a fixed base); body `k` (k >= 1) is the frame that moves with the chain's `k`-th
/// movable joint ([`Robot::body_frames_into`] evaluates them all). Links off the chain hang from
/// the body of the chain link they descend from ([`CollisionModel::links`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// The body the link moves with.
    pub body: usize,
    /// The link's frame in the body's frame.
    pub offset: Frame,
}

/// A kinematic chain with (optionally) a planar base in front: FK and the Jacobian, and, when
/// built with [`RobotBuilder`](crate::RobotBuilder) (as [`Robot::from_urdf_str`] and
/// [`Robot::from_urdf_file`] do), the collision model of every link ([`Robot::collision_model`]).
///
/// A `Robot` is immutable once built; share it freely between threads.
///
/// # Example
/// ```
/// use basepose::{Base, Robot};
///
/// let urdf = r#"<robot name="arm">
///   <link name="base"/><link name="upper"/><link name="tool"/>
///   <joint name="shoulder" type="revolute">
///     <parent link="base"/><child link="upper"/>
///     <origin xyz="0 0 1"/><axis xyz="0 1 0"/>
///     <limit lower="-1.5" upper="1.5" effort="1" velocity="1"/>
///   </joint>
///   <joint name="tool_joint" type="fixed">
///     <parent link="upper"/><child link="tool"/><origin xyz="0.5 0 0"/>
///   </joint>
/// </robot>"#;
/// let robot = Robot::from_urdf_str(urdf, "tool", Base::Planar)?;
/// assert_eq!(robot.joint_names(), ["base_x", "base_y", "base_theta", "shoulder"]);
/// let tip = robot.fk(&[1.0, 0.0, 0.0, 0.0])?;
/// assert!((tip.translation - nalgebra::Vector3::new(1.5, 0.0, 1.0)).norm() < 1e-12);
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct Robot {
    name: String,
    root_link: String,
    tip_link: String,
    pub(crate) base: Base,
    dofs: Vec<Dof>,
    chain: Vec<ChainJoint>,
    base_shapes: Vec<BaseShape>,
    pub(crate) segments: Vec<Segment>,
    pub(crate) tip: Frame,
    /// Bounds on the tip's height in the world frame over every configuration.
    tip_height: [f64; 2],
    /// The root link and the child link of every chain joint, with their placements.
    chain_links: Vec<(String, Placement)>,
    /// The mesh URIs of the base's collision elements that `base_shapes` leaves out.
    base_meshes: Vec<String>,
    pub(crate) collision: Option<Arc<CollisionModel>>,
    pub(crate) warnings: Vec<String>,
}

impl Robot {
    /// Loads the chain from the URDF root to `tip` from a URDF document, with hard limits, and
    /// the collision model of every link (mesh URIs resolved from `ROS_PACKAGE_PATH`; see
    /// [`RobotBuilder`](crate::RobotBuilder) for package folders, an SRDF and the positions of
    /// the joints off the chain).
    ///
    /// # Errors
    /// [`Error::UrdfParse`] for malformed XML, [`Error::LinkNotFound`] for an unknown tip,
    /// [`Error::UrdfTree`], [`Error::UnsupportedJoint`], [`Error::InvalidLimits`],
    /// [`Error::InvalidAxis`], [`Error::UnsupportedMimic`] or [`Error::EmptyChain`] for a chain
    /// basepose cannot use, and the collision model's errors
    /// ([`RobotBuilder::build`](crate::RobotBuilder::build)).
    pub fn from_urdf_str(xml: &str, tip: &str, base: Base) -> Result<Self> {
        crate::RobotBuilder::from_str(xml, tip).base(base).build()
    }

    /// Loads the chain from the URDF root to `tip` from a URDF file, with hard limits, and the
    /// collision model of every link (relative mesh paths from the file's folder).
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be read, and the errors of [`Robot::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<Path>, tip: &str, base: Base) -> Result<Self> {
        crate::RobotBuilder::from_file(path, tip).base(base).build()
    }

    /// Builds the robot from a chain read with [`UrdfChain`] (for instance with soft limits).
    ///
    /// Fixed joints fold into constant transforms; revolute, continuous and prismatic joints
    /// become DoFs in chain order; a mimic joint follows its master, which must be a movable,
    /// non-mimic joint of the same chain.
    ///
    /// # Errors
    /// [`Error::UnsupportedMimic`] and [`Error::EmptyChain`].
    pub fn from_chain(chain: UrdfChain, base: Base) -> Result<Self> {
        let mut dofs = match base {
            Base::Planar => base_dofs(),
            Base::Fixed => Vec::new(),
        };
        let mut segments = Vec::new();
        // The constant transform accumulated since the last movable joint.
        let mut pending = Frame::identity();
        let placement = |segments: &Vec<Segment>, offset: Frame| Placement {
            body: segments.len(),
            offset,
        };
        let mut chain_links = vec![(chain.root.clone(), placement(&segments, pending))];
        for joint in &chain.joints {
            pending = pending.compose(&Frame::from_isometry(&joint.origin));
            if joint.kind == JointKind::Fixed {
                chain_links.push((joint.child.clone(), placement(&segments, pending)));
                continue;
            }
            let (dof, scale, offset) = match &joint.mimic {
                None => {
                    dofs.push(dof_of(joint));
                    (dofs.len() - 1, 1.0, 0.0)
                }
                Some(mimic) => {
                    let master = dofs
                        .iter()
                        .position(|d| !d.kind.is_base() && d.name == mimic.master)
                        .ok_or_else(|| Error::UnsupportedMimic {
                            joint: joint.name.clone(),
                            master: mimic.master.clone(),
                        })?;
                    (master, mimic.multiplier, mimic.offset)
                }
            };
            pending = push_segment(
                &mut segments,
                pending,
                &joint.axis,
                joint.kind.is_rotational(),
                dof,
                scale,
                offset,
            );
            chain_links.push((joint.child.clone(), placement(&segments, pending)));
        }
        if dofs.is_empty() {
            return Err(Error::EmptyChain {
                root: chain.root,
                tip: chain.tip,
            });
        }
        let tip_height = tip_height_bounds(&segments, &pending, &dofs);
        Ok(Robot {
            tip_height,
            name: chain.robot_name,
            root_link: chain.root,
            tip_link: chain.tip,
            base,
            dofs,
            chain: chain.joints,
            base_shapes: chain.base_shapes,
            base_meshes: chain.base_meshes,
            segments,
            tip: pending,
            chain_links,
            collision: None,
            warnings: Vec::new(),
        })
    }

    /// The same chain (same joints and limits, the same collision model) on another base:
    /// `Base::Fixed` gives the arm alone, as the baselines' per-cell IK needs.
    ///
    /// # Errors
    /// [`Error::EmptyChain`] for a fixed base on a chain without movable joints.
    pub fn with_base(&self, base: Base) -> Result<Robot> {
        let chain = UrdfChain {
            robot_name: self.name.clone(),
            root: self.root_link.clone(),
            tip: self.tip_link.clone(),
            joints: self.chain.clone(),
            base_shapes: self.base_shapes.clone(),
            base_meshes: self.base_meshes.clone(),
        };
        let mut robot = Robot::from_chain(chain, base)?;
        robot.collision = self.collision.clone();
        robot.warnings = self.warnings.clone();
        Ok(robot)
    }

    /// The robot's name from the URDF.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The URDF root link (the link the base carries).
    pub fn root_link(&self) -> &str {
        &self.root_link
    }

    /// The tip link whose pose [`Robot::fk`] returns.
    pub fn tip_link(&self) -> &str {
        &self.tip_link
    }

    /// Whether the chain starts with the planar base.
    pub fn base(&self) -> Base {
        self.base
    }

    /// The number of degrees of freedom (the length of `q`).
    pub fn dof(&self) -> usize {
        self.dofs.len()
    }

    /// The degrees of freedom, base first, then the URDF joints from root to tip.
    pub fn dofs(&self) -> &[Dof] {
        &self.dofs
    }

    /// The collision primitives of the base: the root link and the links fixed to it (meshes
    /// are in [`Robot::collision_model`]).
    pub fn base_shapes(&self) -> &[BaseShape] {
        &self.base_shapes
    }

    /// The mesh URIs of the base's collision elements, which [`Robot::base_shapes`] leaves out.
    pub fn base_meshes(&self) -> &[String] {
        &self.base_meshes
    }

    /// The root link and the child link of every chain joint, root first, each with the body
    /// it moves with and its offset from that body.
    pub fn chain_links(&self) -> &[(String, Placement)] {
        &self.chain_links
    }

    /// The number of bodies of the chain: 1 (the base frame) + the number of movable joints.
    pub fn body_count(&self) -> usize {
        self.segments.len() + 1
    }

    /// The collision model (every link's collision shapes and the pairs checked), `None` for a
    /// robot whose URDF has no `<collision>` element or that was built without one
    /// ([`Robot::from_chain`], [`RobotBuilder::collision`](crate::RobotBuilder::collision)).
    pub fn collision_model(&self) -> Option<&CollisionModel> {
        self.collision.as_deref()
    }

    /// What loading found questionable but not wrong: SRDF pairs naming links the URDF lacks.
    pub fn warnings(&self) -> Vec<String> {
        let mut warnings = self.warnings.clone();
        if let Some(model) = self.collision_model() {
            warnings.extend(model.warnings());
        }
        warnings
    }

    /// The URDF joints from the root to the tip (fixed and mimic joints included), as read.
    pub fn chain_joints(&self) -> &[ChainJoint] {
        &self.chain
    }

    /// The DoF names in order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.dofs.iter().map(|d| d.name.as_str()).collect()
    }

    /// Lower limits, `-inf` where unbounded.
    pub fn lower(&self) -> DVector<f64> {
        DVector::from_iterator(self.dof(), self.dofs.iter().map(|d| d.lower))
    }

    /// Upper limits, `+inf` where unbounded.
    pub fn upper(&self) -> DVector<f64> {
        DVector::from_iterator(self.dof(), self.dofs.iter().map(|d| d.upper))
    }

    /// Where the tip is in the ground plane of the base frame with the arm at mid-range (the
    /// base at the origin), or 0.5 m ahead for a robot whose tip sits within 5 cm of above the
    /// base centre: a base pose that puts a target there leaves the arm the most room. The
    /// solver's restarts and the baselines' search regions start from it.
    ///
    /// # Example
    /// ```
    /// use basepose::{Base, Robot};
    /// let urdf = r#"<robot name="r"><link name="base"/><link name="tool"/>
    ///   <joint name="lift" type="prismatic"><parent link="base"/><child link="tool"/>
    ///     <origin xyz="0.4 0.1 0"/><axis xyz="0 0 1"/>
    ///     <limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    /// let robot = Robot::from_urdf_str(urdf, "tool", Base::Planar)?;
    /// assert_eq!(robot.mid_reach(), [0.4, 0.1]);
    /// # Ok::<(), basepose::Error>(())
    /// ```
    pub fn mid_reach(&self) -> [f64; 2] {
        let tip = self.fk_unchecked(self.mid_configuration().as_slice()).translation;
        if tip.x.hypot(tip.y) > 0.05 {
            [tip.x, tip.y]
        } else {
            [0.5, 0.0]
        }
    }

    /// The middle of each bounded joint's range; 0 for unbounded joints and the base.
    pub fn mid_configuration(&self) -> DVector<f64> {
        DVector::from_iterator(
            self.dof(),
            self.dofs.iter().map(|d| {
                if d.is_bounded() {
                    0.5 * (d.lower + d.upper)
                } else {
                    0.0
                }
            }),
        )
    }

    /// The box that [`Robot::random_configuration`] samples from: the limits of bounded joints,
    /// `[-pi, pi]` for unbounded rotations, and `base_box` for the base position.
    ///
    /// # Errors
    /// [`Error::InvalidValue`] when `base_box` is not finite and ordered.
    pub fn sampling_bounds(&self, base_box: &BaseBox) -> Result<(DVector<f64>, DVector<f64>)> {
        for (what, [lo, hi]) in [("base box x", base_box.x), ("base box y", base_box.y)] {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(Error::InvalidValue {
                    what: what.to_string(),
                    value: if lo.is_finite() { hi } else { lo },
                    requirement: format!("[{lo}, {hi}] must be a finite range with min <= max"),
                });
            }
        }
        let bounds = |d: &Dof| match d.kind {
            DofKind::BaseX => (base_box.x[0], base_box.x[1]),
            DofKind::BaseY => (base_box.y[0], base_box.y[1]),
            _ if d.is_bounded() => (d.lower, d.upper),
            _ => (-std::f64::consts::PI, std::f64::consts::PI),
        };
        let lo = DVector::from_iterator(self.dof(), self.dofs.iter().map(|d| bounds(d).0));
        let hi = DVector::from_iterator(self.dof(), self.dofs.iter().map(|d| bounds(d).1));
        Ok((lo, hi))
    }

    /// A configuration drawn uniformly from [`Robot::sampling_bounds`].
    ///
    /// # Errors
    /// [`Error::InvalidValue`] when `base_box` is not finite and ordered.
    pub fn random_configuration<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        base_box: &BaseBox,
    ) -> Result<DVector<f64>> {
        let (lo, hi) = self.sampling_bounds(base_box)?;
        Ok(lo.zip_map(&hi, |l, h| if l < h { rng.random_range(l..=h) } else { l }))
    }

    /// Whether `q` has one value per DoF and every bounded joint of it is within its limits.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.len() == self.dofs.len()
            && q.iter()
                .zip(&self.dofs)
                .all(|(v, d)| *v >= d.lower && *v <= d.upper)
    }

    /// Clamps every bounded joint of `q` to its limits (eq. 6 of the paper). `q` is expected to
    /// hold one value per DoF ([`Robot::check_configuration`]); entries beyond the DoFs are left
    /// as they are.
    pub fn clamp(&self, q: &mut [f64]) {
        for (v, d) in q.iter_mut().zip(&self.dofs) {
            *v = v.clamp(d.lower, d.upper);
        }
    }

    /// Whether a bounded joint of `q` sits at (or beyond) one of its limits.
    pub fn at_a_limit(&self, q: &[f64]) -> bool {
        q.iter()
            .zip(&self.dofs)
            .any(|(v, d)| d.is_bounded() && (*v <= d.lower || *v >= d.upper))
    }

    /// Whether a tip height `z` lies outside [`Robot::tip_height_bounds`]: out of reach from
    /// any base pose (false where the bounds are not computed).
    pub fn height_out_of_reach(&self, z: f64) -> bool {
        self.tip_height_bounds()
            .is_some_and(|[low, high]| !(low..=high).contains(&z))
    }

    /// Bounds `[low, high]` on the tip's height (world z) over every configuration within the
    /// limits, whatever the base pose: the exact range of the first rotating joint's height
    /// (set by the fixed offsets and prismatic joints before it), widened by every length after
    /// it. A target outside them is out of reach from any base pose; one inside may still be.
    /// `None` for a chain without a rotating joint, whose range is exact but not computed.
    pub fn tip_height_bounds(&self) -> Option<[f64; 2]> {
        self.tip_height[0].is_finite().then_some(self.tip_height)
    }

    /// Checks that `q` has one finite value per DoF.
    ///
    /// # Errors
    /// [`Error::Shape`] for a wrong length, [`Error::NonFinite`] for NaN or infinity.
    pub fn check_configuration(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::shape(
                "q",
                format!("({},)", self.dof()),
                format!("({},)", q.len()),
            ));
        }
        finite("q", q)
    }
}

fn base_dofs() -> Vec<Dof> {
    let kinds = [DofKind::BaseX, DofKind::BaseY, DofKind::BaseTheta];
    BASE_JOINT_NAMES
        .iter()
        .zip(kinds)
        .map(|(name, kind)| Dof {
            name: name.to_string(),
            kind,
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
        })
        .collect()
}

fn dof_of(joint: &ChainJoint) -> Dof {
    let kind = match joint.kind {
        JointKind::Revolute => DofKind::Revolute,
        JointKind::Continuous => DofKind::Continuous,
        _ => DofKind::Prismatic,
    };
    Dof {
        name: joint.name.clone(),
        kind,
        lower: joint.lower,
        upper: joint.upper,
    }
}
