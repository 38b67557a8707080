"""Caster base kinematics: B(phi) against finite differences of the rolling constraints."""

import math

import numpy as np
import pytest

from dav.body.base import CasterBase

BASE = CasterBase()


def contact_points(pose, phi):
    """World positions of the four wheel contacts: pivot p_i minus b along the wheel heading."""
    x, y, yaw = pose
    R = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    heading = yaw + phi
    local = BASE.pivots - BASE.b * np.column_stack([np.cos(phi), np.sin(phi)])
    return (R @ local.T).T + [x, y], heading


@pytest.mark.parametrize("seed", range(5))
def test_joint_rates_satisfy_rolling_without_slip(seed):
    rng = np.random.default_rng(seed)
    phi = rng.uniform(-math.pi, math.pi, 4)
    v = rng.uniform(-1, 1, 3)
    pose = np.array([1.0, 2.0, rng.uniform(-3, 3)])
    q_dot = BASE.joint_rates(phi, v)
    h = 1e-6
    x, y, yaw = pose
    # Move the body and the steering joints for h seconds (body velocity in its own frame).
    world_v = np.array(
        [
            math.cos(yaw) * v[0] - math.sin(yaw) * v[1],
            math.sin(yaw) * v[0] + math.cos(yaw) * v[1],
            v[2],
        ]
    )
    c0, heading = contact_points(pose, phi)
    c1, _ = contact_points(pose + h * world_v, phi + h * q_dot[0::2])
    vel = (c1 - c0) / h
    along = vel[:, 0] * np.cos(heading) + vel[:, 1] * np.sin(heading)
    across = -vel[:, 0] * np.sin(heading) + vel[:, 1] * np.cos(heading)
    np.testing.assert_allclose(across, 0.0, atol=1e-5)  # no side slip
    np.testing.assert_allclose(along, BASE.r * q_dot[1::2], atol=1e-5)  # rolling


def test_least_squares_inverts_the_jacobian():
    phi = np.array([0.3, -1.2, 2.0, 0.1])
    v = np.array([0.4, -0.2, 0.7])
    np.testing.assert_allclose(BASE.body_velocity(phi, BASE.joint_rates(phi, v)), v, atol=1e-12)


def test_casters_trail_into_the_direction_of_motion():
    phi = BASE.steer(np.array([1.0, -1.0, 2.5, -2.5]), np.array([0.5, 0.0, 0.0]), 2.0)
    np.testing.assert_allclose(phi, 0.0, atol=1e-6)


def test_bad_geometry_and_shapes_are_refused():
    with pytest.raises(ValueError, match="CasterBase.b must be a positive length"):
        CasterBase(b=0.0)
    with pytest.raises(ValueError, match="4 steering angles"):
        BASE.jacobian(np.zeros(3))


def test_the_pfaffian_constraints_annihilate_their_null_space():
    base = CasterBase()
    phi = np.random.default_rng(3).uniform(-np.pi, np.pi, 4)
    A, S = base.pfaffian(phi)
    assert A.shape == (8, 11) and S.shape == (11, 3)
    np.testing.assert_allclose(A @ S, 0.0, atol=1e-15)
    assert np.linalg.matrix_rank(S) == 3


def test_the_jacobian_rate_is_the_derivative_of_b_along_the_motion():
    base = CasterBase()
    rng = np.random.default_rng(4)
    for _ in range(5):
        phi, v = rng.uniform(-np.pi, np.pi, 4), rng.normal(size=3)
        h = 1e-6
        phi_dot = (base.jacobian(phi) @ v)[0::2]
        fd = (base.jacobian(phi + h * phi_dot) - base.jacobian(phi - h * phi_dot)) @ v / (2 * h)
        np.testing.assert_allclose(base.jacobian_rate(phi, v), fd, atol=1e-6)
