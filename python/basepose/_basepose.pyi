"""Type stubs of the native module ``basepose._basepose`` (checked with ``mypy.stubtest``).

The docstrings here are those of the native objects (``help()`` shows the same text); they are
written by ``tools/stub_docs.py`` from the Rust doc comments and a test checks that they agree.
"""

from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from os import PathLike
from typing import Any, Literal, final, overload

import numpy as np
import numpy.typing as npt

from basepose.literals import Axis as _Axis
from basepose.literals import CandidateStatus as _CandidateStatus
from basepose.literals import FreeFrame as _FreeFrame
from basepose.literals import Rank as _Rank
from basepose.literals import Score as _Score
from basepose.literals import Status as _Status

__version__: str
__all__ = [
    "BaselineResult",
    "BaseposeError",
    "BaseposeWarning",
    "BatchSolution",
    "Candidate",
    "Choice",
    "Contact",
    "Costmap",
    "CostmapError",
    "FileReadError",
    "FileWriteError",
    "GridSearchOptions",
    "InitialPose",
    "InputError",
    "InternalError",
    "LinkNotFoundError",
    "MapFileError",
    "NoFreePoseError",
    "OutOfMemoryError",
    "PopulationSearchOptions",
    "PosedShape",
    "PoseSamples",
    "Robot",
    "SharedBaseSolution",
    "SampledPairs",
    "Scene",
    "Solution",
    "SolverOptions",
    "StartPoseError",
    "TravelField",
    "UrdfError",
    "__version__",
    "grid_search",
    "initial_pose",
    "population_search",
    "solve",
    "solve_many",
    "solve_best",
    "solve_shared_base",
    "tolerated_base_error",
    "check_base_tolerance",
    "default_start",
    "approach_path",
    "clear_caches",
]

class BaseposeError(Exception):
    """Base class of every error basepose raises."""

    #: The file the error is about (None where it names none).
    path: str | None
    #: The link the error is about.
    link: str | None
    #: The joint the error is about.
    joint: str | None
    #: For a link or joint name that is not in the URDF, the nearest names there are.
    nearest: list[str] | None
    #: The index of the row the error is about in an array of poses (a batch's ``targets``).
    index: int | None

class InternalError(BaseposeError, RuntimeError):
    """A bug in basepose (a Rust panic, caught): please report it with the input that caused it."""

class InputError(BaseposeError, ValueError):
    """An argument has the wrong type or shape, a NaN or infinity, or a value out of its range."""

class UrdfError(BaseposeError, ValueError):
    """A URDF (or SRDF) is malformed, its chain to the tip cannot be used, or the robot has no collision model (or base geometry) for what was asked."""

class LinkNotFoundError(UrdfError):
    """The URDF has no link of that name; the message lists the nearest names."""

class FileReadError(BaseposeError, OSError):
    """A file could not be read: missing, not a regular file, too large, or unreadable."""

class FileWriteError(BaseposeError, OSError):
    """A file could not be written (its folder is missing or not writable, or the disk is full)."""

class StartPoseError(BaseposeError, ValueError):
    """The base starts in an obstacle (or outside the region it may be in) and cannot (or may not) be moved out of it, or the robot's given position is not free."""

class CostmapError(BaseposeError, ValueError):
    """Costmap data is invalid: an empty or too large grid, a bad resolution or origin, data of the wrong size, occupancy outside -1..100."""

class MapFileError(CostmapError):
    """A ROS map YAML file or its image is malformed or unsupported (a missing file is a FileReadError)."""

class OutOfMemoryError(BaseposeError, MemoryError):
    """A buffer basepose needed (a large costmap's distance field) could not be allocated."""

class NoFreePoseError(BaseposeError, RuntimeError):
    """No sampled base pose is free on the costmap (and reachable from the robot's position)."""

_Array = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike

class BaseposeWarning(UserWarning):
    """What loading a robot found questionable but not wrong: pairs of links that overlap on one body whatever the chain does (not checked), SRDF pairs naming links the URDF lacks (also in Robot.warnings)."""

_ShapeKind = Literal["box", "cylinder", "sphere", "capsule", "mesh"]
_DisabledReason = Literal["rigid", "adjacent", "srdf", "user", "overlapping"]
_Path = str | PathLike[str]
#: ``joint_positions=``: positions by name, SRDF group state names, Scenes (their robot states).
_JointPositions = Mapping[str, float] | str | "Scene" | Sequence[Mapping[str, float] | str | "Scene"]

@final
class Robot:
    """A robot's whole-body kinematic chain from a URDF: the planar base x, y, theta in front of the
    joints from the URDF's root link to the tip (unless ``base="fixed"``), with forward kinematics
    and the Jacobian of the tip.

    With the URDF's ``<collision>`` elements it also holds the collision model of every link:
    ``collisions``, ``in_collision`` and ``min_distance`` against itself and a ``Scene``.

    Immutable and thread-safe; picklable (through its URDF and SRDF text, its options and its
    meshes' convex hulls, so that it unpickles with the geometry it had, without its mesh files).
    Build one with ``Robot.from_urdf``.
    """
    @staticmethod
    def from_urdf(
        path_or_xml: str | PathLike[str],
        tip: str,
        base: Literal["planar", "fixed"] = "planar",
        soft_limits: bool = False,
        *,
        package_dirs: Sequence[_Path] | None = (),
        srdf: _Path | None = None,
        joint_positions: _JointPositions | None = None,
        collision: bool = True,
    ) -> Robot:
        """Loads the chain from the URDF's root link to ``tip``, and the collision model of every
        link.

        The unique path from the root to the tip becomes the chain: revolute, continuous and
        prismatic joints are degrees of freedom in order, fixed joints fold into constant
        transforms. Axes are normalised; a mimic joint on the chain follows its master (which must
        be an earlier joint of the chain). The ``<collision>`` elements of every link make the
        collision model: links on the chain move with their joints, links off it (the other arm,
        the head, fingers) hang rigidly from the chain link they descend from, their own joints at
        ``joint_positions`` or 0 clamped into their limits. Meshes are their convex hulls.

        What loading finds questionable (no base footprint, pairs of links that overlap on one
        body whatever the chain does and so are not checked, SRDF pairs naming links the URDF
        lacks, a gripper at the tip left closed) is a ``BaseposeWarning`` and in
        ``Robot.warnings``. ``joint_positions`` that put two
        links of one body into each other where the default positions do not are an
        ``InputError``, and an SRDF naming none of the URDF's links (another robot's) a
        ``UrdfError``.

        Args:
            path_or_xml: A URDF file (str or os.PathLike), or URDF XML text (a str starting with
                ``<``). Run xacro first: a ``.xacro`` file is not a URDF.
            tip: The tip link, e.g. ``"amigo/grippoint_left"``.
            base: ``"planar"`` puts ``base_x``, ``base_y``, ``base_theta`` in front (REP 103: x
                forward, y left, theta about z), so that the URDF root sits at the base pose on the
                ground plane; ``"fixed"`` gives the arm chain alone.
            soft_limits: Use each joint's ``<safety_controller>`` soft limits where it has them
                (clipped to the hard ones).
            package_dirs: Folders holding ROS packages, where ``package://pkg/...`` mesh URIs are
                looked for (``<dir>/pkg/...``) before ``ROS_PACKAGE_PATH``. ``file://`` and
                relative paths are taken from the URDF's folder.
            srdf: A MoveIt SRDF (path or XML text) whose ``<disable_collisions>`` pairs are not
                checked; pairs naming links the URDF lacks are ignored (``ignored_srdf_pairs``).
            joint_positions: Positions (rad or m) of joints off the chain: a dict by name; the
                name of an SRDF ``<group_state>`` (``"open"``: every group state of that name, one
                per gripper; ``"right_gripper/open"``: that group's), whose joints take its
                positions; a ``Scene``, whose ``robot_state`` (a MoveIt robot state, which lists
                every joint) places the joints off the chain, passing over those on the chain,
                fixed and mimic joints; or a list of these, applied over the scenes' states in
                order, later positions winning. The others stay at 0 clamped into their limits,
                mimic joints follow their masters. Finger joints of a gripper at the tip left at 0,
                an end of their range (closed), are warned of.
            collision: Load the collision model; False gives the kinematic chain alone (for a
                robot whose meshes are not at hand).

        Returns:
            Robot: The chain; continuous joints and the base are unbounded.

        Raises:
            FileReadError: The URDF or SRDF file is missing, not a regular file, or too large; or
                a collision mesh cannot be found or read, or is larger than 64 MiB (the message
                names the link, the URI and every place tried).
            UrdfError: Malformed XML (URDF or SRDF), not a tree, a joint without the limits its
                type needs, a duplicate name, a floating or planar joint on the chain, bad limits
                or axes, a bad collision shape.
            LinkNotFoundError: No link named ``tip`` (the message lists the nearest names).
            InputError: Arguments of the wrong type, a joint position for a joint that is not off
                the chain, is not movable, or is outside its limits, or a group state the SRDF
                lacks (the message lists its group states).
        """
    @property
    def name(self) -> str:
        """The robot's name in the URDF."""
    @property
    def root_link(self) -> str:
        """The URDF root link, which the base carries."""
    @property
    def tip_link(self) -> str:
        """The tip link whose pose ``fk`` gives."""
    @property
    def base(self) -> Literal["planar", "fixed"]:
        """``"planar"`` or ``"fixed"``."""
    @property
    def dof(self) -> int:
        """The number of degrees of freedom (the length of ``q``)."""
    @property
    def joint_names(self) -> list[str]:
        """The DoF names: ``base_x``, ``base_y``, ``base_theta`` (planar base), then the URDF joints
        from root to tip.
        """
    @property
    def lower(self) -> _Array:
        """Lower limits, (dof,); ``-inf`` where unbounded."""
    @property
    def upper(self) -> _Array:
        """Upper limits, (dof,); ``+inf`` where unbounded."""
    @property
    def tip_height_bounds(self) -> tuple[float, float] | None:
        """Bounds ``(low, high)`` on the tip's height (m) over every configuration, whatever the
        base pose: a target outside them is out of reach. None for a chain without a rotating
        joint.
        """
    def fk(self, q: _ArrayLike) -> _Array:
        """The tip's pose in the world (map) frame.

        Args:
            q: A configuration, (dof,).

        Returns:
            numpy.ndarray: The (4, 4) homogeneous pose.

        Raises:
            InputError: q of the wrong shape, or not finite.
        """
    def jacobian(self, q: _ArrayLike) -> _Array:
        """The geometric Jacobian of the tip point in the world frame.

        Args:
            q: A configuration, (dof,).

        Returns:
            numpy.ndarray: The (6, dof) Jacobian, rows ``[vx, vy, vz, wx, wy, wz]``.

        Raises:
            InputError: q of the wrong shape, or not finite.
        """
    def mid_configuration(self) -> _Array:
        """The middle of each bounded joint's range; 0 for unbounded joints and the base.

        Returns:
            numpy.ndarray: A configuration, (dof,).
        """
    def random_configuration(
        self,
        rng: np.random.Generator | int | None = None,
        *,
        base_x: _ArrayLike = (-1.0, 1.0),
        base_y: _ArrayLike = (-1.0, 1.0),
    ) -> _Array:
        """A configuration drawn uniformly within the limits: unbounded rotations in [-pi, pi], the
        base position in ``base_x`` x ``base_y``, its heading in [-pi, pi].

        Args:
            rng: A ``numpy.random.Generator``, a seed, or None.
            base_x: The (min, max) of the base's x (m).
            base_y: The (min, max) of the base's y (m).

        Returns:
            numpy.ndarray: A configuration, (dof,).

        Raises:
            InputError: A bad range or rng.
        """
    def within_limits(self, q: _ArrayLike) -> bool:
        """Whether every bounded joint of ``q`` is within its limits.

        Raises:
            InputError: q of the wrong shape, or not finite.
        """
    def base_footprint(self, max_height: float | None = None) -> _Array:
        """The base's footprint on the ground: the floor projection of the collision shapes of the
        links that do not move relative to the base during a solve (the root link, the links fixed
        to it, and off-chain links such as casters hanging from them), meshes by their convex
        hulls, round shapes by circumscribed polygons, cut at ``max_height`` if given.

        Args:
            max_height: Leave out what is above this height (m, in the root link's frame, which
                is on the floor for a mobile base); None for all of it.

        Returns:
            numpy.ndarray: An (N, 2) polygon (counter-clockwise convex hull) in the base frame;
            ``Costmap.inflate(robot)`` inflates by its circumscribed radius.

        Raises:
            UrdfError: The base has no collision shape (below ``max_height``), or its meshes
                were not read (``collision=False``).
        """
    @property
    def has_collision_model(self) -> bool:
        """Whether the robot has a collision model: its URDF has ``<collision>`` elements and it was
        loaded with ``collision=True``. Without one, the collision queries raise ``UrdfError``.
        """
    @property
    def collision_links(self) -> list[str]:
        """The links with collision geometry, in URDF order (empty without a collision model)."""
    @property
    def checked_collision_pairs(self) -> list[tuple[str, str]]:
        """The pairs of links checked for self-collision, ``(a, b)`` in URDF order."""
    @property
    def disabled_collision_pairs(self) -> list[tuple[str, str, _DisabledReason]]:
        """The pairs of links that are not checked, ``(a, b, reason)``: ``"rigid"`` (connected only
        through fixed joints), ``"adjacent"`` (one joint apart, counting links connected through
        fixed joints as one), ``"srdf"`` (the SRDF's ``<disable_collisions>``), ``"user"``
        (``with_disabled_collisions``) or ``"overlapping"`` (both stay on one body during a solve
        and overlap: in collision whatever the chain does).
        """
    @property
    def constant_collision_pairs(self) -> list[tuple[str, str, float]]:
        """The checked pairs whose relative pose cannot change during a solve (both links carried by
        the same joint of the chain), ``(a, b, distance)``, nearest first: their distance was
        computed once, when the robot was loaded.
        """
    @property
    def ignored_srdf_pairs(self) -> list[tuple[str, str]]:
        """The SRDF's ``<disable_collisions>`` pairs that name a link the URDF does not have, which
        are ignored (as MoveIt ignores them).
        """
    @property
    def warnings(self) -> list[str]:
        """What loading found questionable but not wrong: a base without a footprint, SRDF pairs
        naming links the URDF lacks.
        """
    def with_disabled_collisions(self, pairs: Sequence[tuple[str, str] | Sequence[str]]) -> Robot:
        """The same robot with more pairs of links left unchecked.

        Args:
            pairs: ``(link, link)`` pairs of names, e.g. ``SampledPairs.disabled``; a pair naming
                a link without collision geometry changes nothing.

        Returns:
            Robot: A new robot (this one is unchanged); it pickles with the pairs.

        Raises:
            LinkNotFoundError: A name that is not a link of the URDF.
            UrdfError: The robot has no collision model.
            InputError: ``pairs`` is not a sequence of pairs of names.
        """
    def collisions(self, q: _ArrayLike, scene: Scene | None = None, *, margin: float = 0.0) -> list[Contact]:
        """Every checked pair closer than ``margin`` at ``q``: pairs of links (self-collision) and,
        with ``scene``, pairs of a link and an obstacle; one entry per pair, the minimum over
        their shapes, in the map frame.

        Args:
            q: A configuration, (dof,).
            scene: Obstacles, or None for self-collision only.
            margin: The distance (m, >= 0) within which a pair is reported; touching counts at 0.

        Returns:
            list[Contact]: Pairs of links first, then links and obstacles.

        Raises:
            UrdfError: The robot has no collision model.
            InputError: q of the wrong shape or not finite, a base position or prismatic joint
                beyond 1e6 m, a negative margin, or scene not a Scene.
        """
    def in_collision(self, q: _ArrayLike, scene: Scene | None = None, *, margin: float = 0.0) -> bool:
        """Whether some checked pair is closer than ``margin`` at ``q``: the pairs of
        ``collisions``, stopping at the first.

        Args:
            q: A configuration, (dof,).
            scene: Obstacles, or None for self-collision only.
            margin: The distance (m, >= 0); touching counts at 0.

        Returns:
            bool: True if ``collisions(q, scene, margin=margin)`` would not be empty.

        Raises:
            UrdfError: The robot has no collision model.
            InputError: As ``collisions``.
        """
    def min_distance(self, q: _ArrayLike, scene: Scene | None = None) -> Contact | None:
        """The nearest checked pair at ``q``, however far.

        Args:
            q: A configuration, (dof,).
            scene: Obstacles, or None for self-collision only.

        Returns:
            Contact | None: None when nothing is checked (one collision link and no obstacle).

        Raises:
            UrdfError: The robot has no collision model.
            InputError: As ``collisions``.
        """
    def distance_gradient(self, q: _ArrayLike, contact: Contact) -> _Array:
        """The gradient of a contact's distance with respect to q: ``n^T (J_b(p_b) - J_a(p_a))``,
        the linear Jacobians of the witness points on their links (an obstacle does not move),
        ``n`` the normal from a to b. Exact where the witness points are unique.

        Args:
            q: The configuration the contact was computed at, (dof,).
            contact: A contact of this robot's ``collisions`` or ``min_distance``.

        Returns:
            numpy.ndarray: d(distance)/dq, (dof,).

        Raises:
            UrdfError: The robot has no collision model.
            InputError: q of the wrong shape or not finite, or a contact of another robot.
        """
    def collision_shapes(self, q: _ArrayLike) -> list[PosedShape]:
        """The robot's collision shapes at ``q``, read-only, for a viewer or a plot: one per
        ``<collision>`` element, links in URDF order.

        Args:
            q: A configuration, (dof,).

        Returns:
            list[PosedShape]: Each with its link's name, kind, dimensions (or hull vertices and
            triangles) and pose in the map frame.

        Raises:
            UrdfError: The robot has no collision model.
            InputError: q of the wrong shape, or not finite.
        """
    def sample_collision_pairs(self, samples: int = 10000, *, seed: int = 0) -> SampledPairs:
        """Samples the whole tree as MoveIt's setup assistant does, for robots that come without an
        SRDF: every movable joint uniformly within its limits (continuous ones in [-pi, pi]),
        every pair of links neither rigidly connected nor adjacent tested for intersection.
        Ctrl-C stops it.

        Args:
            samples: How many configurations (>= 1); more make a "never" pair rarer to miss.
            seed: The random seed (the result does not depend on the number of threads).

        Returns:
            SampledPairs: The pairs in collision always and never; pass ``disabled`` to
            ``with_disabled_collisions``.

        Raises:
            UrdfError: The robot has no collision model.
            InputError: A bad count or seed.
        """
    def to_urdf(self) -> str:
        """The chain as URDF text, with the virtual base joints ``base_x``, ``base_y`` (prismatic,
        +-1000 m) and ``base_theta`` (continuous) in front for a planar base, so that other tools
        (MoveIt, TRAC-IK, pinocchio) can solve the same whole-body chain.
        """
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class Contact:
    """The signed distance of a pair at a configuration, in the world (map) frame: two links of the
    robot, or a link and an obstacle of the scene; the minimum over their shapes.

    ``point_b = point_a + distance * normal``: apart, the closest points and the unit normal from
    a to b; overlapping (``distance < 0``), the deepest points and the direction in which moving
    b by ``-distance`` separates them.
    """
    @property
    def a(self) -> str:
        """The link of the robot (for two links, the one earlier in the URDF)."""
    @property
    def b(self) -> str:
        """The other link, or the obstacle's name."""
    @property
    def obstacle(self) -> bool:
        """Whether ``b`` is an obstacle of the scene (else a link)."""
    @property
    def distance(self) -> float:
        """The signed distance (m): the gap, or minus the depth of penetration."""
    @property
    def point_a(self) -> _Array:
        """The witness point on ``a``, (3,), map frame."""
    @property
    def point_b(self) -> _Array:
        """The witness point on ``b``, (3,), map frame."""
    @property
    def normal(self) -> _Array:
        """The unit normal from ``a`` to ``b``, (3,)."""

