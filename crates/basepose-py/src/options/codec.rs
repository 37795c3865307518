//! How one option crosses between Python and Rust: a codec per kind of value reads a Python
//! argument (an `InputError` naming the option when it does not fit) and writes the value as
//! the getters and `to_dict` return it.

use basepose::{Named, Score, SolverOptions};
use pyo3::prelude::*;
use pyo3::types::PyBool;
use pyo3::IntoPyObjectExt;

use super::PySolverOptions;
use crate::convert::{count, float_array, integer, named, repr, shape_text, vector, vector_to_py};
use crate::errors::input_error;

/// Reads and writes the option values of one kind, `T`.
pub trait Codec<T> {
    /// `value` as a `T`, or an `InputError` naming the option `name`.
    fn read(value: &Bound<'_, PyAny>, name: &str) -> PyResult<T>;
    /// `value` as Python sees it.
    fn write<'py>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>>;
}

/// A float: a Python number, not a bool.
pub struct Number;

impl Codec<f64> for Number {
    fn read(value: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
        if value.is_instance_of::<PyBool>() {
            return Err(input_error(format!("{name} must be a number, got {value}")));
        }
        value
            .extract::<f64>()
            .map_err(|_| input_error(format!("{name} must be a number, got {}", repr(value))))
    }
    fn write<'py>(py: Python<'py>, value: &f64) -> PyResult<Bound<'py, PyAny>> {
        value.into_bound_py_any(py)
    }
}

/// None, or a [`Number`].
pub struct OptionalNumber;

impl Codec<Option<f64>> for OptionalNumber {
    fn read(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Option<f64>> {
        match value.is_none() {
            true => Ok(None),
            false => Number::read(value, name).map(Some),
        }
    }
    fn write<'py>(py: Python<'py>, value: &Option<f64>) -> PyResult<Bound<'py, PyAny>> {
        value.into_bound_py_any(py)
    }
}

/// Exactly True or False.
pub struct Flag;

impl Codec<bool> for Flag {
    fn read(value: &Bound<'_, PyAny>, name: &str) -> PyResult<bool> {
        if !value.is_instance_of::<PyBool>() {
            return Err(input_error(format!(
                "{name} must be True or False, got {}",
                repr(value)
            )));
        }
        value.extract()
    }
    fn write<'py>(py: Python<'py>, value: &bool) -> PyResult<Bound<'py, PyAny>> {
        value.into_bound_py_any(py)
    }
}

/// An integer in `LO..=HI` (not a bool, not a float).
pub struct Count<const LO: usize, const HI: usize>;

impl<const LO: usize, const HI: usize> Codec<usize> for Count<LO, HI> {
    fn read(value: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
        count(value, name, LO, HI)
    }
    fn write<'py>(py: Python<'py>, value: &usize) -> PyResult<Bound<'py, PyAny>> {
        value.into_bound_py_any(py)
    }
}

/// A seed: any integer in `0..=2^64 - 1`.
pub struct Seed;

impl Codec<u64> for Seed {
    fn read(value: &Bound<'_, PyAny>, name: &str) -> PyResult<u64> {
        integer(value, name, 0, u64::MAX)
    }
    fn write<'py>(py: Python<'py>, value: &u64) -> PyResult<Bound<'py, PyAny>> {
        value.into_bound_py_any(py)
    }
}

/// A 1-D array of numbers, of any length; a numpy array in Python.
pub struct Floats;

impl Codec<Vec<f64>> for Floats {
    fn read(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
        if value.is_instance_of::<PyBool>() {
            return Err(input_error(format!("{name} must be a 1-D array, got {value}")));
        }
        let array = float_array(value, name)?;
        match array.shape.as_slice() {
            [_] => Ok(array.data),
            [] => Err(input_error(format!(
                "{name} must be a 1-D array, got the single number {}",
                array.data[0]
            ))),
            shape => Err(input_error(format!(
                "{name} must be a 1-D array, got shape {}",
                shape_text(shape)
            ))),
        }
    }
    fn write<'py>(py: Python<'py>, value: &Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
        Ok(vector_to_py(py, value).into_any())
    }
}

/// None, or one number per DoF (a 1-D array, its length checked against the robot at solve
/// time).
pub struct Weights;

