//! `costmap=` and `reachable_from=` as every solve takes them: where the base may be.

use std::sync::Arc;

use basepose::{BaseRegion, Costmap, Error, ReachableSpace};
use pyo3::prelude::*;

use crate::convert::finite_vector;
use crate::costmap::PyCostmap;
use crate::errors::to_py_err;

/// The costmap and the position the base must be reachable from, as Python gave them (converted,
/// nothing computed yet).
pub struct RegionArgs {
    costmap: Option<Arc<Costmap>>,
    from: Option<[f64; 2]>,
}

impl RegionArgs {
    /// Reads `costmap=` and `reachable_from=` (an (x, y) pair, in any array layout).
    pub fn parse(
        costmap: Option<&Bound<'_, PyAny>>,
        reachable_from: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let costmap = PyCostmap::argument(costmap)?;
        let from = reachable_from
            .filter(|v| !v.is_none())
            .map(|v| finite_vector(v, "reachable_from", 2).map(|p| [p[0], p[1]]))
            .transpose()?;
        if from.is_some() && costmap.is_none() {
            return Err(to_py_err(Error::MissingInput {
                what: "reachable_from",
                needs: "a costmap (the free space it restricts)",
            }));
        }
        Ok(RegionArgs { costmap, from })
    }

    /// Warns (``BaseposeWarning``) when the costmap is inflated by less than the radius of the
    /// circle around `robot`'s base footprint: the base may then come closer to an obstacle than
    /// its own footprint reaches (a map read with ``from_ros_map`` and not inflated, say).
    pub fn warn_if_not_inflated_for(&self, py: Python<'_>, robot: &basepose::Robot) -> PyResult<()> {
        let Some(costmap) = &self.costmap else {
            return Ok(());
        };
        let Ok(footprint) = robot.base_footprint() else {
            return Ok(());
        };
        let (inflation, radius) = (costmap.inflation_radius(), footprint.circumscribed_radius());
        if inflation + 1e-9 >= radius {
            return Ok(());
        }
        let message = format!(
            "the costmap is inflated by {inflation:.3} m, less than the {radius:.3} m radius of {:?}'s base footprint, so the base may come closer to an obstacle than its footprint reaches; solve on costmap.inflate(robot, margin)",
            robot.name()
        );
        let category = crate::errors::class_type(py, crate::errors::Class::BaseposeWarning)?;
        py.import("warnings")?
            .getattr("warn")?
            .call1((message, category, 2))?;
        Ok(())
    }

    /// The region reachable from `reachable_from`, when given (its labelling runs the first time
    /// for a costmap: call with the GIL released).
    pub fn resolve(&self) -> basepose::Result<Option<ReachableSpace>> {
        match (&self.costmap, self.from) {
            (Some(map), Some(from)) => ReachableSpace::new(map, from).map(Some),
            _ => Ok(None),
        }
    }

    /// Where the base may be, given what `resolve` returned.
    pub fn within<'a>(&'a self, reachable: Option<&'a ReachableSpace>) -> BaseRegion<'a> {
        match (reachable, self.costmap.as_deref()) {
            (Some(region), _) => BaseRegion::Reachable(region),
            (None, Some(map)) => BaseRegion::Free(map),
            (None, None) => BaseRegion::Anywhere,
        }
    }
}
