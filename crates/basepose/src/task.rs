//! What the tip must reach: a target pose, and which of its six DoFs are left free.
//!
//! The task error follows the paper's eq. (4): `e = x_d - x_e`, the position difference and the
//! rotation vector of `R_d R_e^T`, both in the world frame. A free axis removes its row from `e`
//! and from the Jacobian (an axisymmetric can leaves yaw free: 5 rows instead of 6). Free axes
//! are named in the world frame or in the target's own frame; in the latter the rows are first
//! rotated into the target frame.

use nalgebra::{Matrix3, Vector3, Vector6};

use crate::check::finite;
pub use crate::check::MAX_TARGET_DISTANCE;
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::names::Named;

/// One of the six task DoFs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TaskAxis {
    /// Translation along x.
    X,
    /// Translation along y.
    Y,
    /// Translation along z.
    Z,
    /// Rotation about x.
    Roll,
    /// Rotation about y.
    Pitch,
    /// Rotation about z.
    Yaw,
}

impl TaskAxis {
    /// All six, in row order `[x y z roll pitch yaw]`.
    pub const ALL: [TaskAxis; 6] = [
        TaskAxis::X,
        TaskAxis::Y,
        TaskAxis::Z,
        TaskAxis::Roll,
        TaskAxis::Pitch,
        TaskAxis::Yaw,
    ];

    /// The names accepted by [`Named::from_name`], in row order.
    pub const NAMES: [&'static str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];

    /// The row of this axis in the 6-vector `[vx vy vz wx wy wz]`.
    pub fn row(self) -> usize {
        self as usize
    }
}

impl Named for TaskAxis {
    const WHAT: &'static str = "free axis";
    const VALUES: &'static [Self] = &TaskAxis::ALL;

    fn name(self) -> &'static str {
        Self::NAMES[self.row()]
    }
}

/// The frame in which free axes are named.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AxesFrame {
    /// The world (map) frame: `yaw` is a rotation about the vertical.
    #[default]
    World,
    /// The target pose's own frame: `yaw` is a rotation about the target's z axis.
    Target,
}

impl Named for AxesFrame {
    const WHAT: &'static str = "free_frame";
    const VALUES: &'static [Self] = &[AxesFrame::World, AxesFrame::Target];

    fn name(self) -> &'static str {
        match self {
            AxesFrame::World => "world",
            AxesFrame::Target => "target",
        }
    }
}

/// A target pose for the tip and the task DoFs that are left free.
///
/// # Example
/// ```
/// use basepose::{AxesFrame, Frame, Task, TaskAxis};
///
/// let target = Frame::identity();
/// let task = Task::new(target)?.with_free(&[TaskAxis::Yaw], AxesFrame::World)?;
/// assert_eq!(task.constrained_rows(), 5);
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    target: Frame,
    constrained: [bool; 6],
    frame: AxesFrame,
    approach: Option<Vector3<f64>>,
}

/// The longest approach offset [`Task::with_approach`] takes (m).
pub const MAX_APPROACH_LENGTH: f64 = 1.0;

impl Task {
    /// A task constraining all six DoFs of the tip to `target`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for NaN or infinity in the target, [`Error::InvalidTarget`] when its
    /// rotation is not orthonormal with determinant +1.
    pub fn new(target: Frame) -> Result<Self> {
        finite("target", target.rotation.as_slice())?;
        finite("target", target.translation.as_slice())?;
        // hypot does not overflow where the sum of squares would (a 1e300 m target is 1e300 m away).
        let t = &target.translation;
        let distance = t.x.hypot(t.y).hypot(t.z);
        if distance > MAX_TARGET_DISTANCE {
            return Err(Error::InvalidTarget {
                message: format!(
                    "it is {distance:.3e} m from the origin, farther than {MAX_TARGET_DISTANCE:.0e} m; express it in a local frame"
                ),
            });
        }
        crate::frame::check_rotation(&target.rotation).map_err(|message| Error::InvalidPose {
            what: "target".to_string(),
            message,
        })?;
        Ok(Task {
            target,
            constrained: [true; 6],
            frame: AxesFrame::World,
            approach: None,
        })
    }

    /// Asks for a straight approach to the target: the pre-grasp pose is
    /// `target * translation(offset)` (`offset` in the target's frame, e.g. `[-0.1, 0, 0]` for a
    /// gripper that moves in along its +x), and a solve converges only with a path of whole-body
    /// configurations, one base pose for all, that moves the tip along the straight segment from
    /// the pre-grasp pose to the target ([`Solution::approach_path`](crate::Solution::approach_path)).
    /// A zero offset asks for a path of one row.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for NaN or infinity; [`Error::InvalidValue`] for an offset longer
    /// than [`MAX_APPROACH_LENGTH`].
    pub fn with_approach(mut self, offset: [f64; 3]) -> Result<Self> {
        finite("approach", &offset)?;
        let offset = Vector3::from(offset);
        let length = offset.norm();
        if length > MAX_APPROACH_LENGTH {
            return Err(Error::invalid(
                "the approach's length (m)",
                length,
                format!("must be at most {MAX_APPROACH_LENGTH} m"),
            ));
        }
        self.approach = Some(offset);
        Ok(self)
    }

