"""Bad input is refused with a typed basepose error naming the culprit, never a panic."""

from __future__ import annotations

import numpy as np
import pytest

import basepose

TWO_LINKS = """<robot name="t">
  <link name="root"/><link name="tip"/>
  <joint name="j" type="revolute">
    <parent link="root"/><child link="tip"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>"""


def test_every_error_class_is_a_baseposeerror() -> None:
    for cls in (
        basepose.InputError,
        basepose.UrdfError,
        basepose.LinkNotFoundError,
        basepose.FileReadError,
        basepose.FileWriteError,
    ):
        assert issubclass(cls, basepose.BaseposeError)
    assert issubclass(basepose.InputError, ValueError)
    assert issubclass(basepose.UrdfError, ValueError)
    assert issubclass(basepose.FileReadError, OSError)


def test_malformed_xml() -> None:
    with pytest.raises(basepose.UrdfError, match="malformed URDF"):
        basepose.Robot.from_urdf("<robot name='x'><link name=", "tip")


def test_missing_file_names_the_path(tmp_path) -> None:
    missing = tmp_path / "nothing.urdf"
    with pytest.raises(basepose.FileReadError, match="nothing.urdf"):
        basepose.Robot.from_urdf(missing, "tip")


def test_unknown_tip_lists_the_nearest_link_names() -> None:
    with pytest.raises(
        basepose.LinkNotFoundError, match=r"'amigo/gripoint_left'|\"amigo/gripoint_left\""
    ) as info:
        basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/gripoint_left")
    assert "nearest link names: amigo/grippoint_left" in str(info.value)


def test_several_roots_are_named() -> None:
    xml = TWO_LINKS.replace('<link name="tip"/>', '<link name="tip"/><link name="stray"/>')
    with pytest.raises(basepose.UrdfError, match="stray"):
        basepose.Robot.from_urdf(xml, "tip")


@pytest.mark.parametrize("kind", ["floating", "planar"])
def test_floating_or_planar_joint_on_the_chain(kind: str) -> None:
    with pytest.raises(basepose.UrdfError, match=f'"j".*{kind}'):
        basepose.Robot.from_urdf(TWO_LINKS.replace('type="revolute"', f'type="{kind}"'), "tip")


def test_lower_above_upper_names_the_joint_and_values() -> None:
    xml = TWO_LINKS.replace('lower="-1" upper="1"', 'lower="1" upper="-1"')
    with pytest.raises(basepose.UrdfError, match=r'"j".*lower 1 > upper -1'):
        basepose.Robot.from_urdf(xml, "tip")


def test_unknown_base_kind_lists_the_valid_ones() -> None:
    with pytest.raises(basepose.InputError, match="'planar', 'fixed'"):
        basepose.Robot.from_urdf(TWO_LINKS, "tip", base="holonomic")


def test_not_a_path_or_string() -> None:
    with pytest.raises(basepose.InputError, match="path_or_xml"):
        basepose.Robot.from_urdf(42, "tip")  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def robot() -> basepose.Robot:
    return basepose.Robot.from_urdf(TWO_LINKS, "tip")


@pytest.mark.parametrize("q", [[0.0, 0.0], np.zeros((4, 1)), np.zeros(5), 0.5])
def test_q_of_the_wrong_shape_names_the_shape(robot: basepose.Robot, q) -> None:
    with pytest.raises(basepose.InputError, match=r"q has the wrong shape: expected \(4,\)"):
        robot.fk(q)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_q_with_nan_or_inf_names_the_index(robot: basepose.Robot, bad: float) -> None:
    q = np.zeros(4)
    q[2] = bad
    for method in (robot.fk, robot.jacobian, robot.within_limits):
        with pytest.raises(basepose.InputError, match=r"q\[2\]"):
            method(q)


def test_q_of_strings(robot: basepose.Robot) -> None:
    with pytest.raises(basepose.InputError, match="q must be an array of numbers"):
        robot.fk(["a", "b", "c", "d"])


def test_bad_base_box(robot: basepose.Robot) -> None:
    with pytest.raises(basepose.InputError, match="base_x"):
        robot.random_configuration(0, base_x=(1.0, -1.0))
    with pytest.raises(basepose.InputError, match="rng"):
        robot.random_configuration("seed")  # type: ignore[arg-type]


GARBAGE = [
    "",
    "<",
    "<robot/>",
    "<robot name='r'></robot>",
    "<robot name='r'><link name='a'/><joint name='j' type='revolute'><parent link='a'/><child link='b'/></joint></robot>",
    "<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='weird'><parent link='a'/>"
    "<child link='b'/></joint></robot>",
    "<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='revolute'><parent link='a'/>"
    "<child link='b'/><axis xyz='nan 0 1'/><limit lower='0' upper='1' effort='1' velocity='1'/></joint></robot>",
    "<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='prismatic'><parent link='a'/>"
    "<child link='b'/><origin xyz='inf 0 0'/><limit lower='0' upper='1' effort='1' velocity='1'/></joint></robot>",
    "<robot name='r'><link name='a'/><link name='b'/><joint name='j1' type='fixed'><parent link='a'/>"
    "<child link='b'/></joint><joint name='j2' type='fixed'><parent link='b'/><child link='a'/></joint></robot>",
    "\x00\x01\x02 binary",
    TWO_LINKS.replace("</robot>", ""),
]


