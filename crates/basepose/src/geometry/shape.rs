//! Collision shapes (the URDF primitives and convex meshes) and their bounding boxes.

use std::path::Path;
use std::sync::Arc;

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::{Pose, Rot3};
use parry3d_f64::shape::SharedShape;

use super::hull::{convex_hull, ConvexHull};
use super::pose::to_parry;
use super::support::HullSupport;
use crate::error::{Error, Result};

/// The largest size (side, radius, length) a shape may have, in metres: beyond it the products
/// the queries form stop being accurate long before they overflow.
pub const MAX_SHAPE_SIZE: f64 = 1e6;

/// An axis-aligned box: `min <= max` component-wise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// The lowest corner.
    pub min: Point3<f64>,
    /// The highest corner.
    pub max: Point3<f64>,
}

impl Aabb {
    /// The box between two corners (taken component-wise, so their order does not matter).
    pub fn new(a: Point3<f64>, b: Point3<f64>) -> Self {
        Aabb {
            min: a.inf(&b),
            max: a.sup(&b),
        }
    }

    /// The smallest box around the points, `None` for none.
    pub fn around(points: impl IntoIterator<Item = Point3<f64>>) -> Option<Self> {
        let mut points = points.into_iter();
        let first = points.next()?;
        Some(points.fold(Aabb::new(first, first), |b, p| Aabb {
            min: b.min.inf(&p),
            max: b.max.sup(&p),
        }))
    }

    /// The smallest box around both.
    pub fn merged(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: self.min.inf(&other.min),
            max: self.max.sup(&other.max),
        }
    }

    /// The box grown by `margin` on every side.
    pub fn loosened(&self, margin: f64) -> Aabb {
        let m = Vector3::repeat(margin);
        Aabb {
            min: self.min - m,
            max: self.max + m,
        }
    }

    /// The full side lengths.
    pub fn extents(&self) -> Vector3<f64> {
        self.max - self.min
    }

    /// The shortest distance between a point of one box and a point of the other (0 when they
    /// overlap): a lower bound on the distance between any shapes they enclose.
    pub fn distance(&self, other: &Aabb) -> f64 {
        let gap = (other.min - self.max)
            .sup(&(self.min - other.max))
            .sup(&Vector3::zeros());
        gap.norm()
    }
}

/// What a [`Shape`] is, with its sizes in metres. Primitives are centred on their frame's
/// origin; cylinders and capsules run along their local z, as in URDF.
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeKind {
    /// A box with these full side lengths along x, y, z.
    Box {
        /// Full side lengths.
        size: [f64; 3],
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Full length along z.
        length: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A capsule along z: the points within `radius` of the segment from `z = -length / 2` to
    /// `z = length / 2` (`length` is the cylindrical part, as in URDF).
    Capsule {
        /// Radius.
        radius: f64,
        /// Length of the cylindrical part (the segment between the cap centres).
        length: f64,
    },
    /// The convex hull of a mesh, in the mesh file's frame.
    ConvexMesh {
        /// The hull, shared with every shape made from the same file and scale.
        hull: Arc<ConvexHull>,
    },
}

/// A collision shape, validated, with the parry shape that queries it.
///
/// ```
/// use basepose::Shape;
/// use nalgebra::{Isometry3, Vector3};
///
/// let can = Shape::cylinder(0.04, 0.12)?; // radius, length along z
/// let lying = Isometry3::new(Vector3::new(1.0, 0.0, 0.04), Vector3::new(0.0, std::f64::consts::FRAC_PI_2, 0.0));
/// let aabb = can.aabb(&lying); // now along x
/// assert!((aabb.extents() - Vector3::new(0.12, 0.08, 0.08)).norm() < 1e-12);
/// assert!(Shape::sphere(-1.0).is_err());
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Clone)]
pub struct Shape {
    kind: ShapeKind,
    parry: SharedShape,
    /// A hull's support function (hill climbing from a cube map; it holds no state between
    /// calls, so shapes shared between threads answer alike).
    support: Option<Box<HullSupport>>,
}

impl std::fmt::Debug for Shape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("Shape").field(&self.kind).finish()
    }
}

impl PartialEq for Shape {
    fn eq(&self, other: &Self) -> bool {
        self.kind == other.kind
    }
}

/// Checks that a size is finite, positive (or zero where allowed) and at most [`MAX_SHAPE_SIZE`].
fn check_size(what: &str, value: f64, zero_allowed: bool) -> Result<()> {
    let positive = value > 0.0 || (zero_allowed && value == 0.0);
    if positive && value <= MAX_SHAPE_SIZE {
        return Ok(());
    }
    Err(Error::InvalidValue {
        what: what.to_string(),
        value,
        requirement: format!(
            "must be finite, {} and at most {MAX_SHAPE_SIZE:e} m",
            if zero_allowed { ">= 0" } else { "> 0" }
        ),
    })
}

