//! `basepose.SolverOptions`, `basepose.GridSearchOptions`, `basepose.PopulationSearchOptions`:
//! frozen wrappers over the Rust option structs. Defaults come from Rust at run time.

use basepose::{GridSearchOptions, JointLimitGain, PopulationSearchOptions, Score, SolverOptions};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict};
use pyo3::IntoPyObjectExt;

use crate::convert::{choice, count, float_array, integer, repr, shape_text, vector, vector_to_py};
use crate::errors::{guarded, input_error};

/// A float option: a Python number, not a bool.
fn number(value: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    if value.is_instance_of::<PyBool>() {
        return Err(input_error(format!("{what} must be a number, got {value}")));
    }
    value
        .extract::<f64>()
        .map_err(|_| input_error(format!("{what} must be a number, got {}", repr(value))))
}

/// A bool option: exactly True or False.
fn flag(value: &Bound<'_, PyAny>, what: &str) -> PyResult<bool> {
    if !value.is_instance_of::<PyBool>() {
        return Err(input_error(format!(
            "{what} must be True or False, got {}",
            repr(value)
        )));
    }
    value.extract()
}

/// One number for every element, or an array of them (1-D, any length; checked against the
/// robot at solve time).
fn scalar_or_array(value: &Bound<'_, PyAny>, what: &str) -> PyResult<Result<f64, Vec<f64>>> {
    if value.is_instance_of::<PyBool>() {
        return Err(input_error(format!(
            "{what} must be a number or an array, got {value}"
        )));
    }
    if let Ok(scalar) = value.extract::<f64>() {
        return Ok(Ok(scalar));
    }
    let array = float_array(value, what)?;
    match array.shape.as_slice() {
        [_] => Ok(Err(array.data)),
        shape => Err(input_error(format!(
            "{what} must be a number or a 1-D array, got shape {}",
            shape_text(shape)
        ))),
    }
}

const SCORES: &[(&str, Score)] = &[
    ("manipulability", Score::Manipulability),
    ("joint_limits", Score::JointLimits),
];

fn score_name(score: Score) -> &'static str {
    SCORES
        .iter()
        .find(|(_, s)| *s == score)
        .map_or("manipulability", |(n, _)| n)
}

/// `functools.partial(cls, **fields)`: how an options object pickles (through its own
/// keyword arguments).
fn reduce<'py>(
    py: Python<'py>,
    class: Bound<'py, pyo3::types::PyType>,
    fields: Bound<'py, PyDict>,
) -> PyResult<(Bound<'py, PyAny>, ())> {
    let partial = py.import("functools")?.getattr("partial")?;
    Ok((partial.call((class,), Some(&fields))?, ()))
}

/// `name=value, ...` for a repr.
fn fields_text(fields: &Bound<'_, PyDict>) -> PyResult<String> {
    let mut parts = Vec::new();
    for (key, value) in fields.iter() {
        let value = match value.cast::<numpy::PyUntypedArray>() {
            Ok(array) => array.call_method0("tolist")?.repr()?.to_string(),
            Err(_) => value.repr()?.to_string(),
        };
        parts.push(format!("{key}={value}"));
    }
    Ok(parts.join(", "))
}

