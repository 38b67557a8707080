"""Amnesic averages: properties of eqs. 3.11-3.13 against independent computations."""

import numpy as np
import pytest

from dav.learn import Amnesic, AmnesicStats

NO_AMNESIA = Amnesic(n1=1e12, n2=2e12, b=0.0, d=1.0)


def test_mu_follows_the_three_pieces_of_eq_3_13():
    a = Amnesic(n1=20, n2=500, b=2.0, d=10000.0)
    assert a.mu(10) == 0.0
    assert a.mu(20) == 0.0
    assert a.mu(260) == pytest.approx(2.0 * 240 / 480)
    assert a.mu(500) == pytest.approx(2.0)
    assert a.mu(10500) == pytest.approx(3.0)


def test_without_amnesia_the_mean_is_the_running_mean():
    rng = np.random.default_rng(3)
    X = rng.normal(size=(200, 3))
    s = AmnesicStats(3, NO_AMNESIA)
    for i in range(len(X)):
        s.update(X[i])
        np.testing.assert_allclose(s.mean, X[: i + 1].mean(axis=0), rtol=0, atol=1e-12)


def test_weights_of_all_past_samples_sum_to_one():
    a = Amnesic()
    n = 2000
    old = np.array([a.weights(k)[0] for k in range(1, n + 1)])
    new = np.array([a.weights(k)[1] for k in range(1, n + 1)])
    # weight of sample j after n updates: new_j * prod_{k > j} old_k
    tail = np.concatenate([np.cumprod(old[::-1])[::-1][1:], [1.0]])
    assert (new * tail).sum() == pytest.approx(1.0, abs=1e-10)
    assert (new * tail).min() >= 0.0


def test_the_weight_of_a_new_sample_tends_to_one_over_d():
    a = Amnesic(d=5000.0)
    # (1 + mu) / n = 1/d + (1 + b - n2/d) / n: the excess over 1/d shrinks as 1/n
    assert a.weights(10**6)[1] == pytest.approx(1 / 5000 + 2.9 / 10**6, rel=1e-9)
    assert a.weights(10**9)[1] == pytest.approx(1 / 5000, rel=2e-5)


def test_amnesia_tracks_a_moving_mean_faster_than_plain_averaging():
    x = np.concatenate([np.zeros(20000), np.ones(20000)])[:, None]
    plain, amnesic = AmnesicStats(1, NO_AMNESIA), AmnesicStats(1)
    plain.update(x)
    amnesic.update(x)
    assert plain.mean[0] == pytest.approx(0.5)
    assert amnesic.mean[0] > 0.6


def test_scatter_is_symmetric_and_approaches_the_covariance():
    rng = np.random.default_rng(0)
    X = rng.multivariate_normal([1, -2], [[2.0, 0.6], [0.6, 1.0]], size=20000)
    s = AmnesicStats(2, NO_AMNESIA)
    s.update(X)
    np.testing.assert_array_equal(s.scatter, s.scatter.T)
    np.testing.assert_allclose(s.scatter, np.cov(X.T, bias=True), rtol=2e-3, atol=2e-3)


@pytest.mark.parametrize(
    "kwargs", [dict(n1=0), dict(n1=600, n2=500), dict(b=-1.0), dict(d=0.0), dict(b=float("nan"))]
)
def test_bad_schedules_are_refused_with_their_values(kwargs):
    with pytest.raises(ValueError, match="Amnesic needs"):
        Amnesic(**kwargs)


def test_bad_input_leaves_the_statistics_unchanged():
    s = AmnesicStats(2)
    s.update([1.0, 2.0])
    with pytest.raises(ValueError, match="NaN"):
        s.update([[3.0, np.nan]])
    with pytest.raises(ValueError, match="dimension 2"):
        s.update([1.0, 2.0, 3.0])
    assert s.n == 1
    assert s.mean.tolist() == [1.0, 2.0]
