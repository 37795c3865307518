"""What the calls that choose cost: ``solve_best`` over 8 candidates against 8 separate ``solve``
calls, its early exit, ``solve_shared_base`` for 2 and 4 targets against one ``solve``, and the
reachable region and travel field (computed once per costmap and kept). Where a call is compared
with another in its own turns, its time is scaled to the first turns' reference time, so that the
ratio is the one measured in its turns.

Run: ``.venv/bin/python benches/choices.py [--rounds N]`` (after ``make build``). The variants of
each row run in turns, ``--rounds`` times (default 30), so that drifts of the machine hit them
alike; it prints one markdown table of medians per call, and the iterations (deterministic) that
each call solves.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np

import basepose
from basepose import scenarios


def per_call(function: Callable[[], object], repeat: int) -> float:
    """Seconds per call of ``function``, over ``repeat`` calls."""
    start = time.perf_counter()
    for _ in range(repeat):
        function()
    return (time.perf_counter() - start) / repeat


def rounds(variants: dict[str, Callable[[], object]], count: int, repeat: int) -> dict[str, float]:
    """The median seconds per call of each variant, the variants run in turns ``count`` times."""
    for function in variants.values():
        function()  # warm up
    times: dict[str, list[float]] = {name: [] for name in variants}
    for _ in range(count):
        for name, function in variants.items():
            times[name].append(per_call(function, repeat))
    return {name: statistics.median(values) for name, values in times.items()}


def corner_candidates() -> tuple[scenarios.Scenario, list[basepose.Candidate]]:
    """The corner scene's 4 fixed grasp vectors for both of AMIGO's arms: 8 candidates."""
    scene = scenarios.corner()
    urdf = basepose.shipped_urdf("amigo")
    arms = [basepose.Robot.from_urdf(urdf, tip) for tip in ("amigo/grippoint_left", "amigo/grippoint_right")]
    candidates = [
        basepose.Candidate(arm, target)
        for arm in arms
        for label, target in scene.targets.items()
        if label != "yaw free"
    ]
    return scene, candidates


def room_objects(
    robot: basepose.Robot,
) -> tuple[basepose.Costmap, list[basepose.Candidate], tuple[float, float]]:
    """8 cans around the shipped room, yaw free, and where the robot stands."""
    room = basepose.Costmap.from_ros_map(basepose.shipped_map("room")).inflate(robot, 0.05)
    x0, x1, y0, y1 = room.extent
    candidates = []
    for x in np.linspace(x0 + 0.8, x1 - 0.8, 4):
        for y in (y0 + 0.8, y1 - 0.8):
            target = np.eye(4)
            target[:3, 3] = [x, y, 0.8]
            candidates.append(basepose.Candidate(robot, target, free="yaw"))
    return room, candidates, (x0 + 0.8, y0 + 0.8)


def shared_targets(robot: basepose.Robot, count: int) -> np.ndarray:
    """``count`` targets one base pose reaches: FK of seeded arm configurations at one base pose."""
    rng = np.random.default_rng(count)
    targets = []
    for _ in range(count):
        q = robot.random_configuration(rng)
        q[:3] = [0.3, 0.2, -0.4]
        targets.append(robot.fk(q))
    return np.stack(targets)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--rounds", type=int, default=30, help="turns of every row's variants (default 30)")
    args = parser.parse_args()
    rows: list[tuple[str, str, float, str]] = []

    scene, candidates = corner_candidates()
    costmap = scene.costmap
    for preset, options in (
        ("default", basepose.SolverOptions()),
        ("paper preset", basepose.SolverOptions.paper()),
    ):

        def separate(options: basepose.SolverOptions = options) -> list[basepose.Solution]:
            return [basepose.solve(c.robot, c.target, costmap=costmap, options=options) for c in candidates]

        solutions = separate()
        iterations = sum(s.iterations for s in solutions)
        converged = sum(s.converged for s in solutions)
        # Each call against the separate calls in its own turns: a pool's threads, still spinning
        # after a parallel call, would slow whichever call runs next.
        times = {}
        for threads in (1, None):
            pair = rounds(
                {
                    "8 separate solve calls": separate,
                    f"solve_best, 8 candidates, threads={threads}": lambda options=options, threads=threads: (
                        basepose.solve_best(candidates, costmap=costmap, options=options, threads=threads)
                    ),
                },
                args.rounds,
                10 if preset == "default" else 3,
            )
            separate_seconds = pair.pop("8 separate solve calls")
            times.setdefault("8 separate solve calls", separate_seconds)
            times.update(
                {
                    name: seconds * times["8 separate solve calls"] / separate_seconds
                    for name, seconds in pair.items()
                }
            )
        base = times["8 separate solve calls"]
        label = f"corner scene, 2 arms x 4 grasp vectors, by H, {preset}"
        for name, seconds in times.items():
            rows.append((label, name, seconds, f"{base / seconds:.2f}x"))
        rows.append(
            ("", f"(each variant: {iterations} iterations, {converged}/8 converged)", float("nan"), "")
        )

    robot = candidates[0].robot
    room, objects, here = room_objects(robot)
    # On one thread, in turn: what the early exit saves, without the noise of waking a pool.
    full = basepose.solve_best(objects, costmap=room, rank="travel", current_base=here, threads=1)
    quick = basepose.solve_best(
        objects, costmap=room, rank="travel", current_base=here, threads=1, early_exit=True
    )
    assert quick.best == full.best
    skipped = quick.status.count("skipped")
    times = rounds(
        {
            "solve_best, rank travel, threads=1": lambda: basepose.solve_best(
                objects, costmap=room, rank="travel", current_base=here, threads=1
            ),
            "solve_best, rank travel, threads=1, early_exit": lambda: basepose.solve_best(
                objects, costmap=room, rank="travel", current_base=here, threads=1, early_exit=True
            ),
        },
        args.rounds,
        10,
    )
    base = times["solve_best, rank travel, threads=1"]
    for name, seconds in times.items():
        rows.append(("room, 8 cans, travel from one position", name, seconds, f"{base / seconds:.2f}x"))
    iterations = (
        sum(s.iterations for s in full.solutions if s is not None),
        sum(s.iterations for s in quick.solutions if s is not None),
    )
    rows.append(
        (
            "",
            f"(early exit: {skipped} of 8 skipped, the same best; {iterations[1]} iterations against {iterations[0]})",
            float("nan"),
            "",
        )
    )

    for count in (2, 4):
        targets = shared_targets(robot, count)
        shared = basepose.solve_shared_base(robot, targets)
        alone = basepose.solve(robot, targets[0])
        assert shared.converged and alone.converged
        times = rounds(
            {
                "one solve (the first target)": lambda targets=targets: basepose.solve(robot, targets[0]),
                f"solve_shared_base, {count} targets": lambda targets=targets: basepose.solve_shared_base(
                    robot, targets
                ),
            },
            args.rounds,
            20,
        )
        base = times["one solve (the first target)"]
        label = f"AMIGO, {count} targets from one base, one after another"
        for name, seconds in times.items():
            rows.append((label, name, seconds, f"{seconds / base:.1f}x one solve"))
        rows.append(
            ("", f"(iterations: one solve {alone.iterations}, shared {shared.iterations})", float("nan"), "")
        )

    pr2 = [
        basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), tip)
        for tip in ("l_gripper_tool_frame", "r_gripper_tool_frame")
    ]
    rng = np.random.default_rng(3)
    q_left, q_right = pr2[0].random_configuration(rng), pr2[1].random_configuration(rng)
    for j, name in enumerate(pr2[1].joint_names):
        if name in pr2[0].joint_names:
            q_right[j] = q_left[pr2[0].joint_names.index(name)]
    tray = np.stack([pr2[0].fk(q_left), pr2[1].fk(q_right)])
    held = basepose.solve_shared_base(pr2, tray, simultaneous=True)
    assert held.converged
    times = rounds(
        {
            "one solve (the left gripper)": lambda: basepose.solve(pr2[0], tray[0]),
            "solve_shared_base, simultaneous": lambda: basepose.solve_shared_base(
                pr2, tray, simultaneous=True
            ),
        },
        args.rounds,
        20,
    )
    base = times["one solve (the left gripper)"]
    for name, seconds in times.items():
        rows.append(("PR2, a tray in both grippers", name, seconds, f"{seconds / base:.1f}x one solve"))
    rows.append(("", f"(iterations: shared {held.iterations})", float("nan"), ""))

    start = time.perf_counter()
    fresh = basepose.Costmap.from_ros_map(basepose.shipped_map("room")).inflate(robot, 0.05)
    first_region = basepose.solve(robot, objects[0].target, costmap=fresh, free="yaw", reachable_from=here)
    first = time.perf_counter() - start
    times = rounds(
        {
            "solve, costmap": lambda: basepose.solve(robot, objects[0].target, costmap=room, free="yaw"),
            "solve, costmap, reachable_from (labels kept)": lambda: basepose.solve(
                robot, objects[0].target, costmap=room, free="yaw", reachable_from=here
            ),
            "TravelField (kept per start cell)": lambda: basepose.TravelField(room, here),
        },
        args.rounds,
        20,
    )
    assert first_region.converged
    cells = room.width * room.height
    for name, seconds in times.items():
        rows.append((f"shipped room ({cells} cells)", name, seconds, ""))
    rows.append(
        (
            f"shipped room ({cells} cells)",
            "first reachable_from on a new costmap: load, inflate, label, solve",
            first,
            "once",
        )
    )

    print("| scene | call | time per call | ratio |")
    print("|---|---|---|---|")
    for scene_name, name, seconds, ratio in rows:
        shown = "" if np.isnan(seconds) else f"{1e3 * seconds:.3f} ms"
        print(f"| {scene_name} | {name} | {shown} | {ratio} |")


if __name__ == "__main__":
    main()
