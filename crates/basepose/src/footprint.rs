//! The robot's footprint, reduced to the one number the costmap needs: the radius of the circle
//! about the base centre that circumscribes it (paper section II-E).
//!
//! The costmap only ever checks the base *centre*; inflating the obstacles by that radius makes a
//! free centre mean a collision-free base, whatever its heading.

use parry2d_f64::math::Vector;
use parry2d_f64::shape::ConvexPolygon;

use nalgebra::{Isometry3, Point3, Vector3};

use crate::error::{Error, Result};
use crate::geometry::ShapeKind;
use crate::robot::Robot;
use crate::urdf::BaseGeometry;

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

/// Sides of the polygons that stand in for round shapes in [`Robot::base_footprint`].
const ROUND_SIDES: usize = 24;

impl Robot {
    /// The base's footprint on the ground: the convex hull of the floor projection of its
    /// collision shapes (those of the links that do not move relative to the base during a
    /// solve, [`crate::CollisionModel::base_links`]; without a collision model, the primitives of
    /// the root link and the links fixed to it), meshes by their convex hulls, round shapes by
    /// circumscribed 24-gons, so that the footprint never undercuts them. Inflating a costmap by its circumscribed radius makes a free base centre mean a
    /// collision-free base at any heading.
    ///
    /// # Errors
    /// As [`Robot::base_footprint_below`] with no height limit.
    pub fn base_footprint(&self) -> Result<Footprint> {
        self.base_footprint_below(None)
    }

    /// [`Robot::base_footprint`] of the part of the base below `max_height` (metres above the
    /// root link's frame, which is on the floor for a mobile base): each shape is cut at that
    /// height before it is projected.
    ///
    /// ```
    /// use basepose::RobotBuilder;
    /// let urdf = r#"<robot name="r">
    ///   <link name="base">
    ///     <collision><origin xyz="0 0 0.1"/><geometry><box size="0.6 0.4 0.2"/></geometry></collision>
    ///     <collision><origin xyz="0 0 1.0"/><geometry><box size="1.0 0.1 0.1"/></geometry></collision>
    ///   </link>
    ///   <link name="tip"/>
    ///   <joint name="j" type="prismatic"><parent link="base"/><child link="tip"/><axis xyz="0 0 1"/>
    ///     <limit lower="0" upper="1" effort="1" velocity="1"/></joint>
    /// </robot>"#;
    /// let robot = RobotBuilder::from_str(urdf, "tip").build()?;
    /// assert!((robot.base_footprint()?.circumscribed_radius() - 0.5f64.hypot(0.05)).abs() < 1e-12);
    /// let low = robot.base_footprint_below(Some(0.5))?; // the bar at 1 m is above the cut
    /// assert!((low.circumscribed_radius() - 0.3f64.hypot(0.2)).abs() < 1e-12);
    /// # Ok::<(), basepose::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::NoBaseGeometry`] when the base has no collision shape (below `max_height`);
    /// [`Error::BaseMeshesNotRead`] when it has meshes but the robot has no collision model to
    /// read them from; [`Error::InvalidValue`] for a `max_height` that is NaN.
    pub fn base_footprint_below(&self, max_height: Option<f64>) -> Result<Footprint> {
        if let Some(h) = max_height {
            if h.is_nan() {
                return Err(Error::invalid(
                    "max_height",
                    h,
                    "must be a height in metres, or None",
                ));
            }
        }
        let clouds: Vec<Vec<Vector3<f64>>> = match self.collision_model() {
            Some(model) => model
                .base_links()
                .into_iter()
                .flat_map(|l| model.links()[l].shapes())
                .map(|s| {
                    let shape = &model.shapes()[s];
                    let link = &model.links()[shape.link()];
                    let pose = link.placement().offset.to_isometry() * shape.origin();
                    shape_points(shape.shape().kind(), &pose)
                })
                .collect(),
            None if !self.base_meshes().is_empty() => {
                return Err(Error::BaseMeshesNotRead {
                    link: self.root_link().to_string(),
                    meshes: self.base_meshes().to_vec(),
                })
            }
            None => self
                .base_shapes()
                .iter()
                .map(|b| shape_points(&base_kind(&b.geometry), &b.pose))
                .collect(),
        };
        let points: Vec<[f64; 2]> = clouds
            .iter()
            .flat_map(|cloud| cut_below(cloud, max_height.unwrap_or(f64::INFINITY)))
            .map(|p| [p.x, p.y])
            .collect();
        if points.is_empty() {
            return Err(Error::NoBaseGeometry {
                link: self.root_link().to_string(),
                max_height,
            });
        }
        Footprint::polygon(&points)
    }
}

fn base_kind(geometry: &BaseGeometry) -> ShapeKind {
    match *geometry {
        BaseGeometry::Box(size) => ShapeKind::Box { size },
        BaseGeometry::Cylinder { radius, length } => ShapeKind::Cylinder { radius, length },
        BaseGeometry::Capsule { radius, length } => ShapeKind::Capsule { radius, length },
        BaseGeometry::Sphere { radius } => ShapeKind::Sphere { radius },
    }
}

/// Points in the parent frame whose convex hull contains the shape at `pose`: a box's corners,
/// circumscribed 24-gons at a cylinder's ends, the cylinder around a sphere or capsule, a mesh
/// hull's vertices.
fn shape_points(kind: &ShapeKind, pose: &Isometry3<f64>) -> Vec<Vector3<f64>> {
    let prism = |radius: f64, half: f64| -> Vec<Point3<f64>> {
        let r = radius / (std::f64::consts::PI / ROUND_SIDES as f64).cos();
        (0..2 * ROUND_SIDES)
            .map(|k| {
                let a = std::f64::consts::TAU * (k % ROUND_SIDES) as f64 / ROUND_SIDES as f64;
                let z = if k < ROUND_SIDES { -half } else { half };
                Point3::new(r * a.cos(), r * a.sin(), z)
            })
            .collect()
    };
    let local: Vec<Point3<f64>> = match kind {
        ShapeKind::Box { size } => (0..8)
            .map(|k| {
                Point3::new(
                    if k & 1 == 0 { -size[0] } else { size[0] },
                    if k & 2 == 0 { -size[1] } else { size[1] },
                    if k & 4 == 0 { -size[2] } else { size[2] },
                ) * 0.5
            })
            .collect(),
        ShapeKind::Cylinder { radius, length } => prism(*radius, length / 2.0),
        ShapeKind::Sphere { radius } => prism(*radius, *radius),
        ShapeKind::Capsule { radius, length } => prism(*radius, length / 2.0 + radius),
        ShapeKind::ConvexMesh { hull } => hull.vertices().to_vec(),
    };
    local.iter().map(|p| (pose * p).coords).collect()
}

/// The points of the convex hull of `points` cut at `z = height` that span the cut hull: the
/// points below the cut and, for every pair on either side of it, where their segment crosses it
/// (every edge of the hull is such a segment, so the cut hull's vertices are among them).
fn cut_below(points: &[Vector3<f64>], height: f64) -> Vec<Vector3<f64>> {
    let (below, above): (Vec<&Vector3<f64>>, Vec<&Vector3<f64>>) = points.iter().partition(|p| p.z <= height);
    let mut cut: Vec<Vector3<f64>> = below.iter().map(|p| **p).collect();
    if below.is_empty() || above.is_empty() {
        return cut;
    }
    for a in &below {
        for b in &above {
            let t = (height - a.z) / (b.z - a.z);
            cut.push(*a + (*b - *a) * t);
        }
    }
    cut
}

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
