"""The collision-aware solve on random tables and shelves, checked by coal on the exact meshes,
against the collision-unaware solve and the usual rejection loops.

    .venv/bin/python benches/collision_solve.py [--tasks 1000] [--robots pr2 amigo tiago]

After ``make build``; TRAC-IK needs ``.venv/bin/pip install pytracik`` (pyproject's ``bench``
extra), without it its rows say why. The default 1000 tasks per robot and scene kind take about
5 minutes on 2 cores. BENCHMARKS.md, "Collision-aware solve", has the figures.

Robots: the published PR2 (tip ``l_gripper_tool_frame``, its SRDF, the right arm at the SRDF's
``tuck_right_arm`` state), AMIGO (tip ``amigo/grippoint_left``, the right arm lowered beside the
body; its SRDF disables every pair, so its collision matrix is sampled with
``Robot.sample_collision_pairs`` as MoveIt's setup assistant does, see ``load_robot``) and TIAGo (tip
``hand_grasping_frame``, its SRDF), with their meshes, from ``$BASEPOSE_SHARED`` or ``../shared``.

Tasks, per robot and scene kind (as ``crates/basepose/examples/collision_bench.rs``): a random table
(a box from the floor) or a random bookcase (sides, back, four boards, a plinth), the scene's
floor footprint as the costmap inflated by the robot's base footprint + 5 cm, and a target that is
the tip pose (6-D) of a random whole-body configuration with the tip over the table top or inside
the middle shelf cell, the base free on the costmap, and no collision by basepose (obstacles at
the margin + 5 mm, self at 0) nor by coal (obstacles at the margin, self at 0): a collision-free
answer exists. Every solver starts from the circle-sampled initial pose
(``basepose.default_start`` on the costmap).

Solvers:

- ``basepose.solve(robot, target, start, costmap=..., scene=...)``, default options (margin
  ``SolverOptions().collision_margin``, self-collision on);
- the same without ``scene``: how often its converged answers collide;
- (a) the rejection loop, the usual way (MoveIt's IK with a validity callback): the unaware solve
  from the start, then from random restarts (the arm at mid-range, the base at a random free
  pose 0.3-1.2 m from the target facing it), until an answer passes the collision check, at most
  ``MAX_ATTEMPTS`` solves; the check is basepose's own query (``Robot.collisions`` at the margin:
  obstacles closer than the margin, links touching), one per converged answer;
- (b) TRAC-IK (PyPI ``pytracik``, solve type Speed, epsilon 1e-5 / sqrt(6) per twist component,
  timeout 5 ms, on ``robot.to_urdf()``'s chain as in ``benches/peers.py``) in the same loop with
  the same restarts; TRAC-IK knows no costmap, so an answer whose base is not free on it is
  refused before (and without) a collision check.

Every answer is judged by the independent check: the tip pose by pinocchio's FK (the URDF behind
a planar root joint) within |e| < 1e-5 of the target (position and rotation vector), every joint
within the URDF's limits, the base free on the costmap (``Costmap.is_free``), and no collision by
coal on the exact meshes (pinocchio's ``buildGeomFromUrdf`` with the package folders): every link
at least the margin from every obstacle (coal's distance), no two of the pairs basepose checks
intersecting. basepose checks convex hulls of the meshes, which are never closer than the meshes,
so an answer basepose finds free must be free for coal. "False converged": an answer its solver
calls a success that fails the check.

Times are ``time.perf_counter_ns`` around the solve call (the loops: around the whole loop, its
collision checks included, the independent check not), single-threaded; the machine's load
average is printed with the figures.
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import subprocess
import sys
import time
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

import basepose

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("BASEPOSE_SHARED", ROOT.parent / "shared"))
ROBOTS_DIR = SHARED / "robots"
TOLERANCE = 1e-5
MARGIN = basepose.SolverOptions().collision_margin
MAX_ATTEMPTS = 50
#: Configurations AMIGO's collision matrix is sampled from.
SAMPLES = 2000
TRACIK_TIMEOUT = 0.005
TRACIK_EPSILON = TOLERANCE / math.sqrt(6.0)
#: The published robots: file, tip, SRDF.
ROBOTS = {
    "pr2": ("pr2.urdf", "l_gripper_tool_frame", "pr2.srdf"),
    "amigo": ("amigo.urdf", "amigo/grippoint_left", None),
    "tiago": ("tiago.urdf", "hand_grasping_frame", "tiago.srdf"),
}
#: AMIGO's right arm, lowered beside the body (at 0 it hangs into the base covers).
AMIGO_RIGHT_ARM = {"shoulder_pitch_joint_right": -0.6, "elbow_pitch_joint_right": 1.5}

Box = tuple[str, np.ndarray, np.ndarray]  # name, size, pose


def srdf_state(path: Path, state: str) -> dict[str, float]:
    root = ET.parse(path).getroot()
    group = next(g for g in root.iter("group_state") if g.get("name") == state)
    return {j.get("name", ""): float(j.get("value", "0")) for j in group.iter("joint")}


def joint_positions(name: str) -> dict[str, float]:
    """The positions of the joints off the chain: the arm that is not solved, out of the way."""
    if name == "pr2":
        return srdf_state(ROBOTS_DIR / "srdf" / "pr2.srdf", "tuck_right_arm")
    if name == "amigo":
        return dict(AMIGO_RIGHT_ARM)
    return {}


def load_robot(name: str) -> basepose.Robot:
    """A published robot with its meshes and collision matrix: its SRDF's, or for AMIGO (whose
    SRDF disables every pair) one sampled as MoveIt's setup assistant samples it: the pairs never
    or always in collision and those in collision at the loaded positions disabled, and, as
    ``basepose.scenarios.collision.amigo_for_scenes`` does, the pairs in collision in more than
    half of the samples (the forearm and the hand, the elbow's blocks and the forearm: their
    meshes overlap through their joints in 84-87% of the samples)."""
    file, tip, srdf = ROBOTS[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", basepose.BaseposeWarning)
        robot = basepose.Robot.from_urdf(
            ROBOTS_DIR / file,
            tip,
            package_dirs=[ROBOTS_DIR / "packages"],
            srdf=None if srdf is None else ROBOTS_DIR / "srdf" / srdf,
            joint_positions=joint_positions(name),
        )
    if srdf is None:
        sampled = robot.sample_collision_pairs(SAMPLES, seed=1)
        often = [pair for pair, n in sampled.counts if 2 * n > sampled.samples]
        robot = robot.with_disabled_collisions(sampled.disabled + sampled.default + often)
    return robot


def pose(x: float, y: float, z: float) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, 3] = [x, y, z]
    return matrix


@dataclass
class Region:
    """Where a target may lie: over a table top, or inside a shelf cell."""

    low: np.ndarray
    high: np.ndarray


def table(rng: np.random.Generator) -> tuple[list[Box], Region]:
    """A random table in front of the origin, and the region above its top."""
    depth, width, top = rng.uniform(0.5, 1.0), rng.uniform(0.8, 1.6), rng.uniform(0.6, 0.9)
    x, y = rng.uniform(1.0, 1.6), rng.uniform(-0.3, 0.3)
    boxes = [("table", np.array([depth, width, top]), pose(x, y, top / 2))]
    low = np.array([x - depth / 2 + 0.05, y - width / 2 + 0.05, top + 0.03])
    high = np.array([x + depth / 2 - 0.05, y + width / 2 - 0.05, top + 0.35])
    return boxes, Region(low, high)


def shelf(rng: np.random.Generator) -> tuple[list[Box], Region]:
    """A random bookcase facing the origin (open towards -x), and its middle cell."""
    depth, width = rng.uniform(0.3, 0.45), rng.uniform(0.8, 1.2)
    x, y = rng.uniform(1.1, 1.6), rng.uniform(-0.3, 0.3)
    spacing, middle = rng.uniform(0.32, 0.45), rng.uniform(0.7, 1.0)
    boards = [middle - spacing, middle, middle + spacing, middle + 2 * spacing]
    height = boards[3] + 0.02
    back = x + depth / 2
    boxes: list[Box] = [("back", np.array([0.02, width, height]), pose(back, y, height / 2))]
    for side, sign in (("left side", 1.0), ("right side", -1.0)):
        boxes.append((side, np.array([depth, 0.02, height]), pose(x, y + sign * width / 2, height / 2)))
    for k, z in enumerate(boards):
        boxes.append((f"board {k}", np.array([depth, width, 0.02]), pose(x, y, z)))
    # The base stays out of the bookcase's footprint (its floor part).
    boxes.append(("plinth", np.array([depth, width, 0.1]), pose(x, y, 0.05)))
    low = np.array([x - depth / 2 + 0.02, y - width / 2 + 0.1, middle + 0.06])
    high = np.array([back - 0.08, y + width / 2 - 0.1, middle + spacing - 0.12])
    return boxes, Region(low, high)


SCENES: dict[str, Callable[[np.random.Generator], tuple[list[Box], Region]]] = {
    "table": table,
    "shelf": shelf,
}


def basepose_collides(robot: basepose.Robot, q: np.ndarray, scene: basepose.Scene, margin: float) -> bool:
    """basepose's check (the solver's final check, by another call): a link closer than
    ``margin`` to an obstacle, or two checked links touching."""
    return any(
        c.distance < (margin if c.obstacle else 0.0) for c in robot.collisions(q, scene, margin=margin)
    )


@dataclass
class Verdict:
    """The independent check of one answer."""

    pose: bool
    limits: bool
    base: bool
    collision_free: bool
    worst: str = ""  # the first failing pair, for the report

    @property
    def ok(self) -> bool:
        return self.pose and self.limits and self.base and self.collision_free


class CoalCheck:
    """The robot in pinocchio + coal on its exact meshes, the joints off the chain where basepose
    puts them, and the pairs basepose checks: its self-collision pairs and every link against
    every obstacle."""

    def __init__(self, robot: basepose.Robot, name: str) -> None:
        file, tip, _ = ROBOTS[name]
        urdf = ROBOTS_DIR / file
        self.robot = robot
        self.model = pin.buildModelFromUrdf(str(urdf), pin.JointModelPlanar())
        self.data = self.model.createData()
        self.geometry = pin.buildGeomFromUrdf(
            self.model, str(urdf), pin.GeometryType.COLLISION, package_dirs=[str(ROBOTS_DIR / "packages")]
        )
        self.tip = self.model.getFrameId(tip)
        if self.tip >= len(self.model.frames):
            raise RuntimeError(f"pinocchio has no frame {tip}")
        self.link_of = [self.model.frames[g.parentFrame].name for g in self.geometry.geometryObjects]
        self.robot_objects = len(self.link_of)
        objects: dict[str, list[int]] = {}
        for index, link in enumerate(self.link_of):
            objects.setdefault(link, []).append(index)
        self.self_pairs = [
            (min(i, j), max(i, j))
            for a, b in robot.checked_collision_pairs
            for i in objects.get(a, [])
            for j in objects.get(b, [])
        ]
        self.self_matrix = np.zeros((self.robot_objects, self.robot_objects), dtype=bool)
        for i, j in self.self_pairs:
            self.self_matrix[i, j] = True
        missing = {a for pair in robot.checked_collision_pairs for a in pair} - set(objects)
        if missing:
            raise RuntimeError(f"coal has no geometry for links {sorted(missing)}")
        self.positions = joint_positions(name)
        self.mimic: dict[str, tuple[str, float, float]] = {}
        for joint in ET.parse(urdf).getroot().iter("joint"):
            element = joint.find("mimic")
            if element is not None:
                self.mimic[joint.get("name", "")] = (
                    element.get("joint", ""),
                    float(element.get("multiplier", "1")),
                    float(element.get("offset", "0")),
                )
        self.chain_index = {n: k for k, n in enumerate(robot.joint_names[3:])}
        self.limited = []  # (index in basepose's q, lower, upper) from pinocchio's URDF limits
        for name_, k in self.chain_index.items():
            joint = self.model.joints[self.model.getJointId(name_)]
            if joint.nq == 1:
                lower = self.model.lowerPositionLimit[joint.idx_q]
                upper = self.model.upperPositionLimit[joint.idx_q]
                self.limited.append((3 + k, float(lower), float(upper)))
        self.scene_geometry: pin.GeometryModel | None = None

    def fixed_value(self, name: str) -> float:
        """The position basepose gives a joint off the chain."""
        if name in self.mimic:
            master, multiplier, offset = self.mimic[name]
            return multiplier * self.fixed_value(master) + offset
        if name in self.positions:
            return self.positions[name]
        joint = self.model.joints[self.model.getJointId(name)]
        if joint.nq == 1:
            lower = self.model.lowerPositionLimit[joint.idx_q]
            upper = self.model.upperPositionLimit[joint.idx_q]
            return float(min(max(0.0, lower), upper))
        return 0.0

    def pinocchio_q(self, q: np.ndarray) -> np.ndarray:
        values = pin.neutral(self.model)
        values[0:4] = [q[0], q[1], math.cos(q[2]), math.sin(q[2])]
        for jid in range(2, self.model.njoints):
            name = self.model.names[jid]
            joint = self.model.joints[jid]
            k = self.chain_index.get(name)
            value = q[3 + k] if k is not None else self.fixed_value(name)
            if joint.nq == 1:
                values[joint.idx_q] = value
            else:  # a continuous joint: (cos, sin)
                values[joint.idx_q : joint.idx_q + 2] = [math.cos(value), math.sin(value)]
        return values

    def set_scene(self, boxes: list[Box]) -> None:
        """The obstacles of the next checks."""
        geometry = self.geometry.copy()
        for name, size, placement in boxes:
            geometry.addGeometryObject(pin.GeometryObject(name, 0, 0, pin.SE3(placement), coal.Box(*size)))
        pairs = np.zeros((geometry.ngeoms, geometry.ngeoms), dtype=bool)
        n = self.robot_objects
        pairs[:n, :n] = self.self_matrix
        pairs[:n, n:] = True
        geometry.setCollisionPairs(pairs)
        self.scene_geometry = geometry
        self.geometry_data = geometry.createData()
        self.obstacle_pair = [p.second >= self.robot_objects for p in geometry.collisionPairs]
        for request, obstacle in zip(self.geometry_data.collisionRequests, self.obstacle_pair, strict=True):
            request.security_margin = MARGIN if obstacle else 0.0
        self.names = self.link_of + [name for name, _, _ in boxes]

    def collision(self, q: np.ndarray) -> str:
        """The first pair in collision for coal at ``q`` (an obstacle closer than the margin, or
        two links intersecting), or "" when there is none."""
        geometry = self.scene_geometry
        assert geometry is not None, "set_scene first"
        pin.computeCollisions(self.model, self.data, geometry, self.geometry_data, self.pinocchio_q(q), False)
        for k, result in enumerate(self.geometry_data.collisionResults):
            if not result.isCollision():
                continue
            pair = geometry.collisionPairs[k]
            names = f"{self.names[pair.first]} - {self.names[pair.second]}"
            if not self.obstacle_pair[k]:
                return names
            pin.computeDistance(geometry, self.geometry_data, k)
            distance = self.geometry_data.distanceResults[k].min_distance
            if distance < MARGIN:
                return f"{names} at {distance * 1e3:.2f} mm"
        return ""

    def pose_error(self, q: np.ndarray, target: np.ndarray) -> float:
        """|e| of the tip at ``q`` by pinocchio's FK: the position difference and the rotation
        vector of R_d R^T."""
        pin.framesForwardKinematics(self.model, self.data, self.pinocchio_q(q))
        tip = self.data.oMf[self.tip]
        dp = target[:3, 3] - tip.translation
        rotation = pin.log3(target[:3, :3] @ tip.rotation.T)
        return float(np.sqrt(dp @ dp + rotation @ rotation))

    def verify(self, q: np.ndarray | None, target: np.ndarray, costmap: basepose.Costmap) -> Verdict:
        if q is None or q.shape != (self.robot.dof,) or not np.all(np.isfinite(q)):
            return Verdict(False, False, False, False, "no answer")
        limits = all(lower <= q[k] <= upper for k, lower, upper in self.limited)
        hit = self.collision(q)
        return Verdict(
            pose=self.pose_error(q, target) < TOLERANCE,
            limits=limits,
            base=bool(costmap.is_free(q[0], q[1])),
            collision_free=not hit,
            worst=hit,
        )


@dataclass
class Task:
    boxes: list[Box]
    scene: basepose.Scene
    costmap: basepose.Costmap
    target: np.ndarray
    start: np.ndarray
    witness: np.ndarray  # the collision-free configuration the target came from


def make_tasks(
    robot: basepose.Robot, check: CoalCheck, kind: str, count: int, seed: int, max_draws: int = 2_000_000
) -> list[Task]:
    """``count`` tasks of one scene kind, seeded. The configurations are drawn as
    ``Robot.random_configuration`` draws them (every joint uniform within its limits, unbounded
    ones in [-pi, pi]), the base in a box before the region facing it within 1 rad, in batches."""
    rng = np.random.default_rng(seed)
    low, high = robot.lower.copy(), robot.upper.copy()
    unbounded = ~(np.isfinite(low) & np.isfinite(high))
    low[unbounded], high[unbounded] = -math.pi, math.pi
    low[2], high[2] = -1.0, 1.0
    tasks = []
    while len(tasks) < count:
        boxes, region = SCENES[kind](rng)
        scene = basepose.Scene()
        for name, size, placement in boxes:
            scene.add_box(name, size, placement)
        costmap = scene.to_costmap(0.05, z_range=(0.0, 2.0)).inflate(robot, 0.05)
        check.set_scene(boxes)
        low[0], high[0] = region.low[0] - 1.4, region.low[0] - 0.1
        low[1], high[1] = region.low[1] - 0.5, region.high[1] + 0.5
        (x0, y0, z0), (x1, y1, z1) = region.low.tolist(), region.high.tolist()
        for _ in range(0, max_draws, 1024):
            found = None
            for q in rng.uniform(low, high, size=(1024, robot.dof)):
                tip = robot.fk(q)
                x, y, z = tip[0, 3], tip[1, 3], tip[2, 3]
                if not (x0 <= x < x1 and y0 <= y < y1 and z0 <= z < z1) or not costmap.is_free(q[0], q[1]):
                    continue
                if basepose_collides(robot, q, scene, MARGIN + 0.005) or check.collision(q):
                    continue
                found = q
                break
            if found is not None:
                target = robot.fk(found)
                start = basepose.default_start(robot, target, costmap=costmap)
                tasks.append(Task(boxes, scene, costmap, target, start, found))
                break
        else:
            raise RuntimeError(f"no collision-free configuration reaching the {kind} in {max_draws} draws")
    return tasks


@dataclass
class Run:
    """One solver over one set of tasks: per task its time, iterations, collision queries, its
    own success flag and its answer, then the independent check of the answer."""

    solver: str
    times: list[float] = field(default_factory=list)  # s
    iterations: list[int] = field(default_factory=list)
    checks: list[int] = field(default_factory=list)  # collision queries per task
    claimed: list[bool] = field(default_factory=list)  # the solver's own success
    answers: list[np.ndarray | None] = field(default_factory=list)
    verified: list[bool] = field(default_factory=list)
    failures: dict[str, int] = field(default_factory=dict)
    examples: list[str] = field(default_factory=list)  # false converged answers, described
    error: str = ""

    def add(self, seconds: float, iterations: int, checks: int, claimed: bool, q: np.ndarray | None) -> None:
        self.times.append(seconds)
        self.iterations.append(iterations)
        self.checks.append(checks)
        self.claimed.append(claimed)
        self.answers.append(q)

    def judge(self, k: int, verdict: Verdict) -> None:
        """Records the independent check of answer ``k``."""
        claimed = self.claimed[k]
        self.verified.append(claimed and verdict.ok)
        if claimed and not verdict.ok:
            for what in ("pose", "limits", "base", "collision_free"):
                if not getattr(verdict, what):
                    self.failures[what] = self.failures.get(what, 0) + 1
            if len(self.examples) < 3:
                self.examples.append(f"task {k}: {verdict.worst or 'pose, limits or base'}")

    @property
    def success(self) -> float:
        return float(np.mean(self.verified))

    @property
    def false_claims(self) -> int:
        return int(np.sum(np.array(self.claimed) & ~np.array(self.verified)))


def verify_runs(check: CoalCheck, tasks: list[Task], runs: list[Run]) -> None:
    """The independent check of every answer of every run, one scene set-up per task."""
    for k, task in enumerate(tasks):
        check.set_scene(task.boxes)
        for run in runs:
            if not run.error:
                run.judge(k, check.verify(run.answers[k], task.target, task.costmap))


def random_start(robot: basepose.Robot, task: Task, rng: np.random.Generator) -> np.ndarray:
    """The rejection loops' restarts: the arm at mid-range, the base at a random free pose
    0.3-1.2 m from the target, facing it."""
    q = robot.mid_configuration()
    target = task.target[:3, 3]
    while True:
        r, a = rng.uniform(0.3, 1.2), rng.uniform(-math.pi, math.pi)
        x, y = target[0] + r * math.cos(a), target[1] + r * math.sin(a)
        if task.costmap.is_free(x, y):
            q[0], q[1], q[2] = x, y, math.atan2(target[1] - y, target[0] - x)
            return q


def run_aware(robot: basepose.Robot, tasks: list[Task]) -> Run:
    run = Run("basepose, collision-aware (`scene=`)")
    for task in tasks:
        t0 = time.perf_counter_ns()
        s = basepose.solve(robot, task.target, task.start, costmap=task.costmap, scene=task.scene)
        seconds = (time.perf_counter_ns() - t0) * 1e-9
        run.add(seconds, s.iterations, s.collision_queries, s.converged, s.q)
    return run


def run_unaware(robot: basepose.Robot, tasks: list[Task]) -> Run:
    run = Run("basepose, collision-unaware (no `scene`)")
    for task in tasks:
        t0 = time.perf_counter_ns()
        s = basepose.solve(robot, task.target, task.start, costmap=task.costmap)
        seconds = (time.perf_counter_ns() - t0) * 1e-9
        run.add(seconds, s.iterations, 0, s.converged, s.q)
    return run


def run_rejection(robot: basepose.Robot, tasks: list[Task], seed: int) -> Run:
    """(a): the unaware solve from random restarts until basepose's collision check passes."""
    run = Run(f"(a) unaware solve + collision check, random restarts (at most {MAX_ATTEMPTS} solves)")
    rng = np.random.default_rng(seed)
    for task in tasks:
        t0 = time.perf_counter_ns()
        found, iterations, checks, q = False, 0, 0, None
        for attempt in range(MAX_ATTEMPTS):
            start = task.start if attempt == 0 else random_start(robot, task, rng)
            s = basepose.solve(robot, task.target, start, costmap=task.costmap)
            iterations += s.iterations
            if s.converged:
                checks += 1
                if not basepose_collides(robot, s.q, task.scene, MARGIN):
                    found, q = True, s.q
                    break
        seconds = (time.perf_counter_ns() - t0) * 1e-9
        run.add(seconds, iterations, checks, found, q)
    return run


