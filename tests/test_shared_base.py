"""solve_shared_base: one base pose for several targets. Every target verified by FK here, the
shared joints equal across targets, an infeasible set reported target by target."""

from __future__ import annotations

import _thread
import threading

import numpy as np
import pytest
from helpers import layouts, pose_error

import basepose


@pytest.fixture(scope="module")
def pr2_arms() -> tuple[basepose.Robot, basepose.Robot]:
    urdf = basepose.shipped_urdf("pr2")
    return (
        basepose.Robot.from_urdf(urdf, "l_gripper_tool_frame"),
        basepose.Robot.from_urdf(urdf, "r_gripper_tool_frame"),
    )


def cans_on_a_table(robot: basepose.Robot, count: int, seed: int) -> np.ndarray:
    """FK of random arm configurations from one base pose: targets one base pose reaches."""
    rng = np.random.default_rng(seed)
    targets = []
    for _ in range(count):
        q = robot.random_configuration(rng)
        q[:3] = [0.3, 0.2, -0.4]
        targets.append(robot.fk(q))
    return np.stack(targets)


@pytest.mark.parametrize("count", [2, 4])
def test_targets_one_after_another_share_the_base_only(amigo, count) -> None:
    targets = cans_on_a_table(amigo, count, seed=count)
    solution = basepose.solve_shared_base(amigo, targets)
    assert solution.converged, solution.message
    assert len(solution) == count and len(solution.q) == count
    for q, target in zip(solution.q, targets, strict=True):
        assert pose_error(amigo, q, target) < 1e-5
        np.testing.assert_array_equal(q[:3], solution.base_pose)
        assert amigo.within_limits(q)
    assert solution.reached.all() and solution.reachable_alone is None
    assert not np.array_equal(solution.q[0][3:], solution.q[1][3:])
    assert len(solution.joint_names) == 3 + count * (amigo.dof - 3)
    assert solution.q_union.shape == (len(solution.joint_names),)


def test_a_tray_in_both_grippers_shares_every_common_joint(pr2_arms) -> None:
    left, right = pr2_arms
    rng = np.random.default_rng(3)
    q_left = left.random_configuration(rng)
    q_right = right.random_configuration(rng)
    common = [n for n in right.joint_names if n in left.joint_names]
    assert common[:3] == ["base_x", "base_y", "base_theta"] and len(common) > 3  # and the torso
    for j, name in enumerate(right.joint_names):
        if name in left.joint_names:
            q_right[j] = q_left[left.joint_names.index(name)]
    targets = np.stack([left.fk(q_left), right.fk(q_right)])
    solution = basepose.solve_shared_base([left, right], targets, simultaneous=True)
    assert solution.converged, solution.message
    for robot, q, target in zip(pr2_arms, solution.q, targets, strict=True):
        assert pose_error(robot, q, target) < 1e-5
    for name in common:
        assert solution.q[0][left.joint_names.index(name)] == solution.q[1][right.joint_names.index(name)]
    # Not simultaneous, the torso is each target's own: the same targets, more freedom.
    apart = basepose.solve_shared_base([left, right], targets)
    assert apart.converged
    assert len(apart.joint_names) > len(solution.joint_names)


def test_two_targets_four_metres_apart_are_reported_not_dropped(amigo) -> None:
    q = amigo.mid_configuration()
    first = amigo.fk(q)
    q[0] += 4.0
    targets = np.stack([first, amigo.fk(q)])
    options = basepose.SolverOptions(max_iterations=300)
    for simultaneous in (False, True):
        solution = basepose.solve_shared_base(amigo, targets, simultaneous=simultaneous, options=options)
        assert not solution.converged
        assert not solution.reached.all()
        assert solution.reachable_alone == [True, True]
        assert "no one base pose reaches all the targets" in solution.message
        for t, (q, target) in enumerate(zip(solution.q, targets, strict=True)):
            assert solution.reached[t] == (pose_error(amigo, q, target) < 1e-5)
            reported = np.hypot(solution.position_error[t], solution.rotation_error[t])
            assert reported == pytest.approx(pose_error(amigo, q, target), abs=1e-9)


def test_on_a_costmap_the_base_is_free_and_reachable(amigo) -> None:
    room = basepose.Costmap.from_ros_map(basepose.shipped_map("room")).inflate(amigo, 0.05)
    targets = np.stack([np.eye(4), np.eye(4)])
    targets[:, :3, 3] = [[1.45, 0.1, 0.8], [1.45, -0.2, 0.8]]
    solution = basepose.solve_shared_base(amigo, targets, costmap=room, free="yaw", reachable_from=(0.5, 0.0))
    assert solution.converged, solution.message
    x, y, _ = solution.base_pose
    assert room.is_free(x, y)
    assert np.isfinite(basepose.TravelField(room, (0.5, 0.0)).distance(x, y))
    assert solution.costmap_queries > 0


def test_q0_is_one_configuration_per_target_in_any_layout(amigo) -> None:
    targets = cans_on_a_table(amigo, 2, seed=9)
    start = amigo.mid_configuration()
    start[:3] = [0.2, 0.1, -0.3]
    reference = basepose.solve_shared_base(amigo, targets, q0=[start, start])
    assert reference.converged
    for name, value in layouts(start).items():
        again = basepose.solve_shared_base(amigo, targets, q0=[value, start])
        np.testing.assert_array_equal(again.q_union, reference.q_union, err_msg=name)
    for name, value in layouts(targets).items():
        again = basepose.solve_shared_base(amigo, value, q0=[start, start])
        np.testing.assert_array_equal(again.q_union, reference.q_union, err_msg=name)
    other = start.copy()
    other[0] += 0.1
    with pytest.raises(basepose.InputError, match=r"q0\[1\]\[0\] \(base_x\)"):
        basepose.solve_shared_base(amigo, targets, q0=[start, other])
    with pytest.raises(basepose.InputError, match="one configuration per target"):
        basepose.solve_shared_base(amigo, targets, q0=[start])


def test_robots_that_cannot_share_a_base_are_refused(amigo, pr2_arms) -> None:
    targets = cans_on_a_table(amigo, 2, seed=1)
    with pytest.raises(basepose.InputError, match=r"robots\[1\] cannot share a base.*root link"):
        basepose.solve_shared_base([amigo, pr2_arms[0]], targets)
    with pytest.raises(basepose.InputError, match="one Robot per target"):
        basepose.solve_shared_base([amigo], targets)
    with pytest.raises(basepose.InputError, match=r"robots\[0\] must be a basepose.Robot"):
        basepose.solve_shared_base(["amigo", amigo], targets)  # type: ignore[list-item]
    fixed = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left", base="fixed")
    with pytest.raises(basepose.InputError, match="fixed base"):
        basepose.solve_shared_base(fixed, targets)
    with pytest.raises(basepose.InputError, match=r"\(N, 4, 4\)"):
        basepose.solve_shared_base(amigo, np.eye(4))


def test_ctrl_c_stops_a_long_solve(amigo) -> None:
    """A solve that would take minutes (a tolerance no configuration meets, 10^8 iterations)
    raises KeyboardInterrupt when Ctrl-C arrives."""
    targets = cans_on_a_table(amigo, 2, seed=2)
    options = basepose.SolverOptions(max_iterations=100_000_000, tolerance=1e-300)
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            basepose.solve_shared_base(amigo, targets, options=options)
    finally:
        timer.cancel()
