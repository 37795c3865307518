"""The paper's figures, drawn with matplotlib (``pip install basepose[plot]``).

One function per figure; each returns a ``matplotlib.figure.Figure`` and :func:`save` writes it as a
PNG. matplotlib is imported when a function is called, so ``import basepose`` does not need it.
The functions take what :mod:`basepose.scenarios` and :mod:`basepose.reproduce` produce: a
``Scene`` and runs with ``label``, ``start`` (the initial base pose) and ``solution`` (a
:class:`basepose.Solution` solved with ``record=True``).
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

__all__ = ["costmap_poses", "convergence", "joints", "initial_samples", "top_view", "collision_view", "save"]

#: The arm links drawn in the top view, from the shoulder to the gripper (AMIGO's left arm).
ARM_LINKS = (
    "amigo/shoulder_mount_left",
    "amigo/fore_arm_left",
    "amigo/hand_left",
    "amigo/grippoint_left",
)
ARROW = 0.3  # m, the length of a base-pose arrow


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


def _costmap(ax: Axes, scene: Scene) -> None:
    """The costmap as in the paper's Fig. 1 and 4: free blue, inflated obstacles red, obstacles
    of the map black, furniture outlined (dashed where it is not in the costmap)."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Rectangle

    costmap, obstacles = scene.costmap, scene.obstacles
    res = costmap.resolution
    x0, y0 = costmap.origin
    xs = x0 + (np.arange(costmap.width) + 0.5) * res
    ys = y0 + (np.arange(costmap.height) + 0.5) * res
    gx, gy = np.meshgrid(xs, ys)
    free = costmap.is_free(gx, gy)
    occupied = ~obstacles.is_free(gx, gy)
    image = np.where(occupied, 2, np.where(free, 0, 1))
    extent = scene.costmap.extent
    ax.imshow(
        image,
        origin="lower",
        extent=extent,
        cmap=ListedColormap(["#c6dbef", "#fb6a4a", "black"]),
        vmin=0,
        vmax=2,
        interpolation="nearest",
    )
    for rect in scene.furniture:
        if rect.label == "leg":
            continue
        ax.add_patch(
            Rectangle((rect.x0, rect.y0), rect.width, rect.height, fill=False, ls="--", lw=1.0, ec="0.3")
        )
    ax.plot(*scene.object_xyz[:2], "o", color="darkred", ms=6, mec="white", label="object")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _arrow(ax: Axes, pose: Sequence[float], color: str, length: float = ARROW, **kwargs: Any) -> None:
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


def costmap_poses(scene: Scene, runs: Sequence[Any], ax: Axes | None = None) -> Figure:
    """Fig. 4: the costmap with every run's initial (red) and optimised (green) base pose."""
    figure, ax = _axes(ax)
    _costmap(ax, scene)
    for run in runs:
        _arrow(ax, run.start, "red")
        _arrow(ax, run.solution.base_pose, "limegreen", ec="darkgreen", lw=0.5)
    ax.set_title(f"{scene.name} scene ({scene.section}): initial (red) and optimised (green) base poses")
    return figure


def _styles(
    runs: Sequence[Any], labels: Sequence[str] | None, solid: Callable[[Any], bool] | None
) -> list[dict]:
    plt = _plt()
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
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
    top.set_ylabel("|e|")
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
def _link_robot(tip: str) -> basepose.Robot:
    return basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), tip)


def arm_points(q: np.ndarray) -> np.ndarray:
    """The (x, y, z) of AMIGO's left-arm links (``ARM_LINKS``) at whole-body configuration ``q``:
    FK of per-link chains, whose DoFs are a prefix of the gripper chain's."""
    points = []
    for link in ARM_LINKS:
        robot = _link_robot(link)
        points.append(robot.fk(q[: robot.dof])[:3, 3])
    return np.array(points)


