"""Caution in the unfamiliar: a brain driving alone slows down where its context lies far from
anything it was taught, or where the nearest things it was taught disagree.

A nearest-prototype brain retrieves the action of the nearest taught context however far it
is; where nothing near was taught, that action was meant for another scene. The distance d
from the context to its nearest primed context (the match of eq. 3.2) says how far, with no
look at the scan's geometry and no check of the arc: the speed is scaled by
clip(``distance`` / d, ``slowest``, 1) and the turn kept, so that the robot creeps and turns
where it does not know the scene (as the thesis's trainers slowed down in tight places, 5.6)
and drives at the taught speed where it does. Where the ``neighbours`` nearest primed
contexts turn both ways (an obstacle the teacher passed on either side), the action taken is
one of two lessons that disagree, and the speed is scaled by ``torn`` too: the disagreement of
neighbours as a measure of doubt, as an ensemble's spread is. It is a drive-time setting of an
:class:`~dav.nav.drive.Episode`, like the innate veto; a teacher corrects the brain's
intended action, so teaching goes without it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from dav.learn.ihdr import PrimedContext

STRAIGHT = 0.05  # rad/s: a primed action turning less than this goes straight on


@dataclass(frozen=True)
class Caution:
    """The speed of a brain's action scaled by clip(``distance`` / d, ``slowest``, 1), d the
    distance (in the context's units, eq. 5.1) from its context to the nearest prototype, and
    by ``torn`` where the ``neighbours`` nearest turn both ways (1: never)."""

    distance: float = 0.6  # the farthest match driven at the taught speed
    slowest: float = 0.2  # the least fraction of the taught speed kept for the distance
    neighbours: int = 1  # the primed contexts whose turns must agree
    torn: float = 0.5  # the fraction of the speed kept where they do not

    def __post_init__(self) -> None:
        if not (math.isfinite(self.distance) and self.distance > 0):
            raise ValueError(f"a caution's distance must be positive, got {self.distance}")
        if not 0 < self.slowest <= 1:
            raise ValueError(f"a caution's slowest must lie in (0, 1], got {self.slowest}")
        if isinstance(self.neighbours, bool) or not isinstance(self.neighbours, int):
            raise ValueError(f"a caution's neighbours must be a count, got {self.neighbours!r}")
        if self.neighbours < 1:
            raise ValueError(f"a caution's neighbours must be at least 1, got {self.neighbours}")
        if not 0 < self.torn <= 1:
            raise ValueError(f"a caution's torn must lie in (0, 1], got {self.torn}")

    def unfamiliarity(self, primed: Sequence[PrimedContext]) -> float:
        """How far the context lies from what was taught: the nearest primed context's
        distance (the match of eq. 3.2)."""
        return float(primed[0].distance)

    def factor(self, d: float) -> float:
        """The fraction of the taught speed kept at a match ``d`` away."""
        return 1.0 if d <= self.distance else max(self.distance / d, self.slowest)

    def is_torn(self, turns: Sequence[float]) -> bool:
        """Do these turns (omega, rad/s) go both ways?"""
        return max(turns) > STRAIGHT and min(turns) < -STRAIGHT

    def __call__(self, action: np.ndarray, primed: Sequence[PrimedContext]) -> np.ndarray:
        """``action`` (v, omega) with its speed scaled for its ``primed`` contexts, nearest
        first (at least the ``neighbours`` nearest, when the brain holds that many)."""
        keep = self.factor(self.unfamiliarity(primed))
        if self.is_torn([float(p.y[1]) for p in primed[: self.neighbours]]):
            keep *= self.torn
        return np.array([action[0] * keep, action[1]])
