"""basepose.solve and solve_many with a Scene: the collision-aware solve of the Rust core.

A converged solution is checked here against ``Robot.collisions``, independently of the solver's
own final check: no link closer than the collision margin to an obstacle, no two links touching.
"""

from __future__ import annotations

import inspect
import json
import pickle
import subprocess
import sys
import typing
import warnings
from pathlib import Path

import numpy as np
import pytest
from helpers import assert_same_batch, contacts_within, random_table, solution_fields

import basepose
import basepose.literals
from basepose import cli
from basepose.cli import solve as cli_solve

#: The gripper pointing down (its x axis along the world's -z).
DOWN = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])

COLLISION_OPTIONS = (
    "activation_distance",
    "collision_gain",
    "collision_margin",
    "self_collision",
    "collision_damper",
    "collisions_from_start",
)


def table() -> basepose.Scene:
    """A 0.7 m high table, 0.6 m deep and 1.2 m wide, its near edge 0.7 m ahead of the origin."""
    scene = basepose.Scene()
    pose = np.eye(4)
    pose[:3, 3] = [1.0, 0.0, 0.35]
    scene.add_box("table", [0.6, 1.2, 0.7], pose)
    return scene


def grasp_over_the_table() -> np.ndarray:
    """10 cm above the table top, 25 cm in from its near edge, the gripper pointing down."""
    target = np.eye(4)
    target[:3, :3] = DOWN
    target[:3, 3] = [0.95, 0.1, 0.8]
    return target


def test_the_collision_options_are_keywords_getters_and_fields() -> None:
    default = basepose.SolverOptions()
    fields = default.to_dict()
    for name in COLLISION_OPTIONS:
        assert name in inspect.signature(basepose.SolverOptions).parameters, name
        assert name in inspect.signature(default.replace).parameters, name
        assert fields[name] == getattr(default, name), name
        assert f"{name}={fields[name]!r}" in repr(default), name
    assert basepose.SolverOptions(**fields) == default
    changed = default.replace(
        activation_distance=0.2,
        collision_gain=3.0,
        collision_margin=0.02,
        self_collision=False,
        collision_damper=0.25,
        collisions_from_start=True,
    )
    assert [getattr(changed, name) for name in COLLISION_OPTIONS] == [0.2, 3.0, 0.02, False, 0.25, True]
    assert {name: changed.to_dict()[name] for name in COLLISION_OPTIONS} == {
        name: getattr(changed, name) for name in COLLISION_OPTIONS
    }
    assert changed.replace(**{name: fields[name] for name in COLLISION_OPTIONS}) == default
    copy = pickle.loads(pickle.dumps(changed))
    assert copy == changed and copy != default
    assert [getattr(copy, name) for name in COLLISION_OPTIONS] == [0.2, 3.0, 0.02, False, 0.25, True]


def test_the_paper_preset_evaluates_collisions_from_the_start_without_dampers() -> None:
    default, paper = basepose.SolverOptions(), basepose.SolverOptions.paper()
    assert not default.collisions_from_start and default.collision_damper > 0
    assert paper.collisions_from_start and paper.collision_damper == 0
    for name in ("activation_distance", "collision_gain", "collision_margin", "self_collision"):
        assert getattr(paper, name) == getattr(default, name), name


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        (
            {"activation_distance": 0.01},
            r"solver option activation_distance is 0.01, but must be greater than collision_margin \(0.01\)",
        ),
        (
            {"collision_margin": 0.2},
            r"solver option activation_distance is 0.1, but must be greater than collision_margin \(0.2\)",
        ),
        ({"activation_distance": 0.0}, "solver option activation_distance is 0, but must be positive"),
        ({"collision_damper": 1.5}, "solver option collision_damper is 1.5, but must be between 0 and 1"),
        ({"collision_damper": -0.1}, "solver option collision_damper is -0.1, but must be between 0 and 1"),
        ({"collision_gain": -1.0}, "solver option collision_gain is -1, but must be finite and >= 0"),
        ({"collision_margin": -0.01}, "solver option collision_margin is -0.01, but must be finite and >= 0"),
        ({"collision_gain": float("nan")}, "solver option collision_gain is NaN"),
        ({"collision_gain": True}, "collision_gain must be a number, got True"),
        ({"self_collision": 1}, "self_collision must be True or False, got 1"),
        ({"collisions_from_start": "yes"}, "collisions_from_start must be True or False, got 'yes'"),
    ],
)
def test_bad_collision_options_name_the_option(changes: dict[str, object], message: str) -> None:
    with pytest.raises(basepose.InputError, match=message):
        basepose.SolverOptions(**changes)  # type: ignore[arg-type]
    with pytest.raises(basepose.InputError, match=message):
        basepose.SolverOptions().replace(**changes)  # type: ignore[arg-type]


