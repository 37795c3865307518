"""Concave mesh obstacles: ``Scene.add_mesh(..., concave=...)`` and the scene files' ``concave`` key.

A cabinet (thick walls, one compartment open to the front) is generated as one closed triangle
mesh. Its decomposition must cover every triangle, never be farther from a probe than coal's exact
mesh distance (BVH of the triangles) by more than 1e-6 m, and hold a point inside a wall.
"""

from __future__ import annotations

import itertools
import pickle
import struct
import subprocess
import sys
import time
from pathlib import Path

import coal
import numpy as np
import pytest

import basepose

# The cabinet: depth along x (open at x = 0, back wall at x = DEPTH), width along y, height along z.
DEPTH, WIDTH, HEIGHT, WALL = 0.5, 0.6, 0.8, 0.04
PROBE = """<robot name="probe">
  <link name="base_link"/>
  <joint name="lift" type="prismatic">
    <parent link="base_link"/><child link="probe"/><axis xyz="0 0 1"/>
    <limit lower="-5" upper="5" effort="1" velocity="1"/>
  </joint>
  <link name="probe"><collision><geometry>{geometry}</geometry></collision></link>
</robot>"""


def cabinet_triangles() -> np.ndarray:
    """The cabinet's closed surface as triangles (n, 3, 3), outward wound: the boundary faces of
    a 2x3x3 grid of cells with the front middle cell empty."""
    xs = [0.0, DEPTH - WALL, DEPTH]
    ys = [-WIDTH / 2, -WIDTH / 2 + WALL, WIDTH / 2 - WALL, WIDTH / 2]
    zs = [0.0, WALL, HEIGHT - WALL, HEIGHT]
    planes = (xs, ys, zs)

    def solid(cell: tuple[int, int, int]) -> bool:
        inside = all(0 <= c < len(p) - 1 for c, p in zip(cell, planes, strict=True))
        return inside and cell != (0, 1, 1)

    triangles = []
    for cell in itertools.product(range(2), range(3), range(3)):
        if not solid(cell):
            continue
        for axis, side in itertools.product(range(3), (0, 1)):
            neighbour = list(cell)
            neighbour[axis] += 1 if side else -1
            if solid(tuple(neighbour)):  # type: ignore[arg-type]
                continue
            u, v = (axis + 1) % 3, (axis + 2) % 3
            corner = [planes[k][cell[k]] for k in range(3)]
            corner[axis] = planes[axis][cell[axis] + side]
            quad = []
            for du, dv in ((0, 0), (1, 0), (1, 1), (0, 1)):
                p = list(corner)
                p[u] = planes[u][cell[u] + du]
                p[v] = planes[v][cell[v] + dv]
                quad.append(p)
            if not side:  # the outward normal is -axis: reverse the winding
                quad.reverse()
            triangles += [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]]
    return np.array(triangles, dtype=np.float64)


def write_stl(path: Path, triangles: np.ndarray) -> Path:
    with path.open("wb") as f:
        f.write(b"\0" * 80 + struct.pack("<I", len(triangles)))
        for t in triangles:
            f.write(struct.pack("<12fH", 0, 0, 0, *t.ravel(), 0))
    return path


@pytest.fixture
def cabinet(tmp_path: Path) -> Path:
    return write_stl(tmp_path / "cabinet.stl", cabinet_triangles())


