//! The iteration loop of one solve: attempts from the start and its restarts, the costmap's
//! truncation of the base step, and the final check.

use nalgebra::{DVector, Matrix6xX, Vector2, Vector6};

use super::step::{BaseMotion, Scratch};
use super::{Solution, Solver, Status, TraceRow, INTERRUPT_CHECK_INTERVAL, RECENT_ITERATIONS};
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::free_space::FreeSpace;
use crate::task::Task;

/// The trace rows reserved before a recorded solve (beyond this, the trace grows as it must).
const MAX_RESERVED_TRACE_ROWS: usize = 4096;
/// Each restart multiplies the joint-limit term by this: a target that needs joints close to
/// their limits is one that the pull towards mid-range keeps an attempt from reaching (it stalls
/// a millimetre short), so later attempts pull less.
pub(super) const RESTART_SPRING_DECAY: f64 = 0.5;
/// An attempt whose best error has not halved over this many iterations has stalled.
pub(super) const STALL_WINDOW: usize = 25;

/// What happened in an attempt's last [`RECENT_ITERATIONS`] iterations, one bit per iteration
/// (the newest lowest), for the diagnosis of a solve that did not converge.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Recent {
    /// The costmap truncated the base step.
    truncated: u32,
    /// A bounded joint sat at a limit after the step.
    at_limit: u32,
    /// Iterations recorded, up to [`RECENT_ITERATIONS`].
    count: usize,
}

impl Recent {
    const MASK: u32 = (1 << RECENT_ITERATIONS) - 1;

    pub(super) fn push(&mut self, truncated: bool, at_limit: bool) {
        let shift = |bits: u32, flag: bool| ((bits << 1) | u32::from(flag)) & Self::MASK;
        self.truncated = shift(self.truncated, truncated);
        self.at_limit = shift(self.at_limit, at_limit);
        self.count = (self.count + 1).min(RECENT_ITERATIONS);
    }

    /// Why an attempt ended short of the tolerance.
    pub(super) fn diagnose(&self, improving: bool) -> Status {
        let most = |bits: u32| self.count > 0 && 2 * bits.count_ones() as usize >= self.count;
        if improving {
            Status::MaxIterations
        } else if most(self.truncated) {
            Status::BaseBlocked
        } else if most(self.at_limit) {
            Status::JointLimits
        } else {
            Status::Stalled
        }
    }
}

/// The state of one solve over its attempts.
pub(super) struct Search<'s, 'a> {
    solver: &'s Solver<'a>,
    task: &'s Task,
    /// Where the base must stay: the solver's free space, seen through the solve's counter.
    free_space: Option<&'s dyn FreeSpace>,
    jacobian: Matrix6xX<f64>,
    /// The Jacobian with the base's translation restricted to one direction (sliding).
    restricted: Matrix6xX<f64>,
    scratch: Scratch,
    iterations: usize,
    restarts: usize,
    damped: usize,
    truncated: usize,
    /// Set when the solver's [`Interrupt`] asked to stop.
    interrupted: bool,
    best: DVector<f64>,
    best_error: f64,
    /// What stopped the attempt that found `best` (see [`Status`]).
    diagnosis: Status,
    /// The last iterations of the current attempt, one bit per iteration (newest lowest).
    recent: Recent,
    trace: Vec<TraceRow>,
}

impl<'s, 'a> Search<'s, 'a> {
    pub(super) fn new(solver: &'s Solver<'a>, task: &'s Task, free_space: Option<&'s dyn FreeSpace>) -> Self {
        let n = solver.robot.dof();
        Search {
            solver,
            task,
            free_space,
            jacobian: Matrix6xX::zeros(n),
            restricted: Matrix6xX::zeros(n),
            scratch: Scratch::new(n),
            iterations: 0,
            restarts: 0,
            damped: 0,
            truncated: 0,
            interrupted: false,
            best: DVector::zeros(n),
            best_error: f64::INFINITY,
            diagnosis: Status::MaxIterations,
            recent: Recent::default(),
            trace: if solver.options.record {
                // One row per iteration and attempt; reserved up to a bound, as max_iterations
                // may be huge for a solve that converges in a few.
                let rows = solver
                    .options
                    .max_iterations
                    .saturating_add(solver.options.max_restarts + 1);
                Vec::with_capacity(rows.min(MAX_RESERVED_TRACE_ROWS))
            } else {
                Vec::new()
            },
        }
    }

