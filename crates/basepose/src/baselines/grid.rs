//! Grid search with hill climbing, after Yamazaki et al. 2008 (the paper's [2], [3]).

use std::collections::HashMap;

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use super::{improves, ArmModel, BaselineResult, Candidate, Evaluator, Score};
use crate::check::{positive, wrap_angle};
use crate::error::{Error, Result};
use crate::map::free_space::FreeSpace;
use crate::robot::Robot;
use crate::solver::SolverOptions;
use crate::task::Task;

/// How [`GridSearch`] is tuned. [`GridSearchOptions::default`] gives the values below.
#[derive(Clone, Debug, PartialEq)]
pub struct GridSearchOptions {
    /// The grid spacing in x and y (m). Default 0.1: a tenth of the arm's reach, fine enough
    /// that neighbouring cells differ by a fraction of the valid region's width.
    pub cell_size: f64,
    /// The grid covers the square `object +- half_width` in x and y (m). Default 1.2: beyond
    /// AMIGO's horizontal reach (about 1 m), so that the square holds every valid base position.
    pub half_width: f64,
    /// The headings tried in a cell, as offsets (rad) from the heading that faces the object
    /// (the object at the bearing where the tip is with the arm at mid-range). A cell scores the
    /// best of its headings; each heading costs its own IK. Default `[0.0]`: one heading per
    /// cell, the base faces the object, as in a 2-D grid of base positions.
    pub heading_offsets: Vec<f64>,
    /// The number of random start cells (the paper: "10 to 20"). Default 15.
    pub restarts: usize,
    /// The seed of the start-cell draw.
    pub seed: u64,
    /// What a cell scores. Default manipulability, as Yamazaki et al.
    pub score: Score,
    /// The options of each per-cell arm IK. Default [`super::baseline_ik_options`].
    pub ik: SolverOptions,
}

impl Default for GridSearchOptions {
    fn default() -> Self {
        GridSearchOptions {
            cell_size: 0.1,
            half_width: 1.2,
            heading_offsets: vec![0.0],
            restarts: 15,
            seed: 0,
            score: Score::Manipulability,
            ik: super::baseline_ik_options(),
        }
    }
}

/// The most cells a grid side may have, so that cell indices stay small and a typo (a 1 mm cell
/// over 1 km) is refused rather than run.
const MAX_CELLS_PER_SIDE: f64 = 10_001.0;

/// Grid search over base positions with hill climbing from random start cells.
///
/// The grid is centred on the object (the target's position). A search draws
/// [`GridSearchOptions::restarts`] start cells uniformly among the free cells within the arm's
/// reach of the object (a farther base cannot be valid and a climb from a blocked cell stops where
/// it starts, so no implementation would start there; each cell checked costs a costmap query), and
/// from each one evaluates the cell and its 8 neighbours, moves to the best neighbour while it
/// scores strictly higher, and stops at a local optimum. The best valid cell over all climbs is
/// the result. Evaluated cells are cached within one search (each cell's IK starts from the arm
/// at mid-range, so its result does not depend on the path to it); only IK calls actually made
/// are counted. A cell whose base is not free costs one costmap query and no IK.
///
/// # Example
/// ```
/// use basepose::{AxesFrame, Base, Frame, GridSearch, GridSearchOptions, Robot, Task, TaskAxis};
///
/// // A turret (+-1 rad), a lift and a telescopic reach (0.2 to 0.8 m): the base must stand 0.2
/// // to 0.8 m from the object, facing it within 1 rad.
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
/// let task = Task::new(goal)?.with_free(&[TaskAxis::Yaw], AxesFrame::World)?;
/// let result = GridSearch::new(&robot, GridSearchOptions::default())?.search(&task)?;
/// assert!(result.valid);
/// let tip = robot.fk(result.q.as_slice())?; // base pose, then the arm's solution
/// assert!((tip.translation - goal.translation).norm() < 1e-5);
/// assert!(result.ik_iterations >= result.ik_calls && result.ik_calls <= result.evaluated_poses);
/// # Ok::<(), basepose::Error>(())
/// ```
pub struct GridSearch<'a> {
    robot: &'a Robot,
    model: ArmModel,
    free_space: Option<&'a dyn FreeSpace>,
    options: GridSearchOptions,
}

