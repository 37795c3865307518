"""basepose's collision queries against an independent implementation on the real robots with
their real meshes: pinocchio's ``buildGeomFromUrdf`` with coal, which reads the meshes exactly
(as triangle soups, not their hulls), on a whole-body model of the whole tree (the published URDF
behind a planar root joint, every joint off the chain at the position basepose puts it).

Over random configurations in scenes of random boxes (a table and 10 boxes around the base):
- no pair that coal finds intersecting is missing from ``collisions(q, scene)``;
- basepose's distance is at most coal's + 1e-4 m for every pair within 0.1 m (a hull is never
  smaller than its mesh), and equal to it within 1e-4 m where every shape of both is a primitive;
- with ``srdf=`` the self-collision pairs checked are exactly coal's pairs after
  ``removeCollisionPairs`` with the same SRDF, minus the adjacent and rigidly attached ones.
The hulls' over-approximation (coal's distance minus basepose's, pairs with a mesh) is printed.
"""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest

import basepose

CONFIGURATIONS = 1000
PER_SCENE = 10  # configurations per random scene (coal's models are rebuilt per scene)
NEAR = 0.1  # m: pairs within this distance are compared
TOLERANCE = 1e-4  # m: coal's GJK on curved shapes varies by about 1e-5 m between calls

# The arm that is not solved, out of the way (PR2: the SRDF's tuck_right_arm state).
ROBOTS = {
    "pr2": ("pr2.urdf", "l_gripper_tool_frame", "pr2.srdf", "tuck_right_arm"),
    "amigo": ("amigo.urdf", "amigo/grippoint_left", None, None),
}
AMIGO_RIGHT_ARM = {"shoulder_pitch_joint_right": -0.6, "elbow_pitch_joint_right": 1.5}


@dataclass
class Joint:
    kind: str
    lower: float
    upper: float
    mimic: tuple[str, float, float] | None


def urdf_joints(path: Path) -> dict[str, Joint]:
    joints = {}
    for element in ET.parse(path).getroot().iter("joint"):
        limit = element.find("limit")
        bounded = element.get("type") in ("revolute", "prismatic") and limit is not None
        mimic = element.find("mimic")
        joints[element.get("name", "")] = Joint(
            kind=element.get("type", ""),
            lower=float(limit.get("lower", "0")) if bounded and limit is not None else -math.inf,
            upper=float(limit.get("upper", "0")) if bounded and limit is not None else math.inf,
            mimic=None
            if mimic is None
            else (
                mimic.get("joint", ""),
                float(mimic.get("multiplier", "1")),
                float(mimic.get("offset", "0")),
            ),
        )
    return joints


def srdf_state(path: Path, state: str) -> dict[str, float]:
    root = ET.parse(path).getroot()
    group = next(g for g in root.iter("group_state") if g.get("name") == state)
    return {j.get("name", ""): float(j.get("value", "0")) for j in group.iter("joint")}


