//! How far the robot drives: geodesic distances over an inflated costmap's free cells.
//!
//! The straight line from the robot to a base pose runs through walls; the drive goes around
//! them. [`TravelField`] holds the length of the shortest drive from a start position to every
//! free cell, by Dijkstra's algorithm on the grid: from each free cell to its 8 neighbours (steps
//! of one cell, or of a cell diagonal when both cells beside the diagonal are free too, so that a
//! drive never cuts an obstacle's corner), through the cells [`crate::ReachableSpace`] connects
//! (a cell is free when its centre is). On open floor the grid distance is at most 8% above the
//! straight line (the octile metric), and never below it.
//!
//! A field depends on the start cell only; an inflated costmap keeps those of its most recent
//! start cells, so that ranking many base poses by travel from one position costs one Dijkstra.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::sync::Arc;

use crate::error::Result;
use crate::map::costmap::{try_filled, Costmap};
use crate::map::reachable::{centre_is_free, check_standing};

/// The drive lengths from one start cell's centre to every cell centre (infinite where no drive
/// leads), in OccupancyGrid layout.
#[derive(Debug)]
pub(crate) struct CellDistances {
    start_cell: usize,
    distance: Vec<f64>,
}

/// A heap entry: a cell and its tentative distance, ordered so that the heap pops the nearest.
#[derive(Clone, Copy, PartialEq)]
struct Entry {
    distance: f64,
    cell: usize,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .distance
            .total_cmp(&self.distance)
            .then(other.cell.cmp(&self.cell))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The 8 neighbours of cell `cell` that a drive may step to, with the step's length: free
/// cells, diagonal ones only when both cells beside the diagonal are free.
fn steps(
    cell: usize,
    width: usize,
    height: usize,
    resolution: f64,
    free: &[bool],
) -> impl Iterator<Item = (usize, f64)> + '_ {
    let (r, c) = ((cell / width) as isize, (cell % width) as isize);
    let diagonal = resolution * std::f64::consts::SQRT_2;
    let at = move |dr: isize, dc: isize| {
        let (nr, nc) = (r + dr, c + dc);
        (nr >= 0 && nc >= 0 && (nr as usize) < height && (nc as usize) < width)
            .then(|| nr as usize * width + nc as usize)
            .filter(|&n| free[n])
    };
    const MOVES: [(isize, isize); 8] = [
        (1, 0),
        (-1, 0),
        (0, 1),
        (0, -1),
        (1, 1),
        (1, -1),
        (-1, 1),
        (-1, -1),
    ];
    MOVES.into_iter().filter_map(move |(dr, dc)| {
        let next = at(dr, dc)?;
        if dr != 0 && dc != 0 {
            at(dr, 0)?;
            at(0, dc)?;
            Some((next, diagonal))
        } else {
            Some((next, resolution))
        }
    })
}

impl CellDistances {
    /// Dijkstra from `start_cell` over `costmap`'s free cells.
    fn compute(costmap: &Costmap, start_cell: usize) -> Result<Self> {
        let (width, height) = (costmap.width(), costmap.height());
        let resolution = costmap.resolution();
        let cells = width * height;
        let mut free = try_filled(cells, false, "the travel field")?;
        for (i, f) in free.iter_mut().enumerate() {
            *f = centre_is_free(costmap, i);
        }
        let mut distance = try_filled(cells, f64::INFINITY, "the travel field")?;
        let mut heap = BinaryHeap::new();
        distance[start_cell] = 0.0;
        heap.push(Entry {
            distance: 0.0,
            cell: start_cell,
        });
        while let Some(Entry { distance: d, cell }) = heap.pop() {
            if d > distance[cell] {
                continue;
            }
            for (next, step) in steps(cell, width, height, resolution, &free) {
                let through = d + step;
                if through < distance[next] {
                    distance[next] = through;
                    heap.push(Entry {
                        distance: through,
                        cell: next,
                    });
                }
            }
        }
        Ok(CellDistances { start_cell, distance })
    }
}

impl Costmap {
    /// The cell distances from `start_cell`, computed once and kept for the most recent
    /// `TRAVEL_FIELDS_KEPT` start cells.
    fn cell_distances(&self, start_cell: usize) -> Result<Arc<CellDistances>> {
        let mut kept = self.derived.travel.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(i) = kept.iter().position(|f| f.start_cell == start_cell) {
            let field = kept.remove(i);
            kept.push(Arc::clone(&field));
            return Ok(field);
        }
        let field = Arc::new(CellDistances::compute(self, start_cell)?);
        if kept.len() >= crate::map::costmap::TRAVEL_FIELDS_KEPT {
            kept.remove(0);
        }
        kept.push(Arc::clone(&field));
        Ok(field)
    }
}