impl std::fmt::Debug for GridSearch<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GridSearch")
            .field("robot", &self.robot.name())
            .field("free_space", &self.free_space.is_some())
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}

impl<'a> GridSearch<'a> {
    /// A grid search for the planar `robot`; its arm IK runs on the same chain with the base
    /// fixed.
    ///
    /// # Errors
    /// [`crate::Error::InvalidValue`] naming the option and value out of range (`ik` options
    /// are checked against the fixed-base arm, so `weights` has one value per arm DoF), or
    /// `robot` when it does not have a planar base.
    pub fn new(robot: &'a Robot, options: GridSearchOptions) -> Result<Self> {
        let model = ArmModel::new(robot)?;
        validate(&options)?;
        crate::solver::Solver::new(&model.arm, options.ik.clone())?;
        Ok(GridSearch {
            robot,
            model,
            free_space: None,
            options,
        })
    }

    /// Keeps the base centre inside `free_space`: a cell outside it is invalid.
    pub fn with_free_space(mut self, free_space: &'a dyn FreeSpace) -> Self {
        self.free_space = Some(free_space);
        self
    }

    /// The options this search was built with.
    pub fn options(&self) -> &GridSearchOptions {
        &self.options
    }

    /// The largest horizontal distance from the base centre at which the arm reaches (m): the
    /// start cells lie within it.
    pub fn reach_radius(&self) -> f64 {
        self.model.reach_radius
    }

    /// Searches a base pose for `task`. Deterministic for a given seed.
    ///
    /// # Errors
    /// [`crate::Error::InvalidTarget`] when the task leaves world-frame x free without y (or
    /// roll without pitch): those axes change with the base's heading.
    pub fn search(&self, task: &Task) -> Result<BaselineResult> {
        let evaluator = Evaluator::new(
            self.robot,
            &self.model,
            &self.options.ik,
            task,
            self.free_space,
            self.options.score,
        )?;
        let mut climb = Climb {
            grid: Grid::new(&self.options, evaluator.object()),
            evaluator,
            options: &self.options,
            cache: HashMap::new(),
        };
        // Start cells are drawn among the free cells within reach (a climb from a blocked cell
        // would stop where it starts); each costs a counted costmap query.
        let starts: Vec<(i64, i64)> = climb
            .grid
            .cells_within(self.model.reach_radius)
            .into_iter()
            .filter(|&cell| {
                let [x, y] = climb.grid.position(cell);
                climb.evaluator.base_free(x, y)
            })
            .collect();
        if starts.is_empty() {
            return Ok(climb.evaluator.finish(None));
        }
        let mut rng = SmallRng::seed_from_u64(self.options.seed);
        let mut best: Option<Candidate> = None;
        for _ in 0..self.options.restarts {
            let start = starts[rng.random_range(0..starts.len())];
            let local = climb.hill_climb(start)?;
            if improves(&local, &best) {
                best = Some(local);
            }
        }
        Ok(climb.evaluator.finish(best))
    }
}

/// The cell indices `[-n, n]^2` around the object.
struct Grid {
    object: nalgebra::Vector3<f64>,
    cell: f64,
    n: i64,
}

impl Grid {
    fn new(options: &GridSearchOptions, object: nalgebra::Vector3<f64>) -> Self {
        Grid {
            object,
            cell: options.cell_size,
            // A hair over the quotient, so that 1.2 / 0.1 = 11.999... still gives 12.
            n: (options.half_width / options.cell_size + 1e-9).floor() as i64,
        }
    }

    fn position(&self, (i, j): (i64, i64)) -> [f64; 2] {
        [
            self.object.x + i as f64 * self.cell,
            self.object.y + j as f64 * self.cell,
        ]
    }

