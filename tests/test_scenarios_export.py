"""The table scene's files for the Rust bench (benches/data, tools/export_table_scene.py) are the
scene itself: same obstacles cell for cell, same target and starts."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import basepose
from basepose import scenarios

DATA = Path(__file__).resolve().parents[1] / "benches" / "data"


def test_the_exported_table_scene_matches_the_scenario() -> None:
    scene = scenarios.table()
    exported = basepose.Costmap.from_ros_map(DATA / "table_scene.yaml")
    assert (exported.width, exported.height) == (scene.obstacles.width, scene.obstacles.height)
    assert exported.origin == scene.obstacles.origin
    np.testing.assert_array_equal(exported.occupancy >= 65, scene.obstacles.occupancy >= 65)
    data = json.loads((DATA / "table_scene.json").read_text())
    np.testing.assert_array_equal(np.array(data["target"]), scene.targets["perpendicular"])
    np.testing.assert_array_equal(np.array(data["initial_poses"]), scene.initial_poses)
    assert data["safety_margin"] == scenarios.SAFETY_MARGIN and data["tip"] == scenarios.TIP
