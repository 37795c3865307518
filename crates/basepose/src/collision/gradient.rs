//! The gradient of a pair's distance with respect to the configuration, and the point Jacobians
//! it is made of, from the body frames of one pass over the chain.

use nalgebra::{Matrix3xX, Point3, Vector3};

use super::contact::{PairContact, Partner};
use super::query::CollisionQuery;
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::robot::{Base, Robot};

impl CollisionQuery<'_> {
    /// d(distance)/dq of `contact` (from the last query of this object, at the same q) into
    /// `gradient` (one entry per DoF): `nᵀ (J_b(p_b) - J_a(p_a))`, the linear point Jacobians
    /// of the witness points on their bodies (an obstacle does not move), `n` the normal from a
    /// to b. Exact where the witness points are unique (a strictly convex shape, or a vertex
    /// against a face); allocates nothing.
    ///
    /// # Errors
    /// [`Error::Shape`] when `gradient` does not have one entry per DoF.
    pub fn distance_gradient(&self, contact: &PairContact, gradient: &mut [f64]) -> Result<()> {
        if gradient.len() != self.robot.dof() {
            return Err(Error::shape(
                "gradient",
                format!("({},)", self.robot.dof()),
                format!("({},)", gradient.len()),
            ));
        }
        gradient.fill(0.0);
        let n = contact.contact.normal.into_inner();
        let body_a = self.model.links[contact.a].placement.body;
        self.robot
            .add_point_velocity(&self.frames, body_a, &contact.contact.point_a, &(-n), gradient);
        if let Partner::Link(b) = contact.b {
            let body_b = self.model.links[b].placement.body;
            self.robot
                .add_point_velocity(&self.frames, body_b, &contact.contact.point_b, &n, gradient);
        }
        Ok(())
    }
}

impl Robot {
    /// The linear Jacobian (3 x dof, world frame) of a point fixed to body `body` (see
    /// [`crate::Placement`]) and now at `point`, from body frames evaluated by
    /// [`Robot::body_frames_into`], written into `jacobian` without allocating: column `k` is
    /// the point's velocity per unit velocity of DoF `k`.
    ///
    /// ```
    /// use basepose::{Base, Frame, Robot};
    /// let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
    ///   <joint name="j" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 1"/>
    ///     <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    /// let robot = Robot::from_urdf_str(urdf, "b", Base::Planar)?;
    /// let q = [0.0, 0.0, 0.0, 0.0];
    /// let mut frames = vec![Frame::identity(); robot.body_count()];
    /// robot.body_frames_into(&q, &mut frames);
    /// let mut jacobian = nalgebra::Matrix3xX::zeros(robot.dof());
    /// robot.point_jacobian_into(&frames, 1, &nalgebra::Point3::new(0.5, 0.0, 1.0), &mut jacobian)?;
    /// assert_eq!(jacobian.column(3), nalgebra::Vector3::new(0.0, 0.5, 0.0)); // j turns it towards +y
    /// # Ok::<(), basepose::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::Shape`] for frames or a Jacobian of the wrong size, or a body that does not exist.
    pub fn point_jacobian_into(
        &self,
        frames: &[Frame],
        body: usize,
        point: &Point3<f64>,
        jacobian: &mut Matrix3xX<f64>,
    ) -> Result<()> {
        if frames.len() != self.body_count() || body >= self.body_count() {
            return Err(Error::shape(
                "frames and body",
                format!("{} frames and a body below that", self.body_count()),
                format!("{} frames and body {body}", frames.len()),
            ));
        }
        if jacobian.ncols() != self.dof() {
            return Err(Error::shape(
                "jacobian",
                format!("(3, {})", self.dof()),
                format!("(3, {})", jacobian.ncols()),
            ));
        }
        jacobian.fill(0.0);
        self.for_each_point_velocity(frames, body, point, |dof, velocity| {
            let mut column = jacobian.column_mut(dof);
            column += velocity;
        });
        Ok(())
    }

    /// Adds `direction · v(point)` for each DoF into `out`, where `v(point)` is the linear
    /// velocity of a point on body `body` per unit velocity of the DoF.
    pub(crate) fn add_point_velocity(
        &self,
        frames: &[Frame],
        body: usize,
        point: &Point3<f64>,
        direction: &Vector3<f64>,
        out: &mut [f64],
    ) {
        self.for_each_point_velocity(frames, body, point, |dof, velocity| {
            out[dof] += direction.dot(velocity);
        });
    }

    /// Calls `f(dof, v)` with the linear velocity `v` of a point on body `body` (now at `point`)
    /// per unit velocity of each DoF that moves it (a DoF may come more than once: mimic joints
    /// add their share to their master's).
    fn for_each_point_velocity(
        &self,
        frames: &[Frame],
        body: usize,
        point: &Point3<f64>,
        mut f: impl FnMut(usize, &Vector3<f64>),
    ) {
        if self.base == Base::Planar {
            // base_theta turns the point about the vertical through the base centre.
            let r = point.coords - frames[0].translation;
            f(0, &Vector3::x());
            f(1, &Vector3::y());
            f(2, &Vector3::new(-r.y, r.x, 0.0));
        }
        for (k, segment) in self.segments[..body].iter().enumerate() {
            let frame = &frames[k + 1];
            let axis = frame.rotation.column(2).into_owned();
            let velocity = if segment.rotational {
                axis.cross(&(point.coords - frame.translation))
            } else {
                axis
            };
            f(segment.dof, &(velocity * segment.scale));
        }
    }
}
