//! `basepose.Robot`: a thin wrapper over `basepose::Robot`.

use std::sync::Arc;

use basepose::{Base, BaseBox, LimitSource, UrdfChain};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::convert::{choice, dmatrix_to_py, matrix4_to_py, repr, vector, vector_to_py};
use crate::errors::{guarded, input_error};

const BASES: &[(&str, Base)] = &[("planar", Base::Planar), ("fixed", Base::Fixed)];

/// A robot's whole-body kinematic chain from a URDF: the planar base x, y, theta in front of the
/// joints from the URDF's root link to the tip (unless ``base="fixed"``), with forward kinematics
/// and the Jacobian of the tip.
///
/// Immutable and thread-safe; picklable (through its URDF text). Build one with
/// ``Robot.from_urdf``.
#[pyclass(frozen, module = "basepose", name = "Robot")]
#[derive(Debug)]
pub struct PyRobot {
    pub inner: Arc<basepose::Robot>,
    /// The URDF document it was read from, so that it pickles.
    urdf: Arc<str>,
    soft_limits: bool,
}

impl PyRobot {
    /// `robot=` as Python gave it: a `Robot`, or an `InputError` naming what it got.
    pub fn argument(value: &Bound<'_, PyAny>) -> PyResult<Arc<basepose::Robot>> {
        value
            .cast::<PyRobot>()
            .map(|r| Arc::clone(&r.get().inner))
            .map_err(|_| input_error(format!("robot must be a basepose.Robot, got {}", repr(value))))
    }

    fn configuration(&self, q: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let q = vector(q, "q", self.inner.dof())?;
        guarded(|| self.inner.check_configuration(&q))?;
        Ok(q)
    }
}

/// A URDF given as text, or as a path whose file is read (its text kept for pickling).
fn urdf_text(py: Python<'_>, path_or_xml: &Bound<'_, PyAny>) -> PyResult<(String, String)> {
    if let Ok(text) = path_or_xml.cast::<PyString>() {
        let text = text.to_str()?;
        if text.trim_start().starts_with('<') {
            return Ok((text.to_string(), "<string>".to_string()));
        }
        return read_urdf(py, text);
    }
    let fspath = py.import("os")?.getattr("fspath")?;
    match fspath.call1((path_or_xml,)).and_then(|p| p.extract::<String>()) {
        Ok(path) => read_urdf(py, &path),
        Err(_) => Err(input_error(format!(
            "path_or_xml must be a path (str or os.PathLike) or URDF XML text (str), got {}{}",
            path_or_xml.get_type().name()?,
            if path_or_xml.is_instance_of::<pyo3::types::PyBytes>() {
                " (decode bytes first)"
            } else {
                ""
            }
        ))),
    }
}

fn read_urdf(py: Python<'_>, path: &str) -> PyResult<(String, String)> {
    let text = py.detach(|| guarded(|| basepose::read_urdf_text(path.as_ref())))?;
    Ok((text, path.to_string()))
}

/// A (min, max) pair: a tuple, list or array of two numbers, `default` for None.
fn range_pair(value: Option<&Bound<'_, PyAny>>, what: &str, default: [f64; 2]) -> PyResult<[f64; 2]> {
    let Some(value) = value else {
        return Ok(default);
    };
    let pair = vector(value, what, 2)?;
    let (lo, hi) = (pair[0], pair[1]);
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return Err(input_error(format!(
            "{what} must be a finite (min, max) with min <= max, got ({lo}, {hi})"
        )));
    }
    Ok([lo, hi])
}

