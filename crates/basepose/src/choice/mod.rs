//! The best of several candidates in one call: which arm, which grasp, which object.
//!
//! A pick request is rarely one pose for one arm: a can has side grasps at several headings and
//! heights, a two-armed robot can take it with either hand, and a robot clearing a table may
//! take the objects in any order. Each [`Candidate`] is one arm (a [`Robot`] to that arm's tip)
//! and one grasp (a [`Task`]); [`BestOf`] solves them all (in parallel) and ranks the converged
//! ones by a [`Rank`]: the joint-limit cost H of eq. (7), as the paper chooses among its grasp
//! vectors (section III-C), the drive from the robot's current position, the base's clearance
//! from obstacles, or a weighted sum of these.

use std::sync::atomic::{AtomicUsize, Ordering};

mod score;

use crate::error::{Error, Result};
use crate::interrupt::Interrupt;
use crate::map::region::BaseRegion;
use crate::robot::Robot;
use crate::scene::Scene;
use crate::solver::{in_turns, Solution, Solver, SolverOptions, Workers};
use crate::task::Task;
use score::Scorer;

/// One way of doing a pick: an arm (the robot's chain to that arm's tip) and a grasp.
#[derive(Clone, Debug)]
pub struct Candidate<'a> {
    /// The robot, loaded to the tip that grasps.
    pub robot: &'a Robot,
    /// The grasp: the tip's target and the axes left free.
    pub task: Task,
}

/// How candidates are ranked: the weights of a score that is lower for a better candidate,
///
/// `score = joint_limit_cost * H + travel * drive (m) - clearance * clearance (m)`,
///
/// with H the joint-limit cost of eq. (7) (k_i = 1) at the solution, the drive the length of the
/// shortest drive over the costmap from the current base position to the solved base position
/// ([`TravelField`](crate::TravelField); the straight line without a costmap), and the clearance
/// the costmap's [`Costmap::clearance`](crate::Costmap::clearance) at the solved base position.
/// The presets weigh one term alone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rank {
    /// The weight of H (dimensionless).
    pub joint_limit_cost: f64,
    /// The weight of the drive's length (1/m).
    pub travel: f64,
    /// The weight of the base's clearance (1/m), which lowers the score.
    pub clearance: f64,
}

impl Rank {
    /// The paper's criterion: the lowest joint-limit cost H.
    pub const JOINT_LIMIT_COST: Rank = Rank {
        joint_limit_cost: 1.0,
        travel: 0.0,
        clearance: 0.0,
    };
    /// The shortest drive from the current base position.
    pub const TRAVEL: Rank = Rank {
        joint_limit_cost: 0.0,
        travel: 1.0,
        clearance: 0.0,
    };
    /// The largest clearance of the base from obstacles.
    pub const CLEARANCE: Rank = Rank {
        joint_limit_cost: 0.0,
        travel: 0.0,
        clearance: 1.0,
    };

    /// Checks that every weight is finite and >= 0 and one is positive.
    ///
    /// # Errors
    /// [`Error::InvalidValue`] naming the weight.
    pub fn validate(&self) -> Result<()> {
        crate::check::non_negative("rank weight joint_limit_cost", self.joint_limit_cost)?;
        crate::check::non_negative("rank weight travel", self.travel)?;
        crate::check::non_negative("rank weight clearance", self.clearance)?;
        if self.joint_limit_cost + self.travel + self.clearance > 0.0 {
            Ok(())
        } else {
            Err(Error::invalid(
                "the sum of the rank weights",
                0.0,
                "must be positive (one weight at least)",
            ))
        }
    }
}

impl Default for Rank {
    /// [`Rank::JOINT_LIMIT_COST`].
    fn default() -> Self {
        Rank::JOINT_LIMIT_COST
    }
}

