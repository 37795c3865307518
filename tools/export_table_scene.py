"""Writes the reproduction's table scene (``basepose.scenarios.table``) as files that the Rust
criterion bench reads: a ROS map_server map of its obstacles (``table_scene.yaml`` + ``.pgm``) and
``table_scene.json`` with the target, the initial base poses and the safety margin.

Run: ``.venv/bin/python tools/export_table_scene.py`` (``tests/test_scenarios_export.py`` checks that
the files match the scene).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from basepose import scenarios

OUT = Path(__file__).resolve().parents[1] / "benches" / "data"


def pgm_bytes(occupancy: np.ndarray) -> bytes:
    """A P5 PGM of an OccupancyGrid-layout array: obstacles black, free white, top row = highest y."""
    image = np.where(occupancy >= 65, 0, 254).astype(np.uint8)[::-1]
    height, width = image.shape
    return f"P5\n{width} {height}\n255\n".encode() + image.tobytes()


def main() -> None:
    scene = scenarios.table()
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "table_scene.pgm").write_bytes(pgm_bytes(scene.obstacles.occupancy))
    ox, oy = scene.obstacles.origin
    (OUT / "table_scene.yaml").write_text(
        f"image: table_scene.pgm\nresolution: {scene.obstacles.resolution}\norigin: [{ox}, {oy}, 0.0]\n"
        "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    data = {
        "source": "basepose.scenarios.table(), written by tools/export_table_scene.py",
        "tip": scenarios.TIP,
        "safety_margin": scenarios.SAFETY_MARGIN,
        "target": scene.targets["perpendicular"].tolist(),
        "initial_poses": scene.initial_poses.tolist(),
    }
    (OUT / "table_scene.json").write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {OUT}/table_scene.{{yaml,pgm,json}}")


if __name__ == "__main__":
    main()