impl Shape {
    /// A box with full side lengths `size` (x, y, z), each finite and positive.
    ///
    /// # Errors
    /// [`Error::InvalidValue`] naming the side.
    pub fn cuboid(size: [f64; 3]) -> Result<Self> {
        for (axis, value) in ["x", "y", "z"].iter().zip(size) {
            check_size(&format!("box size {axis}"), value, false)?;
        }
        let half = size.map(|s| s / 2.0);
        Ok(Shape {
            kind: ShapeKind::Box { size },
            parry: SharedShape::cuboid(half[0], half[1], half[2]),
            support: None,
        })
    }

    /// A cylinder along z of full length `length`.
    ///
    /// # Errors
    /// [`Error::InvalidValue`] when the radius or length is not finite and positive.
    pub fn cylinder(radius: f64, length: f64) -> Result<Self> {
        check_size("cylinder radius", radius, false)?;
        check_size("cylinder length", length, false)?;
        Ok(Shape {
            kind: ShapeKind::Cylinder { radius, length },
            support: None,
            // parry's cylinder runs along its y axis; `parry_pose` turns it onto z.
            parry: SharedShape::cylinder(length / 2.0, radius),
        })
    }

    /// A sphere.
    ///
    /// # Errors
    /// [`Error::InvalidValue`] when the radius is not finite and positive.
    pub fn sphere(radius: f64) -> Result<Self> {
        check_size("sphere radius", radius, false)?;
        Ok(Shape {
            kind: ShapeKind::Sphere { radius },
            parry: SharedShape::ball(radius),
            support: None,
        })
    }

    /// A capsule along z: radius `radius` around a segment of `length` (0 makes a sphere).
    ///
    /// # Errors
    /// [`Error::InvalidValue`] when the radius is not finite and positive or the length is
    /// negative or not finite.
    pub fn capsule(radius: f64, length: f64) -> Result<Self> {
        check_size("capsule radius", radius, false)?;
        check_size("capsule length", length, true)?;
        Ok(Shape {
            kind: ShapeKind::Capsule { radius, length },
            parry: SharedShape::capsule_z(length / 2.0, radius),
            support: None,
        })
    }

    /// The shape of a convex hull.
    pub fn convex_mesh(hull: Arc<ConvexHull>) -> Self {
        let points: Vec<parry3d_f64::math::Vector> = hull
            .vertices()
            .iter()
            .map(|p| parry3d_f64::math::Vector::new(p.x, p.y, p.z))
            .collect();
        Shape {
            parry: hull.parry_shape().clone(),
            support: Some(Box::new(HullSupport::new(&points, hull.triangles()))),
            kind: ShapeKind::ConvexMesh { hull },
        }
    }

    /// The convex hull of the mesh file at `path`, scaled by `scale`, from the hull cache
    /// ([`crate::convex_hull`]).
    ///
    /// # Errors
    /// Those of [`crate::convex_hull`].
    pub fn mesh_file(path: impl AsRef<Path>, scale: [f64; 3]) -> Result<Self> {
        Ok(Self::convex_mesh(convex_hull(path, scale)?))
    }

    /// What the shape is, with its sizes.
    pub fn kind(&self) -> &ShapeKind {
        &self.kind
    }

