"""Everything that crosses a process boundary pickles through its own data, and reads back equal.

Robots pickle through their URDF text, options through their keyword arguments, costmaps through
their occupancy grid, resolution, origin and inflation radius, and solutions through their fields
as columns; a solve with the unpickled objects gives bit-identical results.
"""

from __future__ import annotations

import pickle
from typing import Any

import numpy as np
import pytest
from helpers import assert_same_batch, layouts, solution_fields

import basepose


def roundtrip(value: Any) -> Any:
    return pickle.loads(pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL))


def room_targets() -> np.ndarray:
    """Grasps at 0.8 m over free floor of the room map, each with a free start around it."""
    xy = [(x, y) for x in (-3.0, -2.0, -1.0, 0.0, 1.0) for y in (-2.0, -1.0, 0.0, 1.0, 2.0)]
    targets = np.tile(np.eye(4), (len(xy), 1, 1))
    targets[:, :2, 3] = xy
    targets[:, 2, 3] = 0.8
    return targets


@pytest.fixture(scope="module")
def room(amigo: basepose.Robot) -> basepose.Costmap:
    return basepose.Costmap.from_ros_map(basepose.shipped_map("room")).inflate(amigo, 0.05)


@pytest.fixture(scope="module")
def targets(amigo: basepose.Robot) -> np.ndarray:
    rng = np.random.default_rng(7)
    return np.stack([amigo.fk(amigo.random_configuration(rng)) for _ in range(40)])


def test_robot_roundtrip_keeps_the_chain_and_solves_the_same(
    amigo: basepose.Robot, targets: np.ndarray
) -> None:
    copy = roundtrip(amigo)
    assert copy is not amigo
    assert (copy.name, copy.tip_link, copy.base, copy.joint_names) == (
        amigo.name,
        amigo.tip_link,
        amigo.base,
        amigo.joint_names,
    )
    assert copy.lower.tobytes() == amigo.lower.tobytes() and copy.upper.tobytes() == amigo.upper.tobytes()
    q = amigo.random_configuration(3)
    assert copy.fk(q).tobytes() == amigo.fk(q).tobytes()
    assert_same_batch(basepose.solve_many(copy, targets), basepose.solve_many(amigo, targets))


def test_robot_roundtrip_keeps_fixed_base_and_soft_limits() -> None:
    robot = basepose.Robot.from_urdf(
        basepose.shipped_urdf("pr2"), "l_gripper_tool_frame", base="fixed", soft_limits=True
    )
    hard = basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame", base="fixed")
    copy = roundtrip(robot)
    assert copy.base == "fixed" and copy.dof == robot.dof
    assert copy.lower.tobytes() == robot.lower.tobytes()
    assert not np.array_equal(robot.lower, hard.lower)  # the soft limits differ from the hard ones


@pytest.mark.parametrize(
    "options",
    [
        basepose.SolverOptions(),
        basepose.SolverOptions.paper(),
        basepose.SolverOptions(weights=np.arange(1.0, 12.0), joint_limit_gain=np.full(11, 0.3), record=True),
    ],
    ids=["default", "paper", "arrays"],
)
def test_solver_options_roundtrip_equal(options: basepose.SolverOptions) -> None:
    copy = roundtrip(options)
    assert copy == options
    assert copy.to_dict().keys() == options.to_dict().keys()


def test_costmap_roundtrip_keeps_grid_inflation_and_distance_field(room: basepose.Costmap) -> None:
    copy = roundtrip(room)
    assert (copy.width, copy.height, copy.resolution, copy.origin) == (
        room.width,
        room.height,
        room.resolution,
        room.origin,
    )
    assert copy.inflation_radius == room.inflation_radius > 0
    assert copy.occupancy.tobytes() == room.occupancy.tobytes()
    assert copy.distance_field.tobytes() == room.distance_field.tobytes()
    x, y = np.meshgrid(np.linspace(-5, 5, 41), np.linspace(-4, 4, 33))
    assert np.array_equal(copy.is_free(x, y), room.is_free(x, y))
    assert copy.cost(x, y).tobytes() == room.cost(x, y).tobytes()


def test_costmap_roundtrip_keeps_unknown_and_intermediate_occupancy() -> None:
    data = np.array([[0, 50, 64], [65, 100, -1]], dtype=np.int16)
    costmap = basepose.Costmap.from_array(data, 0.1, origin=(-1.5, 2.25))
    copy = roundtrip(costmap)
    assert copy.occupancy.tolist() == data.tolist()
    assert copy.origin == (-1.5, 2.25) and copy.inflation_radius == 0.0


def test_costmap_roundtrip_of_a_real_nav2_map(maps_dir) -> None:  # type: ignore[no-untyped-def]
    costmap = basepose.Costmap.from_ros_map(maps_dir / "warehouse.yaml").inflate(0.3, 0.05)
    copy = roundtrip(costmap)
    assert copy.occupancy.tobytes() == costmap.occupancy.tobytes()
    assert copy.distance_field.tobytes() == costmap.distance_field.tobytes()
    assert (copy.origin, copy.resolution, copy.inflation_radius) == (
        costmap.origin,
        costmap.resolution,
        costmap.inflation_radius,
    )


def test_solution_roundtrip_keeps_every_field_and_the_trace(
    amigo: basepose.Robot, room: basepose.Costmap
) -> None:
    target = np.eye(4)
    target[:3, 3] = [1.2, 0.3, 0.8]
    solution = basepose.solve(
        amigo, target, costmap=room, free="yaw", options=basepose.SolverOptions(record=True)
    )
    assert solution.trace is not None and solution.costmap_queries > 0
    copy = roundtrip(solution)
    assert solution_fields(copy) == solution_fields(solution)
    assert copy.message == solution.message