def quaternion_xyzw(r: np.ndarray) -> tuple[float, float, float, float]:
    x, y, z, w = pin.Quaternion(r).coeffs()
    return float(x), float(y), float(z), float(w)


def run_tracik(robot: basepose.Robot, tasks: list[Task], seed: int) -> Run:
    """(b): TRAC-IK in the same loop; an answer off the costmap's free space is refused unchecked."""
    run = Run(f"(b) TRAC-IK + costmap and collision check, random restarts (at most {MAX_ATTEMPTS} solves)")
    try:
        import pytracik
    except ImportError as exc:
        run.error = f"{type(exc).__name__}: {exc}"
        return run
    ik = pytracik.TRAC_IK(
        "basepose_world",
        robot.tip_link,
        robot.to_urdf(),
        TRACIK_TIMEOUT,
        TRACIK_EPSILON,
        pytracik.SolveType.Speed,
    )
    if pytracik.get_num_joints(ik) != robot.dof:
        run.error = f"TRAC-IK's chain has {pytracik.get_num_joints(ik)} joints, not {robot.dof}"
        return run
    # pytracik stores the URDF's limits as float32: hand it the doubles (benches/peers.py).
    lower = np.asarray(pytracik.get_joint_lower_bounds(ik), dtype=float)
    upper = np.asarray(pytracik.get_joint_upper_bounds(ik), dtype=float)
    bounded = np.isfinite(robot.lower) & np.isfinite(robot.upper)
    lower[bounded], upper[bounded] = robot.lower[bounded], robot.upper[bounded]
    pytracik.set_joint_limits(ik, list(lower), list(upper))
    rng = np.random.default_rng(seed)
    for task in tasks:
        target = task.target
        goal = (
            float(target[0, 3]),
            float(target[1, 3]),
            float(target[2, 3]),
            *quaternion_xyzw(target[:3, :3]),
        )
        t0 = time.perf_counter_ns()
        found, checks, q = False, 0, None
        for attempt in range(MAX_ATTEMPTS):
            start = task.start if attempt == 0 else random_start(robot, task, rng)
            result = pytracik.ik(ik, [float(v) for v in start], *goal)
            if result[0] < 0:
                continue
            answer = np.asarray(result[1:], dtype=float)
            if not task.costmap.is_free(answer[0], answer[1]):
                continue
            checks += 1
            if not basepose_collides(robot, answer, task.scene, MARGIN):
                found, q = True, answer
                break
        seconds = (time.perf_counter_ns() - t0) * 1e-9
        run.add(seconds, 0, checks, found, q)
    return run


