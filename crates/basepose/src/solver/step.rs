//! One iteration's step: the weighted pseudo-inverse, the nullspace term and joint locking
//! (eq. 4 and what the default adds to it).

use nalgebra::{DVector, Matrix6, Matrix6xX, Vector6};

use super::constrained::Constraints;
use super::kernel::{clipped_gain_error, null_space_scale, BaseMotion, Kernel, LockState};
use super::linalg::{solve_spd, weighted_gram};
use super::{Solver, SolverOptions};

/// Per-solve buffers, allocated once so that iterations allocate nothing.
pub(super) struct Scratch {
    /// The factor on the joint-limit term in this attempt (see [`RESTART_SPRING_DECAY`]).
    pub(super) spring: f64,
    /// W^-1 with locked joints set to 0.
    pub(super) active: DVector<f64>,
    /// The joints locked at a limit (kept from one iteration to the next).
    pub(super) locked: Vec<bool>,
    /// The joints released in the current step (each is released at most once per step).
    pub(super) released: Vec<bool>,
    /// The multipliers z of the last step's task part: `J# K e = W^-1 J^T z`.
    pub(super) multipliers: Vector6<f64>,
    /// The multipliers z' of its nullspace part: `J#' J g = P W^-1 J^T z'`.
    pub(super) null_multipliers: Vector6<f64>,
    /// Whether the last step projected in the metric `W P^-1` (false: literal, or no pull).
    pub(super) metric_used: bool,
    /// The factor the last step put on the joint-limit term.
    pub(super) null_space_scale: f64,
    pub(super) gradient: DVector<f64>,
    pub(super) qdot: DVector<f64>,
    pub(super) next: DVector<f64>,
    /// The collision cost's gradient `d(H_collision)/dq` (eq. 10), added to the nullspace pull
    /// (times W^-1) when `collision_pull` is set.
    pub(super) collision_gradient: DVector<f64>,
    /// Whether the collision cost pulls in this step.
    pub(super) collision_pull: bool,
    /// The fading of the nullspace terms by the error in this step (the collision cost fades as
    /// the joint-limit term does, without its decay over restarts).
    pub(super) collision_fade: f64,
    /// The velocity dampers active in this step (none without a scene).
    pub(super) constraints: Constraints,
}

impl Scratch {
    /// Buffers for a robot of `n` DoFs; the collision terms' only `with_collisions` (a solve
    /// without a scene allocates none of them).
    pub(super) fn new(n: usize, with_collisions: bool) -> Self {
        let m = if with_collisions { n } else { 0 };
        Scratch {
            spring: 1.0,
            active: DVector::zeros(n),
            locked: vec![false; n],
            released: vec![false; n],
            multipliers: Vector6::zeros(),
            null_multipliers: Vector6::zeros(),
            metric_used: false,
            null_space_scale: 0.0,
            gradient: DVector::zeros(n),
            qdot: DVector::zeros(n),
            next: DVector::zeros(n),
            collision_gradient: DVector::zeros(m),
            collision_pull: false,
            collision_fade: 1.0,
            constraints: Constraints::new(m),
        }
    }
}

impl Solver<'_> {
    /// The update of eq. (4) for configuration `q`: writes `scratch.qdot` and returns whether
    /// the step was damped. Free rows of `error` and `jacobian` are zero. Joints pushed out of
    /// their limits are locked ([`Kernel::step_with_locking`]).
    ///
    /// `base` restricts the base's translation: along one direction (the caller passes the
    /// Jacobian with its x column replaced by the derivative along that direction; the y column
    /// drops out), or not at all.
    pub(super) fn step(
        &self,
        q: &DVector<f64>,
        error: &Vector6<f64>,
        jacobian: &Matrix6xX<f64>,
        constrained: [bool; 6],
        base: BaseMotion,
        scratch: &mut Scratch,
    ) -> bool {
        scratch.active.copy_from(&self.inverse_weights);
        base.restrict(&mut scratch.active);
        let mut task = Vector6::zeros();
        clipped_gain_error(&self.options, error.as_slice(), task.as_mut_slice());
        scratch.collision_fade = null_space_scale(&self.options, error.norm());
        let fade = scratch.collision_fade * scratch.spring;
        let damped = self.step_with_locking(q, &task, fade, jacobian, &constrained, scratch);
        base.expand(&mut scratch.qdot);
        damped
    }
}

impl LockState for Scratch {
    fn locks(&mut self) -> (&mut DVector<f64>, &mut [bool], &mut [bool]) {
        (&mut self.active, &mut self.locked, &mut self.released)
    }

    fn velocity(&self, i: usize) -> f64 {
        self.qdot[i]
    }
}

