"""The context vector of eq. 5.1: range image, velocity and heading, each normalised.

x(t) = ((r - r_bar) / w_r, (v - v_bar) / w_v, (theta - theta_bar) / w_theta), where the bars are
amnesic means and w_u = sqrt(tr Sigma_u) the scatter of each part (footnote 1 of 5.3.1),
estimated incrementally with the amnesic averages of the learning core.

With a ``nearness`` p > 0 the range image enters as its nearness r^-p (a departure from
eq. 5.1): the distance between two contexts then weighs a difference near the robot, where it
decides a collision, more than the same difference far away, and the more so the larger p.
"""

from __future__ import annotations

import math

import numpy as np

from dav.learn import Amnesic


class RunningScatter:
    """Amnesic mean of a vector and of its squared deviation: w = sqrt(tr Sigma)."""

    def __init__(self, dim: int, amnesic: Amnesic | None = None):
        self.mean = np.zeros(dim)
        self.trace = 0.0
        self.n = 0
        self.amnesic = amnesic or Amnesic()

    def update(self, u: np.ndarray) -> None:
        self.n += 1
        old, new = self.amnesic.weights(self.n)
        self.mean = old * self.mean + new * u
        self.trace = old * self.trace + new * float(np.sum((u - self.mean) ** 2))

    @property
    def scale(self) -> float:
        """w_u, never zero (1 until there is a spread to measure)."""
        w = float(np.sqrt(self.trace))
        return w if w > 0 else 1.0


NEAREST = 0.1  # m: a reading nearer than this is sensed as this near (r^-p stays finite)


class Context:
    """Builds contexts x(t) (eq. 5.1) from (z, v, theta) and learns their statistics.

    ``update`` learns the means and scatters from a sample (the navigator calls it for every
    sample it trains on); ``vector`` normalises with the current ones. With ``nearness`` p > 0
    the scan part is r^-p (see the module docstring); 0 keeps the ranges.
    """

    def __init__(
        self,
        n_ranges: int = 361,
        amnesic: Amnesic | None = None,
        weights: dict[str, float] | None = None,
        nearness: float = 0.0,
    ):
        if not (math.isfinite(nearness) and nearness >= 0):
            raise ValueError(f"nearness is a power >= 0 (0: the ranges), got {nearness}")
        self.nearness = float(nearness)
        self.weights = {"r": 1.0, "v": 1.0, "theta": 1.0}
        unknown = set(weights or {}) - set(self.weights)
        if unknown:
            parts = ", ".join(self.weights)
            raise ValueError(f"a context has no part {sorted(unknown)[0]!r}; its parts: {parts}")
        self.weights |= weights or {}
        self.parts = {
            "r": RunningScatter(n_ranges, amnesic),
            "v": RunningScatter(2, amnesic),
            "theta": RunningScatter(1, amnesic),
        }

    def _split(self, z, v, theta) -> dict[str, np.ndarray]:
        z = np.asarray(z, dtype=np.float64)
        v = np.asarray(v, dtype=np.float64)
        th = np.atleast_1d(np.asarray(theta, dtype=np.float64))
        expected = {"r": self.parts["r"].mean.shape, "v": (2,), "theta": (1,)}
        got = {"r": z, "v": v, "theta": th}
        for k, arr in got.items():
            if arr.shape != expected[k]:
                raise ValueError(f"context part {k} must have shape {expected[k]}, got {arr.shape}")
            if not np.isfinite(arr).all():
                raise ValueError(f"context part {k} contains NaN or infinity")
        return got

    def _sensed(self, Z: np.ndarray) -> np.ndarray:
        """The scan part as the context holds it: the ranges, or their nearness r^-p."""
        return np.maximum(Z, NEAREST) ** -self.nearness if self.nearness else Z

    def _ranges(self, S: np.ndarray) -> np.ndarray:
        """:meth:`_sensed` undone: the ranges (m) of a scan part as the context holds it."""
        return S ** (-1.0 / self.nearness) if self.nearness else S

    def update(self, z, v, theta) -> None:
        got = self._split(z, v, theta)
        got["r"] = self._sensed(got["r"])
        for k, u in got.items():
            self.parts[k].update(u)

    def vector(self, z, v, theta) -> np.ndarray:
        """x(t) of eq. 5.1 (length n_ranges + 3)."""
        got = self._split(z, v, theta)
        return self.vectors(got["r"], got["v"], got["theta"])

    def vectors(self, Z: np.ndarray, V: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """x of eq. 5.1 for rows of already validated parts (scans, velocities, headings)."""
        parts = {"r": self._sensed(Z), "v": V, "theta": np.reshape(theta, np.shape(V)[:-1] + (1,))}
        return np.concatenate(
            [self.weights[k] * (parts[k] - p.mean) / p.scale for k, p in self.parts.items()],
            axis=-1,
        )

    @property
    def range_mean(self) -> np.ndarray:
        """r-bar per beam (m), for the attentional module; with ``nearness``, the reading
        whose nearness is the mean one (for p = 1 the harmonic mean of the ranges)."""
        mean = self.parts["r"].mean
        return self._ranges(mean) if self.parts["r"].n else mean

    def ranges_of(self, x: np.ndarray) -> np.ndarray:
        """The range image (m) of a context vector: eq. 5.1 undone for its scan part."""
        part = self.parts["r"]
        r = np.asarray(x)[: len(part.mean)] * part.scale / (self.weights["r"] or 1.0) + part.mean
        return self._ranges(r)
