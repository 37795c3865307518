#!/usr/bin/env python3
"""Generate basepose's own robot models (urdf/amigo.urdf, urdf/pr2.urdf) from the published URDFs.

The kinematic facts of every kept joint (name, type, parent, child, origin, axis, <limit>,
<safety_controller>, <mimic>) are copied from the reference URDF; the only change made to them
is that axes are written as unit vectors (AMIGO's wrist yaw axes are published as ``0 0 11`` and
``0 0 -11``) and number tokens are written without redundant signs or spaces.  Only the links on
the chains root -> listed tips are kept; everything else (the other subtrees, meshes, visuals,
inertials, materials, <dynamics>, <calibration>, gazebo and transmission elements) is dropped.
Each kept link gets hand-chosen collision primitives (box / cylinder / sphere) from the tables
below, sized from the robots' published dimensions.

Usage (from anywhere; paths default relative to the repository root):

    python3 tools/make_models.py [--shared ../shared/robots] [--out urdf]

Python 3.11, standard library only.
"""

from __future__ import annotations

import argparse
import math
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]


# ---------------------------------------------------------------------------------------------
# Collision primitives
# ---------------------------------------------------------------------------------------------


def _fmt(x: float) -> str:
    """A short decimal for a computed number (7 significant digits are plenty for geometry)."""
    if x == 0:
        return "0"
    s = f"{x:.7g}"
    return "0" if s in ("-0", "0") else s


def _vec(v) -> str:
    return " ".join(_fmt(float(c)) for c in v)


@dataclass
class Prim:
    """One <collision> element: a box, cylinder or sphere at an origin in the link frame."""

    kind: str  # "box" | "cylinder" | "sphere"
    attrs: dict[str, str]
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    name: str | None = None


def box(size, xyz=(0, 0, 0), rpy=(0, 0, 0), name=None) -> Prim:
    return Prim("box", {"size": _vec(size)}, tuple(xyz), tuple(rpy), name)


def cylinder(radius, length, xyz=(0, 0, 0), rpy=(0, 0, 0), name=None) -> Prim:
    return Prim("cylinder", {"radius": _fmt(radius), "length": _fmt(length)}, tuple(xyz), tuple(rpy), name)


def sphere(radius, xyz=(0, 0, 0), name=None) -> Prim:
    return Prim("sphere", {"radius": _fmt(radius)}, tuple(xyz), (0.0, 0.0, 0.0), name)


def capsule_like(radius, p0, p1, name=None) -> Prim:
    """A cylinder of ``radius`` whose axis runs from point p0 to point p1 (link frame).

    URDF cylinders lie along their local z axis; with R = Rz(yaw) Ry(pitch) (roll = 0),
    R z = (cos yaw sin pitch, sin yaw sin pitch, cos pitch), so pitch = acos(dz) and
    yaw = atan2(dy, dx) for the unit direction d.
    """
    d = [b - a for a, b in zip(p0, p1, strict=True)]
    length = math.sqrt(sum(c * c for c in d))
    if length <= 0:
        raise ValueError("capsule_like needs two distinct points")
    d = [c / length for c in d]
    pitch = math.acos(max(-1.0, min(1.0, d[2])))
    yaw = math.atan2(d[1], d[0]) if abs(math.sin(pitch)) > 1e-12 else 0.0
    mid = tuple((a + b) / 2 for a, b in zip(p0, p1, strict=True))
    return cylinder(radius, length, mid, (0.0, pitch, yaw), name)


# ---------------------------------------------------------------------------------------------
# The models
# ---------------------------------------------------------------------------------------------


@dataclass
class ModelSpec:
    source: str  # reference file name in --shared
    out: str  # output file name in --out
    tips: list[str]  # every link on root -> tip is kept
    header: str  # the file's comment header
    collisions: dict[str, list[Prim]]  # per kept link; [] for pure frames (tips, mounts)
    notes: dict[str, str] = field(default_factory=dict)  # per link: a comment placed before it


