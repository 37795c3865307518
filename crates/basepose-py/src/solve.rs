//! `basepose.solve` and `basepose.Solution`.

use basepose::{AxesFrame, Frame, JointLimitGain, SolverOptions, Status, Task, TaskAxis};
use nalgebra::{DVector, Matrix3, Vector3};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{
    axis_names, finite_vector, float_array, non_negative, shape_text, vector, vector_to_py,
};
use crate::costmap::PyCostmap;
use crate::errors::{guarded, raise};
use crate::robot::PyRobot;
use std::sync::Arc;

/// The result of :func:`basepose.solve`.
#[pyclass(frozen, module = "basepose", name = "Solution")]
pub struct PySolution {
    inner: basepose::Solution,
    recorded: bool,
}

fn status_name(status: Status) -> &'static str {
    match status {
        Status::Converged => "converged",
        Status::MaxIterations => "max_iterations",
        Status::JointLimits => "joint_limits",
        Status::BaseNotFree => "base_not_free",
    }
}

#[pymethods]
impl PySolution {
    /// The best configuration: the converged one, or the one with the smallest error.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.q.as_slice())
    }

    /// The base pose ``[x, y, theta]`` (the first three entries of ``q``); None for a robot
    /// loaded with ``base="fixed"``, whose ``q`` holds no base pose.
    #[getter]
    fn base_pose<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner.base_pose().map(|pose| vector_to_py(py, &pose))
    }

    /// True only after the final check: the error meets the tolerance, every joint is within
    /// its limits and the base is free on the costmap.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.converged
    }

    /// ``"converged"``, ``"max_iterations"``, ``"joint_limits"`` or ``"base_not_free"``.
    #[getter]
    fn status(&self) -> &'static str {
        status_name(self.inner.status)
    }

    /// Updates over all attempts.
    #[getter]
    fn iterations(&self) -> usize {
        self.inner.iterations
    }

    /// Restarts from other start poses.
    #[getter]
    fn restarts(&self) -> usize {
        self.inner.restarts
    }

    /// Iterations whose step fell back to damped least squares.
    #[getter]
    fn damped_iterations(&self) -> usize {
        self.inner.damped_iterations
    }

    /// Iterations whose base step the costmap truncated.
    #[getter]
    fn truncated_iterations(&self) -> usize {
        self.inner.truncated_iterations
    }

    /// Costmap queries the solve made (0 without a costmap).
    #[getter]
    fn costmap_queries(&self) -> usize {
        self.inner.costmap_queries
    }

    /// Norm of the constrained position error (m).
    #[getter]
    fn position_error(&self) -> f64 {
        self.inner.position_error
    }

    /// Norm of the constrained rotation error (rad).
    #[getter]
    fn rotation_error(&self) -> f64 {
        self.inner.rotation_error
    }

    /// The joint-limit cost H of eq. (7) with k_i = 1.
    #[getter]
    fn cost(&self) -> f64 {
        self.inner.cost
    }

    /// With ``record=True``: a dict of arrays ``error`` (k,), ``cost`` (k,), ``q`` (k, dof) and
    /// ``attempt`` (k,), one row per iteration (before its step); otherwise None.
    #[getter]
    fn trace<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, pyo3::types::PyDict>>> {
        if !self.recorded {
            return Ok(None);
        }
        let rows = &self.inner.trace;
        let dof = self.inner.q.len();
        let dict = pyo3::types::PyDict::new(py);
        let error: Vec<f64> = rows.iter().map(|r| r.error).collect();
        let cost: Vec<f64> = rows.iter().map(|r| r.cost).collect();
        let attempt: Vec<i64> = rows.iter().map(|r| r.attempt as i64).collect();
        let q = Array2::from_shape_fn((rows.len(), dof), |(i, j)| rows[i].q[j]);
        dict.set_item("error", PyArray1::from_vec(py, error))?;
        dict.set_item("cost", PyArray1::from_vec(py, cost))?;
        dict.set_item("q", q.into_pyarray(py))?;
        dict.set_item("attempt", PyArray1::from_vec(py, attempt))?;
        Ok(Some(dict))
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "Solution(converged={}, status={:?}, iterations={}, restarts={}, position_error={:.3e}, rotation_error={:.3e}, cost={:.4})",
            if s.converged { "True" } else { "False" },
            status_name(s.status),
            s.iterations,
            s.restarts,
            s.position_error,
            s.rotation_error,
            s.cost
        )
    }
}

