//! The iteration loop of a [`SharedBase`] solve: the stacked task and Jacobian, attempts from
//! the start and its restarts, the costmap's truncation of the base step, and the final check by
//! FK of every target (the loop of `search.rs` for a stacked task).

use nalgebra::{DMatrix, DVector, Matrix6xX, Vector2};

use super::collision::SceneCheck;
use super::stacked::{Stacked, StackedScratch};
use super::{SharedBase, SharedBaseSolution};
use crate::error::{Error, Result};
use crate::interrupt::INTERRUPT_CHECK_INTERVAL;
use crate::map::free_space::{CountingFreeSpace, FreeSpace};
use crate::map::region::BaseRegion;
use crate::solver::kernel::BaseMotion;
use crate::solver::recent::Recent;
use crate::solver::search::{RESTART_SPRING_DECAY, STALL_WINDOW};
use crate::solver::start::move_out_of_obstacle;
use crate::solver::{Solver, Status};

impl SharedBase<'_> {
    /// Solves every target from the union start configuration `q0` ([`SharedBase::dof`] values,
    /// e.g. [`SharedBase::default_start`] or [`SharedBase::merge`] of one configuration per
    /// target). Pure: changes nothing but its result. [`SolverOptions::record`](crate::SolverOptions::record)
    /// is not used: a shared-base solve keeps no trace.
    ///
    /// # Errors
    /// [`Error::Shape`] / [`Error::NonFinite`] for a bad `q0`; [`Error::StartInObstacle`] when
    /// the base starts outside the region (unless
    /// [`SolverOptions::move_out_of_obstacle`](crate::SolverOptions::move_out_of_obstacle));
    /// [`Error::NoFreeSpace`]; [`Error::Interrupted`].
    pub fn solve(&self, q0: &DVector<f64>) -> Result<SharedBaseSolution> {
        if q0.len() != self.dof() {
            return Err(Error::shape(
                "q0",
                format!("({},)", self.dof()),
                format!("({},)", q0.len()),
            ));
        }
        crate::check::finite("q0", q0.as_slice())?;
        let mut start = q0.clone();
        self.dofs.clamp(&mut start);
        let counted = self.base_space().map(CountingFreeSpace::new);
        let space = counted.as_ref().map(|c| c as &dyn FreeSpace);
        if let Some(space) = space {
            move_out_of_obstacle(&self.options, space, &mut start)?;
        }
        let mut check = self
            .scene
            .map(|scene| SceneCheck::new(&self.robots, scene, &self.options))
            .transpose()?;
        let mut search = StackedSearch::new(self, space);
        let first = start.clone();
        let restarts: Vec<DVector<f64>> = self.restarts(&first, space);
        let count = 1 + restarts.len();
        // The first configuration that reached every target in collision, with its error.
        let mut reached_in_collision: Option<(DVector<f64>, f64)> = None;
        for (attempt, start) in std::iter::once(first).chain(restarts).enumerate() {
            if search.interrupted || search.timed_out || search.iterations >= self.options.max_iterations {
                break;
            }
            search.restarts = attempt;
            if search.run(attempt, start, attempt + 1 < count) {
                let free = match check.as_mut() {
                    Some(check) => check.free(&self.split(&search.best))?,
                    None => true,
                };
                if free && self.accept.map_or(Ok(true), |accept| accept(&search.best))? {
                    break;
                }
                // Reached in collision: the next start looks for a free answer.
                if !free && reached_in_collision.is_none() {
                    reached_in_collision = Some((search.best.clone(), search.best_error));
                }
                search.best_error = f64::INFINITY;
            }
        }
        if search.interrupted {
            return Err(Error::Interrupted);
        }
        if let Some((q, error)) = reached_in_collision {
            // No later attempt reached the targets: report the one that did, in collision.
            if search.best_error >= self.options.tolerance.max(error) {
                search.best.copy_from(&q);
                search.best_error = error;
            }
        }
        let mut solution = search.finish();
        solution.costmap_queries = counted.as_ref().map_or(0, |c| c.queries());
        if let Some(check) = check.as_mut() {
            let verdict = check.verdict(&solution.configurations)?;
            if solution.converged && verdict.colliding.is_some() {
                solution.converged = false;
                solution.status = Status::InCollision;
            }
            // The pair reported is the colliding one when there is one.
            let reported = verdict.colliding.or(verdict.closest);
            solution.min_distance = reported.as_ref().map(|(d, _)| *d);
            solution.closest_pair = reported.map(|(_, names)| names);
            solution.collision_queries = check.count;
        }
        if !solution.converged && self.base_offsets.is_empty() && self.accept.is_none() {
            solution.reachable_alone = self.reachable_alone(&solution)?;
        }
        Ok(solution)
    }

    /// Whether each target is reached by a single solve of its own robot in the region, from its
    /// part of the best configuration.
    fn reachable_alone(&self, solution: &SharedBaseSolution) -> Result<Vec<bool>> {
        let mut alone = Vec::with_capacity(self.tasks.len());
        for (t, (robot, task)) in self.robots.iter().zip(&self.tasks).enumerate() {
            if solution.reached[t] {
                alone.push(true);
                continue;
            }
            let mut solver = Solver::within(robot, self.options.clone(), self.region)?;
            if let Some(stop) = self.interrupt {
                solver = solver.with_interrupt(stop);
            }
            let mut start = solution.configurations[t].clone();
            if self
                .region
                .free_space()
                .is_some_and(|s| !s.is_free(start[0], start[1]))
            {
                start = match self.region.default_start(robot, task) {
                    Ok(start) => start,
                    // No start around the target is in the region: not reachable alone.
                    Err(err) if BaseRegion::is_no_start(&err) => {
                        alone.push(false);
                        continue;
                    }
                    Err(err) => return Err(err),
                };
            }
            alone.push(solver.solve(task, start.as_slice())?.converged);
        }
        Ok(alone)
    }

    /// The restarts after `first`: base poses on a circle around the targets' mean ground
    /// position, each with it where the arms reach best, every joint at mid-range, skipping
    /// those whose base is not free.
    fn restarts(&self, first: &DVector<f64>, space: Option<&dyn FreeSpace>) -> Vec<DVector<f64>> {
        let centre = self.targets_centre();
        let reach = self.reach;
        let toward = (centre.y - first[1]).atan2(centre.x - first[0]) - reach.y.atan2(reach.x);
        (1..=self.options.max_restarts)
            .filter_map(|k| {
                let turn =
                    k.div_ceil(2) as f64 * std::f64::consts::PI / 4.0 * if k % 2 == 1 { 1.0 } else { -1.0 };
                let heading = toward + turn;
                let (s, c) = heading.sin_cos();
                let mut q = self.dofs.centres.clone();
                q[0] = centre.x - (c * reach.x - s * reach.y);
                q[1] = centre.y - (s * reach.x + c * reach.y);
                q[2] = heading;
                match space {
                    Some(space) if !space.is_free(q[0], q[1]) => None,
                    _ => Some(q),
                }
            })
            .collect()
    }
}

