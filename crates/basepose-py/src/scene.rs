//! `basepose.Scene`: a thin wrapper over `basepose::Scene`, shared copy-on-write so that a query
//! can hold it without the GIL while Python keeps adding to its own copy.

use std::path::PathBuf;
use std::sync::Arc;

use basepose::{Scene, UriResolver};
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;

use crate::convert::{pose, repr, vector};
use crate::costmap::PyCostmap;
use crate::errors::{guarded, input_error};
use crate::load::folders;
use crate::shapes::PyPosedShape;

/// Named obstacles in the map frame: boxes, cylinders, spheres, capsules and meshes (their
/// convex hulls), for the robot's collision queries and the floor costmap.
///
/// Poses are (4, 4) rigid transforms in the map frame; cylinders and capsules run along their
/// pose's z. Files are YAML after ``moveit_msgs/CollisionObject`` (see ``Scene.from_file``).
/// Picklable (through its YAML text).
#[pyclass(module = "basepose", name = "Scene")]
#[derive(Debug, Clone)]
pub struct PyScene {
    pub inner: Arc<Scene>,
}

impl PyScene {
    /// `scene=` as Python gave it: a `Scene`, None, or an `InputError` naming what it got.
    pub fn argument(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Arc<Scene>>> {
        match value.filter(|v| !v.is_none()) {
            None => Ok(None),
            Some(v) => v
                .cast::<PyScene>()
                .map(|s| Some(Arc::clone(&s.borrow().inner)))
                .map_err(|_| input_error(format!("scene must be a basepose.Scene or None, got {}", repr(v)))),
        }
    }

    /// Runs `f` on the scene, copying it first only if a query still holds it (copy-on-write:
    /// the query keeps the old one); `f` changes nothing when it fails.
    fn add(&mut self, f: impl FnOnce(&mut Scene) -> basepose::Result<()>) -> PyResult<()> {
        let scene = Arc::make_mut(&mut self.inner);
        guarded(|| f(scene))
    }
}

fn obstacle_pose(value: &Bound<'_, PyAny>, name: &str) -> PyResult<nalgebra::Isometry3<f64>> {
    Ok(pose(value, &format!("the pose of obstacle {name:?}"))?.to_isometry())
}

fn resolver(package_dirs: Option<&Bound<'_, PyAny>>) -> PyResult<UriResolver> {
    Ok(UriResolver::new().with_package_dirs(folders(package_dirs, "package_dirs")?))
}

#[pymethods]
impl PyScene {
    /// An empty scene whose poses are in the frame ``frame_id``.
    #[new]
    #[pyo3(signature = (frame_id = "map"))]
    fn new(frame_id: &str) -> Self {
        let mut scene = Scene::new();
        scene.set_frame_id(frame_id);
        PyScene {
            inner: Arc::new(scene),
        }
    }

    /// Adds a box of full side lengths ``size`` (x, y, z; m) centred at ``pose``.
    ///
    /// Raises:
    ///     InputError: A name already taken, a size that is not positive and finite, or a pose
    ///         that is not a finite rigid transform within 1e6 m of the origin (the message names
    ///         the obstacle).
    fn add_box(&mut self, name: &str, size: &Bound<'_, PyAny>, pose: &Bound<'_, PyAny>) -> PyResult<()> {
        let size = vector(size, "size", 3)?;
        let pose = obstacle_pose(pose, name)?;
        self.add(|s| s.add_box(name, [size[0], size[1], size[2]], pose))
    }

    /// Adds a cylinder of ``radius`` and full ``length`` (m) along its pose's z axis.
    ///
    /// Raises:
    ///     InputError: As ``add_box``.
    fn add_cylinder(
        &mut self,
        name: &str,
        radius: f64,
        length: f64,
        pose: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let pose = obstacle_pose(pose, name)?;
        self.add(|s| s.add_cylinder(name, radius, length, pose))
    }

    /// Adds a sphere of ``radius`` (m) centred at ``pose``.
    ///
    /// Raises:
    ///     InputError: As ``add_box``.
    fn add_sphere(&mut self, name: &str, radius: f64, pose: &Bound<'_, PyAny>) -> PyResult<()> {
        let pose = obstacle_pose(pose, name)?;
        self.add(|s| s.add_sphere(name, radius, pose))
    }