def machine() -> str:
    model = platform.machine()
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout.splitlines():
            if line.startswith("Model name:"):
                model = line.split(":", 1)[1].strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return f"{model}, {os.cpu_count()} cores, Linux {platform.release()}, Python {platform.python_version()}"


def load() -> str:
    return ", ".join(f"{v:.2f}" for v in os.getloadavg())


def row(robot: str, kind: str, run: Run, aware: Run) -> str:
    if run.error:
        return f"| {robot} | {kind} | {run.solver} | could not run: `{run.error}` | | | | | | | | |"
    times = np.array(run.times) * 1e6
    checks = np.array(run.checks)
    failures = ", ".join(f"{k} {v}" for k, v in sorted(run.failures.items()))
    iterations = f"{np.median(run.iterations):.0f}" if any(run.iterations) else "not reported"
    if checks.sum() == 0:
        check_cells = "none | none | none | none"
    else:
        per_success = checks.sum() / max(1, int(np.sum(run.verified)))
        aware_per_success = np.sum(aware.checks) / max(1, int(np.sum(aware.verified)))
        ratio = "1" if run is aware else f"{per_success / aware_per_success:.2f}"
        check_cells = f"{np.median(checks):.0f} | {np.mean(checks):.1f} | {per_success:.1f} | {ratio}"
    return (
        f"| {robot} | {kind} | {run.solver} | {100 * run.success:.1f}% | {run.false_claims}"
        f"{f' ({failures})' if failures else ''} | {np.median(times):.0f} | {np.percentile(times, 90):.0f} "
        f"| {iterations} | {check_cells} |"
    )


