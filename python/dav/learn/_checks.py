"""Input checks shared by the learners' single-sample paths."""

from __future__ import annotations

import numpy as np


def as_vector(v, dim: int, name: str) -> np.ndarray:
    """A contiguous float64 vector of length ``dim``, or a ValueError naming the problem."""
    a = np.ascontiguousarray(v, dtype=np.float64)
    if a.ndim == 0:
        a = a.reshape(1)
    if a.ndim != 1 or a.shape[0] != dim:
        raise ValueError(f"{name} must be a vector of {dim} values, got shape {a.shape}")
    return a
