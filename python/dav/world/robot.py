"""One description of a robot: what the simulator, the controllers and the planner read.

A :class:`RobotSpec` gathers the footprint, the speed and acceleration limits, the laser, the
base's geometry, masses and tyres, and the body model (the D-H trees and inertias of
``dav.body``), so that the simulator, the scripted teacher, the dynamic window baseline
and the experiments all see the same body. Presets: :meth:`RobotSpec.dav` (thesis 2.2, 4.3.1)
and :meth:`RobotSpec.jackal` (the BARN benchmark's Clearpath Jackal).

>>> RobotSpec.jackal().limits.v_max
2.0
>>> RobotSpec.dav().footprint.half_width
0.35
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from dav.body import Dynamics, dynamics
from dav.body.base import CasterBase
from dav.body.base_dynamics import BaseInertia
from dav.world.laser import Laser


@dataclass(frozen=True)
class Limits:
    """Speed and acceleration limits (thesis 4.3.1: v in [0, 1] m/s, omega in [-pi/2, pi/2])."""

    v_min: float = 0.0
    v_max: float = 1.0
    v_lateral: float = 0.0  # |v_y| allowed; the navigator drives (v, omega) only
    omega_max: float = math.pi / 2
    accel: float = 1.0  # m/s^2
    alpha: float = 2.0 * math.pi  # rad/s^2


@dataclass(frozen=True)
class Footprint:
    """A rectangle centred on the robot (Dav's base: 700 mm x 700 mm, Table 2.1)."""

    length: float = 0.7
    width: float = 0.7

    def corners(self, pose) -> np.ndarray:
        x, y, yaw = pose
        c, s = math.cos(yaw), math.sin(yaw)
        hl, hw = self.length / 2, self.width / 2
        local = ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))
        return np.array([(x + c * a - s * b, y + s * a + c * b) for a, b in local])

    def distance_to(self, pose, px, py):
        """Distance from points (scalars or arrays) to the rectangle (0 inside)."""
        x, y, yaw = pose
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = px - x, py - y
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        ex = np.maximum(np.abs(lx) - self.length / 2, 0.0)
        ey = np.maximum(np.abs(ly) - self.width / 2, 0.0)
        return np.hypot(ex, ey)

    @property
    def half_length(self) -> float:
        return self.length / 2

    @property
    def half_width(self) -> float:
        return self.width / 2


@dataclass(frozen=True)
class RobotSpec:
    """A robot's body as every layer above it sees it. Use a preset, or ``with_`` to vary one."""

    name: str = "dav"
    footprint: Footprint = field(default_factory=Footprint)
    limits: Limits = field(default_factory=Limits)
    laser: Laser = field(default_factory=Laser)
    base: CasterBase = field(default_factory=CasterBase)
    # the base's masses (thesis 2.5.4) for the dynamic simulation; None: kinematic only
    inertia: BaseInertia | None = field(default_factory=BaseInertia)
    tyre: float = 5000.0  # N s/m, a contact's viscous tyre in the dynamic simulation
    body: str | None = "dav"  # the body model of dav.body (D-H trees, inertias); None: a base

    def upper_body(self) -> Dynamics:
        """The dynamic model of the torso, arms and neck (:func:`dav.body.dynamics`)."""
        if self.body is None:
            raise ValueError(f"robot {self.name!r} has no arms, torso or neck")
        return dynamics("upper_body")

    @classmethod
    def dav(cls) -> RobotSpec:
        """Dav: a 700 mm square base (Table 2.1), v in [0, 1] m/s, omega in [-pi/2, pi/2]
        (4.3.1), the SICK PLS laser (361 beams, 180 degrees, 8 Hz)."""
        return cls()

    @classmethod
    def jackal(cls) -> RobotSpec:
        """The BARN benchmark's Jackal: 0.51 m x 0.43 m, up to 2 m/s."""
        return cls(
            name="jackal",
            footprint=Footprint(0.51, 0.43),
            limits=Limits(v_max=2.0, omega_max=math.pi, accel=2.0, alpha=2 * math.pi),
            inertia=None,
            body=None,
        )

    @classmethod
    def preset(cls, name: str) -> RobotSpec:
        """A preset by name: ``"dav"`` or ``"jackal"``."""
        presets = {"dav": cls.dav, "jackal": cls.jackal}
        if name not in presets:
            raise ValueError(f"unknown robot {name!r}; presets: {', '.join(presets)}")
        return presets[name]()

    def with_(self, **changes) -> RobotSpec:
        """A copy with some parts replaced, e.g. ``spec.with_(laser=Laser(noise_sd=0))``."""
        return replace(self, **changes)
