//! What the step of eq. (4) does the same whatever the number of task rows: restricting the
//! base's motion, clipping and weighting the error, fading the nullspace term, and locking joints
//! pushed out of their limits. A [`Kernel`] supplies the rest, one weighted step and a joint's
//! velocity in it: the fixed-size kernel of one target (six rows, `step.rs`, kept apart for
//! speed) and the stacked kernel of several (6k rows, `shared/stacked.rs`).

use nalgebra::{DVector, Vector2, Vector3};

use super::SolverOptions;

/// How the base may translate in a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum BaseMotion {
    /// Along x and y, as weighted.
    Free,
    /// Along this unit direction only (sliding along an obstacle).
    Along(Vector2<f64>),
    /// Not at all (blocked, no direction known).
    Locked,
}

impl BaseMotion {
    /// Sets the inverse weights of the base translations that may not move to 0. `Along` keeps
    /// x only: the caller's Jacobian has the derivative along the direction in the x column.
    pub(super) fn restrict(self, active: &mut DVector<f64>) {
        match self {
            BaseMotion::Free => {}
            BaseMotion::Along(_) => active[1] = 0.0,
            BaseMotion::Locked => {
                active[0] = 0.0;
                active[1] = 0.0;
            }
        }
    }

    /// Turns the rate along the direction (in `qdot[0]`) into x and y rates for `Along`.
    pub(super) fn expand(self, qdot: &mut DVector<f64>) {
        if let BaseMotion::Along(direction) = self {
            let rate = qdot[0];
            qdot[0] = direction.x * rate;
            qdot[1] = direction.y * rate;
        }
    }
}

/// The joint-locking state a kernel's buffers hold.
pub(super) trait LockState {
    /// The inverse weights of this step (0 for a locked joint), which joints are locked, and
    /// which were released in this step.
    fn locks(&mut self) -> (&mut DVector<f64>, &mut [bool], &mut [bool]);
    /// Joint i's velocity in the last weighted step.
    fn velocity(&self, i: usize) -> f64;
}

/// One weighted step of eq. (4) over some task rows; [`Kernel::step_with_locking`] adds the
/// joint locking.
pub(super) trait Kernel {
    /// The weighted error, the Jacobian and which of its rows are constrained.
    type Task: ?Sized;
    type Jacobian;
    type Constrained: ?Sized;
    /// The kernel's buffers.
    type Scratch: LockState;

    fn options(&self) -> &SolverOptions;
    /// DoF i's limits.
    fn bounds(&self, i: usize) -> (f64, f64);
    /// The inverse weights W^-1 of every DoF.
    fn inverse_weights(&self) -> &DVector<f64>;

    /// `qdot = J# K e - N' g` with the inverse weights in the scratch's `locks()` (see the
    /// single-target `Solver::weighted_step`); returns whether it damped.
    fn weighted_step(
        &self,
        q: &DVector<f64>,
        task: &Self::Task,
        null_space_scale: f64,
        jacobian: &Self::Jacobian,
        constrained: &Self::Constrained,
        scratch: &mut Self::Scratch,
    ) -> bool;

    /// Joint i's velocity in the last step for inverse weight `w`: with the weight the step
    /// used, the velocity it computed; with a locked joint's own weight, the first-order velocity
    /// it would have if released (the multipliers held fixed).
    fn joint_velocity(
        &self,
        i: usize,
        w: f64,
        q: &DVector<f64>,
        jacobian: &Self::Jacobian,
        scratch: &Self::Scratch,
    ) -> f64;

    /// [`Kernel::weighted_step`], locking joints pushed out of their limits: a joint that sits
    /// at a limit and would be pushed beyond it is locked (its W^-1 set to 0) and the step
    /// recomputed, until no locked joint is left out. Eq. (6) alone would clamp that joint's
    /// share of the step away and leave the other joints' share short of the target, so the plain
    /// loop can stall at a limit forever.
    fn step_with_locking(
        &self,
        q: &DVector<f64>,
        task: &Self::Task,
        fade: f64,
        jacobian: &Self::Jacobian,
        constrained: &Self::Constrained,
        scratch: &mut Self::Scratch,
    ) -> bool {
        if !self.options().lock_joints_at_limits {
            return self.weighted_step(q, task, fade, jacobian, constrained, scratch);
        }
        // Start from the joints locked in the previous iteration that are still at their limit:
        // the set rarely changes from one iteration to the next, so one pass usually suffices.
        let (active, locked, released) = scratch.locks();
        for i in 0..q.len() {
            let (lower, upper) = self.bounds(i);
            locked[i] &= q[i] <= lower || q[i] >= upper;
            if locked[i] {
                active[i] = 0.0;
            }
        }
        released.fill(false);
        let mut damped = false;
        // Each pass locks or releases at least one joint, and each joint is released at most
        // once, so the passes end; the bound is a second guard.
        for _ in 0..=2 * q.len() {
            damped = self.weighted_step(q, task, fade, jacobian, constrained, scratch);
            let mut changed = false;
            for i in 0..q.len() {
                let (lower, upper) = self.bounds(i);
                let (at_lower, at_upper) = (q[i] <= lower, q[i] >= upper);
                if !(at_lower || at_upper) {
                    continue;
                }
                // The joint's velocity if it were free: exact for a free joint, the first-order
                // estimate from the multipliers for a locked one.
                let is_locked = scratch.locks().1[i];
                let velocity = if is_locked {
                    self.joint_velocity(i, self.inverse_weights()[i], q, jacobian, scratch)
                } else {
                    scratch.velocity(i)
                };
                let pushed_out = (at_lower && velocity < 0.0) || (at_upper && velocity > 0.0);
                let (active, locked, released) = scratch.locks();
                // A joint released in this step that is pushed out again stays locked: without
                // this the estimate and the recomputed step can disagree back and forth.
                if pushed_out && !locked[i] {
                    locked[i] = true;
                    active[i] = 0.0;
                    changed = true;
                } else if !pushed_out && locked[i] && !released[i] {
                    locked[i] = false;
                    released[i] = true;
                    active[i] = self.inverse_weights()[i];
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        damped
    }
}

/// The factor on the nullspace terms at error norm `error` (see
/// [`SolverOptions::null_space_fade`]).
pub(super) fn null_space_scale(options: &SolverOptions, error: f64) -> f64 {
    let fade = options.null_space_fade;
    if fade > 0.0 {
        (error / fade).min(1.0)
    } else {
        1.0
    }
}

/// `K e` of one target's six rows of `error` into `out`, the position and rotation parts
/// clipped to their maximum norms.
pub(super) fn clipped_gain_error(options: &SolverOptions, error: &[f64], out: &mut [f64]) {
    let clip = |v: Vector3<f64>, limit: f64| {
        let norm = v.norm();
        if norm > limit {
            v * (limit / norm)
        } else {
            v
        }
    };
    let linear = clip(
        Vector3::new(error[0], error[1], error[2]),
        options.max_linear_error,
    );
    let angular = clip(
        Vector3::new(error[3], error[4], error[5]),
        options.max_angular_error,
    );
    for k in 0..3 {
        out[k] = options.task_gain[k] * linear[k];
        out[k + 3] = options.task_gain[k + 3] * angular[k];
    }
}