/// Applies keyword arguments with `set`, naming the valid keywords for an unknown one.
fn apply<T>(
    inner: &mut T,
    changes: Option<&Bound<'_, PyDict>>,
    names: &[&str],
    what: &str,
    set: impl Fn(&mut T, &str, &Bound<'_, PyAny>) -> PyResult<()>,
) -> PyResult<()> {
    for (key, value) in changes.into_iter().flat_map(|c| c.iter()) {
        let key: String = key.extract()?;
        if !names.contains(&key.as_str()) {
            return Err(input_error(format!(
                "{what} has no option {key:?}; its options are: {}",
                names.join(", ")
            )));
        }
        set(inner, &key, &value)?;
    }
    Ok(())
}

const SOLVER_FIELDS: &[&str] = &[
    "weights",
    "task_gain",
    "dt",
    "joint_limit_gain",
    "tolerance",
    "bisection_tolerance",
    "max_iterations",
    "max_restarts",
    "max_linear_error",
    "max_angular_error",
    "max_joint_step",
    "null_space_fade",
    "literal_joint_limit_term",
    "twist_swing_error",
    "lock_joints_at_limits",
    "slide_along_obstacles",
    "record",
    "move_out_of_obstacle",
    "activation_distance",
    "collision_gain",
    "collision_margin",
    "self_collision",
    "collision_damper",
    "collisions_from_start",
    "collision_restarts",
    "time_limit",
];

/// Sets one field of `SolverOptions` from Python.
fn set_solver_field(o: &mut SolverOptions, name: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
    match name {
        "weights" => {
            o.weights = if v.is_none() {
                None
            } else {
                let array = float_array(v, "weights")?;
                match array.shape.as_slice() {
                    [_] => Some(array.data),
                    [] => {
                        return Err(input_error(format!(
                        "weights must be one positive number per DoF (a 1-D array), got the single number {}",
                        array.data[0]
                    )))
                    }
                    shape => {
                        return Err(input_error(format!(
                            "weights must be a 1-D array, one per DoF, got shape {}",
                            shape_text(shape)
                        )))
                    }
                }
            }
        }
        "task_gain" => {
            o.task_gain = match scalar_or_array(v, "task_gain")? {
                Ok(k) => [k; 6],
                Err(_) => {
                    let k = vector(v, "task_gain", 6)?;
                    [k[0], k[1], k[2], k[3], k[4], k[5]]
                }
            }
        }
        "joint_limit_gain" => {
            o.joint_limit_gain = match scalar_or_array(v, "joint_limit_gain")? {
                Ok(k) => JointLimitGain::Uniform(k),
                Err(k) => JointLimitGain::PerDof(k),
            }
        }
        "dt" => o.dt = number(v, name)?,
        "tolerance" => o.tolerance = number(v, name)?,
        "bisection_tolerance" => o.bisection_tolerance = number(v, name)?,
        "max_iterations" => o.max_iterations = count(v, name, 0, basepose::MAX_ITERATIONS)?,
        "max_restarts" => o.max_restarts = count(v, name, 0, 1000)?,
        "max_linear_error" => o.max_linear_error = number(v, name)?,
        "max_angular_error" => o.max_angular_error = number(v, name)?,
        "max_joint_step" => o.max_joint_step = number(v, name)?,
        "null_space_fade" => o.null_space_fade = number(v, name)?,
        "literal_joint_limit_term" => o.literal_joint_limit_term = flag(v, name)?,
        "twist_swing_error" => o.twist_swing_error = flag(v, name)?,
        "lock_joints_at_limits" => o.lock_joints_at_limits = flag(v, name)?,
        "slide_along_obstacles" => o.slide_along_obstacles = flag(v, name)?,
        "record" => o.record = flag(v, name)?,
        "move_out_of_obstacle" => o.move_out_of_obstacle = flag(v, name)?,
        "activation_distance" => o.activation_distance = number(v, name)?,
        "collision_gain" => o.collision_gain = number(v, name)?,
        "collision_margin" => o.collision_margin = number(v, name)?,
        "self_collision" => o.self_collision = flag(v, name)?,
        "collision_damper" => o.collision_damper = number(v, name)?,
        "collisions_from_start" => o.collisions_from_start = flag(v, name)?,
        "collision_restarts" => o.collision_restarts = count(v, name, 0, 1000)?,
        "time_limit" => o.time_limit = if v.is_none() { None } else { Some(number(v, name)?) },
        _ => unreachable!("names are checked against SOLVER_FIELDS"),
    }
    Ok(())
}

/// How the whole-body solver is tuned: every option of the loop, keyword-only.
///
/// ``SolverOptions()`` gives basepose's tuned defaults and ``SolverOptions.paper()`` the loop
/// exactly as the paper publishes it; ``options.replace(**changes)`` returns a copy with some
/// options changed. Options not given keep the preset's value, read from the Rust core at run
/// time (``repr(options)`` shows every value). Frozen, comparable with ``==``, picklable.
///
/// Args:
///     weights: The diagonal of W, one positive number per DoF: the cost of moving that DoF
///         (None: 1 for every DoF).
///     task_gain: K, one positive number for every task row, or six for ``[x y z roll pitch yaw]``.
///     dt: The integration step of eq. (5).
///     joint_limit_gain: The strength alpha of the joint-limit term (0 disables it), one number
///         or one per DoF: each step pulls a joint back by this fraction of its offset from
///         mid-range, whatever its range (stable below 2).
///     tolerance: Stop when the norm of the constrained error is below this (m and rad).
///     bisection_tolerance: How finely a base step blocked by the costmap is bisected (m).
///     max_iterations: The most iterations in all, restarts included (at most 10^8).
///     max_restarts: The most restarts from other base poses after an attempt stalls.
///     max_linear_error: The position error fed to a step is clipped to this norm (m; inf: off).
///     max_angular_error: The rotation error fed to a step is clipped to this norm (rad; inf: off).
///     max_joint_step: A step is scaled down so that no DoF moves more than this (inf: off).
///     null_space_fade: The joint-limit term fades out as |e| falls below this (0: no fading).
///     literal_joint_limit_term: Use eqs. (4) and (8) as printed, projected with N = I - J# J, with
///         k_i = alpha (q_max - q_min)^2 / 2 (the paper publishes no k_i), instead of the
///         projection in the metric in which the nullspace motion always lowers H.
///     twist_swing_error: With one rotation axis free, measure the rotation error as the smallest
///         rotation to any allowed orientation (False: the free row removed, as the paper does).
///     lock_joints_at_limits: Lock a joint pushed beyond a limit and recompute the step (False:
///         the paper's plain clamping, eq. 6).
///     slide_along_obstacles: Recompute a step the costmap truncated with the base sliding along
///         the obstacle (False: the paper's plain truncation).
///     record: Keep |e|, H and q of every iteration in ``Solution.trace``.
///     move_out_of_obstacle: Move a base that starts in an obstacle to the nearest free position
///         instead of raising ``StartPoseError``.
///     activation_distance: With a scene (``solve(..., scene=...)``): pairs closer than this
///         distance d_B (m) are pushed apart (eq. 9); must exceed ``collision_margin``.
///     collision_gain: The gain s of the collision cost ``g = s (d - d_B)^2`` of eq. (9), summed
///         over the pairs within d_B (eq. 10) and descended in the nullspace (>= 0; 0: off).
///     collision_margin: A link closer than this (m, >= 0) to an obstacle is a collision: the
///         final check refuses it and the steps keep every link this far from the scene. Two
///         links of the robot collide when they touch.
///     self_collision: Check the robot's links against each other (the pairs its collision
///         model keeps), not only against the scene.
///     collision_damper: The velocity damper on each pair within d_B, in [0, 1]: one step may
///         close a pair's gap to 1 mm beyond the margin by at most this fraction (0: off, the
///         paper's eq. 9 alone); a step that still ends closer than the margin is halved.
///     collisions_from_start: Evaluate the collision terms in every iteration, as the paper's
///         loop does; False checks collisions once the pose is reached and then repairs a pose
///         reached in collision while the task holds it.
///     collision_restarts: With a scene, the most restarts (in place of max_restarts); they
///         also start the arm from a seeded random posture and move a base that starts in an
///         obstacle to the nearest free position.
///     time_limit: The most seconds one solve may take (None: no limit): it then returns its
///         best attempt so far, within the limit plus one iteration, with status
///         ``"time_limit"`` unless that attempt passed the final check. ``solve_many``,
///         ``solve_best`` and the Ray batch apply it to each task. An answer stopped by the
///         clock depends on the machine's speed: not reproducible to the bit as others are.
///
/// Raises:
///     InputError: An option of the wrong type or out of its range, or an unknown option.
#[pyclass(frozen, eq, module = "basepose", name = "SolverOptions")]
#[derive(Debug, Clone, PartialEq)]
pub struct PySolverOptions {
    pub inner: SolverOptions,
}

impl PySolverOptions {
    /// The options from Python: the object, or the defaults for None.
    pub fn from_argument(options: Option<PyRef<'_, Self>>) -> SolverOptions {
        options.map_or_else(SolverOptions::default, |o| o.inner.clone())
    }

    fn checked(inner: SolverOptions) -> PyResult<Self> {
        guarded(|| inner.validate())?;
        Ok(PySolverOptions { inner })
    }

    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for name in SOLVER_FIELDS {
            dict.set_item(name, self.field(py, name)?)?;
        }
        Ok(dict)
    }

    fn field<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let o = &self.inner;
        match name {
            "weights" => o
                .weights
                .as_ref()
                .map(|w| vector_to_py(py, w))
                .into_bound_py_any(py),
            "task_gain" => vector_to_py(py, &o.task_gain).into_bound_py_any(py),
            "joint_limit_gain" => match &o.joint_limit_gain {
                JointLimitGain::Uniform(k) => k.into_bound_py_any(py),
                JointLimitGain::PerDof(k) => vector_to_py(py, k).into_bound_py_any(py),
            },
            "dt" => o.dt.into_bound_py_any(py),
            "tolerance" => o.tolerance.into_bound_py_any(py),
            "bisection_tolerance" => o.bisection_tolerance.into_bound_py_any(py),
            "max_iterations" => o.max_iterations.into_bound_py_any(py),
            "max_restarts" => o.max_restarts.into_bound_py_any(py),
            "max_linear_error" => o.max_linear_error.into_bound_py_any(py),
            "max_angular_error" => o.max_angular_error.into_bound_py_any(py),
            "max_joint_step" => o.max_joint_step.into_bound_py_any(py),
            "null_space_fade" => o.null_space_fade.into_bound_py_any(py),
            "literal_joint_limit_term" => o.literal_joint_limit_term.into_bound_py_any(py),
            "twist_swing_error" => o.twist_swing_error.into_bound_py_any(py),
            "lock_joints_at_limits" => o.lock_joints_at_limits.into_bound_py_any(py),
            "slide_along_obstacles" => o.slide_along_obstacles.into_bound_py_any(py),
            "record" => o.record.into_bound_py_any(py),
            "move_out_of_obstacle" => o.move_out_of_obstacle.into_bound_py_any(py),
            "activation_distance" => o.activation_distance.into_bound_py_any(py),
            "collision_gain" => o.collision_gain.into_bound_py_any(py),
            "collision_margin" => o.collision_margin.into_bound_py_any(py),
            "self_collision" => o.self_collision.into_bound_py_any(py),
            "collision_damper" => o.collision_damper.into_bound_py_any(py),
            "collisions_from_start" => o.collisions_from_start.into_bound_py_any(py),
            "collision_restarts" => o.collision_restarts.into_bound_py_any(py),
            "time_limit" => o.time_limit.into_bound_py_any(py),
            _ => unreachable!("names come from SOLVER_FIELDS"),
        }
    }
}

