"""Scene files as MoveIt has them: the ``.scene`` text RViz exports (both of its variants) and the
``moveit_msgs/PlanningScene`` YAML ``to_file`` writes, each read back to the same obstacles to the
bit; malformed ``.scene`` text refused by line; a PlanningScene's robot state and an SRDF's
group states as the positions of the joints off the chain."""

from __future__ import annotations

import pickle
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers import translation

import basepose

CUBE_OBJ = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\n"

#: A file as MoveIt 2's ``saveGeometryToStream`` writes it: the object pose, shapes with their
#: colours, subframes, six significant digits.
MOVEIT_SCENE = """kitchen
* table
1 0.5 0
0 0 0.707107 0.707107
2
box
1.2 0.8 0.05
0 0 0.725
0 0 0 1
0.8 0.5 0.2 1
cylinder
0.03 0.7
0.55 0.35 0.35
0 0 0 1
0 0 0 0
1
corner
0.6 0.4 0.75
0 0 0 1
* crate
0 0 0
0 0 0 1
1
mesh
4 4
0 0 0
0.2 0 0
0 0.2 0
0 0 0.2
0 1 2
0 1 3
0 2 3
1 2 3
2 0 0
0 0 0 1
0 0 0 0
0
.
"""

#: The same table as MoveIt before 1.1 wrote it: no object pose, the shapes in the planning frame.
OLDER_SCENE = """kitchen
* table
1
box
1.2 0.8 0.05
1 0.5 0.725
0 0 0.707107 0.707107
0 0 0 0
.
"""


def rotation_z(angle: float) -> np.ndarray:
    pose = np.eye(4)
    pose[:2, :2] = [[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]]
    return pose


def part_bits(scene: basepose.Scene) -> list[tuple[str, str, list[float], bytes, bytes | None]]:
    return [
        (
            shape.name,
            shape.kind,
            shape.dimensions,
            shape.pose.tobytes(),
            None if shape.vertices is None else shape.vertices.tobytes(),
        )
        for shape in scene.shapes()
    ]


@pytest.fixture
def scene(tmp_path: Path) -> basepose.Scene:
    """Every shape MoveIt's formats hold, at poses without short decimal forms."""
    (tmp_path / "cube.obj").write_text(CUBE_OBJ)
    scene = basepose.Scene.from_yaml(
        "objects:\n  - id: funnel\n    primitives: [{type: cone, dimensions: [0.3, 0.1]}]\n"
        "    primitive_poses: [{position: [0.5, 0.25, 0.5], orientation: [0.1, 0.2, 0.3, 0.9273618495495703]}]\n"
    )
    rng = np.random.default_rng(4)
    for i in range(6):
        pose = translation(*rng.uniform(-2.0, 2.0, size=3)) @ rotation_z(rng.uniform(-3.0, 3.0))
        scene.add_box(f"box{i}", rng.uniform(0.01, 0.5, size=3), pose)
    scene.add_sphere("lamp", 1.0 / 3.0, translation(0.1, 1e-7, 1.7))
    scene.add_cylinder("bin", 0.2, 0.5, translation(0.0, 1.5, 0.25) @ rotation_z(0.3))
    scene.add_mesh(
        "crate", tmp_path / "cube.obj", translation(1.0, -1.5, 0.0) @ rotation_z(0.3), scale=(0.4, 0.5, 0.6)
    )
    scene.name = "kitchen"
    scene.robot_state = {"torso_lift_joint": 0.1 + 0.2, "r_gripper_joint": 0.07}
    return scene


