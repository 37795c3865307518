//! Signed distances between posed shapes, with witness points and a normal.
//!
//! Both functions go through the collision model's narrow phase: parry's GJK when the shapes are
//! apart (the closest points), an EPA when they overlap (the penetration depth and the points of
//! deepest penetration). [`contact_within`], the one a solver calls per pair and iteration, first
//! compares the shapes' bounding boxes and returns `None` without any parry query when they are
//! farther apart than the given distance; it allocates nothing unless the shapes overlap (EPA's
//! working lists).

use nalgebra::{Isometry3, Point3, Unit, Vector3};

use super::pose::check_pose;
use super::shape::Shape;
use crate::error::{Error, Result};

/// The signed distance between two shapes and where it is attained, in the world frame.
///
/// `point_b = point_a + distance * normal` (up to rounding): when the shapes are apart the
/// points are the closest pair and the normal points from a to b; when they overlap the distance
/// is minus the penetration depth, the points are the deepest points of each shape inside the
/// other, and moving b by `-distance` along the normal separates them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Positive: the gap between the shapes; zero: touching; negative: minus the depth of
    /// penetration.
    pub distance: f64,
    /// The witness point on the surface of shape a.
    pub point_a: Point3<f64>,
    /// The witness point on the surface of shape b.
    pub point_b: Point3<f64>,
    /// The unit direction from a to b (a's outward normal at `point_a`).
    pub normal: Unit<Vector3<f64>>,
}

/// The signed distance between shape `a` at `pose_a` and shape `b` at `pose_b`, however far
/// apart they are.
///
/// ```
/// use basepose::{signed_distance, Shape};
/// use nalgebra::Isometry3;
///
/// let ball = Shape::sphere(0.5)?;
/// let table = Shape::cuboid([1.0, 1.0, 0.1])?;
/// let above = signed_distance(&ball, &Isometry3::translation(0.0, 0.0, 1.0), &table, &Isometry3::identity())?;
/// assert!((above.distance - 0.45).abs() < 1e-9); // 1.0 - 0.5 - 0.05
/// assert!((above.normal.z + 1.0).abs() < 1e-9); // from the ball down to the table
/// let sunk = signed_distance(&ball, &Isometry3::translation(0.0, 0.0, 0.3), &table, &Isometry3::identity())?;
/// assert!((sunk.distance + 0.25).abs() < 1e-9); // 0.25 m deep
/// # Ok::<(), basepose::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidPose`] for a pose with NaN, infinity or an unnormalised rotation;
/// [`Error::GeometryQuery`] if parry fails on the pair (it has an algorithm for every pair of
/// [`Shape`]s; EPA can fail on numerically degenerate overlaps).
pub fn signed_distance(
    a: &Shape,
    pose_a: &Isometry3<f64>,
    b: &Shape,
    pose_b: &Isometry3<f64>,
) -> Result<Contact> {
    check_pose("pose_a", pose_a)?;
    check_pose("pose_b", pose_b)?;
    // No two points of the shapes are farther apart than the diagonal of the box around both.
    let reach = a.aabb(pose_a).merged(&b.aabb(pose_b)).extents().norm() * 2.0 + 1.0;
    query_contact(a, pose_a, b, pose_b, reach)?.ok_or_else(|| failed(a, b, "GJK found no closest points"))
}

/// The signed distance between the shapes if it is at most `max_distance`, else `None`.
///
/// This is the query for a solver: a pair whose bounding boxes are farther apart than
/// `max_distance` is answered from the boxes alone.
///
/// ```
/// use basepose::{contact_within, Shape};
/// use nalgebra::Isometry3;
///
/// let a = Shape::sphere(0.1)?;
/// let b = Shape::capsule(0.05, 0.4)?;
/// let far = Isometry3::translation(2.0, 0.0, 0.0);
/// assert!(contact_within(&a, &Isometry3::identity(), &b, &far, 0.5)?.is_none());
/// let near = Isometry3::translation(0.4, 0.0, 0.0);
/// let contact = contact_within(&a, &Isometry3::identity(), &b, &near, 0.5)?.unwrap();
/// assert!((contact.distance - 0.25).abs() < 1e-9);
/// # Ok::<(), basepose::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidValue`] when `max_distance` is negative or not finite, and the errors of
/// [`signed_distance`].
pub fn contact_within(
    a: &Shape,
    pose_a: &Isometry3<f64>,
    b: &Shape,
    pose_b: &Isometry3<f64>,
    max_distance: f64,
) -> Result<Option<Contact>> {
    if !(max_distance.is_finite() && max_distance >= 0.0) {
        return Err(Error::InvalidValue {
            what: "max_distance".to_string(),
            value: max_distance,
            requirement: "must be finite and >= 0".to_string(),
        });
    }
    check_pose("pose_a", pose_a)?;
    check_pose("pose_b", pose_b)?;
    if a.aabb(pose_a).distance(&b.aabb(pose_b)) > max_distance {
        return Ok(None);
    }
    Ok(query_contact(a, pose_a, b, pose_b, max_distance)?.filter(|c| c.distance <= max_distance))
}

/// The contact within `prediction` by the collision model's narrow phase (parry's GJK, and an
/// EPA that runs until its bounds meet: parry's own stops early on parallel faces).
fn query_contact(
    a: &Shape,
    pose_a: &Isometry3<f64>,
    b: &Shape,
    pose_b: &Isometry3<f64>,
    prediction: f64,
) -> Result<Option<Contact>> {
    let mut toward = parry3d_f64::math::Vector::ZERO;
    super::narrow::Narrow::default().contact(
        a,
        &a.parry_pose(pose_a),
        b,
        &b.parry_pose(pose_b),
        prediction,
        super::narrow::Start::along(&mut toward),
    )
}

fn failed(a: &Shape, b: &Shape, message: &'static str) -> Error {
    Error::GeometryQuery {
        query: "contact",
        a: a.type_name(),
        b: b.type_name(),
        message,
    }
}
