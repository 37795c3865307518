"""basepose.Costmap and basepose.initial_pose: layout, ROS maps, inflation, distances, bisection,
the initial base pose, and bad input."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import basepose

MAPS = {
    # name: (occupied_thresh, free_thresh, negate) as written in the YAML files.
    "depot": (0.65, 0.25, 0),
    "warehouse": (0.65, 0.1, 0),
    "tb3_sandbox": (0.65, 0.196, 0),
}


def read_pgm(path: Path) -> np.ndarray:
    """A P5 PGM as a (rows, cols) uint8 array, top row first; `#` comments allowed in the header."""
    raw = path.read_bytes()
    tokens: list[bytes] = []
    pos = 0
    while len(tokens) < 4:
        while raw[pos : pos + 1].isspace():
            pos += 1
        if raw[pos : pos + 1] == b"#":
            pos = raw.index(b"\n", pos) + 1
            continue
        end = pos
        while not raw[end : end + 1].isspace():
            end += 1
        tokens.append(raw[pos:end])
        pos = end
    assert tokens[0] == b"P5" and int(tokens[3]) == 255
    width, height = int(tokens[1]), int(tokens[2])
    pixels = np.frombuffer(raw, dtype=np.uint8, count=width * height, offset=pos + 1)
    return pixels.reshape(height, width)


def map_server_trinary(pixels: np.ndarray, occupied: float, free: float, negate: int) -> np.ndarray:
    """map_server's trinary rule, in OccupancyGrid layout (row 0 = the image's bottom row)."""
    p = pixels / 255.0 if negate else (255.0 - pixels) / 255.0
    grid = np.full(pixels.shape, -1, dtype=np.int8)
    grid[p > occupied] = 100
    grid[p < free] = 0
    return grid[::-1]


def lone_obstacle(n: int = 41, resolution: float = 0.1, origin=(-2.0, 1.0)) -> tuple[basepose.Costmap, tuple]:
    data = np.zeros((n, n), dtype=np.int8)
    data[n // 2, n // 2] = 100
    costmap = basepose.Costmap.from_array(data, resolution, origin)
    centre = (origin[0] + (n // 2 + 0.5) * resolution, origin[1] + (n // 2 + 0.5) * resolution)
    return costmap, centre


def brute_force_distance(obstacle: np.ndarray, resolution: float) -> np.ndarray:
    """Distance from each cell centre to the nearest obstacle, the outside ring included."""
    padded = np.pad(obstacle, 1, constant_values=True)
    rows, cols = np.nonzero(padded)
    r, c = np.mgrid[1 : obstacle.shape[0] + 1, 1 : obstacle.shape[1] + 1]
    d2 = (r[..., None] - rows) ** 2 + (c[..., None] - cols) ** 2
    return np.sqrt(d2.min(axis=-1)) * resolution


# --- Layout ---------------------------------------------------------------------------------------


def test_row_zero_is_the_lowest_y() -> None:
    data = np.zeros((3, 4), dtype=np.int8)
    data[2, 1] = 100  # row 2 (highest y), column 1
    costmap = basepose.Costmap.from_array(data, 0.5, origin=(10.0, -3.0))
    assert (costmap.width, costmap.height, costmap.resolution) == (4, 3, 0.5)
    assert costmap.origin == (10.0, -3.0)
    assert costmap.extent == (10.0, 12.0, -3.0, -1.5)
    # Cell (2, 1) covers x in [10.5, 11.0), y in [-2.0, -1.5).
    assert not costmap.is_free(10.75, -1.75)
    assert costmap.is_free(10.75, -2.75)
    assert costmap.is_free(10.25, -1.75)
    np.testing.assert_array_equal(costmap.occupancy, data)
    assert costmap.occupancy.dtype == np.int8 and costmap.occupancy.shape == (3, 4)
    assert costmap.distance_field.dtype == np.float64 and costmap.distance_field.shape == (3, 4)
    assert "width=4" in repr(costmap) and "origin=(10.0, -3.0)" in repr(costmap)


def test_bool_unknown_and_outside() -> None:
    costmap = basepose.Costmap.from_array(np.array([[False, True, False]]), 1.0)
    np.testing.assert_array_equal(costmap.occupancy, [[0, 100, 0]])
    assert costmap.is_free(0.5, 0.5) and not costmap.is_free(1.5, 0.5)
    unknown = basepose.Costmap.from_array(np.array([[-1, 0, 64, 65]]), 1.0)
    assert [unknown.is_free(x + 0.5, 0.5) for x in range(4)] == [False, True, True, False]
    assert not unknown.is_free(-0.5, 0.5) and not unknown.is_free(1.5, 1.5)
    assert unknown.distance(-0.5, 0.5) == 0.0


def test_queries_take_arrays() -> None:
    costmap, (cx, cy) = lone_obstacle(n=81)
    xs = cx + np.array([[0.0, 0.5], [1.0, 1.5]])
    free = costmap.is_free(xs, cy)
    assert free.dtype == np.bool_ and free.shape == (2, 2)
    np.testing.assert_array_equal(free, [[False, True], [True, True]])
    np.testing.assert_allclose(costmap.distance(xs, cy), [[0.0, 0.5], [1.0, 1.5]], atol=1e-12)
    cost = costmap.cost(xs, np.full((2, 2), cy))
    assert cost.shape == (2, 2) and cost[0, 0] == 1.0 and cost[1, 1] < cost[0, 1] < 1.0
    assert isinstance(costmap.is_free(cx, cy), bool) and isinstance(costmap.distance(cx, cy), float)
    with pytest.raises(basepose.InputError, match="same shape"):
        costmap.is_free(np.zeros(3), np.zeros(4))


# --- ROS maps -------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(MAPS))
def test_real_maps_match_an_independent_reading(maps_dir: Path, name: str) -> None:
    costmap = basepose.Costmap.from_ros_map(maps_dir / f"{name}.yaml")
    pixels = read_pgm(maps_dir / f"{name}.pgm")
    expected = map_server_trinary(pixels, *MAPS[name])
    assert (costmap.height, costmap.width) == pixels.shape
    np.testing.assert_array_equal(costmap.occupancy, expected)
    assert (expected == 0).any() and (expected == 100).any()


def test_real_map_geometry(maps_dir: Path) -> None:
    warehouse = basepose.Costmap.from_ros_map(str(maps_dir / "warehouse.yaml"))
    assert warehouse.resolution == 0.03 and warehouse.origin == (-15.1, -25.0)
    assert (warehouse.width, warehouse.height) == (1006, 1674)
    sandbox = basepose.Costmap.from_ros_map(maps_dir / "tb3_sandbox.yaml")
    assert sandbox.resolution == 0.05 and sandbox.origin == (-10.0, -10.0)


def test_from_array_and_from_ros_map_agree(tmp_path: Path) -> None:
    rng = np.random.default_rng(5)
    pixels = rng.choice(np.array([0, 100, 205, 254], dtype=np.uint8), size=(7, 9))
    header = b"P5\n# written by the test\n9 7\n255\n"
    (tmp_path / "room.pgm").write_bytes(header + pixels.tobytes())
    (tmp_path / "room.yaml").write_text(
        "image: room.pgm\nresolution: 0.25\norigin: [-1.0, 0.5, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    loaded = basepose.Costmap.from_ros_map(tmp_path / "room.yaml")
    grid = map_server_trinary(pixels, 0.65, 0.196, 0)
    built = basepose.Costmap.from_array(grid, 0.25, (-1.0, 0.5))
    np.testing.assert_array_equal(loaded.occupancy, built.occupancy)
    np.testing.assert_array_equal(loaded.distance_field, built.distance_field)
    assert loaded.origin == built.origin and loaded.extent == built.extent
    # The image's top-left pixel is the grid's top row, first column.
    assert loaded.occupancy[-1, 0] == grid[-1, 0] == map_server_trinary(pixels[:1, :1], 0.65, 0.196, 0)[0, 0]


# --- Distances and inflation ----------------------------------------------------------------------


def test_distance_field_matches_brute_force() -> None:
    rng = np.random.default_rng(1)
    for _ in range(20):
        shape = tuple(rng.integers(1, 25, size=2))
        data = rng.choice(np.array([0, 0, 0, 0, 30, 100, -1], dtype=np.int8), size=shape)
        resolution = float(rng.uniform(0.01, 0.3))
        costmap = basepose.Costmap.from_array(data, resolution, (0.3, -0.7))
        obstacle = (data < 0) | (data >= 65)
        np.testing.assert_allclose(
            costmap.distance_field, brute_force_distance(obstacle, resolution), rtol=0, atol=1e-9
        )


@pytest.mark.parametrize(("radius", "margin"), [(0.3, 0.0), (0.25, 0.1), (0.5, 0.35)])
def test_inflation_frees_exactly_beyond_radius_plus_margin(radius: float, margin: float) -> None:
    costmap, (cx, cy) = lone_obstacle(n=81, resolution=0.1)  # the border is 4 m away
    inflated = costmap.inflate(radius, margin)
    assert inflated.inflation_radius == pytest.approx(radius + margin)
    offsets = (np.arange(41) - 20) * 0.1
    gx, gy = np.meshgrid(cx + offsets, cy + offsets)
    d = np.hypot(gx - cx, gy - cy)
    free = inflated.is_free(gx, gy)
    limit = radius + margin
    # Conservative: the obstacle cell's area reaches half a cell diagonal beyond its centre.
    reach = d - 0.1 * math.sqrt(0.5)
    near = d < 1.9  # the lone obstacle, not the map's border 4 m away, is nearest
    np.testing.assert_allclose(inflated.clearance(gx, gy)[near], np.maximum(reach, 0.0)[near], atol=1e-12)
    clear = np.abs(reach - limit) > 1e-9  # the boundary itself is decided by rounding
    np.testing.assert_array_equal(free[clear], (reach > limit)[clear])
    assert (~free).sum() > 1 and free.sum() > 1000
    assert costmap.inflation_radius == 0.0  # inflate returns a new costmap


def test_polygon_footprint_uses_the_farthest_vertex() -> None:
    costmap, _ = lone_obstacle()
    footprint = np.array([[0.4, 0.3], [-0.2, 0.3], [-0.2, -0.3], [0.4, -0.3], [0.1, 0.0]])
    inflated = costmap.inflate(footprint, 0.05)
    assert inflated.inflation_radius == pytest.approx(0.5 + 0.05)
    assert costmap.inflate([[1, 0], [0, 1], [-1, -1]]).inflation_radius == pytest.approx(math.sqrt(2))


# --- Bisection ------------------------------------------------------------------------------------


def test_bisection_lands_within_a_millimetre_of_the_inflated_obstacle() -> None:
    costmap, (cx, cy) = lone_obstacle(n=121, resolution=0.05)  # the border is 3 m away
    inflated = costmap.inflate(0.4, 0.1)
    rng = np.random.default_rng(9)
    hits = 0
    for angle in rng.uniform(-math.pi, math.pi, size=40):
        direction = np.array([math.cos(angle), math.sin(angle)])
        start = np.array([cx, cy]) - 1.2 * direction
        end = np.array([cx, cy]) - 0.1 * direction
        assert inflated.is_free(*start) and not inflated.is_free(*end)
        s = inflated.free_fraction(start, end, 1e-3)
        point = start + s * (end - start)
        assert inflated.is_free(*point)
        beyond = point + 1e-3 * direction
        assert not inflated.is_free(*beyond), f"{point} is more than 1 mm from the boundary"
        # Free means a clearance above 0.5 m: a lower bound on the distance to the obstacle's area.
        assert inflated.clearance(*point) > 0.5 >= inflated.clearance(*beyond)
        hits += 1
    assert hits == 40
    assert inflated.free_fraction((cx - 1.5, cy), (cx - 1.0, cy)) == 1.0


# --- Initial pose ---------------------------------------------------------------------------------


def base_frame(pose: np.ndarray, point) -> np.ndarray:
    x, y, theta = pose
    dx, dy = point[0] - x, point[1] - y
    return np.array(
        [math.cos(theta) * dx + math.sin(theta) * dy, -math.sin(theta) * dx + math.cos(theta) * dy]
    )


def walled_room() -> basepose.Costmap:
    data = np.zeros((80, 80), dtype=np.int8)
    data[:, 52:56] = 100  # a wall at x in [0.6, 0.8)
    data[10:20, 10:30] = -1  # and an unknown patch
    return basepose.Costmap.from_array(data, 0.05, (-2.0, -2.0)).inflate(0.25, 0.05)


@pytest.mark.parametrize(("arm", "y_offset"), [("left", 0.2), ("right", -0.2)])
def test_initial_pose_picks_the_clearest_free_sample(arm: str, y_offset: float) -> None:
    costmap = walled_room()
    obj = (0.35, 0.1)
    result = basepose.initial_pose(costmap, obj, arm=arm)
    samples = result.samples
    assert len(samples) == 36 and samples.free.dtype == np.bool_
    assert not samples.free.all() and samples.free.any()
    best = result.chosen
    assert samples.free[best]
    assert samples.distance[best] == samples.distance[samples.free].max()
    np.testing.assert_allclose(result.pose, [samples.x[best], samples.y[best], samples.theta[best]])
    assert costmap.is_free(result.pose[0], result.pose[1])
    np.testing.assert_allclose(base_frame(result.pose, obj), [0.5, y_offset], atol=1e-12)
    for x, y, theta in zip(samples.x, samples.y, samples.theta, strict=True):
        np.testing.assert_allclose(base_frame(np.array([x, y, theta]), obj), [0.5, y_offset], atol=1e-12)
    np.testing.assert_allclose(samples.cost, costmap.cost(samples.x, samples.y))
    np.testing.assert_array_equal(samples.free, costmap.is_free(samples.x, samples.y))
    assert result.radius == pytest.approx(math.hypot(0.5, 0.2))
    np.testing.assert_allclose(np.hypot(samples.x - obj[0], samples.y - obj[1]), result.radius)


def test_initial_pose_options() -> None:
    costmap = walled_room()
    result = basepose.initial_pose(costmap, [-0.5, 0.0], x_offset=0.6, y_offset=0.0, samples=8)
    assert len(result.samples) == 8
    np.testing.assert_allclose(np.sort(np.mod(result.samples.theta, 2 * math.pi)), np.arange(8) * math.pi / 4)
    np.testing.assert_allclose(base_frame(result.pose, (-0.5, 0.0)), [0.6, 0.0], atol=1e-12)


def test_no_free_initial_pose_names_the_object_and_radius() -> None:
    costmap = walled_room().inflate(3.0)
    with pytest.raises(
        basepose.NoFreePoseError, match=r"around the object at \(0\.3, 0\.1\).*radius 0\.539 m"
    ):
        basepose.initial_pose(costmap, (0.3, 0.1))


# --- Bad input ------------------------------------------------------------------------------------


def test_error_hierarchy() -> None:
    assert issubclass(basepose.CostmapError, basepose.BaseposeError)
    assert issubclass(basepose.CostmapError, ValueError)
    assert issubclass(basepose.MapFileError, basepose.CostmapError)
    assert issubclass(basepose.NoFreePoseError, basepose.BaseposeError)


@pytest.mark.parametrize(
    ("data", "resolution", "error", "match"),
    [
        (np.zeros((0, 4), dtype=np.int8), 0.1, basepose.CostmapError, "empty: 4 x 0"),
        (np.zeros((2, 2), dtype=np.int8), 0.0, basepose.CostmapError, "resolution is 0"),
        (np.zeros((2, 2), dtype=np.int8), -0.5, basepose.CostmapError, "resolution is -0.5"),
        (np.zeros((2, 2), dtype=np.int8), math.nan, basepose.CostmapError, "resolution is NaN"),
        (np.zeros((2, 2)), 0.1, basepose.InputError, "float64"),
        (np.zeros(4, dtype=np.int8), 0.1, basepose.InputError, r"2-D.*\(4,\)|2-D.*\[4\]"),
        (np.zeros((2, 2, 2), dtype=np.int8), 0.1, basepose.InputError, "2-D"),
        (np.array([[0, 101]]), 0.1, basepose.CostmapError, r"data\[1\] is 101"),
        (np.array([[0, 0], [-2, 0]]), 0.1, basepose.CostmapError, r"data\[2\] is -2"),
        (np.array([[0, 300]], dtype=np.uint16), 0.1, basepose.CostmapError, r"data\[1\] is 300"),
        (np.array([["a"]]), 0.1, basepose.InputError, "dtype"),
    ],
)
def test_bad_arrays(data: np.ndarray, resolution: float, error: type, match: str) -> None:
    with pytest.raises(error, match=match):
        basepose.Costmap.from_array(data, resolution)


def test_bad_origin() -> None:
    with pytest.raises(basepose.CostmapError, match="origin is"):
        basepose.Costmap.from_array(np.zeros((2, 2), dtype=np.int8), 0.1, (math.inf, 0.0))
    with pytest.raises(basepose.InputError, match="origin"):
        basepose.Costmap.from_array(np.zeros((2, 2), dtype=np.int8), 0.1, (0.0, 0.0, 0.0))


def test_bad_footprints_and_margins() -> None:
    costmap, _ = lone_obstacle()
    with pytest.raises(basepose.InputError, match="at least 3 points, got 2"):
        costmap.inflate([[0.0, 0.0], [1.0, 0.0]])
    with pytest.raises(basepose.InputError, match="collinear"):
        costmap.inflate([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])
    with pytest.raises(basepose.InputError, match=r"footprint point 1 is \[NaN, 0\]"):
        costmap.inflate([[0.0, 0.0], [math.nan, 0.0], [0.0, 1.0]])
    with pytest.raises(basepose.InputError, match=r"\(N, 2\)"):
        costmap.inflate([0.1, 0.2, 0.3])
    for radius, text in ((0.0, "0"), (-0.3, "-0.3"), (math.inf, "inf")):
        with pytest.raises(basepose.InputError, match=f"footprint radius is {text}, but must be positive"):
            costmap.inflate(radius)
    with pytest.raises(basepose.InputError, match="safety margin is -0.1"):
        costmap.inflate(0.3, -0.1)
    with pytest.raises(basepose.InputError, match="samples is 0"):
        basepose.initial_pose(costmap, (0.0, 0.0), samples=0)
    with pytest.raises(basepose.InputError, match="arm must be one of"):
        basepose.initial_pose(costmap, (0.0, 0.0), arm="middle")
    with pytest.raises(basepose.InputError, match="object"):
        basepose.initial_pose(costmap, (0.0, math.inf))


VALID_YAML = (
    "image: map.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n"
)


def write_map(
    tmp_path: Path, yaml: str = VALID_YAML, image: bytes | None = b"P5 2 2 255\n\x00\xff\xff\xff"
) -> Path:
    if image is not None:
        (tmp_path / "map.pgm").write_bytes(image)
    path = tmp_path / "map.yaml"
    path.write_text(yaml)
    return path


def test_a_valid_written_map_loads(tmp_path: Path) -> None:
    costmap = basepose.Costmap.from_ros_map(write_map(tmp_path))
    np.testing.assert_array_equal(costmap.occupancy, [[0, 0], [100, 0]])


@pytest.mark.parametrize(
    ("yaml", "match"),
    [
        ("image: map.pgm\nresolution: [0.1\n", "malformed map YAML"),
        (VALID_YAML.replace("resolution: 0.1\n", ""), 'no "resolution" key'),
        (VALID_YAML.replace("free_thresh: 0.2\n", ""), 'no "free_thresh" key'),
        (VALID_YAML.replace("resolution: 0.1", "resolution: 0"), '"resolution" is 0'),
        (VALID_YAML.replace("resolution: 0.1", "resolution: fine"), '"fine"'),
        (VALID_YAML.replace("[0, 0, 0]", "[0, 0]"), r"\[0, 0\]"),
        (VALID_YAML.replace("[0, 0, 0]", "[0, 0, 1.57]"), "yaw is 1.57"),
        (VALID_YAML + "mode: binary\n", '"binary"; valid modes: trinary, scale, raw'),
    ],
)
def test_bad_yaml_is_a_map_file_error_naming_file_and_value(tmp_path: Path, yaml: str, match: str) -> None:
    with pytest.raises(basepose.MapFileError, match=match) as info:
        basepose.Costmap.from_ros_map(write_map(tmp_path, yaml))
    assert "map.yaml" in str(info.value)


def test_missing_files_are_file_read_errors(tmp_path: Path) -> None:
    with pytest.raises(basepose.FileReadError, match="nothing.yaml") as info:
        basepose.Costmap.from_ros_map(tmp_path / "nothing.yaml")
    assert isinstance(info.value, OSError)
    with pytest.raises(basepose.FileReadError, match="map.pgm"):
        basepose.Costmap.from_ros_map(write_map(tmp_path, image=None))


@pytest.mark.parametrize(
    ("image", "match"),
    [
        (b"P5 2 2 255\n\x00", "truncated"),
        (b"P5 2 2\n", "maxval"),
        (b"GIF89a....", "not a PGM or PNG"),
        (b"\x89PNG\r\n\x1a\n\x00\x00\x00", "PNG"),
        (b"", "not a PGM or PNG"),
    ],
)
def test_bad_images_are_map_file_errors(tmp_path: Path, image: bytes, match: str) -> None:
    with pytest.raises(basepose.MapFileError, match=match) as info:
        basepose.Costmap.from_ros_map(write_map(tmp_path, image=image))
    assert "map.pgm" in str(info.value)


def test_bisection_refuses_non_finite_points_and_bad_tolerances() -> None:
    costmap, (cx, cy) = lone_obstacle(n=41, resolution=0.05)
    inflated = costmap.inflate(0.2)
    with pytest.raises(basepose.InputError, match="start"):
        inflated.free_fraction((math.nan, cy), (cx, cy))
    with pytest.raises(basepose.InputError, match="end"):
        inflated.free_fraction((cx - 0.8, cy), (math.inf, cy))
    for tolerance in (0.0, -1.0, math.nan):
        with pytest.raises(basepose.InputError, match="tolerance"):
            inflated.free_fraction((cx - 0.8, cy), (cx, cy), tolerance)


def test_a_bool_is_not_a_radius_and_an_initial_pose_counts_its_samples() -> None:
    costmap = basepose.Costmap.from_array(np.zeros((60, 60), dtype=bool), 0.1)
    with pytest.raises(basepose.InputError, match="got True"):
        costmap.inflate(True)
    pose = basepose.initial_pose(costmap.inflate(0.3), (3.0, 3.0), samples=24)
    assert len(pose.samples) == 24 and "samples=24" in repr(pose)


def test_a_map_image_given_for_its_yaml_says_what_is_expected(tmp_path) -> None:  # type: ignore[no-untyped-def]
    pgm = tmp_path / "room.pgm"
    pgm.write_bytes(b"P5\n4 4\n255\n" + bytes(range(200, 216)))
    with pytest.raises(
        basepose.MapFileError,
        match=r"room\.pgm.*PGM image, not a YAML file.*map_server map is read from its YAML",
    ):
        basepose.Costmap.from_ros_map(pgm)
    png = tmp_path / "room.png"
    png.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(32))
    with pytest.raises(basepose.MapFileError, match="PNG image"):
        basepose.Costmap.from_ros_map(png)
    binary = tmp_path / "room.yaml"
    binary.write_bytes(b"image: \xff\xfe\n")
    with pytest.raises(basepose.MapFileError, match=r"not text \(UTF-8\)"):
        basepose.Costmap.from_ros_map(binary)