/// What became of one candidate.
#[derive(Debug)]
#[non_exhaustive]
// Most candidates are solved: boxing the solution would allocate for the common case to save
// room in the rare others.
#[allow(clippy::large_enum_variant)]
pub enum Outcome {
    /// It was solved (converged or not: see [`Solution::converged`]).
    Solved(Solution),
    /// It was not solved: no start around its target is in the region the base may be in (the
    /// error of the start search, naming the object and the circles tried).
    NoStart(Error),
    /// It was not solved: with [`BestOf::early_exit`], its score could not have beaten the best.
    Skipped,
}

impl Outcome {
    /// The solution, when the candidate was solved.
    pub fn solution(&self) -> Option<&Solution> {
        match self {
            Outcome::Solved(solution) => Some(solution),
            _ => None,
        }
    }
}

/// The result of [`BestOf::solve`].
#[derive(Debug)]
pub struct Choice {
    /// What became of each candidate, in the candidates' order.
    pub outcomes: Vec<Outcome>,
    /// Each candidate's score (see [`Rank`]); infinite for a candidate that is not ranked.
    pub scores: Vec<f64>,
    /// The index of the best candidate, `None` when none converged (with a finite score).
    pub best: Option<usize>,
    /// The converged candidates with a finite score, best first (ties in the candidates' order).
    /// With [`BestOf::early_exit`] it holds the candidates that were solved.
    pub ranking: Vec<usize>,
}

impl Choice {
    /// The best candidate's solution.
    pub fn best_solution(&self) -> Option<&Solution> {
        self.best.and_then(|i| self.outcomes[i].solution())
    }
}

/// Solves candidates and chooses the best (see the module docs of `choice`).
///
/// # Example
/// ```
/// use basepose::{AxesFrame, Base, BestOf, Candidate, Frame, Rank, Robot, SolverOptions, Task, TaskAxis};
///
/// let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../../python/basepose/data");
/// let left = Robot::from_urdf_file(format!("{data}/amigo.urdf"), "amigo/grippoint_left", Base::Planar)?;
/// let right = Robot::from_urdf_file(format!("{data}/amigo.urdf"), "amigo/grippoint_right", Base::Planar)?;
/// // A can 1.5 m ahead at 0.8 m, grasped from the side at two heights, with either hand.
/// let mut candidates = Vec::new();
/// for robot in [&left, &right] {
///     for z in [0.78, 0.84] {
///         let can = Frame::from_position_quaternion([1.5, 0.0, z], [0.0, 0.0, 0.0, 1.0])?;
///         let task = Task::new(can)?.with_free(&[TaskAxis::Yaw], AxesFrame::World)?;
///         candidates.push(Candidate { robot, task });
///     }
/// }
/// let choice = BestOf::new(&candidates, SolverOptions::default()).rank(Rank::JOINT_LIMIT_COST).solve(None, None)?;
/// let best = choice.best.expect("one converged");
/// assert_eq!(choice.ranking[0], best);
/// let h = |i: usize| choice.outcomes[i].solution().unwrap().joint_limit_cost;
/// assert!(choice.ranking.iter().all(|&i| h(best) <= h(i)));
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Clone)]
pub struct BestOf<'a> {
    candidates: &'a [Candidate<'a>],
    options: SolverOptions,
    region: BaseRegion<'a>,
    scene: Option<&'a Scene>,
    rank: Rank,
    current_base: Option<[f64; 2]>,
    early_exit: bool,
    interrupt: Option<&'a dyn Interrupt>,
    base_tolerance: Option<[f64; 3]>,
}

impl std::fmt::Debug for BestOf<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BestOf")
            .field("candidates", &self.candidates.len())
            .field("options", &self.options)
            .field("region", &self.region)
            .field("scene", &self.scene.map(Scene::len))
            .field("rank", &self.rank)
            .field("current_base", &self.current_base)
            .field("early_exit", &self.early_exit)
            .field("interrupt", &self.interrupt.is_some())
            .field("base_tolerance", &self.base_tolerance)
            .finish()
    }
}

