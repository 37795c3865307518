"""Shared paths and model lists for basepose's Python tests.

Tests get the (model file, tip) cases by naming a ``model_tip`` argument (parametrised by
``pytest_generate_tests`` below), and the paths through the fixtures ``urdf_dir``, ``data_dir``
and ``robots_dir``, so they do not import this module.  Tests never read anything outside the
repository: the published URDFs they need are copied into tests/data/robots/.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import basepose

REPO_ROOT = Path(__file__).resolve().parents[1]
URDF_DIR = REPO_ROOT / "urdf"  # basepose's own models (written by tools/make_models.py)
DATA_DIR = REPO_ROOT / "tests" / "data"
ROBOTS_DIR = DATA_DIR / "robots"  # the published URDFs, unedited (see its README.md)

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
def robots_dir() -> Path:
    return ROBOTS_DIR


@pytest.fixture(scope="session")
def reference_poses() -> dict:
    """tests/data/reference_poses.json, written by tools/record_reference_poses.py."""
    return json.loads((DATA_DIR / "reference_poses.json").read_text())


@pytest.fixture(scope="session")
def amigo() -> basepose.Robot:
    """AMIGO's whole-body chain to the left gripper (3 base + 1 torso + 7 arm DoFs)."""
    return basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
