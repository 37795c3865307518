"""Scenes with furniture in 3D, for the collision-aware solve (``solve(..., scene=...)``) on AMIGO.

The paper keeps only the base centre out of a 2D costmap and leaves a collision-free arm to
future work (its eqs. 9-10). These scenes are where that matters: the paper's table scene with
the desk as a box (the base may go under the desk top, as in the paper, but the torso may not go
through it), a can on the middle board of a bookcase (boards above and below the hand), a can
deep on a table (40 cm from its edge: the arm reaches over the top), and the corner scene with its
side table as a box. Each is a :class:`CollisionScene`; nothing is solved here
(:func:`basepose.reproduce.run_collision_scene` solves one with and without the scene).

Coordinates are those of :mod:`basepose.scenarios`: a map frame, x to the right, y up, z up, the
floor at z = 0; the floor map the base is kept free on is the furniture's footprint below
:data:`BASE_BLOCKING_HEIGHT` (legs, or the whole piece where it stands on the floor), inflated by
the robot's base footprint and :data:`~basepose.scenarios.SAFETY_MARGIN`.
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass

import numpy as np

import basepose
from basepose.literals import Axis
from basepose.scenarios import CAN_HEIGHT, RESOLUTION, SAFETY_MARGIN, TIP, grasp

__all__ = [
    "BASE_BLOCKING_HEIGHT",
    "CollisionScene",
    "amigo_for_scenes",
    "desk",
    "shelf",
    "deep_table",
    "corner_table",
    "approach_shelf",
    "APPROACH",
    "COLLISION_SCENES",
]

#: What stands below this height (m) blocks the base in the floor map; a desk top above it
#: does not (the base may go under it, as in the paper's table scene).
BASE_BLOCKING_HEIGHT = 0.3


@dataclass
class CollisionScene:
    """One grasp among furniture: everything needed to solve and draw it."""

    name: str
    description: str
    robot: basepose.Robot
    #: The furniture as obstacles of the whole body.
    scene: basepose.Scene
    #: The furniture's footprint below :data:`BASE_BLOCKING_HEIGHT`, inflated: where the base
    #: centre may be.
    costmap: basepose.Costmap
    #: The grasp, a 4x4 pose in the map frame.
    target: np.ndarray
    #: Task axes left free (``free=`` of :func:`basepose.solve`).
    free: tuple[Axis, ...] = ()


@functools.cache
def _amigo(seed: int) -> basepose.Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", basepose.BaseposeWarning)
        robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), TIP)
    sampled = robot.sample_collision_pairs(2000, seed=seed)
    robot = robot.with_disabled_collisions(sampled.disabled + sampled.default)
    rng = np.random.default_rng(seed)
    counts: dict[tuple[str, str], int] = {}
    for _ in range(300):
        for contact in robot.collisions(robot.random_configuration(rng)):
            counts[contact.a, contact.b] = counts.get((contact.a, contact.b), 0) + 1
    return robot.with_disabled_collisions([pair for pair, n in counts.items() if n > 150])


def amigo_for_scenes(seed: int = 0) -> basepose.Robot:
    """The shipped AMIGO (left gripper) for solves with a scene: its self-collision pairs as
    MoveIt's setup assistant would leave them, and without the pairs that the shipped primitive
    model puts in collision in most configurations.

    Disabled: the pairs :meth:`basepose.Robot.sample_collision_pairs` finds always or never in
    collision, or in collision at the loaded joint positions (the off-chain right arm overlaps
    the torso), and the pairs in collision in more than half of 300 random configurations (the
    elbow's and the wrist's neighbouring cylinders, which overlap through their joints). The same
    ``seed``, the same robot.
    """
    return _amigo(seed)


def _box(scene: basepose.Scene, name: str, low: tuple[float, ...], high: tuple[float, ...]) -> None:
    """Adds the axis-aligned box from corner ``low`` to corner ``high`` (m)."""
    lo, hi = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
    pose = np.eye(4)
    pose[:3, 3] = (lo + hi) / 2
    scene.add_box(name, hi - lo, pose)


def _table(
    scene: basepose.Scene, name: str, x: tuple[float, float], y: tuple[float, float], top: float
) -> None:
    """A table: a 4 cm top at height ``top`` over ``x`` x ``y`` and four 5 cm legs, 2 cm in."""
    _box(scene, f"{name} top", (x[0], y[0], top - 0.04), (x[1], y[1], top))
    leg = 0.05
    for i, lx in enumerate((x[0] + 0.02, x[1] - 0.02 - leg)):
        for j, ly in enumerate((y[0] + 0.02, y[1] - 0.02 - leg)):
            _box(scene, f"{name} leg {2 * i + j}", (lx, ly, 0.0), (lx + leg, ly + leg, top - 0.04))


def _floor_map(robot: basepose.Robot, scene: basepose.Scene, extent: tuple[float, ...]) -> basepose.Costmap:
    footprint = scene.to_costmap(RESOLUTION, z_range=(0.0, BASE_BLOCKING_HEIGHT), extent=extent)
    return footprint.inflate(robot, SAFETY_MARGIN)


def desk() -> CollisionScene:
    """The paper's table scene (III-A) with the desk as a box: a 1.4 x 0.7 m desk, top 0.74 m,
    a can 0.12 m from its front edge grasped perpendicular to that edge. Only the legs block the
    base (it may go under the top, as in the paper); the top is an obstacle of the whole body."""
    robot = amigo_for_scenes()
    scene = basepose.Scene()
    _table(scene, "desk", (3.3, 4.0), (1.3, 2.7), 0.74)
    can = (3.3 + 0.12, 2.1, 0.74 + CAN_HEIGHT / 2)
    return CollisionScene(
        name="desk",
        description="can 0.12 m from the front edge of a desk (top 0.74 m), grasped perpendicular to the edge",
        robot=robot,
        scene=scene,
        costmap=_floor_map(robot, scene, (1.0, 5.0, 0.0, 4.0)),
        target=grasp(can, 0.0),
    )


def shelf() -> CollisionScene:
    """A can on the middle board of a bookcase (0.4 m deep, 0.8 m wide, boards 0.35 m apart at
    0.45, 0.80 and 1.15 m), 0.22 m in from the front, grasped from the front with its yaw free:
    the hand goes between the boards above and below."""
    robot = amigo_for_scenes()
    scene = basepose.Scene()
    x0, x1, y0, y1 = 2.0, 2.4, -0.4, 0.4
    _box(scene, "bookcase back", (x1 - 0.02, y0, 0.0), (x1, y1, 1.5))
    _box(scene, "bookcase left side", (x0, y1 - 0.02, 0.0), (x1, y1, 1.5))
    _box(scene, "bookcase right side", (x0, y0, 0.0), (x1, y0 + 0.02, 1.5))
    for height in (0.10, 0.45, 0.80, 1.15, 1.50):
        _box(scene, f"bookcase board {height:.2f} m", (x0, y0, height - 0.02), (x1, y1, height))
    can = (x0 + 0.22, 0.0, 0.80 + CAN_HEIGHT / 2)
    return CollisionScene(
        name="shelf",
        description="can on the middle board of a bookcase (boards 0.35 m apart), yaw free",
        robot=robot,
        scene=scene,
        costmap=_floor_map(robot, scene, (-1.0, 3.0, -2.0, 2.0)),
        target=grasp(can, 0.0),
        free=("yaw",),
    )


def deep_table() -> CollisionScene:
    """A can 0.4 m in from the near edge of a 0.8 x 1.2 m table (top 0.75 m), grasped from the
    side with its yaw free: the forearm has to stay above the table top all the way in."""
    robot = amigo_for_scenes()
    scene = basepose.Scene()
    _table(scene, "table", (2.0, 2.8), (-0.6, 0.6), 0.75)
    can = (2.0 + 0.40, 0.1, 0.75 + CAN_HEIGHT / 2)
    return CollisionScene(
        name="deep_table",
        description="can 0.40 m in from a table's edge (top 0.75 m), yaw free",
        robot=robot,
        scene=scene,
        costmap=_floor_map(robot, scene, (-1.0, 4.0, -2.5, 2.5)),
        target=grasp(can, 0.0),
        free=("yaw",),
    )


def corner_table() -> CollisionScene:
    """The corner scene (III-C) with its side table as a box: a 1.2 x 0.6 m table, top 0.72 m,
    its whole footprint on the floor, in the corner of two walls; the can 0.3 m from the left wall
    and 0.12 m from the front edge, yaw free."""
    robot = amigo_for_scenes()
    scene = basepose.Scene()
    _box(scene, "left wall", (0.0, 0.0, 0.0), (0.1, 4.0, 2.0))
    _box(scene, "back wall", (0.0, 3.9, 0.0), (4.0, 4.0, 2.0))
    _box(scene, "side table", (0.1, 3.3, 0.0), (1.3, 3.9, 0.72))
    can = (0.1 + 0.3, 3.3 + 0.12, 0.72 + CAN_HEIGHT / 2)
    return CollisionScene(
        name="corner_table",
        description="can on a side table 0.3 m from a wall (top 0.72 m, footprint on the floor), yaw free",
        robot=robot,
        scene=scene,
        costmap=_floor_map(robot, scene, (-0.5, 4.0, 0.0, 4.5)),
        target=grasp(can, np.radians(90.0)),
        free=("yaw",),
    )


#: The approach offset of :func:`approach_shelf` (m, in the target's frame): 10 cm straight out
#: along the gripper's x axis.
APPROACH = (-0.10, 0.0, 0.0)


def approach_shelf() -> CollisionScene:
    """A can at the back of a bookcase compartment (0.4 m deep, boards 0.35 m apart at 0.45,
    0.80 and 1.15 m), 0.30 m in from the front, grasped from the front with the gripper level and
    square to the back (no axis free), to be approached straight along the gripper's axis over
    the last 10 cm (:data:`APPROACH`): the plain answer reaches the can with the arm nearly
    stretched, coming in at an angle, from where the hand cannot move straight in."""
    robot = amigo_for_scenes()
    scene = basepose.Scene()
    x0, x1, y0, y1 = 2.0, 2.4, -0.4, 0.4
    _box(scene, "bookcase back", (x1 - 0.02, y0, 0.0), (x1, y1, 1.5))
    _box(scene, "bookcase left side", (x0, y1 - 0.02, 0.0), (x1, y1, 1.5))
    _box(scene, "bookcase right side", (x0, y0, 0.0), (x1, y0 + 0.02, 1.5))
    for height in (0.10, 0.45, 0.80, 1.15, 1.50):
        _box(scene, f"bookcase board {height:.2f} m", (x0, y0, height - 0.02), (x1, y1, height))
    can = (x0 + 0.30, 0.0, 0.80 + CAN_HEIGHT / 2)
    return CollisionScene(
        name="approach",
        description="can 0.30 m deep in a bookcase compartment, approached straight over the last 10 cm",
        robot=robot,
        scene=scene,
        costmap=_floor_map(robot, scene, (-1.0, 3.0, -2.0, 2.0)),
        target=grasp(can, 0.0),
    )


#: The scenes by name, as ``basepose demo NAME`` knows them.
COLLISION_SCENES = {
    "desk": desk,
    "shelf": shelf,
    "deep_table": deep_table,
    "corner_table": corner_table,
}
