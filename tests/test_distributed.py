"""basepose.distributed.solve_many on a local Ray cluster of 2 CPUs: the same results as the local
solve_many, bit for bit and in order, also when a worker process is killed while it holds a chunk.
"""

from __future__ import annotations

import logging
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import ray
from helpers import assert_same_batch, random_reachable_targets, random_table

import basepose
import basepose.distributed


@pytest.fixture(scope="module")
def cluster() -> object:
    """A local Ray instance with 2 CPUs (so 2 worker processes), shut down after the module."""
    if ray.is_initialized():
        ray.shutdown()
    context = ray.init(address="local", num_cpus=2, include_dashboard=False, logging_level=logging.WARNING)
    yield context
    ray.shutdown()


@pytest.fixture(scope="module")
def targets(amigo: basepose.Robot) -> np.ndarray:
    return np.stack(random_reachable_targets(amigo, 500, seed=11))


def room_targets() -> np.ndarray:
    """Grasps at 0.8 m over the free floor of the room map, each with a free start around it."""
    xy = [(x, y) for x in (-3.0, -2.0, -1.0, 0.0, 1.0) for y in (-2.0, -1.0, 0.0, 1.0, 2.0)]
    targets = np.tile(np.eye(4), (len(xy), 1, 1))
    targets[:, :2, 3] = xy
    targets[:, 2, 3] = 0.8
    return targets


def test_equals_the_local_solve_many_in_order(cluster, amigo: basepose.Robot, targets: np.ndarray) -> None:  # type: ignore[no-untyped-def]
    local = basepose.solve_many(amigo, targets, free="yaw")
    spread = basepose.distributed.solve_many(
        amigo, targets, free="yaw", chunk_size=64
    )  # 8 chunks, the last short
    assert len(spread) == len(targets) == 500
    assert_same_batch(spread, local)
    assert 0.9 < local.converged.mean()


def test_an_approach_reaches_every_chunk(cluster, amigo: basepose.Robot, targets: np.ndarray) -> None:  # type: ignore[no-untyped-def]
    some = targets[:24]
    local = basepose.solve_many(amigo, some, approach=(-0.1, 0.0, 0.0))
    spread = basepose.distributed.solve_many(amigo, some, approach=(-0.1, 0.0, 0.0), chunk_size=5)
    assert_same_batch(spread, local)
    assert sum(p is not None for p in spread.approach_path) == int(local.converged.sum()) > 12
    with pytest.raises(basepose.InputError, match="at most 1 m"):
        basepose.distributed.solve_many(amigo, some, approach=(0.0, 2.0, 0.0))


def test_tasks_of_two_cpus_solve_on_two_threads_the_same(
    cluster, amigo: basepose.Robot, targets: np.ndarray
) -> None:  # type: ignore[no-untyped-def]
    spread = basepose.distributed.solve_many(amigo, targets[:200], chunk_size=50, cpus_per_task=2)
    assert_same_batch(spread, basepose.solve_many(amigo, targets[:200]))


def test_a_worker_unpickles_the_shared_objects_once_per_batch(cluster, amigo: basepose.Robot) -> None:  # type: ignore[no-untyped-def]
    ref = ray.put((amigo, {"free": "yaw"}))
    first = basepose.distributed._shared(ref)
    assert first[0].joint_names == amigo.joint_names and first[0] is not amigo  # unpickled
    assert basepose.distributed._shared(ref) is first  # kept: the next chunk of the batch reuses it
    for _ in range(basepose.distributed._CACHE_BATCHES):
        basepose.distributed._shared(ray.put((amigo, {})))
    assert basepose.distributed._shared(ref) is not first  # older batches are let go


def test_costmap_starts_and_options_reach_every_chunk(cluster, amigo: basepose.Robot) -> None:  # type: ignore[no-untyped-def]
    room = basepose.Costmap.from_ros_map(basepose.shipped_map("room")).inflate(amigo, 0.05)
    grasps = room_targets()
    options = basepose.SolverOptions.paper().replace(max_iterations=200)
    local = basepose.solve_many(amigo, grasps, costmap=room, options=options, free=["yaw"])
    spread = basepose.distributed.solve_many(
        amigo, grasps, costmap=room, options=options, free=["yaw"], chunk_size=7
    )
    assert local.costmap_queries.min() > 0
    assert_same_batch(spread, local)
    # Per-target starts are cut with their targets; one start is shared by every chunk.
    rng = np.random.default_rng(3)
    starts = np.stack([amigo.random_configuration(rng, base_x=(-3, -2.5), base_y=(1, 1.5)) for _ in grasps])
    assert_same_batch(
        basepose.distributed.solve_many(amigo, grasps, starts, chunk_size=6),
        basepose.solve_many(amigo, grasps, starts),
    )
    one = amigo.mid_configuration()
    assert_same_batch(
        basepose.distributed.solve_many(amigo, grasps, one, chunk_size=10),
        basepose.solve_many(amigo, grasps, one),
    )