    /// The approach offset in the target's frame, when one was asked for
    /// ([`Task::with_approach`]).
    pub fn approach(&self) -> Option<Vector3<f64>> {
        self.approach
    }

    /// The pre-grasp pose: the target moved by the approach offset in its own frame (the target
    /// itself without an approach).
    pub fn pre_grasp(&self) -> Frame {
        let offset = self.approach.unwrap_or_else(Vector3::zeros);
        Frame {
            rotation: self.target.rotation,
            translation: self.target.translation + self.target.rotation * offset,
        }
    }

    /// This task's free axes for another target, without an approach.
    pub(crate) fn retargeted(&self, target: Frame) -> Task {
        Task {
            target,
            constrained: self.constrained,
            frame: self.frame,
            approach: None,
        }
    }

    /// Leaves `free` axes unconstrained, named in `frame`.
    ///
    /// # Errors
    /// [`Error::InvalidTarget`] when every axis would be free (there is nothing to solve).
    pub fn with_free(mut self, free: &[TaskAxis], frame: AxesFrame) -> Result<Self> {
        let mut constrained = [true; 6];
        for axis in free {
            constrained[axis.row()] = false;
        }
        if !constrained.contains(&true) {
            return Err(Error::InvalidTarget {
                message: "every axis (x, y, z, roll, pitch, yaw) is free, so nothing constrains the tip"
                    .to_string(),
            });
        }
        self.constrained = constrained;
        self.frame = frame;
        Ok(self)
    }

    /// The target pose.
    pub fn target(&self) -> &Frame {
        &self.target
    }

    /// Whether each of the rows `[x y z roll pitch yaw]` is constrained.
    pub fn constrained(&self) -> [bool; 6] {
        self.constrained
    }

    /// The frame the free axes are named in.
    pub fn axes_frame(&self) -> AxesFrame {
        self.frame
    }

    /// The number of constrained rows (the paper's r).
    pub fn constrained_rows(&self) -> usize {
        self.constrained.iter().filter(|c| **c).count()
    }

    /// The rotation that takes world-frame rows into the frame the axes are named in.
    fn rows_rotation(&self) -> Option<Matrix3<f64>> {
        match self.frame {
            AxesFrame::World => None,
            AxesFrame::Target => Some(self.target.rotation.transpose()),
        }
    }

    /// The full 6-D error `[p_d - p_e; log(R_d R_e^T)]` in the world frame.
    pub fn world_error(&self, tip: &Frame) -> Vector6<f64> {
        let position = self.target.translation - tip.translation;
        let rotation = rotation_log(&(self.target.rotation * tip.rotation.transpose()));
        Vector6::new(
            position.x, position.y, position.z, rotation.x, rotation.y, rotation.z,
        )
    }

    /// The task error with free rows zeroed, in the frame the axes are named in.
    ///
    /// When exactly one rotation axis is free, the twist about that axis is first taken out of
    /// the relative rotation (a twist-swing decomposition), so that the error is the smallest
    /// rotation to any allowed orientation. Merely zeroing a component of `log(R_d R_e^T)`
    /// would be zero at the same orientations, but far from them (a grasp yaw off by pi) its
    /// other components hardly respond to the joints and the iteration stalls.
    pub fn error(&self, tip: &Frame) -> Vector6<f64> {
        self.error_with(tip, true)
    }

    /// [`Task::error`], with the twist-swing decomposition of a single free rotation when
    /// `twist_swing`, or without it (the free row merely removed, as the paper does).
    pub fn error_with(&self, tip: &Frame, twist_swing: bool) -> Vector6<f64> {
        let mut position = self.target.translation - tip.translation;
        let mut relative = self.target.rotation * tip.rotation.transpose();
        if let Some(r) = self.rows_rotation() {
            position = r * position;
            relative = r * relative * r.transpose();
        }
        let rotation = match self.single_free_rotation().filter(|_| twist_swing) {
            Some(axis) => rotation_log_without_twist(&relative, axis),
            None => rotation_log(&relative),
        };
        let mut error = Vector6::new(
            position.x, position.y, position.z, rotation.x, rotation.y, rotation.z,
        );
        for (value, constrained) in error.iter_mut().zip(self.constrained) {
            if !constrained {
                *value = 0.0;
            }
        }
        error
    }

