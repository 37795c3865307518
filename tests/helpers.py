"""Helpers the Python tests share: the random reachable task and an FK-based pose error.

Imported as ``from helpers import ...`` (pytest puts tests/ on sys.path); kept apart from
conftest.py, which only provides fixtures.
"""

from __future__ import annotations

import ast
import textwrap
from pathlib import Path
from typing import Any

import numpy as np

import basepose


def translation(x: float, y: float, z: float) -> np.ndarray:
    """The 4x4 pose of a pure translation."""
    pose = np.eye(4)
    pose[:3, 3] = [x, y, z]
    return pose


def rotation_log(r: np.ndarray) -> np.ndarray:
    """The rotation vector of a rotation matrix (small and moderate angles)."""
    skew = 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    sin = np.linalg.norm(skew)
    cos = np.clip(0.5 * (np.trace(r) - 1.0), -1.0, 1.0)
    return np.zeros(3) if sin < 1e-300 else skew * (np.arctan2(sin, cos) / sin)


def pose_error(robot: basepose.Robot, q: np.ndarray, target: np.ndarray) -> float:
    """|e| of the paper, computed here from FK, independently of the solver's own check."""
    tip = robot.fk(q)
    position = target[:3, 3] - tip[:3, 3]
    rotation = rotation_log(target[:3, :3] @ tip[:3, :3].T)
    return float(np.linalg.norm(np.concatenate([position, rotation])))


def random_reachable_targets(robot: basepose.Robot, count: int, seed: int) -> list[np.ndarray]:
    """FK of random configurations within limits, base within 1 m of the origin."""
    rng = np.random.default_rng(seed)
    targets = []
    while len(targets) < count:
        q = robot.random_configuration(rng)
        if np.hypot(q[0], q[1]) <= 1.0:
            targets.append(robot.fk(q))
    return targets


def layouts(array: np.ndarray, dtype: type = np.float64) -> dict[str, object]:
    """The same values in every memory layout numpy has, and as nested lists.

    C order, Fortran order, a strided view (every other element of a larger array), negative
    strides (a reversed view of a reversed copy), non-native byte order, float32 (for float
    arrays whose values it holds exactly) and a read-only view, all of ``dtype``. Every array
    input of basepose must read all of them as the same values.
    """
    array = np.asarray(array, dtype=dtype)
    spread = np.zeros(tuple(2 * n for n in array.shape), dtype=dtype)
    spread[tuple(slice(None, None, 2) for _ in array.shape)] = array
    flipped = np.flip(np.flip(array).copy())
    readonly = array.copy()
    readonly.flags.writeable = False
    out: dict[str, object] = {
        "C": np.ascontiguousarray(array),
        "Fortran": np.asfortranarray(array),
        "strided": spread[tuple(slice(None, None, 2) for _ in array.shape)],
        "negative strides": flipped,
        "byteswapped": array.astype(array.dtype.newbyteorder()),
        "read-only": readonly,
        "list": array.tolist(),
    }
    with np.errstate(over="ignore"):
        if array.dtype.kind == "f" and np.array_equal(array.astype(np.float32), array, equal_nan=True):
            out["float32"] = array.astype(np.float32)
    for name, value in out.items():
        assert np.array_equal(np.asarray(value, dtype=dtype), array, equal_nan=array.dtype.kind == "f"), name
    if array.ndim >= 2:
        assert not out["Fortran"].flags.c_contiguous  # type: ignore[union-attr]
    return out


def solution_fields(solution: basepose.Solution) -> dict[str, Any]:
    """Every field of a solution, floats as bytes so that equality means bit-identical."""
    trace = solution.trace
    return {
        "q": solution.q.tobytes(),
        "base_pose": None if solution.base_pose is None else solution.base_pose.tobytes(),
        "converged": solution.converged,
        "status": solution.status,
        "iterations": solution.iterations,
        "restarts": solution.restarts,
        "damped_iterations": solution.damped_iterations,
        "truncated_iterations": solution.truncated_iterations,
        "costmap_queries": solution.costmap_queries,
        "position_error": np.float64(solution.position_error).tobytes(),
        "rotation_error": np.float64(solution.rotation_error).tobytes(),
        "joint_limit_cost": np.float64(solution.joint_limit_cost).tobytes(),
        "min_distance": None
        if solution.min_distance is None
        else np.float64(solution.min_distance).tobytes(),
        "closest_pair": solution.closest_pair,
        "collision_queries": solution.collision_queries,
        "trace": None if trace is None else {k: v.tobytes() for k, v in trace.items()},
        "approach_path": None if solution.approach_path is None else solution.approach_path.tobytes(),
    }


