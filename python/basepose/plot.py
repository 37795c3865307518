"""Figures, drawn with matplotlib (``pip install basepose[plot]``).

:func:`solution` draws any robot's solution from above, on a costmap when there is one. The other
functions draw the paper's figures from what :mod:`basepose.scenarios` and
:mod:`basepose.reproduce` produce: a ``Scene`` and runs with ``label``, ``start`` (the initial base
pose) and ``solution`` (a :class:`basepose.Solution` solved with ``SolverOptions(record=True)``).
Each returns a ``matplotlib.figure.Figure`` and :func:`save` writes it as a PNG. matplotlib is
imported when a function is called, so ``import basepose`` does not need it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

import basepose

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from basepose.scenarios import Scene

__all__ = [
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

ARROW = 0.3  # m, the length of a base-pose arrow

#: The costmap's colours: free, inflated (the base centre may not be there), obstacle.
COSTMAP_COLOURS = ("#c6dbef", "#fb6a4a", "black")


def _plt() -> Any:
    try:
        import matplotlib

        if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise basepose.InputError(
            "the figures need matplotlib: pip install 'basepose[plot]' (or matplotlib)"
        ) from error
    return plt


def save(figure: Figure, path: str | Path, dpi: int = 90) -> Path:
    """Write ``figure`` as a PNG at ``path`` (folders created) and close it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=dpi, bbox_inches="tight")
    _plt().close(figure)
    return path


def _grid(ax: Axes, costmap: basepose.Costmap, obstacles: basepose.Costmap | None = None) -> None:
    """A costmap as in the paper's Fig. 1 and 4: free blue, inflated obstacles red, obstacles
    (the occupancy of ``obstacles``, or ``costmap``'s own) black, with a legend entry each."""
    from matplotlib.colors import ListedColormap

    res = costmap.resolution
    x0, y0 = costmap.origin
    xs = x0 + (np.arange(costmap.width) + 0.5) * res
    ys = y0 + (np.arange(costmap.height) + 0.5) * res
    gx, gy = np.meshgrid(xs, ys)
    free = costmap.is_free(gx, gy)
    occupied = (
        (costmap.occupancy >= 65) | (costmap.occupancy < 0)
        if obstacles is None
        else ~obstacles.is_free(gx, gy)
    )
    image = np.where(occupied, 2, np.where(free, 0, 1))
    ax.imshow(
        image,
        origin="lower",
        extent=costmap.extent,
        cmap=ListedColormap(COSTMAP_COLOURS),
        vmin=0,
        vmax=2,
        interpolation="nearest",
    )
    for colour, label in zip(COSTMAP_COLOURS, ("free", "inflated", "obstacle"), strict=True):
        ax.fill([], [], color=colour, label=label)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _costmap(ax: Axes, scene: Scene) -> None:
    """A scene's costmap (:func:`_grid`), its furniture outlined (dashed where it is not in the
    costmap) and its object."""
    from matplotlib.patches import Rectangle

    _grid(ax, scene.costmap, scene.obstacles)
    for rect in scene.furniture:
        if rect.label == "leg":
            continue
        ax.add_patch(
            Rectangle((rect.x0, rect.y0), rect.width, rect.height, fill=False, ls="--", lw=1.0, ec="0.3")
        )
    ax.plot(*scene.object_xyz[:2], "o", color="darkred", ms=6, mec="white", label="object")


def _arrow(
    ax: Axes, pose: Sequence[float] | np.ndarray, color: str, length: float = ARROW, **kwargs: Any
) -> None:
    x, y, theta = pose
    scale = length / ARROW
    ax.arrow(
        x,
        y,
        length * np.cos(theta),
        length * np.sin(theta),
        width=0.02 * scale,
        head_width=0.09 * scale,
        head_length=0.08 * scale,
        length_includes_head=True,
        color=color,
        **kwargs,
    )