/// The fixed-size kernel of one target's six rows.
impl Kernel for Solver<'_> {
    type Task = Vector6<f64>;
    type Jacobian = Matrix6xX<f64>;
    type Constrained = [bool; 6];
    type Scratch = Scratch;

    fn options(&self) -> &SolverOptions {
        &self.options
    }

    #[inline]
    fn bounds(&self, i: usize) -> (f64, f64) {
        let dof = &self.robot.dofs()[i];
        (dof.lower, dof.upper)
    }

    fn inverse_weights(&self) -> &DVector<f64> {
        &self.inverse_weights
    }

    /// One step with the inverse weights in `scratch.active`:
    ///
    /// `qdot = J# K e - N' g`, with `J# = W^-1 J^T A^-1`, `A = J W^-1 J^T`, and the joint-limit
    /// pull `g` (`g_i = w_i alpha_i (q_i - q_i0)`, the gradient of H preconditioned by
    /// `P_i = range_i^2 / 2`) projected by `N' = I - J#' J`, the pseudo-inverse `J#'` taken in the
    /// metric `W P^-1`. `N' P W^-1` is symmetric positive semi-definite, so the nullspace motion
    /// always descends H (a preconditioned gradient projected in the plain W metric need not,
    /// and can raise H while claiming to lower it). The literal eq. (4) projects with `N`
    /// (`P = I`), one linear solve instead of two.
    fn weighted_step(
        &self,
        q: &DVector<f64>,
        task: &Vector6<f64>,
        null_space_scale: f64,
        jacobian: &Matrix6xX<f64>,
        constrained: &[bool; 6],
        scratch: &mut Scratch,
    ) -> bool {
        let mut pulling = false;
        for i in 0..q.len() {
            scratch.gradient[i] = null_space_scale
                * scratch.active[i]
                * self.limit_gradient_scale[i]
                * (q[i] - self.centres[i]);
            pulling |= scratch.gradient[i] != 0.0;
        }
        if scratch.collision_pull {
            add_collision_pull(scratch);
            pulling = true;
        }
        if !scratch.constraints.is_empty() {
            return constrained_step(task, null_space_scale, jacobian, *constrained, scratch);
        }
        let inverse_weights = &scratch.active;
        let metric = self.null_space_metric.as_ref().filter(|_| pulling);
        // A = J W^-1 J^T (and A' = J P W^-1 J^T); a free row has 1 on the diagonal so that A
        // stays invertible and its multiplier comes out 0.
        let mut a = weighted_gram(jacobian, |i| inverse_weights[i]);
        let mut a_metric = match metric {
            Some(p) => weighted_gram(jacobian, |i| inverse_weights[i] * p[i]),
            None => Matrix6::zeros(),
        };
        let pull = jacobian * &scratch.gradient;
        // Literal: one solve, J# (K e + J g) - g. Metric: J# K e - g + P W^-1 J^T A'^-1 J g.
        let mut rhs = if metric.is_some() { *task } else { task + pull };
        let mut rhs_metric = pull;
        for (row, constrained) in constrained.iter().enumerate() {
            if !constrained {
                a[(row, row)] = 1.0;
                a_metric[(row, row)] = 1.0;
                rhs[row] = 0.0;
                rhs_metric[row] = 0.0;
            }
        }
        let (multipliers, mut damped) = solve_spd(a, rhs);
        scratch.multipliers = multipliers;
        scratch.null_multipliers = Vector6::zeros();
        if metric.is_some() {
            let (null_multipliers, null_damped) = solve_spd(a_metric, rhs_metric);
            scratch.null_multipliers = null_multipliers;
            damped |= null_damped;
        }
        scratch.metric_used = metric.is_some();
        scratch.null_space_scale = null_space_scale;
        for i in 0..q.len() {
            scratch.qdot[i] = self.joint_velocity(i, scratch.active[i], q, jacobian, scratch);
        }
        damped
    }

    fn joint_velocity(
        &self,
        i: usize,
        w: f64,
        q: &DVector<f64>,
        jacobian: &Matrix6xX<f64>,
        scratch: &Scratch,
    ) -> f64 {
        let column = jacobian.column(i);
        let mut pull = scratch.null_space_scale * w * self.limit_gradient_scale[i] * (q[i] - self.centres[i]);
        if scratch.collision_pull {
            pull += scratch.collision_fade * w * scratch.collision_gradient[i];
        }
        let projected = match (&self.null_space_metric, scratch.metric_used) {
            (Some(p), true) => w * p[i] * column.dot(&scratch.null_multipliers),
            _ => 0.0,
        };
        w * column.dot(&scratch.multipliers) - pull + projected + scratch.constraints.joint_share(i, w)
    }
}

/// Adds the collision cost's pull (times W^-1, faded) to the nullspace gradient: only with a
/// scene, so out of the line of the plain step.
#[cold]
#[inline(never)]
fn add_collision_pull(scratch: &mut Scratch) {
    let fade = scratch.collision_fade;
    for i in 0..scratch.gradient.len() {
        scratch.gradient[i] += fade * scratch.active[i] * scratch.collision_gradient[i];
    }
}

/// The step with the velocity dampers of `scratch.constraints` as constraints above the task
/// (only with a scene, so out of the line of the plain step); returns whether a level was damped.
#[cold]
#[inline(never)]
fn constrained_step(
    task: &Vector6<f64>,
    null_space_scale: f64,
    jacobian: &Matrix6xX<f64>,
    constrained: [bool; 6],
    scratch: &mut Scratch,
) -> bool {
    let (multipliers, damped) = scratch.constraints.step(
        &scratch.active,
        jacobian,
        task,
        constrained,
        &scratch.gradient,
        &mut scratch.qdot,
    );
    scratch.multipliers = multipliers;
    scratch.null_multipliers = Vector6::zeros();
    scratch.metric_used = false;
    scratch.null_space_scale = null_space_scale;
    damped
}
