//! Where a solve may put the base: anywhere, where a costmap is free, or where it is free and
//! connected to the robot's position. One value that the solves of [`BestOf`](crate::BestOf)
//! and [`SharedBase`](crate::SharedBase) take, with the start they use when none is given.

use nalgebra::DVector;

use crate::costmap::Costmap;
use crate::error::Result;
use crate::free_space::FreeSpace;
use crate::initial::start_configuration;
use crate::reachable::ReachableSpace;
use crate::robot::Robot;
use crate::task::Task;

/// Where a solve may put the base centre.
///
/// # Example
/// ```
/// use basepose::{BaseRegion, Costmap, ReachableSpace};
///
/// let map = Costmap::from_bools(40, 40, 0.05, [0.0, 0.0], &vec![false; 1600])?.inflate(0.3, 0.0)?;
/// let region = ReachableSpace::new(&map, [1.0, 1.0])?;
/// assert!(BaseRegion::Anywhere.free_space().is_none());
/// assert!(BaseRegion::Free(&map).costmap().is_some());
/// let within = BaseRegion::Reachable(&region);
/// assert!(within.free_space().is_some_and(|space| space.is_free(1.0, 1.2)));
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Clone, Copy, Debug, Default)]
pub enum BaseRegion<'a> {
    /// No costmap: the base may be anywhere.
    #[default]
    Anywhere,
    /// Where this (inflated) costmap is free.
    Free(&'a Costmap),
    /// Where this region is: free and connected to the robot's position.
    Reachable(&'a ReachableSpace),
}

impl<'a> BaseRegion<'a> {
    /// The free space the solver keeps the base in; `None` for [`BaseRegion::Anywhere`].
    pub fn free_space(&self) -> Option<&'a dyn FreeSpace> {
        match *self {
            BaseRegion::Anywhere => None,
            BaseRegion::Free(map) => Some(map),
            BaseRegion::Reachable(region) => Some(region),
        }
    }

    /// The costmap the region lies on; `None` for [`BaseRegion::Anywhere`].
    pub fn costmap(&self) -> Option<&'a Costmap> {
        match *self {
            BaseRegion::Anywhere => None,
            BaseRegion::Free(map) => Some(map),
            BaseRegion::Reachable(region) => Some(region.costmap()),
        }
    }

    /// The start for a grasp of an object at `object` (x, y) when none is given: the arm at
    /// mid-range and the base at the origin without a costmap, at the circle-sampled initial
    /// pose around the object on one ([`start_configuration`]), in the region when it is a
    /// [`ReachableSpace`] ([`ReachableSpace::start_configuration`]).
    ///
    /// # Errors
    /// [`Error::NoFreeInitialPose`](crate::Error::NoFreeInitialPose) or
    /// [`Error::NoReachableInitialPose`](crate::Error::NoReachableInitialPose) when no sample
    /// around the object is in the region.
    pub fn start_around(&self, robot: &Robot, object: [f64; 2]) -> Result<DVector<f64>> {
        match *self {
            BaseRegion::Anywhere => Ok(robot.mid_configuration()),
            BaseRegion::Free(map) => start_configuration(robot, map, object),
            BaseRegion::Reachable(region) => region.start_configuration(robot, object),
        }
    }

    /// [`BaseRegion::start_around`] the target of `task`: the start
    /// [`crate::default_start`] takes, kept in the region.
    ///
    /// # Errors
    /// Those of [`BaseRegion::start_around`].
    pub fn default_start(&self, robot: &Robot, task: &Task) -> Result<DVector<f64>> {
        let target = task.target().translation;
        self.start_around(robot, [target.x, target.y])
    }

    /// Whether the error is the one a start search gives when no sample around the object is
    /// in the region.
    pub(crate) fn is_no_start(err: &crate::Error) -> bool {
        matches!(
            err,
            crate::Error::NoFreeInitialPose { .. } | crate::Error::NoReachableInitialPose { .. }
        )
    }
}