@final
class PosedShape:
    """A collision shape at a pose, read-only: a link's shape at a configuration
    (``Robot.collision_shapes``) or an obstacle's part (``Scene.shapes``).
    """
    @property
    def name(self) -> str:
        """The link or obstacle the shape belongs to."""
    @property
    def kind(self) -> _ShapeKind:
        """``"box"``, ``"cylinder"``, ``"sphere"``, ``"capsule"`` or ``"mesh"`` (a mesh's convex
        hull).
        """
    @property
    def dimensions(self) -> list[float]:
        """The sizes (m): box ``(x, y, z)`` full sides, cylinder and capsule ``(radius, length)``
        (a capsule's length is its cylindrical part; both along the shape's z), sphere
        ``(radius,)``, mesh ``()`` (see ``vertices``).
        """
    @property
    def pose(self) -> _Array:
        """The shape's frame in the map frame, (4, 4)."""
    @property
    def vertices(self) -> _Array | None:
        """A mesh's convex hull vertices in the shape's frame, (N, 3); None for a primitive."""
    @property
    def triangles(self) -> npt.NDArray[np.int64] | None:
        """The hull's triangles as rows of indices into ``vertices``, (M, 3); None for a primitive."""
    @property
    def mesh_path(self) -> str | None:
        """The mesh file the hull was made from; None for a primitive."""

@final
class SampledPairs:
    """The pairs of links found always and never in collision over random configurations of the
    whole tree (``Robot.sample_collision_pairs``), as MoveIt's setup assistant finds them.
    """
    @property
    def samples(self) -> int:
        """How many configurations were drawn."""
    @property
    def tested(self) -> int:
        """How many pairs were tested (neither rigidly connected nor adjacent)."""
    @property
    def always(self) -> list[tuple[str, str]]:
        """Pairs in collision in every sample."""
    @property
    def never(self) -> list[tuple[str, str]]:
        """Pairs in collision in no sample."""
    @property
    def default(self) -> list[tuple[str, str]]:
        """Pairs in collision with the joints at the positions the robot was loaded with (the
        chain's at 0 clamped into their limits), for information.
        """
    @property
    def counts(self) -> list[tuple[tuple[str, str], int]]:
        """Every tested pair with the number of samples it was in collision in: for other
        thresholds, such as MoveIt's "always" of 95% of the samples.
        """
    @property
    def disabled(self) -> list[tuple[str, str]]:
        """``always + never``: what to pass to ``Robot.with_disabled_collisions``."""

