//! The robot's collision model: every link's collision shapes on the chain's bodies, which pairs
//! of links are checked, and the queries a solver needs at a configuration.
//!
//! - [`CollisionModel`]: built from the URDF's `<collision>` elements of every link by
//!   [`RobotBuilder`](crate::RobotBuilder). Links on the chain move with their joints; links off
//!   it (the other arm, the head, fingers) hang rigidly from the chain link they descend from,
//!   their own joints at given positions (or 0 clamped into their limits). Meshes are their
//!   convex hulls (never smaller than the mesh).
//! - Pairs never checked: links connected only through fixed joints, and links one joint apart
//!   counting links connected through fixed joints as one (MoveIt's "adjacent"), both decided
//!   on the URDF's tree whatever the chain is; an SRDF's `<disable_collisions>` pairs
//!   ([`read_srdf_pairs`]); pairs disabled by the user
//!   ([`Robot::with_disabled_collisions`](crate::Robot::with_disabled_collisions)), for instance
//!   those a sampled matrix finds always or never in collision ([`CollisionModel::sample_pairs`]).
//! - Checked pairs of links on the same body keep their distance whatever the chain does: it is
//!   computed once, when the model is built.
//! - [`CollisionQuery`]: [`collisions`](CollisionQuery::collisions) within a margin,
//!   [`in_collision`](CollisionQuery::in_collision), [`min_distance`](CollisionQuery::min_distance)
//!   and the distance's gradient ([`CollisionQuery::distance_gradient`]), all in the world frame,
//!   against the robot itself and a [`Scene`](crate::Scene)'s obstacles, allocation-free once
//!   warmed up.

mod bounds;
mod build;
mod contact;
mod gradient;
mod gripper;
mod group_state;
mod joint;
mod model;
mod nearest;
mod pairs;
mod query;
mod robot;
mod sampling;
mod srdf;

pub(crate) use build::{build_model, ModelInputs};
pub(crate) use contact::deepest_collision;
pub use contact::{Margins, PairContact, Partner};
pub(crate) use group_state::group_state_positions;
pub use group_state::{read_srdf_group_states, SrdfGroupState};
pub use model::{CollisionLink, CollisionModel, DisabledPair, DisabledReason, LinkShape};
pub use query::CollisionQuery;
pub use sampling::{SampledPairs, MAX_COLLISION_SAMPLES};
pub use srdf::{read_srdf_file, read_srdf_pairs, SrdfPair};
