//! The check of a base tolerance: an arm-only solve (the base locked) at each sample base pose,
//! and the largest box a configuration tolerates, by bisection on the box's scale.

use nalgebra::DVector;

use super::tolerance::{base_tolerance_offsets, validate_base_tolerance, BaseToleranceCheck};
use super::tolerance_space::BoxFree;
use super::{Solution, Solver, Status};
use crate::error::{Error, Result};
use crate::map::free_space::{CountingFreeSpace, FreeSpace};
use crate::task::Task;

/// A check and what it cost, with the centre's own solution.
pub(super) struct CheckRun {
    pub(super) check: BaseToleranceCheck,
    /// The arm-only solve at the centre (the base pose itself), if it was solved.
    pub(super) centre: Option<Solution>,
    pub(super) iterations: usize,
    pub(super) damped: usize,
    pub(super) collision_queries: usize,
    pub(super) costmap_queries: usize,
}

impl CheckRun {
    /// Adds the counts of `solution` to the solution's own.
    pub(super) fn add_costs_to(&self, solution: &mut Solution) {
        solution.iterations += self.iterations;
        solution.damped_iterations += self.damped;
        solution.collision_queries += self.collision_queries;
        solution.costmap_queries += self.costmap_queries;
    }
}

impl Solver<'_> {
    /// Checks base tolerance `tolerance` at configuration `q`: an arm-only solve
    /// ([`Solver::with_base_locked`], with this solver's costmap, scene, options and interrupt)
    /// at the centre, the base pose of `q`, from `q`; then one at every other sample pose of
    /// [`base_tolerance_offsets`] from the centre's answer, its base moved to the sample pose. A
    /// sample pose passes when its solve converges (the target within tolerance, the joints
    /// within their limits, clear of the scene by the solve's margins); a pose the costmap does
    /// not allow fails unsolved, and so does the centre unless the whole rectangle `x +- dx`,
    /// `y +- dy` is free on the costmap (checked on a grid at most 1 cm apart, at most 41 points
    /// a side). The check of a solve's converged answer at its own tolerance is
    /// its [`Solution::base_tolerance`].
    ///
    /// # Errors
    /// [`Error::FixedBaseRobot`]; [`Error::InvalidValue`] for a bad tolerance or `q` (as
    /// [`Solver::solve`]); the errors of the solves.
    pub fn check_base_tolerance(
        &self,
        task: &Task,
        q: &[f64],
        tolerance: [f64; 3],
    ) -> Result<BaseToleranceCheck> {
        self.require_planar("a base tolerance")?;
        validate_base_tolerance("base_tolerance", tolerance)?;
        Ok(self.run_check(task, q, tolerance, false)?.check)
    }

    /// The largest box `s * largest` (`0 <= s <= 1`) whose check at `q` passes
    /// ([`Solver::check_base_tolerance`]), by bisection on the scale `s`: `largest` itself when
    /// it passes, else the bisection narrows `[0, 1]` until it is narrower than `resolution` and
    /// returns the largest scale that passed (so the box returned passed its check, and one
    /// `resolution * largest` larger did not, as far as the bisection saw: it assumes that a box
    /// within a passing box passes). `None` when `q` itself does not pass (its arm-only solve at
    /// its own base pose fails).
    ///
    /// # Errors
    /// [`Error::InvalidValue`] for a bad `largest` (as a base tolerance, not all zero) or a
    /// `resolution` outside `(0, 1)`; those of [`Solver::check_base_tolerance`].
    pub fn tolerated_base_error(
        &self,
        task: &Task,
        q: &[f64],
        largest: [f64; 3],
        resolution: f64,
    ) -> Result<Option<[f64; 3]>> {
        self.require_planar("a base tolerance")?;
        validate_base_tolerance("largest", largest)?;
        if largest.iter().all(|&v| v == 0.0) {
            return Err(Error::invalid("largest", 0.0, "must have an entry above 0"));
        }
        if !(resolution > 0.0 && resolution < 1.0) {
            return Err(Error::invalid(
                "resolution",
                resolution,
                "must be between 0 and 1 (exclusive)",
            ));
        }
        let scaled = |s: f64| largest.map(|v| s * v);
        let passes =
            |s: f64| -> Result<bool> { Ok(self.run_check(task, q, scaled(s), true)?.check.passed()) };
        if !passes(0.0)? {
            return Ok(None);
        }
        if passes(1.0)? {
            return Ok(Some(largest));
        }
        let (mut low, mut high) = (0.0, 1.0);
        while high - low >= resolution {
            let middle = 0.5 * (low + high);
            if passes(middle)? {
                low = middle;
            } else {
                high = middle;
            }
        }
        Ok(Some(scaled(low)))
    }

    /// The check of `tolerance` at `q` (see [`Solver::check_base_tolerance`]); with
    /// `stop_at_failure` it ends at the first sample that fails (the samples after it are left
    /// out).
    pub(super) fn run_check(
        &self,
        task: &Task,
        q: &[f64],
        tolerance: [f64; 3],
        stop_at_failure: bool,
    ) -> Result<CheckRun> {
        self.robot.check_configuration(q)?;
        let arm = self.arm_only();
        let offsets = base_tolerance_offsets(tolerance);
        let mut run = CheckRun {
            check: BaseToleranceCheck {
                tolerance,
                poses: Vec::with_capacity(offsets.len()),
                q: Vec::with_capacity(offsets.len()),
                status: Vec::with_capacity(offsets.len()),
            },
            centre: None,
            iterations: 0,
            damped: 0,
            collision_queries: 0,
            costmap_queries: 0,
        };
        let mut from = DVector::from_column_slice(q);
        let base = [q[0], q[1], q[2]];
        for (s, offset) in offsets.iter().enumerate() {
            let mut start = from.clone();
            start[0] = base[0] + offset[0];
            start[1] = base[1] + offset[1];
            start[2] = crate::check::wrap_angle(base[2] + offset[2]);
            run.check.poses.push([start[0], start[1], start[2]]);
            let free = match self.free_space {
                // The centre needs the whole rectangle free, every other sample its own base.
                Some(inner) if s == 0 => {
                    let rectangle = BoxFree {
                        inner,
                        dx: tolerance[0],
                        dy: tolerance[1],
                    };
                    let counted = CountingFreeSpace::new(&rectangle);
                    let free = counted.is_free(start[0], start[1]);
                    run.costmap_queries += counted.queries();
                    free
                }
                Some(space) => {
                    run.costmap_queries += 1;
                    space.is_free(start[0], start[1])
                }
                None => true,
            };
            let (answer, status): (DVector<f64>, Status) = if free {
                let solution = arm.solve(task, start.as_slice())?;
                run.iterations += solution.iterations;
                run.damped += solution.damped_iterations;
                run.collision_queries += solution.collision_queries;
                run.costmap_queries += solution.costmap_queries;
                let answer = (solution.q.clone(), solution.status);
                if s == 0 {
                    // The other samples start from the centre's answer.
                    from.copy_from(&solution.q);
                    run.centre = Some(solution);
                }
                answer
            } else {
                (start, Status::BaseNotFree)
            };
            run.check.q.push(answer);
            run.check.status.push(status);
            if stop_at_failure && status != Status::Converged {
                break;
            }
        }
        Ok(run)
    }
}