/// The state of one shared-base solve over its attempts.
struct StackedSearch<'s, 'a> {
    shared: &'s SharedBase<'a>,
    stacked: Stacked<'s>,
    free_space: Option<&'s dyn FreeSpace>,
    /// Each target's robot configuration and Jacobian (buffers).
    configurations: Vec<DVector<f64>>,
    jacobians: Vec<Matrix6xX<f64>>,
    /// The stacked error (6 rows per target, free rows 0) and its norm per target.
    error: DVector<f64>,
    norms: Vec<f64>,
    constrained: Vec<bool>,
    jacobian: DMatrix<f64>,
    restricted: DMatrix<f64>,
    scratch: StackedScratch,
    iterations: usize,
    restarts: usize,
    damped: usize,
    truncated: usize,
    interrupted: bool,
    /// When [`SolverOptions::time_limit`](crate::SolverOptions::time_limit) runs out, and
    /// whether it has.
    deadline: Option<std::time::Instant>,
    timed_out: bool,
    best: DVector<f64>,
    best_error: f64,
    diagnosis: Status,
    recent: Recent,
}

impl<'s, 'a> StackedSearch<'s, 'a> {
    fn new(shared: &'s SharedBase<'a>, free_space: Option<&'s dyn FreeSpace>) -> Self {
        let (k, n) = (shared.tasks.len(), shared.dof());
        let constrained = shared.tasks.iter().flat_map(|t| t.constrained()).collect();
        StackedSearch {
            shared,
            stacked: Stacked {
                dofs: &shared.dofs,
                options: &shared.options,
            },
            free_space,
            configurations: shared.robots.iter().map(|r| DVector::zeros(r.dof())).collect(),
            jacobians: shared.robots.iter().map(|r| Matrix6xX::zeros(r.dof())).collect(),
            error: DVector::zeros(6 * k),
            norms: vec![0.0; k],
            constrained,
            jacobian: DMatrix::zeros(6 * k, n),
            restricted: DMatrix::zeros(6 * k, n),
            scratch: StackedScratch::new(6 * k, n),
            iterations: 0,
            restarts: 0,
            damped: 0,
            truncated: 0,
            interrupted: false,
            deadline: shared.options.time_limit.and_then(|limit| {
                std::time::Instant::now().checked_add(std::time::Duration::from_secs_f64(limit))
            }),
            timed_out: false,
            best: DVector::zeros(n),
            best_error: f64::INFINITY,
            diagnosis: Status::MaxIterations,
            recent: Recent::default(),
        }
    }

