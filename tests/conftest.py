"""Shared paths and model lists for basepose's Python tests.

Tests get the (model file, tip) cases by naming a ``model_tip`` argument (parametrised by
``pytest_generate_tests`` below), and the paths through the fixtures ``urdf_dir``, ``data_dir``,
``shared_dir`` and ``robots_dir``, so they do not import this module.

Third-party data (the published robots, their meshes and SRDFs, nav2's maps) is not part of the
repository: tests read it from ``$BASEPOSE_SHARED`` or ``../shared`` beside the repository. When
that folder is absent they are skipped with a message naming it, unless ``BASEPOSE_REQUIRE_SHARED``
is set (``.ci/run`` sets it), which turns the skip into a failure.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

import basepose

REPO_ROOT = Path(__file__).resolve().parents[1]
URDF_DIR = REPO_ROOT / "urdf"  # basepose's own models (written by tools/make_models.py)
DATA_DIR = REPO_ROOT / "tests" / "data"
SHARED_DIR = Path(os.environ.get("BASEPOSE_SHARED", REPO_ROOT.parent / "shared"))

# The shipped models and their arm tips.
models = [
    ("amigo.urdf", ["amigo/grippoint_left", "amigo/grippoint_right"]),
    ("pr2.urdf", ["l_gripper_tool_frame", "r_gripper_tool_frame"]),
]

# One case per (model file, tip).
MODEL_TIPS = [(file, tip) for file, tips in models for tip in tips]


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "model_tip" in metafunc.fixturenames:
        metafunc.parametrize("model_tip", MODEL_TIPS, ids=[f"{f}:{t}" for f, t in MODEL_TIPS])


@pytest.fixture(scope="session")
def urdf_dir() -> Path:
    return URDF_DIR


@pytest.fixture(scope="session")
def data_dir() -> Path:
    return DATA_DIR


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    """The third-party data folder; skips the test (fails it under BASEPOSE_REQUIRE_SHARED) when absent."""
    if not SHARED_DIR.is_dir():
        message = f"needs the third-party data folder {SHARED_DIR} (set BASEPOSE_SHARED to another folder)"
        if os.environ.get("BASEPOSE_REQUIRE_SHARED"):
            pytest.fail(f"{message}, and BASEPOSE_REQUIRE_SHARED is set")
        pytest.skip(message)
    return SHARED_DIR


@pytest.fixture(scope="session")
def robots_dir(shared_dir: Path) -> Path:
    """The published URDFs (see its README.md); their meshes are in ``packages/``, SRDFs in ``srdf/``."""
    return shared_dir / "robots"


#: The published PR2's finger joints at 0 (closed), as its default positions have them.
PR2_GRIPPERS_CLOSED = {"l_gripper_l_finger_joint": 0.0, "r_gripper_l_finger_joint": 0.0}


@pytest.fixture(scope="session")
def published(robots_dir: Path) -> Callable[..., basepose.Robot]:
    """Loads a published robot of ``robots_dir`` with its meshes from ``packages/`` (Stretch, whose
    meshes are not published, without its collision model): ``published(file, tip, **options)``."""

    def load(file: str, tip: str, **options: Any) -> basepose.Robot:
        if file == "stretch.urdf":
            options.setdefault("collision", False)
        else:
            options.setdefault("package_dirs", [robots_dir / "packages"])
        if file == "pr2.urdf" and options.get("collision", True):
            # The grippers closed, as the reference models have them, and said so: left at their
            # default, loading warns that the gripper at the tip is closed.
            options.setdefault("joint_positions", PR2_GRIPPERS_CLOSED)
        return basepose.Robot.from_urdf(robots_dir / file, tip, **options)

    return load


@pytest.fixture(scope="session")
def maps_dir(shared_dir: Path) -> Path:
    """nav2's published maps."""
    return shared_dir / "maps"


@pytest.fixture(scope="session")
def reference_poses() -> dict:
    """tests/data/reference_poses.json, written by tools/record_reference_poses.py."""
    return json.loads((DATA_DIR / "reference_poses.json").read_text())


@pytest.fixture(scope="session")
def amigo() -> basepose.Robot:
    """AMIGO's whole-body chain to the left gripper (3 base + 1 torso + 7 arm DoFs)."""
    return basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")


@pytest.fixture(scope="session")
def scene_amigo() -> basepose.Robot:
    """AMIGO's left-arm chain for solves with a scene (``helpers.amigo_for_scenes``)."""
    from helpers import amigo_for_scenes

    return amigo_for_scenes()