/// The length of the shortest drive over an inflated costmap from a start position to every
/// point (see the module docs of `geodesic`): the drive from the start to its cell's centre,
/// through free cells to the goal's cell centre, then straight to the goal.
///
/// # Example
/// ```
/// use basepose::{Costmap, TravelField};
///
/// // A 6 m x 3 m room of 5 cm cells, a wall at x = 3 m with a gap at its top.
/// let (width, height) = (120, 60);
/// let wall: Vec<bool> = (0..width * height)
///     .map(|i| (60..62).contains(&(i % width)) && i / width < 45)
///     .collect();
/// let map = Costmap::from_bools(width, height, 0.05, [0.0, 0.0], &wall)?.inflate(0.3, 0.0)?;
/// let field = TravelField::new(&map, [2.0, 0.5])?;
/// let around = field.distance_to(4.0, 0.5);
/// assert!(around > 4.0); // up through the gap and down again, not the 2 m straight line
/// let path = field.path_to(4.0, 0.5).expect("reachable");
/// assert!(path.iter().all(|p| map.is_free(p[0], p[1])));
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct TravelField {
    costmap: Costmap,
    from: [f64; 2],
    cells: Arc<CellDistances>,
}

impl TravelField {
    /// The drives from `from` (the robot's current base position) over `costmap`. The Dijkstra
    /// runs on the first call for the cell of `from` and is kept with the costmap.
    ///
    /// # Errors
    /// [`Error::NonFinite`](crate::Error::NonFinite) for a NaN or infinite `from`;
    /// [`Error::NotFree`](crate::Error::NotFree) (`current_base`) when `from` is not free on the
    /// costmap; [`Error::OutOfMemory`](crate::Error::OutOfMemory) for a grid too large.
    pub fn new(costmap: &Costmap, from: [f64; 2]) -> Result<Self> {
        check_standing(costmap, from, "current_base")?;
        let (row, col) = costmap
            .cell_at(from[0], from[1])
            .expect("a free point lies on the map");
        Ok(TravelField {
            cells: costmap.cell_distances(row * costmap.width() + col)?,
            costmap: costmap.clone(),
            from,
        })
    }

    /// The start position.
    pub fn from(&self) -> [f64; 2] {
        self.from
    }

    /// The costmap the drives are over.
    pub fn costmap(&self) -> &Costmap {
        &self.costmap
    }

    fn centre_of(&self, cell: usize) -> [f64; 2] {
        let width = self.costmap.width();
        self.costmap.cell_center(cell / width, cell % width)
    }

    fn offset(&self, point: [f64; 2], cell: usize) -> f64 {
        let [cx, cy] = self.centre_of(cell);
        (point[0] - cx).hypot(point[1] - cy)
    }

    /// The drive's length to (x, y) in metres (straight within the start's cell); infinite where
    /// no drive leads there (another region, an obstacle, outside the map).
    pub fn distance_to(&self, x: f64, y: f64) -> f64 {
        let Some((row, col)) = self.costmap.cell_at(x, y) else {
            return f64::INFINITY;
        };
        let goal = row * self.costmap.width() + col;
        if goal == self.cells.start_cell {
            return (x - self.from[0]).hypot(y - self.from[1]);
        }
        let along = self.cells.distance[goal];
        if !along.is_finite() {
            return f64::INFINITY;
        }
        self.offset(self.from, self.cells.start_cell) + along + self.offset([x, y], goal)
    }

    /// The drive's length to every cell centre (OccupancyGrid layout; infinite where no drive
    /// leads), from the start cell's centre.
    pub fn cell_distances(&self) -> &[f64] {
        &self.cells.distance
    }

