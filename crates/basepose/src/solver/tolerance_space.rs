//! Where the base of a base-tolerance solve may be: where every sample pose's base centre is
//! free (the x/y offsets of the box's samples: its centre, the middles of its sides and its
//! corners).

use crate::free_space::FreeSpace;

/// A free space whose free points are those at which the box `x +- dx`, `y +- dy` has its
/// centre, side middles and corners free in `inner`.
pub(super) struct BoxFree<'a> {
    pub(super) inner: &'a dyn FreeSpace,
    pub(super) dx: f64,
    pub(super) dy: f64,
}

impl BoxFree<'_> {
    /// The nine points checked for a base centre at `(x, y)`, the centre first.
    fn points(&self, x: f64, y: f64) -> impl Iterator<Item = [f64; 2]> + '_ {
        const SIGNS: [f64; 3] = [0.0, -1.0, 1.0];
        SIGNS.into_iter().flat_map(move |sx| {
            SIGNS
                .into_iter()
                .map(move |sy| [x + sx * self.dx, y + sy * self.dy])
        })
    }
}

impl FreeSpace for BoxFree<'_> {
    fn is_free(&self, x: f64, y: f64) -> bool {
        self.points(x, y).all(|[x, y]| self.inner.is_free(x, y))
    }

    /// The mean of the inner space's outward normals at the nine points (where it knows one).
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
}
