"""Following a closed route: progress, laps and the pure-pursuit heading."""

import math

import numpy as np
import pytest

from dav.nav.route import Route

SQUARE = [(0, 0), (10, 0), (10, 10), (0, 10)]


def test_progress_counts_laps_along_the_loop():
    r = Route(SQUARE, lookahead=1.0)
    s = np.linspace(0, 2 * r.length, 801)[1:]
    for si in s:
        r.advance((*r.point(si), 0.0))
    assert r.laps == pytest.approx(2.0)
    assert r.point(35.0) == pytest.approx([0.0, 5.0])  # the last side, halfway


def test_a_parallel_corridor_never_steals_the_progress():
    # Two sides 1 m apart: a pose near both keeps to the one it is travelling on.
    r = Route([(0, 0), (20, 0), (20, 1), (0, 1)], window=3.0)
    for x in np.arange(0.5, 12.0, 0.5):
        r.advance((x, 0.45, 0.0))
    assert r.progress == pytest.approx(11.5)


def test_the_heading_aims_lookahead_metres_ahead():
    r = Route(SQUARE, lookahead=2.0)
    r.advance((4.0, -0.5, 0.0))
    assert r.heading((4.0, -0.5, 0.0)) == pytest.approx(math.atan2(0.5, 2.0))


def test_bad_routes_are_refused():
    with pytest.raises(ValueError, match="at least 3 points"):
        Route([(0, 0), (1, 1)])
    with pytest.raises(ValueError, match="repeat"):
        Route([(0, 0), (1, 0), (1, 0), (0, 1)])