@pytest.mark.parametrize(
    "file, format", [("scene.yaml", None), ("scene.scene", None), ("own.yaml", "basepose")]
)
def test_every_format_reads_back_to_the_same_obstacles_to_the_bit(
    scene: basepose.Scene, tmp_path: Path, file: str, format: str | None
) -> None:
    path = tmp_path / file
    scene.to_file(path, format=format)  # type: ignore[arg-type]
    back = basepose.Scene.from_file(path)
    assert back.names == scene.names
    assert part_bits(back) == part_bits(scene)
    if file == "scene.yaml":
        assert back.name == "kitchen" and back.robot_state == scene.robot_state
    if file == "scene.scene":
        assert back.name == "kitchen" and back.robot_state == {}
        assert basepose.Scene.from_scene_text(scene.to_scene_text()).names == scene.names


def test_the_planning_scene_is_a_message_moveit_loads(scene: basepose.Scene, tmp_path: Path) -> None:
    """The document has exactly the message's fields (ROS's loaders refuse others), floats in the
    form YAML 1.1 readers (PyYAML, which ROS's tools use) take for floats, and is a diff."""
    scene.to_file(tmp_path / "scene.yaml")
    message = yaml.safe_load((tmp_path / "scene.yaml").read_text())
    assert set(message) == {"name", "robot_state", "fixed_frame_transforms", "world", "is_diff"}
    assert message["is_diff"] is True and message["name"] == "kitchen"
    assert message["robot_state"]["joint_state"] == {
        "name": ["torso_lift_joint", "r_gripper_joint"],
        "position": [0.1 + 0.2, 0.07],
    }
    assert message["fixed_frame_transforms"][0]["child_frame_id"] == "map"
    objects = message["world"]["collision_objects"]
    assert [o["id"] for o in objects] == scene.names
    fields = {"header", "id", "pose", "primitives", "primitive_poses", "meshes", "mesh_poses", "operation"}
    for obj in objects:
        assert set(obj) <= fields and obj["operation"] == 0 and obj["header"] == {"frame_id": "map"}
        for primitive in obj.get("primitives", []):
            assert primitive["type"] in (1, 2, 3, 4)
            assert all(isinstance(d, float) for d in primitive["dimensions"])
        for pose in obj.get("primitive_poses", []) + obj.get("mesh_poses", []):
            assert all(
                isinstance(v, float) for v in [*pose["position"].values(), *pose["orientation"].values()]
            )
    crate = objects[scene.names.index("crate")]
    (mesh,) = crate["meshes"]
    assert set(mesh) == {"vertices", "triangles"}  # inline: the message has no mesh file
    (hull,) = scene["crate"]
    assert np.array_equal([[v["x"], v["y"], v["z"]] for v in mesh["vertices"]], hull.vertices)
    funnel = objects[scene.names.index("funnel")]
    assert funnel["primitives"] == [{"type": 4, "dimensions": [0.3, 0.1]}]


