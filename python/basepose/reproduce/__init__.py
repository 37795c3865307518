"""Run the paper's experiments (:mod:`basepose.scenarios`), check its claims, draw its figures.

``python -m basepose.reproduce [--out DIR]`` (or ``basepose reproduce``) prints the tables of
REPRODUCTION.md (the claims, the one-call choice of III-C, the ablations, then the collision
scenes) and writes every figure to DIR (default
``docs/figures``). Every number in the tables is a count (iterations, solves, converged runs), so
they are the same on every machine; times are printed by ``basepose demo`` only.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from basepose.reproduce import ablations
from basepose.reproduce.claims import Claim, by_hand, choice_markdown, claims, table_markdown
from basepose.reproduce.collisions import (
    CollisionRun,
    collision_markdown,
    run_collision_scene,
    run_collision_scenes,
)
from basepose.reproduce.figures import FIGURES, write_figures
from basepose.reproduce.runs import (
    PRESETS,
    BaselineRun,
    ChoiceRun,
    InitialComparison,
    Results,
    Run,
    collect,
    run_choice,
    run_corner,
    run_initial,
    run_sweep,
    run_table,
    solve_scene,
    sweep_all_starts,
)

__all__ = [
    "FIGURES",
    "PRESETS",
    "BaselineRun",
    "ChoiceRun",
    "Claim",
    "CollisionRun",
    "InitialComparison",
    "Results",
    "Run",
    "ablation_markdown",
    "by_hand",
    "choice_markdown",
    "claims",
    "collision_markdown",
    "collect",
    "reproduce",
    "run_choice",
    "run_collision_scene",
    "run_collision_scenes",
    "run_corner",
    "run_initial",
    "run_sweep",
    "run_table",
    "solve_scene",
    "sweep_all_starts",
    "table_markdown",
    "write_figures",
]


def ablation_markdown() -> str:
    """The ablation tables of REPRODUCTION.md."""
    return (
        ablations.markdown("Table scene (III-A), 12 starts", ablations.table_scene())
        + "\n"
        + ablations.markdown(
            "Corner scene, yaw free, joint-limit gain 0 (III-D), 9 starts", ablations.gain_zero()
        )
    )


def reproduce(out: Path, figures: bool = True) -> int:
    """Prints the claims, the one-call choice and the ablation tables; writes the figures into
    ``out`` unless not ``figures``."""
    results = collect()
    print(table_markdown(claims(results)))
    print(choice_markdown(results))
    print(ablation_markdown())
    collision_runs = run_collision_scenes()
    print(collision_markdown(collision_runs), end="")
    if figures:
        for path in write_figures(results, collision_runs, out):
            print(f"wrote {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="basepose reproduce", description=__doc__)
    parser.add_argument("--out", default="docs/figures", help="folder for the figures (default docs/figures)")
    parser.add_argument("--no-figures", action="store_true", help="print the tables only")
    args = parser.parse_args(argv)
    return reproduce(Path(args.out), figures=not args.no_figures)
