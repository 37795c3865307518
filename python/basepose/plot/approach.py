"""A grasp with a straight approach (``solve(..., approach=...)``): answers side by side, each
with the approach segment and, where the answer has one, its path.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

import basepose
from basepose.plot._base import _plt, chain_points
from basepose.plot.collision import _collision_axes, _nearest_text

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: The colour of the approach segment and of the tip's path.
APPROACH_COLOUR = "tab:purple"


def approach_comparison(
    robot: basepose.Robot,
    answers: Sequence[tuple[str, Any, Any]],
    scene: basepose.Scene,
    target: Any,
    approach: Sequence[float],
    *,
    title: str = "",
    margin: float = 0.05,
) -> Figure:
    """The answers of one grasp with a straight approach, one row each (side view left, top view
    right, as :func:`basepose.plot.collision_comparison`): ``answers`` are ``(label, q, path)``
    with ``path`` the answer's ``approach_path`` (K, dof) or None where it has none. Every row
    draws the segment from the pre-grasp pose (``target`` moved by ``approach`` in its own
    frame) to the target, dashed; a path adds the tip's positions along it and the arm's chain at
    its first row (the pre-grasp configuration), dotted."""
    goal = np.asarray(target, dtype=float)
    pre = goal @ np.block([[np.eye(3), np.asarray(approach, dtype=float)[:, None]], [np.zeros((1, 3)), 1.0]])
    ends = np.array([pre[:3, 3], goal[:3, 3]])
    figure, axes = _plt().subplots(len(answers), 2, figsize=(12.0, 5.0 * len(answers)), squeeze=False)
    for (label, q, path), (side, top) in zip(answers, axes, strict=True):
        nearest = _collision_axes(side, top, robot, np.asarray(q, dtype=float), scene, 3, margin)
        for ax, (i, j) in ((side, (0, 2)), (top, (0, 1))):
            ax.plot(ends[:, i], ends[:, j], "--", color="k", lw=1.2, zorder=5, label="approach segment")
            if path is not None:
                rows = np.asarray(path, dtype=float)
                tips = np.array([robot.fk(row)[:3, 3] for row in rows])
                ax.plot(
                    tips[:, i],
                    tips[:, j],
                    ".-",
                    color=APPROACH_COLOUR,
                    ms=3,
                    lw=1.0,
                    zorder=6,
                    label=f"tip along the path ({len(rows)} configurations)",
                )
                chain = chain_points(robot, rows[0])
                ax.plot(
                    chain[:, i],
                    chain[:, j],
                    ":",
                    color=APPROACH_COLOUR,
                    lw=1.5,
                    zorder=6,
                    label="arm at the pre-grasp pose",
                )
        status = "approach path found" if path is not None else "no straight approach"
        side.set_title(f"{label}: from the side ({status})", fontsize=9)
        top.set_title(f"{label}: from above; {_nearest_text(nearest)}", fontsize=9)
        top.legend(fontsize=7, loc="best", framealpha=0.85)
    if title:
        figure.suptitle(title, fontsize=10)
    figure.tight_layout()
    return figure
