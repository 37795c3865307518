//! The solve with a base tolerance ([`Solver::with_base_tolerance`]): the plain solve, its check,
//! and when a sample fails the samples as one stacked problem over one base pose (the
//! shared-base loop with each sample's base offset by the sample's offset), then that base's
//! check.

use nalgebra::DVector;

use super::tolerance::{base_tolerance_offsets, BASE_TOLERANCE_SAMPLES};
use super::tolerance_check::CheckRun;
use super::tolerance_space::BoxFree;
use super::{SharedBase, Sharing, Solution, Solver, Status};
use crate::error::Result;
use crate::map::free_space::FreeSpace;
use crate::task::Task;

impl<'a> Solver<'a> {
    /// [`Solver::solve`] with room for the base tolerance `tolerance` (see
    /// [`Solver::with_base_tolerance`]).
    pub(super) fn solve_with_base_tolerance(
        &self,
        task: &Task,
        q0: &[f64],
        tolerance: [f64; 3],
    ) -> Result<Solution> {
        let mut plain = self.solve_plain(task, q0)?;
        if !plain.converged {
            return Ok(plain);
        }
        let first = self.run_check(task, plain.q.as_slice(), tolerance, true)?;
        if first.check.passed() {
            return Ok(answer(&plain, first));
        }
        let box_free = self.free_space.map(|inner| BoxFree {
            inner,
            dx: tolerance[0],
            dy: tolerance[1],
        });
        let space = box_free.as_ref().map(|b| b as &dyn FreeSpace);
        first.add_costs_to(&mut plain);
        let mut from = (plain.q.clone(), first);
        if let Some(space) = space {
            // On a costmap the plain answer's base is often at the edge of the free space, with
            // samples beyond it: a plain solve where the whole box is free comes next.
            let mut eroded = self.clone();
            eroded.base_tolerance = None;
            eroded.free_space = Some(space);
            let inside = match eroded.solve_plain(task, q0) {
                Err(err) if err.is_no_free_start() => None,
                result => Some(result?),
            };
            if let Some(inside) = inside {
                add_costs(&mut plain, &inside);
                if inside.converged {
                    let check = self.run_check(task, inside.q.as_slice(), tolerance, true)?;
                    if check.check.passed() {
                        return Ok(answer(&plain, check));
                    }
                    check.add_costs_to(&mut plain);
                    from = (inside.q, check);
                }
            }
        }
        let shared = self.stacked_samples(task, tolerance, space)?;
        let start = stacked_start(&shared, &from.0, &from.1);
        let stacked = match shared.solve(&start) {
            // No base pose near the answer has the whole box free.
            Err(err) if err.is_no_free_start() => return self.tolerance_failed(task, plain, tolerance),
            result => result?,
        };
        plain.iterations += stacked.iterations;
        plain.damped_iterations += stacked.damped_iterations;
        plain.truncated_iterations += stacked.truncated_iterations;
        plain.costmap_queries += stacked.costmap_queries;
        plain.collision_queries += stacked.collision_queries;
        plain.restarts += stacked.restarts;
        if stacked.reached.iter().all(|&r| r) {
            let centre = &stacked.configurations[0];
            let second = self.run_check(task, centre.as_slice(), tolerance, false)?;
            if second.check.passed() {
                return Ok(answer(&plain, second));
            }
            second.add_costs_to(&mut plain);
        }
        self.tolerance_failed(task, plain, tolerance)
    }

    /// Neither base pose passed: the plain answer (whose counts hold every solve so far), with
    /// status [`Status::BaseTolerance`] and its check at every sample.
    fn tolerance_failed(&self, task: &Task, mut plain: Solution, tolerance: [f64; 3]) -> Result<Solution> {
        let last = self.run_check(task, plain.q.as_slice(), tolerance, false)?;
        last.add_costs_to(&mut plain);
        plain.converged = false;
        plain.status = Status::BaseTolerance;
        plain.base_tolerance = Some(last.check);
        Ok(plain)
    }

    /// The stacked problem of the samples of `tolerance`: one target per sample pose, all
    /// `task`, each with its own arm configuration and its base offset from the shared one by the
    /// sample's offset; in this solver's free space and scene.
    fn stacked_samples<'s>(
        &self,
        task: &Task,
        tolerance: [f64; 3],
        space: Option<&'s dyn FreeSpace>,
    ) -> Result<SharedBase<'s>>
    where
        'a: 's,
    {
        let robots = vec![self.robot; BASE_TOLERANCE_SAMPLES];
        let tasks = vec![task.clone(); BASE_TOLERANCE_SAMPLES];
        let mut options = self.options.clone();
        options.record = false;
        // The plain answer's base is often at the edge of the costmap's free space, so that a
        // sample beyond it is not free: the stacked solve starts from the nearest free base.
        options.move_out_of_obstacle = true;
        let mut shared = SharedBase::new(&robots, &tasks, Sharing::Sequential, options)?;
        shared.base_offsets = base_tolerance_offsets(tolerance).to_vec();
        shared.free_space = space;
        if let Some(scene) = self.scene {
            shared = shared.with_scene(scene)?;
        }
        if let Some(stop) = self.interrupt {
            shared = shared.with_interrupt(stop);
        }
        Ok(shared)
    }
}

/// Adds the counts of `other` to `solution`'s.
fn add_costs(solution: &mut Solution, other: &Solution) {
    solution.iterations += other.iterations;
    solution.restarts += other.restarts;
    solution.damped_iterations += other.damped_iterations;
    solution.truncated_iterations += other.truncated_iterations;
    solution.costmap_queries += other.costmap_queries;
    solution.collision_queries += other.collision_queries;
}

/// The stacked problem's start: the base pose of `plain`, and each sample's arm from its
/// answer in `check` where it was solved, else from `plain`.
fn stacked_start(shared: &SharedBase<'_>, plain: &DVector<f64>, check: &CheckRun) -> DVector<f64> {
    let mut q = DVector::zeros(shared.dof());
    q.rows_mut(0, 3).copy_from(&plain.rows(0, 3));
    for t in 0..BASE_TOLERANCE_SAMPLES {
        let from = check.check.q.get(t).unwrap_or(plain);
        for (j, &u) in shared.columns(t).iter().enumerate().skip(3) {
            q[u] = from[j];
        }
    }
    q
}

/// The converged answer of a check that passed: the centre's arm-only solution, with the counts
/// of `plain` (every solve before the check) and of the check.
fn answer(plain: &Solution, run: CheckRun) -> Solution {
    let mut solution = run.centre.clone().expect("a check that passed solved its centre");
    solution.iterations = plain.iterations;
    solution.damped_iterations = plain.damped_iterations;
    solution.truncated_iterations = plain.truncated_iterations;
    solution.costmap_queries = plain.costmap_queries;
    solution.collision_queries = plain.collision_queries;
    solution.restarts = plain.restarts;
    solution.trace = plain.trace.clone();
    run.add_costs_to(&mut solution);
    solution.base_tolerance = Some(run.check);
    solution
}
