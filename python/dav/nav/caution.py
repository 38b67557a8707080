"""Caution in the unfamiliar: a brain driving alone slows down where its context lies far from
anything it was taught.

A nearest-prototype brain retrieves the action of the nearest taught context however far it
is; where nothing near was taught, that action was meant for another scene. The distance d
from the context to its nearest primed context (the match of eq. 3.2) says how far, with no
look at the scan's geometry and no check of the arc: the speed is scaled by
clip(``distance`` / d, ``slowest``, 1) and the turn kept, so that the robot creeps and turns
where it does not know the scene (as the thesis's trainers slowed down in tight places, 5.6)
and drives at the taught speed where it does. It is a drive-time setting of an
:class:`~dav.nav.drive.Episode`, like the innate veto; a teacher corrects the brain's
intended action, so teaching goes without it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Caution:
    """The speed of a brain's action scaled by clip(``distance`` / d, ``slowest``, 1), d the
    distance (in the context's units, eq. 5.1) from its context to the nearest prototype."""

    distance: float = 0.6  # the farthest match driven at the taught speed
    slowest: float = 0.2  # the least fraction of the taught speed kept

    def __post_init__(self) -> None:
        if not (math.isfinite(self.distance) and self.distance > 0):
            raise ValueError(f"a caution's distance must be positive, got {self.distance}")
        if not 0 < self.slowest <= 1:
            raise ValueError(f"a caution's slowest must lie in (0, 1], got {self.slowest}")

    def factor(self, d: float) -> float:
        """The fraction of the taught speed kept at a match ``d`` away."""
        return 1.0 if d <= self.distance else max(self.distance / d, self.slowest)

    def __call__(self, action: np.ndarray, d: float) -> np.ndarray:
        """``action`` (v, omega) with its speed scaled for a match ``d`` away."""
        return np.array([action[0] * self.factor(d), action[1]])
