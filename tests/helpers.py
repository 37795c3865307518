"""Helpers the Python tests share: the random reachable task and an FK-based pose error.

Imported as ``from helpers import ...`` (pytest puts tests/ on sys.path); kept apart from
conftest.py, which only provides fixtures.
"""

from __future__ import annotations

import numpy as np

import basepose


def rotation_log(r: np.ndarray) -> np.ndarray:
    """The rotation vector of a rotation matrix (small and moderate angles)."""
    skew = 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    sin = np.linalg.norm(skew)
    cos = np.clip(0.5 * (np.trace(r) - 1.0), -1.0, 1.0)
    return np.zeros(3) if sin < 1e-300 else skew * (np.arctan2(sin, cos) / sin)


def pose_error(robot: basepose.Robot, q: np.ndarray, target: np.ndarray) -> float:
    """|e| of the paper, computed here from FK, independently of the solver's own check."""
    tip = robot.fk(q)
    position = target[:3, 3] - tip[:3, 3]
    rotation = rotation_log(target[:3, :3] @ tip[:3, :3].T)
    return float(np.linalg.norm(np.concatenate([position, rotation])))


def random_reachable_targets(robot: basepose.Robot, count: int, seed: int) -> list[np.ndarray]:
    """FK of random configurations within limits, base within 1 m of the origin."""
    rng = np.random.default_rng(seed)
    targets = []
    while len(targets) < count:
        q = robot.random_configuration(rng)
        if np.hypot(q[0], q[1]) <= 1.0:
            targets.append(robot.fk(q))
    return targets
