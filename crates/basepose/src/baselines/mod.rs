//! The two approaches the paper compares against (its section I and III-A), so that its claim
//! "the total number of iterations of grid search and population search are at least 10x ours"
//! can be measured on the same robot, costmap and targets.
//!
//! Both search base poses `(x, y, theta)` and, for every candidate, solve an **arm-only** IK with
//! the base fixed at the candidate: the target is brought into the candidate's base frame
//! (`T_base^-1 * target`, `T_base = Translation(x, y, 0) * RotZ(theta)`, the planar base of
//! [`Robot`]) and solved by basepose's own [`Solver`] on a fixed-base [`Robot`] of the same URDF
//! chain. Using the same solver, tolerance and joint-limit term as the whole-body solve keeps the
//! comparison about the *search*, not about two different IK codes.
//!
//! - [`GridSearch`], after Yamazaki et al. 2008 (the paper's \[2\], \[3\]): hill climbing over a grid
//!   of base positions, each cell scored by the arm's manipulability at its IK solution, from
//!   several random start cells.
//! - [`PopulationSearch`], after Berenson et al. 2008 (the paper's \[4\]): a population of 84 base
//!   poses evolved over generations.
//!
//! A candidate is valid when its base centre is free ([`FreeSpace::is_free`]) and its arm IK
//! converged ([`Solution::converged`]), and the whole-body configuration it gives reaches the
//! target by FK of the planar robot within the IK tolerance. Everything is counted: IK calls,
//! the iterations of every IK call, and costmap queries (through [`CountingFreeSpace`]).
//!
//! # Per-candidate IK
//! [`baseline_ik_options`]: the whole-body solver's defaults with `max_iterations` 100 and no
//! restarts. The published baselines run one IK per candidate base pose; a fixed-base solve has
//! no other base pose to restart from anyway. Every candidate starts from the arm at mid-range,
//! so that a cell's result does not depend on the path the search took to it (which is what makes
//! caching a cell's result within one search correct). An IK call on an unreachable candidate
//! runs its whole budget of 100 iterations, as a numerical IK with an iteration cap does; the
//! results also count the iterations of converged calls alone
//! ([`BaselineResult::converged_ik_iterations`]), a lower bound that charges nothing for them.

mod grid;
mod population;

pub use grid::{GridSearch, GridSearchOptions};
pub use population::{PopulationSearch, PopulationSearchOptions};

use nalgebra::{DVector, Vector2, Vector3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use crate::check::wrap_angle;
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::map::free_space::{CountingFreeSpace, FreeSpace};
use crate::robot::{Base, Robot};
use crate::solver::{Solution, Solver, SolverOptions};
use crate::task::{AxesFrame, Task, TaskAxis};

/// The iteration budget of one per-candidate arm IK (see [`baseline_ik_options`]).
pub const BASELINE_IK_MAX_ITERATIONS: usize = 100;

/// The arm-only IK options the baselines use by default: [`SolverOptions::default`] (tolerance
/// 1e-5, joint-limit term, clipping) with [`BASELINE_IK_MAX_ITERATIONS`] iterations and no
/// restarts, one IK per candidate as in the published baselines.
pub fn baseline_ik_options() -> SolverOptions {
    SolverOptions {
        max_iterations: BASELINE_IK_MAX_ITERATIONS,
        max_restarts: 0,
        ..SolverOptions::default()
    }
}

/// What a baseline maximises over valid candidates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Score {
    /// Yoshikawa's manipulability `sqrt(det(J J^T))` of the arm (its 6 x arm-DoF Jacobian, all
    /// six rows whatever the task leaves free) at the IK solution, as Yamazaki et al. use.
    #[default]
    Manipulability,
    /// `-H`, minus the joint-limit cost of eq. (7) with `k_i = 1`: the paper's secondary
    /// objective, so that the baselines optimise what the whole-body solver does.
    JointLimits,
}

impl crate::names::Named for Score {
    const WHAT: &'static str = "score";
    const VALUES: &'static [Self] = &[Score::Manipulability, Score::JointLimits];

    fn name(self) -> &'static str {
        match self {
            Score::Manipulability => "manipulability",
            Score::JointLimits => "joint_limits",
        }
    }
}