@pytest.mark.parametrize("xml", GARBAGE)
def test_garbage_urdf_raises_a_baseposeerror(xml: str) -> None:
    # A path that does not exist is a FileReadError; XML that cannot be used is a UrdfError:
    # either way a BaseposeError, never a panic or another exception type.
    with pytest.raises(basepose.BaseposeError):
        basepose.Robot.from_urdf(xml, "b")


def test_random_garbage_never_escapes_as_a_foreign_exception() -> None:
    rng = np.random.default_rng(1234)
    pieces = [
        "<robot name='r'>",
        "</robot>",
        "<link name='a'/>",
        "<link name='b'/>",
        "<joint name='j' type='revolute'>",
        "</joint>",
        "<parent link='a'/>",
        "<child link='b'/>",
        "<axis xyz='0 0 1'/>",
        "<limit lower='1' upper='0' effort='1' velocity='1'/>",
        "<origin xyz='0 0 1' rpy='0 0 0'/>",
        "<mimic joint='j'/>",
        "<",
        ">",
        "'",
        '"',
    ]
    for _ in range(500):
        xml = "".join(rng.choice(pieces, size=rng.integers(1, 12)))
        try:
            robot = basepose.Robot.from_urdf("<" + xml if not xml.startswith("<") else xml, "b")
        except basepose.BaseposeError:
            continue
        assert robot.dof >= 1
        assert np.all(np.isfinite(robot.fk(robot.mid_configuration())))


def test_a_base_without_collision_geometry_is_a_urdf_error() -> None:
    """TWO_LINKS' root link has no collision shape, so it has no footprint to inflate by."""
    robot = basepose.Robot.from_urdf(TWO_LINKS, "tip")
    with pytest.raises(basepose.UrdfError, match="root"):
        robot.base_footprint()
    costmap = basepose.Costmap.from_array(np.zeros((10, 10), dtype=bool), 0.1)
    with pytest.raises(basepose.UrdfError):
        costmap.inflate(robot)


def test_negative_counts_and_seeds_are_input_errors_naming_the_argument() -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    target = robot.fk(robot.mid_configuration())
    calls = [
        ("max_iterations", lambda: basepose.SolverOptions(max_iterations=-1)),
        ("max_restarts", lambda: basepose.SolverOptions(max_restarts=-1)),
        ("threads", lambda: basepose.solve_many(robot, target[None], threads=-1)),
        ("restarts", lambda: basepose.GridSearchOptions(restarts=-1)),
        ("seed", lambda: basepose.GridSearchOptions(seed=-1)),
        ("population", lambda: basepose.PopulationSearchOptions(population=-1)),
        ("max_generations", lambda: basepose.PopulationSearchOptions(max_generations=-1)),
    ]
    for name, call in calls:
        with pytest.raises(basepose.InputError, match=f"{name} is -1"):
            call()


def test_free_takes_one_axis_name_or_a_sequence_and_refuses_anything_else() -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    target = robot.fk(robot.mid_configuration())
    one = basepose.solve(robot, target, free="yaw")
    np.testing.assert_array_equal(one.q, basepose.solve(robot, target, free=["yaw"]).q)
    for bad in (5, ["yaw", 3]):
        with pytest.raises(basepose.InputError, match="free must be task axis names"):
            basepose.solve(robot, target, free=bad)
    with pytest.raises(basepose.InputError, match="yw"):
        basepose.grid_search(robot, target, free="yw")


def test_errors_carry_the_values_they_name() -> None:
    with pytest.raises(basepose.LinkNotFoundError) as raised:
        basepose.Robot.from_urdf(TWO_LINKS, "tpi")
    assert raised.value.link == "tpi"
    assert raised.value.nearest is not None and "tip" in raised.value.nearest
    assert raised.value.path is None and raised.value.index is None


def test_a_missing_file_error_carries_its_path(tmp_path) -> None:  # type: ignore[no-untyped-def]
    missing = tmp_path / "nothing.urdf"
    with pytest.raises(basepose.FileReadError) as raised:
        basepose.Robot.from_urdf(missing, "tip")
    assert raised.value.path == str(missing)


def test_a_bad_row_of_a_batch_carries_its_index() -> None:
    robot = basepose.Robot.from_urdf(TWO_LINKS, "tip")
    targets = np.tile(np.eye(4), (5, 1, 1))
    targets[3, :3, :3] *= 2.0  # not a rotation
    with pytest.raises(basepose.InputError, match=r"^targets\[3\]") as raised:
        basepose.solve_many(robot, targets)
    assert raised.value.index == 3


def test_a_failed_write_is_a_file_write_error(tmp_path) -> None:  # type: ignore[no-untyped-def]
    scene = basepose.Scene()
    scene.add_box("box", [0.1, 0.1, 0.1], np.eye(4))
    target = tmp_path / "no such folder" / "scene.yaml"
    with pytest.raises(basepose.FileWriteError) as raised:
        scene.to_file(target)
    assert raised.value.path == str(target)
    assert isinstance(raised.value, OSError) and not isinstance(raised.value, basepose.FileReadError)
