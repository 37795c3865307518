//! The iteration loop of one solve: attempts from the start and its restarts, the costmap's
//! truncation of the base step, the collision dampers and truncation with a scene, and the final
//! check.

use nalgebra::{DVector, Matrix6xX, Vector2, Vector6};

use super::collision::Collisions;
use super::kernel::BaseMotion;
use super::recent::Recent;
use super::restarts::restarts;
use super::step::Scratch;
use super::{Solution, Solver, Status, TraceRow, INTERRUPT_CHECK_INTERVAL};
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::map::free_space::FreeSpace;
use crate::task::Task;

/// The trace rows reserved before a recorded solve (beyond this, the trace grows as it must).
const MAX_RESERVED_TRACE_ROWS: usize = 4096;
/// Each restart multiplies the joint-limit term by this: a target that needs joints close to
/// their limits is one that the pull towards mid-range keeps an attempt from reaching (it stalls
/// a millimetre short), so later attempts pull less.
pub(super) const RESTART_SPRING_DECAY: f64 = 0.5;
/// An attempt whose best error has not halved over this many iterations has stalled.
pub(super) const STALL_WINDOW: usize = 25;
/// How many times a step that brings a pair closer than the collision margin is halved before
/// the configuration is kept as it is for this iteration.
const COLLISION_HALVINGS: usize = 6;
/// The iterations an attempt may spend repairing a pose reached in collision before it gives way
/// to the next start.
const REPAIR_ITERATIONS: usize = 30;
/// A pose reached with a link deeper than this (m) inside an obstacle is not repaired: the
/// dampers push such a link out through the nearer face, which for a thin board or wall is
/// mostly the far side of the target, and the attempt gives way to the next start at once.
const DEEPEST_REPAIRED: f64 = 0.05;

/// The state of one solve over its attempts.
pub(super) struct Search<'s, 'a> {
    solver: &'s Solver<'a>,
    task: &'s Task,
    /// Where the base must stay: the solver's free space, seen through the solve's counter.
    free_space: Option<&'s dyn FreeSpace>,
    /// With a scene: the collision state (boxed: a solve without a scene moves no room for it).
    collisions: Option<Box<Collisions<'s>>>,
    /// Whether no checked pair is closer than the margin at the configuration being stepped
    /// from (always true without a scene).
    free: bool,
    /// Whether the dampers or the collision truncation held back the last step.
    held: bool,
    /// Whether the attempt is repairing a pose reached in collision: the dampers and the
    /// collision truncation act only then (or from the start with
    /// [`SolverOptions::collisions_from_start`](super::SolverOptions::collisions_from_start)).
    repairing: bool,
    /// Whether this attempt evaluates the collision terms from its first iteration.
    from_start: bool,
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
    /// When [`SolverOptions::time_limit`](crate::SolverOptions::time_limit) runs out, and
    /// whether it has.
    deadline: Option<std::time::Instant>,
    timed_out: bool,
    best: DVector<f64>,
    best_error: f64,
    /// Whether `best` is free of collision (preferred over a smaller error in collision).
    best_free: bool,
    /// What stopped the attempt that found `best` (see [`Status`]).
    diagnosis: Status,
    /// The last iterations of the current attempt, one bit per iteration (newest lowest).
    recent: Recent,
    trace: Vec<TraceRow>,
}

impl<'s, 'a> Search<'s, 'a> {
    pub(super) fn new(
        solver: &'s Solver<'a>,
        task: &'s Task,
        free_space: Option<&'s dyn FreeSpace>,
    ) -> Result<Self> {
        let n = solver.robot.dof();
        let collisions = match solver.scene {
            Some(scene) => Some(Box::new(Collisions::new(solver.robot, scene, &solver.options)?)),
            None => None,
        };
        Ok(Search {
            solver,
            task,
            free_space,
            collisions,
            free: true,
            held: false,
            repairing: false,
            from_start: false,
            jacobian: Matrix6xX::zeros(n),
            restricted: Matrix6xX::zeros(n),
            scratch: Scratch::new(n, solver.scene.is_some()),
            iterations: 0,
            restarts: 0,
            damped: 0,
            truncated: 0,
            interrupted: false,
            deadline: solver.options.time_limit.and_then(|limit| {
                std::time::Instant::now().checked_add(std::time::Duration::from_secs_f64(limit))
            }),
            timed_out: false,
            best: DVector::zeros(n),
            best_error: f64::INFINITY,
            best_free: false,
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
        })
    }

