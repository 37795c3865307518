//! `basepose.Costmap` and `basepose.initial_pose`: thin wrappers over `basepose::Costmap` and
//! `basepose::initial_pose`.

use std::path::PathBuf;
use std::sync::Arc;

use basepose::{Arm, Costmap, Error, Footprint, InitialPoseOptions};
use numpy::ndarray::{Array2, ArrayD, IxDyn};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::IntoPyObjectExt;

use crate::convert::{
    ascontiguousarray, count, finite_vector, float_array, named, repr, shape_text, vector, vector_to_py,
};
use crate::errors::{guarded, input_error, to_py_err};

/// An occupancy grid in ROS conventions with an exact distance field, optionally inflated by a
/// footprint radius and safety margin; answers whether the base centre may stand at a point.
///
/// Row 0 is the lowest y (nav_msgs/OccupancyGrid layout); unknown cells and everything outside the
/// map are obstacles. Immutable; build one with :meth:`Costmap.from_array` or
/// :meth:`Costmap.from_ros_map`, then :meth:`Costmap.inflate` it.
#[pyclass(frozen, module = "basepose", name = "Costmap")]
#[derive(Debug)]
pub struct PyCostmap {
    pub inner: Arc<Costmap>,
}

impl PyCostmap {
    /// `costmap=` as Python gave it: a `Costmap`, None, or an `InputError` naming what it got.
    pub fn argument(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Arc<Costmap>>> {
        match value.filter(|v| !v.is_none()) {
            None => Ok(None),
            Some(v) => v
                .cast::<PyCostmap>()
                .map(|c| Some(Arc::clone(&c.get().inner)))
                .map_err(|_| {
                    input_error(format!(
                        "costmap must be a basepose.Costmap or None, got {}",
                        repr(v)
                    ))
                }),
        }
    }
}

/// `numpy.asarray(value)` with its dtype kind (`b`, `i`, `u`, `f`, ...) and shape.
fn numpy_array<'py>(
    value: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<(Bound<'py, PyAny>, String, Vec<usize>)> {
    let array = value
        .py()
        .import("numpy")?
        .call_method1("asarray", (value,))
        .map_err(|e| input_error(format!("{what} must be an array: {e}")))?;
    let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
    let shape: Vec<usize> = array.getattr("shape")?.extract()?;
    Ok((array, kind, shape))
}

fn contiguous<'py, T: numpy::Element + Clone>(array: &Bound<'py, PyAny>, dtype: &str) -> PyResult<Vec<T>> {
    let converted = ascontiguousarray(array.py())?.call1((array, dtype))?;
    let typed = converted.cast_into::<PyArrayDyn<T>>()?;
    let data = typed.readonly().as_slice()?.to_vec();
    Ok(data)
}

/// Occupancy values from an integer array, refusing anything outside -1..=100 before narrowing.
/// The range is checked by numpy on the array as it is, so the grid is copied once, as int8.
fn occupancy_values(array: &Bound<'_, PyAny>) -> PyResult<Vec<i8>> {
    if array.getattr("size")?.extract::<usize>()? == 0 {
        return Ok(Vec::new()); // the grid's own check names the empty shape
    }
    let numpy = array.py().import("numpy")?;
    let low: i64 = numpy.call_method1("min", (array,))?.extract().unwrap_or(i64::MIN);
    let high: i64 = numpy.call_method1("max", (array,))?.extract().unwrap_or(i64::MAX);
    if low < -1 || high > 100 {
        // The error path only: find the first bad value in C order, for the message.
        let flat = array.call_method0("ravel")?;
        let below = numpy.call_method1("less", (&flat, -1))?;
        let above = numpy.call_method1("greater", (&flat, 100))?;
        let bad = numpy.call_method1(
            "flatnonzero",
            (numpy.call_method1("logical_or", (below, above))?,),
        )?;
        let index: usize = bad.get_item(0)?.extract()?;
        let value = flat.get_item(index)?;
        let value = value
            .extract::<i64>()
            .unwrap_or(if low < -1 { i64::MIN } else { i64::MAX });
        return Err(to_py_err(Error::OccupancyOutOfRange { index, value }));
    }
    contiguous(array, "int8")
}