def _amigo_spec() -> ModelSpec:
    # Frames (from the reference kinematics, checked numerically at q = 0):
    #  - amigo/base_link is the floor projection of the base centre, x forward, z up.
    #  - amigo/base is 0.055 m above it; the torso rail (torso_joint) starts 0.58 m above that.
    #  - amigo/torso_slider and amigo/torso: x points up (the torso_joint axis), y points to the
    #    robot's right (base -y), z points forward.  The right shoulder mount sits at torso
    #    y = +0.22, the left one at y = -0.22.
    #  - arm links: each link's child joint is at (0.01, -0.32, 0) (upper arm) and
    #    (0.01, -0.28, 0) (fore arm) in the link frame; the grippoint is 0.14 m along hand x.
    #  - head: neck_pan / neck_tilt / head frames have x forward, y left, z up.
    arm: dict[str, list[Prim]] = {}
    for side in ("left", "right"):
        arm.update(
            {
                # reference primitive: the black shoulder drum
                f"amigo/shoulder_mount_{side}": [cylinder(0.05, 0.11)],
                f"amigo/shoulder_link1_{side}": [sphere(0.06)],
                # reference primitive: the shoulder bracket
                f"amigo/shoulder_link2_{side}": [box((0.035, 0.01, 0.1), (0.0, -0.06, -0.05))],
                f"amigo/upper_arm_{side}": [capsule_like(0.05, (0.0, -0.04, 0.0), (0.01, -0.32, 0.0))],
                f"amigo/elbow_link4_{side}": [sphere(0.05)],
                f"amigo/fore_arm_{side}": [capsule_like(0.04, (0.0, -0.03, 0.0), (0.01, -0.28, 0.0))],
                f"amigo/wrist_link6_{side}": [sphere(0.035)],
                f"amigo/hand_{side}": [
                    # reference primitive: the palm block
                    box((0.080, 0.085, 0.038), (0.048, 0.0, 0.0), name="palm"),
                    # the two fingers, from their joints at x = 0.075 to just past the grippoint
                    box((0.085, 0.012, 0.03), (0.1175, 0.03, 0.0), name="finger1"),
                    box((0.085, 0.012, 0.03), (0.1175, -0.03, 0.0), name="finger2"),
                ],
                f"amigo/grippoint_{side}": [],
            }
        )
    collisions: dict[str, list[Prim]] = {
        # AMIGO's holonomic base: a rounded platform on four omni-wheels.  The published URDF
        # models its bottom plate (amigo/base_plate, 0.05 m up) as a disc of radius 0.333 m,
        # and TU/e's navigation stack (cb_base_navigation) inflates with robot_radius 0.35 m
        # (0.333 m + margin).  Footprint: that disc, 0.666 m across; the body with the covers
        # (bottomcovers mesh, base laser at 0.295 m) reaches from the plate to about 0.34 m.
        "amigo/base_link": [cylinder(0.333, 0.30, (0.0, 0.0, 0.19), name="base_footprint")],
        # the lower body column that carries the torso rail, up to the torso_joint origin
        "amigo/base": [box((0.16, 0.24, 0.36), (0.0, 0.0, 0.40), name="column")],
        # the aluminium torso slider, running down into the column
        "amigo/torso_slider": [box((0.50, 0.10, 0.06), (-0.20, 0.0, 0.0))],
        "amigo/torso": [
            # the torso covers below the shoulders
            box((0.40, 0.30, 0.24), (-0.10, 0.0, 0.03), name="torso_covers"),
            # reference primitive: the clavicles (link amigo/clavicles, 0.05 m up the torso)
            box((0.1, 0.436, 0.11), (0.05, 0.0, 0.0), name="clavicles"),
        ],
        "amigo/head_mount": [],
        # reference primitive: the neck tube
        "amigo/neck_pan": [cylinder(0.015, 0.0855, (0.0, 0.0, 0.052))],
        "amigo/neck_tilt": [box((0.04, 0.08, 0.05), (0.0, 0.0, 0.015))],
        # the head: a Kinect (0.276 m wide) in a cover
        "amigo/head": [box((0.12, 0.28, 0.18), (0.02, 0.0, 0.11))],
    }
    collisions.update(arm)
    header = """
  basepose robot model: TU/e AMIGO (both 7-DoF arms, torso, head).

  GENERATED by tools/make_models.py from the published URDF; do not edit by hand, edit the
  script and re-run it.

  Kinematic facts (link and joint names, joint types, origins, axes, limits) are copied from
  tue-robotics/amigo_description, urdf/amigo.urdf.xacro (commit 0495b182, BSD licence; authors
  Rob Janssen, Kris van Tienhoven), expanded with xacro.  Changes to those facts:
   - the wrist yaw axes, published as "0 0 11" (right) and "0 0 -11" (left), are written as the
     unit vectors "0 0 1" and "0 0 -1" (a revolute axis is a direction; URDF expects unit axes);
   - shoulder_yaw_joint_right's axis "+1 0 0" is written "1 0 0"; whitespace is normalised;
   - <dynamics> elements are dropped.  AMIGO's joints publish no <safety_controller>.
  Note: torso_joint's range is [0.09, 0.4], so q = 0 is outside its limits.
  Note: the arm named "left" is on the robot's left (+y of amigo/base_link) although its
  shoulder mount is at y = -0.22 in the torso frame, whose y axis points to the robot's right.

  Kept: the chains amigo/base_link -> amigo/grippoint_left, -> amigo/grippoint_right and
  -> amigo/head (pan/tilt).  Dropped: all other links (fingers, sensors, covers, lasers),
  meshes, visuals, inertials, materials.

  Collision geometry is basepose's own: simple boxes, cylinders and spheres sized from AMIGO's
  published dimensions (several are the published primitives themselves).  The base footprint
  (collision of the root link amigo/base_link) is a cylinder of radius 0.333 m (0.666 m across)
  from 0.04 m to 0.34 m above the floor: the published base plate disc.
"""
    return ModelSpec(
        source="amigo.urdf",
        out="amigo.urdf",
        tips=["amigo/grippoint_left", "amigo/grippoint_right", "amigo/head"],
        header=header,
        collisions=collisions,
    )