/// The outcome of a baseline search, with everything it cost.
#[derive(Clone, Debug, PartialEq)]
pub struct BaselineResult {
    /// The best valid base pose `(x, y, theta)`; NaN when `valid` is false.
    pub base_pose: [f64; 3],
    /// The arm's IK solution at `base_pose`, in the fixed-base robot's DoF order (the planar
    /// robot's DoFs after the base); empty when `valid` is false.
    pub arm_q: DVector<f64>,
    /// The whole-body configuration of the planar robot: `base_pose` then `arm_q`; empty when
    /// `valid` is false. FK of the planar robot at `q` reaches the target within the IK
    /// tolerance (checked before a candidate is accepted).
    pub q: DVector<f64>,
    /// The score of the best candidate (see [`Score`]); `-inf` when `valid` is false.
    pub score: f64,
    /// Whether a valid base pose was found. A search that finds none says so: it never returns
    /// an unchecked pose.
    pub valid: bool,
    /// The number of arm IK solves.
    pub ik_calls: usize,
    /// The sum of [`Solution::iterations`] over all arm IK solves.
    pub ik_iterations: usize,
    /// The number of arm IK solves that converged.
    pub converged_ik_calls: usize,
    /// The sum of [`Solution::iterations`] over the converged solves only.
    pub converged_ik_iterations: usize,
    /// The number of [`FreeSpace::is_free`] calls (0 without a free space).
    pub costmap_queries: usize,
    /// The number of distinct candidate base poses evaluated (an evaluation whose base is not
    /// free costs a costmap query but no IK call).
    pub evaluated_poses: usize,
}

/// What both baselines derive from the planar robot once: the fixed-base arm and its reach.
#[derive(Clone, Debug)]
struct ArmModel {
    arm: Robot,
    /// The tip's planar offset from the base centre with the arm at mid-range: a base that puts
    /// the object there "faces" it.
    reach_offset: Vector2<f64>,
    /// The largest horizontal distance of the tip from the base centre found by FK over
    /// [`REACH_SAMPLES`] seeded random arm configurations (workspace analysis by FK only: no IK,
    /// not counted). No base farther than this from the object can be valid.
    reach_radius: f64,
}

/// How many arm configurations the reach radius is estimated from.
const REACH_SAMPLES: usize = 2000;
/// The seed of that estimate: fixed, so that a robot's reach is the same in every search.
const REACH_SEED: u64 = 2008;

impl ArmModel {
    fn new(robot: &Robot) -> Result<Self> {
        if robot.base() != Base::Planar {
            return Err(Error::FixedBaseRobot {
                robot: robot.name().to_string(),
                what: "a baseline",
            });
        }
        let arm = fixed_base_arm(robot)?;
        let reach_offset = Vector2::from(arm.mid_reach());
        let reach_radius = reach_radius(&arm)?.max(reach_offset.norm());
        Ok(ArmModel {
            arm,
            reach_offset,
            reach_radius,
        })
    }

    /// The heading that puts the object at the arm's mid-range bearing from a base at `(x, y)`.
    fn facing_heading(&self, x: f64, y: f64, object: &Vector3<f64>) -> f64 {
        let toward = (object.y - y).atan2(object.x - x);
        wrap_angle(toward - self.reach_offset.y.atan2(self.reach_offset.x))
    }
}

/// The same URDF chain (same joints, same limits) with the base fixed.
fn fixed_base_arm(robot: &Robot) -> Result<Robot> {
    robot.with_base(Base::Fixed)
}

fn reach_radius(arm: &Robot) -> Result<f64> {
    let mut rng = SmallRng::seed_from_u64(REACH_SEED);
    let mut radius = 0.0_f64;
    for _ in 0..REACH_SAMPLES {
        let q = arm.random_configuration(&mut rng, &Default::default())?;
        let tip = arm.fk_unchecked(q.as_slice()).translation;
        radius = radius.max(tip.x.hypot(tip.y));
    }
    Ok(radius)
}

/// A standard normal sample (Box-Muller), to keep the dependency list as it is.
fn standard_normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    let u1 = 1.0 - rng.random::<f64>(); // in (0, 1]: ln is finite
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Checks that the task's free axes mean the same in every base frame.
///
/// Free axes named in the target frame move with the target. Named in the world frame, they are
/// the same in a base frame turned about the vertical only when the turn maps the free set onto
/// itself: z and yaw alone, x with y, roll with pitch.
fn check_task(task: &Task) -> Result<()> {
    let c = task.constrained();
    let paired = c[0] == c[1] && c[3] == c[4];
    if task.axes_frame() == AxesFrame::World && !paired {
        return Err(Error::InvalidTarget {
            message: "the baselines solve in the candidate base's frame, where a world-frame free x \
                      without y (or roll without pitch) is a different axis; free both, or name the \
                      free axes in the target frame"
                .to_string(),
        });
    }
    Ok(())
}

