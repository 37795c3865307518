"""The shipped robot models against the published robots.

tests/data/reference_poses.json holds tip poses that pinocchio computed from the published
AMIGO and PR2 URDFs (tools/record_reference_poses.py).  basepose's own models in urdf/ must
give the same poses, joint for joint; so must basepose when it reads the published files
themselves (the third-party folder, see conftest.py), which also checks that it normalises AMIGO's "0 0 11" axes.
The last tests check that all four published URDFs load as they are.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import basepose

TOL = 1e-9
BASE_NAMES = ["base_x", "base_y", "base_theta"]


def _check_against_reference(robot, ref: dict) -> None:
    assert robot.joint_names == ref["joint_names"]
    assert robot.dof == len(ref["joint_names"])
    assert len(ref["q"]) == len(ref["poses"]) > 0
    for q_ref, pose_ref in zip(ref["q"], ref["poses"], strict=True):
        by_name = dict(zip(ref["joint_names"], q_ref, strict=True))
        q = np.array([by_name[name] for name in robot.joint_names], dtype=float)
        pose = np.asarray(robot.fk(q))
        assert pose.shape == (4, 4)
        assert pose.dtype == np.float64
        err = np.max(np.abs(pose - np.asarray(pose_ref)))
        assert err <= TOL, f"q = {q.tolist()}: max |fk - reference| = {err:.3e}"


def test_shipped_model_reproduces_reference_poses(model_tip, urdf_dir: Path, reference_poses: dict):
    file, tip = model_tip
    robot = basepose.Robot.from_urdf(urdf_dir / file, tip, base="fixed")
    _check_against_reference(robot, reference_poses[Path(file).stem][tip])


def test_published_urdf_reproduces_reference_poses(model_tip, published, reference_poses: dict):
    file, tip = model_tip
    robot = published(file, tip, base="fixed")
    _check_against_reference(robot, reference_poses[Path(file).stem][tip])


def test_shipped_model_from_xml_string(model_tip, urdf_dir: Path):
    file, tip = model_tip
    path = urdf_dir / file
    from_path = basepose.Robot.from_urdf(str(path), tip)
    from_text = basepose.Robot.from_urdf(path.read_text(), tip)
    assert from_text.joint_names == from_path.joint_names
    q = from_path.mid_configuration()
    np.testing.assert_array_equal(from_text.fk(q), from_path.fk(q))


def test_planar_base_prepends_three_unbounded_dofs(model_tip, urdf_dir: Path):
    file, tip = model_tip
    fixed = basepose.Robot.from_urdf(urdf_dir / file, tip, base="fixed")
    planar = basepose.Robot.from_urdf(urdf_dir / file, tip)  # base="planar" is the default
    assert planar.dof == fixed.dof + 3
    assert planar.joint_names == BASE_NAMES + fixed.joint_names
    assert np.all(np.isneginf(planar.lower[:3])) and np.all(np.isposinf(planar.upper[:3]))
    np.testing.assert_array_equal(planar.lower[3:], fixed.lower)
    np.testing.assert_array_equal(planar.upper[3:], fixed.upper)
    # world -> Translation(x, y, 0) * RotZ(theta) -> root link -> chain
    q_arm = fixed.mid_configuration()
    x, y, th = 0.4, -0.7, 1.1
    c, s = np.cos(th), np.sin(th)
    base = np.array([[c, -s, 0, x], [s, c, 0, y], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    np.testing.assert_allclose(planar.fk(np.r_[x, y, th, q_arm]), base @ fixed.fk(q_arm), rtol=0, atol=1e-12)


def _urdf_joints(path: Path) -> dict[str, ET.Element]:
    return {j.get("name"): j for j in ET.parse(path).getroot().findall("joint")}


def test_hard_and_soft_limits(model_tip, urdf_dir: Path):
    file, tip = model_tip
    joints = _urdf_joints(urdf_dir / file)
    hard = basepose.Robot.from_urdf(urdf_dir / file, tip, base="fixed")
    soft = basepose.Robot.from_urdf(urdf_dir / file, tip, base="fixed", soft_limits=True)
    assert soft.joint_names == hard.joint_names
    for k, name in enumerate(hard.joint_names):
        el = joints[name]
        kind = el.get("type")
        if kind == "continuous":
            assert hard.lower[k] == -np.inf and hard.upper[k] == np.inf, name
            assert soft.lower[k] == -np.inf and soft.upper[k] == np.inf, name
            continue
        assert kind in ("revolute", "prismatic"), name
        lim = el.find("limit")
        lo, hi = float(lim.get("lower")), float(lim.get("upper"))
        assert (hard.lower[k], hard.upper[k]) == (lo, hi), name
        sc = el.find("safety_controller")
        if sc is not None and sc.get("soft_lower_limit") is not None:
            lo = max(lo, float(sc.get("soft_lower_limit")))
            hi = min(hi, float(sc.get("soft_upper_limit")))
        assert soft.lower[k] == pytest.approx(lo, abs=1e-15), name
        assert soft.upper[k] == pytest.approx(hi, abs=1e-15), name


def test_known_limits(urdf_dir: Path):
    amigo = basepose.Robot.from_urdf(urdf_dir / "amigo.urdf", "amigo/grippoint_left")
    k = amigo.joint_names.index("torso_joint")
    assert (amigo.lower[k], amigo.upper[k]) == (0.09, 0.4)  # q = 0 is outside the limits
    pr2 = basepose.Robot.from_urdf(urdf_dir / "pr2.urdf", "r_gripper_tool_frame", soft_limits=True)
    k = pr2.joint_names.index("torso_lift_joint")
    assert (pr2.lower[k], pr2.upper[k]) == (0.0115, 0.325)
    for name in ("r_forearm_roll_joint", "r_wrist_roll_joint"):
        k = pr2.joint_names.index(name)
        assert (pr2.lower[k], pr2.upper[k]) == (-np.inf, np.inf)


def test_configurations_within_limits(model_tip, urdf_dir: Path):
    file, tip = model_tip
    robot = basepose.Robot.from_urdf(urdf_dir / file, tip)
    mid = np.asarray(robot.mid_configuration())
    assert mid.shape == (robot.dof,)
    assert np.all(mid >= robot.lower) and np.all(mid <= robot.upper)
    rng = np.random.default_rng(7)
    unbounded = ~(np.isfinite(robot.lower) & np.isfinite(robot.upper))
    unbounded[:2] = False  # base x, y: checked apart
    for _ in range(50):
        q = np.asarray(robot.random_configuration(rng))
        assert q.shape == (robot.dof,)
        assert np.all(q >= robot.lower) and np.all(q <= robot.upper)
        assert np.all(np.abs(q[:2]) <= 1.0)  # base x, y in [-1, 1]
        assert np.all(np.abs(q[unbounded]) <= np.pi)  # theta and continuous joints in [-pi, pi]


# Each published URDF, its tips, and the actuated joints root -> tip (the README of the third-party robots folder).
_AMIGO_ARM = (
    "shoulder_yaw",
    "shoulder_pitch",
    "shoulder_roll",
    "elbow_pitch",
    "elbow_roll",
    "wrist_pitch",
    "wrist_yaw",
)
_PR2_ARM = (
    "shoulder_pan",
    "shoulder_lift",
    "upper_arm_roll",
    "elbow_flex",
    "forearm_roll",
    "wrist_flex",
    "wrist_roll",
)
PUBLISHED = {
    "amigo.urdf": {
        f"amigo/grippoint_{side}": ["torso_joint"] + [f"{j}_joint_{side}" for j in _AMIGO_ARM]
        for side in ("left", "right")
    },
    "pr2.urdf": {
        f"{s}_gripper_tool_frame": ["torso_lift_joint"] + [f"{s}_{j}_joint" for j in _PR2_ARM]
        for s in ("l", "r")
    },
    "tiago.urdf": {"hand_grasping_frame": ["torso_lift_joint"] + [f"arm_{i}_joint" for i in range(1, 8)]},
    "stretch.urdf": {
        "link_grasp_center": ["joint_lift"]
        + [f"joint_arm_l{i}" for i in (3, 2, 1, 0)]
        + ["joint_wrist_yaw", "joint_wrist_pitch", "joint_wrist_roll"],
    },
}
PUBLISHED_CASES = [(f, t) for f, tips in PUBLISHED.items() for t in tips]


@pytest.mark.parametrize("file,tip", PUBLISHED_CASES, ids=[f"{f}:{t}" for f, t in PUBLISHED_CASES])
def test_published_urdfs_load(file: str, tip: str, published):
    robot = published(file, tip)
    assert robot.joint_names == BASE_NAMES + PUBLISHED[file][tip]
    assert robot.dof == 11
    lower, upper = np.asarray(robot.lower), np.asarray(robot.upper)
    assert lower.shape == upper.shape == (robot.dof,)
    assert np.all(lower <= upper)
    rng = np.random.default_rng(3)
    for _ in range(10):
        pose = np.asarray(robot.fk(robot.random_configuration(rng)))
        assert pose.shape == (4, 4) and np.all(np.isfinite(pose))
        R = pose[:3, :3]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_array_equal(pose[3], [0, 0, 0, 1])
