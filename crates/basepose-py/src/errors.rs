//! The Python exception hierarchy, and the mapping from `basepose::Error` onto it.
//!
//! The classes are made at import time with Python's `type()`, because some of them derive from
//! two bases (`InputError` is a `BaseposeError` and a `ValueError`), which `create_exception!`
//! cannot express. Which class an error becomes is decided by [`Class`], an enum, so that a
//! misspelt class cannot exist. `basepose::Error` is a foreign type, so the conversion is a
//! function rather than a `From` impl (the orphan rule).

use std::panic::{catch_unwind, AssertUnwindSafe};

use basepose::{Error, ErrorKind};
use pyo3::exceptions::{PyException, PyMemoryError, PyOSError, PyRuntimeError, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

/// The exception classes of basepose, each base before its subclasses (named as in Python).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(clippy::enum_variant_names)]
pub enum Class {
    BaseposeError,
    InternalError,
    InputError,
    UrdfError,
    LinkNotFoundError,
    FileReadError,
    FileWriteError,
    StartPoseError,
    CostmapError,
    MapFileError,
    OutOfMemoryError,
    NoFreePoseError,
    /// Not an error: the category of the warnings loading a robot gives.
    BaseposeWarning,
}

/// A base of an exception class: a builtin exception or another class of basepose.
enum Base {
    Builtin(fn(Python<'_>) -> Bound<'_, PyType>),
    Basepose(Class),
}

impl Class {
    const ALL: [Class; 13] = [
        Class::BaseposeError,
        Class::InternalError,
        Class::InputError,
        Class::UrdfError,
        Class::LinkNotFoundError,
        Class::FileReadError,
        Class::FileWriteError,
        Class::StartPoseError,
        Class::CostmapError,
        Class::MapFileError,
        Class::OutOfMemoryError,
        Class::NoFreePoseError,
        Class::BaseposeWarning,
    ];

    fn name(self) -> &'static str {
        match self {
            Class::BaseposeError => "BaseposeError",
            Class::InternalError => "InternalError",
            Class::InputError => "InputError",
            Class::UrdfError => "UrdfError",
            Class::LinkNotFoundError => "LinkNotFoundError",
            Class::FileReadError => "FileReadError",
            Class::FileWriteError => "FileWriteError",
            Class::StartPoseError => "StartPoseError",
            Class::CostmapError => "CostmapError",
            Class::MapFileError => "MapFileError",
            Class::OutOfMemoryError => "OutOfMemoryError",
            Class::NoFreePoseError => "NoFreePoseError",
            Class::BaseposeWarning => "BaseposeWarning",
        }
    }

    fn bases(self) -> Vec<Base> {
        fn exception(py: Python<'_>) -> Bound<'_, PyType> {
            py.get_type::<PyException>()
        }
        fn value_error(py: Python<'_>) -> Bound<'_, PyType> {
            py.get_type::<PyValueError>()
        }
        fn runtime_error(py: Python<'_>) -> Bound<'_, PyType> {
            py.get_type::<PyRuntimeError>()
        }
        fn os_error(py: Python<'_>) -> Bound<'_, PyType> {
            py.get_type::<PyOSError>()
        }
        fn memory_error(py: Python<'_>) -> Bound<'_, PyType> {
            py.get_type::<PyMemoryError>()
        }
        fn user_warning(py: Python<'_>) -> Bound<'_, PyType> {
            py.get_type::<PyUserWarning>()
        }
        let own = Base::Basepose(Class::BaseposeError);
        match self {
            Class::BaseposeError => vec![Base::Builtin(exception)],
            Class::InternalError | Class::NoFreePoseError => vec![own, Base::Builtin(runtime_error)],
            Class::InputError | Class::UrdfError | Class::StartPoseError | Class::CostmapError => {
                vec![own, Base::Builtin(value_error)]
            }
            Class::LinkNotFoundError => vec![Base::Basepose(Class::UrdfError)],
            Class::FileReadError | Class::FileWriteError => vec![own, Base::Builtin(os_error)],
            Class::MapFileError => vec![Base::Basepose(Class::CostmapError)],
            Class::OutOfMemoryError => vec![own, Base::Builtin(memory_error)],
            Class::BaseposeWarning => vec![Base::Builtin(user_warning)],
        }
    }

    fn doc(self) -> &'static str {
        match self {
            Class::BaseposeError => "Base class of every error basepose raises.",
            Class::InternalError => {
                "A bug in basepose (a Rust panic, caught): please report it with the input that caused it."
            }
            Class::InputError => {
                "An argument has the wrong type or shape, a NaN or infinity, or a value out of its range."
            }
            Class::UrdfError => {
                "A URDF (or SRDF) is malformed, its chain to the tip cannot be used, or the robot has \
                 no collision model (or base geometry) for what was asked."
            }
            Class::LinkNotFoundError => {
                "The URDF has no link of that name; the message lists the nearest names."
            }
            Class::FileReadError => {
                "A file could not be read: missing, not a regular file, too large, or unreadable."
            }
            Class::FileWriteError => {
                "A file could not be written (its folder is missing or not writable, or the disk is full)."
            }
            Class::StartPoseError => {
                "The base starts in an obstacle (or outside the region it may be in) and cannot (or may \
                 not) be moved out of it, or the robot's given position is not free."
            }
            Class::CostmapError => {
                "Costmap data is invalid: an empty or too large grid, a bad resolution or origin, data \
                 of the wrong size, occupancy outside -1..100."
            }
            Class::MapFileError => {
                "A ROS map YAML file or its image is malformed or unsupported (a missing file is a \
                 FileReadError)."
            }
            Class::OutOfMemoryError => {
                "A buffer basepose needed (a large costmap's distance field) could not be allocated."
            }
            Class::NoFreePoseError => {
                "No sampled base pose is free on the costmap (and reachable from the robot's position)."
            }
            Class::BaseposeWarning => {
                "What loading a robot found questionable but not wrong: pairs of links that overlap on \
                 one body whatever the chain does (not checked), SRDF pairs naming links the URDF lacks \
                 (also in Robot.warnings)."
            }
        }
    }

    /// The class of a basepose error: one per kind.
    pub fn of(err: &Error) -> Class {
        match err.kind() {
            ErrorKind::Input => Class::InputError,
            ErrorKind::Urdf => Class::UrdfError,
            ErrorKind::LinkNotFound => Class::LinkNotFoundError,
            ErrorKind::FileRead => Class::FileReadError,
            ErrorKind::FileWrite => Class::FileWriteError,
            ErrorKind::StartPose => Class::StartPoseError,
            ErrorKind::Costmap => Class::CostmapError,
            ErrorKind::MapFile => Class::MapFileError,
            ErrorKind::OutOfMemory => Class::OutOfMemoryError,
            ErrorKind::NoFreePose => Class::NoFreePoseError,
            ErrorKind::Internal => Class::InternalError,
            // Raised as KeyboardInterrupt where Ctrl-C caused it (see `interrupt.rs`).
            ErrorKind::Interrupted => Class::BaseposeError,
        }
    }

    fn index(self) -> usize {
        Class::ALL.iter().position(|c| *c == self).unwrap_or_default()
    }
}

static TYPES: PyOnceLock<Vec<Py<PyType>>> = PyOnceLock::new();

fn create_types(py: Python<'_>) -> PyResult<Vec<Py<PyType>>> {
    let make_type = py.import("builtins")?.getattr("type")?;
    let mut made: Vec<Py<PyType>> = Vec::new();
    for class in Class::ALL {
        let bases = class
            .bases()
            .into_iter()
            .map(|base| match base {
                Base::Builtin(get) => get(py),
                // Each base precedes its subclasses in `Class::ALL`.
                Base::Basepose(parent) => made[parent.index()].bind(py).clone(),
            })
            .collect::<Vec<_>>();
        let namespace = PyDict::new(py);
        namespace.set_item("__doc__", class.doc())?;
        namespace.set_item("__module__", "basepose")?;
        if class != Class::BaseposeWarning {
            // What an error names, set on each raised error where it names it (`raise_with`).
            for attribute in ["path", "link", "joint", "nearest", "index"] {
                namespace.set_item(attribute, py.None())?;
            }
        }
        let made_class = make_type.call1((class.name(), PyTuple::new(py, bases)?, namespace))?;
        made.push(made_class.cast_into::<PyType>()?.unbind());
    }
    Ok(made)
}

/// Adds the exception classes to the module.
pub fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = module.py();
    let types = TYPES.get_or_try_init(py, || create_types(py))?;
    for (class, made) in Class::ALL.iter().zip(types) {
        module.add(class.name(), made.bind(py))?;
    }
    Ok(())
}

/// The Python type of a class (for a warning's category).
pub fn class_type(py: Python<'_>, class: Class) -> PyResult<Bound<'_, PyType>> {
    let types = TYPES.get_or_try_init(py, || create_types(py))?;
    Ok(types[class.index()].bind(py).clone())
}

/// The Python exception for a basepose error, with the values it names as attributes:
/// ``path`` (the file, a str), ``link``, ``joint`` and ``nearest`` (the nearest names), each None
/// where the error names none.
pub fn to_py_err(err: Error) -> PyErr {
    raise_with(Class::of(&err), err.to_string(), &err, None)
}

/// [`to_py_err`] for the error of row `index` of a batch: the message starts with
/// ``targets[index]: `` and the exception's ``index`` attribute is `index`.
pub fn row_error(index: usize, err: &Error) -> PyErr {
    raise_with(
        Class::of(err),
        format!("targets[{index}]: {err}"),
        err,
        Some(index),
    )
}

/// `err` with its ``index`` attribute set: the error of row `index` of a batch, whose message
/// already names it.
pub fn indexed(err: PyErr, index: usize) -> PyErr {
    Python::attach(|py| {
        // Setting an attribute on a raised exception cannot fail but for a Python bug.
        let _ = err.value(py).setattr("index", index);
    });
    err
}

fn raise_with(class: Class, message: String, err: &Error, index: Option<usize>) -> PyErr {
    let made = raise(class, message);
    Python::attach(|py| {
        let value = made.value(py);
        let set = || -> PyResult<()> {
            value.setattr("path", err.path().map(|p| p.display().to_string()))?;
            value.setattr("link", err.link())?;
            value.setattr("joint", err.joint())?;
            value.setattr("nearest", err.nearest().map(<[String]>::to_vec))?;
            value.setattr("index", index)?;
            Ok(())
        };
        // The attributes add to the message; an exception without them is still the error.
        let _ = set();
    });
    made
}

/// A Python exception of one of the classes above, without attributes.
pub fn raise(class: Class, message: String) -> PyErr {
    Python::attach(|py| match TYPES.get(py) {
        Some(types) => PyErr::from_type(types[class.index()].bind(py).clone(), message),
        // The types are made when the module is imported, before any function can run.
        None => PyRuntimeError::new_err(message),
    })
}

/// An `InputError` (the commonest class).
pub fn input_error(message: String) -> PyErr {
    raise(Class::InputError, message)
}

/// Runs `f`, turning a panic (a bug in basepose) into an `InternalError` so that no panic ever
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
                Class::InternalError,
                format!("internal error (please report it): {what}"),
            ))
        }
    }
}
