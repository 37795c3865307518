//! `basepose.grid_search` and `basepose.population_search`: the baselines the paper compares
//! against, on the same robot, costmap and targets as `solve`.

use basepose::{BaselineResult, FreeSpace, GridSearch, PopulationSearch};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::convert::{pose, repr, vector_to_py};
use crate::costmap::PyCostmap;
use crate::errors::{guarded, input_error};
use crate::options::{PyGridSearchOptions, PyPopulationSearchOptions};
use crate::robot::PyRobot;
use crate::solve::FreeAxes;

/// What a baseline search found and everything it cost.
#[pyclass(frozen, module = "basepose", name = "BaselineResult")]
#[derive(Debug)]
pub struct PyBaselineResult {
    inner: BaselineResult,
}

#[pymethods]
impl PyBaselineResult {
    /// The best valid base pose ``[x, y, theta]`` (NaN when not ``valid``).
    #[getter]
    fn base_pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, &self.inner.base_pose)
    }

    /// The whole-body configuration (base, then arm) of the planar robot; empty when not valid.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.q.as_slice())
    }

    /// Whether a valid (free, reached, verified) base pose was found.
    #[getter]
    fn valid(&self) -> bool {
        self.inner.valid
    }

    /// The best candidate's score (manipulability, or -H).
    #[getter]
    fn score(&self) -> f64 {
        self.inner.score
    }

    /// The number of arm IK solves.
    #[getter]
    fn ik_calls(&self) -> usize {
        self.inner.ik_calls
    }

    /// The arm IK iterations over all solves.
    #[getter]
    fn ik_iterations(&self) -> usize {
        self.inner.ik_iterations
    }

    /// The arm IK solves that converged.
    #[getter]
    fn converged_ik_calls(&self) -> usize {
        self.inner.converged_ik_calls
    }

    /// The iterations of the converged solves only.
    #[getter]
    fn converged_ik_iterations(&self) -> usize {
        self.inner.converged_ik_iterations
    }

    /// The costmap queries made.
    #[getter]
    fn costmap_queries(&self) -> usize {
        self.inner.costmap_queries
    }

    /// The distinct base poses evaluated.
    #[getter]
    fn evaluated_poses(&self) -> usize {
        self.inner.evaluated_poses
    }

    fn __repr__(&self) -> String {
        let r = &self.inner;
        format!(
            "BaselineResult(valid={}, base_pose={:?}, ik_calls={}, ik_iterations={}, costmap_queries={})",
            if r.valid { "True" } else { "False" },
            r.base_pose,
            r.ik_calls,
            r.ik_iterations,
            r.costmap_queries
        )
    }
}

/// Runs a search with the GIL released, on the robot and (when given) the costmap as its free
/// space.
fn run(
    py: Python<'_>,
    robot: &Bound<'_, PyAny>,
    costmap: Option<&Bound<'_, PyAny>>,
    search: impl FnOnce(&basepose::Robot, Option<&dyn FreeSpace>) -> basepose::Result<BaselineResult> + Send,
) -> PyResult<PyBaselineResult> {
    let robot = PyRobot::argument(robot)?;
    let costmap = PyCostmap::argument(costmap)?;
    let inner =
        py.detach(|| guarded(|| search(&robot, costmap.as_deref().map(|map| map as &dyn FreeSpace))))?;
    Ok(PyBaselineResult { inner })
}

/// `options=` of a baseline: an object of the options class `T`, or None for its defaults.
fn baseline_options<
    'py,
    T: pyo3::PyClass<Frozen = pyo3::pyclass::boolean_struct::True> + Sync,
    O: Default,
>(
    options: Option<&Bound<'py, PyAny>>,
    class: &str,
    inner: impl Fn(&T) -> O,
) -> PyResult<O> {
    match options.filter(|o| !o.is_none()) {
        None => Ok(O::default()),
        Some(o) => o
            .cast::<T>()
            .map(|o| inner(o.get()))
            .map_err(|_| input_error(format!("options must be a basepose.{class}, got {}", repr(o)))),
    }
}

