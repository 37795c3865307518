//! `basepose.Robot`: a thin wrapper over `basepose::Robot`.

use std::sync::Arc;

use basepose::{Base, BaseBox, CollisionQuery, Named};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::convert::{count, dmatrix_to_py, matrix4_to_py, named, repr, vector, vector_to_py};
use crate::errors::{guarded, input_error, Class};
use crate::load::{folders, joint_settings, link_pairs, xml_text, LoadState};
use crate::scene::PyScene;
use crate::shapes::{PyContact, PyPosedShape, PySampledPairs};

/// A robot's whole-body kinematic chain from a URDF: the planar base x, y, theta in front of the
/// joints from the URDF's root link to the tip (unless ``base="fixed"``), with forward kinematics
/// and the Jacobian of the tip.
///
/// With the URDF's ``<collision>`` elements it also holds the collision model of every link:
/// ``collisions``, ``in_collision`` and ``min_distance`` against itself and a ``Scene``.
///
/// Immutable and thread-safe; picklable (through its URDF and SRDF text, its options and its
/// meshes' convex hulls, so that it unpickles with the geometry it had, without its mesh files).
/// Build one with ``Robot.from_urdf``.
#[pyclass(frozen, module = "basepose", name = "Robot")]
#[derive(Debug)]
pub struct PyRobot {
    pub inner: Arc<basepose::Robot>,
    /// What it was built from, so that it pickles.
    state: Arc<LoadState>,
}

impl PyRobot {
    pub fn new(robot: basepose::Robot, state: LoadState) -> Self {
        PyRobot {
            inner: Arc::new(robot),
            state: Arc::new(state),
        }
    }

    fn model(&self) -> PyResult<&basepose::CollisionModel> {
        self.inner.collision_model().ok_or_else(|| {
            crate::errors::to_py_err(basepose::Error::NoCollisionModel {
                robot: self.inner.name().to_string(),
            })
        })
    }

