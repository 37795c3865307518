"""The robot's collision model from Python: loading options and their errors, the queries and
their consistency, the gradient, the shapes for a viewer, the sampled matrix, the base footprint
from the real meshes, and pickling with every option."""

from __future__ import annotations

import pickle
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from helpers import translation

import basepose

# A base, an arm of two links on the chain, and a head off it (limits [0.2, 1]).
ARM = """<robot name="arm">
  <link name="base"><collision><origin xyz="0 0 0.1"/><geometry><box size="0.6 0.4 0.2"/></geometry></collision></link>
  <link name="upper"><collision><origin xyz="0 0 0.2"/><geometry><capsule radius="0.04" length="0.3"/></geometry></collision></link>
  <link name="fore">
    <collision><origin xyz="0.15 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
  <link name="tip"><collision><geometry><sphere radius="0.03"/></geometry></collision></link>
  <link name="head"><collision><origin xyz="0.2 0 0"/><geometry><sphere radius="0.08"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="fore"/><child link="tip"/><origin xyz="0.35 0 0"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.2" effort="1" velocity="1"/></joint>
  <joint name="pan" type="revolute"><parent link="base"/><child link="head"/><origin xyz="0 0 1.5"/>
    <axis xyz="0 0 1"/><limit lower="0.2" upper="1" effort="1" velocity="1"/></joint>
</robot>"""


@pytest.fixture(scope="module")
def arm() -> basepose.Robot:
    return basepose.Robot.from_urdf(ARM, "tip")


@pytest.fixture(scope="module")
def pr2(published, robots_dir: Path) -> basepose.Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", basepose.BaseposeWarning)
        return published("pr2.urdf", "l_gripper_tool_frame", srdf=robots_dir / "srdf" / "pr2.srdf")


@pytest.fixture(scope="module")
def room() -> basepose.Scene:
    scene = basepose.Scene()
    scene.add_box("wall", (0.1, 4.0, 2.0), translation(1.0, 0.0, 1.0))
    scene.add_sphere("ball", 0.1, translation(0.3, 0.0, 1.1))
    return scene


def test_the_model_holds_every_link_and_the_pair_rules(arm: basepose.Robot) -> None:
    assert arm.has_collision_model
    assert arm.collision_links == ["base", "upper", "fore", "tip", "head"]
    reasons = {(a, b): r for a, b, r in arm.disabled_collision_pairs}
    assert reasons[("base", "upper")] == "adjacent"
    assert reasons[("base", "head")] == "adjacent"
    assert ("base", "fore") in arm.checked_collision_pairs
    assert ("upper", "head") in arm.checked_collision_pairs
    assert len(arm.checked_collision_pairs) + len(reasons) == 5 * 4 // 2
    # The head and the base are both on the base body, but they are adjacent: nothing constant.
    assert arm.constant_collision_pairs == []


def test_queries_agree_with_each_other(arm: basepose.Robot, room: basepose.Scene) -> None:
    rng = np.random.default_rng(3)
    hits = 0
    for _ in range(300):
        q = arm.random_configuration(rng, base_x=(-0.3, 0.3), base_y=(-0.3, 0.3))
        contacts = arm.collisions(q, room, margin=0.05)
        assert all(c.distance <= 0.05 for c in contacts)
        assert len({(c.a, c.b) for c in contacts}) == len(contacts), "one entry per pair"
        touching = [c for c in contacts if c.distance <= 0.0]
        assert arm.in_collision(q, room) == bool(touching)
        assert arm.in_collision(q, room, margin=0.05) == bool(contacts)
        nearest = arm.min_distance(q, room)
        assert nearest is not None
        if contacts:
            assert nearest.distance == pytest.approx(min(c.distance for c in contacts), abs=1e-9)
        for c in contacts:
            np.testing.assert_allclose(c.point_b, c.point_a + c.distance * c.normal, atol=1e-6)
            assert np.linalg.norm(c.normal) == pytest.approx(1.0)
            assert c.obstacle == (c.b in room)
        hits += bool(touching)
    assert hits > 10
    self_only = arm.collisions(arm.mid_configuration())
    assert all(not c.obstacle for c in self_only)


