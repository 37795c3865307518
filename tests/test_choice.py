"""solve_best: which arm and which grasp in one call. Each candidate's solution is that of
``solve`` alone, the ranking follows the score, and the paper's corner scene is chosen by H."""

from __future__ import annotations

import _thread
import pickle
import threading

import numpy as np
import pytest
from helpers import layouts

import basepose
from basepose import scenarios


@pytest.fixture(scope="module")
def arms() -> tuple[basepose.Robot, basepose.Robot]:
    urdf = basepose.shipped_urdf("amigo")
    return (
        basepose.Robot.from_urdf(urdf, "amigo/grippoint_left"),
        basepose.Robot.from_urdf(urdf, "amigo/grippoint_right"),
    )


@pytest.fixture(scope="module")
def corner() -> scenarios.Scenario:
    return scenarios.corner()


def corner_candidates(scene: scenarios.Scenario, arms) -> list[basepose.Candidate]:
    """The four grasp vectors and the free yaw, for both arms."""
    return [
        basepose.Candidate(robot, target, free=scene.free.get(label, ()))
        for robot in arms
        for label, target in scene.targets.items()
    ]


def test_each_candidate_is_solved_as_solve_solves_it_alone(corner, arms) -> None:
    candidates = corner_candidates(corner, arms)
    choice = basepose.solve_best(candidates, costmap=corner.costmap)
    assert len(choice) == len(candidates) == 10
    for candidate, solution in zip(candidates, choice.solutions, strict=True):
        alone = basepose.solve(candidate.robot, candidate.target, costmap=corner.costmap, free=candidate.free)
        assert solution is not None
        np.testing.assert_array_equal(solution.q, alone.q)
        assert solution.status == alone.status


def test_the_corner_scene_is_chosen_by_h_in_one_call(corner, arms) -> None:
    """The paper's III-C choice, made by hand from separate solves (the lowest H), in one call."""
    candidates = corner_candidates(corner, arms)
    for options in (basepose.SolverOptions(), basepose.SolverOptions.paper()):
        choice = basepose.solve_best(candidates, costmap=corner.costmap, options=options)
        separate = [
            basepose.solve(c.robot, c.target, costmap=corner.costmap, free=c.free, options=options)
            for c in candidates
        ]
        by_hand = min(
            (i for i, s in enumerate(separate) if s.converged), key=lambda i: separate[i].joint_limit_cost
        )
        assert choice.best == by_hand
        best = choice.best_solution
        assert best is not None and best.converged
        costs = [choice.solutions[i].joint_limit_cost for i in choice.ranking]  # type: ignore[union-attr]
        assert costs == sorted(costs)
        assert set(choice.ranking) == {i for i, s in enumerate(separate) if s.converged}
        np.testing.assert_array_equal(
            choice.scores, [s.joint_limit_cost if s.converged else np.inf for s in separate]
        )


def test_statuses_and_messages_name_what_became_of_each_candidate(corner, arms) -> None:
    far = np.eye(4)
    far[:3, 3] = [30.0, 30.0, 0.8]  # off the map: no start around it
    candidates = [basepose.Candidate(arms[0], far), *corner_candidates(corner, arms)[:2]]
    choice = basepose.solve_best(candidates, costmap=corner.costmap)
    assert choice.status[0] == "no_free_start" and choice.solutions[0] is None
    assert "outside the map" in choice.messages[0]
    assert choice.status[1:] == [s.status for s in choice.solutions[1:]]  # type: ignore[union-attr]
    assert 0 not in choice.ranking and choice.scores[0] == np.inf
    assert "candidates" in repr(choice)


def test_a_weighted_rank_is_the_weighted_sum(corner, arms) -> None:
    candidates = corner_candidates(corner, arms)
    here = (2.0, 1.0)
    weights = {"joint_limit_cost": 1.0, "travel": 0.1, "clearance": 0.5}
    choice = basepose.solve_best(candidates, costmap=corner.costmap, rank=weights, current_base=here)
    field = basepose.TravelField(corner.costmap, here)
    for i, solution in enumerate(choice.solutions):
        assert solution is not None
        if not solution.converged:
            assert choice.scores[i] == np.inf
            continue
        x, y, _ = solution.base_pose  # type: ignore[misc]
        expected = (
            solution.joint_limit_cost + 0.1 * field.distance(x, y) - 0.5 * corner.costmap.clearance(x, y)
        )
        assert choice.scores[i] == pytest.approx(expected, abs=1e-12)
    assert choice.ranking == sorted(choice.ranking, key=lambda i: (choice.scores[i], i))


