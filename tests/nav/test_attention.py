"""Attention (eqs. 5.3-5.5) against hand-computed vectors."""

import numpy as np
import pytest

from dav.nav.attention import attend, attention_vector


def test_all_far_attends_everything():
    r = np.full(30, 8.0)
    z, a = attend(r, threshold=2.0, mean=5.0)
    assert a.tolist() == [1] * 30
    np.testing.assert_array_equal(z, r)


def test_near_readings_pass_and_far_ones_become_the_mean():
    r = np.full(30, 8.0)
    r[10:16] = 1.0  # six near beams
    z, a = attend(r, threshold=2.0, mean=5.0)
    # raw a is 1 on 10..15; the 11-wide mean is >= 6/11 > 1/2 only where the window covers all
    # six: i in 10..15 (e.g. i = 9 sees 10..14, 5/11 -> 0; i = 10 sees 10..15, 6/11 -> 1).
    want = np.zeros(30, dtype=int)
    want[10:16] = 1
    assert a.tolist() == want.tolist()
    np.testing.assert_array_equal(z[10:16], 1.0)
    np.testing.assert_array_equal(z[:10], 5.0)
    np.testing.assert_array_equal(z[16:], 5.0)


def test_isolated_near_readings_are_smoothed_away():
    r = np.full(30, 8.0)
    r[[3, 20]] = 0.5
    a = attention_vector(r, 2.0)
    assert a.sum() == 0  # one beam in eleven rounds to 0: point noise is removed


def test_end_windows_are_truncated_and_ties_round_up():
    r = np.full(12, 8.0)
    r[:3] = 1.0
    a = attention_vector(r, 2.0)
    # i = 0 averages beams 0..5 (3/6 = 0.5 -> 1); i = 1: 0..6 (3/7 -> 0)
    assert a[:3].tolist() == [1, 0, 0]


def test_default_mean_is_the_scan_mean_and_bad_input_is_named():
    r = np.array([1.0] * 11 + [9.0] * 11)
    z, _ = attend(r, 2.0)
    assert z[-1] == pytest.approx(5.0)
    with pytest.raises(ValueError, match="threshold T must be positive"):
        attend(r, 0.0)
    with pytest.raises(ValueError, match="finite 1-D scan"):
        attend(np.array([1.0, np.nan]), 2.0)
