"""The paper's scenes (basepose.scenarios), its claims (basepose.reproduce) and the CLI that runs them."""

from __future__ import annotations

import inspect
import json
import re
from pathlib import Path

import numpy as np
import pytest
from helpers import assert_inside, saved_extents

import basepose
from basepose import cli, reproduce, scenarios

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def results() -> reproduce.Results:
    return reproduce.collect()


@pytest.mark.parametrize("name", sorted(scenarios.SCENES))
def test_every_scene_is_plain_data_with_free_out_of_reach_starts(name) -> None:
    scene = scenarios.SCENES[name]()
    assert scene.robot.dof == 11 and scene.robot.tip_link == scenarios.TIP
    poses = scene.initial_poses
    assert poses.shape[1] == 3 and len(poses) >= 9
    assert np.all(scene.costmap.is_free(poses[:, 0], poses[:, 1]))
    to_object = scene.object_xyz[:2] - poses[:, :2]
    # The object is in front of the robot (within 45 deg of its heading) and out of reach (> 1.2 m).
    bearing = np.arctan2(to_object[:, 1], to_object[:, 0]) - poses[:, 2]
    assert np.all(np.abs(np.angle(np.exp(1j * bearing))) < np.radians(45))
    assert np.all(np.linalg.norm(to_object, axis=1) > 1.2)
    for target in scene.targets.values():
        np.testing.assert_allclose(target[:3, 3], scene.object_xyz)


def test_the_grippoint_x_axis_is_the_approach_direction() -> None:
    robot = scenarios.amigo()
    hand = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/hand_left")
    q = robot.mid_configuration()
    tip, wrist = robot.fk(q), hand.fk(q[: hand.dof])
    np.testing.assert_allclose(tip[:3, 3] - wrist[:3, 3], 0.14 * tip[:3, 0], atol=1e-9)


def test_only_the_desk_legs_and_walls_are_obstacles_in_the_table_scene() -> None:
    scene = scenarios.table()
    desk = scene.furniture[0]
    centre = ((desk.x0 + desk.x1) / 2, (desk.y0 + desk.y1) / 2)
    assert scene.obstacles.is_free(*centre), "the desk top is not in the costmap"
    leg = scene.furniture[1]
    assert not scene.obstacles.is_free((leg.x0 + leg.x1) / 2, (leg.y0 + leg.y1) / 2)
    corner = scenarios.corner()
    table = corner.furniture[0]
    assert not corner.obstacles.is_free((table.x0 + table.x1) / 2, (table.y0 + table.y1) / 2)


def test_table_scene_converges_from_every_start_within_80_iterations(results) -> None:
    runs = results.table["basepose"]
    assert len(runs) >= 10
    for run in runs:
        solution = run.solution
        assert solution.converged and solution.iterations <= 80, run.start
        base = solution.trace["q"][:, :2]
        assert np.all(scenarios.table().costmap.is_free(base[:, 0], base[:, 1]))


def test_free_yaw_corner_solve_converges_to_the_can(results) -> None:
    scene = scenarios.corner()
    free = next(run for run in results.corner["basepose"] if run.label == "yaw free")
    assert free.solution.converged
    np.testing.assert_allclose(scene.robot.fk(free.solution.q)[:3, 3], scene.object_xyz, atol=1e-5)
    fixed = [run for run in results.corner["basepose"] if run.label != "yaw free"]
    assert len(fixed) == 4


def test_baselines_find_valid_poses_at_ten_times_our_iterations(results) -> None:
    ours = {
        "table": max(run.cost for run in results.table["basepose"]),
        "corner": max(run.cost for run in results.corner_all["basepose"]["yaw free"]),
    }
    runs = results.baselines
    assert {(b.scene, b.search) for b in runs} == {
        (s, f) for s in ("table", "corner") for f in ("grid_search", "population_search")
    }
    assert {b.cap for b in runs} == set(reproduce.runs.BASELINE_CAPS)
    for b in runs:
        scene = scenarios.SCENES[b.scene]()
        if not b.result.valid:
            continue
        assert scene.costmap.is_free(*b.result.base_pose[:2])
        np.testing.assert_allclose(scene.robot.fk(b.result.q)[:3, 3], scene.object_xyz, atol=1e-5)
    # At the cap of the published baselines every seed finds a valid pose, at >= 10x our worst.
    for b in (b for b in runs if b.cap == 100):
        assert b.result.valid and b.result.ik_iterations >= 10 * ours[b.scene], (b.scene, b.search, b.seed)