    /// Runs `f` on a fresh query at `q` with `scene`, without the GIL.
    #[allow(clippy::type_complexity)]
    fn query<T: Send>(
        &self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        scene: Option<&Bound<'_, PyAny>>,
        f: impl FnOnce(&mut CollisionQuery<'_>, &[f64], Option<&basepose::Scene>) -> basepose::Result<T> + Send,
    ) -> PyResult<(T, Option<Arc<basepose::Scene>>)> {
        self.model()?;
        let q = vector(q, "q", self.inner.dof())?;
        let scene = PyScene::argument(scene)?;
        let robot = &self.inner;
        let value = py.detach(|| {
            guarded(|| {
                let mut query = CollisionQuery::new(robot)?;
                f(&mut query, &q, scene.as_deref())
            })
        })?;
        Ok((value, scene))
    }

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
    /// Loads the chain from the URDF's root link to ``tip``, and the collision model of every
    /// link.
    ///
    /// The unique path from the root to the tip becomes the chain: revolute, continuous and
    /// prismatic joints are degrees of freedom in order, fixed joints fold into constant
    /// transforms. Axes are normalised; a mimic joint on the chain follows its master (which must
    /// be an earlier joint of the chain). The ``<collision>`` elements of every link make the
    /// collision model: links on the chain move with their joints, links off it (the other arm,
    /// the head, fingers) hang rigidly from the chain link they descend from, their own joints at
    /// ``joint_positions`` or 0 clamped into their limits. Meshes are their convex hulls.
    ///
    /// What loading finds questionable (no base footprint, pairs of links that overlap on one
    /// body whatever the chain does and so are not checked, SRDF pairs naming links the URDF
    /// lacks, a gripper at the tip left closed) is a ``BaseposeWarning`` and in
    /// ``Robot.warnings``. ``joint_positions`` that put two
    /// links of one body into each other where the default positions do not are an
    /// ``InputError``, and an SRDF naming none of the URDF's links (another robot's) a
    /// ``UrdfError``.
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
    ///     package_dirs: Folders holding ROS packages, where ``package://pkg/...`` mesh URIs are
    ///         looked for (``<dir>/pkg/...``) before ``ROS_PACKAGE_PATH``. ``file://`` and
    ///         relative paths are taken from the URDF's folder.
    ///     srdf: A MoveIt SRDF (path or XML text) whose ``<disable_collisions>`` pairs are not
    ///         checked; pairs naming links the URDF lacks are ignored (``ignored_srdf_pairs``).
    ///     joint_positions: Positions (rad or m) of joints off the chain: a dict by name; the
    ///         name of an SRDF ``<group_state>`` (``"open"``: every group state of that name, one
    ///         per gripper; ``"right_gripper/open"``: that group's), whose joints take its
    ///         positions; a ``Scene``, whose ``robot_state`` (a MoveIt robot state, which lists
    ///         every joint) places the joints off the chain, passing over those on the chain,
    ///         fixed and mimic joints; or a list of these, applied over the scenes' states in
    ///         order, later positions winning. The others stay at 0 clamped into their limits,
    ///         mimic joints follow their masters. Finger joints of a gripper at the tip left at 0,
    ///         an end of their range (closed), are warned of.
    ///     collision: Load the collision model; False gives the kinematic chain alone (for a
    ///         robot whose meshes are not at hand).
    ///
    /// Returns:
    ///     Robot: The chain; continuous joints and the base are unbounded.
    ///
    /// Raises:
    ///     FileReadError: The URDF or SRDF file is missing, not a regular file, or too large; or
    ///         a collision mesh cannot be found or read, or is larger than 64 MiB (the message
    ///         names the link, the URI and every place tried).
    ///     UrdfError: Malformed XML (URDF or SRDF), not a tree, a joint without the limits its
    ///         type needs, a duplicate name, a floating or planar joint on the chain, bad limits
    ///         or axes, a bad collision shape.
    ///     LinkNotFoundError: No link named ``tip`` (the message lists the nearest names).
    ///     InputError: Arguments of the wrong type, a joint position for a joint that is not off
    ///         the chain, is not movable, or is outside its limits, or a group state the SRDF
    ///         lacks (the message lists its group states).
    #[staticmethod]
    #[pyo3(
        signature = (path_or_xml, tip, base = "planar", soft_limits = false, *, package_dirs = None, srdf = None, joint_positions = None, collision = true),
        text_signature = "(path_or_xml, tip, base='planar', soft_limits=False, *, package_dirs=(), srdf=None, joint_positions=None, collision=True)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn from_urdf(
        py: Python<'_>,
        path_or_xml: &Bound<'_, PyAny>,
        tip: &str,
        base: &str,
        soft_limits: bool,
        package_dirs: Option<&Bound<'_, PyAny>>,
        srdf: Option<&Bound<'_, PyAny>>,
        joint_positions: Option<&Bound<'_, PyAny>>,
        collision: bool,
    ) -> PyResult<Self> {
        let base = named::<Base>(base, "base")?;
        let (urdf, origin, base_dir) = xml_text(py, path_or_xml, "path_or_xml")?;
        let srdf = match srdf.filter(|s| !s.is_none()) {
            Some(s) => {
                let (text, origin, _) = xml_text(py, s, "srdf")?;
                Some((text, origin))
            }
            None => None,
        };
        let state = LoadState {
            urdf,
            origin,
            base_dir,
            tip: tip.to_string(),
            base,
            soft_limits,
            collision,
            package_dirs: folders(package_dirs, "package_dirs")?,
            srdf,
            joint_positions: joint_settings(joint_positions)?,
            disabled: Vec::new(),
            hulls: Vec::new(),
        };
        let robot = state.build(py)?;
        let warn = py.import("warnings")?.getattr("warn")?;
        let category = crate::errors::class_type(py, Class::BaseposeWarning)?;
        for warning in robot.warnings() {
            warn.call1((warning, &category, 2))?;
        }
        Ok(PyRobot::new(robot, state))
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
        self.inner.base().name()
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

    /// The base's footprint on the ground: the floor projection of the collision shapes of the
    /// links that do not move relative to the base during a solve (the root link, the links fixed
    /// to it, and off-chain links such as casters hanging from them), meshes by their convex
    /// hulls, round shapes by circumscribed polygons, cut at ``max_height`` if given.
    ///
    /// Args:
    ///     max_height: Leave out what is above this height (m, in the root link's frame, which
    ///         is on the floor for a mobile base); None for all of it.
    ///
    /// Returns:
    ///     numpy.ndarray: An (N, 2) polygon (counter-clockwise convex hull) in the base frame;
    ///     ``Costmap.inflate(robot)`` inflates by its circumscribed radius.
    ///
    /// Raises:
    ///     UrdfError: The base has no collision shape (below ``max_height``), or its meshes
    ///         were not read (``collision=False``).
    #[pyo3(signature = (max_height = None))]
    fn base_footprint<'py>(
        &self,
        py: Python<'py>,
        max_height: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let hull = guarded(|| self.inner.base_footprint_below(max_height))?.outline();
        let array = numpy::ndarray::Array2::from_shape_fn((hull.len(), 2), |(i, j)| hull[i][j]);
        Ok(numpy::IntoPyArray::into_pyarray(array, py))
    }

