//! Where the base of a base-tolerance solve may be: where the whole rectangle `x +- dx`,
//! `y +- dy` of the box is free, checked on a grid of at most [`GRID_SPACING`] (and at most
//! [`MAX_GRID_POINTS`] points a side), which holds every sample pose's base centre.

use crate::map::free_space::FreeSpace;

/// The largest spacing (m) of the grid on which the rectangle of a base tolerance is checked: a
/// costmap's cells are larger, so every cell the rectangle overlaps holds a grid point.
pub(super) const GRID_SPACING: f64 = 0.01;

/// The most grid points on a side of the rectangle (a 0.5 m tolerance: 2.5 cm apart).
pub(super) const MAX_GRID_POINTS: usize = 41;

/// A free space whose free points are those at which the rectangle `x +- dx`, `y +- dy` is free
/// in `inner` (on the grid of the module docs, its corners, side middles and centre included).
pub(super) struct BoxFree<'a> {
    pub(super) inner: &'a dyn FreeSpace,
    pub(super) dx: f64,
    pub(super) dy: f64,
}

impl BoxFree<'_> {
    /// The grid points checked for a base centre at `(x, y)`, the centre first.
    fn points(&self, x: f64, y: f64) -> impl Iterator<Item = [f64; 2]> + '_ {
        let (nx, ny) = (grid_points(self.dx), grid_points(self.dy));
        let along = |half: f64, n: usize, k: usize| match n {
            1 => 0.0,
            _ => -half + 2.0 * half * k as f64 / (n - 1) as f64,
        };
        std::iter::once([x, y]).chain(
            (0..nx).flat_map(move |i| {
                (0..ny).map(move |j| [x + along(self.dx, nx, i), y + along(self.dy, ny, j)])
            }),
        )
    }
}

/// The grid points on a side of half-width `half`: an odd number, so that the middle is one,
/// at most [`GRID_SPACING`] apart (at most [`MAX_GRID_POINTS`]).
fn grid_points(half: f64) -> usize {
    if half <= 0.0 {
        return 1;
    }
    let intervals = ((2.0 * half / GRID_SPACING).ceil() as usize).clamp(2, MAX_GRID_POINTS - 1);
    2 * intervals.div_ceil(2) + 1
}

impl FreeSpace for BoxFree<'_> {
    fn is_free(&self, x: f64, y: f64) -> bool {
        self.points(x, y).all(|[x, y]| self.inner.is_free(x, y))
    }

    /// The mean of the inner space's outward normals at the grid points (where it knows one).
    fn outward_normal(&self, x: f64, y: f64) -> Option<[f64; 2]> {
        let mut sum = [0.0, 0.0];
        for [px, py] in self.points(x, y) {
            if let Some([nx, ny]) = self.inner.outward_normal(px, py) {
                sum[0] += nx;
                sum[1] += ny;
            }
        }
        let norm = sum[0].hypot(sum[1]);
        (norm > 1e-9).then(|| [sum[0] / norm, sum[1] / norm])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct HalfPlane;
    impl FreeSpace for HalfPlane {
        fn is_free(&self, x: f64, _y: f64) -> bool {
            x < 1.0
        }
        fn outward_normal(&self, _x: f64, _y: f64) -> Option<[f64; 2]> {
            Some([-1.0, 0.0])
        }
    }

    #[test]
    fn a_centre_is_free_when_the_whole_box_is() {
        let space = BoxFree {
            inner: &HalfPlane,
            dx: 0.1,
            dy: 0.3,
        };
        assert!(space.is_free(0.89, 5.0));
        assert!(!space.is_free(0.91, 5.0));
        assert_eq!(space.outward_normal(0.9, 0.0), Some([-1.0, 0.0]));
    }

    #[test]
    fn the_grid_has_the_corners_and_the_middles_and_a_fine_spacing() {
        for half in [0.0, 0.003, 0.03, 0.1, 0.5] {
            let n = grid_points(half);
            assert!(n % 2 == 1 && n <= MAX_GRID_POINTS, "{half}: {n}");
            if half > 0.0 && half <= 0.2 {
                assert!(2.0 * half / (n - 1) as f64 <= GRID_SPACING + 1e-12, "{half}: {n}");
            }
        }
        let space = BoxFree {
            inner: &HalfPlane,
            dx: 0.03,
            dy: 0.02,
        };
        let points: Vec<[f64; 2]> = space.points(0.0, 0.0).collect();
        for corner in [[-0.03, -0.02], [0.03, 0.02], [0.0, 0.02], [0.03, 0.0]] {
            assert!(points
                .iter()
                .any(|p| (p[0] - corner[0]).abs() < 1e-12 && (p[1] - corner[1]).abs() < 1e-12));
        }
    }
}