#[pymethods]
impl PySolverOptions {
    #[new]
    #[pyo3(signature = (**options), text_signature = "(*, weights=..., task_gain=..., dt=..., joint_limit_gain=..., tolerance=..., bisection_tolerance=..., max_iterations=..., max_restarts=..., max_linear_error=..., max_angular_error=..., max_joint_step=..., null_space_fade=..., literal_joint_limit_term=..., twist_swing_error=..., lock_joints_at_limits=..., slide_along_obstacles=..., record=..., move_out_of_obstacle=..., activation_distance=..., collision_gain=..., collision_margin=..., self_collision=..., collision_damper=..., collisions_from_start=..., collision_restarts=..., time_limit=...)")]
    fn new(options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut inner = SolverOptions::default();
        apply(
            &mut inner,
            options,
            SOLVER_FIELDS,
            "SolverOptions",
            set_solver_field,
        )?;
        Self::checked(inner)
    }

    /// The loop exactly as the paper publishes it (eqs. 4-8): plain clamping, plain truncation
    /// of blocked base steps, the full error in every step, no step scaling, no fading of the
    /// joint-limit term, no restarts; with a scene, collisions only through the nullspace cost
    /// of eqs. (9)-(10) in every iteration (no velocity damper).
    ///
    /// Returns:
    ///     SolverOptions: The paper's preset; change options with ``replace``.
    #[staticmethod]
    fn paper() -> Self {
        PySolverOptions {
            inner: SolverOptions::paper(),
        }
    }

