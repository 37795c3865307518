//! The base tolerance in Python: the `base_tolerance=` argument, `basepose.tolerated_base_error`,
//! the `Solution.base_tolerance_*` properties and their pickled column.

use basepose::{BaseToleranceCheck, Solution, Status};
use nalgebra::DVector;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{float_array, pose, repr, shape_text, vector, vector_to_py};
use crate::errors::{guarded, input_error};
use crate::interrupt::Pending;
use crate::region::RegionArgs;
use crate::robot::PyRobot;
use crate::scene::PyScene;
use crate::solution::PySolution;
use crate::solve::{options_argument, solver_for, FreeAxes};

/// `base_tolerance=` as Python gave it: None, or three numbers (dx, dy, dtheta) (checked by the
/// core).
pub fn tolerance_argument(value: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Option<[f64; 3]>> {
    match value.filter(|v| !v.is_none()) {
        None => Ok(None),
        Some(v) => {
            let t = vector(v, what, 3)?;
            Ok(Some([t[0], t[1], t[2]]))
        }
    }
}

/// `solver` with room for `tolerance`, if one is given.
pub fn with_tolerance<'a>(
    solver: basepose::Solver<'a>,
    tolerance: Option<[f64; 3]>,
) -> basepose::Result<basepose::Solver<'a>> {
    match tolerance {
        Some(tolerance) => solver.with_base_tolerance(tolerance),
        None => Ok(solver),
    }
}

/// The largest base error a configuration tolerates: the largest box ``s * largest``
/// (``0 <= s <= 1``) whose samples all pass, for the base anywhere in ``x +- dx``, ``y +- dy``
/// (map frame) and ``theta +- dtheta`` around the base pose of ``q``.
///
/// A box passes when an arm-only solve (the base locked, with the same costmap, scene and
/// options as ``solve``) reaches the target at each of its 15 sample poses (the order of
/// ``Solution.base_tolerance_poses``): at the centre from ``q``, elsewhere from the centre's
/// answer. The scale is found by bisection: ``largest`` when it passes, otherwise the interval
/// ``[0, 1]`` is halved until it is narrower than ``resolution``, and the largest scale that
/// passed is returned (the box returned passed; the bisection assumes that a box inside a
/// passing box passes).
///
/// Args:
///     robot: The robot (planar base).
///     q: A configuration (dof,), or a ``Solution`` (its ``q``).
///     target: The tip's goal, a (4, 4) pose in the map frame.
///     largest: The largest box ``(dx, dy, dtheta)`` (m, m, rad) considered; each entry at most
///         0.5 m (dx, dy) or pi (dtheta), not all zero.
///     resolution: The bisection's resolution as a fraction of ``largest``, in (0, 1).
///     costmap: The (inflated) costmap the sample poses must be free on.
///     reachable_from: The robot's position (x, y), as in ``solve``. Needs ``costmap``.
///     scene: The obstacles the arm must keep clear of, as in ``solve``.
///     free: Task axes left unconstrained, as in ``solve``.
///     free_frame: ``"world"`` or ``"target"``.
///     options: How the arm-only solves are tuned; None for ``SolverOptions()``.
///
/// Returns:
///     numpy.ndarray | None: The box ``(dx, dy, dtheta)`` tolerated, (3,); None when ``q`` itself
///         does not pass (the arm-only solve at its own base pose fails).
///
/// Raises:
///     InputError: A bad q, target, largest, resolution, free axis, scene or option, or a robot
///         without a planar base.
///     UrdfError: A scene is given, but the robot has no collision model.
///     KeyboardInterrupt: Ctrl-C while solving.
#[pyfunction]
#[pyo3(
    signature = (
        robot, q, target, *, largest = None, resolution = 0.01, costmap = None,
        reachable_from = None, scene = None, free = None, free_frame = "world", options = None
    ),
    text_signature = "(robot, q, target, *, largest=(0.1, 0.1, 0.2), resolution=0.01, costmap=None, reachable_from=None, scene=None, free=(), free_frame='world', options=None)"
)]
#[allow(clippy::too_many_arguments)]
pub fn tolerated_base_error<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    target: &Bound<'py, PyAny>,
    largest: Option<&Bound<'py, PyAny>>,
    resolution: f64,
    costmap: Option<&Bound<'py, PyAny>>,
    reachable_from: Option<&Bound<'py, PyAny>>,
    scene: Option<&Bound<'py, PyAny>>,
    free: Option<&Bound<'py, PyAny>>,
    free_frame: &str,
    options: Option<&Bound<'py, PyAny>>,
) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
    let robot = PyRobot::argument(robot)?;
    let q: Vec<f64> = match q.cast::<PySolution>() {
        Ok(solution) => solution.get().inner.q.as_slice().to_vec(),
        Err(_) => vector(q, "q", robot.dof())?,
    };
    let largest = tolerance_argument(largest, "largest")?.unwrap_or([0.1, 0.1, 0.2]);
    let options = options_argument(options)?;
    let free = FreeAxes::parse(free, free_frame)?;
    let target = pose(target, "target")?;
    let task = guarded(|| free.task(target))?;
    let region = RegionArgs::parse(costmap, reachable_from)?;
    let scene = PyScene::argument(scene)?;
    let pending = Pending::default();
    let ctrl_c = || pending.signalled();
    let tolerated = py.detach(|| {
        guarded(|| {
            let reachable = region.resolve()?;
            let within = region.within(reachable.as_ref());
            let solver = solver_for(&robot, options, within, scene.as_deref())?.with_interrupt(&ctrl_c);
            solver.tolerated_base_error(&task, &q, largest, resolution)
        })
    });
    if let Some(interrupt) = pending.take() {
        return Err(interrupt);
    }
    Ok(tolerated?.map(|b| vector_to_py(py, &b)))
}

