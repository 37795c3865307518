"""The Python face of basepose.Robot: constructors, properties, numpy in and out."""

from __future__ import annotations

import threading
from pathlib import Path

import numpy as np
import pytest

import basepose

AMIGO_LEFT = "amigo/grippoint_left"


def test_planar_base_dofs_come_first(amigo: basepose.Robot) -> None:
    assert amigo.dof == 11
    assert amigo.joint_names[:4] == ["base_x", "base_y", "base_theta", "torso_joint"]
    assert amigo.base == "planar"
    assert amigo.root_link == "amigo/base_link"
    assert amigo.tip_link == AMIGO_LEFT


def test_limits_are_float64_arrays_with_inf_where_unbounded(amigo: basepose.Robot) -> None:
    for limits in (amigo.lower, amigo.upper):
        assert limits.dtype == np.float64 and limits.shape == (11,)
    assert np.all(np.isinf(amigo.lower[:3])) and np.all(np.isinf(amigo.upper[:3]))
    assert amigo.lower[3] == pytest.approx(0.09) and amigo.upper[3] == pytest.approx(0.4)
    assert np.all(amigo.lower <= amigo.upper)


def test_fk_and_jacobian_shapes_and_types(amigo: basepose.Robot) -> None:
    q = amigo.mid_configuration()
    pose = amigo.fk(q)
    jacobian = amigo.jacobian(q)
    assert pose.shape == (4, 4) and pose.dtype == np.float64
    assert jacobian.shape == (6, 11) and jacobian.dtype == np.float64
    np.testing.assert_allclose(pose[3], [0, 0, 0, 1])
    np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)


def test_fk_accepts_lists_and_integer_arrays(amigo: basepose.Robot) -> None:
    q = amigo.mid_configuration()
    np.testing.assert_array_equal(amigo.fk(list(q)), amigo.fk(q))
    # All zeros puts the torso below its range: fine for FK (limits bound the solver, not FK).
    zeros = np.zeros(11, dtype=np.int64)
    np.testing.assert_array_equal(amigo.fk(zeros), amigo.fk(np.zeros(11)))


def test_moving_the_base_moves_the_tip_rigidly(amigo: basepose.Robot) -> None:
    q = amigo.mid_configuration()
    moved = q.copy()
    moved[:3] = [1.5, -0.5, np.pi / 2]
    rotation = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    base = np.eye(4)
    base[:3, :3] = rotation
    base[:3, 3] = [1.5, -0.5, 0.0]
    np.testing.assert_allclose(amigo.fk(moved), base @ amigo.fk(q), atol=1e-12)


def test_fixed_base_is_the_arm_chain_alone() -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), AMIGO_LEFT, base="fixed")
    assert robot.dof == 8 and robot.joint_names[0] == "torso_joint"
    assert robot.base == "fixed"


def test_from_urdf_takes_a_path_a_string_path_or_xml() -> None:
    path = basepose.shipped_urdf("pr2")
    by_path = basepose.Robot.from_urdf(path, "l_gripper_tool_frame")
    by_str = basepose.Robot.from_urdf(str(path), "l_gripper_tool_frame")
    by_xml = basepose.Robot.from_urdf(Path(path).read_text(), "l_gripper_tool_frame")
    q = by_path.mid_configuration()
    for robot in (by_str, by_xml):
        np.testing.assert_array_equal(robot.fk(q), by_path.fk(q))


def test_soft_limits_are_tighter_on_pr2() -> None:
    path = basepose.shipped_urdf("pr2")
    hard = basepose.Robot.from_urdf(path, "r_gripper_tool_frame")
    soft = basepose.Robot.from_urdf(path, "r_gripper_tool_frame", soft_limits=True)
    assert np.all(soft.lower >= hard.lower) and np.all(soft.upper <= hard.upper)
    assert np.sum((soft.lower > hard.lower) | (soft.upper < hard.upper)) >= 4


def test_random_configuration_is_seeded_and_within_limits(amigo: basepose.Robot) -> None:
    a = amigo.random_configuration(np.random.default_rng(5))
    b = amigo.random_configuration(5)
    np.testing.assert_array_equal(a, b)
    for seed in range(50):
        q = amigo.random_configuration(np.random.default_rng(seed), base_x=(2.0, 3.0), base_y=(0.0, 0.5))
        assert amigo.within_limits(q)
        assert 2.0 <= q[0] <= 3.0 and 0.0 <= q[1] <= 0.5 and -np.pi <= q[2] <= np.pi
    # The ranges may be any array-like of two numbers, and are checked.
    from_arrays = amigo.random_configuration(7, base_x=np.array([2.0, 3.0]), base_y=[0.0, 0.5])
    np.testing.assert_array_equal(
        from_arrays, amigo.random_configuration(7, base_x=(2.0, 3.0), base_y=(0.0, 0.5))
    )
    with pytest.raises(basepose.InputError, match="base_x"):
        amigo.random_configuration(7, base_x=(3.0, 2.0))


def test_mid_configuration_is_within_limits(amigo: basepose.Robot) -> None:
    q = amigo.mid_configuration()
    assert amigo.within_limits(q)
    np.testing.assert_array_equal(q[:3], 0.0)


def test_a_robot_is_shared_between_threads(amigo: basepose.Robot) -> None:
    rng = np.random.default_rng(0)
    configurations = [amigo.random_configuration(rng) for _ in range(200)]
    expected = [amigo.fk(q) for q in configurations]
    results: dict[int, list[np.ndarray]] = {}

    def work(index: int) -> None:
        results[index] = [amigo.fk(q) for q in configurations]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert sorted(results) == [0, 1, 2, 3], "a thread failed before storing its poses"
    for poses in results.values():
        for pose, reference in zip(poses, expected, strict=True):
            np.testing.assert_array_equal(pose, reference)


def test_repr_names_the_robot(amigo: basepose.Robot) -> None:
    assert repr(amigo) == 'Robot(name="amigo", tip="amigo/grippoint_left", dof=11, base="planar")'


def test_shipped_urdf_lists_the_valid_names() -> None:
    with pytest.raises(basepose.InputError, match="amigo, pr2"):
        basepose.shipped_urdf("nao")
