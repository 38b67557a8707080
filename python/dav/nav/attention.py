"""The attentional module of thesis 5.3.2: near readings pass, far ones fall back to the mean.

f (eq. 5.5) switches beam i on when r_i < T, or every beam on when nothing is nearer than T;
the on/off vector is smoothed by an 11-wide flat window with rounding; g (eqs. 5.3, 5.4) keeps
the attended readings and replaces the others by the mean reading r-bar.
"""

from __future__ import annotations

import numpy as np


def attention_vector(ranges: np.ndarray, threshold: float, window: int = 11) -> np.ndarray:
    """The smoothed attention vector a' (0/1 integers) of eq. 5.5 and the flat smoothing.

    a'_i = [mean of a_j for j in i-5..i+5], [.] rounding to the nearest integer; at the two
    ends the window holds only the beams that exist, and a tie (a mean of exactly 1/2, which
    only an end window can give) rounds up.
    """
    r = np.asarray(ranges, dtype=np.float64)
    if r.ndim != 1 or not np.isfinite(r).all():
        raise ValueError(f"ranges must be a finite 1-D scan, got shape {r.shape}")
    if not (np.isfinite(threshold) and threshold > 0):
        raise ValueError(f"the attention threshold T must be positive, got {threshold}")
    if window < 1 or window % 2 == 0:
        raise ValueError(f"the smoothing window must be a positive odd width, got {window}")
    raw = (r < threshold) if (r < threshold).any() else np.ones(len(r), dtype=bool)
    kernel = np.ones(window)
    total = np.convolve(raw.astype(np.float64), kernel, mode="same")
    count = np.convolve(np.ones(len(r)), kernel, mode="same")
    return np.floor(total / count + 0.5).astype(np.int8)


def attend(ranges: np.ndarray, threshold: float, mean=None, window: int = 11):
    """(z, a'): the post-attentional scan of eqs. 5.3-5.4 and the attention vector.

    ``mean`` is r-bar, a scalar or one value per beam (the navigator passes its running mean
    of the ranges); by default the mean of this scan's readings.
    """
    r = np.asarray(ranges, dtype=np.float64)
    a = attention_vector(r, threshold, window)
    r_bar = np.broadcast_to(r.mean() if mean is None else np.asarray(mean, float), r.shape)
    return np.where(a == 1, r, r_bar), a