def _axes(ax: Axes | None, size: tuple[float, float] = (6.0, 5.0)) -> tuple[Figure, Axes]:
    if ax is not None:
        return ax.figure, ax  # type: ignore[return-value]
    figure, ax = _plt().subplots(figsize=size)
    return figure, ax


def costmap_poses(
    scene: Scene | basepose.Costmap,
    runs: Sequence[Any],
    ax: Axes | None = None,
    title: str | None = None,
) -> Figure:
    """Fig. 4: the costmap with every run's initial (red) and optimised (green) base pose.

    Args:
        scene: A paper scene (its costmap, furniture and object) or any (inflated) costmap.
        runs: Runs (with ``start`` and ``solution``) or Solutions (their start is the first row of
            their trace when they were recorded).
        ax: Axes to draw into; None makes a figure.
        title: What the title names; None names the scene.

    Returns:
        matplotlib.figure.Figure: The figure.
    """
    figure, ax = _axes(ax)
    if isinstance(scene, basepose.Costmap):
        _grid(ax, scene)
        heading = title or "costmap"
    else:
        _costmap(ax, scene)
        heading = title or f"{scene.name} scene ({scene.section})"
    for run in runs:
        result = getattr(run, "solution", run)
        start = getattr(run, "start", None)
        if start is None and result.trace is not None:
            start = result.trace["q"][0][:3]
        if start is not None:
            _arrow(ax, start, "red")
        _arrow(ax, result.base_pose, "limegreen", ec="darkgreen", lw=0.5)
    ax.set_title(f"{heading}: initial (red) and optimised (green) base poses", fontsize=9)
    return figure


def _styles(
    runs: Sequence[Any], labels: Sequence[str] | None, solid: Callable[[Any], bool] | None
) -> list[dict]:
    plt = _plt()
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    if len(runs) > len(colours):  # more runs than the cycle's 10 colours: sample a colour map
        colours = [
            plt.get_cmap("tab20" if len(runs) <= 20 else "viridis")(k / max(len(runs) - 1, 1))
            for k in range(len(runs))
        ]
    styles = []
    for i, run in enumerate(runs):
        label = labels[i] if labels is not None else run.label
        if labels is None and len({r.label for r in runs}) == 1:
            label = f"start {i}"
        line = "-" if solid is None or solid(run) else "--"
        styles.append({"color": colours[i % len(colours)], "ls": line, "label": label, "lw": 1.4})
    return styles


def convergence(
    runs: Sequence[Any],
    *,
    labels: Sequence[str] | None = None,
    solid: Callable[[Any], bool] | None = None,
    title: str = "",
    tol: float = 1e-5,
) -> Figure:
    """Fig. 5, 12, 14: the norm of the error (log scale) and the joint-limit cost H per iteration."""
    plt = _plt()
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(6.5, 5.5), sharex=True)
    for run, style in zip(runs, _styles(runs, labels, solid), strict=True):
        trace = run.solution.trace
        top.semilogy(trace["error"], **style)
        bottom.plot(trace["joint_limit_cost"], **style)
    top.axhline(tol, color="black", lw=0.8, ls=":")
    top.set_ylabel("|e| (m and rad together)")
    bottom.set_ylabel("H")
    bottom.set_xlabel("iteration")
    top.set_title(title)
    top.legend(fontsize=7, ncol=2)
    figure.tight_layout()
    return figure


