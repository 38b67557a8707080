"""Dav's body as URDF (the kinematic tree and the assumed inertias), for standard tools.

The D-H chains share joints (both arms and the neck hang from the same torso joints; both eyes
tilt on one joint), so the tree is: base_link -> torso (roll, pitch) -> three fixed mounts (the
torso end frames of Table 2.2 a-c) -> each arm's 7 joints -> its hand frame, and the neck's 3
joints -> the eye tilt -> the two camera frames. A D-H link A_i = Rz(theta_i) Tz(d_i) Tx(a_i)
Rx(alpha_i) becomes a revolute joint about the z axis of the frame before it, followed by the
fixed part Tz(d_i) Tx(a_i) Rx(alpha_i) as the next joint's origin (or a fixed joint at the end).
Joint names are those of the data file; the hands' and the base's joints are not in it (the
base rolls in the world, the hands are in no table).
"""

from __future__ import annotations

import math
from xml.etree import ElementTree as ET

import numpy as np

from dav.body.chain import fixed_part
from dav.body.dynamics import LinkInertia
from dav.body.model import dh_links, joints, link_inertias, torso_height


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

    def chain(self, parent: str, origin: np.ndarray, links, inertias, end: str | None) -> str:
        """Revolute joints for D-H links; returns the last link's name."""
        for link, inertia in zip(links, inertias, strict=True):
            child = f"{link.joint}_link"
            # the link's body moves with the joint; its centre is given in frame i = joint
            # frame x fixed part, which the inertial's origin carries
            self.link(child, inertia, fixed_part(link))
            self.joint(link.joint, "revolute", parent, child, origin)
            parent, origin = child, fixed_part(link)
        if end is not None:
            self.link(end)
            self.joint(f"{end}_fixed", "fixed", parent, end, origin)
            return end
        return parent


def to_urdf() -> str:
    """The URDF document (a string)."""
    b = _Builder()
    torso0 = np.eye(4)
    torso0[2, 3] = torso_height()
    # the torso's two joints; link 2's inertia is the neck table's (the one on the mid-plane)
    torso = dh_links("torso_neck")
    torso_in = link_inertias("torso_neck")
    top = b.chain("base_link", torso0, torso, torso_in, end=None)
    mounts = {
        "left_arm_mount": "torso_left",
        "right_arm_mount": "torso_right",
        "neck_mount": "torso_neck",
    }
    for mount, table in mounts.items():
        b.link(mount)
        b.joint(f"{mount}_fixed", "fixed", top, mount, fixed_part(dh_links(table)[1]))
    for side in ("left", "right"):
        b.chain(
            f"{side}_arm_mount",
            np.eye(4),
            dh_links("arm", f"{side}_"),
            link_inertias("arm"),
            end=f"{side}_hand",
        )
    neck, neck_in = dh_links("neck"), link_inertias("neck")
    eyes = b.chain("neck_mount", np.eye(4), neck, neck_in, end=None)  # ends at eye_tilt_link
    for side, table in (("left", "neck"), ("right", "neck_right")):
        b.link(f"{side}_camera")
        b.joint(
            f"{side}_camera_fixed", "fixed", eyes, f"{side}_camera", fixed_part(dh_links(table)[3])
        )
    ET.indent(b.robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(b.robot, encoding="unicode") + "\n"
