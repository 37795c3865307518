"""``basepose solve``: one base-pose problem from a URDF, a target and optionally a map and a
scene, or the best of several tips and targets.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

import basepose
from basepose.cli import _tolerance
from basepose.cli._common import (
    AXES,
    UsageError,
    _collision_text,
    _printable,
    _refused,
    _solution_line,
    _timed,
    _view_path,
    _write_view,
)
from basepose.literals import Axis

if TYPE_CHECKING:
    pass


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


def _closest_text(solution: basepose.Solution, scene: basepose.Scene | None, margin: float) -> str | None:
    """The nearest pair of a solve with a scene, for the text output, and, converged, that it
    clears the collision margin (an obstacle) or does not touch (two links of the robot); None
    without a scene."""
    if scene is None or solution.min_distance is None or solution.closest_pair is None:
        return None
    a, b = solution.closest_pair
    clearance = ""
    if solution.converged:
        if b in scene or solution.min_distance >= margin:
            clearance = f", clear of the {1e3 * margin:g} mm collision margin"
        else:
            clearance = ", two links of the robot, not touching"
    lines = [
        f"  closest pair     {_printable(a)} - {_printable(b)} at {solution.min_distance:.4f} m{clearance} "
        f"({solution.collision_queries} collision queries)"
    ]
    # The clearance to the furniture and the robot's own nearest pair, each on its own line.
    for label, distance, pair in (
        ("nearest obstacle", solution.obstacle_distance, solution.obstacle_pair),
        ("nearest own pair", solution.self_distance, solution.self_pair),
    ):
        if distance is not None and pair is not None:
            lines.append(f"  {label} {_printable(pair[0])} - {_printable(pair[1])} at {distance:.4f} m")
    return "\n".join(lines)


def _failure_text(
    robot: basepose.Robot, solution: basepose.Solution, scene: basepose.Scene | None, margin: float
) -> str:
    """Why a solve is not a solution: its message, or for ``in_collision`` the pair the final
    check refused, ``in collision: a / b at 7.5 mm, inside the 10 mm margin``."""
    if solution.status == "in_collision" and scene is not None:
        refused = _refused(robot, solution.q, scene, margin)
        if refused:
            return _collision_text(refused, None, margin, solver=True)
    return _printable(solution.message)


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


def _joint_positions(values: list[str]) -> list[dict[str, float] | str]:
    """``--joint-position`` values: ``NAME=VALUE`` a position, anything else a group state's name."""
    positions: list[dict[str, float] | str] = []
    for value in values:
        name, equals, number = value.partition("=")
        if not equals:
            positions.append(value)
            continue
        try:
            positions.append({name: float(number)})
        except ValueError:
            raise UsageError(f"--joint-position {value}: {number!r} is not a number") from None
    return positions


def _solve(args: argparse.Namespace) -> int:
    view_path = _view_path(args.view)
    targets = [_target(values) for values in args.target]
    tips = list(dict.fromkeys(args.tip))
    if args.footprint is not None and args.radius is not None:
        raise UsageError("give the footprint as --footprint or as --radius, not both")
    footprint = None if args.footprint is None else _footprint_points(args.footprint)
    package_dirs = [Path(d) for d in args.package_dir]
    srdf = None if args.srdf is None else Path(args.srdf)
    positions = _joint_positions(args.joint_position)
    robots = [
        basepose.Robot.from_urdf(
            Path(args.urdf), tip, package_dirs=package_dirs, srdf=srdf, joint_positions=positions
        )
        for tip in tips
    ]
    robot = robots[0]
    scene = (
        None if args.scene is None else basepose.Scene.from_file(Path(args.scene), package_dirs=package_dirs)
    )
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
    approach = None if args.approach is None else tuple(args.approach)
    if len(robots) * len(targets) > 1 or args.rank != "joint_limit_cost":
        return _solve_best(args, robots, targets, costmap, scene, free, approach, reachable_from, view_path)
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
        approach=approach,
        options=options,
        base_tolerance=_tolerance.argument(args),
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
                    "obstacle_distance": solution.obstacle_distance,
                    "obstacle_pair": None if solution.obstacle_pair is None else list(solution.obstacle_pair),
                    "self_distance": solution.self_distance,
                    "self_pair": None if solution.self_pair is None else list(solution.self_pair),
                    "collision_queries": solution.collision_queries,
                    **_tolerance.json_fields(solution),
                    "approach_path": None
                    if solution.approach_path is None
                    else solution.approach_path.tolist(),
                    "seconds": seconds,
                },
                indent=2,
            )
        )
    else:
        print(_solution_line(robot.tip_link, solution, seconds, scene=scene is not None))
        closest = _closest_text(solution, scene, options.collision_margin)
        if closest is not None:
            print(closest)
        tolerance = _tolerance.text(solution)
        if tolerance is not None:
            print(tolerance)
        if solution.approach_path is not None:
            print(f"  approach: {len(solution.approach_path)} configurations from the pre-grasp pose in")
        if not solution.converged:
            reason = _failure_text(robot, solution, scene, options.collision_margin)
            print(f"  NOT a solution: {reason}; the closest configuration found:")
        for name, value in zip(robot.joint_names, solution.q, strict=True):
            print(f"    {_printable(name):28s} {value: .4f}")
    return 0 if solution.converged else 1


def _solve_best(
    args: argparse.Namespace,
    robots: list[basepose.Robot],
    targets: list[np.ndarray],
    costmap: basepose.Costmap | None,
    scene: basepose.Scene | None,
    free: list[Axis],
    approach: tuple[float, ...] | None,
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
        base_tolerance=_tolerance.argument(args),
        approach=approach,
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
                        "approach_path": None
                        if solution.approach_path is None
                        else solution.approach_path.tolist(),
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
            print(f"  {_printable(label)}: {choice.status[i]}: {_printable(choice.messages[i])}")
            continue
        score = f", score {choice.scores[i]:.4g}" if np.isfinite(choice.scores[i]) else ""
        print(_solution_line(label, solution, scene=scene is not None) + score)
    total = sum(s.iterations for s in choice.solutions if s is not None)
    best = choice.best_solution
    if choice.best is None or best is None:
        print(f"no candidate converged ({total} iterations in all, {1e3 * seconds:.2f} ms)")
        return 1
    robot, t = pairs[choice.best]
    print(
        f"chosen: {_printable(robot.tip_link)} / target {t} ({total} iterations in all, {1e3 * seconds:.2f} ms); "
        "its configuration:"
    )
    for name, value in zip(robot.joint_names, best.q, strict=True):
        print(f"    {_printable(name):28s} {value: .4f}")
    return 0
