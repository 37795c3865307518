"""basepose.solve on a costmap: the base never enters an inflated obstacle, and targets whose
generating base pose is free converge."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import basepose

RESOLUTION = 0.05
ROOM = 8.0  # metres, square


def room_with_boxes(seed: int, boxes: int = 6) -> basepose.Costmap:
    """A walled room with random box obstacles (tables, cupboards), OccupancyGrid layout."""
    rng = np.random.default_rng(seed)
    n = int(ROOM / RESOLUTION)
    grid = np.zeros((n, n), dtype=bool)
    grid[:2, :] = grid[-2:, :] = grid[:, :2] = grid[:, -2:] = True
    for _ in range(boxes):
        w, h = rng.uniform(0.3, 1.2, size=2)
        x, y = rng.uniform(0.5, ROOM - 1.5, size=2)
        grid[
            int(y / RESOLUTION) : int((y + h) / RESOLUTION), int(x / RESOLUTION) : int((x + w) / RESOLUTION)
        ] = True
    return basepose.Costmap.from_array(grid, RESOLUTION, origin=(-ROOM / 2, -ROOM / 2))


def free_targets(robot, costmap, rng, count):
    """FK of random configurations whose base centre is free on the costmap."""
    targets = []
    while len(targets) < count:
        q = robot.random_configuration(rng, base_x=(-3.5, 3.5), base_y=(-3.5, 3.5))
        if costmap.is_free(q[0], q[1]):
            targets.append(robot.fk(q))
    return targets


@pytest.mark.parametrize(
    ("name", "tip"), [("amigo", "amigo/grippoint_left"), ("pr2", "l_gripper_tool_frame")]
)
def test_no_iterate_enters_an_inflated_obstacle_and_97_percent_converge(name, tip, capsys) -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf(name), tip)
    solved, total, iterations, truncated = 0, 0, [], 0
    for seed in range(20):
        costmap = room_with_boxes(seed).inflate(robot, safety_margin=0.05)
        rng = np.random.default_rng(1000 + seed)
        for target in free_targets(robot, costmap, rng, 25):
            # No q0: the base starts at the circle-sampled initial pose around the target.
            solution = basepose.solve(
                robot, target, costmap=costmap, options=basepose.SolverOptions(record=True)
            )
            base = solution.trace["q"][:, :2]
            assert np.all(costmap.is_free(base[:, 0], base[:, 1])), (
                f"room {seed}: an iterate left the free space"
            )
            assert costmap.is_free(*solution.base_pose[:2])
            total += 1
            solved += solution.converged
            truncated += solution.truncated_iterations
            iterations.append(solution.iterations)
    rate = solved / total
    with capsys.disabled():
        print(
            f"\n{name} in 20 rooms with boxes: {100 * rate:.1f}% of {total} converged, median "
            f"{int(np.median(iterations))} iterations, {truncated} base steps truncated by the costmap"
        )
    assert rate >= 0.97


def test_without_q0_the_base_starts_at_the_initial_pose() -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    costmap = room_with_boxes(3).inflate(robot, 0.05)
    target = free_targets(robot, costmap, np.random.default_rng(4), 1)[0]
    solution = basepose.solve(robot, target, costmap=costmap, options=basepose.SolverOptions(record=True))
    start = basepose.initial_pose(costmap, target[:2, 3])
    np.testing.assert_allclose(solution.trace["q"][0, :3], start.pose)
    np.testing.assert_allclose(solution.trace["q"][0, 3:], robot.mid_configuration()[3:])


def test_a_start_in_an_obstacle_is_refused_unless_moved_out() -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    grid = np.zeros((80, 80), dtype=bool)
    grid[35:45, 35:45] = True  # a box around the origin
    costmap = basepose.Costmap.from_array(grid, RESOLUTION, origin=(-2.0, -2.0)).inflate(robot, 0.05)
    target = np.eye(4)
    target[:3, 3] = [1.2, 0.0, 0.8]
    q0 = robot.mid_configuration()  # base at the origin: inside the box
    with pytest.raises(basepose.StartPoseError, match=r"\(0, 0\)"):
        basepose.solve(robot, target, q0, costmap=costmap)
    solution = basepose.solve(
        robot, target, q0, costmap=costmap, options=basepose.SolverOptions(move_out_of_obstacle=True)
    )
    assert costmap.is_free(*solution.base_pose[:2])


def test_solve_many_on_a_costmap_matches_solve() -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame")
    costmap = room_with_boxes(7).inflate(robot, 0.05)
    targets = np.stack(free_targets(robot, costmap, np.random.default_rng(8), 16))
    batch = basepose.solve_many(robot, targets, costmap=costmap, threads=2)
    for i, target in enumerate(targets):
        np.testing.assert_array_equal(batch.q[i], basepose.solve(robot, target, costmap=costmap).q)


def test_robot_footprint_radius() -> None:
    amigo = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    pr2 = basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame")
    # AMIGO's base is a 0.333 m disc (a circumscribed 24-gon); PR2's a 0.668 m square.
    assert np.linalg.norm(amigo.base_footprint(), axis=1).max() == pytest.approx(0.333 / np.cos(np.pi / 24))
    assert np.linalg.norm(pr2.base_footprint(), axis=1).max() == pytest.approx(0.334 * np.sqrt(2))
    grid = np.zeros((40, 40), dtype=bool)
    costmap = basepose.Costmap.from_array(grid, RESOLUTION).inflate(pr2, 0.05)
    assert costmap.inflation_radius == pytest.approx(0.334 * np.sqrt(2) + 0.05)


def test_a_robot_without_base_geometry_needs_a_given_footprint() -> None:
    xml = """<robot name="r"><link name="a"/><link name="b"/>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"""
    robot = basepose.Robot.from_urdf(xml, "b")
    with pytest.raises(basepose.BaseposeError, match="footprint"):
        robot.base_footprint()


def test_free_yaw_converges_by_a_wall_where_a_bad_grasp_yaw_takes_far_longer(capsys) -> None:
    """The paper's III-C: an object in front of a wall, to be grasped from the wall's side (a bad
    grasp yaw, the target turned by pi about the vertical). AMIGO's 11 DoF still reach it, but
    the 6-row solve needs far more iterations than the 5-row solve with yaw free, whose yaw is
    its own choice."""
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    grid = np.zeros((80, 120), dtype=bool)  # 6 m x 4 m from (-3, -2)
    grid[:, 80:] = True  # a wall: everything at x >= 1 m
    costmap = basepose.Costmap.from_array(grid, RESOLUTION, origin=(-3.0, -2.0)).inflate(robot, 0.05)
    rng = np.random.default_rng(12)
    fixed_iterations, free_iterations, cases = 0, 0, 0
    while cases < 30:
        q = robot.random_configuration(rng, base_x=(-0.2, 0.2), base_y=(-0.5, 0.5))
        good = robot.fk(q)
        if not (0.55 < good[0, 3] < 0.7):  # the object right in front of the wall
            continue
        bad = good.copy()
        bad[:3, :3] = yaw_rotation(np.pi) @ good[:3, :3]
        cases += 1
        fixed = basepose.solve(
            robot, bad, costmap=costmap, options=basepose.SolverOptions(max_iterations=300)
        )
        free = basepose.solve(
            robot, bad, costmap=costmap, free=["yaw"], options=basepose.SolverOptions(max_iterations=300)
        )
        assert free.converged
        tip = robot.fk(free.q)
        np.testing.assert_allclose(tip[:3, 3], bad[:3, 3], atol=1e-5)
        yaw_change = np.arctan2(tip[1, 0], tip[0, 0]) - np.arctan2(bad[1, 0], bad[0, 0])
        assert abs(np.angle(np.exp(1j * yaw_change))) > 1e-3, "the free yaw should differ from the target's"
        fixed_iterations += fixed.iterations
        free_iterations += free.iterations
    with capsys.disabled():
        print(
            f"\nbad grasp yaw by a wall, 30 targets: 6 rows {fixed_iterations} iterations, yaw free {free_iterations}"
        )
    assert fixed_iterations >= 2 * free_iterations


def yaw_rotation(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_restarts_in_an_obstacle_cost_a_query_each_not_an_escape_search() -> None:
    """Without a scene a restart whose base pose is blocked is skipped: looking at it costs one
    costmap query, not a search for the nearest free position. A solve that converges on its
    first attempt makes at most one query per restart more than the same solve without
    restarts."""
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame")
    rng = np.random.default_rng(3)
    default, none = basepose.SolverOptions(), basepose.SolverOptions(max_restarts=0)
    checked = 0
    for _ in range(30):
        scene = basepose.Scene()
        top, depth, width = rng.uniform(0.6, 0.9), rng.uniform(0.5, 1.0), rng.uniform(0.8, 1.6)
        x, y = rng.uniform(1.0, 1.6), rng.uniform(-0.3, 0.3)
        pose = np.eye(4)
        pose[:3, 3] = [x, y, top / 2]
        scene.add_box("table", [depth, width, top], pose)
        costmap = scene.to_costmap(RESOLUTION, z_range=(0.0, 2.0)).inflate(robot, 0.05)
        target = robot.fk(robot.random_configuration(rng))
        target[:3, 3] = [x - depth / 2 + rng.uniform(0.05, 0.3), y, top + rng.uniform(0.05, 0.3)]
        with_restarts = basepose.solve(robot, target, costmap=costmap, options=default)
        if not (with_restarts.converged and with_restarts.restarts == 0):
            continue
        without = basepose.solve(robot, target, costmap=costmap, options=none)
        assert without.iterations == with_restarts.iterations
        assert with_restarts.costmap_queries <= without.costmap_queries + default.max_restarts
        checked += 1
    assert checked >= 20


@pytest.mark.parametrize("count", [3, 12], ids=["inline", "threaded"])
def test_a_target_without_a_free_start_is_a_row_of_its_own(count: int) -> None:
    """A target in the middle of a large obstacle has no free start around it: its row says
    ``no_free_start`` and the other rows are solved as ``solve`` solves them."""
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame")
    grid = np.zeros((160, 160), dtype=bool)
    grid[:, 100:] = True  # everything beyond x = 1 m is blocked
    costmap = basepose.Costmap.from_array(grid, RESOLUTION, origin=(-4.0, -4.0)).inflate(robot, 0.05)
    targets = np.stack(free_targets(robot, costmap, np.random.default_rng(12), count))
    walled = targets[1].copy()
    walled[:3, 3] = [3.5, 0.0, 0.8]  # 2.5 m into the blocked half
    targets[1] = walled
    with pytest.raises(basepose.NoFreePoseError):
        basepose.solve(robot, walled, costmap=costmap)
    batch = basepose.solve_many(robot, targets, costmap=costmap, threads=2)
    assert batch.status[1] == "no_free_start" and not batch.converged[1] and batch.iterations[1] == 0
    assert batch[1].message and np.isfinite(batch.q[1]).all()
    for i in [0, *range(2, count)]:
        np.testing.assert_array_equal(batch.q[i], basepose.solve(robot, targets[i], costmap=costmap).q)
    # A start given in the obstacle is such a row too.
    q0 = np.tile(robot.mid_configuration(), (count, 1))
    q0[0, :2] = [3.0, 0.0]
    given = basepose.solve_many(robot, targets, q0, costmap=costmap)
    assert given.status[0] == "no_free_start" and given.q[0, 0] == 3.0
    assert pickle.loads(pickle.dumps(batch)).status == batch.status


def test_a_costmap_inflated_by_less_than_the_footprint_is_warned_of() -> None:
    """A map read and not inflated lets the base centre come as close to a wall as it likes:
    the solve says so (the footprint's radius, the inflation) instead of parking in the wall."""
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame")
    raw = room_with_boxes(3)
    target = free_targets(robot, raw.inflate(robot, 0.05), np.random.default_rng(4), 1)[0]
    with pytest.warns(
        basepose.BaseposeWarning,
        match=r"inflated by 0\.000 m, less than the 0\.\d+ m radius of \"pr2\"'s base",
    ):
        basepose.solve(robot, target, costmap=raw)
    with pytest.warns(basepose.BaseposeWarning, match="costmap.inflate"):
        basepose.solve_many(robot, np.stack([target]), costmap=raw)
    basepose.solve(robot, target, costmap=raw.inflate(robot, 0.0))  # no warning (an error here)
