"""basepose.solve_many: parallel batches equal to one solve per target."""

from __future__ import annotations

import numpy as np
import pytest

import basepose


@pytest.fixture(scope="module")
def robot() -> basepose.Robot:
    return basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame")


@pytest.fixture(scope="module")
def targets(robot: basepose.Robot) -> np.ndarray:
    rng = np.random.default_rng(77)
    return np.stack([robot.fk(robot.random_configuration(rng)) for _ in range(64)])


@pytest.mark.parametrize("threads", [1, 2, None])
def test_results_equal_one_solve_per_target_whatever_the_thread_count(robot, targets, threads) -> None:
    batch = basepose.solve_many(robot, targets, threads=threads)
    assert len(batch) == len(targets)
    assert batch.q.shape == (len(targets), robot.dof) and batch.base_pose.shape == (len(targets), 3)
    for i, target in enumerate(targets):
        single = basepose.solve(robot, target)
        np.testing.assert_array_equal(batch.q[i], single.q)
        assert batch.iterations[i] == single.iterations
        assert bool(batch.converged[i]) == single.converged
        assert batch.status[i] == single.status
        assert batch[i].position_error == single.position_error


def test_per_target_starts_and_free_axes(robot, targets) -> None:
    rng = np.random.default_rng(5)
    starts = np.stack([robot.random_configuration(rng) for _ in range(len(targets))])
    batch = basepose.solve_many(robot, targets, starts, free=["yaw"])
    for i in (0, 17, 63):
        single = basepose.solve(robot, targets[i], starts[i], free=["yaw"])
        np.testing.assert_array_equal(batch.q[i], single.q)
    assert batch.converged.mean() >= 0.95


def test_progress_is_reported_to_a_callback(robot, targets) -> None:
    calls: list[tuple[int, int]] = []
    basepose.solve_many(robot, targets, progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1] == (len(targets), len(targets))
    assert all(total == len(targets) for _, total in calls)
    assert [done for done, _ in calls] == sorted(done for done, _ in calls)


def test_progress_true_prints_to_stderr(robot, targets, capsys) -> None:
    basepose.solve_many(robot, targets[:4], progress=True)
    assert "solve_many: 4/4 solved" in capsys.readouterr().err


def test_bad_batches_are_named(robot, targets) -> None:
    with pytest.raises(basepose.InputError, match=r"\(N, 4, 4\)"):
        basepose.solve_many(robot, targets[0])
    broken = targets.copy()
    broken[3, 0, 0] = np.nan
    with pytest.raises(basepose.InputError, match=r"targets\[3\] is not a valid pose: \[0, 0\] is NaN"):
        basepose.solve_many(robot, broken)
    scaled = targets.copy()
    scaled[2, :3, :3] *= 2.0
    with pytest.raises(
        basepose.InputError, match=r"targets\[2\] is not a valid pose: .*not a rotation matrix"
    ):
        basepose.solve_many(robot, scaled)
    with pytest.raises(basepose.InputError, match="q0 must have shape"):
        basepose.solve_many(robot, targets, np.zeros((3, robot.dof)))
    with pytest.raises(basepose.InputError, match=r"threads is 0, but must be an integer in 1..=1024"):
        basepose.solve_many(robot, targets, threads=0)
    with pytest.raises(basepose.InputError, match="progress must be"):
        basepose.solve_many(robot, targets, progress="yes")
    assert len(basepose.solve_many(robot, np.zeros((0, 4, 4)))) == 0