@final
class Scene:
    """Named obstacles in the map frame: boxes, cylinders, spheres, capsules and meshes (their
    convex hulls), for the robot's collision queries and the floor costmap.

    Poses are (4, 4) rigid transforms in the map frame; cylinders and capsules run along their
    pose's z. Files are YAML after ``moveit_msgs/CollisionObject`` (see ``Scene.from_file``).
    Picklable (through its YAML text).
    """
    def __new__(cls, frame_id: str = "map") -> Scene: ...
    def add_box(self, name: str, size: _ArrayLike, pose: _ArrayLike) -> None:
        """Adds a box of full side lengths ``size`` (x, y, z; m) centred at ``pose``.

        Raises:
            InputError: A name already taken, a size that is not positive and finite, or a pose
                that is not a finite rigid transform within 1e6 m of the origin (the message names
                the obstacle).
        """
    def add_cylinder(self, name: str, radius: float, length: float, pose: _ArrayLike) -> None:
        """Adds a cylinder of ``radius`` and full ``length`` (m) along its pose's z axis.

        Raises:
            InputError: As ``add_box``.
        """
    def add_sphere(self, name: str, radius: float, pose: _ArrayLike) -> None:
        """Adds a sphere of ``radius`` (m) centred at ``pose``.

        Raises:
            InputError: As ``add_box``.
        """
    def add_capsule(self, name: str, radius: float, length: float, pose: _ArrayLike) -> None:
        """Adds a capsule of ``radius`` around a segment of ``length`` (m, its cylindrical part)
        along its pose's z axis.

        Raises:
            InputError: As ``add_box``.
        """
    def add_mesh(
        self,
        name: str,
        path: _Path,
        pose: _ArrayLike,
        scale: _ArrayLike = (1.0, 1.0, 1.0),
        *,
        concave: bool | Literal["auto"] = "auto",
    ) -> None:
        """Adds the mesh file at ``path`` (STL, COLLADA or OBJ, at most 64 MiB) scaled by ``scale``,
        its frame at ``pose``, as its convex hull or as convex pieces that keep its concavity.

        ``concave`` chooses: ``"auto"`` (the default) decomposes a closed mesh whose hull
        encloses more than twice its volume (a cupboard, a shelf unit) and takes the hull of any
        other; ``True`` always decomposes; ``False`` always takes the hull. A decomposition
        (V-HACD at 64 voxels along the longest side, each piece the hull of the mesh's own
        triangles clipped to a part, checked to cover every triangle, at most 256 pieces) is
        never smaller than the mesh: a compartment inside the hull is free, a point deep inside a
        wall penetrates. It is computed once per file content and scale. A mesh of more than
        2,048 distinct vertices is hulled from its support points in 1,024 directions: exactly
        when few vertices lie outside their hull, else that hull enlarged just enough to enclose
        every vertex (by 0.4 % of its size at most on round shapes).

        Raises:
            FileReadError: The file is missing, unreadable, or larger than 64 MiB (the message
                gives its size).
            InputError: A malformed or degenerate mesh, a bad scale, pose or ``concave``, a mesh
                that ``concave=True`` cannot decompose within 256 pieces or 200,000 triangles, or
                a name already taken (the message names the obstacle and the file).
        """
    def remove(self, name: str) -> bool:
        """Removes the obstacle ``name``; returns whether there was one."""
    @staticmethod
    def from_file(
        path: _Path,
        *,
        package_dirs: Sequence[_Path] | None = (),
        frames: Mapping[str, _ArrayLike] | None = None,
    ) -> Scene:
        """Reads a scene file: MoveIt's ``.scene`` text for a path ending in ``.scene`` (see below),
        otherwise YAML: basepose's own format after ``moveit_msgs/CollisionObject``, so that a ROS
        user can write one from a message dump, or a ``moveit_msgs/PlanningScene``. Mesh paths are
        relative to the file's folder; ``package://`` URIs are looked for in ``package_dirs``
        (``<dir>/<package>/...``), then ``ROS_PACKAGE_PATH``.

        A file with every key of the format::

            frame_id: map                # optional (default map): the one frame every object is in
            objects:
              - id: table                # the obstacle's name, unique
                pose:                    # optional: the object's pose, which the poses below are
                  position: [2.0, 0.5, 0.0]  # relative to (default: identity)
                  orientation: [0, 0, 0, 1]  # quaternion x, y, z, w
                primitives:
                  - type: box            # box, sphere, cylinder, cone, capsule (or 1 to 4 as in the message)
                    dimensions: [1.2, 0.8, 0.05]
                  - type: cylinder
                    dimensions: [0.7, 0.03]    # [height, radius], MoveIt's order
                primitive_poses:         # one per primitive
                  - position: [0.0, 0.0, 0.725]
                    orientation: [0, 0, 0, 1]
                  - position: {x: 0.55, y: 0.35, z: 0.35}          # the message's mapping form also works
                    orientation: {x: 0, y: 0, z: 0, w: 1}
              - id: shelf
                header: {frame_id: map}  # optional: a frame whose pose is known (see below)
                operation: ADD           # optional: must be ADD (or 0)
                meshes:
                  - resource: package://my_world/meshes/shelf.stl  # or a path, relative to this file
                    scale: [1, 1, 1]     # optional
                    concave: auto        # optional: true, false or auto (the default; see below)
                mesh_poses: [{position: [0, 1, 0], orientation: [0, 0, 0, 1]}]

        The mapping onto the message, and where it differs:

        - ``dimensions`` follow ``shape_msgs/SolidPrimitive``: box ``[x, y, z]``, sphere
          ``[radius]``, cylinder and cone ``[height, radius]`` (a cone's box centred, its tip up
          +z; it is held as the hull of its tip and a 32-sided polygon around its base, never
          smaller). ``capsule`` is not in the message; it takes ``[height, radius]`` like the
          cylinder, ``height`` being its cylindrical part.
        - A mesh names a file (``resource``, as a URDF ``<mesh filename>``: a path, ``package://``
          or ``file://``) and a ``scale``, or is given inline as ``shape_msgs/Mesh`` is
          (``vertices: [{x: .., y: .., z: ..}, ...]``, ``triangles: [{vertex_indices: [a, b, c]},
          ...]``, or plain lists); the obstacle is the mesh's convex hull (STL, COLLADA or OBJ).
        - ``header: {frame_id: ...}`` names the object's frame (default: the file's ``frame_id``).
          ``operation`` must be ``ADD`` (or 0) if present; ``type``, ``subframe_names`` and
          ``subframe_poses`` are accepted and ignored; ``planes`` must be empty (a plane is
          unbounded). Any other key is an error.
        - A pose is a ``position`` and an ``orientation``, each optional (the origin, the identity),
          each a list or a mapping. An object has at least one primitive or mesh, and as many poses
          as it has of each.
        - Every part's pose (the object's ``pose`` times the part's) must lie within 1e6 m of the
          origin.
        - Orientations are taken as written when their norm is within 4 ulps of 1 (so that a file
          ``Scene.to_file`` wrote reads back to the same bits), normalised if it is within 1e-3 of
          1; all zeros means identity (as MoveIt reads it); anything else is an error.
        - YAML anchors and aliases (``&a``, ``*a``) are refused, since they allow a small file to
          expand exponentially, and so is nesting deeper than 64 levels. An empty file is an empty
          scene.

        ``Scene.to_file(path, format="basepose")`` writes this format back, in the scene's frame:
        one object per obstacle, primitives before meshes, cones and inline meshes as given,
        ``package://`` resources as they were given and other mesh paths relative to the written
        file's folder when beneath it (absolute otherwise).

        A ``moveit_msgs/PlanningScene`` as MoveIt writes it is read too (a document with ``world``,
        ``name``, ``robot_state``, ``fixed_frame_transforms``, ``is_diff``, ...): the
        ``world.collision_objects`` as above, placed in their ``header.frame_id`` through
        ``fixed_frame_transforms`` (``header.frame_id`` the parent, ``child_frame_id``,
        ``transform: {translation, rotation}``; a frame's transform to itself, which MoveIt writes
        for its planning frame, makes that frame the scene's); ``name`` is ``Scene.name``,
        ``robot_state.joint_state`` is ``Scene.robot_state``; the allowed collision matrix and the
        octomap are not read. ``Scene.to_file`` writes one for a ``.yaml`` path: a diff
        (``is_diff: true``) of one ``ADD`` object per obstacle in the scene's frame, its parts'
        poses in ``primitive_poses`` and ``mesh_poses``, meshes inline (the message has no mesh
        file: a mesh file is written as its convex hull, the obstacle basepose checks); a capsule,
        which the message lacks, is an ``InputError``.

        A ``.scene`` file is what RViz's Motion Planning panel exports and MoveIt's
        ``PlanningScene::loadGeometryFromStream`` reads: the scene's name on the first line, then
        per object ``* <id>``, its pose (``x y z`` and ``qx qy qz qw``; files of MoveIt before 1.1
        have none, which is told apart as MoveIt tells it: by the line after the first ``*``), the
        number of shapes and each shape's type and size (``box x y z``, ``sphere r``, ``cylinder r
        length``, ``cone r length``, ``mesh`` with its vertex and triangle counts, vertices and
        triangles), pose and colour ``r g b a``, then the subframes (a count, and a name and pose
        each), and a last line ``.``. Colours and subframes are read and not kept; a ``plane``
        (unbounded) is an ``InputError``, and so is every line that does not follow the format
        (the message names the line and what it expected). Its objects are in MoveIt's planning
        frame, which is the scene's (``frame_id`` ``map``; ``frames`` does not apply).

        ``frames`` maps a frame's name to its 4x4 pose in the map frame: objects in that frame
        are placed by it, and the scene is then in ``map``. An object in a frame that is neither
        the scene's nor known is an ``InputError`` naming the frame, and a solve with a costmap
        refuses a scene in another frame than ``map``.

        Raises:
            FileReadError: The file or a mesh is missing or unreadable.
            InputError: Text that does not follow the format (the message names the file and the
                place in it, e.g. ``objects[0] (id "table").primitives[0].dimensions``, or a
                ``.scene`` file's line), a bad obstacle (named), or an object in an unknown frame.
        """
    @staticmethod
    def from_yaml(
        text: str,
        *,
        base_dir: _Path | None = None,
        package_dirs: Sequence[_Path] | None = (),
        frames: Mapping[str, _ArrayLike] | None = None,
    ) -> Scene:
        """A scene from YAML text (the format of ``Scene.from_file``); relative mesh paths are
        taken from ``base_dir`` (default: the working directory).

        Raises:
            FileReadError: A mesh is missing or unreadable.
            InputError: As ``Scene.from_file``.
        """
    @staticmethod
    def from_scene_text(text: str) -> Scene:
        """A scene from the text of a MoveIt ``.scene`` file (the format of ``Scene.from_file``
        for a ``.scene`` path).

        Raises:
            InputError: Text that does not follow the format (the message names the line and
                what it expected there), a plane, or a bad obstacle (named).
        """
    def to_file(
        self, path: _Path, *, format: Literal["planning_scene", "scene", "basepose"] | None = None
    ) -> None:
        """Writes the scene to ``path`` in ``format``: ``"planning_scene"`` (a
        ``moveit_msgs/PlanningScene`` YAML, which MoveIt loads), ``"scene"`` (MoveIt's ``.scene``
        text, which RViz's Motion Planning panel imports) or ``"basepose"`` (basepose's own YAML,
        which keeps capsules, mesh files by path or ``package://`` URI, and the frame; mesh paths
        relative to the file's folder when beneath it). By default the path's extension decides:
        ``"scene"`` for ``.scene``, ``"planning_scene"`` otherwise. See ``Scene.from_file`` for
        each format; every one reads back to the same obstacles, to the bit.

        Raises:
            FileWriteError: The file cannot be written.
            InputError: An unknown ``format``, or a capsule in a MoveIt format (which has none;
                the message names the obstacle).
        """
    def to_yaml(self, *, format: Literal["basepose", "planning_scene"] = "basepose") -> str:
        """The scene as YAML text: in basepose's own format (mesh paths absolute, ``package://``
        URIs as given), or with ``format="planning_scene"`` as a ``moveit_msgs/PlanningScene``.

        Raises:
            InputError: An unknown ``format``, or a capsule in a PlanningScene.
        """
    def to_scene_text(self) -> str:
        """The scene as the text of a MoveIt ``.scene`` file.

        Raises:
            InputError: A capsule (the format has none; the message names the obstacle).
        """
    @property
    def name(self) -> str:
        """The scene's name: a PlanningScene's ``name``, a ``.scene`` file's first line (``""``
        unless a file or this property set one); written back by ``to_file``.
        """
    @name.setter
    def name(self, name: str) -> None: ...
    @property
    def robot_state(self) -> dict[str, float]:
        """The robot's joint positions (rad or m) by name, as a PlanningScene's
        ``robot_state.joint_state`` gave them (``{}`` for other files); written back by
        ``to_file`` in the PlanningScene format. A MoveIt robot state lists every joint, those
        of the chain too: pass the scene itself as ``Robot.from_urdf(..., joint_positions=scene)``
        to place the joints off the chain by it.

        Raises:
            InputError: (setting) not a dict of joint names to finite numbers.
        """
    @robot_state.setter
    def robot_state(self, positions: Mapping[str, float]) -> None: ...
    def to_costmap(
        self,
        resolution: float,
        *,
        z_range: _ArrayLike = (0.0, float("inf")),
        extent: _ArrayLike | None = None,
        costmap: Costmap | None = None,
    ) -> Costmap:
        """The obstacles' floor footprint between the heights of ``z_range`` as a costmap of
        ``resolution`` m/cell: over ``extent`` ``(xmin, xmax, ymin, ymax)``, by default the
        scene's box with a margin; or, with ``costmap`` (a map_server map), on that map's grid,
        a cell being an obstacle if it is in either. ``(0, the robot's height)`` is the range that
        blocks a base.

        Raises:
            CostmapError: A bad resolution (also with ``costmap``, whose own grid is used), or
                too many cells.
            InputError: A reversed or NaN ``z_range``, a bad extent, or an empty scene without an
                extent.
        """
    @property
    def frame_id(self) -> str:
        """The frame every pose is in (``map`` unless the file said otherwise)."""
    @property
    def names(self) -> list[str]:
        """The obstacles' names, in the order they were added."""
    def shapes(self) -> list[PosedShape]:
        """Every part of every obstacle, in order."""
    def __getitem__(self, name: str, /) -> list[PosedShape]: ...
    def __contains__(self, name: object, /) -> bool: ...
    def __len__(self) -> int: ...
    def __iter__(self) -> Iterator[str]: ...
    def __reduce__(self) -> tuple[Any, ...]: ...
    def __setstate__(self, state: tuple[str, list[tuple[str, float]]], /) -> None: ...

