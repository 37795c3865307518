"""Writes the 3D pictures of the docs into docs/views: the paper's scenes drawn by
``basepose.view`` (the robot at the answer, faded at the start, the furniture, the inflated
costmap, the base's path and the closest collision pairs), saved as HTML and photographed by
headless Chromium (Debian's ``chromium``, which ``.ci/run`` installs). The table and corner views
draw AMIGO with its self-collision matrix (``basepose.shipped_srdf``); the collision scenes' views
draw the robot each scene was solved with.

Run: ``.venv/bin/python tools/make_views.py [--out DIR] [--keep-html]``.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

import basepose
from basepose import reproduce, scenarios
from basepose.reproduce import collisions
from basepose.scenarios import collision as collision_scenes

OUT = Path(__file__).resolve().parents[1] / "docs" / "views"
SIZE = (1000, 700)


def amigo() -> basepose.Robot:
    """The scenes' AMIGO with its self-collision matrix (``basepose.shipped_srdf``), so that the
    pairs a view marks are those that count: without it the primitive shapes of its shoulder and
    its off-chain arm overlap at every configuration."""
    return basepose.Robot.from_urdf(
        basepose.shipped_urdf("amigo"), scenarios.TIP, srdf=basepose.shipped_srdf("amigo")
    )


def screenshot(page: Path, png: Path, size: tuple[int, int] = SIZE) -> Path:
    """``page`` rendered by headless Chromium at ``size`` (pixels) into ``png``, offline."""
    chromium = shutil.which("chromium")
    if chromium is None:
        raise SystemExit("make_views: needs Debian's chromium on PATH (apt-get install chromium)")
    with tempfile.TemporaryDirectory() as profile:
        command = [
            chromium,
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-unsafe-swiftshader",
            f"--user-data-dir={profile}",
            "--host-resolver-rules=MAP * ~NOTFOUND",
            f"--window-size={size[0]},{size[1]}",
            "--virtual-time-budget=8000",
            "--hide-scrollbars",
            f"--screenshot={png}",
            page.as_uri(),
        ]
        subprocess.run(command, check=True, capture_output=True, timeout=300)
    return png


def table() -> basepose.View:
    """III-A from start 0: AMIGO reaching over the desk (top 0.74 m) for the can."""
    scene = scenarios.table()
    run = reproduce.solve_scene(scene, "perpendicular", 0)
    view = basepose.view(
        amigo(),
        run.solution,
        scene=scene.solids,
        costmap=scene.costmap,
        target=scene.targets["perpendicular"],
    )
    return view.set_camera(np.array([2.4, 5.2, 2.7]), np.array([2.9, 2.2, 0.5]))


def corner() -> basepose.View:
    """III-C, yaw free: AMIGO at the side table in the corner of the room."""
    scene = scenarios.corner()
    run = reproduce.solve_scene(scene, "yaw free", 0)
    view = basepose.view(
        amigo(), run.solution, scene=scene.solids, costmap=scene.costmap, target=scene.targets["yaw free"]
    )
    return view.set_camera(np.array([2.9, 1.0, 2.2]), np.array([0.9, 2.6, 0.5]))


def _collision_view(name: str, aware: bool, eye: list[float], focus: list[float]) -> basepose.View:
    scene = collision_scenes.COLLISION_SCENES[name]()
    run = collisions.run_collision_scene(scene)
    solution = run.aware if aware else run.unaware
    view = basepose.view(scene.robot, solution, scene=scene.scene, costmap=scene.costmap, target=scene.target)
    return view.set_camera(np.array(eye), np.array(focus))


def deep_table_unaware() -> basepose.View:
    """The can 0.40 m in on a table, solved without the scene: the elbow in the table top."""
    return _collision_view("deep_table", False, [2.6, -2.4, 1.7], [2.5, 0.1, 0.6])


def deep_table_aware() -> basepose.View:
    """The same grasp solved with the scene: the arm above the table top, the base at its end."""
    return _collision_view("deep_table", True, [2.0, -2.4, 1.7], [2.1, 0.1, 0.6])


def shelf_aware() -> basepose.View:
    """The can on the middle board of a bookcase, solved with the scene."""
    return _collision_view("shelf", True, [1.2, -2.0, 1.5], [1.9, 0.0, 0.8])


def approach_aware() -> basepose.View:
    """The can 0.30 m deep in a bookcase compartment, solved with the scene and a straight
    approach over the last 10 cm: the tip's path and the robot faded at the pre-grasp pose."""
    from basepose.reproduce import approach

    run = approach.run_approach_scene()
    scene = run.scene
    view = basepose.view(
        scene.robot, run.solution, scene=scene.scene, costmap=scene.costmap, target=scene.target
    )
    return view.set_camera(np.array([0.95, 1.1, 1.3]), np.array([2.0, -0.15, 0.8]))


VIEWS = {
    "table_view": table,
    "corner_view": corner,
    "deep_table_unaware_view": deep_table_unaware,
    "deep_table_view": deep_table_aware,
    "shelf_view": shelf_aware,
    "approach_view": approach_aware,
}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT, help=f"the folder of the PNGs (default {OUT})")
    parser.add_argument("--keep-html", action="store_true", help="keep each view's HTML beside its PNG")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as folder:
        for name, make in VIEWS.items():
            page = make().save_html((args.out if args.keep_html else Path(folder)) / f"{name}.html")
            print(f"wrote {screenshot(page, args.out / f'{name}.png')}")


if __name__ == "__main__":
    main()
