"""What the Python call adds to a Rust solve: ``basepose.solve`` called from Python against the
same solve timed in Rust (the ``solve_time`` example of the core crate), alternating the two in
rounds so that drifts of the machine (frequency, the other core's load) hit both alike; and what a
small batch costs: ``solve_many`` of 3 targets against 3 ``solve`` calls, in the same rounds.

Run: ``.venv/bin/python benches/python_overhead.py`` (after ``make build``); it builds and runs
``cargo run --release -p basepose --example solve_time``.
"""

from __future__ import annotations

import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

import basepose

ROOT = Path(__file__).resolve().parents[1]


def typical_grasp() -> np.ndarray:
    """A can 1.5 m ahead at table height, gripper level: the criterion bench's typical grasp."""
    target = np.eye(4)
    target[:3, 3] = [1.5, 0.0, 0.8]
    return target


def python_median(robot: basepose.Robot, target: np.ndarray, q0: np.ndarray, batches: int) -> float:
    """The median per-solve time of ``batches`` batches of 100 ``basepose.solve`` calls."""
    times = []
    for _ in range(batches):
        start = time.perf_counter()
        for _ in range(100):
            basepose.solve(robot, target, q0)
        times.append((time.perf_counter() - start) / 100)
    return statistics.median(times)


def small_batch_medians(
    robot: basepose.Robot, targets: np.ndarray, q0: np.ndarray, batches: int
) -> tuple[float, float]:
    """The median times of one ``solve_many`` of ``targets`` and of one ``solve`` per target,
    ``batches`` batches of 100 calls each, alternating."""
    many, single = [], []
    for _ in range(batches):
        start = time.perf_counter()
        for _ in range(100):
            basepose.solve_many(robot, targets, q0)
        many.append((time.perf_counter() - start) / 100)
        start = time.perf_counter()
        for _ in range(100):
            for target in targets:
                basepose.solve(robot, target, q0)
        single.append((time.perf_counter() - start) / 100)
    return statistics.median(many), statistics.median(single)


def rust_median(batches: int) -> float:
    """The median per-solve time of the same solve in Rust, batches of 100."""
    command = [
        "cargo",
        "run",
        "-q",
        "--release",
        "-p",
        "basepose",
        "--example",
        "solve_time",
        "--",
        str(batches),
    ]
    return float(subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True).stdout)


def main() -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    target, q0 = typical_grasp(), robot.mid_configuration()
    solution = basepose.solve(robot, target, q0)
    assert solution.converged
    rust_median(1)  # build the example first
    small = np.stack([target, target, target])
    small[1, 1, 3], small[2, 1, 3] = 0.3, -0.3
    rounds = [
        (python_median(robot, target, q0, 60), rust_median(60), *small_batch_medians(robot, small, q0, 20))
        for _ in range(5)
    ]
    python = statistics.median(r[0] for r in rounds)
    rust = statistics.median(r[1] for r in rounds)
    many = statistics.median(r[2] for r in rounds)
    single = statistics.median(r[3] for r in rounds)
    print(
        f"typical AMIGO grasp ({solution.iterations} iterations), median of 5 alternating rounds "
        "of 60 batches of 100 solves:"
    )
    print(f"  basepose.solve from Python: {python * 1e6:.2f} us")
    print(f"  the same solve in Rust: {rust * 1e6:.2f} us")
    print(f"  the Python call adds {(python - rust) * 1e6:.2f} us ({python / rust:.2f}x)")
    print("3 targets (the grasp and 0.3 m to either side), same rounds, 20 batches of 100 calls:")
    print(f"  solve_many of the 3: {many * 1e6:.2f} us")
    print(f"  3 calls of solve: {single * 1e6:.2f} us")
    print(f"  solve_many / 3 solves: {many / single:.2f}x")


if __name__ == "__main__":
    main()