    /// Whether the robot has a collision model: its URDF has ``<collision>`` elements and it was
    /// loaded with ``collision=True``. Without one, the collision queries raise ``UrdfError``.
    #[getter]
    fn has_collision_model(&self) -> bool {
        self.inner.collision_model().is_some()
    }

    /// The links with collision geometry, in URDF order (empty without a collision model).
    #[getter]
    fn collision_links(&self) -> Vec<String> {
        self.inner
            .collision_model()
            .map(|m| m.links().iter().map(|l| l.name().to_string()).collect())
            .unwrap_or_default()
    }

    /// The pairs of links checked for self-collision, ``(a, b)`` in URDF order.
    #[getter]
    fn checked_collision_pairs(&self) -> Vec<(String, String)> {
        let Some(model) = self.inner.collision_model() else {
            return Vec::new();
        };
        let name = |i: usize| model.links()[i].name().to_string();
        model
            .checked_pairs()
            .into_iter()
            .map(|(a, b)| (name(a), name(b)))
            .collect()
    }

    /// The pairs of links that are not checked, ``(a, b, reason)``: ``"rigid"`` (connected only
    /// through fixed joints), ``"adjacent"`` (one joint apart, counting links connected through
    /// fixed joints as one), ``"srdf"`` (the SRDF's ``<disable_collisions>``), ``"user"``
    /// (``with_disabled_collisions``) or ``"overlapping"`` (both stay on one body during a solve
    /// and overlap: in collision whatever the chain does).
    #[getter]
    fn disabled_collision_pairs(&self) -> Vec<(String, String, &'static str)> {
        let Some(model) = self.inner.collision_model() else {
            return Vec::new();
        };
        model
            .disabled_pairs()
            .into_iter()
            .map(|p| (p.a, p.b, p.reason.name()))
            .collect()
    }

    /// The checked pairs whose relative pose cannot change during a solve (both links carried by
    /// the same joint of the chain), ``(a, b, distance)``, nearest first: their distance was
    /// computed once, when the robot was loaded.
    #[getter]
    fn constant_collision_pairs(&self) -> Vec<(String, String, f64)> {
        let Some(model) = self.inner.collision_model() else {
            return Vec::new();
        };
        let name = |i: usize| model.links()[i].name().to_string();
        model
            .constant_pairs()
            .map(|(a, b, c)| (name(a), name(b), c.distance))
            .collect()
    }

    /// The SRDF's ``<disable_collisions>`` pairs that name a link the URDF does not have, which
    /// are ignored (as MoveIt ignores them).
    #[getter]
    fn ignored_srdf_pairs(&self) -> Vec<(String, String)> {
        self.inner
            .collision_model()
            .map(|m| {
                m.ignored_srdf_pairs()
                    .iter()
                    .map(|[a, b]| (a.clone(), b.clone()))
                    .collect()
            })
            .unwrap_or_default()
    }

