"""The controller interface: what turns a scan, a heading and a velocity into an action; and
the teacher's, which also judges an action the robot proposes.

The scripted teacher (:class:`dav.nav.oracle.Oracle`) and the dynamic window baseline
(:class:`dav.nav.dwa.DynamicWindow`) are controllers; a learned brain decides from the same
inputs through its context (:meth:`dav.nav.navigator.Brain.features`), and the sensorimotor
loop (:class:`dav.nav.drive.Episode`) runs either.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np


class Controller(Protocol):
    def action(
        self,
        ranges: np.ndarray,
        bearings: np.ndarray,
        max_range: float,
        heading: float,
        velocity=(0.0, 0.0),
    ) -> np.ndarray:
        """The command (v, omega) for a scan (ranges at bearings, robot frame), the heading to
        follow (robot frame, radians) and the current (v, omega)."""
        ...


class Teacher(Controller, Protocol):
    def intervene(
        self,
        robot_action,
        ranges: np.ndarray,
        bearings: np.ndarray,
        max_range: float,
        heading: float,
        velocity=(0.0, 0.0),
    ) -> np.ndarray | None:
        """The action to impose, or None when the robot's own action (None: it has none) is
        good enough."""
        ...