#[cfg(test)]
mod tests {
    use crate::{Base, Error, Robot, Solver, SolverOptions, Status, Task, BASE_TOLERANCE_SAMPLES};

    fn pr2() -> Robot {
        let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../../python/basepose/data");
        Robot::from_urdf_file(format!("{data}/pr2.urdf"), "l_gripper_tool_frame", Base::Planar).unwrap()
    }

    #[test]
    fn a_locked_base_stays_where_the_start_has_it() {
        let robot = pr2();
        let mut q = robot.mid_configuration();
        q[3] = 0.1;
        let task = Task::new(robot.fk(q.as_slice()).unwrap()).unwrap();
        let solver = Solver::new(&robot, SolverOptions::default())
            .unwrap()
            .with_base_locked();
        assert!(solver.base_locked());
        let mut start = robot.mid_configuration();
        start[0] = 0.02;
        start[1] = -0.03;
        start[2] = 0.04;
        let solution = solver.solve(&task, start.as_slice()).unwrap();
        assert!(solution.converged, "{}", solution.status);
        assert_eq!(solution.q.rows(0, 3), start.rows(0, 3));
        // Out of the arm's reach from there: it fails, the base still in place.
        start[0] = -1.0;
        let far = solver.solve(&task, start.as_slice()).unwrap();
        assert!(!far.converged);
        assert_eq!(far.q.rows(0, 3), start.rows(0, 3));
    }

