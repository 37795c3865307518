//! What a solve returns: [`Solution`], [`Status`] and the recorded [`TraceRow`]s.

use nalgebra::DVector;

/// How a solve ended: converged, or why not.
///
/// A solve that did not converge is diagnosed from the attempt that came closest: over its last
/// [`RECENT_ITERATIONS`] iterations, was the error still falling, was the base stopped by the
/// costmap, were joints held at their limits?
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Status {
    /// The final check passed: the error is below tolerance, the joints are within their limits,
    /// the base is free and (with a scene) no checked pair is closer than the collision margin.
    Converged,
    /// The iteration budget ran out while the error was still falling: more iterations may
    /// converge.
    MaxIterations,
    /// The target's height is outside the heights the tip can reach from any base pose.
    OutOfReach,
    /// The costmap stopped the base in most of the last iterations: the base cannot get close
    /// enough without entering an (inflated) obstacle.
    BaseBlocked,
    /// Joints sat at their limits in most of the last iterations, and the error stopped falling.
    JointLimits,
    /// The error stopped falling with the base free to move and no joint held at a limit (a
    /// local minimum, or a target the arm cannot reach in that orientation).
    Stalled,
    /// The best configuration has a joint outside its limits (cannot happen with clamping; the
    /// check is there so that `converged` is never claimed unchecked).
    OutsideLimits,
    /// The best configuration puts the base centre where the costmap does not allow it.
    BaseNotFree,
    /// Obstacles of the scene, or the robot's own links, held the step back in most of the last
    /// iterations and the error stopped falling: no collision-free way to the target was found.
    CollisionBlocked,
    /// The best configuration has a pair closer than the collision margin (see
    /// [`Solution::closest_pair`]).
    InCollision,
    /// No start was free: no base pose around the target is free on the costmap (or reachable),
    /// or the given start's base is in an obstacle. Nothing was solved; `q` is where the solve
    /// would have started ([`Solver::unstarted`](crate::Solver::unstarted)).
    NoFreeStart,
    /// [`SolverOptions::time_limit`](crate::SolverOptions::time_limit) ran out before the pose
    /// was reached: the best attempt so far.
    TimeLimit,
    /// The pose is reached, but not from every sample pose of the base tolerance
    /// ([`Solver::with_base_tolerance`](crate::Solver::with_base_tolerance)) with the arm alone:
    /// no base pose was found from which the arm reaches the target (within its limits, clear
    /// of the scene) wherever in the tolerance box the base is parked.
    BaseTolerance,
    /// The target is reached (collision-free when there is a scene), but no base pose was found
    /// from which the tip moves in along the straight approach asked for
    /// ([`Task::with_approach`](crate::Task::with_approach)): `q` is the plain answer.
    ApproachBlocked,
    /// The target's position lies inside an obstacle's solid (inside one of its parts, deeper
    /// than [`SolverOptions::collision_margin`](crate::SolverOptions::collision_margin)): no
    /// collision-free pose reaches it. Nothing was solved (`q` is the start, its distances are not
    /// computed); [`Solution::target_obstacle`] names the obstacle and the depth.
    TargetInObstacle,
}

/// How many of an attempt's last iterations [`Status`] is diagnosed from.
pub const RECENT_ITERATIONS: usize = 25;

