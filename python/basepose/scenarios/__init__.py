"""The paper's scenes (its sections III-A, III-C, III-D and IV) on AMIGO, as plain data.

Every scene is a function that returns a :class:`Scenario`: the robot, the costmap (raw and inflated
by the robot's base footprint plus a safety margin), the grasp target(s), the initial base poses
and the solver parameters of the experiment. Nothing is solved here; :mod:`basepose.reproduce`
runs the scenes. Dimensions are those of a real home: rooms of 4-5 m, a 1.4 x 0.7 m desk with
0.74 m top, a 1.2 x 0.6 m side table against a wall, a soft-drink can (0.066 m diameter,
0.12 m high) grasped at half its height.

AMIGO's gripper frame (``amigo/grippoint_left``) sits 0.14 m ahead of the hand along the hand's
x axis: **x is the approach direction** (the grasp vector), y the direction in which the two
fingers close, z completes the frame. A grasp target with approach yaw ``psi`` in the ground plane,
fingers closing horizontally, is therefore ``Rz(psi)`` at the grasp point (:func:`grasp`).

Coordinates: the map frame of each room has its origin at the room's lower-left outer corner,
x to the right, y up, as ROS maps do; costmaps are ``Costmap.from_array`` grids (row 0 = lowest y).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

import basepose
from basepose.literals import Axis

__all__ = [
    "RESOLUTION",
    "SAFETY_MARGIN",
    "TIP",
    "Rect",
    "Scenario",
    "amigo",
    "grasp",
    "front_starts",
    "solid",
    "room",
    "table",
    "corner",
    "sweep",
    "initial",
    "SCENES",
]

#: Costmap cell size (m), as ROS maps commonly use.
RESOLUTION = 0.05
#: Safety margin added to the base footprint's circumscribed radius when inflating (m).
SAFETY_MARGIN = 0.05
#: The paper uses AMIGO's left gripper.
TIP = "amigo/grippoint_left"
#: Wall thickness (m).
WALL = 0.1
#: The can: radius and height (m); it is grasped at half its height.
CAN_RADIUS = 0.033
CAN_HEIGHT = 0.12
#: The thickness of the desk's top (m).
DESK_TOP = 0.03


@dataclass(frozen=True)
class Rect:
    """An axis-aligned rectangle in the map frame: ``x0 <= x <= x1``, ``y0 <= y <= y1`` (m)."""

    x0: float
    y0: float
    x1: float
    y1: float
    label: str = ""

    @property
    def width(self) -> float:
        return self.x1 - self.x0

    @property
    def height(self) -> float:
        return self.y1 - self.y0


@dataclass
class Scenario:
    """One experiment: everything needed to run and draw it."""

    name: str
    section: str
    description: str
    robot: basepose.Robot
    #: The occupancy as the robot's map has it (walls, legs, table footprints), not inflated.
    obstacles: basepose.Costmap
    #: ``obstacles`` inflated by the robot's base footprint and ``SAFETY_MARGIN``: where the base
    #: centre may be.
    costmap: basepose.Costmap
    #: The grasp targets, 4x4 poses in the map frame, by label (one solve each).
    targets: dict[str, np.ndarray]
    #: Initial base poses (x, y, theta), one row each; the arm starts at mid-range.
    initial_poses: np.ndarray
    #: The object's position (x, y, z) in the map frame.
    object_xyz: np.ndarray
    #: Task axes left free (``free=`` of :func:`basepose.solve`) per target label; absent: none.
    free: dict[str, tuple[Axis, ...]] = field(default_factory=dict)
    #: Furniture drawn in the figures (whether or not it is in the costmap).
    furniture: list[Rect] = field(default_factory=list)
    #: Experiment parameters (joint-limit gains, circle offsets, ...).
    parameters: dict[str, Any] = field(default_factory=dict)
    #: The furniture in 3D (boxes), for the 3D view (:func:`basepose.view`) and collision checks;
    #: the paper's solves see only the costmap.
    solids: basepose.Scene | None = None

    def q0(self, index: int = 0) -> np.ndarray:
        """The start configuration for initial pose ``index``: that base pose, the arm at mid-range."""
        q = self.robot.mid_configuration()
        q[:3] = self.initial_poses[index]
        return q


def amigo() -> basepose.Robot:
    """AMIGO's whole-body chain to the left gripper: base x, y, theta, torso, 7 arm joints (11 DoF)."""
    return basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), TIP)


