//! The 2-D costmap that keeps the base centre out of (inflated) obstacles (paper section II-E).
//!
//! Conventions are those of ROS (nav_msgs/OccupancyGrid, REP 103): `width` cells per row along x,
//! `height` rows along y, `resolution` metres per cell, `origin` the (x, y) of the lower-left corner
//! of cell (0, 0). Cell (row r, column c) covers x in [ox + c res, ox + (c + 1) res) and y in
//! [oy + r res, oy + (r + 1) res); row 0 is the lowest y and the data index is `r * width + c`.
//!
//! Unknown cells and everything outside the map are obstacles: a base pose the robot has never seen
//! is not a safe place to park. The outside enters the distance field as a ring of obstacle cells
//! just outside the grid, so a cell on the map border is one cell (`resolution` metres) from an
//! obstacle, exactly as if the map were surrounded by a wall.

mod derived;
mod edt;
mod image;
mod ros_map;

use std::path::Path;
use std::sync::Arc;

use crate::error::{Error, Result};
use crate::geometry::Footprint;

pub(crate) use derived::{Derived, TRAVEL_FIELDS_KEPT};
pub use ros_map::MapMode;

/// Occupancy values at or above this (0-100 scale) make a cell an obstacle.
///
/// 65 is map_server's default `occupied_thresh` (0.65) on the OccupancyGrid scale, so a map saved
/// in `scale` mode and loaded back is split where its author's thresholds put it. Maps loaded in
/// `trinary` mode only hold 0, 100 and -1, for which any threshold in 1..=100 gives the same result
/// (costmap_2d's static layer uses `lethal_cost_threshold` 100 by default; the two differ only for
/// `scale` values 65..=99, which basepose treats as obstacles, erring on the safe side).
pub const OCCUPIED_THRESHOLD: i8 = 65;

/// Decay of [`Costmap::cost`] with clearance beyond the inflation radius, in 1/m.
///
/// With 3 /m, the cost falls to 5% at 1 m beyond the inflated obstacles: a clearance of a few
/// decimetres already counts, while far-away obstacles barely matter.
pub const COST_DECAY: f64 = 3.0;

/// The occupancy of one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellState {
    /// Occupancy 0..[`OCCUPIED_THRESHOLD`].
    Free,
    /// Occupancy [`OCCUPIED_THRESHOLD`]..=100.
    Occupied,
    /// Occupancy -1.
    Unknown,
}

impl CellState {
    fn from_occupancy(value: i8) -> Self {
        match value {
            v if v < 0 => CellState::Unknown,
            v if v >= OCCUPIED_THRESHOLD => CellState::Occupied,
            _ => CellState::Free,
        }
    }

    /// Whether the cell blocks the base (occupied or unknown).
    pub fn is_obstacle(self) -> bool {
        self != CellState::Free
    }
}

/// The grid and its distance field, shared by every inflation of one map.
#[derive(Debug)]
struct Grid {
    width: usize,
    height: usize,
    resolution: f64,
    origin: [f64; 2],
    occupancy: Vec<i8>,
    /// Metres from each cell centre to the nearest obstacle cell centre (0 in obstacles).
    distance: Vec<f64>,
}

/// An occupancy grid with an exact Euclidean distance field and an inflation radius.
///
/// Built once (the distance transform runs at construction); [`Costmap::inflate`] then makes
/// inflated views that share the grid, so trying several footprints or safety margins is cheap.
///
/// ```
/// use basepose::Costmap;
///
/// // 20 x 20 cells of 0.1 m; one obstacle in row 10, column 10: x in [1.0, 1.1), y in [1.0, 1.1).
/// let mut data = vec![0i8; 20 * 20];
/// data[10 * 20 + 10] = 100;
/// let map = Costmap::from_occupancy(20, 20, 0.1, [0.0, 0.0], &data)?;
/// assert!(!map.is_free(1.05, 1.05));
/// assert!(map.is_free(0.85, 1.05));
/// assert!(!map.is_free(-0.5, 1.05)); // outside the map
///
/// let inflated = map.inflate(0.25, 0.1)?; // free only beyond 0.35 m from obstacles
/// // A cell centre 0.4 m from the obstacle's is 0.4 - 0.05 sqrt(2) = 0.33 m from its area at
/// // worst: not free. 0.5 m from it, 0.43 m: free.
/// assert!(!inflated.is_free(0.65, 1.05));
/// assert!(inflated.is_free(0.55, 1.05));
/// assert!(inflated.clearance(0.55, 1.05) <= 0.5 - 0.05); // never more than the true distance
/// assert!(inflated.cost(0.55, 1.05) < inflated.cost(0.65, 1.05)); // 1 where not free
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Costmap {
    grid: Arc<Grid>,
    inflation_radius: f64,
    /// What this inflation's free space yields when first asked for (its connected regions,
    /// travel fields), shared by the clones of this costmap.
    pub(crate) derived: Arc<Derived>,
}

