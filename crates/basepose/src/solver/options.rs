//! How the solver is tuned: [`SolverOptions`], its presets and their validation.

use crate::check::{each_non_negative, each_positive, positive, positive_or_infinite};
use crate::error::{Error, Result};

use crate::robot::Robot;

/// How the solver is tuned. [`SolverOptions::default`] gives the tuned defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverOptions {
    /// The diagonal of W, one positive weight per DoF: the cost of moving that DoF. `None` uses
    /// 1 for every DoF.
    pub weights: Option<Vec<f64>>,
    /// K, one positive gain per task row `[x y z roll pitch yaw]`.
    pub task_gain: [f64; 6],
    /// The integration step `dt` of eq. (5).
    pub dt: f64,
    /// The strength alpha_i of the joint-limit term, one value for every bounded joint or one per
    /// DoF (ignored for unbounded joints and the base): each step pulls joint i back by the
    /// fraction `alpha_i dt` of its offset from mid-range (before the nullspace projection),
    /// whatever its range; stable for `alpha_i dt < 2`. By default the term descends the H of
    /// eq. (7) (all k_i equal) with its gradient preconditioned by `(q_max - q_min)^2 / 2`; with
    /// [`SolverOptions::literal_joint_limit_term`] it is eq. (8) as printed with
    /// `k_i = alpha_i (q_max - q_min)^2 / 2` (the paper publishes no k_i).
    pub joint_limit_gain: JointLimitGain,
    /// Stop when the norm of the constrained error is below this (m and rad, as in the paper).
    pub tolerance: f64,
    /// How finely a base step blocked by the costmap is bisected (m along the step): the base
    /// stops within this of the inflated obstacle (section II-E; the paper gives no value).
    pub bisection_tolerance: f64,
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
    /// Use eqs. (4) and (8) as printed: `dH/dq_i = 2 k_i (q_i - q_i0) / (q_max - q_min)^2`,
    /// projected with `N = I - J# J` (the W metric). The paper publishes no k_i; they are
    /// `alpha_i (q_max - q_min)^2 / 2` for the `alpha_i` of
    /// [`SolverOptions::joint_limit_gain`], the values eq. (8) admits: each step pulls a joint
    /// back by `2 k_i / range^2 = alpha_i` of its offset, stable for `alpha_i < 2` (one uniform
    /// k_i would pull AMIGO's 0.31 m torso by `2 k / 0.31^2`, ten times its offset at k = 0.5).
    /// `false` (the default) projects the same pull in the metric `W P^-1`, `P_i = range_i^2 / 2`,
    /// in which the nullspace motion always lowers H (see `Solver::weighted_step`).
    pub literal_joint_limit_term: bool,
    /// With exactly one rotation axis free, measure the rotation error as the smallest rotation to
    /// any allowed orientation (a twist-swing decomposition). `false` removes the free row of `e`
    /// and `J` as the paper does (section III-C): zero at the same orientations, but far from
    /// them (a grasp yaw off by pi) its other rows hardly respond to the joints.
    pub twist_swing_error: bool,
    /// Lock a joint that sits at a limit and would be pushed beyond it, and recompute the step
    /// without it. `false` is the paper's plain clamping (eq. 6), which can stall at a limit.
    pub lock_joints_at_limits: bool,
    /// When the costmap truncates the base's step, recompute the step with the base sliding along
    /// the obstacle (or locked), so that the other joints take over. `false` is the paper's plain
    /// truncation, which can stall against an obstacle.
    pub slide_along_obstacles: bool,
    /// Keep |e|, H and q of every iteration in [`Solution::trace`](crate::Solution::trace).
    pub record: bool,
    /// When the base starts in an obstacle, move it to the nearest free position first instead
    /// of failing with [`Error::StartInObstacle`].
    pub move_out_of_obstacle: bool,
    /// Collision avoidance (used when the solver has a scene, [`Solver::with_scene`]): the
    /// activation distance d_B of eq. (9) (m). Pairs closer than this are pushed apart.
    ///
    /// [`Solver::with_scene`]: crate::Solver::with_scene
    pub activation_distance: f64,
    /// The gain s of eq. (9): `g = s (d - d_B)^2` for `0 <= d <= d_B` (and its continuation
    /// below 0), summed over the pairs within d_B into H_collision (eq. 10), whose gradient joins
    /// the joint-limit term in the nullspace. 0 turns the term off.
    pub collision_gain: f64,
    /// A link closer than this (m) to an obstacle is a collision: the final check refuses it,
    /// and the step keeps every link at least this far from the scene. Two links of the robot
    /// collide when they touch (neighbouring links of a real arm are often closer than any useful
    /// margin).
    pub collision_margin: f64,
    /// Check the robot's links against each other (the pairs its collision model keeps), not
    /// only against the scene.
    pub self_collision: bool,
    /// The velocity damper on each pair within d_B, a constraint of higher priority than the
    /// task: one step may close a pair's gap to 1 mm beyond the margin by at most this
    /// fraction, `d(next) - c >= (1 - damper) (d - c)` to first order with `c = margin + 1 mm`;
    /// a pair already closer than `c` is pushed out by the same fraction of its depth below `c`
    /// (so that a pair pushed out of a collision crosses the margin). 0 turns it off (the
    /// paper's eq. 9 alone, a nullspace term that the task can override). With it on, a step
    /// that still brings a pair closer than the margin is halved until none is.
    pub collision_damper: f64,
    /// Evaluate the collision terms in every iteration, as the paper's eqs. (9)-(10) do. `false`
    /// (the default) checks collisions only once the pose is reached: a pose reached in collision
    /// is then repaired, the cost and dampers pushing the colliding links out
    /// while the task holds the pose (an IK answer's path need not be free of collision, and
    /// obstacles met on the way trap the arm in front of them); a repair that does not free
    /// the pose within a few dozen iterations gives way to the next start, and a pose reached
    /// with a link more than 5 cm inside an obstacle gives way to it at once.
    pub collisions_from_start: bool,
    /// The most restarts of a solve with a scene (in place of `max_restarts`): furniture traps
    /// more attempts than an open floor does. Its restarts also start the arm from a seeded
    /// random posture, and one in an obstacle moves to the nearest free base position.
    pub collision_restarts: usize,
    /// The most time one solve may take, in seconds (`None`: no limit). When it runs out, the
    /// solve returns its best attempt so far (within the limit plus the cost of one iteration),
    /// with [`Status::TimeLimit`](crate::Status::TimeLimit) unless that attempt passed the final
    /// check. A solve that stops on its time depends on the machine's speed, so its answer is
    /// not reproducible to the bit as every other is; leave it `None` where that matters.
    pub time_limit: Option<f64>,
}