@final
class SolverOptions:
    """How the whole-body solver is tuned: every option of the loop, keyword-only.

    ``SolverOptions()`` gives basepose's tuned defaults and ``SolverOptions.paper()`` the loop
    exactly as the paper publishes it; ``options.replace(**changes)`` returns a copy with some
    options changed. Options not given keep the preset's value, read from the Rust core at run
    time (``repr(options)`` shows every value). Frozen, comparable with ``==``, picklable.

    Args:
        weights: The diagonal of W, one positive number per DoF: the cost of moving that DoF
            (None: 1 for every DoF).
        task_gain: K, one positive number for every task row, or six for ``[x y z roll pitch yaw]``.
        dt: The integration step of eq. (5).
        joint_limit_gain: The strength alpha of the joint-limit term (0 disables it), one number
            or one per DoF: each step pulls a joint back by this fraction of its offset from
            mid-range, whatever its range (stable below 2).
        tolerance: Stop when the norm of the constrained error is below this (m and rad).
        bisection_tolerance: How finely a base step blocked by the costmap is bisected (m).
        max_iterations: The most iterations in all, restarts included (at most 10^8).
        max_restarts: The most restarts from other base poses after an attempt stalls.
        max_linear_error: The position error fed to a step is clipped to this norm (m; inf: off).
        max_angular_error: The rotation error fed to a step is clipped to this norm (rad; inf: off).
        max_joint_step: A step is scaled down so that no DoF moves more than this (inf: off).
        null_space_fade: The joint-limit term fades out as |e| falls below this (0: no fading).
        literal_joint_limit_term: Use eqs. (4) and (8) as printed, projected with N = I - J# J, with
            k_i = alpha (q_max - q_min)^2 / 2 (the paper publishes no k_i), instead of the
            projection in the metric in which the nullspace motion always lowers H.
        twist_swing_error: With one rotation axis free, measure the rotation error as the smallest
            rotation to any allowed orientation (False: the free row removed, as the paper does).
        lock_joints_at_limits: Lock a joint pushed beyond a limit and recompute the step (False:
            the paper's plain clamping, eq. 6).
        slide_along_obstacles: Recompute a step the costmap truncated with the base sliding along
            the obstacle (False: the paper's plain truncation).
        record: Keep |e|, H and q of every iteration in ``Solution.trace``.
        move_out_of_obstacle: Move a base that starts in an obstacle to the nearest free position
            instead of raising ``StartPoseError``.
        time_limit: The most seconds one solve may take (None: no limit): it then returns its
            best attempt so far, within the limit plus one iteration, with status
            ``"time_limit"`` unless that attempt passed the final check. ``solve_many``,
            ``solve_best`` and the Ray batch apply it to each task. An answer stopped by the
            clock depends on the machine's speed: not reproducible to the bit as others are.

    Collision options (with a scene):
        activation_distance: In a solve with a scene (``solve(..., scene=...)``), pairs closer
            than this distance d_B (m) are pushed apart (eq. 9); must exceed
            ``collision_margin``.
        collision_gain: The gain s of the collision cost ``g = s (d - d_B)^2`` of eq. (9), summed
            over the pairs within d_B (eq. 10) and descended in the nullspace (>= 0; 0: off).
        collision_margin: A link closer than this (m, >= 0) to an obstacle is a collision: the
            final check refuses it and the steps keep every link this far from the scene. Two
            links of the robot collide when they touch.
        self_collision: Check the robot's links against each other (the pairs its collision
            model keeps), not only against the scene.
        collision_damper: The velocity damper on each pair within d_B, in [0, 1]: one step may
            close a pair's gap to 1 mm beyond the margin by at most this fraction (0: off, the
            paper's eq. 9 alone); a step that still ends closer than the margin is halved.
        collisions_from_start: Evaluate the collision terms in every iteration, as the paper's
            loop does; False checks collisions once the pose is reached and then repairs a pose
            reached in collision while the task holds it.
        collision_restarts: The most restarts of a solve with a scene (in place of
            max_restarts); they also start the arm from a seeded random posture and move a base
            that starts in an obstacle to the nearest free position.

    Raises:
        InputError: An option of the wrong type or out of its range, or an unknown option.
    """
    def __new__(
        cls,
        *,
        weights: _ArrayLike | None = ...,
        task_gain: float | _ArrayLike = ...,
        dt: float = ...,
        joint_limit_gain: float | _ArrayLike = ...,
        tolerance: float = ...,
        bisection_tolerance: float = ...,
        max_iterations: int = ...,
        max_restarts: int = ...,
        max_linear_error: float = ...,
        max_angular_error: float = ...,
        max_joint_step: float = ...,
        null_space_fade: float = ...,
        literal_joint_limit_term: bool = ...,
        twist_swing_error: bool = ...,
        lock_joints_at_limits: bool = ...,
        slide_along_obstacles: bool = ...,
        record: bool = ...,
        move_out_of_obstacle: bool = ...,
        activation_distance: float = ...,
        collision_gain: float = ...,
        collision_margin: float = ...,
        self_collision: bool = ...,
        collision_damper: float = ...,
        collisions_from_start: bool = ...,
        collision_restarts: int = ...,
        time_limit: float | None = ...,
    ) -> SolverOptions: ...
    @staticmethod
    def paper() -> SolverOptions:
        """The loop exactly as the paper publishes it (eqs. 4-8): plain clamping, plain truncation
        of blocked base steps, the full error in every step, no step scaling, no fading of the
        joint-limit term, no restarts; with a scene, collisions only through the nullspace cost
        of eqs. (9)-(10) in every iteration (no velocity damper).

        Returns:
            SolverOptions: The paper's preset; change options with ``replace``.
        """
    def replace(
        self,
        *,
        weights: _ArrayLike | None = ...,
        task_gain: float | _ArrayLike = ...,
        dt: float = ...,
        joint_limit_gain: float | _ArrayLike = ...,
        tolerance: float = ...,
        bisection_tolerance: float = ...,
        max_iterations: int = ...,
        max_restarts: int = ...,
        max_linear_error: float = ...,
        max_angular_error: float = ...,
        max_joint_step: float = ...,
        null_space_fade: float = ...,
        literal_joint_limit_term: bool = ...,
        twist_swing_error: bool = ...,
        lock_joints_at_limits: bool = ...,
        slide_along_obstacles: bool = ...,
        record: bool = ...,
        move_out_of_obstacle: bool = ...,
        activation_distance: float = ...,
        collision_gain: float = ...,
        collision_margin: float = ...,
        self_collision: bool = ...,
        collision_damper: float = ...,
        collisions_from_start: bool = ...,
        collision_restarts: int = ...,
        time_limit: float | None = ...,
    ) -> SolverOptions:
        """A copy with the given options changed (the same keywords as the constructor).

        Returns:
            SolverOptions: The new options.

        Raises:
            InputError: An option of the wrong type or out of its range, or an unknown option.
        """
    def to_dict(self) -> dict[str, Any]:
        """Every option as a dict (the keywords that rebuild these options)."""
    @property
    def weights(self) -> _Array | None:
        """The diagonal of W, or None for 1 on every DoF."""
    @property
    def task_gain(self) -> _Array:
        """K, one gain per task row ``[x y z roll pitch yaw]``, shape (6,)."""
    @property
    def joint_limit_gain(self) -> float | _Array:
        """The joint-limit term's strength: one number, or an array with one per DoF."""
    @property
    def dt(self) -> float:
        """The integration step of eq. (5)."""
    @property
    def tolerance(self) -> float:
        """The convergence threshold on the norm of the constrained error (m and rad)."""
    @property
    def bisection_tolerance(self) -> float:
        """The bisection tolerance of a blocked base step (m)."""
    @property
    def max_iterations(self) -> int:
        """The most iterations in all, restarts included."""
    @property
    def max_restarts(self) -> int:
        """The most restarts from other base poses."""
    @property
    def max_linear_error(self) -> float:
        """The clip of the position error fed to a step (m; inf: off)."""
    @property
    def max_angular_error(self) -> float:
        """The clip of the rotation error fed to a step (rad; inf: off)."""
    @property
    def max_joint_step(self) -> float:
        """The largest move of one DoF in a step (inf: off)."""
    @property
    def null_space_fade(self) -> float:
        """The error norm below which the joint-limit term fades out (0: no fading)."""
    @property
    def literal_joint_limit_term(self) -> bool:
        """Whether eqs. (4) and (8) are used as printed."""
    @property
    def twist_swing_error(self) -> bool:
        """Whether a single free rotation's error is measured by twist-swing decomposition."""
    @property
    def lock_joints_at_limits(self) -> bool:
        """Whether joints pushed beyond a limit are locked and the step recomputed."""
    @property
    def slide_along_obstacles(self) -> bool:
        """Whether a blocked base slides along the obstacle."""
    @property
    def record(self) -> bool:
        """Whether every iteration is kept in ``Solution.trace``."""
    @property
    def move_out_of_obstacle(self) -> bool:
        """Whether a base starting in an obstacle is moved out first."""
    @property
    def activation_distance(self) -> float:
        """With a scene: the distance d_B (m) within which a pair is pushed apart (eq. 9)."""
    @property
    def collision_gain(self) -> float:
        """With a scene: the gain s of the collision cost ``s (d - d_B)^2`` (eq. 9; 0: off)."""
    @property
    def collision_margin(self) -> float:
        """With a scene: a link closer than this (m) to an obstacle is a collision."""
    @property
    def self_collision(self) -> bool:
        """With a scene: whether the robot's links are checked against each other too."""
    @property
    def collision_damper(self) -> float:
        """With a scene: the fraction of a pair's gap to the margin one step may close (0: off)."""
    @property
    def collisions_from_start(self) -> bool:
        """With a scene: whether the collision terms act in every iteration (the paper's loop)
        rather than once the pose is reached.
        """
    @property
    def collision_restarts(self) -> int:
        """With a scene: the most restarts (in place of ``max_restarts``)."""
    @property
    def time_limit(self) -> float | None:
        """The most seconds one solve may take (None: no limit)."""
    def __reduce__(self) -> tuple[Any, ...]: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...

@final
class Solution:
    """The result of ``solve``: the configuration, whether it passed the final check, why not, and
    what the solve cost.
    """
    @property
    def q(self) -> _Array:
        """The best configuration: the converged one, or the one with the smallest error, in
        ``Robot.joint_names`` order; with a planar base ``base_theta`` is wrapped into (-pi, pi].
        """
    @property
    def base_pose(self) -> _Array | None:
        """The base pose ``[x, y, theta]`` (m, m, rad; theta in (-pi, pi]), the first three entries
        of ``q``; None for a robot loaded with ``base="fixed"``.
        """
    @property
    def approach_path(self) -> _Array | None:
        """With ``approach=`` and converged: the whole-body configurations of the straight approach,
        (K, dof), from the pre-grasp pose (first row) to the grasp (last row, equal to ``q``), the
        same base pose in every row. The tip stays on the segment between the two poses (within
        1e-4 m, and the target's orientation within 1e-3 rad, free axes left free), no joint
        moves more than 0.05 rad (prismatic: 0.02 m) from one row to the next, the rows are at
        most 0.01 m apart along the segment, every joint is within its limits and, with a scene,
        every row is clear by the verdict ``q`` passes. One row for a zero approach. None without
        ``approach=`` or when the solve did not converge.
        """
    @property
    def converged(self) -> bool:
        """True only after the final check: the error meets the tolerance, every joint is within
        its limits, the base is free on the costmap and, with a scene, no checked pair is closer
        than ``SolverOptions.collision_margin`` (two links of the robot: touching).
        """
    @property
    def status(self) -> _Status:
        """How the solve ended: ``"converged"``, or why not: ``"max_iterations"`` (still improving
        when the budget ran out), ``"out_of_reach"`` (the target's height is beyond the tip from
        any base pose), ``"base_blocked"`` (the costmap stopped the base), ``"joint_limits"``
        (joints held at their limits), ``"stalled"`` (a local minimum), ``"collision_blocked"``
        (obstacles of the scene or the robot's own links held the step back), ``"outside_limits"``,
        ``"base_not_free"`` or ``"in_collision"`` (the best configuration failed the final check:
        a joint beyond a limit, the base in an obstacle, a pair closer than the collision margin);
        ``"time_limit"`` (``SolverOptions.time_limit`` ran out: the best attempt so far);
        ``"base_tolerance"`` (with ``base_tolerance``: the pose is reached, but the arm alone does
        not reach it from every sample pose of the box, see ``base_tolerance_status``);
        ``"approach_blocked"`` (with ``approach=``: the target is reached, but no straight
        approach to it was found; ``q`` is the plain answer);
        ``"target_in_obstacle"`` (with a scene, the target's position lies inside an obstacle's
        solid, deeper than the collision margin: nothing was solved, ``q`` is the start, and
        ``target_obstacle`` names the obstacle); in a
        ``solve_many`` batch also ``"no_free_start"`` (no start was free: nothing was solved,
        ``q`` is where the solve would have started).
        """
    @property
    def message(self) -> str:
        """``status`` in a sentence, for people (with ``"target_in_obstacle"``, naming the obstacle)."""
    @property
    def target_obstacle(self) -> tuple[str, float] | None:
        """With ``status == "target_in_obstacle"``: the obstacle whose solid holds the target's
        position and how deep (m; at least ``SolverOptions.collision_margin``), ``(name, depth)``;
        None otherwise.
        """
    @property
    def iterations(self) -> int:
        """Updates over all attempts."""
    @property
    def restarts(self) -> int:
        """Restarts from other start poses."""
    @property
    def damped_iterations(self) -> int:
        """Iterations whose step fell back to damped least squares."""
    @property
    def truncated_iterations(self) -> int:
        """Iterations whose base step the costmap truncated."""
    @property
    def costmap_queries(self) -> int:
        """Costmap queries the solve made (0 without a costmap)."""
    @property
    def min_distance(self) -> float | None:
        """With a scene: the smallest signed distance (m) over the checked pairs at ``q`` (links
        against obstacles, and links against each other with ``SolverOptions.self_collision``,
        but for ``Robot.constant_collision_pairs``, whose distance no configuration changes),
        negative for a penetration; None without a scene, or when nothing is checked.
        """
    @property
    def closest_pair(self) -> tuple[str, str] | None:
        """The pair at ``min_distance``: ``(link, obstacle)`` or ``(link, link)``; None when
        ``min_distance`` is None.
        """
    @property
    def obstacle_distance(self) -> float | None:
        """With a scene: the distance (m) from the nearest obstacle to the nearest link at ``q``
        (negative for a penetration); None without a scene or for an empty one. The clearance to
        the furniture, apart from the robot's own pairs.
        """
    @property
    def obstacle_pair(self) -> tuple[str, str] | None:
        """The pair at ``obstacle_distance``: ``(link, obstacle)``; None when it is None."""
    @property
    def self_distance(self) -> float | None:
        """With a scene and ``SolverOptions.self_collision``: the distance (m) between the nearest
        two checked links of the robot at ``q``; None otherwise.
        """
    @property
    def self_pair(self) -> tuple[str, str] | None:
        """The pair at ``self_distance``: ``(link, link)``; None when it is None."""
    @property
    def collision_queries(self) -> int:
        """Collision queries the solve made, each of the whole robot at one configuration, the final
        check included (0 without a scene).
        """
    @property
    def position_error(self) -> float:
        """Norm of the constrained position error at ``q`` (m)."""
    @property
    def rotation_error(self) -> float:
        """Norm of the constrained rotation error at ``q`` (rad)."""
    @property
    def joint_limit_cost(self) -> float:
        """The joint-limit cost H of the paper's eq. (7) with k_i = 1 at ``q``: 0 with every bounded
        joint at mid-range, 0.25 per joint at a limit.
        """
    @property
    def trace(self) -> dict[str, npt.NDArray[Any]] | None:
        """With ``SolverOptions(record=True)``: a dict of arrays ``error`` (k,), ``joint_limit_cost``
        (k,), ``q`` (k, dof) and ``attempt`` (k,), one row per iteration (before its step);
        otherwise None.
        """
    @property
    def base_tolerance_q(self) -> _Array | None:
        """With ``base_tolerance`` given to the solve: the arm-only answers at the sample base poses
        (``base_tolerance_poses``), one whole-body configuration per row (S, dof), its first three
        entries the sample's base pose (a sample that failed holds its solve's best
        configuration); None otherwise.
        """
    @property
    def base_tolerance_poses(self) -> _Array | None:
        """With ``base_tolerance=(dx, dy, dtheta)`` given to the solve: the sample base poses
        ``[x, y, theta]`` (S, 3), in this order: 0 the base pose itself; 1-6 the face centres,
        offset by -dx, +dx in x, -dy, +dy in y, -dtheta, +dtheta in theta; 7-14 the corners
        ``(sx dx, sy dy, st dtheta)`` with the signs counting from (-, -, -) to (+, +, +), st
        fastest (x, y in the map frame, theta wrapped into (-pi, pi]); None otherwise.
        """
    @property
    def base_tolerance_status(self) -> list[_Status] | None:
        """With ``base_tolerance`` given to the solve: how the arm-only solve at each sample pose
        ended (``"converged"`` where it passed; ``"base_not_free"`` for a pose the costmap does
        not allow); None otherwise.
        """
    def __reduce__(self) -> tuple[Any, ...]: ...

