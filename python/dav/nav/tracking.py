"""People tracked from successive laser scans: small clusters of hits that move.

A human trainer sees that a person walks towards the robot; one scan does not show it. Each
new scan is cut into clusters (runs of at least ``least`` consecutive hits less than ``gap``
apart, no wider than ``width``: a person's legs or body, not a wall), their centres are matched
to the tracks of the scans before (nearest within ``match``, after undoing the robot's own
motion since, integrated from its odometry velocity), and each track's velocity is smoothed
over the scans it was seen in. A track seen in ``confirm`` scans and faster than ``moving``
m/s is a walking person; its points, carried along its velocity, say where it will be
(:meth:`MovingClusters.predicted`). Everything is in the frame of the robot at the latest scan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Track:
    centre: np.ndarray  # (2,) robot frame
    points: np.ndarray  # (n, 2) the hits of the latest scan
    velocity: np.ndarray  # (2,) m/s, robot frame
    seen: int = 1


@dataclass
class MovingClusters:
    """See the module docstring; ``dt`` is the cycle at which :meth:`update` is called."""

    dt: float = 0.1
    gap: float = 0.25  # m between consecutive hits of one cluster
    width: float = 0.9  # m: wider clusters are walls or furniture
    least: int = 3  # hits a cluster needs (fewer: the far end of a wall seen edge-on)
    match: float = 0.5  # m a cluster may move between scans and keep its track
    moving: float = 0.25  # m/s: slower tracks are taken to stand
    confirm: int = 3  # scans a track must be seen in before it counts as walking
    smoothing: float = 0.3  # weight of the newest velocity estimate
    tracks: list[Track] = field(default_factory=list)
    _last: np.ndarray | None = field(default=None, repr=False)
    _motion: np.ndarray = field(default_factory=lambda: np.zeros(3), repr=False)
    _elapsed: float = field(default=0.0, repr=False)

    def update(self, ranges: np.ndarray, bearings: np.ndarray, max_range: float, velocity):
        """Takes one cycle's scan and odometry velocity (v, omega); a scan equal to the last
        one (the laser had nothing new) only advances the robot's own motion."""
        v, w = float(velocity[0]), float(velocity[1])
        x, y, yaw = self._motion
        heading = yaw + 0.5 * w * self.dt
        self._motion = np.array(
            [
                x + v * math.cos(heading) * self.dt,
                y + v * math.sin(heading) * self.dt,
                yaw + w * self.dt,
            ]
        )
        self._elapsed += self.dt
        if self._last is not None and np.array_equal(ranges, self._last):
            return
        self._last = np.array(ranges, copy=True)
        clusters = self._clusters(ranges, bearings, max_range)
        self._follow(clusters)
        self._motion, self._elapsed = np.zeros(3), 0.0

    def _clusters(self, ranges, bearings, max_range) -> list[np.ndarray]:
        hit = np.flatnonzero(ranges < max_range)
        if not len(hit):
            return []
        pts = np.column_stack(
            [ranges[hit] * np.cos(bearings[hit]), ranges[hit] * np.sin(bearings[hit])]
        )
        jump = np.hypot(*np.diff(pts, axis=0).T) > self.gap
        jump |= np.diff(hit) > 1  # a beam with no hit between separates too
        runs = np.split(pts, np.flatnonzero(jump) + 1)
        return [r for r in runs if len(r) >= self.least and np.hypot(*(r[-1] - r[0])) <= self.width]

    @staticmethod
    def _centre(pts: np.ndarray) -> np.ndarray:
        """A cluster's centre: its hits lie on the near side of the body, so their mean is moved
        away from the laser by half the cluster's extent (for a round body, about its radius;
        without this the centre slides sideways as the robot passes it, a false motion)."""
        mean = pts.mean(axis=0)
        return mean + 0.5 * np.hypot(*(pts[-1] - pts[0])) * mean / np.hypot(*mean)

    def _follow(self, clusters: list[np.ndarray]) -> None:
        """Matches the new clusters to the tracks moved into the new frame."""
        x, y, yaw = self._motion
        c, s = math.cos(yaw), math.sin(yaw)
        undo = np.array([[c, s], [-s, c]])  # old frame -> new frame rotation
        old = [undo @ (t.centre - (x, y)) for t in self.tracks]
        taken: set[int] = set()
        tracks = []
        for pts in clusters:
            centre = self._centre(pts)
            d = [np.hypot(*(centre - o)) if i not in taken else math.inf for i, o in enumerate(old)]
            i = int(np.argmin(d)) if d else -1
            if i >= 0 and d[i] <= self.match:
                taken.add(i)
                prev = self.tracks[i]
                measured = (centre - old[i]) / max(self._elapsed, self.dt)
                velocity = undo @ prev.velocity
                a = 1.0 if prev.seen == 1 else self.smoothing  # the first estimate as measured
                velocity += a * (measured - velocity)
                tracks.append(Track(centre, pts, velocity, prev.seen + 1))
            else:
                tracks.append(Track(centre, pts, np.zeros(2)))
        self.tracks = tracks

    def walking(self) -> list[Track]:
        """The tracks taken for walking people."""
        return [
            t
            for t in self.tracks
            if t.seen >= self.confirm and float(np.hypot(*t.velocity)) > self.moving
        ]

    def predicted(self, seconds: float, step: float = 0.25) -> np.ndarray:
        """(n, 2) points: each walking person's hits carried along its velocity every ``step``
        up to ``seconds`` ahead (where it will be, at some time, if it walks on)."""
        times = np.arange(step, seconds + 1e-9, step)
        parts = [t.points[None] + times[:, None, None] * t.velocity for t in self.walking()]
        return np.concatenate([p.reshape(-1, 2) for p in parts]) if parts else np.zeros((0, 2))