impl<'a> BestOf<'a> {
    /// The candidates, each solved with `options` (the base anywhere, ranked by H, until the
    /// builder methods say otherwise).
    pub fn new(candidates: &'a [Candidate<'a>], options: SolverOptions) -> Self {
        BestOf {
            candidates,
            options,
            region: BaseRegion::Anywhere,
            scene: None,
            rank: Rank::default(),
            current_base: None,
            early_exit: false,
            interrupt: None,
            base_tolerance: None,
        }
    }

    /// Solves every candidate with room for the base tolerance `(dx, dy, dtheta)`, as
    /// [`Solver::with_base_tolerance`] does (a bad tolerance, or a candidate without a planar
    /// base, is the solve's error).
    pub fn with_base_tolerance(mut self, tolerance: [f64; 3]) -> Self {
        self.base_tolerance = Some(tolerance);
        self
    }

    /// Keeps every candidate's base in `region`, which also gives the costmap that travel and
    /// clearance are measured on.
    pub fn within(mut self, region: BaseRegion<'a>) -> Self {
        self.region = region;
        self
    }

    /// Keeps every candidate's whole body clear of `scene` and of itself, as
    /// [`Solver::with_scene`] does (each candidate's robot needs a collision model: the solve
    /// fails with [`Error::NoCollisionModel`] otherwise).
    pub fn with_scene(mut self, scene: &'a Scene) -> Self {
        self.scene = Some(scene);
        self
    }

    /// Ranks the converged candidates by `rank`.
    pub fn rank(mut self, rank: Rank) -> Self {
        self.rank = rank;
        self
    }

    /// Where the base stands now (x, y): what [`Rank::travel`] measures the drive from.
    pub fn current_base(mut self, position: [f64; 2]) -> Self {
        self.current_base = Some(position);
        self
    }

    /// Solves the candidates in order of a lower bound on their score, one round of as many as
    /// there are threads at a time, and stops once the best score so far is below the bound of
    /// every candidate left: those are [`Outcome::Skipped`]. `best` is the one a full solve
    /// chooses; which candidates are skipped depends on the thread count, not on timing. The
    /// bounds come from the drive and the clearance: at least the straight line from the current
    /// base to the target less the arm's reach, at most the clearance of the map within reach
    /// of the target; H is bounded below by 0 only, so a ranking by H alone skips nothing.
    pub fn early_exit(mut self, early_exit: bool) -> Self {
        self.early_exit = early_exit;
        self
    }

    /// Asks `interrupt` before each candidate and during each solve whether to stop.
    pub fn with_interrupt(mut self, interrupt: &'a dyn Interrupt) -> Self {
        self.interrupt = Some(interrupt);
        self
    }

    /// The solver for one candidate: the one place where a candidate's solve is configured.
    fn solver(&self, robot: &'a Robot) -> Result<Solver<'a>> {
        let mut solver = Solver::within(robot, self.options.clone(), self.region)?;
        if let Some(scene) = self.scene {
            solver = solver.with_scene(scene)?;
        }
        if let Some(stop) = self.interrupt {
            solver = solver.with_interrupt(stop);
        }
        if let Some(tolerance) = self.base_tolerance {
            solver = solver.with_base_tolerance(tolerance)?;
        }
        Ok(solver)
    }

    /// Solves the candidates (on `threads` threads, `None` for one per core; with `Some(1)` in
    /// turn on the calling thread) and ranks them; `progress` counts the candidates done. The
    /// results do not depend on the thread count (but for which candidates an early exit skips).
    ///
    /// # Errors
    /// [`Error::Shape`] for no candidates; [`Error::InvalidValue`] for bad rank weights or
    /// `threads == Some(0)`; [`Error::MissingInput`] for a travel ranking without a current
    /// base, or a clearance ranking without a costmap; [`Error::NotFree`] for a current base
    /// that is not free on the costmap; those of [`SolverOptions::validate_for`] for a robot the
    /// options do not fit; [`Error::Interrupted`].
    pub fn solve(&self, threads: Option<usize>, progress: Option<&AtomicUsize>) -> Result<Choice> {
        let n = self.candidates.len();
        if n == 0 {
            return Err(Error::shape("candidates", "at least 1 candidate", "0"));
        }
        self.rank.validate()?;
        for candidate in self.candidates {
            self.options.validate_for(candidate.robot)?;
        }
        let scorer = Scorer::new(self)?;
        let workers = threads.map(Workers::new).transpose()?;
        let solve_one = |i: usize| -> Result<Outcome> {
            if self.interrupt.is_some_and(|stop| stop.interrupted()) {
                return Err(Error::Interrupted);
            }
            let Candidate { robot, task } = &self.candidates[i];
            let outcome = match self.region.default_start(robot, task) {
                Ok(start) => Outcome::Solved(self.solver(robot)?.solve(task, start.as_slice())?),
                Err(err) if BaseRegion::is_no_start(&err) => Outcome::NoStart(err),
                Err(err) => return Err(err),
            };
            if let Some(counter) = progress {
                counter.fetch_add(1, Ordering::Relaxed);
            }
            Ok(outcome)
        };
        // One thread: the candidates are solved in turn on the calling thread (no pool to wake),
        // so that an interrupt that must be asked from this thread (Python's signals) is.
        let serial = threads == Some(1);
        let mut outcomes: Vec<Option<Outcome>> = (0..n).map(|_| None).collect();
        let mut scores = vec![f64::INFINITY; n];
        let mut order: Vec<usize> = (0..n).collect();
        let round = if self.early_exit {
            let bounds: Vec<f64> = (0..n).map(|i| scorer.lower_bound(&self.candidates[i])).collect();
            order.sort_by(|&a, &b| bounds[a].total_cmp(&bounds[b]).then(a.cmp(&b)));
            workers
                .as_ref()
                .map_or_else(rayon::current_num_threads, Workers::count)
        } else {
            n
        };
        let mut best = f64::INFINITY;
        for chunk in order.chunks(round.max(1)) {
            if self.early_exit && best < scorer.lower_bound(&self.candidates[chunk[0]]) {
                break;
            }
            let solved: Vec<Result<Outcome>> = if serial {
                // In turn, stopping at the first error (an interrupt).
                let mut solved = Vec::with_capacity(chunk.len());
                for &i in chunk {
                    let outcome = solve_one(i);
                    let failed = outcome.is_err();
                    solved.push(outcome);
                    if failed {
                        break;
                    }
                }
                solved
            } else {
                in_turns(chunk.len(), |k| solve_one(chunk[k]), workers.as_ref())
            };
            for (&i, outcome) in chunk.iter().zip(solved) {
                let outcome = outcome?;
                if let Outcome::Solved(solution) = &outcome {
                    scores[i] = scorer.score(solution);
                    best = best.min(scores[i]);
                }
                outcomes[i] = Some(outcome);
            }
        }
        let mut ranking: Vec<usize> = (0..n).filter(|&i| scores[i].is_finite()).collect();
        ranking.sort_by(|&a, &b| scores[a].total_cmp(&scores[b]).then(a.cmp(&b)));
        Ok(Choice {
            outcomes: outcomes
                .into_iter()
                .map(|o| o.unwrap_or(Outcome::Skipped))
                .collect(),
            scores,
            best: ranking.first().copied(),
            ranking,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rank_weights_must_be_non_negative_and_not_all_zero() {
        assert!(Rank::default().validate().is_ok());
        let zero = Rank {
            joint_limit_cost: 0.0,
            ..Rank::TRAVEL
        };
        assert!(zero.validate().is_ok());
        let none = Rank { travel: 0.0, ..zero };
        assert!(matches!(none.validate(), Err(Error::InvalidValue { .. })));
        let negative = Rank {
            clearance: -1.0,
            ..Rank::default()
        };
        let err = negative.validate().unwrap_err();
        assert!(err.to_string().contains("rank weight clearance"), "{err}");
        let nan = Rank {
            travel: f64::NAN,
            ..Rank::default()
        };
        assert!(nan.validate().is_err());
    }
}
