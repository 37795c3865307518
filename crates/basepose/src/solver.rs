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

use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{DVector, Matrix6, Matrix6xX, Vector2, Vector3, Vector6};

use crate::error::{Error, Result};
use crate::robot::{Frame, Robot};
use crate::task::Task;

/// Where the base centre may be: the solver keeps the base inside it. A costmap
/// inflated by the robot's radius is one.
pub trait FreeSpace: Sync {
    /// Whether the base centre may be at `(x, y)`.
    fn is_free(&self, x: f64, y: f64) -> bool;

    /// The largest fraction `s` in `[0, 1]` such that `from + s (to - from)` is free, found by
    /// bisection down to `tolerance` metres along the step; `from` must be free. It finds a
    /// boundary crossing, not necessarily the first one when the step jumps over an obstacle.
    fn free_fraction(&self, from: [f64; 2], to: [f64; 2], tolerance: f64) -> f64 {
        bisect_free_fraction(self, from, to, tolerance)
    }

    /// The unit direction away from the nearest obstacle at `(x, y)`, when the space knows it.
    /// A blocked base then slides along the obstacle instead of stopping dead; without it the
    /// base's x/y are locked for that step.
    fn outward_normal(&self, _x: f64, _y: f64) -> Option<[f64; 2]> {
        None
    }
}

/// How the base may translate in a step.
#[derive(Clone, Copy, Debug, PartialEq)]
enum BaseMotion {
    /// Along x and y, as weighted.
    Free,
    /// Along this unit direction only (sliding along an obstacle).
    Along(Vector2<f64>),
    /// Not at all (blocked, no direction known).
    Locked,
}

/// The bisection of [`FreeSpace::free_fraction`], for implementations that override it.
pub fn bisect_free_fraction<F: FreeSpace + ?Sized>(
    space: &F,
    from: [f64; 2],
    to: [f64; 2],
    tolerance: f64,
) -> f64 {
    let point = |s: f64| [from[0] + s * (to[0] - from[0]), from[1] + s * (to[1] - from[1])];
    let end = point(1.0);
    if space.is_free(end[0], end[1]) {
        return 1.0;
    }
    let length = (to[0] - from[0]).hypot(to[1] - from[1]);
    if !(length.is_finite() && length > 0.0) {
        return 0.0;
    }
    // A non-positive or NaN tolerance bisects to the limit of f64: at most 64 halvings.
    let tolerance = if tolerance > 0.0 { tolerance } else { 0.0 };
    let (mut free, mut blocked) = (0.0_f64, 1.0_f64);
    for _ in 0..64 {
        if (blocked - free) * length <= tolerance {
            break;
        }
        let mid = 0.5 * (free + blocked);
        let p = point(mid);
        if space.is_free(p[0], p[1]) {
            free = mid;
        } else {
            blocked = mid;
        }
    }
    free
}

/// How the solver is tuned. [`SolverOptions::default`] gives the tuned defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverOptions {
    /// The diagonal of W, one positive weight per DoF: the cost of moving that DoF. `None` uses
    /// 1 for every DoF.
    pub weights: Option<Vec<f64>>,
    /// K, one positive gain per task row `[x y z roll pitch yaw]`.
    pub gain: [f64; 6],
    /// The integration step `dt` of eq. (5).
    pub dt: f64,
    /// The strength alpha_i of the joint-limit term, one value for every bounded joint or one per
    /// DoF (ignored for unbounded joints and the base). By default the term descends the H of
    /// eq. (7) (all k_i equal) with its gradient preconditioned by `(q_max - q_min)^2 / 2`: each
    /// step pulls a joint back by the fraction `alpha_i dt` of its offset from mid-range (before
    /// the nullspace projection), whatever its range. With
    /// [`SolverOptions::literal_joint_limit_term`], alpha_i is the k_i of eq. (8) as printed.
    pub joint_limit_gain: JointLimitGain,
    /// Stop when the norm of the constrained error is below this (m and rad, as in the paper).
    pub tolerance: f64,
    /// The most iterations in all, restarts included.
    pub max_iterations: usize,
    /// The most restarts from other start poses after the first attempt stalls.
    pub max_restarts: usize,
    /// The position error fed to a step is clipped to this norm (m).
    pub max_linear_error: f64,
    /// The rotation error fed to a step is clipped to this norm (rad).
    pub max_angular_error: f64,
    /// A step is scaled down so that no DoF moves more than this (rad or m).
    pub max_joint_step: f64,
    /// The joint-limit term fades out as the error falls below this (m / rad): its motion is
    /// scaled by `min(1, |e| / null_space_fade)`, so that it shapes the approach but does not
    /// keep disturbing the last Newton steps (its second-order effect on the task would otherwise
    /// hold |e| above a tight tolerance for many iterations). 0 disables the fading.
    pub null_space_fade: f64,
    /// Use eqs. (4) and (8) as printed: `dH/dq_i = 2 k_i (q_i - q_i0) / (q_max - q_min)^2` with
    /// `k_i = joint_limit_gain`, projected with `N = I - J# J`. Each step then pulls a joint back
    /// by `2 k_i / range^2` of its offset, which overshoots (and oscillates) on short-ranged
    /// joints for any k_i above `range^2 / 2`: 0.05 for AMIGO's 0.31 m torso. `false` (the
    /// default) preconditions the gradient by `range^2 / 2` and projects it with the matching
    /// metric, a stable descent of the same H (see `Solver::weighted_step`).
    pub literal_joint_limit_term: bool,
    /// Lock a joint that sits at a limit and would be pushed beyond it, and recompute the step
    /// without it. `false` is the paper's plain clamping (eq. 6), which can stall at a limit.
    pub lock_joints_at_limits: bool,
    /// When the costmap truncates the base's step, recompute the step with the base sliding along
    /// the obstacle (or locked), so that the other joints take over. `false` is the paper's plain
    /// truncation, which can stall against an obstacle.
    pub slide_along_obstacles: bool,
    /// Keep |e|, H and q of every iteration in [`Solution::trace`].
    pub record: bool,
    /// When the base starts in an obstacle, move it to the nearest free position first instead
    /// of failing with [`Error::StartInObstacle`].
    pub move_out_of_obstacle: bool,
}