def test_a_scene_batch_equals_the_local_one(
    cluster, scene_amigo: basepose.Robot, monkeypatch: pytest.MonkeyPatch
) -> None:  # type: ignore[no-untyped-def]
    scene = random_table(np.random.default_rng(2))
    goals = np.stack(random_reachable_targets(scene_amigo, 60, seed=12))
    puts: list[Any] = []
    real_put = ray.put

    def counting_put(value: Any, **kwargs: Any) -> Any:
        puts.append(value)
        return real_put(value, **kwargs)

    monkeypatch.setattr(ray, "put", counting_put)
    spread = basepose.distributed.solve_many(scene_amigo, goals, scene=scene, free="yaw", chunk_size=8)
    local = basepose.solve_many(scene_amigo, goals, scene=scene, free="yaw")
    solved = np.array([status != "target_in_obstacle" for status in local.status])  # the others: unsolved
    assert solved.sum() >= 50
    assert local.collision_queries[solved].min() > 0 and not np.isnan(local.min_distance[solved]).any()
    assert_same_batch(spread, local)
    assert len(puts) == 1  # the scene went to the object store once, for 8 chunks
    _, keywords = puts[0]
    assert keywords["scene"].to_yaml() == scene.to_yaml()


def test_a_scene_without_a_collision_model_is_refused_before_any_chunk_runs() -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left", collision=False)
    goals = np.stack(random_reachable_targets(robot, 10, seed=3))
    with pytest.raises(basepose.UrdfError, match='robot "amigo" has no collision model'):
        basepose.distributed.solve_many(robot, goals, scene=basepose.Scene())


def test_reachable_from_reaches_every_chunk(cluster, amigo: basepose.Robot) -> None:  # type: ignore[no-untyped-def]
    room = basepose.Costmap.from_ros_map(basepose.shipped_map("room")).inflate(amigo, 0.05)
    grasps = room_targets()[:10]
    here = (0.5, 0.0)
    local = basepose.solve_many(amigo, grasps, costmap=room, reachable_from=here, free="yaw")
    spread = basepose.distributed.solve_many(
        amigo, grasps, costmap=room, reachable_from=np.array(here), free="yaw", chunk_size=4
    )
    assert_same_batch(spread, local)
    field = basepose.TravelField(room, here)
    done = local.converged
    assert (
        done.any() and np.isfinite(field.distance(local.base_pose[done, 0], local.base_pose[done, 1])).all()
    )


def test_fixed_base_robot(cluster) -> None:  # type: ignore[no-untyped-def]
    arm = basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame", base="fixed")
    rng = np.random.default_rng(5)
    goals = np.stack([arm.fk(arm.random_configuration(rng)) for _ in range(30)])
    spread = basepose.distributed.solve_many(arm, goals, chunk_size=8)
    assert spread.base_pose is None
    assert_same_batch(spread, basepose.solve_many(arm, goals))


def test_shared_objects_are_put_once(
    cluster, amigo: basepose.Robot, targets: np.ndarray, monkeypatch: pytest.MonkeyPatch
) -> None:  # type: ignore[no-untyped-def]
    puts: list[Any] = []
    real_put = ray.put

    def counting_put(value: Any, **kwargs: Any) -> Any:
        puts.append(value)
        return real_put(value, **kwargs)

    monkeypatch.setattr(ray, "put", counting_put)
    room = basepose.Costmap.from_ros_map(basepose.shipped_map("room"))
    basepose.distributed.solve_many(amigo, targets[:100], chunk_size=10, options=basepose.SolverOptions())
    basepose.distributed.solve_many(amigo, room_targets(), costmap=room.inflate(amigo, 0.05), chunk_size=5)
    assert len(puts) == 2  # one per batch, not one per chunk (10 and 5 chunks)
    robot, keywords = puts[1]
    assert robot is amigo and keywords["costmap"].inflation_radius > 0