    /// Runs the attempts: from `first`, then from the restarts of [`Search::start_poses`] while
    /// an attempt stalls and iterations are left, and returns the final check's [`Solution`].
    ///
    /// # Errors
    /// [`Error::Interrupted`] when the solver's interrupt asked to stop; a collision query's
    /// error.
    pub(super) fn over_starts(mut self, first: DVector<f64>) -> Result<Solution> {
        let solver = self.solver;
        if self.out_of_reach() {
            // No base pose brings the tip to that height: nothing to iterate.
            self.best = first;
            self.diagnosis = Status::OutOfReach;
            return self.finish();
        }
        let restarts = restarts(solver, self.task, &first, self.free_space);
        let mut starts = std::iter::once(first).chain(restarts).enumerate().peekable();
        while let Some((attempt, start)) = starts.next() {
            if self.interrupted || self.timed_out || self.iterations >= solver.options.max_iterations {
                break;
            }
            self.restarts = attempt;
            // A fixed base has no restarts, and a restart pose in an obstacle is skipped: only
            // when another start follows may a stalled attempt give way to it.
            let another_start = starts.peek().is_some();
            if self.run(attempt, start, another_start)? {
                break;
            }
        }
        if self.interrupted {
            return Err(Error::Interrupted);
        }
        self.finish()
    }

    /// Iterates from `q` until the error is below tolerance (returns true), the attempt stalls
    /// while `another_start` is left to try, or the budget runs out (false).
    fn run(&mut self, attempt: usize, mut q: DVector<f64>, another_start: bool) -> Result<bool> {
        let solver = self.solver;
        let options = &solver.options;
        self.scratch.spring = RESTART_SPRING_DECAY.powi(attempt as i32);
        self.recent = Recent::default();
        let mut attempt_best = f64::INFINITY;
        let mut window_start = f64::INFINITY;
        let mut since_window = 0;
        let mut found_best = false;
        // Diagnoses the attempt, when it found the best configuration, and returns `converged`.
        // A repair holds the pose while the dampers push the pairs apart: it is never counted
        // as improving on the error.
        let end = |search: &mut Self,
                   found_best: bool,
                   converged: bool,
                   best: f64,
                   window_start: f64,
                   repairing: bool| {
            if found_best {
                let stalled = window_start.is_finite() && best > 0.5 * window_start;
                let improving = !(repairing || stalled);
                search.diagnosis = search.recent.diagnose(improving);
            }
            converged
        };
        // With a scene: the iterations this attempt has spent repairing (it reached the pose in
        // collision and now pushes the colliding pairs apart while the pose is held).
        let mut repair: Option<usize> = None;
        self.repairing = false;
        self.from_start = options.collisions_from_start;
        loop {
            let tip = solver.robot.fk_jacobian_into(q.as_slice(), &mut self.jacobian);
            let error = self.task.error_with(&tip, options.twist_swing_error);
            let norm = error.norm();
            if let Some(collisions) = &mut self.collisions {
                // Checked while repairing, whenever the pose is reached (converge or repair?), and
                // in every iteration when the collision terms act from the start.
                if self.repairing || norm < options.tolerance || self.from_start {
                    self.free = collisions.observe(q.as_slice())?;
                    self.scratch.collision_pull = collisions.pulls();
                    if self.scratch.collision_pull {
                        collisions.cost_gradient(&mut self.scratch.collision_gradient);
                    }
                } else {
                    self.free = false; // not checked
                    self.scratch.collision_pull = false;
                }
            }
            if options.record {
                self.trace.push(TraceRow {
                    attempt,
                    error: norm,
                    joint_limit_cost: solver.joint_limit_cost(q.as_slice()),
                    q: q.clone(),
                });
            }
            // Free of collision beats a smaller error (without a scene every q is free).
            let better = match (self.free, self.best_free) {
                (true, false) => true,
                (false, true) => false,
                _ => norm < self.best_error,
            };
            if better {
                self.best_error = norm;
                self.best_free = self.free;
                self.best.copy_from(&q);
                found_best = true;
            }
            if norm < options.tolerance && self.free {
                return Ok(end(self, found_best, true, attempt_best, window_start, false));
            }
            if norm < options.tolerance && repair.is_none() {
                if let Some(collisions) = &self.collisions {
                    repair = Some(0);
                    self.repairing = !self.from_start;
                    if collisions.deepest < -DEEPEST_REPAIRED && another_start {
                        return Ok(end(self, found_best, false, attempt_best, window_start, true));
                    }
                }
            }
            if self.iterations >= options.max_iterations {
                return Ok(end(
                    self,
                    found_best,
                    false,
                    attempt_best,
                    window_start,
                    repair.is_some(),
                ));
            }
            if self.iterations % INTERRUPT_CHECK_INTERVAL == INTERRUPT_CHECK_INTERVAL - 1
                && solver.interrupt.is_some_and(|stop| stop.interrupted())
            {
                self.interrupted = true;
                return Ok(false);
            }
            if self
                .deadline
                .is_some_and(|deadline| std::time::Instant::now() >= deadline)
            {
                self.timed_out = true;
                return Ok(end(
                    self,
                    found_best,
                    false,
                    attempt_best,
                    window_start,
                    repair.is_some(),
                ));
            }
            attempt_best = attempt_best.min(norm);
            if let Some(spent) = repair {
                // A repair that has not freed the pose gives way to the next start.
                if spent >= REPAIR_ITERATIONS && another_start {
                    return Ok(end(
                        self,
                        found_best,
                        false,
                        attempt_best,
                        window_start,
                        repair.is_some(),
                    ));
                }
                repair = Some(spent + 1);
                since_window = 0;
            }
            since_window += 1;
            if since_window == STALL_WINDOW {
                // A stalled attempt gives way to the next start, if any is left.
                if attempt_best > 0.5 * window_start && another_start {
                    return Ok(end(
                        self,
                        found_best,
                        false,
                        attempt_best,
                        window_start,
                        repair.is_some(),
                    ));
                }
                window_start = attempt_best;
                since_window = 0;
            }
            self.task.project_jacobian(&mut self.jacobian);
            let truncated = self.truncated;
            self.iterate(&mut q, &error)?;
            let at_limit = solver.robot.at_a_limit(q.as_slice());
            self.recent.push(self.truncated > truncated, self.held, at_limit);
            self.iterations += 1;
        }
    }

