"""A beacon sensor: range and bearing to the world's landmarks that the laser can see.

It stands in for the corner and line detectors of thesis 5.5.3 (Example 4): a landmark is
seen when it lies within the laser's field of view and range and nothing blocks the ray to it.
"""

from __future__ import annotations

import math

import numpy as np

from dav.geometry import bearing_from


def observe_beacons(
    sim,
    *,
    sigma_range: float = 0.05,
    sigma_bearing: float = 0.01,
    rng: np.random.Generator | None = None,
) -> np.ndarray:
    """(k, 2) noisy (range, bearing) of the visible landmarks, bearing in the robot frame."""
    rng = sim.rng if rng is None else rng
    x, y, yaw = sim.pose
    laser = sim.laser
    out = []
    circles = sim.circles()
    for mx, my in sim.world.landmarks:
        dist = math.hypot(mx - x, my - y)
        bearing = bearing_from((x, y, yaw), (mx, my))
        if dist >= laser.max_range or abs(bearing) > laser.fov / 2 or dist < 1e-6:
            continue
        # Line of sight: the ray must reach (almost) the landmark; walls through the
        # landmark itself (a corner) end the ray there, which counts as seen.
        ray = sim.index.scan((x, y, yaw), np.array([bearing]), dist + 1.0, circles)[0]
        if ray < dist - 0.05:
            continue
        out.append((dist + rng.normal(0, sigma_range), bearing + rng.normal(0, sigma_bearing)))
    return np.array(out).reshape(-1, 2)