def test_moveit_scene_files_of_both_variants_are_read_to_their_obstacles(tmp_path: Path) -> None:
    path = tmp_path / "kitchen.scene"
    path.write_text(MOVEIT_SCENE)
    scene = basepose.Scene.from_file(path)
    assert scene.names == ["table", "crate"] and scene.name == "kitchen" and scene.frame_id == "map"
    top, leg = scene["table"]
    assert (top.kind, top.dimensions) == ("box", [1.2, 0.8, 0.05])
    # The object is at (1, 0.5, 0), turned 90 degrees about z (to six digits).
    np.testing.assert_allclose(top.pose, translation(1.0, 0.5, 0.725) @ rotation_z(np.pi / 2), atol=1e-6)
    assert (leg.kind, leg.dimensions) == ("cylinder", [0.03, 0.7])
    np.testing.assert_allclose(leg.pose[:3, 3], [1.0 - 0.35, 0.5 + 0.55, 0.35], atol=1e-5)
    (crate,) = scene["crate"]
    assert crate.kind == "mesh" and crate.vertices is not None and len(crate.vertices) == 4
    np.testing.assert_array_equal(crate.pose, translation(2.0, 0.0, 0.0))
    older = basepose.Scene.from_scene_text(OLDER_SCENE)
    (old_top,) = older["table"]
    np.testing.assert_array_equal(old_top.pose, top.pose)


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "s\n* a\n1\nbox\n1 x 1\n0 0 0\n0 0 0 1\n0 0 0 0\n.\n",
            'line 5: expected the sizes x y z of shape 0 of object "a" \\(a box\\) \\(a finite number\\), got "x"',
        ),
        (
            "s\n* floor\n1\nplane\n0 0 1 0\n0 0 0\n0 0 0 1\n0 0 0 0\n.\n",
            'line 4: shape 0 of object "floor" is a plane, which is unbounded',
        ),
        ("s\n* a\n1\nsphere\n0.5\n0 0 0\n0 0 0 1\n0 0 0 0\n", "line 9: expected .* but the file ends"),
        (
            "s\n* a\n1\nsphere\n0.5\n0 0 0\n0 0 0 1\n0 0 0 0\nend\n",
            'line 9: expected "\\* <id>" \\(an object\\) or "\\." .*got "end"',
        ),
        (
            "s\n* a\n4000000000\n",
            'line 3: the number of shapes of object "a" is 4000000000, more than the 1 bytes left',
        ),
    ],
)
def test_malformed_scene_text_is_an_input_error_naming_the_line(text: str, message: str) -> None:
    with pytest.raises(basepose.InputError, match=message):
        basepose.Scene.from_scene_text(text)


def test_a_crafted_mesh_count_is_refused_before_anything_is_read(tmp_path: Path) -> None:
    path = tmp_path / "huge.scene"
    path.write_text("s\n* a\n1\nmesh\n4294967295 4294967295\n0 0 0\n")
    with pytest.raises(
        basepose.InputError, match=r"line 5: the number of vertices .* is 4294967295, more than"
    ):
        basepose.Scene.from_file(path)
    with pytest.raises(basepose.InputError, match="frames"):
        basepose.Scene.from_file(path, frames={"odom": np.eye(4)})


def test_formats_that_cannot_hold_a_shape_or_name_say_so() -> None:
    scene = basepose.Scene()
    scene.add_capsule("post", 0.05, 1.0, np.eye(4))
    for write in (lambda: scene.to_yaml(format="planning_scene"), scene.to_scene_text):
        with pytest.raises(basepose.InputError, match='obstacle "post" has a capsule'):
            write()
    with pytest.raises(
        basepose.InputError, match='format must be one of "basepose", "planning_scene", got "scene"'
    ):
        scene.to_yaml(format="scene")  # type: ignore[arg-type]
    spaced = basepose.Scene()
    spaced.add_sphere(" ball", 0.1, np.eye(4))
    with pytest.raises(basepose.InputError, match='obstacle " ball": its name'):
        spaced.to_scene_text()


def test_the_robot_state_is_checked_and_pickled() -> None:
    scene = basepose.Scene()
    with pytest.raises(basepose.InputError, match=r"robot_state\[\"a\"\] must be a number"):
        scene.robot_state = {"a": "x"}  # type: ignore[dict-item]
    with pytest.raises(basepose.InputError, match="must be finite"):
        scene.robot_state = {"a": float("nan")}
    scene.robot_state = {"b": 0.5, "a": -1.0}
    scene.name = "two\nlines"
    back = pickle.loads(pickle.dumps(scene))
    assert back.robot_state == {"b": 0.5, "a": -1.0} and list(back.robot_state) == ["b", "a"]
    assert back.name == "two lines"


@pytest.fixture(scope="module")
def pr2_files(robots_dir: Path) -> tuple[Path, Path, list[Path]]:
    return robots_dir / "pr2.urdf", robots_dir / "srdf" / "pr2.srdf", [robots_dir / "packages"]


