"""What the Python call adds to a Rust solve: ``basepose.solve`` timed from Python against the same
solve timed inside Rust, in one process and one run.

Run: ``.venv/bin/python benches/python_overhead.py`` (after ``make build``).
"""

from __future__ import annotations

import statistics
import time

import numpy as np

import basepose
from basepose import _basepose


def typical_grasp() -> np.ndarray:
    """A can 1.5 m ahead at table height, gripper level: the criterion bench's typical grasp."""
    target = np.eye(4)
    target[:3, 3] = [1.5, 0.0, 0.8]
    return target


def interleaved_medians(
    robot: basepose.Robot, target: np.ndarray, q0: np.ndarray, batches: int
) -> tuple[float, float]:
    """Median per-solve times over alternating batches of 100 Python calls and 100 Rust-timed
    solves, so that drifts of the machine (frequency, the other core's load) hit both alike."""
    python, rust = [], []
    for _ in range(batches):
        start = time.perf_counter()
        for _ in range(100):
            basepose.solve(robot, target, q0)
        python.append((time.perf_counter() - start) / 100)
        rust.append(_basepose._time_solve(robot, target, q0, 100))
    return statistics.median(python), statistics.median(rust)


def main() -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    target, q0 = typical_grasp(), robot.mid_configuration()
    solution = basepose.solve(robot, target, q0)
    assert solution.converged
    python, rust = interleaved_medians(robot, target, q0, batches=300)
    print(
        f"typical AMIGO grasp ({solution.iterations} iterations), median of 300 alternating batches of 100:"
    )
    print(f"  basepose.solve from Python: {python * 1e6:.2f} us")
    print(f"  the same solve timed in Rust: {rust * 1e6:.2f} us")
    print(f"  the Python call adds {(python - rust) * 1e6:.2f} us ({python / rust:.2f}x)")


if __name__ == "__main__":
    main()
