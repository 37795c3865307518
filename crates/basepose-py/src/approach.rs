//! `basepose.approach_path`: conversion of the arguments, then the Rust continuation with the
//! GIL released.

use pyo3::prelude::*;

use crate::convert::{finite_vector, pose};
use crate::errors::guarded;
use crate::robot::PyRobot;
use crate::scene::PyScene;
use crate::solve::{approach_argument, approaching, options_argument, FreeAxes};

/// The straight approach to ``target`` from the configuration ``q`` with the base held where
/// ``q`` puts it: what tells whether an answer (of a solve without ``approach=``) can be
/// approached straight. The rows have every property of ``Solution.approach_path``.
///
/// Args:
///     robot: The robot.
///     q: The configuration at the target, (dof,) (a solve's ``Solution.q``).
///     target: The tip's goal, a (4, 4) pose.
///     approach: The offset ``(dx, dy, dz)`` (m) in the target's frame, as in ``solve``.
///     scene: Every row must be clear of these obstacles (and of the robot's own links with
///         ``SolverOptions.self_collision``), with ``SolverOptions.collision_margin``.
///     free: Task axes left unconstrained (as in ``solve``).
///     free_frame: ``"world"`` or ``"target"``.
///     options: The tolerance, the twist-swing error and the collision margins; None for
///         ``SolverOptions()``.
///
/// Returns:
///     numpy.ndarray | None: The path, (K, dof), from the pre-grasp pose (first row) to ``q``
///         (last row); None when the arm alone cannot move the tip in along the segment from
///         ``q`` (a pose out of reach, a joint jumping, a row in collision, or ``q`` not at the
///         target).
///
/// Raises:
///     InputError: A bad q, target, approach, free axis or option.
///     UrdfError: A scene is given, but the robot has no collision model.
#[pyfunction]
#[pyo3(
    signature = (robot, q, target, approach, *, scene = None, free = None, free_frame = "world", options = None),
    text_signature = "(robot, q, target, approach, *, scene=None, free=(), free_frame='world', options=None)"
)]
#[allow(clippy::too_many_arguments)]
pub fn approach_path<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    target: &Bound<'py, PyAny>,
    approach: &Bound<'py, PyAny>,
    scene: Option<&Bound<'py, PyAny>>,
    free: Option<&Bound<'py, PyAny>>,
    free_frame: &str,
    options: Option<&Bound<'py, PyAny>>,
) -> PyResult<Option<Bound<'py, numpy::PyArray2<f64>>>> {
    let robot = PyRobot::argument(robot)?;
    let q = finite_vector(q, "q", robot.dof())?;
    let target = pose(target, "target")?;
    let free = FreeAxes::parse(free, free_frame)?;
    let approach = approach_argument(Some(approach))?;
    let task = guarded(|| approaching(free.task(target)?, approach))?;
    let options = options_argument(options)?;
    let scene = PyScene::argument(scene)?;
    let path = py.detach(|| {
        guarded(|| {
            let solver = basepose::Solver::new(&robot, options)?;
            let solver = match scene.as_deref() {
                Some(scene) => solver.with_scene(scene)?,
                None => solver,
            };
            solver.approach_path(&task, &q)
        })
    })?;
    Ok(path.map(|rows| crate::solution::path_to_py(py, Some(&rows), robot.dof()).expect("a path")))
}