/// A float radius, or an (N, 2) polygon of points in the base frame.
fn footprint(value: &Bound<'_, PyAny>) -> PyResult<Footprint> {
    // A Robot gives its base's footprint (from the collision geometry of its root link).
    if let Ok(robot) = value.cast::<crate::robot::PyRobot>() {
        return guarded(|| robot.get().inner.base_footprint());
    }
    // Python and numpy numbers (and 0-d arrays) are radii; sequences and arrays are polygons.
    // A bool is an int to Python, but `inflate(True)` is a mistake, not a radius of 1 m.
    if value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(input_error(format!(
            "footprint must be a radius, an (N, 2) polygon or a Robot, got {value}"
        )));
    }
    if let Ok(radius) = value.extract::<f64>() {
        return guarded(|| Footprint::circle(radius));
    }
    let array = float_array(value, "footprint")?;
    match array.shape.as_slice() {
        [_, 2] => {
            let points: Vec<[f64; 2]> = array.data.chunks_exact(2).map(|p| [p[0], p[1]]).collect();
            guarded(|| Footprint::polygon(&points))
        }
        shape => Err(input_error(format!(
            "footprint must be a radius or an (N, 2) array of points, got an array of shape {}",
            shape_text(shape)
        ))),
    }
}

/// Applies `f` to scalar x, y (returning a scalar) or to broadcast arrays (returning an array).
pub fn query<'py, T>(
    x: &Bound<'py, PyAny>,
    y: &Bound<'py, PyAny>,
    f: impl Fn(f64, f64) -> T + Send + Sync,
) -> PyResult<Bound<'py, PyAny>>
where
    T: numpy::Element + Send + IntoPyObject<'py>,
{
    let py = x.py();
    if let (Ok(xs), Ok(ys)) = (x.extract::<f64>(), y.extract::<f64>()) {
        return f(xs, ys).into_bound_py_any(py);
    }
    let numpy = py.import("numpy")?;
    let pair = numpy.call_method1("broadcast_arrays", (x, y)).map_err(|e| {
        input_error(format!(
            "x and y must be numbers or arrays of the same shape: {e}"
        ))
    })?;
    let xs = float_array(&pair.get_item(0)?, "x")?;
    let ys = float_array(&pair.get_item(1)?, "y")?;
    let values: Vec<T> = py.detach(|| xs.data.iter().zip(&ys.data).map(|(&a, &b)| f(a, b)).collect());
    let array = ArrayD::from_shape_vec(IxDyn(&xs.shape), values).map_err(|e| {
        crate::errors::raise(
            crate::errors::Class::InternalError,
            format!("internal error (please report it): {e}"),
        )
    })?;
    Ok(array.into_pyarray(py).into_any())
}

fn grid_to_py<'py, T: numpy::Element + Clone>(
    py: Python<'py>,
    map: &Costmap,
    values: &[T],
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let array = Array2::from_shape_vec((map.height(), map.width()), values.to_vec()).map_err(|e| {
        crate::errors::raise(
            crate::errors::Class::InternalError,
            format!("internal error (please report it): {e}"),
        )
    })?;
    Ok(array.into_pyarray(py))
}

