"""Lagrange-Euler dynamics (eqs. 2.13-2.18): its identities, energy, and Pinocchio's
recursive algorithms (CRBA, RNEA) as an independent implementation."""

import numpy as np
import pytest

from dav.body import Chain, Link, chain, dynamics
from dav.body.dynamics import Dynamics, LinkInertia

RNG = np.random.default_rng(11)
CHAINS = ["arm", "neck", "torso_left", "left_hand", "right_camera", "upper_body"]


@pytest.mark.parametrize("name", CHAINS)
def test_the_inertia_matrix_is_symmetric_positive_definite_and_d_dot_minus_2c_skew(name):
    d = dynamics(name)
    for _ in range(3):
        q, qd = RNG.uniform(-1.5, 1.5, d.n), RNG.uniform(-2, 2, d.n)
        D = d.inertia(q)
        np.testing.assert_allclose(D, D.T, atol=1e-12)
        assert np.linalg.eigvalsh(D).min() > 0
        h = 1e-6  # D' along the motion, by central differences
        D_dot = (d.inertia(q + h * qd) - d.inertia(q - h * qd)) / (2 * h)
        N = D_dot - 2 * d.coriolis(q, qd)
        np.testing.assert_allclose(N + N.T, 0, atol=1e-7)


def test_gravity_is_the_gradient_of_the_potential():
    d = dynamics("left_hand")
    q = RNG.uniform(-1, 1, d.n)
    h = 1e-6
    grad = [(d.potential(q + h * e) - d.potential(q - h * e)) / (2 * h) for e in np.eye(d.n)]
    np.testing.assert_allclose(d.gravity_torques(q), grad, atol=1e-7)


def test_energy_is_conserved_in_frictionless_free_motion():
    d = dynamics("arm")
    q, qd = np.array([0.3, 0.8, -0.4, -1.2, 0.5, 0.7, -0.2]), np.zeros(7)
    energy = d.kinetic(q, qd) + d.potential(q)

    def f(state):
        q, qd = state[:7], state[7:]
        return np.concatenate([qd, d.forward(q, qd, np.zeros(7))])

    state, dt = np.concatenate([q, qd]), 1e-3
    for _ in range(1000):  # one second of falling, RK4
        k1 = f(state)
        k2 = f(state + dt / 2 * k1)
        k3 = f(state + dt / 2 * k2)
        k4 = f(state + dt * k3)
        state = state + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    q, qd = state[:7], state[7:]
    assert d.kinetic(q, qd) > 1.0  # it really moved
    assert d.kinetic(q, qd) + d.potential(q) == pytest.approx(energy, abs=1e-6)


def test_inverse_and_forward_dynamics_are_inverses():
    d = dynamics("arm")
    q, qd, qdd = (RNG.uniform(-1, 1, 7) for _ in range(3))
    np.testing.assert_allclose(d.forward(q, qd, d.inverse(q, qd, qdd)), qdd, atol=1e-9)


def test_bad_inertias_are_refused():
    with pytest.raises(ValueError, match="mass must be finite and >= 0"):
        LinkInertia(-1.0, [0, 0, 0], [1, 1, 1])
    with pytest.raises(ValueError, match="positive semi-definite"):
        LinkInertia(1.0, [0, 0, 0], [1, -1, 1])
    with pytest.raises(ValueError, match="has 7 links, got 2"):
        Dynamics(chain("arm"), [LinkInertia(1.0, [0, 0, 0], [1, 1, 1])] * 2)


@pytest.mark.parametrize("name", CHAINS[:-1])
def test_pinocchio_agrees(name, pinocchio_of):
    d = dynamics(name)
    pin, model, _ = pinocchio_of(d.tree, d.links)
    model.gravity.linear = d.gravity
    data = model.createData()
    for _ in range(3):
        q, qd, qdd = (RNG.uniform(-1.5, 1.5, d.n) for _ in range(3))
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        np.testing.assert_allclose(d.inertia(q), M, atol=1e-10)
        np.testing.assert_allclose(
            d.gravity_torques(q), pin.computeGeneralizedGravity(model, data, q), atol=1e-10
        )
        np.testing.assert_allclose(
            d.coriolis(q, qd) @ qd,
            pin.rnea(model, data, q, qd, np.zeros(d.n)) - d.gravity_torques(q),
            atol=1e-9,
        )
        np.testing.assert_allclose(
            d.inverse(q, qd, qdd), pin.rnea(model, data, q, qd, qdd), atol=1e-9
        )


