//! The base-pose solver: one whole-body IK solve (the paper's section II).
//!
//! Each iteration evaluates the tip pose and Jacobian, and takes the step of eq. (4):
//!
//! `qdot = J# K e - N W^-1 (dH/dq)^T`, with `J# = W^-1 J^T (J W^-1 J^T)^-1`, `N = I - J# J`,
//!
//! then `q += qdot dt` (eq. 5), clamps bounded joints to their limits (eq. 6) and, when a
//! [`FreeSpace`] (a costmap) is given, truncates the base's x/y step by bisection so that the base
//! centre stays free (section II-E). Only the constrained task rows take part (section III-C).
//!
//! Beyond the paper, so that a solve almost never fails on a reachable target
//! ([`SolverOptions::paper`] turns all of it off):
//! - a joint at a limit that the step would push further is locked and the step recomputed
//!   (plain clamping cuts that joint's share and leaves the others short, so the loop stalls);
//! - the joint-limit gradient is preconditioned by `range^2 / 2` and projected in the matching
//!   metric, so that it pulls every joint by the same fraction of its offset and always lowers H
//!   (see `Solver::weighted_step`); it fades out below |e| = `null_space_fade`;
//! - a base step blocked by the costmap is recomputed with the base sliding along the obstacle,
//!   so that the arm takes over what the base cannot do;
//! - the task error fed to the step is clipped (`max_linear_error`, `max_angular_error`) and the
//!   whole step is scaled down when a joint would move more than `max_joint_step`: far from the
//!   target a full Newton step overshoots, near it the clipping is inactive and convergence is
//!   quadratic;
//! - when `J W^-1 J^T` is ill-conditioned (a singular arm) the step falls back to damped least
//!   squares, and the solution counts the iterations that did;
//! - an attempt that stalls is restarted from another base pose around the target (and the arm at
//!   mid-range), with the joint-limit term halved at each restart; every iteration of every
//!   attempt counts against `max_iterations`.
//!
//! A task with an approach ([`Task::with_approach`]) is solved as several targets sharing the base
//! (`approach.rs`), with the straight path between them densified and checked
//! (`approach_path.rs`).

mod approach;
mod approach_path;
mod batch;
mod collision;
mod constrained;
mod inside;
mod kernel;
mod linalg;
mod options;
mod recent;
mod restarts;
mod search;
mod shared;
mod solution;
mod start;

mod step;
mod tolerance;
mod tolerance_check;
mod tolerance_solve;
mod tolerance_space;

use crate::interrupt::{Interrupt, INTERRUPT_CHECK_INTERVAL};
pub use approach_path::{
    APPROACH_POSITION_TOLERANCE, APPROACH_PRISMATIC_STEP, APPROACH_REVOLUTE_STEP,
    APPROACH_ROTATION_TOLERANCE, APPROACH_STEP,
};
pub(crate) use batch::{in_turns, Workers};
pub use options::{JointLimitGain, SolverOptions, DEFAULT_JOINT_LIMIT_GAIN, MAX_ITERATIONS};
pub use shared::{SharedBase, SharedBaseSolution, Sharing};
pub use solution::{Solution, Status, TraceRow, RECENT_ITERATIONS};
pub use tolerance::{
    base_tolerance_offsets, BaseToleranceCheck, BASE_TOLERANCE_SAMPLES, MAX_BASE_TOLERANCE_ANGLE,
    MAX_BASE_TOLERANCE_XY,
};

use nalgebra::{DVector, Vector2};

use crate::error::{Error, Result};
use crate::map::free_space::{CountingFreeSpace, FreeSpace};
use crate::robot::Robot;
use crate::scene::Scene;
use crate::task::Task;
use search::Search;

