//! One base pose for several targets: [`SharedBase`].
//!
//! The chains of every target are put side by side in one IK problem: the stacked task has the
//! six rows of each target, and the stacked Jacobian one column per DoF of the union of the
//! chains, a column shared by the targets whose chains share that DoF. How much is shared is
//! [`Sharing`]: the base only (the targets are reached one after another from one parking spot,
//! each with its own torso and arm configuration), or every joint the chains have in common,
//! matched by name (the targets are held at once, like a tray in both grippers). The loop is
//! that of a single solve: the weighted pseudo-inverse with the joint-limit term in its
//! nullspace, joint locking and clamping, the costmap's truncation of the base step by bisection
//! with sliding, restarts from base poses around the targets, and a final check by FK of every
//! target. With a scene ([`SharedBase::with_scene`]) an attempt that reaches the targets with a
//! configuration in collision gives way to the next start, and the final check also needs every
//! configuration clear of the scene and of its robot's own links.

pub(super) mod collision;
mod search;
mod stacked;

use nalgebra::{DVector, Vector2};

use self::stacked::UnionDofs;
use super::{Interrupt, Solver, SolverOptions, Status};
use crate::error::{Error, Result};
use crate::map::region::BaseRegion;
use crate::robot::{Base, Robot};
use crate::scene::Scene;
use crate::task::Task;

/// Whether an attempt's union configuration is kept (see `SharedBase::accept`).
pub(super) type Acceptance<'a> = dyn Fn(&DVector<f64>) -> Result<bool> + 'a;

/// Which DoFs the targets of a [`SharedBase`] share.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Sharing {
    /// The base only: the targets are reached one after another without moving the base; each
    /// target has its own copy of every other joint (torso and arm).
    #[default]
    Sequential,
    /// Every DoF the chains have in common (matched by joint name): the targets are reached at
    /// once, by one configuration of the whole robot.
    Simultaneous,
}

/// The result of [`SharedBase::solve`].
#[derive(Clone, Debug, PartialEq)]
pub struct SharedBaseSolution {
    /// The best configuration of the union of DoFs ([`SharedBase::joint_names`]), base first;
    /// `base_theta` wrapped into `(-pi, pi]`.
    pub q: DVector<f64>,
    /// Each target's robot configuration, in that robot's joint order (base first).
    pub configurations: Vec<DVector<f64>>,
    /// True only when the final check passed for every target: each within tolerance by FK, every
    /// joint within its limits, the base free, and with a scene every configuration clear of it
    /// (by [`SolverOptions::collision_margin`]) and of its robot's links.
    pub converged: bool,
    /// How the solve ended (as for a single solve; [`Status::OutOfReach`] when a target's height
    /// is out of its robot's reach from any base pose).
    pub status: Status,
    /// Whether each target is within tolerance at `q`.
    pub reached: Vec<bool>,
    /// Each target's constrained position error norm at `q` (m).
    pub position_errors: Vec<f64>,
    /// Each target's constrained rotation error norm at `q` (rad).
    pub rotation_errors: Vec<f64>,
    /// When the solve did not converge: whether each target is reached by a solve of its own (in
    /// the same region), which tells a target out of reach from a set of targets that no one
    /// base pose reaches together. Empty when it converged.
    pub reachable_alone: Vec<bool>,
    /// The updates, over all attempts (the solves of `reachable_alone` not included).
    pub iterations: usize,
    /// The restarts from other base poses.
    pub restarts: usize,
    /// The iterations whose step fell back to damped least squares.
    pub damped_iterations: usize,
    /// The iterations whose base step the costmap truncated.
    pub truncated_iterations: usize,
    /// The costmap queries of the solve.
    pub costmap_queries: usize,
    /// The joint-limit cost H (k_i = 1) over the union of DoFs at `q`.
    pub joint_limit_cost: f64,
    /// With a scene: the smallest distance of a checked pair over every target's configuration
    /// (m; negative for a penetration), as [`Solution::min_distance`](super::Solution::min_distance).
    pub min_distance: Option<f64>,
    /// With a scene: the names of that pair (a link and a link or an obstacle).
    pub closest_pair: Option<(String, String)>,
    /// The collision queries of the solve (0 without a scene).
    pub collision_queries: usize,
}

impl SharedBaseSolution {
    /// The shared base pose `(x, y, theta)`.
    pub fn base_pose(&self) -> [f64; 3] {
        [self.q[0], self.q[1], self.q[2]]
    }

    /// The targets not within tolerance at `q`.
    pub fn unreached(&self) -> Vec<usize> {
        (0..self.reached.len()).filter(|&t| !self.reached[t]).collect()
    }

