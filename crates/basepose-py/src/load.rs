//! What `Robot.from_urdf` takes, converted: the URDF and SRDF (text or a path), the package
//! folders and the joint positions; and the state a robot pickles with.

use std::path::PathBuf;
use std::sync::Arc;

use nalgebra::Point3;

use basepose::{Base, ConvexHull, LimitSource, RobotBuilder};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyString, PyTuple};

use crate::convert::repr;
use crate::errors::{guarded, input_error};

/// Everything a `Robot` was built from, so that it pickles (through its text, not its files).
#[derive(Clone, Debug)]
pub struct LoadState {
    pub urdf: String,
    /// Where the URDF came from (a path, or `<string>`), for messages.
    pub origin: String,
    /// The folder relative mesh paths are taken from (the URDF file's).
    pub base_dir: Option<PathBuf>,
    pub tip: String,
    pub base: Base,
    pub soft_limits: bool,
    pub collision: bool,
    pub package_dirs: Vec<PathBuf>,
    /// The SRDF's text and origin.
    pub srdf: Option<(String, String)>,
    pub joint_positions: JointPositions,
    /// Pairs disabled with `with_disabled_collisions`, in order.
    pub disabled: Vec<(String, String)>,
    /// The meshes' hulls by URI, taken instead of the files (a robot rebuilt from a pickle has
    /// the geometry it had, not what the files hold now, or nothing where they are absent).
    pub hulls: Vec<(String, Arc<ConvexHull>)>,
}

impl LoadState {
    /// Builds the robot (releasing the GIL) and disables the extra pairs.
    pub fn build(&self, py: Python<'_>) -> PyResult<basepose::Robot> {
        py.detach(|| {
            guarded(|| {
                let limits = if self.soft_limits {
                    LimitSource::Soft
                } else {
                    LimitSource::Hard
                };
                let mut builder = RobotBuilder::from_text(&self.urdf, &self.origin, &self.tip)
                    .base(self.base)
                    .limits(limits)
                    .collision(self.collision)
                    .package_dirs(self.package_dirs.iter())
                    .robot_state(
                        self.joint_positions
                            .robot_state
                            .iter()
                            .map(|(n, v)| (n.as_str(), *v)),
                    )
                    .mesh_hulls(self.hulls.iter().cloned());
                if let Some(dir) = &self.base_dir {
                    builder = builder.base_dir(dir);
                }
                for (name, value) in &self.joint_positions.settings {
                    builder = match value {
                        Some(value) => builder.joint_position(name, *value),
                        None => builder.group_state(name),
                    };
                }
                if let Some((text, origin)) = &self.srdf {
                    builder = builder.srdf_text(text, origin);
                }
                let robot = builder.build()?;
                if self.disabled.is_empty() {
                    Ok(robot)
                } else {
                    robot.with_disabled_collisions(&self.disabled)
                }
            })
        })
    }

    /// The state as a Python tuple (for `__reduce__`), with the hulls of `robot`'s meshes.
    pub fn to_py<'py>(&self, py: Python<'py>, robot: &basepose::Robot) -> PyResult<Bound<'py, PyTuple>> {
        let base = basepose::Named::name(self.base);
        let dirs: Vec<String> = self
            .package_dirs
            .iter()
            .map(|p| p.display().to_string())
            .collect();
        let items: Vec<Bound<'py, PyAny>> = vec![
            self.urdf.clone().into_pyobject(py)?.into_any(),
            self.origin.clone().into_pyobject(py)?.into_any(),
            self.base_dir
                .as_ref()
                .map(|d| d.display().to_string())
                .into_pyobject(py)?
                .into_any(),
            self.tip.clone().into_pyobject(py)?.into_any(),
            base.into_pyobject(py)?.into_any(),
            self.soft_limits.into_pyobject(py)?.to_owned().into_any(),
            self.collision.into_pyobject(py)?.to_owned().into_any(),
            dirs.into_pyobject(py)?.into_any(),
            self.srdf.clone().into_pyobject(py)?.into_any(),
            (
                self.joint_positions.settings.clone(),
                self.joint_positions.robot_state.clone(),
            )
                .into_pyobject(py)?
                .into_any(),
            self.disabled.clone().into_pyobject(py)?.into_any(),
            hulls_to_py(py, robot)?.into_any(),
        ];
        PyTuple::new(py, items)
    }

    /// The state from [`LoadState::to_py`]'s tuple.
    pub fn from_py(state: &Bound<'_, PyTuple>) -> PyResult<Self> {
        let bad = |e: PyErr| input_error(format!("not a pickled basepose.Robot state: {e}"));
        #[allow(clippy::type_complexity)]
        let (
            urdf,
            origin,
            base_dir,
            tip,
            base,
            soft_limits,
            collision,
            dirs,
            srdf,
            (settings, robot_state),
            disabled,
            hulls,
        ): (
            String,
            String,
            Option<String>,
            String,
            String,
            bool,
            bool,
            Vec<String>,
            Option<(String, String)>,
            (Vec<(String, Option<f64>)>, Vec<(String, f64)>),
            Vec<(String, String)>,
            Vec<PickledHull>,
        ) = state.extract().map_err(bad)?;
        let hulls = hulls
            .into_iter()
            .map(hull_from_py)
            .collect::<PyResult<Vec<_>>>()?;
        Ok(LoadState {
            urdf,
            origin,
            base_dir: base_dir.map(PathBuf::from),
            tip,
            base: if base == "fixed" {
                Base::Fixed
            } else {
                Base::Planar
            },
            soft_limits,
            collision,
            package_dirs: dirs.into_iter().map(PathBuf::from).collect(),
            srdf,
            joint_positions: JointPositions {
                settings,
                robot_state,
            },
            disabled,
            hulls,
        })
    }
}

