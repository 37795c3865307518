//! A mobile base's outline on the floor, a 2D polygon or circle, reduced to the one number the
//! costmap needs: the radius of the circle about the base centre that circumscribes it (paper
//! section II-E).
//!
//! The costmap only ever checks the base *centre*; inflating the obstacles by that radius makes a
//! free centre mean a collision-free base, whatever its heading.

use parry2d_f64::math::Vector;
use parry2d_f64::shape::ConvexPolygon;

use crate::error::{Error, Result};

/// The outline of the mobile base in the base frame (x forward, y left, metres).
///
/// ```
/// use basepose::Footprint;
///
/// let square = Footprint::polygon(&[[0.3, 0.3], [-0.3, 0.3], [-0.3, -0.3], [0.3, -0.3]])?;
/// assert!((square.circumscribed_radius() - 0.3 * 2f64.sqrt()).abs() < 1e-12);
/// assert_eq!(Footprint::circle(0.25)?.circumscribed_radius(), 0.25);
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum Footprint {
    /// A polygon; `hull` is the convex hull of the given points, counter-clockwise.
    Polygon {
        /// The points as given.
        points: Vec<[f64; 2]>,
        /// Their convex hull (what the circumscribed radius is computed from).
        hull: Vec<[f64; 2]>,
    },
    /// A circle about the base centre.
    Circle {
        /// Its radius in metres.
        radius: f64,
    },
}

impl Footprint {
    /// A polygon footprint from at least 3 finite points that are not all collinear. The points
    /// need not be convex or ordered: only their convex hull matters for the circumscribed circle.
    pub fn polygon(points: &[[f64; 2]]) -> Result<Self> {
        if points.len() < 3 {
            return Err(Error::FootprintTooFewPoints { count: points.len() });
        }
        if let Some(index) = points
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(Error::NonFiniteFootprintPoint {
                index,
                point: points[index],
            });
        }
        let vectors: Vec<Vector> = points.iter().map(|p| Vector::new(p[0], p[1])).collect();
        let hull = ConvexPolygon::from_convex_hull(&vectors).ok_or_else(|| Error::DegenerateFootprint {
            points: points.to_vec(),
        })?;
        Ok(Footprint::Polygon {
            points: points.to_vec(),
            hull: hull.points().iter().map(|v| [v.x, v.y]).collect(),
        })
    }

    /// The outline as a counter-clockwise convex polygon: the hull of a polygon, the circumscribed
    /// 24-gon of a circle.
    pub fn outline(&self) -> Vec<[f64; 2]> {
        match self {
            Footprint::Polygon { hull, .. } => hull.clone(),
            Footprint::Circle { radius } => {
                let r = radius / (std::f64::consts::PI / ROUND_SIDES as f64).cos();
                (0..ROUND_SIDES)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / ROUND_SIDES as f64;
                        [r * a.cos(), r * a.sin()]
                    })
                    .collect()
            }
        }
    }

    /// A circular footprint about the base centre; the radius must be positive and finite.
    pub fn circle(radius: f64) -> Result<Self> {
        crate::check::positive("footprint radius", radius)?;
        Ok(Footprint::Circle { radius })
    }

    /// The largest distance from the base centre (0, 0) to the footprint: the radius by which the
    /// costmap's obstacles are inflated.
    ///
    /// For a polygon this is its farthest vertex (the farthest point of a convex set from any
    /// point is a vertex), which is also correct when the centre lies outside the polygon.
    pub fn circumscribed_radius(&self) -> f64 {
        match self {
            Footprint::Polygon { hull, .. } => hull.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max),
            Footprint::Circle { radius } => *radius,
        }
    }
}

/// Sides of the polygons that stand in for round shapes: a circle's [`Footprint::outline`] and
/// the round collision shapes of [`Robot::base_footprint`](crate::Robot::base_footprint).
pub(crate) const ROUND_SIDES: usize = 24;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_radius_is_the_farthest_hull_vertex() {
        // A non-convex, unordered outline with an off-centre base: the farthest vertex is (1, -2).
        let points = [[0.0, 0.0], [1.0, -2.0], [0.2, 0.1], [-0.5, 0.5], [0.5, 0.5]];
        let footprint = Footprint::polygon(&points).unwrap();
        assert!((footprint.circumscribed_radius() - 5f64.sqrt()).abs() < 1e-12);
        let Footprint::Polygon { hull, .. } = &footprint else {
            panic!("a polygon")
        };
        assert_eq!(
            hull.len(),
            3,
            "(0, 0) and (0.2, 0.1) are inside the triangle: {hull:?}"
        );
    }

    #[test]
    fn bad_footprints_name_the_value() {
        let err = Footprint::polygon(&[[0.0, 0.0], [1.0, 0.0]]).unwrap_err();
        assert!(matches!(err, Error::FootprintTooFewPoints { count: 2 }));
        let err = Footprint::polygon(&[[0.0, 0.0], [1.0, f64::NAN], [0.0, 1.0]]).unwrap_err();
        assert!(matches!(err, Error::NonFiniteFootprintPoint { index: 1, .. }));
        let err = Footprint::polygon(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]).unwrap_err();
        assert!(matches!(err, Error::DegenerateFootprint { .. }));
        for radius in [0.0, -1.0, f64::INFINITY, f64::NAN] {
            assert!(matches!(
                Footprint::circle(radius),
                Err(Error::InvalidValue { .. })
            ));
        }
    }
}
