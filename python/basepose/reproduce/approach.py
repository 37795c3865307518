"""The approach demo (``basepose demo approach``): a can at the back of a bookcase compartment
(:func:`basepose.scenarios.collision.approach_shelf`), solved collision-aware without and with
a straight approach over the last 10 cm.

The plain answer reaches the can, but :func:`basepose.approach_path` from it (the arm alone, the
base where the answer put it) finds no straight way in; the solve with ``approach=`` chooses the
base and the arm so that the whole path exists.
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
class ApproachRun:
    """The approach scene, solved without and with the approach."""

    scene: scenes.CollisionScene
    approach: tuple[float, float, float]
    #: The collision-aware answer without an approach.
    plain: basepose.Solution
    #: The straight approach from the plain answer (its base held), or None: there is none.
    plain_path: np.ndarray | None
    #: The answer with ``approach=``.
    solution: basepose.Solution


def run_approach_scene(scene: scenes.CollisionScene | None = None) -> ApproachRun:
    """Solves the approach scene (``scene``, by default :func:`~basepose.scenarios.collision.approach_shelf`)
    from the circle-sampled start on its floor map, without and with :data:`~basepose.scenarios.collision.APPROACH`."""
    scene = scene if scene is not None else scenes.approach_shelf()
    approach = scenes.APPROACH
    start = basepose.default_start(scene.robot, scene.target, costmap=scene.costmap)
    kwargs = {"costmap": scene.costmap, "scene": scene.scene, "free": scene.free}
    plain = basepose.solve(scene.robot, scene.target, start, **kwargs)  # type: ignore[arg-type]
    plain_path = (
        basepose.approach_path(
            scene.robot, plain.q, scene.target, approach, scene=scene.scene, free=scene.free
        )
        if plain.converged
        else None
    )
    solution = basepose.solve(scene.robot, scene.target, start, **kwargs, approach=approach)  # type: ignore[arg-type]
    return ApproachRun(scene=scene, approach=approach, plain=plain, plain_path=plain_path, solution=solution)


def approach_figure(run: ApproachRun) -> Figure:
    """``approach.png``: the plain answer (top row) and the answer with the approach (bottom
    row), from the side and from above, with the approach segment and the path."""
    from basepose.plot.approach import approach_comparison

    answers = [
        (f"without approach ({run.plain.status})", run.plain.q, run.plain_path),
        (f"with approach ({run.solution.status})", run.solution.q, run.solution.approach_path),
    ]
    return approach_comparison(
        run.scene.robot,
        answers,
        run.scene.scene,
        run.scene.target,
        run.approach,
        title=f"{run.scene.name}: {run.scene.description}",
    )