#[pymethods]
impl PyRobot {
    /// Loads the chain from the URDF's root link to ``tip``.
    ///
    /// The unique path from the root to the tip becomes the chain: revolute, continuous and
    /// prismatic joints are degrees of freedom in order, fixed joints fold into constant
    /// transforms, joints off the path are ignored. Axes are normalised; a mimic joint on the
    /// chain follows its master (which must be an earlier joint of the chain).
    ///
    /// Args:
    ///     path_or_xml: A URDF file (str or os.PathLike), or URDF XML text (a str starting with
    ///         ``<``). Run xacro first: a ``.xacro`` file is not a URDF.
    ///     tip: The tip link, e.g. ``"amigo/grippoint_left"``.
    ///     base: ``"planar"`` puts ``base_x``, ``base_y``, ``base_theta`` in front (REP 103: x
    ///         forward, y left, theta about z), so that the URDF root sits at the base pose on the
    ///         ground plane; ``"fixed"`` gives the arm chain alone.
    ///     soft_limits: Use each joint's ``<safety_controller>`` soft limits where it has them
    ///         (clipped to the hard ones).
    ///
    /// Returns:
    ///     Robot: The chain; continuous joints and the base are unbounded.
    ///
    /// Raises:
    ///     FileReadError: The file is missing, not a regular file, or too large.
    ///     UrdfError: Malformed XML, not a tree, a joint without the limits its type needs, a
    ///         duplicate name, a floating or planar joint on the chain, bad limits or axes.
    ///     LinkNotFoundError: No link named ``tip`` (the message lists the nearest names).
    ///     InputError: Arguments of the wrong type.
    #[staticmethod]
    #[pyo3(signature = (path_or_xml, tip, base = "planar", soft_limits = false))]
    fn from_urdf(
        py: Python<'_>,
        path_or_xml: &Bound<'_, PyAny>,
        tip: &str,
        base: &str,
        soft_limits: bool,
    ) -> PyResult<Self> {
        let base = choice(base, "base", BASES)?;
        let (urdf, origin) = urdf_text(py, path_or_xml)?;
        let limits = if soft_limits {
            LimitSource::Soft
        } else {
            LimitSource::Hard
        };
        let robot = py.detach(|| {
            guarded(|| basepose::Robot::from_chain(UrdfChain::from_text(&urdf, &origin, tip, limits)?, base))
        })?;
        Ok(PyRobot {
            inner: Arc::new(robot),
            urdf: urdf.into(),
            soft_limits,
        })
    }

    /// The robot's name in the URDF.
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// The URDF root link, which the base carries.
    #[getter]
    fn root_link(&self) -> &str {
        self.inner.root_link()
    }

    /// The tip link whose pose ``fk`` gives.
    #[getter]
    fn tip_link(&self) -> &str {
        self.inner.tip_link()
    }

