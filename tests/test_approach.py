"""``solve(..., approach=...)``: a straight approach from the pre-grasp pose to the grasp.

Every converged path is checked here, independently of the solver's own final check: the tip of
every row (by pinocchio's FK of the published URDF) on the segment from the pre-grasp pose to the
target within 1e-4 m and in the target's orientation within 1e-3 rad, the first row at the
pre-grasp pose and the last equal to ``q``, one base pose in every row, joints within limits and
moving at most 0.05 rad (prismatic 0.02 m) between rows, the tip at most 0.01 m further along
the segment per row and, in a scene, every row clear of it by coal on the real meshes.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from helpers import contacts_within, random_reachable_targets, rotation_log, translation

pinocchio = pytest.importorskip("pinocchio")
coal = pytest.importorskip("coal")

from test_collision_coal import Twin, urdf_joints  # noqa: E402
from test_fk_pinocchio import PinocchioTwin  # noqa: E402

import basepose  # noqa: E402
from basepose.scenarios import collision as collision_scenes  # noqa: E402

POSITION_TOLERANCE = 1e-4
ROTATION_TOLERANCE = 1e-3
STEP = 0.01
REVOLUTE_STEP = 0.05
PRISMATIC_STEP = 0.02
APPROACH = (-0.10, 0.0, 0.0)
DATA = Path(basepose.__file__).parent / "data"


def swing_angle(relative: np.ndarray) -> float:
    """The angle of ``relative`` (a rotation matrix) with its twist about the world z axis taken
    out: the rotation left when the yaw is free."""
    w = math.sqrt(max(0.0, 1.0 + np.trace(relative))) / 2.0
    if w < 1e-6:
        # A half turn: the angle to the nearest yaw is that of the rotation's axis from z.
        axis = np.sqrt(np.clip((np.diag(relative) + 1.0) / 2.0, 0.0, 1.0))
        return float(2.0 * math.acos(min(1.0, axis[2])) if axis[2] < 1.0 else 0.0)
    z = (relative[1, 0] - relative[0, 1]) / (4.0 * w)
    return float(2.0 * math.acos(min(1.0, math.hypot(w, z))))


def check_path(
    robot: basepose.Robot,
    fk: object,
    kinds: list[str],
    solution: basepose.Solution,
    target: np.ndarray,
    approach: tuple[float, float, float],
    yaw_free: bool = False,
) -> np.ndarray:
    """Asserts every property of ``solution.approach_path`` with the FK ``fk`` (q -> 4x4 pose);
    returns the path."""
    path = solution.approach_path
    assert path is not None and path.ndim == 2 and path.shape[1] == robot.dof
    assert np.array_equal(path[-1], solution.q), "the last row is q"
    assert np.array_equal(path[:, :3], np.broadcast_to(solution.q[:3], (len(path), 3))), "one base pose"
    start = target[:3, 3]
    end = (target @ translation(*approach))[:3, 3]
    offset = end - start
    length = float(np.linalg.norm(offset))
    tips = []
    for k, row in enumerate(path):
        assert np.all(row >= robot.lower) and np.all(row <= robot.upper), f"row {k} within limits"
        tip = fk(row)  # type: ignore[operator]
        p = tip[:3, 3]
        s = 0.0 if length == 0 else float(np.clip((p - start) @ offset / length**2, 0.0, 1.0))
        off_segment = float(np.linalg.norm(p - (start + s * offset)))
        assert off_segment <= POSITION_TOLERANCE, f"row {k}: {off_segment:.2e} m off the segment"
        relative = target[:3, :3] @ tip[:3, :3].T
        angle = swing_angle(relative) if yaw_free else float(np.linalg.norm(rotation_log(relative)))
        assert angle <= ROTATION_TOLERANCE, f"row {k}: {angle:.2e} rad off the target's orientation"
        tips.append(p)
    assert np.linalg.norm(tips[0] - end) <= POSITION_TOLERANCE, "the first row at the pre-grasp pose"
    assert np.linalg.norm(tips[-1] - start) <= POSITION_TOLERANCE, "the last row at the target"
    steps = np.abs(np.diff(path[:, 3:], axis=0))
    bounds = np.array([PRISMATIC_STEP if kind == "prismatic" else REVOLUTE_STEP for kind in kinds])
    assert np.all(steps <= bounds + 1e-12), f"largest joint steps {steps.max(axis=0)}"
    along = np.linalg.norm(np.diff(np.array(tips), axis=0), axis=1) if len(tips) > 1 else np.zeros(0)
    assert np.all(along <= STEP + 2 * POSITION_TOLERANCE), f"largest tip step {along.max():.4f} m"
    assert len(path) >= 1 + math.ceil(length / STEP - 1e-9)
    return path


def kinds_of(urdf: Path, robot: basepose.Robot) -> list[str]:
    joints = urdf_joints(urdf)
    return [joints[name].kind for name in robot.joint_names[3:]]


@pytest.mark.parametrize(
    ("file", "tip"), [("pr2.urdf", "l_gripper_tool_frame"), ("amigo.urdf", "amigo/grippoint_left")]
)
@pytest.mark.parametrize("approach", [APPROACH, (0.0, 0.0, -0.08), (-0.05, 0.03, 0.02)])
def test_a_converged_path_has_every_property_by_pinocchio(
    file: str, tip: str, approach: tuple[float, float, float]
) -> None:
    robot = basepose.Robot.from_urdf(DATA / file, tip, collision=False)
    twin = PinocchioTwin(DATA / file, tip, robot.joint_names)
    kinds = kinds_of(DATA / file, robot)
    converged = 0
    for target in random_reachable_targets(robot, 6, seed=17):
        solution = basepose.solve(robot, target, approach=approach)
        if not solution.converged:
            assert solution.approach_path is None
            continue
        converged += 1
        check_path(robot, twin.fk, kinds, solution, target, approach)
    assert converged >= 4, f"{converged}/6 random reachable targets approached"


def test_a_free_yaw_still_frees_the_yaw_of_every_row() -> None:
    scene = collision_scenes.shelf()
    solution = basepose.solve(
        scene.robot,
        scene.target,
        costmap=scene.costmap,
        scene=scene.scene,
        free=scene.free,
        approach=APPROACH,
    )
    assert solution.converged, solution.message
    kinds = kinds_of(DATA / "amigo.urdf", scene.robot)
    check_path(scene.robot, scene.robot.fk, kinds, solution, scene.target, APPROACH, yaw_free=True)


def test_a_zero_approach_is_the_plain_answer_and_a_path_of_one_row() -> None:
    scene = collision_scenes.shelf()
    args = (scene.robot, scene.target)
    kwargs = {"costmap": scene.costmap, "scene": scene.scene, "free": scene.free}
    plain = basepose.solve(*args, **kwargs)  # type: ignore[arg-type]
    zero = basepose.solve(*args, **kwargs, approach=(0.0, 0.0, 0.0))  # type: ignore[arg-type]
    assert plain.converged and zero.converged
    assert np.array_equal(zero.q, plain.q)
    assert zero.approach_path is not None and zero.approach_path.shape == (1, scene.robot.dof)
    assert np.array_equal(zero.approach_path[0], plain.q)
    assert plain.approach_path is None


def test_the_shelf_demo_needs_the_approach_and_the_approach_solve_finds_it() -> None:
    demo = collision_scenes.approach_shelf()
    robot, target = demo.robot, demo.target
    kwargs = {"costmap": demo.costmap, "scene": demo.scene, "free": demo.free}
    plain = basepose.solve(robot, target, **kwargs)  # type: ignore[arg-type]
    assert plain.converged, plain.message
    blocked = basepose.approach_path(robot, plain.q, target, APPROACH, scene=demo.scene, free=demo.free)
    assert blocked is None, "the plain answer cannot move in straight"
    solution = basepose.solve(robot, target, **kwargs, approach=APPROACH)  # type: ignore[arg-type]
    assert solution.converged and solution.status == "converged", solution.message
    kinds = kinds_of(DATA / "amigo.urdf", robot)
    path = check_path(robot, robot.fk, kinds, solution, target, APPROACH)
    margin = basepose.SolverOptions().collision_margin
    for k, row in enumerate(path):
        assert not contacts_within(robot, row, demo.scene, margin), f"row {k}"
    # The path of the answer is the one the continuation from its q finds.
    again = basepose.approach_path(robot, solution.q, target, APPROACH, scene=demo.scene, free=demo.free)
    assert again is not None and np.array_equal(again[-1], solution.q)


def test_a_pr2_path_over_a_table_is_clear_by_coal_on_the_real_meshes(robots_dir: Path) -> None:
    twin = Twin(robots_dir, "pr2")
    robot = twin.robot
    table = np.eye(4)
    table[:3, 3] = [1.0, 0.0, 0.36]
    post = np.eye(4)
    post[:3, 3] = [0.78, 0.12, 0.95]
    boxes = [("table", np.array([0.6, 1.0, 0.72]), table), ("post", np.array([0.04, 0.04, 0.5]), post)]
    geometry, scene = twin.with_boxes(boxes)
    geometry_data = pinocchio.GeometryData(geometry)
    data = twin.model.createData()
    target = np.eye(4)
    target[:3, 3] = [0.85, 0.0, 0.82]
    target[:3, :3] = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]  # the gripper's x pointing down
    options = basepose.SolverOptions()
    solution = basepose.solve(robot, target, scene=scene, approach=APPROACH, options=options)
    assert solution.converged, solution.message
    frame = twin.model.getFrameId(robot.tip_link)

    def fk(q: np.ndarray) -> np.ndarray:
        pinocchio.framesForwardKinematics(twin.model, data, twin.pinocchio_q(q))
        return data.oMf[frame].homogeneous.copy()

    path = check_path(robot, fk, kinds_of(twin.urdf, robot), solution, target, APPROACH)
    objects = twin.robot_objects
    for k, row in enumerate(path):
        pinocchio.computeDistances(twin.model, data, geometry, geometry_data, twin.pinocchio_q(row))
        for pair, result in zip(geometry.collisionPairs, geometry_data.distanceResults, strict=True):
            obstacle = pair.second >= objects
            limit = options.collision_margin if obstacle else 0.0
            assert result.min_distance >= limit - 1e-4, (
                f"row {k}: {geometry.geometryObjects[pair.first].name} / "
                f"{geometry.geometryObjects[pair.second].name} at {result.min_distance:.4f} m"
            )


@pytest.mark.parametrize(
    ("approach", "words"),
    [
        ((math.nan, 0.0, 0.0), "approach[0] is NaN"),
        ((0.0, math.inf, 0.0), "approach[1] is inf"),
        ((-1.2, 0.0, 0.0), "at most 1 m"),
        ((0.0, 0.0), "approach"),
        ("up", "approach"),
    ],
)
def test_a_bad_approach_is_an_input_error_naming_it(approach: object, words: str) -> None:
    robot = basepose.Robot.from_urdf(DATA / "pr2.urdf", "l_gripper_tool_frame", collision=False)
    target = robot.fk(robot.mid_configuration())
    calls = [
        lambda: basepose.solve(robot, target, approach=approach),  # type: ignore[arg-type]
        lambda: basepose.solve_many(robot, [target], approach=approach),  # type: ignore[arg-type]
        lambda: basepose.solve_best([basepose.Candidate(robot, target)], approach=approach),  # type: ignore[arg-type]
        lambda: basepose.approach_path(robot, robot.mid_configuration(), target, approach),  # type: ignore[arg-type]
    ]
    for call in calls:
        with pytest.raises(basepose.InputError, match=words.replace("[", r"\[").replace("]", r"\]")):
            call()


def test_solve_many_and_solve_best_pass_the_approach_on() -> None:
    robot = basepose.Robot.from_urdf(DATA / "pr2.urdf", "l_gripper_tool_frame", collision=False)
    targets = random_reachable_targets(robot, 6, seed=3)
    alone = [basepose.solve(robot, t, approach=APPROACH) for t in targets]
    for threads in (1, 2):
        batch = basepose.solve_many(robot, np.array(targets), approach=APPROACH, threads=threads)
        assert len(batch.approach_path) == len(targets)
        for i, solution in enumerate(alone):
            assert batch[i].status == solution.status
            assert np.array_equal(batch[i].q, solution.q)
            paths = (batch.approach_path[i], batch[i].approach_path, solution.approach_path)
            if solution.approach_path is None:
                assert all(p is None for p in paths)
            else:
                assert all(p is not None and np.array_equal(p, solution.approach_path) for p in paths)
    assert any(s.converged for s in alone)
    choice = basepose.solve_best([basepose.Candidate(robot, t) for t in targets[:3]], approach=APPROACH)
    for i, solution in enumerate(choice.solutions):
        assert solution is not None
        assert np.array_equal(solution.q, alone[i].q)
        assert (solution.approach_path is None) == (alone[i].approach_path is None)
    plain = basepose.solve_many(robot, np.array(targets))
    assert all(p is None for p in plain.approach_path)


def test_an_approach_path_survives_pickling() -> None:
    import pickle

    robot = basepose.Robot.from_urdf(DATA / "pr2.urdf", "l_gripper_tool_frame", collision=False)
    targets = random_reachable_targets(robot, 3, seed=5)
    batch = basepose.solve_many(robot, np.array(targets), approach=APPROACH)
    again = pickle.loads(pickle.dumps(batch))
    one = pickle.loads(pickle.dumps(batch[0]))
    for i in range(len(batch)):
        a, b = batch.approach_path[i], again.approach_path[i]
        assert (a is None and b is None) or (a is not None and b is not None and np.array_equal(a, b))
    assert (one.approach_path is None) == (batch[0].approach_path is None)


def test_the_cli_takes_an_approach(capsys: pytest.CaptureFixture[str]) -> None:
    from basepose import cli
    from basepose.cli.solve import _target

    robot = basepose.Robot.from_urdf(DATA / "pr2.urdf", "l_gripper_tool_frame", collision=False)
    values = [0.3, 0.5, 0.8, 0.0, 0.0, 0.0, 1.0]  # in front, gripper level
    args = ["solve", "--urdf", str(DATA / "pr2.urdf"), "--tip", "l_gripper_tool_frame"]
    args += ["--target", *map(str, values)]
    assert cli.main([*args, "--approach", "-0.1", "0", "0", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    expected = basepose.solve(robot, _target(values), approach=APPROACH)
    assert report["status"] == expected.status == "converged"
    assert expected.approach_path is not None
    assert np.array_equal(np.array(report["approach_path"]), expected.approach_path)
    assert cli.main([*args, "--approach", "-0.1", "0", "0"]) == 0
    assert f"approach: {len(expected.approach_path)} configurations" in capsys.readouterr().out
    assert cli.main([*args, "--approach", "2", "0", "0"]) == 2
    assert "at most 1 m" in capsys.readouterr().err


def test_the_view_draws_the_tip_path_and_the_pre_grasp_robot() -> None:
    pytest.importorskip("umsgpack")
    from test_viewer import paths

    demo = collision_scenes.approach_shelf()
    solution = basepose.solve(
        demo.robot, demo.target, costmap=demo.costmap, scene=demo.scene, approach=APPROACH
    )
    assert solution.approach_path is not None
    view = basepose.view(demo.robot, solution, scene=demo.scene, costmap=demo.costmap, target=demo.target)
    drawn = paths(view)
    rods = {p for p in drawn if p.startswith("/meshcat/basepose/approach/tip/")}
    assert len(rods) == len(solution.approach_path) - 1
    ghost = {p.split("/")[5] for p in drawn if p.startswith("/meshcat/basepose/approach/pre_grasp/")}
    assert ghost == {link.replace("/", "|") for link in demo.robot.collision_links}
    assert f"approach: {len(solution.approach_path)} configurations" in view.html()
    plain = basepose.solve(demo.robot, demo.target, costmap=demo.costmap, scene=demo.scene)
    assert not any("/approach/" in p for p in paths(basepose.view(demo.robot, plain, scene=demo.scene)))


def test_the_approach_demo_prints_both_answers_and_writes_its_figure_and_view(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("matplotlib")
    pytest.importorskip("umsgpack")
    from test_viewer import paths

    from basepose import cli

    figure, page = tmp_path / "approach.png", tmp_path / "approach.html"
    assert cli.main(["demo", "approach", "--plot", str(figure), "--view", str(page)]) == 0
    out = capsys.readouterr().out
    assert "its straight approach (base held): blocked" in out
    assert "approach path:" in out and "one base pose" in out
    assert figure.stat().st_size > 10_000
    assert "/meshcat/basepose/approach/tip/0" in paths(page.read_text())