/// A hull as a robot pickles it: the URI, the file it was read from, the scale, and the
/// vertices (f64) and triangles (u32) as little-endian bytes.
type PickledHull = (String, String, [f64; 3], Vec<u8>, Vec<u8>);

fn hulls_to_py<'py>(py: Python<'py>, robot: &basepose::Robot) -> PyResult<Bound<'py, PyList>> {
    let hulls = robot
        .collision_model()
        .map(|m| m.mesh_hulls())
        .unwrap_or_default();
    let items = hulls.iter().map(|(uri, hull)| {
        let vertices: Vec<u8> = hull
            .vertices()
            .iter()
            .flat_map(|p| p.iter().flat_map(|c| c.to_le_bytes()))
            .collect();
        let triangles: Vec<u8> = hull
            .triangles()
            .iter()
            .flatten()
            .flat_map(|i| i.to_le_bytes())
            .collect();
        (
            uri.clone(),
            hull.source().display().to_string(),
            hull.scale(),
            PyBytes::new(py, &vertices),
            PyBytes::new(py, &triangles),
        )
    });
    PyList::new(py, items)
}

fn hull_from_py(
    (uri, source, scale, vertices, triangles): PickledHull,
) -> PyResult<(String, Arc<ConvexHull>)> {
    let bad = |what: &str| {
        input_error(format!(
            "not a pickled basepose.Robot state: the hull of {uri:?} has {what}"
        ))
    };
    if vertices.len() % 24 != 0 || triangles.len() % 12 != 0 {
        return Err(bad("a truncated vertex or triangle list"));
    }
    let vertices = vertices
        .chunks_exact(24)
        .map(|v| {
            let c = |k: usize| f64::from_le_bytes(v[8 * k..8 * k + 8].try_into().unwrap_or_default());
            Point3::new(c(0), c(1), c(2))
        })
        .collect();
    let triangles = triangles
        .chunks_exact(12)
        .map(|t| {
            std::array::from_fn(|k| u32::from_le_bytes(t[4 * k..4 * k + 4].try_into().unwrap_or_default()))
        })
        .collect();
    let hull = guarded(|| ConvexHull::from_parts(vertices, triangles, std::path::Path::new(&source), scale))?;
    Ok((uri, Arc::new(hull)))
}

