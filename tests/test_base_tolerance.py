"""``solve(..., base_tolerance=(dx, dy, dtheta))``: room for the base's navigation error.

A converged answer's arm answers at the 15 sample base poses (``Solution.base_tolerance_q``) are
checked independently: pinocchio's FK of each (the URDF behind a planar root joint) within 1e-5
of the target, the joints within the URDF's limits, the sample's base free on the costmap, and no
collision by coal on the published PR2's meshes (the tasks of ``benches/collision_solve.py``).
Random base poses inside the box are reached by an independent arm-only IK (damped least squares
on pinocchio's Jacobian, the base fixed) from the answer's arm. A plain answer at the edge of the
costmap fails under the tolerance where the tolerance solve converges. Without a tolerance
nothing changes; bad tolerances are InputErrors; solve_many, solve_best, the Ray batch, pickling
and the CLI pass it on.
"""

from __future__ import annotations

import json
import math
import pickle
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from helpers import solution_fields, translation

import basepose
from basepose import cli

pytest.importorskip("pinocchio")
pytest.importorskip("coal")

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benches"))

TOLERANCE = (0.03, 0.03, 0.05)
#: The sample offsets in the documented order (``Solution.base_tolerance_poses``).
SIGNS = [(0, 0, 0), (-1, 0, 0), (1, 0, 0), (0, -1, 0), (0, 1, 0), (0, 0, -1), (0, 0, 1)] + [
    (sx, sy, st) for sx in (-1, 1) for sy in (-1, 1) for st in (-1, 1)
]


def wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


@pytest.fixture(scope="module")
def bench(shared_dir: Path) -> Any:
    import collision_solve

    assert collision_solve.SHARED == shared_dir
    return collision_solve


@pytest.fixture(scope="module")
def arm_ik() -> Any:
    """The independent arm-only IK of ``benches/base_tolerance.py`` (pinocchio's Jacobian, the
    base fixed)."""
    import base_tolerance

    return base_tolerance.arm_ik


@pytest.fixture(scope="module")
def pr2(bench: Any) -> tuple[basepose.Robot, Any]:
    robot = bench.load_robot("pr2")
    return robot, bench.CoalCheck(robot, "pr2")


@pytest.fixture(scope="module")
def tasks(bench: Any, pr2: tuple[basepose.Robot, Any]) -> list[Any]:
    robot, check = pr2
    return bench.make_tasks(robot, check, "table", 8, seed=7)


@pytest.fixture(scope="module")
def answers(pr2: tuple[basepose.Robot, Any], tasks: list[Any]) -> list[basepose.Solution]:
    robot, _ = pr2
    return [
        basepose.solve(robot, t.target, t.start, costmap=t.costmap, scene=t.scene, base_tolerance=TOLERANCE)
        for t in tasks
    ]


def test_every_sample_of_a_converged_answer_passes_the_independent_check(
    pr2: tuple[basepose.Robot, Any], tasks: list[Any], answers: list[basepose.Solution]
) -> None:
    robot, check = pr2
    converged = [k for k, s in enumerate(answers) if s.converged]
    assert len(converged) >= 6, [s.status for s in answers]
    for k in converged:
        solution, task = answers[k], tasks[k]
        q, poses = solution.base_tolerance_q, solution.base_tolerance_poses
        assert q is not None and poses is not None and solution.base_tolerance_status is not None
        assert q.shape == (15, robot.dof) and poses.shape == (15, 3)
        assert solution.base_tolerance_status == ["converged"] * 15
        np.testing.assert_array_equal(q[0], solution.q)
        x, y, theta = solution.base_pose
        for s, (sx, sy, st) in enumerate(SIGNS):
            expected = [x + sx * TOLERANCE[0], y + sy * TOLERANCE[1], wrap(theta + st * TOLERANCE[2])]
            np.testing.assert_allclose(poses[s], expected, atol=1e-12)
            np.testing.assert_array_equal(q[s, :3], poses[s])
        check.set_scene(task.boxes)
        for s in range(15):
            verdict = check.verify(q[s], task.target, task.costmap)
            assert verdict.ok, (k, s, verdict)


