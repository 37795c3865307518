"""Any robot's answers from above: one solution, a placement map of a batch, a choice among
candidates, and the drive to a base pose.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

import basepose
from basepose.plot._base import (
    _apart,
    _approach,
    _arrow,
    _axes,
    _footprint,
    _grid,
    _legend,
    _plt,
    _zoom,
    chain_points,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


def solution(
    robot: basepose.Robot,
    result: basepose.Solution,
    *,
    costmap: basepose.Costmap | None = None,
    scene: basepose.Scene | None = None,
    target: np.ndarray | None = None,
    start: np.ndarray | None = None,
    ax: Axes | None = None,
    title: str | None = None,
) -> Figure:
    """Any robot's solution from above: its base footprint and heading at the solved base pose,
    its chain from the root to the tip, the tip's approach direction, the target's (given), the
    start's base pose (given, or the first row of a recorded trace), on the costmap and among the
    scene's obstacles (given), zoomed to the robot and the target, with a legend and axes in
    metres.

    Args:
        robot: The robot that was solved.
        result: Its ``Solution``.
        costmap: The (inflated) costmap of the solve, drawn free / inflated / obstacle.
        scene: The obstacles of the solve (``solve(..., scene=...)``), drawn by their outlines
            from above, grey, under the robot: furniture that a floor map leaves out (a table
            top the base may go under) too.
        target: The 4x4 target pose.
        start: The start configuration or base pose; None uses the trace when recorded.
        ax: Axes to draw into; None makes a figure.
        title: The title; None names the robot, its tip and the status.

    Returns:
        matplotlib.figure.Figure: The figure.

    Raises:
        InputError: A solution of another robot (wrong number of joints) or a fixed-base robot.
    """
    if len(result.q) != robot.dof:
        raise basepose.InputError(
            f"the solution has {len(result.q)} joints, but {robot.name} has {robot.dof}: a solution of another robot"
        )
    if result.base_pose is None:
        raise basepose.InputError("plot.solution draws a planar-base robot; this one has a fixed base")
    own = ax is None
    figure, ax = _axes(ax, (7.0, 5.0))
    if costmap is not None:
        _grid(ax, costmap)
    if scene is not None:
        _obstacles(ax, scene)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    base = result.base_pose
    _footprint(ax, robot, base)
    _arrow(ax, base, "limegreen", ec="darkgreen", lw=0.5)
    ax.plot([], [], color="limegreen", lw=3, label="base heading (solution)")
    if start is None and result.trace is not None:
        start = result.trace["q"][0]
    if start is not None:
        start = np.asarray(start, dtype=float)
        _arrow(ax, start[:3], "red", alpha=0.8)
        ax.plot([], [], color="red", lw=3, label="base heading (start)")
    points = chain_points(robot, result.q)
    ax.plot(points[:, 0], points[:, 1], "-o", color="navy", lw=2.0, ms=3, label="chain, root to tip")
    tip = robot.fk(result.q)
    _approach(ax, tip, "limegreen", "approach (tip)")
    shown = [points[:, :2], base[None, :2]]
    if target is not None:
        target = np.asarray(target, dtype=float)
        ax.plot(target[0, 3], target[1, 3], "x", color="darkred", ms=9, mew=2, label="target")
        _approach(ax, target, "gold", "approach (target)")
        shown.append(target[None, :2, 3])
    if start is not None:
        shown.append(start[None, :2])
    corners = np.vstack(shown)
    pad = 0.8
    ax.set_xlim(corners[:, 0].min() - pad, corners[:, 0].max() + pad)
    ax.set_ylim(corners[:, 1].min() - pad, corners[:, 1].max() + pad)
    state = "converged" if result.converged else f"not converged: {result.status}"
    ax.set_title(title or f"{robot.name} ({robot.tip_link}): {state}", fontsize=9)
    _legend(ax, own)
    return figure


def _obstacles(ax: Axes, scene: basepose.Scene) -> None:
    """The scene's obstacles from above: each shape's outline, grey and translucent, under the
    robot, with one legend entry."""
    from matplotlib.patches import Polygon

    from basepose.plot.collision import _outline, shape_points

    for shape in scene.shapes():
        outline = _outline(shape_points(shape)[:, :2])
        ax.add_patch(Polygon(outline, closed=True, fc="0.45", ec="0.15", lw=0.6, alpha=0.35, zorder=0.5))
    ax.fill([], [], fc="0.45", ec="0.15", alpha=0.35, label="obstacles (scene)")


#: The margin (m) around the targets of ``placement_map``: at least this, or 5 % of their span.
PLACEMENT_MARGIN = 0.5


def _spacing(points: np.ndarray, sample: int = 400) -> float:
    """The median distance (m) from a point of ``points`` (N, 2) to its nearest other point, over
    at most ``sample`` of them (spread evenly); inf for fewer than 2 points."""
    unique = np.unique(points, axis=0)
    if len(unique) < 2:
        return float("inf")
    picked = unique[np.linspace(0, len(unique) - 1, min(sample, len(unique))).astype(int)]
    distances = np.hypot(*(picked[:, None, :] - unique[None, :, :]).transpose(2, 0, 1))
    distances[distances == 0.0] = np.inf
    return float(np.median(distances.min(axis=1)))


def placement_map(
    costmap: basepose.Costmap, columns: dict[str, np.ndarray], title: str = "base placement"
) -> Figure:
    """The base-placement map of ``basepose batch``: one panel per target height, the map in grey
    (obstacles black, unknown mid-grey), each wall target a dot coloured by the joint-limit cost
    of its solution where it converged, a red cross where it did not; zoomed to the targets (a
    margin of ``PLACEMENT_MARGIN`` or 5 % of their span), the dots as wide as the targets are
    apart (neighbours just touch).

    Args:
        costmap: The map the targets were made from.
        columns: What :func:`basepose.placement.solve_targets` returns (``target_x``,
            ``target_y``, ``target_z``, ``converged``, ``joint_limit_cost``).
        title: The figure's title (e.g. the map's name).

    Returns:
        Figure: The figure.
    """
    from matplotlib.colors import ListedColormap

    plt = _plt()
    heights = np.unique(columns["target_z"])
    extent = costmap.extent
    xy = np.column_stack([columns["target_x"], columns["target_y"]])
    if len(xy):
        low, high = xy.min(axis=0), xy.max(axis=0)
        pad = max(PLACEMENT_MARGIN, 0.05 * float(np.max(high - low)))
        x0, x1 = max(extent[0], low[0] - pad), min(extent[1], high[0] + pad)
        y0, y1 = max(extent[2], low[1] - pad), min(extent[3], high[1] + pad)
    else:
        x0, x1, y0, y1 = extent
    aspect = (y1 - y0) / max(x1 - x0, 1e-9)
    width = 5.0
    figure, axes = plt.subplots(
        1,
        max(len(heights), 1),
        figsize=(width * max(len(heights), 1) + 1.5, width * aspect + 0.8),
        squeeze=False,
        layout="constrained",
    )
    image = np.where(costmap.unknown, 1, np.where(costmap.occupied, 2, 0))
    converged = columns["converged"]
    cost = columns["joint_limit_cost"]
    solved_cost = cost[converged]
    vmax = float(solved_cost.max()) if solved_cost.size else 1.0
    # Points per metre on a panel (about 85 % of its width is the axes).
    scale = 0.85 * width * 72.0 / max(x1 - x0, 1e-9)
    scatter = None
    for ax, height in zip(axes[0], heights, strict=True):
        ax.imshow(
            image,
            origin="lower",
            extent=extent,
            cmap=ListedColormap(["white", "0.75", "black"]),
            vmin=0,
            vmax=2,
            interpolation="nearest",
        )
        level = columns["target_z"] == height
        good, bad = level & converged, level & ~converged
        # A dot's area (pt^2): as wide as its neighbours are apart, at least 3 pt, at most 9 pt.
        size = float(np.clip((0.9 * _spacing(xy[level]) * scale) ** 2, 9.0, 81.0))
        scatter = ax.scatter(
            columns["target_x"][good],
            columns["target_y"][good],
            c=cost[good],
            s=size,
            cmap="viridis",
            vmin=0.0,
            vmax=vmax,
            linewidths=0,
        )
        ax.scatter(
            columns["target_x"][bad], columns["target_y"][bad], s=size * 1.5, c="red", marker="x", lw=1.0
        )
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_title(f"height {height:.2f} m: {int(good.sum())}/{int(level.sum())} reachable", fontsize=10)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    if scatter is not None:
        figure.colorbar(scatter, ax=list(axes[0]), label="joint-limit cost H (converged)", shrink=0.8)
    figure.suptitle(f"{title}: converged (coloured by joint-limit cost) and not (red x)", fontsize=11)
    return figure


def choice(
    candidates: Sequence[basepose.Candidate],
    result: basepose.Choice,
    *,
    costmap: basepose.Costmap | None = None,
    labels: Sequence[str] | None = None,
    ax: Axes | None = None,
    title: str | None = None,
) -> Figure:
    """The candidates of ``solve_best`` from above: every candidate's base pose (gold where it
    converged, a red cross where it did not), numbered by its index in ``candidates`` (as
    ``Choice.best`` and ``Choice.ranking`` number them, and the title and legend name the chosen
    one), each candidate's target and approach, and the chosen one marked: its base footprint,
    heading (green) and chain.

    Args:
        candidates: The candidates given to ``solve_best``.
        result: The ``Choice`` it returned.
        costmap: The (inflated) costmap of the call, drawn free / inflated / obstacle.
        labels: A label per candidate, named after its index for the chosen one.
        ax: Axes to draw into; None makes a figure.
        title: The title; None says which candidate was chosen.

    Returns:
        matplotlib.figure.Figure: The figure.

    Raises:
        InputError: ``result`` holds another number of candidates.
    """
    if len(result) != len(candidates):
        raise basepose.InputError(
            f"the choice holds {len(result)} candidates, but {len(candidates)} candidates were given"
        )
    own = ax is None
    figure, ax = _axes(ax, (7.0, 5.5))
    if costmap is not None:
        _grid(ax, costmap)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    names = [
        f"candidate {i}" if labels is None else f"candidate {i} ({labels[i]})" for i in range(len(candidates))
    ]
    ranked = set(result.ranking)
    best = result.best_solution
    if result.best is not None and best is not None and best.base_pose is not None:
        _footprint(ax, candidates[result.best].robot, best.base_pose)
    shown = []
    numbered: list[tuple[int, np.ndarray, str]] = []  # index, base pose, colour
    for i, (candidate, solution) in enumerate(zip(candidates, result.solutions, strict=True)):
        target = candidate.target
        _approach(ax, target, "gold", "")
        shown.append(target[:2, 3])
        if solution is None or solution.base_pose is None:
            continue
        pose = solution.base_pose
        shown.append(pose[:2])
        if i == result.best:
            colour = "darkgreen"
        elif i in ranked:
            _arrow(ax, pose, "gold", ec="0.3", lw=0.4)
            colour = "black"
        else:
            ax.plot(*pose[:2], "x", color="red", ms=7, mew=1.5)
            colour = "red"
        numbered.append((i, pose, colour))
    ax.plot([], [], color="gold", lw=3, label="converged (numbered by candidate index)")
    ax.plot([], [], "x", color="red", label="not converged")
    if result.best is not None and best is not None and best.base_pose is not None:
        robot = candidates[result.best].robot
        _arrow(ax, best.base_pose, "limegreen", ec="darkgreen", lw=0.5)
        points = chain_points(robot, best.q)
        ax.plot(points[:, 0], points[:, 1], "-o", color="navy", lw=2.0, ms=3, label="chosen: chain")
        ax.plot([], [], color="limegreen", lw=3, label=f"chosen: {names[result.best]}")
        _approach(ax, robot.fk(best.q), "limegreen", "")
    _zoom(ax, costmap, np.vstack(shown), 0.8)
    # Each base pose's index behind it (against its heading), no number over another.
    if numbered:
        poses = np.array([pose for _, pose, _ in numbered])
        texts = [str(i) for i, _, _ in numbered]
        offsets = _apart(ax, poses[:, :2], texts, list(poses[:, 2] + np.pi), 7.0)
        for text, pose, (_, _, colour), offset in zip(texts, poses, numbered, offsets, strict=True):
            ax.annotate(
                text,
                (pose[0], pose[1]),
                xytext=offset,
                textcoords="offset points",
                ha="center",
                va="center",
                fontsize=7,
                color=colour,
                zorder=6,
            )
    heading = "no candidate converged" if result.best is None else f"chosen: {names[result.best]}"
    ax.set_title(
        title or f"{len(candidates)} candidates, {len(result.ranking)} ranked; {heading}", fontsize=9
    )
    _legend(ax, own)
    return figure


def drive(
    costmap: basepose.Costmap,
    current_base: Sequence[float] | np.ndarray,
    base_pose: Sequence[float] | np.ndarray,
    *,
    robot: basepose.Robot | None = None,
    target: np.ndarray | None = None,
    refused: Sequence[Sequence[float] | np.ndarray] = (),
    ax: Axes | None = None,
    title: str | None = None,
) -> Figure:
    """Where the robot can drive: the map, the free space the robot cannot reach from where it
    stands (orange), the robot's start, the chosen base pose (green, with the footprint), the
    drive between them (``TravelField.path``) and its length, and base poses that were refused
    (grey crosses, e.g. the answer without ``reachable_from``).

    Args:
        costmap: The (inflated) costmap.
        current_base: Where the base stands, (x, y) or (x, y, theta).
        base_pose: The chosen base pose (x, y, theta).
        robot: Draws its footprint at the chosen pose.
        target: The 4x4 target pose, drawn with its approach.
        refused: Base poses (x, y[, theta]) to mark as refused.
        ax: Axes to draw into; None makes a figure.
        title: The title; None gives the drive's length.

    Returns:
        matplotlib.figure.Figure: The figure.

    Raises:
        StartPoseError: ``current_base`` is not free on the costmap.
    """
    from matplotlib.colors import ListedColormap

    start = np.asarray(current_base, dtype=float)
    pose = np.asarray(base_pose, dtype=float)
    field = basepose.TravelField(costmap, start)
    own = ax is None
    figure, ax = _axes(ax, (7.0, 5.5))
    _grid(ax, costmap)
    res = costmap.resolution
    x0, y0 = costmap.origin
    gx, gy = np.meshgrid(
        x0 + (np.arange(costmap.width) + 0.5) * res, y0 + (np.arange(costmap.height) + 0.5) * res
    )
    pocket = costmap.is_free(gx, gy) & ~field.reachable
    ax.imshow(
        np.where(pocket, 1.0, np.nan),
        origin="lower",
        extent=costmap.extent,
        cmap=ListedColormap(["orange"]),
        interpolation="nearest",
    )
    ax.fill([], [], color="orange", label="free, not reachable")
    path = field.path(float(pose[0]), float(pose[1]))
    if path is not None:
        ax.plot(path[:, 0], path[:, 1], "-", color="navy", lw=1.8, label="drive")
    if robot is not None:
        _footprint(ax, robot, pose)
    _arrow(ax, pose, "limegreen", ec="darkgreen", lw=0.5)
    ax.plot([], [], color="limegreen", lw=3, label="chosen base pose")
    if start.shape == (3,):
        _arrow(ax, start, "red", alpha=0.8)
    ax.plot(*start[:2], "o", color="red", ms=6, mec="white", label="robot (start)")
    for other in refused:
        ax.plot(other[0], other[1], "X", color="0.35", ms=9, mec="white")
    if len(refused):
        ax.plot([], [], "X", color="0.35", ms=9, label="refused (not reachable)")
    if target is not None:
        target = np.asarray(target, dtype=float)
        ax.plot(target[0, 3], target[1, 3], "x", color="darkred", ms=9, mew=2, label="target")
        _approach(ax, target, "gold", "")
    shown = [start[None, :2], pose[None, :2]] + [np.asarray(o, dtype=float)[None, :2] for o in refused]
    if path is not None:
        shown.append(path)
    _zoom(ax, costmap, np.vstack(shown), 1.0)
    length = field.distance(float(pose[0]), float(pose[1]))
    drive_text = f"drive {length:.2f} m" if np.isfinite(length) else "no drive leads there"
    ax.set_title(title or f"from ({start[0]:.2f}, {start[1]:.2f}): {drive_text}", fontsize=9)
    _legend(ax, own)
    return figure