def pieces(scene: basepose.Scene, name: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """Each piece's outward planes (normals, offsets) in the map frame."""
    out = []
    for shape in scene[name]:
        assert shape.kind == "mesh" and shape.vertices is not None and shape.triangles is not None
        pose = shape.pose
        v = shape.vertices @ pose[:3, :3].T + pose[:3, 3]
        a, b, c = (v[shape.triangles[:, k]] for k in range(3))
        n = np.cross(b - a, c - a)
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        d = np.einsum("ij,ij->i", n, a)
        outward = np.einsum("ij,j->i", n, v.mean(axis=0)) < d
        n[~outward], d[~outward] = -n[~outward], -d[~outward]
        out.append((n, d))
    return out


def inside_any(planes: list[tuple[np.ndarray, np.ndarray]], points: np.ndarray, tol: float) -> np.ndarray:
    inside = np.zeros(len(points), dtype=bool)
    for n, d in planes:
        inside |= (points @ n.T - d).max(axis=1) <= tol
    return inside


def triangle_samples(triangles: np.ndarray, per_side: int) -> np.ndarray:
    weights = [(i / per_side, j / per_side) for i in range(per_side + 1) for j in range(per_side + 1 - i)]
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    return np.concatenate([a + u * (b - a) + v * (c - a) for u, v in weights])


def test_the_cabinet_mesh_is_closed_and_concave(cabinet: Path) -> None:
    triangles = cabinet_triangles()
    volume = abs(np.einsum("ij,ij->i", triangles[:, 0], np.cross(triangles[:, 1], triangles[:, 2])).sum()) / 6
    compartment = (DEPTH - WALL) * (WIDTH - 2 * WALL) * (HEIGHT - 2 * WALL)
    assert volume == pytest.approx(DEPTH * WIDTH * HEIGHT - compartment, rel=1e-9)


def test_auto_and_true_decompose_the_cabinet_and_false_takes_the_hull(cabinet: Path) -> None:
    scene = basepose.Scene()
    scene.add_mesh("hull", cabinet, np.eye(4), concave=False)
    scene.add_mesh("auto", cabinet, np.eye(4))
    scene.add_mesh("true", cabinet, np.eye(4), concave=True)
    assert len(scene["hull"]) == 1
    assert 5 <= len(scene["auto"]) <= 256
    assert len(scene["true"]) == len(scene["auto"]) > 1
    for a, b in zip(scene["auto"], scene["true"], strict=True):
        np.testing.assert_array_equal(a.vertices, b.vertices)
    with pytest.raises(basepose.InputError, match=r"concave must be True, False or \"auto\", got 'yes'"):
        scene.add_mesh("bad", cabinet, np.eye(4), concave="yes")  # type: ignore[arg-type]


def test_a_convex_closed_mesh_stays_one_hull_with_auto(tmp_path: Path) -> None:
    box = cabinet_triangles()[:0]
    corners = np.array(list(itertools.product((0.0, 1.0), repeat=3)))
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    box = np.array([[corners[f[0]], corners[f[k]], corners[f[k + 1]]] for f in faces for k in (1, 2)])
    path = write_stl(tmp_path / "cube.stl", box)
    scene = basepose.Scene()
    scene.add_mesh("cube", path, np.eye(4))
    assert len(scene["cube"]) == 1


def test_the_pieces_cover_every_triangle_and_a_wall_is_solid(cabinet: Path) -> None:
    scene = basepose.Scene()
    pose = np.eye(4)
    pose[:3, 3] = [1.0, 0.2, 0.1]
    scene.add_mesh("cabinet", cabinet, pose, concave=True)
    planes = pieces(scene, "cabinet")
    triangles = (
        cabinet_triangles().astype(np.float32).astype(np.float64) + pose[:3, 3]
    )  # as the STL holds them
    samples = triangle_samples(triangles, 20)
    covered = inside_any(planes, samples, 1e-9)
    assert covered.all(), f"{(~covered).sum()} of {len(samples)} surface samples outside every piece"
    # Points in the middle of each wall (half a wall from either face) are inside a piece.
    o = pose[:3, 3]
    walls = np.array(
        [
            [DEPTH - WALL / 2, 0.0, HEIGHT / 2],  # back
            [DEPTH / 2, -WIDTH / 2 + WALL / 2, HEIGHT / 2],  # sides
            [DEPTH / 2, WIDTH / 2 - WALL / 2, HEIGHT / 2],
            [DEPTH / 2, 0.0, WALL / 2],  # bottom and top
            [DEPTH / 2, 0.0, HEIGHT - WALL / 2],
        ]
    )
    assert inside_any(planes, walls + o, 0.0).all()
    # The compartment's middle is in no piece (the hull would hold it).
    middle = np.array([[(DEPTH - WALL) / 2, 0.0, HEIGHT / 2]]) + o
    assert not inside_any(planes, middle, 0.0).any()


def probe(geometry: str) -> basepose.Robot:
    return basepose.Robot.from_urdf(PROBE.format(geometry=geometry), "probe")


def coal_cabinet(pose: np.ndarray) -> tuple[coal.BVHModelOBBRSS, coal.Transform3s]:
    triangles = cabinet_triangles()
    model = coal.BVHModelOBBRSS()
    model.beginModel(len(triangles), 3 * len(triangles))
    for t in triangles:
        model.addTriangle(t[0], t[1], t[2])
    model.endModel()
    return model, coal.Transform3s(pose[:3, :3], pose[:3, 3])


@pytest.mark.parametrize("geometry", ['<sphere radius="0.02"/>', '<box size="0.05 0.08 0.03"/>'])
def test_distances_are_never_above_coals_exact_mesh_distance(cabinet: Path, geometry: str) -> None:
    scene = basepose.Scene()
    pose = np.eye(4)
    pose[:3, 3] = [1.0, 0.0, 0.0]
    scene.add_mesh("cabinet", cabinet, pose, concave=True)
    hull_scene = basepose.Scene()
    hull_scene.add_mesh("cabinet", cabinet, pose, concave=False)
    robot = probe(geometry)
    mesh, mesh_pose = coal_cabinet(pose)
    shape = coal.Sphere(0.02) if "sphere" in geometry else coal.Box(0.05, 0.08, 0.03)
    rng = np.random.default_rng(7)
    gaps, hull_worse, started = [], 0, time.perf_counter()
    queries = 0
    for _ in range(400):
        x, y, z = rng.uniform([0.8, -0.45, -0.1], [1.65, 0.45, 0.9])
        theta = rng.uniform(-np.pi, np.pi)
        q = np.array([x, y, theta, z])
        contact = robot.min_distance(q, scene)
        queries += 1
        assert contact is not None
        c, s = np.cos(theta), np.sin(theta)
        probe_pose = coal.Transform3s(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]), np.array([x, y, z]))
        result = coal.DistanceResult()
        exact = coal.distance(shape, probe_pose, mesh, mesh_pose, coal.DistanceRequest(), result)
        if exact <= 0:
            continue  # touching the surface: the pieces must report contact too
        assert contact.distance <= exact + 1e-6, (q, contact.distance, exact)
        gaps.append(exact - contact.distance)
        hull = robot.min_distance(q, hull_scene)
        assert hull is not None
        hull_worse += hull.distance < contact.distance - 1e-3
    elapsed = (time.perf_counter() - started) / queries
    gaps_array = np.array(gaps)
    print(
        f"\n{geometry}: {len(gaps)} probes outside the mesh; exact minus decomposed distance: "
        f"median {np.median(gaps_array):.2e} m, 95th percentile {np.percentile(gaps_array, 95):.2e} m, "
        f"max {gaps_array.max():.2e} m; the hull was nearer by >1 mm at {hull_worse}; "
        f"{elapsed * 1e6:.0f} us per min_distance over {len(scene['cabinet'])} pieces"
    )
    assert hull_worse > 0
    assert np.median(gaps_array) < 0.01


