//! `basepose.Candidate`, `basepose.solve_best` and `basepose.Choice`: the best of several arms,
//! grasps and objects in one call.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use basepose::{BestOf, Candidate, Outcome, Rank, Solution};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyTuple};
use pyo3::IntoPyObjectExt;

use crate::convert::{count, float_array, matrix4_to_py, pose, repr, shape_text};
use crate::errors::{guarded, input_error, raise, Class};
use crate::interrupt::{run_batch, Pending};
use crate::region::RegionArgs;
use crate::robot::PyRobot;
use crate::scene::PyScene;
use crate::solution::PySolution;
use crate::solve::{options_argument, FreeAxes};

/// The most threads a call may ask for.
const MAX_THREADS: usize = 1024;

/// Calls of at most this many candidates are solved on the calling thread, in turn (as
/// `solve_many`'s small batches).
const INLINE_CANDIDATES: usize = 4;

/// One way of doing a pick: an arm (the robot loaded to that arm's tip) and a grasp (the tip's
/// target pose, with the axes left free), for ``solve_best``.
///
/// Args:
///     robot: The robot, loaded to the tip that grasps (``Robot.from_urdf(urdf, tip)``).
///     target: The tip's goal, a (4, 4) pose in the map frame.
///     free: Task axes left unconstrained (as in ``solve``).
///     free_frame: ``"world"`` or ``"target"``.
///
/// Raises:
///     InputError: A bad robot, target or free axis.
#[pyclass(frozen, module = "basepose", name = "Candidate")]
#[derive(Debug)]
pub struct PyCandidate {
    robot: Py<PyRobot>,
    target: basepose::Frame,
    free: FreeAxes,
    /// The task, checked when the candidate was made.
    task: basepose::Task,
}

impl PyCandidate {
    /// The Rust candidate's parts: its robot and its task.
    fn parts(&self) -> (Arc<basepose::Robot>, basepose::Task) {
        (Arc::clone(&self.robot.get().inner), self.task.clone())
    }
}

#[pymethods]
impl PyCandidate {
    #[new]
    #[pyo3(
        signature = (robot, target, free = None, free_frame = "world"),
        text_signature = "(robot, target, free=(), free_frame='world')"
    )]
    fn new(
        robot: &Bound<'_, PyAny>,
        target: &Bound<'_, PyAny>,
        free: Option<&Bound<'_, PyAny>>,
        free_frame: &str,
    ) -> PyResult<Self> {
        let robot = robot
            .cast::<PyRobot>()
            .map_err(|_| input_error(format!("robot must be a basepose.Robot, got {}", repr(robot))))?
            .clone()
            .unbind();
        let free = FreeAxes::parse(free, free_frame)?;
        let target = pose(target, "target")?;
        let task = guarded(|| free.task(target))?;
        Ok(PyCandidate {
            robot,
            target,
            free,
            task,
        })
    }

    /// The robot (to the tip that grasps).
    #[getter]
    fn robot(&self, py: Python<'_>) -> Py<PyRobot> {
        self.robot.clone_ref(py)
    }

    /// The tip's goal, (4, 4).
    #[getter]
    fn target<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        matrix4_to_py(py, &self.target.to_homogeneous())
    }

    /// The task axes left free, in row order.
    #[getter]
    fn free<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.free.names().0)
    }

    /// The frame the free axes are named in.
    #[getter]
    fn free_frame(&self) -> &'static str {
        self.free.names().1
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let args = PyTuple::new(
            py,
            [
                me.robot.clone_ref(py).into_bound_py_any(py)?,
                matrix4_to_py(py, &me.target.to_homogeneous()).into_any(),
                PyTuple::new(py, me.free.names().0)?.into_any(),
                me.free.names().1.into_bound_py_any(py)?,
            ],
        )?;
        Ok((slf.get_type().into_any(), args))
    }

    fn __repr__(&self) -> String {
        let robot = self.robot.get().inner.tip_link().to_string();
        let p = self.target.translation;
        format!(
            "Candidate(tip={robot:?}, target at ({:.3}, {:.3}, {:.3}), free={:?}, free_frame={:?})",
            p.x,
            p.y,
            p.z,
            self.free.names().0,
            self.free.names().1
        )
    }
}

const RANK_NAMES: [&str; 3] = ["joint_limit_cost", "travel", "clearance"];

