"""The paper's figures: the costmap with initial and final base poses (Fig. 4), |e| and H per
iteration (Figs. 5, 12, 14), joint positions against their limits (Figs. 13, 15), the circle
samples (Fig. 16) and the top view of AMIGO.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

import basepose
from basepose.plot._base import (
    _approach,
    _arrow,
    _axes,
    _costmap,
    _footprint,
    _grid,
    _plt,
    _styles,
    chain_points,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from basepose.scenarios import Scenario


def costmap_poses(
    scene: Scenario | basepose.Costmap,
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


def initial_samples(scene: Scenario, initial: basepose.InitialPose, ax: Axes | None = None) -> Figure:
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


def top_view(
    scene: Scenario,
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
