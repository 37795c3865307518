"""Type stubs of the native module ``basepose._basepose`` (checked with ``mypy.stubtest``)."""

from collections.abc import Callable, Sequence
from os import PathLike
from typing import Any, final

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = [
    "BaseposeError",
    "BatchSolution",
    "FileReadError",
    "InputError",
    "LinkNotFoundError",
    "Robot",
    "Solution",
    "StartPoseError",
    "UrdfError",
    "__version__",
    "solve",
    "solve_many",
]

class BaseposeError(Exception): ...
class InputError(BaseposeError, ValueError): ...
class UrdfError(BaseposeError, ValueError): ...
class LinkNotFoundError(UrdfError): ...
class FileReadError(BaseposeError, OSError): ...
class StartPoseError(BaseposeError, ValueError): ...

_Array = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike

@final
class Robot:
    @staticmethod
    def from_urdf(
        path_or_xml: str | PathLike[str], tip: str, base: str = "planar", soft_limits: bool = False
    ) -> Robot: ...
    @property
    def name(self) -> str: ...
    @property
    def root_link(self) -> str: ...
    @property
    def tip_link(self) -> str: ...
    @property
    def base(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def lower(self) -> _Array: ...
    @property
    def upper(self) -> _Array: ...
    def fk(self, q: _ArrayLike) -> _Array: ...
    def jacobian(self, q: _ArrayLike) -> _Array: ...
    def mid_configuration(self) -> _Array: ...
    def random_configuration(
        self,
        rng: np.random.Generator | int | None = None,
        *,
        base_x: tuple[float, float] = (-1.0, 1.0),
        base_y: tuple[float, float] = (-1.0, 1.0),
    ) -> _Array: ...
    def within_limits(self, q: _ArrayLike) -> bool: ...
    def to_urdf(self) -> str: ...

@final
class Solution:
    @property
    def q(self) -> _Array: ...
    @property
    def base_pose(self) -> _Array: ...
    @property
    def converged(self) -> bool: ...
    @property
    def status(self) -> str: ...
    @property
    def iterations(self) -> int: ...
    @property
    def restarts(self) -> int: ...
    @property
    def damped_iterations(self) -> int: ...
    @property
    def truncated_iterations(self) -> int: ...
    @property
    def position_error(self) -> float: ...
    @property
    def rotation_error(self) -> float: ...
    @property
    def cost(self) -> float: ...
    @property
    def trace(self) -> dict[str, npt.NDArray[Any]] | None: ...

def solve(
    robot: Robot,
    target: _ArrayLike,
    q0: _ArrayLike | None = None,
    *,
    free: Sequence[str] = (),
    free_frame: str = "world",
    weights: _ArrayLike | None = None,
    gain: float | _ArrayLike | None = None,
    dt: float = 1.0,
    joint_limit_gain: float | _ArrayLike | None = None,
    tol: float = 1e-05,
    max_iterations: int = 500,
    max_restarts: int | None = None,
    record: bool = False,
    move_out_of_obstacle: bool = False,
    preset: str = "basepose",
) -> Solution: ...

@final
class BatchSolution:
    @property
    def q(self) -> _Array: ...
    @property
    def base_pose(self) -> _Array: ...
    @property
    def converged(self) -> npt.NDArray[np.bool_]: ...
    @property
    def iterations(self) -> npt.NDArray[np.int64]: ...
    @property
    def restarts(self) -> npt.NDArray[np.int64]: ...
    @property
    def position_error(self) -> _Array: ...
    @property
    def rotation_error(self) -> _Array: ...
    @property
    def cost(self) -> _Array: ...
    @property
    def status(self) -> list[str]: ...
    def __len__(self, /) -> int: ...
    def __getitem__(self, key: int, /) -> Solution: ...

def solve_many(
    robot: Robot,
    targets: _ArrayLike,
    q0: _ArrayLike | None = None,
    *,
    free: Sequence[str] = (),
    free_frame: str = "world",
    weights: _ArrayLike | None = None,
    gain: float | _ArrayLike | None = None,
    dt: float = 1.0,
    joint_limit_gain: float | _ArrayLike | None = None,
    tol: float = 1e-05,
    max_iterations: int = 500,
    max_restarts: int | None = None,
    record: bool = False,
    move_out_of_obstacle: bool = False,
    preset: str = "basepose",
    threads: int | None = None,
    progress: bool | Callable[[int, int], object] | None = None,
) -> BatchSolution: ...