def test_a_plain_answer_at_the_costmap_edge_fails_where_the_tolerance_solve_converges(
    pr2: tuple[basepose.Robot, Any], tasks: list[Any], answers: list[basepose.Solution]
) -> None:
    """The plain answer parks the base as close to the table as the inflated costmap allows: a
    sample 3 cm nearer is in the inflated table (the costmap says so, independently of the
    check), and ``tolerated_base_error`` finds less room than asked for."""
    robot, check = pr2
    found = 0
    for task, tolerant in zip(tasks, answers, strict=True):
        plain = basepose.solve(robot, task.target, task.start, costmap=task.costmap, scene=task.scene)
        assert plain.converged
        x, y, theta = plain.base_pose
        blocked = [
            (sx, sy)
            for sx in (-1, 0, 1)
            for sy in (-1, 0, 1)
            if not task.costmap.is_free(x + sx * TOLERANCE[0], y + sy * TOLERANCE[1])
        ]
        if not blocked or not tolerant.converged:
            continue
        found += 1
        room = basepose.tolerated_base_error(
            robot, plain, task.target, largest=TOLERANCE, costmap=task.costmap, scene=task.scene
        )
        assert room is None or np.all(room <= TOLERANCE) and np.any(room < TOLERANCE), room
        # The tolerance answer itself tolerates the whole box.
        whole = basepose.tolerated_base_error(
            robot, tolerant, task.target, largest=TOLERANCE, costmap=task.costmap, scene=task.scene
        )
        assert whole is not None
        np.testing.assert_array_equal(whole, TOLERANCE)
        bx, by, _ = tolerant.base_pose
        assert all(
            task.costmap.is_free(bx + sx * TOLERANCE[0], by + sy * TOLERANCE[1])
            for sx in (-1, 0, 1)
            for sy in (-1, 0, 1)
        )
    assert found >= 3, found


def test_random_base_poses_in_the_box_are_reached_by_an_independent_arm_ik(
    pr2: tuple[basepose.Robot, Any], tasks: list[Any], answers: list[basepose.Solution], arm_ik: Any
) -> None:
    robot, check = pr2
    rng = np.random.default_rng(5)
    checked = 0
    for k, solution in enumerate(answers):
        if not solution.converged or checked == 3:
            continue
        checked += 1
        for _ in range(20):
            q = solution.q.copy()
            q[:3] += rng.uniform(-1.0, 1.0, 3) * TOLERANCE
            reached = arm_ik(check, q, tasks[k].target)
            np.testing.assert_array_equal(reached[:3], q[:3])
            assert check.pose_error(reached, tasks[k].target) < 1e-5, (k, q[:3])
            assert all(lo <= reached[i] <= hi for i, lo, hi in check.limited)
    assert checked == 3


def test_without_a_tolerance_nothing_changes(amigo: basepose.Robot) -> None:
    rng = np.random.default_rng(3)
    for _ in range(10):
        target = amigo.fk(amigo.random_configuration(rng))
        plain = basepose.solve(amigo, target)
        none = basepose.solve(amigo, target, base_tolerance=None)
        assert solution_fields(plain) == solution_fields(none)
        assert plain.base_tolerance_q is None and plain.base_tolerance_poses is None
        assert plain.base_tolerance_status is None


def test_a_tolerance_the_plain_answer_passes_keeps_it(amigo: basepose.Robot) -> None:
    target = translation(1.0, 0.2, 0.8)
    plain = basepose.solve(amigo, target, free="yaw")
    tolerant = basepose.solve(amigo, target, free="yaw", base_tolerance=(0.01, 0.01, 0.02))
    assert plain.converged and tolerant.converged
    np.testing.assert_array_equal(tolerant.q, plain.q)
    assert tolerant.iterations > plain.iterations  # the check's solves are counted


