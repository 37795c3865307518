"""The paper's claims, checked against :class:`~basepose.reproduce.runs.Results`.

Every "holds" is computed from the measured numbers, never typed in. Where runs from several
starts are summarised, the statistic is the same everywhere: converged count, then the worst and
the mean iterations over all starts, a failed run counted at its iteration budget.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from basepose import scenarios
from basepose.reproduce.runs import BASELINE_CAPS, PRESETS, BaselineRun, ChoiceRun, Results, Run


@dataclass
class Claim:
    section: str
    claim: str
    paper: str
    ours: dict[str, str]  # preset -> what we measured
    holds: dict[str, bool]


def worst(runs: Sequence[Run]) -> int:
    return max(r.cost for r in runs)


def mean(runs: Sequence[Run]) -> float:
    return float(np.mean([r.cost for r in runs]))


def summary(runs: Sequence[Run]) -> str:
    """`c/n converged; worst W, mean M iterations` (failures at their budget)."""
    converged = sum(r.solution.converged for r in runs)
    return f"{converged}/{len(runs)} converged; worst {worst(runs)}, mean {mean(runs):.1f} iterations"


def _table(results: Results) -> Claim:
    limit = scenarios.table().parameters["iteration_claim"]
    ours, holds = {}, {}
    for preset in PRESETS:
        runs = results.table[preset]
        ours[preset] = summary(runs)
        holds[preset] = all(r.solution.converged and r.solution.iterations <= limit for r in runs)
    return Claim(
        "III-A",
        "table scene: converges within 80 iterations from every initial pose",
        "always within 80 iterations (Fig. 5)",
        ours,
        holds,
    )


def _corner(results: Results) -> Claim:
    ours, holds = {}, {}
    for preset in PRESETS:
        runs = results.corner[preset]
        fixed = [r for r in runs if r.label != "yaw free"]
        free = next(r for r in runs if r.label == "yaw free")
        total = sum(r.cost for r in fixed)
        parts = ", ".join(
            f"{r.label.removeprefix('yaw ')} deg: {r.cost}{'' if r.solution.converged else ' (not converged)'}"
            for r in fixed
        )
        every = results.corner_all[preset]
        fixed_total = [
            sum(runs[i].cost for label, runs in every.items() if label != "yaw free") for i in range(9)
        ]
        state = "converged" if free.solution.converged else "not converged"
        ours[preset] = (
            f"start 0: yaw free 1 solve, {free.cost} iterations ({state}); fixed 4 solves, {total} iterations "
            f"({parts}). All 9 starts: yaw free {summary(every['yaw free'])}; the 4 fixed together worst "
            f"{max(fixed_total)}, mean {np.mean(fixed_total):.1f}"
        )
        holds[preset] = free.solution.converged and free.cost < total
    return Claim(
        "III-C",
        "corner scene: yaw free converges in one solve where four fixed grasp vectors take four",
        "1 solve of 89 iterations vs 4 solves (Fig. 12)",
        ours,
        holds,
    )


def _baseline_cell(runs: list[BaselineRun], ours_worst: int, ours_mean: float) -> tuple[str, bool]:
    """One scene's baseline figures against ours, and whether the fair total is >= 10x our worst."""
    parts = []
    for cap in BASELINE_CAPS:
        at_cap = [b for b in runs if b.cap == cap]
        totals = [b.result.ik_iterations for b in at_cap]
        valid = sum(b.result.valid for b in at_cap)
        parts.append(
            f"cap {cap}: {int(np.median(totals))} [{min(totals)}-{max(totals)}], {valid}/{len(at_cap)} valid"
        )
    lower = [b.result.converged_ik_iterations for b in runs if b.cap == max(BASELINE_CAPS)]
    # The fair total: per seed, the cheapest cap that still finds a valid base pose.
    fair = []
    for seed in sorted({b.seed for b in runs}):
        found = [b.result.ik_iterations for b in runs if b.seed == seed and b.result.valid]
        if found:
            fair.append(min(found))
    fair_median = float(np.median(fair)) if fair else float("nan")
    text = (
        f"{'; '.join(parts)}; converged-only (cap {max(BASELINE_CAPS)}) {int(np.median(lower))}; "
        f"cheapest valid cap per seed {fair_median:.0f} = {fair_median / ours_worst:.1f}x our worst "
        f"({ours_worst}), {fair_median / ours_mean:.1f}x our mean ({ours_mean:.1f})"
    )
    return text, bool(fair) and fair_median >= 10 * ours_worst