def test_the_gradient_matches_finite_differences(arm: basepose.Robot, room: basepose.Scene) -> None:
    rng = np.random.default_rng(4)
    checked = 0
    for _ in range(100):
        q = arm.random_configuration(rng, base_x=(-0.3, 0.3), base_y=(-0.3, 0.3))
        for contact in arm.collisions(q, room, margin=0.3):
            # Spheres and a box or another sphere: exact witness points, unique when apart.
            if contact.distance < 1e-3 or "upper" in (contact.a, contact.b):
                continue
            gradient = arm.distance_gradient(q, contact)
            assert gradient.shape == (arm.dof,)
            pair = (contact.a, contact.b)

            def distance(qk: np.ndarray, pair: tuple[str, str] = pair) -> float:
                found = [c for c in arm.collisions(qk, room, margin=1.0) if (c.a, c.b) == pair]
                return found[0].distance

            for k in range(arm.dof):
                step = np.zeros(arm.dof)
                step[k] = 1e-6
                central = (distance(q + step) - distance(q - step)) / 2e-6
                assert gradient[k] == pytest.approx(central, abs=1e-5), (contact, k)
                checked += 1
    assert checked > 100
    other = basepose.Robot.from_urdf(ARM, "tip")
    q = arm.mid_configuration()
    with pytest.raises(basepose.InputError, match="another robot"):
        other.distance_gradient(q, arm.min_distance(q, room))


def test_the_collision_shapes_are_posed_at_q(
    arm: basepose.Robot, pr2: basepose.Robot, robots_dir: Path
) -> None:
    q = arm.mid_configuration()
    q[:3] = [1.0, 2.0, np.pi / 2]
    shapes = arm.collision_shapes(q)
    assert [s.name for s in shapes] == ["base", "upper", "fore", "fore", "tip", "head"]
    base = shapes[0]
    assert base.kind == "box" and base.dimensions == [0.6, 0.4, 0.2]
    np.testing.assert_allclose(base.pose[:3, 3], [1.0, 2.0, 0.1], atol=1e-12)
    np.testing.assert_allclose(base.pose[:3, 0], [0.0, 1.0, 0.0], atol=1e-12)
    assert shapes[1].kind == "capsule" and shapes[1].dimensions == [0.04, 0.3]
    assert base.vertices is None and base.triangles is None and base.mesh_path is None
    meshes = [s for s in pr2.collision_shapes(pr2.mid_configuration()) if s.kind == "mesh"]
    urdf = ET.parse(robots_dir / "pr2.urdf").getroot()
    assert len(meshes) == sum(1 for c in urdf.iter("collision") if c.find("geometry/mesh") is not None)
    for mesh in meshes:
        assert mesh.vertices is not None and mesh.triangles is not None and mesh.mesh_path.endswith(".stl")
        assert mesh.vertices.shape[1] == 3 and mesh.triangles.max() < len(mesh.vertices)
    with pytest.raises(basepose.InputError):
        arm.collision_shapes(q[:3])


def test_links_off_the_chain_take_their_joint_positions() -> None:
    def head(robot: basepose.Robot) -> np.ndarray:
        return next(s for s in robot.collision_shapes(robot.mid_configuration()) if s.name == "head").pose[
            :3, 3
        ]

    default = basepose.Robot.from_urdf(ARM, "tip")
    np.testing.assert_allclose(head(default), [0.2 * np.cos(0.2), 0.2 * np.sin(0.2), 1.5], atol=1e-12)
    turned = basepose.Robot.from_urdf(ARM, "tip", joint_positions={"pan": 1.0})
    np.testing.assert_allclose(head(turned), [0.2 * np.cos(1.0), 0.2 * np.sin(1.0), 1.5], atol=1e-12)
    for positions, error, match in [
        ({"pna": 0.5}, basepose.InputError, "nearest joint names: pan"),
        ({"j1": 0.5}, basepose.InputError, "on the chain"),
        ({"pan": 2.0}, basepose.InputError, "outside the joint's limits"),
        ({"pan": float("nan")}, basepose.InputError, "finite"),
        ({"pan": "left"}, basepose.InputError, "must be a number"),
        ({"pan": True}, basepose.InputError, "must be a number"),
        ([("pan", 0.5)], basepose.InputError, "must be a dict"),
    ]:
        with pytest.raises(error, match=match):
            basepose.Robot.from_urdf(ARM, "tip", joint_positions=positions)


