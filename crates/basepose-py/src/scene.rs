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

/// `frames=`: a dict of frame names to 4x4 poses in the map frame.
fn frame_poses(frames: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<(String, nalgebra::Isometry3<f64>)>> {
    let Some(frames) = frames.filter(|f| !f.is_none()) else {
        return Ok(Vec::new());
    };
    let dict = frames.cast::<pyo3::types::PyDict>().map_err(|_| {
        crate::errors::input_error(format!(
            "frames must be a dict of frame names to 4x4 poses, got {}",
            crate::convert::repr(frames)
        ))
    })?;
    dict.iter()
        .map(|(name, value)| {
            let name: String = name.extract().map_err(|_| {
                crate::errors::input_error(format!(
                    "frames' keys must be frame names (str), got {}",
                    crate::convert::repr(&name)
                ))
            })?;
            let at = pose(&value, &format!("frames[{name:?}]"))?.to_isometry();
            Ok((name, at))
        })
        .collect()
}

/// What a pickle carries besides the YAML text: the name and the robot state.
type PickledState = (String, Vec<(String, f64)>);

/// A format's name as Python gives it, one of `valid`.
fn scene_format(name: &str, valid: &[&str]) -> PyResult<basepose::SceneFormat> {
    let format = match name {
        "planning_scene" => basepose::SceneFormat::PlanningScene,
        "scene" => basepose::SceneFormat::SceneText,
        "basepose" => basepose::SceneFormat::Basepose,
        _ => basepose::SceneFormat::Basepose,
    };
    if !valid.contains(&name) {
        let valid: Vec<String> = valid.iter().map(|v| format!("{v:?}")).collect();
        return Err(input_error(format!(
            "format must be one of {}, got {name:?}",
            valid.join(", ")
        )));
    }
    Ok(format)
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

    /// Adds the mesh file at ``path`` (STL, COLLADA or OBJ, at most 64 MiB) scaled by ``scale``,
    /// its frame at ``pose``, as its convex hull or as convex pieces that keep its concavity.
    ///
    /// ``concave`` chooses: ``"auto"`` (the default) decomposes a closed mesh whose hull
    /// encloses more than twice its volume (a cupboard, a shelf unit) and takes the hull of any
    /// other; ``True`` always decomposes; ``False`` always takes the hull. A decomposition
    /// (V-HACD at 64 voxels along the longest side, each piece the hull of the mesh's own
    /// triangles clipped to a part, checked to cover every triangle, at most 256 pieces) is
    /// never smaller than the mesh: a compartment inside the hull is free, a point deep inside a
    /// wall penetrates. It is computed once per file content and scale. A mesh of more than
    /// 2,048 distinct vertices is hulled from its support points in 1,024 directions: exactly
    /// when few vertices lie outside their hull, else that hull enlarged just enough to enclose
    /// every vertex (by 0.4 % of its size at most on round shapes).
    ///
    /// Raises:
    ///     FileReadError: The file is missing, unreadable, or larger than 64 MiB (the message
    ///         gives its size).
    ///     InputError: A malformed or degenerate mesh, a bad scale, pose or ``concave``, a mesh
    ///         that ``concave=True`` cannot decompose within 256 pieces or 200,000 triangles, or
    ///         a name already taken (the message names the obstacle and the file).
    #[pyo3(signature = (name, path, pose, scale = None, *, concave = None), text_signature = "(self, name, path, pose, scale=(1.0, 1.0, 1.0), *, concave='auto')")]
    #[allow(clippy::too_many_arguments)]
    fn add_mesh(
        &mut self,
        py: Python<'_>,
        name: &str,
        path: PathBuf,
        pose: &Bound<'_, PyAny>,
        scale: Option<&Bound<'_, PyAny>>,
        concave: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let scale = match scale {
            Some(s) => {
                let s = vector(s, "scale", 3)?;
                [s[0], s[1], s[2]]
            }
            None => [1.0; 3],
        };
        let concave = match concave {
            None => basepose::Concave::Auto,
            Some(c) => {
                if let Ok(b) = c.cast::<pyo3::types::PyBool>() {
                    if b.is_true() {
                        basepose::Concave::Always
                    } else {
                        basepose::Concave::Never
                    }
                } else if c.extract::<String>().is_ok_and(|s| s == "auto") {
                    basepose::Concave::Auto
                } else {
                    return Err(input_error(format!(
                        "concave must be True, False or \"auto\", got {}",
                        c.repr().map(|r| r.to_string()).unwrap_or_default()
                    )));
                }
            }
        };
        let pose = obstacle_pose(pose, name)?;
        let scene = Arc::make_mut(&mut self.inner);
        py.detach(|| guarded(|| scene.add_mesh_concave(name, &path, pose, scale, concave)))
    }

    /// Removes the obstacle ``name``; returns whether there was one.
    fn remove(&mut self, name: &str) -> bool {
        if self.inner.get(name).is_none() {
            return false;
        }
        Arc::make_mut(&mut self.inner).remove(name);
        true
    }

    /// Reads a scene file: MoveIt's ``.scene`` text for a path ending in ``.scene`` (see below),
    /// otherwise YAML: basepose's own format after ``moveit_msgs/CollisionObject``, so that a ROS
    /// user can write one from a message dump, or a ``moveit_msgs/PlanningScene``. Mesh paths are
    /// relative to the file's folder; ``package://`` URIs are looked for in ``package_dirs``
    /// (``<dir>/<package>/...``), then ``ROS_PACKAGE_PATH``.
    ///
    /// A file with every key of the format::
    ///
    ///     frame_id: map                # optional (default map): the one frame every object is in
    ///     objects:
    ///       - id: table                # the obstacle's name, unique
    ///         pose:                    # optional: the object's pose, which the poses below are
    ///           position: [2.0, 0.5, 0.0]  # relative to (default: identity)
    ///           orientation: [0, 0, 0, 1]  # quaternion x, y, z, w
    ///         primitives:
    ///           - type: box            # box, sphere, cylinder, cone, capsule (or 1 to 4 as in the message)
    ///             dimensions: [1.2, 0.8, 0.05]
    ///           - type: cylinder
    ///             dimensions: [0.7, 0.03]    # [height, radius], MoveIt's order
    ///         primitive_poses:         # one per primitive
    ///           - position: [0.0, 0.0, 0.725]
    ///             orientation: [0, 0, 0, 1]
    ///           - position: {x: 0.55, y: 0.35, z: 0.35}          # the message's mapping form also works
    ///             orientation: {x: 0, y: 0, z: 0, w: 1}
    ///       - id: shelf
    ///         header: {frame_id: map}  # optional: a frame whose pose is known (see below)
    ///         operation: ADD           # optional: must be ADD (or 0)
    ///         meshes:
    ///           - resource: package://my_world/meshes/shelf.stl  # or a path, relative to this file
    ///             scale: [1, 1, 1]     # optional
    ///             concave: auto        # optional: true, false or auto (the default; see below)
    ///         mesh_poses: [{position: [0, 1, 0], orientation: [0, 0, 0, 1]}]
    ///
    /// The mapping onto the message, and where it differs:
    ///
    /// - ``dimensions`` follow ``shape_msgs/SolidPrimitive``: box ``[x, y, z]``, sphere
    ///   ``[radius]``, cylinder and cone ``[height, radius]`` (a cone's box centred, its tip up
    ///   +z; it is held as the hull of its tip and a 32-sided polygon around its base, never
    ///   smaller). ``capsule`` is not in the message; it takes ``[height, radius]`` like the
    ///   cylinder, ``height`` being its cylindrical part.
    /// - A mesh names a file (``resource``, as a URDF ``<mesh filename>``: a path, ``package://``
    ///   or ``file://``) and a ``scale``, or is given inline as ``shape_msgs/Mesh`` is
    ///   (``vertices: [{x: .., y: .., z: ..}, ...]``, ``triangles: [{vertex_indices: [a, b, c]},
    ///   ...]``, or plain lists); the obstacle is the mesh's convex hull (STL, COLLADA or OBJ).
    /// - ``header: {frame_id: ...}`` names the object's frame (default: the file's ``frame_id``).
    ///   ``operation`` must be ``ADD`` (or 0) if present; ``type``, ``subframe_names`` and
    ///   ``subframe_poses`` are accepted and ignored; ``planes`` must be empty (a plane is
    ///   unbounded). Any other key is an error.
    /// - A pose is a ``position`` and an ``orientation``, each optional (the origin, the identity),
    ///   each a list or a mapping. An object has at least one primitive or mesh, and as many poses
    ///   as it has of each.
    /// - Every part's pose (the object's ``pose`` times the part's) must lie within 1e6 m of the
    ///   origin.
    /// - Orientations are taken as written when their norm is within 4 ulps of 1 (so that a file
    ///   ``Scene.to_file`` wrote reads back to the same bits), normalised if it is within 1e-3 of
    ///   1; all zeros means identity (as MoveIt reads it); anything else is an error.
    /// - YAML anchors and aliases (``&a``, ``*a``) are refused, since they allow a small file to
    ///   expand exponentially, and so is nesting deeper than 64 levels. An empty file is an empty
    ///   scene.
    ///
    /// ``Scene.to_file(path, format="basepose")`` writes this format back, in the scene's frame:
    /// one object per obstacle, primitives before meshes, cones and inline meshes as given,
    /// ``package://`` resources as they were given and other mesh paths relative to the written
    /// file's folder when beneath it (absolute otherwise).
    ///
    /// A ``moveit_msgs/PlanningScene`` as MoveIt writes it is read too (a document with ``world``,
    /// ``name``, ``robot_state``, ``fixed_frame_transforms``, ``is_diff``, ...): the
    /// ``world.collision_objects`` as above, placed in their ``header.frame_id`` through
    /// ``fixed_frame_transforms`` (``header.frame_id`` the parent, ``child_frame_id``,
    /// ``transform: {translation, rotation}``; a frame's transform to itself, which MoveIt writes
    /// for its planning frame, makes that frame the scene's); ``name`` is ``Scene.name``,
    /// ``robot_state.joint_state`` is ``Scene.robot_state``; the allowed collision matrix and the
    /// octomap are not read. ``Scene.to_file`` writes one for a ``.yaml`` path: a diff
    /// (``is_diff: true``) of one ``ADD`` object per obstacle in the scene's frame, its parts'
    /// poses in ``primitive_poses`` and ``mesh_poses``, meshes inline (the message has no mesh
    /// file: a mesh file is written as its convex hull, the obstacle basepose checks); a capsule,
    /// which the message lacks, is an ``InputError``.
    ///
    /// A ``.scene`` file is what RViz's Motion Planning panel exports and MoveIt's
    /// ``PlanningScene::loadGeometryFromStream`` reads: the scene's name on the first line, then
    /// per object ``* <id>``, its pose (``x y z`` and ``qx qy qz qw``; files of MoveIt before 1.1
    /// have none, which is told apart as MoveIt tells it: by the line after the first ``*``), the
    /// number of shapes and each shape's type and size (``box x y z``, ``sphere r``, ``cylinder r
    /// length``, ``cone r length``, ``mesh`` with its vertex and triangle counts, vertices and
    /// triangles), pose and colour ``r g b a``, then the subframes (a count, and a name and pose
    /// each), and a last line ``.``. Colours and subframes are read and not kept; a ``plane``
    /// (unbounded) is an ``InputError``, and so is every line that does not follow the format
    /// (the message names the line and what it expected). Its objects are in MoveIt's planning
    /// frame, which is the scene's (``frame_id`` ``map``; ``frames`` does not apply).
    ///
    /// ``frames`` maps a frame's name to its 4x4 pose in the map frame: objects in that frame
    /// are placed by it, and the scene is then in ``map``. An object in a frame that is neither
    /// the scene's nor known is an ``InputError`` naming the frame, and a solve with a costmap
    /// refuses a scene in another frame than ``map``.
    ///
    /// Raises:
    ///     FileReadError: The file or a mesh is missing or unreadable.
    ///     InputError: Text that does not follow the format (the message names the file and the
    ///         place in it, e.g. ``objects[0] (id "table").primitives[0].dimensions``, or a
    ///         ``.scene`` file's line), a bad obstacle (named), or an object in an unknown frame.
    #[staticmethod]
    #[pyo3(signature = (path, *, package_dirs = None, frames = None), text_signature = "(path, *, package_dirs=(), frames=None)")]
    fn from_file(
        py: Python<'_>,
        path: PathBuf,
        package_dirs: Option<&Bound<'_, PyAny>>,
        frames: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let resolver = resolver(package_dirs)?;
        let frames = frame_poses(frames)?;
        let scene = py.detach(|| guarded(|| Scene::from_file_in_frames(&path, resolver, &frames)))?;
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
    #[pyo3(signature = (text, *, base_dir = None, package_dirs = None, frames = None), text_signature = "(text, *, base_dir=None, package_dirs=(), frames=None)")]
    fn from_yaml(
        py: Python<'_>,
        text: &str,
        base_dir: Option<PathBuf>,
        package_dirs: Option<&Bound<'_, PyAny>>,
        frames: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut resolver = resolver(package_dirs)?;
        if let Some(dir) = base_dir {
            resolver = resolver.with_base_dir(dir);
        }
        let frames = frame_poses(frames)?;
        let scene = py.detach(|| guarded(|| Scene::from_yaml_str_in_frames(text, &resolver, &frames)))?;
        Ok(PyScene {
            inner: Arc::new(scene),
        })
    }

    /// A scene from the text of a MoveIt ``.scene`` file (the format of ``Scene.from_file``
    /// for a ``.scene`` path).
    ///
    /// Raises:
    ///     InputError: Text that does not follow the format (the message names the line and
    ///         what it expected there), a plane, or a bad obstacle (named).
    #[staticmethod]
    fn from_scene_text(py: Python<'_>, text: &str) -> PyResult<Self> {
        let scene = py.detach(|| guarded(|| Scene::from_scene_str(text)))?;
        Ok(PyScene {
            inner: Arc::new(scene),
        })
    }

    /// Writes the scene to ``path`` in ``format``: ``"planning_scene"`` (a
    /// ``moveit_msgs/PlanningScene`` YAML, which MoveIt loads), ``"scene"`` (MoveIt's ``.scene``
    /// text, which RViz's Motion Planning panel imports) or ``"basepose"`` (basepose's own YAML,
    /// which keeps capsules, mesh files by path or ``package://`` URI, and the frame; mesh paths
    /// relative to the file's folder when beneath it). By default the path's extension decides:
    /// ``"scene"`` for ``.scene``, ``"planning_scene"`` otherwise. See ``Scene.from_file`` for
    /// each format; every one reads back to the same obstacles, to the bit.
    ///
    /// Raises:
    ///     FileWriteError: The file cannot be written.
    ///     InputError: An unknown ``format``, or a capsule in a MoveIt format (which has none;
    ///         the message names the obstacle).
    #[pyo3(signature = (path, *, format = None))]
    fn to_file(&self, path: PathBuf, format: Option<&str>) -> PyResult<()> {
        let format = match format {
            None => basepose::SceneFormat::of_path(&path),
            Some(name) => scene_format(name, &["planning_scene", "scene", "basepose"])?,
        };
        guarded(|| self.inner.to_file_as(&path, format))
    }

    /// The scene as YAML text: in basepose's own format (mesh paths absolute, ``package://``
    /// URIs as given), or with ``format="planning_scene"`` as a ``moveit_msgs/PlanningScene``.
    ///
    /// Raises:
    ///     InputError: An unknown ``format``, or a capsule in a PlanningScene.
    #[pyo3(signature = (*, format = "basepose"))]
    fn to_yaml(&self, format: &str) -> PyResult<String> {
        match scene_format(format, &["basepose", "planning_scene"])? {
            basepose::SceneFormat::PlanningScene => guarded(|| self.inner.to_planning_scene_string()),
            _ => Ok(self.inner.to_yaml_string()),
        }
    }

    /// The scene as the text of a MoveIt ``.scene`` file.
    ///
    /// Raises:
    ///     InputError: A capsule (the format has none; the message names the obstacle).
    fn to_scene_text(&self) -> PyResult<String> {
        guarded(|| self.inner.to_scene_string())
    }

    /// The scene's name: a PlanningScene's ``name``, a ``.scene`` file's first line (``""``
    /// unless a file or this property set one); written back by ``to_file``.
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    #[setter]
    fn set_name(&mut self, name: &str) {
        Arc::make_mut(&mut self.inner).set_name(name);
    }

    /// The robot's joint positions (rad or m) by name, as a PlanningScene's
    /// ``robot_state.joint_state`` gave them (``{}`` for other files); written back by
    /// ``to_file`` in the PlanningScene format. A MoveIt robot state lists every joint, those
    /// of the chain too: pass the scene itself as ``Robot.from_urdf(..., joint_positions=scene)``
    /// to place the joints off the chain by it.
    ///
    /// Raises:
    ///     InputError: (setting) not a dict of joint names to finite numbers.
    #[getter]
    fn robot_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let dict = pyo3::types::PyDict::new(py);
        for (name, value) in self.inner.robot_state() {
            dict.set_item(name, value)?;
        }
        Ok(dict)
    }

    #[setter]
    fn set_robot_state(&mut self, positions: &Bound<'_, PyAny>) -> PyResult<()> {
        let positions = crate::load::positions_named(Some(positions), "robot_state")?;
        self.add(|scene| scene.set_robot_state(positions))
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

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,), PickledState)> {
        let scene = &slf.borrow().inner;
        Ok((
            slf.get_type().getattr("from_yaml")?,
            (scene.to_yaml_string(),),
            (scene.name().to_string(), scene.robot_state().to_vec()),
        ))
    }

    /// The pickle's state: the name and robot state, which basepose's own format does not hold.
    fn __setstate__(&mut self, state: PickledState) -> PyResult<()> {
        let (name, positions) = state;
        self.add(|scene| {
            scene.set_name(&name);
            scene.set_robot_state(positions)
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene(frame_id={:?}, obstacles={:?})",
            self.inner.frame_id(),
            self.names()
        )
    }
}