def assert_same_batch(a: basepose.BatchSolution, b: basepose.BatchSolution) -> None:
    assert len(a) == len(b)
    for name in ("q", "converged", "iterations", "restarts", "costmap_queries", "collision_queries"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    for name in ("position_error", "rotation_error", "joint_limit_cost", "min_distance"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    assert (a.base_pose is None) == (b.base_pose is None)
    assert a.status == b.status
    assert a.closest_pair == b.closest_pair
    for i in range(len(a)):
        assert solution_fields(a[i]) == solution_fields(b[i]), i


def amigo_for_scenes(seed: int = 0) -> basepose.Robot:
    """The shipped AMIGO (left tip) for solves with a scene
    (:func:`basepose.scenarios.collision.amigo_for_scenes`)."""
    from basepose.scenarios.collision import amigo_for_scenes as for_scenes

    return for_scenes(seed)


def random_table(rng: np.random.Generator) -> basepose.Scene:
    """A box from the floor to a table top 0.5-0.9 m high, 0.8-1.6 m ahead of the origin."""
    depth, width, top = rng.uniform(0.4, 1.0), rng.uniform(0.6, 1.6), rng.uniform(0.5, 0.9)
    pose = np.eye(4)
    pose[:3, 3] = [rng.uniform(0.8, 1.6), rng.uniform(-0.5, 0.5), top / 2]
    scene = basepose.Scene()
    scene.add_box("table", [depth, width, top], pose)
    return scene


def contacts_within(
    robot: basepose.Robot, q: np.ndarray, scene: basepose.Scene, margin: float
) -> list[tuple[str, str, float]]:
    """What the final check of a scene solve must refuse, found by ``Robot.collisions``: a link
    closer than ``margin`` to an obstacle, or two links of the robot closer than 0 (touching)."""
    return [
        (c.a, c.b, c.distance)
        for c in robot.collisions(q, scene, margin=margin)
        if c.distance < (margin if c.obstacle else 0.0)
    ]


def saved_extents(figure: Any, path: Any, artists: list[Any]) -> tuple[Any, list[Any]]:
    """Saves ``figure`` with a plain ``figure.savefig(path)`` (the default bounding box, as a
    user would) and returns the figure's window extent and each artist's, as that save drew
    them (a text with a box: its box)."""
    figure.savefig(path)
    renderer = figure.canvas.get_renderer()
    extents = []
    for artist in artists:
        box = getattr(artist, "get_bbox_patch", lambda: None)()
        extents.append((box if box is not None else artist).get_window_extent(renderer))
    return figure.bbox, extents


def assert_inside(outer: Any, inner: Any, what: str) -> None:
    """``inner`` (a matplotlib Bbox) lies within ``outer`` (to a pixel)."""
    assert (
        inner.x0 >= outer.x0 - 1
        and inner.y0 >= outer.y0 - 1
        and inner.x1 <= outer.x1 + 1
        and inner.y1 <= outer.y1 + 1
    ), f"{what} at {inner.bounds} is not inside {outer.bounds}"


def documented_scene_file() -> str:
    """The example file of ``Scene.from_file``'s docstring (in the stub, which carries the native
    docstring that ``help()`` shows): the literal block after "A file with every key of the
    format::"."""
    stub = Path(basepose.__file__).parent / "_basepose.pyi"
    tree = ast.parse(stub.read_text())
    scene = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Scene")
    from_file = next(n for n in scene.body if isinstance(n, ast.FunctionDef) and n.name == "from_file")
    doc = ast.get_docstring(from_file) or ""
    _, marker, rest = doc.partition("A file with every key of the format::\n\n")
    assert marker, "Scene.from_file's docstring has no example file"
    block = []
    for line in rest.splitlines():
        if line and not line.startswith("    "):
            break
        block.append(line)
    return textwrap.dedent("\n".join(block)).strip() + "\n"


def write_shelf_mesh(package_dir: Path) -> None:
    """``package://my_world/meshes/shelf.stl`` of the documented example: a unit tetrahedron."""
    corners = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
    facets = "".join(
        "facet normal 0 0 0\nouter loop\n"
        + "".join("vertex {} {} {}\n".format(*corners[i]) for i in face)
        + "endloop\nendfacet\n"
        for face in [(0, 1, 2), (0, 2, 3), (0, 3, 1), (1, 2, 3)]
    )
    mesh = package_dir / "my_world" / "meshes" / "shelf.stl"
    mesh.parent.mkdir(parents=True)
    mesh.write_text(f"solid shelf\n{facets}endsolid shelf\n")