impl SolverOptions {
    /// The loop exactly as the paper publishes it: eqs. (4) and (8) as printed, plain clamping
    /// (eq. 6), plain truncation of blocked base steps, the full task error in every step, the
    /// free row removed (section III-C), no step scaling, no fading of the joint-limit term, no
    /// restarts; with a scene, collisions only through the nullspace cost of eqs. (9)-(10) (no
    /// velocity damper). For reproducing the paper and for comparisons; the defaults converge far more
    /// often.
    ///
    /// What the paper does not publish keeps the default's value: W = I, K = I, dt = 1, the
    /// tolerance 1e-5 (published), `k_i` as [`SolverOptions::literal_joint_limit_term`] says with
    /// alpha = 0.5, a bisection tolerance of 1 mm, and the damped least-squares fallback when
    /// `J W^-1 J^T` is ill-conditioned (the paper says nothing of singular steps).
    pub fn paper() -> Self {
        SolverOptions {
            max_restarts: 0,
            max_linear_error: f64::INFINITY,
            max_angular_error: f64::INFINITY,
            max_joint_step: f64::INFINITY,
            null_space_fade: 0.0,
            literal_joint_limit_term: true,
            twist_swing_error: false,
            lock_joints_at_limits: false,
            slide_along_obstacles: false,
            collision_damper: 0.0,
            collisions_from_start: true,
            collision_restarts: 0,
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
            task_gain: [1.0; 6],
            dt: 1.0,
            joint_limit_gain: JointLimitGain::Uniform(DEFAULT_JOINT_LIMIT_GAIN),
            tolerance: 1e-5,
            bisection_tolerance: 1e-3,
            max_iterations: 500,
            max_restarts: 8,
            max_linear_error: 0.3,
            max_angular_error: 0.6,
            max_joint_step: 0.5,
            null_space_fade: 1e-3,
            literal_joint_limit_term: false,
            twist_swing_error: true,
            lock_joints_at_limits: true,
            slide_along_obstacles: true,
            record: false,
            move_out_of_obstacle: false,
            activation_distance: 0.1,
            collision_gain: 10.0,
            collision_margin: 0.01,
            self_collision: true,
            collision_damper: 0.5,
            collisions_from_start: false,
            collision_restarts: 48,
            time_limit: None,
        }
    }
}

