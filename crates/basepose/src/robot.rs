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

use std::path::Path;

use nalgebra::{
    DVector, Isometry3, Matrix3, Matrix4, Matrix6xX, Rotation3, Translation3, UnitQuaternion, Vector3,
};
use rand::Rng;

use crate::error::{ensure_finite, Error, Result};
use crate::footprint::Footprint;
use crate::urdf::{BaseGeometry, BaseShape, ChainJoint, JointKind, LimitSource, UrdfChain};

/// What the URDF root link is attached to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Base {
    /// A holonomic base: three virtual DoFs `base_x`, `base_y`, `base_theta` in front of the chain.
    #[default]
    Planar,
    /// The URDF root is the world frame: the arm chain alone.
    Fixed,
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

/// A rigid transform kept as a rotation matrix and a translation: composing it and rotating by
/// it are plain matrix products, which is what the chain evaluation does most.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The rotation (orthonormal, determinant 1).
    pub rotation: Matrix3<f64>,
    /// The translation.
    pub translation: Vector3<f64>,
}

impl Frame {
    /// The identity transform.
    pub fn identity() -> Self {
        Frame {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A planar base pose as a frame: `Translation(x, y, 0) * RotZ(theta)`.
    ///
    /// # Example
    /// ```
    /// let base = basepose::Frame::planar(1.0, 2.0, std::f64::consts::FRAC_PI_2);
    /// let ahead = base.rotation * nalgebra::Vector3::x() + base.translation;
    /// assert!((ahead - nalgebra::Vector3::new(1.0, 3.0, 0.0)).norm() < 1e-12);
    /// ```
    pub fn planar(x: f64, y: f64, theta: f64) -> Self {
        let (s, c) = theta.sin_cos();
        Frame {
            rotation: Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
            translation: Vector3::new(x, y, 0.0),
        }
    }

    /// The inverse transform (the rotation is orthonormal, so its transpose inverts it).
    pub fn inverse(&self) -> Self {
        let rotation = self.rotation.transpose();
        Frame {
            rotation,
            translation: -(rotation * self.translation),
        }
    }

    /// The same transform as an isometry.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Self {
        Frame {
            rotation: iso.rotation.to_rotation_matrix().into_inner(),
            translation: iso.translation.vector,
        }
    }

    /// `self * other`.
    #[inline]
    pub fn compose(&self, other: &Frame) -> Frame {
        Frame {
            rotation: self.rotation * other.rotation,
            translation: self.translation + self.rotation * other.translation,
        }
    }

    /// The 4 x 4 homogeneous matrix.
    pub fn to_homogeneous(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }

    /// The same transform as an isometry.
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let rotation = Rotation3::from_matrix_unchecked(self.rotation);
        Isometry3::from_parts(
            Translation3::from(self.translation),
            UnitQuaternion::from_rotation_matrix(&rotation),
        )
    }

    /// Rotates about the local z axis by `angle`.
    #[inline]
    fn rotate_z(&mut self, angle: f64) {
        let (s, c) = angle.sin_cos();
        let x = self.rotation.column(0).into_owned();
        let y = self.rotation.column(1).into_owned();
        self.rotation.set_column(0, &(x * c + y * s));
        self.rotation.set_column(1, &(y * c - x * s));
    }

    /// Translates along the local z axis by `distance`.
    #[inline]
    fn translate_z(&mut self, distance: f64) {
        self.translation += self.rotation.column(2) * distance;
    }
}

/// A rotation whose z column is `axis` (unit). Coordinate axes map to exact permutation
/// matrices, so that axis-aligned joints lose no precision.
fn rotation_with_z_along(axis: &Vector3<f64>) -> Matrix3<f64> {
    let least_aligned = (0..3)
        .min_by(|&i, &j| axis[i].abs().total_cmp(&axis[j].abs()))
        .unwrap_or(0);
    let helper = Vector3::ith(least_aligned, 1.0);
    let x = (helper - axis * axis.dot(&helper)).normalize();
    let y = axis.cross(&x);
    Matrix3::from_columns(&[x, y, *axis])
}

