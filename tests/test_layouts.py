"""Every array input reads the same values in every memory layout (C, Fortran, strided, negative
strides, byte-swapped, float32, read-only, nested lists): a Fortran-ordered pose must not be read
as its transpose."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import layouts

import basepose


@pytest.fixture(scope="module")
def room() -> basepose.Costmap:
    grid = np.zeros((80, 100), dtype=np.int8)
    grid[30:40, 60:75] = 100
    return basepose.Costmap.from_array(grid, 0.05, origin=(-2.0, -2.0))


@pytest.fixture(scope="module")
def target(amigo) -> np.ndarray:
    # A rotation that is not symmetric and a translation: its transpose is another pose entirely.
    q = amigo.mid_configuration()
    q[:3] = [0.3, -0.2, 0.7]
    q[4] += 0.4
    return amigo.fk(q)


def test_solve_reads_target_and_q0_in_every_layout(amigo, target) -> None:
    q0 = amigo.mid_configuration() + 0.01
    reference = basepose.solve(amigo, target, q0)
    assert reference.converged
    for name, value in layouts(target).items():
        solution = basepose.solve(amigo, value, q0)
        np.testing.assert_array_equal(solution.q, reference.q, err_msg=name)
    for name, value in layouts(q0).items():
        solution = basepose.solve(amigo, target, value)
        np.testing.assert_array_equal(solution.q, reference.q, err_msg=name)


def test_a_fortran_ordered_pose_is_not_its_transpose(amigo, target) -> None:
    solution = basepose.solve(amigo, np.asfortranarray(target))
    assert solution.converged
    np.testing.assert_allclose(amigo.fk(solution.q), target, atol=1e-5)


def test_solve_many_reads_targets_and_q0_in_every_layout(amigo, target) -> None:
    targets = np.stack([target, amigo.fk(amigo.mid_configuration())])
    q0 = np.stack([amigo.mid_configuration(), amigo.mid_configuration() + 0.02])
    reference = basepose.solve_many(amigo, targets, q0, threads=1)
    assert reference.converged.all()
    for name, value in layouts(targets).items():
        batch = basepose.solve_many(amigo, value, q0, threads=1)
        np.testing.assert_array_equal(batch.q, reference.q, err_msg=name)
    for name, value in layouts(q0).items():
        batch = basepose.solve_many(amigo, targets, value, threads=1)
        np.testing.assert_array_equal(batch.q, reference.q, err_msg=name)
    for name, value in layouts(q0[1]).items():
        batch = basepose.solve_many(amigo, targets[:1], value, threads=1)
        np.testing.assert_array_equal(batch.q[0], basepose.solve(amigo, target, q0[1]).q, err_msg=name)


def test_robot_methods_read_q_in_every_layout(amigo) -> None:
    q = amigo.mid_configuration() + np.linspace(-0.1, 0.1, amigo.dof)
    for name, value in layouts(q).items():
        np.testing.assert_array_equal(amigo.fk(value), amigo.fk(q), err_msg=name)
        np.testing.assert_array_equal(amigo.jacobian(value), amigo.jacobian(q), err_msg=name)
        assert amigo.within_limits(value) == amigo.within_limits(q), name


def test_baselines_read_the_target_in_every_layout(amigo, target) -> None:
    reference = basepose.grid_search(
        amigo, target, options=basepose.GridSearchOptions(restarts=2, half_width=0.6)
    )
    for name, value in layouts(target).items():
        result = basepose.grid_search(
            amigo, value, options=basepose.GridSearchOptions(restarts=2, half_width=0.6)
        )
        assert result.ik_iterations == reference.ik_iterations, name
        np.testing.assert_array_equal(result.base_pose, reference.base_pose, err_msg=name)
    population = basepose.population_search(
        amigo, target, options=basepose.PopulationSearchOptions(population=8, max_generations=2)
    )
    for name, value in layouts(target).items():
        result = basepose.population_search(
            amigo, value, options=basepose.PopulationSearchOptions(population=8, max_generations=2)
        )
        assert result.ik_iterations == population.ik_iterations, name


def test_inflate_reads_a_polygon_in_every_layout(room) -> None:
    polygon = np.array([[0.4, 0.1], [-0.3, 0.25], [-0.35, -0.2], [0.2, -0.4]])
    radius = room.inflate(polygon).inflation_radius
    assert radius == pytest.approx(np.hypot(polygon[:, 0], polygon[:, 1]).max())
    for name, value in layouts(polygon).items():
        assert room.inflate(value).inflation_radius == radius, name


def test_costmap_queries_read_points_in_every_layout(room) -> None:
    inflated = room.inflate(0.2)
    xs = np.array([[-1.0, 0.5, 1.2], [1.0, 1.3, -1.9]])
    ys = np.array([[0.0, -0.3, 0.1], [-0.25, -0.1, 1.9]])
    for query in (inflated.is_free, inflated.distance, inflated.cost):
        reference = query(xs, ys)
        assert reference.shape == xs.shape
        for name, value in layouts(xs).items():
            np.testing.assert_array_equal(query(value, ys), reference, err_msg=name)
        for name, value in layouts(ys).items():
            np.testing.assert_array_equal(query(xs, value), reference, err_msg=name)
    start, end = np.array([-1.5, 0.0]), np.array([1.5, -0.2])
    fraction = inflated.free_fraction(start, end)
    for name, value in layouts(end).items():
        assert inflated.free_fraction(start, value) == fraction, name


def test_from_array_reads_grids_in_every_layout(room) -> None:
    flags = room.occupancy == 100
    for dtype, grid in ((np.int8, room.occupancy), (np.int64, room.occupancy), (np.bool_, flags)):
        for name, value in layouts(grid, dtype).items():
            costmap = basepose.Costmap.from_array(value, 0.05, origin=(-2.0, -2.0))
            np.testing.assert_array_equal(costmap.occupancy, room.occupancy, err_msg=f"{dtype} {name}")
            np.testing.assert_array_equal(costmap.distance_field, room.distance_field, err_msg=name)


def test_other_small_inputs_read_in_every_layout(amigo, room, target) -> None:
    inflated = room.inflate(0.2)
    pose = basepose.initial_pose(inflated, np.array([0.6, -0.3])).pose
    for name, value in layouts(np.array([0.6, -0.3])).items():
        np.testing.assert_array_equal(basepose.initial_pose(inflated, value).pose, pose, err_msg=name)
    weights = np.linspace(1.0, 2.0, amigo.dof)
    reference = basepose.solve(amigo, target, options=basepose.SolverOptions(weights=weights)).q
    for name, value in layouts(weights).items():
        np.testing.assert_array_equal(
            basepose.solve(amigo, target, options=basepose.SolverOptions(weights=value)).q,
            reference,
            err_msg=name,
        )
    box = np.array([-0.5, 0.25])
    draw = amigo.random_configuration(7, base_x=box)
    for name, value in layouts(box).items():
        np.testing.assert_array_equal(amigo.random_configuration(7, base_x=value), draw, err_msg=name)


def test_collision_queries_read_q_in_every_layout(amigo) -> None:
    scene = basepose.Scene()
    scene.add_box(
        "table", (0.8, 1.2, 0.05), np.array([[1, 0, 0, 0.9], [0, 1, 0, 0.1], [0, 0, 1, 0.75], [0, 0, 0, 1.0]])
    )
    q = amigo.mid_configuration() + np.linspace(-0.1, 0.1, amigo.dof)
    contacts = [(c.a, c.b, c.distance) for c in amigo.collisions(q, scene, margin=0.5)]
    assert contacts
    nearest = amigo.min_distance(q, scene)
    gradient = amigo.distance_gradient(q, nearest)
    poses = [s.pose for s in amigo.collision_shapes(q)]
    for name, value in layouts(q).items():
        assert [(c.a, c.b, c.distance) for c in amigo.collisions(value, scene, margin=0.5)] == contacts, name
        assert amigo.in_collision(value, scene, margin=0.5) == amigo.in_collision(q, scene, margin=0.5), name
        assert amigo.min_distance(value, scene).distance == nearest.distance, name
        np.testing.assert_array_equal(amigo.distance_gradient(value, nearest), gradient, err_msg=name)
        for mine, theirs in zip(poses, amigo.collision_shapes(value), strict=True):
            np.testing.assert_array_equal(theirs.pose, mine, err_msg=name)


def test_scene_inputs_read_in_every_layout(tmp_path) -> None:
    # A rotation that is not symmetric: a pose read as its transpose is another pose.
    pose = np.eye(4)
    pose[:3, :3] = [[0.0, -0.8, 0.6], [1.0, 0.0, 0.0], [0.0, 0.6, 0.8]]
    pose[:3, 3] = [1.0, -0.5, 0.3]
    size = np.array([0.3, 0.2, 0.1])
    (tmp_path / "cube.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 1 2 6\nf 3 4 8\n"
    )
    scale = np.array([0.5, 0.25, 0.125])
    for name, value in layouts(pose).items():
        scene = basepose.Scene()
        scene.add_box("box", size, value)
        scene.add_sphere("ball", 0.1, value)
        scene.add_mesh("mesh", tmp_path / "cube.obj", value, scale=scale)
        for shape in scene.shapes():
            np.testing.assert_allclose(shape.pose, pose, atol=1e-15, err_msg=name)
    for name, value in layouts(size).items():
        scene = basepose.Scene()
        scene.add_box("box", value, pose)
        assert scene["box"][0].dimensions == size.tolist(), name
    for name, value in layouts(scale).items():
        scene = basepose.Scene()
        scene.add_mesh("mesh", tmp_path / "cube.obj", pose, scale=value)
        np.testing.assert_allclose(scene["mesh"][0].vertices.max(axis=0), scale, err_msg=name)
    scene = basepose.Scene()
    scene.add_box("box", size, pose)
    z_range, extent = np.array([0.0, 0.35]), np.array([0.0, 2.0, -1.5, 0.5])
    reference = scene.to_costmap(0.05, z_range=z_range, extent=extent).occupancy
    for name, value in layouts(z_range).items():
        np.testing.assert_array_equal(
            scene.to_costmap(0.05, z_range=value, extent=extent).occupancy, reference, err_msg=name
        )
    for name, value in layouts(extent).items():
        np.testing.assert_array_equal(
            scene.to_costmap(0.05, z_range=z_range, extent=value).occupancy, reference, err_msg=name
        )
