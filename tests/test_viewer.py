"""basepose.view: what the page holds (self-contained, every part drawn), the server of show(), the
CLI's --view, and the errors of bad input. tests/test_viewer_browser.py renders pages in Chromium."""

from __future__ import annotations

import base64
import re
import sys
import types
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from helpers import translation

import basepose
from basepose import cli, reproduce, scenarios

umsgpack = pytest.importorskip("umsgpack")

TIP = "amigo/grippoint_left"


def messages(view: basepose.View | str) -> list[dict]:
    """The meshcat messages a view's page (or a page's text) replays, decoded."""
    page = view.html() if isinstance(view, basepose.View) else view
    block = page[
        page.index("var basepose_messages = [") : page.index("];", page.index("var basepose_messages"))
    ]
    return [umsgpack.unpackb(base64.b64decode(m)) for m in re.findall(r'"([A-Za-z0-9+/=]+)"', block)]


def paths(view: basepose.View | str) -> set[str]:
    return {m["path"] for m in messages(view) if m["type"] == "set_object"}


@pytest.fixture(scope="module")
def table() -> tuple[scenarios.Scenario, reproduce.Run]:
    scene = scenarios.table()
    return scene, reproduce.solve_scene(scene, "perpendicular", 0)


def test_page_is_self_contained(table: tuple[scenarios.Scenario, reproduce.Run]) -> None:
    scene, run = table
    page = basepose.view(scene.robot, run.solution, scene=scene.solids, costmap=scene.costmap).html()
    # The only URL is the XHTML namespace inside three.js (a name, never fetched).
    assert set(re.findall(r"https?://[^\s\"'<>)]+", page)) == {"http://www.w3.org/1999/xhtml"}
    assert not re.search(r"<(script|link|img|iframe)[^>]+(src|href)=", page)
    assert "MeshCat.Viewer" in page and "handle_command_bytearray" in page


def test_every_part_is_drawn(table: tuple[scenarios.Scenario, reproduce.Run]) -> None:
    scene, run = table
    target = scene.targets["perpendicular"]
    view = basepose.view(scene.robot, run.solution, scene=scene.solids, costmap=scene.costmap, target=target)
    drawn = paths(view)
    robot_links = {p.split("/")[4] for p in drawn if p.startswith("/meshcat/basepose/robot/")}
    assert robot_links == {link.replace("/", "|") for link in scene.robot.collision_links}
    start_links = {p.split("/")[4] for p in drawn if p.startswith("/meshcat/basepose/start/")}
    assert start_links == robot_links  # the solve was recorded: the start is drawn too
    obstacles = {p.split("/")[4] for p in drawn if p.startswith("/meshcat/basepose/obstacles/")}
    assert scene.solids is not None and obstacles == set(scene.solids.names)
    for part in ("floor", "target/x", "target/y", "target/z", "path/0", "pairs/0/segment", "pairs/0/label"):
        assert f"/meshcat/basepose/{part}" in drawn, part
    # The robot is drawn at the answer: the base link's disc sits at the solution's base pose.
    sent = messages(view)
    base = scene.robot.collision_shapes(run.solution.q)[0]
    path = f"/meshcat/basepose/robot/{base.name.replace('/', '|')}/0"
    matrix = next(m["matrix"] for m in sent if m["type"] == "set_transform" and m["path"] == path)
    placed = np.array(matrix, dtype=float).reshape(4, 4).T  # column-major, as three.js takes it
    np.testing.assert_allclose(placed[:2, 3], np.asarray(base.pose)[:2, 3], atol=1e-9)


