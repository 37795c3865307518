"""Run the paper's experiments (:mod:`basepose.scenarios`), check its claims, draw its figures.

``python -m basepose.reproduce [--out DIR]`` (or ``basepose reproduce``) prints the claim-by-claim
table of REPRODUCTION.md and writes every figure to DIR (default ``docs/figures``). Every number in
the table is a count (iterations, solves, converged runs), so the table is the same on every
machine; times are printed by ``basepose demo`` only.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import basepose
from basepose import scenarios

#: The two solvers every experiment runs with: basepose's defaults and the loop as published.
PRESETS: dict[str, basepose.SolverOptions] = {
    "basepose": basepose.SolverOptions(),
    "paper": basepose.SolverOptions.paper(),
}


@dataclass
class Run:
    """One solve of a scene: its label, start and :class:`basepose.Solution` (with trace)."""

    label: str
    start: np.ndarray
    solution: basepose.Solution


def solve_scene(
    scene: scenarios.Scene,
    label: str,
    start: int | np.ndarray = 0,
    *,
    preset: str = "basepose",
    joint_limit_gain: float | None = None,
) -> Run:
    """Solve target ``label`` of ``scene`` from initial pose ``start`` (an index into
    ``scene.initial_poses`` or a base pose), the arm at mid-range, recording the trace, with the
    options of ``PRESETS[preset]`` (and ``joint_limit_gain`` when given)."""
    options = PRESETS[preset].replace(record=True)
    if joint_limit_gain is not None:
        options = options.replace(joint_limit_gain=joint_limit_gain)
    if isinstance(start, (int, np.integer)):
        q0 = scene.q0(int(start))
    else:
        pose = np.asarray(start, dtype=float)
        if pose.shape != (3,):
            raise ValueError(f"start must be an index or a base pose [x, y, theta], got shape {pose.shape}")
        q0 = scene.robot.mid_configuration()
        q0[:3] = pose
    base = q0[:3].copy()
    solution = basepose.solve(
        scene.robot,
        scene.targets[label],
        q0,
        costmap=scene.costmap,
        free=scene.free.get(label, ()),
        options=options,
    )
    return Run(label, base, solution)


def run_table(preset: str = "basepose", scene: scenarios.Scene | None = None) -> list[Run]:
    """III-A: the table scene (built here unless given) from every initial pose."""
    scene = scenarios.table() if scene is None else scene
    return [solve_scene(scene, "perpendicular", i, preset=preset) for i in range(len(scene.initial_poses))]


def run_corner(preset: str = "basepose", scene: scenarios.Scene | None = None) -> list[Run]:
    """III-C: the four fixed grasp vectors and the free yaw, each one solve from initial pose 0."""
    scene = scenarios.corner() if scene is None else scene
    return [solve_scene(scene, label, 0, preset=preset) for label in scene.targets]


def run_sweep(preset: str = "basepose", start: int = 0, scene: scenarios.Scene | None = None) -> list[Run]:
    """III-D: the corner scene with yaw free, one solve per joint-limit gain from ``start``."""
    scene = scenarios.sweep() if scene is None else scene
    return [
        solve_scene(scene, "yaw free", start, preset=preset, joint_limit_gain=gain)
        for gain in scene.parameters["joint_limit_gains"]
    ]


def sweep_all_starts(preset: str = "basepose") -> dict[float, list[basepose.Solution]]:
    """III-D over every initial pose of the corner scene: gain -> one solution per start."""
    scene = scenarios.sweep()
    return {
        gain: [
            solve_scene(scene, "yaw free", i, preset=preset, joint_limit_gain=gain).solution
            for i in range(len(scene.initial_poses))
        ]
        for gain in scene.parameters["joint_limit_gains"]
    }


@dataclass
class InitialComparison:
    """IV: the circle-sampled start against the scene's random starts."""

    initial: basepose.InitialPose
    circle: Run
    random: list[Run] = field(default_factory=list)