def joints(
    runs: Sequence[Any],
    robot: basepose.Robot,
    *,
    labels: Sequence[str] | None = None,
    solid: Callable[[Any], bool] | None = None,
    title: str = "",
) -> Figure:
    """Fig. 13, 15: every bounded joint's position per iteration, its limits as black lines."""
    plt = _plt()
    bounded = [i for i in range(robot.dof) if np.isfinite(robot.lower[i])]
    columns = 2
    rows = (len(bounded) + columns - 1) // columns
    figure, axes = plt.subplots(rows, columns, figsize=(8.0, 1.6 * rows), sharex=True)
    styles = _styles(runs, labels, solid)
    for ax, joint in zip(axes.flat, bounded, strict=False):
        for run, style in zip(runs, styles, strict=True):
            ax.plot(run.solution.trace["q"][:, joint], **style)
        ax.axhline(robot.lower[joint], color="black", lw=1.0)
        ax.axhline(robot.upper[joint], color="black", lw=1.0)
        ax.set_title(robot.joint_names[joint].removesuffix("_joint_left"), fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes.flat[len(bounded) :]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("iteration", fontsize=8)
    axes.flat[0].legend(fontsize=6, ncol=2)
    figure.suptitle(title)
    figure.tight_layout()
    return figure


def initial_samples(scene: Scene, initial: basepose.InitialPose, ax: Axes | None = None) -> Figure:
    """Fig. 16: the circle samples around the object; red in collision, yellow feasible, green
    the chosen one (the most clearance)."""
    figure, ax = _axes(ax)
    _costmap(ax, scene)
    samples = initial.samples
    for i in range(len(samples)):
        pose = (samples.x[i], samples.y[i], samples.theta[i])
        if i == initial.chosen:
            continue
        _arrow(ax, pose, "gold" if samples.free[i] else "red", length=0.15, ec="0.2", lw=0.3)
    _arrow(ax, initial.pose, "limegreen", length=0.15, ec="darkgreen", lw=0.5)
    x, y = scene.object_xyz[:2]
    r = initial.radius
    x_lo, x_hi, y_lo, y_hi = scene.costmap.extent
    ax.set_xlim(max(x_lo, x - 3 * r), min(x_hi, x + 3 * r))
    ax.set_ylim(max(y_lo, y - 3 * r), min(y_hi, y + 3 * r))
    free = int(np.sum(samples.free))
    ax.set_title(f"{scene.name}: {len(samples)} circle samples, {free} free; green: chosen")
    return figure


@cache
def _link_chains(urdf: str, tip: str) -> tuple[basepose.Robot, ...]:
    """One fixed-base robot per link of the chain in ``urdf`` (a ``Robot.to_urdf()``, whose
    DoFs are the whole-body robot's, base first), root to ``tip``."""
    import xml.etree.ElementTree as ET

    links = [link.get("name", "") for link in ET.fromstring(urdf).iter("link")]
    chains = []
    for link in links:
        try:
            chains.append(basepose.Robot.from_urdf(urdf, link, base="fixed"))
        except basepose.UrdfError:
            continue  # a link before the first movable joint has no chain of its own
    return tuple(c for c in chains if c.tip_link != tip) + tuple(c for c in chains if c.tip_link == tip)


def chain_points(robot: basepose.Robot, q: np.ndarray) -> np.ndarray:
    """The (x, y, z) of every link of ``robot``'s chain (after its first movable joint; for a
    planar base, from the URDF root on, not the virtual links between ``base_x`` and
    ``base_theta``) at configuration ``q``, root to tip, in the map frame: any robot, from FK of
    the chain's prefixes."""
    q = np.asarray(q, dtype=float)
    first = 3 if robot.base == "planar" else 0
    return np.array(
        [
            chain.fk(q[: chain.dof])[:3, 3]
            for chain in _link_chains(robot.to_urdf(), robot.tip_link)
            if chain.dof >= first
        ]
    )


def _footprint(ax: Axes, robot: basepose.Robot, pose: Sequence[float] | np.ndarray) -> None:
    """The robot's base footprint at ``pose`` (nothing when the URDF gives none)."""
    from matplotlib.patches import Polygon

    try:
        outline = robot.base_footprint()
    except basepose.UrdfError:
        return
    x, y, theta = pose
    c, s = np.cos(theta), np.sin(theta)
    ax.add_patch(
        Polygon(
            outline @ np.array([[c, s], [-s, c]]) + [x, y],
            closed=True,
            fc="0.85",
            ec="0.1",
            lw=1.2,
            alpha=0.9,
            label="base footprint",
        )
    )


def _approach(ax: Axes, pose: np.ndarray, colour: str, label: str) -> None:
    """The approach direction of a 4x4 pose (its x axis in the ground plane) as an arrow to it."""
    direction = pose[:2, 0] / max(float(np.linalg.norm(pose[:2, 0])), 1e-9)
    tail = pose[:2, 3] - 0.35 * direction
    ax.annotate(
        "",
        xy=(pose[0, 3], pose[1, 3]),
        xytext=(tail[0], tail[1]),
        arrowprops={"arrowstyle": "->", "color": colour, "lw": 2},
    )
    if label:
        ax.plot([], [], color=colour, lw=2, label=label)


def solution(
    robot: basepose.Robot,
    result: basepose.Solution,
    *,
    costmap: basepose.Costmap | None = None,
    target: np.ndarray | None = None,
    start: np.ndarray | None = None,
    ax: Axes | None = None,
    title: str | None = None,
) -> Figure:
    """Any robot's solution from above: its base footprint and heading at the solved base pose,
    its chain from the root to the tip, the tip's approach direction, the target's (given), the
    start's base pose (given, or the first row of a recorded trace), on the costmap (given),
    zoomed to the robot and the target, with a legend and axes in metres.

    Args:
        robot: The robot that was solved.
        result: Its ``Solution``.
        costmap: The (inflated) costmap of the solve, drawn free / inflated / obstacle.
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
    figure, ax = _axes(ax)
    if costmap is not None:
        _grid(ax, costmap)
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
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return figure


def top_view(
    scene: Scene,
    run: Any,
    *,
    grasp_runs: Sequence[Any] | None = None,
    ax: Axes | None = None,
    title: str | None = None,
) -> Figure:
    """A top view of the scene's robot at the run's final configuration over the costmap: the base
    footprint at the base pose, the chain from the root to the tip, the tip's approach direction;
    with ``grasp_runs`` the other runs' grasp vectors (yellow) and the solved one (green), as the
    paper's Fig. 11."""
    figure, ax = _axes(ax)
    _costmap(ax, scene)
    q = run.solution.q
    x, y, theta = run.solution.base_pose
    _footprint(ax, scene.robot, (x, y, theta))
    _arrow(ax, (x, y, theta), "limegreen", ec="darkgreen", lw=0.5)
    arm = chain_points(scene.robot, q)
    ax.plot(arm[:, 0], arm[:, 1], "-o", color="navy", lw=2.5, ms=3, label="chain, root to tip")
    tip = scene.robot.fk(q)
    for other in grasp_runs or ():
        if other is not run:
            _approach(ax, scene.targets[other.label], "gold", "")
    if grasp_runs:
        ax.plot([], [], color="gold", lw=2, label="grasp vectors")
    _approach(ax, tip, "limegreen", "approach (tip)")
    pad = 1.2
    x_lo, x_hi, y_lo, y_hi = scene.costmap.extent
    ax.set_xlim(max(x_lo, min(x, tip[0, 3]) - pad), min(x_hi, max(x, tip[0, 3]) + pad))
    ax.set_ylim(max(y_lo, min(y, tip[1, 3]) - pad), min(y_hi, max(y, tip[1, 3]) + pad))
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(
        title
        or f"{scene.name}: {scene.robot.name} at the solution ({run.label}), base "
        f"({x:.2f}, {y:.2f}, {np.degrees(theta):.0f} deg)",
        fontsize=9,
    )
    return figure


def placement_map(
    costmap: basepose.Costmap, columns: dict[str, np.ndarray], title: str = "base placement"
) -> Figure:
    """The base-placement map of ``basepose batch``: one panel per target height, the map in grey
    (obstacles black, unknown mid-grey), each wall target a dot coloured by the joint-limit cost
    of its solution where it converged, a red cross where it did not.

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
    aspect = (extent[3] - extent[2]) / max(extent[1] - extent[0], 1e-9)
    width = 5.0
    figure, axes = plt.subplots(
        1,
        max(len(heights), 1),
        figsize=(width * max(len(heights), 1) + 1.5, width * aspect + 0.8),
        squeeze=False,
        layout="constrained",
    )
    occupancy = costmap.occupancy
    image = np.where(occupancy < 0, 1, np.where(occupancy >= 65, 2, 0))
    converged = columns["converged"]
    cost = columns["joint_limit_cost"]
    solved_cost = cost[converged]
    vmax = float(solved_cost.max()) if solved_cost.size else 1.0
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
        size = max(2.0, 2000.0 / max(int(level.sum()), 1))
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
            columns["target_x"][bad], columns["target_y"][bad], s=size * 2, c="red", marker="x", lw=0.8
        )
        ax.set_title(f"height {height:.2f} m: {int(good.sum())}/{int(level.sum())} reachable", fontsize=10)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    if scatter is not None:
        figure.colorbar(scatter, ax=list(axes[0]), label="joint-limit cost H (converged)", shrink=0.8)
    figure.suptitle(f"{title}: converged (coloured by joint-limit cost) and not (red x)", fontsize=11)
    return figure


def _zoom(ax: Axes, costmap: basepose.Costmap | None, points: np.ndarray, pad: float) -> None:
    """Limits around ``points`` (N, 2), within the costmap when there is one."""
    lo, hi = points.min(axis=0) - pad, points.max(axis=0) + pad
    if costmap is not None:
        x0, x1, y0, y1 = costmap.extent
        lo, hi = np.maximum(lo, (x0, y0)), np.minimum(hi, (x1, y1))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])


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
    converged, numbered by its rank; a red cross where it did not), each candidate's target and
    approach, and the chosen one marked: its base footprint, heading (green) and chain.

    Args:
        candidates: The candidates given to ``solve_best``.
        result: The ``Choice`` it returned.
        costmap: The (inflated) costmap of the call, drawn free / inflated / obstacle.
        labels: A label per candidate for the legend of the chosen one; None numbers them.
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
    figure, ax = _axes(ax, (7.0, 5.5))
    if costmap is not None:
        _grid(ax, costmap)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    names = list(labels) if labels is not None else [f"candidate {i}" for i in range(len(candidates))]
    rank = {index: place for place, index in enumerate(result.ranking)}
    best = result.best_solution
    if result.best is not None and best is not None and best.base_pose is not None:
        _footprint(ax, candidates[result.best].robot, best.base_pose)
    shown = []
    for i, (candidate, solution) in enumerate(zip(candidates, result.solutions, strict=True)):
        target = candidate.target
        _approach(ax, target, "gold", "")
        shown.append(target[:2, 3])
        if solution is None or solution.base_pose is None:
            continue
        pose = solution.base_pose
        shown.append(pose[:2])
        if i == result.best:
            continue
        if i in rank:
            _arrow(ax, pose, "gold", ec="0.3", lw=0.4)
            ax.annotate(
                str(rank[i] + 1), (pose[0], pose[1]), fontsize=7, xytext=(3, 3), textcoords="offset points"
            )
        else:
            ax.plot(*pose[:2], "x", color="red", ms=7, mew=1.5)
    ax.plot([], [], color="gold", lw=3, label="converged candidates (rank)")
    ax.plot([], [], "x", color="red", label="not converged")
    if result.best is not None and best is not None and best.base_pose is not None:
        robot = candidates[result.best].robot
        _arrow(ax, best.base_pose, "limegreen", ec="darkgreen", lw=0.5)
        points = chain_points(robot, best.q)
        ax.plot(points[:, 0], points[:, 1], "-o", color="navy", lw=2.0, ms=3, label="chosen: chain")
        ax.plot([], [], color="limegreen", lw=3, label=f"chosen: {names[result.best]}")
        _approach(ax, robot.fk(best.q), "limegreen", "")
    _zoom(ax, costmap, np.vstack(shown), 0.8)
    heading = "no candidate converged" if result.best is None else f"chosen: {names[result.best]}"
    ax.set_title(
        title or f"{len(candidates)} candidates, {len(result.ranking)} ranked; {heading}", fontsize=9
    )
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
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
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return figure


def _target_yaw(scene: Scene, label: str) -> float:
    """The approach yaw (rad) of a scene's target: the direction of its x axis in the ground plane."""
    target = scene.targets[label]
    return float(np.arctan2(target[1, 0], target[0, 0]))


def _shape_points(shape: basepose.PosedShape) -> np.ndarray:
    """Points in the map frame whose convex hull is (or contains) the shape: a box's corners,
    circles around a cylinder's ends, rings on a sphere or a capsule's ends, a hull's vertices."""
    angles = np.linspace(0.0, 2.0 * np.pi, 24, endpoint=False)
    circle = np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=1)

    def ball(radius: float, z: float) -> np.ndarray:
        rings = [
            circle * radius * np.sin(polar) + [0.0, 0.0, z + radius * np.cos(polar)]
            for polar in np.linspace(0.0, np.pi, 9)
        ]
        return np.concatenate(rings)

    if shape.kind == "box":
        size = np.asarray(shape.dimensions)
        local = (
            np.array([[sx, sy, sz] for sx in (-0.5, 0.5) for sy in (-0.5, 0.5) for sz in (-0.5, 0.5)]) * size
        )
    elif shape.kind == "cylinder":
        radius, length = shape.dimensions
        local = np.concatenate([circle * radius + [0.0, 0.0, z] for z in (-length / 2, length / 2)])
    elif shape.kind == "sphere":
        local = ball(shape.dimensions[0], 0.0)
    elif shape.kind == "capsule":
        radius, length = shape.dimensions
        local = np.concatenate([ball(radius, -length / 2), ball(radius, length / 2)])
    else:
        assert shape.vertices is not None
        local = shape.vertices
    pose = shape.pose
    return local @ pose[:3, :3].T + pose[:3, 3]