    /// `box`, `cylinder`, `sphere`, `capsule` or `mesh`.
    pub fn type_name(&self) -> &'static str {
        match self.kind {
            ShapeKind::Box { .. } => "box",
            ShapeKind::Cylinder { .. } => "cylinder",
            ShapeKind::Sphere { .. } => "sphere",
            ShapeKind::Capsule { .. } => "capsule",
            ShapeKind::ConvexMesh { .. } => "mesh",
        }
    }

    /// The parry shape. It is the shape in its own frame except for a cylinder, which parry
    /// builds along its y axis: pose it with [`Shape::parry_pose`], never with the pose alone.
    pub fn parry_shape(&self) -> &SharedShape {
        &self.parry
    }

    /// The parry pose of [`Shape::parry_shape`] for this shape at `pose`: `pose` itself, turned
    /// by +90 degrees about x for a cylinder (taking parry's y axis onto the URDF's z).
    pub fn parry_pose(&self, pose: &Isometry3<f64>) -> Pose {
        let pose = to_parry(pose);
        match self.kind {
            ShapeKind::Cylinder { .. } => {
                pose * Pose::from_rotation(Rot3::from_rotation_x(std::f64::consts::FRAC_PI_2))
            }
            _ => pose,
        }
    }

    /// The support function of [`Shape::parry_shape`] (a hull's by hill climbing on its
    /// vertices, the others parry's).
    pub(crate) fn support_map(&self) -> Option<&dyn parry3d_f64::shape::SupportMap> {
        match &self.support {
            Some(support) => Some(support.as_ref()),
            None => self.parry.as_support_map(),
        }
    }

    /// The smallest axis-aligned box around the shape at `pose` (exact, not a bound on a bound:
    /// a rotated cylinder's box is computed from its axis, a mesh's from its hull vertices).
    pub fn aabb(&self, pose: &Isometry3<f64>) -> Aabb {
        let r = pose.rotation.to_rotation_matrix().into_inner();
        let centre = Point3::from(pose.translation.vector);
        let axis = r.column(2).into_owned();
        let half: Vector3<f64> = match &self.kind {
            ShapeKind::Box { size } => r.abs() * Vector3::new(size[0], size[1], size[2]) / 2.0,
            ShapeKind::Sphere { radius } => Vector3::repeat(*radius),
            ShapeKind::Cylinder { radius, length } => {
                axis.map(|a| length / 2.0 * a.abs() + radius * (1.0 - a * a).max(0.0).sqrt())
            }
            ShapeKind::Capsule { radius, length } => axis.map(|a| length / 2.0 * a.abs() + radius),
            ShapeKind::ConvexMesh { hull } => {
                return Aabb::around(hull.vertices().iter().map(|v| pose * v))
                    .unwrap_or_else(|| Aabb::new(centre, centre));
            }
        };
        Aabb {
            min: centre - half,
            max: centre + half,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_checked_by_name() {
        let err = Shape::cuboid([1.0, 0.0, 1.0]).unwrap_err();
        assert!(err.to_string().contains("box size y is 0"), "{err}");
        assert!(Shape::cuboid([1.0, 1.0, f64::NAN])
            .unwrap_err()
            .to_string()
            .contains("box size z"));
        assert!(Shape::cylinder(0.1, -1.0)
            .unwrap_err()
            .to_string()
            .contains("cylinder length"));
        assert!(Shape::cylinder(f64::INFINITY, 1.0)
            .unwrap_err()
            .to_string()
            .contains("cylinder radius"));
        assert!(Shape::sphere(2e6).unwrap_err().to_string().contains("at most"));
        assert!(Shape::capsule(0.1, 0.0).is_ok());
        assert!(Shape::capsule(0.1, -0.1)
            .unwrap_err()
            .to_string()
            .contains(">= 0"));
        assert!(Shape::capsule(0.0, 1.0).is_err());
    }

    #[test]
    fn boxes_are_exact_under_rotation() {
        let cube = Shape::cuboid([2.0, 2.0, 2.0]).unwrap();
        let turned = Isometry3::new(
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::z() * std::f64::consts::FRAC_PI_4,
        );
        let aabb = cube.aabb(&turned);
        let s = 2f64.sqrt();
        assert!((aabb.min - Point3::new(1.0 - s, -s, -1.0)).norm() < 1e-12);
        assert!((aabb.max - Point3::new(1.0 + s, s, 1.0)).norm() < 1e-12);
        let capsule = Shape::capsule(0.5, 2.0).unwrap().aabb(&Isometry3::identity());
        assert_eq!(capsule.extents(), Vector3::new(1.0, 1.0, 3.0));
    }

    #[test]
    fn the_parry_cylinder_lies_along_z() {
        let cylinder = Shape::cylinder(0.5, 4.0).unwrap();
        let pose = Isometry3::translation(0.0, 0.0, 10.0);
        let aabb = cylinder.parry_shape().compute_aabb(&cylinder.parry_pose(&pose));
        assert!(
            (aabb.mins.z - 8.0).abs() < 1e-9 && (aabb.maxs.z - 12.0).abs() < 1e-9,
            "{aabb:?}"
        );
        assert!((aabb.maxs.x - 0.5).abs() < 1e-9);
    }

    #[test]
    fn aabb_distance_is_the_gap() {
        let a = Aabb::new(Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 1.0, 1.0));
        let b = Aabb::new(Point3::new(4.0, 5.0, 0.5), Point3::new(6.0, 6.0, 0.7));
        assert_eq!(a.distance(&b), 5.0);
        assert_eq!(b.distance(&a), 5.0);
        assert_eq!(a.distance(&a.loosened(1.0)), 0.0);
        assert_eq!(a.merged(&b).max, Point3::new(6.0, 6.0, 1.0));
    }
}
