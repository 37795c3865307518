//! Room for the navigation error of the base: a solve with a base tolerance `(dx, dy, dtheta)`
//! converges only when the arm alone (the base locked) still reaches the target, within its
//! limits and clear of the scene, with the base anywhere in the box `x +- dx`, `y +- dy`,
//! `theta +- dtheta` around the answer's base pose. The box is in the map frame for x and y (as
//! nav2's `xy_goal_tolerance`), theta is the base's heading; it is checked at the
//! [`BASE_TOLERANCE_SAMPLES`] poses of [`base_tolerance_offsets`].
//!
//! This file holds the types, the validation and the solver's configuration;
//! `tolerance_check.rs` the arm-only solves at the sample poses and the largest tolerated box,
//! `tolerance_solve.rs` the solve that chooses the base so that every sample passes.

use nalgebra::DVector;

use super::{Solver, Status};
use crate::error::{Error, Result};
use crate::robot::Base;

/// The largest `dx` and `dy` of a base tolerance (m).
pub const MAX_BASE_TOLERANCE_XY: f64 = 0.5;

/// The largest `dtheta` of a base tolerance (rad).
pub const MAX_BASE_TOLERANCE_ANGLE: f64 = std::f64::consts::PI;

/// The number of sample base poses a base tolerance is checked at: the box's centre, its 6 face
/// centres and its 8 corners (see [`base_tolerance_offsets`]).
pub const BASE_TOLERANCE_SAMPLES: usize = 15;

/// The offsets `(x, y, theta)` from the base pose at which a base tolerance `(dx, dy, dtheta)`
/// is checked, in this order: 0 the centre `(0, 0, 0)`; 1-6 the face centres `(-dx, 0, 0)`,
/// `(+dx, 0, 0)`, `(0, -dy, 0)`, `(0, +dy, 0)`, `(0, 0, -dtheta)`, `(0, 0, +dtheta)`; 7-14 the
/// corners `(sx dx, sy dy, st dtheta)` with the signs `(sx, sy, st)` counting in binary from
/// `(-, -, -)` to `(+, +, +)`, st changing fastest. x and y are in the map frame.
///
/// ```
/// let offsets = basepose::base_tolerance_offsets([0.03, 0.02, 0.05]);
/// assert_eq!(offsets[0], [0.0, 0.0, 0.0]);
/// assert_eq!(offsets[2], [0.03, 0.0, 0.0]);
/// assert_eq!(offsets[7], [-0.03, -0.02, -0.05]);
/// assert_eq!(offsets[14], [0.03, 0.02, 0.05]);
/// ```
pub fn base_tolerance_offsets(tolerance: [f64; 3]) -> [[f64; 3]; BASE_TOLERANCE_SAMPLES] {
    let [dx, dy, dt] = tolerance;
    let mut offsets = [[0.0; 3]; BASE_TOLERANCE_SAMPLES];
    for (axis, half) in tolerance.iter().enumerate() {
        offsets[1 + 2 * axis][axis] = -half;
        offsets[2 + 2 * axis][axis] = *half;
    }
    for corner in 0..8 {
        let sign = |bit: usize| if corner & bit == 0 { -1.0 } else { 1.0 };
        offsets[7 + corner] = [sign(4) * dx, sign(2) * dy, sign(1) * dt];
    }
    offsets
}

/// Checks a base tolerance: every entry finite and non-negative, `dx` and `dy` at most
/// [`MAX_BASE_TOLERANCE_XY`], `dtheta` at most [`MAX_BASE_TOLERANCE_ANGLE`].
///
/// # Errors
/// [`Error::InvalidValue`] naming the entry (`base_tolerance[1] (dy)`) and its value.
pub(super) fn validate_base_tolerance(what: &str, tolerance: [f64; 3]) -> Result<()> {
    const NAMES: [&str; 3] = ["dx", "dy", "dtheta"];
    for (i, value) in tolerance.into_iter().enumerate() {
        let (largest, unit) = match i {
            2 => (MAX_BASE_TOLERANCE_ANGLE, "rad (pi)"),
            _ => (MAX_BASE_TOLERANCE_XY, "m"),
        };
        if !(value.is_finite() && (0.0..=largest).contains(&value)) {
            return Err(Error::invalid(
                format!("{what}[{i}] ({})", NAMES[i]),
                value,
                format!("must be between 0 and {largest} {unit}"),
            ));
        }
    }
    Ok(())
}

