"""Dav's body as URDF (the kinematic tree and the assumed inertias), for standard tools.

The tree is the upper body's (:func:`dav.body.model.upper_body`): base_link -> torso (roll,
pitch) -> each arm's 7 joints -> its hand frame, and the neck's 3 joints -> the eye tilt -> the
two camera frames, where the whole-body chains end. A D-H link A_i = Rz(theta_i) Tz(d_i) Tx(a_i)
Rx(alpha_i) becomes a revolute joint about the z axis of the frame before it; the link's fixed
part Tz(d_i) Tx(a_i) Rx(alpha_i), times the child's mount, is the next joint's origin, and the
fixed part of a chain's last row places its end frame.
Joint names are those of the data file; the hands' and the base's joints are not in it (the
base rolls in the world, the hands are in no table).
"""

from __future__ import annotations

import math
from xml.etree import ElementTree as ET

import numpy as np

from dav.body.chain import fixed_part
from dav.body.dynamics import LinkInertia
from dav.body.model import chain, dynamics, joints, whole_body


def _rpy(R: np.ndarray) -> tuple[float, float, float]:
    """URDF's roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if abs(math.cos(pitch)) < 1e-12:
        return math.atan2(-R[1, 2], R[1, 1]), pitch, 0.0
    return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])


def _origin(parent: ET.Element, T: np.ndarray) -> None:
    xyz = " ".join(f"{v:.17g}" for v in T[:3, 3])
    rpy = " ".join(f"{v:.17g}" for v in _rpy(T[:3, :3]))
    ET.SubElement(parent, "origin", xyz=xyz, rpy=rpy)


class _Builder:
    def __init__(self):
        self.robot = ET.Element("robot", name="dav")
        self.link("base_link")

    def link(self, name: str, inertia: LinkInertia | None = None, placement=None) -> None:
        el = ET.SubElement(self.robot, "link", name=name)
        if inertia is None:
            return
        P = np.eye(4) if placement is None else placement
        inertial = ET.SubElement(el, "inertial")
        com = np.eye(4)
        com[:3, :3] = P[:3, :3]
        com[:3, 3] = P[:3, :3] @ inertia.com + P[:3, 3]
        _origin(inertial, com)
        ET.SubElement(inertial, "mass", value=f"{inertia.mass:.17g}")
        t = inertia.inertia  # about the centre, in the axes of frame i = the origin's axes
        cells = {"ixx": (0, 0), "ixy": (0, 1), "ixz": (0, 2), "iyy": (1, 1), "iyz": (1, 2)}
        values = {n: f"{t[i, j]:.17g}" for n, (i, j) in (cells | {"izz": (2, 2)}).items()}
        ET.SubElement(inertial, "inertia", **values)

    def joint(self, name, kind, parent, child, origin: np.ndarray) -> None:
        el = ET.SubElement(self.robot, "joint", name=name, type=kind)
        _origin(el, origin)
        ET.SubElement(el, "parent", link=parent)
        ET.SubElement(el, "child", link=child)
        if kind == "revolute":
            ET.SubElement(el, "axis", xyz="0 0 1")
            j = joints()[name]
            ET.SubElement(
                el, "limit", lower=f"{j.lower}", upper=f"{j.upper}", effort="100", velocity="3"
            )


def to_urdf() -> str:
    """The URDF document (a string)."""
    b = _Builder()
    model = dynamics("upper_body")
    tree = model.tree
    for link, parent, mount, inertia in zip(
        tree.links, tree.parents, tree.mounts, model.links, strict=True
    ):
        child = f"{link.joint}_link"
        # the link's body moves with the joint; its centre is given in frame i = joint
        # frame x fixed part, which the inertial's origin carries
        b.link(child, inertia, fixed_part(link))
        if parent < 0:
            b.joint(link.joint, "revolute", "base_link", child, mount)
        else:
            above = tree.links[parent]
            b.joint(link.joint, "revolute", f"{above.joint}_link", child, fixed_part(above) @ mount)
    for end in whole_body():
        last = chain(end).links[-1]
        b.link(end)
        b.joint(f"{end}_fixed", "fixed", f"{last.joint}_link", end, fixed_part(last))
    ET.indent(b.robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(b.robot, encoding="unicode") + "\n"
