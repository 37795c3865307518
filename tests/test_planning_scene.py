"""Scene files as MoveIt users have them: a ``moveit_msgs/PlanningScene`` YAML (objects in frames
placed through ``fixed_frame_transforms`` or ``frames=``), cones and inline meshes, and the frame
a solve with a costmap needs."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import translation

import basepose

#: A planning scene as ``ros2 topic echo --once /monitored_planning_scene`` prints it: a table in
#: the planning frame, a cone and an inline tetrahedron in base_link, which a fixed transform
#: places 1 m ahead of odom_combined and turned by 90 degrees about z.
PLANNING_SCENE = """
name: kitchen
robot_state:
  joint_state: {name: [torso_lift_joint], position: [0.1]}
  is_diff: false
robot_model_name: pr2
fixed_frame_transforms:
  - header: {frame_id: odom_combined, stamp: {sec: 0, nanosec: 0}}
    child_frame_id: base_link
    transform:
      translation: {x: 1.0, y: 0.0, z: 0.0}
      rotation: {x: 0.0, y: 0.0, z: 0.7071067811865476, w: 0.7071067811865476}
allowed_collision_matrix: {entry_names: [], entry_values: [], default_entry_names: [], default_entry_values: []}
link_padding: []
link_scale: []
object_colors: []
world:
  collision_objects:
    - header: {frame_id: odom_combined}
      id: table
      pose: {position: {x: 2.0, y: 0.0, z: 0.0}, orientation: {x: 0, y: 0, z: 0, w: 1}}
      type: {key: '', db: ''}
      primitives:
        - {type: 1, dimensions: [0.8, 1.2, 0.04]}
      primitive_poses:
        - {position: {x: 0.0, y: 0.0, z: 0.72}, orientation: {x: 0, y: 0, z: 0, w: 1}}
      meshes: []
      mesh_poses: []
      planes: []
      plane_poses: []
      subframe_names: []
      subframe_poses: []
      operation: 0
    - header: {frame_id: base_link}
      id: funnel
      primitives:
        - {type: 4, dimensions: [0.3, 0.1]}
      primitive_poses:
        - {position: {x: 0.5, y: 0.0, z: 0.5}, orientation: {x: 0, y: 0, z: 0, w: 1}}
    - header: {frame_id: base_link}
      id: wedge
      meshes:
        - vertices: [{x: 0, y: 0, z: 0}, {x: 0.2, y: 0, z: 0}, {x: 0, y: 0.2, z: 0}, {x: 0, y: 0, z: 0.2}]
          triangles:
            - {vertex_indices: [0, 1, 2]}
            - {vertex_indices: [0, 1, 3]}
            - {vertex_indices: [0, 2, 3]}
            - {vertex_indices: [1, 2, 3]}
      mesh_poses:
        - {position: {x: 0.0, y: 0.5, z: 0.0}, orientation: {x: 0, y: 0, z: 0, w: 1}}
  octomap: {header: {frame_id: odom_combined}, origin: {}, octomap: {binary: true, id: '', resolution: 0.0, data: []}}