/// Reads a 4 x 4 homogeneous target pose.
pub fn target_frame(target: &Bound<'_, PyAny>) -> PyResult<Frame> {
    let array = float_array(target, "target")?;
    if array.shape != [4, 4] {
        return Err(raise(
            "InputError",
            format!(
                "target must be a (4, 4) pose, got shape {}",
                shape_text(&array.shape)
            ),
        ));
    }
    pose_frame(&array.data).map_err(|message| raise("InputError", message))
}

/// The frame of a 4 x 4 homogeneous pose given row by row (16 numbers), or what is wrong with it.
/// Pure Rust, so that a batch reads its poses without a Python object per pose.
fn pose_frame(pose: &[f64]) -> Result<Frame, String> {
    let m = |i: usize, j: usize| pose[4 * i + j];
    if let Some(index) = pose.iter().position(|v| !v.is_finite()) {
        return Err(format!(
            "target[{}, {}] is {}, but must be finite",
            index / 4,
            index % 4,
            pose[index]
        ));
    }
    let last_row = [m(3, 0), m(3, 1), m(3, 2), m(3, 3)];
    if (0..4).any(|j| (last_row[j] - if j == 3 { 1.0 } else { 0.0 }).abs() > 1e-9) {
        return Err(format!(
            "target's last row must be [0, 0, 0, 1], got {last_row:?}"
        ));
    }
    Ok(Frame {
        rotation: Matrix3::from_fn(m),
        translation: Vector3::new(m(0, 3), m(1, 3), m(2, 3)),
    })
}

fn parse_free(free: &[String], frame: &str) -> PyResult<(Vec<TaskAxis>, AxesFrame)> {
    let axes = free
        .iter()
        .map(|name| guarded(|| TaskAxis::from_name(name)))
        .collect::<PyResult<Vec<_>>>()?;
    let frame = match frame {
        "world" => AxesFrame::World,
        "target" => AxesFrame::Target,
        other => {
            return Err(raise(
                "InputError",
                format!("free_frame must be one of 'world', 'target'; got {other:?}"),
            ))
        }
    };
    Ok((axes, frame))
}

/// A task for `target` with the named axes free.
pub fn free_task(target: Frame, free: &[String], free_frame: &str) -> PyResult<Task> {
    let (axes, frame) = parse_free(free, free_frame)?;
    guarded(|| Task::new(target)?.with_free(&axes, frame))
}

/// A scalar for every element, or one value per element.
fn scalar_or_vector(value: &Bound<'_, PyAny>, what: &str, len: usize) -> PyResult<Vec<f64>> {
    if let Ok(scalar) = value.extract::<f64>() {
        return Ok(vec![scalar; len]);
    }
    vector(value, what, len)
}

/// The keyword arguments that `solve` and `solve_many` share, as Python gave them.
pub struct SolveKeywords<'a, 'py> {
    pub free: Vec<String>,
    pub free_frame: &'a str,
    pub weights: Option<&'a Bound<'py, PyAny>>,
    pub gain: Option<&'a Bound<'py, PyAny>>,
    pub dt: f64,
    pub joint_limit_gain: Option<&'a Bound<'py, PyAny>>,
    pub tol: f64,
    pub max_iterations: i64,
    pub max_restarts: Option<i64>,
    pub record: bool,
    pub move_out_of_obstacle: bool,
    pub preset: &'a str,
}

