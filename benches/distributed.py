"""Throughput of ``basepose.distributed.solve_many`` on a local Ray cluster against the local
``basepose.solve_many`` on the same cores and the same targets, and what that predicts for a
10^8-task job on a cluster.

Targets: AMIGO's left arm, FK of seeded random configurations within limits (base within 1 m of the
origin), 10^4 distinct targets repeated to the batch size; default options, no costmap. The local
call runs on every core (``threads=None``); the Ray cluster is ``ray.init(num_cpus=CORES)`` on
this machine, one CPU per task (``cpus_per_task=1``), so both use the same cores. After a warm-up
(workers started, the remote function exported), the local call and the Ray calls of every chunk
size run in turns, 7 rounds for 10^4 targets and 2 for 10^6, so that the machine's drifts hit all
alike; the table gives the median time of each and the median of the per-round ratios local / Ray.
"overhead per chunk" is the wall time Ray adds over the local call, spread over the chunks and
multiplied by the task slots that ran them in parallel: what one chunk costs a CPU beyond its
solves.

Run: ``.venv/bin/python benches/distributed.py`` (after ``make build``; ``--quick`` for 10^4 only).
"""

from __future__ import annotations

import argparse
import logging
import os
import pickle
import statistics
import sys
import time
from collections.abc import Callable

import numpy as np

import basepose
import basepose.distributed

ROUNDS = {10_000: 7, 1_000_000: 2}
CHUNKS = {10_000: (500, 1_000, 2_500, 5_000), 1_000_000: (5_000, 20_000, 50_000, 100_000)}


def targets(robot: basepose.Robot, count: int) -> np.ndarray:
    rng = np.random.default_rng(2026)
    distinct: list[np.ndarray] = []
    while len(distinct) < 10_000:
        q = robot.random_configuration(rng)
        if np.hypot(q[0], q[1]) <= 1.0:
            distinct.append(robot.fk(q))
    stack = np.stack(distinct)
    return np.ascontiguousarray(np.tile(stack, (count // len(stack) + 1, 1, 1))[:count])


def timed(call: Callable[[], basepose.BatchSolution]) -> tuple[float, basepose.BatchSolution]:
    start = time.perf_counter()
    result = call()
    return time.perf_counter() - start, result


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="10^4 targets only")
    args = parser.parse_args()
    import ray

    cores = os.cpu_count() or 1
    robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
    start = time.perf_counter()
    ray.init(address="local", num_cpus=cores, include_dashboard=False, logging_level=logging.WARNING)
    startup = time.perf_counter() - start
    print(f"machine: {cores} cores (os.cpu_count), Python {sys.version.split()[0]}, ray {ray.__version__}")
    print(f"ray.init(num_cpus={cores}) took {startup:.2f} s")
    print()
    print(
        "| targets | how | chunk size | chunks | time (s) | targets/s | vs local | overhead per chunk (ms) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    per_core = 0.0
    best_rate: dict[int, tuple[float, int]] = {}
    for count in (10_000,) if args.quick else (10_000, 1_000_000):
        batch = targets(robot, count)
        chunks = CHUNKS[count]
        basepose.solve_many(robot, batch[:1000])
        for chunk in chunks:  # warm-up: workers started, the remote function exported
            basepose.distributed.solve_many(robot, batch[: 2 * chunk * cores], chunk_size=chunk)
        local_times: list[float] = []
        ray_times: dict[int, list[float]] = {chunk: [] for chunk in chunks}
        ratios: dict[int, list[float]] = {chunk: [] for chunk in chunks}
        for _ in range(ROUNDS[count]):  # local and Ray in turns, so that the machine's drifts hit both
            local_time, local = timed(lambda b=batch: basepose.solve_many(robot, b))
            local_times.append(local_time)
            for chunk in chunks:
                ray_time, result = timed(
                    lambda b=batch, c=chunk: basepose.distributed.solve_many(robot, b, chunk_size=c)
                )
                assert np.array_equal(result.q, local.q) and result.status == local.status, "results differ"
                ray_times[chunk].append(ray_time)
                ratios[chunk].append(local_time / ray_time)
        local_median = statistics.median(local_times)
        print(
            f"| {count:,} | local `solve_many`, {cores} threads | | | {local_median:.3f} "
            f"| {count / local_median:,.0f} | 1.00 | |"
        )
        for chunk in chunks:
            ray_median = statistics.median(ray_times[chunk])
            pieces = -(-count // chunk)
            overhead = max(ray_median - local_median, 0.0) * cores / pieces
            rate = count / ray_median
            print(
                f"| {count:,} | Ray, {cores} CPUs, 1 per task | {chunk:,} | {pieces} | {ray_median:.3f} "
                f"| {rate:,.0f} | {statistics.median(ratios[chunk]):.2f} | {1e3 * overhead:.1f} |"
            )
            if rate > best_rate.get(count, (0.0, 0))[0]:
                best_rate[count] = (rate, chunk)
        per_core = max(per_core, best_rate[count][0] / cores)
    print()
    for count, (rate, chunk) in best_rate.items():
        print(f"best chunk size for {count:,} targets: {chunk:,} ({rate:,.0f} targets/s on {cores} cores)")
    sample = basepose.solve_many(robot, targets(robot, 10_000))
    result_bytes = len(pickle.dumps(sample, protocol=5)) / len(sample)
    target_bytes = 16 * 8
    volume = 1e8 * (target_bytes + result_bytes)
    print()
    print(
        f"data through the calling process: {target_bytes} B per target out, {result_bytes:.0f} B per "
        f"result back (pickled BatchSolution): {volume / 1e9:.1f} GB for 10^8 tasks, "
        f"{volume / 1.25e9:.0f} s at 1.25 GB/s (10 Gbit/s)"
    )
    print()
    print(f"10^8 tasks at {per_core:,.0f} targets/s per core (the best Ray figure above), perfect scaling:")
    print("| machines | cores each | solve time | the larger of solve time and data time at 1.25 GB/s |")
    print("|---|---|---|---|")
    for machines, each in ((1, cores), (1, 32), (10, 32), (100, 32)):
        seconds = 1e8 / (per_core * machines * each)
        print(f"| {machines} | {each} | {seconds:,.0f} s | {max(seconds, volume / 1.25e9):,.0f} s |")
    ray.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
