"""The SICK PLS laser range finder (thesis 2.6.2, 5.4): 361 ranges over 180 degrees."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from dav import _core


@dataclass(frozen=True)
class Laser:
    """A planar laser: ``n_beams`` bearings from -fov/2 (right) to +fov/2 (left), like a ROS
    ``sensor_msgs/LaserScan`` with angle_min = -pi/2 and angle_increment = pi/360 by default.

    Parameters
    ----------
    max_range : float
        Ranges beyond it read ``max_range`` (the PLS's 50 m).
    noise_sd : float
        Standard deviation of Gaussian range noise, metres.
    dropout : float
        Probability that a beam returns nothing (reads ``max_range``).
    rate_hz : float
        Scans per second (the PLS gives about 8); between scans the latest one is reused.
    """

    n_beams: int = 361
    fov: float = math.pi
    max_range: float = 50.0
    noise_sd: float = 0.01
    dropout: float = 0.0
    rate_hz: float = 8.0

    def __post_init__(self) -> None:
        if self.n_beams < 2:
            raise ValueError(f"n_beams must be at least 2, got {self.n_beams}")
        checks = {"fov": self.fov, "max_range": self.max_range, "rate_hz": self.rate_hz}
        for name, v in checks.items():
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"Laser.{name} must be positive, got {v}")
        if not (self.noise_sd >= 0 and 0 <= self.dropout < 1):
            raise ValueError(
                f"need noise_sd >= 0 and 0 <= dropout < 1, got {self.noise_sd}, {self.dropout}"
            )

    @cached_property
    def bearings(self) -> np.ndarray:
        return np.linspace(-self.fov / 2, self.fov / 2, self.n_beams)

    def measure(
        self, index: _core.SegmentIndexCore, pose, circles: np.ndarray, rng: np.random.Generator
    ) -> np.ndarray:
        """One scan from the true pose against the world's segments and the people (circles)."""
        noise = rng.normal(0.0, self.noise_sd, size=self.n_beams) if self.noise_sd > 0 else None
        pose = np.asarray(pose, dtype=np.float64).tolist()
        ranges = index.scan(pose, self.bearings, self.max_range, circles, noise)
        if self.dropout > 0:
            ranges[rng.random(ranges.shape) < self.dropout] = self.max_range
        return ranges