impl SolveKeywords<'_, '_> {
    /// The solver options, checked for shape here and for range by `Solver::new`.
    fn options(&self, robot: &basepose::Robot) -> PyResult<SolverOptions> {
        let base = match self.preset {
            "basepose" => SolverOptions::default(),
            "paper" => SolverOptions::paper(),
            other => {
                return Err(raise(
                    "InputError",
                    format!("preset must be one of 'basepose', 'paper'; got {other:?}"),
                ))
            }
        };
        let gain = match self.gain {
            Some(gain) => scalar_or_vector(gain, "gain", 6)?,
            None => vec![1.0; 6],
        };
        let joint_limit_gain = match self.joint_limit_gain {
            None => JointLimitGain::Uniform(basepose::DEFAULT_JOINT_LIMIT_GAIN),
            Some(k) => match k.extract::<f64>() {
                Ok(k) => JointLimitGain::Uniform(k),
                Err(_) => JointLimitGain::PerDof(vector(k, "joint_limit_gain", robot.dof())?),
            },
        };
        Ok(SolverOptions {
            weights: self
                .weights
                .map(|w| finite_vector(w, "weights", robot.dof()))
                .transpose()?,
            gain: [gain[0], gain[1], gain[2], gain[3], gain[4], gain[5]],
            dt: self.dt,
            joint_limit_gain,
            tolerance: self.tol,
            max_iterations: non_negative(self.max_iterations, "max_iterations")?,
            max_restarts: match self.max_restarts {
                Some(restarts) => non_negative(restarts, "max_restarts")?,
                None => base.max_restarts,
            },
            record: self.record,
            move_out_of_obstacle: self.move_out_of_obstacle,
            ..base
        })
    }

    /// The task for one target frame.
    fn task(&self, target: Frame) -> PyResult<Task> {
        free_task(target, &self.free, self.free_frame)
    }
}

/// A solver for `robot`, keeping the base free on `costmap` when there is one.
fn solver_for<'a>(
    robot: &'a basepose::Robot,
    options: SolverOptions,
    costmap: Option<&'a basepose::Costmap>,
) -> basepose::Result<basepose::Solver<'a>> {
    let solver = basepose::Solver::new(robot, options)?;
    Ok(match costmap {
        Some(map) => solver.with_free_space(map),
        None => solver,
    })
}

/// The start: `q0` when given; otherwise the arm at mid-range and the base at the origin, or at
/// the initial pose around the target on a costmap (paper section IV).
fn start_for(
    robot: &basepose::Robot,
    costmap: Option<&basepose::Costmap>,
    task: &Task,
    q0: Option<&[f64]>,
) -> basepose::Result<DVector<f64>> {
    match (q0, costmap) {
        (Some(q0), _) => Ok(DVector::from_column_slice(q0)),
        (None, Some(map)) => {
            let object = task.target().translation;
            basepose::start_configuration(robot, map, [object.x, object.y])
        }
        (None, None) => Ok(robot.mid_configuration()),
    }
}

/// Solves the whole-body IK for ``target`` and returns a :class:`Solution`.
#[pyfunction]
#[pyo3(signature = (
    robot, target, q0 = None, *, costmap = None, free = None, free_frame = "world", weights = None,
    gain = None, dt = 1.0, joint_limit_gain = None, tol = 1e-5, max_iterations = 500,
    max_restarts = None, record = false, move_out_of_obstacle = false, preset = "basepose"
), text_signature = "(robot, target, q0=None, *, costmap=None, free=(), free_frame='world', weights=None, gain=None, dt=1.0, joint_limit_gain=None, tol=1e-05, max_iterations=500, max_restarts=None, record=False, move_out_of_obstacle=False, preset='basepose')")]
#[allow(clippy::too_many_arguments)]
pub fn solve(
    py: Python<'_>,
    robot: &PyRobot,
    target: &Bound<'_, PyAny>,
    q0: Option<&Bound<'_, PyAny>>,
    costmap: Option<PyRef<'_, PyCostmap>>,
    free: Option<&Bound<'_, PyAny>>,
    free_frame: &str,
    weights: Option<&Bound<'_, PyAny>>,
    gain: Option<&Bound<'_, PyAny>>,
    dt: f64,
    joint_limit_gain: Option<&Bound<'_, PyAny>>,
    tol: f64,
    max_iterations: i64,
    max_restarts: Option<i64>,
    record: bool,
    move_out_of_obstacle: bool,
    preset: &str,
) -> PyResult<PySolution> {
    let keywords = SolveKeywords {
        free: axis_names(free)?,
        free_frame,
        weights,
        gain,
        dt,
        joint_limit_gain,
        tol,
        max_iterations,
        max_restarts,
        record,
        move_out_of_obstacle,
        preset,
    };
    let robot = robot.inner.as_ref();
    let options = keywords.options(robot)?;
    let task = keywords.task(target_frame(target)?)?;
    let q0 = q0.map(|q0| finite_vector(q0, "q0", robot.dof())).transpose()?;
    let costmap = costmap.map(|c| Arc::clone(&c.inner));
    let solution = py.detach(|| {
        guarded(|| {
            let solver = solver_for(robot, options, costmap.as_deref())?;
            let start = start_for(robot, costmap.as_deref(), &task, q0.as_deref())?;
            solver.solve(&task, start.as_slice())
        })
    })?;
    Ok(PySolution {
        inner: solution,
        recorded: record,
    })
}