def test_a_missing_mesh_is_a_file_read_error_naming_the_link_uri_and_places(tmp_path: Path) -> None:
    urdf = ARM.replace('<sphere radius="0.08"/>', '<mesh filename="package://gone/meshes/head.stl"/>')
    with pytest.raises(basepose.FileReadError) as raised:
        basepose.Robot.from_urdf(urdf, "tip", package_dirs=[tmp_path])
    message = str(raised.value)
    assert 'link "head"' in message and "package://gone/meshes/head.stl" in message
    assert str(tmp_path / "gone" / "meshes" / "head.stl") in message
    (tmp_path / "gone" / "meshes").mkdir(parents=True)
    (tmp_path / "gone" / "meshes" / "head.stl").write_bytes(b"solid nothing\nendsolid nothing\n")
    with pytest.raises(basepose.FileReadError, match=r'link "head".*no facets'):
        basepose.Robot.from_urdf(urdf, "tip", package_dirs=[tmp_path])
    with pytest.raises(basepose.InputError, match="sequence of folders"):
        basepose.Robot.from_urdf(urdf, "tip", package_dirs=tmp_path)
    # Relative paths are taken from the URDF's folder.
    (tmp_path / "robot.urdf").write_text(
        urdf.replace("package://gone/meshes/head.stl", "gone/meshes/head.stl")
    )
    with pytest.raises(basepose.FileReadError, match=str(tmp_path / "gone" / "meshes" / "head.stl")):
        basepose.Robot.from_urdf(tmp_path / "robot.urdf", "tip")


def test_without_collision_elements_the_queries_say_so() -> None:
    bare = """<robot name="bare"><link name="a"/><link name="b"/>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"""
    robot = basepose.Robot.from_urdf(bare, "b")  # no warning: the footprint is asked for on use
    assert not robot.has_collision_model and robot.collision_links == []
    assert robot.warnings == []
    with pytest.raises(basepose.UrdfError, match="no collision shape"):
        robot.base_footprint()
    q = robot.mid_configuration()
    for query in (robot.collisions, robot.in_collision, robot.min_distance, robot.collision_shapes):
        with pytest.raises(basepose.UrdfError, match="no collision model"):
            query(q)
    with pytest.raises(basepose.UrdfError, match="no collision model"):
        robot.sample_collision_pairs(10)
    chain_only = basepose.Robot.from_urdf(ARM, "tip", collision=False)
    assert not chain_only.has_collision_model
    with pytest.raises(basepose.UrdfError, match="no collision model"):
        chain_only.in_collision(chain_only.mid_configuration())


def test_srdf_as_a_path_or_text_and_its_unknown_pairs(tmp_path: Path) -> None:
    srdf = """<robot name="arm"><disable_collisions link1="base" link2="fore" reason="Never"/>
      <disable_collisions link1="head" link2="camera" reason="Never"/></robot>"""
    (tmp_path / "arm.srdf").write_text(srdf)
    for given in (srdf, tmp_path / "arm.srdf", str(tmp_path / "arm.srdf")):
        with pytest.warns(basepose.BaseposeWarning, match="camera"):
            robot = basepose.Robot.from_urdf(ARM, "tip", srdf=given)
        assert ("base", "fore", "srdf") in robot.disabled_collision_pairs
        assert robot.ignored_srdf_pairs == [("head", "camera")]
    with pytest.raises(basepose.UrdfError, match="malformed SRDF"):
        basepose.Robot.from_urdf(ARM, "tip", srdf="<robot><disable_collisions link1='a'/></robot>")
    with pytest.raises(basepose.FileReadError):
        basepose.Robot.from_urdf(ARM, "tip", srdf=tmp_path / "missing.srdf")