    /// A copy with the given options changed (the same keywords as the constructor).
    ///
    /// Returns:
    ///     SolverOptions: The new options.
    ///
    /// Raises:
    ///     InputError: An option of the wrong type or out of its range, or an unknown option.
    #[pyo3(signature = (**changes), text_signature = "(self, /, *, weights=..., task_gain=..., dt=..., joint_limit_gain=..., tolerance=..., bisection_tolerance=..., max_iterations=..., max_restarts=..., max_linear_error=..., max_angular_error=..., max_joint_step=..., null_space_fade=..., literal_joint_limit_term=..., twist_swing_error=..., lock_joints_at_limits=..., slide_along_obstacles=..., record=..., move_out_of_obstacle=..., activation_distance=..., collision_gain=..., collision_margin=..., self_collision=..., collision_damper=..., collisions_from_start=..., collision_restarts=..., time_limit=...)")]
    fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut inner = self.inner.clone();
        apply(
            &mut inner,
            changes,
            SOLVER_FIELDS,
            "SolverOptions",
            set_solver_field,
        )?;
        Self::checked(inner)
    }

    /// Every option as a dict (the keywords that rebuild these options).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.fields(py)
    }

    /// The diagonal of W, or None for 1 on every DoF.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner.weights.as_ref().map(|w| vector_to_py(py, w))
    }

    /// K, one gain per task row ``[x y z roll pitch yaw]``, shape (6,).
    #[getter]
    fn task_gain<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, &self.inner.task_gain)
    }

    /// The joint-limit term's strength: one number, or an array with one per DoF.
    #[getter]
    fn joint_limit_gain<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field(py, "joint_limit_gain")
    }

    /// The integration step of eq. (5).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }

    /// The convergence threshold on the norm of the constrained error (m and rad).
    #[getter]
    fn tolerance(&self) -> f64 {
        self.inner.tolerance
    }

    /// The bisection tolerance of a blocked base step (m).
    #[getter]
    fn bisection_tolerance(&self) -> f64 {
        self.inner.bisection_tolerance
    }

    /// The most iterations in all, restarts included.
    #[getter]
    fn max_iterations(&self) -> usize {
        self.inner.max_iterations
    }

    /// The most restarts from other base poses.
    #[getter]
    fn max_restarts(&self) -> usize {
        self.inner.max_restarts
    }

    /// The clip of the position error fed to a step (m; inf: off).
    #[getter]
    fn max_linear_error(&self) -> f64 {
        self.inner.max_linear_error
    }

    /// The clip of the rotation error fed to a step (rad; inf: off).
    #[getter]
    fn max_angular_error(&self) -> f64 {
        self.inner.max_angular_error
    }

    /// The largest move of one DoF in a step (inf: off).
    #[getter]
    fn max_joint_step(&self) -> f64 {
        self.inner.max_joint_step
    }

    /// The error norm below which the joint-limit term fades out (0: no fading).
    #[getter]
    fn null_space_fade(&self) -> f64 {
        self.inner.null_space_fade
    }

    /// Whether eqs. (4) and (8) are used as printed.
    #[getter]
    fn literal_joint_limit_term(&self) -> bool {
        self.inner.literal_joint_limit_term
    }

    /// Whether a single free rotation's error is measured by twist-swing decomposition.
    #[getter]
    fn twist_swing_error(&self) -> bool {
        self.inner.twist_swing_error
    }

    /// Whether joints pushed beyond a limit are locked and the step recomputed.
    #[getter]
    fn lock_joints_at_limits(&self) -> bool {
        self.inner.lock_joints_at_limits
    }

    /// Whether a blocked base slides along the obstacle.
    #[getter]
    fn slide_along_obstacles(&self) -> bool {
        self.inner.slide_along_obstacles
    }

    /// Whether every iteration is kept in ``Solution.trace``.
    #[getter]
    fn record(&self) -> bool {
        self.inner.record
    }

    /// Whether a base starting in an obstacle is moved out first.
    #[getter]
    fn move_out_of_obstacle(&self) -> bool {
        self.inner.move_out_of_obstacle
    }

    /// With a scene: the distance d_B (m) within which a pair is pushed apart (eq. 9).
    #[getter]
    fn activation_distance(&self) -> f64 {
        self.inner.activation_distance
    }

    /// With a scene: the gain s of the collision cost ``s (d - d_B)^2`` (eq. 9; 0: off).
    #[getter]
    fn collision_gain(&self) -> f64 {
        self.inner.collision_gain
    }

    /// With a scene: a link closer than this (m) to an obstacle is a collision.
    #[getter]
    fn collision_margin(&self) -> f64 {
        self.inner.collision_margin
    }

    /// With a scene: whether the robot's links are checked against each other too.
    #[getter]
    fn self_collision(&self) -> bool {
        self.inner.self_collision
    }

    /// With a scene: the fraction of a pair's gap to the margin one step may close (0: off).
    #[getter]
    fn collision_damper(&self) -> f64 {
        self.inner.collision_damper
    }

    /// With a scene: whether the collision terms act in every iteration (the paper's loop)
    /// rather than once the pose is reached.
    #[getter]
    fn collisions_from_start(&self) -> bool {
        self.inner.collisions_from_start
    }

    /// With a scene: the most restarts (in place of ``max_restarts``).
    #[getter]
    fn collision_restarts(&self) -> usize {
        self.inner.collision_restarts
    }

    /// The most seconds one solve may take (None: no limit).
    #[getter]
    fn time_limit(&self) -> Option<f64> {
        self.inner.time_limit
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!("SolverOptions({})", fields_text(&self.fields(py)?)?))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, ())> {
        let py = slf.py();
        reduce(py, slf.get_type(), slf.get().fields(py)?)
    }
}

