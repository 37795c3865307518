"""The same inputs give the same bits: whatever was solved before in the process, on whichever
thread, and after a round trip through pickle or a scene file.

These run on AMIGO and PR2 with their published meshes, whose links are convex hulls: the hulls'
support functions are where state could hide (a climb that starts where the last one ended), and a
face that faces GJK's direction has several support points, so which one is returned shows in the
bits (AMIGO's solve_many on 2 threads differed from its lone solves in 10 of 24 rows so).
"""

from __future__ import annotations

import pickle
import threading
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import basepose

# PR2's published SRDF names four links its URDF does not have, and AMIGO's off-chain arm hangs
# into its base covers; loading says so.
pytestmark = pytest.mark.filterwarnings("ignore::basepose.BaseposeWarning")

ROBOTS = {
    "amigo": ("amigo.urdf", "amigo/grippoint_left", None),
    "pr2": ("pr2.urdf", "l_gripper_tool_frame", "pr2.srdf"),
}


def fields(solution: basepose.Solution) -> tuple:
    return (
        solution.q.tobytes(),
        solution.status,
        solution.iterations,
        solution.restarts,
        solution.min_distance,
        solution.closest_pair,
        solution.collision_queries,
    )


def load(published: Callable[..., basepose.Robot], robots_dir: Path, name: str) -> basepose.Robot:
    urdf, tip, srdf = ROBOTS[name]
    return published(urdf, tip, srdf=None if srdf is None else robots_dir / "srdf" / srdf)


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(
    request: pytest.FixtureRequest, published: Callable[..., basepose.Robot], robots_dir: Path
) -> basepose.Robot:
    return load(published, robots_dir, request.param)


def shelf() -> basepose.Scene:
    scene = basepose.Scene()
    for name, size, xyz in [
        ("table", (0.8, 1.2, 0.04), (0.95, 0.0, 0.72)),
        ("board", (0.4, 1.0, 0.02), (1.1, 0.0, 1.05)),
        ("side", (0.4, 0.02, 0.6), (1.1, 0.5, 1.0)),
    ]:
        pose = np.eye(4)
        pose[:3, 3] = xyz
        scene.add_box(name, size, pose)
    return scene


def targets(robot: basepose.Robot, count: int, seed: int) -> np.ndarray:
    """Grasps from above just over the table and under the board, where the hulls of the
    gripper and forearm meet the boxes' faces, half of them random poses of the tip."""
    rng = np.random.default_rng(seed)
    down = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # tip x along -z
    goals = []
    for k in range(count):
        if k % 2:
            goals.append(robot.fk(robot.random_configuration(rng)))
            continue
        goal = np.eye(4)
        goal[:3, :3] = down
        goal[:3, 3] = [rng.uniform(0.7, 1.0), rng.uniform(-0.4, 0.4), rng.uniform(0.78, 0.9)]
        goals.append(goal)
    return np.stack(goals)


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_a_solve_does_not_depend_on_what_was_solved_before(
    published: Callable[..., basepose.Robot], robots_dir: Path, name: str
) -> None:
    scene = shelf()
    fresh = load(published, robots_dir, name)
    goals = targets(fresh, 12, seed=5)
    first = [fields(basepose.solve(fresh, goal, scene=scene)) for goal in goals]
    # The same robot again, after every other solve, and in the other order.
    again = [fields(basepose.solve(fresh, goal, scene=scene)) for goal in goals[::-1]][::-1]
    assert again == first
    assert sum(f[4] is not None and f[4] < 0.05 for f in first) >= 3, "the solves meet the scene"


def test_solve_many_on_threads_equals_solve_row_by_row(robot: basepose.Robot) -> None:
    scene = shelf()
    # FK of 24 random configurations: on AMIGO, 10 rows of 2 threads differed from lone solves
    # while the hulls' climbs started where the last one ended.
    rng = np.random.default_rng(1)
    goals = np.stack([robot.fk(robot.random_configuration(rng)) for _ in range(24)])
    lone = [fields(basepose.solve(robot, goal, scene=scene)) for goal in goals]
    for threads in (1, 2):
        batch = basepose.solve_many(robot, goals, scene=scene, threads=threads)
        assert [fields(batch[i]) for i in range(len(goals))] == lone, threads