def top_view(
    scene: Scene, run: Any, *, grasp_runs: Sequence[Any] | None = None, ax: Axes | None = None
) -> Figure:
    """A top view of AMIGO at the run's final configuration over the costmap: the base footprint
    at the base pose, the left arm from the shoulder to the gripper, the gripper's approach
    direction; with ``grasp_runs`` the fixed grasp vectors (yellow) and the solved one (green), as
    the paper's Fig. 11."""
    from matplotlib.patches import Polygon

    figure, ax = _axes(ax)
    _costmap(ax, scene)
    q = run.solution.q
    x, y, theta = run.solution.base_pose
    c, s = np.cos(theta), np.sin(theta)
    footprint = scene.robot.base_footprint() @ np.array([[c, s], [-s, c]]) + [x, y]
    ax.add_patch(Polygon(footprint, closed=True, fc="0.85", ec="0.1", lw=1.2, alpha=0.9))
    _arrow(ax, (x, y, theta), "limegreen", ec="darkgreen", lw=0.5)
    arm = arm_points(q)
    ax.plot(arm[:, 0], arm[:, 1], "-o", color="navy", lw=2.5, ms=3, label="left arm")
    tip = scene.robot.fk(q)
    if grasp_runs is not None:
        for other in grasp_runs:
            if other is run:
                continue
            approach = _target_yaw(scene, other.label)
            ax.annotate(
                "",
                xy=scene.object_xyz[:2],
                xytext=scene.object_xyz[:2] - 0.35 * np.array([np.cos(approach), np.sin(approach)]),
                arrowprops={"arrowstyle": "->", "color": "gold", "lw": 2},
            )
    direction = tip[:2, 0] / max(np.linalg.norm(tip[:2, 0]), 1e-9)
    ax.annotate(
        "",
        xy=tip[:2, 3],
        xytext=tip[:2, 3] - 0.35 * direction,
        arrowprops={"arrowstyle": "->", "color": "limegreen", "lw": 2},
    )
    pad = 1.2
    x_lo, x_hi, y_lo, y_hi = scene.costmap.extent
    ax.set_xlim(max(x_lo, min(x, tip[0, 3]) - pad), min(x_hi, max(x, tip[0, 3]) + pad))
    ax.set_ylim(max(y_lo, min(y, tip[1, 3]) - pad), min(y_hi, max(y, tip[1, 3]) + pad))
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(
        f"{scene.name}: AMIGO at the solution ({run.label}), base "
        f"({x:.2f}, {y:.2f}, {np.degrees(theta):.0f} deg)",
        fontsize=9,
    )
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
    marked whatever its distance."""
    from matplotlib.patches import Polygon

    q = np.asarray(q, dtype=float)
    plt = _plt()
    figure, (side, top) = plt.subplots(1, 2, figsize=(12.0, 5.5))
    shapes = [(s, "tab:blue") for s in robot.collision_shapes(q)]
    if scene is not None:
        shapes += [(s, "0.55") for s in scene.shapes()]
    contacts = sorted(robot.collisions(q, scene, margin=margin), key=lambda c: c.distance)[:pairs]
    nearest = robot.min_distance(q, scene)
    if not contacts and nearest is not None:
        contacts = [nearest]
    everything = np.concatenate([_shape_points(s) for s, _ in shapes])
    for ax, (i, j), labels in ((side, (0, 2), ("x (m)", "z (m)")), (top, (0, 1), ("x (m)", "y (m)"))):
        for shape, color in shapes:
            outline = _outline(_shape_points(shape)[:, [i, j]])
            ax.add_patch(Polygon(outline, closed=True, fc=color, ec="0.15", lw=0.4, alpha=0.35))
        for contact in contacts:
            a, b = contact.point_a[[i, j]], contact.point_b[[i, j]]
            color = "red" if contact.distance < 0.0 else "darkorange"
            ax.plot([a[0], b[0]], [a[1], b[1]], "-o", color=color, lw=1.5, ms=3)
            ax.annotate(
                f"{contact.a} / {contact.b}: {1e3 * contact.distance:.0f} mm",
                xy=(a + b) / 2,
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
    side.set_title(f"{robot.name} from the side", fontsize=9)
    where = (
        "" if nearest is None else f"; nearest: {nearest.a} / {nearest.b} at {1e3 * nearest.distance:.0f} mm"
    )
    top.set_title(f"{robot.name} from above{where}", fontsize=9)
    return figure