    /// Runs the attempts: from `first`, then from the restarts of [`Search::start_poses`] while
    /// an attempt stalls and iterations are left, and returns the final check's [`Solution`].
    ///
    /// # Errors
    /// [`Error::Interrupted`] when the solver's interrupt asked to stop.
    pub(super) fn over_starts(mut self, first: DVector<f64>) -> Result<Solution> {
        let solver = self.solver;
        let restarts = restarts(solver, self.task, &first, self.free_space);
        let mut starts = std::iter::once(first).chain(restarts).enumerate().peekable();
        while let Some((attempt, start)) = starts.next() {
            if self.interrupted || self.iterations >= solver.options.max_iterations {
                break;
            }
            self.restarts = attempt;
            // A fixed base has no restarts, and a restart pose in an obstacle is skipped: only
            // when another start follows may a stalled attempt give way to it.
            let another_start = starts.peek().is_some();
            if self.run(attempt, start, another_start) {
                break;
            }
        }
        if self.interrupted {
            return Err(Error::Interrupted);
        }
        Ok(self.finish())
    }

    /// Iterates from `q` until the error is below tolerance (returns true), the attempt stalls
    /// while `another_start` is left to try, or the budget runs out (false).
    fn run(&mut self, attempt: usize, mut q: DVector<f64>, another_start: bool) -> bool {
        let solver = self.solver;
        let options = &solver.options;
        self.scratch.spring = RESTART_SPRING_DECAY.powi(attempt as i32);
        self.recent = Recent::default();
        let mut attempt_best = f64::INFINITY;
        let mut window_start = f64::INFINITY;
        let mut since_window = 0;
        let mut found_best = false;
        // Diagnoses the attempt, when it found the best configuration, and returns `converged`.
        let end = |search: &mut Self, found_best: bool, converged: bool, best: f64, window_start: f64| {
            if found_best {
                let improving = !(window_start.is_finite() && best > 0.5 * window_start);
                search.diagnosis = search.recent.diagnose(improving);
            }
            converged
        };
        loop {
            let tip = solver.robot.fk_jacobian_into(q.as_slice(), &mut self.jacobian);
            let error = self.task.error_with(&tip, options.twist_swing_error);
            let norm = error.norm();
            if options.record {
                self.trace.push(TraceRow {
                    attempt,
                    error: norm,
                    cost: solver.joint_limit_cost(q.as_slice()),
                    q: q.clone(),
                });
            }
            if norm < self.best_error {
                self.best_error = norm;
                self.best.copy_from(&q);
                found_best = true;
            }
            if norm < options.tolerance {
                return end(self, found_best, true, attempt_best, window_start);
            }
            if self.iterations >= options.max_iterations {
                return end(self, found_best, false, attempt_best, window_start);
            }
            if self.iterations % INTERRUPT_CHECK_INTERVAL == INTERRUPT_CHECK_INTERVAL - 1
                && solver.interrupt.is_some_and(|stop| stop.interrupted())
            {
                self.interrupted = true;
                return false;
            }
            attempt_best = attempt_best.min(norm);
            since_window += 1;
            if since_window == STALL_WINDOW {
                // A stalled attempt gives way to the next start, if any is left.
                if attempt_best > 0.5 * window_start && another_start {
                    return end(self, found_best, false, attempt_best, window_start);
                }
                window_start = attempt_best;
                since_window = 0;
            }
            self.task.project_jacobian(&mut self.jacobian);
            let truncated = self.truncated;
            self.iterate(&mut q, &error);
            let at_limit = solver.robot.at_a_limit(q.as_slice());
            self.recent.push(self.truncated > truncated, at_limit);
            self.iterations += 1;
        }
    }

    /// One update: the step of eq. (4), then [`Search::propose`]. When the costmap blocks the
    /// base's step (section II-E), the step is recomputed with the base sliding along the
    /// obstacle (or, where no direction is known, with its x/y locked), so that the arm and the
    /// heading take over the part of the task the base cannot do; with truncation alone the
    /// other joints would keep moving as if the base had, and the solve would stall at the
    /// obstacle. The slid step is truncated again if it still runs into the obstacle.
    fn iterate(&mut self, q: &mut DVector<f64>, error: &Vector6<f64>) {
        let solver = self.solver;
        let constrained = self.task.constrained();
        if solver.step(
            q,
            error,
            &self.jacobian,
            constrained,
            BaseMotion::Free,
            &mut self.scratch,
        ) {
            self.damped += 1;
        }
        let Some(blocked_at) = self.propose(q) else {
            q.copy_from(&self.scratch.next);
            return;
        };
        self.truncated += 1;
        if !solver.options.slide_along_obstacles {
            q.copy_from(&self.scratch.next);
            return;
        }
        let space = self.free_space.expect("only a free space blocks the base");
        let motion = match space.outward_normal(blocked_at[0], blocked_at[1]) {
            Some([nx, ny]) => BaseMotion::Along(Vector2::new(-ny, nx)),
            None => BaseMotion::Locked,
        };
        let jacobian = match motion {
            BaseMotion::Along(direction) => {
                self.restricted.copy_from(&self.jacobian);
                let along = self.jacobian.column(0) * direction.x + self.jacobian.column(1) * direction.y;
                self.restricted.set_column(0, &along);
                self.restricted.column_mut(1).fill(0.0);
                &self.restricted
            }
            _ => &self.jacobian,
        };
        if solver.step(q, error, jacobian, constrained, motion, &mut self.scratch) {
            self.damped += 1;
        }
        self.propose(q);
        q.copy_from(&self.scratch.next);
    }