/// The arm-only solves of a base tolerance at its sample base poses
/// ([`Solver::check_base_tolerance`], [`Solution::base_tolerance`](super::Solution::base_tolerance)).
#[derive(Clone, Debug, PartialEq)]
pub struct BaseToleranceCheck {
    /// The box `(dx, dy, dtheta)`.
    pub tolerance: [f64; 3],
    /// The sample base poses `(x, y, theta)`: the base pose checked plus each offset of
    /// [`base_tolerance_offsets`], in that order, theta wrapped into `(-pi, pi]`.
    pub poses: Vec<[f64; 3]>,
    /// The arm-only answer at each sample pose: a whole-body configuration whose first three
    /// entries are that pose (the best configuration of a solve that did not converge; the
    /// start for a pose the costmap does not allow).
    pub q: Vec<DVector<f64>>,
    /// How each arm-only solve ended ([`Status::BaseNotFree`] for a pose the costmap does not
    /// allow, which is not solved).
    pub status: Vec<Status>,
}

impl BaseToleranceCheck {
    /// Whether every sample pose passed (its arm-only solve converged).
    pub fn passed(&self) -> bool {
        self.status.iter().all(|&s| s == Status::Converged)
    }

    /// The sample poses that did not pass, by index.
    pub fn failed(&self) -> Vec<usize> {
        (0..self.status.len())
            .filter(|&s| self.status[s] != Status::Converged)
            .collect()
    }
}

impl<'a> Solver<'a> {
    /// Leaves room for the base's navigation error: [`Solver::solve`] then converges only when
    /// the target is reached, with the arm alone (the base locked) and clear of the scene as the
    /// solve itself, from every sample pose of the box `x +- dx`, `y +- dy` (map frame),
    /// `theta +- dtheta` around the answer's base pose ([`base_tolerance_offsets`]), and every
    /// sample pose is free on the costmap. The solve runs the plain solve, checks its answer
    /// ([`Solver::check_base_tolerance`]), and when a sample fails solves the samples as one
    /// stacked problem over one base pose (each sample its own arm configuration, its base
    /// offset by the sample's offset) and checks that base pose; when neither passes it returns
    /// the plain answer with [`Status::BaseTolerance`] (a plain solve that does not converge is
    /// returned as it is, unchecked). On a costmap, a plain solve on the free space where the
    /// whole box is free comes between the plain answer and the stacked solve, and the centre's
    /// check needs the box's whole rectangle free (see [`Solver::check_base_tolerance`]). The
    /// answer's [`Solution::base_tolerance`](super::Solution::base_tolerance) holds the check; its
    /// counts (iterations, restarts, queries) cover every solve it took,
    /// [`SolverOptions::time_limit`](super::SolverOptions::time_limit) applies to each of them,
    /// and a recorded trace is the plain solve's.
    ///
    /// ```
    /// use basepose::{Base, Robot, Solver, SolverOptions, Task};
    ///
    /// let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../../python/basepose/data");
    /// let robot = Robot::from_urdf_file(format!("{data}/pr2.urdf"), "l_gripper_tool_frame", Base::Planar)?;
    /// let mut q = robot.mid_configuration();
    /// q[0] = -0.4;
    /// let task = Task::new(robot.fk(q.as_slice())?)?;
    /// let solver = Solver::new(&robot, SolverOptions::default())?.with_base_tolerance([0.03, 0.03, 0.05])?;
    /// let solution = solver.solve(&task, robot.mid_configuration().as_slice())?;
    /// assert!(solution.converged);
    /// let check = solution.base_tolerance.as_ref().expect("asked for");
    /// assert!(check.passed() && check.q.len() == basepose::BASE_TOLERANCE_SAMPLES);
    /// # Ok::<(), basepose::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidValue`] for an entry that is negative, not finite, above
    /// [`MAX_BASE_TOLERANCE_XY`] (dx, dy) or [`MAX_BASE_TOLERANCE_ANGLE`] (dtheta);
    /// [`Error::FixedBaseRobot`] for a robot without a planar base.
    pub fn with_base_tolerance(mut self, tolerance: [f64; 3]) -> Result<Self> {
        self.require_planar("a base tolerance")?;
        validate_base_tolerance("base_tolerance", tolerance)?;
        self.base_tolerance = Some(tolerance);
        Ok(self)
    }