    /// Adds a capsule of ``radius`` around a segment of ``length`` (m, its cylindrical part)
    /// along its pose's z axis.
    ///
    /// Raises:
    ///     InputError: As ``add_box``.
    fn add_capsule(&mut self, name: &str, radius: f64, length: f64, pose: &Bound<'_, PyAny>) -> PyResult<()> {
        let pose = obstacle_pose(pose, name)?;
        self.add(|s| s.add_capsule(name, radius, length, pose))
    }

    /// Adds the convex hull of the mesh file at ``path`` (STL, COLLADA or OBJ, at most 64 MiB)
    /// scaled by ``scale``, its frame at ``pose``. A mesh of more than 2,048 distinct vertices is
    /// hulled from its support points in 1,024 directions: exactly when few vertices lie outside
    /// their hull, else that hull enlarged just enough to enclose every vertex (by 0.4 % of its
    /// size at most on round shapes).
    ///
    /// Raises:
    ///     FileReadError: The file is missing, unreadable, or larger than 64 MiB (the message
    ///         gives its size).
    ///     InputError: A malformed or degenerate mesh, a bad scale or pose, or a name already
    ///         taken (the message names the obstacle and the file).
    #[pyo3(signature = (name, path, pose, scale = None), text_signature = "(self, name, path, pose, scale=(1.0, 1.0, 1.0))")]
    fn add_mesh(
        &mut self,
        py: Python<'_>,
        name: &str,
        path: PathBuf,
        pose: &Bound<'_, PyAny>,
        scale: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let scale = match scale {
            Some(s) => {
                let s = vector(s, "scale", 3)?;
                [s[0], s[1], s[2]]
            }
            None => [1.0; 3],
        };
        let pose = obstacle_pose(pose, name)?;
        let scene = Arc::make_mut(&mut self.inner);
        py.detach(|| guarded(|| scene.add_mesh(name, &path, pose, scale)))
    }

    /// Removes the obstacle ``name``; returns whether there was one.
    fn remove(&mut self, name: &str) -> bool {
        if self.inner.get(name).is_none() {
            return false;
        }
        Arc::make_mut(&mut self.inner).remove(name);
        true
    }

    /// Reads a scene file: YAML after ``moveit_msgs/CollisionObject`` (``frame_id`` and
    /// ``objects``, each with ``id``, ``primitives`` and ``primitive_poses``, ``meshes`` and
    /// ``mesh_poses``; see the Rust docs of ``basepose::Scene``). Mesh paths are relative to
    /// the file's folder; ``package://`` URIs are looked for in ``package_dirs``, then
    /// ``ROS_PACKAGE_PATH``.
    ///
    /// Raises:
    ///     FileReadError: The file or a mesh is missing or unreadable.
    ///     InputError: Text that does not follow the format, or a bad obstacle (named).
    #[staticmethod]
    #[pyo3(signature = (path, *, package_dirs = None), text_signature = "(path, *, package_dirs=())")]
    fn from_file(py: Python<'_>, path: PathBuf, package_dirs: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let resolver = resolver(package_dirs)?;
        let scene = py.detach(|| guarded(|| Scene::from_file_with(&path, resolver)))?;
        Ok(PyScene {
            inner: Arc::new(scene),
        })
    }

    /// A scene from YAML text (the format of ``Scene.from_file``); relative mesh paths are
    /// taken from ``base_dir`` (default: the working directory).
    ///
    /// Raises:
    ///     FileReadError: A mesh is missing or unreadable.
    ///     InputError: As ``Scene.from_file``.
    #[staticmethod]
    #[pyo3(signature = (text, *, base_dir = None, package_dirs = None), text_signature = "(text, *, base_dir=None, package_dirs=())")]
    fn from_yaml(
        py: Python<'_>,
        text: &str,
        base_dir: Option<PathBuf>,
        package_dirs: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut resolver = resolver(package_dirs)?;
        if let Some(dir) = base_dir {
            resolver = resolver.with_base_dir(dir);
        }
        let scene = py.detach(|| guarded(|| Scene::from_yaml_str(text, &resolver)))?;
        Ok(PyScene {
            inner: Arc::new(scene),
        })
    }