def test_progress_callback_counts_targets_per_chunk(
    cluster, amigo: basepose.Robot, targets: np.ndarray
) -> None:  # type: ignore[no-untyped-def]
    calls: list[tuple[int, int]] = []
    basepose.distributed.solve_many(
        amigo, targets[:100], chunk_size=30, progress=lambda done, total: calls.append((done, total))
    )
    assert [total for _, total in calls] == [100] * 4
    assert sorted(done for done, _ in calls) == [done for done, _ in calls]
    assert calls[-1] == (100, 100)
    assert {b - a for (a, _), (b, _) in zip([(0, 0), *calls], calls, strict=False)} <= {30, 10}


def test_progress_bar_prints_to_stderr(cluster, amigo: basepose.Robot, targets: np.ndarray, capsys) -> None:  # type: ignore[no-untyped-def]
    basepose.distributed.solve_many(amigo, targets[:40], chunk_size=20, progress=True)
    err = capsys.readouterr().err
    assert "20/40 solved" in err and "40/40 solved" in err


def test_a_raising_callback_stops_the_batch(cluster, amigo: basepose.Robot, targets: np.ndarray) -> None:  # type: ignore[no-untyped-def]
    def stop(done: int, total: int) -> None:
        raise RuntimeError(f"stopped at {done}/{total}")

    with pytest.raises(RuntimeError, match=r"stopped at \d+/200"):
        basepose.distributed.solve_many(amigo, targets[:200], chunk_size=20, progress=stop)


def test_a_bad_target_is_named_by_its_index_in_the_whole_batch(
    cluster, amigo: basepose.Robot, targets: np.ndarray
) -> None:  # type: ignore[no-untyped-def]
    bad = targets[:100].copy()
    bad[57, :3, :3] *= 2.0  # not a rotation
    with pytest.raises(basepose.InputError, match=r"^targets\[57\] is not a valid pose"):
        basepose.distributed.solve_many(amigo, bad, chunk_size=25)


def test_no_free_start_is_a_row_as_in_the_local_call(cluster, amigo: basepose.Robot) -> None:  # type: ignore[no-untyped-def]
    room = basepose.Costmap.from_ros_map(basepose.shipped_map("room")).inflate(amigo, 0.05)
    grasps = room_targets()
    grasps[13, :2, 3] = (40.0, 40.0)  # far outside the map
    local = basepose.solve_many(amigo, grasps, costmap=room)
    spread = basepose.distributed.solve_many(amigo, grasps, costmap=room, chunk_size=4)
    assert local.status[13] == spread.status[13] == "no_free_start"
    assert_same_batch(spread, local)


def test_empty_batch_needs_no_cluster(amigo: basepose.Robot) -> None:
    empty = basepose.distributed.solve_many(amigo, np.zeros((0, 4, 4)))
    assert len(empty) == 0 and empty.q.shape == (0, amigo.dof)


@pytest.mark.parametrize(
    ("keywords", "message"),
    [
        ({"chunk_size": 0}, "chunk_size must be an integer >= 1, got 0"),
        ({"chunk_size": True}, "chunk_size must be an integer >= 1, got True"),
        ({"chunk_size": 2.5}, "chunk_size must be an integer >= 1, got 2.5"),
        ({"cpus_per_task": 0}, "cpus_per_task must be an integer >= 1, got 0"),
        ({"max_retries": -1}, "max_retries must be an integer >= 0, got -1"),
        ({"address": 6379}, "address must be None or a Ray address"),
        ({"progress": "yes"}, "progress must be True, False, None or a callable"),
        ({"free": ["spin"]}, "spin"),
        ({"free_frame": "tool"}, "free_frame must be one of"),
        ({"options": {"tolerance": 1e-3}}, "options must be a basepose.SolverOptions"),
        ({"options": basepose.SolverOptions(weights=np.ones(3))}, "weights"),
        ({"costmap": "room.yaml"}, "costmap must be a basepose.Costmap or None"),
        ({"scene": "table.yaml"}, "scene must be a basepose.Scene or None"),
    ],
)
def test_bad_arguments_are_refused_before_any_chunk_runs(
    amigo: basepose.Robot, targets: np.ndarray, keywords: dict[str, object], message: str
) -> None:
    with pytest.raises(basepose.InputError, match=message.replace("[", r"\[")):
        basepose.distributed.solve_many(amigo, targets[:10], **keywords)  # type: ignore[arg-type]