impl Status {
    /// The status's name as the Python bindings and the command line show it (`"converged"`,
    /// `"base_blocked"`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::MaxIterations => "max_iterations",
            Status::OutOfReach => "out_of_reach",
            Status::BaseBlocked => "base_blocked",
            Status::JointLimits => "joint_limits",
            Status::Stalled => "stalled",
            Status::OutsideLimits => "outside_limits",
            Status::BaseNotFree => "base_not_free",
            Status::CollisionBlocked => "collision_blocked",
            Status::InCollision => "in_collision",
            Status::NoFreeStart => "no_free_start",
            Status::TimeLimit => "time_limit",
            Status::BaseTolerance => "base_tolerance",
            Status::ApproachBlocked => "approach_blocked",
            Status::TargetInObstacle => "target_in_obstacle",
        }
    }

    /// Every status, in declaration order.
    pub const ALL: [Status; 15] = [
        Status::Converged,
        Status::MaxIterations,
        Status::OutOfReach,
        Status::BaseBlocked,
        Status::JointLimits,
        Status::Stalled,
        Status::OutsideLimits,
        Status::BaseNotFree,
        Status::CollisionBlocked,
        Status::InCollision,
        Status::NoFreeStart,
        Status::TimeLimit,
        Status::BaseTolerance,
        Status::ApproachBlocked,
        Status::TargetInObstacle,
    ];

    /// What the status means, in a sentence for a person.
    pub fn description(self) -> &'static str {
        match self {
            Status::Converged => "converged: the pose is reached within tolerance, joints within limits, base free",
            Status::MaxIterations => "the iteration budget ran out while the error was still falling (more iterations may converge)",
            Status::OutOfReach => "the target's height is outside what the tip can reach from any base pose",
            Status::BaseBlocked => "the costmap stopped the base: it cannot get close enough without entering an inflated obstacle",
            Status::JointLimits => "joints held at their limits stopped the error from falling",
            Status::Stalled => "the error stopped falling (a local minimum, or an orientation the arm cannot take there)",
            Status::OutsideLimits => "the best configuration has a joint outside its limits",
            Status::BaseNotFree => "the best configuration puts the base where the costmap does not allow it",
            Status::CollisionBlocked => "obstacles or the robot's own links held the step back: no collision-free way to the target was found",
            Status::InCollision => "the best configuration has a pair of bodies closer than the collision margin",
            Status::TimeLimit => "the time limit ran out before the pose was reached (the best attempt so far)",
            Status::ApproachBlocked => "the target is reached, but from no base pose found can the tip move in along the straight approach without leaving it, a joint jumping or a collision",
            Status::TargetInObstacle => "the target's position lies inside an obstacle's solid (target_obstacle names it): nothing was solved",
            Status::NoFreeStart => "no start was free: no base pose around the target is free on the costmap, or the given start's base is in an obstacle (nothing was solved)",
            Status::BaseTolerance => "the pose is reached, but the arm alone does not reach it (within limits, collision-free) from every sample base pose of the base tolerance box",
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One iteration of a recorded solve.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceRow {
    /// The attempt this iteration belongs to (0 for the first start).
    pub attempt: usize,
    /// The norm of the constrained error before the step.
    pub error: f64,
    /// The joint-limit cost H (k_i = 1) before the step.
    pub joint_limit_cost: f64,
    /// The configuration before the step.
    pub q: DVector<f64>,
}

/// The result of a solve.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The best configuration seen: the converged one, or the one with the smallest error. With
    /// a planar base, its `base_theta` is wrapped into `(-pi, pi]` (FK is unchanged by that).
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
    pub joint_limit_cost: f64,
    /// With a scene: the smallest signed distance (m) over the checked pairs at `q` (robot
    /// against scene, and robot against itself when self-collision is on); `None` without a
    /// scene, or when nothing is checked.
    pub min_distance: Option<f64>,
    /// The names of that pair: a link and an obstacle, or two links.
    pub closest_pair: Option<(String, String)>,
    /// With a scene: the nearest obstacle, as the distance (m) from it to the nearest link and
    /// their names (link, obstacle); `None` without a scene or for an empty one.
    pub nearest_obstacle: Option<(f64, (String, String))>,
    /// With a scene and self-collision on: the nearest pair of the robot's own checked links,
    /// their distance (m) and names; `None` otherwise.
    pub nearest_self: Option<(f64, (String, String))>,
    /// With [`Status::TargetInObstacle`]: the obstacle whose solid holds the target's position,
    /// and how deep (m; at least the collision margin); `None` otherwise.
    pub target_obstacle: Option<(String, f64)>,
    /// The collision queries the solve made (each checks the whole robot at one configuration),
    /// the final check included; 0 without a scene.
    pub collision_queries: usize,
    /// Every iteration, when [`SolverOptions::record`](crate::SolverOptions::record) is set.
    pub trace: Vec<TraceRow>,
    /// With a base tolerance ([`Solver::with_base_tolerance`](crate::Solver::with_base_tolerance)):
    /// the arm-only solves at its sample base poses; `None` without one.
    pub base_tolerance: Option<crate::solver::BaseToleranceCheck>,
    /// With an approach ([`Task::with_approach`](crate::Task::with_approach)) and converged: the
    /// whole-body configurations from the pre-grasp pose (first) to the grasp (last, equal to
    /// `q`), one base pose in every row, that keep the tip on the straight segment between the
    /// two poses within [`APPROACH_POSITION_TOLERANCE`](crate::APPROACH_POSITION_TOLERANCE) and
    /// [`APPROACH_ROTATION_TOLERANCE`](crate::APPROACH_ROTATION_TOLERANCE) (the task's free axes
    /// left free), move no joint by more than [`APPROACH_REVOLUTE_STEP`](crate::APPROACH_REVOLUTE_STEP)
    /// (rad) or [`APPROACH_PRISMATIC_STEP`](crate::APPROACH_PRISMATIC_STEP) (m) from one row to
    /// the next, cover the segment in steps of at most [`APPROACH_STEP`](crate::APPROACH_STEP),
    /// keep the joints within their limits and, with a scene, every row collision-free by the
    /// verdict `q` passes. `None` without an approach or when the solve did not converge.
    pub approach_path: Option<Vec<DVector<f64>>>,
}

impl Solution {
    /// The base pose `(x, y, theta)`, theta in `(-pi, pi]`; `None` for a fixed base, whose `q`
    /// holds no base pose (its first entries are arm joints).
    pub fn base_pose(&self) -> Option<[f64; 3]> {
        (self.base == crate::robot::Base::Planar).then(|| [self.q[0], self.q[1], self.q[2]])
    }
}

impl crate::names::Named for Status {
    const WHAT: &'static str = "status";
    const VALUES: &'static [Self] = &Status::ALL;

    fn name(self) -> &'static str {
        Status::name(self)
    }
}
