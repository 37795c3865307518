"""What the commands share: the usage error, user-given text made safe to print, one-line
summaries of a solve, timing, and the 3D view's file.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, ParamSpec, TypeVar

import numpy as np

import basepose

if TYPE_CHECKING:
    pass


P = ParamSpec("P")


T = TypeVar("T")


AXES = ("x", "y", "z", "roll", "pitch", "yaw")


class UsageError(Exception):
    """A bad command line: printed as ``basepose: <message>``, exit status 2."""


def _printable(text: object) -> str:
    """``text`` safe to print on a terminal: each character that is not printable (escape, carriage
    return, newline, backspace, other control and format characters, such as U+202E, which turns
    the rest of a line around) written as a Python repr writes it, ``\\x1b``, ``\\r``, ``\\n``,
    ``\\u202e``, without the quotes. For every user-given text the commands print: link, joint
    and obstacle names, paths, and messages that quote them."""
    text = str(text)
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _pose_text(pose: np.ndarray) -> str:
    return f"x {pose[0]:.3f} m, y {pose[1]:.3f} m, theta {np.degrees(pose[2]):.1f} deg"


def _solution_line(
    label: str, solution: basepose.Solution, seconds: float | None = None, *, scene: bool = False
) -> str:
    """One solve in a line; ``scene``: it was solved with a scene, so a converged one is
    collision-free (every link clear of the obstacles by the collision margin, no two touching)."""
    if solution.converged:
        state = "converged, collision-free" if scene else "converged"
    else:
        state = f"NOT converged ({solution.status})"
    base = "" if solution.base_pose is None else f", base {_pose_text(solution.base_pose)}"
    if base and not solution.converged:
        base += " (not a solution)"
    line = (
        f"  {_printable(label):16s} {state}, {solution.iterations:3d} iterations{base}, "
        f"|e_pos| {solution.position_error:.1e} m, |e_rot| {solution.rotation_error:.1e} rad, "
        f"H {solution.joint_limit_cost:.3f}"
    )
    if seconds is not None:
        line += f", {1e3 * seconds:.2f} ms"
    return line


def _mm(distance: float) -> str:
    return f"{1e3 * distance:.1f} mm"


def _refused(
    robot: basepose.Robot, q: np.ndarray, scene: basepose.Scene | None, margin: float
) -> list[basepose.Contact]:
    """The pairs that the final check of a scene solve refuses at ``q``, the deepest first: a link
    closer than ``margin`` to an obstacle, or two links of the robot touching."""
    hits = [
        c for c in robot.collisions(q, scene, margin=margin) if c.distance < (margin if c.obstacle else 0.0)
    ]
    return sorted(hits, key=lambda c: c.distance)


def _collision_text(
    refused: list[basepose.Contact],
    nearest: basepose.Contact | None,
    margin: float,
    *,
    solver: bool = False,
) -> str:
    """The whole body against the collision margin, in words: the deepest pair of ``refused``
    (what :func:`_refused` gives) or, with none, the nearest pair and that it clears the margin.
    ``solver``: the solve itself refused the pose (status ``in_collision``), so a link inside the
    margin is "in collision" even where it does not touch; otherwise it is "within the margin".

    ``in collision: a / b at -1.2 mm, inside the 10 mm margin``,
    ``within the 10 mm margin: a / b at 7.5 mm``,
    ``collision-free: nearest a / b at 27.6 mm, clear of the 10 mm margin``."""
    limit = f"{1e3 * margin:g} mm margin"
    if refused:
        worst = refused[0]
        pair = f"{_printable(worst.a)} / {_printable(worst.b)} at {_mm(worst.distance)}"
        if not worst.obstacle:
            return f"in collision: {pair}, two links of the robot overlapping"
        if worst.distance < 0.0 or solver:
            return f"in collision: {pair}, inside the {limit}"
        return f"within the {limit}: {pair}"
    if nearest is None:
        return "collision-free: no pair in reach"
    pair = f"{_printable(nearest.a)} / {_printable(nearest.b)} at {_mm(nearest.distance)}"
    if nearest.obstacle or nearest.distance >= margin:
        return f"collision-free: nearest {pair}, clear of the {limit}"
    return f"collision-free: nearest {pair} (two links of the robot, not touching)"


def _timed(function: Callable[P, T], *args: P.args, **kwargs: P.kwargs) -> tuple[T, float]:
    start = time.perf_counter()
    value = function(*args, **kwargs)
    return value, time.perf_counter() - start


def _view_path(value: str | None) -> Path | None:
    """``--view FILE``, checked before solving: its folder must exist."""
    if value is None:
        return None
    path = Path(value)
    if not path.parent.is_dir():
        raise UsageError(f"--view {value}: the folder {path.parent} does not exist")
    return path


def _write_view(
    path: Path,
    robot: basepose.Robot,
    solution: basepose.Solution | basepose.Choice,
    *,
    scene: basepose.Scene | None = None,
    costmap: basepose.Costmap | None = None,
    target: np.ndarray | None = None,
    candidates: list[basepose.Candidate] | None = None,
    json_output: bool = False,
) -> None:
    """Writes the 3D view and says where (on stderr when stdout carries JSON)."""
    view = basepose.view(robot, solution, scene=scene, costmap=costmap, target=target, candidates=candidates)
    written = view.save_html(path).resolve()
    print(f"3D view written to {_printable(written)}", file=sys.stderr if json_output else sys.stdout)