/// `task` as seen from a base at `pose`: the target in the base frame, the same free axes.
fn task_in_base_frame(task: &Task, pose: [f64; 3]) -> Result<Task> {
    let target = Frame::planar(pose[0], pose[1], pose[2])
        .inverse()
        .compose(task.target());
    let free: Vec<TaskAxis> = TaskAxis::ALL
        .into_iter()
        .zip(task.constrained())
        .filter(|(_, constrained)| !constrained)
        .map(|(axis, _)| axis)
        .collect();
    let local = Task::new(target)?;
    if free.is_empty() {
        Ok(local)
    } else {
        local.with_free(&free, task.axes_frame())
    }
}

/// One evaluated candidate: `arm_q` is `Some` only when it is valid.
#[derive(Clone, Debug)]
struct Candidate {
    pose: [f64; 3],
    score: f64,
    arm_q: Option<DVector<f64>>,
}

impl Candidate {
    fn invalid(pose: [f64; 3]) -> Self {
        Candidate {
            pose,
            score: f64::NEG_INFINITY,
            arm_q: None,
        }
    }

    fn is_valid(&self) -> bool {
        self.arm_q.is_some()
    }
}

/// Evaluates candidate base poses for one search, counting everything they cost.
struct Evaluator<'s> {
    planar: &'s Robot,
    model: &'s ArmModel,
    solver: Solver<'s>,
    task: &'s Task,
    free_space: Option<CountingFreeSpace<'s>>,
    score: Score,
    start: DVector<f64>,
    ik_calls: usize,
    ik_iterations: usize,
    converged_calls: usize,
    converged_iterations: usize,
    evaluated: usize,
}

impl<'s> Evaluator<'s> {
    fn new(
        planar: &'s Robot,
        model: &'s ArmModel,
        ik: &SolverOptions,
        task: &'s Task,
        free_space: Option<&'s dyn FreeSpace>,
        score: Score,
    ) -> Result<Self> {
        check_task(task)?;
        Ok(Evaluator {
            planar,
            model,
            solver: Solver::new(&model.arm, ik.clone())?,
            task,
            free_space: free_space.map(CountingFreeSpace::new),
            score,
            start: model.arm.mid_configuration(),
            ik_calls: 0,
            ik_iterations: 0,
            converged_calls: 0,
            converged_iterations: 0,
            evaluated: 0,
        })
    }

    /// The object's position: the target's.
    fn object(&self) -> Vector3<f64> {
        self.task.target().translation
    }

    /// Whether a base centre at `(x, y)` is free (always, without a free space); counted.
    fn base_free(&self, x: f64, y: f64) -> bool {
        self.free_space.as_ref().map_or(true, |space| space.is_free(x, y))
    }

    /// Costmap first (cheap), then the arm IK; scores the candidate, `-inf` when invalid.
    fn evaluate(&mut self, pose: [f64; 3]) -> Result<Candidate> {
        self.evaluated += 1;
        if let Some(space) = &self.free_space {
            if !space.is_free(pose[0], pose[1]) {
                return Ok(Candidate::invalid(pose));
            }
        }
        let local = task_in_base_frame(self.task, pose)?;
        let solution = self.solver.solve(&local, self.start.as_slice())?;
        self.ik_calls += 1;
        self.ik_iterations += solution.iterations;
        if !solution.converged {
            return Ok(Candidate::invalid(pose));
        }
        self.converged_calls += 1;
        self.converged_iterations += solution.iterations;
        if !self.reaches_target(pose, &solution.q)? {
            return Ok(Candidate::invalid(pose));
        }
        let score = self.score_of(&solution)?;
        Ok(Candidate {
            pose,
            score,
            arm_q: Some(solution.q),
        })
    }

    /// FK of the planar robot at the whole-body configuration meets the tolerance.
    fn reaches_target(&self, pose: [f64; 3], arm_q: &DVector<f64>) -> Result<bool> {
        let q = whole_body(pose, arm_q);
        let tip = self.planar.fk(q.as_slice())?;
        Ok(self.task.error(&tip).norm() < self.solver.options().tolerance)
    }