def test_bad_robot_targets_and_starts(amigo: basepose.Robot, targets: np.ndarray) -> None:
    with pytest.raises(basepose.InputError, match="robot must be a basepose.Robot"):
        basepose.distributed.solve_many("amigo.urdf", targets[:3])  # type: ignore[arg-type]
    with pytest.raises(
        basepose.InputError, match=r"targets must be an \(N, 4, 4\) array of poses, got shape \(3, 4\)"
    ):
        basepose.distributed.solve_many(amigo, np.zeros((3, 4)))
    with pytest.raises(basepose.InputError, match="targets must be an"):
        basepose.distributed.solve_many(amigo, [["a"]])
    with pytest.raises(basepose.InputError, match=r"q0 must have shape \(11,\) or \(10, 11\), got \(9, 11\)"):
        basepose.distributed.solve_many(amigo, targets[:10], np.zeros((9, 11)))
    with pytest.raises(basepose.InputError, match="q0"):
        basepose.distributed.solve_many(amigo, targets[:10], np.zeros(7))


def test_without_ray_the_error_names_the_extra(
    amigo: basepose.Robot, targets: np.ndarray, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now raises ImportError
    with pytest.raises(ImportError, match=r"pip install 'basepose\[ray\]'"):
        basepose.distributed.solve_many(amigo, targets[:3])


def test_importing_basepose_does_not_import_ray() -> None:
    code = "import sys, basepose, basepose.distributed; assert 'ray' not in sys.modules, 'ray imported'"
    subprocess.run([sys.executable, "-c", code], check=True)


def _descendants(pid: int) -> list[int]:
    """Every process below ``pid`` (this test's own Ray processes), from /proc."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                parent = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(parent, []).append(int(entry.name))
    found, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            found.append(child)
            todo.append(child)
    return found


def _solving_workers() -> list[int]:
    """This test's Ray worker processes that are solving a chunk now (Ray titles them by task)."""
    pids = []
    for pid in _descendants(os.getpid()):
        try:
            title = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")[0]
        except OSError:
            continue
        if title == b"ray::_solve_chunk":
            pids.append(pid)
    return pids


def slow_targets(robot: basepose.Robot, count: int) -> np.ndarray:
    """Reachable grasps mixed with grasps from below (unreachable: each runs out its iterations)."""
    reachable = np.stack(random_reachable_targets(robot, count, seed=2))
    from_below = np.eye(4)
    from_below[:3, :3] = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]).T
    from_below[:3, 3] = (1.0, 0.0, 0.8)
    reachable[::2] = from_below
    return reachable


def test_a_worker_killed_while_it_holds_a_chunk_loses_nothing(cluster, amigo: basepose.Robot) -> None:  # type: ignore[no-untyped-def]
    options = basepose.SolverOptions(max_iterations=4000)  # about 4 ms per unreachable target
    goals = slow_targets(amigo, 1200)  # 4 chunks of about 1.2 s each on one core
    killed: list[int] = []

    def kill_one_worker(done: int, total: int) -> None:
        # After the first chunk, the other worker is inside its chunk and the next one has started.
        deadline = time.monotonic() + 20.0
        while not killed and time.monotonic() < deadline:
            workers = _solving_workers()
            if workers:
                os.kill(workers[0], signal.SIGKILL)
                killed.append(workers[0])
            else:
                time.sleep(0.01)

    spread = basepose.distributed.solve_many(
        amigo, goals, options=options, chunk_size=300, progress=kill_one_worker
    )
    assert len(killed) == 1, "no worker was found solving a chunk"
    assert killed[0] not in _solving_workers()
    local = basepose.solve_many(amigo, goals, options=options)
    assert 0.3 < local.converged.mean() < 0.7  # the from-below half fails, the rest converges
    assert_same_batch(spread, local)


def test_without_retries_the_killed_chunk_is_an_error(cluster, amigo: basepose.Robot) -> None:  # type: ignore[no-untyped-def]
    options = basepose.SolverOptions(max_iterations=4000)
    goals = slow_targets(amigo, 600)
    killed: list[int] = []

    def kill_one_worker(done: int, total: int) -> None:
        deadline = time.monotonic() + 20.0
        while not killed and time.monotonic() < deadline:
            workers = _solving_workers()
            if workers:
                os.kill(workers[0], signal.SIGKILL)
                killed.append(workers[0])
            else:
                time.sleep(0.01)

    with pytest.raises(ray.exceptions.RayError):
        basepose.distributed.solve_many(
            amigo, goals, options=options, chunk_size=150, max_retries=0, progress=kill_one_worker
        )
    assert len(killed) == 1
