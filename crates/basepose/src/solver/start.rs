//! Where a solve starts when it is not told, and the solver for a region: the one place the
//! single-target solve, [`BestOf`](crate::BestOf) and the bindings compose them.

use nalgebra::DVector;

use super::{Solver, SolverOptions};
use crate::error::{Error, Result};
use crate::map::free_space::{nearest_free, FreeSpace, ESCAPE_RADIUS};
use crate::map::region::BaseRegion;
use crate::robot::Robot;
use crate::task::Task;

impl BaseRegion<'_> {
    /// The start of a solve for `task` when none is given: [`BaseRegion::start_around`] the
    /// target's ground position (the arm at mid-range, and on a costmap the base at the
    /// circle-sampled initial pose of the paper's section IV, in the region).
    ///
    /// # Errors
    /// Those of [`BaseRegion::start_around`].
    pub fn default_start(&self, robot: &Robot, task: &Task) -> Result<DVector<f64>> {
        let target = task.target().translation;
        self.start_around(robot, [target.x, target.y])
    }
}

impl<'a> Solver<'a> {
    /// A solver for `robot` that keeps the base in `region` ([`Solver::with_free_space`] with its
    /// free space, nothing for [`BaseRegion::Anywhere`]).
    ///
    /// # Errors
    /// Those of [`Solver::new`].
    pub fn within(robot: &'a Robot, options: SolverOptions, region: BaseRegion<'a>) -> Result<Self> {
        let solver = Solver::new(robot, options)?;
        Ok(match region.free_space() {
            Some(space) => solver.with_free_space(space),
            None => solver,
        })
    }
}

/// Moves a start whose base centre is not free in `space` to the nearest free position, or
/// refuses it without [`SolverOptions::move_out_of_obstacle`].
///
/// # Errors
/// [`Error::StartInObstacle`] when it may not move; [`Error::NoFreeSpace`] when nothing within
/// [`ESCAPE_RADIUS`] is free.
pub(super) fn move_out_of_obstacle(
    options: &SolverOptions,
    space: &dyn FreeSpace,
    start: &mut DVector<f64>,
) -> Result<()> {
    if space.is_free(start[0], start[1]) {
        return Ok(());
    }
    if !options.move_out_of_obstacle {
        return Err(Error::StartInObstacle {
            x: start[0],
            y: start[1],
        });
    }
    let [x, y] = nearest_free(space, [start[0], start[1]]).ok_or(Error::NoFreeSpace {
        x: start[0],
        y: start[1],
        radius: ESCAPE_RADIUS,
    })?;
    start[0] = x;
    start[1] = y;
    Ok(())
}
