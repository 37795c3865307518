//! What one inflation of a costmap yields when first asked for, kept with it: the connected
//! regions of its free space ([`crate::ReachableSpace`]) and the travel fields from the start
//! cells asked for most recently ([`crate::TravelField`]).

use std::sync::{Arc, Mutex};

use crate::map::reachable::Regions;
use crate::map::travel::CellDistances;

/// How many travel fields (one per start cell) a costmap keeps.
pub(crate) const TRAVEL_FIELDS_KEPT: usize = 8;

/// The lazily computed companions of one inflated costmap (every clone shares them; a new
/// inflation starts empty).
#[derive(Default)]
pub(crate) struct Derived {
    /// The connected free regions, once computed.
    pub(crate) regions: Mutex<Option<Arc<Regions>>>,
    /// Travel fields by start cell, the most recently used last.
    pub(crate) travel: Mutex<Vec<Arc<CellDistances>>>,
}

impl std::fmt::Debug for Derived {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let regions = self.regions.lock().map(|r| r.is_some()).unwrap_or(false);
        let travel = self.travel.lock().map(|t| t.len()).unwrap_or(0);
        f.debug_struct("Derived")
            .field("regions_computed", &regions)
            .field("travel_fields", &travel)
            .finish()
    }
}
