"""reachable_from: the base ends only where the robot can drive from its position. A pocket
behind a wall next to the object is chosen without it and refused with it, on a generated room
and on nav2's depot map; TravelField's drives are those of the grid, not the straight line."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import layouts

import basepose

#: The generated room (as crates/basepose/tests/reachable.rs builds it): a can on a counter in
#: the wall between the robot's side (x < 3 m) and a pocket (x > 3.1 m) it cannot drive to.
CAN = (3.05, 1.9, 0.95)
ROBOT = (1.0, 1.8)


def pocket_room() -> basepose.Costmap:
    resolution = 0.05
    xs = (np.arange(96) + 0.5) * resolution
    ys = (np.arange(80) + 0.5) * resolution
    gx, gy = np.meshgrid(xs, ys)
    blocked = np.zeros(gx.shape, dtype=bool)
    for x0, x1, y0, y1 in [
        (0.0, 4.8, 0.0, 0.1),
        (0.0, 4.8, 3.9, 4.0),
        (0.0, 0.1, 0.0, 4.0),
        (4.7, 4.8, 0.0, 4.0),
        (3.0, 3.1, 0.0, 4.0),  # the wall
        (2.9, 3.2, 1.5, 2.3),  # the counter through it
        (1.9, 2.5, 2.45, 3.9),  # a cupboard on the robot's side
        (2.2, 2.5, 0.1, 1.35),  # a bin on the robot's side
    ]:
        blocked |= (gx >= x0) & (gx <= x1) & (gy >= y0) & (gy <= y1)
    return basepose.Costmap.from_array(blocked, resolution)


def can_target(xyz: tuple[float, float, float]) -> np.ndarray:
    target = np.eye(4)
    target[:3, 3] = xyz
    return target


def yaw_free_error(robot: basepose.Robot, q: np.ndarray, target: np.ndarray) -> float:
    """The error of a grasp whose yaw about the vertical is free, from FK: the position's, and
    the angle between the tip's z axis and the target's."""
    tip = robot.fk(q)
    tilt = np.arccos(np.clip(tip[:3, 2] @ target[:3, 2], -1.0, 1.0))
    return float(np.hypot(np.linalg.norm(tip[:3, 3] - target[:3, 3]), tilt))


def check_pocket_refused(
    robot: basepose.Robot, costmap: basepose.Costmap, target: np.ndarray, here: tuple[float, float]
) -> tuple[basepose.Solution, basepose.Solution]:
    """Without reachable_from the base parks where no drive leads; with it, where one does."""
    field = basepose.TravelField(costmap, here)
    anywhere = basepose.solve(robot, target, costmap=costmap, free="yaw")
    assert anywhere.converged
    assert costmap.is_free(*anywhere.base_pose[:2])
    assert field.distance(*anywhere.base_pose[:2]) == np.inf, "the pocket is chosen without reachable_from"
    reachable = basepose.solve(robot, target, costmap=costmap, free="yaw", reachable_from=here)
    assert reachable.converged, reachable.message
    assert np.isfinite(field.distance(*reachable.base_pose[:2]))
    assert yaw_free_error(robot, reachable.q, target) < 1e-5
    path = field.path(*reachable.base_pose[:2])
    assert path is not None and costmap.is_free(path[:, 0], path[:, 1]).all()
    return anywhere, reachable


def test_the_generated_pocket_is_refused_and_the_base_parks_on_the_robots_side(amigo) -> None:
    costmap = pocket_room().inflate(amigo, 0.05)
    anywhere, reachable = check_pocket_refused(amigo, costmap, can_target(CAN), ROBOT)
    assert anywhere.base_pose[0] > 3.1 and reachable.base_pose[0] < 3.0


def test_a_pocket_on_nav2s_depot_map_is_refused(maps_dir, amigo) -> None:
    """nav2's depot: a rack bay (x 17.7-19.0 m, y 2.5-3.8 m) whose free inside looks like a good
    place to grasp from a shelf of its back wall, but a post at its mouth (17.65, 3.03) leaves no
    gap the inflated AMIGO passes; the aisle on the wall's other side is reachable."""
    costmap = basepose.Costmap.from_ros_map(maps_dir / "depot.yaml").inflate(amigo, 0.05)
    here = (17.0, 1.2)
    anywhere, reachable = check_pocket_refused(amigo, costmap, can_target((18.95, 3.2, 0.8)), here)
    assert 17.7 < anywhere.base_pose[0] < 18.95 and reachable.base_pose[0] > 18.95


