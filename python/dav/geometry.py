"""Angles in the plane, said once: wrapping, and bearings seen from a pose.

Every angle is in radians; a wrapped angle lies in [-pi, pi]. Scalars give floats, arrays give
arrays, so the same helper serves one heading and a whole grid of arcs.

>>> round(wrap(3 * math.pi / 2), 6)
-1.570796
>>> round(bearing_from((0.0, 0.0, math.pi / 2), (1.0, 1.0)), 6)
-0.785398
"""

from __future__ import annotations

import math

import numpy as np


def wrap(angle):
    """``angle`` brought into [-pi, pi] (a float for a float, an array for an array)."""
    if np.ndim(angle) == 0:
        return math.remainder(float(angle), math.tau)
    return np.remainder(np.asarray(angle) + math.pi, math.tau) - math.pi


def relative(angle, yaw):
    """A world-frame direction seen from a robot facing ``yaw``: the robot-frame angle."""
    return wrap(np.subtract(angle, yaw))


def bearing_from(pose, point) -> float:
    """The direction of ``point`` (x, y) in the frame of ``pose`` (x, y, yaw)."""
    return relative(math.atan2(point[1] - pose[1], point[0] - pose[0]), pose[2])