def test_a_probe_inside_a_wall_penetrates(cabinet: Path) -> None:
    scene = basepose.Scene()
    scene.add_mesh("cabinet", cabinet, np.eye(4), concave=True)
    robot = probe('<sphere radius="0.005"/>')
    # In the middle of the back wall and of the bottom wall.
    for x, z in ((DEPTH - WALL / 2, HEIGHT / 2), (DEPTH / 2, WALL / 2)):
        contact = robot.min_distance(np.array([x, 0.0, 0.0, z]), scene)
        assert contact is not None and contact.distance < -0.005, (x, z, contact)
    # In the compartment the probe is free, by about its distance to the nearest wall.
    contact = robot.min_distance(np.array([(DEPTH - WALL) / 2, 0.0, 0.0, HEIGHT / 2]), scene)
    assert contact is not None and contact.distance > 0.1


def test_the_scene_file_round_trips_the_choice(cabinet: Path, tmp_path: Path) -> None:
    scene = basepose.Scene()
    scene.add_mesh("true", cabinet, np.eye(4), concave=True)
    scene.add_mesh("false", cabinet, np.eye(4), concave=False)
    scene.add_mesh("auto", cabinet, np.eye(4))
    path = tmp_path / "scene.yaml"
    scene.to_file(path, format="basepose")  # the format that names mesh files and keeps the choice
    text = path.read_text()
    assert text.count("cabinet.stl") == 3, text
    assert "concave: true" in text and "concave: false" in text and text.count("concave") == 2
    again = basepose.Scene.from_file(path)
    for name in ("true", "false", "auto"):
        assert len(again[name]) == len(scene[name])
        for a, b in zip(again[name], scene[name], strict=True):
            np.testing.assert_array_equal(a.vertices, b.vertices)
    assert again.to_yaml() == scene.to_yaml()
    copy = pickle.loads(pickle.dumps(scene))
    assert [len(copy[n]) for n in ("true", "false", "auto")] == [
        len(scene[n]) for n in ("true", "false", "auto")
    ]