impl Costmap {
    /// A costmap from OccupancyGrid data: 0..=100 occupancy, -1 unknown, row 0 the lowest y.
    ///
    /// Cells with occupancy >= [`OCCUPIED_THRESHOLD`] and unknown cells are obstacles.
    pub fn from_occupancy(
        width: usize,
        height: usize,
        resolution: f64,
        origin: [f64; 2],
        data: &[i8],
    ) -> Result<Self> {
        check_geometry(width, height, resolution, origin, data.len())?;
        if let Some(index) = data.iter().position(|v| !(-1..=100).contains(v)) {
            return Err(Error::OccupancyOutOfRange {
                index,
                value: i64::from(data[index]),
            });
        }
        let mut cells = try_filled(data.len(), 0, "the occupancy grid")?;
        cells.copy_from_slice(data);
        Self::build(width, height, resolution, origin, cells)
    }

    /// A costmap from obstacle flags (true = obstacle), row 0 the lowest y.
    ///
    /// The occupancy reads back as 100 for obstacles and 0 elsewhere.
    pub fn from_bools(
        width: usize,
        height: usize,
        resolution: f64,
        origin: [f64; 2],
        obstacles: &[bool],
    ) -> Result<Self> {
        check_geometry(width, height, resolution, origin, obstacles.len())?;
        let mut data = try_filled(obstacles.len(), 0i8, "the occupancy grid")?;
        for (cell, &obstacle) in data.iter_mut().zip(obstacles) {
            *cell = if obstacle { 100 } else { 0 };
        }
        Self::build(width, height, resolution, origin, data)
    }

    /// Loads a ROS map_server map: its YAML file and the PGM or PNG image it names, read as
    /// map_server (nav2's `map_io`) reads them.
    ///
    /// A map whose origin yaw is not zero is refused ([`Error::RotatedMapOrigin`]): the costmap is
    /// axis-aligned with the map frame, and silently ignoring the yaw (as parts of ROS do) would put
    /// obstacles in the wrong place.
    pub fn from_ros_map(yaml_path: impl AsRef<Path>) -> Result<Self> {
        let map = ros_map::load(yaml_path.as_ref())?;
        Self::build(map.width, map.height, map.resolution, map.origin, map.occupancy)
    }

    fn build(
        width: usize,
        height: usize,
        resolution: f64,
        origin: [f64; 2],
        occupancy: Vec<i8>,
    ) -> Result<Self> {
        let distance = distance_field(&occupancy, width, height, resolution)?;
        Ok(Costmap {
            grid: Arc::new(Grid {
                width,
                height,
                resolution,
                origin,
                occupancy,
                distance,
            }),
            inflation_radius: 0.0,
            derived: Arc::default(),
        })
    }

    /// The same map inflated by `radius + safety_margin`: a point is free only if its cell is more
    /// than that far from every obstacle. Both must be finite and >= 0.
    ///
    /// The radius replaces (does not add to) this costmap's inflation; the grid and the distance
    /// field are shared, not copied.
    pub fn inflate(&self, radius: f64, safety_margin: f64) -> Result<Costmap> {
        crate::check::non_negative("inflation radius", radius)?;
        crate::check::non_negative("safety margin", safety_margin)?;
        Ok(Costmap {
            grid: Arc::clone(&self.grid),
            inflation_radius: radius + safety_margin,
            derived: Arc::default(),
        })
    }

    /// The map inflated by the radius of the circle about the base centre that circumscribes
    /// `footprint`, plus `safety_margin` (the paper's inflation, section II-E).
    pub fn inflate_footprint(&self, footprint: &Footprint, safety_margin: f64) -> Result<Costmap> {
        self.inflate(footprint.circumscribed_radius(), safety_margin)
    }

    /// Cells per row (along x).
    pub fn width(&self) -> usize {
        self.grid.width
    }

    /// Rows (along y).
    pub fn height(&self) -> usize {
        self.grid.height
    }

    /// Metres per cell.
    pub fn resolution(&self) -> f64 {
        self.grid.resolution
    }

    /// The (x, y) of the lower-left corner of cell (0, 0).
    pub fn origin(&self) -> [f64; 2] {
        self.grid.origin
    }

    /// The inflation radius (footprint radius plus safety margin), 0 if not inflated.
    pub fn inflation_radius(&self) -> f64 {
        self.inflation_radius
    }

    /// The occupancy in OccupancyGrid layout (index `row * width + col`, row 0 the lowest y).
    pub fn occupancy(&self) -> &[i8] {
        &self.grid.occupancy
    }

    /// Metres from each cell centre to the nearest obstacle cell centre, OccupancyGrid layout.
    pub fn distance_field(&self) -> &[f64] {
        &self.grid.distance
    }