def solve(
    robot: Robot,
    target: _ArrayLike,
    q0: _ArrayLike | None = None,
    *,
    costmap: Costmap | None = None,
    scene: Scene | None = None,
    reachable_from: _ArrayLike | None = None,
    free: _Axis | Sequence[_Axis] = (),
    free_frame: _FreeFrame = "world",
    approach: _ArrayLike | None = None,
    options: SolverOptions | None = None,
    base_tolerance: _ArrayLike | None = None,
) -> Solution:
    """Solves the whole-body IK for one target: where to park the base and how to hold the arm.

    Runs the loop of the paper's eqs. (4)-(6) with the base's x, y, theta in front of the chain
    (``SolverOptions`` says how it is tuned) and returns the best configuration with the final
    check's verdict. Pure: changes nothing but its result. The GIL is released while it solves;
    Ctrl-C stops it within a few milliseconds.

    Args:
        robot: The robot (``Robot.from_urdf``).
        target: The tip's goal, a (4, 4) homogeneous pose in the map frame.
        q0: The start configuration, (dof,); None starts with the arm at mid-range and the base at
            the origin, or, on a costmap, at the circle-sampled initial pose around the target
            (the paper's section IV).
        costmap: Keeps the base centre where this (inflated) costmap is free.
        reachable_from: The robot's position (x, y): the base is kept in the part of the
            costmap's free space connected to it (a base pose the robot cannot drive to is
            refused), and starts there. Needs ``costmap``; computed once per costmap.
        scene: Keeps the whole body clear of these obstacles (in the map frame, as the costmap),
            and of itself with ``SolverOptions.self_collision``: the pose is repaired while the
            task holds it when it is reached in collision, and ``converged`` needs every link at
            least ``SolverOptions.collision_margin`` from every obstacle and no two checked links
            touching (``Solution.min_distance`` and ``closest_pair`` report the nearest pair). The
            robot needs a collision model. An empty ``Scene()`` checks self-collision alone.
        free: Task axes left unconstrained: names among ``"x"``, ``"y"``, ``"z"``, ``"roll"``,
            ``"pitch"``, ``"yaw"`` (an upright can leaves ``"yaw"`` free).
        free_frame: ``"world"`` (the axes of the map frame) or ``"target"`` (the target's own).
        approach: An offset ``(dx, dy, dz)`` (m) in the target's frame: the pre-grasp pose is the
            target moved by it (``(-0.1, 0, 0)`` for a gripper that moves in along its +x). The
            solve then converges only with ``Solution.approach_path``, whole-body configurations
            from one base pose that move the tip in along the straight segment from the
            pre-grasp pose to the target, every row collision-free with a scene: the target,
            the pre-grasp pose and points every 5 cm between them are solved together for one
            base pose, and each such answer is densified with the base locked. Status
            ``"approach_blocked"`` when the target is reached but no such path was found. At
            most 1 m long; ``(0, 0, 0)`` gives a path of one row. None for no approach.
        options: How the solver is tuned; None for ``SolverOptions()``.
        base_tolerance: Room for the base's navigation error ``(dx, dy, dtheta)`` (m, m, rad;
            each at most 0.5 m or pi): ``converged`` then also needs the arm alone (the base
            locked) to reach the target, within its limits and clear of the scene, with the base
            at each of 15 sample poses of the box ``x +- dx``, ``y +- dy`` (map frame, as nav2's
            ``xy_goal_tolerance``), ``theta +- dtheta`` around the answer's base pose (its centre,
            face centres and corners, ``Solution.base_tolerance_poses``); the base is chosen so
            that they pass, else the status is ``"base_tolerance"``. None: no tolerance.

    Returns:
        Solution: The configuration, ``converged`` and ``status``, and what the solve cost.

    Raises:
        InputError: A bad target, q0, free axis, approach, scene or option (for this robot).
        UrdfError: A scene is given, but the robot has no collision model.
        StartPoseError: q0 puts the base in an obstacle or outside the reachable region (and
            ``move_out_of_obstacle`` is off), or ``reachable_from`` is not free.
        NoFreePoseError: On a costmap without q0, no circle sample around the target is free (and
            reachable).
        KeyboardInterrupt: Ctrl-C while solving.
    """

@final
class BatchSolution:
    """The results of ``solve_many`` as arrays, one row per target; ``batch[i]`` is the
    ``Solution`` of target i.

    Picklable, as numpy columns that are checked when unpickled (finite numbers, ``converged``
    exactly where the status is ``"converged"``). As with any pickle, never unpickle data from a
    source you do not trust: a pickle can run code.
    """
    @property
    def q(self) -> _Array:
        """Configurations, (N, dof)."""
    @property
    def base_pose(self) -> _Array | None:
        """Base poses ``[x, y, theta]``, (N, 3); None for a robot loaded with ``base="fixed"``."""
    @property
    def approach_path(self) -> list[_Array | None]:
        """Each solution's ``Solution.approach_path``: a (K, dof) array or None."""
    @property
    def converged(self) -> npt.NDArray[np.bool_]:
        """Whether each solve passed the final check, (N,) bool."""
    @property
    def iterations(self) -> npt.NDArray[np.int64]:
        """Iterations of each solve, restarts included, (N,) int64."""
    @property
    def restarts(self) -> npt.NDArray[np.int64]:
        """Restarts of each solve, (N,) int64."""
    @property
    def costmap_queries(self) -> npt.NDArray[np.int64]:
        """Costmap queries of each solve, (N,) int64."""
    @property
    def collision_queries(self) -> npt.NDArray[np.int64]:
        """Collision queries of each solve, (N,) int64 (0 without a scene)."""
    @property
    def min_distance(self) -> _Array:
        """The smallest signed distance over the checked pairs of each solution (m), (N,); NaN
        where ``Solution.min_distance`` is None (no scene).
        """
    @property
    def closest_pair(self) -> list[tuple[str, str] | None]:
        """The pair at each ``min_distance``, one entry per target: ``(a, b)`` or None."""
    @property
    def obstacle_distance(self) -> _Array:
        """Each solution's ``Solution.obstacle_distance`` (m), (N,); NaN where it is None."""
    @property
    def obstacle_pair(self) -> list[tuple[str, str] | None]:
        """Each solution's ``Solution.obstacle_pair``: ``(link, obstacle)`` or None."""
    @property
    def self_distance(self) -> _Array:
        """Each solution's ``Solution.self_distance`` (m), (N,); NaN where it is None."""
    @property
    def self_pair(self) -> list[tuple[str, str] | None]:
        """Each solution's ``Solution.self_pair``: ``(link, link)`` or None."""
    @property
    def position_error(self) -> _Array:
        """Constrained position error norms (m), (N,)."""
    @property
    def rotation_error(self) -> _Array:
        """Constrained rotation error norms (rad), (N,)."""
    @property
    def joint_limit_cost(self) -> _Array:
        """Joint-limit costs H, (N,)."""
    @property
    def status(self) -> list[_Status]:
        """How each solve ended (see ``Solution.status``), one name per target."""
    def __len__(self, /) -> int: ...
    def __getitem__(self, key: int, /) -> Solution: ...
    def __reduce__(self) -> tuple[Any, ...]: ...
    @staticmethod
    def _concat(parts: Iterable[BatchSolution]) -> BatchSolution: ...

def solve_many(
    robot: Robot,
    targets: _ArrayLike,
    q0: _ArrayLike | None = None,
    *,
    costmap: Costmap | None = None,
    scene: Scene | None = None,
    reachable_from: _ArrayLike | None = None,
    free: _Axis | Sequence[_Axis] = (),
    free_frame: _FreeFrame = "world",
    approach: _ArrayLike | None = None,
    options: SolverOptions | None = None,
    threads: int | None = None,
    progress: bool | Callable[[int, int], object] | None = None,
    base_tolerance: _ArrayLike | None = None,
) -> BatchSolution:
    """Solves many targets in parallel in Rust with the GIL released; each result equals that of
    ``solve`` on the same target, whatever the number of threads.

    Each thread takes the next unsolved target until none is left. A batch of a few targets is
    solved on the calling thread. Ctrl-C stops the batch between targets (and within a long
    solve); a ``progress`` callback that raises stops it too, and its exception is raised.

    Args:
        robot: The robot.
        targets: The tip's goals, an (N, 4, 4) stack of poses.
        q0: One start (dof,) for every target, (N, dof) starts, or None (as in ``solve``).
        costmap: Keeps the base centre where this (inflated) costmap is free.
        reachable_from: The robot's position (x, y): every base is kept where it can drive from
            there (as in ``solve``). Needs ``costmap``.
        scene: Keeps the whole body clear of these obstacles, as in ``solve``.
        free: Task axes left unconstrained, the same for every target.
        free_frame: ``"world"`` or ``"target"``.
        approach: An offset ``(dx, dy, dz)`` in each target's frame, as in ``solve``; the paths
            are ``BatchSolution.approach_path``.
        options: How the solver is tuned; None for ``SolverOptions()``.
        base_tolerance: Room for the base's navigation error ``(dx, dy, dtheta)``, the same for
            every target, as in ``solve``.
        threads: The number of threads, at least 1; None for one per core.
        progress: True to print ``done/total`` to stderr, or a callable ``f(done, total)``
            called about every 0.2 s and at the end; None or False for neither.

    Returns:
        BatchSolution: The results as arrays, one row per target. A target with no free start
            (no free circle sample around it on the costmap, or a start whose base is in an
            obstacle) is a row of status ``"no_free_start"``, not the batch's failure.

    Raises:
        InputError: Bad targets, starts, free axes, scene, options or threads; a target's own
            error names its index (``targets[3]: ...``).
        UrdfError: A scene is given, but the robot has no collision model.
        KeyboardInterrupt: Ctrl-C while solving (the partial results are dropped).
    """

