"""The paper's baselines from Python: grid search (Yamazaki et al.) and population search
(Berenson et al.) find valid base poses, at many times the whole-body solve's iterations."""

from __future__ import annotations

import numpy as np
import pytest

import basepose


def can_on_a_table() -> np.ndarray:
    target = np.eye(4)
    target[:3, 3] = [1.5, 0.2, 0.8]
    return target


def table_legs(robot: basepose.Robot) -> basepose.Costmap:
    grid = np.zeros((100, 100), dtype=bool)  # 5 m x 5 m from (-1, -2.5)
    for x, y in [(1.7, -0.2), (1.7, 0.6), (2.3, -0.2), (2.3, 0.6)]:  # legs of a desk
        row, col = int((y + 2.5) / 0.05), int((x + 1.0) / 0.05)
        grid[row : row + 1, col : col + 1] = True
    return basepose.Costmap.from_array(grid, 0.05, origin=(-1.0, -2.5)).inflate(robot, 0.05)


@pytest.mark.parametrize("search", [basepose.grid_search, basepose.population_search])
def test_a_baseline_finds_a_valid_verified_base_pose(amigo, search) -> None:
    costmap = table_legs(amigo)
    target = can_on_a_table()
    result = search(amigo, target, costmap=costmap)
    assert result.valid
    assert costmap.is_free(*result.base_pose[:2])
    tip = amigo.fk(result.q)
    np.testing.assert_allclose(tip[:3, 3], target[:3, 3], atol=1e-5)
    assert amigo.within_limits(result.q)
    assert result.ik_iterations >= result.ik_calls > 1 and result.costmap_queries > 0


@pytest.mark.parametrize("search", [basepose.grid_search, basepose.population_search])
def test_a_baseline_takes_at_least_ten_times_the_iterations_of_one_whole_body_solve(amigo, search) -> None:
    costmap = table_legs(amigo)
    target = can_on_a_table()
    ours = basepose.solve(amigo, target, costmap=costmap)
    theirs = search(amigo, target, costmap=costmap)
    assert ours.converged and theirs.valid
    assert theirs.ik_iterations >= 10 * ours.iterations
    print(f"{search.__name__}: {theirs.ik_iterations} arm-IK iterations vs {ours.iterations}")


def test_an_unreachable_target_is_reported_invalid(amigo) -> None:
    target = np.eye(4)
    target[:3, 3] = [1.0, 0.0, 4.0]
    result = basepose.grid_search(amigo, target, options=basepose.GridSearchOptions(restarts=2))
    assert not result.valid and np.all(np.isnan(result.base_pose)) and result.q.size == 0


def test_bad_baseline_options_are_named(amigo) -> None:
    with pytest.raises(basepose.InputError, match="'manipulability', 'joint_limits'"):
        basepose.grid_search(amigo, can_on_a_table(), options=basepose.GridSearchOptions(score="speed"))
    with pytest.raises(basepose.InputError, match="cell_size"):
        basepose.grid_search(amigo, can_on_a_table(), options=basepose.GridSearchOptions(cell_size=0.0))
    with pytest.raises(basepose.InputError, match="population"):
        basepose.population_search(
            amigo, can_on_a_table(), options=basepose.PopulationSearchOptions(population=0)
        )


def test_the_whole_body_solve_counts_its_costmap_queries(amigo) -> None:
    costmap = table_legs(amigo)
    solution = basepose.solve(amigo, can_on_a_table(), costmap=costmap)
    assert solution.costmap_queries >= solution.iterations
    assert basepose.solve(amigo, can_on_a_table()).costmap_queries == 0