def test_on_the_table_the_unaware_solve_collides_and_the_scene_solve_is_free(
    scene_amigo: basepose.Robot,
) -> None:
    robot, scene, target = scene_amigo, table(), grasp_over_the_table()
    margin = basepose.SolverOptions().collision_margin
    unaware = basepose.solve(robot, target)
    assert unaware.converged
    assert unaware.min_distance is None and unaware.closest_pair is None and unaware.collision_queries == 0
    hits = contacts_within(robot, unaware.q, scene, margin)
    assert ("amigo/base_link", "table") in [(a, b) for a, b, _ in hits]  # the base drove into it
    aware = basepose.solve(robot, target, scene=scene)
    assert aware.converged and aware.status == "converged"
    assert contacts_within(robot, aware.q, scene, margin) == []
    assert aware.position_error < 1e-5 and aware.rotation_error < 1e-5
    np.testing.assert_allclose(robot.fk(aware.q), target, atol=1e-5)
    assert aware.min_distance is not None and aware.min_distance >= margin
    assert aware.collision_queries > 0


def test_min_distance_and_closest_pair_are_the_nearest_checked_pair(scene_amigo: basepose.Robot) -> None:
    """The nearest of every pair ``Robot.collisions`` checks, but for the pairs whose distance no
    configuration changes (which the solver leaves to the model)."""
    robot, scene = scene_amigo, table()
    constant = {(a, b) for a, b, _ in robot.constant_collision_pairs}
    rng = np.random.default_rng(4)
    compared = 0
    for _ in range(20):
        solution = basepose.solve(robot, robot.fk(robot.random_configuration(rng)), scene=scene)
        if solution.status == "target_in_obstacle":  # nothing was solved: no distances at q
            assert solution.min_distance is None and solution.closest_pair is None
            continue
        compared += 1
        pairs = [c for c in robot.collisions(solution.q, scene, margin=100.0) if (c.a, c.b) not in constant]
        nearest = min(pairs, key=lambda c: c.distance)
        # GJK starts from the direction its last query of the pair ended with: the same distance
        # to rounding.
        assert solution.min_distance == pytest.approx(nearest.distance, abs=1e-12)
        assert solution.closest_pair == (nearest.a, nearest.b)
    assert compared >= 10


def test_a_target_inside_the_table_is_never_converged(scene_amigo: basepose.Robot) -> None:
    target = np.eye(4)
    target[:3, 3] = [1.0, 0.0, 0.5]  # 20 cm below the table top
    assert basepose.solve(scene_amigo, target).converged  # reachable, through the table
    solution = basepose.solve(scene_amigo, target, scene=table())
    assert not solution.converged and solution.iterations == 0
    assert solution.status == "target_in_obstacle"
    assert 'inside the obstacle "table"' in solution.message
    assert solution.target_obstacle is not None and solution.target_obstacle[0] == "table"
    assert solution.target_obstacle[1] == pytest.approx(0.2)


@pytest.mark.parametrize(
    ("options", "tasks", "min_converged"),
    [(basepose.SolverOptions(), 400, 0.9), (basepose.SolverOptions.paper(), 150, 0.4)],
    ids=["default", "paper"],
)
def test_converged_is_never_claimed_in_collision_over_random_tables(
    scene_amigo: basepose.Robot, options: basepose.SolverOptions, tasks: int, min_converged: float
) -> None:
    """Random tables, targets at FK of random configurations (reachable, not always clear of the
    table): a converged solution has no link within the margin of the table and no two links
    touching; the unaware solve converges in collision on some of the same tasks."""
    robot = scene_amigo
    assert min(distance for *_, distance in robot.constant_collision_pairs) >= 0
    margin = options.collision_margin
    rng = np.random.default_rng(21)
    converged = unaware_colliding = 0
    for task in range(tasks):
        scene = random_table(rng)
        target = robot.fk(robot.random_configuration(rng, base_x=(-0.5, 0.5), base_y=(-0.5, 0.5)))
        solution = basepose.solve(robot, target, scene=scene, options=options)
        if solution.converged:
            converged += 1
            assert contacts_within(robot, solution.q, scene, margin) == [], task
            assert solution.min_distance is not None and solution.min_distance >= 0, task
        else:
            assert solution.status != "converged"
        unaware = basepose.solve(robot, target, options=options)
        unaware_colliding += unaware.converged and bool(contacts_within(robot, unaware.q, scene, margin))
    assert converged >= min_converged * tasks
    assert unaware_colliding >= 0.05 * tasks