def load_pr2(files: tuple[Path, Path, list[Path]], **options: object) -> basepose.Robot:
    urdf, srdf, packages = files
    with warnings.catch_warnings():
        # The SRDF names four head-mount links this URDF lacks.
        warnings.filterwarnings("ignore", "the SRDF disables", basepose.BaseposeWarning)
        return basepose.Robot.from_urdf(
            urdf, "r_gripper_tool_frame", srdf=srdf, package_dirs=packages, **options
        )  # type: ignore[arg-type]


def shape_poses(robot: basepose.Robot) -> dict[str, bytes]:
    return {shape.name: shape.pose.tobytes() for shape in robot.collision_shapes(robot.mid_configuration())}


#: Off the chain of the right arm: the left arm's joints (the SRDF's tuck_left_arm), and the right
#: gripper opened (r_gripper_joint and r_gripper_l_finger_joint; the other fingers follow it).
TUCK_LEFT = {
    "l_elbow_flex_joint": -1.68339,
    "l_forearm_roll_joint": -1.73434,
    "l_shoulder_lift_joint": 1.24853,
    "l_shoulder_pan_joint": 0.06024,
    "l_upper_arm_roll_joint": 1.78907,
    "l_wrist_flex_joint": -0.0962141,
    "l_wrist_roll_joint": -0.0864407,
}
OPEN = {"r_gripper_joint": 0.08, "r_gripper_l_finger_joint": 0.5}


def test_a_group_state_places_the_joints_as_their_positions_would(
    pr2_files: tuple[Path, Path, list[Path]],
) -> None:
    by_name = load_pr2(pr2_files, joint_positions=["tuck_left_arm", OPEN])
    by_group = load_pr2(pr2_files, joint_positions=["left_arm/tuck_left_arm", OPEN])
    by_value = load_pr2(pr2_files, joint_positions={**TUCK_LEFT, **OPEN})
    untucked = load_pr2(pr2_files, joint_positions=OPEN)
    assert shape_poses(by_name) == shape_poses(by_value) == shape_poses(by_group)
    assert shape_poses(by_name)["l_forearm_link"] != shape_poses(untucked)["l_forearm_link"]
    # A later position wins over the group state's.
    bent = load_pr2(pr2_files, joint_positions=["tuck_left_arm", {**OPEN, "l_elbow_flex_joint": -1.0}])
    assert shape_poses(bent)["l_forearm_link"] != shape_poses(by_name)["l_forearm_link"]
    assert shape_poses(bent)["l_upper_arm_link"] == shape_poses(by_name)["l_upper_arm_link"]
    with pytest.raises(
        basepose.InputError,
        match=r'no SRDF group_state named "open" .*right_arm/tuck_right_arm, left_arm/tuck_left_arm',
    ):
        load_pr2(pr2_files, joint_positions="open")
    with pytest.raises(basepose.InputError, match=r'joint "r_elbow_flex_joint" .* on the chain'):
        load_pr2(pr2_files, joint_positions="tuck_right_arm")
    with pytest.raises(basepose.InputError, match="no SRDF was given"):
        basepose.Robot.from_urdf(
            pr2_files[0], "r_gripper_tool_frame", collision=False, joint_positions="open"
        )
    with pytest.raises(basepose.InputError, match="a Scene \\(its robot state\\), or a list of those, got 3"):
        load_pr2(pr2_files, joint_positions=[3])
    # Pickled with its group state, rebuilt the same.
    assert shape_poses(pickle.loads(pickle.dumps(by_name))) == shape_poses(by_name)


