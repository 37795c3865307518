"""The ``basepose`` command line.

  basepose demo table|corner|sweep|initial [--plot FILE] [--view FILE.html]   run one of the paper's scenes
  basepose demo desk|shelf|deep_table|corner_table [--plot FILE] [--view FILE.html]
                                                           a collision scene, unaware vs aware
  basepose solve --urdf FILE --tip LINK [--tip LINK ...] --target X Y Z QX QY QZ QW [--target ...]
                 [--map YAML] [--free AXIS ...] [--rank joint_limit_cost|travel|clearance]
                 [--from X Y] [--package-dir DIR ...] [--footprint X,Y X,Y X,Y ... | --radius R]
                 [--margin M] [--scene YAML] [--json] [--view FILE.html]
                 one solve, or the best of every tip x target
  basepose reproduce [--out DIR]                            REPRODUCTION.md's table and every figure
  basepose batch --urdf FILE --tip LINK --out FILE.npz|FILE.parquet [--map YAML] [--heights H ...]
                 [--spacing M] [--plot FILE] [--ray [ADDRESS]]   base poses along every wall of a map

Errors print ``basepose: <message>`` and exit with status 2 (never a traceback); a solve that does
not converge exits 1 and says why; Ctrl-C exits 130.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn, ParamSpec, TypeVar

import numpy as np

import basepose
from basepose import reproduce, scenarios
from basepose.reproduce import collisions
from basepose.scenarios import collision as collision_scenes
from basepose.types import Axis

if TYPE_CHECKING:
    from matplotlib.figure import Figure

P = ParamSpec("P")
T = TypeVar("T")

AXES = ("x", "y", "z", "roll", "pitch", "yaw")


class UsageError(Exception):
    """A bad command line: printed as ``basepose: <message>``, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


def _pose_text(pose: np.ndarray) -> str:
    return f"x {pose[0]:.3f} m, y {pose[1]:.3f} m, theta {np.degrees(pose[2]):.1f} deg"


def _solution_line(label: str, solution: basepose.Solution, seconds: float | None = None) -> str:
    state = "converged" if solution.converged else f"NOT converged ({solution.status})"
    base = "" if solution.base_pose is None else f", base {_pose_text(solution.base_pose)}"
    if base and not solution.converged:
        base += " (not a solution)"
    line = (
        f"  {label:16s} {state}, {solution.iterations:3d} iterations{base}, "
        f"|e_pos| {solution.position_error:.1e} m, |e_rot| {solution.rotation_error:.1e} rad, "
        f"H {solution.joint_limit_cost:.3f}"
    )
    if seconds is not None:
        line += f", {1e3 * seconds:.2f} ms"
    return line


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
    print(f"3D view written to {written}", file=sys.stderr if json_output else sys.stdout)


def _collision_demo(args: argparse.Namespace) -> int:
    """``basepose demo`` of a collision scene: the unaware and the collision-aware answer."""
    view_path = _view_path(args.view)
    scene = collision_scenes.COLLISION_SCENES[args.scene]()
    print(f"{scene.name} scene (collision-aware solve): {scene.description}")
    run, seconds = _timed(collisions.run_collision_scene, scene)
    for label, solution in (("unaware", run.unaware), ("aware", run.aware)):
        print(_solution_line(label, solution))
        hits = run.colliding(solution)
        nearest = run.nearest(solution)
        verdict = "in collision" if hits else "free"
        pair = (
            ""
            if nearest is None
            else f"; nearest {nearest.a} / {nearest.b} at {1e3 * nearest.distance:.1f} mm"
        )
        print(f"    whole body: {verdict}{pair}")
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
        print(f"figure written to {path.resolve()}")
    return 0


def _demo(args: argparse.Namespace) -> int:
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
        print(f"figure written to {path.resolve()}")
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


def _table_figure(scene: scenarios.Scene, runs: list[reproduce.Run]) -> Figure:
    """The table demo's figure: Fig. 4 (costmap and base poses) beside the top view of AMIGO."""
    from basepose import plot
    from basepose.plot._base import _plt

    plt = _plt()
    figure, (left, right) = plt.subplots(1, 2, figsize=(12.0, 5.0))
    plot.costmap_poses(scene, runs, ax=left)
    left.set_title("initial (red) and optimised (green) base poses", fontsize=9)
    plot.top_view(scene, runs[0], ax=right)
    return figure