    /// The map's bounds `[xmin, xmax, ymin, ymax]` in metres.
    pub fn extent(&self) -> [f64; 4] {
        let g = &self.grid;
        [
            g.origin[0],
            g.origin[0] + g.width as f64 * g.resolution,
            g.origin[1],
            g.origin[1] + g.height as f64 * g.resolution,
        ]
    }

    /// The occupancy of cell (row, col), `None` outside the grid.
    pub fn cell_state(&self, row: usize, col: usize) -> Option<CellState> {
        let g = &self.grid;
        (row < g.height && col < g.width).then(|| CellState::from_occupancy(g.occupancy[row * g.width + col]))
    }

    /// The (row, col) of the cell holding point (x, y), `None` outside the map (or for NaN).
    pub fn cell_at(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let g = &self.grid;
        let col = ((x - g.origin[0]) / g.resolution).floor();
        let row = ((y - g.origin[1]) / g.resolution).floor();
        // The comparisons are false for NaN, so NaN falls outside.
        let inside = col >= 0.0 && row >= 0.0 && col < g.width as f64 && row < g.height as f64;
        inside.then_some((row as usize, col as usize))
    }

    /// The centre of cell (row, col) in metres.
    pub fn cell_center(&self, row: usize, col: usize) -> [f64; 2] {
        let g = &self.grid;
        [
            g.origin[0] + (col as f64 + 0.5) * g.resolution,
            g.origin[1] + (row as f64 + 0.5) * g.resolution,
        ]
    }

    /// Metres from the centre of the point's cell to the nearest obstacle cell centre; 0 in
    /// obstacles and outside the map.
    pub fn distance(&self, x: f64, y: f64) -> f64 {
        self.cell_at(x, y)
            .map_or(0.0, |(r, c)| self.grid.distance[r * self.grid.width + c])
    }

    /// A lower bound on the distance from the point (x, y) to the area of every obstacle cell
    /// (and to the outside of the map): the distance field at the point's cell, less the point's
    /// distance from its cell centre, less half a cell diagonal (the farthest an obstacle cell's
    /// area reaches from its centre). 0 in obstacles and outside the map.
    ///
    /// The distance field measures between cell centres, so a point counted free by it alone
    /// could lie up to a cell diagonal closer to an obstacle than the inflation radius; this bound
    /// never overestimates, whatever the resolution.
    pub fn clearance(&self, x: f64, y: f64) -> f64 {
        let Some((r, c)) = self.cell_at(x, y) else {
            return 0.0;
        };
        let [cx, cy] = self.cell_center(r, c);
        let field = self.grid.distance[r * self.grid.width + c];
        let half_diagonal = self.grid.resolution * std::f64::consts::FRAC_1_SQRT_2;
        (field - (x - cx).hypot(y - cy) - half_diagonal).max(0.0)
    }

    /// Whether the base centre may be at (x, y): inside the map, its cell not an obstacle, and its
    /// [`Costmap::clearance`] more than the inflation radius: no point counted free is closer than
    /// the inflation radius to any obstacle cell's area.
    pub fn is_free(&self, x: f64, y: f64) -> bool {
        match self.cell_at(x, y) {
            Some((r, c)) => {
                let i = r * self.grid.width + c;
                !CellState::from_occupancy(self.grid.occupancy[i]).is_obstacle()
                    && self.clearance(x, y) > self.inflation_radius
            }
            None => false,
        }
    }

    /// 1 where not free; elsewhere `exp(-COST_DECAY * (clearance - inflation_radius))`, in
    /// (0, 1): the more clearance, the lower the cost.
    pub fn cost(&self, x: f64, y: f64) -> f64 {
        if self.is_free(x, y) {
            (-COST_DECAY * (self.clearance(x, y) - self.inflation_radius)).exp()
        } else {
            1.0
        }
    }

    /// The bisection of section II-E: assuming `from` is free, the largest fraction s in [0, 1] for
    /// which `from + s (to - from)` is free, found to within `tolerance` metres along the step.
    ///
    /// Returns 1 when `to` is free (the whole step is allowed) and 0 when the step has no length
    /// or no free point was found. The bisection finds *a* free/not-free boundary on the segment,
    /// not necessarily the first one: a step longer than an obstacle that lands in free space
    /// beyond it is not truncated at all, and one that lands inside an obstacle may stop at its far
    /// side. Steps of an IK iteration are short compared with obstacles, where this is what the
    /// paper does. A non-positive or NaN tolerance bisects to the limit of f64 (at most 64 halvings).
    /// If `from` is not free, the result is some fraction whose point need not be free.
    ///
    /// ```
    /// use basepose::Costmap;
    ///
    /// let mut obstacles = vec![false; 100 * 40]; // 10 m x 4 m, cells of 0.1 m
    /// obstacles[20 * 100 + 50] = true; // x in [5.0, 5.1), y in [2.0, 2.1)
    /// let map = Costmap::from_bools(100, 40, 0.1, [0.0, 0.0], &obstacles)?.inflate(1.0, 0.0)?;
    /// let s = map.free_fraction([2.0, 2.05], [5.0, 2.05], 1e-3);
    /// let x = 2.0 + 3.0 * s; // stops within a millimetre of where the clearance falls to 1 m
    /// assert!(map.is_free(x, 2.05) && !map.is_free(x + 1e-3, 2.05));
    /// assert!(5.0 - x > 1.0); // more than the inflation radius from the obstacle's area
    /// # Ok::<(), basepose::Error>(())
    /// ```
    pub fn free_fraction(&self, from: [f64; 2], to: [f64; 2], tolerance: f64) -> f64 {
        crate::map::free_space::bisect_free_fraction(self, from, to, tolerance)
    }
}