def test_early_exit_chooses_what_the_full_call_chooses(arms) -> None:
    room = basepose.Costmap.from_ros_map(basepose.shipped_map("room")).inflate(arms[0], 0.05)
    x0, x1, y0, y1 = room.extent
    spots = [(x, y) for x in np.linspace(x0 + 0.8, x1 - 0.8, 4) for y in (y0 + 0.8, y1 - 0.8)]
    candidates = []
    for x, y in spots:
        target = np.eye(4)
        target[:3, 3] = [x, y, 0.8]
        candidates.append(basepose.Candidate(arms[0], target, free="yaw"))
    here = (x0 + 0.8, y0 + 0.8)
    full = basepose.solve_best(candidates, costmap=room, rank="travel", current_base=here)
    quick = basepose.solve_best(candidates, costmap=room, rank="travel", current_base=here, early_exit=True)
    assert quick.best == full.best is not None
    assert "skipped" in quick.status
    for i, status in enumerate(quick.status):
        if status == "skipped":
            assert quick.solutions[i] is None and full.scores[i] > full.scores[full.best]
        else:
            np.testing.assert_array_equal(quick.solutions[i].q, full.solutions[i].q)  # type: ignore[union-attr]


def test_bad_calls_raise_input_errors_naming_the_argument(corner, arms) -> None:
    candidates = corner_candidates(corner, arms)[:2]
    with pytest.raises(basepose.InputError, match="at least 1 candidate"):
        basepose.solve_best([])
    with pytest.raises(basepose.InputError, match=r"candidates\[1\] must be a basepose.Candidate"):
        basepose.solve_best([candidates[0], "a can"])  # type: ignore[list-item]
    with pytest.raises(basepose.InputError, match="rank must be one of"):
        basepose.solve_best(candidates, rank="nearest")  # type: ignore[arg-type]
    with pytest.raises(basepose.InputError, match='rank has no criterion "speed"'):
        basepose.solve_best(candidates, rank={"speed": 1.0})  # type: ignore[dict-item]
    with pytest.raises(basepose.InputError, match="rank weight travel"):
        basepose.solve_best(candidates, rank={"travel": -1.0}, current_base=(1.0, 1.0))
    with pytest.raises(basepose.InputError, match="a ranking by travel needs current_base"):
        basepose.solve_best(candidates, rank="travel")
    with pytest.raises(basepose.InputError, match="a ranking by clearance needs a costmap"):
        basepose.solve_best(candidates, rank="clearance")
    with pytest.raises(basepose.InputError, match="reachable_from needs a costmap"):
        basepose.solve_best(candidates, reachable_from=(1.0, 1.0))
    with pytest.raises(basepose.StartPoseError, match="current_base"):
        basepose.solve_best(candidates, costmap=corner.costmap, rank="travel", current_base=(0.05, 0.05))
    with pytest.raises(basepose.InputError, match="current_base must be"):
        basepose.solve_best(candidates, rank="travel", current_base=(1.0, 2.0, 3.0, 4.0))
    with pytest.raises(basepose.InputError, match="threads"):
        basepose.solve_best(candidates, threads=0)


def test_current_base_and_candidate_targets_read_every_layout(corner, arms) -> None:
    here = np.array([2.0, 1.0, 0.3])
    target = corner.targets["yaw 90"]
    reference = basepose.solve_best(
        [basepose.Candidate(arms[0], target)], costmap=corner.costmap, rank="travel", current_base=here
    )
    for name, value in layouts(here).items():
        choice = basepose.solve_best(
            [basepose.Candidate(arms[0], target)], costmap=corner.costmap, rank="travel", current_base=value
        )
        np.testing.assert_array_equal(choice.scores, reference.scores, err_msg=name)
    for name, value in layouts(target).items():
        candidate = basepose.Candidate(arms[0], value)
        np.testing.assert_array_equal(candidate.target, target, err_msg=name)


