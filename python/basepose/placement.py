"""Base-placement maps: where to park for every shelf-side cell of a map (``basepose batch``).

:func:`wall_targets` makes the targets of a bulk job from a map alone: every wall cell (an
occupied cell with a free 4-neighbour) gets, for each free side, a grasp just off the wall on that
side at each of the given heights, the gripper's approach axis (x) pointing into the wall. Solved
with the yaw free (the base may come at any heading), they tell for each stretch of wall and
height whether the robot can reach it and how comfortably (the joint-limit cost).
:func:`solve_targets` solves them (locally or on Ray), :func:`write_columns` writes one row per
target to ``.npz`` or ``.parquet``, and :func:`basepose.plot.placement_map` draws the figure.
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

import basepose

__all__ = ["WallTargets", "wall_targets", "free_starts", "solve_targets", "write_columns", "NOT_SOLVED"]

#: The status of a target that was not solved because no base pose around it is free.
NOT_SOLVED = "no_free_start"

# The four sides of a cell: (row step, column step) towards the neighbour, and the outward normal.
_SIDES = ((0, 1, (1.0, 0.0)), (0, -1, (-1.0, 0.0)), (1, 0, (0.0, 1.0)), (-1, 0, (0.0, -1.0)))


@dataclass(frozen=True)
class WallTargets:
    """The targets of a base-placement map, one per (wall face, height).

    Attributes:
        targets: (N, 4, 4) poses in the map frame.
        wall_cell: (N, 2) the (row, column) of each target's wall cell (row 0 the lowest y).
        normal: (N, 2) the unit normal of the wall face, pointing from the wall into free space.
        height: (N,) the target's height (m).
        heights: The heights asked for.
    """

    targets: np.ndarray
    wall_cell: np.ndarray
    normal: np.ndarray
    height: np.ndarray
    heights: tuple[float, ...]

    def __len__(self) -> int:
        return len(self.targets)


def _number(value: object, what: str, minimum: float = 0.0, *, strict: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise basepose.InputError(f"{what} must be a number, got {value!r}")
    number = float(value)
    if not np.isfinite(number) or number < minimum or (strict and number == minimum):
        bound = f"> {minimum:g}" if strict else f">= {minimum:g}"
        raise basepose.InputError(f"{what} is {value!r}, but must be a finite number {bound}")
    return number


def wall_targets(
    costmap: basepose.Costmap,
    heights: Sequence[float] = (0.7, 1.1),
    *,
    offset: float = 0.05,
    spacing: float | None = None,
) -> WallTargets:
    """The targets along every wall of a map: just off each free side of each wall cell.

    A wall cell is an occupied cell (occupancy >= 65) with a free 4-neighbour (occupancy 0..64;
    unknown cells are not free). For each such side the target lies on the line through the cell
    centre along the side's normal, ``offset`` metres out from the cell's face, at each height,
    with the approach axis x pointing into the wall and z up (yaw about the vertical only).

    Args:
        costmap: The map (its inflation does not matter here).
        heights: The target heights (m), at least one.
        offset: How far off the wall face the target is (m, >= 0).
        spacing: None for a target per wall face, or a distance (m, > 0): one target per side
            direction in each ``spacing`` x ``spacing`` square of the map, the first in row order.

    Returns:
        WallTargets: The targets, wall faces in row-major cell order and side order (+x, -x, +y,
        -y), each face at every height in the order given.

    Raises:
        InputError: A bad height, offset or spacing.
    """
    if not isinstance(costmap, basepose.Costmap):
        raise basepose.InputError(f"costmap must be a basepose.Costmap, got {costmap!r}")
    levels = tuple(_number(h, f"heights[{i}]") for i, h in enumerate(heights))
    if not levels:
        raise basepose.InputError("heights must name at least one height")
    offset = _number(offset, "offset")
    wall = costmap.occupied
    free = ~(wall | costmap.unknown)
    rows, cols = wall.shape
    padded = np.pad(free, 1)  # outside the map is not free
    found_cells, found_normals, found_sides = [], [], []
    for side, (dr, dc, normal) in enumerate(_SIDES):
        beside = padded[1 + dr : 1 + dr + rows, 1 + dc : 1 + dc + cols]
        r, c = np.nonzero(wall & beside)
        found_cells.append(np.stack([r, c], axis=1))
        found_normals.append(np.tile(normal, (len(r), 1)))
        found_sides.append(np.full(len(r), side))
    cells = np.concatenate(found_cells).reshape(-1, 2)
    normals = np.concatenate(found_normals).reshape(-1, 2)
    order = np.lexsort((np.concatenate(found_sides), cells[:, 1], cells[:, 0]))  # row, column, side
    cells, normals = cells[order], normals[order]
    resolution = costmap.resolution
    ox, oy = costmap.origin
    centres = np.stack([ox + (cells[:, 1] + 0.5) * resolution, oy + (cells[:, 0] + 0.5) * resolution], axis=1)
    points = centres + normals * (0.5 * resolution + offset)
    if spacing is not None:
        spacing = _number(spacing, "spacing", strict=True)
        side = np.rint(normals @ np.array([1.0, 2.0])).astype(np.int64)  # one id per direction
        keys = np.stack([np.floor(points[:, 0] / spacing), np.floor(points[:, 1] / spacing), side], axis=1)
        _, first = np.unique(keys, axis=0, return_index=True)
        keep = np.sort(first)
        cells, normals, points = cells[keep], normals[keep], points[keep]
    faces, count = len(cells), len(levels)
    yaw = np.arctan2(-normals[:, 1], -normals[:, 0])
    poses = np.tile(np.eye(4), (faces * count, 1, 1))
    cos, sin = np.repeat(np.cos(yaw), count), np.repeat(np.sin(yaw), count)
    poses[:, 0, 0], poses[:, 0, 1], poses[:, 1, 0], poses[:, 1, 1] = cos, -sin, sin, cos
    poses[:, 0, 3] = np.repeat(points[:, 0], count)
    poses[:, 1, 3] = np.repeat(points[:, 1], count)
    poses[:, 2, 3] = np.tile(levels, faces)
    return WallTargets(
        targets=poses,
        wall_cell=np.repeat(cells, count, axis=0),
        normal=np.repeat(normals, count, axis=0),
        height=np.tile(np.asarray(levels), faces),
        heights=levels,
    )


def free_starts(robot: basepose.Robot, costmap: basepose.Costmap, targets: np.ndarray) -> np.ndarray:
    """Whether each target has a free initial base pose around it (else a solve cannot start).

    Args:
        robot: The robot (its arm side mirrors the circle samples).
        costmap: The inflated costmap the base must stand free on.
        targets: (N, 4, 4) poses.

    Returns:
        numpy.ndarray: (N,) bool, True where :func:`basepose.default_start` finds a free start,
        the start ``solve_many`` takes.
    """
    free = np.ones(len(targets), dtype=bool)
    for i, target in enumerate(targets):
        try:
            basepose.default_start(robot, target, costmap=costmap)
        except basepose.NoFreePoseError:
            free[i] = False
    return free


def solve_targets(
    robot: basepose.Robot,
    costmap: basepose.Costmap,
    walls: WallTargets,
    *,
    solver: Callable[..., basepose.BatchSolution] | None = None,
    **keywords: Any,
) -> dict[str, np.ndarray]:
    """Solves the wall targets with the yaw free and returns one column per field, a row per target.

    Targets without a free start around them are not solved: their ``status`` is
    ``"no_free_start"``, their numbers NaN (floats) or 0 (counts).

    Args:
        robot: The robot.
        costmap: The inflated costmap the base must stand free on.
        walls: The targets (:func:`wall_targets`).
        solver: ``basepose.solve_many`` (None) or ``basepose.distributed.solve_many``.
        **keywords: Passed on to the solver (``threads``, ``chunk_size``, ``address``, ``progress``,
            ``options``).

    Returns:
        dict: Columns ``target_x``, ``target_y``, ``target_z``, ``approach_yaw``, ``wall_row``,
        ``wall_col``, ``normal_x``, ``normal_y``, ``converged``, ``status``, ``base_x``, ``base_y``,
        ``base_theta``, ``iterations``, ``position_error``, ``rotation_error``,
        ``joint_limit_cost``, and ``q_<joint>`` for each joint of the robot.
    """
    solve = basepose.solve_many if solver is None else solver
    n = len(walls)
    startable = free_starts(robot, costmap, walls.targets)
    batch = solve(robot, walls.targets[startable], costmap=costmap, free="yaw", **keywords)
    columns: dict[str, np.ndarray] = {
        "target_x": walls.targets[:, 0, 3].copy(),
        "target_y": walls.targets[:, 1, 3].copy(),
        "target_z": walls.targets[:, 2, 3].copy(),
        "approach_yaw": np.arctan2(walls.targets[:, 1, 0], walls.targets[:, 0, 0]),
        "wall_row": walls.wall_cell[:, 0].astype(np.int64),
        "wall_col": walls.wall_cell[:, 1].astype(np.int64),
        "normal_x": walls.normal[:, 0].copy(),
        "normal_y": walls.normal[:, 1].copy(),
    }
    converged = np.zeros(n, dtype=bool)
    converged[startable] = batch.converged
    status = np.full(n, NOT_SOLVED, dtype=object)
    status[startable] = batch.status
    columns["converged"] = converged
    columns["status"] = status.astype(str)
    q = np.full((n, robot.dof), np.nan)
    q[startable] = batch.q
    if robot.base == "planar":
        for j, name in enumerate(("base_x", "base_y", "base_theta")):
            columns[name] = q[:, j].copy()
    iterations = np.zeros(n, dtype=np.int64)
    iterations[startable] = batch.iterations
    columns["iterations"] = iterations
    for name in ("position_error", "rotation_error", "joint_limit_cost"):
        values = np.full(n, np.nan)
        values[startable] = getattr(batch, name)
        columns[name] = values
    for j, name in enumerate(robot.joint_names):
        columns[f"q_{name}"] = q[:, j].copy()
    return columns


def write_columns(path: str | Path, columns: dict[str, np.ndarray], metadata: dict[str, str]) -> Path:
    """Writes columns of equal length to a columnar file: ``.npz`` (numpy) or ``.parquet`` (pyarrow).

    The file is written exactly at ``path`` (any case of its suffix: numpy's own ``savez`` would
    add ``.npz`` to ``out.NPZ``) and atomically: to a new file in the same folder, which then
    replaces ``path``, so a reader never sees half a file and a failed write leaves the old one.

    Args:
        path: The file; its suffix picks the format. Its folder is created.
        columns: 1-D arrays of one length (strings as ``str`` arrays).
        metadata: Text about the job (robot, tip, map, heights): in the ``.npz`` as 0-d string
            arrays named ``meta_<key>``, in the ``.parquet`` as the schema's key-value metadata.

    Returns:
        Path: The file written, ``path``.

    Raises:
        InputError: A suffix other than ``.npz`` or ``.parquet``.
        ImportError: ``.parquet`` without pyarrow (``pip install 'basepose[parquet]'``).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".npz", ".parquet"):
        raise basepose.InputError(f"the output file must end in .npz or .parquet, got {str(path)!r}")
    if suffix == ".parquet":
        try:
            import pyarrow as pa  # type: ignore[import-untyped]
            import pyarrow.parquet as pq  # type: ignore[import-untyped]
        except ImportError as error:
            raise ImportError(
                "writing .parquet needs pyarrow: pip install 'basepose[parquet]' (or write .npz)"
            ) from error
        table = pa.table({name: pa.array(values) for name, values in columns.items()})
        table = table.replace_schema_metadata({k.encode(): v.encode() for k, v in metadata.items()})
        _replace(path, lambda file: pq.write_table(table, file))
    else:
        arrays: dict[str, Any] = dict(columns)
        arrays.update({f"meta_{key}": np.array(value) for key, value in metadata.items()})
        # A file object: given a name, numpy appends ".npz" to any name not ending in it.
        _replace(path, lambda file: np.savez_compressed(file, **arrays))
    return path


def _replace(path: Path, write: Callable[[BinaryIO], object]) -> None:
    """Calls ``write`` with a new file in the folder of ``path`` (created), then moves that file
    onto ``path`` (``os.replace``: atomic); on any error the new file is removed."""
    path.parent.mkdir(parents=True, exist_ok=True)
    while True:
        temporary = path.parent / f".{secrets.token_hex(8)}.basepose.tmp"
        try:
            # Mode 0o666 less the umask, as a file the caller opened itself.
            descriptor = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        break
    try:
        with os.fdopen(descriptor, "wb") as file:
            write(file)
            file.flush()
            os.fsync(file.fileno())
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