/// Grid search after Yamazaki et al. (2008), one of the approaches the paper compares against:
/// base positions on a grid around the object, an arm-only IK per cell, hill climbing over the 8
/// neighbours from random start cells. Every IK iteration and costmap query is counted.
///
/// Args:
///     robot: A planar-base robot.
///     target: The tip's goal, a (4, 4) pose.
///     costmap: Keeps the base centre where this (inflated) costmap is free.
///     free: Task axes left unconstrained (as in ``solve``).
///     free_frame: ``"world"`` or ``"target"``.
///     options: A ``GridSearchOptions``; None for its defaults.
///
/// Returns:
///     BaselineResult: The best valid base pose, and everything the search cost.
///
/// Raises:
///     InputError: Bad arguments, a fixed-base robot, or free axes whose meaning changes with the
///         base's heading (a world-frame x without y).
#[pyfunction]
#[pyo3(
    signature = (robot, target, *, costmap = None, free = None, free_frame = "world", options = None),
    text_signature = "(robot, target, *, costmap=None, free=(), free_frame='world', options=None)"
)]
pub fn grid_search(
    py: Python<'_>,
    robot: &Bound<'_, PyAny>,
    target: &Bound<'_, PyAny>,
    costmap: Option<&Bound<'_, PyAny>>,
    free: Option<&Bound<'_, PyAny>>,
    free_frame: &str,
    options: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyBaselineResult> {
    let free = FreeAxes::parse(free, free_frame)?;
    let target = pose(target, "target")?;
    let task = guarded(|| free.task(target))?;
    let options = baseline_options(options, "GridSearchOptions", |o: &PyGridSearchOptions| {
        o.inner.clone()
    })?;
    run(py, robot, costmap, |robot, free_space| {
        let search = GridSearch::new(robot, options)?;
        match free_space {
            Some(space) => search.with_free_space(space).search(&task),
            None => search.search(&task),
        }
    })
}

/// Population search after Berenson et al. (2008), the paper's other comparison: a population
/// of base poses around the object, an arm-only IK per individual, evolved by selection,
/// crossover and mutation. Every IK iteration and costmap query is counted.
///
/// Args:
///     robot: A planar-base robot.
///     target: The tip's goal, a (4, 4) pose.
///     costmap: Keeps the base centre where this (inflated) costmap is free.
///     free: Task axes left unconstrained (as in ``solve``).
///     free_frame: ``"world"`` or ``"target"``.
///     options: A ``PopulationSearchOptions``; None for its defaults.
///
/// Returns:
///     BaselineResult: The best valid base pose, and everything the search cost.
///
/// Raises:
///     InputError: Bad arguments or a fixed-base robot.
#[pyfunction]
#[pyo3(
    signature = (robot, target, *, costmap = None, free = None, free_frame = "world", options = None),
    text_signature = "(robot, target, *, costmap=None, free=(), free_frame='world', options=None)"
)]
pub fn population_search(
    py: Python<'_>,
    robot: &Bound<'_, PyAny>,
    target: &Bound<'_, PyAny>,
    costmap: Option<&Bound<'_, PyAny>>,
    free: Option<&Bound<'_, PyAny>>,
    free_frame: &str,
    options: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyBaselineResult> {
    let free = FreeAxes::parse(free, free_frame)?;
    let target = pose(target, "target")?;
    let task = guarded(|| free.task(target))?;
    let options = baseline_options(
        options,
        "PopulationSearchOptions",
        |o: &PyPopulationSearchOptions| o.inner.clone(),
    )?;
    run(py, robot, costmap, |robot, free_space| {
        let search = PopulationSearch::new(robot, options)?;
        match free_space {
            Some(space) => search.with_free_space(space).search(&task),
            None => search.search(&task),
        }
    })
}