def test_more_pairs_can_be_disabled(arm: basepose.Robot) -> None:
    fewer = arm.with_disabled_collisions([("base", "fore"), ["upper", "head"]])
    assert ("base", "fore", "user") in fewer.disabled_collision_pairs
    assert len(fewer.checked_collision_pairs) == len(arm.checked_collision_pairs) - 2
    assert len(arm.checked_collision_pairs) == 5 * 4 // 2 - len(arm.disabled_collision_pairs), "unchanged"
    with pytest.raises(basepose.LinkNotFoundError, match="nearest link names: fore"):
        arm.with_disabled_collisions([("base", "froe")])
    for bad in ("base", [("base",)], [("base", "fore", "tip")], [(1, 2)]):
        with pytest.raises(basepose.InputError, match="pairs"):
            arm.with_disabled_collisions(bad)


def test_the_sampled_matrix(arm: basepose.Robot) -> None:
    sampled = arm.sample_collision_pairs(1000, seed=2)
    assert sampled.samples == 1000 and sampled.tested == len(arm.checked_collision_pairs)
    assert ("fore", "head") in sampled.never and ("tip", "head") in sampled.never
    assert set(sampled.disabled) == set(sampled.always) | set(sampled.never)
    again = arm.sample_collision_pairs(1000, seed=2)
    assert again.never == sampled.never and again.always == sampled.always
    disabled = arm.with_disabled_collisions(sampled.disabled)
    assert len(disabled.checked_collision_pairs) == sampled.tested - len(sampled.disabled)
    for bad in (0, -1, 2.5, "many"):
        with pytest.raises(basepose.InputError, match="samples"):
            arm.sample_collision_pairs(bad)


def test_pickling_keeps_every_option(tmp_path: Path, room: basepose.Scene) -> None:
    srdf = '<robot name="arm"><disable_collisions link1="base" link2="fore"/></robot>'
    robot = basepose.Robot.from_urdf(
        ARM, "tip", srdf=srdf, joint_positions={"pan": 0.7}
    ).with_disabled_collisions([("upper", "head")])
    back = pickle.loads(pickle.dumps(robot))
    assert back.disabled_collision_pairs == robot.disabled_collision_pairs
    q = robot.mid_configuration()
    for mine, theirs in zip(robot.collision_shapes(q), back.collision_shapes(q), strict=True):
        np.testing.assert_array_equal(mine.pose, theirs.pose)
    assert [(c.a, c.b, c.distance) for c in back.collisions(q, room, margin=1.0)] == [
        (c.a, c.b, c.distance) for c in robot.collisions(q, room, margin=1.0)
    ]
    # A URDF read from a file keeps its folder for relative mesh paths.
    (tmp_path / "meshes").mkdir()
    cube = (
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 1 2 3\nf 5 6 7\nf 1 2 6\n"
    )
    (tmp_path / "meshes" / "cube.obj").write_text(cube)
    (tmp_path / "arm.urdf").write_text(
        ARM.replace('<sphere radius="0.08"/>', '<mesh filename="meshes/cube.obj" scale="0.1 0.1 0.1"/>')
    )
    from_file = basepose.Robot.from_urdf(tmp_path / "arm.urdf", "tip", collision=True)
    again = pickle.loads(pickle.dumps(from_file))
    assert [s.kind for s in again.collision_shapes(q)][-1] == "mesh"
    assert (
        pickle.loads(pickle.dumps(basepose.Robot.from_urdf(ARM, "tip", collision=False))).has_collision_model
        is False
    )