def test_a_bad_concave_key_names_its_place(cabinet: Path, tmp_path: Path) -> None:
    path = tmp_path / "scene.yaml"
    path.write_text(
        f"objects:\n  - id: c\n    meshes: [{{resource: {str(cabinet)!r}, concave: maybe}}]\n"
        "    mesh_poses: [{position: [0, 0, 0], orientation: [0, 0, 0, 1]}]\n"
    )
    with pytest.raises(basepose.InputError, match=r"meshes\[0\]\.concave: must be true, false or auto"):
        basepose.Scene.from_file(path)


def test_the_decomposition_is_the_same_bits_in_another_process(cabinet: Path) -> None:
    code = (
        "import sys, numpy as np, basepose\n"
        "s = basepose.Scene()\n"
        "s.add_mesh('c', sys.argv[1], np.eye(4), concave=True)\n"
        "print(b''.join(p.vertices.tobytes() for p in s['c']).hex())\n"
    )
    runs = [
        subprocess.run(
            [sys.executable, "-c", code, str(cabinet)], capture_output=True, text=True, check=True
        ).stdout
        for _ in range(2)
    ]
    scene = basepose.Scene()
    scene.add_mesh("c", cabinet, np.eye(4), concave=True)
    here = b"".join(p.vertices.tobytes() for p in scene["c"]).hex()  # type: ignore[union-attr]
    assert runs[0] == runs[1] == here + "\n"


def test_crafted_meshes_stay_bounded(tmp_path: Path) -> None:
    # 400 separate tetrahedra on a grid: decomposed within the piece cap, in bounded time.
    tetra = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64) * 0.01
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    triangles = np.array(
        [
            [tetra[i] + [0.03 * a, 0.03 * b, 0.0] for i in f]
            for a in range(20)
            for b in range(20)
            for f in faces
        ]
    )
    path = write_stl(tmp_path / "grid.stl", triangles)
    scene = basepose.Scene()
    started = time.perf_counter()
    scene.add_mesh("grid", path, np.eye(4), concave=True)
    elapsed = time.perf_counter() - started
    print(f"\n400 tetrahedra: {len(scene['grid'])} pieces in {elapsed:.2f} s")
    assert 1 < len(scene["grid"]) <= 256 and elapsed < 30
    samples = triangle_samples(triangles.astype(np.float32).astype(np.float64), 4)  # as the STL holds them
    assert inside_any(pieces(scene, "grid"), samples, 1e-9).all()
    # More triangles than a concave mesh may have: refused by name at once (auto: the hull).
    many = np.repeat(triangles[:4], 50_001, axis=0)
    big = write_stl(tmp_path / "many.stl", many)
    started = time.perf_counter()
    with pytest.raises(basepose.InputError, match=r"many\.stl.*200004 triangles are more than the 200000"):
        scene.add_mesh("many", big, np.eye(4), concave=True)
    scene.add_mesh("many", big, np.eye(4))
    assert len(scene["many"]) == 1 and time.perf_counter() - started < 30
    # Triangles that each span the whole mesh: refused before V-HACD maps them to its voxels.
    soup = np.random.default_rng(3).uniform(0.0, 1.0, (3000, 3, 3))
    wide = write_stl(tmp_path / "soup.stl", soup)
    started = time.perf_counter()
    with pytest.raises(basepose.InputError, match=r"soup\.stl.* sample points, more than 4000000"):
        scene.add_mesh("soup", wide, np.eye(4), concave=True)
    scene.add_mesh("soup", wide, np.eye(4))  # auto: not closed, the hull
    assert len(scene["soup"]) == 1 and time.perf_counter() - started < 10