/// Checks a base tolerance at a configuration: an arm-only solve (the base locked, with the same
/// costmap, scene and options as ``solve``) at each of the 15 sample base poses of the box
/// ``base_tolerance`` around the base pose of ``q`` (the order of
/// ``Solution.base_tolerance_poses``): at the centre from ``q``, elsewhere from the centre's
/// answer. With ``base_tolerance=(0, 0, 0)`` every sample is the base pose of ``q``: one
/// arm-only solve from ``q``.
///
/// Args:
///     robot: The robot (planar base).
///     q: A configuration (dof,), or a ``Solution`` (its ``q``).
///     target: The tip's goal, a (4, 4) pose in the map frame.
///     base_tolerance: The box ``(dx, dy, dtheta)`` (m, m, rad), as in ``solve``.
///     costmap: The (inflated) costmap the sample poses must be free on.
///     reachable_from: The robot's position (x, y), as in ``solve``. Needs ``costmap``.
///     scene: The obstacles the arm must keep clear of, as in ``solve``.
///     free: Task axes left unconstrained, as in ``solve``.
///     free_frame: ``"world"`` or ``"target"``.
///     options: How the arm-only solves are tuned; None for ``SolverOptions()``.
///
/// Returns:
///     tuple[numpy.ndarray, numpy.ndarray, list[str]]: The sample poses (15, 3), the arm-only
///         answers (15, dof) (whole-body configurations, the sample's base first) and how each
///         solve ended (``"converged"`` where the sample passed), as the ``Solution.base_tolerance_*``
///         properties of a solve.
///
/// Raises:
///     InputError: A bad q, target, tolerance, free axis, scene or option, or a robot without a
///         planar base.
///     UrdfError: A scene is given, but the robot has no collision model.
///     KeyboardInterrupt: Ctrl-C while solving.
#[pyfunction]
#[pyo3(
    signature = (
        robot, q, target, base_tolerance, *, costmap = None, reachable_from = None, scene = None,
        free = None, free_frame = "world", options = None
    ),
    text_signature = "(robot, q, target, base_tolerance, *, costmap=None, reachable_from=None, scene=None, free=(), free_frame='world', options=None)"
)]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn check_base_tolerance<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    target: &Bound<'py, PyAny>,
    base_tolerance: &Bound<'py, PyAny>,
    costmap: Option<&Bound<'py, PyAny>>,
    reachable_from: Option<&Bound<'py, PyAny>>,
    scene: Option<&Bound<'py, PyAny>>,
    free: Option<&Bound<'py, PyAny>>,
    free_frame: &str,
    options: Option<&Bound<'py, PyAny>>,
) -> PyResult<(
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Vec<&'static str>,
)> {
    let robot = PyRobot::argument(robot)?;
    let q: Vec<f64> = match q.cast::<PySolution>() {
        Ok(solution) => solution.get().inner.q.as_slice().to_vec(),
        Err(_) => vector(q, "q", robot.dof())?,
    };
    let tolerance = tolerance_argument(Some(base_tolerance), "base_tolerance")?.ok_or_else(|| {
        input_error("base_tolerance must be three numbers (dx, dy, dtheta), got None".to_string())
    })?;
    let options = options_argument(options)?;
    let free = FreeAxes::parse(free, free_frame)?;
    let target = pose(target, "target")?;
    let task = guarded(|| free.task(target))?;
    let region = RegionArgs::parse(costmap, reachable_from)?;
    let scene = PyScene::argument(scene)?;
    let pending = Pending::default();
    let ctrl_c = || pending.signalled();
    let check = py.detach(|| {
        guarded(|| {
            let reachable = region.resolve()?;
            let within = region.within(reachable.as_ref());
            let solver = solver_for(&robot, options, within, scene.as_deref())?.with_interrupt(&ctrl_c);
            solver.check_base_tolerance(&task, &q, tolerance)
        })
    });
    if let Some(interrupt) = pending.take() {
        return Err(interrupt);
    }
    let check = check?;
    let dof = robot.dof();
    let poses = Array2::from_shape_fn((check.poses.len(), 3), |(i, j)| check.poses[i][j]).into_pyarray(py);
    let answers = Array2::from_shape_fn((check.q.len(), dof), |(i, j)| check.q[i][j]).into_pyarray(py);
    Ok((poses, answers, check.status.iter().map(|s| s.name()).collect()))
}

