"""``basepose demo``: one of the paper's scenes, a collision scene solved without and with its
furniture, or the approach scene solved without and with a straight approach.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

import numpy as np

import basepose
from basepose import reproduce, scenarios
from basepose.cli._common import (
    _collision_text,
    _pose_text,
    _printable,
    _solution_line,
    _timed,
    _view_path,
    _write_view,
)
from basepose.reproduce import collisions
from basepose.scenarios import collision as collision_scenes

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def _collision_demo(args: argparse.Namespace) -> int:
    """``basepose demo`` of a collision scene: the unaware and the collision-aware answer."""
    view_path = _view_path(args.view)
    scene = collision_scenes.COLLISION_SCENES[args.scene]()
    print(f"{scene.name} scene (collision-aware solve): {scene.description}")
    run, seconds = _timed(collisions.run_collision_scene, scene)
    margin = basepose.SolverOptions().collision_margin
    for label, solution, checked in (("unaware", run.unaware, False), ("aware", run.aware, True)):
        print(_solution_line(label, solution, scene=checked))
        refused = run.colliding(solution)
        text = _collision_text(refused, run.nearest(solution), margin, solver=checked)
        print(f"    whole body: {text}")
    print(
        f"aware: {run.aware.restarts} restarts, {run.aware.collision_queries} collision queries; "
        f"{1e3 * seconds:.1f} ms for both solves"
    )
    if view_path is not None:
        _write_view(
            view_path, scene.robot, run.aware, scene=scene.scene, costmap=scene.costmap, target=scene.target
        )
    if args.plot:
        from basepose import plot

        (figure,) = collisions.collision_figures({scene.name: run}).values()
        path = plot.save(figure, args.plot)
        print(f"figure written to {_printable(path.resolve())}")
    return 0


def _approach_demo(args: argparse.Namespace) -> int:
    """``basepose demo approach``: the plain answer, whose straight approach is blocked, and the
    answer with the approach."""
    from basepose.reproduce import approach

    view_path = _view_path(args.view)
    scene = collision_scenes.approach_shelf()
    print(
        f"{scene.name} scene (collision-aware solve, approach {collision_scenes.APPROACH} m): {scene.description}"
    )
    run, seconds = _timed(approach.run_approach_scene, scene)
    print(_solution_line("without approach", run.plain, scene=True))
    verdict = "blocked" if run.plain_path is None else f"{len(run.plain_path)} configurations"
    print(f"    its straight approach (base held): {verdict}")
    print(_solution_line("with approach", run.solution, scene=True))
    if run.solution.approach_path is not None:
        print(f"    approach path: {len(run.solution.approach_path)} configurations, one base pose")
    print(
        f"with approach: {run.solution.restarts} restarts, {run.solution.collision_queries} collision queries; "
        f"{1e3 * seconds:.1f} ms for both solves"
    )
    if view_path is not None:
        _write_view(
            view_path,
            scene.robot,
            run.solution,
            scene=scene.scene,
            costmap=scene.costmap,
            target=scene.target,
        )
    if args.plot:
        from basepose import plot

        path = plot.save(approach.approach_figure(run), args.plot)
        print(f"figure written to {_printable(path.resolve())}")
    return 0 if run.solution.converged else 1


def _demo(args: argparse.Namespace) -> int:
    if args.scene == "approach":
        return _approach_demo(args)
    if args.scene not in scenarios.SCENES:
        return _collision_demo(args)
    view_path = _view_path(args.view)
    scene = scenarios.SCENES[args.scene]()
    shown: reproduce.Run | None = None
    print(f"{scene.name} scene (paper section {scene.section}): {scene.description}")
    figure = None
    if args.scene == "table":
        runs, seconds = _timed(reproduce.run_table, scene=scene)
        for i, run in enumerate(runs):
            print(_solution_line(f"start {i}", run.solution))
        its = [run.solution.iterations for run in runs]
        done = sum(run.solution.converged for run in runs)
        print(
            f"{done}/{len(runs)} starts converged, iterations median {int(np.median(its))}, max {max(its)} "
            f"(paper: within 80); {1e3 * seconds:.1f} ms for all {len(runs)} solves"
        )
        if args.plot:
            figure = _table_figure(scene, runs)
        shown = runs[0]
    elif args.scene == "corner":
        runs, seconds = _timed(reproduce.run_corner, scene=scene)
        for run in runs:
            print(_solution_line(run.label, run.solution))
        fixed = sum(run.solution.iterations for run in runs if run.label != "yaw free")
        free = next(run for run in runs if run.label == "yaw free").solution.iterations
        print(
            f"4 fixed grasp vectors: 4 solves, {fixed} iterations; yaw free: 1 solve, {free} iterations "
            f"(paper: 89); {1e3 * seconds:.1f} ms for all {len(runs)} solves"
        )
        shown = next(run for run in runs if run.label == "yaw free")
        if args.plot:
            from basepose import plot

            figure = plot.convergence(
                runs, title="corner scene (III-C)", solid=lambda run: run.label == "yaw free"
            )
    elif args.scene == "sweep":
        runs, seconds = _timed(reproduce.run_sweep, scene=scene)
        gains = scene.parameters["joint_limit_gains"]
        for gain, run in zip(gains, runs, strict=True):
            print(_solution_line(f"gain {gain:g}", run.solution))
        print(f"{1e3 * seconds:.1f} ms for all {len(runs)} solves")
        default_gain = basepose.SolverOptions().joint_limit_gain
        shown = runs[list(gains).index(default_gain)] if default_gain in gains else runs[-1]
        if args.plot:
            from basepose import plot

            figure = plot.convergence(
                runs, labels=[f"gain {g:g}" for g in gains], title="joint-limit gain sweep (III-D)"
            )
    else:  # initial
        comparison, seconds = _timed(reproduce.run_initial)
        samples = comparison.initial.samples
        print(
            f"{len(samples)} circle samples at r = {comparison.initial.radius:.3f} m, {int(np.sum(samples.free))} "
            f"free; chosen: {_pose_text(comparison.initial.pose)}"
        )
        print(_solution_line("circle start", comparison.circle.solution))
        its = [run.solution.iterations for run in comparison.random]
        print(
            f"  random starts    median {np.median(its):g}, max {max(its)} iterations over {len(its)} starts "
            f"({sum(run.solution.converged for run in comparison.random)} converged); {1e3 * seconds:.1f} ms"
        )
        shown = comparison.circle
        if args.plot:
            from basepose import plot

            figure = plot.initial_samples(scene, comparison.initial)
    if figure is not None:
        from basepose import plot

        path = plot.save(figure, args.plot)
        print(f"figure written to {_printable(path.resolve())}")
    if view_path is not None and shown is not None:
        _write_view(
            view_path,
            scene.robot,
            shown.solution,
            scene=scene.solids,
            costmap=scene.costmap,
            target=scene.targets[shown.label],
        )
    return 0


def _table_figure(scene: scenarios.Scenario, runs: list[reproduce.Run]) -> Figure:
    """The table demo's figure: Fig. 4 (costmap and base poses) beside the top view of AMIGO."""
    from basepose import plot
    from basepose.plot._base import _plt

    plt = _plt()
    figure, (left, right) = plt.subplots(1, 2, figsize=(12.0, 5.0))
    plot.costmap_poses(scene, runs, ax=left)
    left.set_title("initial (red) and optimised (green) base poses", fontsize=9)
    plot.top_view(scene, runs[0], ax=right)
    return figure
