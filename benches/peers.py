"""The peer benchmark: basepose against pinocchio+numpy, TRAC-IK and roboticstoolbox.

    .venv/bin/python benches/peers.py [--count 1000] [--out benches/peers_results.md]

(``make peers`` installs the ``bench`` extra into .venv and runs this.)

For AMIGO (tip ``amigo/grippoint_left``) and PR2 (tip ``l_gripper_tool_frame``), the same seeded
random reachable whole-body tasks go to every solver: the target is FK of
``robot.random_configuration(rng)`` (joints uniform within their limits, base_theta in [-pi, pi],
base x, y in the 1 m box), keeping only configurations whose base is within 1 m of the origin (as
tests/test_solve.py), a full 6-D pose. Every solver starts from the same configuration: base at the
origin, arm at mid-range (``robot.mid_configuration()``). Solvers:

- basepose: ``basepose.solve(robot, target, q0)`` with default options (tolerance 1e-5), and the
  throughput of ``basepose.solve_many`` over the same targets (1 thread and all cores);
- pinocchio+numpy: the same algorithm in Python (benches/peers_pinocchio_ik.py) on
  ``pinocchio.buildModelFromXML(robot.to_urdf())``;
- TRAC-IK (PyPI ``pytracik``) on ``robot.to_urdf()``'s chain from ``basepose_world`` to the tip,
  solve type Speed. TRAC-IK's epsilon bounds each of the six twist components separately, so
  epsilon = 1e-5 / sqrt(6) makes its own success mean |e| < 1e-5 as basepose's does; three rows:
  that epsilon with its default timeout of 5 ms, its default epsilon 1e-5 with 5 ms, and
  1e-5 / sqrt(6) with 50 ms (its timeout is wall time, so on a loaded machine 5 ms cuts it short).
  pytracik's URDF parser stores joint limits as float32 (0.4 becomes 0.4000000059604645), so
  its answers can lie up to ~7e-8 outside the URDF's limits; the bench hands it the URDF's
  limits as doubles with ``set_joint_limits`` (the base's +-1000 m and the continuous joints'
  +-FLT_MAX are left as TRAC-IK read them). The target quaternion is computed before the clock
  starts; the time is that of the ``pytracik.ik`` call alone;
- roboticstoolbox-python's C++ Levenberg-Marquardt ``ETS.ik_LM`` on the same URDF (read with
  ``URDF_read``, ``Robot.ets(start="basepose_world", end=tip)``), its defaults (method "chan",
  30 iterations per search, 100 searches, random restarts within the joint limits) with
  ``tol = 0.5 * (1e-5)^2`` (its residual is E = 0.5 e^T e, so E < tol means |e| < 1e-5) and
  ``joint_limits=True``.

Success is judged here for every solver alike, not by the solvers' flags: basepose's FK of the
returned configuration must be within |e| < 1e-5 of the target (e = position difference and
rotation vector of R_d R^T, as basepose's tolerance) and every bounded joint within
``robot.lower`` / ``robot.upper``. Time is ``time.perf_counter`` around each call, after a
warm-up of 20 solves per solver that is not counted. A peer that cannot be imported or run is
reported with the error, and the others still run.
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import basepose

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))

ROBOTS = [("AMIGO", "amigo.urdf", "amigo/grippoint_left"), ("PR2", "pr2.urdf", "l_gripper_tool_frame")]
TOLERANCE = 1e-5
WARM_UP = 20
TRACIK_TIMEOUT = 0.005  # s, pytracik's default
TRACIK_EPSILON_NORM = TOLERANCE / math.sqrt(6.0)
RTB_TOL = 0.5 * TOLERANCE**2


@dataclass
class Run:
    """One solver on one robot's tasks."""

    solver: str
    times: list[float] = field(default_factory=list)
    verified: list[bool] = field(default_factory=list)
    flagged: list[bool] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)
    error: str | None = None  # why it could not run
    notes: str = ""

    @property
    def ran(self) -> bool:
        return self.error is None and bool(self.times)

    def success(self) -> float:
        return float(np.mean(self.verified))

    def median(self) -> float:
        return float(np.median(self.times))

    def p95(self) -> float:
        return float(np.percentile(self.times, 95))


def make_tasks(robot: basepose.Robot, count: int, seed: int) -> np.ndarray:
    """FK of random configurations within limits, base within 1 m of the origin."""
    rng = np.random.default_rng(seed)
    targets = []
    while len(targets) < count:
        q = robot.random_configuration(rng)
        if math.hypot(q[0], q[1]) <= 1.0:
            targets.append(robot.fk(q))
    return np.stack(targets)


