#!/usr/bin/env python3
"""Generate the self-collision matrices of basepose's own robot models
(python/basepose/data/amigo.srdf and pr2.srdf), as MoveIt's setup assistant makes one.

The shipped models' collision shapes are primitives that the project chose (tools/make_models.py),
so the published robots' SRDFs do not fit them; these are sampled from the models themselves. A
pair of links is disabled (``<disable_collisions>``) when ``Robot.sample_collision_pairs`` (2000
configurations of the whole tree, seed 0) finds it in collision always (reason ``Always``) or
never (``Never``), or in collision at the loaded joint positions (``Default``); and, with those
disabled, when it is in collision in more than half of 300 random configurations of the chain to
any of the robot's arm tips (``Often``: neighbouring cylinders that overlap through their joint,
as AMIGO's elbow's and wrist's do). Pairs that are rigidly connected or adjacent are never checked
and need no entry. The same model gives the same file.

Usage (after ``make build``):  .venv/bin/python tools/make_srdf.py [--out python/basepose/data]
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

import basepose

SAMPLES = 2000
SEED = 0
OFTEN_CONFIGURATIONS = 300


def disabled_pairs(name: str) -> list[tuple[str, str, str]]:
    """The pairs of shipped robot ``name`` to disable, each ``(link1, link2, reason)``, sorted."""
    tips = basepose.SHIPPED_ROBOTS[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", basepose.BaseposeWarning)
        robot = basepose.Robot.from_urdf(basepose.shipped_urdf(name), tips[0])
    sampled = robot.sample_collision_pairs(SAMPLES, seed=SEED)
    reasons: dict[tuple[str, str], str] = {}
    for pairs, reason in ((sampled.always, "Always"), (sampled.never, "Never"), (sampled.default, "Default")):
        for pair in pairs:
            reasons.setdefault(pair, reason)
    for tip in tips:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", basepose.BaseposeWarning)
            arm = basepose.Robot.from_urdf(basepose.shipped_urdf(name), tip)
        arm = arm.with_disabled_collisions(list(reasons))
        rng = np.random.default_rng(SEED)
        counts: dict[tuple[str, str], int] = {}
        for _ in range(OFTEN_CONFIGURATIONS):
            # Without a scene, every contact is a pair of the robot's own links.
            for contact in arm.collisions(arm.random_configuration(rng)):
                counts[contact.a, contact.b] = counts.get((contact.a, contact.b), 0) + 1
        for pair, count in counts.items():
            if 2 * count > OFTEN_CONFIGURATIONS:
                reasons.setdefault(pair, "Often")
    return sorted((a, b, reason) for (a, b), reason in reasons.items())


def srdf_text(name: str) -> str:
    """The SRDF of shipped robot ``name``: its disabled pairs (see the module's docstring)."""
    lines = [
        '<?xml version="1.0"?>',
        f"<!-- The self-collision matrix of basepose's own {name}.urdf, made by tools/make_srdf.py:",
        f"     {SAMPLES} sampled configurations (seed {SEED}) and {OFTEN_CONFIGURATIONS} per arm tip. -->",
        f"<robot name={quoteattr(name)}>",
    ]
    for a, b, reason in disabled_pairs(name):
        lines.append(
            f"  <disable_collisions link1={quoteattr(a)} link2={quoteattr(b)} reason={quoteattr(reason)}/>"
        )
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default = Path(__file__).resolve().parents[1] / "python" / "basepose" / "data"
    parser.add_argument("--out", type=Path, default=default, help="the folder to write NAME.srdf into")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for name in basepose.SHIPPED_ROBOTS:
        path = args.out / f"{name}.srdf"
        path.write_text(srdf_text(name), encoding="utf-8")
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