def test_the_robotics_toolboxs_puma_560_torques_come_out_of_the_general_code():
    rtb = pytest.importorskip("roboticstoolbox")
    puma = rtb.models.DH.Puma560().nofriction(coulomb=True, viscous=True)
    for link in puma.links:
        link.Jm = 0.0  # the motors' armature inertia is the motor model's, not the chain's
    c = Chain("puma560", [Link(f"j{i}", k.a, k.alpha, k.d) for i, k in enumerate(puma.links)])
    d = Dynamics(c, [LinkInertia(k.m, k.r, k.I) for k in puma.links], gravity=puma.gravity)
    qd, qdd = np.array([0.1, -0.2, 0.3, 0.4, -0.5, 0.6]), np.array([0.5, 0.4, -0.3, 0.2, 0.1, -0.6])
    for q in (puma.qz, puma.qn, puma.qr):
        np.testing.assert_allclose(d.inverse(q, qd, qdd), puma.rne(q, qd, qdd), atol=1e-9)
        np.testing.assert_allclose(d.gravity_torques(q), puma.gravload(q), atol=1e-9)


@pytest.mark.parametrize("name", CHAINS)
def test_newton_euler_gives_the_lagrange_euler_torques(name):
    d = dynamics(name)
    for _ in range(3):
        q, qd, qdd = (RNG.uniform(-1.5, 1.5, d.n) for _ in range(3))
        D, C, g = d.terms(q, qd)
        np.testing.assert_allclose(d.inverse(q, qd, qdd), D @ qdd + C @ qd + g, atol=1e-10)


def test_the_upper_body_tree_carries_the_whole_body_chains():
    from dav.body.model import upper_body

    tree = upper_body()
    q = dict(zip(tree.joints, RNG.uniform(-1.5, 1.5, tree.n), strict=True))
    frames = tree.link_frames(q)
    for end, last in (
        ("left_hand", "left_arm_7"),
        ("right_hand", "right_arm_7"),
        ("left_camera", "eye_tilt"),
    ):
        c = chain(end)
        np.testing.assert_allclose(
            frames[tree.link(last)], c.fkine({j: q[j] for j in c.joints}), atol=1e-12
        )
    # the arms' and the neck's inertia blocks are those of their chains (their torso blocks
    # are not: the whole body's torso carries all three branches)
    D = dynamics("upper_body").inertia(q)
    arm = [tree.link(f"left_arm_{i}") for i in range(1, 8)]
    c = chain("left_hand")
    np.testing.assert_allclose(
        D[np.ix_(arm, arm)],
        dynamics("left_hand").inertia({j: q[j] for j in c.joints})[2:, 2:],
        atol=1e-12,
    )


def test_pd_sags_by_g_over_kp_and_gravity_compensation_holds_the_pose():
    from dav.body.control import Actuated, GravityPD, JointPD, gains, track
    from dav.body.model import motors

    plant = Actuated(dynamics("arm"), motors("arm"))
    q0 = np.array([0.3, 0.9, -0.4, -1.0, 0.5, 0.6, -0.2])

    def hold(t):
        return q0, np.zeros(7), np.zeros(7)

    kp, kd = gains(plant, q0, 20.0)
    _, q, _ = track(plant, JointPD(kp, kd), hold, 3.0, dt=2e-3)  # 6 of the slowest time constants
    # at rest, Kp e = -g(q): the sag balances gravity (eq. 2.35 with c_k = g_k)
    np.testing.assert_allclose(
        kp * (q[-1] - q0), -plant.model.gravity_torques(q[-1]), rtol=5e-3, atol=1e-3
    )
    assert np.abs(q[-1] - q0).max() > 0.02  # a visible sag at the shoulder
    _, q, _ = track(plant, GravityPD(kp, kd), hold, 1.5, dt=2e-3)
    assert np.abs(q - q0).max() < 1e-9  # compensated: it never leaves the pose


def test_the_motor_without_inductance_is_the_limit_of_the_full_model():
    from dav.body.motor import DCMotor

    motor = DCMotor(0.0302, 0.0302, 0.299, 8.2e-5, 1.42e-5, 1.0e-5, 0.00625)
    t, w, _ = motor.simulate(12.0, 10 * motor.time_constant, 1e-5)
    steady = (motor.ka / motor.r) * 12.0 / (motor.bm + motor.ka * motor.kb / motor.r)  # eq. 2.23
    assert w[-1] == pytest.approx(steady, rel=1e-4)
    gap = np.abs(w - motor.speed_step(12.0, t)).max() / steady
    small_l = DCMotor(0.0302, 0.0302, 0.299, 8.2e-6, 1.42e-5, 1.0e-5, 0.00625)
    t, w_small, _ = small_l.simulate(12.0, 10 * motor.time_constant, 1e-6)
    gap_small = np.abs(w_small - small_l.speed_step(12.0, t)).max() / steady
    assert gap < 0.1 and gap_small < gap / 5  # the simplification improves as L/R shrinks
    assert motor.torque(motor.volts(3.0)) == pytest.approx(3.0)
    assert motor.reflected_inertia == pytest.approx(1.42e-5 / 0.00625**2)
    with pytest.raises(ValueError, match="DCMotor.r must be positive"):
        DCMotor(0.03, 0.03, 0.0, 1e-4, 1e-5, 0.0, 0.01)
