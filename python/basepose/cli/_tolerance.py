"""``basepose solve --base-tolerance DX DY DTHETA``: the flag, and what is printed of the check."""

from __future__ import annotations

import argparse

import basepose
from basepose.cli._common import _printable


def add_flag(parser: argparse.ArgumentParser) -> None:
    """Adds ``--base-tolerance DX DY DTHETA`` to ``parser``."""
    parser.add_argument(
        "--base-tolerance",
        dest="base_tolerance",
        nargs=3,
        type=float,
        metavar=("DX", "DY", "DTHETA"),
        help="room for the base's navigation error (m, m, rad): converge only when the arm alone reaches "
        "the target from every sample pose of the box x +- DX, y +- DY (map frame), theta +- DTHETA",
    )


def argument(args: argparse.Namespace) -> tuple[float, float, float] | None:
    """The flag's value as ``solve``'s ``base_tolerance``."""
    value = args.base_tolerance
    return None if value is None else (value[0], value[1], value[2])


def text(solution: basepose.Solution) -> str | None:
    """The check in a line (and a line per failed sample pose); None without a tolerance."""
    status = solution.base_tolerance_status
    poses = solution.base_tolerance_poses
    if status is None or poses is None:
        return None
    passed = sum(s == "converged" for s in status)
    lines = [f"  base tolerance: {passed} of {len(status)} sample base poses reached by the arm alone"]
    for k, (s, (x, y, theta)) in enumerate(zip(status, poses, strict=True)):
        if s != "converged":
            lines.append(f"    sample {k} at ({x:.3f}, {y:.3f}, {theta:.3f}): {_printable(s)}")
    return "\n".join(lines)


def json_fields(solution: basepose.Solution) -> dict[str, object]:
    """The check's fields of ``--json``: the sample poses, their arm answers and statuses."""
    poses, q = solution.base_tolerance_poses, solution.base_tolerance_q
    return {
        "base_tolerance_poses": None if poses is None else poses.tolist(),
        "base_tolerance_q": None if q is None else q.tolist(),
        "base_tolerance_status": solution.base_tolerance_status,
    }