    /// What the result means, in a sentence: which targets are not reached, and whether each of
    /// them is reached alone.
    pub fn description(&self) -> String {
        if let (Status::InCollision, Some((a, b)), Some(d)) =
            (self.status, &self.closest_pair, self.min_distance)
        {
            return format!("{}: {a} / {b} at {:.1} mm", self.status.description(), 1e3 * d);
        }
        if self.converged || self.unreached().is_empty() {
            return self.status.description().to_string();
        }
        let missed = self.unreached();
        let names = |ts: &[usize]| ts.iter().map(|t| t.to_string()).collect::<Vec<_>>().join(", ");
        let alone_too: Vec<usize> = missed
            .iter()
            .copied()
            .filter(|&t| !self.reachable_alone.get(t).copied().unwrap_or(true))
            .collect();
        let why = if alone_too.is_empty() {
            "each is reached by a solve of its own, so no one base pose reaches all the targets".to_string()
        } else {
            format!("not even alone: target(s) {}", names(&alone_too))
        };
        format!(
            "target(s) {} not reached ({}); {why}",
            names(&missed),
            self.status.description()
        )
    }
}

/// A solve of several targets from one base pose (see the module docs of `shared`).
///
/// # Example
/// ```
/// use basepose::{Base, Frame, Robot, SharedBase, Sharing, SolverOptions, Task};
///
/// let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../../python/basepose/data");
/// let arm = Robot::from_urdf_file(format!("{data}/amigo.urdf"), "amigo/grippoint_left", Base::Planar)?;
/// // Two cans 30 cm apart on a table, taken one after the other without moving the base.
/// let mut q = arm.mid_configuration();
/// q[0] = -0.5;
/// let first = arm.fk(q.as_slice())?;
/// let second = Frame { translation: first.translation + nalgebra::Vector3::new(0.0, 0.3, 0.0), ..first };
/// let tasks = [Task::new(first)?, Task::new(second)?];
/// let shared = SharedBase::new(&[&arm, &arm], &tasks, Sharing::Sequential, SolverOptions::default())?;
/// let solution = shared.solve(&shared.default_start()?)?;
/// assert!(solution.converged);
/// for (task, q) in tasks.iter().zip(&solution.configurations) {
///     assert_eq!(q.rows(0, 3), solution.q.rows(0, 3)); // one base pose
///     let reached = arm.fk(q.as_slice())?;
///     assert!((reached.translation - task.target().translation).norm() < 1e-5);
/// }
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Clone)]
pub struct SharedBase<'a> {
    pub(in crate::solver) robots: Vec<&'a Robot>,
    pub(in crate::solver) tasks: Vec<Task>,
    pub(in crate::solver) sharing: Sharing,
    pub(in crate::solver) options: SolverOptions,
    pub(in crate::solver) region: BaseRegion<'a>,
    pub(in crate::solver) scene: Option<&'a Scene>,
    pub(in crate::solver) interrupt: Option<&'a dyn Interrupt>,
    /// For each target, the union index of each of its robot's DoFs.
    pub(in crate::solver) columns: Vec<Vec<usize>>,
    pub(in crate::solver) names: Vec<String>,
    pub(in crate::solver) dofs: UnionDofs,
    /// The mean of the robots' planar tip offsets at mid-range (see `Robot::mid_reach`).
    pub(in crate::solver) reach: Vector2<f64>,
    /// Per target, the offset (x, y, theta, map frame) of its base from the shared base pose
    /// (empty: none): the sample poses of a base tolerance (`tolerance.rs`).
    pub(in crate::solver) base_offsets: Vec<[f64; 3]>,
    /// The free space the base is kept in when it is not the region's (the solver's own: a single
    /// solve's costmap for a base tolerance or an approach).
    pub(in crate::solver) free_space: Option<&'a dyn crate::map::free_space::FreeSpace>,
    /// Asked of every attempt that reaches the targets clear of the scene: whether it is kept
    /// (see `approach.rs`); every such attempt is kept when `None`.
    pub(in crate::solver) accept: Option<&'a Acceptance<'a>>,
}

impl std::fmt::Debug for SharedBase<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SharedBase")
            .field("targets", &self.tasks.len())
            .field("sharing", &self.sharing)
            .field("joint_names", &self.names)
            .field("options", &self.options)
            .field("region", &self.region)
            .field("scene", &self.scene.map(Scene::len))
            .field("interrupt", &self.interrupt.is_some())
            .finish()
    }
}

