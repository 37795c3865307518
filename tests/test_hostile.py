"""Hostile input: documents and files built to crash, hang or exhaust memory are refused with a
typed error. Each case that could take the interpreter down runs in a child process with a memory
cap, so that a regression fails the test instead of killing the test run."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import basepose

TWO_LINKS = """<robot name="t">
  <link name="root"/><link name="tip"/>
  <joint name="j" type="revolute">
    <parent link="root"/><child link="tip"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>"""


def run_isolated(code: str, memory_gb: float = 2.0) -> subprocess.CompletedProcess[str]:
    """Runs ``code`` in a fresh interpreter limited to ``memory_gb`` of address space."""
    prelude = textwrap.dedent(
        f"""
        import resource
        limit = int({memory_gb} * 2**30)
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        import numpy as np
        import basepose
        """
    )
    return subprocess.run(
        [sys.executable, "-c", prelude + textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_a_urdf_nested_15000_deep_is_a_urdf_error_not_a_segfault(tmp_path: Path) -> None:
    deep = "<robot name='x'>" + "<a>" * 15_000 + "</a>" * 15_000 + "</robot>"
    path = tmp_path / "deep.urdf"
    path.write_text(deep)
    result = run_isolated(
        f"""
        for source in (open({str(path)!r}).read(), {str(path)!r}):
            try:
                basepose.Robot.from_urdf(source, "tip")
            except basepose.UrdfError as error:
                print("refused:", error)
        """
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.count("nest more than 256 levels") == 2, result.stdout


def test_a_yaml_alias_bomb_is_a_map_file_error(tmp_path: Path) -> None:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 10)]
    lines += ["image: map.pgm", "resolution: 0.05", "origin: [0, 0, 0]", "negate: 0"]
    lines += ["occupied_thresh: 0.65", "free_thresh: 0.2"]
    yaml = tmp_path / "bomb.yaml"
    yaml.write_text("\n".join(lines) + "\n")
    assert len(yaml.read_bytes()) < 1000
    result = run_isolated(
        f"""
        try:
            basepose.Costmap.from_ros_map({str(yaml)!r})
        except basepose.MapFileError as error:
            print("refused:", error)
        """
    )
    assert result.returncode == 0, result.stderr
    assert "aliases" in result.stdout and "bomb.yaml" in result.stdout, result.stdout


def test_a_grid_beyond_the_cell_cap_is_refused_before_it_is_copied() -> None:
    grid = np.zeros((20_000, 20_000), dtype=bool)  # 400 M cells; numpy's zeros are not touched yet
    with pytest.raises(basepose.CostmapError, match="20000 x 20000 cells, more than the 268435456"):
        basepose.Costmap.from_array(grid, 0.05)
    with pytest.raises(basepose.CostmapError, match="more than"):
        basepose.Costmap.from_array(np.zeros((20_000, 20_000), dtype=np.int8), 0.05)


def test_a_grid_that_does_not_fit_in_memory_is_an_out_of_memory_error() -> None:
    # 256 M cells is within the cap; its distance transform needs about 4 GB, more than the 1.5 GB
    # the child process may have.
    result = run_isolated(
        """
        grid = np.zeros((16_000, 16_000), dtype=bool)
        try:
            basepose.Costmap.from_array(grid, 0.05)
        except basepose.OutOfMemoryError as error:
            print("refused:", error)
        """,
        memory_gb=1.5,
    )
    assert result.returncode == 0, result.stderr
    assert "out of memory: the distance transform needs" in result.stdout, result.stdout


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs named pipes")
def test_fifos_and_devices_are_refused_naming_what_they_are(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(basepose.FileReadError, match="FIFO"):
        basepose.Robot.from_urdf(fifo, "tip")
    with pytest.raises(basepose.FileReadError, match="FIFO"):
        basepose.Costmap.from_ros_map(fifo)
    (tmp_path / "map.yaml").write_text(
        "image: pipe\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n"
    )
    with pytest.raises(basepose.FileReadError, match="pipe: it is a FIFO"):
        basepose.Costmap.from_ros_map(tmp_path / "map.yaml")
    with pytest.raises(basepose.FileReadError, match="a device"):
        basepose.Robot.from_urdf("/dev/zero", "tip")
    with pytest.raises(basepose.FileReadError, match="a directory"):
        basepose.Robot.from_urdf(tmp_path, "tip")


def test_urdf_leniency_is_gone() -> None:
    without_limit = TWO_LINKS.replace('<limit lower="-1" upper="1" effort="1" velocity="1"/>', "")
    with pytest.raises(basepose.UrdfError, match='joint "j" is revolute but has no <limit'):
        basepose.Robot.from_urdf(without_limit, "tip")
    twice = TWO_LINKS.replace('<link name="tip"/>', '<link name="tip"/><link name="tip"/>')
    with pytest.raises(basepose.UrdfError, match='two links named "tip"'):
        basepose.Robot.from_urdf(twice, "tip")
