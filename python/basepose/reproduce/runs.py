"""The experiments of the paper's sections III and IV on basepose's scenes, for both presets.

Everything here is deterministic (seeded baselines, fixed starts), so every count is the same on
every machine. :func:`collect` runs all of it once into :class:`Results`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

import basepose
from basepose import scenarios

#: The two solvers every experiment runs with: basepose's defaults and the loop as published.
PRESETS: dict[str, basepose.SolverOptions] = {
    "basepose": basepose.SolverOptions(),
    "paper": basepose.SolverOptions.paper(),
}

#: The per-candidate IK iteration caps the baselines are charged at, and the seeds they run with.
BASELINE_CAPS = (20, 50, 100)
BASELINE_SEEDS = tuple(range(10))


@dataclass
class Run:
    """One solve of a scene: its label, start and :class:`basepose.Solution` (with trace)."""

    label: str
    start: np.ndarray
    solution: basepose.Solution
    #: The iteration budget of the solve: a run that failed is charged this many.
    budget: int = 500

    @property
    def cost(self) -> int:
        """Iterations, a failed run counted at its budget."""
        return self.solution.iterations if self.solution.converged else self.budget


def solve_scene(
    scene: scenarios.Scenario,
    label: str,
    start: int | np.ndarray = 0,
    *,
    preset: str = "basepose",
    joint_limit_gain: float | None = None,
    options: basepose.SolverOptions | None = None,
    on_costmap: bool = True,
) -> Run:
    """Solve target ``label`` of ``scene`` from initial pose ``start`` (an index into
    ``scene.initial_poses`` or a base pose), the arm at mid-range, recording the trace, with
    ``options`` or those of ``PRESETS[preset]`` (and ``joint_limit_gain`` when given), on the
    scene's costmap unless not ``on_costmap``."""
    if isinstance(start, (int, np.integer)):
        q0 = scene.q0(int(start))
    else:
        pose = np.asarray(start, dtype=float)
        if pose.shape != (3,):
            raise ValueError(f"start must be an index or a base pose [x, y, theta], got shape {pose.shape}")
        q0 = scene.robot.mid_configuration()
        q0[:3] = pose
    options = (PRESETS[preset] if options is None else options).replace(record=True)
    if joint_limit_gain is not None:
        options = options.replace(joint_limit_gain=joint_limit_gain)
    solution = basepose.solve(
        scene.robot,
        scene.targets[label],
        q0,
        costmap=scene.costmap if on_costmap else None,
        free=scene.free.get(label, ()),
        options=options,
    )
    return Run(label, q0[:3].copy(), solution, options.max_iterations)


def from_every_start(scene: scenarios.Scenario, label: str, **kwargs: object) -> list[Run]:
    """``solve_scene`` from each of the scene's initial poses."""
    return [solve_scene(scene, label, i, **kwargs) for i in range(len(scene.initial_poses))]  # type: ignore[arg-type]


def run_table(preset: str = "basepose", scene: scenarios.Scenario | None = None) -> list[Run]:
    """III-A: the table scene (built here unless given) from every initial pose."""
    scene = scenarios.table() if scene is None else scene
    return from_every_start(scene, "perpendicular", preset=preset)


def run_corner(preset: str = "basepose", scene: scenarios.Scenario | None = None) -> list[Run]:
    """III-C: the four fixed grasp vectors and the free yaw, each one solve from initial pose 0."""
    scene = scenarios.corner() if scene is None else scene
    return [solve_scene(scene, label, 0, preset=preset) for label in scene.targets]


def run_sweep(preset: str = "basepose", start: int = 0, scene: scenarios.Scenario | None = None) -> list[Run]:
    """III-D: the corner scene with yaw free, one solve per joint-limit gain from ``start``."""
    scene = scenarios.sweep() if scene is None else scene
    return [
        solve_scene(scene, "yaw free", start, preset=preset, joint_limit_gain=gain)
        for gain in scene.parameters["joint_limit_gains"]
    ]


