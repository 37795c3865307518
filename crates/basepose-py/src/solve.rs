//! `basepose.solve` and `basepose.solve_many`: conversion of the arguments, then the Rust solve
//! with the GIL released.

use basepose::{AxesFrame, Named, Task, TaskAxis};
use nalgebra::DVector;
use pyo3::prelude::*;

use crate::convert::{axis_names, count, finite_vector, float_array, named, pose, poses, shape_text};
use crate::errors::{guarded, input_error, row_error};
use crate::interrupt::{run_batch, InlineProgress, Pending, Progress};
use crate::options::PySolverOptions;
use crate::region::RegionArgs;
use crate::robot::PyRobot;
use crate::scene::PyScene;
use crate::solution::{PyBatchSolution, PySolution};
use crate::tolerance::{tolerance_argument, with_tolerance};

/// Batches of at most this many tasks are solved on the calling thread: starting the worker
/// thread and the pool would cost more than the solves.
const INLINE_BATCH: usize = 4;

/// The most threads a batch may ask for.
const MAX_THREADS: usize = 1024;

/// The free task axes and their frame, as Python gave them.
#[derive(Clone, Debug)]
pub struct FreeAxes {
    axes: Vec<TaskAxis>,
    frame: AxesFrame,
}

impl FreeAxes {
    pub fn parse(free: Option<&Bound<'_, PyAny>>, frame: &str) -> PyResult<Self> {
        let axes = axis_names(free)?
            .iter()
            .map(|name| guarded(|| TaskAxis::from_name(name)))
            .collect::<PyResult<Vec<_>>>()?;
        Ok(FreeAxes {
            axes,
            frame: named::<AxesFrame>(frame, "free_frame")?,
        })
    }

    /// The task of reaching `target` with these axes free.
    pub fn task(&self, target: basepose::Frame) -> basepose::Result<Task> {
        Task::new(target)?.with_free(&self.axes, self.frame)
    }

    /// The free axes' names, in row order, and the frame's name.
    pub fn names(&self) -> (Vec<&'static str>, &'static str) {
        let mut rows: Vec<usize> = self.axes.iter().map(|a| a.row()).collect();
        rows.sort_unstable();
        rows.dedup();
        let frame = self.frame.name();
        (rows.into_iter().map(|r| TaskAxis::NAMES[r]).collect(), frame)
    }
}

/// `approach=` as Python gave it: an offset (dx, dy, dz) in the target's frame, or None.
pub fn approach_argument(approach: Option<&Bound<'_, PyAny>>) -> PyResult<Option<[f64; 3]>> {
    match approach.filter(|a| !a.is_none()) {
        None => Ok(None),
        Some(a) => {
            let v = finite_vector(a, "approach", 3)?;
            Ok(Some([v[0], v[1], v[2]]))
        }
    }
}

/// `task` with the approach `approach`, when one is given.
pub fn approaching(task: Task, approach: Option<[f64; 3]>) -> basepose::Result<Task> {
    match approach {
        Some(offset) => task.with_approach(offset),
        None => Ok(task),
    }
}

/// A solver for `robot`, keeping the base in `region` and the body clear of `scene` when it is
/// given.
pub fn solver_for<'a>(
    robot: &'a basepose::Robot,
    options: basepose::SolverOptions,
    region: basepose::BaseRegion<'a>,
    scene: Option<&'a basepose::Scene>,
) -> basepose::Result<basepose::Solver<'a>> {
    let solver = basepose::Solver::within(robot, options, region)?;
    match scene {
        Some(scene) => solver.with_scene(scene),
        None => Ok(solver),
    }
}

