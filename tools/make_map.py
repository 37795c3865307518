#!/usr/bin/env python3
"""Generate basepose's own example map (python/basepose/data/room.yaml and room.pgm).

A 10 m x 8 m flat in the ROS map_server format (trinary PGM, 0.05 m cells), drawn from
rectangles: outer walls, a partition wall with a doorway, a table, a bookcase along the top wall,
a pillar, and an unmapped (unknown) corner. It ships in the wheel, so that the README's and the
command line's examples run on a map the project owns.

Usage:  python3 tools/make_map.py [--out python/basepose/data]
"""

from __future__ import annotations

import argparse
from pathlib import Path

RESOLUTION = 0.05
ORIGIN = (-5.0, -4.0)
WIDTH, HEIGHT = 200, 160  # cells along x and y

FREE, OCCUPIED, UNKNOWN = 254, 0, 205  # map_saver's pixel values

#: (name, value, xmin, xmax, ymin, ymax) in metres, drawn in order (later ones win).
RECTANGLES = [
    ("unmapped corner", UNKNOWN, 3.6, 5.0, -4.0, -2.6),
    ("outer wall south", OCCUPIED, -5.0, 5.0, -4.0, -3.9),
    ("outer wall north", OCCUPIED, -5.0, 5.0, 3.9, 4.0),
    ("outer wall west", OCCUPIED, -5.0, -4.9, -4.0, 4.0),
    ("outer wall east", OCCUPIED, 4.9, 5.0, -4.0, 4.0),
    ("partition wall", OCCUPIED, -0.05, 0.05, -4.0, 1.0),
    ("table", OCCUPIED, 1.4, 2.6, -0.4, 0.4),
    ("bookcase", OCCUPIED, -3.5, -1.5, 3.5, 3.9),
    ("pillar", OCCUPIED, -2.6, -2.2, -1.2, -0.8),
]

YAML = """\
image: room.pgm
mode: trinary
resolution: {resolution}
origin: [{ox}, {oy}, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
"""


def pixels() -> list[list[int]]:
    """The image, top row (highest y) first."""
    grid = [[FREE] * WIDTH for _ in range(HEIGHT)]  # grid[row][col], row 0 the lowest y
    for _name, value, xmin, xmax, ymin, ymax in RECTANGLES:
        for row in range(HEIGHT):
            y = ORIGIN[1] + (row + 0.5) * RESOLUTION
            if not ymin <= y <= ymax:
                continue
            for col in range(WIDTH):
                x = ORIGIN[0] + (col + 0.5) * RESOLUTION
                if xmin <= x <= xmax:
                    grid[row][col] = value
    return grid[::-1]


def pgm() -> bytes:
    header = f"P5\n# basepose example map, written by tools/make_map.py\n{WIDTH} {HEIGHT}\n255\n"
    return header.encode() + bytes(v for row in pixels() for v in row)


def yaml() -> str:
    return YAML.format(resolution=RESOLUTION, ox=ORIGIN[0], oy=ORIGIN[1])


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--out", type=Path, default=Path(__file__).resolve().parents[1] / "python/basepose/data"
    )
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "room.pgm").write_bytes(pgm())
    (args.out / "room.yaml").write_text(yaml())
    print(f"wrote {args.out / 'room.yaml'} and room.pgm ({WIDTH} x {HEIGHT} cells of {RESOLUTION} m)")


if __name__ == "__main__":
    main()