    /// The drive to (x, y): the start, the free cell centres it passes, and (x, y); `None` where
    /// no drive leads there.
    pub fn path_to(&self, x: f64, y: f64) -> Option<Vec<[f64; 2]>> {
        let (row, col) = self.costmap.cell_at(x, y)?;
        let (width, height) = (self.costmap.width(), self.costmap.height());
        let distance = &self.cells.distance;
        let mut cell = row * width + col;
        if !distance[cell].is_finite() {
            return None;
        }
        if cell == self.cells.start_cell {
            return Some(vec![self.from, [x, y]]);
        }
        let free: Vec<bool> = distance.iter().map(|d| d.is_finite()).collect();
        let resolution = self.costmap.resolution();
        let mut reversed = vec![[x, y]];
        // Each step goes to a neighbour strictly nearer the start (Dijkstra's distances satisfy
        // d(u) = min over neighbours of d(v) + step), so the walk ends at the start cell.
        for _ in 0..distance.len() {
            reversed.push(self.centre_of(cell));
            if cell == self.cells.start_cell {
                break;
            }
            cell = steps(cell, width, height, resolution, &free)
                .min_by(|a, b| (distance[a.0] + a.1).total_cmp(&(distance[b.0] + b.1)))
                .map(|(next, _)| next)?;
        }
        reversed.push(self.from);
        reversed.reverse();
        Some(reversed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn open_room(n: usize) -> Costmap {
        Costmap::from_bools(n, n, 0.1, [0.0, 0.0], &vec![false; n * n]).unwrap()
    }

    #[test]
    fn on_open_floor_the_drive_is_the_octile_distance() {
        let map = open_room(20);
        let field = TravelField::new(&map, [0.55, 0.55]).unwrap();
        // 5 cells right and 3 up: 3 diagonal steps and 2 straight ones.
        let expected = 3.0 * 0.1 * std::f64::consts::SQRT_2 + 2.0 * 0.1;
        assert!((field.distance_to(1.05, 0.85) - expected).abs() < 1e-12);
        let straight = (0.5f64).hypot(0.3);
        assert!(field.distance_to(1.05, 0.85) >= straight);
        assert!(field.distance_to(1.05, 0.85) <= 1.0824 * straight);
        assert_eq!(field.distance_to(0.55, 0.55), 0.0);
        assert_eq!(field.distance_to(-1.0, 0.5), f64::INFINITY);
    }

    #[test]
    fn a_path_steps_between_neighbouring_free_cells_and_adds_up_to_the_distance() {
        let (w, h) = (30, 20);
        let wall: Vec<bool> = (0..w * h).map(|i| i % w == 15 && i / w > 4).collect();
        let map = Costmap::from_bools(w, h, 0.1, [0.0, 0.0], &wall).unwrap();
        let field = TravelField::new(&map, [0.55, 1.55]).unwrap();
        let path = field.path_to(2.55, 1.55).unwrap();
        assert_eq!(path.first(), Some(&[0.55, 1.55]));
        assert_eq!(path.last(), Some(&[2.55, 1.55]));
        let length: f64 = path
            .windows(2)
            .map(|p| (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]))
            .sum();
        assert!((length - field.distance_to(2.55, 1.55)).abs() < 1e-9);
        assert!(path.iter().all(|p| map.is_free(p[0], p[1])));
        assert!(path
            .windows(2)
            .all(|p| (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]) < 0.1415));
        // Around the wall's end (no corner cut), far longer than the 2 m straight line.
        assert!(length > 3.0);
    }

    #[test]
    fn no_drive_leads_into_another_region() {
        let (w, h) = (30, 20);
        let wall: Vec<bool> = (0..w * h).map(|i| i % w == 15).collect();
        let map = Costmap::from_bools(w, h, 0.1, [0.0, 0.0], &wall).unwrap();
        let field = TravelField::new(&map, [0.55, 1.55]).unwrap();
        assert_eq!(field.distance_to(2.55, 1.55), f64::INFINITY);
        assert!(field.path_to(2.55, 1.55).is_none());
        assert!(field.path_to(1.25, 0.15).is_some());
    }

    #[test]
    fn fields_are_kept_per_start_cell() {
        let map = open_room(10);
        let a = TravelField::new(&map, [0.51, 0.52]).unwrap();
        let b = TravelField::new(&map, [0.58, 0.57]).unwrap();
        assert!(Arc::ptr_eq(&a.cells, &b.cells));
        // The offsets from the start to its cell centre and from there to the goal count; within
        // the start's cell the drive is the straight line.
        assert!((a.distance_to(0.65, 0.55) - (0.04f64.hypot(0.03) + 0.1)).abs() < 1e-12);
        assert!((a.distance_to(0.55, 0.55) - 0.04f64.hypot(0.03)).abs() < 1e-12);
        assert_eq!(a.path_to(0.52, 0.52), Some(vec![[0.51, 0.52], [0.52, 0.52]]));
        for k in 0..crate::map::costmap::TRAVEL_FIELDS_KEPT {
            TravelField::new(&map, [0.15 + 0.1 * k as f64, 0.15]).unwrap();
        }
        let c = TravelField::new(&map, [0.51, 0.52]).unwrap();
        assert!(!Arc::ptr_eq(&a.cells, &c.cells));
    }
}
