"""basepose's forward kinematics and Jacobian against pinocchio and finite differences.

For every shipped model (urdf/) and arm tip, with the planar base: 100 seeded random
configurations; basepose's tip pose must agree with pinocchio's to 1e-9, and basepose's
Jacobian with central finite differences of basepose's own fk and with pinocchio's
LOCAL_WORLD_ALIGNED frame Jacobian to 1e-6.

Pinocchio's model is built from the same URDF with root_joint = JointModelPlanar().  Its
configuration for that joint is (x, y, cos theta, sin theta) (checked in
test_pinocchio_planar_convention); continuous joints also take (cos q, sin q).  Its planar joint
has three velocity columns (vx, vy, omega) with (vx, vy) in the joint's own, rotated frame, so
basepose's world-frame base_x, base_y columns are pinocchio's two linear columns times R(theta)^T.
"""

from __future__ import annotations

import zlib
from pathlib import Path

import numpy as np
import pytest

pinocchio = pytest.importorskip("pinocchio")

import basepose  # noqa: E402

N_CONFIGS = 100
FK_TOL = 1e-9
JAC_TOL = 1e-6
FD_STEP = 1e-6
BASE_NAMES = ["base_x", "base_y", "base_theta"]


def _seed(file: str, tip: str) -> int:
    return zlib.crc32(f"{file}:{tip}".encode())


class PinocchioTwin:
    """Pinocchio's planar-base model of a URDF, addressed with basepose's joint order."""

    def __init__(self, path: Path, tip: str, joint_names: list[str]):
        self.model = pinocchio.buildModelFromUrdf(str(path), pinocchio.JointModelPlanar())
        self.data = self.model.createData()
        assert self.model.existFrame(tip), tip
        self.frame = self.model.getFrameId(tip)
        assert joint_names[:3] == BASE_NAMES
        self.root = self.model.joints[self.model.getJointId("root_joint")]
        assert self.root.shortname() == "JointModelPlanar" and self.root.nq == 4 and self.root.nv == 3
        self.joints = []
        for name in joint_names[3:]:
            assert self.model.existJointName(name), name
            self.joints.append(self.model.joints[self.model.getJointId(name)])
        # the chain pinocchio sees (movable joints supporting the tip) is basepose's chain
        parent = self.model.frames[self.frame].parentJoint
        chain = [self.model.names[j] for j in self.model.supports[parent] if j != 0]
        assert chain == ["root_joint"] + joint_names[3:]

    def q(self, q: np.ndarray) -> np.ndarray:
        qp = pinocchio.neutral(self.model)  # joints off the chain at 0
        x, y, th = q[:3]
        qp[self.root.idx_q : self.root.idx_q + 4] = [x, y, np.cos(th), np.sin(th)]
        for joint, value in zip(self.joints, q[3:], strict=True):
            if joint.nq == 1:
                qp[joint.idx_q] = value
            elif joint.nq == 2:  # continuous: (cos, sin)
                qp[joint.idx_q : joint.idx_q + 2] = [np.cos(value), np.sin(value)]
            else:
                raise AssertionError(f"unexpected nq = {joint.nq}")
        return qp

    def fk(self, q: np.ndarray) -> np.ndarray:
        pinocchio.framesForwardKinematics(self.model, self.data, self.q(q))
        return self.data.oMf[self.frame].homogeneous.copy()

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """pinocchio's LOCAL_WORLD_ALIGNED frame Jacobian, in basepose's columns."""
        J = pinocchio.computeFrameJacobian(
            self.model, self.data, self.q(q), self.frame, pinocchio.LOCAL_WORLD_ALIGNED
        )
        out = np.empty((6, 3 + len(self.joints)))
        th = q[2]
        R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        v = self.root.idx_v
        # pinocchio's (vx, vy) are in the rotated joint frame: v_local = R^T v_world
        out[:, 0:2] = J[:, v : v + 2] @ R.T
        out[:, 2] = J[:, v + 2]
        for k, joint in enumerate(self.joints):
            assert joint.nv == 1
            out[:, 3 + k] = J[:, joint.idx_v]
        return out


def _log_so3(R: np.ndarray) -> np.ndarray:
    """The rotation vector of R (for angles well below pi)."""
    v = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    angle = np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))
    return v if angle < 1e-8 else v * (angle / np.sin(angle))


def _fd_jacobian(robot, q: np.ndarray, h: float = FD_STEP) -> np.ndarray:
    J = np.empty((6, robot.dof))
    for k in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[k] = h
        Tp, Tm = np.asarray(robot.fk(q + dq)), np.asarray(robot.fk(q - dq))
        J[:3, k] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        J[3:, k] = _log_so3(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)
    return J