def test_an_empty_scene_checks_self_collision_alone(scene_amigo: basepose.Robot) -> None:
    robot, empty = scene_amigo, basepose.Scene()
    rng = np.random.default_rng(8)
    for _ in range(50):
        solution = basepose.solve(robot, robot.fk(robot.random_configuration(rng)), scene=empty)
        assert solution.collision_queries > 0 and solution.closest_pair is not None
        assert not any(name == "table" for name in solution.closest_pair)
        if solution.converged:
            assert contacts_within(robot, solution.q, empty, 0.0) == []
    off = basepose.SolverOptions(self_collision=False)
    solution = basepose.solve(robot, robot.fk(robot.mid_configuration()), scene=empty, options=off)
    assert solution.converged and solution.min_distance is None and solution.closest_pair is None


def test_scene_none_is_the_solve_without_a_scene(scene_amigo: basepose.Robot) -> None:
    rng = np.random.default_rng(5)
    targets = np.stack([scene_amigo.fk(scene_amigo.random_configuration(rng)) for _ in range(20)])
    for target in targets:
        without = basepose.solve(scene_amigo, target)
        given_none = basepose.solve(scene_amigo, target, scene=None)
        assert solution_fields(given_none) == solution_fields(without)
        assert without.min_distance is None and without.closest_pair is None
        assert without.collision_queries == 0
    assert_same_batch(
        basepose.solve_many(scene_amigo, targets, scene=None), basepose.solve_many(scene_amigo, targets)
    )
    batch = basepose.solve_many(scene_amigo, targets)
    assert np.isnan(batch.min_distance).all() and batch.closest_pair == [None] * len(targets)
    assert batch.collision_queries.tolist() == [0] * len(targets)


@pytest.mark.parametrize("count", [3, 24], ids=["inline", "threaded"])
def test_solve_many_with_a_scene_equals_solve_per_target(scene_amigo: basepose.Robot, count: int) -> None:
    robot, scene = scene_amigo, table()
    rng = np.random.default_rng(count)
    targets = np.stack([robot.fk(robot.random_configuration(rng)) for _ in range(count)])
    batch = basepose.solve_many(robot, targets, scene=scene, threads=2)
    assert len(batch) == count
    assert batch.min_distance.dtype == np.float64 and batch.collision_queries.dtype == np.int64
    for i, target in enumerate(targets):
        single = basepose.solve(robot, target, scene=scene)
        assert solution_fields(batch[i]) == solution_fields(single), i
        if single.status == "target_in_obstacle":  # nothing was solved, nothing measured
            assert np.isnan(batch.min_distance[i]) and single.min_distance is None
            assert batch.closest_pair[i] is None and batch.collision_queries[i] == 0
            assert batch[i].target_obstacle == single.target_obstacle is not None
            continue
        assert batch.min_distance[i] == single.min_distance
        assert batch.closest_pair[i] == single.closest_pair
        assert batch.collision_queries[i] == single.collision_queries > 0
        assert batch.status[i] == single.status


def test_a_costmap_and_a_scene_together(scene_amigo: basepose.Robot) -> None:
    robot, scene = scene_amigo, table()
    costmap = scene.to_costmap(0.05, z_range=(0.0, 2.0)).inflate(robot, 0.05)
    solution = basepose.solve(robot, grasp_over_the_table(), costmap=costmap, scene=scene)
    assert solution.converged and solution.costmap_queries > 0 and solution.collision_queries > 0
    assert costmap.is_free(solution.q[0], solution.q[1])
    assert contacts_within(robot, solution.q, scene, 0.01) == []


def test_a_robot_without_a_collision_model_is_a_urdf_error_naming_it() -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left", collision=False)
    target = robot.fk(robot.mid_configuration())
    message = r'robot "amigo" has no collision model'
    with pytest.raises(basepose.UrdfError, match=message):
        basepose.solve(robot, target, scene=table())
    for count in (2, 8):  # the inline and the threaded batch
        with pytest.raises(basepose.UrdfError, match=message):
            basepose.solve_many(robot, np.stack([target] * count), scene=table())
    assert basepose.solve(robot, target).converged  # without a scene it needs none


def test_a_scene_of_the_wrong_type_is_refused_by_name(scene_amigo: basepose.Robot) -> None:
    target = scene_amigo.fk(scene_amigo.mid_configuration())
    with pytest.raises(basepose.InputError, match="scene must be a basepose.Scene or None, got 'table.yaml'"):
        basepose.solve(scene_amigo, target, scene="table.yaml")  # type: ignore[arg-type]
    with pytest.raises(basepose.InputError, match="scene must be a basepose.Scene or None, got 3"):
        basepose.solve_many(scene_amigo, target[None], scene=3)  # type: ignore[arg-type]