    fn score_of(&self, solution: &Solution) -> Result<f64> {
        Ok(match self.score {
            Score::Manipulability => manipulability(&self.model.arm, solution.q.as_slice())?,
            Score::JointLimits => -solution.joint_limit_cost,
        })
    }

    fn finish(self, best: Option<Candidate>) -> BaselineResult {
        let costmap_queries = self.free_space.as_ref().map_or(0, CountingFreeSpace::queries);
        let (base_pose, arm_q, score, valid) = match best {
            Some(Candidate {
                pose,
                score,
                arm_q: Some(arm_q),
            }) => (pose, arm_q, score, true),
            _ => ([f64::NAN; 3], DVector::zeros(0), f64::NEG_INFINITY, false),
        };
        let q = if valid {
            whole_body(base_pose, &arm_q)
        } else {
            DVector::zeros(0)
        };
        BaselineResult {
            base_pose,
            arm_q,
            q,
            score,
            valid,
            ik_calls: self.ik_calls,
            ik_iterations: self.ik_iterations,
            converged_ik_calls: self.converged_calls,
            converged_ik_iterations: self.converged_iterations,
            costmap_queries,
            evaluated_poses: self.evaluated,
        }
    }
}

/// The planar robot's configuration: the base pose, then the arm's.
fn whole_body(pose: [f64; 3], arm_q: &DVector<f64>) -> DVector<f64> {
    DVector::from_iterator(3 + arm_q.len(), pose.iter().copied().chain(arm_q.iter().copied()))
}

/// Yoshikawa's manipulability `sqrt(det(J J^T))` of `robot` at `q`: the product of the
/// Jacobian's singular values. An arm of fewer than 6 DoFs takes `sqrt(det(J^T J))` instead,
/// the same product, which `J J^T` (rank below 6) would make 0 everywhere.
fn manipulability(robot: &Robot, q: &[f64]) -> Result<f64> {
    let j = robot.jacobian(q)?;
    let determinant = if j.ncols() >= j.nrows() {
        (&j * j.transpose()).determinant()
    } else {
        (j.transpose() * &j).determinant()
    };
    Ok(determinant.max(0.0).sqrt())
}

/// Whether `candidate` beats `best` (valid and strictly higher score).
fn improves(candidate: &Candidate, best: &Option<Candidate>) -> bool {
    match best {
        _ if !candidate.is_valid() => false,
        Some(b) => candidate.score > b.score,
        None => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_base_frame_task_reaches_the_same_world_pose() {
        let target = Frame {
            rotation: nalgebra::Rotation3::from_euler_angles(0.1, -0.3, 0.7).into_inner(),
            translation: Vector3::new(1.5, 0.2, 0.8),
        };
        let task = Task::new(target).unwrap();
        let pose = [0.9, -0.4, 0.6];
        let local = task_in_base_frame(&task, pose).unwrap();
        let back = Frame::planar(pose[0], pose[1], pose[2]).compose(local.target());
        assert!((back.translation - target.translation).norm() < 1e-12);
        assert!((back.rotation - target.rotation).norm() < 1e-12);
    }

    #[test]
    fn world_free_axes_that_a_base_turn_changes_are_refused() {
        let task = Task::new(Frame::identity()).unwrap();
        let x_only = task.clone().with_free(&[TaskAxis::X], AxesFrame::World).unwrap();
        assert!(matches!(check_task(&x_only), Err(Error::InvalidTarget { .. })));
        let yaw = task
            .clone()
            .with_free(&[TaskAxis::Yaw], AxesFrame::World)
            .unwrap();
        assert!(check_task(&yaw).is_ok());
        let x_target = task.with_free(&[TaskAxis::X], AxesFrame::Target).unwrap();
        assert!(check_task(&x_target).is_ok());
    }

    #[test]
    fn angles_wrap_into_the_half_open_interval() {
        for (angle, expected) in [
            (0.0, 0.0),
            (4.0, 4.0 - std::f64::consts::TAU),
            (-3.5, -3.5 + std::f64::consts::TAU),
        ] {
            assert!((wrap_angle(angle) - expected).abs() < 1e-12);
        }
        assert!((wrap_angle(-std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
    }
}
