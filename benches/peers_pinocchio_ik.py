"""basepose's default solver, re-implemented in Python on pinocchio and numpy (peer (a) of benches/peers.py).

This is a line-by-line port of ``crates/basepose/src/solver/`` (step.rs, search.rs, linalg.rs) with ``SolverOptions::default()``
for a full 6-D task without a costmap, so that the peer benchmark (``benches/peers.py``) measures
what the same algorithm costs in Python, not a different algorithm:

- the step of eq. (4): ``qdot = J# (K e + J g) - g`` with ``J# = W^-1 J^T (J W^-1 J^T)^-1`` and
  ``g = fade * W^-1 * alpha * (q - q_mid)`` for bounded joints (k_i = alpha range^2 / 2, alpha 0.5),
  ``fade = min(1, |e| / 1e-3)``;
- ``J W^-1 J^T`` solved directly, falling back to damped least squares (lambda^2 = 1e-2
  trace / 6) when the squared ratio of the smallest to the largest Cholesky pivot (equal to the
  ratio of D's entries in the solver's ``L D L^T`` (solver/linalg.rs)) is below 1e-10;
- a joint at a limit that the step pushes outwards is locked (W^-1_i = 0) and the step recomputed
  until no further joint locks;
- the error fed to the step clipped to 0.3 m / 0.6 rad; the step scaled so that no DoF moves more
  than 0.5; ``q += qdot dt`` (dt = 1), bounded joints clamped;
- an attempt whose best error has not halved over 25 iterations restarts from one of 8 base poses
  on a circle around the target (headings +-45, +-90, ... degrees from the one facing the target,
  with the target at the tip's planar offset at mid-range), arm at mid-range; every iteration of
  every attempt counts against 500;
- the best configuration seen is returned, and ``converged`` only after a final check of its
  error and joint limits.

The model is ``pinocchio.buildModelFromXML(robot.to_urdf())``: the whole-body chain with the
virtual joints base_x, base_y (prismatic) and base_theta (continuous) in front. Continuous
joints have nq = 2 in pinocchio, ``(cos q, sin q)``; every joint of the chain has nv = 1, so the
configuration is addressed in basepose's order (one value per DoF) and mapped to pinocchio's q
here. FK and the frame Jacobian (LOCAL_WORLD_ALIGNED: rows vx vy vz wx wy wz, the world-frame
velocity of the tip's origin, as basepose's) come from pinocchio; the rest is numpy.

The base joints base_x, base_y carry +-1000 m limits in the URDF only because URDF needs finite
limits on a prismatic joint; basepose treats them (and every continuous joint) as unbounded, so
they take no part in the joint-limit term, clamping or locking. This port does the same.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio

# SolverOptions::default() (crates/basepose/src/solver/options.rs).
TOLERANCE = 1e-5
MAX_ITERATIONS = 500
MAX_RESTARTS = 8
JOINT_LIMIT_GAIN = 0.5
MAX_LINEAR_ERROR = 0.3
MAX_ANGULAR_ERROR = 0.6
MAX_JOINT_STEP = 0.5
RESTART_SPRING_DECAY = 0.5
NULL_SPACE_FADE = 1e-3
DT = 1.0
GAIN = 1.0
# Constants of crates/basepose/src/solver/.
ILL_CONDITIONED = 1e-10
STALL_WINDOW = 25
# The virtual base joints of Robot.to_urdf(): bounded in the URDF, unbounded in basepose.
VIRTUAL_BASE_JOINTS = ("base_x", "base_y", "base_theta")


@dataclass
class Result:
    """What a solve returns (the fields of basepose.Solution that the benchmark uses)."""

    q: np.ndarray
    converged: bool
    iterations: int
    restarts: int
    damped_iterations: int
    error: float


def _clip(v: np.ndarray, limit: float) -> None:
    """Scales ``v`` in place to norm ``limit`` when it is longer."""
    norm = math.sqrt(float(v @ v))
    if norm > limit:
        v *= limit / norm


def _solve_spd(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, bool]:
    """``a z = b`` by Cholesky, or damped least squares when ``a`` is ill-conditioned.

    The Cholesky factor decides (its squared pivots are the D of the solver's ``L D L^T`` (solver/linalg.rs), so the
    ratio is the same); the solve itself is one LAPACK call on ``a``
    (numpy has no triangular solve, and two general solves on the factor cost twice as much).
    """
    try:
        pivots = np.linalg.cholesky(a).diagonal()
        small, large = pivots.min(), pivots.max()
        if small > 0.0 and (small / large) ** 2 > ILL_CONDITIONED:
            return np.linalg.solve(a, b), False
    except np.linalg.LinAlgError:
        pass
    damped = a + _EYE6 * (1e-2 * max(float(np.trace(a)), 1e-12) / 6.0)
    try:
        np.linalg.cholesky(damped)
    except np.linalg.LinAlgError:
        return np.zeros(6), True
    return np.linalg.solve(damped, b), True


_EYE6 = np.eye(6)


class PinocchioIK:
    """basepose's default whole-body IK on a pinocchio model of ``robot.to_urdf()``."""

    def __init__(self, urdf_xml: str, tip: str):
        self.model = pinocchio.buildModelFromXML(urdf_xml)
        self.data = self.model.createData()
        if not self.model.existFrame(tip):
            raise ValueError(f"no frame {tip!r} in the model")
        self.frame = self.model.getFrameId(tip)
        # The chain: the movable joints supporting the tip, root first (universe excluded).
        parent = self.model.frames[self.frame].parentJoint
        chain = [j for j in self.model.supports[parent] if j != 0]
        self.joint_names = [self.model.names[j] for j in chain]
        self.dof = len(chain)
        if self.model.nv != self.dof:
            raise ValueError("the model has joints off the tip's chain; pass the chain URDF")
        self.idx_q, self.idx_v, continuous = [], [], []
        lower, upper = np.full(self.dof, -np.inf), np.full(self.dof, np.inf)
        for k, j in enumerate(chain):
            joint = self.model.joints[j]
            if joint.nv != 1 or joint.nq not in (1, 2):
                raise ValueError(f"joint {self.model.names[j]!r}: nq={joint.nq}, nv={joint.nv}")
            self.idx_q.append(joint.idx_q)
            self.idx_v.append(joint.idx_v)
            continuous.append(joint.nq == 2)  # revolute unbounded: (cos q, sin q)
            if joint.nq == 1 and self.model.names[j] not in VIRTUAL_BASE_JOINTS:
                lower[k] = self.model.lowerPositionLimit[joint.idx_q]
                upper[k] = self.model.upperPositionLimit[joint.idx_q]
        self.continuous = np.array(continuous)
        self.scalar = ~self.continuous
        self.q_scalar = np.array(self.idx_q)[self.scalar]
        self.q_cos = np.array(self.idx_q)[self.continuous]
        self.columns = np.array(self.idx_v)
        self.lower, self.upper = lower, upper
        self.bounded = np.isfinite(lower) & np.isfinite(upper)
        self.mid = np.zeros(self.dof)
        self.mid[self.bounded] = 0.5 * (lower[self.bounded] + upper[self.bounded])
        ranges = np.zeros(self.dof)
        ranges[self.bounded] = upper[self.bounded] - lower[self.bounded]
        positive = self.bounded & (ranges > 0.0)
        # dH/dq_i = alpha (q_i - q_mid_i) for bounded joints, 0 for the rest.
        self.limit_gradient_scale = np.where(positive, JOINT_LIMIT_GAIN, 0.0)
        # P of the nullspace metric W P^-1: range^2 / 2 for bounded joints, 1 for the rest.
        self.null_space_metric = np.where(positive, 0.5 * ranges**2, 1.0)
        self.inverse_weights = np.ones(self.dof)
        self._qp = pinocchio.neutral(self.model)
        mid_tip = self.fk(self.mid)
        reach = mid_tip[:2, 3].copy() if np.hypot(*mid_tip[:2, 3]) > 0.05 else np.array([0.5, 0.0])
        self.reach = reach

    # --- kinematics (pinocchio) ---

    def _pin_q(self, q: np.ndarray) -> np.ndarray:
        qp = self._qp
        qp[self.q_scalar] = q[self.scalar]
        angles = q[self.continuous]
        qp[self.q_cos] = np.cos(angles)
        qp[self.q_cos + 1] = np.sin(angles)
        return qp

    def fk(self, q: np.ndarray) -> np.ndarray:
        """The tip pose (4 x 4) at ``q`` (basepose's order)."""
        pinocchio.forwardKinematics(self.model, self.data, self._pin_q(q))
        return pinocchio.updateFramePlacement(self.model, self.data, self.frame).homogeneous.copy()

    def fk_jacobian(self, q: np.ndarray) -> tuple[pinocchio.SE3, np.ndarray]:
        """The tip pose and its LOCAL_WORLD_ALIGNED Jacobian (6 x dof, basepose's columns)."""
        pinocchio.computeJointJacobians(self.model, self.data, self._pin_q(q))
        tip = pinocchio.updateFramePlacement(self.model, self.data, self.frame)
        jacobian = pinocchio.getFrameJacobian(
            self.model, self.data, self.frame, pinocchio.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        return tip, jacobian[:, self.columns]

    @staticmethod
    def error(tip: pinocchio.SE3, target: pinocchio.SE3) -> np.ndarray:
        """``[p_d - p_e; log(R_d R_e^T)]`` in the world frame (the paper's eq. 4)."""
        e = np.empty(6)
        e[:3] = target.translation - tip.translation
        e[3:] = pinocchio.log3(target.rotation @ tip.rotation.T)
        return e

    def within_limits(self, q: np.ndarray) -> bool:
        return bool(np.all((q >= self.lower) & (q <= self.upper)))

    # --- the solver (solver/mod.rs and search.rs: Solver::solve and Search) ---

    def _start_poses(self, target: pinocchio.SE3, first: np.ndarray):
        yield first
        t = target.translation
        rx, ry = self.reach
        toward = math.atan2(t[1] - first[1], t[0] - first[0]) - math.atan2(ry, rx)
        for k in range(1, MAX_RESTARTS + 1):
            turn = ((k + 1) // 2) * math.pi / 4.0 * (1.0 if k % 2 == 1 else -1.0)
            heading = toward + turn
            s, c = math.sin(heading), math.cos(heading)
            q = self.mid.copy()
            q[0] = t[0] - (c * rx - s * ry)
            q[1] = t[1] - (s * rx + c * ry)
            q[2] = heading
            yield q

    def _step(
        self, q: np.ndarray, error: np.ndarray, norm: float, jacobian: np.ndarray
    ) -> tuple[np.ndarray, bool]:
        """Solver::step for a free base: eq. (4) with joint locking; returns qdot, damped."""
        active = self.inverse_weights.copy()
        task = error.copy()
        _clip(task[:3], MAX_LINEAR_ERROR)
        _clip(task[3:], MAX_ANGULAR_ERROR)
        task *= GAIN
        fade = min(1.0, norm / NULL_SPACE_FADE) * self._spring
        at_lower, at_upper = q <= self.lower, q >= self.upper
        at_limit = at_lower | at_upper
        pull = fade * self.limit_gradient_scale * (q - self.mid)
        # Warm start: joints locked in the previous iteration and still at their limit.
        self._locked &= at_limit
        active[self._locked] = 0.0
        p = self.null_space_metric
        released = np.zeros(self.dof, dtype=bool)
        for _ in range(2 * self.dof + 1):
            gradient = active * pull
            # qdot = J# K e - g + P W^-1 J^T A'^-1 J g, A' = J P W^-1 J^T (Solver::weighted_step).
            a = (jacobian * active) @ jacobian.T
            multipliers, damped = _solve_spd(a, task)
            null_multipliers = np.zeros(6)
            if gradient.any():
                a_metric = (jacobian * (active * p)) @ jacobian.T
                null_multipliers, null_damped = _solve_spd(a_metric, jacobian @ gradient)
                damped = damped or null_damped
            task_part, null_part = jacobian.T @ multipliers, p * (jacobian.T @ null_multipliers)
            qdot = active * task_part - gradient + active * null_part
            # Free joints: their velocity; locked ones: the estimate if they were released.
            w = self.inverse_weights
            estimate = w * task_part - w * pull + (w * null_part if gradient.any() else 0.0)
            velocity = np.where(self._locked, estimate, qdot)
            pushed_out = ((at_lower & (velocity < 0.0)) | (at_upper & (velocity > 0.0))) & at_limit
            lock = pushed_out & ~self._locked
            release = ~pushed_out & self._locked & ~released  # released at most once per step
            if not (lock.any() or release.any()):
                break
            released |= release
            self._locked = (self._locked | lock) & ~release
            active = np.where(self._locked, 0.0, self.inverse_weights)
        return qdot, damped

    def solve(self, target: np.ndarray, q0: np.ndarray | None = None) -> Result:
        target_se3 = pinocchio.SE3(np.asarray(target, dtype=float))
        start = (
            self.mid.copy() if q0 is None else np.clip(np.asarray(q0, dtype=float), self.lower, self.upper)
        )
        iterations, restarts, damped_count = 0, 0, 0
        self._locked = np.zeros(self.dof, dtype=bool)
        best, best_error = np.zeros(self.dof), math.inf
        starts = list(self._start_poses(target_se3, start))
        for attempt, q in enumerate(starts):
            if iterations >= MAX_ITERATIONS:
                break
            another_start = attempt + 1 < len(starts)  # only then may a stalled attempt give way
            restarts = attempt
            self._spring = RESTART_SPRING_DECAY**attempt  # each restart halves the joint-limit term
            # Search::run
            attempt_best, window_start, since_window = math.inf, math.inf, 0
            done = False
            while True:
                tip, jacobian = self.fk_jacobian(q)
                error = self.error(tip, target_se3)
                norm = math.sqrt(float(error @ error))
                if norm < best_error:
                    best_error, best = norm, q.copy()
                if norm < TOLERANCE:
                    done = True
                    break
                if iterations >= MAX_ITERATIONS:
                    break
                attempt_best = min(attempt_best, norm)
                since_window += 1
                if since_window == STALL_WINDOW:
                    if attempt_best > 0.5 * window_start and another_start:
                        break
                    window_start, since_window = attempt_best, 0
                qdot, damped = self._step(q, error, norm, jacobian)
                damped_count += damped
                largest = float(np.abs(qdot).max()) * DT
                scale = MAX_JOINT_STEP / largest if largest > MAX_JOINT_STEP else 1.0
                q = np.clip(q + (DT * scale) * qdot, self.lower, self.upper)
                iterations += 1
            if done:
                break
        # Search::finish: the final check of the best configuration.
        tip, _ = self.fk_jacobian(best)
        final = float(np.linalg.norm(self.error(tip, target_se3)))
        converged = final < TOLERANCE and self.within_limits(best)
        return Result(best, converged, iterations, restarts, damped_count, final)