def test_solutions_and_scenes_pickle_with_their_collision_fields(scene_amigo: basepose.Robot) -> None:
    robot, scene = scene_amigo, table()
    solution = basepose.solve(robot, grasp_over_the_table(), scene=scene)
    copy = pickle.loads(pickle.dumps(solution))
    assert solution_fields(copy) == solution_fields(solution)
    assert copy.min_distance == solution.min_distance and copy.closest_pair == solution.closest_pair
    assert copy.collision_queries == solution.collision_queries > 0
    scene_copy = pickle.loads(pickle.dumps(scene))
    assert scene_copy.to_yaml() == scene.to_yaml()
    again = basepose.solve(robot, grasp_over_the_table(), scene=scene_copy)
    assert solution_fields(again) == solution_fields(solution)
    rng = np.random.default_rng(9)
    targets = np.stack([robot.fk(robot.random_configuration(rng)) for _ in range(10)])
    for batch in (basepose.solve_many(robot, targets, scene=scene), basepose.solve_many(robot, targets)):
        assert_same_batch(pickle.loads(pickle.dumps(batch)), batch)


def test_a_distance_without_its_pair_is_refused_on_unpickling(scene_amigo: basepose.Robot) -> None:
    batch = basepose.solve_many(scene_amigo, grasp_over_the_table()[None], scene=table())
    constructor, (dof, base, columns) = batch.__reduce__()
    with pytest.raises(basepose.InputError, match=r'"min_distance" and "closest_pair" disagree in row 0'):
        constructor(dof, base, dict(columns, closest_pair=[None]))
    with pytest.raises(basepose.InputError, match='"closest_pair" has 2 rows, expected 1'):
        constructor(dof, base, dict(columns, closest_pair=columns["closest_pair"] * 2))
    with pytest.raises(basepose.InputError, match='"closest_pair" must be a list of'):
        constructor(dof, base, dict(columns, closest_pair=[("a", 3)]))
    with pytest.raises(basepose.InputError, match="collision_queries"):
        constructor(dof, base, {k: v for k, v in columns.items() if k != "collision_queries"})


def test_the_status_literal_lists_every_native_status(scene_amigo: basepose.Robot) -> None:
    target = scene_amigo.fk(scene_amigo.mid_configuration())
    _, (_, _, columns) = basepose.solve(scene_amigo, target).__reduce__()
    assert typing.get_args(basepose.literals.Status) == columns["status_names"]
    assert {"collision_blocked", "in_collision"} <= set(columns["status_names"])


# The command line loads the shipped AMIGO as it is, which warns of its off-chain arm's overlapping
# shapes: not what these tests are about.
shipped_amigo_warns = pytest.mark.filterwarnings(
    "ignore:.*overlap whatever the chain does:basepose.BaseposeWarning"
)

#: The target of ``grasp_over_the_table`` as the command line takes it (position, quaternion x y z w).
CLI_TARGET = ["0.95", "0.1", "0.8", "0", "0.70710678118654752", "0", "0.70710678118654752"]


def solve_argv(scene_file: Path | None, *extra: str) -> list[str]:
    argv = ["solve", "--urdf", str(basepose.shipped_urdf("amigo")), "--tip", "amigo/grippoint_left"]
    argv += ["--target", *CLI_TARGET, *extra]
    return argv if scene_file is None else [*argv, "--scene", str(scene_file)]