def sweep_all_starts(preset: str = "basepose", *, on_costmap: bool = True) -> dict[float, list[Run]]:
    """III-D from every initial pose of the corner scene: gain -> one run per start. Without
    ``on_costmap`` the base is never blocked, so that only the joint limits can hold a solve
    back."""
    scene = scenarios.sweep()
    return {
        gain: from_every_start(scene, "yaw free", preset=preset, joint_limit_gain=gain, on_costmap=on_costmap)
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
    random = from_every_start(scene, "yaw free", preset=preset)
    return InitialComparison(start, circle, random)


@dataclass
class BaselineRun:
    """One baseline search: the scene, the search, its seed and per-candidate IK cap."""

    scene: str
    search: str
    seed: int
    cap: int
    result: basepose.BaselineResult


def run_baselines() -> list[BaselineRun]:
    """Grid search and population search on the table scene and on the corner scene (yaw free),
    for every seed of ``BASELINE_SEEDS`` and per-candidate IK cap of ``BASELINE_CAPS``."""
    runs = []
    for scene, label in ((scenarios.table(), "perpendicular"), (scenarios.corner(), "yaw free")):
        for cap in BASELINE_CAPS:
            ik = basepose.GridSearchOptions().ik.replace(max_iterations=cap)
            for seed in BASELINE_SEEDS:
                grid = basepose.GridSearchOptions(ik=ik, seed=seed)
                population = basepose.PopulationSearchOptions(ik=ik, seed=seed)
                target, free = scene.targets[label], scene.free.get(label, ())
                g = basepose.grid_search(scene.robot, target, costmap=scene.costmap, free=free, options=grid)
                p = basepose.population_search(
                    scene.robot, target, costmap=scene.costmap, free=free, options=population
                )
                runs.append(BaselineRun(scene.name, "grid_search", seed, cap, g))
                runs.append(BaselineRun(scene.name, "population_search", seed, cap, p))
    return runs


@dataclass
class ChoiceRun:
    """III-C in one call: the corner scene's four grasp vectors and the free yaw for both arms as
    the candidates of one ``solve_best`` (ranked by H, as the paper chooses), against the same
    candidates solved one by one with ``solve``, from the default start (the circle of section IV
    around the can, mirrored for the right arm)."""

    labels: list[str]
    candidates: list[basepose.Candidate]
    choice: basepose.Choice
    separate: list[basepose.Solution]
    #: Which candidates are the paper's own four (the left arm, the fixed grasp vectors).
    papers: list[int]
    #: ``solve_best`` of the paper's own four alone.
    papers_choice: basepose.Choice
    budget: int = 500


#: The corner scene's arms, as ``run_choice`` labels them.
ARMS = {"left": "amigo/grippoint_left", "right": "amigo/grippoint_right"}


def run_choice(preset: str = "basepose", scene: scenarios.Scenario | None = None) -> ChoiceRun:
    """III-C in one call (see :class:`ChoiceRun`)."""
    scene = scenarios.corner() if scene is None else scene
    options = PRESETS[preset]
    urdf = basepose.shipped_urdf("amigo")
    labels: list[str] = []
    candidates: list[basepose.Candidate] = []
    papers: list[int] = []
    for arm, tip in ARMS.items():
        robot = scene.robot if tip == scene.robot.tip_link else basepose.Robot.from_urdf(urdf, tip)
        for label, target in scene.targets.items():
            if arm == "left" and label != "yaw free":
                papers.append(len(candidates))
            labels.append(f"{arm} arm, {label}")
            candidates.append(basepose.Candidate(robot, target, free=scene.free.get(label, ())))
    choice = basepose.solve_best(candidates, costmap=scene.costmap, options=options)
    separate = [
        basepose.solve(c.robot, c.target, costmap=scene.costmap, free=c.free, options=options)
        for c in candidates
    ]
    four = basepose.solve_best([candidates[i] for i in papers], costmap=scene.costmap, options=options)
    return ChoiceRun(labels, candidates, choice, separate, papers, four, options.max_iterations)


@dataclass
class Results:
    """Every experiment's runs, by preset."""

    table: dict[str, list[Run]]
    corner: dict[str, list[Run]]
    #: The corner scene's targets from every start: label -> runs.
    corner_all: dict[str, dict[str, list[Run]]]
    sweep: dict[str, list[Run]]
    sweep_all: dict[str, dict[float, list[Run]]]
    sweep_open: dict[str, dict[float, list[Run]]]
    initial: dict[str, InitialComparison]
    baselines: list[BaselineRun]
    #: III-C in one call.
    choice: dict[str, ChoiceRun]


def collect() -> Results:
    """Run every experiment for both presets (deterministic)."""
    corner = scenarios.corner()
    return Results(
        table={p: run_table(p) for p in PRESETS},
        corner={p: run_corner(p, corner) for p in PRESETS},
        corner_all={
            p: {label: from_every_start(corner, label, preset=p) for label in corner.targets} for p in PRESETS
        },
        sweep={p: run_sweep(p) for p in PRESETS},
        sweep_all={p: sweep_all_starts(p) for p in PRESETS},
        sweep_open={p: sweep_all_starts(p, on_costmap=False) for p in PRESETS},
        initial={p: run_initial(p) for p in PRESETS},
        baselines=run_baselines(),
        choice={p: run_choice(p, corner) for p in PRESETS},
    )
