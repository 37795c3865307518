//! numpy in, numpy out: turning Python arguments into Rust values, with errors that name the
//! argument and its shape.

use nalgebra::Matrix4;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::raise;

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
    let py = value.py();
    let converted = ascontiguousarray(py)?
        .call1((value, "float64"))
        .map_err(|e| raise("InputError", format!("{what} must be an array of numbers: {e}")))?;
    let array = converted.cast_into::<PyArrayDyn<f64>>()?;
    let shape = array.shape().to_vec();
    let data = array.readonly().as_slice()?.to_vec();
    Ok(FloatArray { shape, data })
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
    if array.shape != [len] {
        return Err(raise(
            "InputError",
            format!(
                "{what} has the wrong shape: expected ({len},), got {}",
                shape_text(&array.shape)
            ),
        ));
    }
    Ok(array.data)
}

/// Reads a 1-D float array of length `len` whose elements are all finite.
pub fn finite_vector(value: &Bound<'_, PyAny>, what: &str, len: usize) -> PyResult<Vec<f64>> {
    let values = vector(value, what, len)?;
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(raise(
            "InputError",
            format!("{what}[{i}] is {}, but must be finite", values[i]),
        )),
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

/// A count or seed from Python: a negative number is an `InputError` naming the argument (as
/// `usize` or `u64` parameters, pyo3 would raise a bare `OverflowError`).
pub fn non_negative<T: TryFrom<i64>>(value: i64, what: &str) -> PyResult<T> {
    T::try_from(value).map_err(|_| {
        crate::errors::raise(
            "InputError",
            format!("{what} is {value}, but must be a non-negative integer"),
        )
    })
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
        crate::errors::raise(
            "InputError",
            format!(
                "free must be task axis names (a str or a sequence of str, such as ['yaw']), got {}",
                free.repr()
                    .map(|r| r.to_string())
                    .unwrap_or_else(|_| "an unprintable object".into())
            ),
        )
    })
}
