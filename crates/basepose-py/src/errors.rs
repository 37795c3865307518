//! The Python exception hierarchy, and the mapping from `basepose::Error` onto it.
//!
//! The classes are made at import time with Python's `type()`, because some of them derive from
//! two bases (`InputError` is a `BaseposeError` and a `ValueError`), which `create_exception!`
//! cannot express. `basepose::Error` is a foreign type, so the conversion is a function rather than
//! a `From` impl (the orphan rule).

use std::panic::{catch_unwind, AssertUnwindSafe};

use basepose::Error;
use pyo3::exceptions::{PyException, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

/// The exception classes, in the order they are created (each base before its subclasses).
const CLASSES: &[(&str, &[&str], &str)] = &[
    (
        "BaseposeError",
        &["Exception"],
        "Base class of every error basepose raises.",
    ),
    (
        "InputError",
        &["BaseposeError", "ValueError"],
        "An argument has the wrong shape, a NaN or infinity, or a value out of its range.",
    ),
    (
        "UrdfError",
        &["BaseposeError", "ValueError"],
        "A URDF is malformed, or its chain to the tip cannot be used.",
    ),
    (
        "LinkNotFoundError",
        &["UrdfError"],
        "The URDF has no link of that name; the message lists the nearest names.",
    ),
    (
        "FileReadError",
        &["BaseposeError", "OSError"],
        "A file could not be read.",
    ),
    (
        "StartPoseError",
        &["BaseposeError", "ValueError"],
        "The base starts in an obstacle and cannot (or may not) be moved out of it.",
    ),
    (
        "CostmapError",
        &["BaseposeError", "ValueError"],
        "Costmap data is invalid: an empty grid, a bad resolution or origin, data of the wrong size, \
         occupancy outside -1..100.",
    ),
    (
        "MapFileError",
        &["CostmapError"],
        "A ROS map YAML file or its image is malformed or unsupported (a missing file is a \
         FileReadError).",
    ),
    (
        "NoFreePoseError",
        &["BaseposeError", "RuntimeError"],
        "No sampled base pose is free on the costmap.",
    ),
];

static TYPES: PyOnceLock<Vec<Py<PyType>>> = PyOnceLock::new();

fn builtin_base<'py>(py: Python<'py>, name: &str) -> Option<Bound<'py, PyType>> {
    match name {
        "Exception" => Some(py.get_type::<PyException>()),
        "ValueError" => Some(py.get_type::<PyValueError>()),
        "OSError" => Some(py.get_type::<PyOSError>()),
        "RuntimeError" => Some(py.get_type::<PyRuntimeError>()),
        _ => None,
    }
}

fn create_types(py: Python<'_>) -> PyResult<Vec<Py<PyType>>> {
    let make_type = py.import("builtins")?.getattr("type")?;
    let mut made: Vec<(&str, Py<PyType>)> = Vec::new();
    for (name, bases, doc) in CLASSES {
        let bases = bases
            .iter()
            .map(|b| match builtin_base(py, b) {
                Some(t) => t,
                None => made
                    .iter()
                    .find(|(n, _)| n == b)
                    .map(|(_, t)| t.bind(py).clone())
                    .expect("bases precede their subclasses in CLASSES"),
            })
            .collect::<Vec<_>>();
        let namespace = PyDict::new(py);
        namespace.set_item("__doc__", *doc)?;
        namespace.set_item("__module__", "basepose")?;
        let class = make_type.call1((*name, PyTuple::new(py, bases)?, namespace))?;
        made.push((name, class.cast_into::<PyType>()?.unbind()));
    }
    Ok(made.into_iter().map(|(_, t)| t).collect())
}

fn exception_type<'py>(py: Python<'py>, name: &str) -> Bound<'py, PyType> {
    let index = CLASSES
        .iter()
        .position(|(n, _, _)| *n == name)
        .expect("a class named in CLASSES");
    TYPES
        .get(py)
        .expect("exception types are made when the module is imported")[index]
        .bind(py)
        .clone()
}

/// Adds the exception classes to the module.
pub fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = module.py();
    let types = TYPES.get_or_try_init(py, || create_types(py))?;
    for ((name, _, _), class) in CLASSES.iter().zip(types) {
        module.add(*name, class.bind(py))?;
    }
    Ok(())
}

/// The Python exception for a basepose error.
pub fn to_py_err(err: Error) -> PyErr {
    raise(class_name(&err), err.to_string())
}

/// The name of the Python exception class for a basepose error.
pub fn class_name(err: &Error) -> &'static str {
    match err {
        Error::Io { .. } | Error::NotAFile { .. } | Error::FileTooLarge { .. } => "FileReadError",
        Error::LinkNotFound { .. } => "LinkNotFoundError",
        Error::UrdfParse { .. }
        | Error::UrdfTree { .. }
        | Error::UnsupportedJoint { .. }
        | Error::InvalidLimits { .. }
        | Error::InvalidAxis { .. }
        | Error::NonFiniteUrdfValue { .. }
        | Error::UnsupportedMimic { .. }
        | Error::EmptyChain { .. }
        | Error::NoBaseGeometry { .. }
        | Error::DuplicateName { .. }
        | Error::MissingJointLimit { .. }
        | Error::InvalidCollisionShape { .. } => "UrdfError",
        Error::Shape { .. }
        | Error::NonFinite { .. }
        | Error::InvalidValue { .. }
        | Error::InvalidName { .. }
        | Error::InvalidTarget { .. }
        | Error::InvalidOption { .. }
        | Error::FootprintTooFewPoints { .. }
        | Error::NonFiniteFootprintPoint { .. }
        | Error::DegenerateFootprint { .. } => "InputError",
        Error::StartInObstacle { .. } | Error::NoFreeSpace { .. } => "StartPoseError",
        Error::EmptyCostmap { .. }
        | Error::InvalidResolution { .. }
        | Error::NonFiniteOrigin { .. }
        | Error::CostmapDataLength { .. }
        | Error::OccupancyOutOfRange { .. } => "CostmapError",
        Error::MapYaml { .. }
        | Error::MapKeyMissing { .. }
        | Error::MapKeyInvalid { .. }
        | Error::UnsupportedMapMode { .. }
        | Error::RotatedMapOrigin { .. }
        | Error::MapImage { .. } => "MapFileError",
        Error::NoFreeInitialPose { .. } => "NoFreePoseError",
        Error::MeshNotFound { .. } => "FileReadError",
        Error::UnsupportedMeshFormat { .. }
        | Error::MeshParse { .. }
        | Error::DegenerateMesh { .. }
        | Error::InvalidUri { .. }
        | Error::InvalidPose { .. }
        | Error::DuplicateObstacle { .. }
        | Error::SceneFile { .. }
        | Error::EmptyScene { .. } => "InputError",
        // The obstacle's name is in the message; the class is that of the cause (a missing mesh
        // file stays a FileReadError).
        Error::InvalidObstacle { source, .. } => class_name(source),
        _ => "BaseposeError",
    }
}

/// A Python exception of one of the classes above.
pub fn raise(class: &str, message: String) -> PyErr {
    Python::attach(|py| PyErr::from_type(exception_type(py, class), message))
}

/// Runs `f`, turning a panic (a bug in basepose) into a `BaseposeError` so that no panic ever
/// reaches Python as a `PanicException`.
pub fn guarded<T>(f: impl FnOnce() -> basepose::Result<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result.map_err(to_py_err),
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(raise(
                "BaseposeError",
                format!("internal error (please report it): {what}"),
            ))
        }
    }
}