def run_initial(preset: str = "basepose") -> InitialComparison:
    scene = scenarios.initial()
    p = scene.parameters
    start = basepose.initial_pose(
        scene.costmap,
        scene.object_xyz[:2],
        x_offset=p["x_offset"],
        y_offset=p["y_offset"],
        samples=p["samples"],
    )
    circle = solve_scene(scene, "yaw free", start.pose, preset=preset)
    random = [solve_scene(scene, "yaw free", i, preset=preset) for i in range(len(scene.initial_poses))]
    return InitialComparison(start, circle, random)


@dataclass
class BaselineRun:
    scene: str
    search: str
    result: basepose.BaselineResult


def run_baselines() -> list[BaselineRun]:
    """Grid search and population search on the table scene and on the corner scene (yaw free)."""
    runs = []
    for scene, label in ((scenarios.table(), "perpendicular"), (scenarios.corner(), "yaw free")):
        for search in (basepose.grid_search, basepose.population_search):
            result = search(
                scene.robot, scene.targets[label], costmap=scene.costmap, free=scene.free.get(label, ())
            )
            runs.append(BaselineRun(scene.name, search.__name__, result))
    return runs


# ---------------------------------------------------------------------------------------------
# The claims


@dataclass
class Claim:
    section: str
    claim: str
    paper: str
    ours: dict[str, str]  # preset -> what we measured
    holds: dict[str, bool]


def _converged(solutions: list[basepose.Solution]) -> list[basepose.Solution]:
    return [s for s in solutions if s.converged]


def _summary(solutions: list[basepose.Solution]) -> str:
    done = _converged(solutions)
    text = f"{len(done)}/{len(solutions)} converged"
    if done:
        its = [s.iterations for s in done]
        text += f" in median {int(np.median(its))}, max {max(its)} iterations"
    return text


def _median_iterations(solutions: list[basepose.Solution]) -> float:
    """The median iterations, a non-converged run counting as its whole budget."""
    return float(np.median([s.iterations for s in solutions]))


def collect() -> dict[str, object]:
    """Run every experiment for both presets (deterministic)."""
    results: dict[str, object] = {"baselines": run_baselines()}
    for preset in PRESETS:
        results[f"table/{preset}"] = run_table(preset)
        results[f"corner/{preset}"] = run_corner(preset)
        results[f"sweep/{preset}"] = run_sweep(preset)
        results[f"sweep_all/{preset}"] = sweep_all_starts(preset)
        results[f"initial/{preset}"] = run_initial(preset)
    return results


