"""The context vector of eq. 5.1: range image, velocity and heading, each normalised.

x(t) = ((r - r_bar) / w_r, (v - v_bar) / w_v, (theta - theta_bar) / w_theta), where the bars are
amnesic means and w_u = sqrt(tr Sigma_u) the scatter of each part (footnote 1 of 5.3.1),
estimated incrementally with the amnesic averages of the learning core.
"""

from __future__ import annotations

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


class Context:
    """Builds contexts x(t) (eq. 5.1) from (z, v, theta) and learns their statistics.

    ``update`` learns the means and scatters from a sample (the navigator calls it for every
    sample it trains on); ``vector`` normalises with the current ones.
    """

    def __init__(
        self,
        n_ranges: int = 361,
        amnesic: Amnesic | None = None,
        weights: dict[str, float] | None = None,
    ):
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

    def update(self, z, v, theta) -> None:
        for k, u in self._split(z, v, theta).items():
            self.parts[k].update(u)

    def vector(self, z, v, theta) -> np.ndarray:
        """x(t) of eq. 5.1 (length n_ranges + 3)."""
        got = self._split(z, v, theta)
        return self.vectors(got["r"], got["v"], got["theta"])

    def vectors(self, Z: np.ndarray, V: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """x of eq. 5.1 for rows of already validated parts (scans, velocities, headings)."""
        parts = {"r": Z, "v": V, "theta": np.reshape(theta, np.shape(V)[:-1] + (1,))}
        return np.concatenate(
            [self.weights[k] * (parts[k] - p.mean) / p.scale for k, p in self.parts.items()],
            axis=-1,
        )

    @property
    def range_mean(self) -> np.ndarray:
        """r-bar per beam, for the attentional module."""
        return self.parts["r"].mean
