//! A solve with an approach ([`Task::with_approach`]): a base pose from which the tip moves in
//! to the target along a straight segment from the pre-grasp pose.
//!
//! The target, the pre-grasp pose and the points every [`WAYPOINT_SPACING`] between them are the
//! targets of one [`SharedBase`] solve with [`Sharing::Sequential`]: one base pose, an arm
//! configuration of its own for each, every one of them clear of the scene, started from the
//! plain answer of the target (a solve that does not reach the target alone ends there, with
//! its own status). Each attempt of that
//! solve that reaches them all is densified by the arm-only continuation of `approach_path.rs`
//! (the base locked), pulled toward the attempt's configurations; an attempt whose continuation
//! fails gives way to the stacked solve's next restart. When no attempt yields a path, the plain
//! answer is densified the same way as a last attempt. The path converges only
//! after the final check of `approach_path::path_holds`, and `q`, its last row, after the final
//! check of a single solve.

use std::cell::{Cell, RefCell};

use nalgebra::DVector;

use super::approach_path::{path_holds, Continuation, Segment};
use super::shared::collision::SceneCheck;
use super::{SharedBase, Sharing, Solution, Solver, Status};
use crate::error::Result;
use crate::robot::Base;
use crate::task::Task;

/// An approach path's rows.
type Path = Vec<DVector<f64>>;

/// The most distance between two targets of the stacked solve along the segment (m).
const WAYPOINT_SPACING: f64 = 0.05;

/// What the attempts before the one reported spent.
#[derive(Default)]
struct Spent {
    iterations: usize,
    restarts: usize,
    costmap_queries: usize,
    collision_queries: usize,
}

impl Spent {
    fn add_to(&self, solution: &mut Solution) {
        solution.iterations += self.iterations;
        solution.restarts += self.restarts;
        solution.costmap_queries += self.costmap_queries;
        solution.collision_queries += self.collision_queries;
    }
}

