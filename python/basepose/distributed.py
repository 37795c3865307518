"""Batches of base placements spread over a Ray cluster (``pip install 'basepose[ray]'``).

:func:`solve_many` splits a batch into chunks, puts the robot, the costmap, the scene and the
options into Ray's object store once, and solves each chunk with the local :func:`basepose.solve_many` in a Ray
task on some worker of the cluster. The result is the :class:`basepose.BatchSolution` that the
local call returns, in the same order and bit for bit, because each solve depends on its own
target and start alone. A worker process that dies while it holds a chunk loses nothing: Ray runs
the chunk again elsewhere (``max_retries`` times).

Ray is imported when :func:`solve_many` is called, so ``import basepose`` and
``import basepose.distributed`` never need it.

Example::

    import basepose, basepose.distributed

    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    batch = basepose.distributed.solve_many(robot, targets, free="yaw", address="auto")
"""

from __future__ import annotations

import logging
import sys
from collections import OrderedDict
from collections.abc import Callable, Iterable, Sequence
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

import basepose

if TYPE_CHECKING:
    from types import ModuleType

__all__ = ["DEFAULT_CHUNK_SIZE", "solve_many"]

#: Targets per Ray task when ``chunk_size`` is not given. Chunks of this size cost Ray's
#: scheduling (a few milliseconds per task) under 10% of a chunk's solve time (BENCHMARKS.md).
DEFAULT_CHUNK_SIZE = 20_000

#: What a worker keeps of the objects it was sent (robot, costmap, scene, options): the most recent
#: batches' shared objects, so that a worker unpickles them once per batch, not once per chunk.
_CACHE_BATCHES = 4
_shared_cache: OrderedDict[bytes, tuple[Any, ...]] = OrderedDict()

#: A task axis that ``free`` may name.
Axis = Literal["x", "y", "z", "roll", "pitch", "yaw"]


def _ray() -> ModuleType:
    """The ``ray`` module, or an ImportError that names the extra to install."""
    try:
        import ray
    except ImportError as error:
        raise ImportError(
            "basepose.distributed needs Ray: pip install 'basepose[ray]' (or pip install ray)"
        ) from error
    return ray


def _shared(ref: Any) -> tuple[Any, ...]:
    """The batch's shared objects on this worker, fetched and unpickled once per batch."""
    key = ref.binary()
    if key in _shared_cache:
        _shared_cache.move_to_end(key)
        return _shared_cache[key]
    value = _ray().get(ref)
    _shared_cache[key] = value
    while len(_shared_cache) > _CACHE_BATCHES:
        _shared_cache.popitem(last=False)
    return value


def _solve_chunk(
    shared: list[Any], start: int, targets: np.ndarray, q0: np.ndarray | None, threads: int
) -> basepose.BatchSolution:
    """One chunk, solved on a Ray worker with the local ``solve_many``.

    ``shared`` holds the object reference of ``(robot, keywords)`` (the keyword arguments of
    ``solve_many`` that every chunk shares) inside a list, so that Ray passes the reference itself and the worker can keep what it unpickled.
    A target's error names its index in the whole batch (``start`` plus its index in the chunk).
    """
    robot, keywords = _shared(shared[0])
    try:
        return basepose.solve_many(robot, targets, q0, threads=threads, **keywords)
    except basepose.BaseposeError as error:
        if error.index is None:
            raise
        # The message starts with the target's name, as the chunk numbers it.
        rest = str(error).removeprefix(f"targets[{error.index}]")
        renamed = type(error)(f"targets[{start + error.index}]{rest}")
        for attribute in ("path", "link", "joint", "nearest"):
            setattr(renamed, attribute, getattr(error, attribute))
        renamed.index = start + error.index
        raise renamed from None


_remote: dict[str, Any] = {}


def _remote_chunk(ray: ModuleType) -> Any:
    """``_solve_chunk`` as a Ray remote function, made once per process (Ray exports it once)."""
    if "chunk" not in _remote:
        _remote["chunk"] = ray.remote(_solve_chunk)
    return _remote["chunk"]


