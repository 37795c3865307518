//! `basepose.Solution` and `basepose.BatchSolution`: the results of a solve and of a batch.

use basepose::{Base, Solution, Status, TraceRow};
use nalgebra::DVector;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::convert::{float_array, repr, shape_text, typed_array, vector_to_py};
use crate::errors::input_error;

/// How `Base` is named in Python (`Robot.base`).
fn base_name(base: Base) -> &'static str {
    basepose::Named::name(base)
}

fn base_from_name(name: &str) -> PyResult<Base> {
    crate::convert::named(name, "base")
}

/// A named per-solution column: its name and how to read it from a solution.
type Field<T> = (&'static str, fn(&Solution) -> T);

/// The columns that solutions pickle as: numpy arrays with one row per solution (``q`` (N, dof),
/// the flags, counts and errors (N,), ``status`` as indices into ``status_names``,
/// ``min_distance``, ``obstacle_distance`` and ``self_distance`` with NaN where there is none),
/// ``closest_pair``, ``obstacle_pair`` and ``self_pair`` as lists of name pairs or None,
/// ``target_obstacle`` as a list of ``(name, depth)`` or None, and the recorded traces concatenated, with ``trace_length`` rows per solution.
fn to_columns<'py>(py: Python<'py>, solutions: &[Solution], dof: usize) -> PyResult<Bound<'py, PyDict>> {
    let columns = PyDict::new(py);
    let n = solutions.len();
    let q = Array2::from_shape_fn((n, dof), |(i, j)| solutions[i].q[j]);
    columns.set_item("q", q.into_pyarray(py))?;
    let flags: Vec<bool> = solutions.iter().map(|s| s.converged).collect();
    columns.set_item("converged", PyArray1::from_vec(py, flags))?;
    let names: Vec<&str> = Status::ALL.iter().map(|s| s.name()).collect();
    columns.set_item("status_names", PyTuple::new(py, names)?)?;
    let codes: Vec<u8> = solutions
        .iter()
        .map(|s| Status::ALL.iter().position(|&a| a == s.status).unwrap_or(0) as u8)
        .collect();
    columns.set_item("status", PyArray1::from_vec(py, codes))?;
    let counts: [Field<usize>; 6] = [
        ("iterations", |s| s.iterations),
        ("restarts", |s| s.restarts),
        ("damped_iterations", |s| s.damped_iterations),
        ("truncated_iterations", |s| s.truncated_iterations),
        ("costmap_queries", |s| s.costmap_queries),
        ("collision_queries", |s| s.collision_queries),
    ];
    for (name, value) in counts {
        let values: Vec<i64> = solutions.iter().map(|s| value(s) as i64).collect();
        columns.set_item(name, PyArray1::from_vec(py, values))?;
    }
    let reals: [Field<f64>; 6] = [
        ("position_error", |s| s.position_error),
        ("rotation_error", |s| s.rotation_error),
        ("joint_limit_cost", |s| s.joint_limit_cost),
        ("min_distance", |s| s.min_distance.unwrap_or(f64::NAN)),
        ("obstacle_distance", |s| {
            s.nearest_obstacle.as_ref().map_or(f64::NAN, |n| n.0)
        }),
        ("self_distance", |s| {
            s.nearest_self.as_ref().map_or(f64::NAN, |n| n.0)
        }),
    ];
    for (name, value) in reals {
        let values: Vec<f64> = solutions.iter().map(value).collect();
        columns.set_item(name, PyArray1::from_vec(py, values))?;
    }
    let pairs: [Field<Option<(String, String)>>; 3] = [
        ("closest_pair", |s| s.closest_pair.clone()),
        ("obstacle_pair", |s| {
            s.nearest_obstacle.as_ref().map(|n| n.1.clone())
        }),
        ("self_pair", |s| s.nearest_self.as_ref().map(|n| n.1.clone())),
    ];
    for (name, value) in pairs {
        let values: Vec<Option<(String, String)>> = solutions.iter().map(value).collect();
        columns.set_item(name, pyo3::types::PyList::new(py, values)?)?;
    }
    let inside: Vec<Option<(String, f64)>> = solutions.iter().map(|s| s.target_obstacle.clone()).collect();
    columns.set_item("target_obstacle", pyo3::types::PyList::new(py, inside)?)?;
    let lengths: Vec<i64> = solutions.iter().map(|s| s.trace.len() as i64).collect();
    columns.set_item("trace_length", PyArray1::from_vec(py, lengths))?;
    let rows: Vec<&TraceRow> = solutions.iter().flat_map(|s| &s.trace).collect();
    let attempts: Vec<i64> = rows.iter().map(|r| r.attempt as i64).collect();
    let errors: Vec<f64> = rows.iter().map(|r| r.error).collect();
    let costs: Vec<f64> = rows.iter().map(|r| r.joint_limit_cost).collect();
    let trace_q = Array2::from_shape_fn((rows.len(), dof), |(i, j)| rows[i].q[j]);
    columns.set_item("trace_attempt", PyArray1::from_vec(py, attempts))?;
    columns.set_item("trace_error", PyArray1::from_vec(py, errors))?;
    columns.set_item("trace_joint_limit_cost", PyArray1::from_vec(py, costs))?;
    columns.set_item("trace_q", trace_q.into_pyarray(py))?;
    columns.set_item("base_tolerance", crate::tolerance::to_column(py, solutions, dof)?)?;
    let paths: Vec<i64> = solutions
        .iter()
        .map(|s| s.approach_path.as_ref().map_or(0, |p| p.len() as i64))
        .collect();
    columns.set_item("approach_length", PyArray1::from_vec(py, paths))?;
    let path_rows: Vec<&DVector<f64>> = solutions
        .iter()
        .flat_map(|s| s.approach_path.iter().flatten())
        .collect();
    let path_q = Array2::from_shape_fn((path_rows.len(), dof), |(i, j)| path_rows[i][j]);
    columns.set_item("approach_q", path_q.into_pyarray(py))?;
    Ok(columns)
}