def test_a_planning_scene_robot_state_places_the_joints_off_the_chain(
    pr2_files: tuple[Path, Path, list[Path]], tmp_path: Path
) -> None:
    """A MoveIt robot state lists every joint: the chain's, mimic and fixed joints are passed over."""
    state = {
        **TUCK_LEFT,
        **OPEN,
        "r_gripper_r_finger_joint": 0.5,  # a mimic of r_gripper_l_finger_joint
        "r_shoulder_pan_joint": 0.3,  # on the chain
        "r_gripper_palm_joint": 0.0,  # fixed
        "torso_lift_joint": 0.2,  # on the chain too (it carries the arm)
    }
    scene = basepose.Scene()
    scene.robot_state = state
    scene.to_file(tmp_path / "state.yaml")
    read = basepose.Scene.from_file(tmp_path / "state.yaml")
    assert read.robot_state == state
    from_scene = load_pr2(pr2_files, joint_positions=read)
    assert shape_poses(from_scene) == shape_poses(load_pr2(pr2_files, joint_positions={**TUCK_LEFT, **OPEN}))
    # Given as a dict, the chain's joint is refused: its position is part of q.
    with pytest.raises(basepose.InputError, match='joint "r_shoulder_pan_joint" .* on the chain'):
        load_pr2(pr2_files, joint_positions={**TUCK_LEFT, "r_shoulder_pan_joint": 0.3})
    with pytest.raises(basepose.InputError, match='no joint named "elbow"'):
        bad = basepose.Scene()
        bad.robot_state = {"elbow": 0.0}
        load_pr2(pr2_files, joint_positions=[bad, OPEN])


def gripper_warnings(record: list[warnings.WarningMessage]) -> list[str]:
    return [str(w.message) for w in record if "gripper at the tip is closed" in str(w.message)]


def test_a_closed_gripper_at_the_tip_is_warned_of_once(pr2_files: tuple[Path, Path, list[Path]]) -> None:
    urdf, _, packages = pr2_files
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        robot = basepose.Robot.from_urdf(urdf, "r_gripper_tool_frame", package_dirs=packages)
    (warning,) = gripper_warnings(record)
    assert (
        "r_gripper_l_finger_joint" in warning
        and "joint_positions" in warning
        and '"open" group_state' in warning
    )
    assert "r_gripper_joint" not in warning  # it moves no collision geometry
    assert "r_gripper_r_finger_joint" not in warning  # a mimic, which follows
    assert warning in robot.warnings
    # Given (closed or open), or far from the tip, the fingers are not warned of.
    for tip, positions in [
        ("r_gripper_tool_frame", {"r_gripper_l_finger_joint": 0.0}),
        ("r_gripper_tool_frame", OPEN),
        ("r_wrist_flex_link", None),  # the gripper is beyond the wrist's roll and more
    ]:
        with warnings.catch_warnings(record=True) as record:
            warnings.simplefilter("always")
            basepose.Robot.from_urdf(urdf, tip, package_dirs=packages, joint_positions=positions)
        assert gripper_warnings(record) == [], tip
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        basepose.Robot.from_urdf(urdf, "r_wrist_roll_link", package_dirs=packages)
    assert len(gripper_warnings(record)) == 1  # the wrist's last link holds the gripper


def test_the_command_line_takes_joint_positions(
    pr2_files: tuple[Path, Path, list[Path]], capsys: pytest.CaptureFixture[str]
) -> None:
    from basepose import cli

    urdf, srdf, packages = pr2_files
    solve = [
        "solve",
        "--urdf",
        str(urdf),
        "--tip",
        "r_gripper_tool_frame",
        "--target",
        "1.0",
        "0",
        "0.8",
        "0",
        "0",
        "0",
        "1",
    ]
    solve += ["--package-dir", str(packages[0]), "--srdf", str(srdf), "--json"]
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "the SRDF disables", basepose.BaseposeWarning)
        assert cli.main(
            [*solve, "--joint-position", "tuck_left_arm", "--joint-position", "r_gripper_l_finger_joint=0.5"]
        ) in (0, 1)
        capsys.readouterr()
        assert cli.main([*solve, "--joint-position", "r_gripper_l_finger_joint=wide"]) == 2
        assert "'wide' is not a number" in capsys.readouterr().err
        assert cli.main([*solve, "--joint-position", "opne"]) == 2
        assert "left_arm/tuck_left_arm" in capsys.readouterr().err
