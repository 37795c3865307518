//! The solve with a base tolerance ([`Solver::with_base_tolerance`]): the plain solve, its check,
//! and when a sample fails the samples as one stacked problem over one base pose (the
//! shared-base loop with each sample's base offset by the sample's offset), then that base's
//! check.

use nalgebra::DVector;

use super::tolerance::{base_tolerance_offsets, BASE_TOLERANCE_SAMPLES};
use super::tolerance_check::CheckRun;
use super::{SharedBase, Sharing, Solution, Solver, Status};
use crate::error::Result;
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
            return Ok(answer(&plain, first, None));
        }
        let shared = self.stacked_samples(task, tolerance)?;
        let start = stacked_start(&shared, &plain.q, &first);
        let stacked = shared.solve(&start)?;
        let (iterations, damped) = (stacked.iterations, stacked.damped_iterations);
        plain.iterations += iterations;
        plain.damped_iterations += damped;
        plain.truncated_iterations += stacked.truncated_iterations;
        plain.costmap_queries += stacked.costmap_queries;
        plain.collision_queries += stacked.collision_queries;
        first.add_costs_to(&mut plain);
        if stacked.reached.iter().all(|&r| r) {
            let centre = &stacked.configurations[0];
            let second = self.run_check(task, centre.as_slice(), tolerance, false)?;
            if second.check.passed() {
                return Ok(answer(&plain, second, Some(stacked.restarts)));
            }
            second.add_costs_to(&mut plain);
        }
        // Neither base pose passed: the plain answer, with its check at every sample.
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
    fn stacked_samples(&self, task: &Task, tolerance: [f64; 3]) -> Result<SharedBase<'a>> {
        let robots = vec![self.robot; BASE_TOLERANCE_SAMPLES];
        let tasks = vec![task.clone(); BASE_TOLERANCE_SAMPLES];
        let mut options = self.options.clone();
        options.record = false;
        let mut shared = SharedBase::new(&robots, &tasks, Sharing::Sequential, options)?;
        shared.base_offsets = base_tolerance_offsets(tolerance).to_vec();
        shared.free_space = self.free_space;
        if let Some(scene) = self.scene {
            shared = shared.with_scene(scene)?;
        }
        if let Some(stop) = self.interrupt {
            shared = shared.with_interrupt(stop);
        }
        Ok(shared)
    }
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

/// The converged answer of a check that passed: the centre's arm-only solution, with the costs
/// of `plain` (and the stacked solve's restarts, if one ran) and of the check added.
fn answer(plain: &Solution, run: CheckRun, stacked_restarts: Option<usize>) -> Solution {
    let mut solution = run.centre.clone().expect("a check that passed solved its centre");
    solution.iterations = plain.iterations;
    solution.damped_iterations = plain.damped_iterations;
    solution.truncated_iterations = plain.truncated_iterations;
    solution.costmap_queries = plain.costmap_queries;
    solution.collision_queries = plain.collision_queries;
    solution.restarts = plain.restarts + stacked_restarts.unwrap_or(0);
    solution.trace = plain.trace.clone();
    run.add_costs_to(&mut solution);
    solution.base_tolerance = Some(run.check);
    solution
}
