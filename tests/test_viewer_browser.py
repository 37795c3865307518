"""basepose.view in a real browser: a saved page, alone in an empty folder, rendered by headless
Chromium (Debian's ``chromium``; CI's ``.ci/run`` installs it) with every network request refused.
The screenshot must show the robot and the obstacle where a pinhole camera of the view's eye,
focus and field of view projects them, in their colours, and the floor in its colour.

Without chromium on PATH the tests are skipped, or fail when BASEPOSE_REQUIRE_SHARED is set (as
in CI), like the tests of the third-party data.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import basepose
from basepose.viewer import BACKGROUND, COLOURS, FLOOR_COLOURS, FOV

Image = pytest.importorskip("PIL.Image")

WIDTH, HEIGHT = 800, 600
EYE = np.array([2.6, -2.4, 1.9])
FOCUS = np.array([0.0, 0.4, 0.5])
CRATE = np.array([0.1, 1.3, 0.25])  # the obstacle's centre; it is 0.5 m a side


@pytest.fixture(scope="module")
def chromium() -> str:
    path = shutil.which("chromium")
    if path is None:
        message = "needs Debian's chromium on PATH (`apt-get install chromium`; CI's .ci/run installs it)"
        if os.environ.get("BASEPOSE_REQUIRE_SHARED"):
            pytest.fail(f"{message}, and BASEPOSE_REQUIRE_SHARED is set")
        pytest.skip(message)
    return path


def screenshot(chromium: str, page: Path, out: Path) -> np.ndarray:
    """``page`` rendered at WIDTH x HEIGHT, every host name unresolvable and every request sent to
    a proxy that is not there: a page that needs the network renders nothing."""
    profile = out.parent / "profile"
    command = [
        chromium,
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--enable-unsafe-swiftshader",
        f"--user-data-dir={profile}",
        "--host-resolver-rules=MAP * ~NOTFOUND",
        "--proxy-server=http://127.0.0.1:9",
        "--proxy-bypass-list=<-loopback>",
        f"--window-size={WIDTH},{HEIGHT}",
        "--virtual-time-budget=8000",
        f"--screenshot={out}",
        page.as_uri(),
    ]
    result = subprocess.run(command, capture_output=True, text=True, timeout=180)
    assert out.is_file(), f"chromium wrote no screenshot (exit {result.returncode}): {result.stderr[-2000:]}"
    with Image.open(out) as image:
        return np.asarray(image.convert("RGB"), dtype=float)


def project(point: np.ndarray) -> tuple[int, int]:
    """Where a pinhole camera at EYE looking at FOCUS, z up, FOV vertical, puts ``point`` (pixels)."""
    back = (EYE - FOCUS) / np.linalg.norm(EYE - FOCUS)
    right = np.cross([0.0, 0.0, 1.0], back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    d = point - EYE
    depth = -float(d @ back)
    assert depth > 0, "the point is behind the camera"
    f = 1.0 / np.tan(np.radians(FOV) / 2)
    ndc_x = f * float(d @ right) / depth / (WIDTH / HEIGHT)
    ndc_y = f * float(d @ up) / depth
    return round((ndc_x + 1) / 2 * WIDTH), round((1 - ndc_y) / 2 * HEIGHT)


def chroma(rgb: np.ndarray) -> np.ndarray:
    """A colour scaled to its brightest channel: what matte shading under white light keeps."""
    rgb = np.asarray(rgb, dtype=float)
    return rgb / max(float(rgb.max()), 1.0)


def rgb(colour: int) -> np.ndarray:
    return np.array([(colour >> 16) & 255, (colour >> 8) & 255, colour & 255], dtype=float)


def patch(image: np.ndarray, pixel: tuple[int, int], half: int = 2) -> np.ndarray:
    u, v = pixel
    assert 0 <= u < WIDTH and 0 <= v < HEIGHT, f"{pixel} is outside the image"
    return np.median(image[v - half : v + half + 1, u - half : u + half + 1].reshape(-1, 3), axis=0)


# An obstacle named after a member of every JavaScript object is drawn as any other.
@pytest.mark.parametrize("name", ["crate", "constructor", "__proto__"])
def test_saved_view_renders_offline(chromium: str, tmp_path: Path, name: str) -> None:
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    scene = basepose.Scene()
    pose = np.eye(4)
    pose[:3, 3] = CRATE
    scene.add_box(name, (0.5, 0.5, 0.5), pose)
    floor = basepose.Costmap.from_array(np.zeros((80, 80), dtype=bool), 0.05, origin=(-2.0, -2.0))
    view = basepose.view(robot, scene=scene, costmap=floor).set_camera(EYE, FOCUS)
    folder = tmp_path / "alone"
    folder.mkdir()
    page = view.save_html(folder / "view.html")
    image = screenshot(chromium, page, tmp_path / "view.png")

    assert image.shape == (HEIGHT, WIDTH, 3)
    # Not blank: many colours, and the robot and the obstacle each cover part of the picture.
    pixels = image.reshape(-1, 3)
    assert len(np.unique(pixels, axis=0)) > 50
    for colour in (COLOURS["robot"], COLOURS["obstacle"]):
        near = np.all(
            np.abs(pixels / np.maximum(pixels.max(axis=1, keepdims=True), 1) - chroma(rgb(colour))) < 0.1,
            axis=1,
        )
        assert near.mean() > 0.005, f"{colour:06x} covers {near.mean():.2%} of the picture"

    # The robot's base link and the obstacle are where the camera projects them.
    base = robot.collision_shapes(robot.mid_configuration())[0]
    base_centre = np.asarray(base.pose)[:3, 3]
    for part, point, colour in (
        ("base link", base_centre, COLOURS["robot"]),
        (name, CRATE, COLOURS["obstacle"]),
    ):
        seen = patch(image, project(point))
        np.testing.assert_allclose(
            chroma(seen), chroma(rgb(colour)), atol=0.1, err_msg=f"{part} at {project(point)}: {seen}"
        )
    # The floor (unlit) in its colour beside the robot; the background above the horizon.
    floor_point = np.array([1.0, 0.3, 0.0])
    np.testing.assert_allclose(patch(image, project(floor_point)), FLOOR_COLOURS[0], atol=6)
    top = patch(image, (WIDTH // 2, 3))
    assert np.all(np.abs(top - BACKGROUND[0]) < 12), top