/// The results of :func:`basepose.solve_many`, as arrays (one row per target); ``batch[i]`` is
/// the :class:`Solution` of target i.
#[pyclass(frozen, module = "basepose", name = "BatchSolution")]
pub struct PyBatchSolution {
    solutions: Vec<basepose::Solution>,
    dof: usize,
    base: basepose::Base,
    recorded: bool,
}

impl PyBatchSolution {
    fn column<'py, T: numpy::Element>(
        &self,
        py: Python<'py>,
        value: impl Fn(&basepose::Solution) -> T,
    ) -> Bound<'py, PyArray1<T>> {
        PyArray1::from_vec(py, self.solutions.iter().map(value).collect())
    }
}

#[pymethods]
impl PyBatchSolution {
    /// Configurations, (N, dof).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        Array2::from_shape_fn((self.solutions.len(), self.dof), |(i, j)| self.solutions[i].q[j])
            .into_pyarray(py)
    }

    /// Base poses ``[x, y, theta]``, (N, 3); None for a robot loaded with ``base="fixed"``.
    #[getter]
    fn base_pose<'py>(&self, py: Python<'py>) -> Option<Bound<'py, numpy::PyArray2<f64>>> {
        (self.base == basepose::Base::Planar).then(|| {
            Array2::from_shape_fn((self.solutions.len(), 3), |(i, j)| self.solutions[i].q[j]).into_pyarray(py)
        })
    }

    /// Whether each solve passed the final check, (N,) bool.
    #[getter]
    fn converged<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.column(py, |s| s.converged)
    }

    /// Iterations of each solve, restarts included, (N,) int64.
    #[getter]
    fn iterations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.column(py, |s| s.iterations as i64)
    }

    /// Costmap queries of each solve, (N,) int64.
    #[getter]
    fn costmap_queries<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.column(py, |s| s.costmap_queries as i64)
    }

    /// Restarts of each solve, (N,) int64.
    #[getter]
    fn restarts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.column(py, |s| s.restarts as i64)
    }

    /// Constrained position error norms (m), (N,).
    #[getter]
    fn position_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.position_error)
    }

    /// Constrained rotation error norms (rad), (N,).
    #[getter]
    fn rotation_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.rotation_error)
    }

    /// Joint-limit costs H, (N,).
    #[getter]
    fn cost<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.cost)
    }

    /// How each solve ended, one name per target.
    #[getter]
    fn status(&self) -> Vec<&'static str> {
        self.solutions.iter().map(|s| status_name(s.status)).collect()
    }

    fn __len__(&self) -> usize {
        self.solutions.len()
    }

    fn __getitem__(&self, index: isize) -> PyResult<PySolution> {
        let n = self.solutions.len() as isize;
        let i = if index < 0 { index + n } else { index };
        if !(0..n).contains(&i) {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "index {index} is out of range for {n} solutions"
            )));
        }
        Ok(PySolution {
            inner: self.solutions[i as usize].clone(),
            recorded: self.recorded,
        })
    }

    fn __repr__(&self) -> String {
        let converged = self.solutions.iter().filter(|s| s.converged).count();
        format!(
            "BatchSolution({} targets, {converged} converged)",
            self.solutions.len()
        )
    }
}

/// Reads an (N, 4, 4) stack of target poses.
fn target_frames(targets: &Bound<'_, PyAny>) -> PyResult<Vec<Frame>> {
    let array = float_array(targets, "targets")?;
    if array.shape.len() != 3 || array.shape[1..] != [4, 4] {
        return Err(raise(
            "InputError",
            format!(
                "targets must be an (N, 4, 4) array of poses, got shape {}",
                shape_text(&array.shape)
            ),
        ));
    }
    array
        .data
        .chunks_exact(16)
        .enumerate()
        .map(|(i, pose)| {
            pose_frame(pose).map_err(|message| raise("InputError", format!("targets[{i}]: {message}")))
        })
        .collect()
}