def test_solution_of_a_fixed_base_roundtrip() -> None:
    arm = basepose.Robot.from_urdf(basepose.shipped_urdf("pr2"), "l_gripper_tool_frame", base="fixed")
    solution = basepose.solve(arm, arm.fk(arm.random_configuration(5)))
    copy = roundtrip(solution)
    assert copy.base_pose is None and solution_fields(copy) == solution_fields(solution)


def test_failed_solution_keeps_its_status(amigo: basepose.Robot) -> None:
    target = np.eye(4)
    target[:3, 3] = [1.0, 0.0, 5.0]  # far above any reach
    solution = basepose.solve(amigo, target)
    assert solution.status == "out_of_reach"
    assert solution_fields(roundtrip(solution)) == solution_fields(solution)


def test_batch_roundtrip_keeps_every_row(
    amigo: basepose.Robot, targets: np.ndarray, room: basepose.Costmap
) -> None:
    batch = basepose.solve_many(amigo, targets, options=basepose.SolverOptions(record=True))
    copy = roundtrip(batch)
    assert_same_batch(copy, batch)
    assert copy[5].trace is not None and len(copy[5].trace["error"]) > batch[5].iterations > 0
    on_map = basepose.solve_many(amigo, room_targets(), costmap=room, free="yaw")
    assert on_map.costmap_queries.min() > 0
    assert_same_batch(roundtrip(on_map), on_map)


def test_empty_batch_roundtrip(amigo: basepose.Robot) -> None:
    empty = basepose.solve_many(amigo, np.zeros((0, 4, 4)))
    copy = roundtrip(empty)
    assert len(copy) == 0 and copy.q.shape == (0, amigo.dof)


def test_concat_equals_one_batch(amigo: basepose.Robot, targets: np.ndarray) -> None:
    whole = basepose.solve_many(amigo, targets, free="yaw")
    parts = [basepose.solve_many(amigo, targets[a : a + 15], free="yaw") for a in range(0, 40, 15)]
    assert_same_batch(basepose.BatchSolution._concat(parts), whole)


def test_concat_refuses_mixed_robots_and_empty_lists(amigo: basepose.Robot, targets: np.ndarray) -> None:
    arm = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left", base="fixed")
    a = basepose.solve_many(amigo, targets[:2])
    b = basepose.solve_many(arm, targets[:2])
    with pytest.raises(basepose.InputError, match=r"parts\[1\] has dof"):
        basepose.BatchSolution._concat([a, b])
    with pytest.raises(basepose.InputError, match="at least one"):
        basepose.BatchSolution._concat([])
    with pytest.raises(basepose.InputError, match=r"parts\[0\] must be a basepose.BatchSolution"):
        basepose.BatchSolution._concat([a[0]])  # type: ignore[list-item]


def test_bad_columns_are_refused_by_name(amigo: basepose.Robot, targets: np.ndarray) -> None:
    constructor, (dof, base, columns) = basepose.solve_many(amigo, targets[:3]).__reduce__()
    broken = dict(columns)
    del broken["iterations"]
    with pytest.raises(basepose.InputError, match="iterations"):
        constructor(dof, base, broken)
    truncated = dict(columns, q=columns["q"][:2])
    with pytest.raises(basepose.InputError, match='"q" has shape'):
        constructor(dof, base, truncated)
    as_floats = dict(columns, restarts=columns["restarts"].astype(float))
    with pytest.raises(basepose.InputError, match="restarts"):
        constructor(dof, base, as_floats)


def test_columns_in_any_memory_layout_read_back_the_same(amigo: basepose.Robot, targets: np.ndarray) -> None:
    batch = basepose.solve_many(amigo, targets[:6], options=basepose.SolverOptions(record=True))
    constructor, (dof, base, columns) = batch.__reduce__()
    arrays = [name for name, value in columns.items() if isinstance(value, np.ndarray) and value.size]
    for layout in ("Fortran", "strided", "negative strides", "byteswapped", "read-only"):
        changed = {
            name: (layouts(value, value.dtype.type)[layout] if name in arrays else value)
            for name, value in columns.items()
        }
        assert_same_batch(constructor(dof, base, changed), batch)


def test_exceptions_pickle() -> None:
    error = roundtrip(basepose.InputError("targets[3]: bad"))
    assert type(error) is basepose.InputError and str(error) == "targets[3]: bad"


def test_a_forged_batch_pickle_cannot_claim_a_converged_nan(amigo: basepose.Robot) -> None:
    """The columns a BatchSolution unpickles from are checked: no converged row of NaN, no
    ``converged`` that the status contradicts."""

    rng = np.random.default_rng(3)
    targets = np.stack([amigo.fk(amigo.random_configuration(rng)) for _ in range(3)])
    batch = basepose.solve_many(amigo, targets)
    restore, (dof, base, columns) = batch.__reduce__()
    assert pickle.loads(pickle.dumps(batch)).q.tobytes() == batch.q.tobytes()
    forged = dict(columns, q=np.where(np.arange(dof) == 4, np.nan, columns["q"]))
    with pytest.raises(basepose.InputError, match=r"row 0: q\[4\] is NaN"):
        restore(dof, base, forged)
    flipped = dict(columns, converged=~columns["converged"])
    with pytest.raises(basepose.InputError, match=r"row 0: \"converged\" is"):
        restore(dof, base, flipped)
    for name in ("position_error", "joint_limit_cost"):
        bad = dict(columns, **{name: np.full_like(columns[name], np.inf)})
        with pytest.raises(basepose.InputError, match=name):
            restore(dof, base, bad)
