"""``basepose.Scene``: adding obstacles, inspecting them, files, pickling, the floor costmap (alone
and combined with a map_server map), and bad input named by obstacle or file."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest
from helpers import documented_scene_file, write_shelf_mesh

import basepose

CUBE_OBJ = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\n"


def at(x: float, y: float, z: float, yaw: float = 0.0) -> np.ndarray:
    pose = np.eye(4)
    pose[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
    pose[:3, 3] = [x, y, z]
    return pose


@pytest.fixture
def cube(tmp_path: Path) -> Path:
    path = tmp_path / "cube.obj"
    path.write_text(CUBE_OBJ)
    return path


@pytest.fixture
def scene(cube: Path) -> basepose.Scene:
    scene = basepose.Scene()
    scene.add_box("table", (1.2, 0.8, 0.05), at(2.0, 0.0, 0.725))
    scene.add_cylinder("bin", 0.2, 0.5, at(0.0, 1.5, 0.25))
    scene.add_sphere("lamp", 0.15, at(-1.0, -1.0, 1.8))
    scene.add_capsule("post", 0.05, 1.0, at(-1.5, 1.0, 0.55))
    scene.add_mesh("crate", cube, at(1.0, -1.5, 0.0, 0.3), scale=(0.4, 0.5, 0.6))
    return scene


def test_obstacles_can_be_inspected(scene: basepose.Scene) -> None:
    assert len(scene) == 5 and list(scene) == scene.names == ["table", "bin", "lamp", "post", "crate"]
    assert "table" in scene and "chair" not in scene
    (table,) = scene["table"]
    assert table.name == "table" and table.kind == "box" and table.dimensions == [1.2, 0.8, 0.05]
    np.testing.assert_array_equal(table.pose, at(2.0, 0.0, 0.725))
    (crate,) = scene["crate"]
    assert crate.kind == "mesh" and crate.dimensions == []
    assert crate.vertices is not None and crate.vertices.max(axis=0) == pytest.approx([0.4, 0.5, 0.6])
    assert crate.mesh_path is not None and crate.mesh_path.endswith("cube.obj")
    assert [s.kind for s in scene.shapes()] == ["box", "cylinder", "sphere", "capsule", "mesh"]
    with pytest.raises(KeyError):
        scene["chair"]
    assert scene.remove("lamp") and not scene.remove("lamp") and "lamp" not in scene
    assert scene.frame_id == "map" and basepose.Scene("odom").frame_id == "odom"


def test_files_and_pickles_round_trip(scene: basepose.Scene, tmp_path: Path) -> None:
    path = tmp_path / "scene.yaml"
    scene.to_file(path, format="basepose")  # the capsule has no MoveIt shape
    with pytest.raises(basepose.InputError, match='obstacle "post" has a capsule'):
        scene.to_file(tmp_path / "moveit.yaml")
    for back in (
        basepose.Scene.from_file(path),
        pickle.loads(pickle.dumps(scene)),
        basepose.Scene.from_yaml(scene.to_yaml()),
    ):
        assert back.names == scene.names
        for mine, theirs in zip(scene.shapes(), back.shapes(), strict=True):
            assert (mine.kind, mine.dimensions) == (theirs.kind, theirs.dimensions)
            np.testing.assert_allclose(mine.pose, theirs.pose, atol=1e-12)
    text = "objects:\n  - id: shelf\n    meshes: [{resource: package://world/meshes/cube.obj}]\n    mesh_poses: [{position: [0, 0, 0], orientation: [0, 0, 0, 1]}]\n"
    (tmp_path / "world" / "meshes").mkdir(parents=True)
    (tmp_path / "world" / "meshes" / "cube.obj").write_text(CUBE_OBJ)
    assert basepose.Scene.from_yaml(text, package_dirs=[tmp_path]).names == ["shelf"]
    with pytest.raises(basepose.FileReadError, match="package://world/meshes/cube.obj"):
        basepose.Scene.from_yaml(text, package_dirs=[tmp_path / "elsewhere"])
    relative = "objects:\n  - id: box\n    meshes: [{resource: cube.obj}]\n    mesh_poses: [{position: [0, 0, 0], orientation: [0, 0, 0, 1]}]\n"
    (tmp_path / "cube.obj").write_text(CUBE_OBJ)
    assert basepose.Scene.from_yaml(relative, base_dir=tmp_path).names == ["box"]
    with pytest.raises(basepose.InputError, match="malformed scene"):
        basepose.Scene.from_yaml("objects: [{id: x, primitives: [{type: torus, dimensions: [1, 1]}]}]")


def test_the_costmap_is_the_floor_footprint_and_combines_with_a_map(scene: basepose.Scene) -> None:
    costmap = scene.to_costmap(0.05)
    assert not costmap.is_free(2.0, 0.0) and costmap.is_free(0.8, 0.5)
    below_table = scene.to_costmap(0.05, z_range=(0.0, 0.5))
    assert below_table.is_free(2.0, 0.0), "the table top is above 0.5 m"
    assert not below_table.is_free(0.0, 1.5), "the bin stands on the floor"
    fixed = scene.to_costmap(0.1, extent=(-3.0, 3.0, -3.0, 3.0))
    assert fixed.extent == pytest.approx((-3.0, 3.0, -3.0, 3.0))
    grid = np.zeros((60, 60), dtype=np.int8)
    grid[0, :] = 100
    room = basepose.Costmap.from_array(grid, 0.1, origin=(-3.0, -3.0))
    both = scene.to_costmap(0.1, costmap=room)
    assert not both.is_free(2.0, 0.0) and not both.is_free(0.0, -2.95) and both.is_free(0.8, 0.5)
    assert (both.width, both.height, both.resolution) == (60, 60, 0.1)
    with pytest.raises(basepose.InputError, match="z_range"):
        scene.to_costmap(0.05, z_range=(1.0, 0.0))
    with pytest.raises(basepose.CostmapError, match="resolution"):
        scene.to_costmap(0.0)
    with pytest.raises(basepose.InputError, match="no obstacles"):
        basepose.Scene().to_costmap(0.1)


def test_bad_obstacles_are_named(scene: basepose.Scene, tmp_path: Path) -> None:
    nan = at(0.0, 0.0, 0.0)
    nan[0, 3] = np.nan
    sheared = at(0.0, 0.0, 0.0)
    sheared[0, 1] = 0.5
    cases = [
        (lambda: scene.add_box("table", (1, 1, 1), at(0, 0, 0)), basepose.InputError, 'named "table"'),
        (
            lambda: scene.add_box("a", (1, 0, 1), at(0, 0, 0)),
            basepose.InputError,
            'obstacle "a": box size y is 0',
        ),
        (lambda: scene.add_box("b", (1, 1, -1), at(0, 0, 0)), basepose.InputError, 'obstacle "b"'),
        (lambda: scene.add_sphere("c", float("nan"), at(0, 0, 0)), basepose.InputError, 'obstacle "c"'),
        (lambda: scene.add_cylinder("d", 0.1, -1.0, at(0, 0, 0)), basepose.InputError, "cylinder length"),
        (
            lambda: scene.add_box("e", (1, 1, 1), nan),
            basepose.InputError,
            r'obstacle "e" is not a valid pose: \[0, 3\] is NaN',
        ),
        (
            lambda: scene.add_box("f", (1, 1, 1), sheared),
            basepose.InputError,
            'obstacle "f" is not a valid pose',
        ),
        (lambda: scene.add_box("g", (1, 1, 1), np.eye(3)), basepose.InputError, r"\(4, 4\)"),
        (lambda: scene.add_box("h", (1, 1), at(0, 0, 0)), basepose.InputError, "size"),
        (
            lambda: scene.add_mesh("i", tmp_path / "none.stl", at(0, 0, 0)),
            basepose.FileReadError,
            'obstacle "i"',
        ),
    ]
    flat = tmp_path / "flat.obj"
    flat.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    cases.append(
        (lambda: scene.add_mesh("j", flat, at(0, 0, 0)), basepose.InputError, r'obstacle "j".*degenerate')
    )
    broken = tmp_path / "broken.stl"
    broken.write_bytes(b"\0" * 90)
    cases.append(
        (lambda: scene.add_mesh("k", broken, at(0, 0, 0)), basepose.InputError, r'obstacle "k".*broken.stl')
    )
    for call, error, match in cases:
        with pytest.raises(error, match=match):
            call()
    assert scene.names == ["table", "bin", "lamp", "post", "crate"], "nothing was added"


def test_a_query_keeps_the_scene_it_was_given(scene: basepose.Scene) -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame")
    q = robot.mid_configuration()
    q[:2] = [1.2, 0.0]
    before = [(c.a, c.b) for c in robot.collisions(q, scene, margin=0.2)]
    assert any(b == "table" for _, b in before)
    copy = pickle.loads(pickle.dumps(scene))
    copy.remove("table")
    assert [(c.a, c.b) for c in robot.collisions(q, scene, margin=0.2)] == before
    assert not any(b == "table" for _, b in [(c.a, c.b) for c in robot.collisions(q, copy, margin=0.2)])


def test_the_documented_scene_file_is_a_valid_scene_file(tmp_path: Path) -> None:
    """The example that ``help(basepose.Scene.from_file)`` shows loads, and means what its
    comments say: the object's pose times each part's, MoveIt's cylinder order."""
    text = documented_scene_file()
    write_shelf_mesh(tmp_path)
    scene = basepose.Scene.from_yaml(text, package_dirs=[tmp_path])
    assert scene.frame_id == "map" and scene.names == ["table", "shelf"]
    top, leg = scene["table"]
    assert top.kind == "box" and top.dimensions == pytest.approx([1.2, 0.8, 0.05])
    np.testing.assert_allclose(top.pose[:3, 3], [2.0, 0.5, 0.725])
    assert leg.kind == "cylinder" and leg.dimensions == pytest.approx([0.03, 0.7])  # radius, length
    np.testing.assert_allclose(leg.pose[:3, 3], [2.55, 0.85, 0.35])
    (shelf,) = scene["shelf"]
    assert shelf.kind == "mesh" and shelf.mesh_path == str(tmp_path / "my_world" / "meshes" / "shelf.stl")
    np.testing.assert_allclose(shelf.pose[:3, 3], [0.0, 1.0, 0.0])
    path = tmp_path / "example.yaml"
    path.write_text(text)
    assert basepose.Scene.from_file(path, package_dirs=[tmp_path]).to_yaml() == scene.to_yaml()
