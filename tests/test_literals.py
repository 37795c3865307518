"""The `Literal` names of `basepose.literals` are exactly the names the core takes and gives."""

from __future__ import annotations

import re
import typing
from collections.abc import Callable

import numpy as np
import pytest

import basepose
from basepose import literals

TWO_LINKS = """<robot name="t">
  <link name="root"/><link name="tip"/>
  <joint name="j" type="revolute">
    <parent link="root"/><child link="tip"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>"""


def valid_names(call: Callable[[str], object]) -> tuple[str, ...]:
    """The names the error for a bad name lists, in its order."""
    with pytest.raises(basepose.InputError) as raised:
        call("no such name")
    listed = re.search(r"must be one of (.*); got", str(raised.value)) or re.search(
        r"is not one of: (.*)$", str(raised.value)
    )
    assert listed, str(raised.value)
    return tuple(name.strip().strip("'") for name in listed.group(1).split(","))


def robot() -> basepose.Robot:
    return basepose.Robot.from_urdf(TWO_LINKS, "tip")


def test_the_axes_are_what_free_takes() -> None:
    names = typing.get_args(literals.Axis)
    assert valid_names(lambda name: basepose.solve(robot(), np.eye(4), free=[name])) == names
    for name in names:
        basepose.solve(robot(), np.eye(4), free=[name])


def test_the_free_frames_are_what_free_frame_takes() -> None:
    names = typing.get_args(literals.FreeFrame)
    assert valid_names(lambda name: basepose.solve(robot(), np.eye(4), free_frame=name)) == names  # type: ignore[arg-type]
    for name in names:
        basepose.solve(robot(), np.eye(4), free_frame=name)


def test_the_scores_are_what_the_baselines_take() -> None:
    names = typing.get_args(literals.Score)
    assert valid_names(lambda name: basepose.GridSearchOptions(score=name)) == names  # type: ignore[arg-type]
    for name in names:
        assert basepose.GridSearchOptions(score=name).score == name


def test_the_bases_are_what_robots_take_and_show() -> None:
    assert valid_names(lambda name: basepose.Robot.from_urdf(TWO_LINKS, "tip", base=name)) == (
        "planar",
        "fixed",
    )
    for name in ("planar", "fixed"):
        assert basepose.Robot.from_urdf(TWO_LINKS, "tip", base=name).base == name


def test_the_statuses_are_the_cores_and_candidates_add_skipped() -> None:
    _, (_, _, columns) = basepose.solve(robot(), np.eye(4)).__reduce__()
    statuses = typing.get_args(literals.Status)
    assert statuses == tuple(columns["status_names"])
    assert typing.get_args(literals.CandidateStatus) == (*statuses, "skipped")
