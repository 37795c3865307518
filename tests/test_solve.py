"""basepose.solve: convergence on random reachable targets, free axes, joint-limit avoidance,
and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import pose_error, random_reachable_targets

import basepose

ROBOTS = [("amigo", "amigo/grippoint_left"), ("pr2", "l_gripper_tool_frame")]


def load(name: str, tip: str) -> basepose.Robot:
    return basepose.Robot.from_urdf(basepose.shipped_urdf(name), tip)


def success_rate(
    robot: basepose.Robot, targets: list[np.ndarray], options: basepose.SolverOptions | None = None
) -> tuple[float, list[int], int]:
    start = robot.mid_configuration()  # base at the origin, arm at mid-range
    converged, iterations, restarts = 0, [], 0
    for target in targets:
        solution = basepose.solve(robot, target, start, options=options)
        restarts += solution.restarts
        if solution.converged:
            # Verified here, not taken from the solver's flag.
            assert pose_error(robot, solution.q, target) < 1e-5
            assert robot.within_limits(solution.q)
            converged += 1
        iterations.append(solution.iterations)
    return converged / len(targets), iterations, restarts


@pytest.mark.parametrize(("name", "tip"), ROBOTS)
def test_at_least_99_percent_of_random_reachable_targets_converge(name: str, tip: str, capsys) -> None:
    robot = load(name, tip)
    targets = random_reachable_targets(robot, 500, seed=11)
    rate, iterations, restarts = success_rate(robot, targets)
    paper_rate, paper_iterations, _ = success_rate(robot, targets, basepose.SolverOptions.paper())
    with capsys.disabled():
        print(
            f"\n{name}: {100 * rate:.1f}% of {len(targets)} converged; iterations (all restarts counted) "
            f"median {int(np.median(iterations))}, max {max(iterations)}; {restarts} restarts in all. "
            f"The paper's plain loop: {100 * paper_rate:.1f}%, median {int(np.median(paper_iterations))}"
        )
    assert rate >= 0.99
    assert rate > paper_rate


def test_solve_is_pure_and_deterministic() -> None:
    robot = load("amigo", "amigo/grippoint_left")
    target = random_reachable_targets(robot, 1, seed=3)[0]
    q0 = robot.mid_configuration()
    q0_copy = q0.copy()
    first = basepose.solve(robot, target, q0)
    second = basepose.solve(robot, target, q0)
    np.testing.assert_array_equal(q0, q0_copy)
    np.testing.assert_array_equal(first.q, second.q)
    assert first.iterations == second.iterations


def test_a_fixed_base_has_no_base_pose() -> None:
    """With base="fixed" the first entries of q are arm joints, not a base pose."""
    arm = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left", base="fixed")
    target = arm.fk(arm.mid_configuration())
    solution = basepose.solve(arm, target)
    assert solution.converged and solution.base_pose is None
    batch = basepose.solve_many(arm, np.stack([target, target]))
    assert batch.converged.all() and batch.base_pose is None


def test_solution_fields_agree_with_fk() -> None:
    robot = load("pr2", "l_gripper_tool_frame")
    target = random_reachable_targets(robot, 1, seed=5)[0]
    solution = basepose.solve(robot, target, options=basepose.SolverOptions(record=True))
    assert solution.converged and solution.status == "converged"
    np.testing.assert_array_equal(solution.base_pose, solution.q[:3])
    tip = robot.fk(solution.q)
    assert solution.position_error == pytest.approx(np.linalg.norm(target[:3, 3] - tip[:3, 3]), abs=1e-12)
    trace = solution.trace
    assert trace is not None
    assert trace["q"].shape == (solution.iterations + 1, robot.dof)
    assert trace["error"][-1] < 1e-5 <= trace["error"][0]
    lower, upper = robot.lower, robot.upper
    bounded = np.isfinite(lower)
    centre = np.zeros_like(lower)
    centre[bounded] = 0.5 * (lower[bounded] + upper[bounded])
    span = np.full_like(lower, np.inf)
    span[bounded] = upper[bounded] - lower[bounded]
    assert solution.joint_limit_cost == pytest.approx(np.sum(((solution.q - centre) / span) ** 2))


def test_a_target_above_every_reachable_height_is_out_of_reach_at_once() -> None:
    robot = load("amigo", "amigo/grippoint_left")
    target = np.eye(4)
    target[:3, 3] = [3.0, 0.0, 4.0]  # 4 m up: out of reach wherever the base goes
    solution = basepose.solve(robot, target, options=basepose.SolverOptions(max_iterations=200))
    assert not solution.converged and solution.status == "out_of_reach"
    assert "height" in solution.message
    # Known before the first iteration: no base pose brings the tip that high.
    assert solution.iterations == 0 and solution.restarts == 0
    assert np.all(np.isfinite(solution.q)) and robot.within_limits(solution.q)
    np.testing.assert_array_equal(solution.q, robot.mid_configuration())
    # With the height free, the same target is no longer out of reach.
    free = basepose.solve(robot, target, free="z", options=basepose.SolverOptions(max_iterations=200))
    assert free.status != "out_of_reach" and free.iterations > 0
    assert solution.position_error == pytest.approx(
        np.linalg.norm(target[:3, 3] - robot.fk(solution.q)[:3, 3])
    )


def test_free_axes_in_the_target_frame_leave_the_tool_axis_rotation_free() -> None:
    robot = load("pr2", "l_gripper_tool_frame")
    target = random_reachable_targets(robot, 1, seed=8)[0]
    spun = target.copy()
    spun[:3, :3] = target[:3, :3] @ np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    solution = basepose.solve(robot, spun, free=["roll"], free_frame="target")
    assert solution.converged
    tip = robot.fk(solution.q)
    np.testing.assert_allclose(tip[:3, 3], spun[:3, 3], atol=1e-5)
    np.testing.assert_allclose(tip[:3, 0], spun[:3, 0], atol=1e-5)  # the tool x axis is held


def joints_near_limits(robot: basepose.Robot, q: np.ndarray, fraction: float = 0.02) -> int:
    bounded = np.isfinite(robot.lower)
    span = robot.upper[bounded] - robot.lower[bounded]
    value = q[bounded]
    return int(
        np.sum(
            (value - robot.lower[bounded] < fraction * span)
            | (robot.upper[bounded] - value < fraction * span)
        )
    )


def test_joint_limit_avoidance_keeps_the_solution_away_from_the_limits() -> None:
    robot = load("amigo", "amigo/grippoint_left")
    targets = random_reachable_targets(robot, 100, seed=31)
    start = robot.mid_configuration()
    results = {}
    for gain in (0.0, None):
        options = basepose.SolverOptions() if gain is None else basepose.SolverOptions(joint_limit_gain=gain)
        solutions = [basepose.solve(robot, t, start, options=options) for t in targets]
        both = [s for s in solutions if s.converged]
        results[gain] = (
            np.mean([s.joint_limit_cost for s in both]),
            np.mean([joints_near_limits(robot, s.q) for s in both]),
            np.median([s.iterations for s in solutions]),
            len(both),
        )
    print(f"gain 0: {results[0.0]}, default: {results[None]}")
    (cost_off, near_off, _, ok_off), (cost_on, near_on, _, ok_on) = results[0.0], results[None]
    assert ok_on >= 99 and ok_off >= 99
    assert cost_on < 0.85 * cost_off
    assert near_on < 0.85 * near_off


@pytest.mark.parametrize("gain", [0.0, 0.5, 2.0, 10.0])
def test_bounded_joints_never_leave_their_limits(gain: float) -> None:
    robot = load("pr2", "r_gripper_tool_frame")
    for target in random_reachable_targets(robot, 20, seed=41):
        solution = basepose.solve(
            robot,
            target,
            options=basepose.SolverOptions(joint_limit_gain=gain, record=True, max_iterations=100),
        )
        trace = solution.trace
        assert trace is not None
        assert np.all(trace["q"] >= robot.lower) and np.all(trace["q"] <= robot.upper)
        assert np.all(np.isfinite(trace["q"]))


@pytest.mark.parametrize(
    ("target", "match"),
    [
        (np.full((4, 4), np.nan), r"target is not a valid pose: \[0, 0\] is NaN"),
        (np.eye(3), r"target must be a \(4, 4\) pose, got shape \(3, 3\)"),
        (np.diag([1.0, 2.0, 1.0, 1.0]), "not a rotation matrix"),
        (np.diag([1.0, 1.0, -1.0, 1.0]), "a reflection, not a rotation"),
        (np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1.0]]), "last row"),
    ],
)
def test_bad_targets_are_named(amigo: basepose.Robot, target: np.ndarray, match: str) -> None:
    with pytest.raises(basepose.InputError, match=match):
        basepose.solve(amigo, target)


def test_q0_of_the_wrong_length_or_not_finite(amigo: basepose.Robot) -> None:
    with pytest.raises(basepose.InputError, match=r"q0 has the wrong shape: expected \(11,\), got \(8,\)"):
        basepose.solve(amigo, np.eye(4), np.zeros(8))
    q0 = amigo.mid_configuration()
    q0[4] = np.inf
    with pytest.raises(basepose.InputError, match=r"q0\[4\] is inf"):
        basepose.solve(amigo, np.eye(4), q0)


def test_bad_options_are_named(amigo: basepose.Robot) -> None:
    weights = np.ones(11)
    weights[5] = 0.0
    with pytest.raises(basepose.InputError, match=r"solver option weights\[5\] is 0, but must be positive"):
        basepose.solve(amigo, np.eye(4), options=basepose.SolverOptions(weights=weights))
    with pytest.raises(basepose.InputError, match="weights has the wrong shape"):
        basepose.solve(amigo, np.eye(4), options=basepose.SolverOptions(weights=np.ones(3)))
    with pytest.raises(basepose.InputError, match=r"solver option task_gain\[0\] is -1"):
        basepose.solve(amigo, np.eye(4), options=basepose.SolverOptions(task_gain=-1.0))
    with pytest.raises(
        basepose.InputError, match="solver option joint_limit_gain is -0.1, but must be finite and >= 0"
    ):
        basepose.solve(amigo, np.eye(4), options=basepose.SolverOptions(joint_limit_gain=-0.1))
    with pytest.raises(basepose.InputError, match="solver option tolerance is 0, but must be positive"):
        basepose.solve(amigo, np.eye(4), options=basepose.SolverOptions(tolerance=0.0))


def test_every_axis_free_is_refused(amigo: basepose.Robot) -> None:
    with pytest.raises(basepose.InputError, match="every axis"):
        basepose.solve(amigo, np.eye(4), free=["x", "y", "z", "roll", "pitch", "yaw"])


def test_unknown_axis_and_frame_names_list_the_valid_ones(amigo: basepose.Robot) -> None:
    with pytest.raises(basepose.InputError, match="x, y, z, roll, pitch, yaw"):
        basepose.solve(amigo, np.eye(4), free=["heading"])
    with pytest.raises(basepose.InputError, match="'world', 'target'"):
        basepose.solve(amigo, np.eye(4), free=["yaw"], free_frame="tool")
