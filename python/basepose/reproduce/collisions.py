"""The collision scenes (:mod:`basepose.scenarios.collision`), solved without and with the scene.

Each scene is solved twice from the circle-sampled initial pose (the paper's section IV) on the
scene's floor map: as the paper does (``solve(..., costmap=...)``: only the base centre is kept
free) and collision-aware (``solve(..., costmap=..., scene=...)``: the whole body). The table
compares both answers by the nearest pair of the whole body (links against the furniture, and
the checked pairs of links), which the solver does not compute for the unaware answer: it is
found here by :meth:`basepose.Robot.collisions`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

import basepose
from basepose.scenarios import collision as scenes

if TYPE_CHECKING:
    from matplotlib.figure import Figure


@dataclass
class CollisionRun:
    """One collision scene, solved both ways."""

    scene: scenes.CollisionScene
    unaware: basepose.Solution
    aware: basepose.Solution

    def colliding(self, solution: basepose.Solution) -> list[basepose.Contact]:
        """The pairs that the final check of a collision-aware solve refuses at ``solution.q``:
        a link closer than the collision margin to the furniture, or two checked links
        touching."""
        margin = basepose.SolverOptions().collision_margin
        robot = self.scene.robot
        return [
            c
            for c in robot.collisions(solution.q, self.scene.scene, margin=margin)
            if c.distance < (margin if c.obstacle else 0.0)
        ]

    def nearest(self, solution: basepose.Solution) -> basepose.Contact | None:
        """The nearest checked pair of the whole body at ``solution.q``, but for the pairs whose
        distance no configuration changes (``Robot.constant_collision_pairs``): the pairs that
        ``Solution.min_distance`` is the minimum of."""
        robot = self.scene.robot
        constant = {(a, b) for a, b, _ in robot.constant_collision_pairs}
        pairs = [
            c
            for c in robot.collisions(solution.q, self.scene.scene, margin=100.0)
            if (c.a, c.b) not in constant
        ]
        return min(pairs, key=lambda c: c.distance, default=None)


def run_collision_scene(scene: scenes.CollisionScene) -> CollisionRun:
    """Solves ``scene`` without and with its furniture as obstacles of the whole body."""
    robot, target, costmap, free = scene.robot, scene.target, scene.costmap, scene.free
    unaware = basepose.solve(robot, target, costmap=costmap, free=free)
    aware = basepose.solve(robot, target, costmap=costmap, scene=scene.scene, free=free)
    return CollisionRun(scene, unaware, aware)


def run_collision_scenes() -> dict[str, CollisionRun]:
    """Every scene of :data:`basepose.scenarios.collision.COLLISION_SCENES`, by name."""
    return {name: run_collision_scene(make()) for name, make in scenes.COLLISION_SCENES.items()}


def _pair(contact: basepose.Contact | None) -> str:
    if contact is None:
        return ""
    return f"{contact.a} / {contact.b}: {1e3 * contact.distance:.1f} mm"


def _verdict(run: CollisionRun, solution: basepose.Solution) -> str:
    """The whole body against the collision margin, in the words of ``basepose demo``: the
    deepest pair that the final check refuses, or ``collision-free``. A link inside the margin is "in
    collision" where it touches the furniture, or where the solve itself refused the pose (status
    ``in_collision``); otherwise it is "within the margin". Two links of the robot are refused
    only where they touch."""
    hits = run.colliding(solution)
    if not hits:
        return "collision-free"
    worst = min(hits, key=lambda c: c.distance)
    limit = f"{1e3 * basepose.SolverOptions().collision_margin:g} mm margin"
    if not worst.obstacle:
        return f"**in collision**: {_pair(worst)}, two links of the robot overlapping"
    if worst.distance < 0.0 or solution.status == "in_collision":
        return f"**in collision**: {_pair(worst)}, inside the {limit}"
    return f"within the {limit}: {_pair(worst)}"


def collision_markdown(runs: dict[str, CollisionRun]) -> str:
    """REPRODUCTION.md's table of the collision scenes: for each, the unaware and the aware
    answer, what the whole body hits, the nearest pair, the iterations, restarts and collision
    queries."""
    lines = [
        "| scene | unaware: converged | whole body | nearest pair | iterations "
        "| aware: status | whole body | nearest pair | iterations | restarts | collision queries |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, run in runs.items():
        u, a = run.unaware, run.aware
        cells = [
            name,
            "yes" if u.converged else f"no ({u.status})",
            _verdict(run, u),
            _pair(run.nearest(u)),
            str(u.iterations),
            a.status,
            _verdict(run, a),
            _pair(run.nearest(a)),
            str(a.iterations),
            str(a.restarts),
            str(a.collision_queries),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def collision_figures(runs: dict[str, CollisionRun]) -> dict[str, Figure]:
    """``collision_<scene>.png``: each scene's unaware (top row) and aware (bottom row) answer,
    from the side and from above."""
    from basepose import plot

    figures: dict[str, Figure] = {}
    for name, run in runs.items():
        answers = [
            (f"collision-unaware ({run.unaware.status})", np.asarray(run.unaware.q)),
            (f"collision-aware ({run.aware.status})", np.asarray(run.aware.q)),
        ]
        figures[f"collision_{name}.png"] = plot.collision_comparison(
            run.scene.robot, answers, run.scene.scene, title=f"{name}: {run.scene.description}"
        )
    return figures
