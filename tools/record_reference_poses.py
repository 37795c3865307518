#!/usr/bin/env python3
"""Record reference tip poses of the published AMIGO and PR2 URDFs with pinocchio.

For each arm tip, 20 seeded random configurations of the joints on the chain root -> tip are
drawn (revolute and prismatic joints uniformly within their hard <limit>s, continuous joints
uniformly in [-pi, pi]; every other joint of the robot at 0) and the tip's pose in the root
link's frame is computed by pinocchio from the REFERENCE URDF, loaded as a fixed-base model
(no root joint).  The result, tests/data/reference_poses.json, is what tests/test_models.py
checks basepose's own models (urdf/*.urdf, written by tools/make_models.py) against.

Axes: AMIGO's wrist yaw axes are published as "0 0 11" and "0 0 -11".  The URDF loader under
pinocchio 4.1 (urdfdom 6) stores them normalised (JointModelRevoluteUnaligned with axis
(0, 0, +-1)); that is not promised by every version, so this script normalises every <axis> in
an in-memory copy of the XML before handing it to pinocchio (the files on disk are untouched),
and checks that the result does not depend on it.

Usage:  python3 tools/record_reference_poses.py [--shared ../shared/robots] [--out PATH]
Needs:  numpy, pinocchio (PyPI package "pin").
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio

REPO_ROOT = Path(__file__).resolve().parents[1]

# robot -> (reference file, tips, seed of the first tip; the next tips use seed + 1, ...)
ROBOTS = {
    "amigo": ("amigo.urdf", ["amigo/grippoint_left", "amigo/grippoint_right"], 20240101),
    "pr2": ("pr2.urdf", ["l_gripper_tool_frame", "r_gripper_tool_frame"], 20240201),
}
N_CONFIGS = 20
SIG_DIGITS = 15


def round_sig(x: float) -> float:
    return float(f"{x:.{SIG_DIGITS}g}")


def normalised_xml(path: Path) -> tuple[str, list[str]]:
    """The URDF's text with every non-zero <axis> scaled to unit length, and what was changed."""
    tree = ET.parse(path)
    changed = []
    for joint in tree.getroot().findall("joint"):
        axis = joint.find("axis")
        if axis is None:
            continue
        raw = axis.get("xyz", "1 0 0")
        v = np.array([float(t) for t in raw.split()])
        n = float(np.linalg.norm(v))
        if n > 0 and abs(n - 1.0) > 1e-12:
            axis.set("xyz", " ".join(repr(float(c)) for c in v / n))
            changed.append(f'{joint.get("name")}: "{raw}"')
    return ET.tostring(tree.getroot(), encoding="unicode"), changed


def chain_joint_ids(model: pinocchio.Model, tip: str) -> list[int]:
    """Pinocchio joint ids (movable joints) on universe -> tip, root first."""
    if not model.existFrame(tip):
        raise KeyError(f"no frame {tip}")
    frame = model.frames[model.getFrameId(tip)]
    return [int(j) for j in model.supports[frame.parentJoint] if j != 0]


def set_joint(model: pinocchio.Model, q: np.ndarray, jid: int, value: float) -> None:
    joint = model.joints[jid]
    if joint.nq == 1:
        q[joint.idx_q] = value
    elif joint.nq == 2:  # unbounded revolute (continuous): (cos, sin)
        q[joint.idx_q] = math.cos(value)
        q[joint.idx_q + 1] = math.sin(value)
    else:
        raise ValueError(f"joint {model.names[jid]} has nq = {joint.nq}")


def joint_range(model: pinocchio.Model, jid: int, urdf_joints: dict[str, ET.Element]) -> tuple[float, float]:
    name = model.names[jid]
    el = urdf_joints[name]
    kind = el.get("type")
    if kind == "continuous":
        return -math.pi, math.pi
    if kind in ("revolute", "prismatic"):
        lim = el.find("limit")
        return float(lim.get("lower")), float(lim.get("upper"))
    raise ValueError(f"joint {name} of type {kind} on the chain")


def tip_pose(model, data, q, tip) -> np.ndarray:
    pinocchio.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId(tip)].homogeneous.copy()


def record(shared: Path) -> dict:
    out: dict = {}
    notes = []
    for robot, (fname, tips, seed0) in ROBOTS.items():
        path = shared / fname
        xml, changed = normalised_xml(path)
        if changed:
            notes.append(f"{fname}: axes normalised before loading ({'; '.join(changed)})")
        model = pinocchio.buildModelFromXML(xml)  # fixed base: no root joint
        data = model.createData()
        raw_model = pinocchio.buildModelFromUrdf(str(path))  # for the check below
        raw_data = raw_model.createData()
        urdf_joints = {j.get("name"): j for j in ET.fromstring(xml).findall("joint")}
        out[robot] = {}
        for k, tip in enumerate(tips):
            rng = np.random.default_rng(seed0 + k)
            jids = chain_joint_ids(model, tip)
            names = [model.names[j] for j in jids]
            ranges = [joint_range(model, j, urdf_joints) for j in jids]
            qs, poses = [], []
            for _ in range(N_CONFIGS):
                values = [round_sig(rng.uniform(lo, hi)) for lo, hi in ranges]
                q = pinocchio.neutral(model)  # every other joint at 0 (continuous: cos 0, sin 0)
                for j, v in zip(jids, values, strict=True):
                    set_joint(model, q, j, v)
                pose = tip_pose(model, data, q, tip)
                # the same from the file as published (pinocchio's own axis handling)
                q_raw = pinocchio.neutral(raw_model)
                for name, v in zip(names, values, strict=True):
                    set_joint(raw_model, q_raw, raw_model.getJointId(name), v)
                assert np.allclose(tip_pose(raw_model, raw_data, q_raw, tip), pose, atol=1e-12), tip
                qs.append(values)
                poses.append([[round_sig(x) for x in row] for row in pose])
            out[robot][tip] = {"joint_names": names, "q": qs, "poses": poses}
    out["source"] = (
        f"pinocchio {pinocchio.__version__}, fixed-base models of the published URDFs "
        "(../shared/robots/amigo.urdf, pr2.urdf; see the README there). "
        f"Per tip {N_CONFIGS} configurations of the chain joints root -> tip, drawn with "
        "numpy.random.default_rng(seed) (amigo seeds 20240101, 20240102; pr2 seeds 20240201, "
        "20240202; left tip first), revolute/prismatic uniform within the hard <limit>, "
        "continuous uniform in [-pi, pi], all other joints 0; q in rad / m in joint_names order; "
        "poses are the 4x4 tip pose in the root link frame; numbers rounded to "
        f"{SIG_DIGITS} significant digits (poses computed from the rounded q). " + " ".join(notes)
    )
    out["script"] = "tools/record_reference_poses.py"
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--shared", type=Path, default=REPO_ROOT / ".." / "shared" / "robots")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "tests" / "data" / "reference_poses.json")
    args = ap.parse_args(argv)
    result = record(args.shared)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(result, indent=1)
    # one line per innermost list of numbers (a q, or a row of a pose)
    text = re.sub(r"\[\s*([^\[\]{}\"]*?)\s*\]", lambda m: "[" + " ".join(m.group(1).split()) + "]", text)
    args.out.write_text(text + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