def _turn(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    """The z of (b - a) x (c - a): positive for a left turn."""
    return float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))


def _outline(points: np.ndarray) -> np.ndarray:
    """The convex hull of 2-D points, counter-clockwise (Andrew's monotone chain)."""
    unique = np.unique(points, axis=0)
    if len(unique) < 3:
        return unique

    def half(ordered: np.ndarray) -> list[np.ndarray]:
        chain: list[np.ndarray] = []
        for p in ordered:
            while len(chain) >= 2 and _turn(chain[-2], chain[-1], p) <= 0:
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(unique), half(unique[::-1])
    return np.array(lower[:-1] + upper[:-1])


def _collision_axes(
    side: Axes,
    top: Axes,
    robot: basepose.Robot,
    q: np.ndarray,
    scene: basepose.Scene | None,
    pairs: int,
    margin: float,
) -> basepose.Contact | None:
    """Draws the shapes and the closest pairs of ``collision_view`` into ``side`` and ``top``;
    returns the nearest pair."""
    from matplotlib.patches import Polygon

    shapes = [(s, "tab:blue") for s in robot.collision_shapes(q)]
    if scene is not None:
        shapes += [(s, "0.55") for s in scene.shapes()]
    constant = {(a, b) for a, b, _ in robot.constant_collision_pairs}
    reach = max(margin, 100.0)
    checked = sorted(
        (c for c in robot.collisions(q, scene, margin=reach) if (c.a, c.b) not in constant),
        key=lambda c: c.distance,
    )
    nearest = checked[0] if checked else None
    contacts = [c for c in checked if c.distance <= margin][:pairs] or checked[:1]
    everything = np.concatenate([_shape_points(s) for s, _ in shapes])
    for ax, (i, j), labels in ((side, (0, 2), ("x (m)", "z (m)")), (top, (0, 1), ("x (m)", "y (m)"))):
        for shape, color in shapes:
            outline = _outline(_shape_points(shape)[:, [i, j]])
            ax.add_patch(Polygon(outline, closed=True, fc=color, ec="0.15", lw=0.4, alpha=0.35))
        for contact in contacts:
            a, b = contact.point_a[[i, j]], contact.point_b[[i, j]]
            color = "red" if contact.distance < 0.0 else "darkorange"
            ax.plot([a[0], b[0]], [a[1], b[1]], "-o", color=color, lw=1.5, ms=3)
            middle = (a + b) / 2
            ax.annotate(
                f"{contact.a} / {contact.b}: {1e3 * contact.distance:.0f} mm",
                xy=(float(middle[0]), float(middle[1])),
                fontsize=6,
                color=color,
                xytext=(4, 4),
                textcoords="offset points",
            )
        low, high = everything[:, [i, j]].min(axis=0), everything[:, [i, j]].max(axis=0)
        pad = 0.05 * float(np.max(high - low))
        ax.set_xlim(low[0] - pad, high[0] + pad)
        ax.set_ylim(low[1] - pad, high[1] + pad)
        ax.set_aspect("equal")
        ax.set_xlabel(labels[0])
        ax.set_ylabel(labels[1])
        ax.grid(True, lw=0.3, alpha=0.5)
    return nearest