class Twin:
    """A basepose robot and the same robot in pinocchio + coal, with the same joint positions."""

    def __init__(self, robots_dir: Path, name: str) -> None:
        file, tip, srdf, state = ROBOTS[name]
        self.urdf = robots_dir / file
        self.srdf = None if srdf is None else robots_dir / "srdf" / srdf
        positions = AMIGO_RIGHT_ARM if name == "amigo" else srdf_state(self.srdf, state)  # type: ignore[arg-type]
        packages = robots_dir / "packages"
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", basepose.BaseposeWarning)
            self.robot = basepose.Robot.from_urdf(
                self.urdf, tip, package_dirs=[packages], srdf=self.srdf, joint_positions=positions
            )
        self.joints = urdf_joints(self.urdf)
        self.positions = positions
        self.model = pin.buildModelFromUrdf(str(self.urdf), pin.JointModelPlanar())
        self.geometry = pin.buildGeomFromUrdf(
            self.model, str(self.urdf), pin.GeometryType.COLLISION, package_dirs=[str(packages)]
        )
        self.link_of = [self.model.frames[g.parentFrame].name for g in self.geometry.geometryObjects]
        self.robot_objects = len(self.link_of)

    def fixed_value(self, name: str) -> float:
        """The position basepose gives a joint off the chain."""
        joint = self.joints[name]
        if joint.mimic is not None:
            master, multiplier, offset = joint.mimic
            return multiplier * self.fixed_value(master) + offset
        if name in self.positions:
            return self.positions[name]
        return min(max(0.0, joint.lower), joint.upper)

    def pinocchio_q(self, q: np.ndarray) -> np.ndarray:
        chain = dict(zip(self.robot.joint_names[3:], q[3:], strict=True))
        values = pin.neutral(self.model)
        values[0:4] = [q[0], q[1], math.cos(q[2]), math.sin(q[2])]
        for jid in range(2, self.model.njoints):
            name = self.model.names[jid]
            joint = self.model.joints[jid]
            value = chain[name] if name in chain else self.fixed_value(name)
            if joint.nq == 1:
                values[joint.idx_q] = value
            else:  # a continuous joint: (cos, sin)
                values[joint.idx_q : joint.idx_q + 2] = [math.cos(value), math.sin(value)]
        return values

    def with_boxes(
        self, boxes: list[tuple[str, np.ndarray, np.ndarray]]
    ) -> tuple[pin.GeometryModel, basepose.Scene]:
        """The robot's geometry plus the boxes, with every pair basepose checks; and the scene."""
        geometry = self.geometry.copy()
        scene = basepose.Scene()
        for name, size, pose in boxes:
            geometry.addGeometryObject(pin.GeometryObject(name, 0, 0, pin.SE3(pose), coal.Box(*size)))
            scene.add_box(name, size, pose)
        objects: dict[str, list[int]] = {}
        for index, link in enumerate(self.link_of):
            objects.setdefault(link, []).append(index)
        for a, b in self.robot.checked_collision_pairs:
            for i in objects[a]:
                for j in objects[b]:
                    geometry.addCollisionPair(pin.CollisionPair(min(i, j), max(i, j)))
        for k in range(len(boxes)):
            for i in range(self.robot_objects):
                geometry.addCollisionPair(pin.CollisionPair(i, self.robot_objects + k))
        return geometry, scene


def random_boxes(rng: np.random.Generator, around: np.ndarray, count: int = 10) -> list:
    def pose(position: np.ndarray, rotation_vector: np.ndarray) -> np.ndarray:
        matrix = np.eye(4)
        matrix[:3, :3] = pin.exp3(rotation_vector)
        matrix[:3, 3] = position
        return matrix

    boxes = [
        ("table", np.array([0.8, 1.2, 0.04]), pose(np.array([around[0] + 0.7, around[1], 0.72]), np.zeros(3)))
    ]
    for k in range(count):
        position = np.array([*(around + rng.uniform(-1.0, 1.0, 2)), rng.uniform(0.0, 1.6)])
        boxes.append((f"box{k}", rng.uniform(0.05, 0.4, 3), pose(position, rng.uniform(-1.0, 1.0, 3))))
    return boxes


@pytest.fixture(scope="module", params=list(ROBOTS))
def twin(request: pytest.FixtureRequest, robots_dir: Path) -> Twin:
    return Twin(robots_dir, request.param)


def key(a: str, b: str) -> tuple[str, str]:
    """A pair whichever order its members come in (obstacles are named apart from links)."""
    return (a, b) if a <= b else (b, a)