def check_base_tolerance(
    robot: Robot,
    q: _ArrayLike | Solution,
    target: _ArrayLike,
    base_tolerance: _ArrayLike,
    *,
    costmap: Costmap | None = None,
    reachable_from: _ArrayLike | None = None,
    scene: Scene | None = None,
    free: _Axis | Sequence[_Axis] = (),
    free_frame: _FreeFrame = "world",
    options: SolverOptions | None = None,
) -> tuple[_Array, _Array, list[_Status]]:
    """Checks a base tolerance at a configuration: an arm-only solve (the base locked, with the same
    costmap, scene and options as ``solve``) at each of the 15 sample base poses of the box
    ``base_tolerance`` around the base pose of ``q`` (the order of
    ``Solution.base_tolerance_poses``): at the centre from ``q``, elsewhere from the centre's
    answer. With ``base_tolerance=(0, 0, 0)`` every sample is the base pose of ``q``: one
    arm-only solve from ``q``.

    Args:
        robot: The robot (planar base).
        q: A configuration (dof,), or a ``Solution`` (its ``q``).
        target: The tip's goal, a (4, 4) pose in the map frame.
        base_tolerance: The box ``(dx, dy, dtheta)`` (m, m, rad), as in ``solve``.
        costmap: The (inflated) costmap the sample poses must be free on.
        reachable_from: The robot's position (x, y), as in ``solve``. Needs ``costmap``.
        scene: The obstacles the arm must keep clear of, as in ``solve``.
        free: Task axes left unconstrained, as in ``solve``.
        free_frame: ``"world"`` or ``"target"``.
        options: How the arm-only solves are tuned; None for ``SolverOptions()``.

    Returns:
        tuple[numpy.ndarray, numpy.ndarray, list[str]]: The sample poses (15, 3), the arm-only
            answers (15, dof) (whole-body configurations, the sample's base first) and how each
            solve ended (``"converged"`` where the sample passed), as the ``Solution.base_tolerance_*``
            properties of a solve.

    Raises:
        InputError: A bad q, target, tolerance, free axis, scene or option, or a robot without a
            planar base.
        UrdfError: A scene is given, but the robot has no collision model.
        KeyboardInterrupt: Ctrl-C while solving.
    """

def tolerated_base_error(
    robot: Robot,
    q: _ArrayLike | Solution,
    target: _ArrayLike,
    *,
    largest: _ArrayLike = (0.1, 0.1, 0.2),
    resolution: float = 0.01,
    costmap: Costmap | None = None,
    reachable_from: _ArrayLike | None = None,
    scene: Scene | None = None,
    free: _Axis | Sequence[_Axis] = (),
    free_frame: _FreeFrame = "world",
    options: SolverOptions | None = None,
) -> _Array | None:
    """The largest base error a configuration tolerates: the largest box ``s * largest``
    (``0 <= s <= 1``) whose samples all pass, for the base anywhere in ``x +- dx``, ``y +- dy``
    (map frame) and ``theta +- dtheta`` around the base pose of ``q``.

    A box passes when an arm-only solve (the base locked, with the same costmap, scene and
    options as ``solve``) reaches the target at each of its 15 sample poses (the order of
    ``Solution.base_tolerance_poses``): at the centre from ``q``, elsewhere from the centre's
    answer. The scale is found by bisection: ``largest`` when it passes, otherwise the interval
    ``[0, 1]`` is halved until it is narrower than ``resolution``, and the largest scale that
    passed is returned (the box returned passed; the bisection assumes that a box inside a
    passing box passes).

    Args:
        robot: The robot (planar base).
        q: A configuration (dof,), or a ``Solution`` (its ``q``).
        target: The tip's goal, a (4, 4) pose in the map frame.
        largest: The largest box ``(dx, dy, dtheta)`` (m, m, rad) considered; each entry at most
            0.5 m (dx, dy) or pi (dtheta), not all zero.
        resolution: The bisection's resolution as a fraction of ``largest``, in (0, 1).
        costmap: The (inflated) costmap the sample poses must be free on.
        reachable_from: The robot's position (x, y), as in ``solve``. Needs ``costmap``.
        scene: The obstacles the arm must keep clear of, as in ``solve``.
        free: Task axes left unconstrained, as in ``solve``.
        free_frame: ``"world"`` or ``"target"``.
        options: How the arm-only solves are tuned; None for ``SolverOptions()``.

    Returns:
        numpy.ndarray | None: The box ``(dx, dy, dtheta)`` tolerated, (3,); None when ``q`` itself
            does not pass (the arm-only solve at its own base pose fails).

    Raises:
        InputError: A bad q, target, largest, resolution, free axis, scene or option, or a robot
            without a planar base.
        UrdfError: A scene is given, but the robot has no collision model.
        KeyboardInterrupt: Ctrl-C while solving.
    """

def approach_path(
    robot: Robot,
    q: _ArrayLike,
    target: _ArrayLike,
    approach: _ArrayLike,
    *,
    scene: Scene | None = None,
    free: _Axis | Sequence[_Axis] = (),
    free_frame: _FreeFrame = "world",
    options: SolverOptions | None = None,
) -> _Array | None:
    """The straight approach to ``target`` from the configuration ``q`` with the base held where
    ``q`` puts it: what tells whether an answer (of a solve without ``approach=``) can be
    approached straight. The rows have every property of ``Solution.approach_path``.

    Args:
        robot: The robot.
        q: The configuration at the target, (dof,) (a solve's ``Solution.q``).
        target: The tip's goal, a (4, 4) pose.
        approach: The offset ``(dx, dy, dz)`` (m) in the target's frame, as in ``solve``.
        scene: Every row must be clear of these obstacles (and of the robot's own links with
            ``SolverOptions.self_collision``), with ``SolverOptions.collision_margin``.
        free: Task axes left unconstrained (as in ``solve``).
        free_frame: ``"world"`` or ``"target"``.
        options: The tolerance, the twist-swing error and the collision margins; None for
            ``SolverOptions()``.

    Returns:
        numpy.ndarray | None: The path, (K, dof), from the pre-grasp pose (first row) to ``q``
            (last row); None when the arm alone cannot move the tip in along the segment from
            ``q`` (a pose out of reach, a joint jumping, a row in collision, or ``q`` not at the
            target).

    Raises:
        InputError: A bad q, target, approach, free axis or option.
        UrdfError: A scene is given, but the robot has no collision model.
    """

def default_start(
    robot: Robot,
    target: _ArrayLike,
    *,
    costmap: Costmap | None = None,
    reachable_from: _ArrayLike | None = None,
) -> _Array:
    """The start configuration ``solve`` uses for ``target`` when it is given no ``q0``: the arm at
    mid-range and the base at the origin, or, on a costmap, the base at the circle-sampled initial
    pose around the target (the paper's section IV, mirrored for a right arm, on circles 1, 1.5, 2
    and 3 times the paper's radius until one has a free pose).

    Args:
        robot: The robot.
        target: The tip's goal, a (4, 4) pose.
        costmap: The (inflated) costmap the base must start free on.
        reachable_from: The robot's position (x, y): the start is one it can drive to from there.
            Needs ``costmap``.

    Returns:
        numpy.ndarray: The start configuration, (dof,).

    Raises:
        NoFreePoseError: On a costmap, no circle sample around the target is free (and reachable).
        StartPoseError: ``reachable_from`` is not free on the costmap.
        InputError: A bad robot, target or costmap.
    """

@final
class Costmap:
    """An occupancy grid in ROS conventions with an exact distance field, optionally inflated by a
    footprint radius and safety margin; answers whether the base centre may stand at a point.

    Row 0 is the lowest y (nav_msgs/OccupancyGrid layout); unknown cells and everything outside the
    map are obstacles. Immutable; build one with :meth:`Costmap.from_array` or
    :meth:`Costmap.from_ros_map`, then :meth:`Costmap.inflate` it.
    """
    @staticmethod
    def from_array(data: _ArrayLike, resolution: float, origin: _ArrayLike = (0.0, 0.0)) -> Costmap:
        """A costmap from a 2-D array in OccupancyGrid layout (row 0 the lowest y, x along columns).

        Cells with occupancy >= 65 (map_server's default ``occupied_thresh``) and unknown cells are
        obstacles; so is everything outside the map. The exact Euclidean distance field is computed
        once, here.

        Args:
            data: A (height, width) array: integer occupancy 0..100 and -1 for unknown, or booleans
                (True = obstacle); at most 2^28 cells.
            resolution: Metres per cell.
            origin: The (x, y) of the lower-left corner of cell (0, 0), metres.

        Returns:
            Costmap: The map, not inflated (``inflate`` it by the robot's footprint).

        Raises:
            CostmapError: An empty or too large grid, a bad resolution or origin, occupancy outside
                -1..100.
            OutOfMemoryError: The distance field does not fit in memory.
            InputError: data that is not a 2-D integer or bool array.
        """
    @staticmethod
    def from_ros_map(yaml_path: str | PathLike[str]) -> Costmap:
        """Loads a ROS map_server map: the YAML file and the PGM or PNG image it names, read as nav2's
        map_server reads them (trinary, scale or raw mode; thresholds, negate, origin).

        Args:
            yaml_path: The map's YAML file.

        Returns:
            Costmap: The map, not inflated.

        Raises:
            FileReadError: The YAML or image is missing, not a regular file, or too large.
            MapFileError: Malformed YAML (aliases are refused) or image, a missing or bad key, a
                non-zero origin yaw.
        """
    def inflate(self, footprint_or_radius: float | _ArrayLike | Robot, safety_margin: float = 0.0) -> Costmap:
        """The map inflated by the footprint's circumscribed radius plus a safety margin (the paper's
        section II-E). The inflation replaces any earlier one; the grid is shared, not copied.

        Args:
            footprint_or_radius: A radius (> 0, m), an (N, 2) polygon (N >= 3) in the base frame
                whose farthest vertex from the base centre gives the radius, or a Robot (its
                ``base_footprint()``).
            safety_margin: Added to the radius (m, >= 0).

        Returns:
            Costmap: The inflated map.

        Raises:
            InputError: A bad radius, polygon or margin.
            UrdfError: A robot without a base footprint.
        """
    @overload
    def is_free(self, x: float, y: float) -> bool:
        """Whether the base centre may stand at (x, y): inside the map, not in an obstacle, and its
        ``clearance`` more than ``inflation_radius``, so that no free point is closer than that to
        any obstacle cell's area.

        Args:
            x: Numbers or arrays (broadcast against each other), m.
            y: Numbers or arrays, m.

        Returns:
            bool | numpy.ndarray: A bool, or a bool array of the broadcast shape.
        """
    @overload
    def is_free(self, x: _ArrayLike, y: _ArrayLike) -> npt.NDArray[np.bool_]: ...
    @overload
    def distance(self, x: float, y: float) -> float:
        """The distance field at the point's cell: metres from the cell's centre to the nearest
        obstacle cell centre (0 in obstacles and outside the map).

        Args:
            x: Numbers or arrays (broadcast), m.
            y: Numbers or arrays, m.

        Returns:
            float | numpy.ndarray: A number, or an array of the broadcast shape.
        """
    @overload
    def distance(self, x: _ArrayLike, y: _ArrayLike) -> _Array: ...
    @overload
    def clearance(self, x: float, y: float) -> float:
        """A lower bound on the distance from the point to every obstacle cell's area (and to the
        map's outside): ``distance`` less the point's distance from its cell centre, less half a
        cell diagonal; 0 in obstacles and outside the map. Never more than the true distance.

        Args:
            x: Numbers or arrays (broadcast), m.
            y: Numbers or arrays, m.

        Returns:
            float | numpy.ndarray: A number, or an array of the broadcast shape.
        """
    @overload
    def clearance(self, x: _ArrayLike, y: _ArrayLike) -> _Array: ...
    @overload
    def cost(self, x: float, y: float) -> float:
        """1 where not free, else ``exp(-3 * (clearance - inflation_radius))``: lower with more
        clearance (the initial pose prefers low cost).

        Args:
            x: Numbers or arrays (broadcast), m.
            y: Numbers or arrays, m.

        Returns:
            float | numpy.ndarray: A number in (0, 1], or an array of the broadcast shape.
        """
    @overload
    def cost(self, x: _ArrayLike, y: _ArrayLike) -> _Array: ...
    def free_fraction(self, start: _ArrayLike, end: _ArrayLike, tolerance: float = 0.001) -> float:
        """The bisection of the paper's section II-E: the largest fraction of a base step that keeps
        the base free. Finds a boundary crossing, not necessarily the first.

        Args:
            start: The step's (x, y), assumed free.
            end: Where the step would end, (x, y).
            tolerance: How finely to bisect, metres along the step.

        Returns:
            float: s in [0, 1] such that ``start + s (end - start)`` is free; 1.0 if ``end`` is.

        Raises:
            InputError: A point that is not finite, or a tolerance that is not positive.
        """
    @property
    def width(self) -> int:
        """Cells per row (along x)."""
    @property
    def height(self) -> int:
        """Rows (along y)."""
    @property
    def resolution(self) -> float:
        """Metres per cell."""
    @property
    def origin(self) -> tuple[float, float]:
        """The (x, y) of the lower-left corner of cell (0, 0)."""
    @property
    def inflation_radius(self) -> float:
        """Footprint radius plus safety margin; 0 if not inflated."""
    @property
    def occupancy(self) -> npt.NDArray[np.int8]:
        """The occupancy, int8 of shape (height, width), row 0 the lowest y: 0..100, -1 unknown."""
    @property
    def occupied(self) -> npt.NDArray[np.bool_]:
        """The obstacle cells, bool (height, width): occupancy at or above map_server's threshold
        (65, i.e. 0.65), before inflation.
        """
    @property
    def unknown(self) -> npt.NDArray[np.bool_]:
        """The unknown cells (occupancy -1), bool (height, width)."""
    @property
    def distance_field(self) -> _Array:
        """Metres from each cell centre to the nearest obstacle cell centre, float64 (height, width)."""
    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(xmin, xmax, ymin, ymax)`` in metres, e.g. for matplotlib's ``imshow(..., origin="lower")``."""
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class PoseSamples:
    """The samples of :func:`initial_pose`, one array entry per heading (for plotting Fig. 16)."""
    @property
    def x(self) -> _Array:
        """Base x of each sample."""
    @property
    def y(self) -> _Array:
        """Base y of each sample."""
    @property
    def theta(self) -> _Array:
        """Base heading of each sample, in (-pi, pi]."""
    @property
    def free(self) -> npt.NDArray[np.bool_]:
        """Whether each sample's base centre is free."""
    @property
    def distance(self) -> _Array:
        """Clearance (``Costmap.clearance``) of each sample."""
    @property
    def cost(self) -> _Array:
        """Costmap cost of each sample."""
    def __len__(self) -> int: ...