/// `rank=` as Python gave it: a criterion's name, or a dict of weights by name.
fn rank_argument(rank: &Bound<'_, PyAny>) -> PyResult<Rank> {
    if let Ok(name) = rank.extract::<String>() {
        return crate::convert::choice(
            &name,
            "rank",
            &[
                ("joint_limit_cost", Rank::JOINT_LIMIT_COST),
                ("travel", Rank::TRAVEL),
                ("clearance", Rank::CLEARANCE),
            ],
        );
    }
    let Ok(weights) = rank.cast::<PyDict>() else {
        return Err(input_error(format!(
            "rank must be 'joint_limit_cost', 'travel', 'clearance' or a dict of weights by those names, got {}",
            repr(rank)
        )));
    };
    let mut out = Rank {
        joint_limit_cost: 0.0,
        travel: 0.0,
        clearance: 0.0,
    };
    for (key, value) in weights.iter() {
        let key: String = key
            .extract()
            .map_err(|_| input_error(format!("rank weights are named by str, got {}", repr(&key))))?;
        if value.is_instance_of::<PyBool>() {
            return Err(input_error(format!(
                "rank weight {key:?} must be a number, got {value}"
            )));
        }
        let weight: f64 = value.extract().map_err(|_| {
            input_error(format!(
                "rank weight {key:?} must be a number, got {}",
                repr(&value)
            ))
        })?;
        match key.as_str() {
            "joint_limit_cost" => out.joint_limit_cost = weight,
            "travel" => out.travel = weight,
            "clearance" => out.clearance = weight,
            _ => {
                return Err(input_error(format!(
                    "rank has no criterion {key:?}; its criteria are: {}",
                    RANK_NAMES.join(", ")
                )))
            }
        }
    }
    guarded(|| out.validate())?;
    Ok(out)
}