def test_candidates_pickle_and_show_what_they_hold(arms) -> None:
    target = np.eye(4)
    target[:3, 3] = [1.5, 0.2, 0.8]
    candidate = basepose.Candidate(arms[1], target, free=["yaw", "x"], free_frame="target")
    assert candidate.free == ("x", "yaw") and candidate.free_frame == "target"
    assert candidate.robot is arms[1]
    again = pickle.loads(pickle.dumps(candidate))
    np.testing.assert_array_equal(again.target, target)
    assert again.free == candidate.free and again.robot.tip_link == "amigo/grippoint_right"
    assert "amigo/grippoint_right" in repr(candidate)
    with pytest.raises(basepose.InputError, match="free axis"):
        basepose.Candidate(arms[0], target, free="spin")  # type: ignore[arg-type]


def test_the_choice_figure_marks_every_candidate_and_the_chosen_one(corner, arms, tmp_path) -> None:
    pytest.importorskip("matplotlib")
    from basepose import plot

    candidates = corner_candidates(corner, arms)
    choice = basepose.solve_best(candidates, costmap=corner.costmap)
    labels = [f"{robot.tip_link} {label}" for robot in arms for label in corner.targets]
    figure = plot.choice(candidates, choice, costmap=corner.costmap, labels=labels)
    assert labels[choice.best] in figure.axes[0].get_title()  # type: ignore[index]
    assert plot.save(figure, tmp_path / "choice.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(basepose.InputError, match="candidates"):
        plot.choice(candidates[:3], choice)


def test_the_choice_figure_numbers_each_base_pose_by_the_index_its_title_names(
    corner, arms, tmp_path
) -> None:
    """The numbers beside the base poses are the candidates' indices, the ones the title (and
    ``Choice.best``) name, not 1-based ranks; none is written over another, and a plain
    ``savefig`` holds the legend."""
    pytest.importorskip("matplotlib")
    from itertools import combinations

    from helpers import assert_inside, saved_extents

    from basepose import plot

    candidates = corner_candidates(corner, arms)
    choice = basepose.solve_best(candidates, costmap=corner.costmap)
    assert choice.best is not None and choice.ranking[0] == choice.best
    figure = plot.choice(candidates, choice, costmap=corner.costmap)
    (ax,) = figure.axes
    assert f"chosen: candidate {choice.best}" in ax.get_title()
    numbers = [t for t in ax.texts if t.get_text()]
    with_pose = [i for i, s in enumerate(choice.solutions) if s is not None and s.base_pose is not None]
    assert sorted(int(t.get_text()) for t in numbers) == with_pose
    for t in numbers:  # each number at its candidate's base pose
        np.testing.assert_allclose(t.xy, choice.solutions[int(t.get_text())].base_pose[:2])
    (chosen,) = [t for t in numbers if t.get_color() == "darkgreen"]
    assert chosen.get_text() == str(choice.best)
    legend = ax.get_legend()
    assert legend is not None
    assert f"chosen: candidate {choice.best}" in [t.get_text() for t in legend.get_texts()]
    bounds, boxes = saved_extents(figure, tmp_path / "plain.png", [legend, *numbers])
    assert_inside(bounds, boxes[0], "the legend")
    for a, b in combinations(boxes[1:], 2):
        assert not a.overlaps(b), (a.bounds, b.bounds)
    # Into axes of the caller's own: the legend inside them.
    import matplotlib.pyplot as plt

    own, into = plt.subplots(figsize=(6.0, 5.0))
    assert plot.choice(candidates, choice, costmap=corner.costmap, ax=into) is own
    bounds, (box,) = saved_extents(own, tmp_path / "into.png", [into.get_legend()])
    assert_inside(into.get_window_extent(), box, "the legend")
    plt.close("all")


@pytest.mark.parametrize("count", [3, 6])
def test_ctrl_c_stops_a_long_call(arms, count) -> None:
    """A call whose candidates would take minutes each (a tolerance no configuration meets, 10^8
    iterations) raises KeyboardInterrupt when Ctrl-C arrives, and starts no other candidate
    (which would run for minutes): on the calling thread (3 candidates) and on a pool (6)."""
    target = np.eye(4)
    target[:3, 3] = [1.0, 0.0, 0.9]
    options = basepose.SolverOptions(max_iterations=100_000_000, tolerance=1e-300)
    candidates = [basepose.Candidate(arms[k % 2], target) for k in range(count)]
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            basepose.solve_best(candidates, options=options, threads=2)
    finally:
        timer.cancel()
