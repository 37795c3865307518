//! `basepose.Solution` and `basepose.BatchSolution`: the results of a solve and of a batch.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::convert::vector_to_py;

/// The result of ``solve``: the configuration, whether it passed the final check, why not, and
/// what the solve cost.
#[pyclass(frozen, module = "basepose", name = "Solution")]
#[derive(Debug)]
pub struct PySolution {
    pub inner: basepose::Solution,
}

#[pymethods]
impl PySolution {
    /// The best configuration: the converged one, or the one with the smallest error, in
    /// ``Robot.joint_names`` order; with a planar base ``base_theta`` is wrapped into (-pi, pi].
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.q.as_slice())
    }

    /// The base pose ``[x, y, theta]`` (m, m, rad; theta in (-pi, pi]), the first three entries
    /// of ``q``; None for a robot loaded with ``base="fixed"``.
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

    /// How the solve ended: ``"converged"``, or why not: ``"max_iterations"`` (still improving
    /// when the budget ran out), ``"out_of_reach"`` (the target's height is beyond the tip from
    /// any base pose), ``"base_blocked"`` (the costmap stopped the base), ``"joint_limits"``
    /// (joints held at their limits), ``"stalled"`` (a local minimum), ``"outside_limits"`` or
    /// ``"base_not_free"`` (the best configuration failed the final check).
    #[getter]
    fn status(&self) -> &'static str {
        self.inner.status.name()
    }

    /// ``status`` in a sentence, for people.
    #[getter]
    fn message(&self) -> &'static str {
        self.inner.status.description()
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

    /// Norm of the constrained position error at ``q`` (m).
    #[getter]
    fn position_error(&self) -> f64 {
        self.inner.position_error
    }

    /// Norm of the constrained rotation error at ``q`` (rad).
    #[getter]
    fn rotation_error(&self) -> f64 {
        self.inner.rotation_error
    }

    /// The joint-limit cost H of the paper's eq. (7) with k_i = 1 at ``q``: 0 with every bounded
    /// joint at mid-range, 0.25 per joint at a limit.
    #[getter]
    fn joint_limit_cost(&self) -> f64 {
        self.inner.cost
    }

    /// With ``SolverOptions(record=True)``: a dict of arrays ``error`` (k,), ``joint_limit_cost``
    /// (k,), ``q`` (k, dof) and ``attempt`` (k,), one row per iteration (before its step);
    /// otherwise None.
    #[getter]
    fn trace<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, pyo3::types::PyDict>>> {
        let rows = &self.inner.trace;
        if rows.is_empty() {
            return Ok(None);
        }
        let dof = self.inner.q.len();
        let dict = pyo3::types::PyDict::new(py);
        let error: Vec<f64> = rows.iter().map(|r| r.error).collect();
        let cost: Vec<f64> = rows.iter().map(|r| r.cost).collect();
        let attempt: Vec<i64> = rows.iter().map(|r| r.attempt as i64).collect();
        let q = Array2::from_shape_fn((rows.len(), dof), |(i, j)| rows[i].q[j]);
        dict.set_item("error", PyArray1::from_vec(py, error))?;
        dict.set_item("joint_limit_cost", PyArray1::from_vec(py, cost))?;
        dict.set_item("q", q.into_pyarray(py))?;
        dict.set_item("attempt", PyArray1::from_vec(py, attempt))?;
        Ok(Some(dict))
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "Solution(converged={}, status={:?}, iterations={}, restarts={}, position_error={:.3e}, rotation_error={:.3e}, joint_limit_cost={:.4})",
            if s.converged { "True" } else { "False" },
            s.status.name(),
            s.iterations,
            s.restarts,
            s.position_error,
            s.rotation_error,
            s.cost
        )
    }
}

/// The results of ``solve_many`` as arrays, one row per target; ``batch[i]`` is the
#[derive(Debug)]
/// ``Solution`` of target i.
#[pyclass(frozen, module = "basepose", name = "BatchSolution")]
pub struct PyBatchSolution {
    pub solutions: Vec<basepose::Solution>,
    pub dof: usize,
    pub base: basepose::Base,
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
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        Array2::from_shape_fn((self.solutions.len(), self.dof), |(i, j)| self.solutions[i].q[j])
            .into_pyarray(py)
    }

    /// Base poses ``[x, y, theta]``, (N, 3); None for a robot loaded with ``base="fixed"``.
    #[getter]
    fn base_pose<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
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
    fn joint_limit_cost<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.cost)
    }

    /// How each solve ended (see ``Solution.status``), one name per target.
    #[getter]
    fn status(&self) -> Vec<&'static str> {
        self.solutions.iter().map(|s| s.status.name()).collect()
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