@final
class InitialPose:
    """The result of :func:`initial_pose`."""
    @property
    def pose(self) -> _Array:
        """The chosen base pose ``[x, y, theta]``."""
    @property
    def chosen(self) -> int:
        """The index of the chosen sample."""
    @property
    def radius(self) -> float:
        """The radius of the sample circle, ``hypot(x_offset, y_offset)``."""
    @property
    def samples(self) -> PoseSamples:
        """Every sample: arrays ``x``, ``y``, ``theta``, ``free``, ``distance``, ``cost``."""

def initial_pose(
    costmap: Costmap,
    object_xy: _ArrayLike,
    *,
    x_offset: float | None = None,
    y_offset: float | None = None,
    arm: Literal["left", "right"] = "left",
    samples: int | None = None,
) -> InitialPose:
    """The initial base pose of the paper's section IV (Fig. 16): base poses on a circle around the
    object, each with the object at ``(x_offset, y_offset)`` in the base frame (``y`` mirrored for
    ``arm="right"``); the free one with the most clearance wins.

    Args:
        costmap: The (inflated) costmap the base centre must be free on.
        object_xy: The object's (x, y) in the map frame (m).
        x_offset: Where the object should be ahead of the base (m); None for the paper's value
            from AMIGO's workspace analysis, 0.5 m.
        y_offset: Where it should be to the side, for the left arm (m); None for 0.2 m.
        arm: ``"left"`` or ``"right"``.
        samples: The number of headings sampled, evenly from 0; None for 36.

    Returns:
        InitialPose: The chosen pose and every sample (for plotting).

    Raises:
        NoFreePoseError: No sample is free (the message says whether the object is outside the map).
        InputError: Bad arguments.
    """

@final
class Candidate:
    """One way of doing a pick: an arm (the robot loaded to that arm's tip) and a grasp (the tip's
    target pose, with the axes left free), for ``solve_best``.

    Args:
        robot: The robot, loaded to the tip that grasps (``Robot.from_urdf(urdf, tip)``).
        target: The tip's goal, a (4, 4) pose in the map frame.
        free: Task axes left unconstrained (as in ``solve``).
        free_frame: ``"world"`` or ``"target"``.

    Raises:
        InputError: A bad robot, target or free axis.
    """
    def __new__(
        cls,
        robot: Robot,
        target: _ArrayLike,
        free: _Axis | Sequence[_Axis] = (),
        free_frame: _FreeFrame = "world",
    ) -> Candidate: ...
    @property
    def robot(self) -> Robot:
        """The robot (to the tip that grasps)."""
    @property
    def target(self) -> _Array:
        """The tip's goal, (4, 4)."""
    @property
    def free(self) -> tuple[_Axis, ...]:
        """The task axes left free, in row order."""
    @property
    def free_frame(self) -> _FreeFrame:
        """The frame the free axes are named in."""
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class Choice:
    """What ``solve_best`` returns: every candidate's solution, the best one and the ranking."""
    @property
    def solutions(self) -> list[Solution | None]:
        """Every candidate's ``Solution``, in the candidates' order; None for a candidate that was
        not solved (``status`` says why).
        """
    @property
    def status(self) -> list[_CandidateStatus]:
        """How each candidate ended: its solution's ``status``, ``"no_free_start"`` (no start around
        its target is free, or reachable), or ``"skipped"`` (by ``early_exit``).
        """
    @property
    def messages(self) -> list[str]:
        """``status`` of each candidate in a sentence."""
    @property
    def best(self) -> int | None:
        """The index of the best candidate; None when none converged."""
    @property
    def best_solution(self) -> Solution | None:
        """The best candidate's ``Solution``; None when none converged."""
    @property
    def ranking(self) -> list[int]:
        """The converged candidates that are ranked, best first (ties in the candidates' order)."""
    @property
    def scores(self) -> _Array:
        """Each candidate's score (lower is better), (N,); ``inf`` for a candidate that is not ranked."""
    def __len__(self) -> int: ...

def solve_best(
    candidates: Iterable[Candidate],
    *,
    costmap: Costmap | None = None,
    reachable_from: _ArrayLike | None = None,
    scene: Scene | None = None,
    rank: _Rank | dict[_Rank, float] = "joint_limit_cost",
    current_base: _ArrayLike | None = None,
    approach: _ArrayLike | None = None,
    options: SolverOptions | None = None,
    threads: int | None = None,
    early_exit: bool = False,
    base_tolerance: _ArrayLike | None = None,
) -> Choice:
    """Solves several candidates (arms, grasps, objects) and chooses the best, in one call.

    Every candidate is solved as ``solve`` solves it alone (its start: the default start of
    ``solve``, in the region ``costmap`` and ``reachable_from`` give), in parallel with the GIL
    released (a call of up to 4 candidates, or ``threads=1``, in turn on the calling thread); the
    converged ones are ranked by ``rank``, lowest score first:

    ``score = w_H * H + w_travel * drive - w_clearance * clearance``,

    with H the joint-limit cost of eq. (7) (``Solution.joint_limit_cost``), ``drive`` the length
    (m) of the shortest drive over the costmap from ``current_base`` to the solved base position
    (``TravelField``; the straight line without a costmap; a base the robot cannot drive to is
    not ranked), and ``clearance`` the costmap's clearance (m) at it. Ctrl-C stops the call.

    Args:
        candidates: The ``Candidate`` objects (at least one).
        costmap: Keeps every base where this (inflated) costmap is free; travel and clearance are
            measured on it.
        reachable_from: The robot's position (x, y): every base is kept where it can drive from
            there. Needs ``costmap``.
        scene: Keeps every candidate's whole body clear of these obstacles and of itself, as in
            ``solve``; a candidate converges only collision-free. Every robot needs a collision
            model.
        rank: ``"joint_limit_cost"`` (the paper's criterion, section III-C), ``"travel"`` (the
            shortest drive from ``current_base``), ``"clearance"`` (the largest clearance from
            obstacles), or a dict of non-negative weights by those names (a weighted sum).
        current_base: Where the base stands now, (x, y) or (x, y, theta): what travel is measured
            from. Needed by a ranking with travel.
        approach: An offset ``(dx, dy, dz)`` in each candidate's target frame, as in ``solve``:
            every candidate must also be approached straight from its pre-grasp pose.
        options: How the solver is tuned; None for ``SolverOptions()``.
        threads: The number of threads, at least 1; None for one per core.
        early_exit: Solve in order of a lower bound on the score, as many candidates at a time as
            there are threads, and stop once the best score is below every bound left: the
            candidates left are ``"skipped"``. ``best`` is then the one a full call chooses; the
            bounds (from the straight line to each target and the map's clearance near it) prune
            only rankings with travel or clearance.
        base_tolerance: Room for the base's navigation error ``(dx, dy, dtheta)``, the same for
            every candidate, as in ``solve``: a candidate converges only when its arm reaches
            from every sample pose of the box.

    Returns:
        Choice: Every candidate's solution, the best one and the ranking.

    Raises:
        InputError: No candidates, a bad rank or weight, a ranking by travel without
            ``current_base`` or by clearance without ``costmap``, bad options or threads.
        UrdfError: A scene is given, but a candidate's robot has no collision model.
        StartPoseError: ``reachable_from`` or ``current_base`` is not free on the costmap.
        KeyboardInterrupt: Ctrl-C while solving.
    """

@final
class SharedBaseSolution:
    """What ``solve_shared_base`` returns: the shared base pose, each robot's configuration, and
    each target's errors.
    """
    @property
    def base_pose(self) -> _Array:
        """The base pose ``[x, y, theta]`` every target is reached from (theta in (-pi, pi])."""
    @property
    def q(self) -> list[_Array]:
        """One configuration per target, each in its robot's joint order (``Robot.joint_names``),
        base first: the same base in each, and with ``simultaneous`` the same value of every
        common joint.
        """
    @property
    def converged(self) -> bool:
        """True only after the final check: every target within tolerance by FK, every joint within
        its limits, the base free, and with a scene every configuration clear of it.
        """
    @property
    def status(self) -> _Status:
        """How the solve ended (the names of ``Solution.status``)."""
    @property
    def message(self) -> str:
        """What the result means, in a sentence: the status, and when targets are not reached, which
        ones and whether each is reached alone.
        """
    @property
    def reached(self) -> npt.NDArray[np.bool_]:
        """Whether each target is within tolerance, (N,) bool."""
    @property
    def reachable_alone(self) -> list[bool] | None:
        """When the solve did not converge, whether a solve of its own reaches each target (a target
        out of reach, or a set no one base pose reaches); None when it converged.
        """
    @property
    def position_error(self) -> _Array:
        """Each target's constrained position error norm (m), (N,)."""
    @property
    def rotation_error(self) -> _Array:
        """Each target's constrained rotation error norm (rad), (N,)."""
    @property
    def joint_limit_cost(self) -> float:
        """The joint-limit cost H (k_i = 1) over every joint of the solve."""
    @property
    def iterations(self) -> int:
        """Updates over all attempts."""
    @property
    def restarts(self) -> int:
        """Restarts from other base poses."""
    @property
    def damped_iterations(self) -> int:
        """Iterations whose step fell back to damped least squares."""
    @property
    def truncated_iterations(self) -> int:
        """Iterations whose base step the costmap truncated."""
    @property
    def costmap_queries(self) -> int:
        """Costmap queries the solve made."""
    @property
    def min_distance(self) -> float | None:
        """With a scene: the smallest distance of a checked pair over every target's configuration
        (m; negative for a penetration), the colliding pair's when there is one; None without a
        scene.
        """
    @property
    def closest_pair(self) -> tuple[str, str] | None:
        """The names of that pair (a link, and a link or an obstacle); None without a scene."""
    @property
    def collision_queries(self) -> int:
        """Collision queries the solve made (0 without a scene)."""
    @property
    def joint_names(self) -> list[str]:
        """The DoFs of the whole solve: the base, then every joint by name (``simultaneous``) or
        every target's joints as ``targets[t]/name``.
        """
    @property
    def q_union(self) -> _Array:
        """The configuration of the whole solve, in ``joint_names`` order."""
    def __len__(self) -> int: ...

