"""A closed route to follow (the test loops of thesis Figs. 4.4 and 4.9), and progress along it.

The scripted teacher of wall following steers towards a point ``lookahead`` metres further
along the loop (pure pursuit); the progress of the robot is the arc length of its projection
on the loop, tracked within a window so that a parallel corridor never steals it.
"""

from __future__ import annotations

import math

import numpy as np


class Route:
    """A closed polyline with the robot's progress on it.

    >>> r = Route([(0, 0), (10, 0), (10, 10), (0, 10)], lookahead=2.0)
    >>> r.length
    40.0
    >>> r.advance((5.0, 0.3, 0.0)); round(r.progress, 6)
    5.0
    >>> r.advance((7.5, 0.0, 0.0)); r.advance((9.5, 0.0, 0.0)); round(r.progress, 6)
    9.5
    >>> round(math.degrees(r.heading((9.5, 0.0, 0.0))), 1)  # aims past the corner
    71.6
    """

    def __init__(self, points, lookahead: float = 2.0, window: float = 3.0):
        pts = np.asarray(points, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
            raise ValueError(f"a route needs at least 3 points (x, y), got shape {pts.shape}")
        if not np.allclose(pts[0], pts[-1]):
            pts = np.vstack([pts, pts[:1]])
        seg = np.diff(pts, axis=0)
        lengths = np.hypot(seg[:, 0], seg[:, 1])
        if (lengths == 0).any():
            raise ValueError("a route must not repeat a point")
        if lookahead <= 0 or window <= 0:
            raise ValueError("lookahead and window must be positive")
        self.points, self.lookahead, self.window = pts, float(lookahead), float(window)
        self._start = np.concatenate([[0.0], np.cumsum(lengths)])
        self.length = float(self._start[-1])
        self.progress = 0.0  # arc length travelled, growing by one length per lap
        self._found = False

    def point(self, s: float) -> np.ndarray:
        """The point at arc length s (taken modulo one lap)."""
        s = s % self.length
        i = min(int(np.searchsorted(self._start, s, side="right")) - 1, len(self._start) - 2)
        a, b = self.points[i], self.points[i + 1]
        return a + (b - a) * (s - self._start[i]) / (self._start[i + 1] - self._start[i])

    def _project(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Arc length of xy's projection on every segment, and its distance, per segment."""
        a, b = self.points[:-1], self.points[1:]
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", xy - a, ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
        foot = a + ab * t[:, None]
        return self._start[:-1] + t * (self._start[1:] - self._start[:-1]), np.hypot(*(foot - xy).T)

    def advance(self, pose) -> None:
        """Updates the progress from a pose: the nearest projection within the window ahead
        of (or just behind) the current progress; anywhere the first time."""
        xy = np.asarray(pose[:2], dtype=np.float64)
        s, d = self._project(xy)
        if not self._found:
            self.progress, self._found = float(s[np.argmin(d)]), True
            return
        here = self.progress % self.length
        ahead = (s - here + self.length / 2) % self.length - self.length / 2  # in [-L/2, L/2)
        near = (ahead > -self.window) & (ahead < self.window)
        if near.any():
            best = np.flatnonzero(near)[np.argmin(d[near])]
            self.progress += float(ahead[best])

    @property
    def laps(self) -> float:
        return self.progress / self.length

    def heading(self, pose) -> float:
        """The world direction from the pose to the point ``lookahead`` ahead of its progress."""
        if not self._found:
            self.advance(pose)
        target = self.point(self.progress + self.lookahead)
        return math.atan2(target[1] - pose[1], target[0] - pose[0])