/// The default joint-limit strength alpha_i for every bounded joint (see
/// [`SolverOptions::joint_limit_gain`]).
pub const DEFAULT_JOINT_LIMIT_GAIN: f64 = 0.5;

/// The largest [`SolverOptions::max_iterations`] accepted: 10^8 iterations are a couple of
/// minutes of one solve.
pub const MAX_ITERATIONS: usize = 100_000_000;

impl SolverOptions {
    /// Checks every option that does not depend on the robot: numbers in range.
    ///
    /// # Errors
    /// [`Error::InvalidValue`] naming the option (`solver option dt`) and its value.
    pub fn validate(&self) -> Result<()> {
        let name = |option: &str| format!("solver option {option}");
        if let Some(weights) = &self.weights {
            each_positive(&name("weights"), weights)?;
        }
        each_positive(&name("task_gain"), &self.task_gain)?;
        positive(&name("dt"), self.dt)?;
        positive(&name("tolerance"), self.tolerance)?;
        positive(&name("bisection_tolerance"), self.bisection_tolerance)?;
        if self.max_iterations > MAX_ITERATIONS {
            return Err(Error::invalid(
                name("max_iterations"),
                self.max_iterations as f64,
                format!("must be at most {MAX_ITERATIONS} (minutes of solving; split the work instead)"),
            ));
        }
        // +inf disables these limits (as in `SolverOptions::paper`).
        positive_or_infinite(&name("max_linear_error"), self.max_linear_error)?;
        positive_or_infinite(&name("max_angular_error"), self.max_angular_error)?;
        positive_or_infinite(&name("max_joint_step"), self.max_joint_step)?;
        crate::check::non_negative(&name("null_space_fade"), self.null_space_fade)?;
        crate::check::non_negative(&name("collision_margin"), self.collision_margin)?;
        positive(&name("activation_distance"), self.activation_distance)?;
        if self.activation_distance <= self.collision_margin {
            return Err(Error::invalid(
                name("activation_distance"),
                self.activation_distance,
                format!(
                    "must be greater than collision_margin ({})",
                    crate::error::Num(self.collision_margin)
                ),
            ));
        }
        crate::check::non_negative(&name("collision_gain"), self.collision_gain)?;
        if let Some(limit) = self.time_limit {
            if !(limit.is_finite() && limit > 0.0) {
                return Err(Error::invalid(
                    name("time_limit"),
                    limit,
                    "must be a positive number of seconds (None: no limit)",
                ));
            }
        }
        if !(0.0..=1.0).contains(&self.collision_damper) {
            return Err(Error::invalid(
                name("collision_damper"),
                self.collision_damper,
                "must be between 0 and 1",
            ));
        }
        match &self.joint_limit_gain {
            JointLimitGain::Uniform(k) => crate::check::non_negative(&name("joint_limit_gain"), *k),
            JointLimitGain::PerDof(k) => each_non_negative(&name("joint_limit_gain"), k),
        }
    }

    /// [`SolverOptions::validate`], and the per-DoF options' lengths against `robot`.
    ///
    /// # Errors
    /// [`Error::InvalidValue`] as [`SolverOptions::validate`]; [`Error::Shape`] for `weights` or
    /// `joint_limit_gain` of the wrong length.
    pub fn validate_for(&self, robot: &Robot) -> Result<()> {
        self.validate()?;
        let n = robot.dof();
        let expected = format!("({n},), one per DoF of {:?}", robot.name());
        if let Some(weights) = self.weights.as_ref().filter(|w| w.len() != n) {
            return Err(Error::shape("weights", expected, format!("({},)", weights.len())));
        }
        if let JointLimitGain::PerDof(k) = &self.joint_limit_gain {
            if k.len() != n {
                return Err(Error::shape(
                    "joint_limit_gain",
                    expected,
                    format!("({},)", k.len()),
                ));
            }
        }
        Ok(())
    }
}