    /// Writes `q + qdot dt` into `scratch.next`, with the step scaled to `max_joint_step`,
    /// clamped (eq. 6), and its base x/y part truncated by bisection to stay free (section II-E).
    /// Returns where the base was stopped when the step was truncated.
    fn propose(&mut self, q: &DVector<f64>) -> Option<[f64; 2]> {
        let solver = self.solver;
        let options = &solver.options;
        let largest = self.scratch.qdot.amax() * options.dt;
        let scale = if largest > options.max_joint_step {
            options.max_joint_step / largest
        } else {
            1.0
        };
        let next = &mut self.scratch.next;
        next.copy_from(q);
        next.axpy(options.dt * scale, &self.scratch.qdot, 1.0);
        solver.robot.clamp(next.as_mut_slice());
        let mut blocked = None;
        if let (Some(space), crate::robot::Base::Planar) = (self.free_space, solver.robot.base()) {
            if !space.is_free(next[0], next[1]) {
                let s = space.free_fraction([q[0], q[1]], [next[0], next[1]], options.bisection_tolerance);
                next[0] = q[0] + s * (next[0] - q[0]);
                next[1] = q[1] + s * (next[1] - q[1]);
                blocked = Some([next[0], next[1]]);
            }
        }
        blocked
    }

    /// The final check: `converged` only when FK of the best q meets the tolerance, every joint
    /// is within its limits and the base is free.
    fn finish(self) -> Solution {
        let solver = self.solver;
        let mut q = self.best;
        if solver.robot.base() == crate::robot::Base::Planar {
            q[2] = crate::check::wrap_angle(q[2]);
        }
        let tip: Frame = solver.robot.fk_unchecked(q.as_slice());
        let twist_swing = solver.options.twist_swing_error;
        let error = self.task.error_with(&tip, twist_swing).norm();
        let (position_error, rotation_error) = self.task.error_norms_with(&tip, twist_swing);
        let base_free = match (self.free_space, solver.robot.base()) {
            (Some(space), crate::robot::Base::Planar) => space.is_free(q[0], q[1]),
            _ => true,
        };
        let met_tolerance = error < solver.options.tolerance; // false for NaN too
        let status = if !met_tolerance {
            match solver.robot.tip_height_bounds() {
                Some([low, high]) if !(low..=high).contains(&self.task.target().translation.z) => {
                    Status::OutOfReach
                }
                _ => self.diagnosis,
            }
        } else if !solver.robot.within_limits(q.as_slice()) {
            Status::OutsideLimits
        } else if !base_free {
            Status::BaseNotFree
        } else {
            Status::Converged
        };
        Solution {
            cost: solver.joint_limit_cost(q.as_slice()),
            q,
            base: solver.robot.base(),
            converged: status == Status::Converged,
            status,
            iterations: self.iterations,
            restarts: self.restarts,
            damped_iterations: self.damped,
            truncated_iterations: self.truncated,
            costmap_queries: 0,
            position_error,
            rotation_error,
            trace: self.trace,
        }
    }
}

/// The restarts after `first`: base poses on a circle around the target, each with the
/// target where the arm reaches best (the tip's planar offset at mid-range), arm at mid-range,
/// skipping those whose base is not free.
fn restarts<'s>(
    solver: &'s Solver<'_>,
    task: &'s Task,
    first: &DVector<f64>,
    free_space: Option<&'s dyn FreeSpace>,
) -> impl Iterator<Item = DVector<f64>> + 's {
    let planar = solver.robot.base() == crate::robot::Base::Planar;
    let reach = solver.reach;
    let target = task.target().translation;
    let toward = (target.y - first[1]).atan2(target.x - first[0]) - reach.y.atan2(reach.x);
    let mid = &solver.centres;
    (1..=solver.options.max_restarts).filter_map(move |k| {
        if !planar {
            return None;
        }
        // Alternate around the heading that faces the target from the first start.
        let turn = k.div_ceil(2) as f64 * std::f64::consts::PI / 4.0 * if k % 2 == 1 { 1.0 } else { -1.0 };
        let heading = toward + turn;
        let (s, c) = heading.sin_cos();
        let mut q = mid.clone();
        q[0] = target.x - (c * reach.x - s * reach.y);
        q[1] = target.y - (s * reach.x + c * reach.y);
        q[2] = heading;
        match free_space {
            Some(space) if !space.is_free(q[0], q[1]) => None,
            _ => Some(q),
        }
    })
}
