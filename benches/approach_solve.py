"""The straight approach (``solve(..., approach=...)``) on the random tables of
``benches/collision_solve.py``: how often it converges, what it costs against the plain
collision-aware solve, and how often the plain answer's straight approach is blocked.

    .venv/bin/python benches/approach_solve.py [--tasks 50] [--robot pr2] [--kind table]

After ``make build``, with the published robots in ``$BASEPOSE_SHARED`` or ``../shared``. The
tasks are ``collision_solve.make_tasks``'s (a random table or bookcase, its floor footprint as the
costmap, a 6-D target that a collision-free configuration reaches, the circle-sampled start),
seeded. Per task:

- the plain collision-aware solve (``costmap=``, ``scene=``) and
  ``basepose.approach_path`` from its answer with its base held, with and without the scene:
  whether the plain answer can be approached straight, and whether collisions are what block it;
- the solve with ``approach=APPROACH`` from the same start;
- every row of each converged approach path checked independently: the tip by pinocchio's FK
  on the segment within 1e-4 m and the target's orientation within 1e-3 rad, and no collision by
  coal on the exact meshes (as ``collision_solve.py`` checks an answer);
- whether the pre-grasp tip position itself lies inside an obstacle (then no approach exists).

The costs compared are the joint-limit cost H of both answers, over the tasks where both
converge; times are ``time.perf_counter_ns`` around each call, single-threaded.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import basepose

sys.path.insert(0, str(Path(__file__).resolve().parent))
import collision_solve as bench  # noqa: E402

APPROACH = (-0.10, 0.0, 0.0)
POSITION_TOLERANCE = 1e-4
ROTATION_TOLERANCE = 1e-3


def _on_segment(check: bench.CoalCheck, row: np.ndarray, target: np.ndarray) -> bool:
    """The tip of ``row`` by pinocchio on the segment from the pre-grasp pose to ``target``, in
    the target's orientation."""
    pin = bench.pin
    pin.framesForwardKinematics(check.model, check.data, check.pinocchio_q(row))
    tip = check.data.oMf[check.tip].homogeneous
    start = target[:3, 3]
    offset = target[:3, :3] @ np.array(APPROACH)
    s = float(np.clip((tip[:3, 3] - start) @ offset / (offset @ offset), 0.0, 1.0))
    off = float(np.linalg.norm(tip[:3, 3] - (start + s * offset)))
    angle = float(np.linalg.norm(pin.log3(target[:3, :3] @ tip[:3, :3].T)))
    return off <= POSITION_TOLERANCE and angle <= ROTATION_TOLERANCE


def _pre_grasp_inside(task: bench.Task) -> bool:
    pre = (task.target @ bench.pose(*APPROACH))[:3, 3]
    for _, size, placement in task.boxes:
        local = np.linalg.solve(placement, np.append(pre, 1.0))[:3]
        if np.all(np.abs(local) <= size / 2):
            return True
    return False


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, default=50)
    parser.add_argument("--robot", default="pr2", choices=list(bench.ROBOTS))
    parser.add_argument("--kind", default="table", choices=list(bench.SCENES))
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    robot = bench.load_robot(args.robot)
    check = bench.CoalCheck(robot, args.robot)
    tasks = bench.make_tasks(robot, check, args.kind, args.tasks, args.seed)
    plain_ok = plain_blocked = plain_kinematic = approach_ok = pre_inside = 0
    bad_rows = bad_paths = 0
    plain_times, approach_times, costs = [], [], []
    statuses: dict[str, int] = {}
    for task in tasks:
        check.set_scene(task.boxes)
        pre_inside += _pre_grasp_inside(task)
        kwargs = {"costmap": task.costmap, "scene": task.scene}
        t0 = time.perf_counter_ns()
        plain = basepose.solve(robot, task.target, task.start, **kwargs)  # type: ignore[arg-type]
        plain_times.append((time.perf_counter_ns() - t0) * 1e-9)
        if plain.converged:
            plain_ok += 1
            path = basepose.approach_path(robot, plain.q, task.target, APPROACH, scene=task.scene)
            plain_blocked += path is None
            # Blocked without the scene too: the arm cannot move straight from there at all.
            plain_kinematic += basepose.approach_path(robot, plain.q, task.target, APPROACH) is None
        t0 = time.perf_counter_ns()
        solution = basepose.solve(robot, task.target, task.start, **kwargs, approach=APPROACH)  # type: ignore[arg-type]
        approach_times.append((time.perf_counter_ns() - t0) * 1e-9)
        statuses[solution.status] = statuses.get(solution.status, 0) + 1
        if solution.converged:
            approach_ok += 1
            rows = solution.approach_path
            assert rows is not None
            wrong = [
                k
                for k, row in enumerate(rows)
                if check.collision(row) or not _on_segment(check, row, task.target)
            ]
            bad_rows += len(wrong)
            bad_paths += bool(wrong)
            if plain.converged:
                costs.append((plain.joint_limit_cost, solution.joint_limit_cost))
    n = len(tasks)
    print(f"{args.robot}, {n} random {args.kind} tasks (seed {args.seed}), approach {APPROACH} m:")
    print(f"  plain collision-aware solve converged: {plain_ok}/{n}")
    print(
        f"  plain answers whose straight approach (base held) is blocked: {plain_blocked}/{plain_ok} "
        f"({100 * plain_blocked / max(plain_ok, 1):.0f}%)"
    )
    print(
        f"  of those, blocked without the scene too (joint limits or jumps, not collisions): {plain_kinematic}"
    )
    print(
        f"  approach solve converged: {approach_ok}/{n} ({100 * approach_ok / n:.0f}%); statuses {statuses}"
    )
    print(f"  pre-grasp tip inside an obstacle (no approach exists): {pre_inside}/{n}")
    print(
        f"  converged paths failing the independent check (pinocchio + coal): {bad_paths} ({bad_rows} rows)"
    )
    if costs:
        c = np.array(costs)
        print(
            f"  joint-limit cost H where both converged ({len(c)}): plain median {np.median(c[:, 0]):.3f}, "
            f"approach median {np.median(c[:, 1]):.3f}, ratio of medians {np.median(c[:, 1]) / np.median(c[:, 0]):.2f}"
        )
    pt, at = np.array(plain_times), np.array(approach_times)
    print(
        f"  time per task: plain median {1e3 * np.median(pt):.2f} ms (max {1e3 * pt.max():.1f}), "
        f"approach median {1e3 * np.median(at):.2f} ms (max {1e3 * at.max():.1f})"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
