"""Hostile input to the collision model and the scene: each case was once accepted and gave a
wrong answer, an unreadable file or a misleading error; now it is refused naming the bad value."""

from __future__ import annotations

import pickle
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from helpers import translation

import basepose


@pytest.fixture(scope="module")
def pr2() -> basepose.Robot:
    return basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame")


def box_yaml(object_position: float, part_position: float) -> str:
    return (
        f"objects: [{{id: far, pose: {{position: [{object_position}, 0, 0]}}, "
        "primitives: [{type: box, dimensions: [1, 1, 1]}], "
        f"primitive_poses: [{{position: [{part_position}, 0, 0]}}]}}]"
    )


def test_obstacles_beyond_a_million_metres_are_refused_naming_the_position() -> None:
    scene = basepose.Scene()
    with pytest.raises(
        basepose.InputError, match=r'obstacle "far": the distance of its position \[1e300, 0, 0\]'
    ):
        scene.add_box("far", (1, 1, 1), translation(1e300, 0, 0))
    with pytest.raises(basepose.InputError, match=r'obstacle "ball".*at most 1e6 m'):
        scene.add_sphere("ball", 0.1, translation(0, 2e6, 0))
    scene.add_box("edge", (1, 1, 1), translation(1e6, 0, 0))
    assert scene.names == ["edge"]
    # Two finite poses whose product is infinite: the part's pose is checked, not only its factors.
    with pytest.raises(basepose.InputError, match=r"primitive_poses\[0\].*NaN or infinity"):
        basepose.Scene.from_yaml(box_yaml(1.7e308, 1.7e308))
    with pytest.raises(basepose.InputError, match=r"primitive_poses\[0\].*\[2e6, 0, 0\]"):
        basepose.Scene.from_yaml(box_yaml(1e6, 1e6))
    scene = basepose.Scene.from_yaml(box_yaml(0.5e6, 0.5e6))
    assert pickle.loads(pickle.dumps(scene)).shapes()[0].pose[0, 3] == 1e6


def test_collision_queries_refuse_a_base_too_far_for_their_precision(pr2: basepose.Robot) -> None:
    q = pr2.mid_configuration()
    near = {(c.a, c.b) for c in pr2.collisions(q, margin=0.01)}
    q[0] = 1e6
    assert {(c.a, c.b) for c in pr2.collisions(q, margin=0.01)} == near  # the same robot, moved
    q[0] = 1e20  # the link positions' differences lose all precision here
    for query in (
        lambda: pr2.collisions(q, margin=0.01),
        lambda: pr2.in_collision(q),
        lambda: pr2.min_distance(q),
    ):
        with pytest.raises(
            basepose.InputError, match=r"q\[0\] \(base_x\) is 1e20, but must be within \+-1e6 m"
        ):
            query()
    q[0] = 0.0
    q[3] = 1e20  # torso_lift_joint, prismatic
    with pytest.raises(basepose.InputError, match=r"q\[3\] \(torso_lift_joint\)"):
        pr2.min_distance(q)
    q[3] = 0.1
    q[5] = 1e20  # a revolute angle stays exact: any angle is a valid one
    assert pr2.min_distance(q) is not None