/// An XML document given as text (a str starting with `<`) or as a path whose file is read:
/// (text, origin, folder of the file).
pub fn xml_text(
    py: Python<'_>,
    value: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<(String, String, Option<PathBuf>)> {
    if let Ok(text) = value.cast::<PyString>() {
        let text = text.to_str()?;
        if text.trim_start().starts_with('<') {
            return Ok((text.to_string(), "<string>".to_string(), None));
        }
        return read_xml(py, text);
    }
    let fspath = py.import("os")?.getattr("fspath")?;
    match fspath.call1((value,)).and_then(|p| p.extract::<String>()) {
        Ok(path) => read_xml(py, &path),
        Err(_) => Err(input_error(format!(
            "{what} must be a path (str or os.PathLike) or XML text (str), got {}{}",
            value.get_type().name()?,
            if value.is_instance_of::<pyo3::types::PyBytes>() {
                " (decode bytes first)"
            } else {
                ""
            }
        ))),
    }
}

fn read_xml(py: Python<'_>, path: &str) -> PyResult<(String, String, Option<PathBuf>)> {
    let text = py.detach(|| guarded(|| basepose::read_urdf_text(path.as_ref())))?;
    let folder = std::path::Path::new(path).parent().map(|p| p.to_path_buf());
    Ok((text, path.to_string(), folder))
}

/// Folders given as a sequence of paths (a single str or path is refused: it would be read as
/// a sequence of one-letter folders).
pub fn folders(value: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Vec<PathBuf>> {
    let Some(value) = value.filter(|v| !v.is_none()) else {
        return Ok(Vec::new());
    };
    let fspath = value.py().import("os")?.getattr("fspath")?;
    if value.is_instance_of::<PyString>() || fspath.call1((value,)).is_ok() {
        return Err(input_error(format!(
            "{what} must be a sequence of folders, got the single path {}; wrap it in a list",
            repr(value)
        )));
    }
    let items = value.try_iter().map_err(|_| {
        input_error(format!(
            "{what} must be a sequence of folders, got {}",
            repr(value)
        ))
    })?;
    items
        .map(|item| {
            let item = item?;
            fspath
                .call1((&item,))
                .and_then(|p| p.extract::<String>())
                .map(PathBuf::from)
                .map_err(|_| input_error(format!("{what} must hold paths, got {}", repr(&item))))
        })
        .collect()
}

/// `joint_positions=` as the loader takes it: positions by name and SRDF group states in the
/// order given (a position `None` names a group state), over a MoveIt robot state.
#[derive(Clone, Debug, Default)]
pub struct JointPositions {
    pub settings: Vec<(String, Option<f64>)>,
    pub robot_state: Vec<(String, f64)>,
}

/// `joint_positions=`: None, a dict of joint names to positions, the name of an SRDF
/// `<group_state>`, a `Scene` (its robot state), or a list or tuple of those.
pub fn joint_settings(value: Option<&Bound<'_, PyAny>>) -> PyResult<JointPositions> {
    let mut out = JointPositions::default();
    let Some(value) = value.filter(|v| !v.is_none()) else {
        return Ok(out);
    };
    let items: Vec<Bound<'_, PyAny>> =
        if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
            value.try_iter()?.collect::<PyResult<_>>()?
        } else {
            vec![value.clone()]
        };
    for item in &items {
        if let Ok(name) = item.cast::<PyString>() {
            out.settings.push((name.to_str()?.to_string(), None));
        } else if let Ok(scene) = item.cast::<crate::scene::PyScene>() {
            out.robot_state
                .extend(scene.borrow().inner.robot_state().iter().cloned());
        } else if item.is_instance_of::<PyDict>() {
            out.settings.extend(
                joint_positions(Some(item))?
                    .into_iter()
                    .map(|(n, v)| (n, Some(v))),
            );
        } else {
            return Err(input_error(format!(
                "joint_positions must be a dict of joint names to positions, the name of an SRDF group_state, a Scene (its robot state), or a list of those, got {}",
                repr(item)
            )));
        }
    }
    Ok(out)
}

/// Joint positions given as a mapping from names to numbers (None for none).
pub fn joint_positions(value: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<(String, f64)>> {
    positions_named(value, "joint_positions")
}

/// Positions given as a mapping from names to numbers (None for none); `what` names the
/// argument in errors.
pub fn positions_named(value: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Vec<(String, f64)>> {
    let Some(value) = value.filter(|v| !v.is_none()) else {
        return Ok(Vec::new());
    };
    let mapping = value.cast::<PyDict>().map_err(|_| {
        input_error(format!(
            "{what} must be a dict of joint names to positions, got {}",
            repr(value)
        ))
    })?;
    mapping
        .iter()
        .map(|(name, position)| {
            let name: String = name
                .extract()
                .map_err(|_| input_error(format!("{what} keys must be joint names, got {}", repr(&name))))?;
            if position.is_instance_of::<pyo3::types::PyBool>() {
                return Err(input_error(format!(
                    "{what}[{name:?}] must be a number, got {position}"
                )));
            }
            let value: f64 = position.extract().map_err(|_| {
                input_error(format!(
                    "{what}[{name:?}] must be a number, got {}",
                    repr(&position)
                ))
            })?;
            Ok((name, value))
        })
        .collect()
}

/// Pairs of link names from a sequence of 2-sequences of str.
pub fn link_pairs(value: &Bound<'_, PyAny>) -> PyResult<Vec<(String, String)>> {
    let bad = || {
        input_error(format!(
            "pairs must be a sequence of (link, link) pairs of names, got {}",
            repr(value)
        ))
    };
    if value.is_instance_of::<PyString>() {
        return Err(bad());
    }
    let items = value.try_iter().map_err(|_| bad())?;
    items
        .map(|item| {
            let item = item?;
            if item.is_instance_of::<PyString>() {
                return Err(bad());
            }
            let pair: Vec<String> = item.extract().map_err(|_| bad())?;
            match <[String; 2]>::try_from(pair) {
                Ok([a, b]) => Ok((a, b)),
                Err(_) => Err(bad()),
            }
        })
        .collect()
}

/// `_robot_from_state(state)`: a robot rebuilt from its pickled state (see `Robot.__reduce__`).
#[pyfunction]
#[pyo3(name = "_robot_from_state")]
pub fn robot_from_state(py: Python<'_>, state: &Bound<'_, PyTuple>) -> PyResult<crate::robot::PyRobot> {
    let state = LoadState::from_py(state)?;
    let robot = state.build(py)?;
    Ok(crate::robot::PyRobot::new(robot, state))
}
