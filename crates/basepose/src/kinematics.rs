//! Evaluating the chain: forward kinematics and the Jacobian in one pass, and the compiled
//! segments that make that pass cheap (see the module docs of [`Robot`](crate::Robot)).

use nalgebra::{Matrix6xX, Vector3};

use crate::error::Result;
use crate::frame::{rotation_with_z_along, Frame};
use crate::robot::{Base, Dof, Robot};

/// One movable joint of the compiled chain: a constant transform, then a motion along local z.
#[derive(Clone, Debug)]
pub(crate) struct Segment {
    pub(crate) before: Frame,
    pub(crate) rotational: bool,
    /// The DoF that drives this joint.
    pub(crate) dof: usize,
    /// `q_joint = scale * q[dof] + offset` (1 and 0 but for mimic joints).
    pub(crate) scale: f64,
    pub(crate) offset: f64,
}

impl Robot {
    /// The tip pose in the world frame ([`Frame::to_isometry`] and [`Frame::to_homogeneous`]
    /// give it as nalgebra types).
    ///
    /// # Errors
    /// The errors of [`Robot::check_configuration`].
    pub fn fk(&self, q: &[f64]) -> Result<Frame> {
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

    /// The frame of every body of the chain (see [`Placement`](crate::Placement)) at `q`, without
    /// checking `q` or allocating: `frames[0]` is the base frame, `frames[k]` the frame after the
    /// `k`-th movable joint's motion, whose z axis is that joint's axis and, for a rotating joint,
    /// whose origin lies on it. `q` must have [`Robot::dof`] elements and `frames`
    /// [`Robot::body_count`].
    ///
    /// # Example
    /// ```
    /// use basepose::{Base, Frame, Robot};
    /// let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
    ///   <joint name="j" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 1"/>
    ///     <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    /// let robot = Robot::from_urdf_str(urdf, "b", Base::Planar)?;
    /// let mut frames = vec![Frame::identity(); robot.body_count()];
    /// robot.body_frames_into(&[2.0, 0.0, 0.0, 0.5], &mut frames);
    /// assert_eq!(frames[0].translation.x, 2.0); // the base
    /// assert!((frames[1].rotation.column(2) - nalgebra::Vector3::y()).norm() < 1e-12); // j's axis
    /// assert_eq!(frames[1].translation.z, 1.0);
    /// # Ok::<(), basepose::Error>(())
    /// ```
    pub fn body_frames_into(&self, q: &[f64], frames: &mut [Frame]) {
        let mut frame = self.base_frame(q);
        frames[0] = frame;
        for (segment, slot) in self.segments.iter().zip(&mut frames[1..]) {
            frame = frame.compose(&segment.before);
            let value = segment.scale * q[segment.dof] + segment.offset;
            if segment.rotational {
                frame.rotate_z(value);
            } else {
                frame.translate_z(value);
            }
            *slot = frame;
        }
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

/// See [`Robot::tip_height_bounds`]; `[-inf, +inf]` where the chain has no rotating joint.
pub(crate) fn tip_height_bounds(segments: &[Segment], tip: &Frame, dofs: &[Dof]) -> [f64; 2] {
    // The frame before the first rotating joint is a fixed rotation and a translation whose height
    // ranges over [low, high]: prismatic joints move it along fixed directions.
    let mut rotation = nalgebra::Matrix3::identity();
    let (mut low, mut high) = (0.0, 0.0);
    let travel = |s: &Segment| {
        let d = &dofs[s.dof];
        let (a, b) = (s.scale * d.lower + s.offset, s.scale * d.upper + s.offset);
        (a.min(b), a.max(b))
    };
    let first_rotating = segments.iter().position(|s| s.rotational);
    for segment in &segments[..first_rotating.unwrap_or(segments.len())] {
        let rise = (rotation * segment.before.translation).z;
        rotation *= segment.before.rotation;
        let (a, b) = travel(segment);
        let (a, b) = (rotation[(2, 2)] * a, rotation[(2, 2)] * b);
        low += rise + a.min(b);
        high += rise + a.max(b);
    }
    let Some(first) = first_rotating else {
        return [f64::NEG_INFINITY, f64::INFINITY];
    };
    let rise = (rotation * segments[first].before.translation).z;
    let mut reach = tip.translation.norm();
    for segment in &segments[first + 1..] {
        reach += segment.before.translation.norm();
        if !segment.rotational {
            let (a, b) = travel(segment);
            reach += a.abs().max(b.abs());
        }
    }
    [low + rise - reach, high + rise + reach]
}

/// Appends a segment moving along `axis` after the transform `pending`, and returns the constant
/// transform that undoes the axis alignment (the start of the next `pending`).
pub(crate) fn push_segment(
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
