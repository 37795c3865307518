//! The floor in 2D: where the base may stand and how it gets there.
//!
//! - [`Costmap`](costmap::Costmap): an occupancy grid (a ROS map_server map, an image, a scene's
//!   projection), inflated by the base's footprint, with the distance to the nearest obstacle.
//! - [`FreeSpace`](free_space::FreeSpace): what a solver asks of the floor (is a base centre free,
//!   which way is out), and the bisection that truncates a base step at its border.
//! - [`ReachableSpace`](reachable::ReachableSpace): the part of the free space connected to the
//!   robot's position; [`TravelField`](travel::TravelField) the drives over it.
//! - [`BaseRegion`](region::BaseRegion): which of them a solve keeps the base in, and the start it
//!   takes around an object when none is given ([`initial`] samples the paper's circle).

pub(crate) mod costmap;
pub(crate) mod free_space;
pub(crate) mod initial;
pub(crate) mod reachable;
pub(crate) mod region;
pub(crate) mod travel;