def grasp(position: tuple[float, float, float], approach_yaw: float) -> np.ndarray:
    """A grasp target: the gripper's x axis (approach) horizontal at ``approach_yaw`` (rad), its
    fingers closing horizontally, at ``position`` (m)."""
    c, s = np.cos(approach_yaw), np.sin(approach_yaw)
    target = np.eye(4)
    target[:2, :2] = [[c, -s], [s, c]]
    target[:3, 3] = position
    return target


def room(width: float, depth: float, obstacles: list[Rect]) -> basepose.Costmap:
    """A walled ``width`` x ``depth`` room (outer size, m) with ``obstacles`` filled in."""
    columns, rows = round(width / RESOLUTION), round(depth / RESOLUTION)
    grid = np.zeros((rows, columns), dtype=bool)
    wall = round(WALL / RESOLUTION)
    grid[:wall, :] = grid[-wall:, :] = grid[:, :wall] = grid[:, -wall:] = True
    # A cell is an obstacle when its centre lies in a rectangle.
    xs = (np.arange(columns) + 0.5) * RESOLUTION
    ys = (np.arange(rows) + 0.5) * RESOLUTION
    for rect in obstacles:
        cols = (xs >= rect.x0) & (xs <= rect.x1)
        rws = (ys >= rect.y0) & (ys <= rect.y1)
        grid[np.ix_(rws, cols)] = True
    return basepose.Costmap.from_array(grid, RESOLUTION, origin=(0.0, 0.0))


def solid(scene: basepose.Scene, rect: Rect, bottom: float, top: float, name: str) -> None:
    """Adds ``rect`` as a box from height ``bottom`` to ``top`` (m) to ``scene``."""
    pose = np.eye(4)
    pose[:3, 3] = ((rect.x0 + rect.x1) / 2, (rect.y0 + rect.y1) / 2, (bottom + top) / 2)
    scene.add_box(name, (rect.width, rect.height, top - bottom), pose)


def front_starts(
    object_xy: tuple[float, float],
    distances: tuple[float, ...],
    bearings_deg: tuple[float, ...],
    heading_offsets_deg: tuple[float, ...],
) -> np.ndarray:
    """Initial base poses with the object in front of the robot: for every distance d and
    bearing phi (the direction from the base to the object), the base at ``object - d (cos phi,
    sin phi)`` heading ``phi + offset``, the offsets taken in turn. The paper's "random initial
    pose, with the constraint that the robot should have the object somewhere in front of him",
    made deterministic so that every run sees the same starts."""
    poses = []
    k = 0
    for d in distances:
        for phi_deg in bearings_deg:
            phi = np.radians(phi_deg)
            offset = np.radians(heading_offsets_deg[k % len(heading_offsets_deg)])
            k += 1
            poses.append([object_xy[0] - d * np.cos(phi), object_xy[1] - d * np.sin(phi), phi + offset])
    return np.array(poses)


def _check_starts(scene: Scenario) -> Scenario:
    free = scene.costmap.is_free(scene.initial_poses[:, 0], scene.initial_poses[:, 1])
    if not np.all(free):
        raise AssertionError(f"{scene.name}: initial poses {np.flatnonzero(~free)} are not free")
    return scene


def table() -> Scenario:
    """III-A (Fig. 2-5): a can on a desk near its front edge, grasped with the left gripper
    perpendicular to that edge, from 12 initial base poses 1.6-2.4 m away. Only the desk's four
    legs and the walls are in the costmap (the base may go under the desk top, as in the paper)."""
    robot = amigo()
    desk = Rect(3.3, 1.3, 4.0, 2.7, "desk 1.4 x 0.7 m, top 0.74 m")
    leg = 0.05
    legs = [
        Rect(x, y, x + leg, y + leg, "leg")
        for x in (desk.x0 + 0.02, desk.x1 - 0.02 - leg)
        for y in (desk.y0 + 0.02, desk.y1 - 0.02 - leg)
    ]
    obstacles = room(5.0, 4.0, legs)
    costmap = obstacles.inflate(robot, SAFETY_MARGIN)
    top = 0.74
    can = np.array([desk.x0 + 0.12, 2.1, top + CAN_HEIGHT / 2])  # 0.12 m from the edge
    starts = front_starts(
        (can[0], can[1]), (1.6, 2.0, 2.4), (-30.0, -10.0, 10.0, 30.0), (-25.0, 10.0, 25.0, -10.0)
    )
    solids = basepose.Scene()
    solid(solids, desk, top - DESK_TOP, top, "desk top")
    for i, rect in enumerate(legs):
        solid(solids, rect, 0.0, top - DESK_TOP, f"desk leg {i}")
    scene = Scenario(
        name="table",
        section="III-A",
        description="can on a desk near its edge, left gripper, grasp vector perpendicular to the edge",
        robot=robot,
        obstacles=obstacles,
        costmap=costmap,
        targets={"perpendicular": grasp(tuple(can), 0.0)},
        initial_poses=starts,
        object_xyz=can,
        furniture=[desk, *legs],
        parameters={"iteration_claim": 80},
        solids=solids,
    )
    return _check_starts(scene)