    /// One update: the step of eq. (4), then [`Search::propose`]. When the costmap blocks the
    /// base's step (section II-E), the step is recomputed with the base sliding along the
    /// obstacle (or, where no direction is known, with its x/y locked), so that the arm and the
    /// heading take over the part of the task the base cannot do; with truncation alone the
    /// other joints would keep moving as if the base had, and the solve would stall at the
    /// obstacle. The slid step is truncated again if it still runs into the obstacle.
    fn iterate(&mut self, q: &mut DVector<f64>, error: &Vector6<f64>) -> Result<()> {
        let solver = self.solver;
        self.held = false;
        self.damped_step(q, error, BaseMotion::Free);
        let Some(blocked_at) = self.propose(q) else {
            return self.commit(q);
        };
        self.truncated += 1;
        if !solver.options.slide_along_obstacles {
            return self.commit(q);
        }
        let space = self.free_space.expect("only a free space blocks the base");
        let motion = match space.outward_normal(blocked_at[0], blocked_at[1]) {
            Some([nx, ny]) => BaseMotion::Along(Vector2::new(-ny, nx)),
            None => BaseMotion::Locked,
        };
        if let BaseMotion::Along(direction) = motion {
            self.restricted.copy_from(&self.jacobian);
            let along = self.jacobian.column(0) * direction.x + self.jacobian.column(1) * direction.y;
            self.restricted.set_column(0, &along);
            self.restricted.column_mut(1).fill(0.0);
        }
        self.damped_step(q, error, motion);
        self.propose(q);
        self.commit(q)
    }

    /// The step of eq. (4) for `motion` (with the restricted Jacobian when the base slides) and,
    /// with a scene and the dampers on, the pairs whose damper the step breaks added one at a time
    /// (the most broken first) as constraints of higher priority, until the step keeps them all
    /// or no row is left.
    fn damped_step(&mut self, q: &DVector<f64>, error: &Vector6<f64>, motion: BaseMotion) {
        let solver = self.solver;
        let constrained = self.task.constrained();
        let jacobian = match motion {
            BaseMotion::Along(_) => &self.restricted,
            _ => &self.jacobian,
        };
        let along = match motion {
            BaseMotion::Along(direction) => Some([direction.x, direction.y]),
            _ => None,
        };
        self.scratch.constraints.clear();
        let mut damped = solver.step(q, error, jacobian, constrained, motion, &mut self.scratch);
        let acting = self.repairing || self.from_start;
        if let Some(collisions) = self.collisions.as_ref().filter(|c| acting && c.damps()) {
            let dt = solver.options.dt;
            while !self.scratch.constraints.is_full() {
                let Some((pair, rate)) =
                    collisions.most_violated(&self.scratch.qdot, dt, &self.scratch.constraints)
                else {
                    break;
                };
                self.scratch
                    .constraints
                    .push(pair, collisions.gradient(pair), rate, along);
                damped |= solver.step(q, error, jacobian, constrained, motion, &mut self.scratch);
            }
            self.held |= !self.scratch.constraints.is_empty();
        }
        if damped {
            self.damped += 1;
        }
    }

