"""basepose: where to park a mobile manipulator's base so that its arm can grasp an object.

basepose puts the base's planar degrees of freedom x, y, theta in front of the arm's kinematic
chain and solves one inverse-kinematics problem for the whole chain; the base part of the
solution is the base pose.

>>> import basepose
>>> robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
>>> robot.dof
11
"""

from pathlib import Path
from typing import TYPE_CHECKING, Any

from basepose._basepose import (
    BaselineResult,
    BaseposeError,
    BaseposeWarning,
    BatchSolution,
    Candidate,
    Choice,
    Contact,
    Costmap,
    CostmapError,
    FileReadError,
    FileWriteError,
    GridSearchOptions,
    InitialPose,
    InputError,
    InternalError,
    LinkNotFoundError,
    MapFileError,
    NoFreePoseError,
    OutOfMemoryError,
    PopulationSearchOptions,
    PosedShape,
    PoseSamples,
    Robot,
    SampledPairs,
    Scene,
    SharedBaseSolution,
    Solution,
    SolverOptions,
    StartPoseError,
    TravelField,
    UrdfError,
    __version__,
    approach_path,
    check_base_tolerance,
    clear_caches,
    default_start,
    grid_search,
    initial_pose,
    population_search,
    solve,
    solve_best,
    solve_many,
    solve_shared_base,
    tolerated_base_error,
)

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
    "approach_path",
    "solve_shared_base",
    "tolerated_base_error",
    "check_base_tolerance",
    "default_start",
    "clear_caches",
    "shipped_urdf",
    "shipped_srdf",
    "shipped_map",
    "SHIPPED_ROBOTS",
    "SHIPPED_MAPS",
    "View",
    "view",
]

_DATA = Path(__file__).parent / "data"

#: The robot models that ship with basepose, and their arm tips.
SHIPPED_ROBOTS: dict[str, tuple[str, ...]] = {
    "amigo": ("amigo/grippoint_left", "amigo/grippoint_right"),
    "pr2": ("l_gripper_tool_frame", "r_gripper_tool_frame"),
}


def shipped_urdf(name: str) -> Path:
    """The path of a robot model that ships with basepose (see ``SHIPPED_ROBOTS``)."""
    if name not in SHIPPED_ROBOTS:
        raise InputError(f"no shipped robot named {name!r}; shipped robots: {', '.join(SHIPPED_ROBOTS)}")
    return _DATA / f"{name}.urdf"


def shipped_srdf(name: str) -> Path:
    """The path of the self-collision matrix (a MoveIt SRDF of ``<disable_collisions>`` pairs) of
    a robot model that ships with basepose, sampled from the model by ``tools/make_srdf.py``:
    pass it as ``Robot.from_urdf(shipped_urdf(name), tip, srdf=shipped_srdf(name))`` before
    solving with a scene, so that pairs the primitive shapes keep in collision (or never bring
    into it) are not checked.
    """
    if name not in SHIPPED_ROBOTS:
        raise InputError(f"no shipped robot named {name!r}; shipped robots: {', '.join(SHIPPED_ROBOTS)}")
    return _DATA / f"{name}.srdf"


#: The example maps that ship with basepose (map_server YAML + PGM, made by tools/make_map.py).
SHIPPED_MAPS: tuple[str, ...] = ("room",)


def shipped_map(name: str) -> Path:
    """The path of the YAML file of an example map that ships with basepose (see ``SHIPPED_MAPS``)."""
    if name not in SHIPPED_MAPS:
        raise InputError(f"no shipped map named {name!r}; shipped maps: {', '.join(SHIPPED_MAPS)}")
    return _DATA / f"{name}.yaml"


if TYPE_CHECKING:
    from basepose.viewer import View, view


def __getattr__(name: str) -> Any:
    """``View`` and ``view`` (the 3D view, ``basepose.viewer``), imported when first used: a solve
    needs neither the viewer nor its dependencies."""
    if name in ("View", "view"):
        from basepose import viewer

        return getattr(viewer, name)
    raise AttributeError(f"module 'basepose' has no attribute {name!r}")
