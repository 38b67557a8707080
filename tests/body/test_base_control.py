"""The base's dynamics and controller (thesis 2.5.2-2.5.4)."""

import math

import numpy as np
import pytest

from dav.body.base import CasterBase
from dav.body.base_control import CirclePath, FeedbackLinearising, simulate
from dav.body.base_dynamics import BaseDynamics, BaseInertia

RNG = np.random.default_rng(5)
GEOMETRY = CasterBase()
NOMINAL = BaseDynamics(GEOMETRY, BaseInertia())


def test_the_minimum_norm_distribution_is_a_right_inverse_and_least_norm():
    phi = RNG.uniform(-np.pi, np.pi, 4)
    B = GEOMETRY.jacobian(phi)
    H = B @ np.linalg.inv(B.T @ B)
    np.testing.assert_allclose(B.T @ H, np.eye(3), atol=1e-12)  # eq. 2.57
    F = RNG.normal(size=3)
    tau = H @ F
    # any other solution of B^T tau' = F differs by a null-space vector and is longer
    null = np.linalg.svd(B.T)[2][3:]
    other = tau + null.T @ RNG.normal(size=5)
    np.testing.assert_allclose(B.T @ other, F, atol=1e-10)
    assert np.linalg.norm(other) > np.linalg.norm(tau)


def test_feedback_linearisation_makes_the_base_a_double_integrator():
    inner = FeedbackLinearising(NOMINAL)
    for _ in range(5):
        phi, v, u = RNG.uniform(-np.pi, np.pi, 4), RNG.normal(size=3), RNG.normal(size=3)
        tau = inner.torques(phi, v, u)
        np.testing.assert_allclose(NOMINAL.acceleration(phi, v, tau), u, atol=1e-10)  # eq. 2.59


def test_the_correction_of_eq_2_58_leaves_the_body_force_unchanged():
    phi, v, u = RNG.uniform(-np.pi, np.pi, 4), RNG.normal(size=3), RNG.normal(size=3)
    q_dot = GEOMETRY.jacobian(phi) @ v + RNG.normal(size=8)  # off the distribution
    plain = FeedbackLinearising(NOMINAL).torques(phi, v, u, q_dot)
    corrected = FeedbackLinearising(NOMINAL, k_perp=5.0).torques(phi, v, u, q_dot)
    B = GEOMETRY.jacobian(phi)
    assert np.linalg.norm(corrected - plain) > 1.0
    np.testing.assert_allclose(B.T @ corrected, B.T @ plain, atol=1e-10)


def test_the_base_follows_the_circle_and_holds_its_orientation():
    path = CirclePath((5.0, 0.8), 5.0, 1.0)
    log = simulate(NOMINAL, FeedbackLinearising(NOMINAL), path, (0.0, 0.8, math.pi / 2), 12.0)
    p, late = log["pose"], log["time"] >= 5.0
    radial = np.hypot(p[:, 0] - 5.0, p[:, 1] - 0.8) - 5.0
    assert np.abs(radial[late]).max() < 0.02
    assert np.hypot(*log["v"][-1][:2]) == pytest.approx(1.0, abs=1e-3)
    assert p[-1, 2] == pytest.approx(math.pi / 2, abs=1e-3)
    # it goes round the circle: the angle swept is the distance driven over the radius
    rel = p[:, :2] - (5.0, 0.8)
    swept = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    driven = np.hypot(*np.diff(p[:, :2], axis=0).T).sum()
    assert abs(swept[-1] - swept[0]) == pytest.approx(driven / 5.0, rel=0.01)
    assert driven > 10.0


def test_stiffer_tyres_tend_to_the_plant_that_rolls_without_slip():
    path = CirclePath((5.0, 0.8), 5.0, 1.0)
    start = (0.0, 0.8, math.pi / 2)
    rigid = simulate(NOMINAL, FeedbackLinearising(NOMINAL), path, start, 5.0)["pose"]
    gaps = []
    for tyre in (5e3, 5e4):
        log = simulate(
            NOMINAL, FeedbackLinearising(NOMINAL), path, start, 5.0, tyre=tyre, substeps=200
        )
        gaps.append(np.abs(log["pose"] - rigid).max())
    assert gaps[1] < 0.01 and gaps[1] < gaps[0] / 4  # about 1 / c


def test_eq_2_58_pulls_slipping_joint_rates_back_onto_the_distribution():
    from dav.experiments.base_circle import converged_after, off_distribution

    path = CirclePath((5.0, 0.8), 5.0, 1.0)
    options = {"phi0": (0.9, -1.2, 2.0, -0.4), "tyre": 5000.0, "substeps": 100}
    share = {}
    for k in (0.0, 4.0):
        inner = FeedbackLinearising(NOMINAL, k_perp=k)
        log = simulate(NOMINAL, inner, path, (0.0, 0.8, math.pi / 2), 2.0, **options)
        share[k] = off_distribution(log, GEOMETRY)
        assert converged_after(log, GEOMETRY) < 1.0
    assert share[0.0][5] > 0.02  # unsynchronised: a visible share off the distribution at first
    assert share[4.0].sum() < 0.9 * share[0.0].sum()
    with pytest.raises(ValueError, match="tyre's damping must be a positive"):
        simulate(NOMINAL, FeedbackLinearising(NOMINAL), path, (0, 0, 0), 0.1, tyre=-1.0)
