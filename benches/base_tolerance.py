"""Room for the base's navigation error on random PR2 table tasks: how often the solve with a base
tolerance converges, what it costs against the plain collision-aware solve, and how often a plain
answer fails when the base is parked a little off.

    .venv/bin/python benches/base_tolerance.py [--tasks 50] [--tolerance 0.03 0.03 0.05] [--poses 20]

After ``make build``. The tasks are those of ``benches/collision_solve.py`` (the published PR2
with its meshes and SRDF, a random table, the scene's footprint as the costmap inflated by the
base footprint + 5 cm, a target with a known collision-free whole-body answer, the start at the
circle-sampled initial pose), from ``$BASEPOSE_SHARED`` or ``../shared``.

Per task: ``basepose.solve(robot, target, start, costmap=..., scene=...)`` (plain) and the same
with ``base_tolerance=(dx, dy, dtheta)``; times are ``time.perf_counter`` around each call,
single-threaded. Each converged answer (plain and tolerant) is then parked at ``--poses`` random
base poses drawn uniformly in the box ``x +- dx``, ``y +- dy`` (map frame), ``theta +- dtheta``
around its base pose, and at each an independent arm-only IK (``arm_ik``: damped least squares
on pinocchio's Jacobian, the base fixed, from the answer's arm) solves the target; a pose passes
when that IK reaches the target within 1e-5 by pinocchio's FK, within the URDF's limits, with the
base free on the costmap and no collision by coal on the meshes (the IK knows no obstacles, so
the collision test is conservative, for both kinds of answer alike); a pose the IK fails is
solved again by basepose's arm-only solve (``basepose.check_base_tolerance`` with a zero box,
collision-aware), whose answer must pass the same independent check. An answer "holds" when at
least ``--hold`` of its poses pass (18 of 20 by default); both counts are printed.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parent))

import collision_solve  # noqa: E402

import basepose  # noqa: E402


def arm_ik(check: Any, q: np.ndarray, target: np.ndarray, iterations: int = 300) -> np.ndarray:
    """An arm-only IK independent of basepose: damped least squares on pinocchio's frame Jacobian
    (LOCAL, through Jlog6) over the chain's joints of ``check`` (a ``collision_solve.CoalCheck``),
    the base fixed at ``q[:3]``, clamped to the URDF's limits (a joint at a limit that a step
    pushes beyond it is left out of that step), from ``q``."""
    model, data = check.model, check.data
    goal = pin.SE3(target)
    columns = [model.joints[model.getJointId(name)].idx_v for name in check.robot.joint_names[3:]]
    limits = {k: (lo, hi) for k, lo, hi in check.limited}
    q = q.copy()
    for _ in range(iterations):
        pq = check.pinocchio_q(q)
        pin.framesForwardKinematics(model, data, pq)
        here_to_goal = data.oMf[check.tip].actInv(goal)
        error = pin.log6(here_to_goal).vector
        if np.linalg.norm(error) < 1e-9:
            break
        jacobian = pin.computeFrameJacobian(model, data, pq, check.tip, pin.LOCAL)[:, columns]
        jacobian = pin.Jlog6(here_to_goal.inverse()) @ jacobian
        damping = 1e-6 if np.linalg.norm(error) > 1e-3 else 1e-12
        # A joint at a limit that the step pushes beyond it is left out and the step recomputed
        # (clamping alone would cut its share and leave the step short).
        locked = np.zeros(len(columns), dtype=bool)
        for _ in range(len(columns)):
            free = np.where(locked[None, :], 0.0, jacobian)
            step = free.T @ np.linalg.solve(free @ free.T + damping * np.eye(6), error)
            pushed = np.array(
                [
                    k + 3 in limits
                    and (
                        (q[k + 3] <= limits[k + 3][0] and step[k] < 0)
                        or (q[k + 3] >= limits[k + 3][1] and step[k] > 0)
                    )
                    for k in range(len(columns))
                ]
            )
            if not np.any(pushed & ~locked):
                break
            locked |= pushed
        q[3:] += np.clip(step, -0.3, 0.3)
        for k, (lo, hi) in limits.items():
            q[k] = min(max(q[k], lo), hi)
    return q


def poses_passed(
    check: Any, task: Any, q: np.ndarray, tolerance: np.ndarray, count: int, rng: np.random.Generator
) -> tuple[int, int]:
    """How many of ``count`` random base poses in the box around ``q``'s base pass (see the
    module docs): by the independent IK alone, and by it or by basepose's arm-only solve at that
    pose (``check_base_tolerance`` with a zero box) whose answer passes the same independent
    check. ``check``'s scene must be ``task``'s."""
    alone = either = 0
    for _ in range(count):
        start = q.copy()
        start[:3] += rng.uniform(-1.0, 1.0, 3) * tolerance
        reached = arm_ik(check, start, task.target)
        if check.verify(reached, task.target, task.costmap).ok:
            alone += 1
            either += 1
            continue
        _, answers, status = basepose.check_base_tolerance(
            check.robot, start, task.target, (0.0, 0.0, 0.0), costmap=task.costmap, scene=task.scene
        )
        if status[0] == "converged" and check.verify(answers[0], task.target, task.costmap).ok:
            either += 1
    return alone, either


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, default=50)
    parser.add_argument("--tolerance", type=float, nargs=3, default=(0.03, 0.03, 0.05))
    parser.add_argument("--poses", type=int, default=20)
    parser.add_argument("--hold", type=int, default=18)
    parser.add_argument("--seed", type=int, default=41)
    args = parser.parse_args(argv)
    tolerance = np.array(args.tolerance)
    robot = collision_solve.load_robot("pr2")
    check = collision_solve.CoalCheck(robot, "pr2")
    tasks = collision_solve.make_tasks(robot, check, "table", args.tasks, seed=args.seed)
    rng = np.random.default_rng(args.seed)
    rows = []
    for task in tasks:
        began = time.perf_counter()
        plain = basepose.solve(robot, task.target, task.start, costmap=task.costmap, scene=task.scene)
        middle = time.perf_counter()
        tolerant = basepose.solve(
            robot,
            task.target,
            task.start,
            costmap=task.costmap,
            scene=task.scene,
            base_tolerance=args.tolerance,
        )
        end = time.perf_counter()
        check.set_scene(task.boxes)
        held = [
            poses_passed(check, task, s.q, tolerance, args.poses, rng) if s.converged else (-1, -1)
            for s in (plain, tolerant)
        ]
        rows.append((plain, tolerant, middle - began, end - middle, held))
    n = len(rows)
    plain_ok = [r for r in rows if r[0].converged]
    tolerant_ok = [r for r in rows if r[1].converged]
    print(f"PR2, {n} random table tasks, base tolerance {tuple(args.tolerance)} (m, m, rad)")
    print(f"  plain collision-aware solve converged: {len(plain_ok)}/{n}")
    print(f"  solve with the base tolerance converged: {len(tolerant_ok)}/{n}")
    statuses: dict[str, int] = {}
    for r in rows:
        if not r[1].converged:
            statuses[r[1].status] = statuses.get(r[1].status, 0) + 1
    if statuses:
        print(f"    not converged: {statuses}")
    for name, column in (("plain", 2), ("tolerant", 3)):
        times = np.array([r[column] for r in rows]) * 1e3
        iterations = np.array([(r[0] if column == 2 else r[1]).iterations for r in rows])
        print(
            f"  {name:9s} time median {np.median(times):7.2f} ms, mean {times.mean():7.2f} ms, "
            f"max {times.max():8.1f} ms; iterations median {np.median(iterations):.0f}, mean {iterations.mean():.0f}"
        )
    ratio = np.array([r[3] / max(r[2], 1e-9) for r in rows])
    print(f"  time ratio tolerant / plain: median {np.median(ratio):.1f}x")
    for name, index, ok in (("plain", 0, plain_ok), ("tolerant", 1, tolerant_ok)):
        for how, part in (("independent IK", 0), ("IK or basepose's arm-only solve", 1)):
            held = np.array([r[4][index][part] for r in ok])
            fail = int(np.sum(held < args.hold))
            print(
                f"  {name:9s} answers failing under {args.poses} random poses in the box ({how}; fewer "
                f"than {args.hold} pass): {fail}/{len(ok)} ({100 * fail / max(len(ok), 1):.0f}%); "
                f"poses passed {int(held.sum())}/{args.poses * len(held)}, min {held.min() if len(held) else 0}"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
