//! Python bindings of basepose: the native module `basepose._basepose`.
//!
//! Thin wrappers only: every function converts its Python arguments first, releases the GIL for
//! the Rust work that can take long (solves, batches, searches, map loading and inflation of the
//! grid; the few-microsecond queries keep it), and maps `basepose::Error` onto the exception
//! classes of `errors`.

mod approach;
mod baselines;
mod choice;
mod convert;
mod costmap;
mod errors;
mod interrupt;
mod load;
mod options;
mod region;
mod robot;
mod scene;
mod shapes;
mod shared;
mod solution;
mod solve;
mod tolerance;
mod travel;

use pyo3::prelude::*;

/// Empties basepose's process-wide caches: the convex hulls of mesh files, kept by file content
/// and scale (at most 256 MiB of them, the least recently used dropped first). Robots and scenes
/// keep the hulls they hold; the next load of a mesh reads and hulls it again.
#[pyfunction]
fn clear_caches() {
    basepose::clear_hull_cache();
}

#[pymodule]
fn _basepose(module: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(module)?;
    module.add_class::<robot::PyRobot>()?;
    module.add_class::<options::PySolverOptions>()?;
    module.add_class::<options::PyGridSearchOptions>()?;
    module.add_class::<options::PyPopulationSearchOptions>()?;
    module.add_class::<solution::PySolution>()?;
    module.add_class::<solution::PyBatchSolution>()?;
    module.add_function(wrap_pyfunction!(solve::solve, module)?)?;
    module.add_function(wrap_pyfunction!(solve::solve_many, module)?)?;
    module.add_function(wrap_pyfunction!(solve::default_start, module)?)?;
    module.add_function(wrap_pyfunction!(tolerance::tolerated_base_error, module)?)?;
    module.add_function(wrap_pyfunction!(tolerance::check_base_tolerance, module)?)?;
    module.add_function(wrap_pyfunction!(approach::approach_path, module)?)?;
    module.add_class::<baselines::PyBaselineResult>()?;
    module.add_function(wrap_pyfunction!(baselines::grid_search, module)?)?;
    module.add_function(wrap_pyfunction!(baselines::population_search, module)?)?;
    module.add_class::<costmap::PyCostmap>()?;
    module.add_class::<costmap::PyInitialPose>()?;
    module.add_class::<costmap::PyPoseSamples>()?;
    module.add_function(wrap_pyfunction!(costmap::initial_pose, module)?)?;
    module.add_class::<choice::PyCandidate>()?;
    module.add_class::<choice::PyChoice>()?;
    module.add_function(wrap_pyfunction!(choice::solve_best, module)?)?;
    module.add_class::<shared::PySharedBaseSolution>()?;
    module.add_function(wrap_pyfunction!(shared::solve_shared_base, module)?)?;
    module.add_class::<travel::PyTravelField>()?;
    module.add_class::<scene::PyScene>()?;
    module.add_class::<shapes::PyContact>()?;
    module.add_class::<shapes::PyPosedShape>()?;
    module.add_class::<shapes::PySampledPairs>()?;
    module.add_function(wrap_pyfunction!(clear_caches, module)?)?;
    // Set, not added: `add_*` would list it in `__all__`, and it is only for unpickling.
    module.setattr(
        "_robot_from_state",
        wrap_pyfunction!(load::robot_from_state, module)?,
    )?;
    module.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