@shipped_amigo_warns
def test_the_solve_command_reports_the_closest_pair_of_its_scene(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    scene_file = tmp_path / "table.yaml"
    table().to_file(scene_file)
    code = cli.main(solve_argv(scene_file, "--json"))
    result = json.loads(capsys.readouterr().out)
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    target = cli_solve._target([float(v) for v in CLI_TARGET])
    np.testing.assert_allclose(target, grasp_over_the_table(), atol=1e-12)
    expected = basepose.solve(robot, target, scene=basepose.Scene.from_file(scene_file))
    assert expected.closest_pair is not None and expected.collision_queries > 0
    assert code == (0 if expected.converged else 1)
    assert result["status"] == expected.status and result["q"] == expected.q.tolist()
    assert result["min_distance"] == expected.min_distance
    assert result["closest_pair"] == list(expected.closest_pair)
    assert result["collision_queries"] == expected.collision_queries
    cli.main(solve_argv(scene_file))
    a, b = expected.closest_pair
    assert f"closest pair     {a} - {b} at {expected.min_distance:.4f} m" in capsys.readouterr().out


def test_the_solve_command_reads_the_srdf_of_its_robot(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """With ``--srdf`` the SRDF's pairs are not checked: the shipped PR2 reaches over a table clear
    of it, where without its matrix the primitive forearm and palm keep the answer in collision."""
    scene_file = tmp_path / "table.yaml"
    scene = basepose.Scene()
    pose = np.eye(4)
    pose[:3, 3] = (1.3, 0.0, 0.36)
    scene.add_box("table", (0.6, 1.0, 0.72), pose)
    scene.to_file(scene_file)
    argv = ["solve", "--urdf", str(basepose.shipped_urdf("pr2")), "--tip", "l_gripper_tool_frame"]
    argv += ["--target", "1.15", "0.1", "0.85", "0", "0", "0", "1", "--scene", str(scene_file), "--json"]
    assert cli.main(argv) == 1
    assert json.loads(capsys.readouterr().out)["status"] == "in_collision"
    assert cli.main([*argv, "--srdf", str(basepose.shipped_srdf("pr2"))]) == 0
    result = json.loads(capsys.readouterr().out)
    robot = basepose.Robot.from_urdf(
        basepose.shipped_urdf("pr2"), "l_gripper_tool_frame", srdf=basepose.shipped_srdf("pr2")
    )
    assert result["status"] == "converged"
    assert result["min_distance"] >= basepose.SolverOptions().collision_margin
    assert not robot.in_collision(np.asarray(result["q"]))
    assert cli.main([*argv, "--srdf", str(tmp_path / "missing.srdf")]) == 2
    assert "missing.srdf" in capsys.readouterr().err


@pytest.mark.filterwarnings("always::basepose.BaseposeWarning")
def test_the_solve_command_prints_warnings_as_it_prints_errors(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """A warning while the command runs is ``basepose: warning: <message>``, not Python's file,
    line and source text; the command leaves Python's ``showwarning`` as it found it."""
    srdf = tmp_path / "amigo.srdf"
    srdf.write_text(
        '<robot name="amigo">\n'
        '  <disable_collisions link1="no_such_link" link2="amigo/base" reason="Never"/>\n'
        "</robot>\n"
    )
    shown = warnings.showwarning
    assert cli.main([*solve_argv(None), "--srdf", str(srdf)]) == 0
    lines = capsys.readouterr().err.splitlines()
    # The shipped AMIGO's off-chain arm overlaps its torso (a second warning, of its own line).
    assert all(line.startswith("basepose: warning: ") for line in lines), lines
    (ours,) = [line for line in lines if "the SRDF disables" in line]
    assert ours.startswith(
        "basepose: warning: the SRDF disables 1 pair(s) naming 1 link(s) the URDF does not"
    )
    assert "(no_such_link)" in ours and len(lines) == 2, lines
    assert warnings.showwarning is shown
    assert cli.main([*solve_argv(None), "--srdf", str(srdf), "--scene", str(tmp_path / "missing.yaml")]) == 2
    err = capsys.readouterr().err
    assert "basepose: warning: the SRDF disables" in err and "\nbasepose: cannot read " in err
    assert warnings.showwarning is shown


@shipped_amigo_warns
def test_the_solve_command_without_a_scene_reports_no_pair(capsys) -> None:  # type: ignore[no-untyped-def]
    assert cli.main(solve_argv(None, "--json")) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["min_distance"] is None and result["closest_pair"] is None
    assert result["collision_queries"] == 0
    assert cli.main(solve_argv(None)) == 0
    assert "closest pair" not in capsys.readouterr().out


@shipped_amigo_warns
def test_the_solve_command_finds_the_package_meshes_of_its_scene_in_package_dir(
    tmp_path: Path, capsys
) -> None:  # type: ignore[no-untyped-def]
    """``--package-dir`` is where the ``package://`` meshes of ``--scene`` are looked for too, not
    only those of the URDF."""
    meshes = tmp_path / "packages" / "world" / "meshes"
    meshes.mkdir(parents=True)
    (meshes / "crate.obj").write_text(
        "v 0 0 0\nv 0.3 0 0\nv 0 0.3 0\nv 0 0 0.3\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
    )
    scene_file = tmp_path / "scene.yaml"
    scene_file.write_text(
        "objects:\n  - id: crate\n    meshes: [{resource: package://world/meshes/crate.obj}]\n"
        "    mesh_poses: [{position: [-2, 2, 0], orientation: [0, 0, 0, 1]}]\n"
    )
    assert cli.main(solve_argv(scene_file, "--json")) == 2
    assert "package://world/meshes/crate.obj" in capsys.readouterr().err
    code = cli.main(solve_argv(scene_file, "--json", "--package-dir", str(tmp_path / "packages")))
    captured = capsys.readouterr()
    scene = basepose.Scene.from_file(scene_file, package_dirs=[tmp_path / "packages"])
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    target = cli_solve._target([float(v) for v in CLI_TARGET])
    expected = basepose.solve(robot, target, scene=scene)
    assert captured.err == "" and code == (0 if expected.converged else 1)
    result = json.loads(captured.out)
    assert result["q"] == expected.q.tolist() and result["collision_queries"] == expected.collision_queries


@shipped_amigo_warns
def test_the_solve_command_words_the_collision_margin(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """A converged scene solve is "collision-free" and its closest pair clears the margin; one
    that ends ``in_collision`` names the pair the final check refused and the margin it is inside
    (AMIGO without its SRDF: its base in the table), or two of the robot's links overlapping (the
    PR2 without its SRDF)."""
    from helpers import contacts_within

    scene_file = tmp_path / "table.yaml"
    table().to_file(scene_file)
    scene = basepose.Scene.from_file(scene_file)
    target = cli_solve._target([float(v) for v in CLI_TARGET])
    margin = basepose.SolverOptions().collision_margin
    srdf = basepose.shipped_srdf("amigo")
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left", srdf=srdf)
    expected = basepose.solve(robot, target, scene=scene)
    assert expected.converged and expected.min_distance is not None and expected.closest_pair is not None
    assert expected.min_distance >= margin
    assert cli.main(solve_argv(scene_file, "--srdf", str(srdf))) == 0
    out = capsys.readouterr().out
    a, b = expected.closest_pair
    assert "  amigo/grippoint_left converged, collision-free, " in out
    assert (
        f"closest pair     {a} - {b} at {expected.min_distance:.4f} m, clear of the 10 mm collision margin"
        in out
    )

    bare = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    failed = basepose.solve(bare, target, scene=scene)
    assert failed.status == "in_collision"
    a, b, d = min(contacts_within(bare, failed.q, scene, margin), key=lambda c: c[2])
    assert b in scene
    assert cli.main(solve_argv(scene_file)) == 1
    out = capsys.readouterr().out
    assert "NOT converged (in_collision)" in out and "collision-free" not in out
    assert f"  NOT a solution: in collision: {a} / {b} at {1e3 * d:.1f} mm, inside the 10 mm margin; " in out

    pr2_table = tmp_path / "pr2_table.yaml"
    crate = basepose.Scene()
    crate.add_box(
        "table", (0.6, 1.0, 0.72), np.array([[1, 0, 0, 1.3], [0, 1, 0, 0], [0, 0, 1, 0.36], [0, 0, 0, 1.0]])
    )
    crate.to_file(pr2_table)
    argv = ["solve", "--urdf", str(basepose.shipped_urdf("pr2")), "--tip", "l_gripper_tool_frame"]
    argv += ["--target", "1.15", "0.1", "0.85", "0", "0", "0", "1", "--scene", str(pr2_table)]
    pr2 = basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame")
    failed = basepose.solve(pr2, cli_solve._target([1.15, 0.1, 0.85, 0, 0, 0, 1]), scene=crate)
    assert failed.status == "in_collision"
    a, b, d = min(contacts_within(pr2, failed.q, crate, margin), key=lambda c: c[2])
    assert b not in crate
    assert cli.main(argv) == 1
    out = capsys.readouterr().out
    assert (
        f"  NOT a solution: in collision: {a} / {b} at {1e3 * d:.1f} mm, two links of the robot overlapping; "
        in out
    )


@pytest.mark.parametrize("name", ["shelf", "deep_table"])
def test_the_collision_demo_words_the_margin_of_each_answer(name: str, capsys) -> None:  # type: ignore[no-untyped-def]
    """The collision-unaware answer at the shelf converges with the forearm 7.5 mm from a board:
    within the 10 mm margin, not "in collision"; at the deep table the elbow is 1.2 mm inside the
    table top: in collision, inside the margin. The aware answer is collision-free, its nearest
    pair clear of the margin."""
    from basepose.reproduce import collisions
    from basepose.scenarios import collision as collision_scenes

    run = collisions.run_collision_scene(collision_scenes.COLLISION_SCENES[name]())
    assert cli.main(["demo", name]) == 0
    lines = capsys.readouterr().out.splitlines()
    unaware = next(i for i, line in enumerate(lines) if line.startswith("  unaware "))
    aware = next(i for i, line in enumerate(lines) if line.startswith("  aware "))
    assert " converged, " in lines[unaware] and "collision-free" not in lines[unaware]
    near = run.nearest(run.unaware)
    assert near is not None and near.obstacle and near.distance < 0.01
    pair = f"{near.a} / {near.b} at {1e3 * near.distance:.1f} mm"
    if near.distance >= 0.0:
        assert lines[unaware + 1] == f"    whole body: within the 10 mm margin: {pair}"
    else:
        assert lines[unaware + 1] == f"    whole body: in collision: {pair}, inside the 10 mm margin"
    assert " converged, collision-free, " in lines[aware]
    near = run.nearest(run.aware)
    assert near is not None
    pair = f"{near.a} / {near.b} at {1e3 * near.distance:.1f} mm"
    assert lines[aware + 1] == f"    whole body: collision-free: nearest {pair}, clear of the 10 mm margin"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (None, "cannot read {path}"),
        ("objects: [", "malformed scene {path}: not valid YAML"),
        (
            "objects:\n  - id: table\n    primitives:\n      - {type: box, dimensions: [0.6, -1.2, 0.7]}\n"
            "    primitive_poses:\n      - {position: [1, 0, 0.35], orientation: [0, 0, 0, 1]}\n",
            '{path}: objects[0] (id "table").primitives[0].dimensions: box size y is -1.2',
        ),
    ],
    ids=["missing", "malformed", "bad obstacle"],
)
def test_a_bad_scene_file_is_a_message_and_exit_2(
    tmp_path: Path, text: str | None, message: str, capsys
) -> None:  # type: ignore[no-untyped-def]
    scene_file = tmp_path / "scene.yaml"
    if text is not None:
        scene_file.write_text(text)
    assert cli.main(solve_argv(scene_file)) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.startswith("basepose: ")
    assert message.format(path=scene_file) in captured.err and "Traceback" not in captured.err


def test_a_bad_scene_file_never_shows_a_traceback(tmp_path: Path) -> None:
    scene_file = tmp_path / "scene.yaml"
    scene_file.write_text("objects: [")
    done = subprocess.run(
        [sys.executable, "-m", "basepose.cli", *solve_argv(scene_file)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2 and done.stdout == ""
    # Loading the shipped AMIGO warns first (its off-chain arm overlaps the torso).
    last = done.stderr.splitlines()[-1]
    assert last.startswith(f"basepose: malformed scene {scene_file}"), done.stderr
    assert "Traceback" not in done.stderr


def test_solve_best_with_a_scene_solves_each_candidate_as_solve_does(scene_amigo: basepose.Robot) -> None:
    robot, scene = scene_amigo, table()
    above = grasp_over_the_table()
    inside = above.copy()
    inside[2, 3] = 0.5  # 20 cm below the table top: reachable only through it
    rng = np.random.default_rng(9)
    targets = [above, inside] + [robot.fk(robot.random_configuration(rng)) for _ in range(4)]
    candidates = [basepose.Candidate(robot, target) for target in targets]
    choice = basepose.solve_best(candidates, scene=scene, threads=2)
    for i, target in enumerate(targets):
        single = basepose.solve(robot, target, scene=scene)
        solution = choice.solutions[i]
        assert solution is not None
        assert solution_fields(solution) == solution_fields(single), i
        assert solution.min_distance == single.min_distance and solution.closest_pair == single.closest_pair
    assert choice.solutions[1] is not None and not choice.solutions[1].converged
    assert choice.best is not None and choice.best != 1
    best = choice.best_solution
    assert best is not None and best.converged
    assert contacts_within(robot, best.q, scene, basepose.SolverOptions().collision_margin) == []
    unaware = basepose.solve_best(candidates)
    assert unaware.solutions[1] is not None and unaware.solutions[1].converged  # through the table
    bare = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left", collision=False)
    with pytest.raises(basepose.UrdfError, match='robot "amigo" has no collision model'):
        basepose.solve_best([basepose.Candidate(bare, above)], scene=scene)


def test_solve_shared_base_with_a_scene_converges_only_collision_free(scene_amigo: basepose.Robot) -> None:
    robot, scene = scene_amigo, table()
    first = grasp_over_the_table()
    second = first.copy()
    second[1, 3] = 0.0
    margin = basepose.SolverOptions().collision_margin
    unaware = basepose.solve_shared_base(robot, [first, second])
    assert unaware.converged and unaware.min_distance is None and unaware.closest_pair is None
    assert unaware.collision_queries == 0
    assert any(contacts_within(robot, q, scene, margin) for q in unaware.q)  # the base drove into the table
    # The stacked loop does not repair a pose reached in collision: the floor map keeps the base
    # out of the table, the scene the arms.
    costmap = scene.to_costmap(0.05, z_range=(0.0, 2.0)).inflate(robot, 0.05)
    aware = basepose.solve_shared_base(robot, [first, second], costmap=costmap, scene=scene)
    assert aware.converged and aware.status == "converged", aware.message
    for q in aware.q:
        assert contacts_within(robot, q, scene, margin) == []
    assert aware.min_distance is not None and aware.min_distance >= margin
    assert aware.closest_pair is not None and aware.collision_queries > 0
    inside = first.copy()
    inside[2, 3] = 0.5  # 20 cm below the table top
    blocked = basepose.solve_shared_base(robot, [first, inside], costmap=costmap, scene=scene)
    assert not blocked.converged and blocked.status != "converged"
    if blocked.reached.all():
        assert blocked.status == "in_collision" and "table" in (blocked.closest_pair or ())
        assert blocked.min_distance is not None and blocked.min_distance < margin
        assert "table" in blocked.message
    bare = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left", collision=False)
    with pytest.raises(basepose.UrdfError, match='robot "amigo" has no collision model'):
        basepose.solve_shared_base(bare, [first, second], scene=scene)


def test_a_time_limit_stops_a_solve_with_its_best_attempt(scene_amigo: basepose.Robot) -> None:
    """A solve past its ``time_limit`` returns its best attempt so far with ``time_limit``; each
    task of a batch has its own limit. (How soon it stops is the benchmarks' business; here the
    limit is shorter than one collision-aware iteration.)"""
    target = np.eye(4)
    # 5 mm below the table top (less than the collision margin: not reported as inside the
    # table): every restart is tried.
    target[:3, 3] = [1.0, 0.0, 0.695]
    unlimited = basepose.solve(scene_amigo, target, scene=table())
    assert unlimited.status in ("in_collision", "collision_blocked") and unlimited.iterations > 100
    hurried = basepose.SolverOptions(time_limit=1e-9)
    stopped = basepose.solve(scene_amigo, target, scene=table(), options=hurried)
    assert stopped.status == "time_limit" and not stopped.converged
    assert stopped.iterations <= 2 and stopped.restarts == 0 and "time limit" in stopped.message
    assert np.isfinite(stopped.q).all() and stopped.min_distance is not None
    batch = basepose.solve_many(
        scene_amigo, np.stack([target] * 6), scene=table(), options=hurried, threads=2
    )
    assert set(batch.status) == {"time_limit"} and batch.iterations.max() <= 2
    # A generous limit changes nothing for a solve that ends well within it.
    above = grasp_over_the_table()
    relaxed = basepose.SolverOptions(time_limit=60.0)
    assert solution_fields(
        basepose.solve(scene_amigo, above, scene=table(), options=relaxed)
    ) == solution_fields(basepose.solve(scene_amigo, above, scene=table()))
    assert relaxed.time_limit == 60.0 and basepose.SolverOptions().time_limit is None
    assert pickle.loads(pickle.dumps(relaxed)) == relaxed
    assert relaxed.replace(time_limit=None) == basepose.SolverOptions()
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(basepose.InputError, match="time_limit"):
            basepose.SolverOptions(time_limit=bad)


@pytest.mark.filterwarnings("ignore::basepose.BaseposeWarning")
def test_the_nearest_obstacle_and_the_nearest_own_pair_are_reported_apart(published, robots_dir) -> None:  # type: ignore[no-untyped-def]
    """On TIAGo two arm links sit 6 mm apart in every configuration, so the closest pair is always
    theirs; the clearance to the table, which is what a user asks about, is reported apart."""
    robot = published("tiago.urdf", "hand_grasping_frame", srdf=robots_dir / "srdf" / "tiago.srdf")
    scene = table()
    rng = np.random.default_rng(21)
    targets = np.stack([robot.fk(robot.random_configuration(rng)) for _ in range(6)])
    batch = basepose.solve_many(robot, targets, scene=scene, threads=2)
    for i in range(len(targets)):
        solution = batch[i]
        assert solution.obstacle_pair is not None and solution.obstacle_pair[1] == "table"
        assert solution.self_pair is not None and "table" not in solution.self_pair
        assert solution.min_distance == min(solution.obstacle_distance, solution.self_distance)
        assert solution.closest_pair in (solution.obstacle_pair, solution.self_pair)
        assert batch.obstacle_distance[i] == solution.obstacle_distance
        assert batch.self_pair[i] == solution.self_pair
        contacts = {
            (c.a, c.b): c.distance for c in robot.collisions(solution.q, scene, margin=10.0) if c.b == "table"
        }
        assert solution.obstacle_distance == pytest.approx(min(contacts.values()), abs=1e-9)
    again = pickle.loads(pickle.dumps(batch))
    assert (
        again.obstacle_pair == batch.obstacle_pair
        and again.self_distance.tobytes() == batch.self_distance.tobytes()
    )
    unaware = basepose.solve(robot, targets[0])
    assert unaware.obstacle_distance is None and unaware.self_pair is None
    alone = basepose.solve(
        robot, targets[0], scene=scene, options=basepose.SolverOptions(self_collision=False)
    )
    assert alone.self_distance is None and alone.obstacle_distance is not None
