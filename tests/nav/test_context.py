"""The context vector of eq. 5.1: normalisation by amnesic means and scatters."""

import numpy as np
import pytest

from dav.learn import Amnesic
from dav.nav import presets
from dav.nav.context import NEAREST, Context, RunningScatter

PLAIN = Amnesic(n1=1e12, n2=2e12, b=0.0, d=1.0)  # no amnesia: batch statistics


def test_running_scatter_is_the_root_trace_of_the_covariance():
    rng = np.random.default_rng(0)
    U = rng.normal([1.0, -2.0, 3.0], [1.0, 2.0, 3.0], size=(20000, 3))
    s = RunningScatter(3, PLAIN)
    for u in U:
        s.update(u)
    np.testing.assert_allclose(s.mean, U.mean(axis=0), atol=1e-9)
    assert s.scale == pytest.approx(np.sqrt(np.trace(np.cov(U.T))), rel=0.01)


def test_context_parts_are_centred_and_scaled():
    rng = np.random.default_rng(1)
    ctx = Context(n_ranges=5, amnesic=PLAIN)
    samples = [
        (rng.uniform(0, 10, 5), rng.uniform(0, 1, 2), rng.uniform(-3, 3)) for _ in range(5000)
    ]
    for z, v, th in samples:
        ctx.update(z, v, th)
    X = np.array([ctx.vector(z, v, th) for z, v, th in samples])
    assert X.shape == (5000, 8)
    np.testing.assert_allclose(X.mean(axis=0), 0.0, atol=1e-9)
    # each part has unit scatter: sqrt of the summed variances of its components
    for part in (slice(0, 5), slice(5, 7), slice(7, 8)):
        assert np.sqrt(X[:, part].var(axis=0).sum()) == pytest.approx(1.0, rel=0.01)


def test_bad_parts_are_named():
    ctx = Context(n_ranges=4)
    with pytest.raises(ValueError, match="part r must have shape"):
        ctx.vector(np.zeros(3), np.zeros(2), 0.0)
    with pytest.raises(ValueError, match="part v contains NaN"):
        ctx.update(np.zeros(4), np.array([np.nan, 0.0]), 0.0)


def test_a_preset_brain_weighs_the_parts_it_is_given_and_keeps_the_others():
    """new_brain(weights=...) scales a part's spread by its weight (eq. 5.1), the velocity's
    0.2 kept unless it is given; a part the context lacks is named."""
    rng = np.random.default_rng(2)
    samples = [
        (rng.uniform(0, 10, 361), rng.uniform(0, 1, 2), rng.uniform(-3, 3)) for _ in range(400)
    ]
    spreads = {}
    for name, weights in {"default": None, "heading 2": {"theta": 2.0}}.items():
        ctx = presets.new_brain(2.0, weights=weights).context
        for z, v, th in samples:
            ctx.update(z, v, th)
        X = np.array([ctx.vector(z, v, th) for z, v, th in samples])
        spreads[name] = [
            np.sqrt(X[:, p].var(axis=0).sum())
            for p in (slice(0, 361), slice(361, 363), slice(363, 364))
        ]
    default, heavier = np.array(spreads["default"]), np.array(spreads["heading 2"])
    assert default[1] / default[0] == pytest.approx(presets.VELOCITY_WEIGHT, rel=0.05)
    np.testing.assert_allclose(heavier / default, [1.0, 1.0, 2.0], rtol=1e-9)
    with pytest.raises(ValueError, match="a context has no part 'heading'; its parts: r, v, theta"):
        presets.new_brain(2.0, weights={"heading": 2.0})


def test_a_context_of_nearness_weighs_a_near_difference_more_and_undoes_to_the_ranges():
    """With ``nearness`` the scan part is 1/r, centred and scaled as eq. 5.1 scales every part:
    the same 0.5 m difference moves a context more at 0.5 m than at 5 m; r-bar is the
    harmonic mean of the ranges; ``ranges_of`` gives back the scan."""
    rng = np.random.default_rng(3)
    ctx = Context(n_ranges=3, amnesic=PLAIN, nearness=1.0)
    scans = rng.uniform(0.3, 6.0, (4000, 3))
    for z in scans:
        ctx.update(z, np.zeros(2), 0.0)
    np.testing.assert_allclose(ctx.range_mean, 1.0 / (1.0 / scans).mean(axis=0), rtol=1e-9)
    part = ctx.parts["r"]
    assert part.scale == pytest.approx(np.sqrt(np.trace(np.cov((1.0 / scans).T))), rel=0.01)

    def x(z):
        return ctx.vector(np.array(z), np.zeros(2), 0.0)[:3]

    near = np.linalg.norm(x([0.5, 3.0, 3.0]) - x([1.0, 3.0, 3.0]))
    far = np.linalg.norm(x([5.0, 3.0, 3.0]) - x([5.5, 3.0, 3.0]))
    # 1/0.5 - 1/1 = 1 against 1/5 - 1/5.5 = 1/55, both over the same scale
    assert near / far == pytest.approx(55.0, rel=1e-9)
    z = np.array([0.4, 2.0, 5.0])
    np.testing.assert_allclose(ctx.ranges_of(ctx.vector(z, np.zeros(2), 0.0)), z, rtol=1e-12)
    # a reading nearer than NEAREST is sensed as that near: the context stays finite
    assert np.isfinite(ctx.vector(np.array([0.0, 1.0, 1.0]), np.zeros(2), 0.0)).all()
    assert x([0.0, 3.0, 3.0])[0] == x([NEAREST, 3.0, 3.0])[0]
    squared = Context(n_ranges=3, nearness=2.0)
    for z in scans[:500]:
        squared.update(z, np.zeros(2), 0.0)
    np.testing.assert_allclose(squared.ranges_of(squared.vector(z, np.zeros(2), 0.0)), z)
    with pytest.raises(ValueError, match="nearness is a power >= 0 \\(0: the ranges\\), got -1"):
        Context(nearness=-1.0)