    /// The one free rotation axis (0, 1, 2 for roll, pitch, yaw), when exactly one is free.
    fn single_free_rotation(&self) -> Option<usize> {
        // Called every iteration: counted without collecting, so that it allocates nothing.
        let mut free = (0..3).filter(|k| !self.constrained[3 + k]);
        match (free.next(), free.next()) {
            (Some(axis), None) => Some(axis),
            _ => None,
        }
    }

    /// Brings the world-frame Jacobian into the task's rows, zeroing free rows, in place.
    pub fn project_jacobian(&self, jacobian: &mut nalgebra::Matrix6xX<f64>) {
        if let Some(r) = self.rows_rotation() {
            for mut column in jacobian.column_iter_mut() {
                let mut rows = Vector6::from_iterator(column.iter().copied());
                rotate_rows(&r, &mut rows);
                column.copy_from(&rows);
            }
        }
        for (row, constrained) in self.constrained.iter().enumerate() {
            if !constrained {
                jacobian.row_mut(row).fill(0.0);
            }
        }
    }

    /// The norms of the constrained position rows and of the constrained rotation rows.
    pub fn error_norms(&self, tip: &Frame) -> (f64, f64) {
        self.error_norms_with(tip, true)
    }

    /// [`Task::error_norms`] of [`Task::error_with`].
    pub fn error_norms_with(&self, tip: &Frame, twist_swing: bool) -> (f64, f64) {
        let error = self.error_with(tip, twist_swing);
        (error.fixed_rows::<3>(0).norm(), error.fixed_rows::<3>(3).norm())
    }
}

fn rotate_rows(r: &Matrix3<f64>, rows: &mut Vector6<f64>) {
    let linear = r * rows.fixed_rows::<3>(0);
    let angular = r * rows.fixed_rows::<3>(3);
    rows.fixed_rows_mut::<3>(0).copy_from(&linear);
    rows.fixed_rows_mut::<3>(3).copy_from(&angular);
}

/// The rotation vector of `r` after removing its twist about coordinate axis `axis`: with
/// `r = twist * swing` (twist about the axis, applied last), the rotation vector of `swing`,
/// whose component along the axis is zero.
fn rotation_log_without_twist(r: &Matrix3<f64>, axis: usize) -> Vector3<f64> {
    let rotation = nalgebra::Rotation3::from_matrix_unchecked(*r);
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(&rotation).into_inner();
    let (w, v) = (q.w, q.imag());
    let twist_norm = w.hypot(v[axis]);
    if twist_norm < 1e-12 {
        // A half turn about an axis perpendicular to `axis`: no twist to take out.
        return rotation_log(r);
    }
    let mut twist_imag = Vector3::zeros();
    twist_imag[axis] = v[axis] / twist_norm;
    let twist = nalgebra::Quaternion::from_parts(w / twist_norm, twist_imag);
    let swing = twist.conjugate() * q;
    quaternion_log(&swing)
}

/// The rotation vector of a unit quaternion, precise at small angles (`atan2`, not `acos`).
fn quaternion_log(q: &nalgebra::Quaternion<f64>) -> Vector3<f64> {
    let (mut w, mut v) = (q.w, q.imag());
    if w < 0.0 {
        w = -w;
        v = -v;
    }
    let sin_half = v.norm();
    if sin_half < 1e-300 {
        return Vector3::zeros();
    }
    v * (2.0 * sin_half.atan2(w) / sin_half)
}

