//! `basepose.Contact`, `basepose.PosedShape` and `basepose.SampledPairs`: what the collision
//! queries answer, and the shapes a 3-D viewer or a plot draws.

use std::sync::Arc;

use basepose::{ConvexHull, PairContact, Partner, SampledPairs, Shape, ShapeKind};
use nalgebra::{Isometry3, Point3};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::convert::{matrix4_to_py, vector_to_py};

fn point(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

/// The signed distance of a pair at a configuration, in the world (map) frame: two links of the
/// robot, or a link and an obstacle of the scene; the minimum over their shapes.
///
/// ``point_b = point_a + distance * normal``: apart, the closest points and the unit normal from
/// a to b; overlapping (``distance < 0``), the deepest points and the direction in which moving
/// b by ``-distance`` separates them.
#[pyclass(frozen, module = "basepose", name = "Contact")]
#[derive(Debug)]
pub struct PyContact {
    a: String,
    b: String,
    pub inner: PairContact,
    /// The collision model the contact came from (its address), for `distance_gradient`.
    pub model: usize,
}

impl PyContact {
    pub fn new(
        inner: PairContact,
        model: &basepose::CollisionModel,
        scene: Option<&basepose::Scene>,
    ) -> Self {
        let (a, b) = inner.names(model, scene.map_or(&[], basepose::Scene::obstacles));
        PyContact {
            a: a.to_string(),
            b: b.to_string(),
            inner,
            model: model as *const _ as usize,
        }
    }
}

#[pymethods]
impl PyContact {
    /// The link of the robot (for two links, the one earlier in the URDF).
    #[getter]
    fn a(&self) -> &str {
        &self.a
    }

    /// The other link, or the obstacle's name.
    #[getter]
    fn b(&self) -> &str {
        &self.b
    }

    /// Whether ``b`` is an obstacle of the scene (else a link).
    #[getter]
    fn obstacle(&self) -> bool {
        matches!(self.inner.b, Partner::Obstacle(_))
    }

    /// The signed distance (m): the gap, or minus the depth of penetration.
    #[getter]
    fn distance(&self) -> f64 {
        self.inner.contact.distance
    }

    /// The witness point on ``a``, (3,), map frame.
    #[getter]
    fn point_a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, &point(&self.inner.contact.point_a))
    }

    /// The witness point on ``b``, (3,), map frame.
    #[getter]
    fn point_b<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, &point(&self.inner.contact.point_b))
    }

    /// The unit normal from ``a`` to ``b``, (3,).
    #[getter]
    fn normal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let n = self.inner.contact.normal;
        vector_to_py(py, &[n.x, n.y, n.z])
    }

    fn __repr__(&self) -> String {
        format!(
            "Contact(a={:?}, b={:?}, distance={:.6})",
            self.a, self.b, self.inner.contact.distance
        )
    }
}

/// A collision shape at a pose, read-only: a link's shape at a configuration
/// (``Robot.collision_shapes``) or an obstacle's part (``Scene.shapes``).
#[pyclass(frozen, module = "basepose", name = "PosedShape")]
#[derive(Debug)]
pub struct PyPosedShape {
    name: String,
    kind: &'static str,
    dimensions: Vec<f64>,
    pose: nalgebra::Matrix4<f64>,
    hull: Option<Arc<ConvexHull>>,
}

impl PyPosedShape {
    pub fn new(name: &str, shape: &Shape, pose: &Isometry3<f64>) -> Self {
        let (dimensions, hull) = match shape.kind() {
            ShapeKind::Box { size } => (size.to_vec(), None),
            ShapeKind::Cylinder { radius, length } => (vec![*radius, *length], None),
            ShapeKind::Sphere { radius } => (vec![*radius], None),
            ShapeKind::Capsule { radius, length } => (vec![*radius, *length], None),
            ShapeKind::ConvexMesh { hull } => (Vec::new(), Some(Arc::clone(hull))),
        };
        PyPosedShape {
            name: name.to_string(),
            kind: shape.type_name(),
            dimensions,
            pose: pose.to_homogeneous(),
            hull,
        }
    }
}

