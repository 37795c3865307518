//! The scene's floor footprint as a costmap.
//!
//! A cell is an obstacle when the vertical prism over its square, between the two heights of
//! `z_range`, meets some obstacle: exactly when the cell's square overlaps the ground projection
//! of the part of the obstacle within that height range. The test is parry's intersection test
//! between the shape and the prism grown by a millionth of a cell, so a cell the obstacle
//! touches is never missed; a cell it only grazes within that tolerance may be marked.

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::Cuboid;

use super::{Part, Scene};
use crate::error::{Error, Result};
use crate::map::costmap::Costmap;

/// The margin around the obstacles that [`Scene::to_costmap`] gives the map, in metres: room for
/// a base to park beside the outermost obstacle (everything outside a costmap is an obstacle).
pub const SCENE_COSTMAP_MARGIN: f64 = 2.0;

/// The most cells a costmap made from a scene may have (2^24: 16.7 million, 4 km² at 0.5 cm).
pub const MAX_SCENE_COSTMAP_CELLS: usize = 1 << 24;

impl Scene {
    /// The obstacles' footprint between heights `z_range.0` and `z_range.1` (inclusive) as a
    /// costmap with cells of `resolution` metres.
    ///
    /// The map covers the obstacles' bounds (all of them, whatever their height) plus
    /// [`SCENE_COSTMAP_MARGIN`] on every side, its origin on a multiple of `resolution` so that
    /// maps of different scenes share their cell boundaries.
    ///
    /// # Errors
    /// [`Error::EmptyScene`] for a scene without obstacles; those of [`Scene::to_costmap_in`].
    pub fn to_costmap(&self, resolution: f64, z_range: (f64, f64)) -> Result<Costmap> {
        let bounds = self.aabb().ok_or(Error::EmptyScene { what: "the costmap" })?;
        check_resolution(resolution)?;
        let m = SCENE_COSTMAP_MARGIN;
        let (x1, y1) = (bounds.max.x + m, bounds.max.y + m);
        // The cells are counted before the origin is snapped to them: a resolution so fine that
        // `v / resolution` overflows would make the snapped origin infinite.
        check_cells([bounds.min.x - m, x1, bounds.min.y - m, y1], resolution)?;
        let snap = |v: f64| (v / resolution).floor() * resolution;
        let (x0, y0) = (snap(bounds.min.x - m), snap(bounds.min.y - m));
        self.to_costmap_in([x0, x1, y0, y1], resolution, z_range)
    }

    /// The obstacles' footprint between heights `z_range.0` and `z_range.1` on a map covering
    /// `extent` = `[xmin, xmax, ymin, ymax]` (rounded out to whole cells, origin at
    /// `(xmin, ymin)`).
    ///
    /// # Errors
    /// [`Error::InvalidResolution`] for a resolution that is not positive and finite;
    /// [`Error::InvalidValue`] for a `z_range` with NaN or its ends reversed or an extent with
    /// NaN or `max < min`; [`Error::SceneCostmapTooLarge`] for a map of more than
    /// [`MAX_SCENE_COSTMAP_CELLS`]; the errors of [`Costmap::from_bools`].
    pub fn to_costmap_in(&self, extent: [f64; 4], resolution: f64, z_range: (f64, f64)) -> Result<Costmap> {
        check_resolution(resolution)?;
        let [x0, x1, y0, y1] = extent;
        if !(extent.iter().all(|v| v.is_finite()) && x0 < x1 && y0 < y1) {
            return Err(Error::InvalidValue {
                what: format!("costmap extent {extent:?}"),
                value: x1 - x0,
                requirement: "must be finite, with xmin < xmax and ymin < ymax".to_string(),
            });
        }
        let (width, height) = check_cells(extent, resolution)?;
        let mut obstacles = vec![false; width * height];
        self.mark(&mut obstacles, width, height, resolution, [x0, y0], z_range)?;
        Costmap::from_bools(width, height, resolution, [x0, y0], &obstacles)
    }

    /// `costmap` with this scene's footprint between the heights of `z_range` added, on the
    /// costmap's own grid: a cell is an obstacle if it is in either. Unknown cells stay unknown
    /// unless the scene covers them, and the costmap's inflation radius is kept.
    ///
    /// # Errors
    /// [`Error::InvalidValue`] for a `z_range` with NaN or its ends reversed.
    pub fn combine(&self, costmap: &Costmap, z_range: (f64, f64)) -> Result<Costmap> {
        let (width, height) = (costmap.width(), costmap.height());
        let mut obstacles = vec![false; width * height];
        self.mark(
            &mut obstacles,
            width,
            height,
            costmap.resolution(),
            costmap.origin(),
            z_range,
        )?;
        let occupancy: Vec<i8> = costmap
            .occupancy()
            .iter()
            .zip(&obstacles)
            .map(|(&o, &hit)| if hit { 100 } else { o })
            .collect();
        Costmap::from_occupancy(width, height, costmap.resolution(), costmap.origin(), &occupancy)?
            .inflate(costmap.inflation_radius(), 0.0)
    }