def _pr2_spec() -> ModelSpec:
    # Frames: every PR2 joint on these chains has rpy 0, so all link frames are aligned with
    # base_footprint at q = 0 (x forward, y left, z up).  Arm link lengths: shoulder pan ->
    # lift 0.1, upper arm 0.4, forearm 0.321, wrist roll -> tool frame 0.18.
    arm: dict[str, list[Prim]] = {}
    for s in ("l", "r"):
        arm.update(
            {
                f"{s}_shoulder_pan_link": [cylinder(0.10, 0.28, (0.0, 0.0, -0.04))],
                f"{s}_shoulder_lift_link": [sphere(0.09)],
                f"{s}_upper_arm_roll_link": [capsule_like(0.07, (0.0, 0.0, 0.0), (0.12, 0.0, 0.0))],
                f"{s}_upper_arm_link": [capsule_like(0.06, (0.08, 0.0, 0.0), (0.40, 0.0, 0.0))],
                f"{s}_elbow_flex_link": [sphere(0.06)],
                f"{s}_forearm_roll_link": [capsule_like(0.055, (0.0, 0.0, 0.0), (0.10, 0.0, 0.0))],
                f"{s}_forearm_link": [capsule_like(0.05, (0.08, 0.0, 0.0), (0.321, 0.0, 0.0))],
                f"{s}_wrist_flex_link": [sphere(0.045)],
                f"{s}_wrist_roll_link": [capsule_like(0.04, (0.0, 0.0, 0.0), (0.05, 0.0, 0.0))],
                f"{s}_gripper_palm_link": [
                    box((0.10, 0.09, 0.05), (0.05, 0.0, 0.0), name="palm"),
                    box((0.11, 0.015, 0.025), (0.13, 0.04, 0.0), name="l_finger"),
                    box((0.11, 0.015, 0.025), (0.13, -0.04, 0.0), name="r_finger"),
                ],
                f"{s}_gripper_tool_frame": [],
            }
        )
    collisions: dict[str, list[Prim]] = {
        # PR2's base footprint is a 0.668 m x 0.668 m square; the base body reaches from just
        # above the casters to about 0.35 m (the base laser is at 0.327 m).
        "base_footprint": [box((0.668, 0.668, 0.32), (0.0, 0.0, 0.19), name="base_footprint")],
        # the base body is modelled on the root link base_footprint (above), the one collision
        # of the base; base_link itself (0.051 m up) carries none
        "base_link": [],
        # the torso between and below the shoulders (torso_lift_link is at shoulder height)
        "torso_lift_link": [box((0.30, 0.22, 0.60), (-0.05, 0.0, -0.15))],
    }
    collisions.update(arm)
    header = """
  basepose robot model: Willow Garage PR2 (both 7-DoF arms and the torso lift).

  GENERATED by tools/make_models.py from the published URDF; do not edit by hand, edit the
  script and re-run it.

  Kinematic facts (link and joint names, joint types, origins, axes, <limit> and
  <safety_controller>) are copied from PR2/pr2_common, pr2_description/robots/pr2.urdf.xacro
  (commit c36a5c9c, BSD licence), expanded with xacro.  Changes: whitespace in number lists is
  normalised; <dynamics> and <calibration> elements are dropped.  No mimic joint lies on these
  chains (the gripper fingers' mimic joints are dropped with the fingers).
  Note: l/r_forearm_roll_joint and l/r_wrist_roll_joint are continuous (no lower/upper limit);
  the soft limits (<safety_controller>) are tighter than the hard ones.

  Kept: the chains base_footprint -> l_gripper_tool_frame and -> r_gripper_tool_frame.
  Dropped: all other links (casters, head, lasers, cameras, grippers' fingers), meshes,
  visuals, inertials, materials, gazebo and transmission elements.

  Collision geometry is basepose's own: simple boxes, cylinders and spheres sized from the
  PR2's published dimensions.  The base footprint (collision of the root link base_footprint)
  is a box 0.668 m x 0.668 m (PR2's square base), 0.32 m tall, from 0.03 m above the floor.
"""
    return ModelSpec(
        source="pr2.urdf",
        out="pr2.urdf",
        tips=["l_gripper_tool_frame", "r_gripper_tool_frame"],
        header=header,
        collisions=collisions,
    )