/// Checks that `robot` can share a base with `first` (same root link, planar bases) and, for
/// simultaneous targets, that every joint they both name is the same joint.
fn check_compatible(index: usize, first: &Robot, robot: &Robot, sharing: Sharing) -> Result<()> {
    if robot.base() != Base::Planar {
        return Err(Error::FixedBaseRobot {
            robot: robot.name().to_string(),
            what: "a shared-base solve",
        });
    }
    if robot.root_link() != first.root_link() {
        return Err(Error::IncompatibleRobots {
            index,
            reason: format!(
                "its URDF root link is {:?}, robots[0]'s is {:?}",
                robot.root_link(),
                first.root_link()
            ),
        });
    }
    if sharing == Sharing::Simultaneous {
        for joint in robot.chain_joints() {
            let Some(other) = first.chain_joints().iter().find(|j| j.name == joint.name) else {
                continue;
            };
            let same = joint.kind == other.kind
                && joint.parent == other.parent
                && joint.child == other.child
                && joint.origin == other.origin
                && joint.axis == other.axis
                && joint.lower.to_bits() == other.lower.to_bits()
                && joint.upper.to_bits() == other.upper.to_bits();
            if !same {
                return Err(Error::IncompatibleRobots {
                    index,
                    reason: format!(
                        "its joint {:?} differs from robots[0]'s joint of that name (links, origin, axis or limits): not one robot",
                        joint.name
                    ),
                });
            }
        }
    }
    Ok(())
}

impl<'a> SharedBase<'a> {
    /// A solve of `tasks[t]` by `robots[t]` for every t, from one base pose, sharing what
    /// `sharing` says, with `options` (per-DoF weights and gains are read per robot; a shared DoF
    /// takes the value of the first target's robot that has it). The base may be anywhere until
    /// [`SharedBase::within`] says otherwise.
    ///
    /// # Errors
    /// [`Error::Shape`] when there is no target or `robots` and `tasks` differ in length;
    /// [`Error::FixedBaseRobot`]; [`Error::IncompatibleRobots`] for robots of another URDF root,
    /// or (simultaneous) a joint name that means another joint; those of
    /// [`SolverOptions::validate_for`].
    pub fn new(
        robots: &[&'a Robot],
        tasks: &[Task],
        sharing: Sharing,
        options: SolverOptions,
    ) -> Result<Self> {
        if tasks.is_empty() {
            return Err(Error::shape("targets", "at least 1 target", "0"));
        }
        if robots.len() != tasks.len() {
            return Err(Error::shape(
                "robots",
                format!("one robot per target ({})", tasks.len()),
                robots.len(),
            ));
        }
        for (index, robot) in robots.iter().enumerate() {
            check_compatible(index, robots[0], robot, sharing)?;
        }
        let solvers = robots
            .iter()
            .map(|robot| Solver::new(robot, options.clone()))
            .collect::<Result<Vec<_>>>()?;
        let mut names: Vec<String> = robots[0].joint_names()[..3]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let mut origin: Vec<(usize, usize)> = (0..3).map(|j| (0, j)).collect();
        let mut columns = Vec::new();
        for (t, robot) in robots.iter().enumerate() {
            let mut map = vec![0, 1, 2];
            for (j, name) in robot.joint_names().iter().enumerate().skip(3) {
                let shared = match sharing {
                    Sharing::Simultaneous => names.iter().position(|n| n == name),
                    Sharing::Sequential => None,
                };
                map.push(shared.unwrap_or_else(|| {
                    names.push(match sharing {
                        Sharing::Simultaneous => name.to_string(),
                        Sharing::Sequential => format!("targets[{t}]/{name}"),
                    });
                    origin.push((t, j));
                    names.len() - 1
                }));
            }
            columns.push(map);
        }
        let from = |f: &dyn Fn(&Solver<'_>, usize) -> f64| {
            DVector::from_iterator(origin.len(), origin.iter().map(|&(t, j)| f(&solvers[t], j)))
        };
        let dofs = UnionDofs {
            lower: origin.iter().map(|&(t, j)| robots[t].dofs()[j].lower).collect(),
            upper: origin.iter().map(|&(t, j)| robots[t].dofs()[j].upper).collect(),
            inverse_weights: from(&|s, j| s.inverse_weights[j]),
            limit_gradient_scale: from(&|s, j| s.limit_gradient_scale[j]),
            null_space_metric: solvers[0]
                .null_space_metric
                .as_ref()
                .map(|_| from(&|s, j| s.null_space_metric.as_ref().map_or(1.0, |p| p[j]))),
            limit_cost_scale: from(&|s, j| s.limit_cost_scale[j]),
            centres: from(&|s, j| s.centres[j]),
        };
        let reach = solvers.iter().map(|s| s.reach).sum::<Vector2<f64>>() / solvers.len() as f64;
        Ok(SharedBase {
            robots: robots.to_vec(),
            tasks: tasks.to_vec(),
            sharing,
            options,
            region: BaseRegion::Anywhere,
            scene: None,
            interrupt: None,
            columns,
            names,
            dofs,
            reach,
            base_offsets: Vec::new(),
            free_space: None,
            accept: None,
        })
    }

    /// Keeps the base in `region` (a costmap's free space, or the part of it reachable by driving).
    pub fn within(mut self, region: BaseRegion<'a>) -> Self {
        self.region = region;
        self
    }

    /// Keeps every target's configuration clear of `scene` and of its robot's own links (with
    /// the margins of [`Solver::with_scene`]): an attempt that reaches the targets in collision
    /// gives way to the next start, and the solve converges only collision-free
    /// ([`Status::InCollision`] otherwise).
    ///
    /// # Errors
    /// [`Error::NoCollisionModel`] when a robot has no collision model.
    pub fn with_scene(mut self, scene: &'a Scene) -> Result<Self> {
        collision::check_models(&self.robots)?;
        self.scene = Some(scene);
        Ok(self)
    }

    /// Asks `interrupt` every [`INTERRUPT_CHECK_INTERVAL`](crate::INTERRUPT_CHECK_INTERVAL)
    /// iterations whether to stop ([`Error::Interrupted`]).
    pub fn with_interrupt(mut self, interrupt: &'a dyn Interrupt) -> Self {
        self.interrupt = Some(interrupt);
        self
    }

    /// What is shared.
    pub fn sharing(&self) -> Sharing {
        self.sharing
    }

    /// The number of DoFs of the union (the length of [`SharedBaseSolution::q`]).
    pub fn dof(&self) -> usize {
        self.names.len()
    }

    /// The DoFs of the union: the base's, then each joint by name (simultaneous) or each
    /// target's joints as `targets[t]/name` (sequential).
    pub fn joint_names(&self) -> &[String] {
        &self.names
    }

    /// The union index of each DoF of target `target`'s robot, in that robot's joint order.
    ///
    /// # Panics
    /// When `target` is not the index of a target.
    pub fn columns(&self, target: usize) -> &[usize] {
        &self.columns[target]
    }

    /// Each target's robot configuration within the union configuration `q`.
    pub fn split(&self, q: &DVector<f64>) -> Vec<DVector<f64>> {
        let mut configurations: Vec<DVector<f64>> = self
            .columns
            .iter()
            .map(|map| DVector::from_iterator(map.len(), map.iter().map(|&u| q[u])))
            .collect();
        for (config, offset) in configurations.iter_mut().zip(&self.base_offsets) {
            for (value, delta) in config.iter_mut().zip(offset) {
                *value += delta;
            }
        }
        configurations
    }

    /// The free space the base is kept in.
    pub(super) fn base_space(&self) -> Option<&'a dyn crate::map::free_space::FreeSpace> {
        self.free_space.or(self.region.free_space())
    }

