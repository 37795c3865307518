//! Base poses the robot can drive to: the part of an inflated costmap's free space that is
//! connected to where the robot stands now.
//!
//! A base pose in a free pocket behind a wall is free on the costmap, and useless: the robot
//! cannot get there. [`ReachableSpace`] is the costmap's free space restricted to the region
//! connected to a start position, a [`FreeSpace`] the solver keeps the base in like any other
//! (truncating base steps at the region's border, skipping restart poses outside it, and
//! refusing in its final check a base that ends outside it).
//!
//! Connectivity is that of the grid: a cell belongs to the free space when its centre is free
//! ([`Costmap::is_free`]), and two free cells are connected when they share an edge, as a grid
//! planner drives. Every free point lies in a free cell (a point's clearance is at most that of
//! its cell centre), so a point is in the region exactly when it is free and its cell is in the
//! region's component. The components are labelled once per inflated costmap, when first asked
//! for, and kept with it: a region for another start position then costs one look-up.

use std::sync::Arc;

use crate::error::{Error, Result};
use crate::map::costmap::{try_filled, Costmap};
use crate::map::free_space::FreeSpace;

/// The connected components of an inflated costmap's free cells (4-neighbourhood).
#[derive(Debug)]
pub(crate) struct Regions {
    width: usize,
    /// Per cell (OccupancyGrid layout): 0 where the cell centre is not free, else its
    /// component's number, from 1.
    labels: Vec<u32>,
    /// The cells of each component (index `label - 1`).
    sizes: Vec<usize>,
}

/// Whether the centre of cell `index` (OccupancyGrid layout) is free on `costmap`.
pub(crate) fn centre_is_free(costmap: &Costmap, index: usize) -> bool {
    let width = costmap.width();
    let [x, y] = costmap.cell_center(index / width, index % width);
    costmap.is_free(x, y)
}

impl Regions {
    /// Labels every free cell of `costmap` by a flood fill from each unlabelled one.
    fn compute(costmap: &Costmap) -> Result<Self> {
        let (width, height) = (costmap.width(), costmap.height());
        let cells = width * height;
        let mut labels = try_filled(cells, 0u32, "the free-space regions")?;
        let mut sizes = Vec::new();
        let mut stack = Vec::new();
        for seed in 0..cells {
            if labels[seed] != 0 || !centre_is_free(costmap, seed) {
                continue;
            }
            let label = u32::try_from(sizes.len() + 1).unwrap_or(u32::MAX);
            labels[seed] = label;
            stack.push(seed);
            let mut size = 0;
            while let Some(cell) = stack.pop() {
                size += 1;
                let (r, c) = (cell / width, cell % width);
                let neighbours = [
                    (r > 0).then(|| cell - width),
                    (r + 1 < height).then(|| cell + width),
                    (c > 0).then(|| cell - 1),
                    (c + 1 < width).then(|| cell + 1),
                ];
                for next in neighbours.into_iter().flatten() {
                    if labels[next] == 0 && centre_is_free(costmap, next) {
                        labels[next] = label;
                        stack.push(next);
                    }
                }
            }
            sizes.push(size);
        }
        Ok(Regions { width, labels, sizes })
    }

    /// The component of cell (row, col); 0 where its centre is not free.
    pub(crate) fn label(&self, row: usize, col: usize) -> u32 {
        self.labels[row * self.width + col]
    }
}

impl Costmap {
    /// The connected free regions of this (inflated) costmap, labelled on the first call and
    /// kept (every clone of this costmap shares them).
    pub(crate) fn regions(&self) -> Result<Arc<Regions>> {
        let mut slot = self.derived.regions.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(regions) = slot.as_ref() {
            return Ok(Arc::clone(regions));
        }
        let regions = Arc::new(Regions::compute(self)?);
        *slot = Some(Arc::clone(&regions));
        Ok(regions)
    }
}

/// Checks that `point` is finite and free on `costmap`: where a robot can stand.
pub(crate) fn check_standing(costmap: &Costmap, point: [f64; 2], what: &'static str) -> Result<()> {
    crate::check::finite(what, &point)?;
    if costmap.is_free(point[0], point[1]) {
        Ok(())
    } else {
        Err(Error::NotFree {
            what,
            x: point[0],
            y: point[1],
        })
    }
}

/// The free space of an inflated costmap that is connected to a start position: where the
/// robot can drive its base from there.
///
/// # Example
/// ```
/// use basepose::{Costmap, FreeSpace, ReachableSpace};
///
/// // A 6 m x 3 m room of 5 cm cells split by a wall at x = 3 m.
/// let (width, height) = (120, 60);
/// let wall: Vec<bool> = (0..width * height).map(|i| (60..62).contains(&(i % width))).collect();
/// let map = Costmap::from_bools(width, height, 0.05, [0.0, 0.0], &wall)?.inflate(0.3, 0.05)?;
/// let region = ReachableSpace::new(&map, [1.0, 1.5])?;
/// assert!(map.is_free(4.5, 1.5)); // free beyond the wall...
/// assert!(!region.is_free(4.5, 1.5)); // ...but not reachable from (1, 1.5)
/// assert!(region.is_free(2.0, 1.0));
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct ReachableSpace {
    costmap: Costmap,
    regions: Arc<Regions>,
    label: u32,
    from: [f64; 2],
}

