//! numpy in, numpy out: turning Python arguments into Rust values, with errors that name the
//! argument and its shape.

use nalgebra::Matrix4;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::{guarded, input_error};

/// A float64 array read from any array-like, with its shape.
pub struct FloatArray {
    pub shape: Vec<usize>,
    pub data: Vec<f64>,
}

/// A numpy shape as Python prints it: `(3,)`, `(4, 4)`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// Reads `value` as a float64 array, its elements in C (row-major) order whatever the memory
/// layout (C, Fortran, strided, negative strides). Anything numpy cannot turn into floats is an
/// `InputError` naming the argument.
pub fn float_array(value: &Bound<'_, PyAny>, what: &str) -> PyResult<FloatArray> {
    // numpy reads None as a NaN scalar: refuse it by name instead.
    if value.is_none() {
        return Err(input_error(format!(
            "{what} must be an array of numbers, got None"
        )));
    }
    // A float64 numpy array of the machine's byte order is read without calling into Python: its
    // memory as it is when C-contiguous, element by element in index order otherwise (a
    // Fortran-ordered array is contiguous too, but its memory holds the transpose).
    if let Ok(array) = value.cast::<PyArrayDyn<f64>>() {
        if let Ok(view) = array.try_readonly() {
            let data = match view.as_slice() {
                Ok(slice) if array.is_c_contiguous() => slice.to_vec(),
                _ => view.as_array().iter().copied().collect(),
            };
            return Ok(FloatArray {
                shape: array.shape().to_vec(),
                data,
            });
        }
    }
    // `numpy.asarray` keeps a number 0-dimensional (`ascontiguousarray` would make it shape (1,)),
    // so that a number where an array belongs is refused rather than read as a 1-vector.
    let py = value.py();
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    kwargs.set_item("order", "C")?;
    let converted = asarray(py)?
        .call((value,), Some(&kwargs))
        .map_err(|e| input_error(format!("{what} must be an array of numbers: {e}")))?;
    let array = converted.cast_into::<PyArrayDyn<f64>>()?;
    let shape = array.shape().to_vec();
    let data = array.readonly().as_slice()?.to_vec();
    Ok(FloatArray { shape, data })
}

/// Reads `value` as a numpy array of `dtype` (such as `"int64"` or `"bool"`), its elements in C
/// order whatever the memory layout, with its shape. Refuses arrays whose dtype kind (`b`, `i`,
/// `u`, `f`) is not among `kinds`, so that floats are never truncated to integers unseen.
pub fn typed_array<T: numpy::Element + Clone>(
    value: &Bound<'_, PyAny>,
    what: &str,
    dtype: &str,
    kinds: &str,
) -> PyResult<(Vec<usize>, Vec<T>)> {
    let py = value.py();
    let array = py
        .import("numpy")?
        .call_method1("asarray", (value,))
        .map_err(|e| input_error(format!("{what} must be an array: {e}")))?;
    let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
    if !kinds.contains(kind.as_str()) {
        let got = array.getattr("dtype")?.str()?.to_string();
        return Err(input_error(format!(
            "{what} must be an array of {dtype}, got dtype {got}"
        )));
    }
    let converted = ascontiguousarray(py)?.call1((array, dtype))?;
    let typed = converted.cast_into::<PyArrayDyn<T>>()?;
    let shape = typed.shape().to_vec();
    let data = typed.readonly().as_slice()?.to_vec();
    Ok((shape, data))
}

/// `numpy.asarray`, looked up once.
fn asarray(py: Python<'_>) -> PyResult<&Bound<'_, PyAny>> {
    static FUNCTION: pyo3::sync::PyOnceLock<Py<PyAny>> = pyo3::sync::PyOnceLock::new();
    FUNCTION
        .get_or_try_init(py, || {
            Ok::<_, PyErr>(py.import("numpy")?.getattr("asarray")?.unbind())
        })
        .map(|f| f.bind(py))
}

/// `numpy.ascontiguousarray`, looked up once.
pub fn ascontiguousarray(py: Python<'_>) -> PyResult<&Bound<'_, PyAny>> {
    static FUNCTION: pyo3::sync::PyOnceLock<Py<PyAny>> = pyo3::sync::PyOnceLock::new();
    FUNCTION
        .get_or_try_init(py, || {
            Ok::<_, PyErr>(py.import("numpy")?.getattr("ascontiguousarray")?.unbind())
        })
        .map(|f| f.bind(py))
}

/// Reads a 1-D float array of length `len`.
pub fn vector(value: &Bound<'_, PyAny>, what: &str, len: usize) -> PyResult<Vec<f64>> {
    let array = float_array(value, what)?;
    match array.shape.as_slice() {
        [n] if *n == len => Ok(array.data),
        [] => Err(input_error(format!(
            "{what} has the wrong shape: expected ({len},), got the single number {}",
            array.data.first().copied().unwrap_or(f64::NAN)
        ))),
        shape => Err(input_error(format!(
            "{what} has the wrong shape: expected ({len},), got {}",
            shape_text(shape)
        ))),
    }
}

/// Reads a 1-D float array of length `len` whose elements are all finite.
pub fn finite_vector(value: &Bound<'_, PyAny>, what: &str, len: usize) -> PyResult<Vec<f64>> {
    let values = vector(value, what, len)?;
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(input_error(format!(
            "{what}[{i}] is {}, but must be finite",
            values[i]
        ))),
        None => Ok(values),
    }
}

pub fn vector_to_py<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, values)
}

