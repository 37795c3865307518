//! Rigid transforms as the chain evaluation uses them: a rotation matrix and a translation.

use nalgebra::{Isometry3, Matrix3, Matrix4, Quaternion, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::error::{Error, Result};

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

    /// A frame from a position and a unit quaternion `[x, y, z, w]` (the order of ROS messages).
    ///
    /// # Errors
    /// [`Error::InvalidPose`] for NaN or infinite numbers, or a quaternion whose norm is not 1
    /// within 1e-3 (it is normalised within that).
    ///
    /// # Example
    /// ```
    /// let half = std::f64::consts::FRAC_1_SQRT_2;
    /// let frame = basepose::Frame::from_position_quaternion([1.0, 0.0, 0.8], [0.0, 0.0, half, half])?;
    /// assert!((frame.rotation[(1, 0)] - 1.0).abs() < 1e-12); // x turned onto y: a quarter turn
    /// # Ok::<(), basepose::Error>(())
    /// ```
    pub fn from_position_quaternion(position: [f64; 3], quaternion: [f64; 4]) -> Result<Frame> {
        let invalid = |message: String| Error::InvalidPose {
            what: "position and quaternion".to_string(),
            message,
        };
        if let Some(v) = position.iter().chain(&quaternion).find(|v| !v.is_finite()) {
            return Err(invalid(format!("{} is not finite", crate::error::Num(*v))));
        }
        let [x, y, z, w] = quaternion;
        let q = Quaternion::new(w, x, y, z);
        let norm = q.norm();
        if (norm - 1.0).abs() > 1e-3 {
            return Err(invalid(format!(
                "the quaternion (x y z w) = ({x}, {y}, {z}, {w}) has norm {}, but must be 1",
                crate::error::Num(norm)
            )));
        }
        let rotation = UnitQuaternion::from_quaternion(q)
            .to_rotation_matrix()
            .into_inner();
        Ok(Frame {
            rotation,
            translation: Vector3::from(position),
        })
    }

    /// A frame from a 4 x 4 homogeneous matrix given row by row (16 numbers), checked to be a
    /// rigid transform. `what` names the matrix in errors (`target`, `targets[3]`).
    ///
    /// # Errors
    /// [`Error::InvalidPose`] naming the entry that is NaN or infinite, a last row that is not
    /// `[0, 0, 0, 1]`, or a rotation block that is not orthonormal with determinant +1.
    pub fn from_homogeneous_rows(rows: &[f64; 16], what: &str) -> Result<Frame> {
        let invalid = |message: String| Error::InvalidPose {
            what: what.to_string(),
            message,
        };
        if let Some(index) = rows.iter().position(|v| !v.is_finite()) {
            return Err(invalid(format!(
                "[{}, {}] is {}, but must be finite",
                index / 4,
                index % 4,
                rows[index]
            )));
        }
        let m = |i: usize, j: usize| rows[4 * i + j];
        let last_row = [m(3, 0), m(3, 1), m(3, 2), m(3, 3)];
        if (0..4).any(|j| (last_row[j] - if j == 3 { 1.0 } else { 0.0 }).abs() > ORTHONORMAL_TOLERANCE) {
            return Err(invalid(format!(
                "its last row must be [0, 0, 0, 1], got [{}]",
                last_row.map(|v| crate::error::Num(v).to_string()).join(", ")
            )));
        }
        let rotation = Matrix3::from_fn(m);
        check_rotation(&rotation).map_err(invalid)?;
        Ok(Frame {
            rotation,
            translation: Vector3::new(m(0, 3), m(1, 3), m(2, 3)),
        })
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
    pub(crate) fn rotate_z(&mut self, angle: f64) {
        let (s, c) = angle.sin_cos();
        let x = self.rotation.column(0).into_owned();
        let y = self.rotation.column(1).into_owned();
        self.rotation.set_column(0, &(x * c + y * s));
        self.rotation.set_column(1, &(y * c - x * s));
    }

    /// Translates along the local z axis by `distance`.
    #[inline]
    pub(crate) fn translate_z(&mut self, distance: f64) {
        self.translation += self.rotation.column(2) * distance;
    }
}

/// How far a rotation matrix may be from orthonormal, and a homogeneous matrix's last row from
/// `0 0 0 1`, before it is refused (matrices written with 6 to 7 significant digits pass).
pub(crate) const ORTHONORMAL_TOLERANCE: f64 = 1e-6;

/// Whether `r` is a rotation: orthonormal within [`ORTHONORMAL_TOLERANCE`], determinant +1.
pub(crate) fn check_rotation(r: &Matrix3<f64>) -> std::result::Result<(), String> {
    let deviation = (r.transpose() * r - Matrix3::identity()).abs().max();
    let determinant = r.determinant();
    if deviation > ORTHONORMAL_TOLERANCE {
        return Err(format!(
            "its rotation is not a rotation matrix: |R^T R - I| = {deviation:.3e}, det R = {determinant:.6}"
        ));
    }
    if determinant < 0.0 {
        return Err("its rotation has determinant -1: a reflection, not a rotation".to_string());
    }
    Ok(())
}

/// A rotation whose z column is `axis` (unit). Coordinate axes map to exact permutation
/// matrices, so that axis-aligned joints lose no precision.
pub(crate) fn rotation_with_z_along(axis: &Vector3<f64>) -> Matrix3<f64> {
    let least_aligned = (0..3)
        .min_by(|&i, &j| axis[i].abs().total_cmp(&axis[j].abs()))
        .unwrap_or(0);
    let helper = Vector3::ith(least_aligned, 1.0);
    let x = (helper - axis * axis.dot(&helper)).normalize();
    let y = axis.cross(&x);
    Matrix3::from_columns(&[x, y, *axis])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn homogeneous_rows_are_read_row_by_row_and_checked() {
        let mut rows = [0.0; 16];
        // A quarter turn about z and a translation (1, 2, 3).
        rows[1] = -1.0;
        rows[4] = 1.0;
        rows[10] = 1.0;
        rows[15] = 1.0;
        rows[3] = 1.0;
        rows[7] = 2.0;
        rows[11] = 3.0;
        let frame = Frame::from_homogeneous_rows(&rows, "target").unwrap();
        assert_eq!(frame.rotation[(0, 1)], -1.0);
        assert_eq!(frame.translation, Vector3::new(1.0, 2.0, 3.0));
        let mut bad = rows;
        bad[6] = f64::NAN;
        let err = Frame::from_homogeneous_rows(&bad, "target").unwrap_err();
        assert_eq!(
            err.to_string(),
            "target is not a valid pose: [1, 2] is NaN, but must be finite"
        );
        let mut bad = rows;
        bad[12] = 1.0;
        let err = Frame::from_homogeneous_rows(&bad, "targets[2]").unwrap_err();
        assert!(
            err.to_string().contains(
                "targets[2] is not a valid pose: its last row must be [0, 0, 0, 1], got [1, 0, 0, 1]"
            ),
            "{err}"
        );
        let mut bad = rows;
        bad[0] = 2.0;
        assert!(Frame::from_homogeneous_rows(&bad, "target").is_err());
    }

    #[test]
    fn a_quaternion_must_be_unit() {
        assert!(Frame::from_position_quaternion([0.0; 3], [0.0, 0.0, 0.0, 1.0]).is_ok());
        let err = Frame::from_position_quaternion([0.0; 3], [0.0, 0.0, 0.0, 2.0]).unwrap_err();
        assert!(err.to_string().contains("norm 2"), "{err}");
        assert!(Frame::from_position_quaternion([f64::NAN, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]).is_err());
    }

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