impl ReachableSpace {
    /// The part of `costmap`'s free space connected to `from` (the robot's position). The
    /// costmap's regions are labelled on the first call for it and kept.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a NaN or infinite `from`; [`Error::NotFree`] when `from` is not
    /// free on the costmap (the robot cannot stand there); [`Error::OutOfMemory`] when the labels
    /// of a huge grid cannot be allocated.
    pub fn new(costmap: &Costmap, from: [f64; 2]) -> Result<Self> {
        check_standing(costmap, from, "reachable_from")?;
        let regions = costmap.regions()?;
        let (row, col) = costmap
            .cell_at(from[0], from[1])
            .expect("a free point lies on the map");
        Ok(ReachableSpace {
            label: regions.label(row, col),
            regions,
            costmap: costmap.clone(),
            from,
        })
    }

    /// The start position the region is connected to.
    pub fn from(&self) -> [f64; 2] {
        self.from
    }

    /// The costmap whose free space this restricts.
    pub fn costmap(&self) -> &Costmap {
        &self.costmap
    }

    /// Whether the base centre may be at (x, y): free on the costmap, and connected to
    /// [`ReachableSpace::from`].
    pub fn is_free(&self, x: f64, y: f64) -> bool {
        if !self.costmap.is_free(x, y) {
            return false;
        }
        match self.costmap.cell_at(x, y) {
            Some((row, col)) => self.regions.label(row, col) == self.label,
            None => false,
        }
    }

    /// Whether each cell is in the region (its centre free and connected), in OccupancyGrid
    /// layout (index `row * width + col`).
    pub fn cells(&self) -> Vec<bool> {
        self.regions.labels.iter().map(|&l| l == self.label).collect()
    }

    /// The number of cells in the region.
    pub fn cell_count(&self) -> usize {
        self.regions.sizes[self.label as usize - 1]
    }
}

/// The solver keeps the base where it is free and connected to the start position.
impl FreeSpace for ReachableSpace {
    fn is_free(&self, x: f64, y: f64) -> bool {
        ReachableSpace::is_free(self, x, y)
    }

    /// The costmap's: the direction away from the nearest obstacle (a region ends only at
    /// obstacles and their inflation).
    fn outward_normal(&self, x: f64, y: f64) -> Option<[f64; 2]> {
        FreeSpace::outward_normal(&self.costmap, x, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 3 m x 2 m, cells of 0.1 m, a wall in columns 14-15 with a door in rows `door`.
    fn split(door: std::ops::Range<usize>) -> Costmap {
        let (w, h) = (30, 20);
        let obstacles: Vec<bool> = (0..w * h)
            .map(|i| (14..16).contains(&(i % w)) && !door.contains(&(i / w)))
            .collect();
        Costmap::from_bools(w, h, 0.1, [0.0, 0.0], &obstacles).unwrap()
    }

    #[test]
    fn a_wall_splits_the_free_space_and_a_door_joins_it() {
        let closed = split(0..0);
        let left = ReachableSpace::new(&closed, [0.5, 1.0]).unwrap();
        assert!(left.is_free(1.0, 1.5) && !left.is_free(2.5, 1.0));
        assert!(closed.is_free(2.5, 1.0));
        let right = ReachableSpace::new(&closed, [2.5, 1.0]).unwrap();
        // Every cell but the wall's is free on the map before inflation: the two sides hold them all.
        assert_eq!(left.cell_count() + right.cell_count(), 30 * 20 - 2 * 20);
        let open = split(8..12);
        let joined = ReachableSpace::new(&open, [0.5, 1.0]).unwrap();
        assert!(joined.is_free(2.5, 1.0));
        // The door is narrower than the inflation: closed again for a large robot.
        let large = ReachableSpace::new(&open.inflate(0.3, 0.0).unwrap(), [0.5, 1.0]).unwrap();
        assert!(!large.is_free(2.5, 1.0));
    }

    #[test]
    fn the_region_is_the_free_points_of_the_starts_component() {
        let map = split(8..12).inflate(0.12, 0.0).unwrap();
        let region = ReachableSpace::new(&map, [0.5, 1.0]).unwrap();
        let cells = region.cells();
        for (i, &inside) in cells.iter().enumerate() {
            let [x, y] = map.cell_center(i / 30, i % 30);
            assert_eq!(inside, region.is_free(x, y), "cell {i}");
            assert!(!inside || map.is_free(x, y));
        }
        assert_eq!(cells.iter().filter(|&&c| c).count(), region.cell_count());
    }

    #[test]
    fn a_start_that_is_not_free_is_refused_by_name() {
        let map = split(0..0);
        let err = ReachableSpace::new(&map, [1.45, 1.0]).unwrap_err();
        assert!(
            matches!(
                err,
                Error::NotFree {
                    what: "reachable_from",
                    ..
                }
            ),
            "{err:?}"
        );
        assert!(err.to_string().contains("(1.45, 1)"), "{err}");
        let err = ReachableSpace::new(&map, [f64::NAN, 1.0]).unwrap_err();
        assert!(matches!(err, Error::NonFinite { .. }));
        assert!(ReachableSpace::new(&map, [-5.0, 1.0]).is_err());
    }

    #[test]
    fn regions_are_labelled_once_per_inflation() {
        let map = split(0..0);
        let a = map.regions().unwrap();
        let b = map.clone().regions().unwrap();
        assert!(Arc::ptr_eq(&a, &b));
        let other = map.inflate(0.1, 0.0).unwrap().regions().unwrap();
        assert!(!Arc::ptr_eq(&a, &other));
    }
}