#[pymethods]
impl PyPosedShape {
    /// The link or obstacle the shape belongs to.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// ``"box"``, ``"cylinder"``, ``"sphere"``, ``"capsule"`` or ``"mesh"`` (a mesh's convex
    /// hull).
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind
    }

    /// The sizes (m): box ``(x, y, z)`` full sides, cylinder and capsule ``(radius, length)``
    /// (a capsule's length is its cylindrical part; both along the shape's z), sphere
    /// ``(radius,)``, mesh ``()`` (see ``vertices``).
    #[getter]
    fn dimensions(&self) -> Vec<f64> {
        self.dimensions.clone()
    }

    /// The shape's frame in the map frame, (4, 4).
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix4_to_py(py, &self.pose)
    }

    /// A mesh's convex hull vertices in the shape's frame, (N, 3); None for a primitive.
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        let hull = self.hull.as_ref()?;
        let v = hull.vertices();
        Some(Array2::from_shape_fn((v.len(), 3), |(i, j)| v[i][j]).into_pyarray(py))
    }

    /// The hull's triangles as rows of indices into ``vertices``, (M, 3); None for a primitive.
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<i64>>> {
        let hull = self.hull.as_ref()?;
        let t = hull.triangles();
        Some(Array2::from_shape_fn((t.len(), 3), |(i, j)| i64::from(t[i][j])).into_pyarray(py))
    }

    /// The mesh file the hull was made from; None for a primitive.
    #[getter]
    fn mesh_path(&self) -> Option<String> {
        self.hull.as_ref().map(|h| h.source().display().to_string())
    }

    fn __repr__(&self) -> String {
        format!(
            "PosedShape(name={:?}, kind={:?}, dimensions={:?})",
            self.name, self.kind, self.dimensions
        )
    }
}

/// The pairs of links found always and never in collision over random configurations of the
/// whole tree (``Robot.sample_collision_pairs``), as MoveIt's setup assistant finds them.
#[pyclass(frozen, module = "basepose", name = "SampledPairs")]
#[derive(Debug)]
pub struct PySampledPairs {
    pub inner: SampledPairs,
}

fn pairs(list: &[[String; 2]]) -> Vec<(String, String)> {
    list.iter().map(|[a, b]| (a.clone(), b.clone())).collect()
}

#[pymethods]
impl PySampledPairs {
    /// How many configurations were drawn.
    #[getter]
    fn samples(&self) -> usize {
        self.inner.samples
    }

    /// How many pairs were tested (neither rigidly connected nor adjacent).
    #[getter]
    fn tested(&self) -> usize {
        self.inner.tested
    }

    /// Pairs in collision in every sample.
    #[getter]
    fn always(&self) -> Vec<(String, String)> {
        pairs(&self.inner.always)
    }

    /// Pairs in collision in no sample.
    #[getter]
    fn never(&self) -> Vec<(String, String)> {
        pairs(&self.inner.never)
    }

    /// Pairs in collision with the joints at the positions the robot was loaded with (the
    /// chain's at 0 clamped into their limits), for information.
    #[getter]
    fn default(&self) -> Vec<(String, String)> {
        pairs(&self.inner.default)
    }

    /// Every tested pair with the number of samples it was in collision in: for other
    /// thresholds, such as MoveIt's "always" of 95% of the samples.
    #[getter]
    fn counts(&self) -> Vec<((String, String), usize)> {
        self.inner
            .counts
            .iter()
            .map(|([a, b], c)| ((a.clone(), b.clone()), *c))
            .collect()
    }

    /// ``always + never``: what to pass to ``Robot.with_disabled_collisions``.
    #[getter]
    fn disabled(&self) -> Vec<(String, String)> {
        pairs(&self.inner.disabled())
    }

    fn __repr__(&self) -> String {
        format!(
            "SampledPairs(samples={}, tested={}, always={}, never={})",
            self.inner.samples,
            self.inner.tested,
            self.inner.always.len(),
            self.inner.never.len()
        )
    }
}