const GRID_FIELDS: &[&str] = &[
    "cell_size",
    "half_width",
    "heading_offsets",
    "restarts",
    "seed",
    "score",
    "ik",
];

fn set_grid_field(o: &mut GridSearchOptions, name: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
    match name {
        "cell_size" => o.cell_size = number(v, name)?,
        "half_width" => o.half_width = number(v, name)?,
        "heading_offsets" => o.heading_offsets = float_array(v, name)?.data,
        "restarts" => o.restarts = count(v, name, 0, 1_000_000)?,
        "seed" => o.seed = integer(v, name, 0, u64::MAX)?,
        "score" => o.score = choice(&v.extract::<String>()?, name, SCORES)?,
        "ik" => o.ik = ik_options(v)?,
        _ => unreachable!("names are checked against GRID_FIELDS"),
    }
    Ok(())
}

fn ik_options(value: &Bound<'_, PyAny>) -> PyResult<SolverOptions> {
    value
        .cast::<PySolverOptions>()
        .map(|o| o.get().inner.clone())
        .map_err(|_| input_error(format!("ik must be a SolverOptions, got {}", repr(value))))
}

/// How ``grid_search`` is tuned (grid search after Yamazaki et al. 2008), keyword-only; the
/// defaults come from the Rust core. Frozen, comparable, picklable.
///
/// Args:
///     cell_size: The grid spacing in x and y (m).
///     half_width: The grid covers the square ``object +- half_width`` (m).
///     heading_offsets: The headings tried in a cell, as offsets (rad) from facing the object;
///         each costs its own IK.
///     restarts: The number of random start cells of the hill climbing.
///     seed: The seed of the start-cell draw.
///     score: What a cell scores: ``"manipulability"`` or ``"joint_limits"`` (minus H).
///     ik: The ``SolverOptions`` of every per-cell arm IK.
///
/// Raises:
///     InputError: An option of the wrong type or out of its range, or an unknown option.
#[pyclass(frozen, eq, module = "basepose", name = "GridSearchOptions")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyGridSearchOptions {
    pub inner: GridSearchOptions,
}

