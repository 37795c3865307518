"""``basepose solve`` with several tips and targets: every tip x target a candidate, the best one
printed (``--json``: every candidate), the same choice as ``solve_best``."""

from __future__ import annotations

import json

import numpy as np

import basepose
from basepose import cli

URDF = str(basepose.shipped_urdf("amigo"))
MAP = str(basepose.shipped_map("room"))
TIPS = ["--tip", "amigo/grippoint_left", "--tip", "amigo/grippoint_right"]
CANS = [
    "--target",
    "1.55",
    "0.1",
    "0.8",
    "0",
    "0",
    "0",
    "1",
    "--target",
    "1.55",
    "-0.3",
    "0.8",
    "0",
    "0",
    "0",
    "1",
]


def test_several_tips_and_targets_print_every_candidate_and_the_choice(capsys) -> None:
    code = cli.main(["solve", "--urdf", URDF, *TIPS, *CANS, "--map", MAP, "--free", "yaw"])
    out = capsys.readouterr().out
    assert code == 0
    assert out.startswith("4 candidates (2 tips x 2 targets), ranked by joint_limit_cost:")
    assert out.count(" / target ") == 5 and "chosen: " in out


def test_json_gives_every_candidate_and_the_choice_of_solve_best(capsys) -> None:
    argv = ["solve", "--urdf", URDF, *TIPS, *CANS, "--map", MAP, "--free", "yaw", "--rank", "travel"]
    code = cli.main([*argv, "--from", "0.5", "0.0", "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["rank"] == "travel" and len(report["candidates"]) == 4
    robots = [basepose.Robot.from_urdf(URDF, tip) for tip in TIPS[1::2]]
    costmap = basepose.Costmap.from_ros_map(MAP).inflate(robots[0], 0.05)
    targets = []
    for values in (CANS[1:8], CANS[9:16]):
        target = np.eye(4)
        target[:3, 3] = [float(v) for v in values[:3]]
        targets.append(target)
    candidates = [basepose.Candidate(r, t, free="yaw") for r in robots for t in targets]
    choice = basepose.solve_best(
        candidates, costmap=costmap, reachable_from=(0.5, 0.0), rank="travel", current_base=(0.5, 0.0)
    )
    assert report["best"] == choice.best and report["ranking"] == choice.ranking
    for row, solution, score in zip(report["candidates"], choice.solutions, choice.scores, strict=True):
        assert solution is not None and row["q"] == solution.q.tolist()
        assert row["score"] == (float(score) if np.isfinite(score) else None)
    assert [row["tip"] for row in report["candidates"]] == [TIPS[1]] * 2 + [TIPS[3]] * 2


def test_one_tip_and_target_keeps_the_single_solve_and_from_keeps_it_reachable(capsys) -> None:
    single = ["solve", "--urdf", URDF, "--tip", "amigo/grippoint_left", *CANS[:8], "--map", MAP]
    code = cli.main([*single, "--from", "0.5", "0.0", "--json"])
    result = json.loads(capsys.readouterr().out)
    assert code == 0 and result["converged"] and "candidates" not in result
    robot = basepose.Robot.from_urdf(URDF, "amigo/grippoint_left")
    costmap = basepose.Costmap.from_ros_map(MAP).inflate(robot, 0.05)
    field = basepose.TravelField(costmap, (0.5, 0.0))
    assert np.isfinite(field.distance(*result["base_pose"][:2]))


def test_a_ranking_that_lacks_its_input_is_a_usage_error(capsys) -> None:
    assert cli.main(["solve", "--urdf", URDF, *TIPS, *CANS, "--rank", "travel"]) == 2
    assert "--rank travel needs --from X Y" in capsys.readouterr().err
    assert cli.main(["solve", "--urdf", URDF, *TIPS, *CANS, "--rank", "clearance"]) == 2
    assert "--rank clearance needs --map" in capsys.readouterr().err


def test_no_converged_candidate_exits_1(capsys) -> None:
    high = ["--target", "1.5", "0", "4.0", "0", "0", "0", "1"]
    code = cli.main(["solve", "--urdf", URDF, *TIPS, *high])
    out = capsys.readouterr().out
    assert code == 1 and "no candidate converged" in out