@pytest.mark.parametrize(
    ("tolerance", "match"),
    [
        ((-0.01, 0.0, 0.0), r"base_tolerance\[0\] \(dx\) is -0.01"),
        ((0.0, float("nan"), 0.0), r"base_tolerance\[1\] \(dy\) is NaN"),
        ((0.0, 0.6, 0.0), r"base_tolerance\[1\] \(dy\) is 0.6"),
        ((0.0, 0.0, 3.5), r"base_tolerance\[2\] \(dtheta\) is 3.5"),
        ((0.0, 0.0), r"base_tolerance has the wrong shape"),
    ],
)
def test_bad_tolerances_are_input_errors(
    amigo: basepose.Robot, tolerance: tuple[float, ...], match: str
) -> None:
    target = translation(1.0, 0.2, 0.8)
    with pytest.raises(basepose.InputError, match=match):
        basepose.solve(amigo, target, base_tolerance=tolerance)
    with pytest.raises(basepose.InputError, match=match):
        basepose.solve_many(amigo, np.stack([target] * 6), base_tolerance=tolerance)
    with pytest.raises(basepose.InputError, match=match.replace("base_tolerance", "largest")):
        basepose.tolerated_base_error(amigo, amigo.mid_configuration(), target, largest=tolerance)


def test_a_fixed_base_robot_has_no_base_tolerance() -> None:
    fixed = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left", base="fixed")
    target = fixed.fk(fixed.mid_configuration())
    with pytest.raises(basepose.InputError, match="base tolerance"):
        basepose.solve(fixed, target, base_tolerance=TOLERANCE)


def test_tolerated_base_error_bisects_to_a_box_that_passes(amigo: basepose.Robot) -> None:
    target = translation(1.0, 0.2, 0.8)
    solution = basepose.solve(amigo, target, free="yaw")
    largest = (0.5, 0.5, 1.5)
    room = basepose.tolerated_base_error(
        amigo, solution, target, largest=largest, free="yaw", resolution=0.02
    )
    assert room is not None and 0.0 < room[0] < 0.5, room
    scale = room[0] / largest[0]
    np.testing.assert_allclose(room, scale * np.array(largest))
    # The box found passes as a whole; one the resolution larger does not.
    again = basepose.tolerated_base_error(amigo, solution.q, target, largest=room, free="yaw")
    np.testing.assert_array_equal(again, room)
    larger = basepose.tolerated_base_error(
        amigo, solution.q, target, largest=(scale + 0.02) * np.array(largest), free="yaw"
    )
    assert larger is not None and larger[0] < (scale + 0.02) * largest[0]
    # A configuration that does not reach the target tolerates nothing.
    assert basepose.tolerated_base_error(amigo, amigo.mid_configuration(), target, free="yaw") is None
    for bad, match in [(0.0, "resolution"), (1.0, "resolution")]:
        with pytest.raises(basepose.InputError, match=match):
            basepose.tolerated_base_error(amigo, solution, target, resolution=bad)
    with pytest.raises(basepose.InputError, match="largest"):
        basepose.tolerated_base_error(amigo, solution, target, largest=(0.0, 0.0, 0.0))


def test_solve_many_solve_best_and_pickling_pass_it_on(amigo: basepose.Robot) -> None:
    targets = np.stack([translation(1.0, y, 0.8) for y in (-0.3, 0.0, 0.3, 0.6, 0.9, 1.2)])
    tolerance = (0.05, 0.05, 0.1)
    batch = basepose.solve_many(amigo, targets, free="yaw", base_tolerance=tolerance, threads=2)
    for i, target in enumerate(targets):
        alone = basepose.solve(amigo, target, free="yaw", base_tolerance=tolerance)
        assert solution_fields(batch[i]) == solution_fields(alone)
        assert batch[i].base_tolerance_q is not None and alone.base_tolerance_q is not None
        np.testing.assert_array_equal(batch[i].base_tolerance_q, alone.base_tolerance_q)
        assert batch[i].base_tolerance_status == alone.base_tolerance_status
    candidates = [basepose.Candidate(amigo, t, free="yaw") for t in targets[:2]]
    choice = basepose.solve_best(candidates, base_tolerance=tolerance)
    for k, solution in enumerate(choice.solutions):
        alone = basepose.solve(amigo, targets[k], free="yaw", base_tolerance=tolerance)
        assert solution is not None and solution.base_tolerance_q is not None
        np.testing.assert_array_equal(solution.base_tolerance_q, alone.base_tolerance_q)
    with pytest.raises(basepose.InputError, match="dtheta"):
        basepose.solve_best(candidates, base_tolerance=(0.0, 0.0, 4.0))
    for restored in (pickle.loads(pickle.dumps(batch))[0], pickle.loads(pickle.dumps(batch[0]))):
        np.testing.assert_array_equal(restored.base_tolerance_q, batch[0].base_tolerance_q)
        np.testing.assert_array_equal(restored.base_tolerance_poses, batch[0].base_tolerance_poses)
        assert restored.base_tolerance_status == batch[0].base_tolerance_status