def test_solves_on_two_python_threads_equal_the_lone_solves(robot: basepose.Robot) -> None:
    scene = shelf()
    goals = targets(robot, 16, seed=7)
    lone = [fields(basepose.solve(robot, goal, scene=scene)) for goal in goals]
    results: dict[int, tuple] = {}

    def work(indices: range) -> None:
        for i in indices:
            results[i] = fields(basepose.solve(robot, goals[i], scene=scene))

    workers = [threading.Thread(target=work, args=(range(k, len(goals), 2),)) for k in (0, 1)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()
    assert [results[i] for i in range(len(goals))] == lone


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    x, y, z, w = (q := rng.normal(size=4)) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_a_scene_round_trips_to_the_bit(tmp_path: Path, robot: basepose.Robot) -> None:
    """Pickle, to_yaml and to_file give back the same poses, bit for bit, and so the same answers
    (a normalised quaternion normalised again moved its last bits in 18 of 40 poses)."""
    rng = np.random.default_rng(8)
    scene = shelf()
    for i in range(40):
        pose = np.eye(4)
        pose[:3, :3] = random_rotation(rng)
        pose[:3, 3] = [rng.uniform(0.5, 1.5), rng.uniform(-1.0, 1.0), rng.uniform(0.0, 1.5)]
        scene.add_box(f"crate{i}", rng.uniform(0.02, 0.1, size=3), pose)
    scene.to_file(tmp_path / "scene.yaml")
    copies = {
        "pickle": pickle.loads(pickle.dumps(scene)),
        "to_yaml": basepose.Scene.from_yaml(scene.to_yaml()),
        "to_file": basepose.Scene.from_file(tmp_path / "scene.yaml"),
    }
    given = [shape.pose.tobytes() for shape in scene.shapes()]
    goals = targets(robot, 6, seed=9)
    answers = [fields(basepose.solve(robot, goal, scene=scene)) for goal in goals]
    for how, copy in copies.items():
        assert [shape.pose.tobytes() for shape in copy.shapes()] == given, how
        assert [fields(basepose.solve(robot, goal, scene=copy)) for goal in goals] == answers, how


def test_a_pickled_robot_carries_its_meshes_hulls(tmp_path: Path, robots_dir: Path) -> None:
    """Unpickled elsewhere or later, a robot has the geometry it was pickled with: its meshes'
    hulls travel in the pickle, and the files are not read again (here they are gone)."""
    import shutil

    packages = tmp_path / "packages"
    shutil.copytree(robots_dir / "packages" / "pr2_description", packages / "pr2_description")
    srdf = robots_dir / "srdf" / "pr2.srdf"
    robot = basepose.Robot.from_urdf(
        robots_dir / "pr2.urdf", "l_gripper_tool_frame", package_dirs=[packages], srdf=srdf
    )
    data = pickle.dumps(robot)
    shutil.rmtree(packages)
    copy = pickle.loads(data)
    scene = shelf()
    rng = np.random.default_rng(10)
    for _ in range(20):
        q = robot.random_configuration(rng)
        assert copy.min_distance(q, scene).distance == robot.min_distance(q, scene).distance
    goals = targets(robot, 6, seed=11)
    assert [fields(basepose.solve(copy, g, scene=scene)) for g in goals] == [
        fields(basepose.solve(robot, g, scene=scene)) for g in goals
    ]
    # Pickled again, the copy still carries them.
    again = pickle.loads(pickle.dumps(copy))
    assert again.min_distance(q, scene).distance == robot.min_distance(q, scene).distance
    # A tampered hull is refused by name, not built.
    restore, (state,) = robot.__reduce__()
    uri, source, scale, vertices, triangles = state[11][0]
    for bad in [(uri, source, scale, vertices[:-1], triangles), (uri, source, scale, vertices, b"\xff" * 12)]:
        with pytest.raises(basepose.InputError, match=Path(uri).name):
            restore((*state[:11], [bad]))