#: The corner scene's fixed grasp vectors: approach yaw (deg) in the map frame.
CORNER_GRASP_YAWS = (60.0, 90.0, 120.0, 150.0)


def corner() -> Scenario:
    """III-C (Fig. 9-13): a can on a side table in the corner of a room, 0.3 m from the left
    wall; the table's whole footprint is an obstacle (the base cannot go under it). Four fixed
    grasp vectors (approach yaw 60, 90, 120, 150 deg), each its own solve, against one solve
    with the gripper's yaw about the vertical left free (the can is axisymmetric)."""
    robot = amigo()
    side_table = Rect(WALL, 3.3, WALL + 1.2, 4.0 - WALL, "side table 1.2 x 0.6 m, top 0.72 m")
    obstacles = room(4.0, 4.0, [side_table])
    costmap = obstacles.inflate(robot, SAFETY_MARGIN)
    top = 0.72
    # 0.3 m from the left wall, 0.12 m from the table's front edge: one pose on the circle of
    # section IV (radius hypot(0.5, 0.2) m) keeps AMIGO's footprint and the margin clear of both.
    can = np.array([WALL + 0.3, side_table.y0 + 0.12, top + CAN_HEIGHT / 2])
    targets = {f"yaw {yaw:.0f}": grasp(tuple(can), np.radians(yaw)) for yaw in CORNER_GRASP_YAWS}
    targets["yaw free"] = grasp(tuple(can), np.radians(90.0))
    starts = front_starts((can[0], can[1]), (1.6, 2.0, 2.4), (100.0, 115.0, 130.0), (-20.0, 15.0, 25.0))
    solids = basepose.Scene()
    solid(solids, side_table, 0.0, top, "side table")
    scene = Scenario(
        name="corner",
        section="III-C",
        description="can on a table 0.3 m from a wall, table footprint an obstacle, 4 grasp vectors vs yaw free",
        robot=robot,
        obstacles=obstacles,
        costmap=costmap,
        targets=targets,
        initial_poses=starts,
        object_xyz=can,
        free={"yaw free": ("yaw",)},
        furniture=[side_table],
        parameters={"paper_free_yaw_iterations": 89, "grasp_yaws_deg": CORNER_GRASP_YAWS},
        solids=solids,
    )
    return _check_starts(scene)


#: The joint-limit gains of the sweep: none, then five increasing ones (basepose's default is 0.5).
SWEEP_GAINS = (0.0, 0.05, 0.2, 0.5, 1.0, 1.5)


def sweep() -> Scenario:
    """III-D (Fig. 14-15): the corner scene with yaw free, solved with joint-limit gain 0 and
    five increasing gains (``parameters['joint_limit_gains']``)."""
    scene = corner()
    scene.name = "sweep"
    scene.section = "III-D"
    scene.description = "corner scene, yaw free, joint-limit gain 0 and five increasing gains"
    scene.targets = {"yaw free": scene.targets["yaw free"]}
    scene.parameters = {"joint_limit_gains": SWEEP_GAINS}
    return scene


def initial() -> Scenario:
    """IV (Fig. 16): the initial base pose from the circle samples around the object on the
    corner scene (radius hypot(0.5, 0.2) m, 36 samples), against the scene's random starts."""
    scene = corner()
    scene.name = "initial"
    scene.section = "IV"
    scene.description = "circle-sampled initial pose (x_offset 0.5 m, y_offset 0.2 m) vs random starts"
    scene.targets = {"yaw free": scene.targets["yaw free"]}
    scene.parameters = {"x_offset": 0.5, "y_offset": 0.2, "samples": 36}
    return scene


#: The scenes by name, as ``basepose demo NAME`` knows them.
SCENES = {"table": table, "corner": corner, "sweep": sweep, "initial": initial}
