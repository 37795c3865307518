"""Mesh files: the process-wide hull cache (keyed by the file's bytes, emptied by
``clear_caches``) and the 64 MiB cap on a mesh file."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import basepose

CUBE_OBJ = (
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"
)


def top(scene: basepose.Scene, name: str) -> float:
    (shape,) = scene[name]
    assert shape.vertices is not None
    return float(shape.vertices[:, 2].max())


def test_a_mesh_rewritten_with_its_old_length_and_mtime_is_read_again(tmp_path: Path) -> None:
    path = tmp_path / "cube.obj"
    path.write_text(CUBE_OBJ)
    stat = path.stat()
    scene = basepose.Scene()
    scene.add_mesh("before", path, np.eye(4))
    taller = CUBE_OBJ.replace("v 1 1 1", "v 1 1 3")
    assert len(taller) == len(CUBE_OBJ)
    path.write_text(taller)
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert (path.stat().st_size, path.stat().st_mtime_ns) == (stat.st_size, stat.st_mtime_ns)
    scene.add_mesh("after", path, np.eye(4))
    assert top(scene, "before") == 1.0 and top(scene, "after") == 3.0


def test_clear_caches_keeps_the_hulls_in_use(tmp_path: Path) -> None:
    path = tmp_path / "cube.obj"
    path.write_text(CUBE_OBJ)
    scene = basepose.Scene()
    scene.add_mesh("a", path, np.eye(4))
    basepose.clear_caches()
    assert "clear_caches" in basepose.__all__
    assert top(scene, "a") == 1.0
    scene.add_mesh("b", path, np.eye(4), scale=(1.0, 1.0, 2.0))
    assert top(scene, "b") == 2.0
    basepose.clear_caches()
    basepose.clear_caches()
    assert len(scene) == 2 and top(scene, "a") == 1.0


def test_a_mesh_file_larger_than_64_mib_is_refused_with_its_size(tmp_path: Path) -> None:
    path = tmp_path / "huge.stl"
    with path.open("wb") as f:
        f.truncate((64 << 20) + 1)  # sparse: no disk used
    scene = basepose.Scene()
    with pytest.raises(basepose.FileReadError, match=r"huge\.stl.*67108865 bytes, larger than 67108864"):
        scene.add_mesh("huge", path, np.eye(4))
    assert len(scene) == 0
