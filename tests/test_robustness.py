"""Hard to break: concurrency on shared objects, edge cases, and random garbage into solve
(hypothesis-free, seeded, with a stated number of cases; BASEPOSE_FUZZ_CASES scales it)."""

from __future__ import annotations

import os
import threading

import numpy as np
import pytest
from helpers import layouts, pose_error

import basepose

CASES = int(os.environ.get("BASEPOSE_FUZZ_CASES", "300"))


@pytest.fixture(scope="module")
def room(amigo) -> basepose.Costmap:
    grid = np.zeros((120, 120), dtype=bool)
    grid[:2, :] = grid[-2:, :] = grid[:, :2] = grid[:, -2:] = True
    grid[60:70, 20:40] = True
    return basepose.Costmap.from_array(grid, 0.05, origin=(-3.0, -3.0)).inflate(amigo, 0.05)


def targets_in(robot, costmap, count, seed):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        q = robot.random_configuration(rng, base_x=(-2.0, 2.0), base_y=(-2.0, 2.0))
        if costmap.is_free(q[0], q[1]):
            out.append(robot.fk(q))
    return np.stack(out)


def test_many_threads_calling_solve_and_solve_many_agree_with_serial_calls(amigo, room) -> None:
    targets = targets_in(amigo, room, 40, seed=1)
    serial = [basepose.solve(amigo, t, costmap=room).q for t in targets]
    results: dict[tuple[str, int], list[np.ndarray]] = {}
    errors: list[BaseException] = []

    def single(worker: int) -> None:
        try:
            results[("solve", worker)] = [basepose.solve(amigo, t, costmap=room).q for t in targets]
        except BaseException as error:  # pragma: no cover - reported below
            errors.append(error)

    def batch(worker: int) -> None:
        try:
            results[("solve_many", worker)] = list(
                basepose.solve_many(amigo, targets, costmap=room, threads=2).q
            )
        except BaseException as error:  # pragma: no cover - reported below
            errors.append(error)

    threads = [threading.Thread(target=single, args=(i,)) for i in range(6)]
    threads += [threading.Thread(target=batch, args=(i,)) for i in range(3)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not errors, errors
    assert len(results) == 9
    for qs in results.values():
        for q, reference in zip(qs, serial, strict=True):
            np.testing.assert_array_equal(q, reference)


def test_a_far_target_is_reached_and_one_out_of_reach_ends_at_once(amigo) -> None:
    target = np.eye(4)
    target[:3, 3] = [50.0, -20.0, 0.8]  # 54 m away: the base drives, the arm cannot help
    solution = basepose.solve(amigo, target, options=basepose.SolverOptions(max_iterations=300))
    assert solution.converged  # reachable after all: the base is unbounded
    high = target.copy()
    high[2, 3] = 3.0  # 3 m up is beyond AMIGO's reach anywhere
    solution = basepose.solve(amigo, high, options=basepose.SolverOptions(max_iterations=300))
    assert not solution.converged and solution.status == "out_of_reach" and solution.iterations == 0
    assert np.all(np.isfinite(solution.q)) and np.isfinite(solution.position_error)


def test_a_target_at_a_singularity_gives_finite_results(amigo) -> None:
    # The arm stretched straight: every joint of the arm at zero is a kinematic singularity.
    q = amigo.mid_configuration()
    q[4:] = 0.0
    q[7] = 0.0  # elbow straight
    target = amigo.fk(q)
    solution = basepose.solve(amigo, target, q)  # starting exactly there: |e| = 0 at once
    assert solution.converged and solution.iterations == 0
    moved = target.copy()
    moved[:3, 3] += [0.3, 0.0, 0.0]  # straight out along the stretched arm
    solution = basepose.solve(amigo, moved, q, options=basepose.SolverOptions(record=True))
    assert np.all(np.isfinite(solution.trace["q"]))
    assert solution.converged


def test_a_start_at_the_joint_limits_and_beyond_them(amigo) -> None:
    target = amigo.fk(amigo.random_configuration(3))
    at_lower = np.where(np.isfinite(amigo.lower), amigo.lower, 0.0)
    beyond = np.where(np.isfinite(amigo.upper), amigo.upper + 5.0, 0.0)
    for q0 in (at_lower, beyond):
        solution = basepose.solve(amigo, target, q0)
        assert solution.converged and amigo.within_limits(solution.q)


# The costmap is inflated by less than AMIGO's footprint on purpose: loading says so.
@pytest.mark.filterwarnings("ignore:the costmap is inflated by:basepose.BaseposeWarning")
def test_no_free_cell_near_the_object(amigo) -> None:
    grid = np.ones((60, 60), dtype=bool)
    grid[:5, :5] = False  # free only in a far corner
    costmap = basepose.Costmap.from_array(grid, 0.05, origin=(-1.5, -1.5)).inflate(0.05, 0.0)
    target = np.eye(4)
    target[:3, 3] = [0.8, 0.8, 0.8]
    with pytest.raises(basepose.NoFreePoseError, match="0.8"):
        basepose.solve(amigo, target, costmap=costmap)
    with pytest.raises(basepose.StartPoseError):
        basepose.solve(amigo, target, amigo.mid_configuration(), costmap=costmap)


def test_enormous_and_tiny_maps(amigo) -> None:
    huge = basepose.Costmap.from_array(np.zeros((2000, 2000), dtype=np.int8), 0.05, origin=(-50.0, -50.0))
    target = amigo.fk(amigo.random_configuration(4))
    assert basepose.solve(amigo, target, costmap=huge.inflate(amigo, 0.05)).converged
    tiny = basepose.Costmap.from_array(np.zeros((1, 1), dtype=np.int8), 0.01)
    assert tiny.is_free(0.005, 0.005)  # one cell from the outside, which is an obstacle
    tiny = tiny.inflate(amigo, 0.05)
    assert not tiny.is_free(0.005, 0.005)  # no room for AMIGO's base
    with pytest.raises(basepose.NoFreePoseError):
        basepose.solve(amigo, target, costmap=tiny)


def long_chain_urdf(links: int) -> str:
    parts = ['<robot name="snake">', '<link name="l0"/>']
    for i in range(1, links + 1):
        axis = ["0 0 1", "0 1 0", "1 0 0"][i % 3]
        parts.append(f'<link name="l{i}"/>')
        parts.append(
            f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="0.05 0 0"/><axis xyz="{axis}"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        )
    parts.append("</robot>")
    return "".join(parts)


def test_a_very_long_chain(amigo) -> None:
    robot = basepose.Robot.from_urdf(long_chain_urdf(200), "l200")
    assert robot.dof == 203
    target = robot.fk(robot.random_configuration(np.random.default_rng(2)) * 0.3)
    solution = basepose.solve(robot, target)
    assert solution.converged
    jacobian = robot.jacobian(solution.q)
    assert jacobian.shape == (6, 203) and np.all(np.isfinite(jacobian))


def random_layout(array: np.ndarray, rng: np.random.Generator) -> object:
    """``array`` in one of the memory layouts of ``helpers.layouts``, drawn at random."""
    variants = list(layouts(array).values())
    return variants[int(rng.integers(0, len(variants)))]


def test_random_garbage_into_solve_raises_basepose_errors_or_solves(amigo) -> None:
    rng = np.random.default_rng(99)
    bad_values = [np.nan, np.inf, -np.inf, 1e308, -1e308, 0.0]
    solved = refused = 0
    for case in range(CASES):
        target = np.eye(4)
        target[:3, :3] = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        target[:3, 3] = rng.normal(scale=10 ** rng.integers(0, 5), size=3)
        q0 = rng.normal(scale=10 ** rng.integers(0, 4), size=amigo.dof)
        options = {"max_iterations": int(rng.integers(1, 60))}
        kwargs: dict[str, object] = {}
        if case % 7 == 0:
            target[rng.integers(0, 3), rng.integers(0, 4)] = rng.choice(bad_values)
        if case % 11 == 0:
            q0[rng.integers(0, amigo.dof)] = rng.choice(bad_values)
        if case % 13 == 0:
            options["task_gain"] = float(rng.choice([-1.0, 0.0, 1e-9, 1e9, np.nan]))
        if case % 5 == 0:
            kwargs["free"] = list(
                rng.choice(["x", "y", "z", "roll", "pitch", "yaw"], size=rng.integers(1, 4), replace=False)
            )
        try:
            solution = basepose.solve(
                amigo,
                random_layout(target, rng),
                random_layout(q0, rng),
                options=basepose.SolverOptions(**options),
                **kwargs,
            )
        except basepose.InternalError:
            raise
        except basepose.BaseposeError:
            refused += 1
            continue
        solved += 1
        assert solution.iterations <= options["max_iterations"]
        assert np.all(np.isfinite(solution.q))
        assert np.isfinite(solution.position_error) and np.isfinite(solution.rotation_error)
        if solution.converged:
            assert pose_error(amigo, solution.q, target) < 1e-5 or kwargs.get("free")
    # The garbage is mostly well-formed: most cases reach the solver, and some are refused.
    assert solved > CASES // 2 and refused > 0, (solved, refused)
