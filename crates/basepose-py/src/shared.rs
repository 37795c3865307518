//! `basepose.solve_shared_base` and `basepose.SharedBaseSolution`: one base pose for several
//! targets.

use std::sync::Arc;

use basepose::{SharedBase, SharedBaseSolution, Sharing, Task};
use nalgebra::DVector;
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::convert::{finite_vector, poses, repr, vector_to_py};
use crate::errors::{guarded, input_error};
use crate::interrupt::Pending;
use crate::region::RegionArgs;
use crate::robot::PyRobot;
use crate::scene::PyScene;
use crate::solve::{options_argument, FreeAxes};

/// `robots=`: one Robot for every target, or a sequence of one Robot per target.
fn robots_argument(robots: &Bound<'_, PyAny>, count: usize) -> PyResult<Vec<Arc<basepose::Robot>>> {
    if let Ok(robot) = robots.cast::<PyRobot>() {
        return Ok(vec![Arc::clone(&robot.get().inner); count]);
    }
    let items = robots.try_iter().map_err(|_| {
        input_error(format!(
            "robots must be a basepose.Robot or a sequence of them, got {}",
            repr(robots)
        ))
    })?;
    let mut out = Vec::new();
    for (i, item) in items.enumerate() {
        let item = item?;
        let robot = item.cast::<PyRobot>().map_err(|_| {
            input_error(format!(
                "robots[{i}] must be a basepose.Robot, got {}",
                repr(&item)
            ))
        })?;
        out.push(Arc::clone(&robot.get().inner));
    }
    if out.len() != count {
        return Err(input_error(format!(
            "robots must hold one Robot per target: {} targets, {} robots",
            count,
            out.len()
        )));
    }
    Ok(out)
}

