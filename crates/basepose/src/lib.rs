//! # basepose
//!
//! Where should a mobile manipulator park its base so that its arm can grasp an object?
//! basepose puts the base's planar degrees of freedom x, y, theta in front of the arm's kinematic
//! chain and solves one numerical inverse-kinematics problem for the whole chain; the base part of
//! the solution is the base pose (de Groot et al., "Minimizing the number of iterations when
//! computing a base pose for manipulation by mobile base inclusion in the inverse kinematics").
//!
//! This crate is the pure Rust core; the Python package `basepose` wraps it.
//!
//! # A chain and its kinematics
//!
//! ```
//! use basepose::{Base, Robot};
//!
//! let urdf = r#"<robot name="slider">
//!   <link name="root"/><link name="tip"/>
//!   <joint name="lift" type="prismatic">
//!     <parent link="root"/><child link="tip"/><axis xyz="0 0 1"/>
//!     <limit lower="0" upper="0.5" effort="1" velocity="1"/>
//!   </joint>
//! </robot>"#;
//! let robot = Robot::from_urdf_str(urdf, "tip", Base::Planar)?;
//! assert_eq!(robot.dof(), 4);
//! let jacobian = robot.jacobian(&[0.0, 0.0, 0.0, 0.25])?;
//! assert_eq!(jacobian[(2, 3)], 1.0); // the lift moves the tip straight up
//! # Ok::<(), basepose::Error>(())
//! ```
//!
//! # Collisions
//!
//! [`RobotBuilder`] (and [`Robot::from_urdf_str`], [`Robot::from_urdf_file`]) also reads the
//! `<collision>` elements of every link into a [`CollisionModel`]: links on the chain move with
//! its joints, links off it hang from the chain link they descend from, meshes are their convex
//! hulls. Rigidly connected and adjacent links are never checked, nor an SRDF's
//! `<disable_collisions>` pairs; pairs of links that move together are computed once. A
//! [`CollisionQuery`] answers at a configuration, in the world frame, without allocating once
//! warmed up:
//!
//! ```
//! use basepose::{CollisionQuery, Partner, RobotBuilder, Scene};
//! use nalgebra::Isometry3;
//!
//! let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../../python/basepose/data");
//! let robot = RobotBuilder::from_file(format!("{data}/pr2.urdf"), "l_gripper_tool_frame").build()?;
//! let mut scene = Scene::new();
//! scene.add_box("table", [0.8, 1.2, 0.04], Isometry3::translation(0.9, 0.0, 0.72))?;
//!
//! let mut query = CollisionQuery::new(&robot)?;
//! let q = robot.mid_configuration();
//! let near = query.collisions(q.as_slice(), scene.obstacles(), 0.1)?.to_vec();
//! let table: Vec<_> = near.iter().filter(|c| c.b == Partner::Obstacle(0)).collect();
//! assert!(!table.is_empty()); // the gripper is above the table
//! let mut gradient = vec![0.0; robot.dof()];
//! query.distance_gradient(table[0], &mut gradient)?; // d(distance)/dq at the witness points
//! assert!(robot.base_footprint()?.circumscribed_radius() > 0.3);
//! # Ok::<(), basepose::Error>(())
//! ```
//!
//! # Where to park, on a map
//!
//! A ROS map_server map, inflated by the robot's base footprint and a safety margin; a grasp
//! whose yaw is free (an upright can); a start on the circle around the object (the paper's
//! section IV); one whole-body solve that keeps the base centre free.
//!
//! ```
//! use basepose::{AxesFrame, Base, BaseRegion, Costmap, Frame, Robot, Solver, SolverOptions, Task, TaskAxis};
//!
//! let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../../python/basepose/data");
//! let robot = Robot::from_urdf_file(format!("{data}/amigo.urdf"), "amigo/grippoint_left", Base::Planar)?;
//! let map = Costmap::from_ros_map(format!("{data}/room.yaml"))?;
//! let free = map.inflate_footprint(&robot.base_footprint()?, 0.05)?;
//!
//! // A can on the table's near edge, 0.8 m up, grasped from the side.
//! let can = Frame::from_position_quaternion([1.55, 0.1, 0.8], [0.0, 0.0, 0.0, 1.0])?;
//! let task = Task::new(can)?.with_free(&[TaskAxis::Yaw], AxesFrame::World)?;
//! let start = BaseRegion::Free(&free).default_start(&robot, &task)?;
//!
//! let solver = Solver::new(&robot, SolverOptions::default())?.with_free_space(&free);
//! let solution = solver.solve(&task, start.as_slice())?;
//! assert!(solution.converged, "{}", solution.status.description());
//! let [x, y, _theta] = solution.base_pose().expect("a planar base");
//! assert!(free.is_free(x, y)); // the base centre clears the table by its footprint radius
//! # Ok::<(), basepose::Error>(())
//! ```
//!
//! # Choices: arms, grasps, several targets, where the robot can drive
//!
//! - [`BestOf`] solves several [`Candidate`]s (an arm and a grasp each) and ranks the converged
//!   ones by a [`Rank`]: the joint-limit cost H (the paper's criterion in section III-C), the
//!   drive from the current base position, the base's clearance, or a weighted sum.
//! - [`SharedBase`] finds one base pose from which several targets are reached, one after another
//!   ([`Sharing::Sequential`]) or at once ([`Sharing::Simultaneous`]): one stacked IK problem.
//! - [`ReachableSpace`] is the part of an inflated costmap's free space connected to the robot's
//!   position (a [`FreeSpace`] like the costmap itself), and [`TravelField`] the drives over it;
//!   [`BaseRegion`] says which of them a solve keeps the base in.
//!
//! ```
//! use basepose::{BaseRegion, Costmap, Frame, ReachableSpace, Robot, Base, Solver, SolverOptions, Task};
//!
//! let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../../python/basepose/data");
//! let robot = Robot::from_urdf_file(format!("{data}/amigo.urdf"), "amigo/grippoint_left", Base::Planar)?;
//! let map = Costmap::from_ros_map(format!("{data}/room.yaml"))?.inflate_footprint(&robot.base_footprint()?, 0.05)?;
//! let here = ReachableSpace::new(&map, [0.5, 0.0])?; // where the robot stands
//! let task = Task::new(Frame::from_position_quaternion([1.45, 0.1, 0.8], [0.0, 0.0, 0.0, 1.0])?)?;
//! let region = BaseRegion::Reachable(&here);
//! let start = region.default_start(&robot, &task)?; // on the circle around the target, reachable
//! let solver = Solver::new(&robot, SolverOptions::default())?.with_free_space(&here);
//! let solution = solver.solve(&task, start.as_slice())?;
//! let [x, y, _] = solution.base_pose().expect("a planar base");
//! assert!(solution.converged && here.is_free(x, y)); // a base pose the robot can drive to
//! # Ok::<(), basepose::Error>(())
//! ```
//!
//! # Layers
//!
//! The modules build on each other in one order; each uses only those before it (a test over
//! the `crate::` paths keeps it so):
//!
//! 1. **files**: the error type, value checks, bounded file reading, XML and YAML, [`Frame`],
//!    [`Interrupt`].
//! 2. **geometry**: meshes, convex hulls, [`Shape`]s, GJK and EPA, [`Obstacle`]s, the 2D
//!    [`Footprint`].
//! 3. **urdf**: the URDF's tree and the chain to the tip.
//! 4. **robot**: [`Robot`] with its kinematics and its [`CollisionModel`] and queries
//!    ([`RobotBuilder`] builds the three together).
//! 5. **map**: the floor in 2D: [`Costmap`], [`FreeSpace`], [`ReachableSpace`],
//!    [`TravelField`], [`BaseRegion`] and the circle-sampled start.
//! 6. **scene**: the 3D [`Scene`], its files and its floor projection onto a costmap.
//! 7. **task**: a target pose and its free axes ([`Task`]).
//! 8. **solver**: the whole-body solve ([`Solver`]), batches and [`SharedBase`].
//! 9. **choice** and **baselines**: [`BestOf`] among candidates, and the grid and population
//!    searches that the paper compares against.

