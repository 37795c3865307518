//! Python bindings of basepose: the native module `basepose._basepose`.
//!
//! Thin wrappers only: every function converts its Python arguments first, releases the GIL for
//! the Rust work, and maps `basepose::Error` onto the exception classes of [`errors`].

mod convert;
mod costmap;
mod errors;
mod robot;

use pyo3::prelude::*;

#[pymodule]
fn _basepose(module: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(module)?;
    module.add_class::<robot::PyRobot>()?;
    module.add_class::<costmap::PyCostmap>()?;
    module.add_class::<costmap::PyInitialPose>()?;
    module.add_class::<costmap::PyPoseSamples>()?;
    module.add_function(wrap_pyfunction!(costmap::initial_pose, module)?)?;
    module.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