    /// What loading found questionable but not wrong: a base without a footprint, SRDF pairs
    /// naming links the URDF lacks.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings()
    }

    /// The same robot with more pairs of links left unchecked.
    ///
    /// Args:
    ///     pairs: ``(link, link)`` pairs of names, e.g. ``SampledPairs.disabled``; a pair naming
    ///         a link without collision geometry changes nothing.
    ///
    /// Returns:
    ///     Robot: A new robot (this one is unchanged); it pickles with the pairs.
    ///
    /// Raises:
    ///     LinkNotFoundError: A name that is not a link of the URDF.
    ///     UrdfError: The robot has no collision model.
    ///     InputError: ``pairs`` is not a sequence of pairs of names.
    fn with_disabled_collisions(&self, py: Python<'_>, pairs: &Bound<'_, PyAny>) -> PyResult<Self> {
        let pairs = link_pairs(pairs)?;
        let robot = Arc::clone(&self.inner);
        let disabled = py.detach(|| guarded(|| robot.with_disabled_collisions(&pairs)))?;
        let mut state = (*self.state).clone();
        state.disabled.extend(pairs);
        Ok(PyRobot::new(disabled, state))
    }

    /// Every checked pair closer than ``margin`` at ``q``: pairs of links (self-collision) and,
    /// with ``scene``, pairs of a link and an obstacle; one entry per pair, the minimum over
    /// their shapes, in the map frame.
    ///
    /// Args:
    ///     q: A configuration, (dof,).
    ///     scene: Obstacles, or None for self-collision only.
    ///     margin: The distance (m, >= 0) within which a pair is reported; touching counts at 0.
    ///
    /// Returns:
    ///     list[Contact]: Pairs of links first, then links and obstacles.
    ///
    /// Raises:
    ///     UrdfError: The robot has no collision model.
    ///     InputError: q of the wrong shape or not finite, a base position or prismatic joint
    ///         beyond 1e6 m, a negative margin, or scene not a Scene.
    #[pyo3(signature = (q, scene = None, *, margin = 0.0))]
    fn collisions(
        &self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        scene: Option<&Bound<'_, PyAny>>,
        margin: f64,
    ) -> PyResult<Vec<PyContact>> {
        let (found, scene) = self.query(py, q, scene, |query, q, scene| {
            Ok(query.collisions(q, obstacles(scene), margin)?.to_vec())
        })?;
        let model = self.model()?;
        Ok(found
            .into_iter()
            .map(|c| PyContact::new(c, model, scene.as_deref()))
            .collect())
    }

    /// Whether some checked pair is closer than ``margin`` at ``q``: the pairs of
    /// ``collisions``, stopping at the first.
    ///
    /// Args:
    ///     q: A configuration, (dof,).
    ///     scene: Obstacles, or None for self-collision only.
    ///     margin: The distance (m, >= 0); touching counts at 0.
    ///
    /// Returns:
    ///     bool: True if ``collisions(q, scene, margin=margin)`` would not be empty.
    ///
    /// Raises:
    ///     UrdfError: The robot has no collision model.
    ///     InputError: As ``collisions``.
    #[pyo3(signature = (q, scene = None, *, margin = 0.0))]
    fn in_collision(
        &self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        scene: Option<&Bound<'_, PyAny>>,
        margin: f64,
    ) -> PyResult<bool> {
        Ok(self
            .query(py, q, scene, |query, q, scene| {
                query.in_collision(q, obstacles(scene), margin)
            })?
            .0)
    }

    /// The nearest checked pair at ``q``, however far.
    ///
    /// Args:
    ///     q: A configuration, (dof,).
    ///     scene: Obstacles, or None for self-collision only.
    ///
    /// Returns:
    ///     Contact | None: None when nothing is checked (one collision link and no obstacle).
    ///
    /// Raises:
    ///     UrdfError: The robot has no collision model.
    ///     InputError: As ``collisions``.
    #[pyo3(signature = (q, scene = None))]
    fn min_distance(
        &self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        scene: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Option<PyContact>> {
        let (found, scene) = self.query(py, q, scene, |query, q, scene| {
            query.min_distance(q, obstacles(scene))
        })?;
        let model = self.model()?;
        Ok(found.map(|c| PyContact::new(c, model, scene.as_deref())))
    }

    /// The gradient of a contact's distance with respect to q: ``n^T (J_b(p_b) - J_a(p_a))``,
    /// the linear Jacobians of the witness points on their links (an obstacle does not move),
    /// ``n`` the normal from a to b. Exact where the witness points are unique.
    ///
    /// Args:
    ///     q: The configuration the contact was computed at, (dof,).
    ///     contact: A contact of this robot's ``collisions`` or ``min_distance``.
    ///
    /// Returns:
    ///     numpy.ndarray: d(distance)/dq, (dof,).
    ///
    /// Raises:
    ///     UrdfError: The robot has no collision model.
    ///     InputError: q of the wrong shape or not finite, or a contact of another robot.
    fn distance_gradient<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        contact: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let model = self.model()?;
        let contact = contact.cast::<PyContact>().map_err(|_| {
            input_error(format!(
                "contact must be a basepose.Contact, got {}",
                repr(contact)
            ))
        })?;
        let contact = contact.get();
        if contact.model != model as *const _ as usize {
            return Err(input_error(
                "contact comes from another robot (or another collision model of this one)".to_string(),
            ));
        }
        let inner = contact.inner;
        let dof = self.inner.dof();
        let (gradient, _) = self.query(py, q, None, |query, q, _| {
            query.update(q)?;
            let mut gradient = vec![0.0; dof];
            query.distance_gradient(&inner, &mut gradient)?;
            Ok(gradient)
        })?;
        Ok(vector_to_py(py, &gradient))
    }

    /// The robot's collision shapes at ``q``, read-only, for a viewer or a plot: one per
    /// ``<collision>`` element, links in URDF order.
    ///
    /// Args:
    ///     q: A configuration, (dof,).
    ///
    /// Returns:
    ///     list[PosedShape]: Each with its link's name, kind, dimensions (or hull vertices and
    ///     triangles) and pose in the map frame.
    ///
    /// Raises:
    ///     UrdfError: The robot has no collision model.
    ///     InputError: q of the wrong shape, or not finite.
    fn collision_shapes(&self, q: &Bound<'_, PyAny>) -> PyResult<Vec<PyPosedShape>> {
        let model = self.model()?;
        let q = self.configuration(q)?;
        let poses = guarded(|| self.inner.collision_shape_poses(&q))?;
        Ok(model
            .shapes()
            .iter()
            .zip(&poses)
            .map(|(s, pose)| PyPosedShape::new(model.links()[s.link()].name(), s.shape(), pose))
            .collect())
    }

    /// Samples the whole tree as MoveIt's setup assistant does, for robots that come without an
    /// SRDF: every movable joint uniformly within its limits (continuous ones in [-pi, pi]),
    /// every pair of links neither rigidly connected nor adjacent tested for intersection.
    /// Ctrl-C stops it.
    ///
    /// Args:
    ///     samples: How many configurations (>= 1); more make a "never" pair rarer to miss.
    ///     seed: The random seed (the result does not depend on the number of threads).
    ///
    /// Returns:
    ///     SampledPairs: The pairs in collision always and never; pass ``disabled`` to
    ///     ``with_disabled_collisions``.
    ///
    /// Raises:
    ///     UrdfError: The robot has no collision model.
    ///     InputError: A bad count or seed.
    #[pyo3(signature = (samples = None, *, seed = None), text_signature = "(self, samples=10000, *, seed=0)")]
    fn sample_collision_pairs(
        &self,
        py: Python<'_>,
        samples: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PySampledPairs> {
        self.model()?;
        let samples = match samples {
            Some(n) => count(n, "samples", 1, basepose::MAX_COLLISION_SAMPLES)?,
            None => 10_000,
        };
        let seed = match seed {
            Some(s) => crate::convert::integer(s, "seed", 0, u64::MAX)?,
            None => 0,
        };
        let robot = Arc::clone(&self.inner);
        let inner = py.detach(|| {
            crate::interrupt::run_batch(samples, None, |stop, _| {
                guarded(|| robot.sample_collision_pairs_until(samples, seed, Some(stop)))
            })
        })??;
        Ok(PySampledPairs { inner })
    }

    /// The chain as URDF text, with the virtual base joints ``base_x``, ``base_y`` (prismatic,
    /// +-1000 m) and ``base_theta`` (continuous) in front for a planar base, so that other tools
    /// (MoveIt, TRAC-IK, pinocchio) can solve the same whole-body chain.
    fn to_urdf(&self) -> String {
        self.inner.to_urdf()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
        let py = slf.py();
        let restore = py.import("basepose._basepose")?.getattr("_robot_from_state")?;
        let me = slf.get();
        Ok((restore, (me.state.to_py(py, &me.inner)?.into_any(),)))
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

/// The obstacles of a scene, none without one.
fn obstacles(scene: Option<&basepose::Scene>) -> &[basepose::Obstacle] {
    scene.map_or(&[], basepose::Scene::obstacles)
}
