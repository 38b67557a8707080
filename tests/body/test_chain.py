"""D-H kinematics of Dav's chains: a pose derived by hand, the Jacobian against finite
differences, and two independent implementations (Robotics Toolbox, Pinocchio) when installed."""

import numpy as np
import pytest

from dav.body import chain, chains

RNG = np.random.default_rng(7)
ALL = sorted(chains())


def test_the_arm_at_zero_is_where_table_2_4_puts_it():
    T = chain("arm").fkine(np.zeros(7))
    # By hand: d3 along z0; links 3-4 turn z onto +y0, so d4 and d7 run along y0, a4 and a5
    # along x0 (alpha 4 = 0; alphas 5, 6 cancel): p = (a4 + a5, d4 + d7, d3).
    np.testing.assert_allclose(T[:3, 3], [0.060 + 0.030, 0.4999 + 0.080, 0.3099], atol=1e-12)
    np.testing.assert_allclose(T[:3, 2], [0.0, 0.0, -1.0], atol=1e-12)  # z7 after alpha 7


@pytest.mark.parametrize("name", ALL)
def test_frames_are_rotations_and_the_jacobian_is_their_derivative(name):
    c = chain(name)
    for _ in range(3):
        q = RNG.uniform(-1.5, 1.5, c.n)
        T = c.fkine(q)
        R = T[:3, :3]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        J = c.jacobian(q)
        h = 1e-6
        for k in range(c.n):
            dq = np.zeros(c.n)
            dq[k] = h
            T1, T0 = c.fkine(q + dq), c.fkine(q - dq)
            np.testing.assert_allclose(J[:3, k], (T1[:3, 3] - T0[:3, 3]) / (2 * h), atol=1e-7)
            W = (T1[:3, :3] - T0[:3, :3]) / (2 * h) @ R.T  # [omega]x
            np.testing.assert_allclose(J[3:, k], [W[2, 1], W[0, 2], W[1, 0]], atol=1e-7)


def test_whole_body_chains_compose_the_torso_and_the_limb():
    q_torso, q_arm = RNG.uniform(-1, 1, 2), RNG.uniform(-1, 1, 7)
    whole = chain("left_hand").fkine(np.concatenate([q_torso, q_arm]))
    mount = chain("left_hand").base
    parts = mount @ chain("torso_left").fkine(q_torso) @ chain("arm").fkine(q_arm)
    np.testing.assert_allclose(whole, parts, atol=1e-12)
    # the left arm's shoulder is 0.155 m to the other side of the right one's (Table 2.2 a, b)
    left = chain("left_hand").frames(np.zeros(9))[2, :3, 3]
    right = chain("right_hand").frames(np.zeros(9))[2, :3, 3]
    np.testing.assert_allclose(left - right, [0.0, 0.31, 0.0], atol=1e-12)


def test_joints_are_named_and_bad_values_are_refused():
    c = chain("left_hand")
    assert c.joints[2:] == tuple(f"left_arm_{i}" for i in range(1, 8))
    by_name = c.fkine({"left_arm_4": -0.5, "torso_pitch": 0.2})
    q = np.zeros(9)
    q[c.joints.index("left_arm_4")], q[c.joints.index("torso_pitch")] = -0.5, 0.2
    np.testing.assert_array_equal(by_name, c.fkine(q))
    with pytest.raises(ValueError, match="no joint 'elbow'"):
        c.fkine({"elbow": 1.0})
    with pytest.raises(ValueError, match="needs 9 values, got 7"):  # the core's check
        c.fkine(np.zeros(7))
    with pytest.raises(ValueError, match="not a finite number"):
        c.fkine(np.full(9, np.nan))
    with pytest.raises(ValueError, match="needs 9 finite"):  # a list: checked in Python
        c.fkine([np.nan] * 9)
    with pytest.raises(ValueError, match="unknown chain 'tail'"):
        chain("tail")


def rtb_robot(c):
    rtb = pytest.importorskip("roboticstoolbox")
    from spatialmath import SE3

    links = [rtb.RevoluteDH(a=k.a, alpha=k.alpha, d=k.d) for k in c.links]
    return rtb.DHRobot(links, base=SE3(c.base, check=False), name=c.name)


@pytest.mark.parametrize("name", ALL)
def test_the_robotics_toolbox_agrees(name):
    c = chain(name)
    robot = rtb_robot(c)
    for _ in range(5):
        q = RNG.uniform(-np.pi, np.pi, c.n)
        np.testing.assert_allclose(c.fkine(q), robot.fkine(q).A, atol=1e-12)
        np.testing.assert_allclose(c.jacobian(q), robot.jacob0(q), atol=1e-12)


@pytest.mark.parametrize("name", ALL)
def test_pinocchio_agrees(name, pinocchio_of):
    c = chain(name)
    pin, model, frame = pinocchio_of(c)
    data = model.createData()
    for _ in range(5):
        q = RNG.uniform(-np.pi, np.pi, c.n)
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(c.fkine(q), data.oMf[frame].homogeneous, atol=1e-12)
        J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(c.jacobian(q), J, atol=1e-12)
