"""Random memory layouts into every array input, random special files into every loader
(seeded, BASEPOSE_FUZZ_CASES cases per property; ``make fuzz`` runs many more)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import basepose

CASES = int(os.environ.get("BASEPOSE_FUZZ_CASES", "300"))


def random_layout(array: np.ndarray, rng: np.random.Generator) -> Any:
    """The values of ``array`` in a memory layout drawn at random.

    Each axis gets a random step (1-3) and direction inside a larger buffer filled with NaN
    (so that reading the buffer instead of the view shows), the axes a random order in memory,
    and the whole a random byte order; sometimes float32 (when it holds the values exactly),
    read-only, or nested lists.
    """
    array = np.asarray(array)
    if rng.random() < 0.1:
        return array.tolist()
    order = rng.permutation(array.ndim)
    steps = rng.integers(1, 4, size=array.ndim)
    signs = rng.choice([-1, 1], size=array.ndim)
    dtype = array.dtype
    if dtype.kind == "f" and rng.random() < 0.2 and np.array_equal(array.astype(np.float32), array):
        dtype = np.dtype(np.float32)
    if rng.random() < 0.3:
        dtype = dtype.newbyteorder()
    shape = [array.shape[axis] * steps[axis] for axis in order]
    buffer = np.full(shape, np.nan if dtype.kind == "f" else 0, dtype=dtype)
    view = np.transpose(buffer, np.argsort(order))  # axis i of the view is axis i of `array`
    view = view[tuple(slice(None, None, int(step)) for step in steps)]
    view = view[tuple(slice(None, None, int(sign)) for sign in signs)]
    view[...] = array
    if rng.random() < 0.2:
        view.flags.writeable = False
    assert np.array_equal(view, array)
    return view


def test_random_layouts_read_as_the_same_values_by_every_array_input(amigo) -> None:
    rng = np.random.default_rng(2024)
    grid = np.zeros((60, 60), dtype=np.int8)
    grid[:2, :] = grid[-2:, :] = grid[:, :2] = grid[:, -2:] = 100
    grid[30:36, 10:20] = 100
    room = basepose.Costmap.from_array(grid, 0.05, origin=(-1.5, -1.5))
    inflated = room.inflate(0.15)
    reference_q = amigo.mid_configuration()

    def solve_target(a: Any) -> object:
        return basepose.solve(amigo, a, options=basepose.SolverOptions(max_iterations=30)).q

    def solve_q0(a: Any) -> object:
        return basepose.solve(amigo, amigo.fk(reference_q), a).q

    def many_targets(a: Any) -> object:
        return basepose.solve_many(amigo, a, threads=1).q

    def query(name: str) -> Callable[[object], object]:
        def call(a: Any) -> object:
            points = np.asarray(a)
            return getattr(inflated, name)(a, points[::-1].copy())

        return call

    def polygon(a: Any) -> object:
        return room.inflate(a).inflation_radius

    def grid_input(a: Any) -> object:
        return basepose.Costmap.from_array(a, 0.05).distance_field

    def weights(a: Any) -> object:
        return basepose.SolverOptions(weights=a).to_dict()["weights"]

    def pose(shape: tuple[int, ...]) -> np.ndarray:
        qs = [amigo.random_configuration(rng) for _ in range(int(np.prod(shape)))]
        return np.stack([amigo.fk(q) for q in qs]).reshape(*shape, 4, 4)

    inputs: list[tuple[str, Callable[[], np.ndarray], Callable[[object], object]]] = [
        ("solve target", lambda: pose(()), solve_target),
        ("solve q0", lambda: amigo.random_configuration(rng), solve_q0),
        ("solve_many targets", lambda: pose((int(rng.integers(1, 4)),)), many_targets),
        ("fk q", lambda: amigo.random_configuration(rng), amigo.fk),
        ("jacobian q", lambda: amigo.random_configuration(rng), amigo.jacobian),
        ("is_free points", lambda: rng.uniform(-1.6, 1.6, size=(3, 4)), query("is_free")),
        ("distance points", lambda: rng.uniform(-1.6, 1.6, size=(5,)), query("distance")),
        ("cost points", lambda: rng.uniform(-1.6, 1.6, size=(2, 2)), query("cost")),
        ("footprint polygon", lambda: rng.uniform(-0.5, 0.5, size=(int(rng.integers(3, 8)), 2)), polygon),
        (
            "occupancy grid",
            lambda: (rng.random((int(rng.integers(2, 30)), 17)) < 0.2).astype(np.int8) * 100,
            grid_input,
        ),
        ("weights", lambda: rng.uniform(0.5, 3.0, size=amigo.dof), weights),
    ]
    for case in range(CASES):
        name, make, call = inputs[case % len(inputs)]
        value = make()
        expected = call(np.ascontiguousarray(value))
        got = call(random_layout(value, rng))
        np.testing.assert_array_equal(np.asarray(got), np.asarray(expected), err_msg=f"case {case}: {name}")


# The loaders run in a child process with a time limit: a loader that blocks on a FIFO or reads a
# device without end fails the test instead of hanging it.
SPECIAL_FILES = textwrap.dedent(
    """
    import os, sys
    import numpy as np
    import basepose

    cases, folder = int(sys.argv[1]), sys.argv[2]
    rng = np.random.default_rng(7)
    urdf = sys.argv[3]
    kinds = ["fifo", "directory", "/dev/zero", "/dev/null", "/dev/urandom", "missing",
             "symlink to fifo", "symlink loop", "sparse beyond the cap", "random bytes", "empty",
             "truncated"]
    valid_yaml = "image: {image}\\nresolution: 0.05\\norigin: [0, 0, 0]\\nnegate: 0\\noccupied_thresh: 0.65\\nfree_thresh: 0.2\\n"
    counts = {}
    for case in range(cases):
        kind = kinds[int(rng.integers(0, len(kinds)))]
        loader = ["urdf", "yaml", "image"][int(rng.integers(0, 3))]
        path = os.path.join(folder, f"case{case}")
        if kind == "fifo":
            os.mkfifo(path)
        elif kind == "directory":
            os.mkdir(path)
        elif kind.startswith("/dev/"):
            path = kind
        elif kind == "symlink to fifo":
            os.mkfifo(path + ".pipe")
            os.symlink(path + ".pipe", path)
        elif kind == "symlink loop":
            os.symlink(path, path)
        elif kind == "sparse beyond the cap":
            with open(path, "wb") as f:
                f.truncate((1 << 30) + 1)
        elif kind == "random bytes":
            with open(path, "wb") as f:
                f.write(rng.bytes(int(rng.integers(1, 5000))))
        elif kind == "empty":
            open(path, "wb").close()
        elif kind == "truncated":
            with open(path, "w") as f:
                f.write(urdf[: int(rng.integers(1, len(urdf)))])
        if loader == "image":
            yaml = os.path.join(folder, f"case{case}.yaml")
            with open(yaml, "w") as f:
                f.write(valid_yaml.format(image=path))
            path = yaml
        try:
            if loader == "urdf":
                basepose.Robot.from_urdf(path, "tip")
            else:
                basepose.Costmap.from_ros_map(path)
        except basepose.InternalError:
            raise
        except basepose.BaseposeError as error:
            assert str(error), (kind, loader)
            counts[kind] = counts.get(kind, 0) + 1
            continue
        raise AssertionError(f"case {case}: {loader} loaded {kind!r}")
    print(sorted(counts.items()))
    """
)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs named pipes (POSIX)")
def test_random_special_files_into_every_loader_are_refused_promptly(tmp_path: Path) -> None:
    urdf = '<robot name="r"><link name="a"/><link name="tip"/><joint name="j" type="revolute"><parent link="a"/><child link="tip"/><limit lower="-1" upper="1"/></joint></robot>'
    cases = max(CASES // 3, 24)
    result = subprocess.run(
        [sys.executable, "-c", SPECIAL_FILES, str(cases), str(tmp_path), urdf],
        capture_output=True,
        text=True,
        timeout=60 + cases,
    )
    assert result.returncode == 0, result.stderr
    assert "fifo" in result.stdout and "/dev/zero" in result.stdout, result.stdout
