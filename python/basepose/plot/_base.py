"""What the figures share: matplotlib imported on first use, saving, the costmap, base-pose arrows,
footprints, the arm's chain and axes.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

import basepose

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from basepose.scenarios import Scenario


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
    occupied = costmap.occupied | costmap.unknown if obstacles is None else ~obstacles.is_free(gx, gy)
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


def _costmap(ax: Axes, scene: Scenario) -> None:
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


def _fit(figure: Figure, pad: float = 0.1) -> None:
    """Resizes ``figure`` to the bounding box of what it draws (plus ``pad`` inches), each axes kept
    at its place and size in inches: a plain ``figure.savefig(path)`` then holds everything
    (a legend beside the axes too), as ``savefig(..., bbox_inches="tight")`` would."""
    box = figure.get_tightbbox(figure.canvas.get_renderer())  # type: ignore[attr-defined]  # inches
    width, height = figure.get_size_inches()
    new_width, new_height = box.width + 2 * pad, box.height + 2 * pad
    for ax in figure.axes:
        place = ax.get_position(original=True)  # fractions of the figure
        ax.set_position(
            (
                (place.x0 * width - box.x0 + pad) / new_width,
                (place.y0 * height - box.y0 + pad) / new_height,
                place.width * width / new_width,
                place.height * height / new_height,
            )
        )
    figure.set_size_inches(new_width, new_height)


def _apart(
    ax: Axes, anchors: np.ndarray, texts: Sequence[str], away: Sequence[float], fontsize: float
) -> list[tuple[float, float]]:
    """Offsets (points) from ``anchors`` (N, 2, data) at which ``texts`` of ``fontsize`` do not
    overlap each other: each the first free place on rings around its anchor, starting in the
    direction ``away[k]`` (rad). Call after the limits are set; the offsets hold in any layout
    that keeps the axes' size."""
    ax.apply_aspect()
    figure = cast("Figure", ax.figure)
    points = ax.transData.transform(np.asarray(anchors, dtype=float)) * 72.0 / figure.dpi
    height = 1.3 * fontsize
    placed: list[tuple[float, float, float]] = []  # centre x, centre y, width
    offsets = []
    for point, text, angle in zip(points, texts, away, strict=True):
        width = 0.65 * fontsize * len(text) + 2.0
        rings = [
            (radius * np.cos(angle + turn), radius * np.sin(angle + turn))
            for radius in (9.0, 15.0, 22.0, 30.0)
            for turn in np.radians([0, 45, -45, 90, -90, 135, -135, 180])
        ]
        chosen = rings[-1]
        for dx, dy in rings:
            x, y = point[0] + dx, point[1] + dy
            if all(abs(x - px) >= (width + pw) / 2 or abs(y - py) >= height for px, py, pw in placed):
                chosen = (dx, dy)
                break
        placed.append((point[0] + chosen[0], point[1] + chosen[1], width))
        offsets.append((float(chosen[0]), float(chosen[1])))
    return offsets


def _legend(ax: Axes, own: bool) -> None:
    """The legend: right of the axes in a figure made here (``own``), the figure then fitted to
    what it draws (:func:`_fit`) so that a plain ``savefig`` shows the legend; in the axes'
    emptiest corner in axes given by the caller, whose figure is theirs to lay out."""
    if own:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
        figure = ax.get_figure()
        assert figure is not None
        _fit(cast("Figure", figure))
    else:
        ax.legend(fontsize=7, loc="best", framealpha=0.85)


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


def _zoom(ax: Axes, costmap: basepose.Costmap | None, points: np.ndarray, pad: float) -> None:
    """Limits around ``points`` (N, 2), within the costmap when there is one."""
    lo, hi = points.min(axis=0) - pad, points.max(axis=0) + pad
    if costmap is not None:
        x0, x1, y0, y1 = costmap.extent
        lo, hi = np.maximum(lo, (x0, y0)), np.minimum(hi, (x1, y1))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])


def _target_yaw(scene: Scenario, label: str) -> float:
    """The approach yaw (rad) of a scene's target: the direction of its x axis in the ground plane."""
    target = scene.targets[label]
    return float(np.arctan2(target[1, 0], target[0, 0]))