impl PyGridSearchOptions {
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let o = &self.inner;
        let dict = PyDict::new(py);
        dict.set_item("cell_size", o.cell_size)?;
        dict.set_item("half_width", o.half_width)?;
        dict.set_item("heading_offsets", vector_to_py(py, &o.heading_offsets))?;
        dict.set_item("restarts", o.restarts)?;
        dict.set_item("seed", o.seed)?;
        dict.set_item("score", score_name(o.score))?;
        dict.set_item("ik", PySolverOptions { inner: o.ik.clone() })?;
        Ok(dict)
    }
}

#[pymethods]
impl PyGridSearchOptions {
    #[new]
    #[pyo3(signature = (**options), text_signature = "(*, cell_size=..., half_width=..., heading_offsets=..., restarts=..., seed=..., score=..., ik=...)")]
    fn new(options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut inner = GridSearchOptions::default();
        apply(
            &mut inner,
            options,
            GRID_FIELDS,
            "GridSearchOptions",
            set_grid_field,
        )?;
        Ok(PyGridSearchOptions { inner })
    }

    /// A copy with the given options changed.
    ///
    /// Returns:
    ///     GridSearchOptions: The new options.
    #[pyo3(signature = (**changes), text_signature = "(self, /, *, cell_size=..., half_width=..., heading_offsets=..., restarts=..., seed=..., score=..., ik=...)")]
    fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut inner = self.inner.clone();
        apply(
            &mut inner,
            changes,
            GRID_FIELDS,
            "GridSearchOptions",
            set_grid_field,
        )?;
        Ok(PyGridSearchOptions { inner })
    }

    /// Every option as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.fields(py)
    }

    /// The grid spacing (m).
    #[getter]
    fn cell_size(&self) -> f64 {
        self.inner.cell_size
    }

    /// Half the side of the searched square (m).
    #[getter]
    fn half_width(&self) -> f64 {
        self.inner.half_width
    }

    /// The heading offsets tried in a cell (rad).
    #[getter]
    fn heading_offsets<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, &self.inner.heading_offsets)
    }

    /// The number of random start cells.
    #[getter]
    fn restarts(&self) -> usize {
        self.inner.restarts
    }

    /// The seed of the start-cell draw.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    /// ``"manipulability"`` or ``"joint_limits"``.
    #[getter]
    fn score(&self) -> &'static str {
        score_name(self.inner.score)
    }

    /// The options of every per-cell arm IK.
    #[getter]
    fn ik(&self) -> PySolverOptions {
        PySolverOptions {
            inner: self.inner.ik.clone(),
        }
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!("GridSearchOptions({})", fields_text(&self.fields(py)?)?))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, ())> {
        let py = slf.py();
        reduce(py, slf.get_type(), slf.get().fields(py)?)
    }
}