impl SolverOptions {
    /// The loop exactly as the paper publishes it: plain clamping (eq. 6), plain truncation of
    /// blocked base steps, the full task error in every step, no step scaling, no fading of the
    /// joint-limit term, no restarts. For
    /// reproducing the paper and for comparisons; the defaults converge far more often.
    pub fn paper() -> Self {
        SolverOptions {
            max_restarts: 0,
            max_linear_error: f64::INFINITY,
            max_angular_error: f64::INFINITY,
            max_joint_step: f64::INFINITY,
            null_space_fade: 0.0,
            literal_joint_limit_term: true,
            lock_joints_at_limits: false,
            slide_along_obstacles: false,
            ..SolverOptions::default()
        }
    }
}

/// The joint-limit gains of eq. (7).
#[derive(Clone, Debug, PartialEq)]
pub enum JointLimitGain {
    /// The same gain for every bounded joint.
    Uniform(f64),
    /// One gain per DoF.
    PerDof(Vec<f64>),
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            weights: None,
            gain: [1.0; 6],
            dt: 1.0,
            joint_limit_gain: JointLimitGain::Uniform(DEFAULT_JOINT_LIMIT_GAIN),
            tolerance: 1e-5,
            max_iterations: 500,
            max_restarts: 8,
            max_linear_error: 0.3,
            max_angular_error: 0.6,
            max_joint_step: 0.5,
            null_space_fade: 1e-3,
            literal_joint_limit_term: false,
            lock_joints_at_limits: true,
            slide_along_obstacles: true,
            record: false,
            move_out_of_obstacle: false,
        }
    }
}

/// The default joint-limit strength alpha_i for every bounded joint (see
/// [`SolverOptions::joint_limit_gain`]).
pub const DEFAULT_JOINT_LIMIT_GAIN: f64 = 0.5;

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// The final check passed: the error is below tolerance, the joints are within their limits
    /// and the base is free.
    Converged,
    /// The iteration budget ran out before the error fell below tolerance.
    MaxIterations,
    /// The best configuration has a joint outside its limits (cannot happen with clamping; the
    /// check is there so that `converged` is never claimed unchecked).
    JointLimits,
    /// The best configuration puts the base centre where the costmap does not allow it.
    BaseNotFree,
}

/// One iteration of a recorded solve.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceRow {
    /// The attempt this iteration belongs to (0 for the first start).
    pub attempt: usize,
    /// The norm of the constrained error before the step.
    pub error: f64,
    /// The joint-limit cost H (k_i = 1) before the step.
    pub cost: f64,
    /// The configuration before the step.
    pub q: DVector<f64>,
}

/// The result of a solve.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The best configuration seen: the converged one, or the one with the smallest error.
    pub q: DVector<f64>,
    /// The solved robot's base: with [`Base::Planar`](crate::Base::Planar), `q` starts with
    /// the base pose.
    pub base: crate::robot::Base,
    /// True only when the final check passed ([`Status::Converged`]).
    pub converged: bool,
    /// Why the solve ended.
    pub status: Status,
    /// The number of updates, over all attempts.
    pub iterations: usize,
    /// The number of restarts from other start poses.
    pub restarts: usize,
    /// The iterations whose step fell back to damped least squares.
    pub damped_iterations: usize,
    /// The iterations whose base step was truncated by the costmap.
    pub truncated_iterations: usize,
    /// The costmap queries the solve made (free-space checks, bisection steps, the obstacle
    /// direction counted as four look-ups), restarts included; 0 without a costmap.
    pub costmap_queries: usize,
    /// The norm of the constrained position error at `q` (m).
    pub position_error: f64,
    /// The norm of the constrained rotation error at `q` (rad).
    pub rotation_error: f64,
    /// The joint-limit cost H of eq. (7) with k_i = 1 at `q`.
    pub cost: f64,
    /// Every iteration, when [`SolverOptions::record`] is set.
    pub trace: Vec<TraceRow>,
}

impl Solution {
    /// The base pose `(x, y, theta)`; `None` for a fixed base, whose `q` holds no base pose
    /// (its first entries are arm joints).
    pub fn base_pose(&self) -> Option<[f64; 3]> {
        (self.base == crate::robot::Base::Planar).then(|| [self.q[0], self.q[1], self.q[2]])
    }
}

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
/// let goal = robot.fk_frame(&[2.0, 1.0, 1.57, 0.9])?;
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
    options: SolverOptions,
    inverse_weights: DVector<f64>,
    /// The pull of the joint-limit term on joint i is this times `q_i - q_i0` (0 where
    /// unbounded): alpha_i, or `2 alpha_i / (q_max - q_min)^2` for the literal eq. (8).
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
}

/// Tolerance of the base step bisection (m), as in the paper's section II-E.
const BISECTION_TOLERANCE: f64 = 1e-3;
/// Below this ratio of the smallest to the largest entry of D in `A = L D L^T` (the inverse of the
/// condition number of `A`, cheaply estimated), the step falls back to damped least squares.
const ILL_CONDITIONED: f64 = 1e-10;

/// The trace rows reserved before a recorded solve (beyond this, the trace grows as it must).
const MAX_RESERVED_TRACE_ROWS: usize = 4096;
/// Each restart multiplies the joint-limit term by this: a target that needs joints close to
/// their limits is one that the pull towards mid-range keeps an attempt from reaching (it stalls
/// a millimetre short), so later attempts pull less.
const RESTART_SPRING_DECAY: f64 = 0.5;
/// An attempt whose best error has not halved over this many iterations has stalled.
const STALL_WINDOW: usize = 25;

