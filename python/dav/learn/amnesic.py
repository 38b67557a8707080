"""Amnesic averages (thesis eqs. 3.11-3.13, appendix A.2-A.3), computed by the Rust core."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dav import _core


@dataclass(frozen=True)
class Amnesic:
    """The amnesic function mu(n) of eq. 3.13.

    mu(n) is 0 up to ``n1`` samples, rises linearly to ``b`` at ``n2``, then grows as
    ``b + (n - n2) / d``; the weight ``(1 + mu(n)) / n`` of the newest sample therefore tends to
    ``1 / d``. The defaults are those of Weng, Zhang & Hwang's CCIPCA paper (IEEE PAMI 2003)
    and the later IHDR papers.

    Examples
    --------
    >>> a = Amnesic()
    >>> a.weights(10)                    # plain running mean below n1
    (0.9, 0.1)
    >>> round(a.weights(10**9)[1] * a.d, 3)  # the newest sample keeps weight ~ 1/d
    1.0
    """

    n1: float = 20.0
    n2: float = 500.0
    b: float = 2.0
    d: float = 10000.0

    def __post_init__(self) -> None:
        values = (self.n1, self.n2, self.b, self.d)
        if not all(math.isfinite(v) for v in values) or not (
            1 <= self.n1 < self.n2 and self.b >= 0 and self.d > 0
        ):
            raise ValueError(
                "Amnesic needs finite 1 <= n1 < n2, b >= 0 and d > 0; "
                f"got n1={self.n1}, n2={self.n2}, b={self.b}, d={self.d}"
            )

    def weights(self, n: int) -> tuple[float, float]:
        """((n - 1 - mu(n)) / n, (1 + mu(n)) / n): the weights of the old mean and of sample n."""
        if n < 1:
            raise ValueError(f"sample index n starts at 1, got {n}")
        return _core.amnesic_weights(int(n), *self.as_tuple())

    def mu(self, n: int) -> float:
        """mu(n) of eq. 3.13 (clamped to n - 1 so that no weight turns negative)."""
        return self.weights(n)[1] * n - 1.0

    def as_tuple(self) -> tuple[float, float, float, float]:
        return (float(self.n1), float(self.n2), float(self.b), float(self.d))


class AmnesicStats:
    """Amnesic mean and scatter matrix of a vector stream (eqs. 3.11 and 3.12).

    Examples
    --------
    >>> s = AmnesicStats(2)
    >>> s.update([[1.0, 2.0], [3.0, 4.0]])
    >>> s.mean.tolist(), s.n
    ([2.0, 3.0], 2)
    """

    def __init__(self, dim: int, amnesic: Amnesic | None = None) -> None:
        if int(dim) < 1:
            raise ValueError(f"dim must be a positive integer, got {dim}")
        self.dim = int(dim)
        self.amnesic = amnesic or Amnesic()
        self._core = _core.AmnesicStats(self.dim, *self.amnesic.as_tuple())

    def update(self, X) -> None:
        """Learns one vector (shape ``(dim,)``) or a batch (shape ``(n, dim)``)."""
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        if X.ndim != 2 or X.shape[1] != self.dim:
            raise ValueError(f"expected vectors of dimension {self.dim}, got shape {X.shape}")
        if not np.isfinite(X).all():
            raise ValueError("input contains NaN or infinity")
        self._core.update_many(np.ascontiguousarray(X))

    @property
    def n(self) -> int:
        return self._core.n

    @property
    def mean(self) -> np.ndarray:
        return self._core.mean

    @property
    def scatter(self) -> np.ndarray:
        return self._core.scatter
