"""Synthetic benchmark data of the dissertation.

The cross function of thesis 3.5.3 (after Vijayakumar & Schaal's LWPR benchmark)::

    y = max{exp(-10 x1^2), exp(-50 x2^2), 1.25 exp(-5 (x1^2 + x2^2))} + N(0, 0.1^2)

on [-1, 1]^2; "100d" adds 98 irrelevant inputs N(0, 0.025^2), "200d" another 100 with
N(0, 0.05^2). ``irrelevant="uniform"`` draws the irrelevant inputs uniformly on [-1, 1]
instead, as a real sensor's unrelated channels would be.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

CASES = {"2d": 2, "100d": 100, "200d": 200}
NOISE_SD = 0.1


def cross(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """The noise-free cross function."""
    return np.maximum.reduce(
        [np.exp(-10 * x1**2), np.exp(-50 * x2**2), 1.25 * np.exp(-5 * (x1**2 + x2**2))]
    )


def _irrelevant(rng: np.random.Generator, n: int, dim: int, kind: str) -> np.ndarray:
    if dim not in CASES.values():
        raise ValueError(f"cross data has dimension 2, 100 or 200, got {dim}")
    if kind not in ("thesis", "uniform"):
        raise ValueError(f"irrelevant must be 'thesis' or 'uniform', got {kind!r}")
    if kind == "uniform":
        return rng.uniform(-1, 1, size=(n, dim - 2))
    parts = []
    if dim >= 100:
        parts.append(rng.normal(0, 0.025, size=(n, 98)))
    if dim >= 200:
        parts.append(rng.normal(0, 0.05, size=(n, 100)))
    return np.hstack(parts) if parts else np.empty((n, 0))


def make_cross(
    n: int,
    dim: int = 2,
    *,
    rng: np.random.Generator,
    irrelevant: Literal["thesis", "uniform"] = "thesis",
) -> tuple[np.ndarray, np.ndarray]:
    """n noisy training samples (X of shape (n, dim), y of shape (n,))."""
    relevant = rng.uniform(-1, 1, size=(n, 2))
    X = np.hstack([relevant, _irrelevant(rng, n, dim, irrelevant)])
    y = cross(relevant[:, 0], relevant[:, 1]) + rng.normal(0, NOISE_SD, size=n)
    return np.ascontiguousarray(X), y


def cross_grid(
    dim: int = 2,
    *,
    rng: np.random.Generator,
    irrelevant: Literal["thesis", "uniform"] = "thesis",
    side: int = 41,
) -> tuple[np.ndarray, np.ndarray]:
    """The noise-free side x side test grid on [-1, 1]^2 (1681 points for side 41).

    The irrelevant inputs of the test points are drawn from their training distribution
    (the thesis does not say; zeros would make the test easier than the stream).
    """
    g = np.linspace(-1, 1, side)
    x1, x2 = (a.ravel() for a in np.meshgrid(g, g, indexing="ij"))
    X = np.hstack([np.column_stack([x1, x2]), _irrelevant(rng, side * side, dim, irrelevant)])
    return np.ascontiguousarray(X), cross(x1, x2)


def nmse(y_true: np.ndarray, y_pred: np.ndarray) -> float:
    """Normalised mean squared error: MSE divided by the variance of the true values."""
    y_true = np.asarray(y_true, dtype=np.float64)
    return float(np.mean((np.asarray(y_pred) - y_true) ** 2) / np.var(y_true))
