//! Population search over base poses, after Berenson et al. 2008 (the paper's [4]).

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use super::{improves, standard_normal, ArmModel, BaselineResult, Candidate, Evaluator, Score};
use crate::check::{non_negative, positive, wrap_angle};
use crate::error::{Error, Result};
use crate::map::free_space::FreeSpace;
use crate::robot::Robot;
use crate::solver::SolverOptions;
use crate::task::Task;

/// How [`PopulationSearch`] is tuned. [`PopulationSearchOptions::default`] gives the values
/// below.
#[derive(Clone, Debug, PartialEq)]
pub struct PopulationSearchOptions {
    /// The number of individuals (base poses). Default 84, Berenson et al.'s population size.
    pub population: usize,
    /// The most generations after the initial population. Default 30.
    pub max_generations: usize,
    /// Stop when the best valid score has not improved by `min_improvement` for this many
    /// generations in a row. Default 3.
    pub patience: usize,
    /// The relative improvement of the best score that counts as progress:
    /// `new > old + min_improvement * |old|`. Default 0.01 (1%).
    pub min_improvement: f64,
    /// The initial positions are drawn uniformly from the disc of radius reach + `margin` around
    /// the object (m). Default 0.2: a little outside the arm's reach, so that the boundary of
    /// the valid region is sampled from both sides.
    pub margin: f64,
    /// The initial headings are drawn uniformly within `+- heading_spread` (rad) of the heading
    /// that faces the object (the object at the arm's mid-range bearing). Default pi/4: a prior
    /// as informed as the grid search's, with room for evolution to find a better heading.
    pub heading_spread: f64,
    /// The standard deviation of the Gaussian mutation of x and y (m). Default 0.1, the grid's
    /// spacing.
    pub position_sigma: f64,
    /// The standard deviation of the Gaussian mutation of theta (rad). Default 0.15 (8.6 deg).
    pub heading_sigma: f64,
    /// The probability that a child blends two parents (a random convex combination of their
    /// poses) before mutation; otherwise it mutates one parent. Default 0.5.
    pub crossover: f64,
    /// The seed of all random draws.
    pub seed: u64,
    /// What an individual scores. Default manipulability, as the grid search.
    pub score: Score,
    /// The options of each per-individual arm IK. Default [`super::baseline_ik_options`].
    pub ik: SolverOptions,
}

impl Default for PopulationSearchOptions {
    fn default() -> Self {
        PopulationSearchOptions {
            population: 84,
            max_generations: 30,
            patience: 3,
            min_improvement: 0.01,
            margin: 0.2,
            heading_spread: std::f64::consts::FRAC_PI_4,
            position_sigma: 0.1,
            heading_sigma: 0.15,
            crossover: 0.5,
            seed: 0,
            score: Score::Manipulability,
            ik: super::baseline_ik_options(),
        }
    }
}