def test_collisions_and_distances_match_coal(twin: Twin) -> None:
    robot = twin.robot
    rng = np.random.default_rng(11)
    # Whether every shape of a link is a primitive.
    primitive: dict[str, bool] = {}
    for shape in robot.collision_shapes(robot.mid_configuration()):
        primitive[shape.name] = primitive.get(shape.name, True) and shape.kind != "mesh"
    over: list[float] = []
    compared = colliding = exact = 0
    data = twin.model.createData()
    for n in range(CONFIGURATIONS):
        if n % PER_SCENE == 0:
            centre = rng.uniform(-1.0, 1.0, 2)
            boxes = random_boxes(rng, centre)
            geometry, scene = twin.with_boxes(boxes)
            geometry_data = geometry.createData()
            names = twin.link_of + [name for name, _, _ in boxes]
            pairs = [key(names[p.first], names[p.second]) for p in geometry.collisionPairs]
        q = robot.random_configuration(
            rng, base_x=(centre[0] - 0.5, centre[0] + 0.5), base_y=(centre[1] - 0.5, centre[1] + 0.5)
        )
        qp = twin.pinocchio_q(q)
        for request in geometry_data.collisionRequests:
            request.security_margin = 0.0
        pin.computeCollisions(twin.model, data, geometry, geometry_data, qp, False)
        coal_hit = {pairs[k] for k, r in enumerate(geometry_data.collisionResults) if r.isCollision()}
        # coal's own test within NEAR picks the pairs whose distance is worth computing (computing
        # every mesh pair's distance takes coal some 0.2 s per configuration).
        for request in geometry_data.collisionRequests:
            request.security_margin = NEAR
        pin.computeCollisions(twin.model, data, geometry, geometry_data, qp, False)
        coal_distance: dict[tuple[str, str], float] = {}
        for k, result in enumerate(geometry_data.collisionResults):
            if result.isCollision():
                pin.computeDistance(geometry, geometry_data, k)
                distance = geometry_data.distanceResults[k].min_distance
                coal_distance[pairs[k]] = min(coal_distance.get(pairs[k], math.inf), distance)
        found = {key(c.a, c.b): c.distance for c in robot.collisions(q, scene, margin=NEAR + TOLERANCE)}
        in_contact = {key(c.a, c.b) for c in robot.collisions(q, scene)}
        missing = coal_hit - in_contact
        assert not missing, f"q = {q.tolist()}: coal finds {sorted(missing)} intersecting, basepose does not"
        colliding += bool(coal_hit)
        for pair_key, theirs in coal_distance.items():
            if theirs > NEAR:
                continue
            compared += 1
            ours = found.get(pair_key)
            where = f"{pair_key} at q = {q.tolist()}"
            assert ours is not None, (
                f"{where} is {theirs:.6f} m apart for coal, farther than {NEAR} m for basepose"
            )
            assert ours <= theirs + TOLERANCE, f"{where}: basepose {ours:.6f} m, coal {theirs:.6f} m"
            if all(primitive.get(name, True) for name in pair_key):
                assert abs(ours - theirs) <= TOLERANCE, f"{where}: basepose {ours:.6f} m, coal {theirs:.6f} m"
                exact += 1
            elif theirs > 0.0:
                over.append(theirs - ours)
    over_array = np.array(over)
    print(
        f"\n{robot.name}: {CONFIGURATIONS} configurations ({colliding} with coal collisions), {compared} pairs "
        f"within {NEAR} m compared, {exact} of primitives equal within {TOLERANCE} m; hull over-approximation "
        f"(coal - basepose, {len(over)} separated pairs with a mesh): median {np.median(over_array) * 1e3:.2f} mm, "
        f"max {over_array.max() * 1e3:.2f} mm"
    )
    assert colliding > CONFIGURATIONS // 10 and exact > CONFIGURATIONS and len(over) > CONFIGURATIONS


@pytest.mark.parametrize(
    ("file", "tip", "srdf"),
    [("pr2.urdf", "l_gripper_tool_frame", "pr2.srdf"), ("tiago.urdf", "hand_grasping_frame", "tiago.srdf")],
)
def test_srdf_pairs_are_coals_minus_the_adjacent_and_rigid_ones(
    file: str, tip: str, srdf: str, robots_dir: Path
) -> None:
    packages = robots_dir / "packages"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", basepose.BaseposeWarning)
        robot = basepose.Robot.from_urdf(
            robots_dir / file, tip, package_dirs=[packages], srdf=robots_dir / "srdf" / srdf
        )
    model = pin.buildModelFromUrdf(str(robots_dir / file), pin.JointModelPlanar())
    geometry = pin.buildGeomFromUrdf(
        model, str(robots_dir / file), pin.GeometryType.COLLISION, package_dirs=[str(packages)]
    )
    geometry.addAllCollisionPairs()
    pin.removeCollisionPairs(model, geometry, str(robots_dir / "srdf" / srdf))
    link_of = [model.frames[g.parentFrame].name for g in geometry.geometryObjects]
    coal_pairs = {key(link_of[p.first], link_of[p.second]) for p in geometry.collisionPairs}
    structural = {
        key(a, b) for a, b, reason in robot.disabled_collision_pairs if reason in ("adjacent", "rigid")
    }
    checked = {key(a, b) for a, b in robot.checked_collision_pairs}
    assert checked == coal_pairs - structural
    assert len(checked) > 100
    # What the SRDF disables is disabled, and the rest of the tree's rules is basepose's own.
    assert {reason for _, _, reason in robot.disabled_collision_pairs} == {"adjacent", "rigid", "srdf"}
