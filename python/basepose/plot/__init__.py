"""Figures, drawn with matplotlib (``pip install basepose[plot]``).

:func:`solution` draws any robot's solution from above, on a costmap when there is one. The other
functions draw the paper's figures from what :mod:`basepose.scenarios` and
:mod:`basepose.reproduce` produce: a ``Scenario`` and runs with ``label``, ``start`` (the initial base
pose) and ``solution`` (a :class:`basepose.Solution` solved with ``SolverOptions(record=True)``).
Each returns a ``matplotlib.figure.Figure`` and :func:`save` writes it as a PNG. matplotlib is
imported when a function is called, so ``import basepose`` does not need it.

The functions live by topic in :mod:`basepose.plot.paper`, :mod:`basepose.plot.answers`,
:mod:`basepose.plot.collision` and :mod:`basepose.plot.approach`; all are here.
"""

from __future__ import annotations

from basepose.plot._base import chain_points, save
from basepose.plot.answers import choice, drive, placement_map, solution
from basepose.plot.approach import approach_comparison
from basepose.plot.collision import collision_comparison, collision_view
from basepose.plot.paper import convergence, costmap_poses, initial_samples, joints, top_view

__all__ = [
    "approach_comparison",
    "chain_points",
    "choice",
    "collision_view",
    "collision_comparison",
    "convergence",
    "costmap_poses",
    "drive",
    "initial_samples",
    "joints",
    "placement_map",
    "save",
    "solution",
    "top_view",
]
