"""``basepose batch``: base poses along every wall of a map, locally or on Ray."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

import basepose
from basepose.cli._common import UsageError, _printable, _timed

if TYPE_CHECKING:
    pass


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
        f"{_printable(map_path.name)}: {len(walls) // len(walls.heights)} wall faces x {len(walls.heights)} heights "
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
    print(f"wrote {_printable(written)} ({len(walls)} rows, {len(columns)} columns)")
    if args.plot:
        from basepose import plot

        figure = plot.placement_map(costmap, columns, title=f"{robot.name} on {map_path.name}")
        print(f"wrote {_printable(plot.save(figure, args.plot))}")
    return 0