def test_solve_many_and_default_start_keep_to_the_region(amigo) -> None:
    costmap = pocket_room().inflate(amigo, 0.05)
    field = basepose.TravelField(costmap, ROBOT)
    targets = np.stack([can_target(CAN), can_target((CAN[0], CAN[1] + 0.2, CAN[2]))])
    batch = basepose.solve_many(amigo, targets, costmap=costmap, free="yaw", reachable_from=ROBOT)
    assert batch.converged.all()
    assert np.isfinite(field.distance(batch.base_pose[:, 0], batch.base_pose[:, 1])).all()
    start = basepose.default_start(amigo, targets[0], costmap=costmap, reachable_from=ROBOT)
    assert np.isfinite(field.distance(start[0], start[1]))
    assert not np.isfinite(field.distance(*basepose.default_start(amigo, targets[0], costmap=costmap)[:2]))


def test_a_start_beyond_the_wall_and_an_object_only_the_pocket_reaches_are_refused(amigo) -> None:
    costmap = pocket_room().inflate(amigo, 0.05)
    q0 = amigo.mid_configuration()
    q0[:3] = [4.0, 1.9, np.pi]
    with pytest.raises(basepose.StartPoseError, match="not free"):
        basepose.solve(amigo, can_target(CAN), q0, costmap=costmap, free="yaw", reachable_from=ROBOT)
    with pytest.raises(basepose.NoFreePoseError, match=r"reachable by driving from \(1, 1.8\)"):
        basepose.solve(amigo, can_target((4.2, 3.0, 0.8)), costmap=costmap, reachable_from=ROBOT)
    with pytest.raises(basepose.StartPoseError, match=r"reachable_from \(3.05, 1.9\) is not free"):
        basepose.solve(amigo, can_target(CAN), costmap=costmap, reachable_from=CAN[:2])
    with pytest.raises(basepose.InputError, match="reachable_from needs a costmap"):
        basepose.solve(amigo, can_target(CAN), reachable_from=ROBOT)
    with pytest.raises(basepose.InputError, match="reachable_from"):
        basepose.solve(amigo, can_target(CAN), costmap=costmap, reachable_from=(1.0, np.nan))


def test_reachable_from_reads_every_layout(amigo) -> None:
    costmap = pocket_room().inflate(amigo, 0.05)
    here = np.array(ROBOT)
    reference = basepose.solve(amigo, can_target(CAN), costmap=costmap, free="yaw", reachable_from=here)
    for name, value in layouts(here).items():
        solution = basepose.solve(amigo, can_target(CAN), costmap=costmap, free="yaw", reachable_from=value)
        np.testing.assert_array_equal(solution.q, reference.q, err_msg=name)
        field = basepose.TravelField(costmap, value)
        assert field.current_base == ROBOT, name


def test_drives_add_up_stay_free_and_never_undercut_the_straight_line(amigo) -> None:
    costmap = pocket_room().inflate(amigo, 0.05)
    field = basepose.TravelField(costmap, ROBOT)
    goal = (1.45, 3.4)  # beside the cupboard
    path = field.path(*goal)
    assert path is not None
    np.testing.assert_array_equal(path[0], ROBOT)
    np.testing.assert_array_equal(path[-1], goal)
    length = float(np.sum(np.hypot(*np.diff(path, axis=0).T)))
    assert length == pytest.approx(field.distance(*goal), abs=1e-9)
    assert length >= np.hypot(goal[0] - ROBOT[0], goal[1] - ROBOT[1])
    assert costmap.is_free(path[:, 0], path[:, 1]).all()
    assert field.path(4.0, 1.9) is None and field.distance(4.0, 1.9) == np.inf
    distances = field.distance(np.array([1.0, 4.0]), np.array([1.8, 1.9]))
    assert distances.shape == (2,) and distances[0] == 0.0 and distances[1] == np.inf
    assert field.reachable.shape == (costmap.height, costmap.width)
    assert field.reachable.sum() == np.isfinite(field.cell_distances).sum()
    with pytest.raises(basepose.StartPoseError, match="current_base"):
        basepose.TravelField(costmap, (4.75, 1.0))


def test_the_drive_figure_draws(amigo, tmp_path) -> None:
    pytest.importorskip("matplotlib")
    from basepose import plot

    costmap = pocket_room().inflate(amigo, 0.05)
    anywhere = basepose.solve(amigo, can_target(CAN), costmap=costmap, free="yaw")
    reachable = basepose.solve(amigo, can_target(CAN), costmap=costmap, free="yaw", reachable_from=ROBOT)
    figure = plot.drive(
        costmap,
        ROBOT,
        reachable.base_pose,
        robot=amigo,
        target=can_target(CAN),
        refused=[anywhere.base_pose],
    )
    assert "drive" in figure.axes[0].get_title()
    # A plain savefig (the default bounding box) holds the legend.
    from helpers import assert_inside, saved_extents

    bounds, (box,) = saved_extents(figure, tmp_path / "plain.png", [figure.axes[0].get_legend()])
    assert_inside(bounds, box, "the legend")
    path = plot.save(figure, tmp_path / "drive.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
