"""The scripted teacher: leaving out far scan points changes none of its answers."""

import math

import numpy as np
import pytest

from dav.nav.arcs import arc_clearance, scan_points
from dav.teach.oracle import CLEARANCE_CAP, Oracle


def test_pruned_clearances_equal_the_full_computation():
    rng = np.random.default_rng(4)
    oracle = Oracle()
    bearings = np.linspace(-math.pi / 2, math.pi / 2, 181)
    for _ in range(20):
        ranges = rng.uniform(0.5, 8.0, 181)
        pts = scan_points(ranges, bearings, 30.0)
        velocity = (rng.uniform(0, 1), rng.uniform(-1, 1))
        v = np.append(oracle._v, 1.3)  # a robot action faster than the oracle would go
        w = np.append(oracle._w, 0.2)
        free, clear = oracle._clearance(pts, v, w, velocity)
        full_free, full_clear = arc_clearance(
            pts, v, w, 0.35, 0.35, 2.0, dt=0.2, start=velocity, limits=(1.0, 2 * math.pi)
        )
        assert free == pytest.approx(full_free)
        assert clear == pytest.approx(np.minimum(full_clear, CLEARANCE_CAP))