/// Start configurations for a batch: one (dof,) start for all, or (N, dof); None when not given.
fn batch_starts(
    robot: &basepose::Robot,
    q0: Option<&Bound<'_, PyAny>>,
    count: usize,
) -> PyResult<Option<Vec<DVector<f64>>>> {
    let Some(q0) = q0 else {
        return Ok(None);
    };
    let array = float_array(q0, "q0")?;
    let dof = robot.dof();
    let rows = match array.shape.as_slice() {
        [n] if *n == dof => 1,
        [n, d] if *n == count && *d == dof => count,
        shape => {
            return Err(raise(
                "InputError",
                format!(
                    "q0 must have shape ({dof},) or ({count}, {dof}), got {}",
                    shape_text(shape)
                ),
            ))
        }
    };
    if let Some(i) = array.data.iter().position(|v| !v.is_finite()) {
        return Err(raise(
            "InputError",
            format!(
                "q0 element {i} (row {}) is {}, but must be finite",
                i / dof,
                array.data[i]
            ),
        ));
    }
    Ok(Some(
        (0..rows)
            .map(|r| DVector::from_column_slice(&array.data[r * dof..(r + 1) * dof]))
            .collect(),
    ))
}

/// Solves many targets in parallel in Rust with the GIL released; the results equal those of
/// ``solve`` called on each target.
#[pyfunction]
#[pyo3(signature = (
    robot, targets, q0 = None, *, costmap = None, free = None, free_frame = "world", weights = None,
    gain = None, dt = 1.0, joint_limit_gain = None, tol = 1e-5, max_iterations = 500,
    max_restarts = None, record = false, move_out_of_obstacle = false, preset = "basepose",
    threads = None, progress = None
), text_signature = "(robot, targets, q0=None, *, costmap=None, free=(), free_frame='world', weights=None, gain=None, dt=1.0, joint_limit_gain=None, tol=1e-05, max_iterations=500, max_restarts=None, record=False, move_out_of_obstacle=False, preset='basepose', threads=None, progress=None)")]
#[allow(clippy::too_many_arguments)]
pub fn solve_many(
    py: Python<'_>,
    robot: &PyRobot,
    targets: &Bound<'_, PyAny>,
    q0: Option<&Bound<'_, PyAny>>,
    costmap: Option<PyRef<'_, PyCostmap>>,
    free: Option<&Bound<'_, PyAny>>,
    free_frame: &str,
    weights: Option<&Bound<'_, PyAny>>,
    gain: Option<&Bound<'_, PyAny>>,
    dt: f64,
    joint_limit_gain: Option<&Bound<'_, PyAny>>,
    tol: f64,
    max_iterations: i64,
    max_restarts: Option<i64>,
    record: bool,
    move_out_of_obstacle: bool,
    preset: &str,
    threads: Option<i64>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<PyBatchSolution> {
    let progress = progress_reporter(progress)?;
    let threads = threads.map(|n| non_negative::<usize>(n, "threads")).transpose()?;
    let keywords = SolveKeywords {
        free: axis_names(free)?,
        free_frame,
        weights,
        gain,
        dt,
        joint_limit_gain,
        tol,
        max_iterations,
        max_restarts,
        record,
        move_out_of_obstacle,
        preset,
    };
    let robot = robot.inner.as_ref();
    let options = keywords.options(robot)?;
    let (axes, axes_frame) = parse_free(&keywords.free, keywords.free_frame)?;
    let tasks = target_frames(targets)?
        .into_iter()
        .enumerate()
        .map(|(i, frame)| {
            Task::new(frame)
                .and_then(|task| task.with_free(&axes, axes_frame))
                .map_err(|err| in_batch(i, err))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let given_starts = batch_starts(robot, q0, tasks.len())?;
    let costmap = costmap.map(|c| Arc::clone(&c.inner));
    let done = std::sync::atomic::AtomicUsize::new(0);
    let total = tasks.len();
    let results = py.detach(|| {
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| {
                guarded(|| {
                    let solver = solver_for(robot, options, costmap.as_deref())?;
                    let starts = match (given_starts, costmap.as_deref()) {
                        (Some(starts), _) => starts,
                        (None, map) => tasks
                            .iter()
                            .map(|task| start_for(robot, map, task, None))
                            .collect::<basepose::Result<Vec<_>>>()?,
                    };
                    solver.solve_many(&tasks, &starts, threads, Some(&done))
                })
            });
            if let Some(progress) = &progress {
                report_progress(progress, &done, total, &worker);
            }
            worker.join().unwrap_or_else(|_| {
                Err(raise(
                    "BaseposeError",
                    "internal error: a solver thread panicked".to_string(),
                ))
            })
        })
    })?;
    let mut solutions = Vec::with_capacity(results.len());
    for (i, result) in results.into_iter().enumerate() {
        match result {
            Ok(solution) => solutions.push(solution),
            Err(err) => return Err(in_batch(i, err)),
        }
    }
    Ok(PyBatchSolution {
        solutions,
        dof: robot.dof(),
        base: robot.base(),
        recorded: record,
    })
}

