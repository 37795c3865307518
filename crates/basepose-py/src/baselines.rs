//! `basepose.grid_search` and `basepose.population_search`: the baselines the paper compares
//! against, on the same robot, costmap and targets as `solve`.

use std::sync::Arc;

use basepose::{
    BaselineResult, FreeSpace, GridSearch, GridSearchOptions, PopulationSearch, PopulationSearchOptions,
    Score,
};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::convert::{axis_names, non_negative, vector_to_py};
use crate::costmap::PyCostmap;
use crate::errors::{guarded, raise};
use crate::robot::PyRobot;
use crate::solve::{free_task, target_frame};

/// What a baseline search found and everything it cost.
#[pyclass(frozen, module = "basepose", name = "BaselineResult")]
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
    robot: &PyRobot,
    costmap: Option<PyRef<'_, PyCostmap>>,
    search: impl FnOnce(&basepose::Robot, Option<&dyn FreeSpace>) -> basepose::Result<BaselineResult> + Send,
) -> PyResult<PyBaselineResult> {
    let robot = Arc::clone(&robot.inner);
    let costmap = costmap.map(|c| Arc::clone(&c.inner));
    let inner =
        py.detach(|| guarded(|| search(&robot, costmap.as_deref().map(|map| map as &dyn FreeSpace))))?;
    Ok(PyBaselineResult { inner })
}

fn parse_score(score: &str) -> PyResult<Score> {
    match score {
        "manipulability" => Ok(Score::Manipulability),
        "joint_limits" => Ok(Score::JointLimits),
        other => Err(raise(
            "InputError",
            format!("score must be one of 'manipulability', 'joint_limits'; got {other:?}"),
        )),
    }
}

/// Grid search after Yamazaki et al. (2008): base positions on a grid around the object, arm-only
/// IK per cell, hill climbing over the 8 neighbours from ``restarts`` random cells.
#[pyfunction]
#[pyo3(signature = (
    robot, target, *, costmap = None, free = None, free_frame = "world", cell_size = 0.1,
    half_width = 1.2, restarts = 15, seed = 0, score = "manipulability"
), text_signature = "(robot, target, *, costmap=None, free=(), free_frame='world', cell_size=0.1, half_width=1.2, restarts=15, seed=0, score='manipulability')")]
#[allow(clippy::too_many_arguments)]
pub fn grid_search(
    py: Python<'_>,
    robot: &PyRobot,
    target: &Bound<'_, PyAny>,
    costmap: Option<PyRef<'_, PyCostmap>>,
    free: Option<&Bound<'_, PyAny>>,
    free_frame: &str,
    cell_size: f64,
    half_width: f64,
    restarts: i64,
    seed: i64,
    score: &str,
) -> PyResult<PyBaselineResult> {
    let task = free_task(target_frame(target)?, &axis_names(free)?, free_frame)?;
    let options = GridSearchOptions {
        cell_size,
        half_width,
        restarts: non_negative(restarts, "restarts")?,
        seed: non_negative(seed, "seed")?,
        score: parse_score(score)?,
        ..GridSearchOptions::default()
    };
    run(py, robot, costmap, |robot, free_space| {
        let search = GridSearch::new(robot, options)?;
        match free_space {
            Some(space) => search.with_free_space(space).search(&task),
            None => search.search(&task),
        }
    })
}

/// Population search after Berenson et al. (2008): a population of base poses around the object,
/// arm-only IK per individual, evolved by selection, crossover and mutation.
#[pyfunction]
#[pyo3(signature = (
    robot, target, *, costmap = None, free = None, free_frame = "world", population = 84,
    max_generations = 30, seed = 0, score = "manipulability"
), text_signature = "(robot, target, *, costmap=None, free=(), free_frame='world', population=84, max_generations=30, seed=0, score='manipulability')")]
#[allow(clippy::too_many_arguments)]
pub fn population_search(
    py: Python<'_>,
    robot: &PyRobot,
    target: &Bound<'_, PyAny>,
    costmap: Option<PyRef<'_, PyCostmap>>,
    free: Option<&Bound<'_, PyAny>>,
    free_frame: &str,
    population: i64,
    max_generations: i64,
    seed: i64,
    score: &str,
) -> PyResult<PyBaselineResult> {
    let task = free_task(target_frame(target)?, &axis_names(free)?, free_frame)?;
    let options = PopulationSearchOptions {
        population: non_negative(population, "population")?,
        max_generations: non_negative(max_generations, "max_generations")?,
        seed: non_negative(seed, "seed")?,
        score: parse_score(score)?,
        ..PopulationSearchOptions::default()
    };
    run(py, robot, costmap, |robot, free_space| {
        let search = PopulationSearch::new(robot, options)?;
        match free_space {
            Some(space) => search.with_free_space(space).search(&task),
            None => search.search(&task),
        }
    })
}