impl Codec<Option<Vec<f64>>> for Weights {
    fn read(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Option<Vec<f64>>> {
        if value.is_none() {
            return Ok(None);
        }
        let array = float_array(value, name)?;
        match array.shape.as_slice() {
            [_] => Ok(Some(array.data)),
            [] => Err(input_error(format!(
                "{name} must be one positive number per DoF (a 1-D array), got the single number {}",
                array.data[0]
            ))),
            shape => Err(input_error(format!(
                "{name} must be a 1-D array, one per DoF, got shape {}",
                shape_text(shape)
            ))),
        }
    }
    fn write<'py>(py: Python<'py>, value: &Option<Vec<f64>>) -> PyResult<Bound<'py, PyAny>> {
        value.as_ref().map(|w| vector_to_py(py, w)).into_bound_py_any(py)
    }
}

/// One number for all six task rows, or six of them; an array of six in Python.
pub struct TaskGain;

impl Codec<[f64; 6]> for TaskGain {
    fn read(value: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 6]> {
        Ok(match scalar_or_array(value, name)? {
            Ok(k) => [k; 6],
            Err(_) => {
                let k = vector(value, name, 6)?;
                [k[0], k[1], k[2], k[3], k[4], k[5]]
            }
        })
    }
    fn write<'py>(py: Python<'py>, value: &[f64; 6]) -> PyResult<Bound<'py, PyAny>> {
        Ok(vector_to_py(py, value).into_any())
    }
}

/// One number for every bounded joint, or one per DoF (an array, its length checked against
/// the robot at solve time).
pub struct JointLimitGain;

impl Codec<basepose::JointLimitGain> for JointLimitGain {
    fn read(value: &Bound<'_, PyAny>, name: &str) -> PyResult<basepose::JointLimitGain> {
        Ok(match scalar_or_array(value, name)? {
            Ok(k) => basepose::JointLimitGain::Uniform(k),
            Err(k) => basepose::JointLimitGain::PerDof(k),
        })
    }
    fn write<'py>(py: Python<'py>, value: &basepose::JointLimitGain) -> PyResult<Bound<'py, PyAny>> {
        match value {
            basepose::JointLimitGain::Uniform(k) => k.into_bound_py_any(py),
            basepose::JointLimitGain::PerDof(k) => Ok(vector_to_py(py, k).into_any()),
        }
    }
}

/// One number for every element (`Ok`), or a 1-D array of any length (`Err`).
fn scalar_or_array(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Result<f64, Vec<f64>>> {
    if value.is_instance_of::<PyBool>() {
        return Err(input_error(format!(
            "{name} must be a number or an array, got {value}"
        )));
    }
    if let Ok(scalar) = value.extract::<f64>() {
        return Ok(Ok(scalar));
    }
    let array = float_array(value, name)?;
    match array.shape.as_slice() {
        [_] => Ok(Err(array.data)),
        shape => Err(input_error(format!(
            "{name} must be a number or a 1-D array, got shape {}",
            shape_text(shape)
        ))),
    }
}

/// A [`Score`] by its name.
pub struct ScoreName;

impl Codec<Score> for ScoreName {
    fn read(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Score> {
        match value.extract::<String>() {
            Ok(score) => named::<Score>(&score, name),
            Err(_) => Err(input_error(format!(
                "{name} must be 'manipulability' or 'joint_limits', got {}",
                repr(value)
            ))),
        }
    }
    fn write<'py>(py: Python<'py>, value: &Score) -> PyResult<Bound<'py, PyAny>> {
        value.name().into_bound_py_any(py)
    }
}

/// A `SolverOptions` object (the options of a search's per-candidate IK).
pub struct Ik;

impl Codec<SolverOptions> for Ik {
    fn read(value: &Bound<'_, PyAny>, name: &str) -> PyResult<SolverOptions> {
        value
            .cast::<PySolverOptions>()
            .map(|o| o.get().inner.clone())
            .map_err(|_| input_error(format!("{name} must be a SolverOptions, got {}", repr(value))))
    }
    fn write<'py>(py: Python<'py>, value: &SolverOptions) -> PyResult<Bound<'py, PyAny>> {
        PySolverOptions { inner: value.clone() }.into_bound_py_any(py)
    }
}