/// Task `i`'s error in a batch, named by its index.
fn in_batch(i: usize, err: basepose::Error) -> PyErr {
    raise(crate::errors::class_name(&err), format!("targets[{i}]: {err}"))
}

/// How a batch reports progress: a line on stderr, or a callable `f(done, total)`.
enum Progress {
    Print,
    Callback(Py<PyAny>),
}

fn progress_reporter(progress: Option<Bound<'_, PyAny>>) -> PyResult<Option<Progress>> {
    let Some(progress) = progress else {
        return Ok(None);
    };
    if let Ok(flag) = progress.extract::<bool>() {
        return Ok(flag.then_some(Progress::Print));
    }
    if progress.is_callable() {
        return Ok(Some(Progress::Callback(progress.unbind())));
    }
    Err(raise(
        "InputError",
        format!(
            "progress must be True, False, None or a callable f(done, total), got {}",
            progress.get_type().name()?
        ),
    ))
}

impl Progress {
    fn report(&self, py: Python<'_>, done: usize, total: usize) -> PyResult<()> {
        match self {
            Progress::Print => {
                let end = if done == total { "\n" } else { "" };
                let line = format!("\rsolve_many: {done}/{total} solved{end}");
                py.import("sys")?
                    .getattr("stderr")?
                    .call_method1("write", (line,))?;
                Ok(())
            }
            Progress::Callback(callback) => callback.call1(py, (done, total)).map(|_| ()),
        }
    }
}

/// Reports `(done, total)` about every 0.2 s while the batch runs, and once at the end.
fn report_progress<T>(
    progress: &Progress,
    done: &std::sync::atomic::AtomicUsize,
    total: usize,
    worker: &std::thread::ScopedJoinHandle<'_, T>,
) {
    let mut reported = usize::MAX;
    loop {
        let finished = worker.is_finished();
        let now = done.load(std::sync::atomic::Ordering::Relaxed);
        if now != reported {
            reported = now;
            // A callback that raises is reported by Python as unraisable; it must not stop the batch.
            Python::attach(|py| {
                if let Err(e) = progress.report(py, now, total) {
                    e.write_unraisable(py, None);
                }
            });
        }
        if finished {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(200));
    }
}

/// For benches/python_overhead.py: the median time (s) of one Rust solve of ``target`` from
/// ``q0`` with default options, timed in Rust over batches of 100 solves (``repeats`` rounded up
/// to whole batches, at least one), so that the Python call's own cost can be told apart from
/// the solve's.
#[pyfunction]
#[pyo3(name = "_time_solve")]
pub fn time_solve(
    py: Python<'_>,
    robot: &PyRobot,
    target: &Bound<'_, PyAny>,
    q0: &Bound<'_, PyAny>,
    repeats: usize,
) -> PyResult<f64> {
    let robot = robot.inner.as_ref();
    let task = free_task(target_frame(target)?, &[], "world")?;
    let q0 = finite_vector(q0, "q0", robot.dof())?;
    py.detach(|| {
        guarded(|| {
            let solver = basepose::Solver::new(robot, SolverOptions::default())?;
            let batch = 100;
            let mut samples: Vec<f64> = (0..repeats.div_ceil(batch).max(1))
                .map(|_| {
                    let start = std::time::Instant::now();
                    for _ in 0..batch {
                        std::hint::black_box(solver.solve(&task, &q0).map(|s| s.iterations).unwrap_or(0));
                    }
                    start.elapsed().as_secs_f64() / batch as f64
                })
                .collect();
            samples.sort_by(f64::total_cmp);
            Ok(samples[samples.len() / 2])
        })
    })
}