#[pymethods]
impl PyCostmap {
    /// A costmap from a 2-D array in OccupancyGrid layout (row 0 the lowest y, x along columns).
    ///
    /// Cells with occupancy >= 65 (map_server's default ``occupied_thresh``) and unknown cells are
    /// obstacles; so is everything outside the map. The exact Euclidean distance field is computed
    /// once, here.
    ///
    /// Args:
    ///     data: A (height, width) array: integer occupancy 0..100 and -1 for unknown, or booleans
    ///         (True = obstacle); at most 2^28 cells.
    ///     resolution: Metres per cell.
    ///     origin: The (x, y) of the lower-left corner of cell (0, 0), metres.
    ///
    /// Returns:
    ///     Costmap: The map, not inflated (``inflate`` it by the robot's footprint).
    ///
    /// Raises:
    ///     CostmapError: An empty or too large grid, a bad resolution or origin, occupancy outside
    ///         -1..100.
    ///     OutOfMemoryError: The distance field does not fit in memory.
    ///     InputError: data that is not a 2-D integer or bool array.
    #[staticmethod]
    #[pyo3(
        signature = (data, resolution, origin = None),
        text_signature = "(data, resolution, origin=(0.0, 0.0))"
    )]
    fn from_array(
        py: Python<'_>,
        data: &Bound<'_, PyAny>,
        resolution: f64,
        origin: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (array, kind, shape) = numpy_array(data, "data")?;
        let [height, width] = shape[..] else {
            return Err(input_error(format!(
                "data must be a 2-D array (height, width), got shape {}",
                shape_text(&shape)
            )));
        };
        // Refused before the grid is copied or converted.
        if !matches!(width.checked_mul(height), Some(cells) if cells <= basepose::MAX_CELLS) {
            return Err(to_py_err(Error::CostmapTooLarge {
                width,
                height,
                limit: basepose::MAX_CELLS,
            }));
        }
        let origin = match origin {
            Some(origin) => {
                let origin = vector(origin, "origin", 2)?;
                [origin[0], origin[1]]
            }
            None => [0.0, 0.0],
        };
        let map = match kind.as_str() {
            "b" => {
                let cells: Vec<bool> = contiguous(&array, "bool")?;
                py.detach(|| guarded(|| Costmap::from_bools(width, height, resolution, origin, &cells)))?
            }
            "i" | "u" => {
                let cells = occupancy_values(&array)?;
                py.detach(|| guarded(|| Costmap::from_occupancy(width, height, resolution, origin, &cells)))?
            }
            _ => {
                let dtype = array.getattr("dtype")?.str()?.to_string();
                return Err(input_error(format!(
                    "data must have an integer (occupancy -1..100) or bool dtype, got {dtype}"
                )));
            }
        };
        Ok(PyCostmap { inner: Arc::new(map) })
    }

    /// Loads a ROS map_server map: the YAML file and the PGM or PNG image it names, read as nav2's
    /// map_server reads them (trinary, scale or raw mode; thresholds, negate, origin).
    ///
    /// Args:
    ///     yaml_path: The map's YAML file.
    ///
    /// Returns:
    ///     Costmap: The map, not inflated.
    ///
    /// Raises:
    ///     FileReadError: The YAML or image is missing, not a regular file, or too large.
    ///     MapFileError: Malformed YAML (aliases are refused) or image, a missing or bad key, a
    ///         non-zero origin yaw.
    #[staticmethod]
    fn from_ros_map(py: Python<'_>, yaml_path: PathBuf) -> PyResult<Self> {
        let map = py.detach(|| guarded(|| Costmap::from_ros_map(&yaml_path)))?;
        Ok(PyCostmap { inner: Arc::new(map) })
    }

    /// The map inflated by the footprint's circumscribed radius plus a safety margin (the paper's
    /// section II-E). The inflation replaces any earlier one; the grid is shared, not copied.
    ///
    /// Args:
    ///     footprint_or_radius: A radius (> 0, m), an (N, 2) polygon (N >= 3) in the base frame
    ///         whose farthest vertex from the base centre gives the radius, or a Robot (its
    ///         ``base_footprint()``).
    ///     safety_margin: Added to the radius (m, >= 0).
    ///
    /// Returns:
    ///     Costmap: The inflated map.
    ///
    /// Raises:
    ///     InputError: A bad radius, polygon or margin.
    ///     UrdfError: A robot without a base footprint.
    #[pyo3(signature = (footprint_or_radius, safety_margin = 0.0))]
    fn inflate(&self, footprint_or_radius: &Bound<'_, PyAny>, safety_margin: f64) -> PyResult<Self> {
        let footprint = footprint(footprint_or_radius)?;
        let map = guarded(|| self.inner.inflate_footprint(&footprint, safety_margin))?;
        Ok(PyCostmap { inner: Arc::new(map) })
    }

    /// Whether the base centre may stand at (x, y): inside the map, not in an obstacle, and its
    /// ``clearance`` more than ``inflation_radius``, so that no free point is closer than that to
    /// any obstacle cell's area.
    ///
    /// Args:
    ///     x: Numbers or arrays (broadcast against each other), m.
    ///     y: Numbers or arrays, m.
    ///
    /// Returns:
    ///     bool | numpy.ndarray: A bool, or a bool array of the broadcast shape.
    fn is_free<'py>(&self, x: &Bound<'py, PyAny>, y: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let map = &self.inner;
        query(x, y, |a, b| map.is_free(a, b))
    }

    /// The distance field at the point's cell: metres from the cell's centre to the nearest
    /// obstacle cell centre (0 in obstacles and outside the map).
    ///
    /// Args:
    ///     x: Numbers or arrays (broadcast), m.
    ///     y: Numbers or arrays, m.
    ///
    /// Returns:
    ///     float | numpy.ndarray: A number, or an array of the broadcast shape.
    fn distance<'py>(&self, x: &Bound<'py, PyAny>, y: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let map = &self.inner;
        query(x, y, |a, b| map.distance(a, b))
    }

    /// A lower bound on the distance from the point to every obstacle cell's area (and to the
    /// map's outside): ``distance`` less the point's distance from its cell centre, less half a
    /// cell diagonal; 0 in obstacles and outside the map. Never more than the true distance.
    ///
    /// Args:
    ///     x: Numbers or arrays (broadcast), m.
    ///     y: Numbers or arrays, m.
    ///
    /// Returns:
    ///     float | numpy.ndarray: A number, or an array of the broadcast shape.
    fn clearance<'py>(&self, x: &Bound<'py, PyAny>, y: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let map = &self.inner;
        query(x, y, |a, b| map.clearance(a, b))
    }

    /// 1 where not free, else ``exp(-3 * (clearance - inflation_radius))``: lower with more
    /// clearance (the initial pose prefers low cost).
    ///
    /// Args:
    ///     x: Numbers or arrays (broadcast), m.
    ///     y: Numbers or arrays, m.
    ///
    /// Returns:
    ///     float | numpy.ndarray: A number in (0, 1], or an array of the broadcast shape.
    fn cost<'py>(&self, x: &Bound<'py, PyAny>, y: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let map = &self.inner;
        query(x, y, |a, b| map.cost(a, b))
    }

    /// The bisection of the paper's section II-E: the largest fraction of a base step that keeps
    /// the base free. Finds a boundary crossing, not necessarily the first.
    ///
    /// Args:
    ///     start: The step's (x, y), assumed free.
    ///     end: Where the step would end, (x, y).
    ///     tolerance: How finely to bisect, metres along the step.
    ///
    /// Returns:
    ///     float: s in [0, 1] such that ``start + s (end - start)`` is free; 1.0 if ``end`` is.
    ///
    /// Raises:
    ///     InputError: A point that is not finite, or a tolerance that is not positive.
    #[pyo3(signature = (start, end, tolerance = 1e-3))]
    fn free_fraction(
        &self,
        start: &Bound<'_, PyAny>,
        end: &Bound<'_, PyAny>,
        tolerance: f64,
    ) -> PyResult<f64> {
        let start = finite_vector(start, "start", 2)?;
        let end = finite_vector(end, "end", 2)?;
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(input_error(format!(
                "tolerance is {tolerance}, but must be a positive number of metres"
            )));
        }
        Ok(self
            .inner
            .free_fraction([start[0], start[1]], [end[0], end[1]], tolerance))
    }

    /// Cells per row (along x).
    #[getter]
    fn width(&self) -> usize {
        self.inner.width()
    }

    /// Rows (along y).
    #[getter]
    fn height(&self) -> usize {
        self.inner.height()
    }

    /// Metres per cell.
    #[getter]
    fn resolution(&self) -> f64 {
        self.inner.resolution()
    }

    /// The (x, y) of the lower-left corner of cell (0, 0).
    #[getter]
    fn origin(&self) -> (f64, f64) {
        let [x, y] = self.inner.origin();
        (x, y)
    }

    /// Footprint radius plus safety margin; 0 if not inflated.
    #[getter]
    fn inflation_radius(&self) -> f64 {
        self.inner.inflation_radius()
    }

    /// The occupancy, int8 of shape (height, width), row 0 the lowest y: 0..100, -1 unknown.
    #[getter]
    fn occupancy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i8>>> {
        grid_to_py(py, &self.inner, self.inner.occupancy())
    }

    /// The obstacle cells, bool (height, width): occupancy at or above map_server's threshold
    /// (65, i.e. 0.65), before inflation.
    #[getter]
    fn occupied<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let cells: Vec<bool> = self
            .inner
            .occupancy()
            .iter()
            .map(|&v| v >= basepose::OCCUPIED_THRESHOLD)
            .collect();
        grid_to_py(py, &self.inner, &cells)
    }

    /// The unknown cells (occupancy -1), bool (height, width).
    #[getter]
    fn unknown<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let cells: Vec<bool> = self.inner.occupancy().iter().map(|&v| v < 0).collect();
        grid_to_py(py, &self.inner, &cells)
    }

    /// Metres from each cell centre to the nearest obstacle cell centre, float64 (height, width).
    #[getter]
    fn distance_field<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        grid_to_py(py, &self.inner, self.inner.distance_field())
    }

    /// ``(xmin, xmax, ymin, ymax)`` in metres, e.g. for matplotlib's ``imshow(..., origin="lower")``.
    #[getter]
    fn extent(&self) -> (f64, f64, f64, f64) {
        let [a, b, c, d] = self.inner.extent();
        (a, b, c, d)
    }

    /// Rebuilds a costmap from the data it pickles as (see ``__reduce__``): the occupancy as
    /// bytes (int8, OccupancyGrid layout), the grid's size, resolution and origin, and the
    /// inflation radius. The distance field is computed anew, exactly as before.
    #[staticmethod]
    fn _from_grid(
        py: Python<'_>,
        occupancy: &[u8],
        width: usize,
        height: usize,
        resolution: f64,
        origin: (f64, f64),
        inflation_radius: f64,
    ) -> PyResult<Self> {
        let cells: Vec<i8> = occupancy.iter().map(|&b| i8::from_ne_bytes([b])).collect();
        let map = py.detach(|| {
            guarded(|| {
                Costmap::from_occupancy(width, height, resolution, [origin.0, origin.1], &cells)?
                    .inflate(inflation_radius, 0.0)
            })
        })?;
        Ok(PyCostmap { inner: Arc::new(map) })
    }

    /// Pickles through the costmap's own data: occupancy, size, resolution, origin and inflation
    /// radius (``Costmap._from_grid``).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let py = slf.py();
        let m = &slf.get().inner;
        let bytes: Vec<u8> = m.occupancy().iter().map(|v| v.to_ne_bytes()[0]).collect();
        let [ox, oy] = m.origin();
        let args = (
            pyo3::types::PyBytes::new(py, &bytes),
            m.width(),
            m.height(),
            m.resolution(),
            (ox, oy),
            m.inflation_radius(),
        );
        Ok((
            slf.get_type().getattr("_from_grid")?,
            args.into_pyobject(py)?.into_any(),
        ))
    }

    fn __repr__(&self) -> String {
        let m = &self.inner;
        let [ox, oy] = m.origin();
        format!(
            "Costmap(width={}, height={}, resolution={:?}, origin=({ox:?}, {oy:?}), inflation_radius={:?})",
            m.width(),
            m.height(),
            m.resolution(),
            m.inflation_radius()
        )
    }
}