const POPULATION_FIELDS: &[&str] = &[
    "population",
    "max_generations",
    "patience",
    "min_improvement",
    "margin",
    "heading_spread",
    "position_sigma",
    "heading_sigma",
    "crossover",
    "seed",
    "score",
    "ik",
];

fn set_population_field(o: &mut PopulationSearchOptions, name: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
    match name {
        "population" => o.population = count(v, name, 0, 1_000_000)?,
        "max_generations" => o.max_generations = count(v, name, 0, 1_000_000)?,
        "patience" => o.patience = count(v, name, 0, 1_000_000)?,
        "min_improvement" => o.min_improvement = number(v, name)?,
        "margin" => o.margin = number(v, name)?,
        "heading_spread" => o.heading_spread = number(v, name)?,
        "position_sigma" => o.position_sigma = number(v, name)?,
        "heading_sigma" => o.heading_sigma = number(v, name)?,
        "crossover" => o.crossover = number(v, name)?,
        "seed" => o.seed = integer(v, name, 0, u64::MAX)?,
        "score" => o.score = choice(&v.extract::<String>()?, name, SCORES)?,
        "ik" => o.ik = ik_options(v)?,
        _ => unreachable!("names are checked against POPULATION_FIELDS"),
    }
    Ok(())
}

/// How ``population_search`` is tuned (after Berenson et al. 2008), keyword-only; the defaults
/// come from the Rust core. Frozen, comparable, picklable.
///
/// Args:
///     population: The number of individuals (base poses).
///     max_generations: The most generations after the initial population.
///     patience: Stop after this many generations without ``min_improvement``.
///     min_improvement: The relative improvement of the best score that counts as progress.
///     margin: Initial positions are drawn within the arm's reach plus this (m).
///     heading_spread: Initial headings are drawn within this of facing the object (rad).
///     position_sigma: The standard deviation of the mutation of x and y (m).
///     heading_sigma: The standard deviation of the mutation of theta (rad).
///     crossover: The probability that a child blends two parents.
///     seed: The seed of all random draws.
///     score: What an individual scores: ``"manipulability"`` or ``"joint_limits"``.
///     ik: The ``SolverOptions`` of every per-individual arm IK.
///
/// Raises:
///     InputError: An option of the wrong type or out of its range, or an unknown option.
#[pyclass(frozen, eq, module = "basepose", name = "PopulationSearchOptions")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyPopulationSearchOptions {
    pub inner: PopulationSearchOptions,
}