def test_the_footprint_comes_from_the_real_base(pr2: basepose.Robot, published) -> None:
    footprint = pr2.base_footprint()
    radius = np.hypot(footprint[:, 0], footprint[:, 1]).max()
    # base_L.stl's hull; the 1 mm box and the bellow's box alone gave 0.365 m.
    assert radius == pytest.approx(0.4299, abs=1e-3)
    costmap = basepose.Costmap.from_array(np.zeros((40, 40), dtype=bool), 0.05)
    assert costmap.inflate(pr2).inflation_radius == pytest.approx(radius)
    low = pr2.base_footprint(max_height=0.2)
    assert np.hypot(low[:, 0], low[:, 1]).max() <= radius + 1e-12
    with pytest.raises(basepose.UrdfError, match="below -1 m"):
        pr2.base_footprint(max_height=-1.0)
    chain_only = published("pr2.urdf", "l_gripper_tool_frame", collision=False)
    with pytest.raises(basepose.UrdfError, match="not read"):
        chain_only.base_footprint()
    shipped = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    assert np.hypot(*shipped.base_footprint().T).max() == pytest.approx(0.333 / np.cos(np.pi / 24))


def test_collision_queries_refuse_bad_arguments(arm: basepose.Robot, room: basepose.Scene) -> None:
    q = arm.mid_configuration()
    for margin in (-0.1, float("nan"), float("inf")):
        with pytest.raises(basepose.InputError, match="margin"):
            arm.collisions(q, room, margin=margin)
        with pytest.raises(basepose.InputError, match="margin"):
            arm.in_collision(q, margin=margin)
    with pytest.raises(basepose.InputError, match="scene must be a basepose.Scene"):
        arm.collisions(q, "room")
    bad = q.copy()
    bad[4] = np.nan
    with pytest.raises(basepose.InputError, match=r"q\[4\] is NaN"):
        arm.min_distance(bad)
    with pytest.raises(basepose.InputError, match="contact must be a basepose.Contact"):
        arm.distance_gradient(q, "contact")


def test_the_collision_figure_draws_every_shape_and_the_nearest_pairs(
    arm: basepose.Robot, room: basepose.Scene, tmp_path: Path
) -> None:
    from basepose import plot

    q = arm.mid_configuration()
    q[:2] = [0.4, 0.0]
    figure = plot.collision_view(arm, q, room, pairs=3)
    side, top = figure.axes
    shapes = len(arm.collision_shapes(q)) + len(room.shapes())
    assert len(side.patches) == len(top.patches) == shapes
    nearest = sorted(arm.collisions(q, room, margin=0.1), key=lambda c: c.distance)[:3]
    assert nearest and len(side.lines) == len(nearest)
    legend = top.get_legend()
    assert legend is not None
    assert [t.get_text() for t in legend.get_texts()] == [
        f"{1e3 * c.distance:.1f} mm: {c.a} / {c.b}" for c in nearest
    ]
    path = plot.save(figure, tmp_path / "collisions.png")
    assert path.stat().st_size > 10_000


def test_the_collision_figure_labels_the_nearest_pairs_apart_and_lists_the_others(tmp_path: Path) -> None:
    """At the shelf the three nearest pairs of the collision-unaware answer all end at the
    gripper: their distances are written in one column, no label over another, and the pairs
    beyond them are named in the legend only; the furniture is drawn under the robot."""
    from itertools import combinations

    from helpers import assert_inside, saved_extents

    from basepose import plot
    from basepose.plot.collision import LABELLED
    from basepose.reproduce import collisions
    from basepose.scenarios import collision as collision_scenes

    scene = collision_scenes.shelf()
    q = collisions.run_collision_scene(scene).unaware.q
    figure = plot.collision_view(scene.robot, q, scene.scene, pairs=5)
    side, top = figure.axes
    legend = top.get_legend()
    assert legend is not None
    named = [t.get_text() for t in legend.get_texts()]
    assert len(named) == 5  # every pair drawn, the nearest first
    bounds, boxes = saved_extents(figure, tmp_path / "shelf.png", [*side.texts, *top.texts, legend])
    for ax in (side, top):
        labels = list(ax.texts)
        assert [t.get_text() for t in labels] == [n.split(":")[0] for n in named[:LABELLED]]
    for k, box in enumerate(boxes):
        assert_inside(bounds, box, f"artist {k}")
    for extents in (boxes[:LABELLED], boxes[LABELLED : 2 * LABELLED]):
        for a, b in combinations(extents, 2):
            assert not a.overlaps(b), (a.bounds, b.bounds)
            assert abs(a.y0 - b.y0) >= a.height
    # The bookcase under the arm: every robot shape is drawn over every piece of furniture.
    furniture = len(scene.scene.shapes())
    for ax in (side, top):
        assert max(p.get_zorder() for p in ax.patches[:furniture]) < min(
            p.get_zorder() for p in ax.patches[furniture:]
        )
        assert all(p.get_alpha() <= 0.2 for p in ax.patches[:furniture])