/// An approach path as a (K, dof) array.
pub fn path_to_py<'py>(
    py: Python<'py>,
    path: Option<&[DVector<f64>]>,
    dof: usize,
) -> Option<Bound<'py, PyArray2<f64>>> {
    path.map(|rows| Array2::from_shape_fn((rows.len(), dof), |(i, j)| rows[i][j]).into_pyarray(py))
}

/// One column of `to_columns`' dict, an `InputError` naming it when it is missing.
fn column<'py>(columns: &Bound<'py, PyDict>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    columns
        .get_item(name)?
        .ok_or_else(|| input_error(format!("solution columns lack {name:?}")))
}

/// Checks that column `name` has the shape `expected`.
fn expect_shape(name: &str, shape: &[usize], expected: &[usize]) -> PyResult<()> {
    if shape == expected {
        Ok(())
    } else {
        Err(input_error(format!(
            "solution column {name:?} has shape {}, expected {}",
            shape_text(shape),
            shape_text(expected)
        )))
    }
}

fn float_column(columns: &Bound<'_, PyDict>, name: &str, expected: &[usize]) -> PyResult<Vec<f64>> {
    let array = float_array(&column(columns, name)?, name)?;
    expect_shape(name, &array.shape, expected)?;
    Ok(array.data)
}

fn count_column(columns: &Bound<'_, PyDict>, name: &str, n: usize) -> PyResult<Vec<usize>> {
    let (shape, values) = typed_array::<i64>(&column(columns, name)?, name, "int64", "iu")?;
    expect_shape(name, &shape, &[n])?;
    values
        .iter()
        .map(|&v| {
            usize::try_from(v)
                .map_err(|_| input_error(format!("solution column {name:?} holds {v}, but counts are >= 0")))
        })
        .collect()
}

/// A column of pairs (`closest_pair`, ...): `n` pairs of names or None.
fn pair_column(columns: &Bound<'_, PyDict>, name: &str, n: usize) -> PyResult<Vec<Option<(String, String)>>> {
    let pairs: Vec<Option<(String, String)>> = column(columns, name)?.extract().map_err(|_| {
        input_error(format!(
            "solution column {name:?} must be a list of (str, str) pairs or None"
        ))
    })?;
    if pairs.len() != n {
        return Err(input_error(format!(
            "solution column {name:?} has {} rows, expected {n}",
            pairs.len()
        )));
    }
    Ok(pairs)
}

/// A distance and its pair, from their columns' row (NaN with None: none).
fn nearest(distance: f64, pair: &Option<(String, String)>) -> Option<(f64, (String, String))> {
    pair.clone()
        .filter(|_| !distance.is_nan())
        .map(|pair| (distance, pair))
}