def test_grid_search_starts_on_free_cells(results) -> None:
    """Every climb starts on a free cell, so a search never ends without evaluating one: each
    seed's search of the corner scene makes IK calls (a start on a blocked cell made none)."""
    for b in results.baselines:
        if b.search == "grid_search":
            assert b.result.ik_calls >= 1, (b.scene, b.seed, b.cap)


def test_the_claims_and_ablation_tables_are_the_committed_ones(results) -> None:
    committed = (ROOT / "REPRODUCTION.md").read_text()
    table = reproduce.table_markdown(reproduce.claims(results))
    assert table in committed, "REPRODUCTION.md is stale: run `basepose reproduce` and paste its table"
    assert reproduce.ablation_markdown() in committed, "REPRODUCTION.md's ablation tables are stale"
    assert reproduce.choice_markdown(results) in committed, "REPRODUCTION.md's one-call choice is stale"
    runs = reproduce.run_collision_scenes()
    assert reproduce.collision_markdown(runs) in committed, "REPRODUCTION.md's collision scenes are stale"


def test_the_collision_scenes_show_an_unaware_collision_and_aware_answers_that_are_free() -> None:
    runs = reproduce.run_collision_scenes()
    assert set(runs) == {"desk", "shelf", "deep_table", "corner_table"}
    for name, run in runs.items():
        assert run.unaware.converged and run.unaware.collision_queries == 0, name
        if run.aware.converged:
            assert run.colliding(run.aware) == [], name
            assert run.aware.min_distance is not None and run.aware.min_distance >= 0.01, name
            reached = run.scene.robot.fk(run.aware.q)
            np.testing.assert_allclose(reached[:3, 3], run.scene.target[:3, 3], atol=1e-5)
            np.testing.assert_allclose(reached[:3, 2], run.scene.target[:3, 2], atol=1e-5)  # yaw may be free
            assert run.scene.costmap.is_free(run.aware.q[0], run.aware.q[1]), name
        if not run.colliding(run.unaware):
            # A free answer is the answer: the scene changes nothing.
            assert np.array_equal(run.aware.q, run.unaware.q), name
    colliding = [n for n, r in runs.items() if r.colliding(r.unaware)]
    assert colliding, "no scene shows an unaware answer in collision"
    assert all(runs[n].aware.converged for n in colliding)


def test_the_paper_preset_removes_the_free_row(results) -> None:
    """With yaw free, the paper preset solves with the free row removed (no twist-swing): its
    iterates differ from those of the same options with the twist-swing error, and both reach
    the can."""
    scene = scenarios.corner()
    paper = reproduce.solve_scene(scene, "yaw free", 0, preset="paper").solution
    twist = reproduce.solve_scene(
        scene, "yaw free", 0, options=basepose.SolverOptions.paper().replace(twist_swing_error=True)
    ).solution
    assert not basepose.SolverOptions.paper().twist_swing_error
    assert paper.converged and twist.converged
    assert not np.array_equal(paper.trace["q"][1:], twist.trace["q"][1:])