def test_amigo_needs_a_sampled_matrix(published, robots_dir: Path) -> None:
    """AMIGO's SRDF disables every pair of its links; the sampled matrix leaves the pairs whose
    collision depends on the joints."""
    right_arm = {"shoulder_pitch_joint_right": -0.6, "elbow_pitch_joint_right": 1.5}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", basepose.BaseposeWarning)
        with_srdf = published("amigo.urdf", "amigo/grippoint_left", srdf=robots_dir / "srdf" / "amigo.srdf")
        robot = published("amigo.urdf", "amigo/grippoint_left", joint_positions=right_arm)
        # At an elbow of 1.8 the forearm meets the elbow block, which it does not at the
        # default: every configuration would be in collision, and loading says so.
        with pytest.raises(basepose.InputError, match="amigo/elbow_extra_block2_right.*default positions"):
            published(
                "amigo.urdf",
                "amigo/grippoint_left",
                joint_positions={**right_arm, "elbow_pitch_joint_right": 1.8},
            )
    assert with_srdf.checked_collision_pairs == []
    sampled = robot.sample_collision_pairs(2000, seed=1)
    # Pairs on one body that overlap are disabled when the model is built ("overlapping"), and
    # loading warns of them; the sampling tests every pair that is neither rigid nor adjacent.
    overlapping = [(a, b) for a, b, reason in robot.disabled_collision_pairs if reason == "overlapping"]
    assert ("amigo/elbow_extra_block2_right", "amigo/fore_arm_top_right") in overlapping
    with pytest.warns(
        basepose.BaseposeWarning, match=r"overlap at the model's joint positions .*fore_arm_top_right by"
    ):
        published("amigo.urdf", "amigo/grippoint_left", joint_positions=right_arm)
    assert sampled.tested == len(robot.checked_collision_pairs) + len(overlapping)
    assert len(sampled.never) > 1000 and sampled.tested - len(sampled.disabled) > 50
    matrix = robot.with_disabled_collisions(sampled.disabled)
    assert len(matrix.checked_collision_pairs) == sampled.tested - len(
        set(sampled.disabled) | set(overlapping)
    )
    # The elbow blocks overlap the forearm covers over most of the elbow's range (AMIGO's SRDF
    # disables them "by the user"), not over all of it: not "always" in collision, but in more
    # than 80% of the samples.
    counts = dict(sampled.counts)
    often = [pair for pair, count in sampled.counts if 0.8 * sampled.samples <= count < sampled.samples]
    for side in ("left", "right"):
        assert (f"amigo/elbow_extra_block2_{side}", f"amigo/fore_arm_top_{side}") in often, counts
    # At the right arm's position its elbow block also meets its forearm: a pair on one body,
    # disabled as overlapping, and no constant pair overlaps.
    assert all(d >= 0 for _, _, d in matrix.constant_collision_pairs)
    matrix = matrix.with_disabled_collisions(often)
    q = matrix.mid_configuration()
    assert not matrix.in_collision(q), [(c.a, c.b) for c in matrix.collisions(q)]
    # The left arm folded back into the torso is a self-collision the matrix still sees.
    folded = q.copy()
    folded[matrix.joint_names.index("shoulder_yaw_joint_left")] = -1.5
    folded[matrix.joint_names.index("elbow_pitch_joint_left")] = 2.2
    assert matrix.min_distance(folded).distance < matrix.min_distance(q).distance
