"""The collision-aware solve's ``converged`` against coal on the exact meshes, on the published PR2.

PR2 with its meshes and SRDF (the right arm tucked), random tables and random bookcases, targets
from random whole-body configurations that are collision-free for basepose and for coal (the tasks
of ``benches/collision_solve.py``), every solve from the circle-sampled initial pose. Every
``converged`` answer must pass the independent check: the tip within 1e-5 of the target by
pinocchio's FK, the joints within the URDF's limits, the base free on the costmap, and no
collision by coal (every link at least the collision margin from every obstacle, no two checked
links intersecting); and most answers must converge. On some of the tasks the solve without a
scene must be the same with ``scene=None`` as without the keyword, field by field, and some of
its answers must collide for coal (the check finds what it is there to find).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("coal")

from helpers import solution_fields  # noqa: E402

import basepose  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benches"))

#: Tasks per scene kind (tables, bookcases).
TASKS = 500
#: The lowest share of tasks whose answer converges (and passes the check), per scene kind;
#: measured: tables 99.8% (499 of 500), bookcases 99.8% (499 of 500), at the 99% target.
CONVERGED_FLOOR = {"table": 0.99, "shelf": 0.99}
#: Tasks per kind on which ``scene=None`` is compared with no ``scene`` keyword.
NO_SCENE_TASKS = 50


@pytest.fixture(scope="module")
def bench(shared_dir: Path):  # type: ignore[no-untyped-def]
    """benches/collision_solve.py, its data folder being the tests' (both read
    ``$BASEPOSE_SHARED`` or ``../shared``)."""
    import collision_solve

    assert collision_solve.SHARED == shared_dir
    return collision_solve


@pytest.fixture(scope="module")
def pr2(bench):  # type: ignore[no-untyped-def]
    robot = bench.load_robot("pr2")
    return robot, bench.CoalCheck(robot, "pr2")


@pytest.mark.parametrize("kind", ["table", "shelf"])
def test_every_converged_answer_is_collision_free_by_coal(bench, pr2, kind: str) -> None:  # type: ignore[no-untyped-def]
    robot, check = pr2
    began = time.perf_counter()
    tasks = bench.make_tasks(robot, check, kind, TASKS, seed=31 if kind == "table" else 32)
    converged = 0
    false_converged = []
    for k, task in enumerate(tasks):
        solution = basepose.solve(robot, task.target, task.start, costmap=task.costmap, scene=task.scene)
        if not solution.converged:
            continue
        converged += 1
        check.set_scene(task.boxes)
        verdict = check.verify(solution.q, task.target, task.costmap)
        if not verdict.ok:
            false_converged.append((k, verdict, solution.q.tolist()))
    assert not false_converged, f"converged answers failing the independent check: {false_converged[:3]}"
    rate = converged / len(tasks)
    print(
        f"\nPR2 {kind}: {converged}/{len(tasks)} converged, all verified, {time.perf_counter() - began:.1f} s"
    )
    floor = CONVERGED_FLOOR[kind]
    assert rate >= floor, f"{kind}: {100 * rate:.1f}% converged, below {100 * floor:.1f}%"


@pytest.mark.parametrize("kind", ["table", "shelf"])
def test_scene_none_is_the_solve_without_a_scene(bench, pr2, kind: str) -> None:  # type: ignore[no-untyped-def]
    robot, check = pr2
    tasks = bench.make_tasks(robot, check, kind, NO_SCENE_TASKS, seed=41 if kind == "table" else 42)
    colliding = coal_colliding = 0
    for task in tasks:
        without = basepose.solve(robot, task.target, task.start, costmap=task.costmap)
        with_none = basepose.solve(robot, task.target, task.start, costmap=task.costmap, scene=None)
        assert solution_fields(with_none) == solution_fields(without)
        assert without.min_distance is None and without.collision_queries == 0
        if without.converged and bench.basepose_collides(robot, without.q, task.scene, bench.MARGIN):
            colliding += 1
            check.set_scene(task.boxes)
            verdict = check.verify(without.q, task.target, task.costmap)
            assert verdict.pose and verdict.limits and verdict.base
            coal_colliding += not verdict.collision_free
    # These are tasks where ignoring the scene matters, and the independent check sees it: some
    # answers of the solve without the scene collide, for basepose and for coal.
    assert colliding > 0 and coal_colliding > 0