/// A solver configured once for a robot (and optionally a costmap), reused for many solves.
///
/// # Example
/// ```
/// use basepose::{Base, Robot, Solver, SolverOptions, Task};
///
/// let urdf = r#"<robot name="arm">
///   <link name="root"/><link name="upper"/><link name="tool"/>
///   <joint name="lift" type="prismatic">
///     <parent link="root"/><child link="upper"/><axis xyz="0 0 1"/>
///     <limit lower="0.2" upper="1.2" effort="1" velocity="1"/>
///   </joint>
///   <joint name="tool_joint" type="fixed">
///     <parent link="upper"/><child link="tool"/><origin xyz="0.4 0 0"/>
///   </joint>
/// </robot>"#;
/// let robot = Robot::from_urdf_str(urdf, "tool", Base::Planar)?;
/// // Reach a point 2 m ahead at 0.9 m height, facing left (base and lift must move).
/// let goal = robot.fk(&[2.0, 1.0, 1.57, 0.9])?;
/// let solver = Solver::new(&robot, SolverOptions::default())?;
/// let solution = solver.solve(&Task::new(goal)?, robot.mid_configuration().as_slice())?;
/// assert!(solution.converged);
/// let [x, y, _theta] = solution.base_pose().expect("a planar base");
/// assert!((x - 2.0).abs() < 1e-4 && (y - 1.0).abs() < 1e-4);
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Clone)]
pub struct Solver<'a> {
    robot: &'a Robot,
    free_space: Option<&'a dyn FreeSpace>,
    scene: Option<&'a Scene>,
    interrupt: Option<&'a dyn Interrupt>,
    options: SolverOptions,
    inverse_weights: DVector<f64>,
    /// The pull of the joint-limit term on joint i is this times `q_i - q_i0` (0 where
    /// unbounded): alpha_i (for the literal eq. (8) too, whose k_i are `alpha_i range^2 / 2`).
    limit_gradient_scale: DVector<f64>,
    /// P_i of the nullspace metric (see `Solver::weighted_step`): `(q_max - q_min)^2 / 2` for
    /// bounded joints, 1 elsewhere; `None` for the literal eq. (4), which projects with W alone.
    null_space_metric: Option<DVector<f64>>,
    /// `1 / (q_max - q_min)^2`, 0 where unbounded: H with k_i = 1.
    limit_cost_scale: DVector<f64>,
    centres: DVector<f64>,
    /// Where the tip is, in the base frame's ground plane, at mid-range: a base pose that puts
    /// the target there is a good restart.
    reach: Vector2<f64>,
    /// The base tolerance (dx, dy, dtheta) a solve must leave room for (`tolerance.rs`).
    base_tolerance: Option<[f64; 3]>,
    /// Whether the base stays where the start puts it (an arm-only solve, `tolerance.rs`).
    base_locked: bool,
}

impl std::fmt::Debug for Solver<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solver")
            .field("robot", &self.robot.name())
            .field("free_space", &self.free_space.is_some())
            .field("scene", &self.scene.map(Scene::len))
            .field("interrupt", &self.interrupt.is_some())
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}

impl<'a> Solver<'a> {
    /// A solver for `robot` without a costmap.
    ///
    /// # Errors
    /// Those of [`SolverOptions::validate_for`].
    pub fn new(robot: &'a Robot, options: SolverOptions) -> Result<Self> {
        options.validate_for(robot)?;
        let n = robot.dof();
        let inverse_weights = match &options.weights {
            Some(w) => DVector::from_iterator(n, w.iter().map(|w| 1.0 / w)),
            None => DVector::from_element(n, 1.0),
        };
        let gains: Vec<f64> = match &options.joint_limit_gain {
            JointLimitGain::Uniform(k) => vec![*k; n],
            JointLimitGain::PerDof(k) => k.clone(),
        };
        let cost_scale = |i: usize| {
            let d = &robot.dofs()[i];
            let range = d.upper - d.lower;
            if d.is_bounded() && range > 0.0 {
                1.0 / (range * range)
            } else {
                0.0
            }
        };
        let limit_cost_scale = DVector::from_fn(n, |i, _| cost_scale(i));
        let literal = options.literal_joint_limit_term;
        let limit_gradient_scale = DVector::from_fn(n, |i, _| match cost_scale(i) {
            0.0 => 0.0,
            _ => gains[i],
        });
        let null_space_metric = (!literal).then(|| {
            DVector::from_fn(n, |i, _| match cost_scale(i) {
                c if c > 0.0 => 0.5 / c,
                _ => 1.0,
            })
        });
        Ok(Solver {
            reach: Vector2::from(robot.mid_reach()),
            null_space_metric,
            robot,
            free_space: None,
            scene: None,
            interrupt: None,
            centres: robot.mid_configuration(),
            options,
            inverse_weights,
            limit_gradient_scale,
            limit_cost_scale,
            base_tolerance: None,
            base_locked: false,
        })
    }

    /// Keeps the base centre inside `free_space` (a costmap inflated by the robot's radius).
    pub fn with_free_space(mut self, free_space: &'a dyn FreeSpace) -> Self {
        self.free_space = Some(free_space);
        self
    }

