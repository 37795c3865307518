//! `basepose.SolverOptions`, `basepose.GridSearchOptions`, `basepose.PopulationSearchOptions`:
//! frozen wrappers over the Rust option structs. Defaults come from Rust at run time.
//!
//! Each class is one [`options_class!`] table with a row per option (its name, its [`Codec`]
//! and its getter's doc); the table makes the keywords, the getters, `to_dict`, `replace`, the
//! repr, the pickling and the text signatures, and every constructor and `replace` checks the
//! result with the core's `validate`.

mod codec;

use basepose::{GridSearchOptions, PopulationSearchOptions, SolverOptions, MAX_ITERATIONS};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};

use crate::errors::{guarded, input_error};
use codec::{
    Codec, Count, Flag, Floats, Ik, JointLimitGain, Number, OptionalNumber, ScoreName, Seed, TaskGain,
    Weights,
};

/// The error for a keyword that is none of `class`'s options, naming them.
fn unknown(class: &str, key: &str, names: &[&str]) -> PyErr {
    input_error(format!(
        "{class} has no option {key:?}; its options are: {}",
        names.join(", ")
    ))
}

/// `name=value, ...` for a repr (arrays as lists).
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

/// `functools.partial(class, **fields)`: how an options object pickles (through its own
/// keyword arguments).
fn reduce<'py>(class: Bound<'py, PyType>, fields: Bound<'py, PyDict>) -> PyResult<(Bound<'py, PyAny>, ())> {
    let partial = class.py().import("functools")?.getattr("partial")?;
    Ok((partial.call((class,), Some(&fields))?, ()))
}

/// A frozen pyclass `$class` named `$name` over the core's `$inner`, from its doc comment and
/// one row `option: Codec, "getter doc";` per field of `$inner` (in the keywords' order), with
/// the extra `methods` given.
macro_rules! options_class {
    (
        $(#[$doc:meta])*
        class $class:ident($inner:ty) as $name:literal {
            $($field:ident: $codec:ty, $field_doc:literal;)*
        }
        $(methods { $($methods:tt)* })?
    ) => {
        #[doc = concat!($name, "(*", $(", ", stringify!($field), "=..."),*, ")\n--\n")]
        $(#[$doc])*
        #[pyclass(frozen, eq, module = "basepose", name = $name)]
        #[derive(Debug, Clone, PartialEq)]
        pub struct $class {
            pub inner: $inner,
        }

        impl $class {
            /// The options, in the order of the keywords.
            const FIELDS: &'static [&'static str] = &[$(stringify!($field)),*];

            /// `inner` with the keyword arguments `changes`, checked by the core.
            fn changed(mut inner: $inner, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                for (key, value) in changes.into_iter().flat_map(|c| c.iter()) {
                    let key: String = key.extract()?;
                    match key.as_str() {
                        $(stringify!($field) => {
                            inner.$field = <$codec as Codec<_>>::read(&value, stringify!($field))?
                        })*
                        _ => return Err(unknown($name, &key, Self::FIELDS)),
                    }
                }
                guarded(|| inner.validate())?;
                Ok(Self { inner })
            }

            fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                let dict = PyDict::new(py);
                $(dict.set_item(
                    stringify!($field),
                    <$codec as Codec<_>>::write(py, &self.inner.$field)?,
                )?;)*
                Ok(dict)
            }
        }

        #[pymethods]
        impl $class {
            #[new]
            #[pyo3(signature = (**options), text_signature = None)]
            fn new(options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                Self::changed(<$inner>::default(), options)
            }

            #[doc = concat!("replace($self, /, *", $(", ", stringify!($field), "=..."),*, ")\n--\n")]
            /// A copy with the given options changed (the same keywords as the constructor).
            ///
            /// Returns:
            #[doc = concat!("    ", $name, ": The new options.")]
            ///
            /// Raises:
            ///     InputError: An option of the wrong type or out of its range, or an unknown option.
            #[pyo3(signature = (**changes), text_signature = None)]
            fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                Self::changed(self.inner.clone(), changes)
            }

            /// Every option as a dict (the keywords that rebuild these options).
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                self.fields(py)
            }

            $(
                #[doc = $field_doc]
                #[getter]
                fn $field<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    <$codec as Codec<_>>::write(py, &self.inner.$field)
                }
            )*

            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                Ok(format!("{}({})", $name, fields_text(&self.fields(py)?)?))
            }

            fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, ())> {
                reduce(slf.get_type(), slf.get().fields(slf.py())?)
            }

            $($($methods)*)?
        }
    };
}