    /// The base tolerance the solves leave room for, if any.
    pub fn base_tolerance(&self) -> Option<[f64; 3]> {
        self.base_tolerance
    }

    /// Locks the base: a solve keeps the base pose of its start and moves the arm alone (its
    /// restarts start the arm from other postures; the costmap does not move a start). An
    /// arm-only solve answers whether the arm reaches from a given base pose.
    pub fn with_base_locked(mut self) -> Self {
        if self.robot.base() == Base::Planar {
            self.inverse_weights.rows_mut(0, 3).fill(0.0);
            self.base_locked = true;
        }
        self
    }

    /// Whether the base is locked ([`Solver::with_base_locked`]).
    pub fn base_locked(&self) -> bool {
        self.base_locked
    }

    /// This solver with the base locked and no base tolerance: the arm-only solver of a check.
    pub(super) fn arm_only(&self) -> Self {
        let mut arm = self.clone();
        arm.base_tolerance = None;
        arm.with_base_locked()
    }

    /// Refuses a robot without a planar base for `what`.
    pub(super) fn require_planar(&self, what: &'static str) -> Result<()> {
        if self.robot.base() != Base::Planar {
            return Err(Error::FixedBaseRobot {
                robot: self.robot.name().to_string(),
                what,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_offsets_are_the_centre_the_face_centres_and_the_corners() {
        let offsets = base_tolerance_offsets([1.0, 2.0, 3.0]);
        assert_eq!(offsets[0], [0.0; 3]);
        let faces = [
            [-1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, -2.0, 0.0],
            [0.0, 2.0, 0.0],
            [0.0, 0.0, -3.0],
            [0.0, 0.0, 3.0],
        ];
        assert_eq!(&offsets[1..7], &faces);
        let mut corners: Vec<[f64; 3]> = offsets[7..].to_vec();
        assert_eq!(corners[1], [-1.0, -2.0, 3.0]);
        assert_eq!(corners[4], [1.0, -2.0, -3.0]);
        corners.dedup();
        assert_eq!(corners.len(), 8);
        for c in &corners {
            assert_eq!([c[0].abs(), c[1].abs(), c[2].abs()], [1.0, 2.0, 3.0]);
        }
    }

    #[test]
    fn bad_tolerances_name_the_entry() {
        for (tolerance, entry) in [
            ([-0.01, 0.0, 0.0], "[0] (dx)"),
            ([0.0, f64::NAN, 0.0], "[1] (dy)"),
            ([0.0, 0.6, 0.0], "[1] (dy)"),
            ([0.0, 0.0, 3.2], "[2] (dtheta)"),
            ([0.0, 0.0, f64::INFINITY], "[2] (dtheta)"),
        ] {
            let err = validate_base_tolerance("base_tolerance", tolerance).unwrap_err();
            assert!(err.to_string().contains(entry), "{err}");
        }
        assert!(validate_base_tolerance("base_tolerance", [0.5, 0.0, std::f64::consts::PI]).is_ok());
    }
}