SPECS = [_amigo_spec(), _pr2_spec()]


# ---------------------------------------------------------------------------------------------
# Copying the kinematics
# ---------------------------------------------------------------------------------------------


def _number_token(tok: str) -> str:
    """A number token as written in the reference, minus a redundant leading '+'."""
    float(tok)  # must be a number
    return tok[1:] if tok.startswith("+") else tok


def _numbers(text: str, n: int, what: str) -> list[str]:
    toks = text.split()
    if len(toks) != n:
        raise ValueError(f"{what}: expected {n} numbers, got {text!r}")
    return [_number_token(t) for t in toks]


def _axis(joint: ET.Element) -> tuple[str | None, str | None]:
    """The joint's axis as written out, and a note if it had to be normalised."""
    el = joint.find("axis")
    if el is None:
        return None, None
    raw = el.get("xyz", "1 0 0")
    toks = _numbers(raw, 3, f"axis of {joint.get('name')}")
    v = [float(t) for t in toks]
    norm = math.sqrt(sum(c * c for c in v))
    if norm == 0.0:
        if joint.get("type") != "fixed":
            raise ValueError(f"joint {joint.get('name')} has a zero axis")
        return " ".join(toks), None
    if abs(norm - 1.0) <= 1e-12:
        return " ".join(toks), None
    unit = [c / norm for c in v]
    text = " ".join(str(int(c)) if float(c).is_integer() else repr(c) for c in unit)
    return text, f'axis normalised: the reference writes xyz="{raw}"'