options_class! {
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
    ///     time_limit: The most seconds one solve may take (None: no limit): it then returns its
    ///         best attempt so far, within the limit plus one iteration, with status
    ///         ``"time_limit"`` unless that attempt passed the final check. ``solve_many``,
    ///         ``solve_best`` and the Ray batch apply it to each task. An answer stopped by the
    ///         clock depends on the machine's speed: not reproducible to the bit as others are.
    ///
    /// Collision options (with a scene):
    ///     activation_distance: In a solve with a scene (``solve(..., scene=...)``), pairs closer
    ///         than this distance d_B (m) are pushed apart (eq. 9); must exceed
    ///         ``collision_margin``.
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
    ///     collision_restarts: The most restarts of a solve with a scene (in place of
    ///         max_restarts); they also start the arm from a seeded random posture and move a base
    ///         that starts in an obstacle to the nearest free position.
    ///
    /// Raises:
    ///     InputError: An option of the wrong type or out of its range, or an unknown option.
    class PySolverOptions(SolverOptions) as "SolverOptions" {
        weights: Weights, "The diagonal of W, or None for 1 on every DoF.";
        task_gain: TaskGain, "K, one gain per task row ``[x y z roll pitch yaw]``, shape (6,).";
        dt: Number, "The integration step of eq. (5).";
        joint_limit_gain: JointLimitGain,
            "The joint-limit term's strength: one number, or an array with one per DoF.";
        tolerance: Number,
            "The convergence threshold on the norm of the constrained error (m and rad).";
        bisection_tolerance: Number, "The bisection tolerance of a blocked base step (m).";
        max_iterations: Count<0, MAX_ITERATIONS>, "The most iterations in all, restarts included.";
        max_restarts: Count<0, 1000>, "The most restarts from other base poses.";
        max_linear_error: Number, "The clip of the position error fed to a step (m; inf: off).";
        max_angular_error: Number, "The clip of the rotation error fed to a step (rad; inf: off).";
        max_joint_step: Number, "The largest move of one DoF in a step (inf: off).";
        null_space_fade: Number,
            "The error norm below which the joint-limit term fades out (0: no fading).";
        literal_joint_limit_term: Flag, "Whether eqs. (4) and (8) are used as printed.";
        twist_swing_error: Flag,
            "Whether a single free rotation's error is measured by twist-swing decomposition.";
        lock_joints_at_limits: Flag,
            "Whether joints pushed beyond a limit are locked and the step recomputed.";
        slide_along_obstacles: Flag, "Whether a blocked base slides along the obstacle.";
        record: Flag, "Whether every iteration is kept in ``Solution.trace``.";
        move_out_of_obstacle: Flag, "Whether a base starting in an obstacle is moved out first.";
        activation_distance: Number,
            "With a scene: the distance d_B (m) within which a pair is pushed apart (eq. 9).";
        collision_gain: Number,
            "With a scene: the gain s of the collision cost ``s (d - d_B)^2`` (eq. 9; 0: off).";
        collision_margin: Number,
            "With a scene: a link closer than this (m) to an obstacle is a collision.";
        self_collision: Flag,
            "With a scene: whether the robot's links are checked against each other too.";
        collision_damper: Number,
            "With a scene: the fraction of a pair's gap to the margin one step may close (0: off).";
        collisions_from_start: Flag,
            "With a scene: whether the collision terms act in every iteration (the paper's loop)
rather than once the pose is reached.";
        collision_restarts: Count<0, 1000>,
            "With a scene: the most restarts (in place of ``max_restarts``).";
        time_limit: OptionalNumber, "The most seconds one solve may take (None: no limit).";
    }
    methods {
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
    }
}

options_class! {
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
    class PyGridSearchOptions(GridSearchOptions) as "GridSearchOptions" {
        cell_size: Number, "The grid spacing (m).";
        half_width: Number, "Half the side of the searched square (m).";
        heading_offsets: Floats, "The heading offsets tried in a cell (rad).";
        restarts: Count<0, 1_000_000>, "The number of random start cells.";
        seed: Seed, "The seed of the start-cell draw.";
        score: ScoreName, "``\"manipulability\"`` or ``\"joint_limits\"``.";
        ik: Ik, "The options of every per-cell arm IK.";
    }
}

options_class! {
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
    class PyPopulationSearchOptions(PopulationSearchOptions) as "PopulationSearchOptions" {
        population: Count<0, 1_000_000>, "The number of individuals.";
        max_generations: Count<0, 1_000_000>, "The most generations.";
        patience: Count<0, 1_000_000>, "Generations without improvement before stopping.";
        min_improvement: Number, "The relative improvement that counts as progress.";
        margin: Number, "The margin beyond the reach of the initial positions (m).";
        heading_spread: Number, "The spread of the initial headings (rad).";
        position_sigma: Number, "The mutation's standard deviation in x and y (m).";
        heading_sigma: Number, "The mutation's standard deviation in theta (rad).";
        crossover: Number, "The crossover probability.";
        seed: Seed, "The seed of all random draws.";
        score: ScoreName, "``\"manipulability\"`` or ``\"joint_limits\"``.";
        ik: Ik, "The options of every per-individual arm IK.";
    }
}