def claims(results: dict[str, object]) -> list[Claim]:
    rows: list[Claim] = []
    claim_limit = scenarios.table().parameters["iteration_claim"]

    # III-A
    ours, holds = {}, {}
    for preset in PRESETS:
        sols = [r.solution for r in results[f"table/{preset}"]]  # type: ignore[attr-defined]
        ours[preset] = _summary(sols)
        holds[preset] = all(s.converged and s.iterations <= claim_limit for s in sols)
    rows.append(
        Claim(
            "III-A",
            f"table scene: converges within {claim_limit} iterations from every initial pose",
            "always within 80 iterations (Fig. 5)",
            ours,
            holds,
        )
    )

    # III-C
    ours, holds = {}, {}
    for preset in PRESETS:
        runs = results[f"corner/{preset}"]
        fixed = [r for r in runs if r.label != "yaw free"]  # type: ignore[attr-defined]
        free = next(r for r in runs if r.label == "yaw free")  # type: ignore[attr-defined]
        parts = ", ".join(
            f"{r.label.removeprefix('yaw ')} deg: {r.solution.iterations}{'' if r.solution.converged else ' (not converged)'}"
            for r in fixed
        )
        total = sum(r.solution.iterations for r in fixed)
        state = "converged" if free.solution.converged else "not converged"
        ours[preset] = (
            f"yaw free: 1 solve, {free.solution.iterations} iterations ({state}); "
            f"fixed: 4 solves, {total} iterations ({parts})"
        )
        holds[preset] = free.solution.converged and free.solution.iterations < total
    rows.append(
        Claim(
            "III-C",
            "corner scene: yaw free converges in one solve where four fixed grasp vectors take four",
            "1 solve of 89 iterations vs 4 solves (Fig. 12)",
            ours,
            holds,
        )
    )

    # III-A / I: baselines
    baselines = results["baselines"]
    for search, paper in (
        ("grid_search", "[2]: >100 IK solutions, each several iterations: >= 10x"),
        ("population_search", "[4]: population 84, >= 84 IK solutions: >= 10x"),
    ):
        ours, holds = {}, {}
        for preset in PRESETS:
            parts, ok = [], True
            for scene_name, label_runs in (("table", "table"), ("corner", "corner")):
                b = next(x for x in baselines if x.scene == scene_name and x.search == search)  # type: ignore[attr-defined]
                if scene_name == "table":
                    mine = max(r.solution.iterations for r in results[f"table/{preset}"])  # type: ignore[attr-defined]
                    what = "our max over 12 starts"
                else:
                    mine = next(
                        r.solution.iterations
                        for r in results[f"corner/{preset}"]  # type: ignore[attr-defined]
                        if r.label == "yaw free"
                    )
                    what = "our yaw-free solve"
                r = b.result
                parts.append(
                    f"{label_runs}: {r.ik_iterations} iterations in {r.ik_calls} IK calls "
                    f"({r.converged_ik_iterations} in the {r.converged_ik_calls} converged ones) vs {mine} "
                    f"({what}): {r.ik_iterations / mine:.0f}x ({r.converged_ik_iterations / mine:.1f}x converged-only)"
                )
                ok = ok and r.valid and r.ik_iterations >= 10 * mine
            ours[preset] = "; ".join(parts)
            holds[preset] = ok
        rows.append(
            Claim(
                "III-A",
                f"{search.replace('_', ' ')} takes >= 10x our total iterations on the same scenes",
                paper,
                ours,
                holds,
            )
        )

    # III-D
    ours, holds = {}, {}
    for preset in PRESETS:
        sweep: dict[float, list[basepose.Solution]] = results[f"sweep_all/{preset}"]  # type: ignore[assignment]
        gains = list(sweep)
        medians = {g: _median_iterations(sweep[g]) for g in gains}
        counts = {g: len(_converged(sweep[g])) for g in gains}
        ours[preset] = "; ".join(
            f"gain {g:g}: {counts[g]}/{len(sweep[g])} converged, median {medians[g]:g}" for g in gains
        )
        zero, moderate, large = gains[0], gains[1:-1], gains[-1]
        best = min(moderate, key=lambda g: (medians[g], -counts[g]))
        bad_at_zero = counts[zero] < counts[best] or medians[zero] > medians[best]
        large_costs = medians[large] > medians[best]
        holds[preset] = bad_at_zero and large_costs
    rows.append(
        Claim(
            "III-D",
            "joint-limit gain 0 converges badly, a moderate gain restores it, a large gain costs iterations "
            "(corner, yaw free, all starts; median counts a failed run as its 500)",
            "gain 0 does not converge in the plotted iterations; moderate gains converge; the two largest need more (Fig. 14)",
            ours,
            holds,
        )
    )

    # IV
    ours, holds = {}, {}
    for preset in PRESETS:
        comparison: InitialComparison = results[f"initial/{preset}"]  # type: ignore[assignment]
        random = [r.solution for r in comparison.random]
        circle = comparison.circle.solution
        ours[preset] = (
            f"circle start: {circle.iterations} iterations ({'converged' if circle.converged else 'not converged'}); "
            f"random starts: {_summary(random)}"
        )
        holds[preset] = circle.converged and circle.iterations < _median_iterations(random)
    rows.append(
        Claim(
            "IV",
            "the circle-sampled start reduces iterations compared with a random start (corner, yaw free)",
            "claimed qualitatively, no number (Fig. 16)",
            ours,
            holds,
        )
    )
    return rows


