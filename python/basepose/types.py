"""The names basepose's functions accept and return, as ``Literal`` types for annotations.

>>> from basepose.types import Axis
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
]

#: What a baseline search maximises.
Score = Literal["manipulability", "joint_limits"]

__all__ = ["Axis", "FreeFrame", "Score", "Status"]