/// One movable joint of the compiled chain: a constant transform, then a motion along local z.
#[derive(Clone, Debug)]
struct Segment {
    before: Frame,
    rotational: bool,
    /// The DoF that drives this joint.
    dof: usize,
    /// `q_joint = scale * q[dof] + offset` (1 and 0 but for mimic joints).
    scale: f64,
    offset: f64,
}

/// A kinematic chain with (optionally) a planar base in front: FK and the Jacobian.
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
/// assert!((tip.translation.vector - nalgebra::Vector3::new(1.5, 0.0, 1.0)).norm() < 1e-12);
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct Robot {
    name: String,
    root_link: String,
    tip_link: String,
    base: Base,
    dofs: Vec<Dof>,
    chain: Vec<ChainJoint>,
    base_shapes: Vec<BaseShape>,
    segments: Vec<Segment>,
    tip: Frame,
}

impl Robot {
    /// Loads the chain from the URDF root to `tip` from a URDF document, with hard limits.
    ///
    /// # Errors
    /// [`Error::UrdfParse`] for malformed XML, [`Error::LinkNotFound`] for an unknown tip,
    /// [`Error::UrdfTree`], [`Error::UnsupportedJoint`], [`Error::InvalidLimits`],
    /// [`Error::InvalidAxis`], [`Error::UnsupportedMimic`] or [`Error::EmptyChain`] for a chain
    /// basepose cannot use.
    pub fn from_urdf_str(xml: &str, tip: &str, base: Base) -> Result<Self> {
        Self::from_chain(UrdfChain::from_str(xml, tip, LimitSource::Hard)?, base)
    }

