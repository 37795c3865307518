//! Rigid poses: checking them, making them from 4x4 matrices, and handing them to parry.

use nalgebra::{Isometry3, Matrix4};
use parry3d_f64::math::{Pose, Rot3, Vector};

use crate::error::{Error, Result};

/// How far a 4x4 matrix may be from rigid: the largest element of `RᵀR - I` and of the last
/// row's difference from `0 0 0 1` (matrices written with 6 to 7 significant digits pass).
pub const RIGIDITY_TOLERANCE: f64 = crate::frame::ORTHONORMAL_TOLERANCE;

/// The rigid transform a homogeneous 4x4 matrix holds.
///
/// The matrix must be finite, its last row `0 0 0 1` and its rotation block orthonormal with
/// determinant +1, all within [`RIGIDITY_TOLERANCE`]; the rotation returned is the unit
/// quaternion nearest to that block.
///
/// ```
/// use nalgebra::Matrix4;
///
/// let quarter_turn = Matrix4::new(
///     0.0, -1.0, 0.0, 1.0, //
///     1.0, 0.0, 0.0, 2.0, //
///     0.0, 0.0, 1.0, 3.0, //
///     0.0, 0.0, 0.0, 1.0,
/// );
/// let pose = basepose::pose_from_matrix(&quarter_turn)?;
/// assert!((pose.rotation.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
/// assert!(basepose::pose_from_matrix(&(quarter_turn * 2.0)).is_err()); // a scaling is not rigid
/// # Ok::<(), basepose::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidPose`] naming what is wrong.
pub fn pose_from_matrix(matrix: &Matrix4<f64>) -> Result<Isometry3<f64>> {
    let rows: [f64; 16] = std::array::from_fn(|k| matrix[(k / 4, k % 4)]);
    Ok(crate::frame::Frame::from_homogeneous_rows(&rows, "pose matrix")?.to_isometry())
}

/// A pose as the scene takes it: an `Isometry3<f64>` (checked to be finite with a unit
/// quaternion), or a homogeneous `Matrix4<f64>`, the rows of a 4x4 matrix or a
/// [`Frame`](crate::Frame) (checked by [`pose_from_matrix`]).
pub trait IntoPose {
    /// The rigid transform, checked.
    ///
    /// # Errors
    /// [`Error::InvalidPose`] naming what is wrong.
    fn into_pose(self) -> Result<Isometry3<f64>>;
}

impl IntoPose for Isometry3<f64> {
    fn into_pose(self) -> Result<Isometry3<f64>> {
        check_pose("pose", &self)?;
        Ok(self)
    }
}

impl IntoPose for &Isometry3<f64> {
    fn into_pose(self) -> Result<Isometry3<f64>> {
        (*self).into_pose()
    }
}

impl IntoPose for Matrix4<f64> {
    fn into_pose(self) -> Result<Isometry3<f64>> {
        pose_from_matrix(&self)
    }
}

impl IntoPose for &Matrix4<f64> {
    fn into_pose(self) -> Result<Isometry3<f64>> {
        pose_from_matrix(self)
    }
}

/// Rows of a homogeneous matrix, as a nested list or a NumPy array gives them.
impl IntoPose for [[f64; 4]; 4] {
    fn into_pose(self) -> Result<Isometry3<f64>> {
        pose_from_matrix(&Matrix4::from_fn(|r, c| self[r][c]))
    }
}

/// basepose's own frames (forward kinematics, base poses), checked as a matrix is.
impl IntoPose for &crate::frame::Frame {
    fn into_pose(self) -> Result<Isometry3<f64>> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        pose_from_matrix(&m)
    }
}

impl IntoPose for crate::frame::Frame {
    fn into_pose(self) -> Result<Isometry3<f64>> {
        (&self).into_pose()
    }
}

