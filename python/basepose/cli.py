"""The ``basepose`` command line."""

from __future__ import annotations

import argparse
import sys

import numpy as np

import basepose


def _demo(args: argparse.Namespace) -> int:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), args.tip)
    print(f"{robot!r}")
    print(f"chain from {robot.root_link} to {robot.tip_link}, base DoFs first:")
    for name, lo, hi in zip(robot.joint_names, robot.lower, robot.upper, strict=True):
        print(f"  {name:28s} [{lo:8.3f}, {hi:8.3f}]")
    q = robot.mid_configuration()
    pose = robot.fk(q)
    np.set_printoptions(precision=4, suppress=True)
    print("tip pose at the mid-range configuration (base at the origin):")
    print(pose)
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="basepose", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("demo", help="load AMIGO and show its whole-body chain")
    demo.add_argument("--tip", default="amigo/grippoint_left", help="the arm tip link")
    demo.set_defaults(run=_demo)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except basepose.BaseposeError as error:
        print(f"basepose: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
