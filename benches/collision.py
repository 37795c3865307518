"""The collision queries from Python against coal (through pinocchio) on the same geometry: PR2
with its published meshes and SRDF (left arm solved, right arm tucked as the SRDF's
``tuck_right_arm`` state has it) in a scene of a table and 10 boxes, the same pairs checked (the
self-collision pairs basepose checks and every link against every box) at the same
configurations, measured in the same run.

- ``in_collision`` against ``computeCollisions(..., stop_at_first_collision=True)``;
- ``collisions(margin=0.1)`` against ``computeCollisions`` with a 0.1 m security margin (which pairs
  are within 0.1 m, no distances) and ``computeDistances`` (every pair's distance);
- ``min_distance`` against ``computeDistances``.

coal reads the meshes exactly (triangle soups in a bounding-volume tree) where basepose takes
their convex hulls, so coal answers a different, more exact question, at a different cost.

Run: ``.venv/bin/python benches/collision.py`` (after ``make build``; needs the shared data folder,
``../shared`` or ``$BASEPOSE_SHARED``). The criterion bench ``benches/collision.rs`` times the
same queries without Python.
"""

from __future__ import annotations

import math
import os
import statistics
import time
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

import basepose

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = Path(os.environ.get("BASEPOSE_SHARED", ROOT.parent / "shared")) / "robots"
CONFIGURATIONS = 64
ROUNDS = 7


def tuck_right_arm() -> dict[str, float]:
    root = ET.parse(ROBOTS / "srdf" / "pr2.srdf").getroot()
    state = next(g for g in root.iter("group_state") if g.get("name") == "tuck_right_arm")
    return {j.get("name", ""): float(j.get("value", "0")) for j in state.iter("joint")}


def scene_boxes() -> list[tuple[str, np.ndarray, np.ndarray]]:
    """A table 1 m ahead and 10 boxes within 2 m of the base, seeded."""
    rng = np.random.default_rng(7)
    boxes = []
    table = np.eye(4)
    table[:3, 3] = [1.0, 0.0, 0.72]
    boxes.append(("table", np.array([0.8, 1.2, 0.04]), table))
    for k in range(10):
        pose = np.eye(4)
        r, a = rng.uniform(0.8, 2.0), rng.uniform(-3.1, 3.1)
        pose[:3, :3] = pin.exp3(np.array([0.0, 0.0, rng.uniform(-3.1, 3.1)]))
        pose[:3, 3] = [r * math.cos(a), r * math.sin(a), rng.uniform(0.0, 1.5)]
        boxes.append((f"box{k}", rng.uniform(0.1, 0.4, 3), pose))
    return boxes


def coal_twin(robot: basepose.Robot, positions: dict[str, float], boxes: list) -> tuple:
    """PR2 in pinocchio + coal with the boxes and the same pairs, and q in its layout."""
    urdf = str(ROBOTS / "pr2.urdf")
    model = pin.buildModelFromUrdf(urdf, pin.JointModelPlanar())
    geometry = pin.buildGeomFromUrdf(
        model, urdf, pin.GeometryType.COLLISION, package_dirs=[str(ROBOTS / "packages")]
    )
    links = [model.frames[g.parentFrame].name for g in geometry.geometryObjects]
    robot_objects = len(links)
    for name, size, pose in boxes:
        geometry.addGeometryObject(pin.GeometryObject(name, 0, 0, pin.SE3(pose), coal.Box(*size)))
    objects: dict[str, list[int]] = {}
    for index, link in enumerate(links):
        objects.setdefault(link, []).append(index)
    for a, b in robot.checked_collision_pairs:
        for i in objects[a]:
            for j in objects[b]:
                geometry.addCollisionPair(pin.CollisionPair(min(i, j), max(i, j)))
    for k in range(len(boxes)):
        for i in range(robot_objects):
            geometry.addCollisionPair(pin.CollisionPair(i, robot_objects + k))
    mimic = {}
    for joint in ET.parse(urdf).getroot().iter("joint"):
        element = joint.find("mimic")
        if element is not None:
            mimic[joint.get("name")] = (
                element.get("joint"),
                float(element.get("multiplier", "1")),
                float(element.get("offset", "0")),
            )

    def value(name: str) -> float:
        if name in mimic:
            master, multiplier, offset = mimic[name]
            return multiplier * value(master) + offset
        lower, upper = model.lowerPositionLimit, model.upperPositionLimit
        joint = model.joints[model.getJointId(name)]
        if name in positions:
            return positions[name]
        if joint.nq == 1 and np.isfinite(lower[joint.idx_q]):
            return float(np.clip(0.0, lower[joint.idx_q], upper[joint.idx_q]))
        return 0.0

    def configuration(q: np.ndarray) -> np.ndarray:
        chain = dict(zip(robot.joint_names[3:], q[3:], strict=True))
        values = pin.neutral(model)
        values[0:4] = [q[0], q[1], math.cos(q[2]), math.sin(q[2])]
        for jid in range(2, model.njoints):
            name = model.names[jid]
            joint = model.joints[jid]
            v = chain[name] if name in chain else value(name)
            if joint.nq == 1:
                values[joint.idx_q] = v
            else:
                values[joint.idx_q : joint.idx_q + 2] = [math.cos(v), math.sin(v)]
        return values

    return model, geometry, configuration