impl<'a> Solver<'a> {
    /// A solver for `robot` without a costmap.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] naming the option and value that is out of range.
    pub fn new(robot: &'a Robot, options: SolverOptions) -> Result<Self> {
        validate_options(robot, &options)?;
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
            c if literal => 2.0 * gains[i] * c,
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
            centres: robot.mid_configuration(),
            options,
            inverse_weights,
            limit_gradient_scale,
            limit_cost_scale,
        })
    }

    /// Keeps the base centre inside `free_space` (a costmap inflated by the robot's radius).
    pub fn with_free_space(mut self, free_space: &'a dyn FreeSpace) -> Self {
        self.free_space = Some(free_space);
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

    /// Solves `task` from the start configuration `q0`. Pure: changes nothing but its result.
    ///
    /// # Errors
    /// [`Error::Shape`] / [`Error::NonFinite`] for a bad `q0`; [`Error::StartInObstacle`] when
    /// the base starts in an obstacle (unless [`SolverOptions::move_out_of_obstacle`]);
    /// [`Error::NoFreeSpace`] when it cannot be moved out.
    pub fn solve(&self, task: &Task, q0: &[f64]) -> Result<Solution> {
        let Some(space) = self.free_space else {
            return self.solve_in(task, q0, None);
        };
        // The queries are counted per solve, so the solve sees the space through a counter.
        let counted = crate::baselines::CountingFreeSpace::new(space);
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
        let mut start = DVector::from_column_slice(q0);
        self.robot.clamp(start.as_mut_slice());
        self.ensure_free_start(&mut start, free_space)?;

        let mut search = Search::new(self, task, free_space);
        let mut starts = self.start_poses(task, &start, free_space).enumerate().peekable();
        while let Some((attempt, start)) = starts.next() {
            if search.iterations >= self.options.max_iterations {
                break;
            }
            search.restarts = attempt;
            // A fixed base has no restarts, and a restart pose in an obstacle is skipped: only
            // when another start follows may a stalled attempt give way to it.
            let another_start = starts.peek().is_some();
            if search.run(attempt, start, another_start) {
                break;
            }
        }
        Ok(search.finish())
    }

    /// Solves many tasks in parallel (rayon), one start configuration each (`starts` of length 1
    /// is shared by all). Each solve is exactly [`Solver::solve`], so the results do not depend on
    /// the thread count. Each thread takes the next unsolved task until none is left, so a batch
    /// whose solve times differ widely still keeps every thread busy to the end. `threads`: `None` for rayon's global pool (one thread per core),
    /// `Some(n)` for a pool of n threads. `progress` counts finished solves as they finish.
    ///
    /// # Errors
    /// [`Error::Shape`] when `starts` is neither 1 nor `tasks.len()` long, [`Error::InvalidOption`]
    /// for `threads == Some(0)`; per task, the errors of [`Solver::solve`].
    pub fn solve_many(
        &self,
        tasks: &[Task],
        starts: &[DVector<f64>],
        threads: Option<usize>,
        progress: Option<&AtomicUsize>,
    ) -> Result<Vec<Result<Solution>>> {
        if starts.len() != 1 && starts.len() != tasks.len() {
            return Err(Error::shape(
                "starts",
                format!("1 or {} start configurations", tasks.len()),
                starts.len(),
            ));
        }
        let solve_one = |i: usize| {
            let start = &starts[if starts.len() == 1 { 0 } else { i }];
            let solution = self.solve(&tasks[i], start.as_slice());
            if let Some(counter) = progress {
                counter.fetch_add(1, Ordering::Relaxed);
            }
            solution
        };
        let pool = match threads {
            None => None,
            Some(0) => {
                return Err(Error::option(
                    "threads",
                    "is 0, but must be at least 1".to_string(),
                ))
            }
            Some(n) => Some(thread_pool(n)?),
        };
        Ok(in_turns(tasks.len(), solve_one, pool.as_deref()))
    }

    fn ensure_free_start(&self, start: &mut DVector<f64>, free_space: Option<&dyn FreeSpace>) -> Result<()> {
        let Some(space) = free_space else {
            return Ok(());
        };
        if !self.robot.base().eq(&crate::robot::Base::Planar) || space.is_free(start[0], start[1]) {
            return Ok(());
        }
        if !self.options.move_out_of_obstacle {
            return Err(Error::StartInObstacle {
                x: start[0],
                y: start[1],
            });
        }
        let [x, y] = nearest_free(space, [start[0], start[1]]).ok_or(Error::NoFreeSpace {
            x: start[0],
            y: start[1],
            radius: ESCAPE_RADIUS,
        })?;
        start[0] = x;
        start[1] = y;
        Ok(())
    }

    /// The first start, then restarts: base poses on a circle around the target, each with the
    /// target where the arm reaches best (the tip's planar offset at mid-range), arm at mid-range.
    fn start_poses<'s>(
        &'s self,
        task: &'s Task,
        first: &DVector<f64>,
        free_space: Option<&'s dyn FreeSpace>,
    ) -> impl Iterator<Item = DVector<f64>> + 's {
        let first = first.clone();
        let planar = self.robot.base() == crate::robot::Base::Planar;
        let reach = self.reach;
        let target = task.target().translation;
        let toward = (target.y - first[1]).atan2(target.x - first[0]) - reach.y.atan2(reach.x);
        let mid = &self.centres;
        let restarts = (1..=self.options.max_restarts).filter_map(move |k| {
            if !planar {
                return None;
            }
            // Alternate around the heading that faces the target from the first start.
            let turn =
                k.div_ceil(2) as f64 * std::f64::consts::PI / 4.0 * if k % 2 == 1 { 1.0 } else { -1.0 };
            let heading = toward + turn;
            let (s, c) = heading.sin_cos();
            let mut q = mid.clone();
            q[0] = target.x - (c * reach.x - s * reach.y);
            q[1] = target.y - (s * reach.x + c * reach.y);
            q[2] = heading;
            match free_space {
                Some(space) if !space.is_free(q[0], q[1]) => None,
                _ => Some(q),
            }
        });
        std::iter::once(first).chain(restarts)
    }

    /// The update of eq. (4) for configuration `q`: writes `scratch.qdot` and returns whether
    /// the step was damped. Free rows of `error` and `jacobian` are zero.
    ///
    /// A joint that sits at a limit and would be pushed beyond it is locked (its W^-1 set to 0)
    /// and the step recomputed, until no locked joint is left out: eq. (6) alone would clamp that
    /// joint's share of the step away and leave the other joints' share short of the target, so
    /// the plain loop can stall at a limit forever.
    ///
    /// `base` restricts the base's translation: along one direction (the caller passes the
    /// Jacobian with its x column replaced by the derivative along that direction; the y column
    /// drops out), or not at all.
    fn step(
        &self,
        q: &DVector<f64>,
        error: &Vector6<f64>,
        jacobian: &Matrix6xX<f64>,
        constrained: [bool; 6],
        base: BaseMotion,
        scratch: &mut Scratch,
    ) -> bool {
        scratch.active.copy_from(&self.inverse_weights);
        match base {
            BaseMotion::Free => {}
            BaseMotion::Along(_) => scratch.active[1] = 0.0,
            BaseMotion::Locked => {
                scratch.active[0] = 0.0;
                scratch.active[1] = 0.0;
            }
        }
        let task = self.clipped_gain_error(error);
        let fade = self.null_space_scale(error.norm()) * scratch.spring;
        let damped = self.step_with_locking(q, &task, fade, jacobian, constrained, scratch);
        if let BaseMotion::Along(direction) = base {
            let rate = scratch.qdot[0];
            scratch.qdot[0] = direction.x * rate;
            scratch.qdot[1] = direction.y * rate;
        }
        damped
    }

    /// [`Solver::weighted_step`], locking joints pushed out of their limits (see `step`).
    fn step_with_locking(
        &self,
        q: &DVector<f64>,
        task: &Vector6<f64>,
        fade: f64,
        jacobian: &Matrix6xX<f64>,
        constrained: [bool; 6],
        scratch: &mut Scratch,
    ) -> bool {
        if !self.options.lock_joints_at_limits {
            return self.weighted_step(q, task, fade, jacobian, constrained, scratch);
        }
        // Start from the joints locked in the previous iteration that are still at their limit:
        // the set rarely changes from one iteration to the next, so one pass usually suffices.
        let dofs = self.robot.dofs();
        for (i, dof) in dofs.iter().enumerate() {
            let at_limit = q[i] <= dof.lower || q[i] >= dof.upper;
            scratch.locked[i] &= at_limit;
            if scratch.locked[i] {
                scratch.active[i] = 0.0;
            }
        }
        scratch.released.fill(false);
        let mut damped = false;
        // Each pass locks or releases at least one joint, and each joint is released at most
        // once, so the passes end; the bound is a second guard.
        for _ in 0..=2 * q.len() {
            damped = self.weighted_step(q, task, fade, jacobian, constrained, scratch);
            let mut changed = false;
            for (i, dof) in dofs.iter().enumerate() {
                let (at_lower, at_upper) = (q[i] <= dof.lower, q[i] >= dof.upper);
                if !(at_lower || at_upper) {
                    continue;
                }
                // The joint's velocity if it were free: exact for a free joint, the first-order
                // estimate from the multipliers for a locked one.
                let velocity = if scratch.locked[i] {
                    self.joint_velocity(i, self.inverse_weights[i], q, jacobian, scratch)
                } else {
                    scratch.qdot[i]
                };
                let pushed_out = (at_lower && velocity < 0.0) || (at_upper && velocity > 0.0);
                // A joint released in this step that is pushed out again stays locked: without
                // this the estimate and the recomputed step can disagree back and forth.
                let may_release = !scratch.released[i];
                if pushed_out && !scratch.locked[i] {
                    scratch.locked[i] = true;
                    scratch.active[i] = 0.0;
                    changed = true;
                } else if !pushed_out && scratch.locked[i] && may_release {
                    scratch.locked[i] = false;
                    scratch.released[i] = true;
                    scratch.active[i] = self.inverse_weights[i];
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        damped
    }

    /// One step with the inverse weights in `scratch.active`:
    ///
    /// `qdot = J# K e - N' g`, with `J# = W^-1 J^T A^-1`, `A = J W^-1 J^T`, and the joint-limit
    /// pull `g` (`g_i = w_i alpha_i (q_i - q_i0)`, the gradient of H preconditioned by
    /// `P_i = range_i^2 / 2`) projected by `N' = I - J#' J`, the pseudo-inverse `J#'` taken in the
    /// metric `W P^-1`. `N' P W^-1` is symmetric positive semi-definite, so the nullspace motion
    /// always descends H (a preconditioned gradient projected in the plain W metric need not,
    /// and can raise H while claiming to lower it). The literal eq. (4) projects with `N`
    /// (`P = I`), one linear solve instead of two.
    fn weighted_step(
        &self,
        q: &DVector<f64>,
        task: &Vector6<f64>,
        null_space_scale: f64,
        jacobian: &Matrix6xX<f64>,
        constrained: [bool; 6],
        scratch: &mut Scratch,
    ) -> bool {
        let inverse_weights = &scratch.active;
        let mut pulling = false;
        for i in 0..q.len() {
            scratch.gradient[i] = null_space_scale
                * inverse_weights[i]
                * self.limit_gradient_scale[i]
                * (q[i] - self.centres[i]);
            pulling |= scratch.gradient[i] != 0.0;
        }
        let metric = self.null_space_metric.as_ref().filter(|_| pulling);
        // A = J W^-1 J^T (and A' = J P W^-1 J^T); a free row has 1 on the diagonal so that A
        // stays invertible and its multiplier comes out 0.
        let mut a = weighted_gram(jacobian, |i| inverse_weights[i]);
        let mut a_metric = match metric {
            Some(p) => weighted_gram(jacobian, |i| inverse_weights[i] * p[i]),
            None => Matrix6::zeros(),
        };
        let pull = jacobian * &scratch.gradient;
        // Literal: one solve, J# (K e + J g) - g. Metric: J# K e - g + P W^-1 J^T A'^-1 J g.
        let mut rhs = if metric.is_some() { *task } else { task + pull };
        let mut rhs_metric = pull;
        for (row, constrained) in constrained.iter().enumerate() {
            if !constrained {
                a[(row, row)] = 1.0;
                a_metric[(row, row)] = 1.0;
                rhs[row] = 0.0;
                rhs_metric[row] = 0.0;
            }
        }
        let (multipliers, mut damped) = solve_spd(a, rhs);
        scratch.multipliers = multipliers;
        scratch.null_multipliers = Vector6::zeros();
        if metric.is_some() {
            let (null_multipliers, null_damped) = solve_spd(a_metric, rhs_metric);
            scratch.null_multipliers = null_multipliers;
            damped |= null_damped;
        }
        scratch.metric_used = metric.is_some();
        scratch.null_space_scale = null_space_scale;
        for i in 0..q.len() {
            scratch.qdot[i] = self.joint_velocity(i, scratch.active[i], q, jacobian, scratch);
        }
        damped
    }

    /// Joint i's velocity in the last step, for inverse weight `w`: with the weight the step
    /// used, the velocity it computed; with a locked joint's own weight, the first-order velocity
    /// it would have if released (the multipliers held fixed).
    fn joint_velocity(
        &self,
        i: usize,
        w: f64,
        q: &DVector<f64>,
        jacobian: &Matrix6xX<f64>,
        scratch: &Scratch,
    ) -> f64 {
        let column = jacobian.column(i);
        let pull = scratch.null_space_scale * w * self.limit_gradient_scale[i] * (q[i] - self.centres[i]);
        let projected = match (&self.null_space_metric, scratch.metric_used) {
            (Some(p), true) => w * p[i] * column.dot(&scratch.null_multipliers),
            _ => 0.0,
        };
        w * column.dot(&scratch.multipliers) - pull + projected
    }

    /// The factor on the joint-limit term at error norm `error` (see
    /// [`SolverOptions::null_space_fade`]).
    fn null_space_scale(&self, error: f64) -> f64 {
        let fade = self.options.null_space_fade;
        if fade > 0.0 {
            (error / fade).min(1.0)
        } else {
            1.0
        }
    }

    /// `K e` with the position and rotation parts clipped to their maximum norms.
    fn clipped_gain_error(&self, error: &Vector6<f64>) -> Vector6<f64> {
        let clip = |v: Vector3<f64>, limit: f64| {
            let norm = v.norm();
            if norm > limit {
                v * (limit / norm)
            } else {
                v
            }
        };
        let linear = clip(
            error.fixed_rows::<3>(0).into_owned(),
            self.options.max_linear_error,
        );
        let angular = clip(
            error.fixed_rows::<3>(3).into_owned(),
            self.options.max_angular_error,
        );
        let mut out = Vector6::zeros();
        for k in 0..3 {
            out[k] = self.options.gain[k] * linear[k];
            out[k + 3] = self.options.gain[k + 3] * angular[k];
        }
        out
    }
}

/// `J diag(w) J^T`, filling the 21 entries of the upper triangle and mirroring them (half the
/// work of one rank-one update of the full matrix per column).
fn weighted_gram(jacobian: &Matrix6xX<f64>, weight: impl Fn(usize) -> f64) -> Matrix6<f64> {
    let mut gram = Matrix6::zeros();
    for (i, column) in jacobian.column_iter().enumerate() {
        let w = weight(i);
        if w == 0.0 {
            continue;
        }
        let c: [f64; 6] = std::array::from_fn(|r| column[r]);
        for r in 0..6 {
            let wr = w * c[r];
            for k in r..6 {
                gram[(r, k)] += wr * c[k];
            }
        }
    }
    for r in 0..6 {
        for k in 0..r {
            gram[(r, k)] = gram[(k, r)];
        }
    }
    gram
}

/// Solves the symmetric positive (semi-)definite system `a z = b` by [`Ldlt6`], falling back to
/// damped least squares `(a + lambda^2 I) z = b` when `a` is ill-conditioned.
fn solve_spd(a: Matrix6<f64>, b: Vector6<f64>) -> (Vector6<f64>, bool) {
    if let Some(factors) = Ldlt6::new(&a) {
        let (min, max) = factors.pivot_range();
        if min / max > ILL_CONDITIONED {
            return (factors.solve(&b), false);
        }
    }
    let scale = a.trace().max(1e-12) / 6.0;
    let damping = 1e-2 * scale;
    let damped = a + Matrix6::identity() * damping;
    match Ldlt6::new(&damped) {
        Some(factors) => (factors.solve(&b), true),
        None => (Vector6::zeros(), true),
    }
}

/// The factorisation `a = L D L^T` (L unit lower triangular, D diagonal) of a symmetric positive
/// definite 6x6 matrix, written out for the fixed size. It is the Cholesky factorisation without
/// its square roots: a factorisation is one chain of dependent operations, and a square root
/// followed by a division was the longest link in it (nalgebra's generic `cholesky` and its
/// triangular solves took a fifth of an iteration).
struct Ldlt6 {
    /// L below the diagonal; the diagonal holds 1 / D_jj.
    rows: [[f64; 6]; 6],
    /// D's diagonal.
    pivots: [f64; 6],
}

impl Ldlt6 {
    /// `None` when a pivot is not positive (or not a number): `a` is not positive definite.
    fn new(a: &Matrix6<f64>) -> Option<Self> {
        let mut rows = [[0.0; 6]; 6];
        let mut pivots = [0.0; 6];
        // scaled[i][k] = L_ik D_kk, kept to save a product in every inner sum.
        let mut scaled = [[0.0; 6]; 6];
        for j in 0..6 {
            let mut pivot = a[(j, j)];
            for k in 0..j {
                pivot -= scaled[j][k] * rows[j][k];
            }
            if pivot.is_nan() || pivot <= 0.0 {
                return None;
            }
            pivots[j] = pivot;
            let inverse = 1.0 / pivot;
            rows[j][j] = inverse;
            for i in j + 1..6 {
                let mut sum = a[(i, j)];
                for k in 0..j {
                    sum -= scaled[i][k] * rows[j][k];
                }
                scaled[i][j] = sum;
                rows[i][j] = sum * inverse;
            }
        }
        Some(Self { rows, pivots })
    }

    /// The smallest and largest entry of D.
    fn pivot_range(&self) -> (f64, f64) {
        self.pivots
            .iter()
            .fold((f64::INFINITY, 0.0), |(min, max), &p| (min.min(p), max.max(p)))
    }

    /// `z` with `L D L^T z = b`: forward substitution, division by D, backward substitution.
    fn solve(&self, b: &Vector6<f64>) -> Vector6<f64> {
        let l = &self.rows;
        let mut y = [0.0; 6];
        for i in 0..6 {
            let mut sum = b[i];
            for k in 0..i {
                sum -= l[i][k] * y[k];
            }
            y[i] = sum;
        }
        let mut z = Vector6::zeros();
        for i in (0..6).rev() {
            let mut sum = y[i] * l[i][i];
            for k in i + 1..6 {
                sum -= l[k][i] * z[k];
            }
            z[i] = sum;
        }
        z
    }
}

/// Per-solve buffers, allocated once so that iterations allocate nothing.
struct Scratch {
    /// The factor on the joint-limit term in this attempt (see [`RESTART_SPRING_DECAY`]).
    spring: f64,
    /// W^-1 with locked joints set to 0.
    active: DVector<f64>,
    /// The joints locked at a limit (kept from one iteration to the next).
    locked: Vec<bool>,
    /// The joints released in the current step (each is released at most once per step).
    released: Vec<bool>,
    /// The multipliers z of the last step's task part: `J# K e = W^-1 J^T z`.
    multipliers: Vector6<f64>,
    /// The multipliers z' of its nullspace part: `J#' J g = P W^-1 J^T z'`.
    null_multipliers: Vector6<f64>,
    /// Whether the last step projected in the metric `W P^-1` (false: literal, or no pull).
    metric_used: bool,
    /// The factor the last step put on the joint-limit term.
    null_space_scale: f64,
    gradient: DVector<f64>,
    qdot: DVector<f64>,
    next: DVector<f64>,
}

/// The state of one solve over its attempts.
struct Search<'s, 'a> {
    solver: &'s Solver<'a>,
    task: &'s Task,
    /// Where the base must stay: the solver's free space, seen through the solve's counter.
    free_space: Option<&'s dyn FreeSpace>,
    jacobian: Matrix6xX<f64>,
    /// The Jacobian with the base's translation restricted to one direction (sliding).
    restricted: Matrix6xX<f64>,
    scratch: Scratch,
    iterations: usize,
    restarts: usize,
    damped: usize,
    truncated: usize,
    best: DVector<f64>,
    best_error: f64,
    trace: Vec<TraceRow>,
}

impl<'s, 'a> Search<'s, 'a> {
    fn new(solver: &'s Solver<'a>, task: &'s Task, free_space: Option<&'s dyn FreeSpace>) -> Self {
        let n = solver.robot.dof();
        Search {
            solver,
            task,
            free_space,
            jacobian: Matrix6xX::zeros(n),
            restricted: Matrix6xX::zeros(n),
            scratch: Scratch {
                spring: 1.0,
                active: DVector::zeros(n),
                locked: vec![false; n],
                released: vec![false; n],
                multipliers: Vector6::zeros(),
                null_multipliers: Vector6::zeros(),
                metric_used: false,
                null_space_scale: 0.0,
                gradient: DVector::zeros(n),
                qdot: DVector::zeros(n),
                next: DVector::zeros(n),
            },
            iterations: 0,
            restarts: 0,
            damped: 0,
            truncated: 0,
            best: DVector::zeros(n),
            best_error: f64::INFINITY,
            trace: if solver.options.record {
                // One row per iteration and attempt; reserved up to a bound, as max_iterations
                // may be huge for a solve that converges in a few.
                let rows = solver
                    .options
                    .max_iterations
                    .saturating_add(solver.options.max_restarts + 1);
                Vec::with_capacity(rows.min(MAX_RESERVED_TRACE_ROWS))
            } else {
                Vec::new()
            },
        }
    }

    /// Iterates from `q` until the error is below tolerance (returns true), the attempt stalls
    /// while `another_start` is left to try, or the budget runs out (false).
    fn run(&mut self, attempt: usize, mut q: DVector<f64>, another_start: bool) -> bool {
        let solver = self.solver;
        let options = &solver.options;
        self.scratch.spring = RESTART_SPRING_DECAY.powi(attempt as i32);
        let mut attempt_best = f64::INFINITY;
        let mut window_start = f64::INFINITY;
        let mut since_window = 0;
        loop {
            let tip = solver.robot.fk_jacobian_into(q.as_slice(), &mut self.jacobian);
            let error = self.task.error(&tip);
            let norm = error.norm();
            if options.record {
                self.trace.push(TraceRow {
                    attempt,
                    error: norm,
                    cost: solver.joint_limit_cost(q.as_slice()),
                    q: q.clone(),
                });
            }
            if norm < self.best_error {
                self.best_error = norm;
                self.best.copy_from(&q);
            }
            if norm < options.tolerance {
                return true;
            }
            if self.iterations >= options.max_iterations {
                return false;
            }
            attempt_best = attempt_best.min(norm);
            since_window += 1;
            if since_window == STALL_WINDOW {
                // A stalled attempt gives way to the next start, if any is left.
                if attempt_best > 0.5 * window_start && another_start {
                    return false;
                }
                window_start = attempt_best;
                since_window = 0;
            }
            self.task.project_jacobian(&mut self.jacobian);
            self.iterate(&mut q, &error);
            self.iterations += 1;
        }
    }

    /// One update: the step of eq. (4), then [`Search::propose`]. When the costmap blocks the
    /// base's step (section II-E), the step is recomputed with the base sliding along the
    /// obstacle (or, where no direction is known, with its x/y locked), so that the arm and the
    /// heading take over the part of the task the base cannot do; with truncation alone the
    /// other joints would keep moving as if the base had, and the solve would stall at the
    /// obstacle. The slid step is truncated again if it still runs into the obstacle.
    fn iterate(&mut self, q: &mut DVector<f64>, error: &Vector6<f64>) {
        let solver = self.solver;
        let constrained = self.task.constrained();
        if solver.step(
            q,
            error,
            &self.jacobian,
            constrained,
            BaseMotion::Free,
            &mut self.scratch,
        ) {
            self.damped += 1;
        }
        let Some(blocked_at) = self.propose(q) else {
            q.copy_from(&self.scratch.next);
            return;
        };
        self.truncated += 1;
        if !solver.options.slide_along_obstacles {
            q.copy_from(&self.scratch.next);
            return;
        }
        let space = self.free_space.expect("only a free space blocks the base");
        let motion = match space.outward_normal(blocked_at[0], blocked_at[1]) {
            Some([nx, ny]) => BaseMotion::Along(Vector2::new(-ny, nx)),
            None => BaseMotion::Locked,
        };
        let jacobian = match motion {
            BaseMotion::Along(direction) => {
                self.restricted.copy_from(&self.jacobian);
                let along = self.jacobian.column(0) * direction.x + self.jacobian.column(1) * direction.y;
                self.restricted.set_column(0, &along);
                self.restricted.column_mut(1).fill(0.0);
                &self.restricted
            }
            _ => &self.jacobian,
        };
        if solver.step(q, error, jacobian, constrained, motion, &mut self.scratch) {
            self.damped += 1;
        }
        self.propose(q);
        q.copy_from(&self.scratch.next);
    }

    /// Writes `q + qdot dt` into `scratch.next`, with the step scaled to `max_joint_step`,
    /// clamped (eq. 6), and its base x/y part truncated by bisection to stay free (section II-E).
    /// Returns where the base was stopped when the step was truncated.
    fn propose(&mut self, q: &DVector<f64>) -> Option<[f64; 2]> {
        let solver = self.solver;
        let options = &solver.options;
        let largest = self.scratch.qdot.amax() * options.dt;
        let scale = if largest > options.max_joint_step {
            options.max_joint_step / largest
        } else {
            1.0
        };
        let next = &mut self.scratch.next;
        next.copy_from(q);
        next.axpy(options.dt * scale, &self.scratch.qdot, 1.0);
        solver.robot.clamp(next.as_mut_slice());
        let mut blocked = None;
        if let (Some(space), crate::robot::Base::Planar) = (self.free_space, solver.robot.base()) {
            if !space.is_free(next[0], next[1]) {
                let s = space.free_fraction([q[0], q[1]], [next[0], next[1]], BISECTION_TOLERANCE);
                next[0] = q[0] + s * (next[0] - q[0]);
                next[1] = q[1] + s * (next[1] - q[1]);
                blocked = Some([next[0], next[1]]);
            }
        }
        blocked
    }

    /// The final check: `converged` only when FK of the best q meets the tolerance, every joint
    /// is within its limits and the base is free.
    fn finish(self) -> Solution {
        let solver = self.solver;
        let q = self.best;
        let tip: Frame = solver.robot.fk_unchecked(q.as_slice());
        let error = self.task.error(&tip).norm();
        let (position_error, rotation_error) = self.task.error_norms(&tip);
        let base_free = match (self.free_space, solver.robot.base()) {
            (Some(space), crate::robot::Base::Planar) => space.is_free(q[0], q[1]),
            _ => true,
        };
        let met_tolerance = error < solver.options.tolerance; // false for NaN too
        let status = if !met_tolerance {
            Status::MaxIterations
        } else if !solver.robot.within_limits(q.as_slice()) {
            Status::JointLimits
        } else if !base_free {
            Status::BaseNotFree
        } else {
            Status::Converged
        };
        Solution {
            cost: solver.joint_limit_cost(q.as_slice()),
            q,
            base: solver.robot.base(),
            converged: status == Status::Converged,
            status,
            iterations: self.iterations,
            restarts: self.restarts,
            damped_iterations: self.damped,
            truncated_iterations: self.truncated,
            costmap_queries: 0,
            position_error,
            rotation_error,
            trace: self.trace,
        }
    }
}

/// How far [`SolverOptions::move_out_of_obstacle`] searches for a free base position (m).
const ESCAPE_RADIUS: f64 = 5.0;

/// The nearest free point on rings of growing radius around `from` (2 cm apart, 5 cm arcs).
fn nearest_free<F: FreeSpace + ?Sized>(space: &F, from: [f64; 2]) -> Option<[f64; 2]> {
    let ring_step = 0.02;
    let rings = (ESCAPE_RADIUS / ring_step) as usize;
    (1..=rings).find_map(|ring| {
        let radius = ring as f64 * ring_step;
        let samples = ((2.0 * std::f64::consts::PI * radius / 0.05).ceil() as usize).max(8);
        (0..samples).find_map(|i| {
            let angle = 2.0 * std::f64::consts::PI * i as f64 / samples as f64;
            let p = [from[0] + radius * angle.cos(), from[1] + radius * angle.sin()];
            space.is_free(p[0], p[1]).then_some(p)
        })
    })
}

/// `solve_one(i)` for every `i < count`, in order of `i`, on every thread of `pool` (rayon's
/// global pool for `None`): each thread takes the next unsolved index until none is left. Solve
/// times differ by 10x and more between tasks (restarts), so rayon's halving split of a parallel
/// iterator can leave one thread idle while another works through a chunk of slow tasks; taking
/// one task at a time, the threads finish within one solve of each other.
fn in_turns<T: Send>(
    count: usize,
    solve_one: impl Fn(usize) -> T + Sync,
    pool: Option<&rayon::ThreadPool>,
) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let take_turns = |_: rayon::BroadcastContext<'_>| {
        let mut solved = Vec::new();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= count {
                return solved;
            }
            solved.push((i, solve_one(i)));
        }
    };
    let per_thread = match pool {
        Some(pool) => pool.broadcast(take_turns),
        None => rayon::broadcast(take_turns),
    };
    let mut solved: Vec<(usize, T)> = per_thread.into_iter().flatten().collect();
    solved.sort_unstable_by_key(|(i, _)| *i);
    solved.into_iter().map(|(_, solution)| solution).collect()
}

