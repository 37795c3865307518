"""Which part of basepose's default explains what: each addition to the published loop switched on
alone (paper preset + one) and off alone (default - one), on the table scene (why the default
needs fewer iterations) and on the corner scene with yaw free at joint-limit gain 0 (what removes
the gain-0 stall of III-D).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

import basepose
from basepose import scenarios
from basepose.reproduce.runs import PRESETS, Run, from_every_start

_PAPER = PRESETS["paper"]
_DEFAULT = PRESETS["basepose"]

#: What each addition changes, as options: the paper preset's value, the default's.
ADDITIONS: dict[str, tuple[dict[str, Any], dict[str, Any]]] = {
    "clipping and step scaling": (
        {"max_linear_error": np.inf, "max_angular_error": np.inf, "max_joint_step": np.inf},
        {
            "max_linear_error": _DEFAULT.max_linear_error,
            "max_angular_error": _DEFAULT.max_angular_error,
            "max_joint_step": _DEFAULT.max_joint_step,
        },
    ),
    "null-space fade": ({"null_space_fade": 0.0}, {"null_space_fade": _DEFAULT.null_space_fade}),
    "joint locking": ({"lock_joints_at_limits": False}, {"lock_joints_at_limits": True}),
    "sliding along obstacles": ({"slide_along_obstacles": False}, {"slide_along_obstacles": True}),
    "metric projection": ({"literal_joint_limit_term": True}, {"literal_joint_limit_term": False}),
    "twist-swing error": ({"twist_swing_error": False}, {"twist_swing_error": True}),
    "restarts": ({"max_restarts": 0}, {"max_restarts": _DEFAULT.max_restarts}),
}


def variants() -> dict[str, basepose.SolverOptions]:
    """The solvers compared: the two presets, each addition on the paper preset and each one
    off the default."""
    out = {"paper preset": _PAPER, "default": _DEFAULT}
    for name, (off, on) in ADDITIONS.items():
        out[f"paper + {name}"] = _PAPER.replace(**on)
        out[f"default - {name}"] = _DEFAULT.replace(**off)
    return out


@dataclass
class Ablation:
    """One variant's runs on one experiment."""

    variant: str
    runs: list[Run]

    def summary(self) -> str:
        converged = [r for r in self.runs if r.solution.converged]
        its = [r.solution.iterations for r in converged]
        span = f"{min(its)}-{max(its)}" if its else "-"
        truncated = sum(r.solution.truncated_iterations for r in self.runs)
        total = sum(r.solution.iterations for r in self.runs)
        return (
            f"| {self.variant} | {len(converged)}/{len(self.runs)} | {span} | "
            f"{int(np.median([r.cost for r in self.runs]))} | {truncated} of {total} |"
        )


def table_scene() -> list[Ablation]:
    """Every variant on the table scene from every start."""
    scene = scenarios.table()
    return [
        Ablation(name, from_every_start(scene, "perpendicular", options=o)) for name, o in variants().items()
    ]


def gain_zero() -> list[Ablation]:
    """Every variant on the corner scene, yaw free, joint-limit gain 0, from every start."""
    scene = scenarios.sweep()
    return [
        Ablation(name, from_every_start(scene, "yaw free", options=o.replace(joint_limit_gain=0.0)))
        for name, o in variants().items()
    ]


def markdown(title: str, rows: list[Ablation]) -> str:
    """A REPRODUCTION.md table of ``rows``."""
    lines = [
        f"**{title}**",
        "",
        "| solver | converged | iterations (converged runs) | median (failed at budget) | "
        "truncated base steps |",
        "|---|---|---|---|---|",
        *(row.summary() for row in rows),
    ]
    return "\n".join(lines) + "\n"