#[derive(Debug)]
/// The samples of :func:`initial_pose`, one array entry per heading (for plotting Fig. 16).
#[pyclass(frozen, module = "basepose", name = "PoseSamples")]
pub struct PyPoseSamples {
    samples: Vec<basepose::PoseSample>,
}

impl PyPoseSamples {
    fn column<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&basepose::PoseSample) -> f64,
    ) -> Bound<'py, PyArray1<f64>> {
        let values: Vec<f64> = self.samples.iter().map(f).collect();
        vector_to_py(py, &values)
    }
}

#[pymethods]
impl PyPoseSamples {
    /// Base x of each sample.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.x)
    }

    /// Base y of each sample.
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.y)
    }

    /// Base heading of each sample, in (-pi, pi].
    #[getter]
    fn theta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.theta)
    }

    /// Whether each sample's base centre is free.
    #[getter]
    fn free<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let values: Vec<bool> = self.samples.iter().map(|s| s.free).collect();
        PyArray1::from_vec(py, values)
    }

    /// Clearance (``Costmap.clearance``) of each sample.
    #[getter]
    fn distance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.distance)
    }

    /// Costmap cost of each sample.
    #[getter]
    fn cost<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.cost)
    }

    fn __len__(&self) -> usize {
        self.samples.len()
    }

    fn __repr__(&self) -> String {
        let free = self.samples.iter().filter(|s| s.free).count();
        format!("PoseSamples({} samples, {free} free)", self.samples.len())
    }
}