/// The solutions of `to_columns`' dict (what unpickling reads back).
fn from_columns(columns: &Bound<'_, PyAny>, dof: usize, base: Base) -> PyResult<Vec<Solution>> {
    let columns = columns
        .cast::<PyDict>()
        .map_err(|_| input_error(format!("solution columns must be a dict, got {}", repr(columns))))?;
    let (shape, converged) = typed_array::<bool>(&column(columns, "converged")?, "converged", "bool", "b")?;
    let [n] = shape[..] else {
        return Err(input_error(format!(
            "solution column \"converged\" must be 1-D, got shape {}",
            shape_text(&shape)
        )));
    };
    let q = float_column(columns, "q", &[n, dof])?;
    let names: Vec<String> = column(columns, "status_names")?
        .extract()
        .map_err(|_| input_error("solution column \"status_names\" must be a sequence of str".to_string()))?;
    let table = names
        .iter()
        .map(|name| {
            Status::ALL
                .into_iter()
                .find(|s| s.name() == name)
                .ok_or_else(|| input_error(format!("unknown solution status {name:?}")))
        })
        .collect::<PyResult<Vec<Status>>>()?;
    let (shape, codes) = typed_array::<u8>(&column(columns, "status")?, "status", "uint8", "u")?;
    expect_shape("status", &shape, &[n])?;
    let status = codes
        .iter()
        .map(|&c| {
            table
                .get(usize::from(c))
                .copied()
                .ok_or_else(|| input_error(format!("solution status index {c} is not in status_names")))
        })
        .collect::<PyResult<Vec<Status>>>()?;
    let inside: Vec<Option<(String, f64)>> = column(columns, "target_obstacle")?.extract().map_err(|_| {
        input_error("solution column \"target_obstacle\" must be a list of (str, float) or None".to_string())
    })?;
    expect_shape("target_obstacle", &[inside.len()], &[n])?;
    let iterations = count_column(columns, "iterations", n)?;
    let restarts = count_column(columns, "restarts", n)?;
    let damped = count_column(columns, "damped_iterations", n)?;
    let truncated = count_column(columns, "truncated_iterations", n)?;
    let queries = count_column(columns, "costmap_queries", n)?;
    let position_error = float_column(columns, "position_error", &[n])?;
    let rotation_error = float_column(columns, "rotation_error", &[n])?;
    let cost = float_column(columns, "joint_limit_cost", &[n])?;
    let collision_queries = count_column(columns, "collision_queries", n)?;
    let min_distance = float_column(columns, "min_distance", &[n])?;
    let closest_pair = pair_column(columns, "closest_pair", n)?;
    let obstacle_distance = float_column(columns, "obstacle_distance", &[n])?;
    let obstacle_pair = pair_column(columns, "obstacle_pair", n)?;
    let self_distance = float_column(columns, "self_distance", &[n])?;
    let self_pair = pair_column(columns, "self_pair", n)?;
    for (distances, pairs, names) in [
        (&min_distance, &closest_pair, ("min_distance", "closest_pair")),
        (
            &obstacle_distance,
            &obstacle_pair,
            ("obstacle_distance", "obstacle_pair"),
        ),
        (&self_distance, &self_pair, ("self_distance", "self_pair")),
    ] {
        if let Some(i) = (0..n).find(|&i| distances[i].is_nan() != pairs[i].is_none()) {
            return Err(input_error(format!(
                "solution columns {:?} and {:?} disagree in row {i}: a distance needs its pair (NaN with None)",
                names.0, names.1
            )));
        }
    }
    // What a solve can return: finite numbers, and `converged` exactly when the status says so
    // (a forged pickle must not make a converged row of NaN).
    for i in 0..n {
        let row_q = &q[i * dof..(i + 1) * dof];
        let bad = |what: String| Err(input_error(format!("solution columns, row {i}: {what}")));
        if converged[i] != (status[i] == Status::Converged) {
            return bad(format!(
                "\"converged\" is {} but the status is {:?}",
                if converged[i] { "True" } else { "False" },
                status[i].name()
            ));
        }
        if let Some(k) = row_q.iter().position(|v| !v.is_finite()) {
            return bad(format!("q[{k}] is {}, not a finite number", row_q[k]));
        }
        for (name, value) in [
            ("position_error", position_error[i]),
            ("rotation_error", rotation_error[i]),
            ("joint_limit_cost", cost[i]),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return bad(format!("{name} is {value}, not a finite number >= 0"));
            }
        }
        for (name, value) in [
            ("min_distance", min_distance[i]),
            ("obstacle_distance", obstacle_distance[i]),
            ("self_distance", self_distance[i]),
        ] {
            if value.is_infinite() {
                return bad(format!("{name} is {value}"));
            }
        }
    }
    let lengths = count_column(columns, "trace_length", n)?;
    let rows: usize = lengths.iter().sum();
    let attempts = count_column(columns, "trace_attempt", rows)?;
    let trace_error = float_column(columns, "trace_error", &[rows])?;
    let trace_cost = float_column(columns, "trace_joint_limit_cost", &[rows])?;
    let trace_q = float_column(columns, "trace_q", &[rows, dof])?;
    let mut checks = crate::tolerance::from_column(columns, n, dof)?;
    let path_lengths = count_column(columns, "approach_length", n)?;
    let path_rows: usize = path_lengths.iter().sum();
    let path_q = float_column(columns, "approach_q", &[path_rows, dof])?;
    if let Some(k) = path_q.iter().position(|v| !v.is_finite()) {
        return Err(input_error(format!(
            "solution column \"approach_q\" holds {} in row {}, not a finite number",
            path_q[k],
            k / dof.max(1)
        )));
    }
    let mut path_row = 0;
    let mut row = 0;
    let solutions = (0..n)
        .map(|i| {
            let trace = (row..row + lengths[i])
                .map(|r| TraceRow {
                    attempt: attempts[r],
                    error: trace_error[r],
                    joint_limit_cost: trace_cost[r],
                    q: DVector::from_column_slice(&trace_q[r * dof..(r + 1) * dof]),
                })
                .collect();
            row += lengths[i];
            let approach_path = (path_lengths[i] > 0).then(|| {
                (path_row..path_row + path_lengths[i])
                    .map(|r| DVector::from_column_slice(&path_q[r * dof..(r + 1) * dof]))
                    .collect()
            });
            path_row += path_lengths[i];
            Solution {
                q: DVector::from_column_slice(&q[i * dof..(i + 1) * dof]),
                base,
                converged: converged[i],
                status: status[i],
                iterations: iterations[i],
                restarts: restarts[i],
                damped_iterations: damped[i],
                truncated_iterations: truncated[i],
                costmap_queries: queries[i],
                position_error: position_error[i],
                rotation_error: rotation_error[i],
                joint_limit_cost: cost[i],
                min_distance: (!min_distance[i].is_nan()).then_some(min_distance[i]),
                closest_pair: closest_pair[i].clone(),
                nearest_obstacle: nearest(obstacle_distance[i], &obstacle_pair[i]),
                nearest_self: nearest(self_distance[i], &self_pair[i]),
                target_obstacle: inside[i].clone(),
                collision_queries: collision_queries[i],
                trace,
                base_tolerance: checks[i].take(),
                approach_path,
            }
        })
        .collect();
    Ok(solutions)
}

