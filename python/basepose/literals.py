"""The names basepose's functions accept and return, as ``Literal`` types for annotations.

>>> from basepose.literals import Axis
>>> free: tuple[Axis, ...] = ("yaw",)
"""

from __future__ import annotations

from typing import Literal

#: A task axis that ``solve(..., free=...)`` can leave unconstrained.
Axis = Literal["x", "y", "z", "roll", "pitch", "yaw"]

#: The frame free axes are named in.
FreeFrame = Literal["world", "target"]

#: How a solve ended (``Solution.status``).
Status = Literal[
    "converged",
    "max_iterations",
    "out_of_reach",
    "base_blocked",
    "joint_limits",
    "stalled",
    "outside_limits",
    "base_not_free",
    "collision_blocked",
    "in_collision",
    "no_free_start",
    "time_limit",
    "base_tolerance",
    "approach_blocked",
    "target_in_obstacle",
]

#: What a baseline search maximises.
Score = Literal["manipulability", "joint_limits"]

#: A criterion ``solve_best(..., rank=...)`` ranks candidates by (or weighs in a dict of weights).
Rank = Literal["joint_limit_cost", "travel", "clearance"]

#: How a candidate of ``solve_best`` ended (``Choice.status``): a solve's status, or not solved.
CandidateStatus = Literal[Status, "skipped"]

__all__ = ["Axis", "CandidateStatus", "FreeFrame", "Rank", "Score", "Status"]