def solve_shared_base(
    robots: Robot | Sequence[Robot],
    targets: _ArrayLike,
    *,
    simultaneous: bool = False,
    costmap: Costmap | None = None,
    reachable_from: _ArrayLike | None = None,
    scene: Scene | None = None,
    free: _Axis | Sequence[_Axis] = (),
    free_frame: _FreeFrame = "world",
    q0: Sequence[_ArrayLike] | None = None,
    options: SolverOptions | None = None,
) -> SharedBaseSolution:
    """Solves one base pose from which every target is reached: the base shared, and with
    ``simultaneous`` every joint the robots' chains have in common (matched by name).

    ``simultaneous=False``: the targets are reached one after another without moving the base
    (clearing a table); each target gets its own torso and arm configuration.
    ``simultaneous=True``: all at once (a tray held in both grippers): the whole robot is one
    configuration, so the torso (and any other common joint) has one value for every target. Both
    are one IK problem: the stacked task of every target, one Jacobian column per DoF of the union,
    the loop of ``solve`` (the weighted pseudo-inverse with the joint-limit term in its nullspace,
    clamping, the costmap's truncation of the base step, restarts) and a final check by FK of every
    target. With ``scene``, every target's configuration must be clear of it and of its robot's
    own links: an attempt that reaches the targets in collision gives way to the next start (the
    stacked loop does not repair it), and the solve converges only collision-free. A target that
    no common base pose reaches is reported in ``reached``, with
    ``reachable_alone`` telling whether a solve of its own reaches it. The GIL is released while it
    solves; Ctrl-C stops it.

    Args:
        robots: One ``Robot`` for every target, or one per target (loaded to the tip that reaches
            it; the robots must share the URDF root link and a planar base).
        targets: The tips' goals, an (N, 4, 4) stack of poses.
        simultaneous: Share every common joint (True) or the base only (False).
        costmap: Keeps the base centre where this (inflated) costmap is free.
        reachable_from: The robot's position (x, y): the base is kept where it can drive from
            there. Needs ``costmap``.
        scene: Obstacles every target's configuration keeps clear of (with the margins of
            ``solve``); every robot needs a collision model. Pass the scene's floor map
            (``Scene.to_costmap``, inflated) as ``costmap`` too: it keeps the base out of the
            furniture, which restarts alone rarely do.
        free: Task axes left unconstrained, the same for every target.
        free_frame: ``"world"`` or ``"target"``.
        q0: One start configuration per target, each (dof,) in its robot's joint order (the
            shared joints must agree); None for the default start: every joint at mid-range, the
            base at the origin, or on a costmap at the circle-sampled pose around the targets' mean
            position.
        options: How the solver is tuned; None for ``SolverOptions()`` (``record`` is not used).

    Returns:
        SharedBaseSolution: The base pose, each robot's configuration, and each target's errors.

    Raises:
        InputError: Bad robots (another URDF root, a fixed base, a joint name that means another
            joint), targets, free axes, q0, scene or options.
        UrdfError: A scene is given, but a robot has no collision model.
        StartPoseError: q0 puts the base outside the region, or ``reachable_from`` is not free.
        NoFreePoseError: On a costmap without q0, no circle sample around the targets is free.
        KeyboardInterrupt: Ctrl-C while solving.
    """

@final
class TravelField:
    """The length of the shortest drive over an inflated costmap from the robot's position to every
    point: through free cells (a cell is free when its centre is; to its 8 neighbours, diagonals
    only when both cells beside them are free, so a drive never cuts a corner), at most 8% above
    the straight line on open floor and never below it. What ``solve_best(rank="travel")`` ranks
    by; the cells with a finite distance are the region ``reachable_from`` keeps the base in.

    Computed by Dijkstra once per costmap and start cell and kept with the costmap (the most recent
    8 start cells).

    Args:
        costmap: The (inflated) costmap, e.g. ``Costmap.inflate(robot, 0.05)``.
        current_base: Where the base stands now, (x, y) or (x, y, theta).

    Raises:
        InputError: A bad costmap or position.
        StartPoseError: ``current_base`` is not free on the costmap.
    """
    def __new__(cls, costmap: Costmap, current_base: _ArrayLike) -> TravelField: ...
    @property
    def current_base(self) -> tuple[float, float]:
        """The start position ``(x, y)``."""
    @overload
    def distance(self, x: float, y: float) -> float:
        """The drive's length (m) to each point; ``inf`` where no drive leads (an obstacle, another
        region, outside the map).

        Args:
            x: Numbers or arrays (broadcast), m.
            y: Numbers or arrays, m.

        Returns:
            float | numpy.ndarray: A number, or an array of the broadcast shape.
        """
    @overload
    def distance(self, x: _ArrayLike, y: _ArrayLike) -> _Array: ...
    def path(self, x: float, y: float) -> _Array | None:
        """The drive to (x, y): the start, the free cell centres it passes, and (x, y).

        Returns:
            numpy.ndarray | None: An (M, 2) array of points, or None where no drive leads.
        """
    @property
    def reachable(self) -> npt.NDArray[np.bool_]:
        """Whether each cell can be driven to, (height, width) bool, row 0 the lowest y."""
    @property
    def cell_distances(self) -> _Array:
        """The drive's length (m) from the start cell's centre to each cell centre, (height,
        width), ``inf`` where no drive leads; row 0 the lowest y.
        """

@final
class GridSearchOptions:
    """How ``grid_search`` is tuned (grid search after Yamazaki et al. 2008), keyword-only; the
    defaults come from the Rust core. Frozen, comparable, picklable.

    Args:
        cell_size: The grid spacing in x and y (m).
        half_width: The grid covers the square ``object +- half_width`` (m).
        heading_offsets: The headings tried in a cell, as offsets (rad) from facing the object;
            each costs its own IK.
        restarts: The number of random start cells of the hill climbing.
        seed: The seed of the start-cell draw.
        score: What a cell scores: ``"manipulability"`` or ``"joint_limits"`` (minus H).
        ik: The ``SolverOptions`` of every per-cell arm IK.

    Raises:
        InputError: An option of the wrong type or out of its range, or an unknown option.
    """
    def __new__(
        cls,
        *,
        cell_size: float = ...,
        half_width: float = ...,
        heading_offsets: _ArrayLike = ...,
        restarts: int = ...,
        seed: int = ...,
        score: _Score = ...,
        ik: SolverOptions = ...,
    ) -> GridSearchOptions: ...
    def replace(
        self,
        *,
        cell_size: float = ...,
        half_width: float = ...,
        heading_offsets: _ArrayLike = ...,
        restarts: int = ...,
        seed: int = ...,
        score: _Score = ...,
        ik: SolverOptions = ...,
    ) -> GridSearchOptions:
        """A copy with the given options changed (the same keywords as the constructor).

        Returns:
            GridSearchOptions: The new options.

        Raises:
            InputError: An option of the wrong type or out of its range, or an unknown option.
        """
    def to_dict(self) -> dict[str, Any]:
        """Every option as a dict (the keywords that rebuild these options)."""
    @property
    def cell_size(self) -> float:
        """The grid spacing (m)."""
    @property
    def half_width(self) -> float:
        """Half the side of the searched square (m)."""
    @property
    def heading_offsets(self) -> _Array:
        """The heading offsets tried in a cell (rad)."""
    @property
    def restarts(self) -> int:
        """The number of random start cells."""
    @property
    def seed(self) -> int:
        """The seed of the start-cell draw."""
    @property
    def score(self) -> _Score:
        """``"manipulability"`` or ``"joint_limits"``."""
    @property
    def ik(self) -> SolverOptions:
        """The options of every per-cell arm IK."""
    def __reduce__(self) -> tuple[Any, ...]: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...

@final
class PopulationSearchOptions:
    """How ``population_search`` is tuned (after Berenson et al. 2008), keyword-only; the defaults
    come from the Rust core. Frozen, comparable, picklable.

    Args:
        population: The number of individuals (base poses).
        max_generations: The most generations after the initial population.
        patience: Stop after this many generations without ``min_improvement``.
        min_improvement: The relative improvement of the best score that counts as progress.
        margin: Initial positions are drawn within the arm's reach plus this (m).
        heading_spread: Initial headings are drawn within this of facing the object (rad).
        position_sigma: The standard deviation of the mutation of x and y (m).
        heading_sigma: The standard deviation of the mutation of theta (rad).
        crossover: The probability that a child blends two parents.
        seed: The seed of all random draws.
        score: What an individual scores: ``"manipulability"`` or ``"joint_limits"``.
        ik: The ``SolverOptions`` of every per-individual arm IK.

    Raises:
        InputError: An option of the wrong type or out of its range, or an unknown option.
    """
    def __new__(
        cls,
        *,
        population: int = ...,
        max_generations: int = ...,
        patience: int = ...,
        min_improvement: float = ...,
        margin: float = ...,
        heading_spread: float = ...,
        position_sigma: float = ...,
        heading_sigma: float = ...,
        crossover: float = ...,
        seed: int = ...,
        score: _Score = ...,
        ik: SolverOptions = ...,
    ) -> PopulationSearchOptions: ...
    def replace(
        self,
        *,
        population: int = ...,
        max_generations: int = ...,
        patience: int = ...,
        min_improvement: float = ...,
        margin: float = ...,
        heading_spread: float = ...,
        position_sigma: float = ...,
        heading_sigma: float = ...,
        crossover: float = ...,
        seed: int = ...,
        score: _Score = ...,
        ik: SolverOptions = ...,
    ) -> PopulationSearchOptions:
        """A copy with the given options changed (the same keywords as the constructor).

        Returns:
            PopulationSearchOptions: The new options.

        Raises:
            InputError: An option of the wrong type or out of its range, or an unknown option.
        """
    def to_dict(self) -> dict[str, Any]:
        """Every option as a dict (the keywords that rebuild these options)."""
    @property
    def population(self) -> int:
        """The number of individuals."""
    @property
    def max_generations(self) -> int:
        """The most generations."""
    @property
    def patience(self) -> int:
        """Generations without improvement before stopping."""
    @property
    def min_improvement(self) -> float:
        """The relative improvement that counts as progress."""
    @property
    def margin(self) -> float:
        """The margin beyond the reach of the initial positions (m)."""
    @property
    def heading_spread(self) -> float:
        """The spread of the initial headings (rad)."""
    @property
    def position_sigma(self) -> float:
        """The mutation's standard deviation in x and y (m)."""
    @property
    def heading_sigma(self) -> float:
        """The mutation's standard deviation in theta (rad)."""
    @property
    def crossover(self) -> float:
        """The crossover probability."""
    @property
    def seed(self) -> int:
        """The seed of all random draws."""
    @property
    def score(self) -> _Score:
        """``"manipulability"`` or ``"joint_limits"``."""
    @property
    def ik(self) -> SolverOptions:
        """The options of every per-individual arm IK."""
    def __reduce__(self) -> tuple[Any, ...]: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...

@final
class BaselineResult:
    """What a baseline search found and everything it cost."""
    @property
    def base_pose(self) -> _Array:
        """The best valid base pose ``[x, y, theta]`` (NaN when not ``valid``)."""
    @property
    def q(self) -> _Array:
        """The whole-body configuration (base, then arm) of the planar robot; empty when not valid."""
    @property
    def valid(self) -> bool:
        """Whether a valid (free, reached, verified) base pose was found."""
    @property
    def score(self) -> float:
        """The best candidate's score (manipulability, or -H)."""
    @property
    def ik_calls(self) -> int:
        """The number of arm IK solves."""
    @property
    def ik_iterations(self) -> int:
        """The arm IK iterations over all solves."""
    @property
    def converged_ik_calls(self) -> int:
        """The arm IK solves that converged."""
    @property
    def converged_ik_iterations(self) -> int:
        """The iterations of the converged solves only."""
    @property
    def costmap_queries(self) -> int:
        """The costmap queries made."""
    @property
    def evaluated_poses(self) -> int:
        """The distinct base poses evaluated."""

def grid_search(
    robot: Robot,
    target: _ArrayLike,
    *,
    costmap: Costmap | None = None,
    free: _Axis | Sequence[_Axis] = (),
    free_frame: _FreeFrame = "world",
    options: GridSearchOptions | None = None,
) -> BaselineResult:
    """Grid search after Yamazaki et al. (2008), one of the approaches the paper compares against:
    base positions on a grid around the object, an arm-only IK per cell, hill climbing over the 8
    neighbours from random start cells. Every IK iteration and costmap query is counted.

    Args:
        robot: A planar-base robot.
        target: The tip's goal, a (4, 4) pose.
        costmap: Keeps the base centre where this (inflated) costmap is free.
        free: Task axes left unconstrained (as in ``solve``).
        free_frame: ``"world"`` or ``"target"``.
        options: A ``GridSearchOptions``; None for its defaults.

    Returns:
        BaselineResult: The best valid base pose, and everything the search cost.

    Raises:
        InputError: Bad arguments, a fixed-base robot, or free axes whose meaning changes with the
            base's heading (a world-frame x without y).
    """

def population_search(
    robot: Robot,
    target: _ArrayLike,
    *,
    costmap: Costmap | None = None,
    free: _Axis | Sequence[_Axis] = (),
    free_frame: _FreeFrame = "world",
    options: PopulationSearchOptions | None = None,
) -> BaselineResult:
    """Population search after Berenson et al. (2008), the paper's other comparison: a population
    of base poses around the object, an arm-only IK per individual, evolved by selection,
    crossover and mutation. Every IK iteration and costmap query is counted.

    Args:
        robot: A planar-base robot.
        target: The tip's goal, a (4, 4) pose.
        costmap: Keeps the base centre where this (inflated) costmap is free.
        free: Task axes left unconstrained (as in ``solve``).
        free_frame: ``"world"`` or ``"target"``.
        options: A ``PopulationSearchOptions``; None for its defaults.

    Returns:
        BaselineResult: The best valid base pose, and everything the search cost.

    Raises:
        InputError: Bad arguments or a fixed-base robot.
    """

def clear_caches() -> None:
    """Empties basepose's process-wide caches: the convex hulls of mesh files, kept by file content
    and scale (at most 256 MiB of them, the least recently used dropped first). Robots and scenes
    keep the hulls they hold; the next load of a mesh reads and hulls it again.
    """