def _configurations(robot, file: str, tip: str):
    rng = np.random.default_rng(_seed(file, tip))
    for _ in range(N_CONFIGS):
        q = np.asarray(robot.random_configuration(rng), dtype=float)
        assert q.shape == (robot.dof,)
        assert np.all(q >= robot.lower) and np.all(q <= robot.upper)
        yield q


def test_pinocchio_planar_convention():
    """Pinocchio's planar joint: q = (x, y, cos theta, sin theta); (vx, vy) in the joint frame."""
    xml = """<robot name="t"><link name="a"/><link name="b"/>
      <joint name="f" type="fixed"><parent link="a"/><child link="b"/><origin xyz="1 0 0"/></joint>
    </robot>"""
    model = pinocchio.buildModelFromXML(xml, pinocchio.JointModelPlanar())
    data = model.createData()
    assert (model.nq, model.nv) == (4, 3)
    np.testing.assert_array_equal(pinocchio.neutral(model), [0, 0, 1, 0])
    x, y, th = 0.5, -0.2, 0.7
    q = np.array([x, y, np.cos(th), np.sin(th)])
    pinocchio.framesForwardKinematics(model, data, q)
    M = data.oMf[model.getFrameId("b")]
    np.testing.assert_allclose(M.translation, [x + np.cos(th), y + np.sin(th), 0], atol=1e-15)
    c, s = np.cos(th), np.sin(th)
    np.testing.assert_allclose(M.rotation[:2, :2], [[c, -s], [s, c]], atol=1e-15)
    J = pinocchio.computeFrameJacobian(model, data, q, model.getFrameId("b"), pinocchio.LOCAL_WORLD_ALIGNED)
    # first velocity column: moving along the joint's own x axis, i.e. (cos th, sin th) in the world
    np.testing.assert_allclose(J[:3, 0], [np.cos(th), np.sin(th), 0], atol=1e-15)


def test_fk_matches_pinocchio(model_tip, urdf_dir: Path):
    file, tip = model_tip
    robot = basepose.Robot.from_urdf(urdf_dir / file, tip)
    assert robot.joint_names[:3] == BASE_NAMES
    twin = PinocchioTwin(urdf_dir / file, tip, robot.joint_names)
    for q in _configurations(robot, file, tip):
        pose = np.asarray(robot.fk(q))
        assert pose.shape == (4, 4)
        err = np.max(np.abs(pose - twin.fk(q)))
        assert err <= FK_TOL, f"q = {q.tolist()}: max |fk - pinocchio| = {err:.3e}"


def test_jacobian_matches_finite_differences(model_tip, urdf_dir: Path):
    file, tip = model_tip
    robot = basepose.Robot.from_urdf(urdf_dir / file, tip)
    for q in _configurations(robot, file, tip):
        J = np.asarray(robot.jacobian(q))
        assert J.shape == (6, robot.dof)
        err = np.max(np.abs(J - _fd_jacobian(robot, q)))
        assert err <= JAC_TOL, f"q = {q.tolist()}: max |J - finite differences| = {err:.3e}"


def test_jacobian_matches_pinocchio(model_tip, urdf_dir: Path):
    file, tip = model_tip
    robot = basepose.Robot.from_urdf(urdf_dir / file, tip)
    twin = PinocchioTwin(urdf_dir / file, tip, robot.joint_names)
    for q in _configurations(robot, file, tip):
        J = np.asarray(robot.jacobian(q))
        err = np.max(np.abs(J - twin.jacobian(q)))
        assert err <= JAC_TOL, f"q = {q.tolist()}: max |J - pinocchio| = {err:.3e}"


def test_to_urdf_whole_body_chain_matches_in_pinocchio(model_tip, urdf_dir) -> None:
    """Robot.to_urdf() hands the same whole-body chain to another tool: pinocchio, fixed base."""
    file, tip = model_tip
    robot = basepose.Robot.from_urdf(urdf_dir / file, tip)
    model = pinocchio.buildModelFromXML(robot.to_urdf())
    data = model.createData()
    frame = model.getFrameId(tip)
    rng = np.random.default_rng(_seed(file, tip) + 1)
    for _ in range(20):
        q = robot.random_configuration(rng)
        config = pinocchio.neutral(model)
        for name, value in zip(robot.joint_names, q, strict=True):
            joint = model.joints[model.getJointId(name)]
            if joint.nq == 2:  # continuous: (cos, sin)
                config[joint.idx_q : joint.idx_q + 2] = [np.cos(value), np.sin(value)]
            else:
                config[joint.idx_q] = value
        pinocchio.framesForwardKinematics(model, data, config)
        np.testing.assert_allclose(data.oMf[frame].homogeneous, robot.fk(q), atol=1e-9)