/// Solves the whole-body IK for one target: where to park the base and how to hold the arm.
///
/// Runs the loop of the paper's eqs. (4)-(6) with the base's x, y, theta in front of the chain
/// (``SolverOptions`` says how it is tuned) and returns the best configuration with the final
/// check's verdict. Pure: changes nothing but its result. The GIL is released while it solves;
/// Ctrl-C stops it within a few milliseconds.
///
/// Args:
///     robot: The robot (``Robot.from_urdf``).
///     target: The tip's goal, a (4, 4) homogeneous pose in the map frame.
///     q0: The start configuration, (dof,); None starts with the arm at mid-range and the base at
///         the origin, or, on a costmap, at the circle-sampled initial pose around the target
///         (the paper's section IV).
///     costmap: Keeps the base centre where this (inflated) costmap is free.
///     reachable_from: The robot's position (x, y): the base is kept in the part of the
///         costmap's free space connected to it (a base pose the robot cannot drive to is
///         refused), and starts there. Needs ``costmap``; computed once per costmap.
///     scene: Keeps the whole body clear of these obstacles (in the map frame, as the costmap),
///         and of itself with ``SolverOptions.self_collision``: the pose is repaired while the
///         task holds it when it is reached in collision, and ``converged`` needs every link at
///         least ``SolverOptions.collision_margin`` from every obstacle and no two checked links
///         touching (``Solution.min_distance`` and ``closest_pair`` report the nearest pair). The
///         robot needs a collision model. An empty ``Scene()`` checks self-collision alone.
///     free: Task axes left unconstrained: names among ``"x"``, ``"y"``, ``"z"``, ``"roll"``,
///         ``"pitch"``, ``"yaw"`` (an upright can leaves ``"yaw"`` free).
///     free_frame: ``"world"`` (the axes of the map frame) or ``"target"`` (the target's own).
///     approach: An offset ``(dx, dy, dz)`` (m) in the target's frame: the pre-grasp pose is the
///         target moved by it (``(-0.1, 0, 0)`` for a gripper that moves in along its +x). The
///         solve then converges only with ``Solution.approach_path``, whole-body configurations
///         from one base pose that move the tip in along the straight segment from the
///         pre-grasp pose to the target, every row collision-free with a scene: the target,
///         the pre-grasp pose and points every 5 cm between them are solved together for one
///         base pose, and each such answer is densified with the base locked. Status
///         ``"approach_blocked"`` when the target is reached but no such path was found. At
///         most 1 m long; ``(0, 0, 0)`` gives a path of one row. None for no approach.
///     options: How the solver is tuned; None for ``SolverOptions()``.
///     base_tolerance: Room for the base's navigation error ``(dx, dy, dtheta)`` (m, m, rad;
///         each at most 0.5 m or pi): ``converged`` then also needs the arm alone (the base
///         locked) to reach the target, within its limits and clear of the scene, with the base
///         at each of 15 sample poses of the box ``x +- dx``, ``y +- dy`` (map frame, as nav2's
///         ``xy_goal_tolerance``), ``theta +- dtheta`` around the answer's base pose (its centre,
///         face centres and corners, ``Solution.base_tolerance_poses``); the base is chosen so
///         that they pass, else the status is ``"base_tolerance"``. None: no tolerance.
///
/// Returns:
///     Solution: The configuration, ``converged`` and ``status``, and what the solve cost.
///
/// Raises:
///     InputError: A bad target, q0, free axis, approach, scene or option (for this robot).
///     UrdfError: A scene is given, but the robot has no collision model.
///     StartPoseError: q0 puts the base in an obstacle or outside the reachable region (and
///         ``move_out_of_obstacle`` is off), or ``reachable_from`` is not free.
///     NoFreePoseError: On a costmap without q0, no circle sample around the target is free (and
///         reachable).
///     KeyboardInterrupt: Ctrl-C while solving.
#[pyfunction]
#[pyo3(
    signature = (
        robot, target, q0 = None, *, costmap = None, reachable_from = None, scene = None,
        free = None, free_frame = "world", approach = None, options = None, base_tolerance = None
    ),
    text_signature = "(robot, target, q0=None, *, costmap=None, reachable_from=None, scene=None, free=(), free_frame='world', approach=None, options=None, base_tolerance=None)"
)]
#[allow(clippy::too_many_arguments)]
pub fn solve(
    py: Python<'_>,
    robot: &Bound<'_, PyAny>,
    target: &Bound<'_, PyAny>,
    q0: Option<&Bound<'_, PyAny>>,
    costmap: Option<&Bound<'_, PyAny>>,
    reachable_from: Option<&Bound<'_, PyAny>>,
    scene: Option<&Bound<'_, PyAny>>,
    free: Option<&Bound<'_, PyAny>>,
    free_frame: &str,
    approach: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyAny>>,
    base_tolerance: Option<&Bound<'_, PyAny>>,
) -> PyResult<PySolution> {
    let robot = PyRobot::argument(robot)?;
    let options = options_argument(options)?;
    let tolerance = tolerance_argument(base_tolerance, "base_tolerance")?;
    let free = FreeAxes::parse(free, free_frame)?;
    let approach = approach_argument(approach)?;
    let target = pose(target, "target")?;
    let task = guarded(|| approaching(free.task(target)?, approach))?;
    let q0 = q0.map(|q0| finite_vector(q0, "q0", robot.dof())).transpose()?;
    let region = RegionArgs::parse(costmap, reachable_from)?;
    region.warn_if_not_inflated_for(py, &robot)?;
    let scene = PyScene::argument(scene)?;
    let pending = Pending::default();
    let ctrl_c = || pending.signalled();
    let solution = py.detach(|| {
        guarded(|| {
            let reachable = region.resolve()?;
            let within = region.within(reachable.as_ref());
            let solver = solver_for(&robot, options, within, scene.as_deref())?.with_interrupt(&ctrl_c);
            let solver = with_tolerance(solver, tolerance)?;
            let start = match &q0 {
                Some(q0) => DVector::from_column_slice(q0),
                None => within.default_start(&robot, &task)?,
            };
            solver.solve(&task, start.as_slice())
        })
    });
    if let Some(interrupt) = pending.take() {
        return Err(interrupt);
    }
    Ok(PySolution { inner: solution? })
}