    fn contains(&self, (i, j): (i64, i64)) -> bool {
        i.abs() <= self.n && j.abs() <= self.n
    }

    /// The cells whose centre is within `radius` of the object (always the centre cell).
    fn cells_within(&self, radius: f64) -> Vec<(i64, i64)> {
        let mut cells = Vec::new();
        for i in -self.n..=self.n {
            for j in -self.n..=self.n {
                if (i as f64 * self.cell).hypot(j as f64 * self.cell) <= radius || (i, j) == (0, 0) {
                    cells.push((i, j));
                }
            }
        }
        cells
    }
}

/// The state of one search: the grid, the evaluated cells and the counters.
struct Climb<'s> {
    grid: Grid,
    evaluator: Evaluator<'s>,
    options: &'s GridSearchOptions,
    cache: HashMap<(i64, i64), Candidate>,
}

/// The 8 neighbours of a cell.
const NEIGHBOURS: [(i64, i64); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

impl Climb<'_> {
    /// Hill climbing from `start` to a local optimum; returns the optimum's candidate.
    fn hill_climb(&mut self, start: (i64, i64)) -> Result<Candidate> {
        let mut current = start;
        let mut current_score = self.cell(current)?.score;
        loop {
            let mut best_neighbour = None;
            let mut best_score = current_score;
            for (di, dj) in NEIGHBOURS {
                let neighbour = (current.0 + di, current.1 + dj);
                if !self.grid.contains(neighbour) {
                    continue;
                }
                let score = self.cell(neighbour)?.score;
                if score > best_score {
                    best_score = score;
                    best_neighbour = Some(neighbour);
                }
            }
            match best_neighbour {
                Some(next) => {
                    current = next;
                    current_score = best_score;
                }
                None => return self.cell(current),
            }
        }
    }

    /// The cell's best heading, evaluated once per search.
    fn cell(&mut self, index: (i64, i64)) -> Result<Candidate> {
        if let Some(known) = self.cache.get(&index) {
            return Ok(known.clone());
        }
        let [x, y] = self.grid.position(index);
        let object = self.grid.object;
        let facing = self.evaluator.model.facing_heading(x, y, &object);
        let mut best = Candidate::invalid([x, y, facing]);
        for offset in &self.options.heading_offsets {
            let pose = [x, y, wrap_angle(facing + offset)];
            let candidate = self.evaluator.evaluate(pose)?;
            if candidate.is_valid() && candidate.score > best.score {
                best = candidate;
            }
        }
        self.cache.insert(index, best.clone());
        Ok(best)
    }
}

impl GridSearchOptions {
    /// Checks every option (the per-candidate IK's too), naming the first out of range.
    ///
    /// # Errors
    /// [`Error::InvalidValue`], [`Error::Shape`] or [`Error::NonFinite`] naming the option.
    pub fn validate(&self) -> Result<()> {
        self.ik.validate()?;
        validate(self)
    }
}

fn validate(options: &GridSearchOptions) -> Result<()> {
    positive("grid search option cell_size", options.cell_size)?;
    positive("grid search option half_width", options.half_width)?;
    if options.half_width / options.cell_size > MAX_CELLS_PER_SIDE {
        return Err(Error::invalid(
            "grid search option half_width",
            options.half_width,
            format!(
                "must be at most {MAX_CELLS_PER_SIDE} cells of cell_size {}",
                options.cell_size
            ),
        ));
    }
    if options.heading_offsets.is_empty() {
        return Err(Error::shape(
            "grid search option heading_offsets",
            "at least one heading",
            "(0,)",
        ));
    }
    crate::check::finite("grid search option heading_offsets", &options.heading_offsets)?;
    if options.restarts == 0 {
        return Err(Error::invalid(
            "grid search option restarts",
            0.0,
            "must be at least 1 (the search needs a start cell)",
        ));
    }
    Ok(())
}