impl PyPopulationSearchOptions {
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let o = &self.inner;
        let dict = PyDict::new(py);
        dict.set_item("population", o.population)?;
        dict.set_item("max_generations", o.max_generations)?;
        dict.set_item("patience", o.patience)?;
        dict.set_item("min_improvement", o.min_improvement)?;
        dict.set_item("margin", o.margin)?;
        dict.set_item("heading_spread", o.heading_spread)?;
        dict.set_item("position_sigma", o.position_sigma)?;
        dict.set_item("heading_sigma", o.heading_sigma)?;
        dict.set_item("crossover", o.crossover)?;
        dict.set_item("seed", o.seed)?;
        dict.set_item("score", score_name(o.score))?;
        dict.set_item("ik", PySolverOptions { inner: o.ik.clone() })?;
        Ok(dict)
    }
}

#[pymethods]
impl PyPopulationSearchOptions {
    #[new]
    #[pyo3(signature = (**options), text_signature = "(*, population=..., max_generations=..., patience=..., min_improvement=..., margin=..., heading_spread=..., position_sigma=..., heading_sigma=..., crossover=..., seed=..., score=..., ik=...)")]
    fn new(options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut inner = PopulationSearchOptions::default();
        apply(
            &mut inner,
            options,
            POPULATION_FIELDS,
            "PopulationSearchOptions",
            set_population_field,
        )?;
        guarded(|| inner.validate())?;
        Ok(PyPopulationSearchOptions { inner })
    }

    /// A copy with the given options changed.
    ///
    /// Returns:
    ///     PopulationSearchOptions: The new options.
    #[pyo3(signature = (**changes), text_signature = "(self, /, *, population=..., max_generations=..., patience=..., min_improvement=..., margin=..., heading_spread=..., position_sigma=..., heading_sigma=..., crossover=..., seed=..., score=..., ik=...)")]
    fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut inner = self.inner.clone();
        apply(
            &mut inner,
            changes,
            POPULATION_FIELDS,
            "PopulationSearchOptions",
            set_population_field,
        )?;
        guarded(|| inner.validate())?;
        Ok(PyPopulationSearchOptions { inner })
    }

    /// Every option as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.fields(py)
    }

    /// The number of individuals.
    #[getter]
    fn population(&self) -> usize {
        self.inner.population
    }

    /// The most generations.
    #[getter]
    fn max_generations(&self) -> usize {
        self.inner.max_generations
    }

    /// Generations without improvement before stopping.
    #[getter]
    fn patience(&self) -> usize {
        self.inner.patience
    }

    /// The relative improvement that counts as progress.
    #[getter]
    fn min_improvement(&self) -> f64 {
        self.inner.min_improvement
    }

    /// The margin beyond the reach of the initial positions (m).
    #[getter]
    fn margin(&self) -> f64 {
        self.inner.margin
    }

    /// The spread of the initial headings (rad).
    #[getter]
    fn heading_spread(&self) -> f64 {
        self.inner.heading_spread
    }

    /// The mutation's standard deviation in x and y (m).
    #[getter]
    fn position_sigma(&self) -> f64 {
        self.inner.position_sigma
    }

    /// The mutation's standard deviation in theta (rad).
    #[getter]
    fn heading_sigma(&self) -> f64 {
        self.inner.heading_sigma
    }

    /// The crossover probability.
    #[getter]
    fn crossover(&self) -> f64 {
        self.inner.crossover
    }

    /// The seed of all random draws.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    /// ``"manipulability"`` or ``"joint_limits"``.
    #[getter]
    fn score(&self) -> &'static str {
        score_name(self.inner.score)
    }

    /// The options of every per-individual arm IK.
    #[getter]
    fn ik(&self) -> PySolverOptions {
        PySolverOptions {
            inner: self.inner.ik.clone(),
        }
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "PopulationSearchOptions({})",
            fields_text(&self.fields(py)?)?
        ))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, ())> {
        let py = slf.py();
        reduce(py, slf.get_type(), slf.get().fields(py)?)
    }
}