    /// The stacked error and Jacobian at `q`; returns the stacked error's norm.
    fn evaluate(&mut self, q: &DVector<f64>) -> f64 {
        let shared = self.shared;
        let twist_swing = shared.options.twist_swing_error;
        self.jacobian.fill(0.0);
        for (t, map) in shared.columns.iter().enumerate() {
            let config = &mut self.configurations[t];
            for (j, &u) in map.iter().enumerate() {
                config[j] = q[u];
            }
            if let Some(offset) = shared.base_offsets.get(t) {
                for (value, delta) in config.iter_mut().zip(offset) {
                    *value += delta;
                }
            }
            let jacobian = &mut self.jacobians[t];
            let tip = shared.robots[t].fk_jacobian_into(config.as_slice(), jacobian);
            let task = &shared.tasks[t];
            let error = task.error_with(&tip, twist_swing);
            task.project_jacobian(jacobian);
            self.norms[t] = error.norm();
            self.error.fixed_rows_mut::<6>(6 * t).copy_from(&error);
            for (j, &u) in map.iter().enumerate() {
                self.jacobian
                    .fixed_view_mut::<6, 1>(6 * t, u)
                    .copy_from(&jacobian.column(j));
            }
        }
        self.error.norm()
    }

    /// Iterates from `q` until every target is within tolerance (true), the attempt stalls while
    /// `another_start` is left (false), or the budget runs out (false).
    fn run(&mut self, attempt: usize, mut q: DVector<f64>, another_start: bool) -> bool {
        let options = &self.shared.options;
        self.scratch.spring = RESTART_SPRING_DECAY.powi(attempt as i32);
        self.recent = Recent::default();
        let (mut attempt_best, mut window_start, mut since_window) = (f64::INFINITY, f64::INFINITY, 0);
        let mut found_best = false;
        let end = |search: &mut Self, found_best: bool, converged: bool, best: f64, window_start: f64| {
            if found_best {
                let improving = !(window_start.is_finite() && best > 0.5 * window_start);
                search.diagnosis = search.recent.diagnose(improving);
            }
            converged
        };
        loop {
            let norm = self.evaluate(&q);
            if norm < self.best_error {
                self.best_error = norm;
                self.best.copy_from(&q);
                found_best = true;
            }
            if self.norms.iter().all(|&e| e < options.tolerance) {
                return end(self, found_best, true, attempt_best, window_start);
            }
            if self.iterations >= options.max_iterations {
                return end(self, found_best, false, attempt_best, window_start);
            }
            if self.iterations % INTERRUPT_CHECK_INTERVAL == INTERRUPT_CHECK_INTERVAL - 1
                && self.shared.interrupt.is_some_and(|stop| stop.interrupted())
            {
                self.interrupted = true;
                return false;
            }
            if self
                .deadline
                .is_some_and(|deadline| std::time::Instant::now() >= deadline)
            {
                self.timed_out = true;
                return end(self, found_best, false, attempt_best, window_start);
            }
            attempt_best = attempt_best.min(norm);
            since_window += 1;
            if since_window == STALL_WINDOW {
                if attempt_best > 0.5 * window_start && another_start {
                    return end(self, found_best, false, attempt_best, window_start);
                }
                window_start = attempt_best;
                since_window = 0;
            }
            let truncated = self.truncated;
            self.iterate(&mut q);
            let at_limit = self.shared.dofs.at_a_limit(&q);
            self.recent.push(self.truncated > truncated, false, at_limit);
            self.iterations += 1;
        }
    }