impl Solver<'_> {
    /// [`Solver::solve`] of a task with an approach.
    pub(super) fn solve_with_approach(&self, task: &Task, q0: &[f64]) -> Result<Solution> {
        self.robot.check_configuration(q0)?;
        let segment = Segment::of(task);
        let plain = task.retargeted(*task.target());
        let mut spent = Spent::default();
        // The plain answer first: the target must be reachable (clear of the scene) at all, and
        // its configuration is where the stacked solve starts.
        let mut solution = self.solve_plain(&plain, q0)?;
        if !solution.converged {
            return Ok(solution);
        }
        if self.robot.base() == Base::Planar && segment.length() > 0.0 {
            let before = Spent {
                iterations: solution.iterations,
                restarts: solution.restarts,
                costmap_queries: solution.costmap_queries,
                collision_queries: solution.collision_queries,
            };
            if let Some(mut found) = self.stacked_approach(&segment, &plain, &solution.q, &mut spent)? {
                before.add_to(&mut found);
                return Ok(found);
            }
        }
        let (rows, queries) = self.path_from(&segment, &solution.q)?;
        spent.iterations += queries.0;
        spent.collision_queries += queries.1;
        match rows {
            Some(rows) => solution.approach_path = Some(rows),
            None => {
                solution.converged = false;
                solution.status = Status::ApproachBlocked;
            }
        }
        spent.add_to(&mut solution);
        Ok(solution)
    }

    /// The straight approach to `task`'s target from the configuration `q` (which should reach
    /// it), with the base held where `q` puts it: the rows of
    /// [`Solution::approach_path`] from the pre-grasp pose of `task`'s approach (the target itself
    /// without one) to `q`, every property of that path checked; `None` when the arm alone
    /// cannot move the tip in along the segment from `q` (a row out of reach, a joint jumping, a
    /// collision with the solver's scene, or `q` not at the target). What tells whether a plain
    /// answer can be approached straight.
    ///
    /// # Errors
    /// [`Error::Shape`](crate::Error::Shape) / [`Error::NonFinite`](crate::Error::NonFinite) for
    /// a bad `q`; [`Error::GeometryQuery`](crate::Error::GeometryQuery) when a collision query
    /// fails.
    pub fn approach_path(&self, task: &Task, q: &[f64]) -> Result<Option<Vec<DVector<f64>>>> {
        self.robot.check_configuration(q)?;
        let mut q = DVector::from_column_slice(q);
        if self.robot.base() == Base::Planar {
            q[2] = crate::check::wrap_angle(q[2]);
        }
        Ok(self.path_from(&Segment::of(task), &q)?.0)
    }

    /// The continuation of `segment` from `q` and its final check, with the Newton iterations
    /// and collision queries spent.
    fn path_from(&self, segment: &Segment, q: &DVector<f64>) -> Result<(Option<Path>, (usize, usize))> {
        let mut check = self.path_check()?;
        let references = vec![(0.0, q.clone())];
        let twist_swing = self.options.twist_swing_error;
        let mut continuation = Continuation::new(
            self.robot,
            segment,
            self.options.tolerance,
            twist_swing,
            references,
        );
        let rows = match continuation.run(check.as_mut())? {
            Some(mut rows) => {
                rows.reverse();
                path_holds(self.robot, segment, &rows, q, twist_swing, check.as_mut())?.then_some(rows)
            }
            None => None,
        };
        Ok((rows, (continuation.iterations, check.map_or(0, |c| c.count))))
    }

    /// The scene check of the path's rows (the margins of the solve's own verdict).
    fn path_check(&self) -> Result<Option<SceneCheck<'_>>> {
        self.scene
            .map(|scene| SceneCheck::new(&[self.robot], scene, &self.options))
            .transpose()
    }

    /// The stacked solve of the segment's waypoints, each attempt densified; the solution with
    /// its path, or `None` when no attempt yielded one.
    fn stacked_approach(
        &self,
        segment: &Segment,
        plain: &Task,
        start: &DVector<f64>,
        spent: &mut Spent,
    ) -> Result<Option<Solution>> {
        let waypoints = (segment.length() / WAYPOINT_SPACING).ceil().max(1.0) as usize;
        let at = |k: usize| k as f64 / waypoints as f64;
        let tasks: Vec<Task> = (0..=waypoints).map(|k| segment.task_at(at(k))).collect();
        let robots = vec![self.robot; tasks.len()];
        let mut options = self.options.clone();
        if self.scene.is_some() {
            // As a single solve with a scene: furniture traps many starts.
            options.max_restarts = options.collision_restarts;
        }
        let mut shared = SharedBase::new(&robots, &tasks, Sharing::Sequential, options)?;
        if let Some(scene) = self.scene {
            shared = shared.with_scene(scene)?;
        }
        if let Some(stop) = self.interrupt {
            shared = shared.with_interrupt(stop);
        }
        shared.free_space = self.free_space;
        let columns: Vec<Vec<usize>> = (0..tasks.len()).map(|t| shared.columns(t).to_vec()).collect();
        let start = shared.merge(&vec![start.clone(); tasks.len()])?;
        let check = RefCell::new(self.path_check()?);
        let found: RefCell<Option<Vec<DVector<f64>>>> = RefCell::new(None);
        let iterations = Cell::new(0);
        let twist_swing = self.options.twist_swing_error;
        let accept = |union: &DVector<f64>| -> Result<bool> {
            let references: Vec<(f64, DVector<f64>)> = columns
                .iter()
                .enumerate()
                .map(|(k, map)| {
                    let mut q = DVector::from_iterator(map.len(), map.iter().map(|&u| union[u]));
                    q[2] = crate::check::wrap_angle(q[2]);
                    (at(k), q)
                })
                .collect();
            let grasp = references[0].1.clone();
            let mut check = check.borrow_mut();
            let mut continuation = Continuation::new(
                self.robot,
                segment,
                self.options.tolerance,
                twist_swing,
                references,
            );
            let rows = continuation.run(check.as_mut())?;
            iterations.set(iterations.get() + continuation.iterations);
            let Some(mut rows) = rows else {
                return Ok(false);
            };
            rows.reverse();
            if !path_holds(self.robot, segment, &rows, &grasp, twist_swing, check.as_mut())? {
                return Ok(false);
            }
            *found.borrow_mut() = Some(rows);
            Ok(true)
        };
        shared.accept = Some(&accept);
        let stacked = shared.solve(&start)?;
        spent.iterations += stacked.iterations + iterations.get();
        spent.restarts += stacked.restarts + 1;
        spent.costmap_queries += stacked.costmap_queries;
        spent.collision_queries += stacked.collision_queries + check.borrow().as_ref().map_or(0, |c| c.count);
        let Some(rows) = found.take().filter(|_| stacked.converged) else {
            return Ok(None);
        };
        let grasp = rows.last().expect("a path has its grasp row").clone();
        // The verdict on q: the single solve's final check, from q (which it meets at once).
        let mut solution = self.solve(plain, grasp.as_slice())?;
        if !solution.converged || solution.q != grasp {
            spent.iterations += solution.iterations;
            return Ok(None);
        }
        solution.approach_path = Some(rows);
        spent.add_to(&mut solution);
        Ok(Some(solution))
    }
}