def test_the_ray_batch_passes_it_on(amigo: basepose.Robot) -> None:
    ray = pytest.importorskip("ray")
    import basepose.distributed

    targets = np.stack([translation(1.0, y, 0.8) for y in (-0.3, 0.0, 0.3, 0.6)])
    local = basepose.solve_many(amigo, targets, free="yaw", base_tolerance=TOLERANCE)
    if ray.is_initialized():
        ray.shutdown()
    ray.init(address="local", num_cpus=2, include_dashboard=False, logging_level="WARNING")
    try:
        spread = basepose.distributed.solve_many(
            amigo, targets, free="yaw", base_tolerance=TOLERANCE, chunk_size=2
        )
    finally:
        ray.shutdown()
    for i in range(len(targets)):
        assert solution_fields(spread[i]) == solution_fields(local[i])
        np.testing.assert_array_equal(spread[i].base_tolerance_q, local[i].base_tolerance_q)


def test_the_cli_flag(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["solve", "--urdf", str(basepose.shipped_urdf("amigo")), "--tip", "amigo/grippoint_left"]
    argv += ["--target", "1.0", "0.2", "0.8", "0", "0", "0", "1", "--free", "yaw"]
    assert cli.main([*argv, "--base-tolerance", "0.03", "0.03", "0.05", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["base_tolerance_status"] == ["converged"] * 15
    assert np.array(report["base_tolerance_q"]).shape == (15, 11)
    assert cli.main([*argv, "--base-tolerance", "0.03", "0.03", "0.05"]) == 0
    assert "15 of 15 sample base poses" in capsys.readouterr().out
    assert cli.main([*argv, "--base-tolerance", "0.03", "0.03", "4"]) == 2
    assert "dtheta" in capsys.readouterr().err
    assert cli.main(argv) == 0
    assert "base tolerance" not in capsys.readouterr().out


def test_check_base_tolerance_repeats_the_solves_check(amigo: basepose.Robot) -> None:
    target = translation(1.0, 0.2, 0.8)
    tolerance = (0.04, 0.02, 0.1)
    solution = basepose.solve(amigo, target, free="yaw", base_tolerance=tolerance)
    assert solution.converged and solution.base_tolerance_q is not None
    poses, answers, status = basepose.check_base_tolerance(amigo, solution, target, tolerance, free="yaw")
    assert status == ["converged"] * 15
    np.testing.assert_allclose(poses, solution.base_tolerance_poses, atol=1e-12)
    np.testing.assert_allclose(answers, solution.base_tolerance_q, atol=1e-9)
    # A zero box: one arm-only solve, the base where q has it.
    q = solution.q.copy()
    q[0] -= 0.5  # half a metre back: too far for the arm alone
    _, answers, status = basepose.check_base_tolerance(amigo, q, target, (0.0, 0.0, 0.0), free="yaw")
    np.testing.assert_array_equal(answers[:, :3], np.tile(q[:3], (15, 1)))
    assert status[0] != "converged"
    with pytest.raises(basepose.InputError, match=r"base_tolerance\[0\] \(dx\)"):
        basepose.check_base_tolerance(amigo, q, target, (-1.0, 0.0, 0.0))