    /// Keeps the whole body clear of `scene`'s obstacles, and of itself when
    /// [`SolverOptions::self_collision`] is on: the pairs within
    /// [`SolverOptions::activation_distance`] are pushed apart by the cost of eqs. (9)-(10) in the
    /// nullspace and held apart by velocity dampers ([`SolverOptions::collision_damper`]), and
    /// `converged` needs every checked pair at least [`SolverOptions::collision_margin`] apart.
    /// Give an empty scene for self-collision alone. Scene and map share one frame: with a
    /// costmap ([`Solver::with_free_space`], given first), the scene must be in `map`.
    ///
    /// ```
    /// use basepose::{AxesFrame, Frame, RobotBuilder, Scene, Solver, SolverOptions, Task, TaskAxis};
    /// use nalgebra::{Isometry3, Matrix3, Vector3};
    ///
    /// // A base with a one-joint arm, 0.5 m long at shoulder height 0.5 m.
    /// let urdf = r#"<robot name="arm">
    ///   <link name="base"><collision><origin xyz="0 0 0.1"/><geometry><box size="0.4 0.4 0.2"/></geometry></collision></link>
    ///   <link name="upper"><collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.05 0.05"/></geometry></collision></link>
    ///   <link name="tip"/>
    ///   <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><origin xyz="0 0 0.5"/>
    ///     <axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="1" velocity="1"/></joint>
    ///   <joint name="hand" type="fixed"><parent link="upper"/><child link="tip"/><origin xyz="0.5 0 0"/></joint>
    /// </robot>"#;
    /// let robot = RobotBuilder::from_str(urdf, "tip").build()?;
    /// let mut scene = Scene::new();
    /// scene.add_box("table", [0.6, 1.0, 0.05], Isometry3::translation(1.5, 0.0, 0.3))?;
    /// // The tip 15 cm over the table, in any orientation.
    /// let target = Frame { rotation: Matrix3::identity(), translation: Vector3::new(1.4, 0.0, 0.475) };
    /// let any = [TaskAxis::Roll, TaskAxis::Pitch, TaskAxis::Yaw];
    /// let task = Task::new(target)?.with_free(&any, AxesFrame::World)?;
    /// let solver = Solver::new(&robot, SolverOptions::default())?.with_scene(&scene)?;
    /// let solution = solver.solve(&task, robot.mid_configuration().as_slice())?;
    /// assert!(solution.converged);
    /// let (clearance, (link, obstacle)) = solution.nearest_obstacle.clone().unwrap();
    /// assert!(clearance >= SolverOptions::default().collision_margin && obstacle == "table", "{link}");
    /// # Ok::<(), basepose::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::NoCollisionModel`] when the robot has no collision model;
    /// [`Error::SceneFrame`] for a scene in another frame than the costmap's `map`.
    pub fn with_scene(mut self, scene: &'a Scene) -> Result<Self> {
        if self.robot.collision_model().is_none() {
            return Err(Error::NoCollisionModel {
                robot: self.robot.name().to_string(),
            });
        }
        if self.free_space.is_some() && scene.frame_id() != "map" {
            return Err(Error::SceneFrame {
                frame: scene.frame_id().to_string(),
            });
        }
        self.scene = Some(scene);
        Ok(self)
    }