@pytest.mark.parametrize("scene", ["table", "corner", "sweep", "initial", "deep_table"])
def test_demo_writes_its_figure(scene, tmp_path, capsys) -> None:
    pytest.importorskip("matplotlib")
    figure = tmp_path / f"{scene}.png"
    assert cli.main(["demo", scene, "--plot", str(figure)]) == 0
    out = capsys.readouterr().out
    assert "iterations" in out and str(figure.resolve()) in out
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_reproduce_writes_every_figure(tmp_path, capsys) -> None:
    pytest.importorskip("matplotlib")
    assert cli.main(["reproduce", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("| section | claim |")
    for name in reproduce.FIGURES:
        assert (tmp_path / name).stat().st_size > 1000, name
    assert sorted(p.name for p in (ROOT / "docs" / "figures").glob("*.png")) == sorted(reproduce.FIGURES)


def test_solve_command_prints_json(capsys) -> None:
    urdf = str(basepose.shipped_urdf("amigo"))
    code = cli.main(
        [
            "solve",
            "--urdf",
            urdf,
            "--tip",
            scenarios.TIP,
            "--target",
            "1.5",
            "0",
            "0.8",
            "0",
            "0",
            "0",
            "1",
            "--json",
        ]
    )
    result = json.loads(capsys.readouterr().out)
    assert code == 0 and result["converged"] and len(result["base_pose"]) == 3
    robot = scenarios.amigo()
    np.testing.assert_allclose(robot.fk(result["q"])[:3, 3], [1.5, 0, 0.8], atol=1e-5)


def test_solve_command_on_a_map_starts_at_the_initial_pose_and_stays_free(capsys) -> None:
    yaml = basepose.shipped_map("room")
    urdf = str(basepose.shipped_urdf("amigo"))
    target = ["1.55", "0.1", "0.8", "0", "0", "0", "1"]  # a can on the table's near edge
    code = cli.main(
        ["solve", "--urdf", urdf, "--tip", scenarios.TIP, "--target", *target, "--map", str(yaml)]
    )
    out = capsys.readouterr().out
    assert code == 0 and "converged" in out
    robot = scenarios.amigo()
    costmap = basepose.Costmap.from_ros_map(yaml).inflate(robot, 0.05)
    x = float(re.search(r"base_x\s+(-?[\d.]+)", out).group(1))
    y = float(re.search(r"base_y\s+(-?[\d.]+)", out).group(1))
    assert costmap.distance(x, y) > costmap.inflation_radius - 0.01


# A footprint asked for that is smaller than the robot's own is warned of (and used).
@pytest.mark.filterwarnings("ignore:the costmap is inflated by:basepose.BaseposeWarning")
def test_solve_command_inflates_the_map_by_the_footprint_asked_for(capsys, robots_dir) -> None:
    yaml = str(basepose.shipped_map("room"))
    target = ["1.55", "0.1", "0.8", "0", "0", "0", "1"]
    solve = ["solve", "--tip", "l_gripper_tool_frame", "--target", *target, "--map", yaml, "--json"]
    # The published PR2's gripper closed, as its default positions have it, and said so.
    packages = [
        "--package-dir",
        str(robots_dir / "packages"),
        "--joint-position",
        "l_gripper_l_finger_joint=0",
    ]
    cases = [
        (["--urdf", str(robots_dir / "pr2.urdf"), *packages], 0.4299 + 0.05),  # base_L.stl's hull
        (["--urdf", str(robots_dir / "pr2.urdf"), *packages, "--margin", "0.1"], 0.4299 + 0.1),
        (["--urdf", str(basepose.shipped_urdf("pr2")), "--radius", "0.3"], 0.35),
        (
            ["--urdf", str(basepose.shipped_urdf("pr2")), "--footprint", "0.3,0.2 -0.3,0.2;-0.3,-0.4"],
            0.55,
        ),
        (
            ["--urdf", str(basepose.shipped_urdf("pr2")), "--footprint", "0.4,0", "0,0.2", "0,-0.2"],
            0.45,
        ),
    ]
    for extra, radius in cases:
        code = cli.main([*solve, *extra])
        out, err = capsys.readouterr()
        assert code in (0, 1), err
        result = json.loads(out)
        assert result["inflation_radius"] == pytest.approx(radius, abs=1e-3), extra


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["demo", "kitchen"], "invalid choice: 'kitchen'"),
        (
            [
                "solve",
                "--urdf",
                "URDF",
                "--tip",
                "t",
                "--target",
                *["0"] * 6,
                "1",
                "--radius",
                "1",
                "--footprint",
                "1,0",
                "0,1",
                "0,0",
            ],
            "not both",
        ),
        (
            [
                "solve",
                "--urdf",
                "URDF",
                "--tip",
                "t",
                "--target",
                *["0"] * 6,
                "1",
                "--footprint",
                "1,0",
                "0:1",
                "0,0",
            ],
            "'0:1'",
        ),
        (
            [
                "solve",
                "--urdf",
                "URDF",
                "--tip",
                "t",
                "--target",
                *["0"] * 6,
                "1",
                "--footprint",
                "1,0",
                "0,1",
            ],
            "at least 3",
        ),
        (
            [
                "solve",
                "--urdf",
                "URDF",
                "--tip",
                "amigo/grippoint_left",
                "--target",
                *["0"] * 6,
                "1",
                "--map",
                "MAP",
                "--radius",
                "-1",
            ],
            "footprint radius is -1",
        ),
        (["solve", "--urdf", "missing.urdf", "--tip", "t", "--target", *["0"] * 6, "1"], "missing.urdf"),
        (["solve", "--urdf", "URDF", "--tip", "t", "--target", *["0"] * 6, "2"], "has norm 2"),
        (["solve", "--urdf", "URDF", "--tip", "nope", "--target", *["0"] * 6, "1"], '"nope"'),
        (["solve", "--urdf", "URDF", "--tip", "t", "--target", "1", "2"], "--target"),
        (
            ["solve", "--urdf", "URDF", "--tip", "nope", "--target", *["0"] * 6, "1", "--free", "spin"],
            "'spin'",
        ),
    ],
)
def test_cli_errors_name_the_bad_value_and_exit_2(argv, message, capsys) -> None:
    shipped = {"URDF": str(basepose.shipped_urdf("amigo")), "MAP": str(basepose.shipped_map("room"))}
    argv = [shipped.get(a, a) for a in argv]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("basepose: ") and message in err