def table_markdown(rows: list[Claim]) -> str:
    """The REPRODUCTION.md table."""
    lines = [
        "| section | claim | paper | basepose default | holds | `preset='paper'` | holds |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        cells = [row.section, row.claim, row.paper]
        for preset in PRESETS:
            cells += [row.ours[preset], "yes" if row.holds[preset] else "**no**"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


#: The figures ``reproduce`` writes, file name -> what it shows.
FIGURES = {
    "table_costmap.png": "Fig. 4: table scene, initial (red) and optimised (green) base poses",
    "table_convergence.png": "Fig. 5: table scene, |e| and H per iteration from every start",
    "table_topview.png": "table scene, AMIGO at the final configuration from start 0",
    "corner_topview.png": "Fig. 11: corner scene, grasp vectors and AMIGO at the yaw-free solution",
    "corner_convergence.png": "Fig. 12: corner scene, fixed grasp vectors (dashed) and yaw free (solid)",
    "corner_joints.png": "Fig. 13: corner scene, joint positions against their limits",
    "sweep_convergence.png": "Fig. 14: increasing joint-limit gain, |e| and H per iteration",
    "sweep_joints.png": "Fig. 15: joint positions for the gains of Fig. 14",
    "initial_samples.png": "Fig. 16: circle samples (red: collision, yellow: feasible, green: chosen)",
}


def write_figures(results: dict[str, object], out: Path, preset: str = "basepose") -> list[Path]:
    from basepose import plot

    out.mkdir(parents=True, exist_ok=True)
    table, corner, sweep = scenarios.table(), scenarios.corner(), scenarios.sweep()
    table_runs = results[f"table/{preset}"]
    corner_runs = results[f"corner/{preset}"]
    sweep_runs = results[f"sweep/{preset}"]
    initial: InitialComparison = results[f"initial/{preset}"]  # type: ignore[assignment]
    gain_labels = [f"gain {g:g}" for g in sweep.parameters["joint_limit_gains"]]
    figures = {
        "table_costmap.png": plot.costmap_poses(table, table_runs),
        "table_convergence.png": plot.convergence(table_runs, title="table scene (III-A)"),
        "table_topview.png": plot.top_view(table, table_runs[0]),  # type: ignore[index]
        "corner_topview.png": plot.top_view(corner, corner_runs[-1], grasp_runs=corner_runs),  # type: ignore[index]
        "corner_convergence.png": plot.convergence(
            corner_runs, title="corner scene (III-C)", solid=lambda run: run.label == "yaw free"
        ),
        "corner_joints.png": plot.joints(
            corner_runs, corner.robot, solid=lambda run: run.label == "yaw free", title="corner scene (III-C)"
        ),
        "sweep_convergence.png": plot.convergence(
            sweep_runs, labels=gain_labels, title="joint-limit gain sweep (III-D)"
        ),
        "sweep_joints.png": plot.joints(
            sweep_runs, sweep.robot, labels=gain_labels, title="joint-limit gain sweep (III-D)"
        ),
        "initial_samples.png": plot.initial_samples(scenarios.initial(), initial.initial),
    }
    paths = []
    for name, figure in figures.items():
        paths.append(plot.save(figure, out / name))
    return paths


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="basepose reproduce", description=__doc__)
    parser.add_argument("--out", default="docs/figures", help="folder for the figures (default docs/figures)")
    parser.add_argument("--no-figures", action="store_true", help="print the table only")
    args = parser.parse_args(argv)
    return reproduce(Path(args.out), figures=not args.no_figures)


def reproduce(out: Path, figures: bool = True) -> int:
    results = collect()
    print(table_markdown(claims(results)), end="")
    if figures:
        for path in write_figures(results, out):
            print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