mod baselines;
mod builder;
mod check;
mod choice;
mod collision;
mod error;
mod export;
mod file;
mod frame;
mod geometry;
mod interrupt;
mod kinematics;
mod map;
mod names;
mod robot;
pub mod scene;
mod solver;
mod task;
mod urdf;
mod xml;
mod yaml;

pub use nalgebra;
/// The geometry crate whose shapes [`Shape::parry_shape`] returns.
pub use parry3d_f64;
/// The random-number crate whose `Rng` [`Robot::random_configuration`] takes.
pub use rand;

/// The README's Rust example, compiled by `cargo test`.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeDoctests;

pub use baselines::{
    baseline_ik_options, BaselineResult, GridSearch, GridSearchOptions, PopulationSearch,
    PopulationSearchOptions, Score, BASELINE_IK_MAX_ITERATIONS,
};
pub use builder::RobotBuilder;
pub use check::wrap_angle;
pub use choice::{BestOf, Candidate, Choice, Outcome, Rank};
pub use collision::{
    read_srdf_file, read_srdf_group_states, read_srdf_pairs, CollisionLink, CollisionModel, CollisionQuery,
    DisabledPair, DisabledReason, LinkShape, Margins, PairContact, Partner, SampledPairs, SrdfGroupState,
    SrdfPair, MAX_COLLISION_SAMPLES,
};
pub use error::{Error, ErrorKind, Result};
pub use export::BASE_TRAVEL_LIMIT;
pub use frame::Frame;
pub use geometry::{
    clear_decomposition_cache, clear_hull_cache, closed_volume, contact_within, convex_hull, decompose,
    mesh_pieces, pose_from_matrix, signed_distance, Aabb, Concave, Contact, ConvexHull, Decomposition,
    Footprint, IntoPose, MeshFormat, Shape, ShapeKind, TriangleMesh, UriResolver, CONCAVE_AUTO_RATIO,
    DECOMPOSITION_CACHE_ENTRIES, DECOMPOSITION_RESOLUTION, FLATNESS_TOLERANCE, HULL_CACHE_BYTES,
    MAX_COORDINATE, MAX_COVERAGE_SAMPLES, MAX_DECOMPOSED_TRIANGLES, MAX_HULL_POINTS, MAX_MESH_BYTES,
    MAX_PIECES, MAX_SHAPE_SIZE, PATCH_EDGE_FRACTION, PATCH_HALF_THICKNESS, RIGIDITY_TOLERANCE,
};
pub use interrupt::{Interrupt, INTERRUPT_CHECK_INTERVAL};
pub use map::costmap::{
    CellState, Costmap, MapMode, COST_DECAY, MAX_CELLS, MAX_ORIGIN, MAX_RESOLUTION, OCCUPIED_THRESHOLD,
};
pub use map::free_space::{bisect_free_fraction, CountingFreeSpace, FreeSpace};
pub use map::initial::{
    arm_side, initial_pose, Arm, InitialPose, InitialPoseOptions, PoseSample, MAX_INITIAL_POSE_SAMPLES,
};
pub use map::reachable::ReachableSpace;
pub use map::region::BaseRegion;
pub use map::travel::TravelField;
pub use names::Named;
pub use robot::{Base, BaseBox, Dof, DofKind, Placement, Robot, BASE_JOINT_NAMES};
pub use scene::{Obstacle, Part, Scene, SceneFormat, MAX_SCENE_COSTMAP_CELLS, SCENE_COSTMAP_MARGIN};
pub use solver::{
    base_tolerance_offsets, BaseToleranceCheck, BASE_TOLERANCE_SAMPLES, MAX_BASE_TOLERANCE_ANGLE,
    MAX_BASE_TOLERANCE_XY,
};
pub use solver::{
    JointLimitGain, SharedBase, SharedBaseSolution, Sharing, Solution, Solver, SolverOptions, Status,
    TraceRow, APPROACH_POSITION_TOLERANCE, APPROACH_PRISMATIC_STEP, APPROACH_REVOLUTE_STEP,
    APPROACH_ROTATION_TOLERANCE, APPROACH_STEP, DEFAULT_JOINT_LIMIT_GAIN, MAX_ITERATIONS, RECENT_ITERATIONS,
};
pub use task::{rotation_log, AxesFrame, Task, TaskAxis, MAX_APPROACH_LENGTH, MAX_TARGET_DISTANCE};
pub use urdf::{
    read_urdf_text, BaseGeometry, BaseShape, ChainJoint, JointKind, LimitSource, Mimic, UrdfChain,
};