    /// Loads the chain from the URDF root to `tip` from a URDF file, with hard limits.
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be read, and the errors of [`Robot::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<Path>, tip: &str, base: Base) -> Result<Self> {
        Self::from_chain(UrdfChain::from_file(path, tip, LimitSource::Hard)?, base)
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
        for joint in &chain.joints {
            pending = pending.compose(&Frame::from_isometry(&joint.origin));
            if joint.kind == JointKind::Fixed {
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
        }
        if dofs.is_empty() {
            return Err(Error::EmptyChain {
                root: chain.root,
                tip: chain.tip,
            });
        }
        Ok(Robot {
            name: chain.robot_name,
            root_link: chain.root,
            tip_link: chain.tip,
            base,
            dofs,
            chain: chain.joints,
            base_shapes: chain.base_shapes,
            segments,
            tip: pending,
        })
    }

    /// The same chain (same joints and limits) on another base: `Base::Fixed` gives the arm
    /// alone, as the baselines' per-cell IK needs.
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
        };
        Robot::from_chain(chain, base)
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
        ensure_finite("q", q)
    }

    /// The tip pose in the world frame.
    ///
    /// # Errors
    /// The errors of [`Robot::check_configuration`].
    pub fn fk(&self, q: &[f64]) -> Result<Isometry3<f64>> {
        Ok(self.fk_frame(q)?.to_isometry())
    }

    /// The tip pose in the world frame as a [`Frame`] (rotation matrix and translation).
    ///
    /// # Errors
    /// The errors of [`Robot::check_configuration`].
    pub fn fk_frame(&self, q: &[f64]) -> Result<Frame> {
        self.check_configuration(q)?;
        Ok(self.fk_unchecked(q))
    }

    /// The geometric Jacobian of the tip point in the world frame (6 x dof).
    ///
    /// # Errors
    /// The errors of [`Robot::check_configuration`].
    pub fn jacobian(&self, q: &[f64]) -> Result<Matrix6xX<f64>> {
        Ok(self.fk_jacobian(q)?.1)
    }

    /// The tip pose and the Jacobian, from one pass over the chain.
    ///
    /// # Errors
    /// The errors of [`Robot::check_configuration`].
    pub fn fk_jacobian(&self, q: &[f64]) -> Result<(Frame, Matrix6xX<f64>)> {
        self.check_configuration(q)?;
        let mut jacobian = Matrix6xX::zeros(self.dof());
        let tip = self.fk_jacobian_into(q, &mut jacobian);
        Ok((tip, jacobian))
    }

    /// FK without checking `q`. `q` must have [`Robot::dof`] elements.
    pub fn fk_unchecked(&self, q: &[f64]) -> Frame {
        let mut frame = self.base_frame(q);
        for segment in &self.segments {
            frame = frame.compose(&segment.before);
            let value = segment.scale * q[segment.dof] + segment.offset;
            if segment.rotational {
                frame.rotate_z(value);
            } else {
                frame.translate_z(value);
            }
        }
        frame.compose(&self.tip)
    }

    /// Where the URDF root is: `Translation(x, y, 0) * RotZ(theta)` for a planar base (computed
    /// directly rather than as three generic joints), the identity for a fixed one.
    #[inline]
    fn base_frame(&self, q: &[f64]) -> Frame {
        match self.base {
            Base::Fixed => Frame::identity(),
            Base::Planar => Frame::planar(q[0], q[1], q[2]),
        }
    }

    /// FK and the Jacobian without checking `q`, writing the Jacobian into `jacobian` (6 x dof)
    /// and allocating nothing.
    ///
    /// A revolute column is `[a x (p_tip - p_joint); a]`. The tip position is known only at the
    /// end of the pass, so the pass stores `-a x p_joint` and `a`, and a last sweep adds
    /// `a x p_tip`; sums over mimic joints sharing a column stay exact since the cross product is
    /// linear.
    pub fn fk_jacobian_into(&self, q: &[f64], jacobian: &mut Matrix6xX<f64>) -> Frame {
        jacobian.fill(0.0);
        let mut frame = self.base_frame(q);
        if self.base == Base::Planar {
            // base_x and base_y move the tip along x and y; base_theta turns it about the
            // vertical through the base centre: moment p_base x z, completed by the sweep below.
            jacobian[(0, 0)] = 1.0;
            jacobian[(1, 1)] = 1.0;
            jacobian[(0, 2)] = q[1];
            jacobian[(1, 2)] = -q[0];
            jacobian[(5, 2)] = 1.0;
        }
        for segment in &self.segments {
            frame = frame.compose(&segment.before);
            let value = segment.scale * q[segment.dof] + segment.offset;
            let axis = frame.rotation.column(2).into_owned() * segment.scale;
            let mut column = jacobian.column_mut(segment.dof);
            if segment.rotational {
                let moment = frame.translation.cross(&axis);
                for k in 0..3 {
                    column[k] += moment[k];
                    column[k + 3] += axis[k];
                }
                frame.rotate_z(value);
            } else {
                for k in 0..3 {
                    column[k] += axis[k];
                }
                frame.translate_z(value);
            }
        }
        let tip = frame.compose(&self.tip);
        for mut column in jacobian.column_iter_mut() {
            let angular = Vector3::new(column[3], column[4], column[5]);
            let linear = angular.cross(&tip.translation);
            for k in 0..3 {
                column[k] += linear[k];
            }
        }
        tip
    }
}

/// Sides of the polygons that stand in for round shapes in [`Robot::base_footprint`].
const ROUND_SIDES: usize = 24;

impl Robot {
    /// The collision primitives of the base: the root link and the links fixed to it.
    pub fn base_shapes(&self) -> &[BaseShape] {
        &self.base_shapes
    }

    /// The base's footprint on the ground: the convex hull of its collision primitives projected
    /// onto the ground plane (round shapes by circumscribed 24-gons, so the footprint never
    /// undercuts them). Inflating a costmap by its circumscribed radius makes a free base centre
    /// mean a collision-free base at any heading.
    ///
    /// # Errors
    /// [`Error::NoBaseGeometry`] when the base has no primitive collision shape (meshes are not
    /// read): give the footprint as a polygon or radius instead.
    pub fn base_footprint(&self) -> Result<Footprint> {
        let points: Vec<[f64; 2]> = self.base_shapes.iter().flat_map(ground_outline).collect();
        if points.is_empty() {
            return Err(Error::NoBaseGeometry {
                link: self.root_link.clone(),
            });
        }
        Footprint::polygon(&points)
    }
}

/// Points whose ground projection's convex hull covers the shape's.
fn ground_outline(shape: &BaseShape) -> Vec<[f64; 2]> {
    let circle = |centre: Vector3<f64>, radius: f64, normal: Vector3<f64>| -> Vec<Vector3<f64>> {
        let radius = radius / (std::f64::consts::PI / ROUND_SIDES as f64).cos();
        let u = rotation_with_z_along(&normal);
        (0..ROUND_SIDES)
            .map(|k| {
                let a = 2.0 * std::f64::consts::PI * k as f64 / ROUND_SIDES as f64;
                centre + radius * (u.column(0) * a.cos() + u.column(1) * a.sin())
            })
            .collect()
    };
    let pose = &shape.pose;
    let z = pose.rotation * Vector3::z();
    let centre = pose.translation.vector;
    let points: Vec<Vector3<f64>> = match shape.geometry {
        BaseGeometry::Box([a, b, c]) => (0..8)
            .map(|k| {
                let corner = Vector3::new(
                    if k & 1 == 0 { -a } else { a },
                    if k & 2 == 0 { -b } else { b },
                    if k & 4 == 0 { -c } else { c },
                ) * 0.5;
                pose * nalgebra::Point3::from(corner)
            })
            .map(|p| p.coords)
            .collect(),
        BaseGeometry::Cylinder { radius, length } => [-0.5, 0.5]
            .iter()
            .flat_map(|end| circle(centre + z * (end * length), radius, z))
            .collect(),
        // A sphere projects to a disc; a capsule to the discs at its ends and what lies between.
        BaseGeometry::Sphere { radius } => circle(centre, radius, Vector3::z()),
        BaseGeometry::Capsule { radius, length } => [-0.5, 0.5]
            .iter()
            .flat_map(|end| circle(centre + z * (end * length), radius, Vector3::z()))
            .collect(),
    };
    points.into_iter().map(|p| [p.x, p.y]).collect()
}

/// The travel given to the virtual base joints in [`Robot::to_urdf`] (m): URDF needs finite
/// limits on a prismatic joint, and no room is this large.
pub const BASE_TRAVEL_LIMIT: f64 = 1000.0;

impl Robot {
    /// The chain as a URDF document: the links and joints from the URDF root to the tip, with
    /// the three virtual base joints in front for a planar base (`basepose_world` ->
    /// prismatic `base_x` -> prismatic `base_y` -> continuous `base_theta` -> the root link), so
    /// that other tools (MoveIt, TRAC-IK, pinocchio) solve the same whole-body chain. The base
    /// joints get +-[`BASE_TRAVEL_LIMIT`] as limits. Geometry is not carried over.
    ///
    /// # Example
    /// ```
    /// use basepose::{Base, Robot};
    ///
    /// let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
    ///   <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
    /// </robot>"#;
    /// let robot = Robot::from_urdf_str(urdf, "b", Base::Planar)?;
    /// let whole_body = Robot::from_urdf_str(&robot.to_urdf(), "b", Base::Fixed)?;
    /// assert_eq!(whole_body.joint_names(), ["base_x", "base_y", "base_theta", "j"]);
    /// # Ok::<(), basepose::Error>(())
    /// ```
    pub fn to_urdf(&self) -> String {
        let mut xml = String::new();
        xml.push_str(&format!(
            "<?xml version=\"1.0\"?>\n<robot name=\"{}\">\n",
            escape(&self.name)
        ));
        xml.push_str("  <!-- written by basepose: the chain from the URDF root to the tip");
        xml.push_str(if self.base == Base::Planar {
            ", with the planar base in front -->\n"
        } else {
            " -->\n"
        });
        let mut links = vec![self.root_link.clone()];
        links.extend(self.chain.iter().map(|j| j.child.clone()));
        if self.base == Base::Planar {
            links.splice(
                0..0,
                ["basepose_world", "basepose_base_x", "basepose_base_y"].map(String::from),
            );
        }
        for link in &links {
            xml.push_str(&format!("  <link name=\"{}\"/>\n", escape(link)));
        }
        if self.base == Base::Planar {
            let base = [
                (
                    "base_x",
                    "prismatic",
                    "basepose_world",
                    "basepose_base_x",
                    "1 0 0",
                ),
                (
                    "base_y",
                    "prismatic",
                    "basepose_base_x",
                    "basepose_base_y",
                    "0 1 0",
                ),
                (
                    "base_theta",
                    "continuous",
                    "basepose_base_y",
                    self.root_link.as_str(),
                    "0 0 1",
                ),
            ];
            for (name, kind, parent, child, axis) in base {
                let limit = if kind == "prismatic" {
                    format!(
                        "\n    <limit lower=\"{}\" upper=\"{}\" effort=\"0\" velocity=\"0\"/>",
                        -BASE_TRAVEL_LIMIT, BASE_TRAVEL_LIMIT
                    )
                } else {
                    String::new()
                };
                xml.push_str(&format!(
                    "  <joint name=\"{name}\" type=\"{kind}\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{}\"/>\n    <axis xyz=\"{axis}\"/>{limit}\n  </joint>\n",
                    escape(child)
                ));
            }
        }
        for joint in &self.chain {
            xml.push_str(&joint_xml(joint));
        }
        xml.push_str("</robot>\n");
        xml
    }
}

fn joint_xml(joint: &ChainJoint) -> String {
    let kind = match joint.kind {
        JointKind::Revolute => "revolute",
        JointKind::Continuous => "continuous",
        JointKind::Prismatic => "prismatic",
        JointKind::Fixed => "fixed",
    };
    let [t, [roll, pitch, yaw]] = joint.origin_xyz_rpy;
    let a = joint.axis;
    let mut xml = format!(
        "  <joint name=\"{}\" type=\"{kind}\">\n    <parent link=\"{}\"/>\n    <child link=\"{}\"/>\n    <origin xyz=\"{} {} {}\" rpy=\"{roll} {pitch} {yaw}\"/>\n",
        escape(&joint.name),
        escape(&joint.parent),
        escape(&joint.child),
        t[0],
        t[1],
        t[2]
    );
    if joint.kind != JointKind::Fixed {
        xml.push_str(&format!("    <axis xyz=\"{} {} {}\"/>\n", a.x, a.y, a.z));
    }
    if matches!(joint.kind, JointKind::Revolute | JointKind::Prismatic) {
        xml.push_str(&format!(
            "    <limit lower=\"{}\" upper=\"{}\" effort=\"{}\" velocity=\"{}\"/>\n",
            joint.lower, joint.upper, joint.effort, joint.velocity
        ));
    }
    if let Some(mimic) = &joint.mimic {
        xml.push_str(&format!(
            "    <mimic joint=\"{}\" multiplier=\"{}\" offset=\"{}\"/>\n",
            escape(&mimic.master),
            mimic.multiplier,
            mimic.offset
        ));
    }
    xml.push_str("  </joint>\n");
    xml
}

/// Escapes the characters XML does not allow in an attribute value.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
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

/// Appends a segment moving along `axis` after the transform `pending`, and returns the constant
/// transform that undoes the axis alignment (the start of the next `pending`).
fn push_segment(
    segments: &mut Vec<Segment>,
    pending: Frame,
    axis: &Vector3<f64>,
    rotational: bool,
    dof: usize,
    scale: f64,
    offset: f64,
) -> Frame {
    let align = rotation_with_z_along(axis);
    let align_frame = Frame {
        rotation: align,
        translation: Vector3::zeros(),
    };
    segments.push(Segment {
        before: pending.compose(&align_frame),
        rotational,
        dof,
        scale,
        offset,
    });
    Frame {
        rotation: align.transpose(),
        translation: Vector3::zeros(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_with_z_along_is_a_proper_rotation_for_any_axis() {
        let axes = [
            Vector3::x(),
            -Vector3::x(),
            Vector3::y(),
            Vector3::z(),
            -Vector3::z(),
            Vector3::new(1.0, 2.0, -3.0).normalize(),
        ];
        for axis in axes {
            let r = rotation_with_z_along(&axis);
            assert!((r.column(2) - axis).norm() < 1e-15);
            assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-15);
            assert!((r.determinant() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn rotate_z_matches_a_rotation_matrix() {
        let mut frame = Frame::identity();
        frame.rotate_z(0.3);
        let expected = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3).into_inner();
        assert!((frame.rotation - expected).norm() < 1e-15);
    }
}
