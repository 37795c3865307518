//! A solve with an approach ([`Task::with_approach`]): a base pose from which the tip moves in
//! to the target along a straight segment from the pre-grasp pose.
//!
//! The target, the pre-grasp pose and the points every [`WAYPOINT_SPACING`] between them are the
//! targets of one [`SharedBase`] solve with [`Sharing::Sequential`]: one base pose, an arm
//! configuration of its own for each, every one of them clear of the scene. Each attempt of that
//! solve that reaches them all is densified by the arm-only continuation of `approach_path.rs`
//! (the base locked), pulled toward the attempt's configurations; an attempt whose continuation
//! fails gives way to the stacked solve's next restart. When no attempt yields a path, the plain
//! solve of the target is densified the same way as a last attempt. The path converges only
//! after the final check of `approach_path::path_holds`, and `q`, its last row, after the final
//! check of a single solve.

use std::cell::{Cell, RefCell};

use nalgebra::DVector;

use super::approach_path::{path_holds, Continuation, Segment};
use super::shared_collision::SceneCheck;
use super::{SharedBase, Sharing, Solution, Solver, Status};
use crate::error::Result;
use crate::robot::Base;
use crate::task::Task;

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
        if self.robot.base() == Base::Planar && segment.length() > 0.0 {
            if let Some(solution) = self.stacked_approach(&segment, &plain, q0, &mut spent)? {
                return Ok(solution);
            }
        }
        let mut solution = self.solve(&plain, q0)?;
        if solution.converged {
            let mut check = self.path_check()?;
            let references = vec![(0.0, solution.q.clone())];
            let mut continuation = Continuation::new(
                self.robot,
                &segment,
                self.options.tolerance,
                self.options.twist_swing_error,
                references,
            );
            let rows = continuation.run(check.as_mut())?;
            spent.iterations += continuation.iterations;
            let rows = match rows {
                Some(mut rows) => {
                    rows.reverse();
                    let twist_swing = self.options.twist_swing_error;
                    path_holds(self.robot, &segment, &rows, &solution.q, twist_swing, check.as_mut())?
                        .then_some(rows)
                }
                None => None,
            };
            spent.collision_queries += check.map_or(0, |c| c.count);
            match rows {
                Some(rows) => solution.approach_path = Some(rows),
                None => {
                    solution.converged = false;
                    solution.status = Status::ApproachBlocked;
                }
            }
        }
        spent.add_to(&mut solution);
        Ok(solution)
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
        q0: &[f64],
        spent: &mut Spent,
    ) -> Result<Option<Solution>> {
        let waypoints = (segment.length() / WAYPOINT_SPACING).ceil().max(1.0) as usize;
        let at = |k: usize| k as f64 / waypoints as f64;
        let tasks: Vec<Task> = (0..=waypoints).map(|k| segment.task_at(at(k))).collect();
        let robots = vec![self.robot; tasks.len()];
        let mut shared = SharedBase::new(&robots, &tasks, Sharing::Sequential, self.options.clone())?;
        if let Some(scene) = self.scene {
            shared = shared.with_scene(scene)?;
        }
        if let Some(stop) = self.interrupt {
            shared = shared.with_interrupt(stop);
        }
        shared.space = self.free_space;
        let columns: Vec<Vec<usize>> = (0..tasks.len()).map(|t| shared.columns(t).to_vec()).collect();
        let start = shared.merge(&vec![DVector::from_column_slice(q0); tasks.len()])?;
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
            let mut continuation =
                Continuation::new(self.robot, segment, self.options.tolerance, twist_swing, references);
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