    /// Sets the cells of the row-major grid (row 0 the lowest y) that some part covers.
    fn mark(
        &self,
        cells: &mut [bool],
        width: usize,
        height: usize,
        resolution: f64,
        origin: [f64; 2],
        (z0, z1): (f64, f64),
    ) -> Result<()> {
        if z0.is_nan() || z1.is_nan() || z0 > z1 {
            return Err(Error::InvalidValue {
                what: format!("z_range ({z0}, {z1})"),
                value: z0,
                requirement: "must not be NaN, and its lower end must not exceed its upper".to_string(),
            });
        }
        for part in self.obstacles.iter().flat_map(|o| &o.parts) {
            mark_part(part, cells, width, height, resolution, origin, (z0, z1));
        }
        Ok(())
    }
}

/// The width and height in cells of a map over `extent`, at most [`MAX_SCENE_COSTMAP_CELLS`]
/// in all.
fn check_cells(extent: [f64; 4], resolution: f64) -> Result<(usize, usize)> {
    let [x0, x1, y0, y1] = extent;
    let width = ((x1 - x0) / resolution).ceil().max(1.0);
    let height = ((y1 - y0) / resolution).ceil().max(1.0);
    if width * height > MAX_SCENE_COSTMAP_CELLS as f64 {
        return Err(Error::SceneCostmapTooLarge {
            resolution,
            extent,
            width,
            height,
            limit: MAX_SCENE_COSTMAP_CELLS,
        });
    }
    Ok((width as usize, height as usize))
}

fn check_resolution(resolution: f64) -> Result<()> {
    if resolution.is_finite() && resolution > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidResolution { resolution })
    }
}

fn mark_part(
    part: &Part,
    cells: &mut [bool],
    width: usize,
    height: usize,
    resolution: f64,
    origin: [f64; 2],
    (z0, z1): (f64, f64),
) {
    let aabb = part.aabb();
    // The height range the part can meet, which keeps the prism finite for an infinite z_range.
    let (lo, hi) = (z0.max(aabb.min.z), z1.min(aabb.max.z));
    if lo > hi {
        return;
    }
    let tolerance = resolution * 1e-6;
    let columns = cell_range(aabb.min.x - origin[0], aabb.max.x - origin[0], resolution, width);
    let rows = cell_range(aabb.min.y - origin[1], aabb.max.y - origin[1], resolution, height);
    let (Some(columns), Some(rows)) = (columns, rows) else {
        return;
    };
    let prism = Cuboid::new(Vector::new(
        resolution / 2.0 + tolerance,
        resolution / 2.0 + tolerance,
        (hi - lo) / 2.0 + tolerance,
    ));
    let shape = part.shape.parry_shape().as_ref();
    let shape_pose = part.shape.parry_pose(&part.pose);
    let zc = (lo + hi) / 2.0;
    for row in rows {
        let yc = origin[1] + (row as f64 + 0.5) * resolution;
        for col in columns.clone() {
            let index = row * width + col;
            if cells[index] {
                continue;
            }
            let xc = origin[0] + (col as f64 + 0.5) * resolution;
            let prism_pose = Pose::translation(xc, yc, zc);
            // Every basepose shape is convex, for which parry always has an intersection test;
            // were it ever missing, the cell is marked (an obstacle is never lost).
            let hit = query::intersection_test(&prism_pose, &prism, &shape_pose, shape)
                .map_or(true, |i| i.intersecting);
            cells[index] = hit;
        }
    }
}

/// The cells `lo..=hi` (metres from the grid's origin) touches, clamped to `0..count`; `None`
/// when the span misses the grid.
fn cell_range(lo: f64, hi: f64, resolution: f64, count: usize) -> Option<std::ops::Range<usize>> {
    let first = (lo / resolution).floor().max(0.0);
    let last = (hi / resolution).floor().min(count as f64 - 1.0);
    (first <= last).then(|| first as usize..last as usize + 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Isometry3;

    #[test]
    fn cell_ranges_clamp_to_the_grid() {
        assert_eq!(cell_range(0.25, 0.75, 0.5, 10), Some(0..2));
        assert_eq!(cell_range(-3.0, 0.1, 0.5, 10), Some(0..1));
        assert_eq!(cell_range(4.6, 9.0, 0.5, 10), Some(9..10));
        assert_eq!(cell_range(5.0, 9.0, 0.5, 10), None);
        assert_eq!(cell_range(-2.0, -1.0, 0.5, 10), None);
    }

    #[test]
    fn bad_arguments_are_refused() {
        let mut scene = Scene::new();
        assert!(matches!(
            scene.to_costmap(0.1, (0.0, 1.0)),
            Err(Error::EmptyScene { .. })
        ));
        scene.add_sphere("s", 0.5, Isometry3::identity()).unwrap();
        assert!(matches!(
            scene.to_costmap(0.0, (0.0, 1.0)),
            Err(Error::InvalidResolution { .. })
        ));
        assert!(scene
            .to_costmap(0.1, (1.0, 0.0))
            .unwrap_err()
            .to_string()
            .contains("z_range"));
        assert!(scene.to_costmap(0.1, (f64::NAN, 1.0)).is_err());
        assert!(scene
            .to_costmap(1e-4, (0.0, 1.0))
            .unwrap_err()
            .to_string()
            .contains("cells"));
        assert!(scene
            .to_costmap_in([0.0, -1.0, 0.0, 1.0], 0.1, (0.0, 1.0))
            .is_err());
        let all = scene.to_costmap(0.1, (f64::NEG_INFINITY, f64::INFINITY)).unwrap();
        assert!(!all.is_free(0.0, 0.0));
    }
}