/// `current_base=`: (x, y) or (x, y, theta), any array layout; theta is not used.
fn current_base_argument(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<[f64; 2]>> {
    let Some(value) = value.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    let array = float_array(value, "current_base")?;
    if !matches!(array.shape.as_slice(), [2] | [3]) {
        return Err(input_error(format!(
            "current_base must be (x, y) or (x, y, theta), got shape {}",
            shape_text(&array.shape)
        )));
    }
    if let Some(i) = array.data.iter().position(|v| !v.is_finite()) {
        return Err(input_error(format!(
            "current_base[{i}] is {}, but must be finite",
            array.data[i]
        )));
    }
    Ok(Some([array.data[0], array.data[1]]))
}

/// What became of one candidate, as Python sees it.
#[derive(Debug)]
struct Entry {
    solution: Option<Solution>,
    status: &'static str,
    message: String,
}

/// Solves several candidates (arms, grasps, objects) and chooses the best, in one call.
///
/// Every candidate is solved as ``solve`` solves it alone (its start: the default start of
/// ``solve``, in the region ``costmap`` and ``reachable_from`` give), in parallel with the GIL
/// released (a call of up to 4 candidates, or ``threads=1``, in turn on the calling thread); the
/// converged ones are ranked by ``rank``, lowest score first:
///
/// ``score = w_H * H + w_travel * drive - w_clearance * clearance``,
///
/// with H the joint-limit cost of eq. (7) (``Solution.joint_limit_cost``), ``drive`` the length
/// (m) of the shortest drive over the costmap from ``current_base`` to the solved base position
/// (``TravelField``; the straight line without a costmap; a base the robot cannot drive to is
/// not ranked), and ``clearance`` the costmap's clearance (m) at it. Ctrl-C stops the call.
///
/// Args:
///     candidates: The ``Candidate`` objects (at least one).
///     costmap: Keeps every base where this (inflated) costmap is free; travel and clearance are
///         measured on it.
///     reachable_from: The robot's position (x, y): every base is kept where it can drive from
///         there. Needs ``costmap``.
///     scene: Keeps every candidate's whole body clear of these obstacles and of itself, as in
///         ``solve``; a candidate converges only collision-free. Every robot needs a collision
///         model.
///     rank: ``"joint_limit_cost"`` (the paper's criterion, section III-C), ``"travel"`` (the
///         shortest drive from ``current_base``), ``"clearance"`` (the largest clearance from
///         obstacles), or a dict of non-negative weights by those names (a weighted sum).
///     current_base: Where the base stands now, (x, y) or (x, y, theta): what travel is measured
///         from. Needed by a ranking with travel.
///     approach: An offset ``(dx, dy, dz)`` in each candidate's target frame, as in ``solve``:
///         every candidate must also be approached straight from its pre-grasp pose.
///     options: How the solver is tuned; None for ``SolverOptions()``.
///     threads: The number of threads, at least 1; None for one per core.
///     early_exit: Solve in order of a lower bound on the score, as many candidates at a time as
///         there are threads, and stop once the best score is below every bound left: the
///         candidates left are ``"skipped"``. ``best`` is then the one a full call chooses; the
///         bounds (from the straight line to each target and the map's clearance near it) prune
///         only rankings with travel or clearance.
///     base_tolerance: Room for the base's navigation error ``(dx, dy, dtheta)``, the same for
///         every candidate, as in ``solve``: a candidate converges only when its arm reaches
///         from every sample pose of the box.
///
/// Returns:
///     Choice: Every candidate's solution, the best one and the ranking.
///
/// Raises:
///     InputError: No candidates, a bad rank or weight, a ranking by travel without
///         ``current_base`` or by clearance without ``costmap``, bad options or threads.
///     UrdfError: A scene is given, but a candidate's robot has no collision model.
///     StartPoseError: ``reachable_from`` or ``current_base`` is not free on the costmap.
///     KeyboardInterrupt: Ctrl-C while solving.
#[pyfunction]
#[pyo3(
    signature = (
        candidates, *, costmap = None, reachable_from = None, scene = None, rank = None,
        current_base = None, approach = None, options = None, threads = None, early_exit = false,
        base_tolerance = None
    ),
    text_signature = "(candidates, *, costmap=None, reachable_from=None, scene=None, rank='joint_limit_cost', current_base=None, approach=None, options=None, threads=None, early_exit=False, base_tolerance=None)"
)]
#[allow(clippy::too_many_arguments)]
pub fn solve_best(
    py: Python<'_>,
    candidates: &Bound<'_, PyAny>,
    costmap: Option<&Bound<'_, PyAny>>,
    reachable_from: Option<&Bound<'_, PyAny>>,
    scene: Option<&Bound<'_, PyAny>>,
    rank: Option<&Bound<'_, PyAny>>,
    current_base: Option<&Bound<'_, PyAny>>,
    approach: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyAny>>,
    threads: Option<&Bound<'_, PyAny>>,
    early_exit: bool,
    base_tolerance: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyChoice> {
    let tolerance = crate::tolerance::tolerance_argument(base_tolerance, "base_tolerance")?;
    let approach = crate::solve::approach_argument(approach)?;
    let mut parts = Vec::new();
    for (i, item) in candidates.try_iter()?.enumerate() {
        let item = item?;
        let candidate = item.cast::<PyCandidate>().map_err(|_| {
            input_error(format!(
                "candidates[{i}] must be a basepose.Candidate, got {}",
                repr(&item)
            ))
        })?;
        let (robot, task) = candidate.get().parts();
        let task = crate::solve::approaching(task, approach)
            .map_err(|err| raise(Class::of(&err), format!("candidates[{i}]: {err}")))?;
        parts.push((robot, task));
    }
    let rank = match rank.filter(|r| !r.is_none()) {
        Some(rank) => rank_argument(rank)?,
        None => Rank::JOINT_LIMIT_COST,
    };
    let current_base = current_base_argument(current_base)?;
    let options = options_argument(options)?;
    let threads = threads.map(|n| count(n, "threads", 1, MAX_THREADS)).transpose()?;
    let region = RegionArgs::parse(costmap, reachable_from)?;
    let scene = PyScene::argument(scene)?;
    let candidates: Vec<Candidate<'_>> = parts
        .iter()
        .map(|(robot, task)| Candidate {
            robot: robot.as_ref(),
            task: task.clone(),
        })
        .collect();
    let solve = |stop: &dyn basepose::Interrupt, threads: Option<usize>| {
        guarded(|| {
            let reachable = region.resolve()?;
            let mut best_of = BestOf::new(&candidates, options.clone())
                .within(region.within(reachable.as_ref()))
                .rank(rank)
                .early_exit(early_exit)
                .with_interrupt(stop);
            if let Some(position) = current_base {
                best_of = best_of.current_base(position);
            }
            if let Some(scene) = scene.as_deref() {
                best_of = best_of.with_scene(scene);
            }
            if let Some(tolerance) = tolerance {
                best_of = best_of.with_base_tolerance(tolerance);
            }
            best_of.solve(threads, None)
        })
    };
    let choice = if threads == Some(1) || candidates.len() <= INLINE_CANDIDATES {
        // On the calling thread, which asks for Ctrl-C itself: waking a worker thread and a pool
        // would cost more than a few solves.
        let pending = Pending::default();
        // Once Ctrl-C is seen, every later question is answered yes (Python raises it once).
        let stopped = AtomicBool::new(false);
        let ctrl_c = || {
            stopped.load(Ordering::Relaxed) || {
                let now = pending.signalled();
                stopped.store(now, Ordering::Relaxed);
                now
            }
        };
        let result = py.detach(|| solve(&ctrl_c, Some(1)));
        if let Some(interrupt) = pending.take() {
            return Err(interrupt);
        }
        result?
    } else {
        py.detach(|| run_batch(candidates.len(), None, |stop, _| solve(stop, threads)))??
    };
    let entries = choice
        .outcomes
        .into_iter()
        .map(|outcome| match outcome {
            Outcome::Solved(solution) => Entry {
                status: solution.status.name(),
                message: solution.status.description().to_string(),
                solution: Some(solution),
            },
            Outcome::NoStart(err) => Entry {
                solution: None,
                status: "no_free_start",
                message: err.to_string(),
            },
            Outcome::Skipped => Entry {
                solution: None,
                status: "skipped",
                message: "skipped: its lower bound is above the best score".to_string(),
            },
            _ => Entry {
                solution: None,
                status: "skipped",
                message: "not solved".to_string(),
            },
        })
        .collect();
    Ok(PyChoice {
        entries,
        scores: choice.scores,
        best: choice.best,
        ranking: choice.ranking,
    })
}

/// What ``solve_best`` returns: every candidate's solution, the best one and the ranking.
#[pyclass(frozen, module = "basepose", name = "Choice")]
#[derive(Debug)]
pub struct PyChoice {
    entries: Vec<Entry>,
    scores: Vec<f64>,
    best: Option<usize>,
    ranking: Vec<usize>,
}

#[pymethods]
impl PyChoice {
    /// Every candidate's ``Solution``, in the candidates' order; None for a candidate that was
    /// not solved (``status`` says why).
    #[getter]
    fn solutions(&self) -> Vec<Option<PySolution>> {
        self.entries
            .iter()
            .map(|e| e.solution.clone().map(|inner| PySolution { inner }))
            .collect()
    }

    /// How each candidate ended: its solution's ``status``, ``"no_free_start"`` (no start around
    /// its target is free, or reachable), or ``"skipped"`` (by ``early_exit``).
    #[getter]
    fn status(&self) -> Vec<&'static str> {
        self.entries.iter().map(|e| e.status).collect()
    }

    /// ``status`` of each candidate in a sentence.
    #[getter]
    fn messages(&self) -> Vec<String> {
        self.entries.iter().map(|e| e.message.clone()).collect()
    }

    /// The index of the best candidate; None when none converged.
    #[getter]
    fn best(&self) -> Option<usize> {
        self.best
    }

    /// The best candidate's ``Solution``; None when none converged.
    #[getter]
    fn best_solution(&self) -> Option<PySolution> {
        self.best
            .and_then(|i| self.entries[i].solution.clone())
            .map(|inner| PySolution { inner })
    }

    /// The converged candidates that are ranked, best first (ties in the candidates' order).
    #[getter]
    fn ranking(&self) -> Vec<usize> {
        self.ranking.clone()
    }

    /// Each candidate's score (lower is better), (N,); ``inf`` for a candidate that is not ranked.
    #[getter]
    fn scores<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.scores)
    }

    fn __len__(&self) -> usize {
        self.entries.len()
    }

    fn __repr__(&self) -> String {
        let best = self.best.map_or("None".to_string(), |b| b.to_string());
        format!(
            "Choice({} candidates, {} ranked, best={best})",
            self.entries.len(),
            self.ranking.len()
        )
    }
}