def test_floor_has_three_kinds_of_cell(table: tuple[scenarios.Scenario, reproduce.Run]) -> None:
    from basepose.viewer import FLOOR_COLOURS, _floor

    scene, _ = table
    image = _floor(scene.costmap)
    assert image.shape == (scene.costmap.height, scene.costmap.width, 3)
    colours = {tuple(int(v) for v in c) for c in image.reshape(-1, 3)}
    assert colours == set(FLOOR_COLOURS)
    # Row 0 of the image is the highest y: the wall along the top edge is occupied there.
    assert tuple(image[0, image.shape[1] // 2]) == FLOOR_COLOURS[2]
    centre = scene.costmap.height // 2
    free_x = (np.arange(scene.costmap.width) + 0.5) * scene.costmap.resolution
    y = (scene.costmap.height - 1 - centre + 0.5) * scene.costmap.resolution
    free = scene.costmap.is_free(free_x, np.full_like(free_x, y))
    assert [tuple(c) == FLOOR_COLOURS[0] for c in image[centre]] == list(free)


def test_choice_marks_every_candidate() -> None:
    urdf = basepose.shipped_urdf("amigo")
    robots = [basepose.Robot.from_urdf(urdf, tip) for tip in basepose.SHIPPED_ROBOTS["amigo"]]
    target = scenarios.grasp((2.0, 1.0, 0.8), 0.0)
    candidates = [basepose.Candidate(robot, target) for robot in robots]
    choice = basepose.solve_best(candidates)
    assert choice.best is not None
    view = basepose.view(robots[0], choice, candidates=candidates)
    drawn = paths(view)
    for i in range(len(candidates)):
        assert f"/meshcat/basepose/candidates/{i}/base/disc" in drawn
    chosen = next(
        m
        for m in messages(view)
        if m["type"] == "set_object" and m["path"] == f"/meshcat/basepose/candidates/{choice.best}/base/disc"
    )
    assert chosen["object"]["materials"][0]["color"] == basepose.viewer.COLOURS["chosen"]
    with pytest.raises(basepose.InputError, match="needs those candidates"):
        basepose.view(robots[0], choice)
    with pytest.raises(basepose.InputError, match="pass solution=choice"):
        basepose.view(robots[0], candidates=candidates)


def test_the_nearest_pairs_distances_are_written_apart_and_every_pair_is_in_the_legend() -> None:
    """At the shelf three close pairs end at the gripper: the 3 nearest get a label with their
    distance, a label near another raised clear of it (with a leader down to its segment), each
    drawn on its front alone over what stands before it (meshcat draws both sides of a shape, and
    the back added the text mirrored); the legend names every pair drawn."""
    from itertools import combinations

    from basepose.reproduce import collisions
    from basepose.scenarios import collision as collision_scenes
    from basepose.viewer import LABEL_SIZE, LABEL_STEP, LABELLED, PAIR_MARGIN, PAIRS

    scene = collision_scenes.shelf()
    solution = collisions.run_collision_scene(scene).aware
    view = basepose.view(scene.robot, solution, scene=scene.scene)
    pairs = sorted(
        scene.robot.collisions(solution.q, scene.scene, margin=PAIR_MARGIN), key=lambda c: c.distance
    )
    pairs = pairs[:PAIRS]
    assert len(pairs) > LABELLED
    assert [text for _, text, _ in view._labels] == [f"{1e3 * c.distance:.1f} mm" for c in pairs[:LABELLED]]
    for (_, _, a), (_, _, b) in combinations(view._labels, 2):
        if np.hypot(*(a - b)[:2]) < LABEL_SIZE:
            assert abs(a[2] - b[2]) >= LABEL_STEP - 1e-9, (a, b)
    raised = [
        i
        for i, (_, _, centre) in enumerate(view._labels)
        if centre[2] > 0.06 + (pairs[i].point_a[2] + pairs[i].point_b[2]) / 2
    ]
    assert raised, "no label had to be raised at the shelf"
    sent = messages(view)
    drawn = {m["path"] for m in sent if m["type"] == "set_object"}
    for i in raised:
        assert f"/meshcat/basepose/pairs/{i}/leader" in drawn
    for c in pairs:
        assert f"{c.a} / {c.b}: {1e3 * c.distance:.1f} mm" in view._legend
    labels = [m for m in sent if m["type"] == "set_object" and m["path"].endswith("/label")]
    assert len(labels) == LABELLED
    for m in labels:
        (material,) = m["object"]["materials"]
        assert material["side"] == 0 and material["depthTest"] is False


#: Names that are members of every JavaScript object (Object.prototype's).
PROTOTYPE_NAMES = ("constructor", "__proto__", "toString", "hasOwnProperty")


def test_names_of_javascript_members_are_drawn_as_any_other() -> None:
    """meshcat's viewer keys each scene node's children, and dat.gui each folder's subfolders, by
    the drawing's path parts, which are link and obstacle names: in plain objects an obstacle named
    ``constructor`` found ``Object.prototype.constructor`` there, the replay stopped, and the
    obstacles and the target were not drawn. The page's viewer makes both without a prototype, and
    no name reaches the page's own script but inside the encoded messages."""
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), TIP)
    scene = basepose.Scene()
    for i, name in enumerate(PROTOTYPE_NAMES):
        scene.add_box(name, (0.3, 0.3, 0.3), translation(1.0 + i, 1.0, 0.15))
    page = basepose.view(robot, scene=scene, target=translation(1.5, 0.0, 0.8)).html()
    viewer, own = page[: page.index("var basepose_messages")], page[page.index("var basepose_messages") :]
    for plain in ("this.children={}", "this.__folders={}"):
        assert plain not in viewer
        assert viewer.count(plain.replace("{}", "Object.create(null)")) == 1
    drawn = paths(page)
    for i, name in enumerate(PROTOTYPE_NAMES):
        assert f"/meshcat/basepose/obstacles/{name}/{i}" in drawn
        assert name not in own
    assert "/meshcat/basepose/target/z" in drawn


