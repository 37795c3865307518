"""The robot's collision shapes and the scene from the side and from above, with the closest pairs:
one answer, or several side by side.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, cast

import numpy as np

import basepose
from basepose.plot._base import _plt

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


def shape_points(shape: basepose.PosedShape) -> np.ndarray:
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


#: The closest pairs whose distance is written beside their segment (the nearest first); the
#: legend of the top view names every pair drawn.
LABELLED = 3
#: The font size (pt) of the distance labels and of the legend.
LABEL_SIZE = 6.5
#: The distance (pt) between the centres of two distance labels: a label and its box are about
#: 1.6 font sizes high, so they stay apart whatever the figure's layout.
LABEL_STEP = 2.2 * LABEL_SIZE


def _pair_text(contact: basepose.Contact) -> str:
    return f"{1e3 * contact.distance:.1f} mm: {contact.a} / {contact.b}"


def _pair_colour(contact: basepose.Contact) -> str:
    return "red" if contact.distance < 0.0 else "darkorange"


def _label_pairs(ax: Axes, contacts: Sequence[basepose.Contact], i: int, j: int) -> None:
    """Writes the distance of ``contacts`` (nearest first) in one column beside the nearest pair's
    segment, each label ``LABEL_STEP`` points under the one before (so no label overlaps another,
    whatever the layout), towards the middle of the axes, with a leader to the middle of its own
    segment; call after the limits are set."""
    from matplotlib.transforms import offset_copy

    if not contacts:
        return
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    middles = [(c.point_a[[i, j]] + c.point_b[[i, j]]) / 2 for c in contacts]
    anchor = middles[0]
    right = (anchor[0] - x0) / (x1 - x0) < 0.5
    above = (anchor[1] - y0) / (y1 - y0) < 0.6
    dx = 14.0 if right else -14.0
    first = 14.0 + LABEL_STEP * (len(contacts) - 1) if above else -14.0
    figure = cast("Figure", ax.figure)
    for k, (contact, middle) in enumerate(zip(contacts, middles, strict=True)):
        colour = _pair_colour(contact)
        place = offset_copy(ax.transData, fig=figure, x=dx, y=first - k * LABEL_STEP, units="points")
        ax.annotate(
            f"{1e3 * contact.distance:.1f} mm",
            xy=(float(middle[0]), float(middle[1])),
            xytext=(float(anchor[0]), float(anchor[1])),
            textcoords=place,
            ha="left" if right else "right",
            va="center",
            fontsize=LABEL_SIZE,
            color=colour,
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": colour, "lw": 0.5, "alpha": 0.85},
            arrowprops={"arrowstyle": "-", "color": colour, "lw": 0.6, "shrinkA": 0, "shrinkB": 2},
            zorder=5,
        )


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

    # The furniture first and fainter, the robot over it, the pairs on top.
    shapes = [(s, "0.6", 0.2, 1.0) for s in scene.shapes()] if scene is not None else []
    shapes += [(s, "tab:blue", 0.35, 2.0) for s in robot.collision_shapes(q)]
    constant = {(a, b) for a, b, _ in robot.constant_collision_pairs}
    reach = max(margin, 100.0)
    checked = sorted(
        (c for c in robot.collisions(q, scene, margin=reach) if (c.a, c.b) not in constant),
        key=lambda c: c.distance,
    )
    nearest = checked[0] if checked else None
    contacts = [c for c in checked if c.distance <= margin][:pairs] or checked[:1]
    everything = np.concatenate([shape_points(s) for s, *_ in shapes])
    for ax, (i, j), labels in ((side, (0, 2), ("x (m)", "z (m)")), (top, (0, 1), ("x (m)", "y (m)"))):
        for shape, colour, alpha, zorder in shapes:
            outline = _outline(shape_points(shape)[:, [i, j]])
            ax.add_patch(
                Polygon(outline, closed=True, fc=colour, ec="0.15", lw=0.4, alpha=alpha, zorder=zorder)
            )
        for contact in contacts:
            a, b = contact.point_a[[i, j]], contact.point_b[[i, j]]
            ax.plot(
                [a[0], b[0]],
                [a[1], b[1]],
                "-o",
                color=_pair_colour(contact),
                lw=1.5,
                ms=3,
                zorder=4,
                label=_pair_text(contact),
            )
        low, high = everything[:, [i, j]].min(axis=0), everything[:, [i, j]].max(axis=0)
        pad = 0.05 * float(np.max(high - low))
        ax.set_xlim(low[0] - pad, high[0] + pad)
        ax.set_ylim(low[1] - pad, high[1] + pad)
        ax.set_aspect("equal")
        ax.set_xlabel(labels[0])
        ax.set_ylabel(labels[1])
        ax.grid(True, lw=0.3, alpha=0.5)
        _label_pairs(ax, contacts[:LABELLED], i, j)
    top.legend(fontsize=LABEL_SIZE, loc="best", framealpha=0.85)
    return nearest


def _nearest_text(nearest: basepose.Contact | None) -> str:
    return "" if nearest is None else f"nearest: {nearest.a} / {nearest.b} at {1e3 * nearest.distance:.1f} mm"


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
    points (red where they overlap, orange otherwise), the distance of the ``LABELLED``
    nearest written beside them (apart from each other) and every pair named with its distance in
    the top view's legend. The nearest pair is marked whatever its distance. Pairs whose distance no configuration changes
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