/// Checks everything but the values: shared by the two constructors.
fn check_geometry(width: usize, height: usize, resolution: f64, origin: [f64; 2], len: usize) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::EmptyCostmap { width, height });
    }
    if !matches!(width.checked_mul(height), Some(cells) if cells <= MAX_CELLS) {
        return Err(Error::CostmapTooLarge {
            width,
            height,
            limit: MAX_CELLS,
        });
    }
    // Bounded so that distances and extents (cells x resolution) can never overflow.
    if !(resolution.is_finite() && resolution > 0.0 && resolution <= MAX_RESOLUTION) {
        return Err(Error::InvalidResolution { resolution });
    }
    if !(origin[0].abs() <= MAX_ORIGIN && origin[1].abs() <= MAX_ORIGIN) {
        return Err(Error::NonFiniteOrigin { origin });
    }
    let expected = width.saturating_mul(height);
    if len != expected {
        return Err(Error::CostmapDataLength {
            expected,
            actual: len,
            width,
            height,
        });
    }
    Ok(())
}

/// Metres from each cell centre to the nearest obstacle cell centre, with the ring just outside
/// the grid counted as obstacles (see the module docs). Its buffers are allocated fallibly: a grid
/// too large for the machine's memory is an error, not an abort.
fn distance_field(occupancy: &[i8], width: usize, height: usize, resolution: f64) -> Result<Vec<f64>> {
    let (pw, ph) = (width + 2, height + 2);
    let mut squared = try_filled(pw * ph, 0.0, "the distance transform")?;
    for r in 0..height {
        for c in 0..width {
            if !CellState::from_occupancy(occupancy[r * width + c]).is_obstacle() {
                squared[(r + 1) * pw + c + 1] = edt::FAR;
            }
        }
    }
    edt::squared_distance_in_place(&mut squared, pw, ph);
    let mut distance = try_filled(width * height, 0.0, "the distance field")?;
    for r in 0..height {
        let row = &squared[(r + 1) * pw + 1..(r + 1) * pw + 1 + width];
        for (d, d2) in distance[r * width..(r + 1) * width].iter_mut().zip(row) {
            *d = d2.sqrt() * resolution;
        }
    }
    Ok(distance)
}

/// `len` copies of `value`, or [`Error::OutOfMemory`] naming `what` when the memory cannot be had.
pub(crate) fn try_filled<T: Clone>(len: usize, value: T, what: &'static str) -> Result<Vec<T>> {
    let mut values = Vec::new();
    values.try_reserve_exact(len).map_err(|_| Error::OutOfMemory {
        what,
        bytes: len.saturating_mul(std::mem::size_of::<T>()),
    })?;
    values.resize(len, value);
    Ok(values)
}

/// The most cells a costmap may have (2^28, e.g. 16384 x 16384: 819 m square at 5 cm). Its
/// distance transform then needs about 4.3 GB.
pub const MAX_CELLS: usize = 1 << 28;

/// The largest resolution a costmap may have (m per cell).
pub const MAX_RESOLUTION: f64 = 1000.0;
/// How far a costmap's origin may be from the world origin (m).
pub const MAX_ORIGIN: f64 = 1e6;

/// The solver keeps the base centre where the (inflated) costmap is free.
impl crate::map::free_space::FreeSpace for Costmap {
    fn is_free(&self, x: f64, y: f64) -> bool {
        Costmap::is_free(self, x, y)
    }

    /// The gradient of the distance field by central differences one cell apart.
    fn outward_normal(&self, x: f64, y: f64) -> Option<[f64; 2]> {
        let h = self.resolution();
        let gx = self.distance(x + h, y) - self.distance(x - h, y);
        let gy = self.distance(x, y + h) - self.distance(x, y - h);
        let norm = gx.hypot(gy);
        (norm > 0.0).then(|| [gx / norm, gy / norm])
    }
}

#[cfg(test)]
mod tests;