def _positive(value: object, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise basepose.InputError(f"{what} must be an integer >= 1, got {value!r}")
    return int(value)


def _progress_reporter(progress: object, total: int) -> Callable[[int], None] | None:
    """``progress=`` as a function of the targets done: None, a bar on stderr, or the callback."""
    if progress is None or progress is False:
        return None
    if progress is True:
        terminal = sys.stderr.isatty()

        def bar(done: int) -> None:
            filled = 30 * done // max(total, 1)
            line = f"solve_many (Ray): [{'#' * filled}{'.' * (30 - filled)}] {done}/{total} solved"
            if terminal:
                sys.stderr.write(f"\r{line}" + ("\n" if done == total else ""))
            else:
                sys.stderr.write(line + "\n")
            sys.stderr.flush()

        return bar
    if callable(progress):
        return lambda done: progress(done, total)
    raise basepose.InputError(
        f"progress must be True, False, None or a callable f(done, total), got {type(progress).__name__}"
    )


def _connect(ray: ModuleType, address: str | None) -> None:
    """Joins the cluster at ``address`` (None: the one Ray finds, or a new local instance)."""
    if address is not None and not isinstance(address, str):
        raise basepose.InputError(
            f"address must be None or a Ray address such as 'auto' or 'ray://host:10001', got {address!r}"
        )
    if not ray.is_initialized():
        ray.init(address=address, logging_level=logging.WARNING)


def solve_many(
    robot: basepose.Robot,
    targets: Any,
    q0: Any = None,
    *,
    costmap: basepose.Costmap | None = None,
    reachable_from: Any = None,
    scene: basepose.Scene | None = None,
    free: Axis | Sequence[Axis] = (),
    free_frame: Literal["world", "target"] = "world",
    approach: Any = None,
    options: basepose.SolverOptions | None = None,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    cpus_per_task: int = 1,
    max_retries: int = 3,
    address: str | None = None,
    progress: bool | Callable[[int, int], object] | None = None,
    base_tolerance: Any = None,
) -> basepose.BatchSolution:
    """Solves many targets on a Ray cluster; the result equals that of :func:`basepose.solve_many`.

    The batch is cut into chunks of ``chunk_size`` targets. The robot, costmap, scene, options and
    free axes go to Ray's object store once (``ray.put``); each chunk is a Ray task that solves its
    targets with the local ``basepose.solve_many`` on ``cpus_per_task`` threads. At most two
    chunks per schedulable task slot are in flight at a time, so the object store holds a bounded
    part of the batch. The chunks' results are joined in order.

    Args:
        robot: The robot.
        targets: The tip's goals, an (N, 4, 4) stack of poses.
        q0: One start (dof,) for every target, (N, dof) starts, or None (as in ``basepose.solve``).
        costmap: Keeps the base centre where this (inflated) costmap is free.
        reachable_from: The robot's position (x, y): every base is kept where it can drive from
            there (as in ``basepose.solve_many``). Needs ``costmap``.
        scene: Keeps the whole body clear of these obstacles, as in :func:`basepose.solve`.
        free: Task axes left unconstrained, the same for every target.
        free_frame: ``"world"`` or ``"target"``.
        approach: An offset ``(dx, dy, dz)`` in each target's frame: a straight approach, as in
            :func:`basepose.solve` (``BatchSolution.approach_path`` holds the paths).
        options: How the solver is tuned; None for ``SolverOptions()``.
        chunk_size: Targets per Ray task, at least 1.
        cpus_per_task: The CPUs each task asks Ray for and the threads it solves on, at least 1.
        max_retries: How often Ray runs a chunk again when the worker process holding it dies
            (Ray's ``max_retries``); errors raised by basepose itself are not retried.
        address: None to join the cluster Ray finds (``RAY_ADDRESS``, or a ``ray start`` on this
            machine) or else start a local instance; ``"auto"`` or ``"ray://host:10001"`` to join
            that cluster. Ignored when Ray is already initialised in this process (that connection
            is used, and left open).
        progress: True to print a bar on stderr (a line per chunk when stderr is not a terminal),
            or a callable ``f(done, total)`` called with the targets solved after each chunk; None
            or False for neither. A callback that raises stops the batch (the chunks in flight are
            cancelled) and its exception is raised.
        base_tolerance: Room for the base's navigation error ``(dx, dy, dtheta)``, the same for
            every target, as in :func:`basepose.solve`.

    Returns:
        BatchSolution: The results as arrays, one row per target, in the order of ``targets``.

    Raises:
        ImportError: Ray is not installed (``pip install 'basepose[ray]'``).
        InputError: Bad targets, starts, free axes, approach, scene, options, chunk size, CPUs, retries,
            address or progress; a target's own error names its index in the whole batch
            (``targets[i]: ...``).
        UrdfError: A scene is given, but the robot has no collision model.
        NoFreePoseError: On a costmap without q0, no circle sample around a target is free.
        ray.exceptions.RayError: The cluster failed beyond the retries (a chunk's worker died more
            than ``max_retries`` times, or the cluster went away).
    """
    ray = _ray()
    chunk_size = _positive(chunk_size, "chunk_size")
    cpus_per_task = _positive(cpus_per_task, "cpus_per_task")
    if isinstance(max_retries, bool) or not isinstance(max_retries, int | np.integer) or max_retries < 0:
        raise basepose.InputError(f"max_retries must be an integer >= 0, got {max_retries!r}")
    if not isinstance(robot, basepose.Robot):
        raise basepose.InputError(f"robot must be a basepose.Robot, got {robot!r}")
    try:
        poses = np.asarray(targets, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise basepose.InputError(f"targets must be an (N, 4, 4) array of poses: {error}") from None
    if poses.ndim != 3 or poses.shape[1:] != (4, 4):
        raise basepose.InputError(f"targets must be an (N, 4, 4) array of poses, got shape {poses.shape}")
    total = len(poses)
    starts = None if q0 is None else np.asarray(q0, dtype=np.float64)
    per_target = starts is not None and starts.ndim == 2
    if per_target and starts is not None and starts.shape != (total, robot.dof):
        raise basepose.InputError(
            f"q0 must have shape ({robot.dof},) or ({total}, {robot.dof}), got {starts.shape}"
        )
    if not isinstance(free, str) and isinstance(free, Iterable):
        free = tuple(free)  # read once: the check below and the chunks see the same axes
    report = _progress_reporter(progress, total)
    # The arguments every chunk shares are checked here, once, by the local call on no targets
    # (robot, starts, costmap, scene, free axes and options for this robot): a chunk can then only fail
    # on a target of its own.
    empty = basepose.solve_many(
        robot,
        poses[:0],
        None if starts is None else starts[:0] if per_target else starts,
        costmap=costmap,
        reachable_from=reachable_from,
        scene=scene,
        free=free,
        free_frame=free_frame,
        approach=approach,
        options=options,
        threads=1,
        base_tolerance=base_tolerance,
    )
    if total == 0:
        return empty
    _connect(ray, address)
    # What every chunk shares goes to the object store once (the scene pickles as its YAML text).
    keywords = {
        "costmap": costmap,
        "reachable_from": None if reachable_from is None else tuple(np.asarray(reachable_from, dtype=float)),
        "scene": scene,
        "free": free,
        "free_frame": free_frame,
        "approach": None if approach is None else tuple(np.asarray(approach, dtype=float)),
        "options": options,
        "base_tolerance": None if base_tolerance is None else tuple(np.asarray(base_tolerance, dtype=float)),
    }
    shared = ray.put((robot, keywords))
    task = _remote_chunk(ray).options(
        num_cpus=cpus_per_task, max_retries=int(max_retries), retry_exceptions=False
    )
    slots = max(1, int(ray.cluster_resources().get("CPU", 1)) // cpus_per_task)
    window = 2 * slots
    bounds = [(a, min(a + chunk_size, total)) for a in range(0, total, chunk_size)]
    results: list[basepose.BatchSolution | None] = [None] * len(bounds)
    pending: dict[Any, int] = {}
    submitted = done = 0
    try:
        while submitted < len(bounds) or pending:
            while submitted < len(bounds) and len(pending) < window:
                a, b = bounds[submitted]
                chunk_q0 = starts[a:b] if per_target and starts is not None else starts
                ref = task.remote([shared], a, poses[a:b], chunk_q0, cpus_per_task)
                pending[ref] = submitted
                submitted += 1
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                index = pending.pop(ref)
                try:
                    results[index] = ray.get(ref)
                except ray.exceptions.RayTaskError as error:
                    if isinstance(error.cause, basepose.BaseposeError):
                        raise error.cause from None
                    raise
                a, b = bounds[index]
                done += b - a
                if report is not None:
                    report(done)
    finally:
        for ref in pending:
            ray.cancel(ref)
    parts = [part for part in results if part is not None]
    if len(parts) != len(bounds):  # pragma: no cover - every chunk is stored or has raised
        raise basepose.InternalError("internal error (please report it): a chunk's result is missing")
    return parts[0] if len(parts) == 1 else basepose.BatchSolution._concat(parts)