    #[test]
    fn the_solve_reports_the_check_of_its_answer() {
        let robot = pr2();
        let mut q = robot.mid_configuration();
        q[0] = -0.4;
        let task = Task::new(robot.fk(q.as_slice()).unwrap()).unwrap();
        let tolerance = [0.05, 0.04, 0.1];
        let plain = Solver::new(&robot, SolverOptions::default()).unwrap();
        let solver = plain.clone().with_base_tolerance(tolerance).unwrap();
        let solution = solver.solve(&task, robot.mid_configuration().as_slice()).unwrap();
        assert!(solution.converged, "{}", solution.status);
        let check = solution.base_tolerance.clone().unwrap();
        assert_eq!(check.q.len(), BASE_TOLERANCE_SAMPLES);
        assert_eq!(check.q[0], solution.q);
        let again = plain
            .check_base_tolerance(&task, solution.q.as_slice(), tolerance)
            .unwrap();
        assert!(again.passed());
        for (a, b) in again.q.iter().zip(&check.q) {
            assert!((a - b).amax() < 1e-9);
        }
        for (s, q) in check.q.iter().enumerate() {
            let reached = robot.fk(q.as_slice()).unwrap();
            assert!(
                (reached.translation - task.target().translation).norm() < 1e-5,
                "sample {s}"
            );
            assert_eq!([q[0], q[1], q[2]], check.poses[s]);
        }
        let room = plain
            .tolerated_base_error(&task, solution.q.as_slice(), tolerance, 0.05)
            .unwrap();
        assert_eq!(room, Some(tolerance));
        let mut far = robot.mid_configuration();
        far[0] = -3.0; // the target out of the arm's reach
        assert_eq!(
            plain
                .tolerated_base_error(&task, far.as_slice(), tolerance, 0.05)
                .unwrap(),
            None
        );
    }

    #[test]
    fn a_tolerance_no_base_pose_allows_fails_with_its_own_status() {
        let robot = pr2();
        let mut q = robot.mid_configuration();
        q[0] = -0.4;
        let task = Task::new(robot.fk(q.as_slice()).unwrap()).unwrap();
        // Half a turn either way: no one arm posture family reaches from every heading.
        let solver = Solver::new(&robot, SolverOptions::default())
            .unwrap()
            .with_base_tolerance([0.5, 0.5, std::f64::consts::PI])
            .unwrap();
        let solution = solver.solve(&task, robot.mid_configuration().as_slice()).unwrap();
        assert!(!solution.converged);
        assert_eq!(solution.status, Status::BaseTolerance);
        let check = solution.base_tolerance.unwrap();
        assert!(!check.passed() && !check.failed().is_empty());
    }

    #[test]
    fn a_fixed_base_has_no_tolerance() {
        let robot = pr2().with_base(Base::Fixed).unwrap();
        let solver = Solver::new(&robot, SolverOptions::default()).unwrap();
        assert!(matches!(
            solver.with_base_tolerance([0.01, 0.01, 0.01]),
            Err(Error::FixedBaseRobot { .. })
        ));
    }
}