# The cabinet for the robots: its opening faces the robot at the origin, 0.45 m to 1.25 m high.
CABINET_POSE = np.eye(4)
CABINET_POSE[:3, 3] = [0.9, 0.0, 0.45]


def compartment_target(depth: float) -> np.ndarray:
    """The tip `depth` into the compartment, mid-height, pointing in (+x)."""
    target = np.eye(4)
    target[:3, 3] = CABINET_POSE[:3, 3] + [depth, 0.0, HEIGHT / 2]
    return target


def test_amigo_reaches_into_the_compartment_only_with_the_decomposition(cabinet: Path) -> None:
    from helpers import amigo_for_scenes, contacts_within

    robot = amigo_for_scenes()
    margin = basepose.SolverOptions().collision_margin
    target = compartment_target(0.15)
    concave, hull = basepose.Scene(), basepose.Scene()
    concave.add_mesh("cabinet", cabinet, CABINET_POSE, concave=True)
    hull.add_mesh("cabinet", cabinet, CABINET_POSE, concave=False)
    solution = basepose.solve(robot, target, scene=concave, free=("roll",))
    assert solution.converged and solution.status == "converged", solution.status
    assert contacts_within(robot, solution.q, concave, margin) == []
    np.testing.assert_allclose(robot.fk(solution.q)[:3, 3], target[:3, 3], atol=1e-5)
    blocked = basepose.solve(robot, target, scene=hull, free=("roll",))
    assert not blocked.converged
    assert blocked.status == "target_in_obstacle"
    assert blocked.target_obstacle is not None and blocked.target_obstacle[0] == "cabinet"
    assert '"cabinet"' in blocked.message


def test_a_target_inside_a_wall_is_reported_at_once(cabinet: Path) -> None:
    from helpers import amigo_for_scenes

    robot = amigo_for_scenes()
    scene = basepose.Scene()
    scene.add_mesh("cabinet", cabinet, CABINET_POSE, concave=True)
    target = np.eye(4)
    target[:3, 3] = CABINET_POSE[:3, 3] + [DEPTH / 2, 0.0, WALL / 2]  # in the bottom wall
    started = time.perf_counter()
    solution = basepose.solve(robot, target, scene=scene)
    elapsed = time.perf_counter() - started
    assert solution.status == "target_in_obstacle" and not solution.converged
    assert solution.iterations == 0 and elapsed < 0.5
    assert solution.target_obstacle is not None
    name, depth = solution.target_obstacle
    assert name == "cabinet" and depth >= basepose.SolverOptions().collision_margin
    assert 'inside the obstacle "cabinet"' in solution.message
    # In the compartment, 5 cm above the bottom wall, the target is no such target.
    target[2, 3] = CABINET_POSE[2, 3] + WALL + 0.05
    assert basepose.solve(robot, target, scene=scene).status != "target_in_obstacle"


def test_an_inline_mesh_takes_no_concave_key(tmp_path: Path) -> None:
    path = tmp_path / "scene.yaml"
    path.write_text(
        "objects:\n  - id: c\n    meshes: [{vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],"
        " triangles: [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], concave: true}]\n"
        "    mesh_poses: [{position: [0, 0, 0], orientation: [0, 0, 0, 1]}]\n"
    )
    with pytest.raises(basepose.InputError, match=r'meshes\[0\]: "concave" applies to a "resource" mesh'):
        basepose.Scene.from_file(path)


def test_solves_against_the_pieces_are_the_same_bits_on_any_thread_count(cabinet: Path) -> None:
    from helpers import amigo_for_scenes, assert_same_batch

    robot = amigo_for_scenes()
    scene = basepose.Scene()
    scene.add_mesh("cabinet", cabinet, CABINET_POSE, concave=True)
    targets = np.stack([compartment_target(depth) for depth in (0.05, 0.1, 0.15, 0.2)])
    targets[:, 1, 3] = [-0.1, 0.0, 0.1, 0.0]
    one = basepose.solve_many(robot, targets, scene=scene, free="roll", threads=1)
    two = basepose.solve_many(robot, targets, scene=scene, free="roll", threads=2)
    assert_same_batch(one, two)
    assert one.converged.sum() >= 3