/// The result of :func:`initial_pose`.
#[derive(Debug)]
#[pyclass(frozen, module = "basepose", name = "InitialPose")]
pub struct PyInitialPose {
    inner: basepose::InitialPose,
    samples: Py<PyPoseSamples>,
}

#[pymethods]
impl PyInitialPose {
    /// The chosen base pose ``[x, y, theta]``.
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, &self.inner.pose)
    }

    /// The index of the chosen sample.
    #[getter]
    fn chosen(&self) -> usize {
        self.inner.chosen
    }

    /// The radius of the sample circle, ``hypot(x_offset, y_offset)``.
    #[getter]
    fn radius(&self) -> f64 {
        self.inner.radius
    }

    /// Every sample: arrays ``x``, ``y``, ``theta``, ``free``, ``distance``, ``cost``.
    #[getter]
    fn samples(&self, py: Python<'_>) -> Py<PyPoseSamples> {
        self.samples.clone_ref(py)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let [x, y, theta] = self.inner.pose;
        format!(
            "InitialPose(pose=[{x:.4}, {y:.4}, {theta:.4}], chosen={}, samples={})",
            self.inner.chosen,
            self.samples.borrow(py).samples.len()
        )
    }
}

/// The initial base pose of the paper's section IV (Fig. 16): base poses on a circle around the
/// object, each with the object at ``(x_offset, y_offset)`` in the base frame (``y`` mirrored for
/// ``arm="right"``); the free one with the most clearance wins.
///
/// Args:
///     costmap: The (inflated) costmap the base centre must be free on.
///     object_xy: The object's (x, y) in the map frame (m).
///     x_offset: Where the object should be ahead of the base (m); None for the paper's value
///         from AMIGO's workspace analysis, 0.5 m.
///     y_offset: Where it should be to the side, for the left arm (m); None for 0.2 m.
///     arm: ``"left"`` or ``"right"``.
///     samples: The number of headings sampled, evenly from 0; None for 36.
///
/// Returns:
///     InitialPose: The chosen pose and every sample (for plotting).
///
/// Raises:
///     NoFreePoseError: No sample is free (the message says whether the object is outside the map).
///     InputError: Bad arguments.
#[pyfunction]
#[pyo3(
    signature = (costmap, object_xy, *, x_offset = None, y_offset = None, arm = "left", samples = None),
    text_signature = "(costmap, object_xy, *, x_offset=None, y_offset=None, arm='left', samples=None)"
)]
pub fn initial_pose(
    py: Python<'_>,
    costmap: &Bound<'_, PyAny>,
    object_xy: &Bound<'_, PyAny>,
    x_offset: Option<f64>,
    y_offset: Option<f64>,
    arm: &str,
    samples: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyInitialPose> {
    let map = PyCostmap::argument(Some(costmap))?
        .ok_or_else(|| input_error("costmap must be a basepose.Costmap, got None".to_string()))?;
    let object = vector(object_xy, "object_xy", 2)?;
    let defaults = InitialPoseOptions::default();
    let options = InitialPoseOptions {
        x_offset: x_offset.unwrap_or(defaults.x_offset),
        y_offset: y_offset.unwrap_or(defaults.y_offset),
        arm: named::<Arm>(arm, "arm")?,
        samples: match samples {
            Some(n) => count(n, "samples", 1, basepose::MAX_INITIAL_POSE_SAMPLES)?,
            None => defaults.samples,
        },
    };
    let mut result =
        py.detach(|| guarded(|| basepose::initial_pose(&map, [object[0], object[1]], &options)))?;
    // The samples move to the Python object; `inner` keeps the chosen pose.
    let samples = Py::new(
        py,
        PyPoseSamples {
            samples: std::mem::take(&mut result.samples),
        },
    )?;
    Ok(PyInitialPose {
        inner: result,
        samples,
    })
}