def _copy_joint(joint: ET.Element) -> tuple[ET.Element, str | None]:
    out = ET.Element("joint", {"name": joint.get("name"), "type": joint.get("type")})
    origins = joint.findall("origin")
    if len(origins) > 1:
        raise ValueError(f"joint {joint.get('name')} has {len(origins)} <origin> elements")
    if origins:
        o = origins[0]
        attrs = {}
        for key in ("xyz", "rpy"):
            if o.get(key) is not None:
                attrs[key] = " ".join(_numbers(o.get(key), 3, f"origin {key} of {joint.get('name')}"))
        ET.SubElement(out, "origin", attrs)
    ET.SubElement(out, "parent", {"link": joint.find("parent").get("link")})
    ET.SubElement(out, "child", {"link": joint.find("child").get("link")})
    axis, note = _axis(joint)
    if axis is not None:
        ET.SubElement(out, "axis", {"xyz": axis})
    for tag in ("limit", "safety_controller", "mimic"):
        el = joint.find(tag)
        if el is not None:
            attrs = {k: (v if k == "joint" else _number_token(v.strip())) for k, v in el.attrib.items()}
            ET.SubElement(out, tag, attrs)
    return out, note


def _collision_element(prim: Prim) -> ET.Element:
    attrs = {"name": prim.name} if prim.name else {}
    col = ET.Element("collision", attrs)
    ET.SubElement(col, "origin", {"xyz": _vec(prim.xyz), "rpy": _vec(prim.rpy)})
    geom = ET.SubElement(col, "geometry")
    ET.SubElement(geom, prim.kind, prim.attrs)
    return col


def build(spec: ModelSpec, shared: Path) -> ET.ElementTree:
    src = ET.parse(shared / spec.source).getroot()
    links = {link.get("name"): link for link in src.findall("link")}
    parent_joint: dict[str, ET.Element] = {}
    for j in src.findall("joint"):
        child = j.find("child").get("link")
        if child in parent_joint:
            raise ValueError(f"link {child} has two parent joints")
        parent_joint[child] = j

    # the links root -> tip for every tip, in walk order (root first), without repeats
    kept_links: list[str] = []
    kept_joints: list[ET.Element] = []
    for tip in spec.tips:
        if tip not in links:
            raise ValueError(f"{spec.source}: no link {tip}")
        path = [tip]
        while path[-1] in parent_joint:
            path.append(parent_joint[path[-1]].find("parent").get("link"))
        for link in reversed(path):
            if link not in kept_links:
                kept_links.append(link)
                if link in parent_joint:
                    kept_joints.append(parent_joint[link])

    missing = [name for name in kept_links if name not in spec.collisions]
    extra = [name for name in spec.collisions if name not in kept_links]
    if missing or extra:
        raise ValueError(f"{spec.out}: collision table lacks {missing}, has unknown {extra}")

    robot = ET.Element("robot", {"name": src.get("name")})
    robot.append(ET.Comment(spec.header.rstrip() + "\n"))
    robot.append(ET.Comment(" links "))
    for name in kept_links:
        link = ET.SubElement(robot, "link", {"name": name})
        for prim in spec.collisions[name]:
            link.append(_collision_element(prim))
    robot.append(ET.Comment(" joints, root to tips "))
    for j in kept_joints:
        out, note = _copy_joint(j)
        if note:
            robot.append(ET.Comment(f" {j.get('name')}: {note} "))
        robot.append(out)
    tree = ET.ElementTree(robot)
    ET.indent(tree, space="  ")
    return tree


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--shared",
        type=Path,
        default=REPO_ROOT / ".." / "shared" / "robots",
        help="folder with the reference URDFs (default: ../shared/robots from the repository root)",
    )
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "urdf", help="output folder (default: urdf/)")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for spec in SPECS:
        tree = build(spec, args.shared)
        path = args.out / spec.out
        with open(path, "wb") as f:
            tree.write(f, encoding="utf-8", xml_declaration=True)
            f.write(b"\n")
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