/// Solves many targets in parallel in Rust with the GIL released; each result equals that of
/// ``solve`` on the same target, whatever the number of threads.
///
/// Each thread takes the next unsolved target until none is left. A batch of a few targets is
/// solved on the calling thread. Ctrl-C stops the batch between targets (and within a long
/// solve); a ``progress`` callback that raises stops it too, and its exception is raised.
///
/// Args:
///     robot: The robot.
///     targets: The tip's goals, an (N, 4, 4) stack of poses.
///     q0: One start (dof,) for every target, (N, dof) starts, or None (as in ``solve``).
///     costmap: Keeps the base centre where this (inflated) costmap is free.
///     reachable_from: The robot's position (x, y): every base is kept where it can drive from
///         there (as in ``solve``). Needs ``costmap``.
///     scene: Keeps the whole body clear of these obstacles, as in ``solve``.
///     free: Task axes left unconstrained, the same for every target.
///     free_frame: ``"world"`` or ``"target"``.
///     approach: An offset ``(dx, dy, dz)`` in each target's frame, as in ``solve``; the paths
///         are ``BatchSolution.approach_path``.
///     options: How the solver is tuned; None for ``SolverOptions()``.
///     base_tolerance: Room for the base's navigation error ``(dx, dy, dtheta)``, the same for
///         every target, as in ``solve``.
///     threads: The number of threads, at least 1; None for one per core.
///     progress: True to print ``done/total`` to stderr, or a callable ``f(done, total)``
///         called about every 0.2 s and at the end; None or False for neither.
///
/// Returns:
///     BatchSolution: The results as arrays, one row per target. A target with no free start
///         (no free circle sample around it on the costmap, or a start whose base is in an
///         obstacle) is a row of status ``"no_free_start"``, not the batch's failure.
///
/// Raises:
///     InputError: Bad targets, starts, free axes, scene, options or threads; a target's own
///         error names its index (``targets[3]: ...``).
///     UrdfError: A scene is given, but the robot has no collision model.
///     KeyboardInterrupt: Ctrl-C while solving (the partial results are dropped).
#[pyfunction]
#[pyo3(
    signature = (
        robot, targets, q0 = None, *, costmap = None, reachable_from = None, scene = None,
        free = None, free_frame = "world", approach = None, options = None, threads = None,
        progress = None, base_tolerance = None
    ),
    text_signature = "(robot, targets, q0=None, *, costmap=None, reachable_from=None, scene=None, free=(), free_frame='world', approach=None, options=None, threads=None, progress=None, base_tolerance=None)"
)]
#[allow(clippy::too_many_arguments)]
pub fn solve_many(
    py: Python<'_>,
    robot: &Bound<'_, PyAny>,
    targets: &Bound<'_, PyAny>,
    q0: Option<&Bound<'_, PyAny>>,
    costmap: Option<&Bound<'_, PyAny>>,
    reachable_from: Option<&Bound<'_, PyAny>>,
    scene: Option<&Bound<'_, PyAny>>,
    free: Option<&Bound<'_, PyAny>>,
    free_frame: &str,
    approach: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyAny>>,
    threads: Option<&Bound<'_, PyAny>>,
    progress: Option<Bound<'_, PyAny>>,
    base_tolerance: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyBatchSolution> {
    let robot = PyRobot::argument(robot)?;
    let tolerance = tolerance_argument(base_tolerance, "base_tolerance")?;
    let progress = Progress::from_argument(progress)?;
    let threads = threads.map(|n| count(n, "threads", 1, MAX_THREADS)).transpose()?;
    let options = options_argument(options)?;
    let free = FreeAxes::parse(free, free_frame)?;
    let approach = approach_argument(approach)?;
    let tasks = poses(targets, "targets")?
        .into_iter()
        .enumerate()
        .map(|(i, frame)| {
            free.task(frame)
                .and_then(|task| approaching(task, approach))
                .map_err(|err| in_batch(i, err))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let given_starts = batch_starts(&robot, q0, tasks.len())?;
    let region = RegionArgs::parse(costmap, reachable_from)?;
    region.warn_if_not_inflated_for(py, &robot)?;
    let scene = PyScene::argument(scene)?;
    let reachable = py.detach(|| guarded(|| region.resolve()))?;
    let within = region.within(reachable.as_ref());
    // Each task's start, or why it has none (a row of its own, not the batch's failure).
    let (starts, mut start_errors): (Vec<Option<DVector<f64>>>, Vec<Option<basepose::Error>>) =
        match &given_starts {
            Some(starts) => (0..tasks.len())
                .map(|i| (Some(starts[if starts.len() == 1 { 0 } else { i }].clone()), None))
                .unzip(),
            None => py
                .detach(|| {
                    tasks
                        .iter()
                        .map(|task| guarded(|| Ok(within.default_start(&robot, task))))
                        .collect::<PyResult<Vec<_>>>()
                })?
                .into_iter()
                .map(|start| match start {
                    Ok(start) => (Some(start), None),
                    Err(err) => (None, Some(err)),
                })
                .unzip(),
        };
    let finish_options = options.clone();
    let results = if tasks.len() <= INLINE_BATCH {
        let pending = Pending::default();
        let ctrl_c = || pending.signalled();
        let mut reporter = InlineProgress::new(progress.as_ref(), tasks.len());
        let solver =
            guarded(|| with_tolerance(solver_for(&robot, options, within, scene.as_deref())?, tolerance))?
                .with_interrupt(&ctrl_c);
        let mut results = Vec::with_capacity(tasks.len());
        for (i, (task, start)) in tasks.iter().zip(&starts).enumerate() {
            let result = match start {
                Some(start) => Some(py.detach(|| guarded(|| Ok(solver.solve(task, start.as_slice()))))?),
                None => None,
            };
            if let Some(interrupt) = pending.take() {
                return Err(interrupt);
            }
            results.push(result);
            reporter.report(i + 1)?;
        }
        results
    } else {
        py.detach(|| {
            run_batch(tasks.len(), progress.as_ref(), |stop, done| {
                guarded(|| {
                    let solver = solver_for(&robot, options, within, scene.as_deref())?.with_interrupt(stop);
                    let solver = with_tolerance(solver, tolerance)?;
                    // The tasks with a start are solved together; the others are rows of their own.
                    let started: Vec<usize> = (0..tasks.len()).filter(|&i| starts[i].is_some()).collect();
                    let some_tasks: Vec<Task> = started.iter().map(|&i| tasks[i].clone()).collect();
                    let some_starts: Vec<DVector<f64>> =
                        started.iter().filter_map(|&i| starts[i].clone()).collect();
                    done.fetch_add(tasks.len() - started.len(), std::sync::atomic::Ordering::Relaxed);
                    let mut solved = solver
                        .solve_many(&some_tasks, &some_starts, threads, Some(done))?
                        .into_iter();
                    Ok(starts
                        .iter()
                        .map(|start| start.as_ref().and_then(|_| solved.next()))
                        .collect::<Vec<_>>())
                })
            })
        })??
    };
    // Only a batch with rows that did not start needs a solver here (for their errors).
    let solver = if results.iter().any(|r| !matches!(r, Some(Ok(_)))) {
        Some(guarded(|| {
            solver_for(&robot, finish_options, within, scene.as_deref())
        })?)
    } else {
        None
    };
    let unstarted = robot.mid_configuration();
    let solutions = results
        .into_iter()
        .enumerate()
        .map(|(i, result)| {
            let result = match result {
                Some(result) => result,
                None => Err(start_errors[i].take().unwrap_or(basepose::Error::Interrupted)),
            };
            match result {
                Err(err) if err.is_no_free_start() => {
                    let q = starts[i].as_ref().unwrap_or(&unstarted);
                    match &solver {
                        Some(solver) => Ok(solver.unstarted(&tasks[i], q.as_slice())),
                        None => Err(in_batch(i, err)),
                    }
                }
                result => result.map_err(|err| in_batch(i, err)),
            }
        })
        .collect::<PyResult<Vec<_>>>()?;
    Ok(PyBatchSolution {
        solutions,
        dof: robot.dof(),
        base: robot.base(),
    })
}

/// The start configuration ``solve`` uses for ``target`` when it is given no ``q0``: the arm at
/// mid-range and the base at the origin, or, on a costmap, the base at the circle-sampled initial
/// pose around the target (the paper's section IV, mirrored for a right arm, on circles 1, 1.5, 2
/// and 3 times the paper's radius until one has a free pose).
///
/// Args:
///     robot: The robot.
///     target: The tip's goal, a (4, 4) pose.
///     costmap: The (inflated) costmap the base must start free on.
///     reachable_from: The robot's position (x, y): the start is one it can drive to from there.
///         Needs ``costmap``.
///
/// Returns:
///     numpy.ndarray: The start configuration, (dof,).
///
/// Raises:
///     NoFreePoseError: On a costmap, no circle sample around the target is free (and reachable).
///     StartPoseError: ``reachable_from`` is not free on the costmap.
///     InputError: A bad robot, target or costmap.
#[pyfunction]
#[pyo3(signature = (robot, target, *, costmap = None, reachable_from = None))]
pub fn default_start<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyAny>,
    target: &Bound<'py, PyAny>,
    costmap: Option<&Bound<'py, PyAny>>,
    reachable_from: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let robot = PyRobot::argument(robot)?;
    let target = pose(target, "target")?;
    let region = RegionArgs::parse(costmap, reachable_from)?;
    let task = guarded(|| Task::new(target))?;
    let start = py.detach(|| {
        guarded(|| {
            let reachable = region.resolve()?;
            region.within(reachable.as_ref()).default_start(&robot, &task)
        })
    })?;
    Ok(crate::convert::vector_to_py(py, start.as_slice()))
}

/// `options=` as Python gave it: a `SolverOptions`, or None for the defaults.
pub fn options_argument(options: Option<&Bound<'_, PyAny>>) -> PyResult<basepose::SolverOptions> {
    match options.filter(|o| !o.is_none()) {
        None => Ok(basepose::SolverOptions::default()),
        Some(o) => o
            .cast::<PySolverOptions>()
            .map(|o| o.get().inner.clone())
            .map_err(|_| {
                input_error(format!(
                    "options must be a basepose.SolverOptions, got {}",
                    crate::convert::repr(o)
                ))
            }),
    }
}

/// Task `i`'s error in a batch, named by its index.
fn in_batch(i: usize, err: basepose::Error) -> PyErr {
    row_error(i, &err)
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
            return Err(input_error(format!(
                "q0 must have shape ({dof},) or ({count}, {dof}), got {}",
                shape_text(shape)
            )))
        }
    };
    if let Some(i) = array.data.iter().position(|v| !v.is_finite()) {
        return Err(input_error(format!(
            "q0[{}, {}] is {}, but must be finite",
            i / dof,
            i % dof,
            array.data[i]
        )));
    }
    Ok(Some(
        (0..rows)
            .map(|r| DVector::from_column_slice(&array.data[r * dof..(r + 1) * dof]))
            .collect(),
    ))
}
