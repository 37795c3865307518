//! `basepose.TravelField`: the drives from the robot's position over an inflated costmap.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;

use crate::convert::finite_vector;
use crate::costmap::{query, PyCostmap};
use crate::errors::{guarded, input_error};

/// The length of the shortest drive over an inflated costmap from the robot's position to every
/// point: through free cells (a cell is free when its centre is; to its 8 neighbours, diagonals
/// only when both cells beside them are free, so a drive never cuts a corner), at most 8% above
/// the straight line on open floor and never below it. What ``solve_best(rank="travel")`` ranks
/// by; the cells with a finite distance are the region ``reachable_from`` keeps the base in.
///
/// Computed by Dijkstra once per costmap and start cell and kept with the costmap (the most recent
/// 8 start cells).
///
/// Args:
///     costmap: The (inflated) costmap, e.g. ``Costmap.inflate(robot, 0.05)``.
///     current_base: Where the base stands now, (x, y) or (x, y, theta).
///
/// Raises:
///     InputError: A bad costmap or position.
///     StartPoseError: ``current_base`` is not free on the costmap.
#[pyclass(frozen, module = "basepose", name = "TravelField")]
#[derive(Debug)]
pub struct PyTravelField {
    inner: basepose::TravelField,
}

#[pymethods]
impl PyTravelField {
    #[new]
    fn new(py: Python<'_>, costmap: &Bound<'_, PyAny>, current_base: &Bound<'_, PyAny>) -> PyResult<Self> {
        let map = PyCostmap::argument(Some(costmap))?
            .ok_or_else(|| input_error("costmap must be a basepose.Costmap, got None".to_string()))?;
        let position = crate::convert::float_array(current_base, "current_base")?;
        let position = match position.shape.as_slice() {
            [3] => finite_vector(current_base, "current_base", 3)?,
            _ => finite_vector(current_base, "current_base", 2)?,
        };
        let from = [position[0], position[1]];
        let inner = py.detach(|| guarded(|| basepose::TravelField::new(&map, from)))?;
        Ok(PyTravelField { inner })
    }

    /// The start position ``(x, y)``.
    #[getter]
    fn current_base(&self) -> (f64, f64) {
        let [x, y] = self.inner.from();
        (x, y)
    }

    /// The drive's length (m) to each point; ``inf`` where no drive leads (an obstacle, another
    /// region, outside the map).
    ///
    /// Args:
    ///     x: Numbers or arrays (broadcast), m.
    ///     y: Numbers or arrays, m.
    ///
    /// Returns:
    ///     float | numpy.ndarray: A number, or an array of the broadcast shape.
    fn distance<'py>(&self, x: &Bound<'py, PyAny>, y: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let field = &self.inner;
        query(x, y, |a, b| field.distance_to(a, b))
    }

    /// The drive to (x, y): the start, the free cell centres it passes, and (x, y).
    ///
    /// Returns:
    ///     numpy.ndarray | None: An (M, 2) array of points, or None where no drive leads.
    fn path<'py>(&self, py: Python<'py>, x: f64, y: f64) -> Option<Bound<'py, PyArray2<f64>>> {
        let points = self.inner.path_to(x, y)?;
        Some(Array2::from_shape_fn((points.len(), 2), |(i, j)| points[i][j]).into_pyarray(py))
    }

    /// Whether each cell can be driven to, (height, width) bool, row 0 the lowest y.
    #[getter]
    fn reachable<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<bool>> {
        let width = self.inner.costmap().width();
        let d = self.inner.cell_distances();
        Array2::from_shape_fn((d.len() / width, width), |(r, c)| d[r * width + c].is_finite())
            .into_pyarray(py)
    }

    /// The drive's length (m) from the start cell's centre to each cell centre, (height,
    /// width), ``inf`` where no drive leads; row 0 the lowest y.
    #[getter]
    fn cell_distances<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let width = self.inner.costmap().width();
        let d = self.inner.cell_distances();
        Array2::from_shape_fn((d.len() / width, width), |(r, c)| d[r * width + c]).into_pyarray(py)
    }

    fn __repr__(&self) -> String {
        let [x, y] = self.inner.from();
        let cells = self
            .inner
            .cell_distances()
            .iter()
            .filter(|d| d.is_finite())
            .count();
        format!("TravelField(current_base=({x:.3}, {y:.3}), {cells} reachable cells)")
    }
}
