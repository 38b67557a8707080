"""The teacher among walking people: the scripted teacher (:class:`~dav.nav.oracle.Oracle`)
that also keeps clear of where the people it tracks will be, and does not wait for ever.

Three rules on top of the oracle's. It tracks people from successive scans
(:class:`~dav.nav.tracking.MovingClusters`) and treats the places a walking person will pass in
the next ``predict`` seconds as occupied: it yields (slows, waits or turns away) to someone
walking into its arc instead of driving on and meeting them. An arc that does not bring it
nearer to anything is safe even when it is already nearer than the margin, so that a person
who stopped beside it (and waits for it, as people do) is left by moving away rather than
waited for. And boxed in among people who wait for it, where no arc forward keeps its
clearance and neither turn on the spot stays clear for the horizon, it stands only
``patience`` seconds: then it turns on the spot the way that stays clear the longer, if that
is for at least ``turn_free`` seconds (a cycle and the braking of a full turn, pi/2 rad/s at
2 pi rad/s^2: 0.35 s), so that turned a little it finds a way out, and neither waits for the
other for long. The turn is checked against the scan, which shows nothing behind the laser;
waiting first lets what walks there pass.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from dav.nav.arcs import robot_arc_clearance
from dav.nav.oracle import Oracle
from dav.nav.tracking import MovingClusters


@dataclass
class Standing:
    """How long the teacher has chosen to stand, cycle after cycle."""

    seconds: float = 0.0


@dataclass(frozen=True)
class YieldingTeacher(Oracle):
    """See the module docstring. One per run: it remembers the scans it has seen and how long
    it has stood."""

    predict: float = 1.5  # seconds ahead a walking person's path is kept clear
    no_nearer: bool = True  # it leaves a person who stopped beside it (see Oracle)
    patience: float | None = None  # s it stands boxed in before it turns (None: for ever)
    turn_free: float = 0.4  # s the turn it then makes must stay clear at least
    tracker: MovingClusters = field(default_factory=MovingClusters)
    standing: Standing = field(default_factory=Standing)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.patience is not None and not self.patience >= 0:
            raise ValueError(f"patience must be >= 0 seconds or None, got {self.patience}")
        if not self.turn_free > 0:
            raise ValueError(f"turn_free must be > 0 seconds, got {self.turn_free}")

    def _points(self, ranges, bearings, max_range: float, velocity) -> np.ndarray:
        self.tracker.update(ranges, bearings, max_range, velocity)
        seen = super()._points(ranges, bearings, max_range, velocity)
        return np.vstack([seen, self.tracker.predicted(self.predict)])

    def _choose(self, ranges, bearings, max_range: float, heading, velocity, extra=None):
        """The oracle's choice; a stand chosen for ``patience`` seconds becomes the turn on
        the spot that stays clear the longer, if either stays clear for ``turn_free``."""
        pts = self._points(ranges, bearings, max_range, velocity)
        action, safe = self._decide(pts, ranges, bearings, heading, velocity, extra)
        stands = not action.any()
        self.standing.seconds = self.standing.seconds + self.tracker.dt if stands else 0.0
        if stands and self.patience is not None and self.standing.seconds >= self.patience - 1e-9:
            w = self.omega_max
            turns = np.array([w, -w])
            free, _ = robot_arc_clearance(
                pts, np.zeros(2), turns, self.robot, self.horizon, velocity, cap=1e-3
            )
            best = int(np.argmax(free))
            if free[best] >= self.turn_free:
                action = np.array([0.0, turns[best]])
        return action, safe