def _baselines(results: Results) -> list[Claim]:
    rows = []
    papers = {
        "grid_search": "[2]: >100 IK solutions, each several iterations: >= 10x",
        "population_search": "[4]: population 84, >= 84 IK solutions: >= 10x",
    }
    for search, paper in papers.items():
        ours, holds = {}, {}
        for preset in PRESETS:
            parts, ok = [], True
            for scene_name, mine in (
                ("table", results.table[preset]),
                ("corner", results.corner_all[preset]["yaw free"]),
            ):
                runs = [b for b in results.baselines if b.scene == scene_name and b.search == search]
                text, holds_here = _baseline_cell(runs, worst(mine), mean(mine))
                parts.append(f"{scene_name}: {text}")
                ok = ok and holds_here
            ours[preset] = ". ".join(parts)
            holds[preset] = ok
        rows.append(
            Claim(
                "III-A",
                f"{search.replace('_', ' ')} takes >= 10x our iterations on the same scenes (baseline: median "
                f"[range] over {len({b.seed for b in results.baselines})} seeds, at each per-candidate IK cap)",
                paper,
                ours,
                holds,
            )
        )
    return rows


def _sweep_text(sweep: dict[float, list[Run]]) -> str:
    parts = []
    for gain, runs in sweep.items():
        converged = sum(r.solution.converged for r in runs)
        truncated = sum(r.solution.truncated_iterations for r in runs)
        total = sum(r.solution.iterations for r in runs)
        parts.append(
            f"gain {gain:g}: {converged}/{len(runs)}, median {int(np.median([r.cost for r in runs]))}, "
            f"{truncated}/{total} truncated"
        )
    return "; ".join(parts)


def _sweep_holds(sweep: dict[float, list[Run]]) -> bool:
    gains = list(sweep)
    medians = {g: float(np.median([r.cost for r in sweep[g]])) for g in gains}
    counts = {g: sum(r.solution.converged for r in sweep[g]) for g in gains}
    zero, moderate, large = gains[0], gains[1:-1], gains[-1]
    best = min(moderate, key=lambda g: (medians[g], -counts[g]))
    bad_at_zero = counts[zero] < counts[best] or medians[zero] > medians[best]
    return bad_at_zero and medians[large] > medians[best]


def _sweeps(results: Results) -> list[Claim]:
    claim = (
        "joint-limit gain 0 converges badly, a moderate gain restores it, a large gain costs iterations "
        "(yaw free, all 9 starts: converged, median with failures at budget, base steps truncated by the costmap)"
    )
    paper = "gain 0 does not converge in the plotted iterations; moderate gains converge; the two largest need more (Fig. 14)"
    rows = []
    for where, sweeps in (
        ("corner scene", results.sweep_all),
        ("the same targets and starts without a costmap (the base never blocked)", results.sweep_open),
    ):
        rows.append(
            Claim(
                "III-D",
                f"{claim}; {where}",
                paper,
                {p: _sweep_text(sweeps[p]) for p in PRESETS},
                {p: _sweep_holds(sweeps[p]) for p in PRESETS},
            )
        )
    return rows


def _initial(results: Results) -> Claim:
    ours, holds = {}, {}
    for preset in PRESETS:
        comparison = results.initial[preset]
        circle = comparison.circle
        state = "converged" if circle.solution.converged else "not converged"
        ours[preset] = (
            f"circle start: {circle.cost} iterations ({state}); random starts: {summary(comparison.random)}"
        )
        holds[preset] = circle.solution.converged and circle.cost < np.median(
            [r.cost for r in comparison.random]
        )
    return Claim(
        "IV",
        "the circle-sampled start reduces iterations compared with a random start (corner, yaw free)",
        "claimed qualitatively, no number (Fig. 16)",
        ours,
        holds,
    )