def two_links(geometry: str, origin: str = "") -> str:
    return f"""<robot name="t">
  <link name="root"><collision><origin {origin}/><geometry>{geometry}</geometry></collision></link>
  <link name="mid"/>
  <link name="tip"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="root"/><child link="mid"/><origin xyz="0 0 1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="k" type="revolute"><parent link="mid"/><child link="tip"/><origin xyz="0.5 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""


def test_collision_elements_beyond_a_million_metres_are_refused_naming_the_bound() -> None:
    """An origin at 1e300 m made min_distance say that no pair was checked; a box of 1e7 m was
    refused as if 1e7 were not "finite and >= 0"."""
    sphere = '<sphere radius="0.1"/>'
    robot = basepose.Robot.from_urdf(two_links(sphere, 'xyz="1e6 0 0"'), "tip")
    contact = robot.min_distance(np.zeros(robot.dof))
    assert contact is not None and contact.distance == pytest.approx(1e6 - 0.15 - 0.5, rel=1e-9)
    with pytest.raises(
        basepose.UrdfError,
        match=r'link "root" has a collision origin of 1e300, but it must be finite and within 1e6 m',
    ):
        basepose.Robot.from_urdf(two_links(sphere, 'xyz="0 1e300 0"'), "tip")
    with pytest.raises(
        basepose.UrdfError,
        match=r'link "root" has a collision box size of 1e7, but it must be finite, >= 0 and at most 1e6 m',
    ):
        basepose.Robot.from_urdf(two_links('<box size="1e7 1 1"/>'), "tip")
    with pytest.raises(basepose.UrdfError, match=r"collision origin of NaN, but it must be finite"):
        basepose.Robot.from_urdf(two_links(sphere, 'rpy="nan 0 0"'), "tip")


def test_names_stay_indexed_through_many_adds_and_removes() -> None:
    """Obstacles are indexed by name and changed in place: after 20,000 adds and some removes,
    every name still finds its own obstacle and a taken name is refused."""
    scene = basepose.Scene()
    pose = np.eye(4)
    for i in range(20_000):
        pose[0, 3] = i * 0.01
        scene.add_sphere(f"s{i}", 0.1, pose)
    assert len(scene) == 20_000
    for name in ("s0", "s7", "s19999"):
        assert scene.remove(name)
    assert not scene.remove("s7") and "s7" not in scene and "s8" in scene
    assert scene["s8"][0].pose[0, 3] == pytest.approx(0.08)
    assert scene["s19998"][0].pose[0, 3] == pytest.approx(199.98)
    with pytest.raises(basepose.InputError, match='named "s8"'):
        scene.add_box("s8", (1, 1, 1), np.eye(4))
    scene.add_box("s7", (1, 1, 1), np.eye(4))
    assert scene.names[-1] == "s7" and scene["s7"][0].kind == "box"
    assert len(scene) == 19_998


def test_ctrl_c_stops_sampling_ten_million_configurations_promptly() -> None:
    """The sampling ignored Ctrl-C: 10^7 samples of the PR2 ran their 70 s to the end."""
    code = textwrap.dedent(
        """
        import os, signal, threading, time
        import basepose
        robot = basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame")
        threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
        start = time.perf_counter()
        try:
            robot.sample_collision_pairs(10_000_000)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted after", round(time.perf_counter() - start, 1), "s")
        """
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("interrupted after"), result.stdout
    assert float(result.stdout.split()[-2]) < 20.0, result.stdout


def test_a_scene_that_cannot_be_written_says_so(tmp_path: Path) -> None:
    """The message said "cannot read" the file that to_file was writing."""
    scene = basepose.Scene()
    scene.add_box("b", (1, 1, 1), np.eye(4))
    with pytest.raises(basepose.FileWriteError, match=f"^cannot write {tmp_path}: "):
        scene.to_file(tmp_path)
    with pytest.raises(basepose.FileWriteError, match="^cannot write .*missing/scene.yaml: "):
        scene.to_file(tmp_path / "missing" / "scene.yaml")


def test_mimic_joints_in_a_cycle_are_refused_not_placed_by_pass_count() -> None:
    """Two off-chain joints mimicking each other were placed wherever the passes stopped (85 and
    170 m)."""
    slider = """<link name="{link}"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
      <joint name="{joint}" type="prismatic"><parent link="root"/><child link="{link}"/>
        <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>{mimic}</joint>"""
    cycle = slider.format(link="a", joint="ja", mimic='<mimic joint="jb" multiplier="2" offset="1"/>')
    cycle += slider.format(link="b", joint="jb", mimic='<mimic joint="ja" multiplier="2"/>')
    urdf = two_links('<sphere radius="0.1"/>').replace("</robot>", cycle + "</robot>")
    with pytest.raises(
        basepose.UrdfError, match=r'joint "j[ab]" mimics "j[ab]": the mimic joints form a cycle'
    ):
        basepose.Robot.from_urdf(urdf, "tip")
    # A cycle whose positions agree (each the other's) is a consistent placement.
    agreeing = slider.format(link="a", joint="ja", mimic='<mimic joint="jb"/>')
    agreeing += slider.format(link="b", joint="jb", mimic='<mimic joint="ja"/>')
    robot = basepose.Robot.from_urdf(
        two_links('<sphere radius="0.1"/>').replace("</robot>", agreeing + "</robot>"), "tip"
    )
    assert [s.pose[0, 3] for s in robot.collision_shapes(np.zeros(robot.dof))[-2:]] == [0.0, 0.0]


def test_costmaps_too_fine_for_their_extent_are_costmap_errors_with_short_numbers() -> None:
    """A resolution of 5e-324 m was blamed on an extent of [-inf, ..] the caller never gave; the
    cell count was an InputError printed with 300 digits (the docs promise a CostmapError); and
    with ``costmap=`` a NaN resolution passed unnoticed."""
    scene = basepose.Scene()
    scene.add_box("b", (1, 1, 1), translation(2, 0, 0.5))
    with pytest.raises(
        basepose.CostmapError,
        match=r"resolution 4.94066e-324 m over \[-0.5, 4.5, -2.5, 2.5\] would have inf x inf cells",
    ):
        scene.to_costmap(5e-324)
    with pytest.raises(
        basepose.CostmapError, match=r"would have 5e300 x 5e300 cells, more than the 16777216"
    ) as info:
        scene.to_costmap(1e-300)
    assert len(str(info.value)) < 200, str(info.value)
    with pytest.raises(basepose.CostmapError, match=r"would have 4e301 x 40 cells"):
        scene.to_costmap(0.05, extent=(-1e300, 1e300, -1, 1))
    room = basepose.Costmap.from_array(np.zeros((10, 10), dtype=bool), 0.1)
    for resolution in (float("nan"), 0.0, -1.0):
        with pytest.raises(basepose.CostmapError, match="resolution"):
            scene.to_costmap(resolution, costmap=room)
    assert scene.to_costmap(0.05, costmap=room).resolution == 0.1  # the map's own grid


def test_a_mesh_path_that_is_a_folder_or_device_says_what_it_is(tmp_path: Path) -> None:
    """A mesh resource naming a folder or /dev/zero was reported as "not found"."""
    for resource, kind in ((str(tmp_path), "a directory"), ("/dev/zero", "a device")):
        text = f"objects: [{{id: a, meshes: [{{resource: {resource}}}], mesh_poses: [{{}}]}}]"
        with pytest.raises(
            basepose.FileReadError, match=f'obstacle "a": cannot read {resource}: it is {kind}'
        ):
            basepose.Scene.from_yaml(text)
    urdf = two_links(f'<mesh filename="file://{tmp_path}"/>')
    with pytest.raises(
        basepose.FileReadError, match=f'link "root".*cannot read {tmp_path}: it is a directory'
    ):
        basepose.Robot.from_urdf(urdf, "tip")
    with pytest.raises(basepose.FileReadError, match="not found; tried"):
        basepose.Robot.from_urdf(two_links(f'<mesh filename="{tmp_path}/none.stl"/>'), "tip")


def test_membership_of_anything_but_a_name_is_false() -> None:
    """``5 in scene`` raised TypeError, though the stub takes any object."""
    scene = basepose.Scene()
    scene.add_box("a", (1, 1, 1), np.eye(4))
    assert "a" in scene and "b" not in scene
    assert 5 not in scene and None not in scene and b"a" not in scene


def test_a_huge_quaternion_in_a_scene_file_is_named_shortly() -> None:
    text = (
        "objects: [{id: a, primitives: [{type: box, dimensions: [1, 1, 1]}], "
        "primitive_poses: [{orientation: [1e300, 1e300, 0, 0]}]}]"
    )
    with pytest.raises(
        basepose.InputError, match=r"orientation: \[1e300, 1e300, 0, 0\] has norm inf, but"
    ) as info:
        basepose.Scene.from_yaml(text)
    assert len(str(info.value)) < 200, str(info.value)


def test_a_malformed_srdf_file_is_named_by_its_path(tmp_path: Path) -> None:
    srdf = tmp_path / "broken.srdf"
    srdf.write_text('<robot name="pr2"><disable_collisions link1="torso_lift_link"/></robot>')
    with pytest.raises(basepose.UrdfError, match=rf"malformed SRDF \({srdf}\).*has no link2"):
        basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame", srdf=srdf)


def test_another_robots_srdf_is_refused_in_one_line(tmp_path: Path) -> None:
    """An SRDF none of whose links the URDF has is another robot's: refused, not a warning of
    thousands of characters."""
    amigo = basepose.shipped_srdf("amigo")
    with pytest.raises(
        basepose.UrdfError, match=r"none naming a link of robot .*another robot's SRDF"
    ) as caught:
        basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame", srdf=amigo)
    message = str(caught.value)
    assert str(amigo) in message and len(message) < 400 and "\n" not in message


def test_the_warning_of_srdf_pairs_naming_missing_links_is_one_short_line(
    robots_dir: Path, published
) -> None:  # type: ignore[no-untyped-def]
    with pytest.warns(basepose.BaseposeWarning) as caught:
        published("pr2.urdf", "l_gripper_tool_frame", srdf=robots_dir / "srdf" / "pr2.srdf")
    (message,) = [str(w.message) for w in caught if "the SRDF disables" in str(w.message)]
    assert "naming 4 link(s) the URDF does not have" in message and "head_mount_link" in message
    assert len(message) < 300 and "\n" not in message, message