pub fn matrix4_to_py<'py>(py: Python<'py>, m: &Matrix4<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((4, 4), |(i, j)| m[(i, j)]).into_pyarray(py)
}

pub fn dmatrix_to_py<'py, R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    py: Python<'py>,
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// An integer argument in `min..=max`, from a Python int or anything with `__index__` (numpy
/// integers). A float, a bool, a string or an integer out of range is an `InputError` naming
/// the argument and the value (pyo3's own conversion would raise a bare `TypeError` or
/// `OverflowError`).
pub fn integer(value: &Bound<'_, PyAny>, what: &str, min: u64, max: u64) -> PyResult<u64> {
    let bad = |message: String| input_error(format!("{what} {message}"));
    if value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(bad(format!("must be an integer, got {value}")));
    }
    let index = value
        .py()
        .import("operator")?
        .call_method1("index", (value,))
        .map_err(|_| {
            bad(format!(
                "must be an integer, got {} ({})",
                value.repr().map(|r| r.to_string()).unwrap_or_default(),
                value.get_type().name().map(|n| n.to_string()).unwrap_or_default()
            ))
        })?;
    let range = if max == u64::MAX {
        format!("an integer >= {min}")
    } else {
        format!("an integer in {min}..={max}")
    };
    match index.extract::<u64>() {
        Ok(n) if (min..=max).contains(&n) => Ok(n),
        _ => Err(bad(format!("is {index}, but must be {range}"))),
    }
}

/// [`integer`] as a `usize`.
pub fn count(value: &Bound<'_, PyAny>, what: &str, min: usize, max: usize) -> PyResult<usize> {
    Ok(integer(value, what, min as u64, max as u64)? as usize)
}

/// The task axes left free, as Python gave them: a sequence of names, one name alone
/// (`free="yaw"`), or None for none.
pub fn axis_names(free: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(free) = free.filter(|f| !f.is_none()) else {
        return Ok(Vec::new());
    };
    if let Ok(name) = free.extract::<String>() {
        return Ok(vec![name]);
    }
    free.extract::<Vec<String>>().map_err(|_| {
        input_error(format!(
            "free must be task axis names (a str or a sequence of str, such as ['yaw']), got {}",
            repr(free)
        ))
    })
}

/// `repr(value)`, or a stand-in when even that fails.
pub fn repr(value: &Bound<'_, PyAny>) -> String {
    value
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "an unprintable object".into())
}

/// One of a fixed set of names (a `Literal[...]` in the stub), as its value.
pub fn choice<T: Copy>(name: &str, what: &str, options: &[(&str, T)]) -> PyResult<T> {
    options
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, value)| *value)
        .ok_or_else(|| {
            let valid: Vec<String> = options.iter().map(|(n, _)| format!("'{n}'")).collect();
            input_error(format!(
                "{what} must be one of {}; got '{name}'",
                valid.join(", ")
            ))
        })
}

/// The value of a core enum named `name` ([`basepose::Named`]: every name is written once, in
/// the core), or an `InputError` listing the valid names.
pub fn named<T: basepose::Named>(name: &str, what: &str) -> PyResult<T> {
    T::from_name(name).map_err(|_| {
        let valid: Vec<String> = T::VALUES.iter().map(|v| format!("'{}'", v.name())).collect();
        input_error(format!(
            "{what} must be one of {}; got '{name}'",
            valid.join(", ")
        ))
    })
}

/// A 4 x 4 homogeneous pose, checked to be rigid.
pub fn pose(value: &Bound<'_, PyAny>, what: &str) -> PyResult<basepose::Frame> {
    let array = float_array(value, what)?;
    if array.shape != [4, 4] {
        return Err(input_error(format!(
            "{what} must be a (4, 4) pose, got shape {}",
            shape_text(&array.shape)
        )));
    }
    let rows: [f64; 16] = array.data.try_into().unwrap_or([f64::NAN; 16]);
    guarded(|| basepose::Frame::from_homogeneous_rows(&rows, what))
}

/// An (N, 4, 4) stack of poses, each checked to be rigid (named `what[i]`), read without a
/// Python object per pose.
pub fn poses(value: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<basepose::Frame>> {
    let array = float_array(value, what)?;
    if array.shape.len() != 3 || array.shape[1..] != [4, 4] {
        return Err(input_error(format!(
            "{what} must be an (N, 4, 4) array of poses, got shape {}",
            shape_text(&array.shape)
        )));
    }
    array
        .data
        .chunks_exact(16)
        .enumerate()
        .map(|(i, rows)| {
            let rows: &[f64; 16] = rows.try_into().expect("chunks of 16");
            basepose::Frame::from_homogeneous_rows(rows, &format!("{what}[{i}]"))
                .map_err(|err| crate::errors::indexed(crate::errors::to_py_err(err), i))
        })
        .collect()
}