def pose_error(robot: basepose.Robot, q: np.ndarray, target: np.ndarray) -> float:
    """|e| = |(p_d - p, log(R_d R^T))| from basepose's FK (the rotation vector's norm is the angle)."""
    tip = robot.fk(q)
    dp = target[:3, 3] - tip[:3, 3]
    r = target[:3, :3] @ tip[:3, :3].T
    sin = 0.5 * math.sqrt((r[2, 1] - r[1, 2]) ** 2 + (r[0, 2] - r[2, 0]) ** 2 + (r[1, 0] - r[0, 1]) ** 2)
    cos = max(-1.0, min(1.0, 0.5 * (r[0, 0] + r[1, 1] + r[2, 2] - 1.0)))
    return math.sqrt(float(dp @ dp) + math.atan2(sin, cos) ** 2)


def verify(robot: basepose.Robot, q: np.ndarray | None, target: np.ndarray) -> bool:
    """basepose's check, applied to every solver's answer alike."""
    if q is None:
        return False
    q = np.asarray(q, dtype=float)
    if q.shape != (robot.dof,) or not np.all(np.isfinite(q)):
        return False
    return pose_error(robot, q, target) < TOLERANCE and robot.within_limits(q)


def quaternion_xyzw(r: np.ndarray) -> tuple[float, float, float, float]:
    """The unit quaternion (x, y, z, w) of a rotation matrix (Shepperd's method)."""
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        w, x, y, z = 0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        w, x, y, z = (r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s
    elif r[1, 1] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        w, x, y, z = (r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        w, x, y, z = (r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s
    return x, y, z, w


# A solver: (target, prepared input) -> (q or None, its own success flag, iterations or None).
Solve = Callable[[np.ndarray, object], tuple[np.ndarray | None, bool, int | None]]


def measure(
    name: str,
    robot: basepose.Robot,
    targets: np.ndarray,
    make: Callable[[], tuple[Solve, Callable[[np.ndarray], object]]],
) -> Run:
    """Builds a solver with ``make`` (which returns the solve and a per-target preparation done
    before the clock starts) and runs it on every target."""
    run = Run(name)
    try:
        solve, prepare = make()
        prepared = [prepare(t) for t in targets]
        for i in range(min(WARM_UP, len(targets))):
            solve(targets[i], prepared[i])
        for target, inputs in zip(targets, prepared, strict=True):
            start = time.perf_counter()
            q, flag, iterations = solve(target, inputs)
            run.times.append(time.perf_counter() - start)
            run.flagged.append(bool(flag))
            run.verified.append(verify(robot, q, target))
            if iterations is not None:
                run.iterations.append(int(iterations))
    except Exception as exc:  # a peer that cannot run is reported, not fatal
        run.error = f"{type(exc).__name__}: {exc}".strip()
        run.times.clear()
        traceback.print_exc()
    return run


def basepose_solver(robot: basepose.Robot, q0: np.ndarray):
    def make():
        def solve(target, _):
            s = basepose.solve(robot, target, q0)
            return s.q, s.converged, s.iterations

        return solve, lambda t: None

    return make


def pinocchio_solver(robot: basepose.Robot, tip: str, q0: np.ndarray):
    def make():
        from peers_pinocchio_ik import PinocchioIK

        ik = PinocchioIK(robot.to_urdf(), tip)
        if ik.joint_names != robot.joint_names:
            raise RuntimeError(f"pinocchio's chain {ik.joint_names} is not basepose's {robot.joint_names}")

        def solve(target, _):
            r = ik.solve(target, q0)
            return r.q, r.converged, r.iterations

        return solve, lambda t: None

    return make


def tracik_solver(robot: basepose.Robot, tip: str, q0: np.ndarray, epsilon: float, timeout: float):
    def make():
        import pytracik

        ik = pytracik.TRAC_IK(
            "basepose_world", tip, robot.to_urdf(), timeout, epsilon, pytracik.SolveType.Speed
        )
        if pytracik.get_num_joints(ik) != robot.dof:
            raise RuntimeError(f"TRAC-IK's chain has {pytracik.get_num_joints(ik)} joints, not {robot.dof}")
        lower = np.asarray(pytracik.get_joint_lower_bounds(ik), dtype=float)
        upper = np.asarray(pytracik.get_joint_upper_bounds(ik), dtype=float)
        bounded = np.isfinite(robot.lower) & np.isfinite(robot.upper)
        lower[bounded], upper[bounded] = robot.lower[bounded], robot.upper[bounded]
        pytracik.set_joint_limits(ik, list(lower), list(upper))
        seed = [float(v) for v in q0]

        def prepare(target):
            return (float(target[0, 3]), float(target[1, 3]), float(target[2, 3]), *quaternion_xyzw(target))

        def solve(target, pose):
            result = pytracik.ik(ik, seed, *pose)
            ok = result[0] >= 0
            return (np.asarray(result[1:], dtype=float) if ok else None), ok, None

        return solve, prepare

    return make


def rtb_solver(robot: basepose.Robot, tip: str, q0: np.ndarray):
    def make():
        import roboticstoolbox as rtb
        from roboticstoolbox.models.URDF.URDFRobot import URDF_read

        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "whole_body.urdf"
            path.write_text(robot.to_urdf())
            links, name, _ = URDF_read(path)
        ets = rtb.Robot(links, name=name).ets(start="basepose_world", end=tip)
        if ets.n != robot.dof:
            raise RuntimeError(f"roboticstoolbox's chain has {ets.n} joints, not {robot.dof}")

        def solve(target, _):
            s = ets.ik_LM(target, q0=q0, ilimit=30, slimit=100, tol=RTB_TOL, joint_limits=True)
            return np.asarray(s.q, dtype=float), bool(s.success), int(s.iterations)

        return solve, lambda t: None

    return make


def solve_many_throughput(robot: basepose.Robot, targets: np.ndarray, q0: np.ndarray) -> dict[str, float]:
    """Solves per second of one ``solve_many`` call over all targets, 1 thread and all cores.

    The two thread counts alternate, 15 calls each, and the best call of each counts: on a shared
    virtual machine a core can be slow or gone for a spell of 0.1 s to a few seconds, and
    alternating over about half a second spreads such a spell over both counts.
    """
    counts = (("1 thread", 1), (f"{os.cpu_count()} threads", None))
    best = dict.fromkeys((label for label, _ in counts), math.inf)
    out: dict[str, float] = {}
    for _ in range(15):
        for label, threads in counts:
            start = time.perf_counter()
            batch = basepose.solve_many(robot, targets, q0, threads=threads)
            best[label] = min(best[label], time.perf_counter() - start)
            out[f"{label} converged"] = float(np.mean(batch.converged))
    for label, _ in counts:
        out[label] = len(targets) / best[label]
    return out


def fmt_time(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} µs"
    return f"{seconds * 1e3:.2f} ms"


def machine() -> str:
    model = platform.processor() or platform.machine()
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout.splitlines():
            if line.startswith("Model name:"):
                model = line.split(":", 1)[1].strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return f"{model}, {os.cpu_count()} cores, Linux {platform.release()}, Python {platform.python_version()}"


def versions() -> str:
    from importlib import metadata

    parts = []
    for dist in ("basepose", "numpy", "pin", "pytracik", "roboticstoolbox-python"):
        try:
            parts.append(f"{dist} {metadata.version(dist)}")
        except metadata.PackageNotFoundError:
            parts.append(f"{dist} not installed")
    return ", ".join(parts)


def report(
    results: dict[str, list[Run]], many: dict[str, dict[str, float]], count: int, seed: int, load_start: float
) -> str:
    lines = [
        f"{count} tasks per robot (seed {seed} for AMIGO, {seed + 1} for PR2), 6-D pose, tolerance 1e-5, start: base at the origin, "
        "arm at mid-range. Success verified by basepose's FK and joint limits for every solver. "
        f"Machine: {machine()}. {datetime.datetime.now().astimezone():%Y-%m-%d %H:%M %Z}; "
        f"1-minute load average {load_start:.2f} at the start, {os.getloadavg()[0]:.2f} at the end. {versions()}.",
        "",
        "| robot | solver | verified success | own flag | median time | 95th pct time | median iterations "
        "| time per iteration | median time ratio to basepose | p95 ratio | success ratio |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    failures = []
    for robot_name, runs in results.items():
        base = runs[0]
        for run in runs:
            if not run.ran:
                lines.append(f"| {robot_name} | {run.solver} | could not run | | | | | | | | |")
                failures.append(f"- {robot_name}, {run.solver}: `{run.error}`")
                continue
            iterations = f"{np.median(run.iterations):.0f}" if run.iterations else "not reported"
            per_iteration = fmt_time(sum(run.times) / sum(run.iterations)) if run.iterations else ""
            is_base = run is base
            ratio = "1" if is_base else f"{run.median() / base.median():.1f}x"
            p95_ratio = "1" if is_base else f"{run.p95() / base.p95():.1f}x"
            success_ratio = "1" if is_base else f"{run.success() / base.success():.3f}"
            lines.append(
                f"| {robot_name} | {run.solver} | {100 * run.success():.1f}% | {100 * np.mean(run.flagged):.1f}% "
                f"| {fmt_time(run.median())} | {fmt_time(run.p95())} | {iterations} | {per_iteration} "
                f"| {ratio} | {p95_ratio} | {success_ratio} |"
            )
    lines.append("")
    lines.append(
        "`solve_many` throughput over the same tasks (one call over all of them; the best of 15 calls per thread count, the counts alternating):"
    )
    lines.append("")
    for robot_name, m in many.items():
        cells = [f"{k}: {v:,.0f} solves/s" for k, v in m.items() if not k.endswith("converged")]
        lines.append(f"- {robot_name}: " + "; ".join(cells))
    agreement = [
        f"{robot_name} {text}" for robot_name, runs in results.items() for r in runs if (text := r.notes)
    ]
    if agreement:
        lines += ["", "Iteration counts of the pinocchio+numpy port against basepose's, task by task:", ""]
        lines += [f"- {a}" for a in agreement]
    lines += ["", "The targets:", ""]
    for robot_name, runs in results.items():
        base = runs[0]
        for run in runs[1:]:
            if not run.ran:
                continue
            if run.solver.startswith("pinocchio"):
                need, label = 50.0, f"{run.solver}: >= 50x faster per solve at equal or higher success"
            elif run.solver.startswith("TRAC-IK"):
                need, label = (
                    10.0,
                    f"{run.solver}: >= 10x faster per solve at equal or higher verified success",
                )
            else:
                continue
            speed = run.median() / base.median()
            ok_speed = speed >= need
            ok_success = base.success() >= run.success() and (need != 10.0 or base.success() >= 0.995)
            verdict = "met" if ok_speed and ok_success else "NOT met"
            gaps = []
            if not ok_speed:
                gaps.append(f"speed {speed:.1f}x, short of {need:.0f}x by a factor {need / speed:.2f}")
            if not ok_success:
                gaps.append(
                    f"success {100 * base.success():.1f}% vs {100 * run.success():.1f}%"
                    f" ({100 * (base.success() - run.success()):+.1f} points)"
                )
            detail = f"{speed:.1f}x faster (median), success {100 * base.success():.1f}% vs {100 * run.success():.1f}%"
            lines.append(
                f"- {robot_name}, {label}: {verdict} ({detail}{'; ' + '; '.join(gaps) if gaps else ''})"
            )
    if failures:
        lines += ["", "Peers that could not run:", ""] + failures
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=1000, help="tasks per robot (default 1000)")
    parser.add_argument("--seed", type=int, default=5, help="seed of the tasks (default 5)")
    parser.add_argument("--out", type=Path, default=REPO / "benches" / "peers_results.md")
    parser.add_argument(
        "--skip", action="append", default=[], choices=["pinocchio", "tracik", "rtb"], help="leave a peer out"
    )
    args = parser.parse_args(argv)

    load_start = os.getloadavg()[0]
    results: dict[str, list[Run]] = {}
    many: dict[str, dict[str, float]] = {}
    batches: list[tuple[str, basepose.Robot, np.ndarray, np.ndarray]] = []
    for k, (robot_name, file, tip) in enumerate(ROBOTS):
        robot = basepose.Robot.from_urdf(REPO / "urdf" / file, tip)
        targets = make_tasks(robot, args.count, args.seed + k)
        q0 = robot.mid_configuration()
        print(f"{robot_name}: {len(targets)} tasks", file=sys.stderr)
        runs = [measure("basepose (`solve`)", robot, targets, basepose_solver(robot, q0))]
        if "pinocchio" not in args.skip:
            run = measure("pinocchio+numpy, same algorithm", robot, targets, pinocchio_solver(robot, tip, q0))
            if run.ran and len(run.iterations) == len(runs[0].iterations):
                same = sum(a == b for a, b in zip(run.iterations, runs[0].iterations, strict=True))
                run.notes = f"equal on {same} of {len(targets)} tasks"
            runs.append(run)
        if "tracik" not in args.skip:
            for label, epsilon, timeout in (
                ("eps 1e-5/√6, timeout 5 ms (default)", TRACIK_EPSILON_NORM, TRACIK_TIMEOUT),
                ("eps 1e-5 (default), timeout 5 ms (default)", 1e-5, TRACIK_TIMEOUT),
                ("eps 1e-5/√6, timeout 50 ms", TRACIK_EPSILON_NORM, 10 * TRACIK_TIMEOUT),
            ):
                runs.append(
                    measure(
                        f"TRAC-IK, {label}", robot, targets, tracik_solver(robot, tip, q0, epsilon, timeout)
                    )
                )
        if "rtb" not in args.skip:
            runs.append(measure("roboticstoolbox `ik_LM`", robot, targets, rtb_solver(robot, tip, q0)))
        results[robot_name] = runs
        batches.append((robot_name, robot, targets, q0))
        for run in runs:
            state = f"{100 * run.success():.1f}% in {fmt_time(run.median())}" if run.ran else run.error
            print(f"  {run.solver}: {state}", file=sys.stderr)
    # The batch throughput last, for every robot: tens of seconds away from the build that
    # `make peers` runs just before (its disk writes can keep the second core busy for a while).
    for robot_name, robot, targets, q0 in batches:
        many[robot_name] = solve_many_throughput(robot, targets, q0)

    text = report(results, many, args.count, args.seed, load_start)
    print(text)
    args.out.write_text(text)
    print(f"written to {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