/// Checks that a pose is finite and its quaternion of unit length (an `Isometry3` built with
/// `new_unchecked` need not be).
pub(crate) fn check_pose(what: &str, pose: &Isometry3<f64>) -> Result<()> {
    let q = pose.rotation.quaternion();
    let t = &pose.translation.vector;
    let finite = t.iter().chain(q.coords.iter()).all(|v| v.is_finite());
    if !finite {
        return Err(Error::InvalidPose {
            what: what.to_string(),
            message: format!(
                "translation {:?}, rotation quaternion (x, y, z, w) {:?}: NaN or infinity",
                t.as_slice(),
                q.coords.as_slice()
            ),
        });
    }
    let norm = q.norm();
    if (norm - 1.0).abs() > RIGIDITY_TOLERANCE {
        return Err(Error::InvalidPose {
            what: what.to_string(),
            message: format!("its rotation quaternion has norm {norm}, not 1"),
        });
    }
    Ok(())
}

/// The same pose as parry's type.
pub(crate) fn to_parry(pose: &Isometry3<f64>) -> Pose {
    let q = pose.rotation.quaternion();
    let t = &pose.translation.vector;
    Pose::from_parts(Vector::new(t.x, t.y, t.z), Rot3::from_xyzw(q.i, q.j, q.k, q.w))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Quaternion, UnitQuaternion, Vector3};

    #[test]
    fn non_rigid_matrices_are_refused_naming_the_fault() {
        let rigid = Isometry3::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(0.3, -0.2, 0.1));
        let m = rigid.to_homogeneous();
        let back = pose_from_matrix(&m).unwrap();
        assert!((back.to_homogeneous() - m).abs().max() < 1e-12);
        let mut nan = m;
        nan[(1, 2)] = f64::NAN;
        assert!(pose_from_matrix(&nan)
            .unwrap_err()
            .to_string()
            .contains("[1, 2] is NaN"));
        let mut projective = m;
        projective[(3, 0)] = 0.5;
        assert!(pose_from_matrix(&projective)
            .unwrap_err()
            .to_string()
            .contains("last row"));
        let mut sheared = m;
        sheared[(0, 1)] += 1e-3;
        assert!(pose_from_matrix(&sheared)
            .unwrap_err()
            .to_string()
            .contains("not a rotation matrix"));
        let mirror = Matrix4::new_nonuniform_scaling(&Vector3::new(1.0, 1.0, -1.0));
        assert!(pose_from_matrix(&mirror)
            .unwrap_err()
            .to_string()
            .contains("reflection"));
        let mut rounded = m;
        rounded[(0, 0)] += 1e-8;
        assert!(pose_from_matrix(&rounded).is_ok(), "7 significant digits pass");
    }

    #[test]
    fn frames_become_the_same_isometry() {
        let frame = crate::frame::Frame::planar(1.0, 2.0, 0.7);
        let pose = frame.into_pose().unwrap();
        let p = nalgebra::Point3::new(0.3, -0.1, 0.5);
        assert!((pose * p - (frame.rotation * p + frame.translation)).norm() < 1e-12);
    }

    #[test]
    fn unnormalised_or_nan_isometries_are_refused() {
        let mut pose = Isometry3::identity();
        assert!(check_pose("p", &pose).is_ok());
        pose.rotation = UnitQuaternion::new_unchecked(Quaternion::new(2.0, 0.0, 0.0, 0.0));
        assert!(check_pose("p", &pose).unwrap_err().to_string().contains("norm 2"));
        let pose = Isometry3::translation(f64::INFINITY, 0.0, 0.0);
        assert!(check_pose("p", &pose)
            .unwrap_err()
            .to_string()
            .contains("NaN or infinity"));
    }

    #[test]
    fn the_parry_pose_moves_points_the_same_way() {
        let pose = Isometry3::new(Vector3::new(1.0, -2.0, 0.5), Vector3::new(0.4, 0.9, -1.3));
        let p = nalgebra::Point3::new(0.3, 0.2, -0.7);
        let expected = pose * p;
        let got = to_parry(&pose).transform_point(Vector::new(p.x, p.y, p.z));
        assert!((got.x - expected.x).abs() + (got.y - expected.y).abs() + (got.z - expected.z).abs() < 1e-12);
    }
}