/// `Solution.base_tolerance_q`: the (S, dof) arm answers, or None.
pub fn answers<'py>(py: Python<'py>, solution: &Solution) -> Option<Bound<'py, PyArray2<f64>>> {
    let check = solution.base_tolerance.as_ref()?;
    let dof = solution.q.len();
    Some(Array2::from_shape_fn((check.q.len(), dof), |(i, j)| check.q[i][j]).into_pyarray(py))
}

/// `Solution.base_tolerance_poses`: the (S, 3) sample base poses, or None.
pub fn sample_poses<'py>(py: Python<'py>, solution: &Solution) -> Option<Bound<'py, PyArray2<f64>>> {
    let check = solution.base_tolerance.as_ref()?;
    Some(Array2::from_shape_fn((check.poses.len(), 3), |(i, j)| check.poses[i][j]).into_pyarray(py))
}

/// `Solution.base_tolerance_status`: the status of each sample's solve, or None.
pub fn statuses(solution: &Solution) -> Option<Vec<&'static str>> {
    let check = solution.base_tolerance.as_ref()?;
    Some(check.status.iter().map(|s| s.name()).collect())
}

/// The pickled column of the checks: per solution None, or a dict of ``tolerance`` (3,),
/// ``poses`` (S, 3), ``q`` (S, dof) and ``status`` (names).
pub fn to_column<'py>(py: Python<'py>, solutions: &[Solution], dof: usize) -> PyResult<Bound<'py, PyList>> {
    let rows = PyList::empty(py);
    for solution in solutions {
        let Some(check) = &solution.base_tolerance else {
            rows.append(py.None())?;
            continue;
        };
        let row = PyDict::new(py);
        row.set_item("tolerance", vector_to_py(py, &check.tolerance))?;
        let poses = Array2::from_shape_fn((check.poses.len(), 3), |(i, j)| check.poses[i][j]);
        row.set_item("poses", poses.into_pyarray(py))?;
        let q = Array2::from_shape_fn((check.q.len(), dof), |(i, j)| check.q[i][j]);
        row.set_item("q", q.into_pyarray(py))?;
        let names: Vec<&str> = check.status.iter().map(|s| s.name()).collect();
        row.set_item("status", names)?;
        rows.append(row)?;
    }
    Ok(rows)
}

/// The checks of `to_column` (all None when the column is missing).
pub fn from_column(
    columns: &Bound<'_, PyDict>,
    n: usize,
    dof: usize,
) -> PyResult<Vec<Option<BaseToleranceCheck>>> {
    let Some(column) = columns.get_item("base_tolerance")? else {
        return Ok(vec![None; n]);
    };
    let bad = |what: String| input_error(format!("solution column \"base_tolerance\": {what}"));
    let rows: Vec<Bound<'_, PyAny>> = column
        .extract()
        .map_err(|_| bad(format!("must be a list, got {}", repr(&column))))?;
    if rows.len() != n {
        return Err(bad(format!("has {} rows, expected {n}", rows.len())));
    }
    rows.iter()
        .enumerate()
        .map(|(i, row)| {
            if row.is_none() {
                return Ok(None);
            }
            let row = row
                .cast::<PyDict>()
                .map_err(|_| bad(format!("row {i} must be None or a dict, got {}", repr(row))))?;
            let item = |name: &str| {
                row.get_item(name)?
                    .ok_or_else(|| bad(format!("row {i} lacks {name:?}")))
            };
            let finite = |name: &str, expected: &[usize]| -> PyResult<Vec<f64>> {
                let array = float_array(&item(name)?, name)?;
                if array.shape != expected {
                    return Err(bad(format!(
                        "row {i}: {name} has shape {}, expected {}",
                        shape_text(&array.shape),
                        shape_text(expected)
                    )));
                }
                match array.data.iter().find(|v| !v.is_finite()) {
                    Some(v) => Err(bad(format!("row {i}: {name} holds {v}, not a finite number"))),
                    None => Ok(array.data),
                }
            };
            let names: Vec<String> = item("status")?
                .extract()
                .map_err(|_| bad(format!("row {i}: status must be a list of str")))?;
            let status = names
                .iter()
                .map(|name| {
                    Status::ALL
                        .into_iter()
                        .find(|s| s.name() == name)
                        .ok_or_else(|| bad(format!("row {i}: unknown status {name:?}")))
                })
                .collect::<PyResult<Vec<Status>>>()?;
            let s = status.len();
            let t = finite("tolerance", &[3])?;
            let poses = finite("poses", &[s, 3])?;
            let q = finite("q", &[s, dof])?;
            Ok(Some(BaseToleranceCheck {
                tolerance: [t[0], t[1], t[2]],
                poses: poses.chunks(3).map(|p| [p[0], p[1], p[2]]).collect(),
                q: q.chunks(dof.max(1)).map(DVector::from_column_slice).collect(),
                status,
            }))
        })
        .collect()
}