/// `(constructor, (dof, base, columns))`: how solutions pickle.
fn reduce<'py>(
    class: &Bound<'py, pyo3::types::PyType>,
    solutions: &[Solution],
    dof: usize,
    base: Base,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
    let py = class.py();
    let columns = to_columns(py, solutions, dof)?;
    let args = PyTuple::new(
        py,
        [
            dof.into_pyobject(py)?.into_any(),
            base_name(base).into_pyobject(py)?.into_any(),
            columns.into_any(),
        ],
    )?;
    Ok((class.getattr("_from_columns")?, args))
}

/// The result of ``solve``: the configuration, whether it passed the final check, why not, and
/// what the solve cost.
#[pyclass(frozen, module = "basepose", name = "Solution")]
#[derive(Debug)]
pub struct PySolution {
    pub inner: Solution,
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

    /// With ``approach=`` and converged: the whole-body configurations of the straight approach,
    /// (K, dof), from the pre-grasp pose (first row) to the grasp (last row, equal to ``q``), the
    /// same base pose in every row. The tip stays on the segment between the two poses (within
    /// 1e-4 m, and the target's orientation within 1e-3 rad, free axes left free), no joint
    /// moves more than 0.05 rad (prismatic: 0.02 m) from one row to the next, the rows are at
    /// most 0.01 m apart along the segment, every joint is within its limits and, with a scene,
    /// every row is clear by the verdict ``q`` passes. One row for a zero approach. None without
    /// ``approach=`` or when the solve did not converge.
    #[getter]
    fn approach_path<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        path_to_py(py, self.inner.approach_path.as_deref(), self.inner.q.len())
    }

    /// True only after the final check: the error meets the tolerance, every joint is within
    /// its limits, the base is free on the costmap and, with a scene, no checked pair is closer
    /// than ``SolverOptions.collision_margin`` (two links of the robot: touching).
    #[getter]
    fn converged(&self) -> bool {
        self.inner.converged
    }

    /// How the solve ended: ``"converged"``, or why not: ``"max_iterations"`` (still improving
    /// when the budget ran out), ``"out_of_reach"`` (the target's height is beyond the tip from
    /// any base pose), ``"base_blocked"`` (the costmap stopped the base), ``"joint_limits"``
    /// (joints held at their limits), ``"stalled"`` (a local minimum), ``"collision_blocked"``
    /// (obstacles of the scene or the robot's own links held the step back), ``"outside_limits"``,
    /// ``"base_not_free"`` or ``"in_collision"`` (the best configuration failed the final check:
    /// a joint beyond a limit, the base in an obstacle, a pair closer than the collision margin);
    /// ``"time_limit"`` (``SolverOptions.time_limit`` ran out: the best attempt so far);
    /// ``"base_tolerance"`` (with ``base_tolerance``: the pose is reached, but the arm alone does
    /// not reach it from every sample pose of the box, see ``base_tolerance_status``);
    /// ``"approach_blocked"`` (with ``approach=``: the target is reached, but no straight
    /// approach to it was found; ``q`` is the plain answer);
    /// ``"target_in_obstacle"`` (with a scene, the target's position lies inside an obstacle's
    /// solid, deeper than the collision margin: nothing was solved, ``q`` is the start, and
    /// ``target_obstacle`` names the obstacle); in a
    /// ``solve_many`` batch also ``"no_free_start"`` (no start was free: nothing was solved,
    /// ``q`` is where the solve would have started).
    #[getter]
    fn status(&self) -> &'static str {
        self.inner.status.name()
    }

    /// ``status`` in a sentence, for people (with ``"target_in_obstacle"``, naming the obstacle).
    #[getter]
    fn message(&self) -> String {
        match &self.inner.target_obstacle {
            Some((name, depth)) => format!(
                "the target's position lies {depth:.3} m inside the obstacle {name:?}: no collision-free pose reaches it (nothing was solved)"
            ),
            None => self.inner.status.description().to_string(),
        }
    }

    /// With ``status == "target_in_obstacle"``: the obstacle whose solid holds the target's
    /// position and how deep (m; at least ``SolverOptions.collision_margin``), ``(name, depth)``;
    /// None otherwise.
    #[getter]
    fn target_obstacle(&self) -> Option<(String, f64)> {
        self.inner.target_obstacle.clone()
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

    /// With a scene: the smallest signed distance (m) over the checked pairs at ``q`` (links
    /// against obstacles, and links against each other with ``SolverOptions.self_collision``,
    /// but for ``Robot.constant_collision_pairs``, whose distance no configuration changes),
    /// negative for a penetration; None without a scene, or when nothing is checked.
    #[getter]
    fn min_distance(&self) -> Option<f64> {
        self.inner.min_distance
    }

    /// The pair at ``min_distance``: ``(link, obstacle)`` or ``(link, link)``; None when
    /// ``min_distance`` is None.
    #[getter]
    fn closest_pair(&self) -> Option<(String, String)> {
        self.inner.closest_pair.clone()
    }

    /// With a scene: the distance (m) from the nearest obstacle to the nearest link at ``q``
    /// (negative for a penetration); None without a scene or for an empty one. The clearance to
    /// the furniture, apart from the robot's own pairs.
    #[getter]
    fn obstacle_distance(&self) -> Option<f64> {
        self.inner.nearest_obstacle.as_ref().map(|n| n.0)
    }

    /// The pair at ``obstacle_distance``: ``(link, obstacle)``; None when it is None.
    #[getter]
    fn obstacle_pair(&self) -> Option<(String, String)> {
        self.inner.nearest_obstacle.as_ref().map(|n| n.1.clone())
    }

    /// With a scene and ``SolverOptions.self_collision``: the distance (m) between the nearest
    /// two checked links of the robot at ``q``; None otherwise.
    #[getter]
    fn self_distance(&self) -> Option<f64> {
        self.inner.nearest_self.as_ref().map(|n| n.0)
    }

    /// The pair at ``self_distance``: ``(link, link)``; None when it is None.
    #[getter]
    fn self_pair(&self) -> Option<(String, String)> {
        self.inner.nearest_self.as_ref().map(|n| n.1.clone())
    }

    /// Collision queries the solve made, each of the whole robot at one configuration, the final
    /// check included (0 without a scene).
    #[getter]
    fn collision_queries(&self) -> usize {
        self.inner.collision_queries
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
        self.inner.joint_limit_cost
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
        let joint_limit_cost: Vec<f64> = rows.iter().map(|r| r.joint_limit_cost).collect();
        let attempt: Vec<i64> = rows.iter().map(|r| r.attempt as i64).collect();
        let q = Array2::from_shape_fn((rows.len(), dof), |(i, j)| rows[i].q[j]);
        dict.set_item("error", PyArray1::from_vec(py, error))?;
        dict.set_item("joint_limit_cost", PyArray1::from_vec(py, joint_limit_cost))?;
        dict.set_item("q", q.into_pyarray(py))?;
        dict.set_item("attempt", PyArray1::from_vec(py, attempt))?;
        Ok(Some(dict))
    }

    /// With ``base_tolerance`` given to the solve: the arm-only answers at the sample base poses
    /// (``base_tolerance_poses``), one whole-body configuration per row (S, dof), its first three
    /// entries the sample's base pose (a sample that failed holds its solve's best
    /// configuration); None otherwise.
    #[getter]
    fn base_tolerance_q<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        crate::tolerance::answers(py, &self.inner)
    }

    /// With ``base_tolerance=(dx, dy, dtheta)`` given to the solve: the sample base poses
    /// ``[x, y, theta]`` (S, 3), in this order: 0 the base pose itself; 1-6 the face centres,
    /// offset by -dx, +dx in x, -dy, +dy in y, -dtheta, +dtheta in theta; 7-14 the corners
    /// ``(sx dx, sy dy, st dtheta)`` with the signs counting from (-, -, -) to (+, +, +), st
    /// fastest (x, y in the map frame, theta wrapped into (-pi, pi]); None otherwise.
    #[getter]
    fn base_tolerance_poses<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        crate::tolerance::sample_poses(py, &self.inner)
    }

    /// With ``base_tolerance`` given to the solve: how the arm-only solve at each sample pose
    /// ended (``"converged"`` where it passed; ``"base_not_free"`` for a pose the costmap does
    /// not allow); None otherwise.
    #[getter]
    fn base_tolerance_status(&self) -> Option<Vec<&'static str>> {
        crate::tolerance::statuses(&self.inner)
    }

    /// Rebuilds a solution from the columns it pickles as (see ``__reduce__``).
    #[staticmethod]
    fn _from_columns(dof: usize, base: &str, columns: &Bound<'_, PyAny>) -> PyResult<Self> {
        let mut solutions = from_columns(columns, dof, base_from_name(base)?)?;
        match (solutions.pop(), solutions.is_empty()) {
            (Some(inner), true) => Ok(PySolution { inner }),
            _ => Err(input_error(format!(
                "a Solution is one row of columns, got {}",
                solutions.len() + 1
            ))),
        }
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let inner = &slf.get().inner;
        reduce(
            &slf.get_type(),
            std::slice::from_ref(inner),
            inner.q.len(),
            inner.base,
        )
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
            s.joint_limit_cost
        )
    }
}

