//! `basepose.solve` and `basepose.Solution`.

use basepose::{AxesFrame, Frame, JointLimitGain, SolverOptions, Status, Task, TaskAxis};
use nalgebra::{DVector, Matrix3, Vector3};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{finite_vector, float_array, vector, vector_to_py};
use crate::errors::{guarded, raise};
use crate::robot::PyRobot;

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

    /// The base pose ``[x, y, theta]`` (the first three entries of ``q``).
    #[getter]
    fn base_pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, &self.inner.q.as_slice()[..3.min(self.inner.q.len())])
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
            format!("target must be a (4, 4) pose, got shape {:?}", array.shape),
        ));
    }
    let m = |i: usize, j: usize| array.data[4 * i + j];
    if let Some(index) = array.data.iter().position(|v| !v.is_finite()) {
        return Err(raise(
            "InputError",
            format!(
                "target[{}, {}] is {}, but must be finite",
                index / 4,
                index % 4,
                array.data[index]
            ),
        ));
    }
    let last_row = [m(3, 0), m(3, 1), m(3, 2), m(3, 3)];
    if (0..4).any(|j| (last_row[j] - if j == 3 { 1.0 } else { 0.0 }).abs() > 1e-9) {
        return Err(raise(
            "InputError",
            format!("target's last row must be [0, 0, 0, 1], got {last_row:?}"),
        ));
    }
    Ok(Frame {
        rotation: Matrix3::from_fn(m),
        translation: Vector3::new(m(0, 3), m(1, 3), m(2, 3)),
    })
}

fn parse_free(free: Vec<String>, frame: &str) -> PyResult<(Vec<TaskAxis>, AxesFrame)> {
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

/// A scalar for every element, or one value per element.
fn scalar_or_vector(value: &Bound<'_, PyAny>, what: &str, len: usize) -> PyResult<Vec<f64>> {
    if let Ok(scalar) = value.extract::<f64>() {
        return Ok(vec![scalar; len]);
    }
    vector(value, what, len)
}

/// The options shared by `solve` and `solve_many`, converted before any Rust work starts.
pub struct SolveArguments {
    pub task: Task,
    pub options: SolverOptions,
}

#[allow(clippy::too_many_arguments)]
pub fn solve_arguments(
    robot: &basepose::Robot,
    target: &Bound<'_, PyAny>,
    free: Vec<String>,
    free_frame: &str,
    weights: Option<&Bound<'_, PyAny>>,
    gain: &Bound<'_, PyAny>,
    dt: f64,
    joint_limit_gain: &Bound<'_, PyAny>,
    tol: f64,
    max_iterations: usize,
    max_restarts: Option<usize>,
    record: bool,
    move_out_of_obstacle: bool,
    preset: &str,
) -> PyResult<SolveArguments> {
    let (axes, frame) = parse_free(free, free_frame)?;
    let target = target_frame(target)?;
    let task = guarded(|| basepose::Task::new(target)?.with_free(&axes, frame))?;
    let gain = scalar_or_vector(gain, "gain", 6)?;
    let joint_limit_gain = match joint_limit_gain.extract::<f64>() {
        Ok(k) => JointLimitGain::Uniform(k),
        Err(_) => JointLimitGain::PerDof(vector(joint_limit_gain, "joint_limit_gain", robot.dof())?),
    };
    let base = match preset {
        "basepose" => SolverOptions::default(),
        "paper" => SolverOptions::paper(),
        other => {
            return Err(raise(
                "InputError",
                format!("preset must be one of 'basepose', 'paper'; got {other:?}"),
            ))
        }
    };
    let options = SolverOptions {
        weights: weights
            .map(|w| finite_vector(w, "weights", robot.dof()))
            .transpose()?,
        gain: [gain[0], gain[1], gain[2], gain[3], gain[4], gain[5]],
        dt,
        joint_limit_gain,
        tolerance: tol,
        max_iterations,
        max_restarts: max_restarts.unwrap_or(base.max_restarts),
        record,
        move_out_of_obstacle,
        ..base
    };
    Ok(SolveArguments { task, options })
}

/// Solves the whole-body IK for ``target`` and returns a :class:`Solution`.
#[pyfunction]
#[pyo3(signature = (
    robot, target, q0 = None, *, free = Vec::new(), free_frame = "world", weights = None,
    gain = None, dt = 1.0, joint_limit_gain = None, tol = 1e-5, max_iterations = 500,
    max_restarts = None, record = false, move_out_of_obstacle = false, preset = "basepose"
), text_signature = "(robot, target, q0=None, *, free=(), free_frame='world', weights=None, gain=None, dt=1.0, joint_limit_gain=None, tol=1e-05, max_iterations=500, max_restarts=None, record=False, move_out_of_obstacle=False, preset='basepose')")]
#[allow(clippy::too_many_arguments)]
pub fn solve(
    py: Python<'_>,
    robot: &PyRobot,
    target: &Bound<'_, PyAny>,
    q0: Option<&Bound<'_, PyAny>>,
    free: Vec<String>,
    free_frame: &str,
    weights: Option<&Bound<'_, PyAny>>,
    gain: Option<&Bound<'_, PyAny>>,
    dt: f64,
    joint_limit_gain: Option<&Bound<'_, PyAny>>,
    tol: f64,
    max_iterations: usize,
    max_restarts: Option<usize>,
    record: bool,
    move_out_of_obstacle: bool,
    preset: &str,
) -> PyResult<PySolution> {
    let robot_ref = robot.inner.as_ref();
    let one = 1.0f64.into_pyobject(py)?.into_any();
    let default_limit_gain = basepose::DEFAULT_JOINT_LIMIT_GAIN.into_pyobject(py)?.into_any();
    let arguments = solve_arguments(
        robot_ref,
        target,
        free,
        free_frame,
        weights,
        gain.unwrap_or(&one),
        dt,
        joint_limit_gain.unwrap_or(&default_limit_gain),
        tol,
        max_iterations,
        max_restarts,
        record,
        move_out_of_obstacle,
        preset,
    )?;
    let q0 = match q0 {
        Some(q0) => DVector::from_vec(finite_vector(q0, "q0", robot_ref.dof())?),
        None => robot_ref.mid_configuration(),
    };
    let solution = py.detach(|| {
        guarded(|| {
            let solver = basepose::Solver::new(robot_ref, arguments.options)?;
            solver.solve(&arguments.task, q0.as_slice())
        })
    })?;
    Ok(PySolution {
        inner: solution,
        recorded: record,
    })
}