/// Solves one base pose from which every target is reached: the base shared, and with
/// ``simultaneous`` every joint the robots' chains have in common (matched by name).
///
/// ``simultaneous=False``: the targets are reached one after another without moving the base
/// (clearing a table); each target gets its own torso and arm configuration.
/// ``simultaneous=True``: all at once (a tray held in both grippers): the whole robot is one
/// configuration, so the torso (and any other common joint) has one value for every target. Both
/// are one IK problem: the stacked task of every target, one Jacobian column per DoF of the union,
/// the loop of ``solve`` (the weighted pseudo-inverse with the joint-limit term in its nullspace,
/// clamping, the costmap's truncation of the base step, restarts) and a final check by FK of every
/// target. With ``scene``, every target's configuration must be clear of it and of its robot's
/// own links: an attempt that reaches the targets in collision gives way to the next start (the
/// stacked loop does not repair it), and the solve converges only collision-free. A target that
/// no common base pose reaches is reported in ``reached``, with
/// ``reachable_alone`` telling whether a solve of its own reaches it. The GIL is released while it
/// solves; Ctrl-C stops it.
///
/// Args:
///     robots: One ``Robot`` for every target, or one per target (loaded to the tip that reaches
///         it; the robots must share the URDF root link and a planar base).
///     targets: The tips' goals, an (N, 4, 4) stack of poses.
///     simultaneous: Share every common joint (True) or the base only (False).
///     costmap: Keeps the base centre where this (inflated) costmap is free.
///     reachable_from: The robot's position (x, y): the base is kept where it can drive from
///         there. Needs ``costmap``.
///     scene: Obstacles every target's configuration keeps clear of (with the margins of
///         ``solve``); every robot needs a collision model. Pass the scene's floor map
///         (``Scene.to_costmap``, inflated) as ``costmap`` too: it keeps the base out of the
///         furniture, which restarts alone rarely do.
///     free: Task axes left unconstrained, the same for every target.
///     free_frame: ``"world"`` or ``"target"``.
///     q0: One start configuration per target, each (dof,) in its robot's joint order (the
///         shared joints must agree); None for the default start: every joint at mid-range, the
///         base at the origin, or on a costmap at the circle-sampled pose around the targets' mean
///         position.
///     options: How the solver is tuned; None for ``SolverOptions()`` (``record`` is not used).
///
/// Returns:
///     SharedBaseSolution: The base pose, each robot's configuration, and each target's errors.
///
/// Raises:
///     InputError: Bad robots (another URDF root, a fixed base, a joint name that means another
///         joint), targets, free axes, q0, scene or options.
///     UrdfError: A scene is given, but a robot has no collision model.
///     StartPoseError: q0 puts the base outside the region, or ``reachable_from`` is not free.
///     NoFreePoseError: On a costmap without q0, no circle sample around the targets is free.
///     KeyboardInterrupt: Ctrl-C while solving.
#[pyfunction]
#[pyo3(
    signature = (
        robots, targets, *, simultaneous = false, costmap = None, reachable_from = None, scene = None,
        free = None, free_frame = "world", q0 = None, options = None
    ),
    text_signature = "(robots, targets, *, simultaneous=False, costmap=None, reachable_from=None, scene=None, free=(), free_frame='world', q0=None, options=None)"
)]
#[allow(clippy::too_many_arguments)]
pub fn solve_shared_base(
    py: Python<'_>,
    robots: &Bound<'_, PyAny>,
    targets: &Bound<'_, PyAny>,
    simultaneous: bool,
    costmap: Option<&Bound<'_, PyAny>>,
    reachable_from: Option<&Bound<'_, PyAny>>,
    scene: Option<&Bound<'_, PyAny>>,
    free: Option<&Bound<'_, PyAny>>,
    free_frame: &str,
    q0: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyAny>>,
) -> PyResult<PySharedBaseSolution> {
    let free = FreeAxes::parse(free, free_frame)?;
    let tasks = poses(targets, "targets")?
        .into_iter()
        .enumerate()
        .map(|(i, frame)| free.task(frame).map_err(|err| crate::errors::row_error(i, &err)))
        .collect::<PyResult<Vec<Task>>>()?;
    let robots = robots_argument(robots, tasks.len())?;
    let starts = match q0.filter(|q| !q.is_none()) {
        None => None,
        Some(q0) => {
            let items: Vec<Bound<'_, PyAny>> = q0
                .try_iter()
                .map_err(|_| {
                    input_error(format!(
                        "q0 must be one configuration per target, got {}",
                        repr(q0)
                    ))
                })?
                .collect::<PyResult<_>>()?;
            if items.len() != tasks.len() {
                return Err(input_error(format!(
                    "q0 must hold one configuration per target: {} targets, {} configurations",
                    tasks.len(),
                    items.len()
                )));
            }
            let configurations = items
                .iter()
                .zip(&robots)
                .enumerate()
                .map(|(t, (item, robot))| {
                    finite_vector(item, &format!("q0[{t}]"), robot.dof()).map(DVector::from_vec)
                })
                .collect::<PyResult<Vec<_>>>()?;
            Some(configurations)
        }
    };
    let options = options_argument(options)?;
    let region = RegionArgs::parse(costmap, reachable_from)?;
    let scene = PyScene::argument(scene)?;
    let sharing = if simultaneous {
        Sharing::Simultaneous
    } else {
        Sharing::Sequential
    };
    let pending = Pending::default();
    let ctrl_c = || pending.signalled();
    let result = py.detach(|| {
        guarded(|| {
            let reachable = region.resolve()?;
            let refs: Vec<&basepose::Robot> = robots.iter().map(|r| r.as_ref()).collect();
            let mut shared = SharedBase::new(&refs, &tasks, sharing, options)?
                .within(region.within(reachable.as_ref()))
                .with_interrupt(&ctrl_c);
            if let Some(scene) = scene.as_deref() {
                shared = shared.with_scene(scene)?;
            }
            let start = match &starts {
                Some(configurations) => shared.merge(configurations)?,
                None => shared.default_start()?,
            };
            Ok((shared.solve(&start)?, shared.joint_names().to_vec()))
        })
    });
    if let Some(interrupt) = pending.take() {
        return Err(interrupt);
    }
    let (inner, names) = result?;
    Ok(PySharedBaseSolution { inner, names })
}

