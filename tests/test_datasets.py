"""The cross function at hand-computed points, and the shapes of its data sets."""

import math

import numpy as np
import pytest

from dav.datasets import cross, cross_grid, make_cross, nmse


@pytest.mark.parametrize(
    ("x1", "x2", "want"),
    [
        (0.0, 0.0, 1.25),
        (1.0, 0.0, 1.0),
        (0.0, 1.0, 1.0),
        (0.5, 0.5, 1.25 * math.exp(-2.5)),
        (0.3, 1.0, math.exp(-0.9)),
    ],
)
def test_cross_at_hand_computed_points(x1, x2, want):
    assert cross(np.array(x1), np.array(x2)) == pytest.approx(want, rel=1e-12)


def test_data_sets_have_the_thesis_shapes_and_spreads():
    rng = np.random.default_rng(0)
    X, y = make_cross(20000, 200, rng=rng)
    assert X.shape == (20000, 200) and y.shape == (20000,)
    assert X[:, 2:100].std() == pytest.approx(0.025, rel=0.02)
    assert X[:, 100:].std() == pytest.approx(0.05, rel=0.02)
    assert np.std(y - cross(X[:, 0], X[:, 1])) == pytest.approx(0.1, rel=0.02)
    Xu, _ = make_cross(5000, 100, rng=rng, irrelevant="uniform")
    assert Xu[:, 2:].min() >= -1 and Xu[:, 2:].std() == pytest.approx(1 / math.sqrt(3), rel=0.02)
    G, yg = cross_grid(100, rng=rng)
    assert G.shape == (1681, 100) and yg[840] == pytest.approx(1.25)


def test_bad_requests_are_named():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="dimension 2, 100 or 200"):
        make_cross(10, 50, rng=rng)
    with pytest.raises(ValueError, match="irrelevant must be"):
        make_cross(10, 100, rng=rng, irrelevant="gaussian")


def test_nmse_is_zero_for_a_perfect_fit_and_one_for_the_mean():
    y = np.array([1.0, 2.0, 4.0])
    assert nmse(y, y) == 0.0
    assert nmse(y, np.full(3, y.mean())) == pytest.approx(1.0)