/// An evolutionary search over base poses `(x, y, theta)`.
///
/// The initial population is drawn around the object (see
/// [`PopulationSearchOptions::margin`] and [`PopulationSearchOptions::heading_spread`]); every
/// individual is scored by an arm-only IK. Each generation keeps the best half (truncation
/// selection, so the best individual always survives) and refills the population with children
/// of random survivors: crossover with probability [`PopulationSearchOptions::crossover`], then
/// Gaussian mutation. The search stops after [`PopulationSearchOptions::max_generations`], or
/// once a valid individual exists and the best score has stalled for
/// [`PopulationSearchOptions::patience`] generations. Survivors are not re-evaluated: only new
/// individuals cost an IK call.
///
/// # Example
/// ```
/// use basepose::{AxesFrame, Base, Frame, PopulationSearch, PopulationSearchOptions, Robot, Task, TaskAxis};
///
/// let urdf = r#"<robot name="telescope">
///   <link name="root"/><link name="turret"/><link name="upper"/><link name="tool"/>
///   <joint name="yaw" type="revolute">
///     <parent link="root"/><child link="turret"/><axis xyz="0 0 1"/>
///     <limit lower="-1" upper="1" effort="1" velocity="1"/>
///   </joint>
///   <joint name="lift" type="prismatic">
///     <parent link="turret"/><child link="upper"/><axis xyz="0 0 1"/>
///     <limit lower="0.2" upper="1.2" effort="1" velocity="1"/>
///   </joint>
///   <joint name="reach" type="prismatic">
///     <parent link="upper"/><child link="tool"/><axis xyz="1 0 0"/>
///     <limit lower="0.2" upper="0.8" effort="1" velocity="1"/>
///   </joint>
/// </robot>"#;
/// let robot = Robot::from_urdf_str(urdf, "tool", Base::Planar)?;
/// let mut goal = Frame::identity();
/// goal.translation = nalgebra::Vector3::new(2.0, 1.0, 0.9);
/// // A turret (+-1 rad), a lift and a telescopic reach (0.2 to 0.8 m); the tool stays level,
/// // so roll and pitch are met everywhere and yaw is left free.
/// let task = Task::new(goal)?.with_free(&[TaskAxis::Yaw], AxesFrame::World)?;
/// let search = PopulationSearch::new(&robot, PopulationSearchOptions::default())?;
/// let result = search.search(&task)?;
/// assert!(result.valid);
/// let tip = robot.fk(result.q.as_slice())?;
/// assert!((tip.translation - goal.translation).norm() < 1e-5);
/// assert!(result.ik_calls >= 84); // the initial population alone
/// # Ok::<(), basepose::Error>(())
/// ```
pub struct PopulationSearch<'a> {
    robot: &'a Robot,
    model: ArmModel,
    free_space: Option<&'a dyn FreeSpace>,
    options: PopulationSearchOptions,
}

impl std::fmt::Debug for PopulationSearch<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PopulationSearch")
            .field("robot", &self.robot.name())
            .field("free_space", &self.free_space.is_some())
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}

impl<'a> PopulationSearch<'a> {
    /// A population search for the planar `robot`; its arm IK runs on the same chain with the
    /// base fixed.
    ///
    /// # Errors
    /// [`crate::Error::InvalidValue`] naming the option and value out of range (`ik` options
    /// are checked against the fixed-base arm), or `robot` when it does not have a planar base.
    pub fn new(robot: &'a Robot, options: PopulationSearchOptions) -> Result<Self> {
        let model = ArmModel::new(robot)?;
        validate(&options)?;
        crate::solver::Solver::new(&model.arm, options.ik.clone())?;
        Ok(PopulationSearch {
            robot,
            model,
            free_space: None,
            options,
        })
    }

    /// Keeps the base centre inside `free_space`: an individual outside it is invalid.
    pub fn with_free_space(mut self, free_space: &'a dyn FreeSpace) -> Self {
        self.free_space = Some(free_space);
        self
    }

    /// The options this search was built with.
    pub fn options(&self) -> &PopulationSearchOptions {
        &self.options
    }

    /// The largest horizontal distance from the base centre at which the arm reaches (m).
    pub fn reach_radius(&self) -> f64 {
        self.model.reach_radius
    }

    /// Searches a base pose for `task`. Deterministic for a given seed.
    ///
    /// # Errors
    /// [`crate::Error::InvalidTarget`] when the task leaves world-frame x free without y (or
    /// roll without pitch): those axes change with the base's heading.
    pub fn search(&self, task: &Task) -> Result<BaselineResult> {
        let options = &self.options;
        let mut evaluator = Evaluator::new(
            self.robot,
            &self.model,
            &options.ik,
            task,
            self.free_space,
            options.score,
        )?;
        let mut rng = SmallRng::seed_from_u64(options.seed);
        let mut population = Vec::with_capacity(options.population);
        for _ in 0..options.population {
            let pose = self.initial_pose(&evaluator, &mut rng);
            population.push(evaluator.evaluate(pose)?);
        }
        let mut best = best_of(&population);
        let mut stalled = 0;
        for _ in 0..options.max_generations {
            if stalled >= options.patience {
                break;
            }
            self.next_generation(&mut population, &mut evaluator, &mut rng)?;
            let generation_best = best_of(&population);
            if self.progress(&generation_best, &best) {
                stalled = 0;
            } else if best.is_some() {
                stalled += 1;
            }
            if improves_option(&generation_best, &best) {
                best = generation_best;
            }
        }
        Ok(evaluator.finish(best))
    }