def test_a_meshcat_viewer_of_another_make_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from basepose import _meshcat

    dist = tmp_path / "meshcat" / "viewer" / "dist"
    dist.mkdir(parents=True)
    (dist / "main.min.js").write_text("class SceneNode{constructor(){this.children=new Map}}")
    fake = types.SimpleNamespace(__file__=str(tmp_path / "meshcat" / "__init__.py"))
    monkeypatch.setattr(_meshcat, "meshcat", lambda: fake)
    with pytest.raises(ImportError, match=r"does not make `this.children=\{\}` once"):
        _meshcat.viewer_script()


def test_bad_input_is_named(table: tuple[scenarios.Scenario, reproduce.Run], tmp_path: Path) -> None:
    scene, run = table
    pr2 = basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame", base="fixed")
    with pytest.raises(basepose.InputError, match=r"has 11 joint values but pr2 .* has 8 .*another robot"):
        basepose.view(pr2, run.solution)
    with pytest.raises(basepose.InputError, match="the scene has no obstacles"):
        basepose.view(scene.robot, run.solution, scene=basepose.Scene())
    with pytest.raises(basepose.InputError, match=r"target must be a finite \(4, 4\) pose"):
        basepose.view(scene.robot, run.solution, target=np.eye(3))
    with pytest.raises(basepose.InputError, match=r"target must be a \(4, 4\) array of numbers, got 'eye'"):
        basepose.view(scene.robot, run.solution, target="eye")
    with pytest.raises(basepose.InputError, match=r"finite \(4, 4\) pose, but it holds NaN"):
        basepose.view(scene.robot, run.solution, target=np.full((4, 4), np.nan))
    with pytest.raises(basepose.InputError, match="solution must be"):
        basepose.view(scene.robot, "q")  # type: ignore[arg-type]
    view = basepose.view(scene.robot, run.solution)
    missing = tmp_path / "no such folder" / "view.html"
    with pytest.raises(FileNotFoundError, match="the folder .*no such folder does not exist"):
        view.save_html(missing)
    with pytest.raises(basepose.InputError, match="straight above its focus"):
        view.set_camera(view.focus + [0.0, 0.0, 2.0])


def test_missing_meshcat_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), TIP)
    monkeypatch.setitem(sys.modules, "meshcat", None)
    with pytest.raises(ImportError, match=r"pip install 'basepose\[view\]'"):
        basepose.view(robot)


def test_show_serves_the_page() -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), TIP)
    view = basepose.view(robot)
    url = view.show()
    try:
        assert url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(url, timeout=10) as response:
            assert response.read().decode("utf-8") == view.html()
    finally:
        view.close()


def test_cli_writes_views(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "table.html"
    assert cli.main(["demo", "table", "--view", str(out)]) == 0
    assert "3D view written to" in capsys.readouterr().out
    drawn = paths(out.read_text())
    assert "/meshcat/basepose/obstacles/desk top/0" in drawn and "/meshcat/basepose/path/0" in drawn
    answer = tmp_path / "answer.html"
    urdf = str(basepose.shipped_urdf("amigo"))
    argv = ["solve", "--urdf", urdf, "--tip", TIP, "--target", "2", "1", "0.8", "0", "0", "0", "1"]
    assert cli.main([*argv, "--view", str(answer), "--json"]) == 0
    captured = capsys.readouterr()
    assert '"converged": true' in captured.out and "3D view written to" in captured.err
    assert "/meshcat/basepose/target/x" in paths(answer.read_text())
    assert cli.main([*argv, "--view", str(tmp_path / "missing" / "a.html")]) == 2
    assert "the folder" in capsys.readouterr().err


def test_a_collision_demo_draws_the_aware_answer_in_its_scene(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "deep.html"
    assert cli.main(["demo", "deep_table", "--view", str(out)]) == 0
    assert "3D view written to" in capsys.readouterr().out
    drawn = paths(out.read_text())
    assert "/meshcat/basepose/obstacles/table top/0" in drawn
    assert "/meshcat/basepose/target/x" in drawn
    assert cli.main(["demo", "deep_table", "--view", str(tmp_path / "missing" / "a.html")]) == 2


def test_the_legend_names_the_nearest_obstacle_and_the_nearest_own_pair_apart() -> None:
    from basepose.reproduce import collisions
    from basepose.scenarios import collision as collision_scenes

    scene = collision_scenes.shelf()
    solution = collisions.run_collision_scene(scene).aware
    view = basepose.view(scene.robot, solution, scene=scene.scene)
    every = scene.robot.collisions(solution.q, scene.scene, margin=10.0)
    obstacle = min((c for c in every if c.b in scene.scene), key=lambda c: c.distance)
    own = min((c for c in every if c.b not in scene.scene), key=lambda c: c.distance)
    assert (
        f"<b>nearest obstacle</b>: {obstacle.a} / {obstacle.b}: {1e3 * obstacle.distance:.1f} mm"
        in view._legend
    )
    assert f"<b>nearest own pair</b>: {own.a} / {own.b}: {1e3 * own.distance:.1f} mm" in view._legend
    if solution.obstacle_distance is not None:
        assert obstacle.distance == pytest.approx(solution.obstacle_distance, abs=1e-9)
