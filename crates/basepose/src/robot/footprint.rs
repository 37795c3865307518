//! The robot's base footprint: the floor projection of the collision shapes that move with the
//! base, as a [`Footprint`].

use nalgebra::{Isometry3, Point3, Vector3};

use super::Robot;
use crate::error::{Error, Result};
use crate::geometry::footprint::ROUND_SIDES;
use crate::geometry::{Footprint, ShapeKind};
use crate::urdf::BaseGeometry;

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