def per_call(function, arguments: list) -> float:  # type: ignore[no-untyped-def]
    """The median over ROUNDS of the mean time per call over every argument (seconds)."""
    rounds = []
    for _ in range(ROUNDS):
        start = time.perf_counter()
        for argument in arguments:
            function(argument)
        rounds.append((time.perf_counter() - start) / len(arguments))
    return statistics.median(rounds)


def main() -> None:
    positions = tuck_right_arm()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", basepose.BaseposeWarning)
        robot = basepose.Robot.from_urdf(
            ROBOTS / "pr2.urdf",
            "l_gripper_tool_frame",
            package_dirs=[ROBOTS / "packages"],
            srdf=ROBOTS / "srdf" / "pr2.srdf",
            joint_positions=positions,
        )
    boxes = scene_boxes()
    scene = basepose.Scene()
    for name, size, pose in boxes:
        scene.add_box(name, size, pose)
    model, geometry, configuration = coal_twin(robot, positions, boxes)
    data, geometry_data = model.createData(), geometry.createData()
    rng = np.random.default_rng(1)
    free: list[np.ndarray] = []
    random: list[np.ndarray] = []
    while len(free) < CONFIGURATIONS or len(random) < CONFIGURATIONS:
        q = robot.random_configuration(rng, base_x=(-0.3, 0.3), base_y=(-0.3, 0.3))
        if len(random) < CONFIGURATIONS:
            random.append(q)
        if len(free) < CONFIGURATIONS and not robot.in_collision(q, scene):
            free.append(q)
    print(
        f"PR2 ({len(robot.collision_links)} collision links, {len(robot.checked_collision_pairs)} checked pairs, "
        f"{len(robot.constant_collision_pairs)} of them constant) and {len(boxes)} boxes; coal: "
        f"{len(geometry.collisionPairs)} pairs of geometry objects; {CONFIGURATIONS} configurations per set, "
        f"median of {ROUNDS} rounds, microseconds per call\n"
    )

    def margin(value: float) -> None:
        for request in geometry_data.collisionRequests:
            request.security_margin = value

    rows = []
    for label, configurations in (("collision-free", free), ("random", random)):
        pinocchio_qs = [configuration(q) for q in configurations]
        ours_in = per_call(lambda q: robot.in_collision(q, scene), configurations)
        ours_near = per_call(lambda q: robot.collisions(q, scene, margin=0.1), configurations)
        ours_min = per_call(lambda q: robot.min_distance(q, scene), configurations)
        margin(0.0)
        coal_in = per_call(
            lambda q: pin.computeCollisions(model, data, geometry, geometry_data, q, True), pinocchio_qs
        )
        margin(0.1)
        coal_near = per_call(
            lambda q: pin.computeCollisions(model, data, geometry, geometry_data, q, False), pinocchio_qs
        )
        margin(0.0)
        coal_distances = per_call(
            lambda q: pin.computeDistances(model, data, geometry, geometry_data, q), pinocchio_qs
        )
        rows += [
            (label, "in_collision", ours_in, "computeCollisions(stop at first)", coal_in),
            (label, "collisions(margin=0.1)", ours_near, "computeCollisions(margin 0.1)", coal_near),
            (label, "collisions(margin=0.1)", ours_near, "computeDistances", coal_distances),
            (label, "min_distance", ours_min, "computeDistances", coal_distances),
        ]
    print("| configurations | basepose | us | coal | us | coal / basepose |\n|---|---|---|---|---|---|")
    for label, ours, ours_time, theirs, theirs_time in rows:
        print(
            f"| {label} | {ours} | {ours_time * 1e6:.1f} | {theirs} | {theirs_time * 1e6:.1f} | "
            f"{theirs_time / ours_time:.1f}x |"
        )


if __name__ == "__main__":
    main()
