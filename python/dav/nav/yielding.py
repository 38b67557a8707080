"""The teacher among walking people: the scripted teacher (:class:`~dav.nav.oracle.Oracle`)
that also keeps clear of where the people it tracks will be.

Two rules on top of the oracle's. It tracks people from successive scans
(:class:`~dav.nav.tracking.MovingClusters`) and treats the places a walking person will pass in
the next ``predict`` seconds as occupied: it yields (slows, waits or turns away) to someone
walking into its arc instead of driving on and meeting them. And an arc that does not bring it
nearer to anything is safe even when it is already nearer than the margin, so that a person
who stopped beside it (and waits for it, as people do) is left by moving away rather than
waited for: neither waits for the other for long.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from dav.nav.oracle import Oracle
from dav.nav.tracking import MovingClusters


@dataclass(frozen=True)
class YieldingTeacher(Oracle):
    """See the module docstring. One per run: it remembers the scans it has seen."""

    predict: float = 1.5  # seconds ahead a walking person's path is kept clear
    no_nearer: bool = True  # it leaves a person who stopped beside it (see Oracle)
    tracker: MovingClusters = field(default_factory=MovingClusters)

    def _points(self, ranges, bearings, max_range: float, velocity) -> np.ndarray:
        self.tracker.update(ranges, bearings, max_range, velocity)
        seen = super()._points(ranges, bearings, max_range, velocity)
        return np.vstack([seen, self.tracker.predicted(self.predict)])