def _target(values: list[float]) -> np.ndarray:
    x, y, z, qx, qy, qz, qw = values
    if not np.all(np.isfinite(values)):
        raise UsageError(f"--target must be finite, got {' '.join(f'{v:g}' for v in values)}")
    norm = float(np.sqrt(qx * qx + qy * qy + qz * qz + qw * qw))
    if abs(norm - 1.0) > 1e-3:
        raise UsageError(
            f"--target quaternion (qx qy qz qw) = ({qx:g}, {qy:g}, {qz:g}, {qw:g}) has norm {norm:g}, must be 1"
        )
    qx, qy, qz, qw = qx / norm, qy / norm, qz / norm, qw / norm
    target = np.eye(4)
    target[:3, :3] = [
        [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
        [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
        [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
    ]
    target[:3, 3] = [x, y, z]
    return target


def _closest_text(solution: basepose.Solution) -> str | None:
    """The nearest pair of a solve with a scene, for the text output; None without a scene."""
    if solution.min_distance is None or solution.closest_pair is None:
        return None
    a, b = solution.closest_pair
    return f"  closest pair     {a} - {b} at {solution.min_distance:.4f} m ({solution.collision_queries} collision queries)"


def _footprint_points(values: list[str]) -> np.ndarray:
    """``--footprint`` as an (N, 2) polygon: N >= 3 points written ``x,y`` (metres, base frame), in
    one or more arguments separated by spaces or semicolons."""
    points = []
    for value in " ".join(values).replace(";", " ").split():
        parts = value.split(",")
        try:
            point = [float(part) for part in parts]
        except ValueError:
            point = []
        if len(point) != 2:
            raise UsageError(f"--footprint takes points written x,y (metres), got {value!r}")
        points.append(point)
    if len(points) < 3:
        raise UsageError(f"--footprint needs at least 3 points x,y, got {len(points)}")
    return np.array(points)


def _footprint(args: argparse.Namespace, robot: basepose.Robot) -> basepose.Robot | float | np.ndarray:
    """What the map is inflated by: ``--footprint``, ``--radius``, or the robot's base footprint."""
    if args.footprint is not None:
        return _footprint_points(args.footprint)
    if args.radius is not None:
        return float(args.radius)
    return robot


def _solve(args: argparse.Namespace) -> int:
    view_path = _view_path(args.view)
    targets = [_target(values) for values in args.target]
    tips = list(dict.fromkeys(args.tip))
    if args.footprint is not None and args.radius is not None:
        raise UsageError("give the footprint as --footprint or as --radius, not both")
    footprint = None if args.footprint is None else _footprint_points(args.footprint)
    package_dirs = [Path(d) for d in args.package_dir]
    robots = [basepose.Robot.from_urdf(Path(args.urdf), tip, package_dirs=package_dirs) for tip in tips]
    robot = robots[0]
    scene = None if args.scene is None else basepose.Scene.from_file(Path(args.scene))
    costmap = None
    if args.map is not None:
        inflate_by = footprint if footprint is not None else _footprint(args, robot)
        costmap = basepose.Costmap.from_ros_map(Path(args.map)).inflate(inflate_by, args.margin)
    elif args.rank == "clearance":
        raise UsageError("--rank clearance needs --map")
    if args.rank == "travel" and args.start is None:
        raise UsageError("--rank travel needs --from X Y")
    reachable_from = None if args.start is None or costmap is None else tuple(args.start)
    free = sorted(set(args.free), key=AXES.index)
    if len(robots) * len(targets) > 1 or args.rank != "joint_limit_cost":
        return _solve_best(args, robots, targets, costmap, scene, free, reachable_from, view_path)
    target = targets[0]
    # The view draws the base's path, which a recorded solve keeps.
    options = basepose.SolverOptions(record=view_path is not None)
    solution, seconds = _timed(
        basepose.solve,
        robot,
        target,
        costmap=costmap,
        reachable_from=reachable_from,
        scene=scene,
        free=free,
        options=options,
    )
    if view_path is not None:
        _write_view(
            view_path, robot, solution, scene=scene, costmap=costmap, target=target, json_output=args.json
        )
    if args.json:
        print(
            json.dumps(
                {
                    "converged": solution.converged,
                    "status": solution.status,
                    "message": solution.message,
                    "iterations": solution.iterations,
                    "restarts": solution.restarts,
                    "base_pose": None if solution.base_pose is None else solution.base_pose.tolist(),
                    "q": solution.q.tolist(),
                    "joint_names": robot.joint_names,
                    "position_error": solution.position_error,
                    "rotation_error": solution.rotation_error,
                    "joint_limit_cost": solution.joint_limit_cost,
                    "costmap_queries": solution.costmap_queries,
                    "inflation_radius": None if costmap is None else costmap.inflation_radius,
                    "min_distance": solution.min_distance,
                    "closest_pair": None if solution.closest_pair is None else list(solution.closest_pair),
                    "collision_queries": solution.collision_queries,
                    "seconds": seconds,
                },
                indent=2,
            )
        )
    else:
        print(_solution_line(robot.tip_link, solution, seconds))
        closest = _closest_text(solution)
        if closest is not None:
            print(closest)
        if not solution.converged:
            print(f"  NOT a solution: {solution.message}; the closest configuration found:")
        for name, value in zip(robot.joint_names, solution.q, strict=True):
            print(f"    {name:28s} {value: .4f}")
    return 0 if solution.converged else 1


def _solve_best(
    args: argparse.Namespace,
    robots: list[basepose.Robot],
    targets: list[np.ndarray],
    costmap: basepose.Costmap | None,
    scene: basepose.Scene | None,
    free: list[Axis],
    reachable_from: tuple[float, ...] | None,
    view_path: Path | None,
) -> int:
    """``basepose solve`` with several tips or targets: every tip x target a candidate, the best
    by ``--rank`` (``--json``: every candidate; ``--view``: every candidate's base pose in 3D)."""
    pairs = [(robot, t) for robot in robots for t in range(len(targets))]
    candidates = [basepose.Candidate(robot, targets[t], free=free) for robot, t in pairs]
    choice, seconds = _timed(
        basepose.solve_best,
        candidates,
        costmap=costmap,
        reachable_from=reachable_from,
        scene=scene,
        rank=args.rank,
        current_base=None if args.start is None else tuple(args.start),
    )
    if view_path is not None:
        _write_view(
            view_path,
            robots[0],
            choice,
            scene=scene,
            costmap=costmap,
            candidates=candidates,
            json_output=args.json,
        )
    if args.json:
        rows = []
        for i, ((robot, t), solution) in enumerate(zip(pairs, choice.solutions, strict=True)):
            row: dict[str, object] = {
                "tip": robot.tip_link,
                "target": args.target[t],
                "status": choice.status[i],
                "message": choice.messages[i],
                "score": float(choice.scores[i]) if np.isfinite(choice.scores[i]) else None,
                "converged": solution is not None and solution.converged,
            }
            if solution is not None:
                row.update(
                    {
                        "iterations": solution.iterations,
                        "base_pose": None if solution.base_pose is None else solution.base_pose.tolist(),
                        "q": solution.q.tolist(),
                        "joint_names": robot.joint_names,
                        "position_error": solution.position_error,
                        "rotation_error": solution.rotation_error,
                        "joint_limit_cost": solution.joint_limit_cost,
                    }
                )
            rows.append(row)
        report = {"rank": args.rank, "best": choice.best, "ranking": choice.ranking, "candidates": rows}
        print(json.dumps({**report, "seconds": seconds}, indent=2))
        return 0 if choice.best is not None else 1
    print(
        f"{len(candidates)} candidates ({len(robots)} tips x {len(targets)} targets), ranked by {args.rank}:"
    )
    for i, ((robot, t), solution) in enumerate(zip(pairs, choice.solutions, strict=True)):
        label = f"{robot.tip_link} / target {t}"
        if solution is None:
            print(f"  {label}: {choice.status[i]}: {choice.messages[i]}")
            continue
        score = f", score {choice.scores[i]:.4g}" if np.isfinite(choice.scores[i]) else ""
        print(_solution_line(label, solution) + score)
    total = sum(s.iterations for s in choice.solutions if s is not None)
    best = choice.best_solution
    if choice.best is None or best is None:
        print(f"no candidate converged ({total} iterations in all, {1e3 * seconds:.2f} ms)")
        return 1
    robot, t = pairs[choice.best]
    print(
        f"chosen: {robot.tip_link} / target {t} ({total} iterations in all, {1e3 * seconds:.2f} ms); "
        "its configuration:"
    )
    for name, value in zip(robot.joint_names, best.q, strict=True):
        print(f"    {name:28s} {value: .4f}")
    return 0


def _batch(args: argparse.Namespace) -> int:
    from basepose import placement

    out = Path(args.out)
    if out.suffix.lower() not in (".npz", ".parquet"):
        raise UsageError(f"--out must end in .npz or .parquet, got {args.out!r}")
    for flag in ("offset", "margin"):
        value = getattr(args, flag)
        if not (np.isfinite(value) and value >= 0):
            raise UsageError(f"--{flag} must be a finite number >= 0, got {value:g}")
    if args.spacing is not None and not (np.isfinite(args.spacing) and args.spacing > 0):
        raise UsageError(f"--spacing must be a positive number of metres, got {args.spacing:g}")
    if args.chunk_size is not None and args.ray is None:
        raise UsageError("--chunk-size needs --ray")
    if args.chunk_size is not None and args.chunk_size < 1:
        raise UsageError(f"--chunk-size must be at least 1, got {args.chunk_size}")
    robot = basepose.Robot.from_urdf(Path(args.urdf), args.tip)
    map_path = Path(args.map)
    costmap = basepose.Costmap.from_ros_map(map_path).inflate(robot, args.margin)
    walls = placement.wall_targets(costmap, args.heights, offset=args.offset, spacing=args.spacing)
    print(
        f"{map_path.name}: {len(walls) // len(walls.heights)} wall faces x {len(walls.heights)} heights "
        f"({', '.join(f'{h:g}' for h in walls.heights)} m) = {len(walls)} targets, yaw free"
    )
    keywords: dict[str, object] = {"progress": sys.stderr.isatty()}
    solver = None
    if args.ray is not None:
        from basepose import distributed

        solver = distributed.solve_many
        keywords["address"] = None if args.ray == "local" else args.ray
        if args.chunk_size is not None:
            keywords["chunk_size"] = args.chunk_size
    columns, seconds = _timed(placement.solve_targets, robot, costmap, walls, solver=solver, **keywords)
    converged = columns["converged"]
    unstarted = int((columns["status"] == placement.NOT_SOLVED).sum())
    where = "on Ray" if args.ray is not None else "locally"
    print(
        f"{int(converged.sum())}/{len(walls)} converged ({unstarted} without a free start around them), "
        f"solved {where} in {seconds:.2f} s"
    )
    metadata = {
        "robot": robot.name,
        "tip": robot.tip_link,
        "map": str(map_path),
        "heights": " ".join(f"{h:g}" for h in walls.heights),
        "offset": f"{args.offset:g}",
        "margin": f"{args.margin:g}",
        "joint_names": " ".join(robot.joint_names),
    }
    written = placement.write_columns(out, columns, metadata)
    print(f"wrote {written} ({len(walls)} rows, {len(columns)} columns)")
    if args.plot:
        from basepose import plot

        figure = plot.placement_map(costmap, columns, title=f"{robot.name} on {map_path.name}")
        print(f"wrote {plot.save(figure, args.plot)}")
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    return reproduce.reproduce(Path(args.out), figures=not args.no_figures)


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="basepose",
        description="Where to park a mobile manipulator's base: one whole-body IK solve.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=__doc__,
    )
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    demo = commands.add_parser("demo", help="run one of the paper's scenes on AMIGO")
    demo.add_argument(
        "scene",
        choices=(*scenarios.SCENES, *collision_scenes.COLLISION_SCENES),
        help="a scene of the paper (table, corner, sweep, initial) or a collision scene, solved "
        "without and with its furniture as obstacles of the whole body",
    )
    demo.add_argument("--plot", metavar="FILE", help="write the scene's figure (PNG) to FILE")
    demo.add_argument(
        "--view", metavar="FILE", help="write a 3D view of the answer (one self-contained HTML file) to FILE"
    )
    demo.set_defaults(run=_demo)

    solve = commands.add_parser("solve", help="solve one base-pose problem")
    solve.add_argument("--urdf", required=True, metavar="FILE", help="the robot's URDF")
    solve.add_argument(
        "--tip",
        required=True,
        action="append",
        metavar="LINK",
        help="the tip link (e.g. amigo/grippoint_left); repeat it for the robot's other arms",
    )
    solve.add_argument(
        "--target",
        required=True,
        action="append",
        nargs=7,
        type=float,
        metavar=("X", "Y", "Z", "QX", "QY", "QZ", "QW"),
        help="the tip's goal in the map frame: position (m) and unit quaternion; repeat it for "
        "other grasps or objects (every tip x target is a candidate, the best is chosen)",
    )
    solve.add_argument(
        "--map",
        metavar="YAML",
        help="a map_server map, inflated by the footprint + --margin; the solve starts at the initial pose",
    )
    solve.add_argument(
        "--package-dir",
        action="append",
        default=[],
        metavar="DIR",
        help="a folder of ROS packages where package:// mesh URIs are looked for (repeatable), before ROS_PACKAGE_PATH",
    )
    solve.add_argument(
        "--footprint",
        nargs="+",
        metavar="X,Y",
        help="the base footprint as a polygon of points x,y in the base frame (m), e.g. "
        "'0.3,0.2 -0.3,0.2 -0.3,-0.2 0.3,-0.2' (quoted: a point may start with a minus); default: the "
        "robot's base footprint from its collision shapes",
    )
    solve.add_argument(
        "--radius",
        type=float,
        metavar="R",
        help="the base footprint as a circle of radius R (m) about the base centre",
    )
    solve.add_argument(
        "--margin",
        type=float,
        default=0.05,
        metavar="M",
        help="the safety margin added to the footprint's circumscribed radius (m, default 0.05)",
    )
    solve.add_argument(
        "--scene",
        metavar="YAML",
        help="obstacles the whole body keeps clear of (a scene file, see basepose.Scene.from_file)",
    )
    solve.add_argument(
        "--free",
        nargs="+",
        action="extend",
        default=[],
        choices=AXES,
        metavar="AXIS",
        help=f"task axes left free (repeatable): {', '.join(AXES)}",
    )
    solve.add_argument(
        "--rank",
        choices=("joint_limit_cost", "travel", "clearance"),
        default="joint_limit_cost",
        help="how the candidates are ranked (default joint_limit_cost, the paper's H)",
    )
    solve.add_argument(
        "--from",
        dest="start",
        nargs=2,
        type=float,
        metavar=("X", "Y"),
        help="where the robot stands: with --map the base must be reachable by driving from there, "
        "and --rank travel measures the drive from there",
    )
    solve.add_argument(
        "--json", action="store_true", help="print the solution (several candidates: every one) as JSON"
    )
    solve.add_argument(
        "--view", metavar="FILE", help="write a 3D view of the answer (one self-contained HTML file) to FILE"
    )
    solve.set_defaults(run=_solve)

    repro = commands.add_parser("reproduce", help="print REPRODUCTION.md's table and write every figure")
    repro.add_argument(
        "--out", default="docs/figures", metavar="DIR", help="figure folder (default docs/figures)"
    )
    repro.add_argument("--no-figures", action="store_true", help="print the table only")
    repro.set_defaults(run=_reproduce)

    batch = commands.add_parser(
        "batch", help="base poses for targets along every wall of a map, written to a columnar file"
    )
    batch.add_argument("--urdf", required=True, metavar="FILE", help="the robot's URDF")
    batch.add_argument("--tip", required=True, metavar="LINK", help="the tip link")
    batch.add_argument(
        "--map",
        default=str(basepose.shipped_map("room")),
        metavar="YAML",
        help="a map_server map (default: the shipped example room)",
    )
    batch.add_argument(
        "--out", required=True, metavar="FILE", help="the results, one row per target: .npz or .parquet"
    )
    batch.add_argument(
        "--heights",
        nargs="+",
        type=float,
        default=[0.4, 1.2],
        metavar="H",
        help="target heights in metres (default 0.4 1.2)",
    )
    batch.add_argument(
        "--offset",
        type=float,
        default=0.05,
        metavar="M",
        help="targets this far off the wall (default 0.05 m)",
    )
    batch.add_argument(
        "--spacing", type=float, metavar="M", help="one target per wall direction in each M x M square"
    )
    batch.add_argument(
        "--margin", type=float, default=0.05, metavar="M", help="safety margin beyond the footprint (0.05 m)"
    )
    batch.add_argument("--plot", metavar="FILE", help="write the base-placement figure (PNG) to FILE")
    batch.add_argument(
        "--ray",
        nargs="?",
        const="local",
        metavar="ADDRESS",
        help="solve on Ray: alone for the cluster Ray finds or a local one, or a cluster address (auto, ray://host:10001)",
    )
    batch.add_argument("--chunk-size", type=int, metavar="N", help="targets per Ray task (with --ray)")
    batch.set_defaults(run=_batch)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        args = _parser().parse_args(argv)
        code = int(args.run(args))
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        # The reader went away (`basepose solve ... | head`): say so once, and keep Python from
        # complaining again when it flushes stdout at exit.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        print("basepose: the output pipe was closed before all output was written", file=sys.stderr)
        return 2
    except (UsageError, basepose.BaseposeError) as error:
        print(f"basepose: {error}", file=sys.stderr)
        return 2
    except (OSError, ImportError) as error:
        print(f"basepose: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("basepose: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