/// A rayon pool of `n` threads, built once per `n` and kept: building one costs about 90 µs, a
/// noticeable share of a small batch.
fn thread_pool(n: usize) -> Result<std::sync::Arc<rayon::ThreadPool>> {
    use std::sync::{Arc, Mutex, OnceLock};
    /// The pools built so far, by thread count.
    type Pools = Mutex<Vec<(usize, Arc<rayon::ThreadPool>)>>;
    static POOLS: OnceLock<Pools> = OnceLock::new();
    let mut pools = POOLS
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if let Some((_, pool)) = pools.iter().find(|(threads, _)| *threads == n) {
        return Ok(Arc::clone(pool));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| Error::option("threads", format!("a pool of {n} threads cannot be built: {e}")))?;
    let pool = Arc::new(pool);
    pools.push((n, Arc::clone(&pool)));
    Ok(pool)
}

fn ensure_positive(option: &'static str, values: &[f64]) -> Result<()> {
    match values
        .iter()
        .enumerate()
        .find(|(_, v)| !(v.is_finite() && **v > 0.0))
    {
        Some((i, v)) => Err(Error::option(
            option,
            format!("element {i} is {v}, but must be positive and finite"),
        )),
        None => Ok(()),
    }
}

fn validate_options(robot: &Robot, options: &SolverOptions) -> Result<()> {
    let n = robot.dof();
    if let Some(weights) = &options.weights {
        if weights.len() != n {
            return Err(Error::option(
                "weights",
                format!("has {} values, the robot has {n} DoFs", weights.len()),
            ));
        }
        ensure_positive("weights", weights)?;
    }
    ensure_positive("gain", &options.gain)?;
    ensure_positive("dt", &[options.dt])?;
    ensure_positive("tolerance", &[options.tolerance])?;
    for (name, value) in [
        ("max_linear_error", options.max_linear_error),
        ("max_angular_error", options.max_angular_error),
        ("max_joint_step", options.max_joint_step),
    ] {
        // +inf disables the limit (as in `SolverOptions::paper`).
        if value.is_nan() || value <= 0.0 {
            return Err(Error::option(
                name,
                format!("is {value}, but must be positive (inf disables it)"),
            ));
        }
    }
    if !(options.null_space_fade.is_finite() && options.null_space_fade >= 0.0) {
        return Err(Error::option(
            "null_space_fade",
            format!("is {}, but must be finite and >= 0", options.null_space_fade),
        ));
    }
    let gains = match &options.joint_limit_gain {
        JointLimitGain::Uniform(k) => vec![*k],
        JointLimitGain::PerDof(k) if k.len() == n => k.clone(),
        JointLimitGain::PerDof(k) => {
            return Err(Error::option(
                "joint_limit_gain",
                format!("has {} values, the robot has {n} DoFs", k.len()),
            ))
        }
    };
    if let Some((i, k)) = gains
        .iter()
        .enumerate()
        .find(|(_, k)| !(k.is_finite() && **k >= 0.0))
    {
        return Err(Error::option(
            "joint_limit_gain",
            format!("element {i} is {k}, but must be finite and >= 0"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random symmetric positive definite matrix with condition number up to about `spread`.
    fn random_spd(rng: &mut impl rand::Rng, spread: f64) -> Matrix6<f64> {
        let m = Matrix6::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let q = m.qr().q();
        let d = Matrix6::from_diagonal(&Vector6::from_fn(|i, _| spread.powf(-(i as f64) / 5.0)));
        q * d * q.transpose()
    }

    #[test]
    fn ldlt_solves_what_nalgebras_cholesky_solves() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::SmallRng::seed_from_u64(3);
        for spread in [1.0, 1e3, 1e8] {
            for _ in 0..200 {
                let a = random_spd(&mut rng, spread);
                let b = Vector6::from_fn(|_, _| rng.random_range(-1.0..1.0));
                let expected = a.cholesky().unwrap().solve(&b);
                let z = Ldlt6::new(&a).unwrap().solve(&b);
                assert!((z - expected).norm() <= 1e-9 * spread * expected.norm().max(1.0));
                assert!((a * z - b).norm() <= 1e-9 * spread);
            }
        }
    }

    #[test]
    fn ldlt_pivots_bound_the_condition_and_refuse_indefinite_matrices() {
        let a = Matrix6::from_diagonal(&Vector6::new(4.0, 1.0, 9.0, 2.0, 0.5, 3.0));
        assert_eq!(Ldlt6::new(&a).unwrap().pivot_range(), (0.5, 9.0));
        let mut indefinite = Matrix6::identity();
        indefinite[(3, 3)] = -1.0;
        assert!(Ldlt6::new(&indefinite).is_none());
        let mut singular = Matrix6::identity();
        singular[(5, 5)] = 0.0;
        assert!(Ldlt6::new(&singular).is_none());
        let mut not_a_number = Matrix6::identity();
        not_a_number[(2, 2)] = f64::NAN;
        assert!(Ldlt6::new(&not_a_number).is_none());
    }

    /// An ill-conditioned system falls back to damping (and says so); a good one does not.
    #[test]
    fn solve_spd_damps_only_ill_conditioned_systems() {
        let b = Vector6::repeat(1.0);
        let (z, damped) = solve_spd(Matrix6::identity() * 2.0, b);
        assert!(!damped && (z - b / 2.0).norm() < 1e-15);
        let mut nearly_singular = Matrix6::identity();
        nearly_singular[(0, 0)] = 1e-12;
        let (z, damped) = solve_spd(nearly_singular, b);
        assert!(damped && z.iter().all(|v| v.is_finite() && v.abs() < 1e3));
    }

    /// Every index is solved exactly once and the results come back in index order, for batches
    /// smaller than, equal to and much larger than the pool.
    #[test]
    fn in_turns_solves_each_index_once_and_keeps_the_order() {
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            for count in [0, 1, 2, 3, 500] {
                let calls: Vec<AtomicUsize> = (0..count).map(|_| AtomicUsize::new(0)).collect();
                let squares = in_turns(
                    count,
                    |i| {
                        calls[i].fetch_add(1, Ordering::Relaxed);
                        i * i
                    },
                    Some(&pool),
                );
                assert_eq!(squares, (0..count).map(|i| i * i).collect::<Vec<_>>());
                assert!(calls.iter().all(|c| c.load(Ordering::Relaxed) == 1));
            }
        }
        assert_eq!(in_turns(4, |i| i + 1, None), vec![1, 2, 3, 4]);
    }

    /// No task waits behind a slow one while a thread is free: task 0 does not finish until
    /// every other task has (or 10 s have passed), so the other tasks must all be taken by the
    /// pool's other thread. A scheduler that hands each thread a chunk of tasks up front would
    /// leave task 0's chunk-mates waiting behind it.
    #[test]
    fn in_turns_never_queues_a_task_behind_a_slow_one() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let count = 64;
        let finished = AtomicUsize::new(0);
        let others_finished_first = in_turns(
            count,
            |i| {
                if i > 0 {
                    finished.fetch_add(1, Ordering::SeqCst);
                    return true;
                }
                let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
                while finished.load(Ordering::SeqCst) < count - 1 && std::time::Instant::now() < deadline {
                    std::thread::yield_now();
                }
                finished.load(Ordering::SeqCst) == count - 1
            },
            Some(&pool),
        );
        assert!(others_finished_first[0], "tasks waited behind task 0");
    }
}