    /// ``"planar"`` or ``"fixed"``.
    #[getter]
    fn base(&self) -> &'static str {
        match self.inner.base() {
            Base::Planar => "planar",
            Base::Fixed => "fixed",
        }
    }

    /// The number of degrees of freedom (the length of ``q``).
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// The DoF names: ``base_x``, ``base_y``, ``base_theta`` (planar base), then the URDF joints
    /// from root to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names().into_iter().map(String::from).collect()
    }

    /// Lower limits, (dof,); ``-inf`` where unbounded.
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.lower().as_slice())
    }

    /// Upper limits, (dof,); ``+inf`` where unbounded.
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.upper().as_slice())
    }

    /// Bounds ``(low, high)`` on the tip's height (m) over every configuration, whatever the
    /// base pose: a target outside them is out of reach. None for a chain without a rotating
    /// joint.
    #[getter]
    fn tip_height_bounds(&self) -> Option<(f64, f64)> {
        self.inner.tip_height_bounds().map(|[low, high]| (low, high))
    }

    /// The tip's pose in the world (map) frame.
    ///
    /// Args:
    ///     q: A configuration, (dof,).
    ///
    /// Returns:
    ///     numpy.ndarray: The (4, 4) homogeneous pose.
    ///
    /// Raises:
    ///     InputError: q of the wrong shape, or not finite.
    fn fk<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.configuration(q)?;
        let pose = py.detach(|| self.inner.fk_unchecked(&q).to_homogeneous());
        Ok(matrix4_to_py(py, &pose))
    }

    /// The geometric Jacobian of the tip point in the world frame.
    ///
    /// Args:
    ///     q: A configuration, (dof,).
    ///
    /// Returns:
    ///     numpy.ndarray: The (6, dof) Jacobian, rows ``[vx, vy, vz, wx, wy, wz]``.
    ///
    /// Raises:
    ///     InputError: q of the wrong shape, or not finite.
    fn jacobian<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.configuration(q)?;
        let jacobian = py.detach(|| {
            let mut jacobian = nalgebra::Matrix6xX::zeros(self.inner.dof());
            self.inner.fk_jacobian_into(&q, &mut jacobian);
            jacobian
        });
        Ok(dmatrix_to_py(py, &jacobian))
    }

    /// The middle of each bounded joint's range; 0 for unbounded joints and the base.
    ///
    /// Returns:
    ///     numpy.ndarray: A configuration, (dof,).
    fn mid_configuration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.mid_configuration().as_slice())
    }

    /// A configuration drawn uniformly within the limits: unbounded rotations in [-pi, pi], the
    /// base position in ``base_x`` x ``base_y``, its heading in [-pi, pi].
    ///
    /// Args:
    ///     rng: A ``numpy.random.Generator``, a seed, or None.
    ///     base_x: The (min, max) of the base's x (m).
    ///     base_y: The (min, max) of the base's y (m).
    ///
    /// Returns:
    ///     numpy.ndarray: A configuration, (dof,).
    ///
    /// Raises:
    ///     InputError: A bad range or rng.
    #[pyo3(
        signature = (rng = None, *, base_x = None, base_y = None),
        text_signature = "(self, /, rng=None, *, base_x=(-1.0, 1.0), base_y=(-1.0, 1.0))"
    )]
    fn random_configuration<'py>(
        &self,
        py: Python<'py>,
        rng: Option<&Bound<'py, PyAny>>,
        base_x: Option<&Bound<'py, PyAny>>,
        base_y: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let default = BaseBox::default();
        let base_box = BaseBox {
            x: range_pair(base_x, "base_x", default.x)?,
            y: range_pair(base_y, "base_y", default.y)?,
        };
        let (lo, hi) = guarded(|| self.inner.sampling_bounds(&base_box))?;
        let generator = py
            .import("numpy.random")?
            .call_method1("default_rng", (rng,))
            .map_err(|e| input_error(format!("rng must be a numpy Generator, a seed or None: {e}")))?;
        generator.call_method1(
            "uniform",
            (vector_to_py(py, lo.as_slice()), vector_to_py(py, hi.as_slice())),
        )
    }

    /// Whether every bounded joint of ``q`` is within its limits.
    ///
    /// Raises:
    ///     InputError: q of the wrong shape, or not finite.
    fn within_limits(&self, q: &Bound<'_, PyAny>) -> PyResult<bool> {
        let q = self.configuration(q)?;
        Ok(self.inner.within_limits(&q))
    }

    /// The base's footprint on the ground: the collision primitives of the root link and of the
    /// links fixed to it, projected onto the ground (round shapes by circumscribed polygons).
    ///
    /// Returns:
    ///     numpy.ndarray: An (N, 2) polygon (counter-clockwise convex hull) in the base frame;
    ///     ``Costmap.inflate(robot)`` inflates by its circumscribed radius.
    ///
    /// Raises:
    ///     UrdfError: The base has no primitive collision shape.
    fn base_footprint<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let hull = guarded(|| self.inner.base_footprint())?.outline();
        let array = numpy::ndarray::Array2::from_shape_fn((hull.len(), 2), |(i, j)| hull[i][j]);
        Ok(numpy::IntoPyArray::into_pyarray(array, py))
    }

    /// The chain as URDF text, with the virtual base joints ``base_x``, ``base_y`` (prismatic,
    /// +-1000 m) and ``base_theta`` (continuous) in front for a planar base, so that other tools
    /// (MoveIt, TRAC-IK, pinocchio) can solve the same whole-body chain.
    fn to_urdf(&self) -> String {
        self.inner.to_urdf()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let py = slf.py();
        let robot = slf.get();
        let args = (
            robot.urdf.as_ref(),
            robot.inner.tip_link(),
            robot.base(),
            robot.soft_limits,
        );
        Ok((
            slf.get_type().getattr("from_urdf")?,
            pyo3::IntoPyObject::into_pyobject(args, py)?.into_any(),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, tip={:?}, dof={}, base={:?})",
            self.inner.name(),
            self.inner.tip_link(),
            self.inner.dof(),
            self.base()
        )
    }
}