    /// A base pose drawn uniformly from the disc of radius reach + margin around the object,
    /// its heading within the spread of the one facing the object.
    fn initial_pose(&self, evaluator: &Evaluator<'_>, rng: &mut SmallRng) -> [f64; 3] {
        let object = evaluator.object();
        let radius = (self.model.reach_radius + self.options.margin) * rng.random::<f64>().sqrt();
        let angle = std::f64::consts::TAU * rng.random::<f64>();
        let (x, y) = (object.x + radius * angle.cos(), object.y + radius * angle.sin());
        let spread = self.options.heading_spread * (2.0 * rng.random::<f64>() - 1.0);
        [
            x,
            y,
            wrap_angle(self.model.facing_heading(x, y, &object) + spread),
        ]
    }

    /// Keeps the best half and refills the population with mutated (and crossed) children.
    fn next_generation(
        &self,
        population: &mut Vec<Candidate>,
        evaluator: &mut Evaluator<'_>,
        rng: &mut SmallRng,
    ) -> Result<()> {
        let size = population.len();
        population.sort_by(|a, b| b.score.total_cmp(&a.score));
        let survivors = (size / 2).max(1);
        population.truncate(survivors);
        for _ in survivors..size {
            let child = self.child(&population[..survivors], rng);
            population.push(evaluator.evaluate(child)?);
        }
        Ok(())
    }

    fn child(&self, parents: &[Candidate], rng: &mut SmallRng) -> [f64; 3] {
        let options = &self.options;
        let a = parents[rng.random_range(0..parents.len())].pose;
        let mut pose = a;
        if parents.len() > 1 && rng.random::<f64>() < options.crossover {
            let b = parents[rng.random_range(0..parents.len())].pose;
            let w = rng.random::<f64>();
            pose = [
                w * a[0] + (1.0 - w) * b[0],
                w * a[1] + (1.0 - w) * b[1],
                a[2] + (1.0 - w) * wrap_angle(b[2] - a[2]),
            ];
        }
        [
            pose[0] + options.position_sigma * standard_normal(rng),
            pose[1] + options.position_sigma * standard_normal(rng),
            wrap_angle(pose[2] + options.heading_sigma * standard_normal(rng)),
        ]
    }

    /// Whether `new` improves on `old` by the relative `min_improvement` (a first valid
    /// individual always does).
    fn progress(&self, new: &Option<Candidate>, old: &Option<Candidate>) -> bool {
        match (new, old) {
            (Some(new), Some(old)) => new.score > old.score + self.options.min_improvement * old.score.abs(),
            (Some(_), None) => true,
            (None, _) => false,
        }
    }
}

/// The best valid individual, if any.
fn best_of(population: &[Candidate]) -> Option<Candidate> {
    let mut best = None;
    for candidate in population {
        if improves(candidate, &best) {
            best = Some(candidate.clone());
        }
    }
    best
}

fn improves_option(candidate: &Option<Candidate>, best: &Option<Candidate>) -> bool {
    candidate.as_ref().is_some_and(|c| improves(c, best))
}

impl PopulationSearchOptions {
    /// Checks every option (the per-candidate IK's too), naming the first out of range.
    ///
    /// # Errors
    /// [`Error::InvalidValue`], [`Error::Shape`] or [`Error::NonFinite`] naming the option.
    pub fn validate(&self) -> Result<()> {
        self.ik.validate()?;
        validate(self)
    }
}

fn validate(options: &PopulationSearchOptions) -> Result<()> {
    let name = |option: &str| format!("population search option {option}");
    if options.population < 2 {
        return Err(Error::invalid(
            name("population"),
            options.population as f64,
            "must be at least 2 (selection needs two individuals)",
        ));
    }
    if options.patience == 0 {
        return Err(Error::invalid(
            name("patience"),
            0.0,
            "must be at least 1 generation",
        ));
    }
    non_negative(&name("min_improvement"), options.min_improvement)?;
    non_negative(&name("margin"), options.margin)?;
    non_negative(&name("heading_spread"), options.heading_spread)?;
    positive(&name("position_sigma"), options.position_sigma)?;
    positive(&name("heading_sigma"), options.heading_sigma)?;
    if !(0.0..=1.0).contains(&options.crossover) {
        return Err(Error::invalid(
            name("crossover"),
            options.crossover,
            "must be a probability in [0, 1]",
        ));
    }
    Ok(())
}