    /// The scene the solver keeps clear of, if any.
    pub fn scene(&self) -> Option<&'a Scene> {
        self.scene
    }

    /// Asks `interrupt` every [`INTERRUPT_CHECK_INTERVAL`] iterations, and before each task of a
    /// batch, whether to stop ([`Error::Interrupted`]).
    pub fn with_interrupt(mut self, interrupt: &'a dyn Interrupt) -> Self {
        self.interrupt = Some(interrupt);
        self
    }

    /// The options this solver was built with.
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// The joint-limit cost H of eq. (7) with k_i = 1.
    pub fn joint_limit_cost(&self, q: &[f64]) -> f64 {
        q.iter()
            .zip(self.centres.iter())
            .zip(self.limit_cost_scale.iter())
            .map(|((q, c), s)| s * (q - c) * (q - c))
            .sum()
    }

    /// The solution of a task that could not start from `q`: [`Status::NoFreeStart`], `q` as
    /// given (its base angle wrapped), its errors and cost, and no iterations. What a batch
    /// reports for a row whose start failed, so that the other rows are kept.
    pub fn unstarted(&self, task: &Task, q: &[f64]) -> Solution {
        let mut q = DVector::from_column_slice(q);
        if self.robot.base() == crate::robot::Base::Planar && q.len() > 2 {
            q[2] = crate::check::wrap_angle(q[2]);
        }
        let tip = self.robot.fk_unchecked(q.as_slice());
        let twist_swing = self.options.twist_swing_error;
        let (position_error, rotation_error) = task.error_norms_with(&tip, twist_swing);
        Solution {
            joint_limit_cost: self.joint_limit_cost(q.as_slice()),
            q,
            base: self.robot.base(),
            converged: false,
            status: Status::NoFreeStart,
            iterations: 0,
            restarts: 0,
            damped_iterations: 0,
            truncated_iterations: 0,
            costmap_queries: 0,
            position_error,
            rotation_error,
            min_distance: None,
            closest_pair: None,
            nearest_obstacle: None,
            nearest_self: None,
            target_obstacle: None,
            collision_queries: 0,
            trace: Vec::new(),
            base_tolerance: None,
            approach_path: None,
        }
    }

    /// Solves `task` from the start configuration `q0`. Pure: changes nothing but its result.
    ///
    /// With an approach ([`Task::with_approach`]) the solve converges only with
    /// [`Solution::approach_path`]: the target, the pre-grasp pose and points between them are
    /// solved for one base pose together, and each such answer is densified with the base locked
    /// ([`Status::ApproachBlocked`] when the target is reached but no straight approach is found).
    ///
    /// # Errors
    /// [`Error::Shape`] / [`Error::NonFinite`] for a bad `q0`; [`Error::StartInObstacle`] when
    /// the base starts in an obstacle (unless [`SolverOptions::move_out_of_obstacle`]);
    /// [`Error::NoFreeSpace`] when it cannot be moved out; [`Error::Interrupted`] when the
    /// solver's [`Interrupt`] asked it to stop.
    pub fn solve(&self, task: &Task, q0: &[f64]) -> Result<Solution> {
        if let Some(tolerance) = self.base_tolerance {
            return self.solve_with_base_tolerance(task, q0, tolerance);
        }
        self.solve_plain(task, q0)
    }

    /// [`Solver::solve`] without the base tolerance.
    fn solve_plain(&self, task: &Task, q0: &[f64]) -> Result<Solution> {
        if task.approach().is_some() {
            return self.solve_with_approach(task, q0);
        }
        let Some(space) = self.free_space else {
            return self.solve_in(task, q0, None);
        };
        // The queries are counted per solve, so the solve sees the space through a counter.
        let counted = CountingFreeSpace::new(space);
        let mut solution = self.solve_in(task, q0, Some(&counted))?;
        solution.costmap_queries = counted.queries();
        Ok(solution)
    }

    /// [`Solver::solve`] with the base kept in `free_space` (the solver's own, counted).
    fn solve_in(&self, task: &Task, q0: &[f64], free_space: Option<&dyn FreeSpace>) -> Result<Solution> {
        self.robot.check_configuration(q0)?;
        if let Some(index) = q0.iter().position(|v| v.abs() > crate::task::MAX_TARGET_DISTANCE) {
            return Err(Error::InvalidValue {
                what: format!("q0[{index}] ({})", self.robot.dofs()[index].name),
                value: q0[index],
                requirement: format!("must be within +-{:.0e}", crate::task::MAX_TARGET_DISTANCE),
            });
        }
        if let Some(scene) = self.scene {
            if let Some((obstacle, depth)) =
                inside::target_in_obstacle(scene, task, self.options.collision_margin)
            {
                let mut solution = self.unstarted(task, q0);
                solution.status = Status::TargetInObstacle;
                solution.target_obstacle = Some((obstacle, depth));
                return Ok(solution);
            }
        }
        let mut start = DVector::from_column_slice(q0);
        self.robot.clamp(start.as_mut_slice());
        self.ensure_free_start(&mut start, free_space)?;

        Search::new(self, task, free_space)?.over_starts(start)
    }

    fn ensure_free_start(&self, start: &mut DVector<f64>, free_space: Option<&dyn FreeSpace>) -> Result<()> {
        let Some(space) = free_space.filter(|_| !self.base_locked) else {
            return Ok(());
        };
        if !self.robot.base().eq(&crate::robot::Base::Planar) {
            return Ok(());
        }
        start::move_out_of_obstacle(&self.options, space, start)
    }
}
