//! Where a solve may put the base: anywhere, where a costmap is free, or where it is free and
//! connected to the robot's position. One value that the solves of [`BestOf`](crate::BestOf)
//! and [`SharedBase`](crate::SharedBase) take, with the start they use when none is given.

use nalgebra::DVector;

use crate::error::{Error, Result};
use crate::map::costmap::Costmap;
use crate::map::free_space::FreeSpace;
use crate::map::initial::{arm_side, initial_pose, InitialPoseOptions, PoseSample};
use crate::map::reachable::ReachableSpace;
use crate::robot::{Base, Robot};

/// The circles a start search tries, as multiples of the paper's radius: an object in a tight
/// corner may have no free sample on the first.
const START_CIRCLE_SCALES: [f64; 4] = [1.0, 1.5, 2.0, 3.0];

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
    /// mid-range and, for a planar base, the base at the origin without a costmap, and on one at
    /// the [`initial_pose`](crate::initial_pose) sample around the object that is in the region
    /// and has the most clearance (the first such on ties), with the default offsets mirrored for
    /// a right arm ([`arm_side`](crate::arm_side)), on circles 1, 1.5, 2 and 3 times the paper's
    /// radius until one has such a sample. Every solve that is not given a start takes this one
    /// ([`BaseRegion::default_start`] for a task's target).
    ///
    /// # Errors
    /// [`Error::NoFreeInitialPose`] (on a costmap) or [`Error::NoReachableInitialPose`] (in a
    /// [`ReachableSpace`]) when no sample on any circle is in the region;
    /// [`Error::NonFinite`] for a NaN or infinite `object`.
    pub fn start_around(&self, robot: &Robot, object: [f64; 2]) -> Result<DVector<f64>> {
        let mut q = robot.mid_configuration();
        let Some(costmap) = self.costmap() else {
            return Ok(q);
        };
        if robot.base() != Base::Planar {
            return Ok(q);
        }
        let defaults = InitialPoseOptions::default();
        let arm = arm_side(robot);
        let mut radii = Vec::new();
        for scale in START_CIRCLE_SCALES {
            let options = InitialPoseOptions {
                arm,
                x_offset: defaults.x_offset * scale,
                y_offset: defaults.y_offset * scale,
                ..defaults
            };
            radii.push(options.x_offset.hypot(options.y_offset));
            let samples = match initial_pose(costmap, object, &options) {
                Ok(start) => start.samples,
                Err(Error::NoFreeInitialPose { .. }) => continue,
                Err(other) => return Err(other),
            };
            if let Some(s) = self.best_sample(&samples) {
                q[0] = s.x;
                q[1] = s.y;
                q[2] = s.theta;
                return Ok(q);
            }
        }
        Err(match *self {
            BaseRegion::Reachable(region) => Error::NoReachableInitialPose {
                object,
                radii,
                from: region.from(),
            },
            _ => Error::NoFreeInitialPose {
                object,
                radii,
                samples: defaults.samples,
                outside_map: costmap.cell_at(object[0], object[1]).is_none(),
            },
        })
    }

    /// The free sample in the region with the most clearance, the first on ties.
    fn best_sample<'s>(&self, samples: &'s [PoseSample]) -> Option<&'s PoseSample> {
        let inside = |s: &PoseSample| match *self {
            BaseRegion::Reachable(region) => region.is_free(s.x, s.y),
            _ => true,
        };
        samples
            .iter()
            .filter(|s| s.free && inside(s))
            .fold(None, |best: Option<&PoseSample>, s| match best {
                Some(b) if b.distance >= s.distance => Some(b),
                _ => Some(s),
            })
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