def _nearest_text(nearest: basepose.Contact | None) -> str:
    return "" if nearest is None else f"nearest: {nearest.a} / {nearest.b} at {1e3 * nearest.distance:.0f} mm"


def collision_view(
    robot: basepose.Robot,
    q: Any,
    scene: basepose.Scene | None = None,
    *,
    pairs: int = 5,
    margin: float = 0.1,
) -> Figure:
    """The robot's collision shapes (blue; meshes by their convex hulls) and the scene's
    obstacles (grey) at configuration ``q``, from the side (x-z) and from above (x-y), with the
    ``pairs`` closest checked pairs within ``margin`` marked by the segment between their witness
    points (red where they overlap, orange otherwise) and their distance; the nearest pair is
    marked whatever its distance. Pairs whose distance no configuration changes
    (``Robot.constant_collision_pairs``) are left out, as ``Solution.min_distance`` leaves them."""
    q = np.asarray(q, dtype=float)
    figure, (side, top) = _plt().subplots(1, 2, figsize=(12.0, 5.5))
    nearest = _collision_axes(side, top, robot, q, scene, pairs, margin)
    side.set_title(f"{robot.name} from the side", fontsize=9)
    where = _nearest_text(nearest)
    top.set_title(f"{robot.name} from above" + (f"; {where}" if where else ""), fontsize=9)
    return figure


def collision_comparison(
    robot: basepose.Robot,
    answers: Sequence[tuple[str, Any]],
    scene: basepose.Scene,
    *,
    title: str = "",
    pairs: int = 3,
    margin: float = 0.05,
) -> Figure:
    """``collision_view`` of several answers, one row each (side view left, top view right):
    ``answers`` are ``(label, q)``, such as the collision-unaware and the collision-aware answer
    to one grasp."""
    figure, axes = _plt().subplots(len(answers), 2, figsize=(12.0, 5.0 * len(answers)), squeeze=False)
    for (label, q), (side, top) in zip(answers, axes, strict=True):
        nearest = _collision_axes(side, top, robot, np.asarray(q, dtype=float), scene, pairs, margin)
        side.set_title(f"{label}: from the side", fontsize=9)
        top.set_title(f"{label}: from above; {_nearest_text(nearest)}", fontsize=9)
    if title:
        figure.suptitle(title, fontsize=10)
    figure.tight_layout()
    return figure