    /// The union configuration of one configuration per target (each in its robot's joint
    /// order): the inverse of [`SharedBase::split`].
    ///
    /// # Errors
    /// [`Error::Shape`] for the wrong number or lengths of configurations, [`Error::NonFinite`]
    /// for NaN or infinity, [`Error::InvalidValue`] when two configurations give a shared DoF
    /// different values.
    pub fn merge(&self, configurations: &[DVector<f64>]) -> Result<DVector<f64>> {
        if configurations.len() != self.tasks.len() {
            return Err(Error::shape(
                "q0",
                format!("one configuration per target ({})", self.tasks.len()),
                configurations.len(),
            ));
        }
        let mut q = DVector::from_element(self.dof(), f64::NAN);
        let mut set_by = vec![usize::MAX; self.dof()];
        for (t, (map, config)) in self.columns.iter().zip(configurations).enumerate() {
            self.robots[t].check_configuration(config.as_slice())?;
            for (j, &u) in map.iter().enumerate() {
                if set_by[u] == usize::MAX {
                    q[u] = config[j];
                    set_by[u] = t;
                } else if q[u] != config[j] {
                    return Err(Error::invalid(
                        format!("q0[{t}][{j}] ({})", self.names[u]),
                        config[j],
                        format!("must equal q0[{}]'s value {} of the shared DoF", set_by[u], q[u]),
                    ));
                }
            }
        }
        Ok(q)
    }

    /// The start a solve takes when none is given: every joint at mid-range and the base as
    /// [`BaseRegion::start_around`] the mean ground position of the targets puts it for the
    /// first target's robot (at the origin without a costmap).
    ///
    /// # Errors
    /// Those of [`BaseRegion::start_around`].
    pub fn default_start(&self) -> Result<DVector<f64>> {
        let centre = self.targets_centre();
        let base = self.region.start_around(self.robots[0], [centre.x, centre.y])?;
        let mut q = self.dofs.centres.clone();
        q.rows_mut(0, 3).copy_from(&base.rows(0, 3));
        Ok(q)
    }

    /// The mean ground position of the targets.
    fn targets_centre(&self) -> Vector2<f64> {
        let k = self.tasks.len() as f64;
        self.tasks
            .iter()
            .map(|task| task.target().translation.xy())
            .sum::<Vector2<f64>>()
            / k
    }
}
