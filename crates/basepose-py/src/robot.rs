//! `basepose.Robot`: a thin wrapper over `basepose::Robot`.

use std::sync::Arc;

use basepose::{Base, BaseBox, LimitSource, UrdfChain};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::convert::{dmatrix_to_py, matrix4_to_py, vector, vector_to_py};
use crate::errors::{guarded, raise};

/// A kinematic chain from a URDF, with the planar base x, y, theta in front (unless
/// ``base="fixed"``): forward kinematics and the Jacobian of the tip.
///
/// Immutable and thread-safe; build one with :meth:`Robot.from_urdf`.
#[pyclass(frozen, module = "basepose", name = "Robot")]
pub struct PyRobot {
    pub inner: Arc<basepose::Robot>,
}

enum UrdfSource {
    Xml(String),
    Path(String),
}

fn urdf_source(path_or_xml: &Bound<'_, PyAny>) -> PyResult<UrdfSource> {
    if let Ok(text) = path_or_xml.cast::<PyString>() {
        let text = text.to_str()?;
        return Ok(if text.trim_start().starts_with('<') {
            UrdfSource::Xml(text.to_string())
        } else {
            UrdfSource::Path(text.to_string())
        });
    }
    let os = path_or_xml.py().import("os")?;
    match os.call_method1("fspath", (path_or_xml,)) {
        Ok(path) => Ok(UrdfSource::Path(path.extract()?)),
        Err(_) => Err(raise(
            "InputError",
            format!(
                "path_or_xml must be a path or a URDF XML string, got {}",
                path_or_xml.get_type().name()?
            ),
        )),
    }
}

fn parse_base(base: &str) -> PyResult<Base> {
    match base {
        "planar" => Ok(Base::Planar),
        "fixed" => Ok(Base::Fixed),
        other => Err(raise(
            "InputError",
            format!("base must be one of 'planar', 'fixed'; got {other:?}"),
        )),
    }
}

/// A (min, max) pair: a tuple, list or array of two numbers, `default` for None.
fn range_pair(value: Option<&Bound<'_, PyAny>>, what: &str, default: [f64; 2]) -> PyResult<[f64; 2]> {
    let Some(value) = value else {
        return Ok(default);
    };
    let pair = vector(value, what, 2)?;
    let (lo, hi) = (pair[0], pair[1]);
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return Err(raise(
            "InputError",
            format!("{what} must be a finite (min, max) with min <= max, got ({lo}, {hi})"),
        ));
    }
    Ok([lo, hi])
}

impl PyRobot {
    fn configuration(&self, q: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let q = vector(q, "q", self.inner.dof())?;
        guarded(|| self.inner.check_configuration(&q))?;
        Ok(q)
    }
}

#[pymethods]
impl PyRobot {
    /// Loads the chain from the URDF's root link to ``tip``.
    #[staticmethod]
    #[pyo3(signature = (path_or_xml, tip, base = "planar", soft_limits = false))]
    fn from_urdf(
        py: Python<'_>,
        path_or_xml: &Bound<'_, PyAny>,
        tip: &str,
        base: &str,
        soft_limits: bool,
    ) -> PyResult<Self> {
        let source = urdf_source(path_or_xml)?;
        let base = parse_base(base)?;
        let limits = if soft_limits {
            LimitSource::Soft
        } else {
            LimitSource::Hard
        };
        let robot = py.detach(|| {
            guarded(|| {
                let chain = match &source {
                    UrdfSource::Xml(xml) => UrdfChain::from_str(xml, tip, limits)?,
                    UrdfSource::Path(path) => UrdfChain::from_file(path, tip, limits)?,
                };
                basepose::Robot::from_chain(chain, base)
            })
        })?;
        Ok(PyRobot {
            inner: Arc::new(robot),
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

    /// The tip link.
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

    /// The number of degrees of freedom.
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

    /// Lower limits (``-inf`` where unbounded).
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.lower().as_slice())
    }

    /// Upper limits (``+inf`` where unbounded).
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.upper().as_slice())
    }

    /// The tip's 4 x 4 pose in the world frame.
    fn fk<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.configuration(q)?;
        let pose = py.detach(|| self.inner.fk_unchecked(&q).to_homogeneous());
        Ok(matrix4_to_py(py, &pose))
    }

    /// The 6 x dof geometric Jacobian of the tip point in the world frame, rows
    /// ``[vx, vy, vz, wx, wy, wz]``.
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
    fn mid_configuration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.mid_configuration().as_slice())
    }

    /// A configuration drawn uniformly within the limits: unbounded rotations in [-pi, pi], the
    /// base position in ``base_x`` x ``base_y``, its heading in [-pi, pi].
    ///
    /// ``rng`` is a ``numpy.random.Generator``, a seed, or None.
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
            .map_err(|e| {
                raise(
                    "InputError",
                    format!("rng must be a numpy Generator, a seed or None: {e}"),
                )
            })?;
        generator.call_method1(
            "uniform",
            (vector_to_py(py, lo.as_slice()), vector_to_py(py, hi.as_slice())),
        )
    }

    /// Whether every bounded joint of ``q`` is within its limits.
    fn within_limits(&self, q: &Bound<'_, PyAny>) -> PyResult<bool> {
        let q = self.configuration(q)?;
        Ok(self.inner.within_limits(&q))
    }

    /// The base's footprint on the ground, an (N, 2) polygon (counter-clockwise convex hull) in
    /// the base frame: the collision primitives of the root link and of the links fixed to it,
    /// projected onto the ground. ``Costmap.inflate(robot)`` inflates by its circumscribed radius.
    fn base_footprint<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let footprint = guarded(|| self.inner.base_footprint())?;
        // A robot's footprint is the hull of its collision shapes, never a bare circle.
        let basepose::Footprint::Polygon { hull, .. } = footprint else {
            return Err(raise(
                "BaseposeError",
                "internal error: the base footprint is not a polygon".to_string(),
            ));
        };
        let array = numpy::ndarray::Array2::from_shape_fn((hull.len(), 2), |(i, j)| hull[i][j]);
        Ok(numpy::IntoPyArray::into_pyarray(array, py))
    }

    /// The chain as a URDF string, with the three virtual base joints ``base_x``, ``base_y``
    /// (prismatic) and ``base_theta`` (continuous) in front for a planar base, so that other
    /// tools (MoveIt, TRAC-IK, pinocchio) can solve the same whole-body chain.
    fn to_urdf(&self) -> String {
        self.inner.to_urdf()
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
