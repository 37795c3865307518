//! Obstacles: named sets of shapes at poses in the map frame, what the robot's collision queries
//! check against. A [`Scene`](crate::Scene) holds them, reads them from files and writes them back.

use nalgebra::Isometry3;

use super::{Aabb, IntoPose, Shape, MAX_COORDINATE};
use crate::error::{Error, Num, Result};

/// One shape of an obstacle, at its pose in the map frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    pub(crate) shape: Shape,
    pub(crate) pose: Isometry3<f64>,
    /// The `package://` URI a mesh was named by, written back as it was.
    pub(crate) uri: Option<String>,
    /// What the file gave where the shape is a hull made of it (a cone, an inline mesh), so
    /// that it is written back as it was.
    pub(crate) given: Option<std::sync::Arc<Given>>,
}

/// A part's shape as a scene file gave it, where basepose holds a convex hull made from it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Given {
    /// A `cone` primitive: its height and base radius.
    Cone { height: f64, radius: f64 },
    /// A `shape_msgs/Mesh` written inline: its vertices and triangles.
    Mesh {
        vertices: Vec<[f64; 3]>,
        triangles: Vec<[u32; 3]>,
    },
}

impl Part {
    /// A part; the pose is checked (see [`IntoPose`]) and must lie within [`MAX_COORDINATE`] of
    /// the map's origin, as a mesh's vertices must (beyond it the distances the queries compute
    /// have lost their precision, and a costmap cannot reach it).
    ///
    /// # Errors
    /// [`Error::InvalidPose`] for a pose that is not a finite rigid transform;
    /// [`Error::InvalidValue`] for one farther than [`MAX_COORDINATE`] from the origin.
    pub fn new(shape: Shape, pose: impl IntoPose) -> Result<Self> {
        let pose = pose.into_pose()?;
        check_position(&pose)?;
        Ok(Part {
            shape,
            pose,
            uri: None,
            given: None,
        })
    }

    /// The shape.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// The shape's pose in the map frame.
    pub fn pose(&self) -> &Isometry3<f64> {
        &self.pose
    }

    /// The `package://` URI the part's mesh was named by, if it was.
    pub fn uri(&self) -> Option<&str> {
        self.uri.as_deref()
    }

    /// The part's bounding box in the map frame.
    pub fn aabb(&self) -> Aabb {
        self.shape.aabb(&self.pose)
    }
}

/// A named obstacle: one or more parts.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    pub(crate) name: String,
    pub(crate) parts: Vec<Part>,
}

impl Obstacle {
    /// The obstacle's name (the collision object's `id`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its parts (at least one).
    pub fn parts(&self) -> &[Part] {
        &self.parts
    }

    /// The box around all its parts in the map frame.
    pub fn aabb(&self) -> Aabb {
        let mut parts = self.parts.iter().map(Part::aabb);
        let first = parts
            .next()
            .unwrap_or_else(|| Aabb::new(Default::default(), Default::default()));
        parts.fold(first, |a, b| a.merged(&b))
    }
}

/// Refuses a pose whose origin lies farther than [`MAX_COORDINATE`] from the map's origin.
fn check_position(pose: &Isometry3<f64>) -> Result<()> {
    let t = &pose.translation.vector;
    // hypot does not overflow where the sum of squares would.
    let distance = t.x.hypot(t.y).hypot(t.z);
    if distance <= MAX_COORDINATE {
        return Ok(());
    }
    Err(Error::InvalidValue {
        what: format!(
            "the distance of its position [{}, {}, {}] from the origin",
            Num(t.x),
            Num(t.y),
            Num(t.z)
        ),
        value: distance,
        requirement: format!("must be at most {MAX_COORDINATE:e} m (express the scene in a local frame)"),
    })
}
