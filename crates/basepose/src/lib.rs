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

pub mod baselines;
pub mod costmap;
pub mod error;
mod file;
pub mod footprint;
pub mod geometry;
pub mod initial;
pub mod robot;
pub mod scene;
pub mod solver;
pub mod task;
pub mod urdf;
mod xml;

pub use baselines::{
    baseline_ik_options, BaselineResult, CountingFreeSpace, GridSearch, GridSearchOptions, PopulationSearch,
    PopulationSearchOptions, Score, BASELINE_IK_MAX_ITERATIONS,
};
pub use costmap::{CellState, Costmap, MapMode, COST_DECAY, OCCUPIED_THRESHOLD};
pub use error::{Error, Result};
pub use footprint::Footprint;
pub use geometry::{
    clear_hull_cache, contact_within, convex_hull, pose_from_matrix, signed_distance, Aabb, Contact,
    ConvexHull, IntoPose, MeshFormat, Shape, ShapeKind, TriangleMesh, UriResolver, FLATNESS_TOLERANCE,
    MAX_COORDINATE, MAX_SHAPE_SIZE, RIGIDITY_TOLERANCE,
};
pub use initial::{
    arm_side, initial_pose, start_configuration, Arm, InitialPose, InitialPoseOptions, PoseSample,
    MAX_INITIAL_POSE_SAMPLES,
};
pub use robot::{Base, BaseBox, Dof, DofKind, Frame, Robot, BASE_JOINT_NAMES};
pub use scene::{Obstacle, Part, Scene, MAX_SCENE_COSTMAP_CELLS, SCENE_COSTMAP_MARGIN};
pub use solver::{
    bisect_free_fraction, FreeSpace, JointLimitGain, Solution, Solver, SolverOptions, Status, TraceRow,
    DEFAULT_JOINT_LIMIT_GAIN,
};
pub use task::{rotation_log, AxesFrame, Task, TaskAxis};
pub use urdf::{BaseGeometry, BaseShape, ChainJoint, JointKind, LimitSource, Mimic, UrdfChain};