is_diff: true
"""

#: base_link in odom_combined (the file's fixed transform).
BASE_LINK = translation(1.0, 0.0, 0.0) @ np.array(
    [[0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)


def test_a_planning_scene_is_read_with_its_objects_placed_in_their_frames() -> None:
    odom = translation(0.5, -0.25, 0.0)  # odom_combined in the map frame
    scene = basepose.Scene.from_yaml(PLANNING_SCENE, frames={"odom_combined": odom})
    assert scene.frame_id == "map" and scene.names == ["table", "funnel", "wedge"]
    (table,) = scene["table"]
    assert table.kind == "box" and table.dimensions == [0.8, 1.2, 0.04]
    np.testing.assert_allclose(table.pose, odom @ translation(2.0, 0.0, 0.72), atol=1e-12)
    (funnel,) = scene["funnel"]
    np.testing.assert_allclose(funnel.pose, odom @ BASE_LINK @ translation(0.5, 0.0, 0.5), atol=1e-12)
    (wedge,) = scene["wedge"]
    assert wedge.kind == "mesh" and len(wedge.vertices) == 4
    np.testing.assert_allclose(wedge.pose, odom @ BASE_LINK @ translation(0.0, 0.5, 0.0), atol=1e-12)


def test_a_cone_is_held_by_its_hull_never_less() -> None:
    scene = basepose.Scene.from_yaml(PLANNING_SCENE, frames={"odom_combined": np.eye(4)})
    (funnel,) = scene["funnel"]
    assert funnel.kind == "mesh"
    vertices = funnel.vertices
    # The tip at +height/2, the base at -height/2 (shape_msgs: the box centred, the tip up).
    assert vertices[:, 2].max() == pytest.approx(0.15) and vertices[:, 2].min() == pytest.approx(-0.15)
    # Every point of the base circle lies inside the polygon around it.
    radii = np.hypot(vertices[:, 0], vertices[:, 1])
    base = vertices[np.isclose(vertices[:, 2], -0.15)]
    assert len(base) == 32 and (radii[np.isclose(vertices[:, 2], -0.15)] >= 0.1).all()
    angles = np.arctan2(base[:, 1], base[:, 0])
    assert np.cos(np.pi / 32) * np.hypot(base[:, 0], base[:, 1]).min() == pytest.approx(0.1)
    assert np.ptp(angles) > 6.0


def test_a_planning_scene_round_trips_with_its_cone_and_inline_mesh(tmp_path) -> None:  # type: ignore[no-untyped-def]
    scene = basepose.Scene.from_yaml(PLANNING_SCENE, frames={"odom_combined": np.eye(4)})
    text = scene.to_yaml()
    assert "type: cone" in text and "vertices:" in text
    back = basepose.Scene.from_yaml(text)
    for name in scene.names:
        for a, b in zip(scene[name], back[name], strict=True):
            assert (a.kind, a.dimensions) == (b.kind, b.dimensions)
            assert a.pose.tobytes() == b.pose.tobytes()
            if a.vertices is not None:
                assert a.vertices.tobytes() == b.vertices.tobytes()


def test_an_object_in_an_unknown_frame_is_refused_naming_it() -> None:
    with pytest.raises(
        basepose.InputError, match=r'"odom_combined" is not a frame whose pose is known.*frames='
    ):
        basepose.Scene.from_yaml(PLANNING_SCENE)
    only_base = PLANNING_SCENE.replace(
        "frame_id: odom_combined}\n      id: table", "frame_id: gripper}\n      id: table"
    )
    with pytest.raises(basepose.InputError, match=r'"gripper" is not a frame'):
        basepose.Scene.from_yaml(only_base, frames={"odom_combined": np.eye(4)})
    # A frame given directly needs no transform.
    direct = basepose.Scene.from_yaml(
        only_base, frames={"odom_combined": np.eye(4), "gripper": translation(0, 0, 1)}
    )
    np.testing.assert_allclose(direct["table"][0].pose, translation(2.0, 0.0, 1.72), atol=1e-12)
    with pytest.raises(basepose.InputError, match="frames"):
        basepose.Scene.from_yaml(PLANNING_SCENE, frames=[("odom_combined", np.eye(4))])  # type: ignore[arg-type]
    with pytest.raises(basepose.InputError, match=r'frames\["odom_combined"\]'):
        basepose.Scene.from_yaml(PLANNING_SCENE, frames={"odom_combined": np.zeros((4, 4))})


def test_a_solve_on_a_costmap_refuses_a_scene_in_another_frame() -> None:
    robot = basepose.Robot.from_urdf(
        basepose.shipped_urdf("pr2"), "l_gripper_tool_frame", srdf=basepose.shipped_srdf("pr2")
    )
    costmap = basepose.Costmap.from_array(
        np.zeros((100, 100), dtype=bool), 0.05, origin=(-2.5, -2.5)
    ).inflate(robot, 0.05)
    odom = basepose.Scene.from_yaml(
        "frame_id: odom\nobjects: [{id: box, primitives: [{type: box, dimensions: [0.2, 0.2, 0.2]}], primitive_poses: [{position: [2, 0, 0.1]}]}]"
    )
    assert odom.frame_id == "odom"
    target = robot.fk(robot.mid_configuration())
    with pytest.raises(basepose.InputError, match=r'scene is in frame "odom".*"map"'):
        basepose.solve(robot, target, costmap=costmap, scene=odom)
    placed = basepose.Scene.from_yaml(odom.to_yaml(), frames={"odom": np.eye(4)})
    assert placed.frame_id == "map"
    assert basepose.solve(robot, target, costmap=costmap, scene=placed).collision_queries > 0
