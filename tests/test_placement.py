"""Base-placement maps: wall targets from a map, their solutions as columns, the files and the CLI."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import basepose
from basepose import cli, placement


def grid_map(cells: list[str], resolution: float = 0.1) -> basepose.Costmap:
    """A costmap from text rows, the first row the highest y: '#' occupied, '.' free, '?' unknown."""
    values = {"#": 100, ".": 0, "?": -1}
    data = np.array([[values[c] for c in row] for row in reversed(cells)], dtype=np.int8)
    return basepose.Costmap.from_array(data, resolution, origin=(0.0, 0.0))


def test_a_pillar_gets_one_target_per_free_side_facing_it() -> None:
    costmap = grid_map([".....", ".....", "..#..", ".....", "....."])
    walls = placement.wall_targets(costmap, heights=(0.5,), offset=0.05)
    assert len(walls) == 4
    assert walls.wall_cell.tolist() == [[2, 2]] * 4
    centre = np.array([0.25, 0.25])
    for target, normal in zip(walls.targets, walls.normal, strict=True):
        # 0.05 m (half a cell) out to the face, then the offset.
        assert np.allclose(target[:2, 3], centre + normal * 0.1)
        assert target[2, 3] == 0.5
        assert np.allclose(target[:3, 0], [-normal[0], -normal[1], 0.0])  # approach into the wall
        assert np.allclose(target[:3, 2], [0.0, 0.0, 1.0])
        assert np.isclose(np.linalg.det(target[:3, :3]), 1.0)
    assert sorted(map(tuple, walls.normal.tolist())) == [(-1.0, 0.0), (0.0, -1.0), (0.0, 1.0), (1.0, 0.0)]


def test_unknown_cells_and_the_map_edge_are_not_free_sides() -> None:
    costmap = grid_map(["#..", "#?.", "#.."])
    walls = placement.wall_targets(costmap, heights=(0.5,))
    # Column 0 is wall: rows 0 and 2 border free cells to +x; row 1 borders an unknown cell.
    assert sorted(walls.wall_cell.tolist()) == [[0, 0], [2, 0]]
    assert walls.normal.tolist() == [[1.0, 0.0], [1.0, 0.0]]


def test_every_face_at_every_height_in_order() -> None:
    costmap = grid_map(["....", ".##.", "...."])
    walls = placement.wall_targets(costmap, heights=(0.4, 1.2))
    assert len(walls) == 2 * 6  # two cells: 3 free sides each
    assert walls.height.tolist() == [0.4, 1.2] * 6
    assert walls.heights == (0.4, 1.2)
    assert np.array_equal(walls.targets[0::2, :2, 3], walls.targets[1::2, :2, 3])


def test_spacing_keeps_one_target_per_direction_and_square() -> None:
    costmap = grid_map(["." * 30, "#" * 30, "." * 30])
    every = placement.wall_targets(costmap, heights=(1.0,))
    sparse = placement.wall_targets(costmap, heights=(1.0,), spacing=1.0)
    assert len(every) == 60
    # The wall spans x 0..3 m: three 1 m squares on each side.
    assert len(sparse) == 6
    assert sorted(map(tuple, sparse.normal.tolist())).count((0.0, 1.0)) == 3


@pytest.mark.parametrize(
    ("keywords", "message"),
    [
        ({"heights": ()}, "at least one height"),
        ({"heights": (0.5, -1.0)}, r"heights\[1\] is -1.0"),
        ({"heights": ("high",)}, r"heights\[0\] must be a number"),
        ({"offset": float("nan")}, "offset is nan"),
        ({"spacing": 0.0}, "spacing is 0.0, but must be a finite number > 0"),
    ],
)
def test_bad_arguments_are_named(keywords: dict[str, object], message: str) -> None:
    with pytest.raises(basepose.InputError, match=message):
        placement.wall_targets(grid_map(["..", ".#"]), **keywords)  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def room(amigo: basepose.Robot) -> basepose.Costmap:
    return basepose.Costmap.from_ros_map(basepose.shipped_map("room")).inflate(amigo, 0.05)


def test_room_columns_match_the_solutions(amigo: basepose.Robot, room: basepose.Costmap) -> None:
    walls = placement.wall_targets(room, spacing=0.5)
    columns = placement.solve_targets(amigo, room, walls)
    n = len(walls)
    assert n > 50 and {len(v) for v in columns.values()} == {n}
    batch = basepose.solve_many(amigo, walls.targets, costmap=room, free="yaw")
    assert np.array_equal(columns["converged"], batch.converged)
    assert columns["status"].tolist() == batch.status
    assert np.array_equal(columns["base_x"], batch.base_pose[:, 0])  # type: ignore[index]
    assert np.array_equal(columns["q_torso_joint"], batch.q[:, amigo.joint_names.index("torso_joint")])
    assert np.array_equal(columns["joint_limit_cost"], batch.joint_limit_cost)
    assert np.array_equal(columns["target_z"], walls.height)


def test_targets_without_a_free_start_are_marked_not_solved(
    amigo: basepose.Robot, room: basepose.Costmap
) -> None:
    walls = placement.wall_targets(room, heights=(0.8,), spacing=1.0)
    shifted = placement.WallTargets(
        targets=walls.targets.copy(),
        wall_cell=walls.wall_cell,
        normal=walls.normal,
        height=walls.height,
        heights=walls.heights,
    )
    shifted.targets[0, :2, 3] = (50.0, 50.0)  # off the map: no base pose around it is free
    columns = placement.solve_targets(amigo, room, shifted)
    assert columns["status"][0] == placement.NOT_SOLVED and not columns["converged"][0]
    assert np.isnan(columns["base_x"][0]) and columns["iterations"][0] == 0
    assert (columns["status"][1:] != placement.NOT_SOLVED).all()
    assert placement.free_starts(amigo, room, shifted.targets).tolist() == [False] + [True] * (len(walls) - 1)


def test_the_placement_map_zooms_to_its_targets_with_dots_as_wide_as_they_are_apart() -> None:
    """A 3 x 3 m room in a 20 x 20 m map of unknown cells: the panels show the room and a margin,
    not the map, and the dots are large enough to see (neighbours 0.1 m apart nearly touch)."""
    pytest.importorskip("matplotlib")
    from basepose import plot
    from basepose.plot.answers import PLACEMENT_MARGIN

    data = np.full((200, 200), -1, dtype=np.int8)
    data[100:130, 100:130] = 100
    data[101:129, 101:129] = 0
    costmap = basepose.Costmap.from_array(data, 0.1, origin=(-10.0, -10.0))
    walls = placement.wall_targets(costmap, heights=(0.8,))
    n = len(walls)
    columns = {
        "target_x": walls.targets[:, 0, 3],
        "target_y": walls.targets[:, 1, 3],
        "target_z": walls.height,
        "converged": np.arange(n) % 5 != 0,
        "joint_limit_cost": np.linspace(0.0, 0.5, n),
    }
    figure = plot.placement_map(costmap, columns)
    ax = figure.axes[0]
    low = np.array([columns["target_x"].min(), columns["target_y"].min()])
    high = np.array([columns["target_x"].max(), columns["target_y"].max()])
    assert np.all(high - low < 3.0)
    pad = max(PLACEMENT_MARGIN, 0.05 * float(np.max(high - low)))
    np.testing.assert_allclose(ax.get_xlim(), (low[0] - pad, high[0] + pad))
    np.testing.assert_allclose(ax.get_ylim(), (low[1] - pad, high[1] + pad))
    dots, crosses = ax.collections[:2]
    assert len(dots.get_offsets()) + len(crosses.get_offsets()) == n
    # Neighbours are 0.1 m apart: a dot is most of that wide, as drawn (and at least 3 pt).
    figure.canvas.draw()
    per_metre = ax.get_window_extent().width * 72.0 / figure.dpi / float(np.ptp(ax.get_xlim()))
    diameter = float(np.sqrt(dots.get_sizes()[0]))
    assert max(3.0, 0.6 * 0.1 * per_metre) <= diameter <= 0.1 * per_metre
    assert crosses.get_sizes()[0] > dots.get_sizes()[0]


def sample_columns() -> dict[str, np.ndarray]:
    return {
        "target_x": np.array([0.5, 1.5]),
        "converged": np.array([True, False]),
        "status": np.array(["converged", "no_free_start"]),
        "iterations": np.array([12, 0], dtype=np.int64),
    }


def test_npz_and_parquet_keep_every_column(tmp_path: Path) -> None:
    columns, meta = sample_columns(), {"robot": "amigo", "heights": "0.4 1.2"}
    with np.load(placement.write_columns(tmp_path / "out.npz", columns, meta)) as npz:
        for name, values in columns.items():
            assert np.array_equal(npz[name], values), name
        assert str(npz["meta_robot"]) == "amigo"
    import pyarrow.parquet as pq  # type: ignore[import-untyped]

    table = pq.read_table(placement.write_columns(tmp_path / "sub" / "out.parquet", columns, meta))
    assert table.column_names == list(columns)
    for name, values in columns.items():
        assert table.column(name).to_pylist() == values.tolist(), name
    assert table.schema.metadata[b"heights"] == b"0.4 1.2"


@pytest.mark.parametrize("name", ["RESULT.NPZ", "out.Npz", "RESULT.PARQUET", "out.parquet"])
def test_the_file_written_is_the_path_named_and_replaces_an_older_one(tmp_path: Path, name: str) -> None:
    # numpy's savez adds ".npz" to a name that does not end in it: RESULT.NPZ became
    # RESULT.NPZ.npz, beside an older RESULT.NPZ that was left as it was.
    out = tmp_path / name
    out.write_bytes(b"an older result")
    assert placement.write_columns(out, sample_columns(), {"robot": "amigo"}) == out
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]  # no other file, no temporary
    if name.lower().endswith(".npz"):
        with np.load(out) as npz:
            assert npz["iterations"].tolist() == [12, 0] and str(npz["meta_robot"]) == "amigo"
    else:
        import pyarrow.parquet as pq  # type: ignore[import-untyped]

        assert pq.read_table(out).column("iterations").to_pylist() == [12, 0]


@pytest.mark.parametrize("name", ["out.npz", "out.parquet"])
def test_a_failed_write_leaves_the_older_file_and_no_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str
) -> None:
    def half_written(where: Any, *args: Any, **kwargs: Any) -> None:
        if isinstance(where, (str, Path)):
            Path(where).write_bytes(b"PK half a file")
        else:
            where.write(b"PK half a file")
        raise OSError("No space left on device")

    import pyarrow.parquet as pq  # type: ignore[import-untyped]

    monkeypatch.setattr(np, "savez_compressed", half_written)
    monkeypatch.setattr(pq, "write_table", lambda table, where, **kwargs: half_written(where))
    out = tmp_path / name
    out.write_bytes(b"an older result")
    with pytest.raises(OSError, match="No space left"):
        placement.write_columns(out, sample_columns(), {})
    assert [p.name for p in tmp_path.iterdir()] == [name] and out.read_bytes() == b"an older result"


def test_other_suffixes_and_missing_pyarrow_are_errors(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    with pytest.raises(basepose.InputError, match=r"must end in \.npz or \.parquet, got '.*out\.csv'"):
        placement.write_columns(tmp_path / "out.csv", sample_columns(), {})
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    with pytest.raises(ImportError, match=r"pip install 'basepose\[parquet\]'"):
        placement.write_columns(tmp_path / "out.parquet", sample_columns(), {})


def test_cli_batch_on_the_shipped_room(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out, figure = tmp_path / "room.npz", tmp_path / "room.png"
    urdf = str(basepose.shipped_urdf("amigo"))
    argv = [
        "batch",
        "--urdf",
        urdf,
        "--tip",
        "amigo/grippoint_left",
        "--out",
        str(out),
        "--plot",
        str(figure),
    ]
    assert cli.main([*argv, "--spacing", "0.5"]) == 0
    printed = capsys.readouterr().out
    assert "room.yaml:" in printed and "x 2 heights (0.4, 1.2 m)" in printed and f"wrote {out}" in printed
    with np.load(out) as npz:
        assert set(npz["status"]) <= {"converged", "no_free_start", "base_blocked", "joint_limits", "stalled"}
        assert len(npz["target_x"]) == len(npz["q_base_x"]) > 50
        assert sorted(set(npz["target_z"].tolist())) == [0.4, 1.2]
    assert figure.stat().st_size > 10_000


def test_cli_batch_writes_exactly_the_out_it_reports(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "RESULT.NPZ"
    out.write_bytes(b"an older result")
    urdf = str(basepose.shipped_urdf("amigo"))
    argv = ["batch", "--urdf", urdf, "--tip", "amigo/grippoint_left", "--spacing", "1", "--heights", "0.8"]
    assert cli.main([*argv, "--out", str(out)]) == 0
    assert f"wrote {out} (" in capsys.readouterr().out
    assert [p.name for p in tmp_path.iterdir()] == ["RESULT.NPZ"]
    with np.load(out) as npz:
        assert len(npz["target_x"]) > 0


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--out", "room.csv"], "--out must end in .npz or .parquet, got 'room.csv'"),
        (["--out", "r.npz", "--map", "missing.yaml"], "missing.yaml"),
        (["--out", "r.npz", "--spacing", "-1"], "--spacing must be a positive number of metres, got -1"),
        (["--out", "r.npz", "--offset", "nan"], "--offset must be a finite number >= 0, got nan"),
        (["--out", "r.npz", "--heights", "0.5", "-2"], r"heights[1] is -2.0"),
        (["--out", "r.npz", "--chunk-size", "10"], "--chunk-size needs --ray"),
        (["--out", "r.npz", "--ray", "--chunk-size", "0"], "--chunk-size must be at least 1, got 0"),
    ],
)
def test_cli_batch_errors_exit_2_with_the_message(
    extra: list[str],
    message: str,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    urdf = str(basepose.shipped_urdf("amigo"))
    assert cli.main(["batch", "--urdf", urdf, "--tip", "amigo/grippoint_left", *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("basepose: ") and message in err and "Traceback" not in err


def test_cli_batch_without_ray_names_the_extra(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)
    urdf = str(basepose.shipped_urdf("amigo"))
    argv = [
        "batch",
        "--urdf",
        urdf,
        "--tip",
        "amigo/grippoint_left",
        "--out",
        str(tmp_path / "r.npz"),
        "--ray",
    ]
    assert cli.main(argv) == 2
    assert "basepose: basepose.distributed needs Ray: pip install 'basepose[ray]'" in capsys.readouterr().err


def test_cli_batch_on_a_real_nav2_map_on_ray_equals_the_local_run(
    maps_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import ray

    urdf = str(basepose.shipped_urdf("amigo"))
    common = [
        "batch",
        "--urdf",
        urdf,
        "--tip",
        "amigo/grippoint_left",
        "--map",
        str(maps_dir / "tb3_sandbox.yaml"),
    ]
    local, spread = tmp_path / "local.parquet", tmp_path / "ray.parquet"
    assert cli.main([*common, "--out", str(local)]) == 0
    if ray.is_initialized():
        ray.shutdown()
    ray.init(address="local", num_cpus=2, include_dashboard=False)
    try:
        assert cli.main([*common, "--out", str(spread), "--ray", "--chunk-size", "300"]) == 0
    finally:
        ray.shutdown()
    assert "solved on Ray" in capsys.readouterr().out
    import pyarrow.parquet as pq  # type: ignore[import-untyped]

    a, b = pq.read_table(local), pq.read_table(spread)
    assert a.num_rows > 1000 and a.equals(b)
    assert 0.5 < np.mean(a.column("converged").to_numpy()) < 1.0  # some wall faces are out of reach