/// The rotation vector (axis times angle, angle in [0, pi]) of a rotation matrix.
///
/// Precise everywhere: the angle comes from `atan2(sin, cos)`, which keeps full precision near 0
/// where `acos` of the trace loses half the digits, and near pi the axis comes from the
/// symmetric part of `R` instead of the vanishing skew part.
pub fn rotation_log(r: &Matrix3<f64>) -> Vector3<f64> {
    let skew = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    let sin = skew.norm();
    let cos = (0.5 * (r.trace() - 1.0)).clamp(-1.0, 1.0);
    let angle = sin.atan2(cos);
    if cos > -0.9 {
        // Away from pi: skew = sin(angle) * axis.
        return if sin < 1e-300 {
            Vector3::zeros()
        } else {
            skew * (angle / sin)
        };
    }
    // Near pi, from Rodrigues: (R + R^T) / 2 = cos I + (1 - cos) a a^T; the column with the
    // largest diagonal gives the best-conditioned multiple of the axis.
    let symmetric = (r + r.transpose()) * 0.5;
    let k = (0..3)
        .max_by(|&i, &j| symmetric[(i, i)].total_cmp(&symmetric[(j, j)]))
        .unwrap_or(0);
    let mut axis = symmetric.column(k).into_owned();
    axis[k] -= cos;
    let norm = axis.norm();
    if norm < 1e-300 {
        return Vector3::zeros();
    }
    axis /= norm;
    // The symmetric part fixes the axis up to its sign; the skew part's sign decides it.
    if axis.dot(&skew) < 0.0 {
        axis = -axis;
    }
    axis * angle
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    #[test]
    fn rotation_log_inverts_axis_angle_at_all_angles() {
        let axes = [
            Vector3::new(1.0, 2.0, 3.0),
            Vector3::new(-0.3, 0.1, 0.9),
            Vector3::x(),
            Vector3::new(0.0, -1.0, 1.0),
        ];
        for axis in axes {
            let axis = Unit::new_normalize(axis);
            for angle in [0.0, 1e-9, 1e-4, 0.5, 2.0, 3.0, 3.1, std::f64::consts::PI - 1e-9] {
                let r = Rotation3::from_axis_angle(&axis, angle).into_inner();
                let log = rotation_log(&r);
                let expected = axis.into_inner() * angle;
                assert!(
                    (log - expected).norm() < 1e-7,
                    "angle {angle}: {log} vs {expected}"
                );
                assert!((Rotation3::new(log).into_inner() - r).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn free_rows_drop_out_of_the_error() {
        let target = Frame {
            rotation: Matrix3::identity(),
            translation: Vector3::new(1.0, 2.0, 3.0),
        };
        let task = Task::new(target)
            .unwrap()
            .with_free(&[TaskAxis::Y, TaskAxis::Yaw], AxesFrame::World)
            .unwrap();
        let error = task.error(&Frame::identity());
        assert_eq!(error, Vector6::new(1.0, 0.0, 3.0, 0.0, 0.0, 0.0));
        assert_eq!(task.constrained_rows(), 4);
    }

    #[test]
    fn a_yaw_about_the_target_z_is_no_error_when_yaw_is_free_in_the_target_frame() {
        let tilted = Rotation3::from_euler_angles(0.4, -0.7, 1.1).into_inner();
        let target = Frame {
            rotation: tilted,
            translation: Vector3::zeros(),
        };
        let task = Task::new(target)
            .unwrap()
            .with_free(&[TaskAxis::Yaw], AxesFrame::Target)
            .unwrap();
        let spun = Frame {
            rotation: tilted * Rotation3::from_axis_angle(&Vector3::z_axis(), 0.8).into_inner(),
            translation: Vector3::zeros(),
        };
        assert!(task.error(&spun).norm() < 1e-12);
        let world_task = Task::new(target)
            .unwrap()
            .with_free(&[TaskAxis::Yaw], AxesFrame::World)
            .unwrap();
        assert!(world_task.error(&spun).norm() > 0.1);
    }

    #[test]
    fn a_free_yaw_error_is_the_smallest_rotation_to_an_allowed_orientation() {
        let target = Frame {
            rotation: Rotation3::from_euler_angles(0.2, 0.1, 0.0).into_inner(),
            translation: Vector3::zeros(),
        };
        let task = Task::new(target)
            .unwrap()
            .with_free(&[TaskAxis::Yaw], AxesFrame::World)
            .unwrap();
        // The tip is the target turned by 3 rad about the vertical, then tilted by 0.05 rad.
        let tilt = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.05).into_inner();
        let turned = Rotation3::from_axis_angle(&Vector3::z_axis(), 3.0).into_inner() * target.rotation;
        let tip = Frame {
            rotation: tilt * turned,
            translation: Vector3::zeros(),
        };
        let error = task.error(&tip);
        assert!(error[5].abs() < 1e-15);
        assert!((error.fixed_rows::<3>(3).norm() - 0.05).abs() < 1e-9, "{error}");
    }

    #[test]
    fn all_axes_free_and_bad_rotations_are_refused() {
        let all = TaskAxis::ALL;
        assert!(matches!(
            Task::new(Frame::identity())
                .unwrap()
                .with_free(&all, AxesFrame::World),
            Err(Error::InvalidTarget { .. })
        ));
        let mut skewed = Frame::identity();
        skewed.rotation[(0, 1)] = 0.1;
        assert!(matches!(Task::new(skewed), Err(Error::InvalidPose { .. })));
        let mut nan = Frame::identity();
        nan.translation.x = f64::NAN;
        assert!(matches!(Task::new(nan), Err(Error::NonFinite { .. })));
    }

    #[test]
    fn axis_names_parse_and_unknown_names_list_the_valid_ones() {
        assert_eq!(TaskAxis::from_name("yaw").unwrap(), TaskAxis::Yaw);
        let err = TaskAxis::from_name("heading").unwrap_err();
        assert!(err.to_string().contains("x, y, z, roll, pitch, yaw"), "{err}");
    }
}