    /// Writes the scene to ``path`` (mesh paths relative to its folder when beneath it).
    ///
    /// Raises:
    ///     FileReadError: The file cannot be written.
    fn to_file(&self, path: PathBuf) -> PyResult<()> {
        guarded(|| self.inner.to_file(&path))
    }

    /// The scene as YAML text (mesh paths absolute, ``package://`` URIs as given).
    fn to_yaml(&self) -> String {
        self.inner.to_yaml_string()
    }

    /// The obstacles' floor footprint between the heights of ``z_range`` as a costmap of
    /// ``resolution`` m/cell: over ``extent`` ``(xmin, xmax, ymin, ymax)``, by default the
    /// scene's box with a margin; or, with ``costmap`` (a map_server map), on that map's grid,
    /// a cell being an obstacle if it is in either. ``(0, the robot's height)`` is the range that
    /// blocks a base.
    ///
    /// Raises:
    ///     CostmapError: A bad resolution (also with ``costmap``, whose own grid is used), or
    ///         too many cells.
    ///     InputError: A reversed or NaN ``z_range``, a bad extent, or an empty scene without an
    ///         extent.
    #[pyo3(
        signature = (resolution, *, z_range = None, extent = None, costmap = None),
        text_signature = "(self, resolution, *, z_range=(0.0, inf), extent=None, costmap=None)"
    )]
    fn to_costmap(
        &self,
        py: Python<'_>,
        resolution: f64,
        z_range: Option<&Bound<'_, PyAny>>,
        extent: Option<&Bound<'_, PyAny>>,
        costmap: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyCostmap> {
        let z = match z_range {
            Some(z) => {
                let z = vector(z, "z_range", 2)?;
                (z[0], z[1])
            }
            None => (0.0, f64::INFINITY),
        };
        let extent = match extent.filter(|e| !e.is_none()) {
            Some(e) => {
                let e = vector(e, "extent", 4)?;
                Some([e[0], e[1], e[2], e[3]])
            }
            None => None,
        };
        let base = PyCostmap::argument(costmap)?;
        let scene = Arc::clone(&self.inner);
        let map = py.detach(|| {
            guarded(|| match (base, extent) {
                // The map's own grid is used, but a resolution that is no resolution is refused.
                (Some(_), _) if !(resolution.is_finite() && resolution > 0.0) => {
                    Err(basepose::Error::InvalidResolution { resolution })
                }
                (Some(map), _) => scene.combine(&map, z),
                (None, Some(extent)) => scene.to_costmap_in(extent, resolution, z),
                (None, None) => scene.to_costmap(resolution, z),
            })
        })?;
        Ok(PyCostmap { inner: Arc::new(map) })
    }

    /// The frame every pose is in (``map`` unless the file said otherwise).
    #[getter]
    fn frame_id(&self) -> &str {
        self.inner.frame_id()
    }

    /// The obstacles' names, in the order they were added.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner
            .obstacles()
            .iter()
            .map(|o| o.name().to_string())
            .collect()
    }

    /// Every part of every obstacle, in order.
    fn shapes(&self) -> Vec<PyPosedShape> {
        self.inner
            .shapes()
            .map(|(name, shape, pose)| PyPosedShape::new(name, shape, pose))
            .collect()
    }

    /// The parts of the obstacle ``name``.
    fn __getitem__(&self, name: &str) -> PyResult<Vec<PyPosedShape>> {
        let obstacle = self
            .inner
            .get(name)
            .ok_or_else(|| PyKeyError::new_err(name.to_string()))?;
        Ok(obstacle
            .parts()
            .iter()
            .map(|p| PyPosedShape::new(name, p.shape(), p.pose()))
            .collect())
    }

    /// Whether an obstacle is named ``name`` (False for anything but a str).
    fn __contains__(&self, name: &Bound<'_, PyAny>) -> bool {
        name.extract::<&str>()
            .is_ok_and(|name| self.inner.get(name).is_some())
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let names = pyo3::types::PyList::new(py, self.names())?;
        names.try_iter().map(|i| i.into_any())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        Ok((
            slf.get_type().getattr("from_yaml")?,
            (slf.borrow().inner.to_yaml_string(),),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene(frame_id={:?}, obstacles={:?})",
            self.inner.frame_id(),
            self.names()
        )
    }
}