    /// Moves `q` to `scratch.next`; with a scene and the dampers on, a step from a free `q`
    /// that would bring a pair closer than the margin is halved until it does not (at most
    /// [`COLLISION_HALVINGS`] times, after which `q` stays).
    fn commit(&mut self, q: &mut DVector<f64>) -> Result<()> {
        let acting = self.repairing || self.from_start;
        if let Some(collisions) = self.collisions.as_mut().filter(|c| acting && c.damps()) {
            let next = &mut self.scratch.next;
            if self.free && collisions.collides(next.as_slice())? {
                self.held = true;
                let mut free = false;
                for _ in 0..COLLISION_HALVINGS {
                    next.axpy(0.5, q, 0.5);
                    if !collisions.collides(next.as_slice())? {
                        free = true;
                        break;
                    }
                }
                if !free {
                    next.copy_from(q);
                }
            }
        }
        q.copy_from(&self.scratch.next);
        Ok(())
    }

    /// Writes `q + qdot dt` into `scratch.next`, with the step scaled to `max_joint_step`,
    /// clamped (eq. 6), and its base x/y part truncated by bisection to stay free (section II-E).
    /// Returns where the base was stopped when the step was truncated.
    fn propose(&mut self, q: &DVector<f64>) -> Option<[f64; 2]> {
        let solver = self.solver;
        let options = &solver.options;
        let largest = self.scratch.qdot.amax() * options.dt;
        let max_step = options.max_joint_step;
        let scale = if largest > max_step {
            max_step / largest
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

    /// Whether the target's height is outside every height the tip reaches
    /// ([`Robot::tip_height_bounds`](crate::Robot::tip_height_bounds)), with the task's world z
    /// row constrained.
    fn out_of_reach(&self) -> bool {
        let constrained = self.task.constrained();
        let z_fixed = match self.task.axes_frame() {
            crate::task::AxesFrame::World => constrained[2],
            crate::task::AxesFrame::Target => constrained[..3].iter().all(|&c| c),
        };
        let z = self.task.target().translation.z;
        z_fixed && self.solver.robot.height_out_of_reach(z)
    }

    /// The final check: `converged` only when FK of the best q meets the tolerance, every joint
    /// is within its limits, the base is free and (with a scene) no checked pair is closer than
    /// the collision margin.
    fn finish(mut self) -> Result<Solution> {
        let solver = self.solver;
        let out_of_reach = self.out_of_reach();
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
        let verdict = match &mut self.collisions {
            Some(collisions) => Some(collisions.verdict(q.as_slice())?),
            None => None,
        };
        let colliding = verdict.as_ref().is_some_and(|v| v.colliding.is_some());
        let status = if !met_tolerance {
            if out_of_reach {
                Status::OutOfReach
            } else if self.timed_out {
                Status::TimeLimit
            } else {
                self.diagnosis
            }
        } else if !solver.robot.within_limits(q.as_slice()) {
            Status::OutsideLimits
        } else if !base_free {
            Status::BaseNotFree
        } else if colliding {
            Status::InCollision
        } else {
            Status::Converged
        };
        let (closest, nearest_obstacle, nearest_self) = match verdict {
            Some(v) => (v.closest, v.obstacle, v.own),
            None => (None, None, None),
        };
        let (min_distance, closest_pair) = match closest {
            Some((distance, names)) => (Some(distance), Some(names)),
            None => (None, None),
        };
        Ok(Solution {
            joint_limit_cost: solver.joint_limit_cost(q.as_slice()),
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
            min_distance,
            closest_pair,
            nearest_obstacle,
            nearest_self,
            target_obstacle: None,
            collision_queries: self.collisions.as_ref().map_or(0, |c| c.queries),
            trace: self.trace,
            base_tolerance: None,
            approach_path: None,
        })
    }
}
