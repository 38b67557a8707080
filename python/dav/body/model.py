"""Dav's body from its data file (``data/dav.yaml``): the joint inventory of Table 2.1 and
Fig. 2.2, the D-H chains of Tables 2.2-2.4, and the whole-body chains composed from them.

>>> sorted(chains())[:3]
['arm', 'left_camera', 'left_hand']
>>> chain("left_hand").joints[:3]
('torso_roll', 'torso_pitch', 'left_arm_1')
>>> len(joints())  # Table 2.1's 43 less one that the thesis does not place (see the data)
42
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from importlib import resources

import numpy as np
import yaml

from dav.body.chain import Chain, Link, Tree, fixed_part
from dav.body.dynamics import Dynamics, LinkInertia


@dataclass(frozen=True)
class Joint:
    name: str
    group: str
    lower: float
    upper: float


@cache
def _data() -> dict:
    return yaml.safe_load(resources.files("dav.body").joinpath("data/dav.yaml").read_text())


def joints() -> dict[str, Joint]:
    """Every degree of freedom by name, in the file's order (the hands' are assumed)."""
    return {n: Joint(n, g, float(lo), float(hi)) for n, (g, lo, hi) in _data()["joints"].items()}


def dh_links(table: str, prefix: str = "") -> list[Link]:
    """The D-H rows of one table of the data file (joint names prefixed)."""
    return [
        Link(prefix + joint, float(a), math.radians(alpha), float(d))
        for joint, a, alpha, d in _data()["dh"][table]
    ]


def torso_height() -> float:
    """The height of the torso's frame 0 above the floor (assumed, m)."""
    return float(_data()["torso_height"])


def _mount() -> np.ndarray:
    """The torso's frame 0 on the base: straight up, ``torso_height`` above the floor."""
    mount = np.eye(4)
    mount[2, 3] = torso_height()
    return mount


# The branches of the upper body: (torso table whose second row mounts it, limb, prefix).
_BRANCHES = (
    ("torso_left", "arm", "left_"),
    ("torso_right", "arm", "right_"),
    ("torso_neck", "neck", ""),
)


@cache
def upper_body() -> Tree:
    """Torso, both arms, neck and eye tilt as one tree of 20 joints from the base frame (as
    in the URDF): Table 2.2 (a-c) share the torso's joints and differ in the second row's
    offsets, so each arm and the neck hang from the torso's link 2 (the neck table's) through
    the fixed offset between the rows, inv(F_neck) F_branch (F: :func:`fixed_part`)."""
    torso = dh_links("torso_neck")
    links, parents, mounts = list(torso), [-1, 0], [_mount(), np.eye(4)]
    top = np.linalg.inv(fixed_part(torso[1]))
    for table, limb, prefix in _BRANCHES:
        rows, first = dh_links(limb, prefix), len(links)
        links += rows
        parents += [1, *range(first, first + len(rows) - 1)]
        mounts += [top @ fixed_part(dh_links(table)[1])] + [np.eye(4)] * (len(rows) - 1)
    return Tree("upper_body", links, parents, mounts)


def whole_body() -> tuple[str, ...]:
    """The whole-body chains' names, from the base frame to each hand and each camera."""
    return tuple(_data()["whole_body"])


@cache
def chains() -> dict[str, Chain]:
    """The chains by name: the D-H tables alone (``arm``, ``neck``, ``neck_right``,
    ``torso_left``, ``torso_right``, ``torso_neck``) and the whole-body chains from the base
    frame (``left_hand``, ``right_hand``, ``left_camera``, ``right_camera``)."""
    out = {name: Chain(name, dh_links(name)) for name in _data()["dh"]}
    mount = _mount()
    for name, (torso, limb, *prefix) in _data()["whole_body"].items():
        links = dh_links(torso) + dh_links(limb, prefix[0] if prefix else "")
        out[name] = Chain(name, links, base=mount)
    return out


def link_inertias(table: str) -> list[LinkInertia]:
    """The assumed inertias of one table's links."""
    return [LinkInertia(float(m), c, i) for m, c, i in _data()["inertia"][table]]


@cache
def dynamics(name: str) -> Dynamics:
    """The dynamic model of a chain (see :func:`chains`) or of the ``upper_body`` tree, with
    the assumed link inertias of the data file."""
    if name == "upper_body":
        tables = ["torso_neck"] + [limb for _, limb, _ in _BRANCHES]
        return Dynamics(upper_body(), [k for t in tables for k in link_inertias(t)])
    c = chain(name)
    spec = _data()["whole_body"].get(name)
    tables = [name] if spec is None else spec[:2]
    return Dynamics(c, [k for t in tables for k in link_inertias(t)])


def motors(name: str) -> list:
    """The DC motors of a chain's joints (assumed; see the data file)."""
    from dav.body.motor import DCMotor

    table = _data()["motors"]
    if name not in table:
        raise ValueError(f"no motors are given for {name!r}; for: {', '.join(table)}")
    return [DCMotor(*row) for row in table[name]]


def chain(name: str) -> Chain:
    """One chain by name (see :func:`chains`)."""
    known = chains()
    if name not in known:
        raise ValueError(f"unknown chain {name!r}; Dav's chains: {', '.join(sorted(known))}")
    return known[name]
