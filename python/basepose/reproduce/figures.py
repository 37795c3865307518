"""The reproduction's figures (:mod:`basepose.plot`), for both presets where they differ."""

from __future__ import annotations

from pathlib import Path

from basepose import scenarios
from basepose.reproduce.collisions import CollisionRun, collision_figures
from basepose.reproduce.runs import PRESETS, Results

#: What the presets are called in titles.
PRESET_TITLES = {"basepose": "basepose default", "paper": "paper preset"}

#: The figures ``reproduce`` writes, file name -> what it shows.
FIGURES = {
    "table_costmap.png": "Fig. 4: table scene, initial (red) and optimised (green) base poses (default)",
    "table_convergence.png": "Fig. 5: table scene, |e| and H per iteration from every start (default)",
    "table_convergence_paper.png": "Fig. 5 with the paper preset",
    "table_topview.png": "table scene, AMIGO at the final configuration from start 0 (default)",
    "corner_topview.png": "Fig. 11: corner scene, grasp vectors and AMIGO at the yaw-free solution (default)",
    "corner_convergence.png": "Fig. 12: corner scene, fixed grasp vectors (dashed) and yaw free (solid) (default)",
    "corner_convergence_paper.png": "Fig. 12 with the paper preset: the fixed grasp vectors that fail",
    "corner_joints.png": "Fig. 13: corner scene, joint positions against their limits (default)",
    "corner_choice.png": "III-C in one call: every candidate's base pose (both arms, 4 vectors and yaw free), the chosen one (default)",
    "sweep_convergence.png": "Fig. 14: increasing joint-limit gain, |e| and H per iteration (default)",
    "sweep_convergence_paper.png": "Fig. 14 with the paper preset",
    "sweep_joints.png": "Fig. 15: joint positions for the gains of Fig. 14 (default)",
    "sweep_joints_paper.png": "Fig. 15 with the paper preset",
    "initial_samples.png": "Fig. 16: circle samples (red: collision, yellow: feasible, green: chosen)",
    "collision_desk.png": "table scene with the desk as a box: unaware and collision-aware answer, side and top",
    "collision_shelf.png": "can on the middle board of a bookcase: unaware and collision-aware answer",
    "collision_deep_table.png": "can 0.40 m in on a table: unaware and collision-aware answer",
    "collision_corner_table.png": "corner scene with the side table as a box: unaware and collision-aware answer",
}


def write_figures(results: Results, collision_runs: dict[str, CollisionRun], out: Path) -> list[Path]:
    """Draws every figure of ``FIGURES`` into ``out``."""
    from basepose import plot

    out.mkdir(parents=True, exist_ok=True)
    table, corner, sweep = scenarios.table(), scenarios.corner(), scenarios.sweep()
    gain_labels = [f"gain {g:g}" for g in sweep.parameters["joint_limit_gains"]]
    figures = {
        "table_costmap.png": plot.costmap_poses(
            table, results.table["basepose"], title=f"table scene (III-A), {PRESET_TITLES['basepose']}"
        ),
        "table_topview.png": plot.top_view(table, results.table["basepose"][0]),
        "corner_topview.png": plot.top_view(
            corner, results.corner["basepose"][-1], grasp_runs=results.corner["basepose"]
        ),
        "corner_joints.png": plot.joints(
            results.corner["basepose"],
            corner.robot,
            solid=lambda run: run.label == "yaw free",
            title=f"corner scene (III-C), {PRESET_TITLES['basepose']}",
        ),
        "initial_samples.png": plot.initial_samples(scenarios.initial(), results.initial["basepose"].initial),
        "corner_choice.png": plot.choice(
            results.choice["basepose"].candidates,
            results.choice["basepose"].choice,
            costmap=corner.costmap,
            labels=results.choice["basepose"].labels,
            title=f"corner scene (III-C) in one call, by H, {PRESET_TITLES['basepose']}",
        ),
    }
    for preset in PRESETS:
        suffix = "" if preset == "basepose" else f"_{preset}"
        name = PRESET_TITLES[preset]
        figures[f"table_convergence{suffix}.png"] = plot.convergence(
            results.table[preset], title=f"table scene (III-A), {name}"
        )
        figures[f"corner_convergence{suffix}.png"] = plot.convergence(
            results.corner[preset],
            title=f"corner scene (III-C), {name}",
            solid=lambda run: run.label == "yaw free",
        )
        figures[f"sweep_convergence{suffix}.png"] = plot.convergence(
            results.sweep[preset], labels=gain_labels, title=f"joint-limit gain sweep (III-D), {name}"
        )
        figures[f"sweep_joints{suffix}.png"] = plot.joints(
            results.sweep[preset],
            sweep.robot,
            labels=gain_labels,
            title=f"joint-limit gain sweep (III-D), {name}",
        )
    figures.update(collision_figures(collision_runs))
    return [plot.save(figure, out / file) for file, figure in figures.items()]