/// What ``solve_shared_base`` returns: the shared base pose, each robot's configuration, and
/// each target's errors.
#[pyclass(frozen, module = "basepose", name = "SharedBaseSolution")]
#[derive(Debug)]
pub struct PySharedBaseSolution {
    inner: SharedBaseSolution,
    names: Vec<String>,
}

#[pymethods]
impl PySharedBaseSolution {
    /// The base pose ``[x, y, theta]`` every target is reached from (theta in (-pi, pi]).
    #[getter]
    fn base_pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, &self.inner.base_pose())
    }

    /// One configuration per target, each in its robot's joint order (``Robot.joint_names``),
    /// base first: the same base in each, and with ``simultaneous`` the same value of every
    /// common joint.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyArray1<f64>>> {
        self.inner
            .configurations
            .iter()
            .map(|q| vector_to_py(py, q.as_slice()))
            .collect()
    }

    /// True only after the final check: every target within tolerance by FK, every joint within
    /// its limits, the base free, and with a scene every configuration clear of it.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.converged
    }

    /// How the solve ended (the names of ``Solution.status``).
    #[getter]
    fn status(&self) -> &'static str {
        self.inner.status.name()
    }

    /// What the result means, in a sentence: the status, and when targets are not reached, which
    /// ones and whether each is reached alone.
    #[getter]
    fn message(&self) -> String {
        self.inner.description()
    }

    /// Whether each target is within tolerance, (N,) bool.
    #[getter]
    fn reached<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_slice(py, &self.inner.reached)
    }

    /// When the solve did not converge, whether a solve of its own reaches each target (a target
    /// out of reach, or a set no one base pose reaches); None when it converged.
    #[getter]
    fn reachable_alone(&self) -> Option<Vec<bool>> {
        (!self.inner.converged).then(|| self.inner.reachable_alone.clone())
    }

    /// Each target's constrained position error norm (m), (N,).
    #[getter]
    fn position_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.position_errors)
    }

    /// Each target's constrained rotation error norm (rad), (N,).
    #[getter]
    fn rotation_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.rotation_errors)
    }

    /// The joint-limit cost H (k_i = 1) over every joint of the solve.
    #[getter]
    fn joint_limit_cost(&self) -> f64 {
        self.inner.joint_limit_cost
    }

    /// Updates over all attempts.
    #[getter]
    fn iterations(&self) -> usize {
        self.inner.iterations
    }

    /// Restarts from other base poses.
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

    /// Costmap queries the solve made.
    #[getter]
    fn costmap_queries(&self) -> usize {
        self.inner.costmap_queries
    }

    /// With a scene: the smallest distance of a checked pair over every target's configuration
    /// (m; negative for a penetration), the colliding pair's when there is one; None without a
    /// scene.
    #[getter]
    fn min_distance(&self) -> Option<f64> {
        self.inner.min_distance
    }

    /// The names of that pair (a link, and a link or an obstacle); None without a scene.
    #[getter]
    fn closest_pair(&self) -> Option<(String, String)> {
        self.inner.closest_pair.clone()
    }

    /// Collision queries the solve made (0 without a scene).
    #[getter]
    fn collision_queries(&self) -> usize {
        self.inner.collision_queries
    }

    /// The DoFs of the whole solve: the base, then every joint by name (``simultaneous``) or
    /// every target's joints as ``targets[t]/name``.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.names.clone()
    }

    /// The configuration of the whole solve, in ``joint_names`` order.
    #[getter]
    fn q_union<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.q.as_slice())
    }

    fn __len__(&self) -> usize {
        self.inner.reached.len()
    }

    fn __repr__(&self) -> String {
        let [x, y, theta] = self.inner.base_pose();
        format!(
            "SharedBaseSolution(converged={}, status={:?}, {} targets, {} reached, base=({x:.3}, {y:.3}, {theta:.3}), iterations={})",
            if self.inner.converged { "True" } else { "False" },
            self.inner.status.name(),
            self.inner.reached.len(),
            self.inner.reached.iter().filter(|&&r| r).count(),
            self.inner.iterations
        )
    }
}
