"""The ``basepose`` command line.

  basepose demo table|corner|sweep|initial [--plot FILE] [--view FILE.html]   run one of the paper's scenes
  basepose demo desk|shelf|deep_table|corner_table [--plot FILE] [--view FILE.html]
                                                           a collision scene, unaware vs aware
  basepose demo approach [--plot FILE] [--view FILE.html]  a can deep in a bookcase, without vs with
                                                           a straight approach
  basepose solve --urdf FILE --tip LINK [--tip LINK ...] --target X Y Z QX QY QZ QW [--target ...]
                 [--map YAML] [--free AXIS ...] [--approach DX DY DZ] [--rank joint_limit_cost|travel|clearance]
                 [--from X Y] [--package-dir DIR ...] [--footprint X,Y X,Y X,Y ... | --radius R]
                 [--margin M] [--scene FILE] [--srdf FILE] [--joint-position NAME=VALUE|STATE ...]
                 [--json] [--view FILE.html] [--base-tolerance DX DY DTHETA]
                 one solve, or the best of every tip x target
  basepose reproduce [--out DIR]                            REPRODUCTION.md's table and every figure
  basepose batch --urdf FILE --tip LINK --out FILE.npz|FILE.parquet [--map YAML] [--heights H ...]
                 [--spacing M] [--plot FILE] [--ray [ADDRESS]]   base poses along every wall of a map

Errors print ``basepose: <message>`` and exit with status 2 (never a traceback), warnings
``basepose: warning: <message>``; a solve that does not converge exits 1 and says why; Ctrl-C
exits 130.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path
from typing import NoReturn, TextIO

import basepose
from basepose import reproduce, scenarios
from basepose.cli import _tolerance
from basepose.cli._common import AXES, UsageError, _printable
from basepose.cli.batch import _batch
from basepose.cli.demo import _demo
from basepose.cli.solve import _solve
from basepose.scenarios import collision as collision_scenes


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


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
        choices=(*scenarios.SCENES, *collision_scenes.COLLISION_SCENES, "approach"),
        help="a scene of the paper (table, corner, sweep, initial), a collision scene, solved "
        "without and with its furniture as obstacles of the whole body, or approach: a can deep "
        "in a bookcase, solved without and with a straight approach",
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
        help="a folder of ROS packages where the package:// mesh URIs of the URDF and of --scene are "
        "looked for (repeatable), before ROS_PACKAGE_PATH",
    )
    solve.add_argument(
        "--srdf",
        metavar="FILE",
        help="the robot's MoveIt SRDF: its <disable_collisions> pairs are not checked against each "
        "other with --scene (for the shipped models: basepose.shipped_srdf)",
    )
    solve.add_argument(
        "--joint-position",
        action="append",
        default=[],
        metavar="NAME=VALUE|STATE",
        help="the position (rad or m) of a joint off the chain, or the name of a <group_state> of "
        "--srdf (e.g. open), whose joints take its positions (repeatable; later ones win)",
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
        metavar="FILE",
        help="obstacles the whole body keeps clear of (a scene file: basepose YAML, a MoveIt PlanningScene or .scene; see basepose.Scene.from_file)",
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
        "--approach",
        nargs=3,
        type=float,
        metavar=("DX", "DY", "DZ"),
        help="a straight approach: the pre-grasp pose is the target moved by DX DY DZ (m) in its own "
        "frame, and the answer must move the tip in along the segment from it (e.g. -0.1 0 0)",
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
    _tolerance.add_flag(solve)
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


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    """``warnings.showwarning`` while :func:`main` runs: ``basepose: warning: <message>`` on
    stderr, like the errors, instead of the source file and line that raised it."""
    stream = sys.stderr if file is None else file
    try:
        stream.write(f"basepose: warning: {_printable(message)}\n")
    except (OSError, ValueError):
        pass  # no stderr, or a closed one: the warning is lost, as Python's own would be


def main(argv: list[str] | None = None) -> int:
    shown = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        return _main(argv)
    finally:
        warnings.showwarning = shown


def _main(argv: list[str] | None) -> int:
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
        print(f"basepose: {_printable(error)}", file=sys.stderr)
        return 2
    except (OSError, ImportError) as error:
        print(f"basepose: {_printable(error)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("basepose: interrupted", file=sys.stderr)
        return 130