    /// One update, with the base sliding along an obstacle that blocks it (as `Search::iterate`).
    fn iterate(&mut self, q: &mut DVector<f64>) {
        if self.stacked.step(
            q,
            &self.error,
            &self.jacobian,
            &self.constrained,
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
        if !self.shared.options.slide_along_obstacles {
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
        if self.stacked.step(
            q,
            &self.error,
            jacobian,
            &self.constrained,
            motion,
            &mut self.scratch,
        ) {
            self.damped += 1;
        }
        self.propose(q);
        q.copy_from(&self.scratch.next);
    }

    /// `q + qdot dt` into `scratch.next`: scaled to `max_joint_step`, clamped, its base step
    /// truncated by bisection to stay free. Returns where the base was stopped, if it was.
    fn propose(&mut self, q: &DVector<f64>) -> Option<[f64; 2]> {
        let options = &self.shared.options;
        let largest = self.scratch.qdot.amax() * options.dt;
        let scale = if largest > options.max_joint_step {
            options.max_joint_step / largest
        } else {
            1.0
        };
        let next = &mut self.scratch.next;
        next.copy_from(q);
        next.axpy(options.dt * scale, &self.scratch.qdot, 1.0);
        self.shared.dofs.clamp(next);
        let space = self.free_space?;
        if space.is_free(next[0], next[1]) {
            return None;
        }
        let s = space.free_fraction([q[0], q[1]], [next[0], next[1]], options.bisection_tolerance);
        next[0] = q[0] + s * (next[0] - q[0]);
        next[1] = q[1] + s * (next[1] - q[1]);
        Some([next[0], next[1]])
    }

    /// The final check: `converged` only when FK of every target's configuration meets the
    /// tolerance, every DoF is within its limits and the base is free.
    fn finish(self) -> SharedBaseSolution {
        let shared = self.shared;
        let mut q = self.best;
        q[2] = crate::check::wrap_angle(q[2]);
        let configurations = shared.split(&q);
        let twist_swing = shared.options.twist_swing_error;
        let (mut reached, mut position_errors, mut rotation_errors) = (Vec::new(), Vec::new(), Vec::new());
        let mut out_of_reach = false;
        for ((robot, task), config) in shared.robots.iter().zip(&shared.tasks).zip(&configurations) {
            let tip = robot.fk_unchecked(config.as_slice());
            let (position, rotation) = task.error_norms_with(&tip, twist_swing);
            reached.push(task.error_with(&tip, twist_swing).norm() < shared.options.tolerance);
            position_errors.push(position);
            rotation_errors.push(rotation);
            let z = task.target().translation.z;
            out_of_reach |= robot.height_out_of_reach(z);
        }
        let base_free = self.free_space.map_or(true, |space| space.is_free(q[0], q[1]));
        let status = if !reached.iter().all(|&r| r) {
            if out_of_reach {
                Status::OutOfReach
            } else if self.timed_out {
                Status::TimeLimit
            } else {
                self.diagnosis
            }
        } else if !shared.dofs.within_limits(&q) {
            Status::OutsideLimits
        } else if !base_free {
            Status::BaseNotFree
        } else {
            Status::Converged
        };
        SharedBaseSolution {
            joint_limit_cost: shared.dofs.joint_limit_cost(&q),
            configurations,
            q,
            converged: status == Status::Converged,
            status,
            reached,
            position_errors,
            rotation_errors,
            reachable_alone: Vec::new(),
            iterations: self.iterations,
            restarts: self.restarts,
            damped_iterations: self.damped,
            truncated_iterations: self.truncated,
            costmap_queries: 0,
            min_distance: None,
            closest_pair: None,
            collision_queries: 0,
        }
    }
}
