"""The attentional module of thesis 5.3.2: near readings pass, far ones fall back to the mean.

f (eq. 5.5) switches beam i on when r_i < T, or every beam on when nothing is nearer than T;
the on/off vector is smoothed by an 11-wide flat window with rounding; g (eqs. 5.3, 5.4) keeps
the attended readings and replaces the others by the mean reading r-bar. It is the sensory
mapping's bottom-up selection effector :class:`dav.learn.sensory.NearAttention` on the scan.
"""

from __future__ import annotations

import numpy as np

from dav.learn.sensory import NearAttention, masked


def attention_vector(ranges: np.ndarray, threshold: float, window: int = 11) -> np.ndarray:
    """The smoothed attention vector a' (0/1 integers) of eq. 5.5."""
    return NearAttention(threshold, window).vector(ranges)


def attend(ranges: np.ndarray, threshold: float, mean=None, window: int = 11):
    """(z, a'): the post-attentional scan of eqs. 5.3-5.4 and the attention vector.

    ``mean`` is r-bar, a scalar or one value per beam (the navigator passes its running mean
    of the ranges); by default the mean of this scan's readings.
    """
    r = np.asarray(ranges, dtype=np.float64)
    a = attention_vector(r, threshold, window)
    return masked(r, a, r.mean() if mean is None else mean), a