def summary(robot: str, kind: str, runs: list[Run]) -> str:
    """The key figures of one robot and scene kind in a sentence."""
    aware, unaware = runs[0], runs[1]
    converged = int(np.sum(unaware.claimed))
    colliding = unaware.failures.get("collision_free", 0)
    text = (
        f"- {robot} {kind}: collision-aware {100 * aware.success:.1f}% verified, {aware.false_claims} false converged, "
        f"median {np.median(aware.times) * 1e6:.0f} µs, {np.median(aware.iterations):.0f} iterations, "
        f"{np.median(aware.checks):.0f} collision queries (mean {np.mean(aware.checks):.1f}); "
        f"unaware: {colliding} of its {converged} converged answers collide ({100 * colliding / max(1, converged):.1f}%)"
    )
    per_success = np.sum(aware.checks) / max(1, int(np.sum(aware.verified)))
    for run in runs[2:]:
        if run.error:
            continue
        theirs = np.sum(run.checks) / max(1, int(np.sum(run.verified)))
        text += (
            f"; {run.solver.split(' ', 1)[0]} {100 * run.success:.1f}%, median {np.median(run.times) * 1e6:.0f} µs, "
            f"{theirs:.2f} checks per success against the aware solve's {per_success:.2f} "
            f"(the aware solve needs {per_success / theirs:.1f}x as many)"
        )
    return text + "."


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--tasks",
        type=int,
        default=1000,
        help="tasks per robot and scene kind (default 1000: about 5 minutes)",
    )
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--robots", nargs="+", default=["pr2", "amigo", "tiago"], choices=list(ROBOTS))
    parser.add_argument("--kinds", nargs="+", default=list(SCENES), choices=list(SCENES))
    parser.add_argument(
        "--skip", action="append", default=[], choices=["rejection", "tracik"], help="leave a baseline out"
    )
    args = parser.parse_args(argv)
    if not ROBOTS_DIR.is_dir():
        print(f"needs the shared data folder {SHARED} (set BASEPOSE_SHARED)", file=sys.stderr)
        return 2
    began = time.time()
    print(
        f"{args.tasks} tasks per robot and scene kind, seed {args.seed}, margin {MARGIN} m. Machine: {machine()}. "
        f"{datetime.datetime.now().astimezone():%Y-%m-%d %H:%M %Z}; load average (1, 5, 15 min) {load()} at the start.",
        flush=True,
    )
    lines = [
        "| robot | scene | solver | verified success | false converged (failing: count) | median time (µs) "
        "| p90 time (µs) | median iterations | collision queries per task: median | mean | per verified success "
        "| per success, relative to the collision-aware solve |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    notes: list[str] = []
    summaries: list[str] = []
    for name in args.robots:
        try:
            robot = load_robot(name)
            check = CoalCheck(robot, name)
        except Exception as exc:  # a robot that does not load is reported, the others still run
            notes.append(f"- {name} could not be loaded: `{type(exc).__name__}: {exc}`")
            print(notes[-1], flush=True)
            continue
        for kind_index, kind in enumerate(args.kinds):
            t0 = time.time()
            seed = args.seed + 100 * kind_index + 1000 * list(ROBOTS).index(name)
            tasks = make_tasks(robot, check, kind, args.tasks, seed)
            print(f"{name} {kind}: {len(tasks)} tasks drawn in {time.time() - t0:.0f} s", flush=True)
            for k in range(min(20, len(tasks))):  # warm-up, not counted
                basepose.solve(
                    robot, tasks[k].target, tasks[k].start, costmap=tasks[k].costmap, scene=tasks[k].scene
                )
            aware = run_aware(robot, tasks)
            runs = [aware, run_unaware(robot, tasks)]
            if "rejection" not in args.skip:
                runs.append(run_rejection(robot, tasks, seed + 7))
            if "tracik" not in args.skip:
                runs.append(run_tracik(robot, tasks, seed + 7))
            verify_runs(check, tasks, runs)
            summaries.append(summary(name, kind, runs))
            for run in runs:
                lines.append(row(name, kind, run, aware))
                print(lines[-1], flush=True)
                for example in run.examples:
                    notes.append(
                        f"- {name} {kind}, {run.solver}: a claimed answer that fails the check: {example}"
                    )
            print(f"  ({time.time() - t0:.0f} s, load {load()})", flush=True)
    print()
    print("\n".join(lines))
    print()
    print("\n".join(summaries))
    if notes:
        print()
        print("\n".join(notes))
    print(
        f"\nLoad average (1, 5, 15 min) {load()} at the end; {time.time() - began:.0f} s in all. "
        "For the collision-unaware solve, 'false converged' counts its converged answers that collide "
        "(or fail another part of the check)."
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