def by_hand(run: ChoiceRun, among: Sequence[int] | None = None) -> int | None:
    """The paper's choice by hand: of the separately solved candidates (``among``, or all) that
    converged, the one with the lowest H (the first of equals)."""
    indices = range(len(run.separate)) if among is None else among
    converged = [i for i in indices if run.separate[i].converged]
    return min(converged, key=lambda i: (run.separate[i].joint_limit_cost, i)) if converged else None


def choice_iterations(run: ChoiceRun) -> int:
    """The iterations of a ``solve_best`` call, a candidate that did not converge counted at its
    budget."""
    return sum(s.iterations if s.converged else run.budget for s in run.choice.solutions if s is not None)


def _choice(results: Results) -> Claim:
    ours, holds = {}, {}
    for preset in PRESETS:
        run = results.choice[preset]
        choice = run.choice
        hand, hand_four = by_hand(run), by_hand(run, run.papers)
        converged = sum(s is not None and s.converged for s in choice.solutions)

        def name(i: int | None, run: ChoiceRun = run) -> str:
            return "none" if i is None else f"{run.labels[i]} (H {run.separate[i].joint_limit_cost:.4f})"

        four = run.papers_choice
        four_best = None if four.best is None else run.papers[four.best]
        ours[preset] = (
            f"1 call, {len(run.candidates)} candidates, {converged} converged, {choice_iterations(run)} "
            f"iterations in all; chosen: {name(choice.best)}; by hand from {len(run.separate)} separate "
            f"solves: {name(hand)}. The paper's own four (left arm, fixed vectors): in one call "
            f"{name(four_best)}, by hand {name(hand_four)}"
        )
        same = all(
            s is not None and np.array_equal(s.q, alone.q)
            for s, alone in zip(choice.solutions, run.separate, strict=True)
        )
        holds[preset] = choice.best is not None and choice.best == hand and four_best == hand_four and same
    return Claim(
        "III-C",
        "one call chooses the arm and the grasp by H among the four grasp vectors and the free yaw of "
        "both arms: the choice made by hand from separate solves",
        "4 separate solves, the lowest H chosen by hand (the green vector, Fig. 11-12)",
        ours,
        holds,
    )


def choice_markdown(results: Results) -> str:
    """REPRODUCTION.md's table of the one-call choice: every candidate, for both presets; ``#`` is
    its index in the candidates, the number that ``docs/figures/corner_choice.png`` writes beside
    its base pose."""
    lines = [
        "| # | candidate | default: status | iterations | H | rank | paper preset: status | iterations | H | rank |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    runs = [results.choice[p] for p in PRESETS]
    for i, label in enumerate(runs[0].labels):
        cells = [str(i), label]
        for run in runs:
            solution = run.choice.solutions[i]
            place = run.choice.ranking.index(i) + 1 if i in run.choice.ranking else None
            if solution is None:
                cells += [run.choice.status[i], "", "", ""]
                continue
            rank = "" if place is None else ("**1 (chosen)**" if place == 1 else str(place))
            cells += [solution.status, str(solution.iterations), f"{solution.joint_limit_cost:.4f}", rank]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def claims(results: Results) -> list[Claim]:
    """Every claim, in the order of the paper."""
    return [
        _table(results),
        _corner(results),
        _choice(results),
        *_baselines(results),
        *_sweeps(results),
        _initial(results),
    ]


def table_markdown(rows: list[Claim]) -> str:
    """The REPRODUCTION.md table."""
    lines = [
        "| section | claim | paper | basepose default | holds | paper preset | holds |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        cells = [row.section, row.claim, row.paper]
        for preset in PRESETS:
            cells += [row.ours[preset], "yes" if row.holds[preset] else "**no**"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
