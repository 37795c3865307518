"""The pinocchio+numpy port of basepose's solver (benches/peers_pinocchio_ik.py) is the same algorithm.

On a handful of seeded random reachable targets per robot (the task of tests/test_solve.py and
benches/peers.py) it must converge, verified by basepose's FK, and take the same number of
iterations as ``basepose.solve`` on most of them. The two can differ only through floating-point
rounding (pinocchio's FK and ``log3`` against basepose's, numpy's LAPACK solve against basepose's
``L D L^T``), which can tip a stall-window or locking decision one way or the other on a rare task;
on these targets the counts are all equal when this was written.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pinocchio")

import basepose  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benches"))
from helpers import pose_error, random_reachable_targets  # noqa: E402
from peers_pinocchio_ik import PinocchioIK  # noqa: E402

ROBOTS = [("amigo", "amigo/grippoint_left"), ("pr2", "l_gripper_tool_frame")]
COUNT = 12


@pytest.mark.parametrize(("name", "tip"), ROBOTS)
def test_the_port_converges_with_basepose_iteration_counts(name: str, tip: str) -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf(name), tip)
    ik = PinocchioIK(robot.to_urdf(), tip)
    assert ik.joint_names == robot.joint_names
    np.testing.assert_array_equal(ik.lower, robot.lower)
    np.testing.assert_array_equal(ik.upper, robot.upper)
    np.testing.assert_array_equal(ik.mid, robot.mid_configuration())
    q0 = robot.mid_configuration()
    same = 0
    for target in random_reachable_targets(robot, COUNT, seed=21):
        ours = basepose.solve(robot, target, q0)
        port = ik.solve(target, q0)
        assert port.converged
        assert pose_error(robot, port.q, target) < 1e-5
        assert robot.within_limits(port.q)
        same += port.iterations == ours.iterations
    assert same >= COUNT - 1, f"iteration counts equal on only {same} of {COUNT} targets"


def test_the_port_has_basepose_kinematics() -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame")
    ik = PinocchioIK(robot.to_urdf(), "l_gripper_tool_frame")
    rng = np.random.default_rng(4)
    for _ in range(10):
        q = robot.random_configuration(rng)
        np.testing.assert_allclose(ik.fk(q), robot.fk(q), atol=1e-12)
        _, jacobian = ik.fk_jacobian(q)
        np.testing.assert_allclose(jacobian, robot.jacobian(q), atol=1e-12)