/// The results of ``solve_many`` as arrays, one row per target; ``batch[i]`` is the
/// ``Solution`` of target i.
///
/// Picklable, as numpy columns that are checked when unpickled (finite numbers, ``converged``
/// exactly where the status is ``"converged"``). As with any pickle, never unpickle data from a
/// source you do not trust: a pickle can run code.
#[derive(Debug)]
#[pyclass(frozen, module = "basepose", name = "BatchSolution")]
pub struct PyBatchSolution {
    pub solutions: Vec<Solution>,
    pub dof: usize,
    pub base: Base,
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

    /// Collision queries of each solve, (N,) int64 (0 without a scene).
    #[getter]
    fn collision_queries<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.column(py, |s| s.collision_queries as i64)
    }

    /// The smallest signed distance over the checked pairs of each solution (m), (N,); NaN
    /// where ``Solution.min_distance`` is None (no scene).
    #[getter]
    fn min_distance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.min_distance.unwrap_or(f64::NAN))
    }

    /// Each solution's ``Solution.approach_path``: a (K, dof) array or None.
    #[getter]
    fn approach_path<'py>(&self, py: Python<'py>) -> Vec<Option<Bound<'py, PyArray2<f64>>>> {
        self.solutions
            .iter()
            .map(|s| path_to_py(py, s.approach_path.as_deref(), self.dof))
            .collect()
    }

    /// The pair at each ``min_distance``, one entry per target: ``(a, b)`` or None.
    #[getter]
    fn closest_pair(&self) -> Vec<Option<(String, String)>> {
        self.solutions.iter().map(|s| s.closest_pair.clone()).collect()
    }

    /// Each solution's ``Solution.obstacle_distance`` (m), (N,); NaN where it is None.
    #[getter]
    fn obstacle_distance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.nearest_obstacle.as_ref().map_or(f64::NAN, |n| n.0))
    }

    /// Each solution's ``Solution.obstacle_pair``: ``(link, obstacle)`` or None.
    #[getter]
    fn obstacle_pair(&self) -> Vec<Option<(String, String)>> {
        self.solutions
            .iter()
            .map(|s| s.nearest_obstacle.as_ref().map(|n| n.1.clone()))
            .collect()
    }

    /// Each solution's ``Solution.self_distance`` (m), (N,); NaN where it is None.
    #[getter]
    fn self_distance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.nearest_self.as_ref().map_or(f64::NAN, |n| n.0))
    }

    /// Each solution's ``Solution.self_pair``: ``(link, link)`` or None.
    #[getter]
    fn self_pair(&self) -> Vec<Option<(String, String)>> {
        self.solutions
            .iter()
            .map(|s| s.nearest_self.as_ref().map(|n| n.1.clone()))
            .collect()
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
        self.column(py, |s| s.joint_limit_cost)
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

    /// Rebuilds a batch from the columns it pickles as (see ``__reduce__``).
    #[staticmethod]
    fn _from_columns(dof: usize, base: &str, columns: &Bound<'_, PyAny>) -> PyResult<Self> {
        let base = base_from_name(base)?;
        Ok(PyBatchSolution {
            solutions: from_columns(columns, dof, base)?,
            dof,
            base,
        })
    }

    /// The batches one after the other, as one batch (how ``basepose.distributed`` joins its
    /// chunks); they must come from the same robot (the same ``dof`` and base).
    #[staticmethod]
    fn _concat(parts: &Bound<'_, PyAny>) -> PyResult<Self> {
        let mut solutions = Vec::new();
        let mut shape: Option<(usize, Base)> = None;
        for (i, part) in parts.try_iter()?.enumerate() {
            let part = part?;
            let batch = part.cast::<PyBatchSolution>().map_err(|_| {
                input_error(format!(
                    "parts[{i}] must be a basepose.BatchSolution, got {}",
                    repr(&part)
                ))
            })?;
            let batch = batch.get();
            match shape {
                Some((dof, base)) if (dof, base) != (batch.dof, batch.base) => {
                    return Err(input_error(format!(
                        "parts[{i}] has dof {} and base {:?}, but parts[0] has dof {dof} and base {:?}",
                        batch.dof,
                        base_name(batch.base),
                        base_name(base)
                    )))
                }
                _ => shape = Some((batch.dof, batch.base)),
            }
            solutions.extend(batch.solutions.iter().cloned());
        }
        let (dof, base) =
            shape.ok_or_else(|| input_error("parts must hold at least one BatchSolution".to_string()))?;
        Ok(PyBatchSolution { solutions, dof, base })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let batch = slf.get();
        reduce(&slf.get_type(), &batch.solutions, batch.dof, batch.base)
    }

    fn __repr__(&self) -> String {
        let converged = self.solutions.iter().filter(|s| s.converged).count();
        format!(
            "BatchSolution({} targets, {converged} converged)",
            self.solutions.len()
        )
    }
}