def test_solve_scene_takes_numpy_indices_and_refuses_other_shapes() -> None:
    scene = scenarios.table()
    by_int = reproduce.solve_scene(scene, "perpendicular", 1)
    by_numpy = reproduce.solve_scene(scene, "perpendicular", np.int64(1))
    np.testing.assert_array_equal(by_numpy.start, scene.initial_poses[1])
    np.testing.assert_array_equal(by_numpy.solution.q, by_int.solution.q)
    with pytest.raises(ValueError, match="shape"):
        reproduce.solve_scene(scene, "perpendicular", np.zeros(2))


def test_plot_solution_draws_any_robot_and_refuses_another_robots_solution(tmp_path) -> None:
    pytest.importorskip("matplotlib")
    from basepose import plot

    for name, tip in (("pr2", "r_gripper_tool_frame"), ("amigo", "amigo/grippoint_right")):
        robot = basepose.Robot.from_urdf(basepose.shipped_urdf(name), tip)
        costmap = basepose.Costmap.from_ros_map(basepose.shipped_map("room")).inflate(robot, 0.05)
        target = np.eye(4)
        target[:3, 3] = [1.45, 0.1, 0.8]
        solution = basepose.solve(
            robot, target, costmap=costmap, free="yaw", options=basepose.SolverOptions(record=True)
        )
        assert solution.converged
        # The chain drawn ends at the tip that FK gives.
        points = plot.chain_points(robot, solution.q)
        np.testing.assert_allclose(points[-1], robot.fk(solution.q)[:3, 3], atol=1e-12)
        np.testing.assert_allclose(points[0][:2], solution.base_pose[:2], atol=1e-12)  # from the base on
        assert len(points) >= 8
        figure = plot.solution(robot, solution, costmap=costmap, target=target)
        # A plain savefig (the default bounding box) holds the legend.
        bounds, (box,) = saved_extents(figure, tmp_path / f"{name}_plain.png", [figure.axes[0].get_legend()])
        assert_inside(bounds, box, "the legend")
        path = plot.save(figure, tmp_path / f"{name}.png")
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        plot.save(plot.costmap_poses(costmap, [solution]), tmp_path / f"{name}_poses.png")
    pr2 = basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "r_gripper_tool_frame")
    wrong = basepose.solve(pr2, pr2.fk(pr2.mid_configuration()))
    with pytest.raises(basepose.InputError, match="a solution of another robot"):
        plot.solution(basepose.Robot.from_urdf(long_chain_urdf(3), "l3"), wrong)


def test_plot_solution_draws_the_scene_it_is_given(tmp_path) -> None:
    """The deep table's top is no obstacle of the floor map (the base may go under it): with
    ``scene=`` it is drawn, under the robot's footprint, with a legend entry."""
    pytest.importorskip("matplotlib")
    from basepose import plot
    from basepose.scenarios import collision as collision_scenes

    scene = collision_scenes.deep_table()
    solution = basepose.solve(
        scene.robot, scene.target, costmap=scene.costmap, scene=scene.scene, free=scene.free
    )
    assert "scene" in inspect.signature(plot.solution).parameters
    alone = plot.solution(scene.robot, solution, costmap=scene.costmap, target=scene.target).axes[0]
    figure = plot.solution(
        scene.robot, solution, costmap=scene.costmap, scene=scene.scene, target=scene.target
    )
    ax = figure.axes[0]
    obstacles = len(scene.scene.shapes())
    assert len(ax.patches) == len(alone.patches) + obstacles + 1  # and the legend's swatch
    legend = ax.get_legend()
    assert legend is not None and "obstacles (scene)" in [t.get_text() for t in legend.get_texts()]
    drawn = [p for p in ax.patches if p.get_zorder() == 0.5]
    assert len(drawn) == obstacles
    footprint = next(p for p in ax.patches if p.get_label() == "base footprint")
    assert footprint.get_zorder() > 0.5
    plot.save(figure, tmp_path / "deep_table.png")


def long_chain_urdf(links: int) -> str:
    parts = ['<robot name="snake">', '<link name="l0"/>']
    for i in range(1, links + 1):
        parts.append(f'<link name="l{i}"/>')
        parts.append(
            f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
            '<origin xyz="0.1 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        )
    return "".join(parts) + "</robot>"
